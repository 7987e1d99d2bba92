//! The angular distribution with which the hybrid's uniform-diffuse light crosses the
//! surface (method §6.14): the paper's diffuse exit, or the exit of the diffusion
//! solution at the boundary.
//!
//! By reciprocity the same weight describes how light arriving from direction ω_i
//! reaches a deep isotropic source; the eye walk's hand-off multiplies each light's
//! irradiance by it ([`crate::walk::Irradiance`]).

use glam::Vec3;

use crate::dipole::DipolePair;
use crate::fresnel::{fresnel_dielectric, simpson, unit_cosine};
use crate::medium::Medium;

/// Which angular distribution the hand-off's light has where it crosses the surface.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum ExitModel {
    /// The paper's (and Jensen et al.'s): uniform diffuse inside, times F_t(η, μ) at the
    /// crossing, `W(μ) = F_t(η, μ)`.
    #[default]
    Diffuse,
    /// The P1 radiance of the source's own dipole at the surface point, φ + 3J·ω, carried
    /// across by F_t and normalised so that the flux that crosses is the dipole's
    /// exitance ([`ExitLobe`]).
    Diffusion,
}

impl ExitModel {
    /// The model's name as the command line spells it: `diffuse` or `diffusion`.
    #[must_use]
    pub const fn name(self) -> &'static str {
        match self {
            Self::Diffuse => "diffuse",
            Self::Diffusion => "diffusion",
        }
    }
}

/// Panels of the composite Simpson rule of the diffusion exit's moments (even).
const MOMENT_PANELS: u32 = 512;

/// The exit model of one medium (method §6.14): builds the [`ExitLobe`] of each surface
/// point the hand-off samples.
///
/// For `Diffusion` it holds the two Fresnel moments of the medium's boundary, in f64,
///
/// ```text
/// C₁ = 2 ∫₀¹ F_t(η, μ) μ dμ,        C₂ = 6 ∫₀¹ F_t(η, μ) u(μ) μ dμ
/// ```
///
/// with μ the outside cosine and u(μ) = sqrt(1 − (1 − μ²)/η²) the cosine inside of the
/// direction that refracts to it (C₁ = 1, C₂ = 2 at η = 1). Both by composite Simpson on
/// 512 panels, in μ for η ≥ 1 (smooth there) and in u for η < 1 (μ dμ = η² u du; light
/// crosses only above the critical cosine), computed once.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ExitWeight {
    model: ExitModel,
    eta: f32,
    /// 2A, the fluence-to-flux ratio φ/J of the dipole's boundary condition.
    plane_ratio: f64,
    /// D = ℓ'/3.
    diffusion_coefficient: f64,
    c1: f64,
    c2: f64,
}

impl ExitWeight {
    /// The exit model `model` in `medium` (its η, A and D).
    #[must_use]
    pub fn new(model: ExitModel, medium: &Medium) -> Self {
        let eta = medium.eta();
        let (c1, c2) = match model {
            ExitModel::Diffuse => (1.0, 0.0),
            ExitModel::Diffusion => moments(f64::from(eta)),
        };
        Self {
            model,
            eta,
            plane_ratio: 2.0 * f64::from(medium.boundary_a()),
            diffusion_coefficient: f64::from(medium.diffusion_coefficient()),
            c1,
            c2,
        }
    }

    /// The paper's diffuse exit in `medium`: W = F_t(η, μ) at every point.
    #[must_use]
    pub fn diffuse(medium: &Medium) -> Self {
        Self::new(ExitModel::Diffuse, medium)
    }

    /// The model.
    #[must_use]
    pub const fn model(&self) -> ExitModel {
        self.model
    }

    /// The lobe of the plane-wave limit at a surface point with outward unit `normal`:
    /// φ/J = 2A and no lateral flux (far from the source, or a source spread evenly under
    /// the surface). With η = 1, A = 1 its weight is (1 + 1.5μ)/2.
    #[must_use]
    pub fn plane_lobe(&self, normal: Vec3) -> ExitLobe {
        self.lobe_from(self.plane_ratio, normal, normal)
    }

