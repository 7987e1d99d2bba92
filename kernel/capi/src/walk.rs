//! The photon walk, its configuration, start, tally callbacks and summary, and the entry
//! helpers (refraction in, the pencil beam).

use core::cell::Cell;
use core::ffi::c_void;

use sss_kernel::flight::transmittance;
use sss_kernel::frame::unit_or_z;
use sss_kernel::fresnel::fresnel_transmittance;
use sss_kernel::geometry::SurfacePoint;
use sss_kernel::hybrid::{IsotropicSource, SourcePlacement};
use sss_kernel::walk::{
    photon_walk, refract_in, Absorption, Ledger, Method, Outcome, PathStart, Tally, WalkConfig,
    WalkSummary,
};
use sss_kernel::Vec3;

use crate::medium::{read_medium, SssMedium};
use crate::ptr;
use crate::status::{
    SssStatus, SSS_ERR_CALLBACK, SSS_ERR_DOMAIN, SSS_ERR_NULL, SSS_ERR_SIZE, SSS_OK,
};
use crate::stream::{load, store, SssStream};
use crate::surface::SssSurface;
use crate::types::{check_f32, check_f64, check_finite, check_unit, SssSurfacePoint, SssVec3};

/// [`SssWalkConfig::method`]: pure Monte Carlo.
pub const SSS_METHOD_MONTE_CARLO: u32 = 0;
/// [`SssWalkConfig::method`]: the hybrid with the paper's source placement (centred on the
/// entry point).
pub const SSS_METHOD_HYBRID_PAPER: u32 = 1;
/// [`SssWalkConfig::method`]: the hybrid with the source's dipole centred on the surface
/// point nearest to it (needs the surface's closest point).
pub const SSS_METHOD_HYBRID_NEAREST: u32 = 2;

/// [`SssWalkConfig::absorption`]: implicit capture with Russian roulette (the default).
pub const SSS_ABSORPTION_IMPLICIT: u32 = 0;
/// [`SssWalkConfig::absorption`]: analog absorption.
pub const SSS_ABSORPTION_ANALOG: u32 = 1;

/// The knobs of a walk (method §6, "Path bounds"); [`sss_walk_config_default`] fills the
/// kernel's defaults.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SssWalkConfig {
    /// `SSS_METHOD_MONTE_CARLO`, `SSS_METHOD_HYBRID_PAPER` or `SSS_METHOD_HYBRID_NEAREST`.
    pub method: u32,
    /// `SSS_ABSORPTION_IMPLICIT` or `SSS_ABSORPTION_ANALOG`.
    pub absorption: u32,
    /// The most scattering events, and separately the most boundary reflections, a path
    /// may make before it ends as truncated (default 100 000): the bound on the work of
    /// every walk, whatever its callbacks answer.
    pub max_events: u32,
    /// Roulette plays below this fraction of the starting weight (finite, ≥ 0; default
    /// 1e-4).
    pub roulette_threshold: f32,
    /// The probability that a path survives roulette, in (0, 1] (default 0.1).
    pub roulette_survival: f32,
}

/// Where and how a path starts inside the medium: the entry point on the surface with its
/// outward unit normal (`distance` unused), the unit propagation direction into the
/// medium, and the weight that got in (finite, ≥ 0).
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SssPathStart {
    /// x_e and its outward unit normal.
    pub entry: SssSurfacePoint,
    /// The unit propagation direction inside the medium.
    pub direction: SssVec3,
    /// w_in, the weight that entered.
    pub weight: f32,
}

/// How outside light enters through a smooth boundary: the refracted direction, F_t and
/// F_r = 1 − F_t.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct SssRefraction {
    /// The unit propagation direction inside the medium.
    pub direction: SssVec3,
    /// F_t(η, cos_i), the weight factor of the path that gets in.
    pub transmittance: f32,
    /// F_r(η, cos_i), reflected specularly.
    pub specular: f32,
}

/// An isotropic source that replaced a switched path (hybrid): what the tally's
/// `on_switch` receives.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct SssIsotropicSource {
    /// p_iso, the source position inside the medium.
    pub position: SssVec3,
    /// The dipole's centre on the surface (the entry point, or the nearest point).
    pub centre: SssVec3,
    /// The outward unit normal at `centre`.
    pub normal: SssVec3,
    /// z_ra, the real source's depth for R_da (> 0): [`crate::sss_dipole_corrected`] of it
    /// is the source's unit-power pair.
    pub depth: f32,
    /// w_iso, the power handed to the dipole.
    pub weight: f32,
    /// m, the number of scattering events before the switch.
    pub events: u32,
}

