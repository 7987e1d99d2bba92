//! method §3: free flight.

#![allow(clippy::disallowed_methods)] // tests run on std; the libm rule binds the kernel

use sss_kernel::flight::{
    free_flight_pdf, invert_free_flight, sample_free_flight, sample_free_flight_bits, transmittance,
};
use sss_kernel::rng::{stream, unit_f32, unit_f32_from_bits};

#[test]
fn free_flight_is_finite_at_both_ends_of_xi() {
    assert_eq!(sample_free_flight(2.0, 0.0).to_bits(), 0.0_f32.to_bits());
    let largest = f32::from_bits(0x3f7f_ffff);
    let t = sample_free_flight(2.0, largest);
    assert!(
        (t - 24.0 * std::f32::consts::LN_2 / 2.0).abs() < 1e-5,
        "{t}"
    );
    for xi in [f32::NAN, -1.0, 1.0, 7.0] {
        assert!(sample_free_flight(1.0, xi).is_finite());
    }
    assert_eq!(sample_free_flight(0.0, 0.5), f32::MAX);
}

#[test]
fn free_flight_mean_is_the_mean_free_path() {
    let sigma_t = 2.5_f32;
    let mut rng = stream(7, 0);
    let n = 200_000;
    let (mut sum, mut sum2) = (0.0_f64, 0.0_f64);
    for _ in 0..n {
        let t = f64::from(sample_free_flight(sigma_t, unit_f32(&mut rng)));
        sum += t;
        sum2 += t * t;
    }
    let mean = sum / n as f64;
    let stderr = ((sum2 / n as f64 - mean * mean) / n as f64).sqrt();
    let expected = 1.0 / f64::from(sigma_t);
    assert!(
        (mean - expected).abs() < 4.0 * stderr,
        "{mean} vs {expected} ± {stderr}"
    );
}

#[test]
fn transmittance_pdf_and_inverse_agree() {
    let sigma_t = 1.7_f32;
    for xi in [0.0_f32, 1e-7, 0.1, 0.5, 0.9, 0.999_99] {
        let t = sample_free_flight(sigma_t, xi);
        let back = invert_free_flight(sigma_t, t);
        assert!(
            (back - xi).abs() <= 2e-6 * xi.max(1e-3),
            "{xi} -> {t} -> {back}"
        );
        let pdf = free_flight_pdf(sigma_t, t);
        assert!((pdf - sigma_t * transmittance(sigma_t, t)).abs() <= 1e-6);
    }
    assert_eq!(transmittance(1.0, 0.0), 1.0);
    assert_eq!(transmittance(1.0, f32::INFINITY), 0.0);
    assert_eq!(free_flight_pdf(1.0, -1.0), 0.0);
}

/// Both branches of the free flight: logf(1 − ξ) where 1 − ξ is exact (the 2⁻²⁴ grid of
/// unit_f32, and every ξ ≥ ½), log1pf(−ξ) elsewhere, which keeps the digits of a tiny
/// off-grid ξ. Against −ln(1 − ξ) in f64: within 3 half-ulps relative (libm's logf and
/// log1pf are < 1 ulp, then one exact negation and one rounded division by σt = 1).
#[test]
fn free_flight_is_accurate_on_and_off_the_grid() {
    let tol = 3.0 * f64::from(f32::EPSILON) / 2.0;
    let check = |xi: f32| {
        let t = f64::from(sample_free_flight(1.0, xi));
        let exact = -(-f64::from(xi)).ln_1p();
        if exact == 0.0 {
            assert_eq!(t, 0.0);
        } else {
            assert!(
                ((t - exact) / exact).abs() <= tol,
                "xi = {xi:e}: {t:e} vs {exact:e}"
            );
        }
    };
    let mut rng = stream(3, 0);
    (0..200_000).for_each(|_| check(unit_f32(&mut rng)));
    // Off the grid: 1 − ξ would round (to 1 for the smallest), so log1pf must be used.
    for xi in [1e-30_f32, 1e-10, 3e-8, 1.0e-7 + 1e-14, 0.1 + 1e-9, 0.3] {
        check(xi);
    }
    assert!(sample_free_flight(1.0, 1e-10) > 0.0);
    (1..64).for_each(|k| check(k as f32 / 64.0 + 1e-12));
}

/// The walks' form from raw bits is sample_free_flight of the unit float, bit for bit
/// (stride 3 over every 24-bit m, three σt, junk in the low 8 bits).
#[test]
fn free_flight_bits_is_free_flight_of_the_unit_float() {
    for sigma_t in [1.0_f32, 0.37, 1e3] {
        for m in (0_u32..1 << 24).step_by(3).chain([1, (1 << 24) - 1]) {
            let bits = (m << 8) | (m & 0xff);
            let a = sample_free_flight_bits(sigma_t, bits);
            let b = sample_free_flight(sigma_t, unit_f32_from_bits(bits));
            assert_eq!(a.to_bits(), b.to_bits(), "sigma_t {sigma_t}, m {m}");
        }
    }
    assert_eq!(sample_free_flight_bits(1.0, 0).to_bits(), 0.0_f32.to_bits());
    assert_eq!(sample_free_flight_bits(0.0, 5), f32::MAX);
    assert_eq!(sample_free_flight_bits(1e-38, u32::MAX), f32::MAX);
}
