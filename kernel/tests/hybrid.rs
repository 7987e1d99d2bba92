//! method §6: the switch rule, p_iso, w_iso, the two source placements and R_da.

#![allow(clippy::disallowed_methods)] // tests run on std; the libm rule binds the kernel

use sss_kernel::dipole::Dipole;
use sss_kernel::geometry::{HalfSpace, SurfacePoint};
use sss_kernel::hybrid::{
    isotropic_source_position, isotropic_weight, rda, IsotropicSource, SourcePlacement, SwitchRule,
    MIN_SOURCE_DEPTH,
};
use sss_kernel::{Medium, Vec3};

#[test]
fn entry_point_is_never_in_the_core() {
    // p0 is not in the core, so an in-core p1 alone does not switch.
    let mut rule = SwitchRule::new();
    assert!(!rule.event(true), "p1 in core after p0 must not switch");
    assert!(rule.event(true), "p1, p2 both in core switch at p2");
}

#[test]
fn core_core_switches_and_out_of_core_resets() {
    let mut rule = SwitchRule::new();
    let sequence = [false, true, false, true, true];
    let switches: Vec<bool> = sequence.iter().map(|&c| rule.event(c)).collect();
    assert_eq!(switches, [false, false, false, false, true]);
}

#[test]
fn a_boundary_between_two_core_events_prevents_the_switch() {
    let mut rule = SwitchRule::new();
    assert!(!rule.event(false));
    assert!(!rule.event(true)); // p_m in core
    rule.boundary(); // reflection between p_m and p_{m+1}
    assert!(!rule.event(true), "core/boundary/core must not switch");
    assert!(
        rule.event(true),
        "two core events after the boundary switch"
    );
}

#[test]
fn isotropic_source_is_one_transport_mfp_ahead_with_weight_times_reduced_albedo() {
    let medium = Medium::new(0.01, 0.99, 0.5, 1.3).unwrap();
    let p_m = Vec3::new(0.25, -0.5, -3.0);
    let s = Vec3::new(0.6, 0.0, -0.8);
    let p_iso = isotropic_source_position(p_m, s, medium.transport_mfp());
    assert_eq!(p_iso, p_m + s * medium.transport_mfp());
    assert!(((p_iso - p_m).length() - medium.transport_mfp()).abs() < 1e-6);
    let w = 0.37_f32;
    assert_eq!(
        isotropic_weight(w, medium.reduced_albedo()),
        w * medium.reduced_albedo()
    );
    // w_iso = w_in · α^m · α' when w already carries α^m (implicit absorption).
    let (w_in, m) = (1.0_f32, 5);
    let w_m = (0..m).fold(w_in, |w, _| w * medium.albedo());
    let expected =
        f64::from(w_in) * f64::from(medium.albedo()).powi(m) * f64::from(medium.reduced_albedo());
    assert!((f64::from(isotropic_weight(w_m, medium.reduced_albedo())) - expected).abs() < 1e-6);
}

#[test]
fn placements_centre_and_depth() {
    let medium = Medium::new(0.01, 0.99, 0.0, 1.0).unwrap();
    let entry = SurfacePoint {
        point: Vec3::ZERO,
        normal: Vec3::Z,
        distance: 0.0,
    };
    let p_iso = Vec3::new(3.0, 4.0, -2.0);
    let paper = IsotropicSource::place(
        SourcePlacement::Paper,
        &HalfSpace,
        &medium,
        p_iso,
        entry,
        0.5,
        3,
    );
    assert_eq!(paper.centre, Vec3::ZERO);
    assert!((paper.depth - (9.0_f32 + 16.0 + 4.0).sqrt()).abs() < 1e-6);
    let nearest = IsotropicSource::place(
        SourcePlacement::Nearest,
        &HalfSpace,
        &medium,
        p_iso,
        entry,
        0.5,
        3,
    );
    assert_eq!(nearest.centre, Vec3::new(3.0, 4.0, 0.0));
    assert_eq!(nearest.depth, 2.0);
    assert_eq!(nearest.normal, Vec3::Z);
    // A source on the surface is pushed down to the minimum depth.
    let shallow = IsotropicSource::place(
        SourcePlacement::Nearest,
        &HalfSpace,
        &medium,
        Vec3::new(1.0, 1.0, 0.0),
        entry,
        0.5,
        3,
    );
    assert!(shallow.depth >= MIN_SOURCE_DEPTH * medium.transport_mfp());
}

#[test]
fn corrected_dipole_at_one_transport_mfp_weighted_by_reduced_albedo_is_jensen() {
    for (a, s, g, eta) in [
        (0.01_f32, 0.99_f32, 0.0_f32, 1.0_f32),
        (0.001, 0.999, 0.9, 1.3),
    ] {
        let medium = Medium::new(a, s, g, eta).unwrap();
        let dipole = Dipole::new(&medium);
        for k in 0..50 {
            let r = k as f32 * 0.2;
            let via_rda = medium.reduced_albedo() * rda(&dipole, r, medium.transport_mfp());
            let rd = dipole.rd(r);
            assert!(
                (via_rda - rd).abs() <= 1e-6 * rd,
                "r {r}: {via_rda} vs {rd}"
            );
        }
    }
}