impl From<&IsotropicSource> for SssIsotropicSource {
    fn from(s: &IsotropicSource) -> Self {
        Self {
            position: s.position.into(),
            centre: s.centre.into(),
            normal: s.normal.into(),
            depth: s.depth,
            weight: s.weight,
            events: s.events,
        }
    }
}

/// The path left the medium at `point` with outside direction `direction` and `weight`.
pub type SssExitFn = Option<
    unsafe extern "C" fn(user: *mut c_void, point: SssVec3, direction: SssVec3, weight: f32),
>;
/// The path switched to an isotropic source (hybrid only); `*source` lives for the call.
pub type SssSwitchFn =
    Option<unsafe extern "C" fn(user: *mut c_void, source: *const SssIsotropicSource)>;
/// `weight` was absorbed at the event `point`.
pub type SssAbsorbFn = Option<unsafe extern "C" fn(user: *mut c_void, point: SssVec3, weight: f32)>;
/// Russian roulette at `point` changed the weight from `before` to `after` (0: killed).
pub type SssRouletteFn =
    Option<unsafe extern "C" fn(user: *mut c_void, point: SssVec3, before: f32, after: f32)>;
/// The path reached the event bound at `point` with `weight` left.
pub type SssTruncateFn =
    Option<unsafe extern "C" fn(user: *mut c_void, point: SssVec3, weight: f32)>;

/// What a walk reports, event by event (the kernel's `Tally`): every callback may be NULL
/// (not recorded), and a NULL table records nothing. `size` must be `sizeof(SssTally)`.
/// Each is called with `user` as its first argument, on the calling thread, in the order
/// the events happen.
#[repr(C)]
#[derive(Clone, Copy, Debug)]
pub struct SssTally {
    /// `sizeof(SssTally)`.
    pub size: u32,
    /// Passed to every callback as is.
    pub user: *mut c_void,
    /// The path left the medium.
    pub on_exit: SssExitFn,
    /// The path switched to an isotropic source.
    pub on_switch: SssSwitchFn,
    /// Weight was absorbed.
    pub on_absorb: SssAbsorbFn,
    /// Roulette changed the weight.
    pub on_roulette: SssRouletteFn,
    /// The path was truncated.
    pub on_truncate: SssTruncateFn,
}

/// [`SssWalkSummary::outcome`]: the path left the medium.
pub const SSS_OUTCOME_EXITED: u32 = 1;
/// [`SssWalkSummary::outcome`]: absorbed (analog absorption).
pub const SSS_OUTCOME_ABSORBED: u32 = 2;
/// [`SssWalkSummary::outcome`]: killed by Russian roulette.
pub const SSS_OUTCOME_ROULETTED: u32 = 3;
/// [`SssWalkSummary::outcome`]: switched to an isotropic source (hybrid).
pub const SSS_OUTCOME_SWITCHED: u32 = 4;
/// [`SssWalkSummary::outcome`]: reached the event bound.
pub const SSS_OUTCOME_TRUNCATED: u32 = 5;

/// Where one path's weight went; the books balance to rounding:
/// `exited + absorbed + dipole + truncated + roulette = incident`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct SssLedger {
    /// w_in, the weight that entered.
    pub incident: f64,
    /// Weight that left through the surface.
    pub exited: f64,
    /// Weight absorbed in the medium.
    pub absorbed: f64,
    /// Weight handed to the dipole (w_iso).
    pub dipole: f64,
    /// Weight left when the path hit the event bound.
    pub truncated: f64,
    /// Net weight removed by roulette.
    pub roulette: f64,
}

/// What a walk did.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct SssWalkSummary {
    /// Scattering events sampled, the switching event included.
    pub events: u32,
    /// Boundary reflections.
    pub reflections: u32,
    /// `SSS_OUTCOME_*`.
    pub outcome: u32,
    /// How many callback answers were outside their contract and replaced (the walk then
    /// returns `SSS_ERR_CALLBACK`).
    pub callback_faults: u32,
    /// Where the weight went.
    pub ledger: SssLedger,
}

