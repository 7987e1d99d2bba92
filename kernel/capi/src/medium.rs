//! Media: construction with a reason for every rejection, the derived quantities, and the
//! rebuild that every function taking an [`SssMedium`] starts with.

use core::ffi::c_char;
use core::fmt::Write;

use sss_kernel::{DiffuseFresnel, Medium, MediumError, MediumParameter};

use crate::ptr;
use crate::status::{SssStatus, TextBuffer, SSS_ERR_DOMAIN, SSS_ERR_NAN, SSS_ERR_NULL, SSS_OK};

/// [`SssMedium::diffuse_fresnel`]: the Egan & Hilgeman fit of F_dr (the default).
pub const SSS_DIFFUSE_FRESNEL_FIT: u32 = 0;
/// [`SssMedium::diffuse_fresnel`]: the exact hemispherical integral of F_dr.
pub const SSS_DIFFUSE_FRESNEL_EXACT: u32 = 1;

/// A homogeneous medium as the caller holds it: the validated parameters of
/// `sss_kernel::Medium` (σa, σs [1/length], g, η, the core depth factor k and the F_dr
/// variant).
///
/// Made by [`sss_medium_new`] (and changed by [`sss_medium_with_core_depth_factor`] and
/// [`sss_medium_with_diffuse_fresnel`]); treat the fields as read-only. Every function that
/// takes a medium rebuilds the kernel's `Medium` from them, so a medium edited by hand is
/// validated again ([`SSS_ERR_DOMAIN`] or [`SSS_ERR_NAN`] if it is no longer valid) and a
/// valid one gives the same bits as `Medium::new` with the same parameters. Its derived
/// quantities are [`sss_medium_derived`]'s.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SssMedium {
    /// σa, the absorption coefficient [1/length], finite and ≥ 0.
    pub sigma_a: f32,
    /// σs, the scattering coefficient [1/length], finite and ≥ 0 (σa + σs > 0).
    pub sigma_s: f32,
    /// g, the Henyey-Greenstein mean cosine, −1 < g < 1.
    pub g: f32,
    /// η, the relative index of refraction (medium over outside), finite and > 0.
    pub eta: f32,
    /// k: the hybrid's core depth is k × ℓ' (1 by default), finite and > 0.
    pub core_depth_factor: f32,
    /// `SSS_DIFFUSE_FRESNEL_FIT` (the default) or `SSS_DIFFUSE_FRESNEL_EXACT`.
    pub diffuse_fresnel: u32,
}

/// The derived quantities of a medium (method §1), as `sss_kernel::Medium` computes them.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct SssMediumDerived {
    /// σt = σa + σs [1/length].
    pub sigma_t: f32,
    /// α = σs / σt.
    pub albedo: f32,
    /// σs' = σs (1 − g) [1/length].
    pub reduced_sigma_s: f32,
    /// σt' = σa + σs' [1/length].
    pub reduced_sigma_t: f32,
    /// α' = σs' / σt'.
    pub reduced_albedo: f32,
    /// ℓ = 1 / σt \[length\].
    pub mean_free_path: f32,
    /// ℓ' = 1 / σt' \[length\].
    pub transport_mfp: f32,
    /// D = 1 / (3 σt') \[length\].
    pub diffusion_coefficient: f32,
    /// σtr = sqrt(3 σa σt') [1/length].
    pub sigma_tr: f32,
    /// F_dr, the diffuse Fresnel reflectance.
    pub diffuse_fresnel_reflectance: f32,
    /// A = (1 + F_dr) / (1 − F_dr).
    pub boundary_a: f32,
    /// The hybrid's core depth k × ℓ' \[length\].
    pub core_depth: f32,
}

/// [`SssMediumError::kind`]: the medium is valid.
pub const SSS_MEDIUM_VALID: u32 = 0;
/// [`SssMediumError::kind`]: the parameter `parameter` has the invalid value `value`.
pub const SSS_MEDIUM_INVALID: u32 = 1;
/// [`SssMediumError::kind`]: σa = σs = 0, the medium does not interact with light.
pub const SSS_MEDIUM_ZERO_EXTINCTION: u32 = 2;
/// [`SssMediumError::kind`]: a derived quantity overflows f32.
pub const SSS_MEDIUM_OVERFLOW: u32 = 3;