    /// The lobe at surface point `point` (outward unit `normal`) of the dipole `pair`
    /// centred at `centre` with outward unit normal `centre_normal` (the plane of R_da).
    ///
    /// With r the distance from the centre to the point in that plane and d_r, d_v the
    /// distances to the real source (depth z_r) and the virtual one (height z_v),
    ///
    /// ```text
    /// 4π D φ = e^(−σtr d_r)/d_r − e^(−σtr d_v)/d_v                    (fluence)
    /// 4π J_n = z_r (1 + σtr d_r) e^(−σtr d_r)/d_r³ + z_v (1 + σtr d_v) e^(−σtr d_v)/d_v³   (= R_da)
    /// 4π J_r = r [(1 + σtr d_r) e^(−σtr d_r)/d_r³ − (1 + σtr d_v) e^(−σtr d_v)/d_v³]   (outward from c)
    /// ```
    ///
    /// taken as the ratios φ/J_n and J_r/J_n (the exponentials cancel; no underflow). A
    /// point where they are not finite and φ/J_n > 0 (a source on the surface at the point
    /// itself) gets the plane-wave lobe.
    #[must_use]
    pub fn lobe(
        &self,
        pair: &DipolePair,
        centre: Vec3,
        centre_normal: Vec3,
        point: Vec3,
        normal: Vec3,
    ) -> ExitLobe {
        if self.model == ExitModel::Diffuse {
            return self.lobe_from(1.0, normal, normal);
        }
        let offset = point - centre;
        let along = offset - centre_normal * offset.dot(centre_normal);
        let r = f64::from(along.length());
        let (sigma, z_r, z_v) = (pair.sigma_tr(), pair.z_r(), pair.z_v());
        let d_r = libm::sqrt(r * r + z_r * z_r);
        let d_v = libm::sqrt(r * r + z_v * z_v);
        // q = e^(−σtr (d_v − d_r)), with d_v − d_r = (z_v² − z_r²)/(d_v + d_r).
        let gap = (z_v - z_r) * (z_v + z_r) / (d_v + d_r);
        let q = libm::exp(-sigma * gap);
        let fluence =
            (gap + (-libm::expm1(-sigma * gap)) * d_r) / (d_r * d_v) / self.diffusion_coefficient;
        let near = (1.0 + sigma * d_r) / (d_r * d_r * d_r);
        let far = (1.0 + sigma * d_v) * q / (d_v * d_v * d_v);
        let normal_flux = z_r * near + z_v * far;
        let ratio = fluence / normal_flux;
        let lateral = r * (near - far) / normal_flux;
        if !(ratio > 0.0 && ratio.is_finite() && lateral.is_finite()) {
            return self.plane_lobe(normal);
        }
        let radial = if r > 0.0 {
            along / along.length()
        } else {
            Vec3::ZERO
        };
        let flux = centre_normal + radial * (lateral as f32);
        self.lobe_from(ratio, normal, flux)
    }

    fn lobe_from(&self, ratio: f64, normal: Vec3, flux: Vec3) -> ExitLobe {
        // The flux crossing the dipole's plane, ((φ/J_n) C₁ + C₂)·J_n/4: ĵ·n_c = 1. (Taken
        // on the dipole's plane rather than the point's own tangent plane, where ĵ·n can
        // vanish on a curved or folded surface and the weight would not be bounded.)
        let crossing = ratio * self.c1 + self.c2;
        ExitLobe {
            model: self.model,
            eta: self.eta,
            ratio: ratio as f32,
            normal,
            flux,
            inverse_crossing: if crossing > 0.0 && crossing.is_finite() {
                (1.0 / crossing) as f32
            } else {
                0.0
            },
        }
    }
}

/// The exit weight W at one surface point (method §6.14): the factor by which the
/// hand-off multiplies a light's irradiance there, from the direction toward the light.
///
/// For `Diffusion`, the P1 radiance inside, L(ω) ∝ φ + 3 J·ω, carried across the
/// boundary by F_t and normalised so that the flux crossing the surface is the
/// dipole's exitance:
///
/// ```text
/// W(ω) = F_t(η, μ) · (φ/J_n + 3 ĵ·ω_in) / ((φ/J_n) C₁ + C₂),    ĵ = J/J_n
/// ```
///
/// where μ = ω·n is the outside cosine at the point (normal n), ω_in = ω_t/η + u n the
/// inside direction that refracts to ω, and C₁, C₂ the moments of [`ExitWeight`]; where
/// the point's normal is the dipole's, 2∫W μ dμ over the hemisphere (averaged over
/// azimuth) is 1, and W ≤ F_t·(φ/J_n + 3|ĵ|)/C₂ everywhere. Where φ + 3J·ω_in < 0 (beyond
/// P1's range) the weight is 0. For `Diffuse`, W(ω) = F_t(η, μ).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ExitLobe {
    model: ExitModel,
    eta: f32,
    ratio: f32,
    normal: Vec3,
    flux: Vec3,
    inverse_crossing: f32,
}

