//! The bugs the fuzz targets `fuzz/fuzz_targets/capi_*.rs` found, one named test each
//! (their inputs are in `fuzz/regressions/capi_*/`, replayed by `sss-fuzz-bodies`).

use sss_capi::*;

fn ledger() -> SssLedger {
    SssLedger {
        incident: 1.0,
        exited: 0.25,
        absorbed: 0.5,
        dipole: 0.125,
        truncated: 0.0,
        roulette: 0.125,
    }
}

/// `sss_ledger_imbalance` answered `SSS_OK` with a NaN (or an infinity) for a ledger with
/// a NaN or infinite field; such a ledger is outside the domain (target `capi_misc`).
#[test]
fn ledger_imbalance_refuses_non_finite_fields() {
    let mut out = 7.0_f64;
    // SAFETY: live locals.
    assert_eq!(unsafe { sss_ledger_imbalance(&ledger(), &mut out) }, SSS_OK);
    assert_eq!(out, 0.0);
    for field in 0..6 {
        for (value, status) in [
            (f64::NAN, SSS_ERR_NAN),
            (f64::INFINITY, SSS_ERR_DOMAIN),
            (f64::NEG_INFINITY, SSS_ERR_DOMAIN),
        ] {
            let mut l = ledger();
            let slot = match field {
                0 => &mut l.incident,
                1 => &mut l.exited,
                2 => &mut l.absorbed,
                3 => &mut l.dipole,
                4 => &mut l.truncated,
                _ => &mut l.roulette,
            };
            *slot = value;
            let mut out = 7.0_f64;
            // SAFETY: live locals.
            let s = unsafe { sss_ledger_imbalance(&l, &mut out) };
            assert_eq!(s, status, "field {field} = {value}");
            assert_eq!(out, 7.0, "written on error");
        }
    }
}

/// `sss_eye_radiance` answered `SSS_OK` with a NaN for a summary whose `directional` or
/// `diffuse` is NaN (target `capi_misc`).
#[test]
fn eye_radiance_refuses_non_finite_parts() {
    let good = SssEyeSummary {
        directional: 0.5,
        diffuse: 0.25,
        ..SssEyeSummary::default()
    };
    let mut out = 7.0_f64;
    // SAFETY: live locals.
    assert_eq!(unsafe { sss_eye_radiance(&good, 1.0, &mut out) }, SSS_OK);
    assert_eq!(out, 0.75);
    for (value, status) in [
        (f64::NAN, SSS_ERR_NAN),
        (f64::INFINITY, SSS_ERR_DOMAIN),
        (f64::NEG_INFINITY, SSS_ERR_DOMAIN),
    ] {
        for which in 0..2 {
            let mut s = good;
            if which == 0 {
                s.directional = value;
            } else {
                s.diffuse = value;
            }
            let mut out = 7.0_f64;
            // SAFETY: live locals.
            assert_eq!(unsafe { sss_eye_radiance(&s, 1.3, &mut out) }, status);
            assert_eq!(out, 7.0, "written on error");
        }
    }
}

fn is_unit(v: SssVec3) -> bool {
    ((v.x * v.x + v.y * v.y + v.z * v.z) - 1.0).abs() <= 1e-6
}

/// `sss_pencil_beam` and `sss_refract_in` answered a zero (or far from unit) direction for
/// η below about 1/400, where the kernel's refraction formula cancelled (target
/// `capi_misc`); the kernel's `fresnel::refract` now recomputes such a direction without
/// the cancellation.
#[test]
fn pencil_beam_and_refract_in_give_a_unit_direction_for_extreme_eta() {
    let normal = SssVec3 {
        x: 0.0,
        y: 0.0,
        z: 1.0,
    };
    for eta in [
        1e-45_f32,
        1e-30,
        3e-8,
        1e-7,
        1e-4,
        2e-3,
        1e-2,
        0.5,
        1.33,
        1e4,
        1e30,
        f32::MAX,
    ] {
        let mut start = SssPathStart {
            entry: SssSurfacePoint::default(),
            direction: SssVec3::default(),
            weight: -1.0,
        };
        let mut specular = -1.0_f32;
        // SAFETY: live locals.
        assert_eq!(
            unsafe { sss_pencil_beam(eta, &mut start, &mut specular) },
            SSS_OK
        );
        assert!(is_unit(start.direction), "eta {eta}: {start:?}");
        assert!(start.direction.z < 0.0, "eta {eta}: {start:?}");
        for incident in [
            SssVec3 {
                x: 0.0,
                y: 0.0,
                z: -1.0,
            },
            SssVec3 {
                x: 0.6,
                y: 0.0,
                z: -0.8,
            },
            SssVec3 {
                x: 1e-4,
                y: 0.0,
                z: -1.0,
            },
        ] {
            let mut r = SssRefraction::default();
            // SAFETY: live locals.
            assert_eq!(
                unsafe { sss_refract_in(incident, normal, eta, &mut r) },
                SSS_OK
            );
            assert!(is_unit(r.direction), "eta {eta}, {incident:?}: {r:?}");
            assert!(r.direction.z < 0.0, "eta {eta}, {incident:?}: {r:?}");
        }
    }
}

/// `sss_transmittance(0, +∞)` answered `SSS_OK` with NaN (0 · ∞ in the exponent): no
/// extinction transmits everything, at any distance (target `capi_misc`).
#[test]
fn transmittance_without_extinction_is_one_at_infinity() {
    for (sigma_t, t, want) in [
        (0.0_f32, f32::INFINITY, 1.0_f32),
        (-0.0, f32::INFINITY, 1.0),
        (0.0, f32::MAX, 1.0),
        (1.0, f32::INFINITY, 0.0),
        (f32::MAX, f32::INFINITY, 0.0),
        (0.0, f32::NEG_INFINITY, 1.0),
    ] {
        let mut out = f32::NAN;
        // SAFETY: a live local.
        assert_eq!(unsafe { sss_transmittance(sigma_t, t, &mut out) }, SSS_OK);
        assert_eq!(out, want, "T({sigma_t}, {t})");
    }
}