/// [`SssMediumError::parameter`]: σa.
pub const SSS_PARAMETER_SIGMA_A: u32 = 0;
/// [`SssMediumError::parameter`]: σs.
pub const SSS_PARAMETER_SIGMA_S: u32 = 1;
/// [`SssMediumError::parameter`]: g.
pub const SSS_PARAMETER_G: u32 = 2;
/// [`SssMediumError::parameter`]: η.
pub const SSS_PARAMETER_ETA: u32 = 3;
/// [`SssMediumError::parameter`]: the core depth factor k.
pub const SSS_PARAMETER_CORE_DEPTH_FACTOR: u32 = 4;
/// [`SssMediumError::parameter`]: the F_dr variant (`value` is the code given).
pub const SSS_PARAMETER_DIFFUSE_FRESNEL: u32 = 5;

/// Why a medium was rejected (the kernel's `MediumError`, as plain data): write it with
/// [`sss_medium_error_message`].
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct SssMediumError {
    /// `SSS_MEDIUM_VALID`, `SSS_MEDIUM_INVALID`, `SSS_MEDIUM_ZERO_EXTINCTION` or
    /// `SSS_MEDIUM_OVERFLOW`.
    pub kind: u32,
    /// For `SSS_MEDIUM_INVALID`: which parameter (`SSS_PARAMETER_*`).
    pub parameter: u32,
    /// For `SSS_MEDIUM_INVALID`: the value given.
    pub value: f32,
}

/// A medium the kernel cannot build, as this crate sees it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum Rejection {
    /// The kernel's own error.
    Kernel(MediumError),
    /// An F_dr code that is neither `SSS_DIFFUSE_FRESNEL_FIT` nor `_EXACT`.
    DiffuseFresnel(u32),
}

impl Rejection {
    pub(crate) fn status(self) -> SssStatus {
        match self {
            Self::Kernel(MediumError::Invalid { value, .. }) if value.is_nan() => SSS_ERR_NAN,
            _ => SSS_ERR_DOMAIN,
        }
    }

    fn record(self) -> SssMediumError {
        match self {
            Self::Kernel(MediumError::Invalid { parameter, value }) => SssMediumError {
                kind: SSS_MEDIUM_INVALID,
                parameter: parameter_code(parameter),
                value,
            },
            Self::Kernel(MediumError::ZeroExtinction) => SssMediumError {
                kind: SSS_MEDIUM_ZERO_EXTINCTION,
                ..SssMediumError::default()
            },
            Self::Kernel(MediumError::Overflow) => SssMediumError {
                kind: SSS_MEDIUM_OVERFLOW,
                ..SssMediumError::default()
            },
            Self::DiffuseFresnel(code) => SssMediumError {
                kind: SSS_MEDIUM_INVALID,
                parameter: SSS_PARAMETER_DIFFUSE_FRESNEL,
                value: code as f32,
            },
        }
    }
}

fn parameter_code(p: MediumParameter) -> u32 {
    match p {
        MediumParameter::SigmaA => SSS_PARAMETER_SIGMA_A,
        MediumParameter::SigmaS => SSS_PARAMETER_SIGMA_S,
        MediumParameter::G => SSS_PARAMETER_G,
        MediumParameter::Eta => SSS_PARAMETER_ETA,
        MediumParameter::CoreDepthFactor => SSS_PARAMETER_CORE_DEPTH_FACTOR,
    }
}

fn parameter_of(code: u32) -> Option<MediumParameter> {
    Some(match code {
        SSS_PARAMETER_SIGMA_A => MediumParameter::SigmaA,
        SSS_PARAMETER_SIGMA_S => MediumParameter::SigmaS,
        SSS_PARAMETER_G => MediumParameter::G,
        SSS_PARAMETER_ETA => MediumParameter::Eta,
        SSS_PARAMETER_CORE_DEPTH_FACTOR => MediumParameter::CoreDepthFactor,
        _ => return None,
    })
}