impl ExitLobe {
    /// W toward the unit direction `toward` (from the surface point to the light),
    /// ≥ 0 and finite.
    ///
    /// Edges: 0 for a direction at or below the surface (μ ≤ 0, or NaN) and where no
    /// light refracts (η < 1 below the critical cosine).
    #[must_use]
    pub fn weight(&self, toward: Vec3) -> f32 {
        self.weight_at(toward.dot(self.normal), toward)
    }

    /// W at the outside cosine `cos_outside` in the plane of the lateral flux, for a host
    /// that knows only the cosine: the lateral term is left out (exact for the diffuse
    /// exit and the plane-wave lobe).
    #[must_use]
    pub fn weight_at_cosine(&self, cos_outside: f32) -> f32 {
        self.weight_at(cos_outside, self.normal * cos_outside)
    }

    fn weight_at(&self, mu: f32, toward: Vec3) -> f32 {
        if !(mu > 0.0) {
            return 0.0;
        }
        let terms = fresnel_dielectric(self.eta, mu);
        let transmittance = 1.0 - terms.reflectance;
        match self.model {
            ExitModel::Diffuse => transmittance,
            ExitModel::Diffusion => {
                let mu = unit_cosine(mu);
                let tangential = toward - self.normal * mu;
                let inside = tangential / self.eta + self.normal * terms.cos_t;
                let shape = self.ratio + 3.0 * self.flux.dot(inside);
                if !(shape > 0.0) || !(transmittance > 0.0) {
                    return 0.0;
                }
                let w = transmittance * shape * self.inverse_crossing;
                if w.is_finite() {
                    w
                } else {
                    0.0
                }
            }
        }
    }
}

