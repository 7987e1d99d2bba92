//! The Jensen dipole R_d of a medium, the corrected dipole R_da of the hybrid, and the
//! unit-power pairs behind both (method §5–6).

use sss_kernel::dipole::{Dipole, DipolePair, DipoleTerm, RadiusSample};
use sss_kernel::hybrid::rda;

use crate::medium::{read_medium, rebuild, Rejection, SssMedium};
use crate::ptr;
use crate::status::{SssStatus, SSS_ERR_DOMAIN, SSS_ERR_NULL, SSS_OK};
use crate::types::{check_f32, check_f64, check_xi};

/// [`SssRadiusSample::term`]: the real source.
pub const SSS_TERM_REAL: u32 = 0;
/// [`SssRadiusSample::term`]: the virtual (image) source.
pub const SSS_TERM_VIRTUAL: u32 = 1;

/// A radius sampled exactly from a dipole's radial profile, with its densities.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct SssRadiusSample {
    /// The distance r from the centre on the surface, ≥ 0.
    pub radius: f32,
    /// The pdf of r per unit length.
    pub pdf: f32,
    /// The pdf per unit area of the surface point at distance r (uniform angle).
    pub area_pdf: f32,
    /// The term that was inverted: `SSS_TERM_REAL` or `SSS_TERM_VIRTUAL`.
    pub term: u32,
}

impl From<RadiusSample> for SssRadiusSample {
    fn from(s: RadiusSample) -> Self {
        Self {
            radius: s.radius,
            pdf: s.pdf,
            area_pdf: s.area_pdf,
            term: match s.term {
                DipoleTerm::Real => SSS_TERM_REAL,
                DipoleTerm::Virtual => SSS_TERM_VIRTUAL,
            },
        }
    }
}

/// [`SssDipolePair::kind`]: the Jensen dipole's unit-power pair at (ℓ', ℓ' + 4AD), so that
/// R_d = α' × this pair.
pub const SSS_PAIR_JENSEN: u32 = 0;
/// [`SssDipolePair::kind`]: the corrected dipole R_da of a source at depth `z_ra`, the pair
/// (z_ra, z_ra + 4AD) without α' (α' is carried by the path weight w_iso).
pub const SSS_PAIR_CORRECTED: u32 = 1;

/// A unit-power pair of isotropic point sources below a surface point (method §5), as the
/// caller holds it: the medium, which pair, and for the corrected pair its depth. Made by
/// [`sss_dipole_pair`] or [`sss_dipole_corrected`]; every `sss_pair_*` function rebuilds
/// the kernel's `DipolePair` from `medium`, `kind` and `z_ra` (so it is validated again),
/// and the remaining fields are for the caller to read.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SssDipolePair {
    /// The medium.
    pub medium: SssMedium,
    /// `SSS_PAIR_JENSEN` or `SSS_PAIR_CORRECTED`.
    pub kind: u32,
    /// For `SSS_PAIR_CORRECTED`: z_ra, the real source's depth, finite and ≥ 0 (0 makes the
    /// real term a point mass at r = 0). Ignored for `SSS_PAIR_JENSEN`.
    pub z_ra: f32,
    /// σtr [1/length] (read-only).
    pub sigma_tr: f64,
    /// The real source's depth \[length\] (read-only).
    pub z_r: f64,
    /// The virtual source's depth \[length\] (read-only).
    pub z_v: f64,
    /// The probability of sampling the real term (read-only).
    pub p_real: f64,
    /// The probability of sampling the virtual term (read-only).
    pub p_virtual: f64,
}

/// A radius r ∈ [0, +∞] (NaN → NAN, negative → DOMAIN).
fn check_radius(r: f32) -> Result<(), SssStatus> {
    check_f32(r, r >= 0.0)
}

fn check_radius64(r: f64) -> Result<(), SssStatus> {
    check_f64(r, r >= 0.0)
}

/// A source depth z ∈ [0, ∞).
fn check_depth(z: f32) -> Result<(), SssStatus> {
    check_f32(z, z.is_finite() && z >= 0.0)
}

