"""Bad input: a ValueError naming the parameter, its value and the expected domain (the
command line's own words where it has the option), a TypeError for a wrong type, dtype or
shape; never a panic."""

import math

import numpy as np
import pytest
import sss_hybrid as sss_py

# (Python keyword arguments, the same as `sss slab` options, words the message must hold)
SLAB_ERRORS = [
    ({"photons": 0}, ["--photons", 0], ["photons = 0", ">= 1"]),
    ({"bins": 0}, ["--bins", 0], ["bins = 0", "1 to 100000"]),
    ({"bins": 100_001}, ["--bins", 100_001], ["bins = 100001", "1 to 100000"]),
    ({"dr": 0.0}, ["--dr", 0], ["dr = 0", "ring width"]),
    ({"dr": math.nan}, ["--dr", "NaN"], ["dr = NaN", "ring width"]),
    ({"g": 1.0}, ["--g", 1], ["g = 1", "-1 < g < 1"]),
    ({"g": -1.5}, ["--g", -1.5], ["g = -1.5", "-1 < g < 1"]),
    ({"eta": 0.0}, ["--eta", 0], ["eta = 0", "> 0"]),
    ({"eta": math.inf}, ["--eta", "inf"], ["eta = inf", "> 0"]),
    ({"sigma_a": -1.0}, ["--sigma-a", -1], ["sigma_a = -1", ">= 0"]),
    ({"sigma_s": math.nan}, ["--sigma-s", "NaN"], ["sigma_s = NaN", ">= 0"]),
    ({"sigma_s": 1e39}, ["--sigma-s", 1e39], ["sigma_s = 1e39", "3.4e38"]),
    ({"sigma_s": 0.0, "sigma_a": 0.0}, ["--sigma-s", 0, "--sigma-a", 0], ["sigma_a + sigma_s = 0"]),
    ({"ratio": -2.0}, ["--ratio", -2], ["ratio = -2", ">= 0"]),
    ({"threads": 0}, ["--threads", 0], ["threads = 0", ">= 1"]),
]


@pytest.mark.parametrize("options, flags, words", SLAB_ERRORS)
def test_slab_refuses_what_the_command_line_refuses_in_its_words(sss_error, options, flags, words):
    with pytest.raises(ValueError) as caught:
        sss_py.slab("hybrid", **{"photons": 100, **options})
    message = str(caught.value)
    for w in words:
        assert w in message, message
    assert "\n" not in message
    base = [] if "photons" in options else ["--photons", 100]
    cli = sss_error("slab", "--method", "hybrid", *base, *flags)
    assert message == cli


@pytest.mark.parametrize(
    "options, words",
    [
        ({"method": "pt"}, ['method = "pt"', "mc, hybrid-paper, hybrid-nearest or dipole"]),
        ({"method": "jensen"}, ['method = "jensen"', "hybrid, mc"]),
        ({"method": "all"}, ['method = "all"']),
        ({"placement": "far"}, ['placement "far"', "paper or nearest"]),
        ({"photons": -5}, ["photons = -5", ">= 1"]),
        ({"seed": -1}, ["seed = -1", "an integer >= 0"]),
        ({"seed": 2**64}, ["seed = 18446744073709551616", "0 to 18446744073709551615"]),
        ({"max_events": 0}, ["max_events = 0", "1 to 4294967295"]),
        ({"max_events": 2**32}, ["max_events = 4294967296"]),
        ({"ratio": 10.0, "sigma_s": 1.0}, ["ratio = 10 with sigma_s or sigma_a"]),
    ],
)
def test_slab_names_python_only_mistakes(options, words):
    with pytest.raises(ValueError) as caught:
        sss_py.slab(**{"photons": 100, **options})
    for w in words:
        assert w in str(caught.value), str(caught.value)


def test_wrong_types_are_type_errors():
    with pytest.raises(TypeError):
        sss_py.slab(photons="100")
    with pytest.raises(TypeError):
        sss_py.slab(photons=100.0)
    with pytest.raises(TypeError):
        sss_py.slab(g="0.5")
    with pytest.raises(TypeError):
        sss_py.slab(photons=10, progress=None, unknown=1)
    with pytest.raises(TypeError):
        sss_py.merge("a-single-path.sssp")


