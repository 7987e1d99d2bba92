//! The kernel's closed forms for Python: the validated `Medium`, the Jensen `Dipole` and
//! its corrected form R_da, a general `DipolePair`, Fresnel and Henyey-Greenstein, each
//! over floats and NumPy arrays ([`crate::arrays`]: f32 arguments of the kernel are the
//! given values rounded to f32, results are float64).

use pyo3::prelude::*;
use sss_harness::cli::{medium as cli_medium, narrow};
use sss_harness::experiment::events::ratio_medium;
use sss_kernel::dipole::{Dipole, DipolePair, DipoleTerm};
use sss_kernel::{fresnel, hybrid, phase, Medium, Vec3};

use crate::arrays::{direction, float, map, map1, tuple};
use crate::errors;

fn f32_of(x: f64) -> f32 {
    x as f32
}

fn vec3(x: &[f64]) -> Vec3 {
    Vec3::new(f32_of(x[0]), f32_of(x[1]), f32_of(x[2]))
}

/// A homogeneous scattering medium (method §1), validated as the kernel validates it.
///
/// ``Medium(sigma_a, sigma_s, g=0.0, eta=1.0)``: absorption and scattering coefficients
/// [1/length] (finite, >= 0, not both 0), the Henyey-Greenstein mean cosine g (-1 < g <
/// 1) and the relative index of refraction eta = n_medium / n_outside (> 0). The kernel
/// stores them as float32: the values are rounded once, as ``sss slab`` rounds its
/// options. A bad value raises ``ValueError`` with the kernel's message, e.g. ``invalid g
/// = 1: expected a finite number with -1 < g < 1``.
///
/// The derived quantities (sigma_t, albedo, transport_mfp, sigma_tr, boundary_a, …) are
/// properties, computed by the kernel in float64 and rounded to float32.
#[pyclass(frozen, eq, module = "sss_hybrid", name = "Medium")]
#[derive(PartialEq)]
pub struct PyMedium(pub Medium);

#[pymethods]
impl PyMedium {
    #[new]
    #[pyo3(signature = (sigma_a, sigma_s, g = 0.0, eta = 1.0))]
    fn new(sigma_a: f64, sigma_s: f64, g: f64, eta: f64) -> PyResult<Self> {
        let n = |name, x| narrow(name, x).map_err(errors::cli);
        let medium = cli_medium(
            n("sigma_a", sigma_a)?,
            n("sigma_s", sigma_s)?,
            n("g", g)?,
            n("eta", eta)?,
        )
        .map_err(errors::cli)?;
        Ok(Self(medium))
    }

    /// The medium with sigma_s / sigma_a = ``ratio`` and sigma_t = 1 (``sss slab
    /// --ratio``): sigma_a = 1 / (1 + ratio), sigma_s = ratio / (1 + ratio).
    #[staticmethod]
    #[pyo3(signature = (ratio, g = 0.0, eta = 1.0))]
    fn from_ratio(ratio: f64, g: f64, eta: f64) -> PyResult<Self> {
        sss_harness::cli::check_ratio(ratio).map_err(errors::cli)?;
        let g = narrow("g", g).map_err(errors::cli)?;
        let eta = narrow("eta", eta).map_err(errors::cli)?;
        Ok(Self(ratio_medium(ratio, g, eta).map_err(errors::medium)?))
    }

