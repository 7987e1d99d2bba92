//! method §4: Fresnel reflectance, refraction, F_dr and A.

#![allow(clippy::disallowed_methods)] // tests run on std; the libm rule binds the kernel

use sss_kernel::fresnel::{
    boundary_mismatch, diffuse_reflectance_exact, diffuse_reflectance_fit, fresnel_dielectric,
    fresnel_reflectance, fresnel_transmittance, reflect, refract,
};
use sss_kernel::Vec3;

#[test]
fn normal_incidence_is_the_squared_index_contrast() {
    for eta in [1.1_f32, 1.3, 1.5, 2.0, 0.75, 1.0 / 1.3] {
        let expected = ((eta - 1.0) / (eta + 1.0)).powi(2);
        let got = fresnel_reflectance(eta, 1.0);
        assert!(
            (got - expected).abs() <= 1e-6,
            "eta {eta}: {got} vs {expected}"
        );
    }
}

#[test]
fn total_internal_reflection_beyond_the_critical_angle() {
    let eta_leaving = 1.0 / 1.3_f32;
    // critical cos: sin_c = eta_leaving, cos_c = sqrt(1 - eta^2)
    let cos_c = (1.0 - eta_leaving * eta_leaving).sqrt();
    for cos_i in [0.0, 0.1, 0.3, cos_c * 0.999] {
        let terms = fresnel_dielectric(eta_leaving, cos_i);
        assert_eq!(terms.reflectance, 1.0, "cos_i {cos_i}");
        assert_eq!(terms.cos_t, 0.0);
        assert!(refract(
            Vec3::new((1.0 - cos_i * cos_i).sqrt(), 0.0, cos_i),
            Vec3::Z,
            eta_leaving
        )
        .is_none());
    }
    // Just inside the critical cone the ray transmits.
    assert!(fresnel_reflectance(eta_leaving, cos_c * 1.01) < 1.0);
}

#[test]
fn index_matched_boundary_reflects_nothing() {
    for cos_i in [0.0_f32, 1e-6, 0.2, 0.7, 1.0] {
        assert_eq!(fresnel_reflectance(1.0, cos_i), 0.0);
        assert_eq!(fresnel_transmittance(1.0, cos_i), 1.0);
    }
}

#[test]
fn reflectance_is_reciprocal() {
    for eta in [1.3_f32, 1.5, 2.4] {
        for k in 0..50 {
            let cos_i = 0.01 + 0.99 * k as f32 / 49.0;
            let terms = fresnel_dielectric(eta, cos_i);
            let back = fresnel_dielectric(1.0 / eta, terms.cos_t);
            // Rounding cos_t to f32 (2 ulp, 1.2e-7 relative) moves the cosine recovered
            // on the way back by δ = η² cos_t² / cos_i × 1.2e-7 (4e-6 at grazing); the
            // budget is the change of F_r over ±δ plus 1e-6.
            let delta = eta * eta * terms.cos_t * terms.cos_t / cos_i * 1.2e-7;
            let slope = (fresnel_reflectance(eta, cos_i + delta)
                - fresnel_reflectance(eta, cos_i - delta))
            .abs();
            let budget = slope + 1e-6;
            assert!(
                (terms.reflectance - back.reflectance).abs() <= budget,
                "eta {eta} cos_i {cos_i}: {} vs {}",
                terms.reflectance,
                back.reflectance
            );
            assert!((back.cos_t - cos_i).abs() <= 2.0 * delta + 1e-7);
        }
    }
}

#[test]
fn reflectance_stays_in_unit_interval_and_is_finite_for_garbage() {
    for eta in [
        1e-30_f32,
        0.01,
        0.5,
        1.0,
        1.3,
        100.0,
        1e30,
        f32::NAN,
        -1.0,
        f32::INFINITY,
    ] {
        for cos_i in [f32::NAN, -1.0, 0.0, 1e-30, 0.5, 1.0, 2.0, f32::INFINITY] {
            let terms = fresnel_dielectric(eta, cos_i);
            assert!(
                (0.0..=1.0).contains(&terms.reflectance),
                "eta {eta} cos {cos_i}: {terms:?}"
            );
            assert!((0.0..=1.0).contains(&terms.cos_t));
        }
    }
}

