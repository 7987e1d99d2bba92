//! The medium body: construction, the two `with_` changes, validation, the derived
//! quantities and the error messages.

use core::ffi::c_char;

use sss_kernel::{DiffuseFresnel, Medium, MediumError};

use super::{finite_nonneg, probability, Buf, Bytes, Expect, Mode};
use crate::medium::{
    sss_medium_derived, sss_medium_error_message, sss_medium_new, sss_medium_validate,
    sss_medium_with_core_depth_factor, sss_medium_with_diffuse_fresnel, SssMedium,
    SssMediumDerived, SssMediumError, SSS_DIFFUSE_FRESNEL_EXACT, SSS_DIFFUSE_FRESNEL_FIT,
    SSS_MEDIUM_INVALID, SSS_MEDIUM_OVERFLOW, SSS_MEDIUM_VALID, SSS_MEDIUM_ZERO_EXTINCTION,
    SSS_PARAMETER_DIFFUSE_FRESNEL,
};
use crate::status::{SssStatus, SSS_ERR_DOMAIN, SSS_ERR_NAN, SSS_ERR_NULL, SSS_OK};

/// (σa, σs, g, η): mostly a realistic medium, sometimes any bits in any of them.
pub(crate) fn parameters(b: &mut Bytes) -> (f32, f32, f32, f32) {
    let sigma_a = b.mostly(|b| {
        if b.pick(4) == 0 {
            0.0
        } else {
            b.log_range(-3.0, 1.0)
        }
    });
    let sigma_s = b.mostly(|b| {
        if b.pick(8) == 0 {
            0.0
        } else {
            b.log_range(-2.0, 2.0)
        }
    });
    let g = b.mostly(|b| {
        if b.pick(4) == 0 {
            0.0
        } else {
            b.in_range(-0.95, 0.95)
        }
    });
    let eta = b.mostly(|b| {
        if b.pick(4) == 0 {
            1.0
        } else {
            b.in_range(0.7, 2.0)
        }
    });
    (sigma_a, sigma_s, g, eta)
}

/// An F_dr code: mostly a known one.
fn variant(b: &mut Bytes) -> u32 {
    match b.pick(8) {
        0 => b.u32(),
        1 | 2 => SSS_DIFFUSE_FRESNEL_EXACT,
        _ => SSS_DIFFUSE_FRESNEL_FIT,
    }
}

/// A core depth factor k: mostly 1 or a realistic one.
fn factor(b: &mut Bytes) -> f32 {
    b.mostly(|b| {
        if b.pick(2) == 0 {
            1.0
        } else {
            b.log_range(-1.0, 1.0)
        }
    })
}

/// A medium record as a caller may hold it: one that `sss_medium_new` made (and changed),
/// or one edited by hand.
pub(crate) fn record(b: &mut Bytes) -> SssMedium {
    let (sigma_a, sigma_s, g, eta) = parameters(b);
    let edited = SssMedium {
        sigma_a,
        sigma_s,
        g,
        eta,
        core_depth_factor: factor(b),
        diffuse_fresnel: variant(b),
    };
    if b.pick(6) == 0 {
        return edited;
    }
    let mut m = edited;
    // SAFETY: `m` is a live local, read and written in place (allowed), error NULL.
    let status = unsafe { sss_medium_new(sigma_a, sigma_s, g, eta, &mut m, core::ptr::null_mut()) };
    if status != SSS_OK {
        return edited;
    }
    let out: *mut SssMedium = &mut m;
    // SAFETY: as above; `medium` and `out` may be the same object (documented).
    unsafe {
        sss_medium_with_core_depth_factor(
            out,
            edited.core_depth_factor,
            out,
            core::ptr::null_mut(),
        );
        sss_medium_with_diffuse_fresnel(out, edited.diffuse_fresnel, out, core::ptr::null_mut());
    }
    m
}