impl SssWalkSummary {
    pub(crate) fn of(s: &WalkSummary, faults: u32) -> Self {
        let l = &s.ledger;
        Self {
            events: s.events,
            reflections: s.reflections,
            outcome: match s.outcome {
                Outcome::Exited => SSS_OUTCOME_EXITED,
                Outcome::Absorbed => SSS_OUTCOME_ABSORBED,
                Outcome::Rouletted => SSS_OUTCOME_ROULETTED,
                Outcome::Switched => SSS_OUTCOME_SWITCHED,
                Outcome::Truncated => SSS_OUTCOME_TRUNCATED,
            },
            callback_faults: faults,
            ledger: SssLedger {
                incident: l.incident,
                exited: l.exited,
                absorbed: l.absorbed,
                dipole: l.dipole,
                truncated: l.truncated,
                roulette: l.roulette,
            },
        }
    }
}

/// The status of a finished walk.
pub(crate) fn walk_status(faults: u32) -> SssStatus {
    if faults == 0 {
        SSS_OK
    } else {
        SSS_ERR_CALLBACK
    }
}

/// The kernel's configuration for `c`, checked.
pub(crate) fn config_of(c: &SssWalkConfig) -> Result<WalkConfig, SssStatus> {
    let method = match c.method {
        SSS_METHOD_MONTE_CARLO => Method::MonteCarlo,
        SSS_METHOD_HYBRID_PAPER => Method::Hybrid(SourcePlacement::Paper),
        SSS_METHOD_HYBRID_NEAREST => Method::Hybrid(SourcePlacement::Nearest),
        _ => return Err(SSS_ERR_DOMAIN),
    };
    let absorption = match c.absorption {
        SSS_ABSORPTION_IMPLICIT => Absorption::Implicit,
        SSS_ABSORPTION_ANALOG => Absorption::Analog,
        _ => return Err(SSS_ERR_DOMAIN),
    };
    let (t, s) = (c.roulette_threshold, c.roulette_survival);
    check_f32(t, t.is_finite() && t >= 0.0)?;
    check_f32(s, s > 0.0 && s <= 1.0)?;
    Ok(WalkConfig {
        method,
        absorption,
        max_events: c.max_events,
        roulette_threshold: t,
        roulette_survival: s,
    })
}

/// The kernel's start for `s`, checked.
pub(crate) fn start_of(s: &SssPathStart) -> Result<PathStart, SssStatus> {
    check_finite(s.entry.point)?;
    check_unit(s.entry.normal)?;
    check_unit(s.direction)?;
    check_f32(s.weight, s.weight.is_finite() && s.weight >= 0.0)?;
    Ok(PathStart {
        entry: SurfacePoint {
            point: s.entry.point.into(),
            normal: s.entry.normal.into(),
            distance: 0.0,
        },
        direction: s.direction.into(),
        weight: s.weight,
    })
}

fn start_record(s: &PathStart) -> SssPathStart {
    SssPathStart {
        entry: s.entry.into(),
        direction: s.direction.into(),
        weight: s.weight,
    }
}

/// The host's tally.
pub(crate) struct CTally(pub(crate) Option<SssTally>);

impl CTally {
    /// The tally behind `p` (NULL: none), its size checked.
    ///
    /// # Safety
    /// `p` is NULL or readable as an `SssTally`.
    pub(crate) unsafe fn read(p: *const SssTally) -> Result<Self, SssStatus> {
        if p.is_null() {
            return Ok(Self(None));
        }
        // SAFETY: the caller's contract, passed on.
        let t = unsafe { ptr::read(p) }.ok_or(SSS_ERR_NULL)?;
        if t.size as usize != core::mem::size_of::<SssTally>() {
            return Err(SSS_ERR_SIZE);
        }
        Ok(Self(Some(t)))
    }
}