/// The kernel's pair for `p`.
fn pair_of(p: &SssDipolePair) -> Result<DipolePair, SssStatus> {
    let medium = rebuild(&p.medium).map_err(Rejection::status)?;
    let dipole = Dipole::new(&medium);
    match p.kind {
        SSS_PAIR_JENSEN => Ok(*dipole.pair()),
        SSS_PAIR_CORRECTED => {
            check_depth(p.z_ra)?;
            Ok(dipole.corrected(p.z_ra))
        }
        _ => Err(SSS_ERR_DOMAIN),
    }
}

fn record_of(medium: SssMedium, kind: u32, z_ra: f32, pair: &DipolePair) -> SssDipolePair {
    SssDipolePair {
        medium,
        kind,
        z_ra,
        sigma_tr: pair.sigma_tr(),
        z_r: pair.z_r(),
        z_v: pair.z_v(),
        p_real: pair.p_real(),
        p_virtual: pair.p_virtual(),
    }
}

/// Runs `f` on the dipole of `*medium` after `check`, and writes its value to `*out`.
///
/// # Safety
/// `medium` is NULL or readable as an `SssMedium`; `out` is NULL or writable as a `T`.
unsafe fn with_dipole<T: Copy>(
    medium: *const SssMedium,
    out: *mut T,
    check: Result<(), SssStatus>,
    f: impl FnOnce(&Dipole) -> T,
) -> SssStatus {
    if !ptr::usable(out) {
        return SSS_ERR_NULL;
    }
    // SAFETY: `medium` is NULL or readable (the caller's contract).
    let medium = match unsafe { read_medium(medium) } {
        Ok(m) => m,
        Err(status) => return status,
    };
    if let Err(status) = check {
        return status;
    }
    let value = f(&Dipole::new(&medium));
    // SAFETY: `out` is usable (checked) and writable (the caller's contract).
    unsafe { ptr::write(out, value) };
    SSS_OK
}

/// Runs `f` on the pair `*pair` after `check`, and writes its value to `*out`.
///
/// # Safety
/// `pair` is NULL or readable as an `SssDipolePair`; `out` is NULL or writable as a `T`.
unsafe fn with_pair<T: Copy>(
    pair: *const SssDipolePair,
    out: *mut T,
    check: Result<(), SssStatus>,
    f: impl FnOnce(&DipolePair) -> T,
) -> SssStatus {
    if !ptr::usable(out) {
        return SSS_ERR_NULL;
    }
    // SAFETY: `pair` is NULL or readable (the caller's contract).
    let Some(p) = (unsafe { ptr::read(pair) }) else {
        return SSS_ERR_NULL;
    };
    let pair = match pair_of(&p) {
        Ok(pair) => pair,
        Err(status) => return status,
    };
    if let Err(status) = check {
        return status;
    }
    let value = f(&pair);
    // SAFETY: `out` is usable (checked) and writable (the caller's contract).
    unsafe { ptr::write(out, value) };
    SSS_OK
}

/// R_d(r), the Jensen dipole's diffuse reflectance per unit area at distance `r` ≥ 0
/// (method §5; +∞ gives 0), written to `*out`.
///
/// # Safety
/// `medium` is NULL or readable as an `SssMedium`; `out` is NULL or writable as a `float`.
#[no_mangle]
pub unsafe extern "C" fn sss_dipole_rd(
    medium: *const SssMedium,
    r: f32,
    out: *mut f32,
) -> SssStatus {
    // SAFETY: this function's contract, passed on.
    unsafe { with_dipole(medium, out, check_radius(r), |d| d.rd(r)) }
}

/// The exact integral of R_d over the ring [r_a, r_b) (r_b = +∞ for the tail; oriented,
/// ≤ 0, if r_a > r_b), written to `*out`.
///
/// # Safety
/// `medium` is NULL or readable as an `SssMedium`; `out` is NULL or writable as a `double`.
#[no_mangle]
pub unsafe extern "C" fn sss_dipole_rd_ring(
    medium: *const SssMedium,
    r_a: f32,
    r_b: f32,
    out: *mut f64,
) -> SssStatus {
    let check = check_radius(r_a).and(check_radius(r_b));
    // SAFETY: this function's contract, passed on.
    unsafe { with_dipole(medium, out, check, |d| d.rd_ring(r_a, r_b)) }
}