/// (C₁, C₂) of [`ExitWeight`] for relative index `eta`, in f64.
fn moments(eta: f64) -> (f64, f64) {
    let transmittance = |mu: f64| {
        let terms = fresnel_dielectric(eta as f32, mu as f32);
        (f64::from(1.0 - terms.reflectance), f64::from(terms.cos_t))
    };
    let [first, second] = if eta >= 1.0 {
        simpson(
            &|mu: f64| {
                let (t, u) = transmittance(mu);
                [t * mu, t * u * mu]
            },
            0.0,
            1.0,
            MOMENT_PANELS,
        )
    } else {
        // μ² = 1 − η²(1 − u²), μ dμ = η² u du: every inside direction crosses.
        let eta2 = eta * eta;
        simpson(
            &|u: f64| {
                let mu = libm::sqrt((1.0 - eta2 * (1.0 - u * u)).clamp(0.0, 1.0));
                let (t, _) = transmittance(mu);
                [t * eta2 * u, t * eta2 * u * u]
            },
            0.0,
            1.0,
            MOMENT_PANELS,
        )
    };
    (2.0 * first, 6.0 * second)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dipole::Dipole;

    fn medium(eta: f32) -> Medium {
        Medium::new(0.01, 1.0, 0.0, eta)
            .unwrap()
            .with_diffuse_fresnel(crate::DiffuseFresnel::Exact)
            .unwrap()
    }

    /// 2 ∫₀¹ ⟨W⟩_azimuth μ dμ by the midpoint rule (normal +z).
    fn flux(lobe: &ExitLobe) -> f64 {
        let (n, m) = (4000, 64);
        let mut total = 0.0;
        for i in 0..n {
            let mu = (f64::from(i) + 0.5) / f64::from(n);
            let sin = libm::sqrt(1.0 - mu * mu);
            for j in 0..m {
                let phi = core::f64::consts::TAU * (f64::from(j) + 0.5) / f64::from(m);
                let toward = Vec3::new(
                    (sin * libm::cos(phi)) as f32,
                    (sin * libm::sin(phi)) as f32,
                    mu as f32,
                );
                total += 2.0 * f64::from(lobe.weight(toward)) * mu / f64::from(n * m);
            }
        }
        total
    }

    #[test]
    fn the_plane_lobe_carries_unit_flux_at_every_index() {
        for eta in [0.6, 0.9, 1.0, 1.1, 1.3, 1.5, 2.5] {
            let exit = ExitWeight::new(ExitModel::Diffusion, &medium(eta));
            let total = flux(&exit.plane_lobe(Vec3::Z));
            assert!((total - 1.0).abs() < 1e-4, "η = {eta}: {total}");
        }
    }

    #[test]
    fn a_lobe_with_lateral_flux_carries_unit_flux() {
        for eta in [1.0, 1.3] {
            let m = medium(eta);
            let exit = ExitWeight::new(ExitModel::Diffusion, &m);
            let pair = Dipole::new(&m).corrected(1.5);
            for r in [0.0_f32, 0.5, 2.0, 8.0] {
                let lobe = exit.lobe(&pair, Vec3::ZERO, Vec3::Z, Vec3::new(r, 0.0, 0.0), Vec3::Z);
                let total = flux(&lobe);
                assert!((total - 1.0).abs() < 1e-3, "η = {eta}, r = {r}: {total}");
            }
        }
    }

    #[test]
    fn light_from_beyond_the_point_weighs_more_than_light_from_the_centre_side() {
        let m = medium(1.0);
        let exit = ExitWeight::new(ExitModel::Diffusion, &m);
        let pair = Dipole::new(&m).corrected(1.0);
        let lobe = exit.lobe(
            &pair,
            Vec3::ZERO,
            Vec3::Z,
            Vec3::new(2.0, 0.0, 0.0),
            Vec3::Z,
        );
        let s = core::f32::consts::FRAC_1_SQRT_2;
        let beyond = lobe.weight(Vec3::new(s, 0.0, s));
        let back = lobe.weight(Vec3::new(-s, 0.0, s));
        assert!(beyond > 1.1 * back, "{beyond} vs {back}");
    }

    #[test]
    fn far_from_the_source_the_lobe_tends_to_the_plane_lobe() {
        let m = medium(1.3);
        let exit = ExitWeight::new(ExitModel::Diffusion, &m);
        let pair = Dipole::new(&m).corrected(1.0);
        let far = exit.lobe(
            &pair,
            Vec3::ZERO,
            Vec3::Z,
            Vec3::new(400.0, 0.0, 0.0),
            Vec3::Z,
        );
        let plane = exit.plane_lobe(Vec3::Z);
        for mu in [0.2_f32, 0.6, 1.0] {
            let toward = Vec3::new(libm::sqrtf(1.0 - mu * mu), 0.0, mu);
            let (a, b) = (far.weight(toward), plane.weight(toward));
            // The lateral term tends to σtr·2AD, not to 0: a few per cent at this albedo.
            assert!((a - b).abs() < 0.1 * b, "μ = {mu}: {a} vs {b}");
            assert!((far.weight_at_cosine(mu) - b).abs() < 1e-3 * b, "μ = {mu}");
        }
    }

    #[test]
    fn the_diffuse_exit_carries_one_minus_the_outside_diffuse_reflectance() {
        // 2 ∫ F_t(η, μ) μ dμ = 1 − F_dr seen from outside = η²·(1 − F_dr(η)), the
        // balance of radiance L inside and L/η² outside.
        for eta in [1.0_f32, 1.3, 1.5] {
            let lobe = ExitWeight::diffuse(&medium(eta)).plane_lobe(Vec3::Z);
            let f_dr = f64::from(crate::fresnel::diffuse_reflectance_exact(eta));
            let expected = (1.0 - f_dr) * f64::from(eta * eta);
            assert!((flux(&lobe) - expected).abs() < 1e-4, "η = {eta}");
        }
    }

    #[test]
    fn index_matched_plane_lobe_is_the_p1_radiance() {
        let lobe = ExitWeight::new(ExitModel::Diffusion, &medium(1.0)).plane_lobe(Vec3::Z);
        for mu in [0.0_f32, 0.25, 0.5, 1.0] {
            let expected = if mu > 0.0 {
                (1.0 + 1.5 * mu) / 2.0
            } else {
                0.0
            };
            assert!(
                (lobe.weight_at_cosine(mu) - expected).abs() < 1e-6,
                "μ = {mu}"
            );
        }
    }

    #[test]
    fn edges_are_zero() {
        let lobe = ExitWeight::new(ExitModel::Diffusion, &medium(1.3)).plane_lobe(Vec3::Z);
        assert_eq!(lobe.weight_at_cosine(f32::NAN), 0.0);
        assert_eq!(lobe.weight(Vec3::NEG_Z), 0.0);
        assert_eq!(lobe.weight(Vec3::X), 0.0);
        let below = ExitWeight::new(ExitModel::Diffusion, &medium(0.7)).plane_lobe(Vec3::Z);
        assert_eq!(below.weight_at_cosine(0.5), 0.0); // below the critical cosine √(1 − η²) ≈ 0.714
        assert!(below.weight_at_cosine(0.9) > 0.0);
        // A source on the surface at the point itself: the plane-wave lobe, finite.
        let m = medium(1.0);
        let exit = ExitWeight::new(ExitModel::Diffusion, &m);
        let pair = DipolePair::new(0.2, 0.0, 0.0);
        let lobe = exit.lobe(&pair, Vec3::ZERO, Vec3::Z, Vec3::ZERO, Vec3::Z);
        assert_eq!(lobe, exit.plane_lobe(Vec3::Z));
    }
}