fn diffuse_fresnel_of(code: u32) -> Result<DiffuseFresnel, Rejection> {
    match code {
        SSS_DIFFUSE_FRESNEL_FIT => Ok(DiffuseFresnel::Fit),
        SSS_DIFFUSE_FRESNEL_EXACT => Ok(DiffuseFresnel::Exact),
        _ => Err(Rejection::DiffuseFresnel(code)),
    }
}

/// The kernel's medium for `m`: `Medium::new`, then the F_dr variant and the core depth
/// factor where they are not the defaults.
pub(crate) fn rebuild(m: &SssMedium) -> Result<Medium, Rejection> {
    let mut medium = Medium::new(m.sigma_a, m.sigma_s, m.g, m.eta).map_err(Rejection::Kernel)?;
    let variant = diffuse_fresnel_of(m.diffuse_fresnel)?;
    if variant != DiffuseFresnel::Fit {
        medium = medium
            .with_diffuse_fresnel(variant)
            .map_err(Rejection::Kernel)?;
    }
    if m.core_depth_factor != 1.0 {
        medium = medium
            .with_core_depth_factor(m.core_depth_factor)
            .map_err(Rejection::Kernel)?;
    }
    Ok(medium)
}

/// The medium behind `p`: NULL or misaligned → [`SSS_ERR_NULL`], invalid → its status.
///
/// # Safety
/// `p` is NULL or points to a readable `SssMedium`.
pub(crate) unsafe fn read_medium(p: *const SssMedium) -> Result<Medium, SssStatus> {
    // SAFETY: the caller's contract, passed on.
    let m = unsafe { ptr::read(p) }.ok_or(SSS_ERR_NULL)?;
    rebuild(&m).map_err(Rejection::status)
}

fn record_of(medium: &Medium) -> SssMedium {
    SssMedium {
        sigma_a: medium.sigma_a(),
        sigma_s: medium.sigma_s(),
        g: medium.g(),
        eta: medium.eta(),
        core_depth_factor: medium.core_depth_factor(),
        diffuse_fresnel: match medium.diffuse_fresnel() {
            DiffuseFresnel::Fit => SSS_DIFFUSE_FRESNEL_FIT,
            DiffuseFresnel::Exact => SSS_DIFFUSE_FRESNEL_EXACT,
        },
    }
}

/// Writes the outcome of a construction: the medium (on success) and the error record.
///
/// # Safety
/// `out` is a usable `SssMedium` pointer (checked by the caller); `error` is NULL or
/// writable.
unsafe fn conclude(
    result: Result<Medium, Rejection>,
    out: *mut SssMedium,
    error: *mut SssMediumError,
) -> SssStatus {
    let (status, record) = match result {
        Ok(medium) => {
            // SAFETY: `out` was checked usable by the caller; writable by contract.
            unsafe { ptr::write(out, record_of(&medium)) };
            (SSS_OK, SssMediumError::default())
        }
        Err(rejection) => (rejection.status(), rejection.record()),
    };
    // SAFETY: `error` is NULL (skipped) or writable, the entry point's contract.
    unsafe { ptr::write(error, record) };
    status
}

/// Validates (σa, σs, g, η) and writes the medium to `*out` (with k = 1 and the F_dr fit).
///
/// Domain (method §1): σa, σs finite and ≥ 0 with σa + σs > 0; −1 < g < 1; η finite and
/// positive. On failure `*out` is not written; if `error` is not NULL it receives why (the
/// first bad parameter in the order σa, σs, g, η and its value), for
/// [`sss_medium_error_message`]; on success it receives `SSS_MEDIUM_VALID`.
///
/// Returns [`SSS_OK`]; [`SSS_ERR_NULL`] if `out` is NULL; [`SSS_ERR_NAN`] if the first bad
/// parameter is NaN; [`SSS_ERR_DOMAIN`] for any other invalid medium.
///
/// # Safety
/// `out` is NULL or writable as an `SssMedium`; `error` is NULL or writable as an
/// `SssMediumError`.
#[no_mangle]
pub unsafe extern "C" fn sss_medium_new(
    sigma_a: f32,
    sigma_s: f32,
    g: f32,
    eta: f32,
    out: *mut SssMedium,
    error: *mut SssMediumError,
) -> SssStatus {
    if !ptr::usable(out) {
        return SSS_ERR_NULL;
    }
    let result = Medium::new(sigma_a, sigma_s, g, eta).map_err(Rejection::Kernel);
    // SAFETY: `out` is usable (checked), `error` NULL or writable: this function's contract.
    unsafe { conclude(result, out, error) }
}