    /// sigma_a, the absorption coefficient [1/length].
    #[getter]
    fn sigma_a(&self) -> f64 {
        f64::from(self.0.sigma_a())
    }
    /// sigma_s, the scattering coefficient [1/length].
    #[getter]
    fn sigma_s(&self) -> f64 {
        f64::from(self.0.sigma_s())
    }
    /// g, the Henyey-Greenstein mean cosine.
    #[getter]
    fn g(&self) -> f64 {
        f64::from(self.0.g())
    }
    /// eta = n_medium / n_outside.
    #[getter]
    fn eta(&self) -> f64 {
        f64::from(self.0.eta())
    }
    /// sigma_t = sigma_a + sigma_s [1/length].
    #[getter]
    fn sigma_t(&self) -> f64 {
        f64::from(self.0.sigma_t())
    }
    /// The single-scattering albedo sigma_s / sigma_t.
    #[getter]
    fn albedo(&self) -> f64 {
        f64::from(self.0.albedo())
    }
    /// sigma_s' = sigma_s (1 - g) [1/length].
    #[getter]
    fn reduced_sigma_s(&self) -> f64 {
        f64::from(self.0.reduced_sigma_s())
    }
    /// sigma_t' = sigma_a + sigma_s' [1/length].
    #[getter]
    fn reduced_sigma_t(&self) -> f64 {
        f64::from(self.0.reduced_sigma_t())
    }
    /// The reduced albedo alpha' = sigma_s' / sigma_t'.
    #[getter]
    fn reduced_albedo(&self) -> f64 {
        f64::from(self.0.reduced_albedo())
    }
    /// The mean free path 1 / sigma_t [length].
    #[getter]
    fn mean_free_path(&self) -> f64 {
        f64::from(self.0.mean_free_path())
    }
    /// The transport mean free path l' = 1 / sigma_t' [length].
    #[getter]
    fn transport_mfp(&self) -> f64 {
        f64::from(self.0.transport_mfp())
    }
    /// The diffusion coefficient D = l' / 3 [length].
    #[getter]
    fn diffusion_coefficient(&self) -> f64 {
        f64::from(self.0.diffusion_coefficient())
    }
    /// sigma_tr = sqrt(3 sigma_a sigma_t') [1/length].
    #[getter]
    fn sigma_tr(&self) -> f64 {
        f64::from(self.0.sigma_tr())
    }
    /// F_dr, the diffuse Fresnel reflectance (the Egan & Hilgeman fit).
    #[getter]
    fn f_dr(&self) -> f64 {
        f64::from(self.0.diffuse_fresnel_reflectance())
    }
    /// A = (1 + F_dr) / (1 - F_dr), the boundary mismatch factor.
    #[getter]
    fn boundary_a(&self) -> f64 {
        f64::from(self.0.boundary_a())
    }
    /// The depth of the hybrid's isotropic core region, 1 x l' [length].
    #[getter]
    fn core_depth(&self) -> f64 {
        f64::from(self.0.core_depth())
    }

    /// The Jensen dipole of this medium.
    fn dipole(&self) -> PyDipole {
        PyDipole(Dipole::new(&self.0))
    }

    fn __getnewargs__(&self) -> (f64, f64, f64, f64) {
        (self.sigma_a(), self.sigma_s(), self.g(), self.eta())
    }

    fn __repr__(&self) -> String {
        let m = &self.0;
        format!(
            "Medium(sigma_a={}, sigma_s={}, g={}, eta={})",
            m.sigma_a(),
            m.sigma_s(),
            m.g(),
            m.eta()
        )
    }
}

/// The Jensen et al. 2001 dipole of a medium (method §5): R_d(r) = alpha' (G_zr(r) +
/// G_zv(r)) with z_r = l' and z_v = l' + 4AD, and the corrected dipole R_da(r; z) of the
/// hybrid (method §6), the unit-power pair (z, z + 4AD) without alpha'.
///
/// ``Dipole(medium)`` or ``medium.dipole()``. Every method takes floats or NumPy arrays
/// (float64 or float32, arrays of one call of one shape) and returns a float or a float64
/// array of that shape.
#[pyclass(frozen, module = "sss_hybrid", name = "Dipole")]
pub struct PyDipole(pub Dipole);

#[pymethods]
impl PyDipole {
    #[new]
    fn new(medium: PyRef<'_, PyMedium>) -> Self {
        Self(Dipole::new(&medium.0))
    }