// SAFETY (for every call below): each function pointer is NULL (skipped) or a function of
// its declared signature, the contract of the walk entry point that read the table.
impl Tally for CTally {
    fn exit(&mut self, point: Vec3, direction: Vec3, weight: f32) {
        if let Some(t) = &self.0 {
            if let Some(f) = t.on_exit {
                // SAFETY: see above.
                unsafe { f(t.user, point.into(), direction.into(), weight) };
            }
        }
    }
    fn switch(&mut self, source: &IsotropicSource) {
        if let Some(t) = &self.0 {
            if let Some(f) = t.on_switch {
                let s = SssIsotropicSource::from(source);
                // SAFETY: see above; `s` is a live local for the call.
                unsafe { f(t.user, &s) };
            }
        }
    }
    fn absorb(&mut self, point: Vec3, weight: f32) {
        if let Some(t) = &self.0 {
            if let Some(f) = t.on_absorb {
                // SAFETY: see above.
                unsafe { f(t.user, point.into(), weight) };
            }
        }
    }
    fn roulette(&mut self, point: Vec3, before: f32, after: f32) {
        if let Some(t) = &self.0 {
            if let Some(f) = t.on_roulette {
                // SAFETY: see above.
                unsafe { f(t.user, point.into(), before, after) };
            }
        }
    }
    fn truncate(&mut self, point: Vec3, weight: f32) {
        if let Some(t) = &self.0 {
            if let Some(f) = t.on_truncate {
                // SAFETY: see above.
                unsafe { f(t.user, point.into(), weight) };
            }
        }
    }
}

/// The inputs every walk shares, read and checked.
pub(crate) struct WalkInputs {
    pub(crate) medium: sss_kernel::Medium,
    pub(crate) surface: SssSurface,
    pub(crate) config: WalkConfig,
    pub(crate) start: PathStart,
    pub(crate) tally: CTally,
    pub(crate) stream: SssStream,
}

/// Reads and checks the inputs of a walk, in argument order; `stream` and `out` must be
/// usable.
///
/// # Safety
/// Each pointer is NULL or readable as its type.
pub(crate) unsafe fn read_inputs(
    medium: *const SssMedium,
    surface: *const SssSurface,
    config: *const SssWalkConfig,
    start: *const SssPathStart,
    tally: *const SssTally,
    stream: *const SssStream,
) -> Result<WalkInputs, SssStatus> {
    // SAFETY: each pointer is NULL or readable, the caller's contract (for every read
    // below).
    let medium = unsafe { read_medium(medium) }?;
    // SAFETY: as above.
    let surface = unsafe { ptr::read(surface) }.ok_or(SSS_ERR_NULL)?;
    // SAFETY: as above.
    let config = config_of(&unsafe { ptr::read(config) }.ok_or(SSS_ERR_NULL)?)?;
    // SAFETY: as above.
    let start = start_of(&unsafe { ptr::read(start) }.ok_or(SSS_ERR_NULL)?)?;
    // SAFETY: as above.
    let tally = unsafe { CTally::read(tally) }?;
    // SAFETY: as above.
    let stream = unsafe { ptr::read(stream) }.ok_or(SSS_ERR_NULL)?;
    Ok(WalkInputs {
        medium,
        surface,
        config,
        start,
        tally,
        stream,
    })
}

/// Writes the kernel's default configuration (implicit absorption, max_events 100 000,
/// roulette below 1e-4 with survival 0.1) with the given method to `*out`.
///
/// # Safety
/// `out` is NULL or writable as an `SssWalkConfig`.
#[no_mangle]
pub unsafe extern "C" fn sss_walk_config_default(
    method: u32,
    out: *mut SssWalkConfig,
) -> SssStatus {
    if !ptr::usable(out) {
        return SSS_ERR_NULL;
    }
    if method > SSS_METHOD_HYBRID_NEAREST {
        return SSS_ERR_DOMAIN;
    }
    let d = WalkConfig::default();
    let config = SssWalkConfig {
        method,
        absorption: SSS_ABSORPTION_IMPLICIT,
        max_events: d.max_events,
        roulette_threshold: d.roulette_threshold,
        roulette_survival: d.roulette_survival,
    };
    // SAFETY: `out` is usable (checked) and writable (this function's contract).
    unsafe { ptr::write(out, config) };
    SSS_OK
}

