//! The `medium_new` body: raw garbage into the validating constructor.

use arbitrary::{Arbitrary, Unstructured};
use sss_kernel::dipole::Dipole;
use sss_kernel::fresnel::F_DR_MAX;
use sss_kernel::{DiffuseFresnel, Medium, MediumError, MediumParameter};

use super::{finite_nonneg, in_unit, raw_f32};

/// `Medium::new` and the `with_` builders on raw bit patterns: never a panic; an `Err`
/// names the first invalid parameter with its value; an `Ok` medium has finite derived
/// quantities in their documented ranges, and so does its dipole.
pub fn medium_new(data: &[u8]) {
    let mut u = Unstructured::new(data);
    let (Ok(a), Ok(s), Ok(g), Ok(eta), Ok(k), Ok(exact)) = (
        raw_f32(&mut u),
        raw_f32(&mut u),
        raw_f32(&mut u),
        raw_f32(&mut u),
        raw_f32(&mut u),
        bool::arbitrary(&mut u),
    ) else {
        return;
    };
    let result = Medium::new(a, s, g, eta);
    let _ = result.map_err(|e| e.to_string());
    // What the contract says the verdict is.
    let ok_a = a.is_finite() && a >= 0.0;
    let ok_s = s.is_finite() && s >= 0.0;
    let ok_g = g.is_finite() && g > -1.0 && g < 1.0;
    let ok_eta = eta.is_finite() && eta > 0.0;
    let expected_invalid = [
        (ok_a, MediumParameter::SigmaA, a),
        (ok_s, MediumParameter::SigmaS, s),
        (ok_g, MediumParameter::G, g),
        (ok_eta, MediumParameter::Eta, eta),
    ]
    .into_iter()
    .find(|(ok, _, _)| !ok);
    let medium = match (result, expected_invalid) {
        (Err(MediumError::Invalid { parameter, value }), Some((_, p, v))) => {
            assert_eq!(parameter, p, "({a}, {s}, {g}, {eta})");
            assert!(
                value.to_bits() == v.to_bits() || (value.is_nan() && v.is_nan()),
                "{parameter:?}: value {value} for input {v}"
            );
            return;
        }
        (Err(MediumError::ZeroExtinction), None) => {
            assert!(a == 0.0 && s == 0.0, "ZeroExtinction for ({a}, {s})");
            return;
        }
        (Err(MediumError::Overflow), None) => return,
        (Ok(m), None) => m,
        (other, expected) => {
            panic!("Medium::new({a:e}, {s:e}, {g:e}, {eta:e}) = {other:?}, expected {expected:?}")
        }
    };
    check_medium(&medium);
    let medium = if exact {
        let m = medium
            .with_diffuse_fresnel(DiffuseFresnel::Exact)
            .expect("a valid medium with exact F_dr");
        check_medium(&m);
        m
    } else {
        medium
    };
    // Accepted iff k is finite and > 0 and the core depth k·ℓ' is a finite, normal f32.
    let depth = k * medium.transport_mfp();
    let valid = k.is_finite() && k > 0.0 && depth.is_finite() && depth >= f32::MIN_POSITIVE;
    match medium.with_core_depth_factor(k) {
        Ok(m) => {
            assert!(valid, "core depth factor {k} accepted (depth {depth:e})");
            check_medium(&m);
            let depth = m.core_depth();
            assert!(depth.is_finite() && depth > 0.0, "core depth {depth}");
        }
        Err(MediumError::Invalid { parameter, .. }) => {
            assert_eq!(parameter, MediumParameter::CoreDepthFactor);
            assert!(!valid, "core depth factor {k} rejected (depth {depth:e})");
        }
        Err(e) => panic!("with_core_depth_factor({k}): {e:?}"),
    }
}

/// The documented ranges of a valid medium's derived quantities.
fn check_medium(m: &Medium) {
    let (sa, ss) = (f64::from(m.sigma_a()), f64::from(m.sigma_s()));
    finite_nonneg("sigma_a", sa);
    finite_nonneg("sigma_s", ss);
    assert!(m.sigma_t() > 0.0 && m.sigma_t().is_finite(), "{m:?}");
    in_unit("albedo", f64::from(m.albedo()));
    in_unit("reduced albedo", f64::from(m.reduced_albedo()));
    let (rs, rt) = (m.reduced_sigma_s(), m.reduced_sigma_t());
    assert!(rs >= 0.0 && rt > 0.0, "{m:?}");
    assert!(
        rs.is_finite() && rt.is_finite(),
        "sigma_s' = {rs:e}, sigma_t' = {rt:e} for {m:?}"
    );
    for (what, x) in [
        ("transport mfp", m.transport_mfp()),
        ("mean free path", m.mean_free_path()),
        ("diffusion coefficient", m.diffusion_coefficient()),
    ] {
        // ℓ and D are computed from the f32 σt and ℓ'; they may round to 0 only if those
        // are near the f32 limits, which Medium::new rejects as Overflow.
        assert!(x.is_finite() && x > 0.0, "{what} = {x}: {m:?}");
    }
    finite_nonneg("sigma_tr", f64::from(m.sigma_tr()));
    let f_dr = m.diffuse_fresnel_reflectance();
    assert!((0.0..=F_DR_MAX).contains(&f_dr), "F_dr = {f_dr}");
    let a = m.boundary_a();
    assert!(a.is_finite() && (1.0..2000.0).contains(&a), "A = {a}");
    let dipole = Dipole::new(m);
    for r in [0.0, m.transport_mfp(), 10.0 * m.transport_mfp(), f32::MAX] {
        finite_nonneg("R_d", f64::from(dipole.rd(r)));
    }
    let total = dipole.rd_total();
    in_unit("R_d total", total);
    finite_nonneg("4AD", dipole.four_a_d());
}