/// The medium `*medium` with the core depth set to `k` × ℓ' (method §6), written to `*out`
/// (which may be `medium` itself).
///
/// `k` must be finite and > 0 with k·ℓ' a positive normal f32; otherwise the status is
/// [`SSS_ERR_NAN`] or [`SSS_ERR_DOMAIN`] and `error` (if not NULL) names
/// `core_depth_factor`. An invalid `*medium` is reported the same way.
///
/// # Safety
/// `medium` is NULL or readable as an `SssMedium`; `out` is NULL or writable as one;
/// `error` is NULL or writable as an `SssMediumError`.
#[no_mangle]
pub unsafe extern "C" fn sss_medium_with_core_depth_factor(
    medium: *const SssMedium,
    k: f32,
    out: *mut SssMedium,
    error: *mut SssMediumError,
) -> SssStatus {
    // SAFETY: `medium` is NULL or readable (this function's contract).
    let Some(m) = (unsafe { ptr::read(medium) }) else {
        return SSS_ERR_NULL;
    };
    if !ptr::usable(out) {
        return SSS_ERR_NULL;
    }
    let result = rebuild(&m).and_then(|m| {
        if k == 1.0 && m.core_depth_factor() == 1.0 {
            return Ok(m);
        }
        m.with_core_depth_factor(k).map_err(Rejection::Kernel)
    });
    // SAFETY: `out` is usable (checked), `error` NULL or writable: this function's contract.
    unsafe { conclude(result, out, error) }
}

/// The medium `*medium` with the F_dr variant `variant` (`SSS_DIFFUSE_FRESNEL_FIT` or
/// `_EXACT`, method §4), written to `*out` (which may be `medium` itself). An unknown code
/// is [`SSS_ERR_DOMAIN`], and `error` names `diffuse_fresnel`.
///
/// # Safety
/// As for [`sss_medium_with_core_depth_factor`].
#[no_mangle]
pub unsafe extern "C" fn sss_medium_with_diffuse_fresnel(
    medium: *const SssMedium,
    variant: u32,
    out: *mut SssMedium,
    error: *mut SssMediumError,
) -> SssStatus {
    // SAFETY: `medium` is NULL or readable (this function's contract).
    let Some(m) = (unsafe { ptr::read(medium) }) else {
        return SSS_ERR_NULL;
    };
    if !ptr::usable(out) {
        return SSS_ERR_NULL;
    }
    let result = rebuild(&m).and_then(|m| {
        let variant = diffuse_fresnel_of(variant)?;
        m.with_diffuse_fresnel(variant).map_err(Rejection::Kernel)
    });
    // SAFETY: `out` is usable (checked), `error` NULL or writable: this function's contract.
    unsafe { conclude(result, out, error) }
}

/// Checks `*medium` as every function that takes it does; `error` (if not NULL) receives
/// why it is invalid, or `SSS_MEDIUM_VALID`.
///
/// # Safety
/// `medium` is NULL or readable as an `SssMedium`; `error` is NULL or writable as an
/// `SssMediumError`.
#[no_mangle]
pub unsafe extern "C" fn sss_medium_validate(
    medium: *const SssMedium,
    error: *mut SssMediumError,
) -> SssStatus {
    // SAFETY: `medium` is NULL or readable (this function's contract).
    let Some(m) = (unsafe { ptr::read(medium) }) else {
        return SSS_ERR_NULL;
    };
    let (status, record) = match rebuild(&m) {
        Ok(_) => (SSS_OK, SssMediumError::default()),
        Err(rejection) => (rejection.status(), rejection.record()),
    };
    // SAFETY: `error` is NULL (skipped) or writable (this function's contract).
    unsafe { ptr::write(error, record) };
    status
}

