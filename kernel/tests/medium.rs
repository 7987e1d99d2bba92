//! method §1: validation and derived quantities of a medium.

#![allow(clippy::disallowed_methods)] // tests run on std; the libm rule binds the kernel

use sss_kernel::{DiffuseFresnel, Medium, MediumError, MediumParameter};

#[test]
fn derived_quantities_follow_the_spec() {
    let m = Medium::new(0.01, 0.99, 0.5, 1.3).unwrap();
    let (a, s, g) = (0.01_f64, 0.99_f64, 0.5_f64);
    let close = |x: f32, y: f64| (f64::from(x) - y).abs() <= 1e-6 * y.abs().max(1.0);
    assert!(close(m.sigma_t(), a + s));
    assert!(close(m.albedo(), s / (a + s)));
    let sp = s * (1.0 - g);
    let tp = a + sp;
    assert!(close(m.reduced_sigma_s(), sp));
    assert!(close(m.reduced_sigma_t(), tp));
    assert!(close(m.reduced_albedo(), sp / tp));
    assert!(close(m.mean_free_path(), 1.0 / (a + s)));
    assert!(close(m.transport_mfp(), 1.0 / tp));
    assert!(close(m.diffusion_coefficient(), 1.0 / (3.0 * tp)));
    assert!(close(m.sigma_tr(), (3.0 * a * tp).sqrt()));
    let f_dr = f64::from(m.diffuse_fresnel_reflectance());
    assert!(close(m.boundary_a(), (1.0 + f_dr) / (1.0 - f_dr)));
    assert!(close(m.core_depth(), 1.0 / tp));
    let deeper = m.with_core_depth_factor(2.0).unwrap();
    assert!(close(deeper.core_depth(), 2.0 / tp));
    let exact = m.with_diffuse_fresnel(DiffuseFresnel::Exact).unwrap();
    assert_ne!(
        exact.diffuse_fresnel_reflectance(),
        m.diffuse_fresnel_reflectance()
    );
}

#[test]
fn bad_parameters_are_named_with_their_values() {
    let cases: [(f32, f32, f32, f32, MediumParameter); 9] = [
        (-0.1, 1.0, 0.0, 1.0, MediumParameter::SigmaA),
        (f32::NAN, 1.0, 0.0, 1.0, MediumParameter::SigmaA),
        (0.1, f32::INFINITY, 0.0, 1.0, MediumParameter::SigmaS),
        (0.1, -1.0, 0.0, 1.0, MediumParameter::SigmaS),
        (0.1, 1.0, 1.0, 1.0, MediumParameter::G),
        (0.1, 1.0, -1.0, 1.0, MediumParameter::G),
        (0.1, 1.0, f32::NAN, 1.0, MediumParameter::G),
        (0.1, 1.0, 0.0, 0.0, MediumParameter::Eta),
        (0.1, 1.0, 0.0, -1.3, MediumParameter::Eta),
    ];
    for (a, s, g, eta, parameter) in cases {
        let err = Medium::new(a, s, g, eta).unwrap_err();
        match err {
            MediumError::Invalid { parameter: p, .. } => assert_eq!(p, parameter),
            other => panic!("expected Invalid, got {other:?}"),
        }
        let line = err.to_string();
        assert!(line.contains(parameter.name()), "{line}");
        assert!(!line.contains('\n'));
    }
    assert_eq!(
        Medium::new(0.1, 1.0, 1.0, 1.0).unwrap_err().to_string(),
        "invalid g = 1: expected a finite number with -1 < g < 1"
    );
    assert_eq!(
        Medium::new(0.0, 0.0, 0.0, 1.0).unwrap_err(),
        MediumError::ZeroExtinction
    );
    assert_eq!(
        Medium::new(3e38, 3e38, 0.0, 1.0).unwrap_err(),
        MediumError::Overflow
    );
    assert!(Medium::new(0.1, 1.0, 0.0, 1.0)
        .unwrap()
        .with_core_depth_factor(0.0)
        .is_err());
}

#[test]
fn edge_media_are_accepted_and_finite() {
    for (a, s, g, eta) in [
        (0.0_f32, 1.0_f32, 0.0_f32, 1.0_f32), // no absorption: sigma_tr = 0
        (1.0, 0.0, 0.0, 1.0),                 // no scattering: alpha' = 0
        (1e-30, 1e30, 0.999_999, 1.0),
        (1.0, 1.0, -0.999_999, 1e-3),
        (-0.0, 1.0, -0.0, 100.0),
    ] {
        let m = Medium::new(a, s, g, eta).unwrap();
        for x in [
            m.sigma_t(),
            m.albedo(),
            m.reduced_albedo(),
            m.transport_mfp(),
            m.sigma_tr(),
            m.boundary_a(),
            m.core_depth(),
        ] {
            assert!(x.is_finite() && x >= 0.0, "{m:?}");
        }
        assert_eq!(m.sigma_a().to_bits(), (a + 0.0).to_bits());
    }
}
