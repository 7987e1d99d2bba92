//! Fresnel reflection and refraction at a smooth dielectric boundary (method §4), and the
//! diffuse Fresnel reflectance F_dr and boundary factor A of the dipole.
//!
//! Sources: the unpolarised Fresnel equations (Born & Wolf §1.5); the F_dr fit of Egan &
//! Hilgeman 1973 as used by Jensen et al. 2001, eq. 7.

use glam::Vec3;

/// The largest F_dr the kernel lets through: keeps A = (1 + F_dr)/(1 − F_dr) ≤ 1999.
///
/// The Egan & Hilgeman fit leaves [0, 1) outside about 0.998 < η < 3.9 (it is −3.6 at
/// η = 0.5 and 1.07 at η = 5); the kernel clamps it to [0, `F_DR_MAX`] there.
pub const F_DR_MAX: f32 = 0.999;

/// What a ray meets at a dielectric boundary: its reflectance and the cosine of the
/// transmitted direction.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FresnelTerms {
    /// F_r in [0, 1]; 1 under total internal reflection.
    pub reflectance: f32,
    /// cos θ_t in [0, 1] of the refracted ray against the normal on the far side; 0 under
    /// total internal reflection.
    pub cos_t: f32,
}

/// Clamps a cosine to [0, 1]; NaN becomes 0 (grazing), the conservative edge.
pub(crate) fn unit_cosine(cos: f32) -> f32 {
    if cos >= 1.0 {
        1.0
    } else if cos > 0.0 {
        cos
    } else {
        0.0
    }
}

/// Exact unpolarised Fresnel terms for a ray arriving with `cos_i` against the normal on
/// its own side, with relative index `eta` = n_t / n_i (η to enter the medium, 1/η to
/// leave it).
///
/// `sin²θt = (1 − cos_i²)/η²`; if `sin²θt ≥ 1` the ray is totally internally reflected
/// (F_r = 1, cos_t = 0). Otherwise `cos_t = sqrt(1 − sin²θt)`,
/// `r_s = (cos_i − η cos_t)/(cos_i + η cos_t)`, `r_p = (η cos_i − cos_t)/(η cos_i + cos_t)`,
/// `F_r = (r_s² + r_p²)/2`.
///
/// Edges: `cos_i` is clamped to [0, 1] (NaN → 0); `eta = 1` is an index-matched boundary
/// and returns exactly F_r = 0, cos_t = cos_i (also at grazing incidence); `cos_i = 0`
/// with η > 1 gives F_r = 1 (grazing). An invalid `eta` (not finite, or ≤ 0) is treated
/// as η = 1. Never NaN: both denominators vanish only when cos_i = cos_t = 0, which is the total
/// reflection branch.
#[must_use]
pub fn fresnel_dielectric(eta: f32, cos_i: f32) -> FresnelTerms {
    let cos_i = unit_cosine(cos_i);
    if eta == 1.0 || !(eta.is_finite() && eta > 0.0) {
        return FresnelTerms {
            reflectance: 0.0,
            cos_t: cos_i,
        };
    }
    let (reflectance, cos_t) = fresnel_f64(f64::from(eta), f64::from(cos_i));
    FresnelTerms {
        reflectance: reflectance as f32,
        cos_t: cos_t as f32,
    }
}

/// F_r(η, cos_i), the reflectance of [`fresnel_dielectric`], in [0, 1].
///
/// At normal incidence it is ((η − 1)/(η + 1))²; 1 beyond the critical angle; 0 at η = 1.
#[must_use]
pub fn fresnel_reflectance(eta: f32, cos_i: f32) -> f32 {
    fresnel_dielectric(eta, cos_i).reflectance
}

/// F_t(η, cos_i) = 1 − F_r(η, cos_i), in [0, 1]; 0 under total internal reflection.
#[must_use]
pub fn fresnel_transmittance(eta: f32, cos_i: f32) -> f32 {
    1.0 - fresnel_reflectance(eta, cos_i)
}

/// Mirror reflection of the propagation direction `d` about the unit normal `n`:
/// `d − 2 (d·n) n` (either orientation of `n`).
#[must_use]
pub fn reflect(d: Vec3, n: Vec3) -> Vec3 {
    d - n * (2.0 * d.dot(n))
}