/// Whether two records have the same bits.
fn same(a: &SssMedium, b: &SssMedium) -> bool {
    let bits = |m: &SssMedium| {
        [
            m.sigma_a.to_bits(),
            m.sigma_s.to_bits(),
            m.g.to_bits(),
            m.eta.to_bits(),
            m.core_depth_factor.to_bits(),
            m.diffuse_fresnel,
        ]
    };
    bits(a) == bits(b)
}

/// The status the kernel's error calls for.
fn status_of(e: MediumError) -> SssStatus {
    match e {
        MediumError::Invalid { value, .. } if value.is_nan() => SSS_ERR_NAN,
        _ => SSS_ERR_DOMAIN,
    }
}

/// The kernel's medium for a record, by the documented rules (or the status it calls for).
pub(crate) fn expected(m: &SssMedium) -> Result<Medium, SssStatus> {
    let mut medium = Medium::new(m.sigma_a, m.sigma_s, m.g, m.eta).map_err(status_of)?;
    let variant = match m.diffuse_fresnel {
        SSS_DIFFUSE_FRESNEL_FIT => DiffuseFresnel::Fit,
        SSS_DIFFUSE_FRESNEL_EXACT => DiffuseFresnel::Exact,
        _ => return Err(SSS_ERR_DOMAIN),
    };
    if variant != DiffuseFresnel::Fit {
        medium = medium.with_diffuse_fresnel(variant).map_err(status_of)?;
    }
    if m.core_depth_factor != 1.0 {
        medium = medium
            .with_core_depth_factor(m.core_depth_factor)
            .map_err(status_of)?;
    }
    Ok(medium)
}

/// Asserts that an error record is one of the documented kinds and, for a parameter the
/// record names, that it is a known parameter.
fn check_error_record(what: &str, e: &SssMediumError, status: SssStatus) {
    if status == SSS_OK {
        assert_eq!(
            *e,
            SssMediumError::default(),
            "{what}: record of a valid medium"
        );
        assert_eq!(e.kind, SSS_MEDIUM_VALID);
        return;
    }
    match e.kind {
        SSS_MEDIUM_INVALID => {
            assert!(
                e.parameter <= SSS_PARAMETER_DIFFUSE_FRESNEL,
                "{what}: {e:?}"
            );
            assert_eq!(
                status == SSS_ERR_NAN,
                e.value.is_nan() && e.parameter != SSS_PARAMETER_DIFFUSE_FRESNEL,
                "{what}: status {status} for {e:?}"
            );
        }
        SSS_MEDIUM_ZERO_EXTINCTION | SSS_MEDIUM_OVERFLOW => {
            assert_eq!(status, SSS_ERR_DOMAIN, "{what}: {e:?}");
        }
        _ => panic!("{what}: undocumented error kind in {e:?}"),
    }
}

/// Asserts that a medium record equals the kernel's medium, field for field.
fn check_record(what: &str, record: &SssMedium, m: &Medium) {
    let fields = [
        (record.sigma_a, m.sigma_a()),
        (record.sigma_s, m.sigma_s()),
        (record.g, m.g()),
        (record.eta, m.eta()),
        (record.core_depth_factor, m.core_depth_factor()),
    ];
    for (got, want) in fields {
        assert_eq!(got.to_bits(), want.to_bits(), "{what}: {record:?} vs {m:?}");
    }
    let code = match m.diffuse_fresnel() {
        DiffuseFresnel::Fit => SSS_DIFFUSE_FRESNEL_FIT,
        DiffuseFresnel::Exact => SSS_DIFFUSE_FRESNEL_EXACT,
    };
    assert_eq!(record.diffuse_fresnel, code, "{what}: {record:?}");
}

/// The outcome of one construction: status, output and error buffers.
struct Made {
    status: SssStatus,
    out: Buf,
    error: Buf,
}