    /// R_d(r), the diffuse reflectance per unit area at distance r from the point of
    /// incidence, per unit power entering (r rounded to float32, as the kernel takes it).
    fn rd(&self, py: Python<'_>, r: &Bound<'_, PyAny>) -> PyResult<Py<PyAny>> {
        let d = self.0;
        map1(py, &[float("r", r)?], move |x| {
            f64::from(d.rd(f32_of(x[0])))
        })
    }

    /// The exact integral of R_d over the ring [r_a, r_b) (r_b = inf for the tail).
    fn rd_ring(
        &self,
        py: Python<'_>,
        r_a: &Bound<'_, PyAny>,
        r_b: &Bound<'_, PyAny>,
    ) -> PyResult<Py<PyAny>> {
        let d = self.0;
        map1(py, &[float("r_a", r_a)?, float("r_b", r_b)?], move |x| {
            d.rd_ring(f32_of(x[0]), f32_of(x[1]))
        })
    }

    /// The total diffuse reflectance, the closed form of method §5.
    fn rd_total(&self) -> f64 {
        self.0.rd_total()
    }

    /// R_da(r; z), the corrected dipole's surface density at distance r for a unit-power
    /// source at distance z from the entry point (r and z rounded to float32).
    fn rda(
        &self,
        py: Python<'_>,
        r: &Bound<'_, PyAny>,
        z: &Bound<'_, PyAny>,
    ) -> PyResult<Py<PyAny>> {
        let d = self.0;
        map1(py, &[float("r", r)?, float("z", z)?], move |x| {
            f64::from(hybrid::rda(&d, f32_of(x[0]), f32_of(x[1])))
        })
    }

    /// The exact integral of R_da(r; z) over the ring [r_a, r_b) (z rounded to float32).
    fn rda_ring(
        &self,
        py: Python<'_>,
        r_a: &Bound<'_, PyAny>,
        r_b: &Bound<'_, PyAny>,
        z: &Bound<'_, PyAny>,
    ) -> PyResult<Py<PyAny>> {
        let d = self.0;
        let args = [float("r_a", r_a)?, float("r_b", r_b)?, float("z", z)?];
        map1(py, &args, move |x| {
            d.corrected(f32_of(x[2])).ring(x[0], x[1])
        })
    }

    /// The integral of R_da(r; z) over the whole surface, (e^(-sigma_tr z) +
    /// e^(-sigma_tr (z + 4AD))) / 2 (z rounded to float32).
    fn rda_total(&self, py: Python<'_>, z: &Bound<'_, PyAny>) -> PyResult<Py<PyAny>> {
        let d = self.0;
        map1(py, &[float("z", z)?], move |x| {
            d.corrected(f32_of(x[0])).total()
        })
    }

    /// The corrected dipole for a source at distance z (rounded to float32): a
    /// ``DipolePair`` at (z, z + 4AD).
    fn corrected(&self, z: f64) -> PyDipolePair {
        PyDipolePair(self.0.corrected(f32_of(z)))
    }

    /// Samples radii exactly from R_d's normalised profile from the uniforms xi_term
    /// (which term) and xi_radius (the radius), each in [0, 1) and rounded to float32.
    /// Returns ``(radius, pdf, area_pdf)``: the radius, its density per unit length and
    /// the density per unit area of the surface point.
    fn sample_radius(
        &self,
        py: Python<'_>,
        xi_term: &Bound<'_, PyAny>,
        xi_radius: &Bound<'_, PyAny>,
    ) -> PyResult<Py<PyAny>> {
        PyDipolePair(*self.0.pair()).sample_radius(py, xi_term, xi_radius)
    }

    /// The unit-power pair at (l', l' + 4AD): R_d = alpha' x pair.
    #[getter]
    fn pair(&self) -> PyDipolePair {
        PyDipolePair(*self.0.pair())
    }
    /// alpha', the reduced albedo.
    #[getter]
    fn reduced_albedo(&self) -> f64 {
        self.0.reduced_albedo()
    }
    /// 4AD, the distance from the real to the virtual source [length].
    #[getter]
    fn four_a_d(&self) -> f64 {
        self.0.four_a_d()
    }