/// Refraction of the unit propagation direction `d` through a boundary with unit normal
/// `n` (either orientation) and relative index `eta` = n_t / n_i.
///
/// With cos_i = |d·n| and `n_i` the normal on the incident side (against `d`):
/// `t = d/η + (cos_i/η − cos_t) n_i`, which is unit for unit `d`. Returns `None` under
/// total internal reflection. `eta` = 1 returns `d` unchanged; an invalid `eta` (not
/// finite or ≤ 0) is treated as 1.
#[must_use]
pub fn refract(d: Vec3, n: Vec3, eta: f32) -> Option<Vec3> {
    if eta == 1.0 || !(eta.is_finite() && eta > 0.0) {
        return Some(d);
    }
    let d_dot_n = d.dot(n);
    // The normal on the incident side points against d.
    let n_i = if d_dot_n > 0.0 { -n } else { n };
    let cos_i = unit_cosine(-d.dot(n_i));
    let terms = fresnel_dielectric(eta, cos_i);
    if terms.reflectance >= 1.0 && terms.cos_t == 0.0 {
        return None;
    }
    let t = transmitted(d, n_i, cos_i, eta, terms.cos_t);
    if libm::fabsf(t.length_squared() - 1.0) <= REFRACT_NORM2_TOLERANCE {
        return Some(t);
    }
    Some(transmitted_far(d, n_i, cos_i, eta, terms.cos_t))
}

/// How far from 1 |t|² of [`transmitted`] may be before [`refract`] recomputes `t` with
/// [`transmitted_far`]: ten times the rounding of the formula at realistic η, reached only
/// for η below about 1/400, where `d/η` and `(cos_i/η) n_i` cancel.
const REFRACT_NORM2_TOLERANCE: f32 = 1e-5;

/// The refracted direction for an extreme η, without the cancellation of [`transmitted`]:
/// `t = d_t/η − cos_t n_i` with `d_t = d + cos_i n_i` the tangential part of `d`,
/// normalised; `−n_i` (straight in) if that is not finite or zero (the tangential part
/// is rounding noise beside a vanishing η).
fn transmitted_far(d: Vec3, n_i: Vec3, cos_i: f32, eta: f32, cos_t: f32) -> Vec3 {
    let t = (d + n_i * cos_i) / eta - n_i * cos_t;
    let len = t.length();
    if len.is_finite() && len > 0.0 {
        t / len
    } else {
        -n_i
    }
}

/// The refracted direction `t = d/η + (cos_i/η − cos_t) n_i` for Fresnel terms already
/// computed (`cos_i` clamped to [0, 1], `n_i` the normal on the incident side): what
/// [`refract`] returns, for a caller that has `cos_t` from [`fresnel_dielectric`].
pub(crate) fn transmitted(d: Vec3, n_i: Vec3, cos_i: f32, eta: f32, cos_t: f32) -> Vec3 {
    let inv_eta = 1.0 / eta;
    d * inv_eta + n_i * (cos_i * inv_eta - cos_t)
}

/// The Egan & Hilgeman fit of the diffuse Fresnel reflectance used by Jensen et al. 2001:
/// `F_dr(η) = −1.440/η² + 0.710/η + 0.668 + 0.0636 η`.
///
/// Edges: 0.0016 at η = 1 (the fit's offset, kept so results match the literature);
/// clamped to [0, [`F_DR_MAX`]] where the fit leaves its range (η below about 0.998 or
/// above about 3.9); an invalid `eta` (not finite or ≤ 0) is treated as 1.
#[must_use]
pub fn diffuse_reflectance_fit(eta: f32) -> f32 {
    let eta = if eta.is_finite() && eta > 0.0 {
        f64::from(eta)
    } else {
        1.0
    };
    let f_dr = -1.440 / (eta * eta) + 0.710 / eta + 0.668 + 0.0636 * eta;
    clamp_f_dr(f_dr)
}

fn clamp_f_dr(f_dr: f64) -> f32 {
    let f_dr = f_dr as f32;
    if f_dr > F_DR_MAX {
        F_DR_MAX
    } else if f_dr > 0.0 {
        f_dr
    } else {
        0.0
    }
}

/// The Fresnel terms in f64: (F_r, cos_t). `cos_i` in [0, 1], `eta` finite and > 0.
///
/// `cos_t² = 1 − sin²θt = ((η² − 1) + cos_i²)/η²` is formed without the cancellation of
/// `1 − sin²θt` near grazing; `cos_t² ≤ 0` is total internal reflection (also when η²
/// underflows). f64 keeps reciprocity F_r(η, cos_i) = F_r(1/η, cos_t) to f32 rounding.
fn fresnel_f64(eta: f64, cos_i: f64) -> (f64, f64) {
    let eta2 = eta * eta;
    let cos2_t = ((eta - 1.0) * (eta + 1.0) + cos_i * cos_i) / eta2;
    if !(cos2_t > 0.0) {
        return (1.0, 0.0);
    }
    let cos_t = libm::sqrt(if cos2_t < 1.0 { cos2_t } else { 1.0 });
    let r_s = (cos_i - eta * cos_t) / (cos_i + eta * cos_t);
    let r_p = (eta * cos_i - cos_t) / (eta * cos_i + cos_t);
    let reflectance = 0.5 * (r_s * r_s + r_p * r_p);
    (if reflectance < 1.0 { reflectance } else { 1.0 }, cos_t)
}

