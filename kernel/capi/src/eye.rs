//! The eye walk: next-event estimation through the host's light connection and, for the
//! hybrid, the uniform-diffuse hand-off (method §6–7).

use core::cell::Cell;
use core::ffi::c_void;

use rand_core::Rng;
use sss_kernel::dipole::Dipole;
use sss_kernel::exit::{ExitLobe, ExitWeight};
use sss_kernel::hybrid::{IsotropicSource, SourcePlacement};
use sss_kernel::incidence::IncidenceSampler;
use sss_kernel::walk::{
    eye_walk, Connection, EyeSummary, Handoff, Irradiance, LightSample, Method, PlanarHandoff,
    ProbeHandoff,
};
use sss_kernel::Vec3;

use crate::medium::SssMedium;
use crate::probe::{ProbeView, SssSegmentHitsFn};
use crate::ptr;
use crate::status::{SssStatus, SSS_ERR_DOMAIN, SSS_ERR_NULL, SSS_ERR_SIZE, SSS_OK};
use crate::stream::{SharedStream, SssStream};
use crate::surface::{fault, AnySurface, SssSurface};
use crate::types::{check_f32, check_f64, SssVec3};
use crate::walk::{
    read_inputs, walk_status, SssPathStart, SssTally, SssWalkConfig, SssWalkSummary, WalkInputs,
};

/// Light arriving at a point inside the medium, sampled for next-event estimation.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct SssLightSample {
    /// The unit propagation direction of the light at the point.
    pub direction: SssVec3,
    /// The incident radiance along `direction` divided by the sampling pdf (emission, the
    /// boundary's F_t, the attenuation inside the medium), finite and ≥ 0.
    pub value: f32,
}

/// Samples the light arriving at `point` inside the medium (next-event estimation):
/// returns 1 and writes the sample to `*out`, or 0 if no light arrives (shadowed, none).
/// It may draw from `*stream`, the walk's own stream (`sss_unit_f32` and the like), and
/// the walk continues from where it left the stream.
pub type SssSampleLightFn = Option<
    unsafe extern "C" fn(
        user: *mut c_void,
        point: SssVec3,
        stream: *mut SssStream,
        out: *mut SssLightSample,
    ) -> i32,
>;

/// E(x_i)·F_t at the surface point `point` with outward unit `normal`: the flux per unit
/// area that crosses the surface into the medium there (finite, ≥ 0).
pub type SssIrradianceFn =
    Option<unsafe extern "C" fn(user: *mut c_void, point: SssVec3, normal: SssVec3) -> f32>;

/// [`SssEyeCallbacks::handoff`]: no hand-off; a hybrid switch contributes nothing to
/// `diffuse` (what pure Monte Carlo needs, which never switches).
pub const SSS_HANDOFF_NONE: u32 = 0;
/// [`SssEyeCallbacks::handoff`]: the kernel's planar hand-off (`walk::PlanarHandoff`): the
/// incidence point sampled exactly from the source's corrected dipole on the plane through
/// its centre, lit by the `irradiance` callback.
pub const SSS_HANDOFF_PLANAR: u32 = 1;
/// [`SssEyeCallbacks::handoff`]: the kernel's hand-off on any surface
/// (`walk::ProbeHandoff`): the incidence point sampled on the actual surface around the
/// source by the incidence sampler of method §7, through the `segment_hits` callback (or,
/// on a built-in surface with `segment_hits` NULL, the kernel's own probes), lit by the
/// `irradiance` callback. Since ABI 1.1.
pub const SSS_HANDOFF_PROBE: u32 = 2;

