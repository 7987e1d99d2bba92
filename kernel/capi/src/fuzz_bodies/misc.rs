//! The body of the small entry points: the ABI version, the status messages, the walk
//! configuration, the ledger, the entry helpers, the Fresnel and flight functions, the
//! eye radiance, and the hit-list functions outside a callback.

use core::ffi::CStr;

use sss_kernel::fresnel::fresnel_transmittance;
use sss_kernel::walk::{refract_in, EyeSummary, Ledger, WalkConfig};
use sss_kernel::Vec3;

use super::{probability, Buf, Bytes, Expect, Mode};
use crate::eye::{sss_eye_radiance, SssEyeSummary};
use crate::probe::{
    sss_hit_list_dropped, sss_hit_list_get, sss_hit_list_len, sss_hit_list_push, SssHitList,
};
use crate::status::{sss_status_message, SssStatus, SSS_ERR_CALLBACK, SSS_ERR_NULL, SSS_OK};
use crate::types::{SssSurfacePoint, SssVec3};
use crate::walk::{
    sss_fresnel_transmittance, sss_ledger_imbalance, sss_pencil_beam, sss_refract_in,
    sss_transmittance, sss_unit_or_z, sss_walk_config_default, SssLedger, SssPathStart,
    SssRefraction, SssWalkConfig, SSS_ABSORPTION_IMPLICIT, SSS_METHOD_HYBRID_NEAREST,
};
use crate::{sss_abi_version, SSS_ABI_VERSION};

/// Calls `f` twice with fresh output buffers; asserts the same status and bits, that the
/// status is allowed, and that an error left the output untouched.
fn twice(
    what: &str,
    expect: Expect,
    mode: Mode,
    f: impl Fn(&mut Buf) -> SssStatus,
) -> (SssStatus, Buf) {
    let (mut a, mut c) = (Buf::out(mode), Buf::out(mode));
    let (s, t) = (f(&mut a), f(&mut c));
    assert_eq!(s, t, "{what}: not deterministic");
    assert_eq!(a.bytes(), c.bytes(), "{what}: not deterministic");
    expect.check(what, s);
    if s != SSS_OK {
        assert!(a.untouched(), "{what}: wrote its output on error");
    }
    (s, a)
}

/// The message of `status`, checked: non-NULL, NUL-terminated ASCII of one line.
fn message(status: SssStatus) -> &'static str {
    let p = sss_status_message(status);
    assert!(!p.is_null(), "sss_status_message({status}) is NULL");
    // SAFETY: the function returns a static NUL-terminated string (documented); a missing
    // NUL is what AddressSanitizer would catch here.
    let text = unsafe { CStr::from_ptr(p) };
    let text = text.to_str().expect("ASCII message");
    assert!(
        !text.is_empty() && text.is_ascii() && !text.contains('\n'),
        "{text:?}"
    );
    text
}

/// Whether the vector is unit within the ABI's tolerance.
fn is_unit(v: SssVec3) -> bool {
    v.is_unit()
}