/// Traces one photon that entered the medium as `*start` says, through `*surface`,
/// reporting to `*tally` (NULL: nothing is recorded) and drawing from `*stream`, which is
/// left where the walk stopped drawing; the summary goes to `*out`.
///
/// The same walk, bit for bit, as `sss_kernel::walk::photon_walk` with the same medium,
/// surface answers, configuration, start and stream. Every argument is checked first
/// (`SSS_ERR_NULL`, `_NAN`, `_DOMAIN`, `_SIZE`; nothing is written and the stream is not
/// advanced). Returns `SSS_OK`, or `SSS_ERR_CALLBACK` if a surface callback answered
/// outside its contract (see `SssSurface`): the summary and the stream are written all the
/// same, and `callback_faults` counts the replaced answers.
///
/// # Safety
/// Each pointer is NULL or points to a valid object of its type (`stream` and `out`
/// writable); the callbacks of `*surface` and `*tally` are NULL or functions of their
/// declared types, which return normally.
#[no_mangle]
pub unsafe extern "C" fn sss_photon_walk(
    medium: *const SssMedium,
    surface: *const SssSurface,
    config: *const SssWalkConfig,
    start: *const SssPathStart,
    tally: *const SssTally,
    stream: *mut SssStream,
    out: *mut SssWalkSummary,
) -> SssStatus {
    if !ptr::usable(out) {
        return SSS_ERR_NULL;
    }
    // SAFETY: this function's contract, passed on.
    let inputs = match unsafe { read_inputs(medium, surface, config, start, tally, stream) } {
        Ok(inputs) => inputs,
        Err(status) => return status,
    };
    let WalkInputs {
        medium,
        surface,
        config,
        start,
        mut tally,
        stream: state,
    } = inputs;
    let faults = Cell::new(0);
    let hybrid = matches!(config.method, Method::Hybrid(_));
    let nearest = config.method == Method::Hybrid(SourcePlacement::Nearest);
    let surface = match surface.build(hybrid, nearest, &faults) {
        Ok(s) => s,
        Err(status) => return status,
    };
    let mut g = load(&state);
    let summary = photon_walk(&medium, &surface, &config, &start, &mut tally, &mut g);
    let faults = faults.get();
    // SAFETY: `stream` was read above, so it is non-null and aligned; writable (contract).
    unsafe { ptr::write(stream, store(&g)) };
    // SAFETY: `out` is usable (checked) and writable (contract).
    unsafe { ptr::write(out, SssWalkSummary::of(&summary, faults)) };
    walk_status(faults)
}

/// `incident − (exited + absorbed + dipole + truncated + roulette)`, 0 to rounding,
/// written to `*out`.
///
/// Every field must be finite, as in every ledger a walk writes: a NaN one is
/// `SSS_ERR_NAN`, an infinite one `SSS_ERR_DOMAIN` (nothing written).
///
/// # Safety
/// `ledger` is NULL or readable as an `SssLedger`; `out` is NULL or writable as a `double`.
#[no_mangle]
pub unsafe extern "C" fn sss_ledger_imbalance(
    ledger: *const SssLedger,
    out: *mut f64,
) -> SssStatus {
    if !ptr::usable(out) {
        return SSS_ERR_NULL;
    }
    // SAFETY: `ledger` is NULL or readable (this function's contract).
    let Some(l) = (unsafe { ptr::read(ledger) }) else {
        return SSS_ERR_NULL;
    };
    for x in [
        l.incident,
        l.exited,
        l.absorbed,
        l.dipole,
        l.truncated,
        l.roulette,
    ] {
        if let Err(status) = check_f64(x, x.is_finite()) {
            return status;
        }
    }
    let kernel = Ledger {
        incident: l.incident,
        exited: l.exited,
        absorbed: l.absorbed,
        dipole: l.dipole,
        truncated: l.truncated,
        roulette: l.roulette,
    };
    // SAFETY: `out` is usable (checked) and writable (contract).
    unsafe { ptr::write(out, kernel.imbalance()) };
    SSS_OK
}

/// How light arriving from outside along the unit `incident` (`incident · normal < 0`)
/// enters through a smooth boundary with outward unit `normal` and relative index `eta`
/// (finite, > 0): `sss_kernel::walk::refract_in`, written to `*out`.
///
/// # Safety
/// `out` is NULL or writable as an `SssRefraction`.
#[no_mangle]
pub unsafe extern "C" fn sss_refract_in(
    incident: SssVec3,
    normal: SssVec3,
    eta: f32,
    out: *mut SssRefraction,
) -> SssStatus {
    if !ptr::usable(out) {
        return SSS_ERR_NULL;
    }
    let check = check_unit(incident)
        .and(check_unit(normal))
        .and(check_f32(eta, eta.is_finite() && eta > 0.0));
    if let Err(status) = check {
        return status;
    }
    let r = refract_in(incident.into(), normal.into(), eta);
    let record = SssRefraction {
        direction: r.direction.into(),
        transmittance: r.transmittance,
        specular: r.specular,
    };
    // SAFETY: `out` is usable (checked) and writable (contract).
    unsafe { ptr::write(out, record) };
    SSS_OK
}