/// The host side of an eye walk: the light connection and the hybrid hand-off.
///
/// `size` must be `sizeof(SssEyeCallbacks)` as the caller's header declares it. The table
/// grows only at its end, and only in a new minor ABI version: a hand-off of another kind
/// (the host's own, or another of the kernel's) will be a new `handoff` value with its
/// callbacks after `irradiance`, and this library version's `size` stays accepted by every
/// later one; a `size` this library does not know is `SSS_ERR_SIZE`, so a table from a
/// newer header is refused rather than half-read.
///
/// Two sizes are accepted: the ABI 1.0 table, which ends at `irradiance`, and this one.
///
/// `sample_light` may be NULL (no next-event estimation: `directional` stays 0);
/// `irradiance` is required by `SSS_HANDOFF_PLANAR` and `SSS_HANDOFF_PROBE`;
/// `segment_hits` by `SSS_HANDOFF_PROBE` on an `SSS_SURFACE_CALLBACKS` surface (which
/// then also needs `ball_is_free`, as every hybrid walk does). A crossing pushed outside
/// the contract of `sss_hit_list_push` is refused and counted as a callback fault. Answers are checked: a return code
/// other than 0 or 1, a sample whose direction is not unit or whose value is NaN, infinite
/// or negative, or an output left unwritten, is a callback fault and means no light; an
/// irradiance that is NaN, infinite or negative is a fault and means 0.
#[repr(C)]
#[derive(Clone, Copy, Debug)]
pub struct SssEyeCallbacks {
    /// `sizeof(SssEyeCallbacks)`.
    pub size: u32,
    /// `SSS_HANDOFF_NONE`, `SSS_HANDOFF_PLANAR` or `SSS_HANDOFF_PROBE`.
    pub handoff: u32,
    /// Passed to every callback as is.
    pub user: *mut c_void,
    /// The light connection (NULL: none).
    pub sample_light: SssSampleLightFn,
    /// The irradiance of the planar and probe hand-offs.
    pub irradiance: SssIrradianceFn,
    /// The probe segments of the probe hand-off (ABI 1.1).
    pub segment_hits: SssSegmentHitsFn,
}

/// The eye-callback table of ABI 1.0, which ends at `irradiance`.
#[repr(C)]
#[derive(Clone, Copy)]
struct EyeCallbacksV0 {
    size: u32,
    handoff: u32,
    user: *mut c_void,
    sample_light: SssSampleLightFn,
    irradiance: SssIrradianceFn,
}

/// The caller's eye-callback table, read as far as its `size` says: `None` for NULL or
/// misaligned, `Err(SSS_ERR_SIZE)` for a size no published header declared.
///
/// # Safety
/// `eye` is NULL or points to a readable table of at least `eye->size` bytes (contract).
unsafe fn read_eye(eye: *const SssEyeCallbacks) -> Option<Result<SssEyeCallbacks, SssStatus>> {
    // SAFETY: every table starts with its `u32` size, and `eye` is aligned for the whole
    // table if `ptr::read` accepts it below; the caller's contract makes it readable.
    let size = unsafe { ptr::read(eye.cast::<u32>()) }?;
    if !ptr::usable(eye) {
        return None;
    }
    Some(
        if size as usize == core::mem::size_of::<SssEyeCallbacks>() {
            // SAFETY: usable (checked), readable as the whole table (its size says so).
            Ok(unsafe { eye.read() })
        } else if size as usize == core::mem::size_of::<EyeCallbacksV0>() {
            // SAFETY: usable (checked; `EyeCallbacksV0` has the same alignment), readable as
            // the 1.0 table (its size says so).
            let v0 = unsafe { eye.cast::<EyeCallbacksV0>().read() };
            Ok(SssEyeCallbacks {
                size: v0.size,
                handoff: v0.handoff,
                user: v0.user,
                sample_light: v0.sample_light,
                irradiance: v0.irradiance,
                segment_hits: None,
            })
        } else {
            Err(SSS_ERR_SIZE)
        },
    )
}

/// What an eye walk found (the kernel's `EyeSummary`).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct SssEyeSummary {
    /// The walk's events, outcome, ledger and callback faults.
    pub walk: SssWalkSummary,
    /// Radiance from next-event estimation, inside the medium times the start weight (the
    /// radiance that leaves is `directional / η²`).
    pub directional: f64,
    /// The uniform-diffuse part L_ud from the hand-off, already radiance outside.
    pub diffuse: f64,
}

/// The host's light connection, drawing from the walk's own stream.
struct CConnection<'a> {
    user: *mut c_void,
    sample_light: SssSampleLightFn,
    stream: *mut SssStream,
    faults: &'a Cell<u32>,
}

impl Connection for CConnection<'_> {
    fn sample_light<R: Rng + ?Sized>(&mut self, point: Vec3, _rng: &mut R) -> Option<LightSample> {
        // `_rng` is the walk's `SharedStream` over `self.stream`: the callback draws from
        // the same state through the pointer.
        let f = self.sample_light?;
        let mut out = SssLightSample {
            direction: SssVec3::nan(),
            value: f32::NAN,
        };
        // SAFETY: `f` is a function of this signature (the contract of `sss_eye_walk`);
        // `out` is a live local; `stream` is the caller's stream, valid for the walk, with
        // no reference to it alive (`SharedStream` copies its state in and out per draw).
        let code = unsafe { f(self.user, point.into(), self.stream, &mut out) };
        match code {
            0 => None,
            1 if out.direction.is_unit() && out.value.is_finite() && out.value >= 0.0 => {
                Some(LightSample {
                    direction: out.direction.into(),
                    value: out.value,
                })
            }
            _ => {
                fault(self.faults);
                None
            }
        }
    }
}