def test_medium_errors_are_the_kernels():
    cases = [
        ((-0.1, 1.0), "invalid sigma_a = -0.1: expected a finite number >= 0"),
        ((0.1, math.inf), "invalid sigma_s = inf: expected a finite number >= 0"),
        ((0.1, 1.0, 1.0), "invalid g = 1: expected a finite number with -1 < g < 1"),
        ((0.1, 1.0, 0.0, -1.0), "invalid eta = -1: expected a finite number > 0"),
        ((0.0, 0.0), "invalid medium: sigma_a + sigma_s = 0, expected sigma_t > 0"),
        ((3e38, 3e38), "invalid medium: a derived quantity overflows f32"),
    ]
    for args, message in cases:
        with pytest.raises(ValueError) as caught:
            sss_py.Medium(*args)
        assert str(caught.value).startswith(message), str(caught.value)
    with pytest.raises(ValueError, match="ratio = NaN"):
        sss_py.Medium.from_ratio(math.nan)


@pytest.mark.parametrize(
    "array",
    [np.arange(4), np.arange(4, dtype=np.int32), np.ones(3, dtype=np.float16),
     np.ones(3, dtype=np.complex128), np.array(["a"]), np.array([True])],
    ids=["int64", "int32", "float16", "complex128", "str", "bool"],
)
def test_wrong_dtypes_are_type_errors_naming_the_argument(array):
    dipole = sss_py.Medium(0.01, 1.0).dipole()
    with pytest.raises(TypeError) as caught:
        dipole.rd(array)
    assert str(caught.value).startswith("r: expected a float or a NumPy array of dtype float64 or float32")
    assert str(array.dtype) in str(caught.value)


def test_wrong_shapes_and_values_are_type_errors():
    dipole = sss_py.Medium(0.01, 1.0).dipole()
    with pytest.raises(TypeError, match=r"shape mismatch: r_a has shape \(3,\) and r_b has shape \(4,\)"):
        dipole.rd_ring(np.zeros(3), np.ones(4))
    with pytest.raises(TypeError, match=r"shape mismatch: r has shape \(2, 2\) and z has shape \(4,\)"):
        dipole.rda(np.zeros((2, 2)), np.ones(4))
    with pytest.raises(TypeError, match=r"incoming: expected three floats or an array of shape \(\.\.\., 3\), got shape \(4, 2\)"):
        sss_py.hg_sample(0.5, np.zeros((4, 2)), np.zeros(4), np.zeros(4))
    with pytest.raises(TypeError, match=r"incoming: .* got shape \(2,\)"):
        sss_py.hg_pdf(0.5, [1.0, 0.0], [0.0, 0.0, 1.0])
    with pytest.raises(TypeError, match=r"shape mismatch: incoming has shape \(5, 3\) and xi1 has shape \(4,\)"):
        sss_py.hg_sample(0.5, np.zeros((5, 3)), np.zeros(4), np.zeros(4))
    with pytest.raises(TypeError, match="r: expected a float or a NumPy array .* got list"):
        dipole.rd([0.1, 0.2])
    with pytest.raises(TypeError, match="got str"):
        sss_py.fresnel_reflectance("1.3", 0.5)


def test_render_errors(small_scene, tmp_path):
    text = small_scene.read_text()
    cases = [
        ({"spp": 0}, "invalid spp = 0: expected an integer from 1 to 4294967295"),
        ({"method": "dipole"}, 'invalid method = "dipole"'),
        ({"placement": "far"}, 'unknown placement "far"'),
        ({"transport": "teleport"}, "transport"),
        ({"shadow_roulette": 1.5}, "invalid shadow_roulette = 1.5: expected a number in [0, 1)"),
        ({"time_budget": -1.0}, "invalid time_budget = -1: expected a number of seconds >= 0"),
        ({"threads": 0}, "invalid threads = 0"),
        ({"max_events": 0}, "invalid max_events = 0"),
    ]
    for options, words in cases:
        with pytest.raises(ValueError) as caught:
            sss_py.render(small_scene, **options)
        assert words in str(caught.value), str(caught.value)
    with pytest.raises(ValueError, match="sigma_a"):
        sss_py.render(text.replace("sigma_a = 0.00990099", "sigma_a = -1"))
    with pytest.raises(ValueError, match="line"):
        sss_py.render("[camera\n")
    with pytest.raises(ValueError, match="zoom"):
        sss_py.render(text.replace("width = 5", "width = 5\nzoom = 2"))
    with pytest.raises(FileNotFoundError):
        sss_py.render(tmp_path / "missing.toml")
    with pytest.raises(TypeError, match="scene: expected a path"):
        sss_py.render(42)
    with pytest.raises(TypeError, match=r"scene: the value of camera\.width is a NoneType"):
        sss_py.render({"camera": {"width": None}})
    with pytest.raises(ValueError, match="not a readable|cannot read|exr"):
        sss_py.read_exr(small_scene)
