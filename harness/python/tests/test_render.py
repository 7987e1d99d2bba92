"""render: the EXR pixels of `sss render` bit for bit, the scene as a file, text or dict,
the command line's overrides, stops that keep the passes done, and the interpreter
released while it renders."""

import _thread
import threading
import time
from pathlib import Path

import numpy as np
import pytest
import sss_hybrid as sss_py
from conftest import SCENES, SMALL_SCENE, without_seconds

SHADOW = SCENES / "shadow.toml"


def bits(image):
    """An image's float32 bits, so that -0.0 and 0.0 differ too."""
    assert image.dtype == np.float32
    return image.view(np.uint32)


def cli_render(sss, tmp_path, scene, *flags):
    out = tmp_path / "cli.exr"
    report = sss("render", scene, "--out", out, "--json", "--quiet", *flags)
    image, attributes = sss_py.read_exr(out)
    return image, attributes, report


@pytest.mark.parametrize("method", ["mc", "hybrid", "hybrid-paper", "hybrid-nearest", "jensen", "jensen-at-entry"])
def test_the_image_is_the_exr_of_the_command_line(sss, tmp_path, method):
    image, attributes, report = cli_render(sss, tmp_path, SHADOW, "--method", method, "--spp", 8, "--seed", 3)
    result = sss_py.render(SHADOW, method=method, spp=8, seed=3)
    assert result.image.shape == (64, 128, 3)
    assert np.array_equal(bits(result.image), bits(image))
    import json

    assert without_seconds(result.to_dict()) == without_seconds(json.loads(report))
    assert attributes["sss.method"] == result.method == method
    assert attributes["sss.spp"] == "8" and attributes["sss.seed"] == "3"
    # The report's mean is the image's, summed in order in float64.
    n = 64 * 128
    for c in range(3):
        assert result.mean[c] == sum(float(v) for v in result.image[:, :, c].ravel()) / n
    assert (result.spp, result.spp_requested, result.stopped) == (8, 8, False)
    assert result.scene == "shadow" and result.seed == 3 and result.width == 128 and result.height == 64


def test_every_option_overrides_the_scene_as_on_the_command_line(sss, tmp_path):
    flags = ["--method", "hybrid", "--placement", "paper", "--core-depth", 3, "--max-events", 40,
             "--shadow-roulette", 0, "--transport", "straight", "--seed", 5, "--spp", 12]
    image, _, _ = cli_render(sss, tmp_path, SHADOW, *flags)
    result = sss_py.render(str(SHADOW), method="hybrid", placement="paper", core_depth=3.0, max_events=40,
                           shadow_roulette=0.0, transport="straight", seed=5, spp=12)
    assert result.method == "hybrid-paper-diffusion" and result.spp == 12
    assert np.array_equal(bits(result.image), bits(image))


def test_the_scene_as_a_path_text_or_dict(small_scene):
    from_path = sss_py.render(small_scene)
    from_text = sss_py.render(SMALL_SCENE)
    assert from_path.scene == "small" and from_text.scene == "scene"
    assert np.array_equal(bits(from_path.image), bits(from_text.image))
    assert np.array_equal(bits(sss_py.render(str(small_scene)).image), bits(from_path.image))
    tomllib = pytest.importorskip("tomllib")
    table = tomllib.loads(SMALL_SCENE)
    from_dict = sss_py.render(table)
    assert np.array_equal(bits(from_dict.image), bits(from_path.image))
    table["render"]["spp"] = 8
    assert sss_py.render(table).spp == 8


def test_threads_do_not_change_the_image():
    one = sss_py.render(SHADOW, spp=8, threads=1)
    two = sss_py.render(SHADOW, spp=8, threads=2)
    assert np.array_equal(bits(one.image), bits(two.image))


def test_a_time_budget_keeps_the_passes_done(sss, tmp_path):
    image, attributes, _ = cli_render(sss, tmp_path, SHADOW, "--spp", 24, "--time-budget", 0)
    result = sss_py.render(SHADOW, spp=24, time_budget=0.0)
    assert (result.stopped, result.spp, result.spp_requested) == (True, 8, 24)
    assert attributes["sss.spp"] == "8"
    assert np.array_equal(bits(result.image), bits(image))


def test_ctrl_c_stops_after_the_current_pass_and_returns_the_passes_done():
    fired = []

    def interrupt():
        time.sleep(0.5)
        fired.append(time.monotonic())
        _thread.interrupt_main()

    threading.Thread(target=interrupt, daemon=True).start()
    result = sss_py.render(SHADOW, method="mc", spp=8 * 400)
    returned = time.monotonic()
    assert fired and result.stopped
    assert 0 < result.spp < 8 * 400 and result.spp % 8 == 0
    # Within a pass of the interrupt (a pass here takes well under 2 s).
    assert returned - fired[0] < 2.0
    # The passes done are the first samples of every pixel: the image of a render of
    # that many samples.
    same = sss_py.render(SHADOW, method="mc", spp=result.spp)
    assert np.array_equal(bits(result.image), bits(same.image))


def test_render_releases_the_interpreter():
    done = {}
    worker = threading.Thread(target=lambda: done.setdefault("r", sss_py.render(SHADOW, method="mc", spp=16)))
    started = time.monotonic()
    worker.start()
    ticks = 0
    while worker.is_alive():
        ticks += 1
    elapsed = time.monotonic() - started
    worker.join()
    assert done["r"].spp == 16
    assert elapsed > 0.1, "the render was too quick to tell"
    # Held for the render, the interpreter would let the main thread run only at the
    # switch interval (5 ms) at best: a few hundred iterations.
    assert ticks > 10_000, f"the main thread ran only {ticks} iterations in {elapsed:.2f} s"


def test_progress_counts_pixel_samples():
    calls = []
    result = sss_py.render(SHADOW, method="mc", spp=16, progress=lambda d, t: calls.append((d, t)))
    assert calls and calls[-1] == (128 * 64 * 16, 128 * 64 * 16)
    assert result.spp == 16


def test_the_diagnostics(small_scene):
    result = sss_py.render(small_scene, spp=16)
    k_ud, events = result.k_ud_map(), result.events_map()
    assert k_ud.shape == events.shape == (4, 8) and k_ud.dtype == np.float64
    assert np.all((0 <= k_ud) & (k_ud <= 1)) and np.all(events >= 0)
    assert 0 < result.k_ud < 1 and result.mean_events > 0 and result.truncated == 0
    parts = [result.component(p) for p in ["gloss", "directional", "diffuse"]]
    assert all(p.shape == (4, 8, 3) and p.dtype == np.float32 for p in parts)
    assert np.allclose(sum(p.astype(np.float64) for p in parts), result.image, rtol=1e-5, atol=1e-7)
    assert sss_py.render(small_scene, method="mc", spp=8).k_ud == 0
    with pytest.raises(ValueError, match='invalid name = "specular"'):
        result.component("specular")
    assert "RenderResult(" in repr(result)


def test_read_exr_gives_the_header(sss, tmp_path):
    _, attributes, _ = cli_render(sss, tmp_path, SHADOW, "--spp", 8)
    assert attributes["sss.scene"] == "shadow"
    assert attributes["sss.pass_spp"] == str(sss_py.PASS_SPP)
    assert Path(tmp_path / "cli.exr").is_file()