/// Checks a construction (`sss_medium_new` or a `with_` change) against the expected
/// medium `want`, and returns the record it wrote (if any).
fn check_made(
    what: &str,
    made: &Made,
    again: &Made,
    expect: Expect,
    want: Result<Medium, SssStatus>,
) {
    assert_eq!(made.status, again.status, "{what}: not deterministic");
    assert_eq!(
        made.out.bytes(),
        again.out.bytes(),
        "{what}: not deterministic"
    );
    assert_eq!(
        made.error.bytes(),
        again.error.bytes(),
        "{what}: not deterministic"
    );
    let expect = expect.status(want.err().unwrap_or(SSS_OK));
    expect.check(what, made.status);
    if made.status == SSS_ERR_NULL {
        assert!(
            made.out.untouched() && made.error.untouched(),
            "{what}: NULL wrote"
        );
        return;
    }
    if made.error.valid() {
        check_error_record(what, &made.error.get::<SssMediumError>(), made.status);
    } else {
        assert!(
            made.error.untouched(),
            "{what}: wrote a NULL or misaligned error record"
        );
    }
    match want {
        Ok(m) if made.status == SSS_OK => {
            check_record(what, &made.out.get::<SssMedium>(), &m);
        }
        _ => assert!(made.out.untouched(), "{what}: wrote its output on error"),
    }
}

/// Checks `sss_medium_error_message` on `error` with a buffer of `len` bytes.
fn check_message(b: &mut Bytes, error: &mut Buf) {
    let mut full = [0 as c_char; 512];
    // SAFETY: `error` is NULL, misaligned (the function checks) or a record; `full` is
    // writable for its length.
    let n = unsafe { sss_medium_error_message(error.cptr(), full.as_mut_ptr(), full.len()) };
    assert!(n > 0 && n < full.len(), "message of {n} bytes");
    assert_eq!(full[n], 0, "message not terminated");
    assert!(full[..n].iter().all(|&c| c != 0), "NUL inside the message");
    let mut cut = [0x5a as c_char; 512];
    let (ptr, len) = match b.pick(4) {
        0 => (core::ptr::null_mut(), b.u64() as usize),
        _ => (cut.as_mut_ptr(), usize::from(b.u8()) % 300),
    };
    // SAFETY: `ptr` is NULL or `cut`, writable for `len` ≤ 300 bytes.
    let m = unsafe { sss_medium_error_message(error.cptr(), ptr, len) };
    assert_eq!(m, n, "message length depends on the buffer");
    if ptr.is_null() || len == 0 {
        assert!(cut.iter().all(|&c| c == 0x5a), "wrote into no buffer");
        return;
    }
    let kept = n.min(len - 1);
    assert_eq!(cut[..kept], full[..kept], "cut message is not a prefix");
    assert_eq!(cut[kept], 0, "cut message not terminated");
    assert!(cut[kept + 1..].iter().all(|&c| c == 0x5a), "wrote past len");
}