    fn __repr__(&self) -> String {
        let p = self.0.pair();
        format!(
            "Dipole(sigma_tr={}, z_r={}, z_v={}, reduced_albedo={})",
            p.sigma_tr(),
            p.z_r(),
            p.z_v(),
            self.0.reduced_albedo()
        )
    }
}

/// A pair of unit-power isotropic point sources below a surface point, the real one at
/// depth z_r and its image at z_v (method §5): pair(r) = G_zr(r) + G_zv(r). In float64
/// throughout. ``DipolePair(sigma_tr, z_r, z_v)``; the kernel maps lengths outside [0,
/// 1e300] into it (NaN -> 0, -x -> x, inf -> 1e300).
#[pyclass(frozen, module = "sss_hybrid", name = "DipolePair")]
pub struct PyDipolePair(pub DipolePair);

#[pymethods]
impl PyDipolePair {
    #[new]
    fn new(sigma_tr: f64, z_r: f64, z_v: f64) -> Self {
        Self(DipolePair::new(sigma_tr, z_r, z_v))
    }

    /// The surface density G_zr(r) + G_zv(r) per unit area.
    fn eval(&self, py: Python<'_>, r: &Bound<'_, PyAny>) -> PyResult<Py<PyAny>> {
        let p = self.0;
        map1(py, &[float("r", r)?], move |x| p.eval(x[0]))
    }

    /// The exact integral of the density over the ring [r_a, r_b).
    fn ring(
        &self,
        py: Python<'_>,
        r_a: &Bound<'_, PyAny>,
        r_b: &Bound<'_, PyAny>,
    ) -> PyResult<Py<PyAny>> {
        let p = self.0;
        map1(py, &[float("r_a", r_a)?, float("r_b", r_b)?], move |x| {
            p.ring(x[0], x[1])
        })
    }

    /// The integral over the whole surface, (e^(-sigma_tr z_r) + e^(-sigma_tr z_v)) / 2.
    fn total(&self) -> f64 {
        self.0.total()
    }

    /// The normalised radial CDF P(R < r).
    fn cdf(&self, py: Python<'_>, r: &Bound<'_, PyAny>) -> PyResult<Py<PyAny>> {
        let p = self.0;
        map1(py, &[float("r", r)?], move |x| p.cdf(x[0]))
    }

    /// Its complement P(R >= r), accurate in the tail.
    fn ccdf(&self, py: Python<'_>, r: &Bound<'_, PyAny>) -> PyResult<Py<PyAny>> {
        let p = self.0;
        map1(py, &[float("r", r)?], move |x| p.ccdf(x[0]))
    }

    /// The density per unit area of a sampled surface point, eval(r) / total().
    fn area_pdf(&self, py: Python<'_>, r: &Bound<'_, PyAny>) -> PyResult<Py<PyAny>> {
        let p = self.0;
        map1(py, &[float("r", r)?], move |x| p.area_pdf(x[0]))
    }

    /// The density of the radius per unit length, 2 pi r area_pdf(r).
    fn radius_pdf(&self, py: Python<'_>, r: &Bound<'_, PyAny>) -> PyResult<Py<PyAny>> {
        let p = self.0;
        map1(py, &[float("r", r)?], move |x| p.radius_pdf(x[0]))
    }

    /// Samples radii exactly (method §5.4) from the uniforms xi_term and xi_radius (in [0,
    /// 1), rounded to float32). Returns ``(radius, pdf, area_pdf)``.
    fn sample_radius(
        &self,
        py: Python<'_>,
        xi_term: &Bound<'_, PyAny>,
        xi_radius: &Bound<'_, PyAny>,
    ) -> PyResult<Py<PyAny>> {
        let p = self.0;
        let args = [float("xi_term", xi_term)?, float("xi_radius", xi_radius)?];
        let out = map(py, &args, &[1, 1, 1], move |x, y| {
            let s = p.sample_radius(f32_of(x[0]), f32_of(x[1]));
            y[0] = f64::from(s.radius);
            y[1] = f64::from(s.pdf);
            y[2] = f64::from(s.area_pdf);
        })?;
        tuple(py, out)
    }