/// The total diffuse reflectance of the Jensen dipole (method §5's closed form), written
/// to `*out`.
///
/// # Safety
/// `medium` is NULL or readable as an `SssMedium`; `out` is NULL or writable as a `double`.
#[no_mangle]
pub unsafe extern "C" fn sss_dipole_rd_total(medium: *const SssMedium, out: *mut f64) -> SssStatus {
    // SAFETY: this function's contract, passed on.
    unsafe { with_dipole(medium, out, Ok(()), Dipole::rd_total) }
}

/// Samples a radius exactly from R_d's normalised profile: `xi_term` picks the term,
/// `xi_radius` inverts its CDF (both in [0, 1)); written to `*out`.
///
/// # Safety
/// `medium` is NULL or readable as an `SssMedium`; `out` is NULL or writable as an
/// `SssRadiusSample`.
#[no_mangle]
pub unsafe extern "C" fn sss_dipole_sample_radius(
    medium: *const SssMedium,
    xi_term: f32,
    xi_radius: f32,
    out: *mut SssRadiusSample,
) -> SssStatus {
    let check = check_xi(xi_term).and(check_xi(xi_radius));
    // SAFETY: this function's contract, passed on.
    unsafe {
        with_dipole(medium, out, check, |d| {
            d.sample_radius(xi_term, xi_radius).into()
        })
    }
}

/// R_da(r; z_ra), the corrected dipole of Li et al. 2005 (method §6): the response at
/// surface distance `r` ≥ 0 to a unit-power isotropic source at depth `z_ra` ≥ 0 (finite),
/// without α'; written to `*out`.
///
/// # Safety
/// `medium` is NULL or readable as an `SssMedium`; `out` is NULL or writable as a `float`.
#[no_mangle]
pub unsafe extern "C" fn sss_rda(
    medium: *const SssMedium,
    r: f32,
    z_ra: f32,
    out: *mut f32,
) -> SssStatus {
    let check = check_radius(r).and(check_depth(z_ra));
    // SAFETY: this function's contract, passed on.
    unsafe { with_dipole(medium, out, check, |d| rda(d, r, z_ra)) }
}

/// The Jensen dipole's unit-power pair (`SSS_PAIR_JENSEN`), written to `*out`.
///
/// # Safety
/// `medium` is NULL or readable as an `SssMedium`; `out` is NULL or writable as an
/// `SssDipolePair`.
#[no_mangle]
pub unsafe extern "C" fn sss_dipole_pair(
    medium: *const SssMedium,
    out: *mut SssDipolePair,
) -> SssStatus {
    // SAFETY: this function's contract, passed on.
    unsafe { make_pair(medium, SSS_PAIR_JENSEN, 0.0, out) }
}

/// The corrected pair of a source at depth `z_ra` (finite, ≥ 0; `SSS_PAIR_CORRECTED`),
/// written to `*out`: what the hybrid hands a switched path's weight to.
///
/// # Safety
/// `medium` is NULL or readable as an `SssMedium`; `out` is NULL or writable as an
/// `SssDipolePair`.
#[no_mangle]
pub unsafe extern "C" fn sss_dipole_corrected(
    medium: *const SssMedium,
    z_ra: f32,
    out: *mut SssDipolePair,
) -> SssStatus {
    // SAFETY: this function's contract, passed on.
    unsafe { make_pair(medium, SSS_PAIR_CORRECTED, z_ra, out) }
}