/// The medium body.
///
/// Decodes (σa, σs, g, η) (any bits, edge values or realistic), pointer modes for every
/// output, a record (made, or edited by hand: any fields, unknown F_dr codes), k and a
/// variant code, and asserts:
/// * `sss_medium_new`: `SSS_ERR_NULL` for a NULL or misaligned `out` (nothing written),
///   else the kernel's `Medium::new` verdict (`SSS_ERR_NAN` exactly when the first bad
///   parameter is NaN); on success the record equals the kernel's medium with k = 1 and
///   the fit; the error record is `SSS_MEDIUM_VALID` on success, a documented kind with a
///   known parameter on failure, untouched when NULL or misaligned; `out` is untouched on
///   error;
/// * `sss_medium_validate`, `_with_core_depth_factor`, `_with_diffuse_fresnel` and
///   `_derived` on the record: the documented rules (rebuild, F_dr code, k) decide the
///   status; the changed record equals the kernel's changed medium; the derived quantities
///   are finite and positive (α, α' and F_dr in [0, 1], A ≥ 1) and equal the kernel's;
/// * `sss_medium_error_message` on the records written and on arbitrary ones: a non-empty
///   message, `snprintf` semantics for every `len` (a prefix of the whole message and a
///   NUL, nothing written past `len` or into a NULL buffer), the same length whatever the
///   buffer;
/// * every call twice, with the same bits.
pub fn medium(data: &[u8]) {
    let mut b = Bytes::new(data);
    let (sigma_a, sigma_s, g, eta) = parameters(&mut b);
    let (out_mode, error_mode) = (b.mode(), b.mode());
    let new = |_: ()| {
        let mut out = Buf::out(out_mode);
        let mut error = Buf::out(error_mode);
        // SAFETY: `out` and `error` are NULL, misaligned (checked by the function) or
        // writable buffers.
        let status = unsafe { sss_medium_new(sigma_a, sigma_s, g, eta, out.ptr(), error.ptr()) };
        Made { status, out, error }
    };
    let (made, again) = (new(()), new(()));
    let want = Medium::new(sigma_a, sigma_s, g, eta).map_err(status_of);
    check_made(
        "sss_medium_new",
        &made,
        &again,
        Expect::new().ptr(out_mode),
        want,
    );
    let mut error = made.error;
    check_message(&mut b, &mut error);

    let rec = record(&mut b);
    let want = expected(&rec);
    let in_mode = b.mode();

    // Validation.
    let validate = |_: ()| {
        let mut input = Buf::input(in_mode, rec);
        let mut error = Buf::out(error_mode);
        // SAFETY: `input` is NULL, misaligned or a record; `error` NULL, misaligned or
        // writable.
        let status = unsafe { sss_medium_validate(input.cptr(), error.ptr()) };
        (status, error)
    };
    let ((status, mut error), (status2, error2)) = (validate(()), validate(()));
    assert_eq!(
        (status, error.bytes()),
        (status2, error2.bytes()),
        "validate: not deterministic"
    );
    let expect = Expect::new().ptr(in_mode);
    if in_mode == Mode::Valid {
        expect
            .status(want.err().unwrap_or(SSS_OK))
            .check("sss_medium_validate", status);
        if error.valid() {
            check_error_record("sss_medium_validate", &error.get(), status);
        }
    } else {
        expect.check("sss_medium_validate", status);
        assert!(error.untouched(), "validate wrote on NULL");
    }
    check_message(&mut b, &mut error);

    // The core depth factor.
    let k = factor(&mut b);
    let want_k = want.and_then(|m| {
        if k == 1.0 && m.core_depth_factor() == 1.0 {
            Ok(m)
        } else {
            m.with_core_depth_factor(k).map_err(status_of)
        }
    });
    let out_mode = b.mode();
    let with_k = |_: ()| {
        let mut input = Buf::input(in_mode, rec);
        let mut out = Buf::out(out_mode);
        let mut error = Buf::out(error_mode);
        // SAFETY: every buffer is NULL, misaligned or valid for its type.
        let status =
            // SAFETY: see above: each pointer is NULL, misaligned (the function checks) or valid.
            unsafe { sss_medium_with_core_depth_factor(input.cptr(), k, out.ptr(), error.ptr()) };
        Made { status, out, error }
    };
    let expect = Expect::new().ptr(in_mode).ptr(out_mode);
    let want_k_checked = if in_mode == Mode::Valid {
        want_k
    } else {
        Err(SSS_ERR_NULL)
    };
    check_made(
        "sss_medium_with_core_depth_factor",
        &with_k(()),
        &with_k(()),
        expect,
        want_k_checked,
    );

    // The F_dr variant.
    let code = variant(&mut b);
    let want_v = want.and_then(|m| {
        let v = match code {
            SSS_DIFFUSE_FRESNEL_FIT => DiffuseFresnel::Fit,
            SSS_DIFFUSE_FRESNEL_EXACT => DiffuseFresnel::Exact,
            _ => return Err(SSS_ERR_DOMAIN),
        };
        m.with_diffuse_fresnel(v).map_err(status_of)
    });
    let with_v = |_: ()| {
        let mut input = Buf::input(in_mode, rec);
        let mut out = Buf::out(out_mode);
        let mut error = Buf::out(error_mode);
        // SAFETY: every buffer is NULL, misaligned or valid for its type.
        let status =
            // SAFETY: see above: each pointer is NULL, misaligned (the function checks) or valid.
            unsafe { sss_medium_with_diffuse_fresnel(input.cptr(), code, out.ptr(), error.ptr()) };
        Made { status, out, error }
    };
    let want_v_checked = if in_mode == Mode::Valid {
        want_v
    } else {
        Err(SSS_ERR_NULL)
    };
    check_made(
        "sss_medium_with_diffuse_fresnel",
        &with_v(()),
        &with_v(()),
        expect,
        want_v_checked,
    );

    // In place: `out` = `medium`.
    let mut in_place = rec;
    let p: *mut SssMedium = &mut in_place;
    // SAFETY: `p` is a live local, read then written (documented as allowed).
    let status = unsafe { sss_medium_with_core_depth_factor(p, k, p, core::ptr::null_mut()) };
    match want_k {
        Ok(m) => {
            assert_eq!(status, SSS_OK, "in place");
            check_record("with_core_depth_factor in place", &in_place, &m);
        }
        Err(s) => {
            assert_eq!(status, s, "in place");
            assert!(
                same(&in_place, &rec),
                "in place: written on error: {in_place:?}"
            );
        }
    }

    // The derived quantities.
    let derived = |_: ()| {
        let mut input = Buf::input(in_mode, rec);
        let mut out = Buf::out(out_mode);
        // SAFETY: both buffers are NULL, misaligned or valid for their types.
        let status = unsafe { sss_medium_derived(input.cptr(), out.ptr()) };
        (status, out)
    };
    let ((status, out), (status2, out2)) = (derived(()), derived(()));
    assert_eq!(
        (status, out.bytes()),
        (status2, out2.bytes()),
        "derived: not deterministic"
    );
    let expect = Expect::new().ptr(in_mode).ptr(out_mode);
    match want {
        Ok(m) if expect.ok() => {
            assert_eq!(status, SSS_OK, "sss_medium_derived");
            let d: SssMediumDerived = out.get();
            for (what, x) in [
                ("sigma_t", d.sigma_t),
                ("reduced_sigma_s", d.reduced_sigma_s),
                ("reduced_sigma_t", d.reduced_sigma_t),
                ("mean_free_path", d.mean_free_path),
                ("transport_mfp", d.transport_mfp),
                ("diffusion_coefficient", d.diffusion_coefficient),
                ("sigma_tr", d.sigma_tr),
                ("core_depth", d.core_depth),
            ] {
                finite_nonneg(what, f64::from(x));
            }
            assert!(d.sigma_t > 0.0 && d.core_depth > 0.0, "{d:?}");
            probability("albedo", f64::from(d.albedo));
            probability("reduced_albedo", f64::from(d.reduced_albedo));
            probability("F_dr", f64::from(d.diffuse_fresnel_reflectance));
            assert!(d.boundary_a >= 1.0 && d.boundary_a.is_finite(), "{d:?}");
            assert_eq!(d.sigma_tr.to_bits(), m.sigma_tr().to_bits());
            assert_eq!(d.core_depth.to_bits(), m.core_depth().to_bits());
        }
        _ => {
            let expect = expect.status(want.err().unwrap_or(SSS_OK));
            if in_mode == Mode::Valid {
                expect.check("sss_medium_derived", status);
            } else {
                Expect::new()
                    .ptr(in_mode)
                    .check("sss_medium_derived", status);
            }
            assert!(out.untouched(), "derived: written on error");
        }
    }

    // Arbitrary error records.
    let arbitrary = SssMediumError {
        kind: if b.pick(2) == 0 {
            u32::from(b.pick(5))
        } else {
            b.u32()
        },
        parameter: if b.pick(2) == 0 {
            u32::from(b.pick(7))
        } else {
            b.u32()
        },
        value: b.f32(),
    };
    let mut error = Buf::input(b.mode(), arbitrary);
    check_message(&mut b, &mut error);
}