    /// The xi_radius that samples radius r from the real (``virtual=False``) or the
    /// virtual term: that term's CDF at r.
    #[pyo3(signature = (r, r#virtual = false))]
    fn invert_radius(
        &self,
        py: Python<'_>,
        r: &Bound<'_, PyAny>,
        r#virtual: bool,
    ) -> PyResult<Py<PyAny>> {
        let p = self.0;
        let term = if r#virtual {
            DipoleTerm::Virtual
        } else {
            DipoleTerm::Real
        };
        map1(py, &[float("r", r)?], move |x| p.invert_radius(x[0], term))
    }

    /// sigma_tr [1/length].
    #[getter]
    fn sigma_tr(&self) -> f64 {
        self.0.sigma_tr()
    }
    /// The real source's depth [length].
    #[getter]
    fn z_r(&self) -> f64 {
        self.0.z_r()
    }
    /// The virtual source's depth [length].
    #[getter]
    fn z_v(&self) -> f64 {
        self.0.z_v()
    }
    /// The probability of sampling the real term.
    #[getter]
    fn p_real(&self) -> f64 {
        self.0.p_real()
    }
    /// The probability of sampling the virtual term.
    #[getter]
    fn p_virtual(&self) -> f64 {
        self.0.p_virtual()
    }

    fn __repr__(&self) -> String {
        format!(
            "DipolePair(sigma_tr={}, z_r={}, z_v={})",
            self.0.sigma_tr(),
            self.0.z_r(),
            self.0.z_v()
        )
    }
}

/// F_r(eta, cos_i), the unpolarised Fresnel reflectance of a smooth dielectric boundary
/// for a ray arriving at cosine cos_i with relative index eta = n_t / n_i (method §4;
/// eta and cos_i rounded to float32). 1 beyond the critical angle, 0 at eta = 1.
#[pyfunction]
pub fn fresnel_reflectance(
    py: Python<'_>,
    eta: &Bound<'_, PyAny>,
    cos_i: &Bound<'_, PyAny>,
) -> PyResult<Py<PyAny>> {
    map1(py, &[float("eta", eta)?, float("cos_i", cos_i)?], |x| {
        f64::from(fresnel::fresnel_reflectance(f32_of(x[0]), f32_of(x[1])))
    })
}

/// F_t(eta, cos_i) = 1 - F_r(eta, cos_i).
#[pyfunction]
pub fn fresnel_transmittance(
    py: Python<'_>,
    eta: &Bound<'_, PyAny>,
    cos_i: &Bound<'_, PyAny>,
) -> PyResult<Py<PyAny>> {
    map1(py, &[float("eta", eta)?, float("cos_i", cos_i)?], |x| {
        f64::from(fresnel::fresnel_transmittance(f32_of(x[0]), f32_of(x[1])))
    })
}

/// F_dr(eta), the diffuse Fresnel reflectance: the Egan & Hilgeman fit the dipole uses
/// (clamped to [0, 0.999]), or with ``exact=True`` the hemispherical integral.
#[pyfunction]
#[pyo3(signature = (eta, exact = false))]
pub fn diffuse_fresnel_reflectance(
    py: Python<'_>,
    eta: &Bound<'_, PyAny>,
    exact: bool,
) -> PyResult<Py<PyAny>> {
    map1(py, &[float("eta", eta)?], move |x| {
        let eta = f32_of(x[0]);
        f64::from(if exact {
            fresnel::diffuse_reflectance_exact(eta)
        } else {
            fresnel::diffuse_reflectance_fit(eta)
        })
    })
}