/// The host's irradiance for the planar hand-off.
#[derive(Clone, Copy)]
struct CIrradiance<'a> {
    user: *mut c_void,
    irradiance: unsafe extern "C" fn(*mut c_void, SssVec3, SssVec3) -> f32,
    faults: &'a Cell<u32>,
}

impl Irradiance for CIrradiance<'_> {
    fn irradiance(&mut self, point: Vec3, normal: Vec3, _exit: &ExitLobe) -> f32 {
        // SAFETY: `irradiance` is a function of this signature (`sss_eye_walk`'s contract).
        let e = unsafe { (self.irradiance)(self.user, point.into(), normal.into()) };
        if e.is_finite() && e >= 0.0 {
            e
        } else {
            fault(self.faults);
            0.0
        }
    }
}

/// The hand-off of one eye walk (one type, so that the walk is instantiated once).
enum CHandoff<'a> {
    None,
    Planar(PlanarHandoff<'a, CIrradiance<'a>>),
    Probe(ProbeHandoff<'a, ProbeView<'a>, CIrradiance<'a>>),
}

impl Handoff for CHandoff<'_> {
    fn uniform_diffuse<R: Rng + ?Sized>(&mut self, source: &IsotropicSource, rng: &mut R) -> f32 {
        match self {
            // What the kernel's `()` hand-off does: nothing, no draw.
            Self::None => 0.0,
            Self::Planar(h) => h.uniform_diffuse(source, rng),
            Self::Probe(h) => h.uniform_diffuse(source, rng),
        }
    }
}

/// Runs `f` with an incidence sampler (its two hit buffers, about 3.6 KB) in a frame of
/// its own, so that walks without the probe hand-off do not carry it on their stack.
#[inline(never)]
fn with_sampler<T>(f: impl FnOnce(&mut IncidenceSampler) -> T) -> T {
    let mut sampler = IncidenceSampler::new();
    f(&mut sampler)
}

