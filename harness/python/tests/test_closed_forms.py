"""The closed forms over NumPy arrays: each element exactly the scalar call, shapes and
dtypes kept, and the values the kernel documents."""

import math

import numpy as np
import pytest
import sss_hybrid as sss_py

RNG = np.random.default_rng(20261220)
MEDIUM = sss_py.Medium(0.01, 1.0, 0.2, 1.3)
DIPOLE = MEDIUM.dipole()
PAIR = DIPOLE.corrected(0.7)


def elementwise(f, *arrays):
    """f over the arrays by scalar calls, element by element (Python floats)."""
    flat = [np.ravel(a) for a in arrays]
    return np.array([f(*(float(a[i]) for a in flat)) for i in range(flat[0].size)]).reshape(
        np.shape(arrays[0])
    )


def uniforms(*shape):
    return RNG.random(shape)


FUNCTIONS = [
    # (name, function, argument arrays)
    ("rd", DIPOLE.rd, [uniforms(7, 5) * 10]),
    ("rd_ring", DIPOLE.rd_ring, [uniforms(40), uniforms(40) + 1]),
    ("rda", DIPOLE.rda, [uniforms(3, 4) * 5, uniforms(3, 4) * 3]),
    ("rda_ring", DIPOLE.rda_ring, [uniforms(30), uniforms(30) + 0.5, uniforms(30) * 2]),
    ("rda_total", DIPOLE.rda_total, [uniforms(30) * 4]),
    ("pair.eval", PAIR.eval, [uniforms(50) * 8]),
    ("pair.ring", PAIR.ring, [uniforms(50), uniforms(50) * 3 + 1]),
    ("pair.cdf", PAIR.cdf, [uniforms(50) * 8]),
    ("pair.ccdf", PAIR.ccdf, [uniforms(50) * 8]),
    ("pair.area_pdf", PAIR.area_pdf, [uniforms(50) * 8]),
    ("pair.radius_pdf", PAIR.radius_pdf, [uniforms(50) * 8]),
    ("pair.invert_radius", PAIR.invert_radius, [uniforms(50) * 8]),
    ("fresnel_reflectance", sss_py.fresnel_reflectance, [1 + uniforms(60), uniforms(60)]),
    ("fresnel_transmittance", sss_py.fresnel_transmittance, [0.5 + uniforms(60), uniforms(60)]),
    ("diffuse_fresnel_reflectance", sss_py.diffuse_fresnel_reflectance, [1 + uniforms(20)]),
    ("hg_eval", sss_py.hg_eval, [uniforms(60) * 1.8 - 0.9, uniforms(60) * 2 - 1]),
    ("hg_cdf", sss_py.hg_cdf, [uniforms(60) * 1.8 - 0.9, uniforms(60) * 2 - 1]),
    ("hg_sample_cos", sss_py.hg_sample_cos, [uniforms(60) * 1.8 - 0.9, uniforms(60)]),
]


@pytest.mark.parametrize("name, f, arrays", FUNCTIONS, ids=[f[0] for f in FUNCTIONS])
def test_arrays_give_the_scalar_calls_bit_for_bit(name, f, arrays):
    out = f(*arrays)
    assert isinstance(out, np.ndarray) and out.dtype == np.float64
    assert out.shape == np.shape(arrays[0])
    assert np.array_equal(out, elementwise(f, *arrays))
    assert isinstance(f(*(float(np.ravel(a)[0]) for a in arrays)), float)


@pytest.mark.parametrize("name, f, arrays", FUNCTIONS, ids=[f[0] for f in FUNCTIONS])
def test_float32_arrays_and_floats_mix(name, f, arrays):
    as32 = [a.astype(np.float32) for a in arrays]
    out = f(*as32)
    assert out.dtype == np.float64
    assert np.array_equal(out, f(*[a.astype(np.float64) for a in as32]))
    if len(arrays) > 1:
        # A float stands for every element.
        one = float(np.ravel(arrays[1])[0])
        mixed = f(arrays[0], one, *arrays[2:])
        assert mixed.shape == np.shape(arrays[0])
        full = np.full(np.shape(arrays[0]), one)
        assert np.array_equal(mixed, f(arrays[0], full, *arrays[2:]))


def test_non_contiguous_and_zero_dimensional_arrays():
    grid = uniforms(6, 8) * 4
    assert np.array_equal(DIPOLE.rd(grid[:, ::2]), elementwise(DIPOLE.rd, grid[:, ::2]))
    assert np.array_equal(DIPOLE.rd(grid.T), DIPOLE.rd(grid).T)
    zero = DIPOLE.rd(np.array(0.5))
    assert isinstance(zero, np.ndarray) and zero.shape == () and zero == DIPOLE.rd(0.5)
    assert DIPOLE.rd(np.zeros(0)).shape == (0,)