/// # Safety
/// As for [`sss_dipole_corrected`].
unsafe fn make_pair(
    medium: *const SssMedium,
    kind: u32,
    z_ra: f32,
    out: *mut SssDipolePair,
) -> SssStatus {
    if !ptr::usable(out) {
        return SSS_ERR_NULL;
    }
    // SAFETY: `medium` is NULL or readable (the caller's contract).
    let Some(m) = (unsafe { ptr::read(medium) }) else {
        return SSS_ERR_NULL;
    };
    let request = SssDipolePair {
        medium: m,
        kind,
        z_ra,
        sigma_tr: 0.0,
        z_r: 0.0,
        z_v: 0.0,
        p_real: 0.0,
        p_virtual: 0.0,
    };
    let record = match pair_of(&request) {
        Ok(pair) => record_of(m, kind, z_ra, &pair),
        Err(status) => return status,
    };
    // SAFETY: `out` is usable (checked) and writable (the caller's contract).
    unsafe { ptr::write(out, record) };
    SSS_OK
}

/// The pair's surface density `G_{z_r}(r) + G_{z_v}(r)` at distance `r` ≥ 0 (per unit
/// area), written to `*out`.
///
/// # Safety
/// `pair` is NULL or readable as an `SssDipolePair`; `out` is NULL or writable as a
/// `double`.
#[no_mangle]
pub unsafe extern "C" fn sss_pair_eval(
    pair: *const SssDipolePair,
    r: f64,
    out: *mut f64,
) -> SssStatus {
    // SAFETY: this function's contract, passed on.
    unsafe { with_pair(pair, out, check_radius64(r), |p| p.eval(r)) }
}

/// The exact integral of the pair's density over the ring [r_a, r_b) (r_b = +∞ for the
/// tail; oriented if r_a > r_b), written to `*out`.
///
/// # Safety
/// `pair` is NULL or readable as an `SssDipolePair`; `out` is NULL or writable as a
/// `double`.
#[no_mangle]
pub unsafe extern "C" fn sss_pair_ring(
    pair: *const SssDipolePair,
    r_a: f64,
    r_b: f64,
    out: *mut f64,
) -> SssStatus {
    let check = check_radius64(r_a).and(check_radius64(r_b));
    // SAFETY: this function's contract, passed on.
    unsafe { with_pair(pair, out, check, |p| p.ring(r_a, r_b)) }
}

/// The pair's integral over the whole surface, `(e^(−σtr z_r) + e^(−σtr z_v)) / 2`,
/// written to `*out`.
///
/// # Safety
/// `pair` is NULL or readable as an `SssDipolePair`; `out` is NULL or writable as a
/// `double`.
#[no_mangle]
pub unsafe extern "C" fn sss_pair_total(pair: *const SssDipolePair, out: *mut f64) -> SssStatus {
    // SAFETY: this function's contract, passed on.
    unsafe { with_pair(pair, out, Ok(()), DipolePair::total) }
}

/// The pair's normalised radial CDF P(R < r) at `r` ≥ 0, written to `*out`.
///
/// # Safety
/// `pair` is NULL or readable as an `SssDipolePair`; `out` is NULL or writable as a
/// `double`.
#[no_mangle]
pub unsafe extern "C" fn sss_pair_cdf(
    pair: *const SssDipolePair,
    r: f64,
    out: *mut f64,
) -> SssStatus {
    // SAFETY: this function's contract, passed on.
    unsafe { with_pair(pair, out, check_radius64(r), |p| p.cdf(r)) }
}

/// Samples a radius exactly from the pair's normalised profile (`xi_term`, `xi_radius` in
/// [0, 1)), written to `*out`.
///
/// # Safety
/// `pair` is NULL or readable as an `SssDipolePair`; `out` is NULL or writable as an
/// `SssRadiusSample`.
#[no_mangle]
pub unsafe extern "C" fn sss_pair_sample_radius(
    pair: *const SssDipolePair,
    xi_term: f32,
    xi_radius: f32,
    out: *mut SssRadiusSample,
) -> SssStatus {
    let check = check_xi(xi_term).and(check_xi(xi_radius));
    // SAFETY: this function's contract, passed on.
    unsafe {
        with_pair(pair, out, check, |p| {
            p.sample_radius(xi_term, xi_radius).into()
        })
    }
}