/// The composite Simpson rule of `f` over [lo, hi] on `panels` panels (even), in f64:
/// the kernel's one quadrature, for its hemispherical Fresnel integrals. `f` returns `N`
/// integrands at once, so that integrals of one abscissa share its Fresnel evaluation;
/// each component is summed exactly as a scalar rule would sum it.
pub(crate) fn simpson<const N: usize>(
    f: &dyn Fn(f64) -> [f64; N],
    lo: f64,
    hi: f64,
    panels: u32,
) -> [f64; N] {
    let h = (hi - lo) / f64::from(panels);
    let (first, last) = (f(lo), f(hi));
    let mut sum: [f64; N] = core::array::from_fn(|k| first[k] + last[k]);
    for i in 1..panels {
        let weight = if i % 2 == 1 { 4.0 } else { 2.0 };
        let value = f(lo + h * f64::from(i));
        for (s, v) in sum.iter_mut().zip(value) {
            *s += weight * v;
        }
    }
    sum.map(|s| s * h / 3.0)
}

/// Panels of the composite Simpson rule in [`diffuse_reflectance_exact`] (even).
const EXACT_F_DR_PANELS: u32 = 512;

/// The exact diffuse Fresnel reflectance `F_dr = 2 ∫₀¹ F_r(1/η, μ) μ dμ`: the fraction of
/// a uniform diffuse (cosine-weighted) flux inside the medium that the boundary reflects.
///
/// Computed in f64. For η > 1 the directions with μ² < 1 − 1/η² are totally reflected and
/// contribute exactly 1 − 1/η²; on the rest the integral is taken in the transmitted
/// cosine u (μ dμ = u du / η²), where the integrand is smooth; for η < 1 it is taken in μ.
/// Both by a composite Simpson rule of 512 panels (error below 1e-9). Edges: 0 at η = 1; → 1 as η → ∞; an invalid `eta`
/// is treated as 1. Clamped to [0, [`F_DR_MAX`]] like the fit.
#[must_use]
pub fn diffuse_reflectance_exact(eta: f32) -> f32 {
    if eta == 1.0 || !(eta.is_finite() && eta > 0.0) {
        return 0.0;
    }
    let eta = f64::from(eta);
    let inv_eta = 1.0 / eta;
    // Totally reflected cone (η > 1): 2 ∫₀^μc μ dμ = μc² = 1 − 1/η².
    let tir = if eta > 1.0 {
        1.0 - inv_eta * inv_eta
    } else {
        0.0
    };
    let simpson = |f: &dyn Fn(f64) -> f64, lo: f64, hi: f64| {
        let [integral] = simpson(&|x| [f(x)], lo, hi, EXACT_F_DR_PANELS);
        integral
    };
    let transmitted = if eta > 1.0 {
        // In u = cos θ_t outside, u in [0, 1]: μ² = 1 − (1 − u²)/η², μ dμ = u du / η²,
        // smooth across the critical angle (u = 0).
        simpson(
            &|u: f64| {
                let mu = libm::sqrt((1.0 - (1.0 - u * u) * inv_eta * inv_eta).max(0.0));
                fresnel_f64(inv_eta, mu).0 * u * inv_eta * inv_eta
            },
            0.0,
            1.0,
        )
    } else {
        // η < 1: no total reflection, the integrand F_r(1/η, μ) μ is smooth in μ.
        simpson(&|mu: f64| fresnel_f64(inv_eta, mu).0 * mu, 0.0, 1.0)
    };
    clamp_f_dr(tir + 2.0 * transmitted)
}

/// The boundary mismatch factor `A = (1 + F_dr)/(1 − F_dr)` of the dipole (Jensen et al.
/// 2001, eq. 6), ≥ 1 for F_dr in [0, 1). `f_dr` is clamped to [0, [`F_DR_MAX`]] (NaN → 0)
/// so that A stays finite.
#[must_use]
pub fn boundary_mismatch(f_dr: f32) -> f32 {
    let f_dr = if f_dr > F_DR_MAX {
        F_DR_MAX
    } else if f_dr > 0.0 {
        f_dr
    } else {
        0.0
    };
    ((1.0 + f64::from(f_dr)) / (1.0 - f64::from(f_dr))) as f32
}