/// The pencil beam of E1: light along −z at normal incidence on the half-space z ≤ 0,
/// entering at the origin through a boundary of relative index `eta` (finite, > 0). Writes
/// the start to `*out` and, if `specular` is not NULL, the fraction F_r that does not get
/// in.
///
/// # Safety
/// `out` is NULL or writable as an `SssPathStart`; `specular` is NULL or writable as a
/// `float`.
#[no_mangle]
pub unsafe extern "C" fn sss_pencil_beam(
    eta: f32,
    out: *mut SssPathStart,
    specular: *mut f32,
) -> SssStatus {
    if !ptr::usable(out) {
        return SSS_ERR_NULL;
    }
    if let Err(status) = check_f32(eta, eta.is_finite() && eta > 0.0) {
        return status;
    }
    let (start, f_r) = PathStart::pencil_beam(eta);
    // SAFETY: `out` is usable (checked) and writable (contract).
    unsafe { ptr::write(out, start_record(&start)) };
    // SAFETY: `specular` is NULL (skipped) or writable (contract).
    unsafe { ptr::write(specular, f_r) };
    SSS_OK
}

/// `v` as a unit vector (`sss_kernel::frame::unit_or_z`: unchanged if already unit, +z if
/// zero), written to `*out`. A NaN component is `SSS_ERR_NAN`, an infinite one
/// `SSS_ERR_DOMAIN`.
///
/// # Safety
/// `out` is NULL or writable as an `SssVec3`.
#[no_mangle]
pub unsafe extern "C" fn sss_unit_or_z(v: SssVec3, out: *mut SssVec3) -> SssStatus {
    if !ptr::usable(out) {
        return SSS_ERR_NULL;
    }
    if let Err(status) = check_finite(v) {
        return status;
    }
    // SAFETY: `out` is usable (checked) and writable (contract).
    unsafe { ptr::write(out, unit_or_z(v.into()).into()) };
    SSS_OK
}

/// F_t(η, cos_i) = 1 − F_r, the Fresnel transmittance for a relative index `eta` that is
/// finite and positive and for `cos_i` ∈ [0, 1], written to `*out`.
///
/// # Safety
/// `out` is NULL or writable as a `float`.
#[no_mangle]
pub unsafe extern "C" fn sss_fresnel_transmittance(
    eta: f32,
    cos_i: f32,
    out: *mut f32,
) -> SssStatus {
    if !ptr::usable(out) {
        return SSS_ERR_NULL;
    }
    let check = check_f32(eta, eta.is_finite() && eta > 0.0)
        .and(check_f32(cos_i, (0.0..=1.0).contains(&cos_i)));
    if let Err(status) = check {
        return status;
    }
    // SAFETY: `out` is usable (checked) and writable (contract).
    unsafe { ptr::write(out, fresnel_transmittance(eta, cos_i)) };
    SSS_OK
}

/// e^(−σt t), the probability of a free flight longer than `t` (1 for t ≤ 0, and for
/// σt = 0 at any t, +∞ included), for `sigma_t` finite and ≥ 0 and `t` not NaN, written to
/// `*out`.
///
/// # Safety
/// `out` is NULL or writable as a `float`.
#[no_mangle]
pub unsafe extern "C" fn sss_transmittance(sigma_t: f32, t: f32, out: *mut f32) -> SssStatus {
    if !ptr::usable(out) {
        return SSS_ERR_NULL;
    }
    let check = check_f32(sigma_t, sigma_t.is_finite() && sigma_t >= 0.0).and(check_f32(t, true));
    if let Err(status) = check {
        return status;
    }
    let value = transmittance(sigma_t, t);
    // SAFETY: `out` is usable (checked) and writable (contract).
    unsafe { ptr::write(out, value) };
    SSS_OK
}