#[test]
fn refraction_obeys_snell_and_stays_unit() {
    for eta in [1.3_f32, 1.0 / 1.3, 1.5] {
        for k in 1..40 {
            let cos_i = k as f32 / 40.0;
            let sin_i = (1.0 - cos_i * cos_i).sqrt();
            let d = Vec3::new(sin_i, 0.0, -cos_i); // travelling down onto a +z normal
            let Some(t) = refract(d, Vec3::Z, eta) else {
                assert!(sin_i / eta >= 1.0 - 1e-6, "unexpected TIR");
                continue;
            };
            assert!((t.length() - 1.0).abs() <= 1e-6);
            assert!(t.z < 0.0, "refracted ray keeps going down");
            // Snell: sin_i = eta sin_t
            assert!((sin_i - eta * t.x).abs() <= 2e-6);
            // Either orientation of the normal gives the same ray.
            let t2 = refract(d, -Vec3::Z, eta).unwrap();
            assert!((t - t2).length() <= 1e-7);
        }
    }
    let d = Vec3::new(0.6, 0.0, -0.8);
    assert_eq!(refract(d, Vec3::Z, 1.0), Some(d));
    assert_eq!(reflect(d, Vec3::Z), Vec3::new(0.6, 0.0, 0.8));
}

#[test]
fn diffuse_fresnel_fit_matches_its_polynomial_and_literature() {
    // F_dr(1) = -1.44 + 0.71 + 0.668 + 0.0636 = 0.0016 (method §4).
    assert!((diffuse_reflectance_fit(1.0) - 0.0016).abs() < 1e-6);
    let eta = 1.3_f64;
    let poly = -1.440 / (eta * eta) + 0.710 / eta + 0.668 + 0.0636 * eta;
    assert!((f64::from(diffuse_reflectance_fit(1.3)) - poly).abs() < 1e-7);
    // Clamped outside the fit's range.
    assert_eq!(diffuse_reflectance_fit(0.5), 0.0);
    assert_eq!(diffuse_reflectance_fit(10.0), sss_kernel::fresnel::F_DR_MAX);
}

/// An independent estimate of 2∫F_r(1/η, μ)μ dμ by a plain midpoint rule in μ with many
/// points (slow, but it does not share the substitution of the kernel's quadrature).
fn f_dr_midpoint(eta: f32) -> f64 {
    let n = 400_000;
    let mut sum = 0.0;
    for i in 0..n {
        let mu = (i as f64 + 0.5) / n as f64;
        sum += f64::from(fresnel_reflectance(1.0 / eta, mu as f32)) * mu;
    }
    2.0 * sum / n as f64
}

#[test]
fn exact_diffuse_fresnel_matches_an_independent_quadrature() {
    assert_eq!(diffuse_reflectance_exact(1.0), 0.0);
    for eta in [1.1_f32, 1.3, 1.5, 2.0, 0.8] {
        let exact = f64::from(diffuse_reflectance_exact(eta));
        let reference = f_dr_midpoint(eta);
        assert!(
            (exact - reference).abs() < 2e-5,
            "eta {eta}: {exact} vs {reference}"
        );
    }
    // The fit is within about 0.01 of the exact value over its range.
    for eta in [1.2_f32, 1.3, 1.4, 1.5] {
        assert!((diffuse_reflectance_fit(eta) - diffuse_reflectance_exact(eta)).abs() < 0.015);
    }
}

#[test]
fn boundary_factor_is_one_plus_over_one_minus() {
    assert_eq!(boundary_mismatch(0.0), 1.0);
    let f = 0.44_f32;
    assert!((boundary_mismatch(f) - (1.0 + f) / (1.0 - f)).abs() < 1e-6);
    assert!(boundary_mismatch(f32::NAN).is_finite());
    assert!(boundary_mismatch(1.0).is_finite());
}
