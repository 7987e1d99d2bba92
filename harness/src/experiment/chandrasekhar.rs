//! The exact total diffuse reflectance of an index-matched, isotropically scattering
//! half-space under normal incidence, 1 − H(1)·√(1 − α) (Chandrasekhar, *Radiative
//! Transfer*, 1960): the analytic reference of pure Monte Carlo on E1.

use sss_kernel::Medium;

/// Chandrasekhar's H-function for isotropic scattering with single-scattering albedo
/// `albedo` in [0, 1), from his closed form
/// ln H(μ) = −(μ/π) ∫₀^{π/2} ln(1 − α θ cot θ) / (cos²θ + μ² sin²θ) dθ by composite
/// Simpson (20,000 intervals, f64), checked against an iteration of the H-equation
/// H(μ) = 1 + (α/2) μ H(μ) ∫₀¹ H(μ')/(μ + μ') dμ' to 1e-6: H(1) = 1.25126, 1.85010, 2.47279
/// for α = 0.5, 0.9, 0.99. Independent of the kernel: the reference that pure MC's total
/// reflectance is tested against (`harness/tests/reflectance.rs`, `sss bench`).
#[must_use]
pub fn chandrasekhar_h(albedo: f64, mu: f64) -> f64 {
    let n = 20_000; // even
    let h = std::f64::consts::FRAC_PI_2 / f64::from(n);
    let integrand = |t: f64| {
        let t_cot_t = if t == 0.0 { 1.0 } else { t / t.tan() };
        (1.0 - albedo * t_cot_t).ln() / (t.cos().powi(2) + mu * mu * t.sin().powi(2))
    };
    let mut sum = integrand(0.0) + integrand(std::f64::consts::FRAC_PI_2);
    for i in 1..n {
        let weight = if i % 2 == 1 { 4.0 } else { 2.0 };
        sum += weight * integrand(f64::from(i) * h);
    }
    (-(mu / std::f64::consts::PI) * sum * h / 3.0).exp()
}

/// 1 − H(1)·√(1 − α): the exact total diffuse reflectance, under normal incidence, of an
/// index-matched, isotropically scattering half-space of single-scattering albedo `albedo`
/// in [0, 1).
#[must_use]
pub fn half_space_reflectance(albedo: f64) -> f64 {
    1.0 - chandrasekhar_h(albedo, 1.0) * (1.0 - albedo).sqrt()
}

/// [`half_space_reflectance`] of `medium` if it is index-matched (η = 1) and isotropically
/// scattering (g = 0); `None` for other media (no closed form). α is taken from the
/// medium's f32 coefficients.
#[must_use]
pub fn exact_reflectance(medium: &Medium) -> Option<f64> {
    if medium.g() != 0.0 || medium.eta() != 1.0 {
        return None;
    }
    let (s, a) = (f64::from(medium.sigma_s()), f64::from(medium.sigma_a()));
    let albedo = s / (s + a);
    (albedo < 1.0).then(|| half_space_reflectance(albedo))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::experiment::events::ratio_medium;

    #[test]
    fn h_function_matches_its_tabulated_values() {
        assert!((chandrasekhar_h(0.5, 1.0) - 1.25126).abs() < 1e-5);
        assert!((chandrasekhar_h(0.9, 1.0) - 1.85010).abs() < 1e-5);
        assert!((chandrasekhar_h(0.99, 1.0) - 2.47279).abs() < 1e-5);
    }

    #[test]
    fn exact_only_for_isotropic_index_matched_media() {
        let m = ratio_medium(100.0, 0.0, 1.0).unwrap();
        let r = exact_reflectance(&m).unwrap();
        assert!(r > 0.7 && r < 0.8, "{r}");
        assert!(exact_reflectance(&ratio_medium(100.0, 0.5, 1.0).unwrap()).is_none());
        assert!(exact_reflectance(&ratio_medium(100.0, 0.0, 1.3).unwrap()).is_none());
    }
}