/// Traces one eye path that entered the medium as `*start` says (the refracted camera
/// ray, its weight carrying F_t), with next-event estimation through `eye->sample_light`
/// at every scattering event and, on a hybrid switch, the hand-off `eye->handoff`;
/// reports to `*tally` (NULL: nothing) and draws from `*stream` (which the light callback
/// receives, and which is left where the walk stopped drawing); the summary goes to `*out`.
///
/// The same walk, bit for bit, as `sss_kernel::walk::eye_walk` with the same inputs and
/// callback answers. Arguments are checked first, as for `sss_photon_walk`; returns
/// `SSS_OK`, or `SSS_ERR_CALLBACK` (summary written) if a callback answered outside its
/// contract, or answered radiances or irradiances so large that the summary's
/// `directional` or `diffuse` would overflow (that part is then 0).
///
/// # Safety
/// Each pointer is NULL or points to a valid object of its type (`stream` and `out`
/// writable); the callbacks of `*surface`, `*eye` and `*tally` are NULL or functions of
/// their declared types, which return normally.
#[no_mangle]
#[allow(clippy::too_many_arguments)] // medium, surface, config, start, three tables, output
pub unsafe extern "C" fn sss_eye_walk(
    medium: *const SssMedium,
    surface: *const SssSurface,
    config: *const SssWalkConfig,
    start: *const SssPathStart,
    eye: *const SssEyeCallbacks,
    tally: *const SssTally,
    stream: *mut SssStream,
    out: *mut SssEyeSummary,
) -> SssStatus {
    if !ptr::usable(out) {
        return SSS_ERR_NULL;
    }
    // SAFETY: this function's contract, passed on.
    let inputs = match unsafe { read_inputs(medium, surface, config, start, tally, stream) } {
        Ok(inputs) => inputs,
        Err(status) => return status,
    };
    // SAFETY: `eye` is NULL or readable as far as its size says (contract).
    let callbacks = match unsafe { read_eye(eye) } {
        None => return SSS_ERR_NULL,
        Some(Err(status)) => return status,
        Some(Ok(callbacks)) => callbacks,
    };
    let lit = match callbacks.handoff {
        SSS_HANDOFF_NONE => None,
        SSS_HANDOFF_PLANAR | SSS_HANDOFF_PROBE => match callbacks.irradiance {
            Some(f) => Some(f),
            None => return SSS_ERR_NULL,
        },
        _ => return SSS_ERR_DOMAIN,
    };
    let probe = callbacks.handoff == SSS_HANDOFF_PROBE;
    let WalkInputs {
        medium,
        surface,
        config,
        start,
        mut tally,
        stream: _,
    } = inputs;
    let faults = Cell::new(0);
    let hybrid = matches!(config.method, Method::Hybrid(_));
    let nearest = config.method == Method::Hybrid(SourcePlacement::Nearest);
    let surface = match surface.build(hybrid, nearest, &faults) {
        Ok(s) => s,
        Err(status) => return status,
    };
    if probe && callbacks.segment_hits.is_none() && matches!(surface, AnySurface::Callbacks(_)) {
        return SSS_ERR_NULL;
    }
    let dipole = Dipole::new(&medium);
    let view = ProbeView {
        surface: &surface,
        user: callbacks.user,
        segment_hits: callbacks.segment_hits,
        faults: &faults,
    };
    // SAFETY: `stream` was read by `read_inputs`, so it is non-null and aligned; readable
    // and writable for the call (contract); this function holds no reference to it.
    let mut shared = unsafe { SharedStream::new(stream) };
    let mut connection = CConnection {
        user: callbacks.user,
        sample_light: callbacks.sample_light,
        stream: shared.as_ptr(),
        faults: &faults,
    };
    let mut walk = |handoff: &mut CHandoff<'_>| -> EyeSummary {
        eye_walk(
            &medium,
            &surface,
            &config,
            &start,
            &mut connection,
            handoff,
            &mut tally,
            &mut shared,
        )
    };
    let summary = match lit {
        None => walk(&mut CHandoff::None),
        Some(irradiance) => {
            let irradiance = CIrradiance {
                user: callbacks.user,
                irradiance,
                faults: &faults,
            };
            if probe {
                with_sampler(|sampler| {
                    walk(&mut CHandoff::Probe(ProbeHandoff {
                        surface: &view,
                        dipole: &dipole,
                        irradiance,
                        sampler,
                        exit: ExitWeight::diffuse(&medium),
                    }))
                })
            } else {
                walk(&mut CHandoff::Planar(PlanarHandoff {
                    dipole: &dipole,
                    irradiance,
                    exit: ExitWeight::diffuse(&medium),
                }))
            }
        }
    };
    // Finite host answers can still be so large that the radiance overflows: a fault, and
    // that part of the radiance is 0.
    let overflow = |x: f64| {
        if x.is_finite() {
            x
        } else {
            fault(&faults);
            0.0
        }
    };
    let (directional, diffuse) = (overflow(summary.directional), overflow(summary.diffuse));
    let faults = faults.get();
    let record = SssEyeSummary {
        walk: SssWalkSummary::of(&summary.walk, faults),
        directional,
        diffuse,
    };
    // SAFETY: `out` is usable (checked) and writable (contract).
    unsafe { ptr::write(out, record) };
    walk_status(faults)
}

/// The radiance that leaves the medium, `directional / η² + diffuse`, for an eye walk in
/// a medium of relative index `eta` (finite, > 0), written to `*out`.
///
/// `directional` and `diffuse` must be finite, as in every summary a walk writes: a NaN
/// one is `SSS_ERR_NAN`, an infinite one `SSS_ERR_DOMAIN` (nothing written).
///
/// # Safety
/// `summary` is NULL or readable as an `SssEyeSummary`; `out` is NULL or writable as a
/// `double`.
#[no_mangle]
pub unsafe extern "C" fn sss_eye_radiance(
    summary: *const SssEyeSummary,
    eta: f32,
    out: *mut f64,
) -> SssStatus {
    if !ptr::usable(out) {
        return SSS_ERR_NULL;
    }
    // SAFETY: `summary` is NULL or readable (contract).
    let Some(s) = (unsafe { ptr::read(summary) }) else {
        return SSS_ERR_NULL;
    };
    let (d, u) = (s.directional, s.diffuse);
    let check = check_f64(d, d.is_finite())
        .and(check_f64(u, u.is_finite()))
        .and(check_f32(eta, eta.is_finite() && eta > 0.0));
    if let Err(status) = check {
        return status;
    }
    let kernel = EyeSummary {
        walk: sss_kernel::walk::WalkSummary {
            events: 0,
            reflections: 0,
            outcome: sss_kernel::walk::Outcome::Exited,
            ledger: sss_kernel::walk::Ledger::default(),
        },
        directional: s.directional,
        diffuse: s.diffuse,
    };
    // SAFETY: `out` is usable (checked) and writable (contract).
    unsafe { ptr::write(out, kernel.radiance(eta)) };
    SSS_OK
}