def test_samplers_with_several_outputs():
    xi_term, xi_radius = uniforms(25), uniforms(25)
    radius, pdf, area_pdf = DIPOLE.sample_radius(xi_term, xi_radius)
    for i in range(25):
        assert (radius[i], pdf[i], area_pdf[i]) == DIPOLE.sample_radius(xi_term[i], xi_radius[i])
    # Exact sampling: R_d over the area density is the total everywhere.
    estimate = DIPOLE.rd(radius) / area_pdf
    assert np.allclose(estimate, DIPOLE.rd_total(), rtol=1e-5)

    incoming = uniforms(25, 3) - 0.5
    incoming /= np.linalg.norm(incoming, axis=1, keepdims=True)
    xi1, xi2 = uniforms(25), uniforms(25)
    direction, cos, pdf = sss_py.hg_sample(0.6, incoming, xi1, xi2)
    assert direction.shape == (25, 3) and cos.shape == pdf.shape == (25,)
    for i in range(25):
        d, c, p = sss_py.hg_sample(0.6, incoming[i].tolist(), xi1[i], xi2[i])
        assert d.shape == (3,) and np.array_equal(d, direction[i]) and (c, p) == (cos[i], pdf[i])
    assert np.allclose(np.linalg.norm(direction, axis=1), 1, atol=1e-6)
    assert np.allclose(cos, sss_py.hg_sample_cos(0.6, xi1), atol=0)
    # The pdf of a sampled direction is the sampler's.
    assert np.allclose(sss_py.hg_pdf(0.6, incoming, direction), pdf, rtol=1e-4)
    # One incoming direction for every uniform.
    one, _, _ = sss_py.hg_sample(0.6, (0.0, 0.0, 1.0), xi1, xi2)
    assert np.array_equal(one, sss_py.hg_sample(0.6, np.tile([0.0, 0.0, 1.0], (25, 1)), xi1, xi2)[0])


def test_values_the_kernel_documents():
    m = sss_py.Medium(0.5, 1.5, 0.5, 1.5)
    assert (m.sigma_t, m.albedo, m.mean_free_path) == (2.0, 0.75, 0.5)
    # float32 values, widened exactly.
    f32 = float(np.float32(0.8))
    assert (m.reduced_sigma_t, m.transport_mfp, m.core_depth) == (1.25, f32, f32)
    assert m == sss_py.Medium(0.5, 1.5, 0.5, 1.5) and m != sss_py.Medium(0.5, 1.5, 0.4, 1.5)
    assert repr(m) == "Medium(sigma_a=0.5, sigma_s=1.5, g=0.5, eta=1.5)"
    assert sss_py.Medium.from_ratio(100) == sss_py.Medium(1 / 101, 100 / 101)
    # Fresnel at normal incidence, ((eta - 1) / (eta + 1))^2; 0 at eta = 1; 1 beyond the
    # critical angle.
    assert sss_py.fresnel_reflectance(1.5, 1.0) == pytest.approx(0.04, rel=1e-6)
    assert sss_py.fresnel_reflectance(1.0, 0.3) == 0.0
    assert sss_py.fresnel_reflectance(1 / 1.5, 0.1) == 1.0
    # HG: uniform at g = 0; the CDF inverts the sampler.
    assert sss_py.hg_eval(0.0, 0.3) == pytest.approx(1 / (4 * math.pi), rel=1e-6)
    xi = uniforms(100)
    assert np.allclose(sss_py.hg_cdf(0.7, sss_py.hg_sample_cos(0.7, xi)), xi, atol=1e-5)
    # The dipole: the ring [0, inf) is the closed-form total; R_da at z = l' over alpha' is
    # R_d; the pair of the medium's dipole.
    assert DIPOLE.rd_ring(0.0, math.inf) == pytest.approx(DIPOLE.rd_total(), rel=1e-6)
    r = uniforms(20) * 5
    assert np.allclose(
        DIPOLE.reduced_albedo * DIPOLE.rda(r, MEDIUM.transport_mfp), DIPOLE.rd(r), rtol=1e-6
    )
    pair = DIPOLE.pair
    assert pair.z_r == pytest.approx(MEDIUM.transport_mfp) and pair.z_v > pair.z_r
    assert pair.p_real + pair.p_virtual == pytest.approx(1.0)
    assert DIPOLE.rda_total(0.7) == PAIR.total()
    assert sss_py.DipolePair(PAIR.sigma_tr, PAIR.z_r, PAIR.z_v).total() == pytest.approx(PAIR.total())
    assert sss_py.Dipole(MEDIUM).rd(0.4) == DIPOLE.rd(0.4)


def test_the_dipole_slab_is_the_dipoles_ring_integrals():
    result = sss_py.slab("dipole", photons=1, eta=1.0, dr=0.1, bins=50)
    d = result.medium.dipole()
    edges = np.arange(51) * 0.1
    area = np.pi * (edges[1:] ** 2 - edges[:-1] ** 2)
    rings = d.reduced_albedo * d.pair.ring(edges[:-1], edges[1:])
    assert np.allclose(result.R, rings / area, rtol=1e-12)
    assert result.rd_total == d.rd_total()