/// The misc body.
///
/// Decodes a status code, a method code, a ledger, directions and normals (unit, not
/// unit, garbage), η, cos θ, σt and t (any bits), an eye summary and pointer modes, and
/// asserts:
/// * `sss_abi_version` is `SSS_ABI_VERSION`, major version 1;
/// * `sss_status_message`: a static, non-empty, one-line ASCII message for every code,
///   distinct for the documented codes, "unknown status code" for the others;
/// * `sss_walk_config_default`: `SSS_ERR_NULL` (NULL or misaligned out), `SSS_ERR_DOMAIN`
///   for a method above `SSS_METHOD_HYBRID_NEAREST`, else the kernel's defaults with that
///   method;
/// * `sss_ledger_imbalance`: `SSS_ERR_NAN` or `SSS_ERR_DOMAIN` for a NaN or infinite
///   field, else the kernel's `Ledger::imbalance` bit for bit (never NaN);
/// * `sss_refract_in`: the status the arguments call for (unit incident and normal, η
///   finite and > 0); on success the kernel's refraction, a unit direction into the
///   medium, F_t and F_r in [0, 1] summing to 1;
/// * `sss_pencil_beam`: on success the entry at the origin with normal +z, a direction
///   into the medium, F_t + F_r = 1; `specular` written only when valid;
/// * `sss_unit_or_z`: a NaN component is `SSS_ERR_NAN`, an infinite one `SSS_ERR_DOMAIN`;
///   on success a unit vector (the kernel's `unit_or_z`);
/// * `sss_fresnel_transmittance` (η finite > 0, cos θ in [0, 1]) and `sss_transmittance`
///   (σt finite ≥ 0, t not NaN): the kernel's value, in [0, 1];
/// * `sss_eye_radiance`: `SSS_ERR_NAN` or `SSS_ERR_DOMAIN` for a NaN or infinite
///   `directional` or `diffuse`, η finite and > 0; on success the kernel's
///   `EyeSummary::radiance`, never NaN;
/// * the hit-list functions on a NULL list: `SSS_ERR_NULL` and 0;
/// * every call twice, with the same bits; an error leaves every output untouched.
#[allow(clippy::too_many_lines)] // one check per entry point
pub fn misc(data: &[u8]) {
    let mut b = Bytes::new(data);

    assert_eq!(sss_abi_version(), SSS_ABI_VERSION);
    assert_eq!(sss_abi_version() >> 16, 1);

    // Status messages.
    let code = match b.pick(3) {
        0 => b.u32() as i32,
        _ => i32::from(b.pick(8)) - 1,
    };
    let text = message(code);
    assert_eq!(text, message(code));
    let known: [&str; 6] = core::array::from_fn(|i| message(i as SssStatus));
    for (i, a) in known.iter().enumerate() {
        assert!(
            known[i + 1..].iter().all(|b| b != a),
            "messages not distinct"
        );
        assert_ne!(*a, "unknown status code");
    }
    if !(SSS_OK..=SSS_ERR_CALLBACK).contains(&code) {
        assert_eq!(text, "unknown status code");
    }

    // The default configuration.
    let (method, mode) = (
        if b.pick(2) == 0 {
            u32::from(b.pick(4))
        } else {
            b.u32()
        },
        b.mode(),
    );
    let expect = Expect::new().ptr(mode).with(
        method > SSS_METHOD_HYBRID_NEAREST,
        crate::status::SSS_ERR_DOMAIN,
    );
    // SAFETY: each pointer comes from a `Buf`, NULL, misaligned
    // (the function checks) or valid for its type.
    let (s, out) = twice("sss_walk_config_default", expect, mode, |o| unsafe {
        sss_walk_config_default(method, o.ptr())
    });
    if s == SSS_OK {
        let c: SssWalkConfig = out.get();
        let d = WalkConfig::default();
        assert_eq!(c.method, method);
        assert_eq!(c.absorption, SSS_ABSORPTION_IMPLICIT);
        assert_eq!(c.max_events, d.max_events);
        assert_eq!(c.roulette_threshold, d.roulette_threshold);
        assert_eq!(c.roulette_survival, d.roulette_survival);
    }

    // The ledger.
    let ledger = SssLedger {
        incident: b.f64(),
        exited: b.f64(),
        absorbed: b.f64(),
        dipole: b.f64(),
        truncated: b.f64(),
        roulette: b.f64(),
    };
    let (in_mode, mode) = (b.mode(), b.mode());
    let fields = [
        ledger.incident,
        ledger.exited,
        ledger.absorbed,
        ledger.dipole,
        ledger.truncated,
        ledger.roulette,
    ];
    let expect = fields
        .iter()
        .fold(Expect::new().ptr(in_mode).ptr(mode), |e, &x| {
            e.f64(x, x.is_finite())
        });
    // SAFETY: see above: each pointer is NULL, misaligned (the function checks) or valid.
    let (s, out) = twice("sss_ledger_imbalance", expect, mode, |o| unsafe {
        sss_ledger_imbalance(Buf::input(in_mode, ledger).cptr(), o.ptr())
    });
    if s == SSS_OK {
        let v: f64 = out.get();
        let kernel = Ledger {
            incident: ledger.incident,
            exited: ledger.exited,
            absorbed: ledger.absorbed,
            dipole: ledger.dipole,
            truncated: ledger.truncated,
            roulette: ledger.roulette,
        };
        assert_eq!(v.to_bits(), kernel.imbalance().to_bits());
        assert!(!v.is_nan(), "imbalance NaN for {ledger:?}");
    }

    // Refraction in.
    let (incident, normal) = (b.direction(), b.direction());
    let eta = b.mostly(|b| b.in_range(0.5, 2.5));
    let mode = b.mode();
    let expect = Expect::new()
        .ptr(mode)
        .unit(incident)
        .unit(normal)
        .f32(eta, eta.is_finite() && eta > 0.0);
    // SAFETY: see above: each pointer is NULL, misaligned (the function checks) or valid.
    let (s, out) = twice("sss_refract_in", expect, mode, |o| unsafe {
        sss_refract_in(incident, normal, eta, o.ptr())
    });
    if s == SSS_OK {
        let r: SssRefraction = out.get();
        let k = refract_in(incident.into(), normal.into(), eta);
        assert_eq!(r.direction, SssVec3::from(k.direction));
        assert_eq!(r.transmittance.to_bits(), k.transmittance.to_bits());
        assert!(
            is_unit(r.direction),
            "refracted direction {:?}",
            r.direction
        );
        let d = Vec3::from(r.direction).dot(normal.into());
        assert!(
            d <= 1e-6,
            "refracted direction {:?} leaves through {normal:?}",
            r.direction
        );
        probability("F_t", f64::from(r.transmittance));
        probability("F_r", f64::from(r.specular));
        assert!((r.transmittance + r.specular - 1.0).abs() <= 1e-6, "{r:?}");
    }

    // The pencil beam.
    let eta = b.mostly(|b| b.in_range(0.5, 2.5));
    let (mode, spec_mode) = (b.mode(), b.mode());
    let expect = Expect::new()
        .ptr(mode)
        .f32(eta, eta.is_finite() && eta > 0.0);
    let beam = || {
        let (mut out, mut spec) = (Buf::out(mode), Buf::out(spec_mode));
        // SAFETY: see above: each pointer is NULL, misaligned (the function checks) or valid.
        let s = unsafe { sss_pencil_beam(eta, out.ptr(), spec.ptr()) };
        (s, out, spec)
    };
    let ((s, out, spec), (s2, out2, spec2)) = (beam(), beam());
    assert_eq!(
        (s, out.bytes(), spec.bytes()),
        (s2, out2.bytes(), spec2.bytes())
    );
    expect.check("sss_pencil_beam", s);
    if s == SSS_OK {
        let start: SssPathStart = out.get();
        assert_eq!(start.entry.point, SssVec3::default(), "{start:?}");
        assert_eq!(
            start.entry.normal,
            SssVec3 {
                x: 0.0,
                y: 0.0,
                z: 1.0
            },
            "{start:?}"
        );
        assert!(
            is_unit(start.direction) && start.direction.z < 0.0,
            "{start:?}"
        );
        probability("pencil F_t", f64::from(start.weight));
        if spec.valid() {
            let f_r: f32 = spec.get();
            probability("pencil F_r", f64::from(f_r));
            assert!((start.weight + f_r - 1.0).abs() <= 1e-6, "{start:?} {f_r}");
        } else {
            assert!(
                spec.untouched(),
                "specular written through a NULL or misaligned pointer"
            );
        }
    } else {
        assert!(
            out.untouched() && spec.untouched(),
            "sss_pencil_beam wrote on error"
        );
    }

    // unit_or_z.
    let (v, mode) = (b.vec3(), b.mode());
    let (s, out) = twice(
        "sss_unit_or_z",
        Expect::new().ptr(mode).finite(v),
        mode,
        // SAFETY: see above: each pointer is NULL, misaligned (the function checks) or valid.
        |o| unsafe { sss_unit_or_z(v, o.ptr()) },
    );
    if s == SSS_OK {
        let u: SssVec3 = out.get();
        assert!(is_unit(u), "sss_unit_or_z({v:?}) = {u:?}");
    }

    // Fresnel and flight.
    let (eta, cos_i, mode) = (b.f32(), b.mostly(Bytes::unit), b.mode());
    let expect = Expect::new()
        .ptr(mode)
        .f32(eta, eta.is_finite() && eta > 0.0)
        .f32(cos_i, (0.0..=1.0).contains(&cos_i));
    // SAFETY: see above: each pointer is NULL, misaligned (the function checks) or valid.
    let (s, out) = twice("sss_fresnel_transmittance", expect, mode, |o| unsafe {
        sss_fresnel_transmittance(eta, cos_i, o.ptr())
    });
    if s == SSS_OK {
        let t: f32 = out.get();
        probability("F_t", f64::from(t));
        assert_eq!(t.to_bits(), fresnel_transmittance(eta, cos_i).to_bits());
    }
    let (sigma_t, t, mode) = (b.f32(), b.f32(), b.mode());
    let expect = Expect::new()
        .ptr(mode)
        .f32(sigma_t, sigma_t.is_finite() && sigma_t >= 0.0)
        .f32(t, true);
    // SAFETY: see above: each pointer is NULL, misaligned (the function checks) or valid.
    let (s, out) = twice("sss_transmittance", expect, mode, |o| unsafe {
        sss_transmittance(sigma_t, t, o.ptr())
    });
    if s == SSS_OK {
        probability("transmittance", f64::from(out.get::<f32>()));
    }

    // The eye radiance.
    let summary = SssEyeSummary {
        directional: b.f64(),
        diffuse: b.f64(),
        ..SssEyeSummary::default()
    };
    let eta = b.mostly(|b| b.in_range(0.5, 2.5));
    let (in_mode, mode) = (b.mode(), b.mode());
    let expect = Expect::new()
        .ptr(in_mode)
        .ptr(mode)
        .f64(summary.directional, summary.directional.is_finite())
        .f64(summary.diffuse, summary.diffuse.is_finite())
        .f32(eta, eta.is_finite() && eta > 0.0);
    // SAFETY: see above: each pointer is NULL, misaligned (the function checks) or valid.
    let (s, out) = twice("sss_eye_radiance", expect, mode, |o| unsafe {
        sss_eye_radiance(Buf::input(in_mode, summary).cptr(), eta, o.ptr())
    });
    if s == SSS_OK {
        let v: f64 = out.get();
        let kernel = EyeSummary {
            walk: sss_kernel::walk::WalkSummary {
                events: 0,
                reflections: 0,
                outcome: sss_kernel::walk::Outcome::Exited,
                ledger: Ledger::default(),
            },
            directional: summary.directional,
            diffuse: summary.diffuse,
        };
        assert_eq!(v.to_bits(), kernel.radiance(eta).to_bits());
        assert!(!v.is_nan(), "radiance NaN for {summary:?} at eta {eta}");
    }

    // The hit-list functions on a NULL list (they are only valid inside `segment_hits`).
    let null: *mut SssHitList = core::ptr::null_mut();
    let hit = SssSurfacePoint {
        point: b.vec3(),
        normal: b.direction(),
        distance: b.f32(),
    };
    let mut out = Buf::out(b.mode());
    let index = b.u32();
    // SAFETY: a NULL list is allowed by every hit-list function (documented).
    unsafe {
        assert_eq!(sss_hit_list_push(null, hit), SSS_ERR_NULL);
        assert_eq!(sss_hit_list_len(null), 0);
        assert_eq!(sss_hit_list_dropped(null), 0);
        assert_eq!(sss_hit_list_get(null, index, out.ptr()), SSS_ERR_NULL);
    }
    assert!(out.untouched(), "sss_hit_list_get wrote for a NULL list");
}