/// Writes the derived quantities of `*medium` (method §1) to `*out`.
///
/// # Safety
/// `medium` is NULL or readable as an `SssMedium`; `out` is NULL or writable as an
/// `SssMediumDerived`.
#[no_mangle]
pub unsafe extern "C" fn sss_medium_derived(
    medium: *const SssMedium,
    out: *mut SssMediumDerived,
) -> SssStatus {
    if !ptr::usable(out) {
        return SSS_ERR_NULL;
    }
    // SAFETY: `medium` is NULL or readable (this function's contract).
    let m = match unsafe { read_medium(medium) } {
        Ok(m) => m,
        Err(status) => return status,
    };
    let derived = SssMediumDerived {
        sigma_t: m.sigma_t(),
        albedo: m.albedo(),
        reduced_sigma_s: m.reduced_sigma_s(),
        reduced_sigma_t: m.reduced_sigma_t(),
        reduced_albedo: m.reduced_albedo(),
        mean_free_path: m.mean_free_path(),
        transport_mfp: m.transport_mfp(),
        diffusion_coefficient: m.diffusion_coefficient(),
        sigma_tr: m.sigma_tr(),
        diffuse_fresnel_reflectance: m.diffuse_fresnel_reflectance(),
        boundary_a: m.boundary_a(),
        core_depth: m.core_depth(),
    };
    // SAFETY: `out` is usable (checked) and writable (this function's contract).
    unsafe { ptr::write(out, derived) };
    SSS_OK
}

/// Writes the one-line explanation of `*error` into `buf` (the kernel's `MediumError`
/// text: the parameter, the value given and the domain expected, e.g. `invalid g = 1:
/// expected a finite number with -1 < g < 1`), with `snprintf` semantics: at most `len −
/// 1` bytes and a terminating NUL (nothing if `len` is 0 or `buf` is NULL). Returns the
/// length of the whole message, without the NUL, so that a return value ≥ `len` means it
/// was cut short.
///
/// `SSS_MEDIUM_VALID` gives `valid medium`; a NULL `error` gives `no error record`; a
/// record with an unknown kind or parameter gives `unknown medium error`.
///
/// # Safety
/// `error` is NULL or readable as an `SssMediumError`; `buf` is NULL or writable for `len`
/// bytes.
#[no_mangle]
pub unsafe extern "C" fn sss_medium_error_message(
    error: *const SssMediumError,
    buf: *mut c_char,
    len: usize,
) -> usize {
    // SAFETY: `buf` is NULL or writable for `len` bytes (this function's contract).
    let mut text = unsafe { TextBuffer::new(buf, len) };
    // SAFETY: `error` is NULL or readable (this function's contract).
    match unsafe { ptr::read(error) } {
        None => text.write_bytes(b"no error record"),
        Some(e) => write_medium_error(&mut text, &e),
    }
    text.finish()
}

fn write_medium_error(text: &mut TextBuffer, e: &SssMediumError) {
    let kernel = match (e.kind, e.parameter) {
        (SSS_MEDIUM_VALID, _) => return text.write_bytes(b"valid medium"),
        (SSS_MEDIUM_INVALID, SSS_PARAMETER_DIFFUSE_FRESNEL) => {
            // Written as an integer code: the value field holds the code given.
            let _ = write!(
                text,
                "invalid diffuse_fresnel = {}: expected SSS_DIFFUSE_FRESNEL_FIT (0) or \
                 SSS_DIFFUSE_FRESNEL_EXACT (1)",
                e.value
            );
            return;
        }
        (SSS_MEDIUM_INVALID, p) => match parameter_of(p) {
            Some(parameter) => MediumError::Invalid {
                parameter,
                value: e.value,
            },
            None => return text.write_bytes(b"unknown medium error"),
        },
        (SSS_MEDIUM_ZERO_EXTINCTION, _) => MediumError::ZeroExtinction,
        (SSS_MEDIUM_OVERFLOW, _) => MediumError::Overflow,
        _ => return text.write_bytes(b"unknown medium error"),
    };
    let _ = write!(text, "{kernel}");
}