/// The Henyey-Greenstein phase function p(cos theta) per steradian (method §2; g and
/// cos_theta rounded to float32).
#[pyfunction]
pub fn hg_eval(
    py: Python<'_>,
    g: &Bound<'_, PyAny>,
    cos_theta: &Bound<'_, PyAny>,
) -> PyResult<Py<PyAny>> {
    map1(py, &[float("g", g)?, float("cos_theta", cos_theta)?], |x| {
        f64::from(phase::hg_eval(f32_of(x[0]), f32_of(x[1])))
    })
}

/// The Henyey-Greenstein CDF P(cos theta' <= cos_theta): the uniform for which
/// ``hg_sample_cos`` returns cos_theta.
#[pyfunction]
pub fn hg_cdf(
    py: Python<'_>,
    g: &Bound<'_, PyAny>,
    cos_theta: &Bound<'_, PyAny>,
) -> PyResult<Py<PyAny>> {
    map1(py, &[float("g", g)?, float("cos_theta", cos_theta)?], |x| {
        f64::from(phase::invert_hg_cos(f32_of(x[0]), f32_of(x[1])))
    })
}

/// The Henyey-Greenstein quantile: cos theta sampled from the uniform xi in [0, 1) by
/// the kernel's product form (method §2.3).
#[pyfunction]
pub fn hg_sample_cos(
    py: Python<'_>,
    g: &Bound<'_, PyAny>,
    xi: &Bound<'_, PyAny>,
) -> PyResult<Py<PyAny>> {
    map1(py, &[float("g", g)?, float("xi", xi)?], |x| {
        f64::from(phase::sample_hg_cos(f32_of(x[0]), f32_of(x[1])).cos_theta)
    })
}

/// A scattered direction drawn from Henyey-Greenstein around ``incoming`` (three floats
/// or an array of shape (..., 3)) from the uniforms xi1 (the cosine) and xi2 (the
/// azimuth), as the walks draw it (method §2.6). Returns ``(direction, cos_theta, pdf)``:
/// the unit direction (shape (..., 3)), its cosine to ``incoming`` and its density per
/// steradian.
#[pyfunction]
pub fn hg_sample(
    py: Python<'_>,
    g: &Bound<'_, PyAny>,
    incoming: &Bound<'_, PyAny>,
    xi1: &Bound<'_, PyAny>,
    xi2: &Bound<'_, PyAny>,
) -> PyResult<Py<PyAny>> {
    let args = [
        float("g", g)?,
        direction("incoming", incoming)?,
        float("xi1", xi1)?,
        float("xi2", xi2)?,
    ];
    let out = map(py, &args, &[3, 1, 1], |x, y| {
        let s = phase::sample_hg(f32_of(x[0]), vec3(&x[1..4]), f32_of(x[4]), f32_of(x[5]));
        y[0] = f64::from(s.direction.x);
        y[1] = f64::from(s.direction.y);
        y[2] = f64::from(s.direction.z);
        y[3] = f64::from(s.cos_theta);
        y[4] = f64::from(s.pdf);
    })?;
    tuple(py, out)
}

/// The Henyey-Greenstein density per steradian of scattering from ``incoming`` to
/// ``outgoing`` (directions: three floats or arrays of shape (..., 3)).
#[pyfunction]
pub fn hg_pdf(
    py: Python<'_>,
    g: &Bound<'_, PyAny>,
    incoming: &Bound<'_, PyAny>,
    outgoing: &Bound<'_, PyAny>,
) -> PyResult<Py<PyAny>> {
    let args = [
        float("g", g)?,
        direction("incoming", incoming)?,
        direction("outgoing", outgoing)?,
    ];
    map1(py, &args, |x| {
        f64::from(phase::hg_pdf(f32_of(x[0]), vec3(&x[1..4]), vec3(&x[4..7])))
    })
}
