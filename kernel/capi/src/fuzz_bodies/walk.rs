//! The photon-walk body, and what both walk bodies share: the host (its surface and tally
//! callbacks, answering from the input's bytes or as a kernel shape does), and the
//! decoding and checking of a walk's inputs.

use core::ffi::c_void;

use sss_kernel::geometry::{HalfSpace, HitBuffer, ProbeSurface, Slab, Surface, Wedge};
use sss_kernel::walk::refract_in;
use sss_kernel::Vec3;

use super::medium::{expected, record};
use super::{finite_nonneg, Buf, Bytes, Expect, Mode};
use crate::dipole::sss_dipole_corrected;
use crate::medium::SssMedium;
use crate::status::{
    SssStatus, SSS_ERR_CALLBACK, SSS_ERR_DOMAIN, SSS_ERR_NULL, SSS_ERR_SIZE, SSS_OK,
};
use crate::stream::SssStream;
use crate::surface::{
    SssSurface, SSS_SURFACE_CALLBACKS, SSS_SURFACE_HALF_SPACE, SSS_SURFACE_SLAB, SSS_SURFACE_WEDGE,
};
use crate::types::{SssSurfacePoint, SssVec3};
use crate::walk::{
    sss_ledger_imbalance, sss_photon_walk, SssIsotropicSource, SssPathStart, SssTally,
    SssWalkConfig, SssWalkSummary, SSS_ABSORPTION_ANALOG, SSS_ABSORPTION_IMPLICIT,
    SSS_METHOD_HYBRID_NEAREST, SSS_METHOD_HYBRID_PAPER, SSS_METHOD_MONTE_CARLO,
    SSS_OUTCOME_ABSORBED, SSS_OUTCOME_EXITED, SSS_OUTCOME_ROULETTED, SSS_OUTCOME_SWITCHED,
    SSS_OUTCOME_TRUNCATED,
};

/// The most events a fuzzed walk may make (its `max_events`), so that one run is fast.
pub(crate) const MAX_EVENTS: u32 = 2000;

/// A kernel shape, for the host's honest answers and for the built-in surfaces.
#[derive(Clone, Copy, Debug)]
pub(crate) enum Shape {
    HalfSpace,
    Slab(Slab),
    Wedge(Wedge),
}

impl Shape {
    fn surface(&self) -> &dyn Surface {
        match self {
            Self::HalfSpace => &HalfSpace,
            Self::Slab(s) => s,
            Self::Wedge(w) => w,
        }
    }

    pub(crate) fn segment_hits(&self, a: Vec3, b: Vec3, hits: &mut HitBuffer) {
        match self {
            Self::HalfSpace => HalfSpace.segment_hits(a, b, hits),
            Self::Slab(s) => s.segment_hits(a, b, hits),
            Self::Wedge(w) => w.segment_hits(a, b, hits),
        }
    }

    /// The built-in surface of this shape: its kind and parameter.
    pub(crate) fn kind(&self) -> (u32, f32) {
        match self {
            Self::HalfSpace => (SSS_SURFACE_HALF_SPACE, 0.0),
            Self::Slab(s) => (SSS_SURFACE_SLAB, s.thickness()),
            Self::Wedge(w) => (SSS_SURFACE_WEDGE, w.opening_angle()),
        }
    }
}

/// How many times each callback ran.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub(crate) struct Counts {
    pub(crate) intersect: u32,
    pub(crate) ball: u32,
    pub(crate) closest: u32,
    pub(crate) exit: u32,
    pub(crate) switch: u32,
    pub(crate) absorb: u32,
    pub(crate) roulette: u32,
    pub(crate) truncate: u32,
    pub(crate) light: u32,
    pub(crate) irradiance: u32,
    pub(crate) segments: u32,
    pub(crate) pushes: u32,
}

impl Counts {
    fn total(&self) -> u32 {
        self.intersect
            + self.ball
            + self.closest
            + self.exit
            + self.switch
            + self.absorb
            + self.roulette
            + self.truncate
            + self.light
            + self.irradiance
            + self.segments
    }
}

/// The host behind every callback's `user`: honest (a kernel shape) or answering from the
/// input's bytes; it counts the calls and records the first argument the library passed
/// outside the callback's contract (callbacks must not panic).
pub(crate) struct Host<'a> {
    pub(crate) answers: Bytes<'a>,
    /// The shape whose answers the surface callbacks give, if honest.
    pub(crate) honest: Option<Shape>,
    /// Whether the eye callbacks answer honestly (a unit light, unit irradiance).
    pub(crate) honest_light: bool,
    pub(crate) counts: Counts,
    /// The first argument outside a callback's contract that no input excuses.
    pub(crate) violation: Option<&'static str>,
    /// The first non-finite point passed to an honest callback (excused by a start far
    /// outside the shape, whose flights may overflow).
    pub(crate) geometry: Option<&'static str>,
    /// The depth of the last switched source.
    pub(crate) source_depth: f32,
    /// The largest weight a tally callback saw.
    pub(crate) max_weight: f32,
}

impl<'a> Host<'a> {
    pub(crate) fn new(answers: Bytes<'a>, honest: Option<Shape>, honest_light: bool) -> Self {
        Self {
            answers,
            honest,
            honest_light,
            counts: Counts::default(),
            violation: None,
            geometry: None,
            source_depth: f32::NAN,
            max_weight: 0.0,
        }
    }

    pub(crate) fn flag(&mut self, bad: bool, what: &'static str) {
        if bad && self.violation.is_none() {
            self.violation = Some(what);
        }
    }

    pub(crate) fn flag_geometry(&mut self, bad: bool, what: &'static str) {
        if bad && self.geometry.is_none() {
            self.geometry = Some(what);
        }
    }

    fn weight(&mut self, w: f32, what: &'static str) {
        self.flag(!(w.is_finite() && w >= 0.0), what);
        if w.is_finite() {
            self.max_weight = self.max_weight.max(w);
        }
    }

    /// The host behind `user`.
    ///
    /// # Safety
    /// `user` is the pointer the body passed: a live `Host`, not otherwise borrowed while
    /// the walk runs.
    pub(crate) unsafe fn of<'h>(user: *mut c_void) -> &'h mut Host<'a> {
        // SAFETY: the contract above.
        unsafe { &mut *user.cast::<Host<'a>>() }
    }
}

/// A return code: mostly 0 or 1, sometimes another.
pub(crate) fn code(b: &mut Bytes) -> i32 {
    match b.pick(8) {
        0 => b.u32() as i32,
        1 => 2,
        2..=4 => 1,
        _ => 0,
    }
}

/// A surface point as a lying host would answer: sometimes plausible, sometimes not.
fn lying_point(b: &mut Bytes, origin: SssVec3, t_max: f32) -> SssSurfacePoint {
    let distance = match b.pick(4) {
        0 => b.f32(),
        1 => -b.unit(),
        _ => t_max * b.unit(),
    };
    let point = if b.pick(4) == 0 { b.vec3() } else { origin };
    SssSurfacePoint {
        point,
        normal: b.direction(),
        distance,
    }
}

unsafe extern "C" fn intersect(
    user: *mut c_void,
    origin: SssVec3,
    direction: SssVec3,
    t_max: f32,
    hit: *mut SssSurfacePoint,
) -> i32 {
    // SAFETY: `user` is the body's host (see `Host::of`).
    let host = unsafe { Host::of(user) };
    host.counts.intersect += 1;
    host.flag(hit.is_null(), "intersect: NULL hit");
    host.flag(!direction.is_unit(), "intersect: direction not unit");
    host.flag(!(t_max >= 0.0), "intersect: t_max NaN or negative");
    if let Some(shape) = host.honest {
        host.flag_geometry(!origin.is_finite(), "intersect: origin not finite");
        return match shape
            .surface()
            .intersect(origin.into(), direction.into(), t_max)
        {
            Some(p) => {
                // SAFETY: `hit` is the library's live output (the callback's contract).
                unsafe { hit.write(p.into()) };
                1
            }
            None => 0,
        };
    }
    let b = &mut host.answers;
    let code = code(b);
    if b.pick(8) != 0 {
        let p = lying_point(b, origin, t_max);
        // SAFETY: as above.
        unsafe { hit.write(p) };
    }
    code
}

unsafe extern "C" fn ball_is_free(user: *mut c_void, point: SssVec3, radius: f32) -> i32 {
    // SAFETY: `user` is the body's host.
    let host = unsafe { Host::of(user) };
    host.counts.ball += 1;
    host.flag(
        !(radius >= 0.0 && radius.is_finite()),
        "ball_is_free: radius",
    );
    match host.honest {
        Some(shape) => {
            host.flag_geometry(!point.is_finite(), "ball_is_free: point not finite");
            i32::from(shape.surface().ball_is_free(point.into(), radius))
        }
        None => code(&mut host.answers),
    }
}

unsafe extern "C" fn closest_point(user: *mut c_void, point: SssVec3, out: *mut SssSurfacePoint) {
    // SAFETY: `user` is the body's host.
    let host = unsafe { Host::of(user) };
    host.counts.closest += 1;
    host.flag(out.is_null(), "closest_point: NULL out");
    let p = match host.honest {
        Some(shape) => {
            host.flag_geometry(!point.is_finite(), "closest_point: point not finite");
            shape.surface().closest_point(point.into()).into()
        }
        None => {
            let b = &mut host.answers;
            if b.pick(8) == 0 {
                return;
            }
            let mut p = lying_point(b, point, 1.0);
            if b.pick(4) == 0 {
                p.point = b.vec3();
            }
            p
        }
    };
    // SAFETY: `out` is the library's live output.
    unsafe { out.write(p) };
}

unsafe extern "C" fn on_exit(user: *mut c_void, point: SssVec3, direction: SssVec3, weight: f32) {
    // SAFETY: `user` is the body's host.
    let host = unsafe { Host::of(user) };
    host.counts.exit += 1;
    host.weight(weight, "exit: weight");
    host.flag(!direction.is_finite(), "exit: direction not finite");
    if host.honest.is_some() {
        host.flag_geometry(!point.is_finite(), "exit: point not finite");
    }
}

unsafe extern "C" fn on_switch(user: *mut c_void, source: *const SssIsotropicSource) {
    // SAFETY: `user` is the body's host.
    let host = unsafe { Host::of(user) };
    host.counts.switch += 1;
    if source.is_null() {
        host.flag(true, "switch: NULL source");
        return;
    }
    // SAFETY: `source` is the library's live source for the call (the callback's contract).
    let s = unsafe { source.read() };
    host.weight(s.weight, "switch: weight");
    host.flag(!(s.depth > 0.0), "switch: depth");
    host.flag_geometry(!s.depth.is_finite(), "switch: depth not finite");
    host.flag(s.events < 1, "switch: before the second event");
    host.flag(!s.normal.is_unit(), "switch: normal not unit");
    host.flag_geometry(
        !(s.position.is_finite() && s.centre.is_finite()),
        "switch: position",
    );
    host.source_depth = s.depth;
}

unsafe extern "C" fn on_absorb(user: *mut c_void, _point: SssVec3, weight: f32) {
    // SAFETY: `user` is the body's host.
    let host = unsafe { Host::of(user) };
    host.counts.absorb += 1;
    host.weight(weight, "absorb: weight");
}

unsafe extern "C" fn on_roulette(user: *mut c_void, _point: SssVec3, before: f32, after: f32) {
    // SAFETY: `user` is the body's host.
    let host = unsafe { Host::of(user) };
    host.counts.roulette += 1;
    host.weight(before, "roulette: before");
    host.weight(after, "roulette: after");
}

unsafe extern "C" fn on_truncate(user: *mut c_void, _point: SssVec3, weight: f32) {
    // SAFETY: `user` is the body's host.
    let host = unsafe { Host::of(user) };
    host.counts.truncate += 1;
    host.weight(weight, "truncate: weight");
}

/// Everything a walk takes, decoded, with the statuses it calls for.
#[derive(Clone, Copy)]
pub(crate) struct WalkArgs {
    pub(crate) medium: SssMedium,
    pub(crate) medium_mode: Mode,
    pub(crate) surface: SssSurface,
    pub(crate) surface_mode: Mode,
    pub(crate) shape: Option<Shape>,
    pub(crate) config: SssWalkConfig,
    pub(crate) config_mode: Mode,
    pub(crate) start: SssPathStart,
    pub(crate) start_mode: Mode,
    /// `None`: a NULL table.
    pub(crate) tally: Option<(SssTally, Mode)>,
    pub(crate) stream: SssStream,
    pub(crate) stream_mode: Mode,
    pub(crate) out_mode: Mode,
    /// Whether the start was made on the shape by `refract_in` (its point is on it).
    pub(crate) honest_start: bool,
}

/// The walk's shape: mostly valid parameters.
fn shape(b: &mut Bytes) -> Shape {
    match b.pick(3) {
        0 => Shape::HalfSpace,
        1 => Shape::Slab(Slab::new(b.log_range(-2.0, 2.0))),
        _ => Shape::Wedge(Wedge::new(b.in_range(0.05, 3.1)).expect("0 < angle < pi")),
    }
}

/// Decodes the arguments of a walk; the host's callbacks are wired to `user`.
pub(crate) fn walk_args(b: &mut Bytes, user: *mut c_void) -> WalkArgs {
    // At most one pointer argument NULL or misaligned, one call in four.
    let bad = if b.pick(4) == 0 { b.pick(6) } else { 6 };
    let bad_mode = if b.pick(2) == 0 {
        Mode::Null
    } else {
        Mode::Misaligned
    };
    let mode = |i: u8| if i == bad { bad_mode } else { Mode::Valid };
    let medium = record(b);
    let medium_mode = mode(0);
    let sh = shape(b);
    let (mut kind, mut parameter) = sh.kind();
    let honest = b.pick(3) != 0;
    match b.pick(8) {
        0 => {
            kind = if b.pick(2) == 0 {
                u32::from(b.pick(6))
            } else {
                b.u32()
            }
        }
        1 => parameter = b.f32(),
        2..=4 => kind = SSS_SURFACE_CALLBACKS,
        _ => {}
    }
    if !honest {
        kind = SSS_SURFACE_CALLBACKS;
    }
    let surface = SssSurface {
        size: if b.pick(16) == 0 {
            b.u32()
        } else {
            core::mem::size_of::<SssSurface>() as u32
        },
        kind,
        parameter,
        user,
        intersect: if b.pick(16) == 0 {
            None
        } else {
            Some(intersect)
        },
        ball_is_free: if b.pick(16) == 0 {
            None
        } else {
            Some(ball_is_free)
        },
        closest_point: if b.pick(16) == 0 {
            None
        } else {
            Some(closest_point)
        },
    };
    let surface_mode = mode(1);

    let config = SssWalkConfig {
        method: match b.pick(16) {
            0 => b.u32(),
            1..=5 => SSS_METHOD_MONTE_CARLO,
            6..=10 => SSS_METHOD_HYBRID_PAPER,
            _ => SSS_METHOD_HYBRID_NEAREST,
        },
        absorption: match b.pick(16) {
            0 => b.u32(),
            1..=4 => SSS_ABSORPTION_ANALOG,
            _ => SSS_ABSORPTION_IMPLICIT,
        },
        max_events: match b.pick(4) {
            0 => u32::from(b.pick(4)),
            _ => b.u32() % (MAX_EVENTS + 1),
        },
        roulette_threshold: b.mostly(|b| if b.pick(2) == 0 { 1e-4 } else { b.unit() }),
        roulette_survival: b.mostly(|b| if b.pick(2) == 0 { 0.1 } else { b.unit() }),
    };
    let config_mode = mode(2);

    // The start: on the shape's top face (z = 0, +z normal, x ≥ 0 for the wedge), through
    // the kernel's refraction; sometimes any fields.
    let eta = expected(&medium).map_or(1.33, |m| m.eta());
    let incident = {
        let d = b.direction();
        let v = Vec3::from(d);
        if v.z < 0.0 && d.is_unit() {
            v
        } else {
            Vec3::new(0.2, 0.1, -1.0).normalize()
        }
    };
    let r = refract_in(incident, Vec3::Z, eta);
    let x = b.in_range(0.0, 10.0);
    let y = b.in_range(-10.0, 10.0);
    let mut start = SssPathStart {
        entry: SssSurfacePoint {
            point: SssVec3 { x, y, z: 0.0 },
            normal: SssVec3 {
                x: 0.0,
                y: 0.0,
                z: 1.0,
            },
            distance: 0.0,
        },
        direction: r.direction.into(),
        weight: r.transmittance,
    };
    let honest_start = match b.pick(12) {
        0 => {
            start.entry.point = b.vec3();
            false
        }
        1 => {
            start.entry.normal = b.direction();
            false
        }
        2 => {
            start.direction = b.direction();
            false
        }
        3 => {
            start.weight = b.f32();
            true
        }
        4 => {
            start.entry.distance = b.f32();
            true
        }
        _ => true,
    };
    let start_mode = mode(3);

    let tally = match b.pick(8) {
        0 => None,
        _ => {
            let t = SssTally {
                size: if b.pick(16) == 0 {
                    b.u32()
                } else {
                    core::mem::size_of::<SssTally>() as u32
                },
                user,
                on_exit: if b.pick(8) == 0 { None } else { Some(on_exit) },
                on_switch: if b.pick(8) == 0 {
                    None
                } else {
                    Some(on_switch)
                },
                on_absorb: if b.pick(8) == 0 {
                    None
                } else {
                    Some(on_absorb)
                },
                on_roulette: if b.pick(8) == 0 {
                    None
                } else {
                    Some(on_roulette)
                },
                on_truncate: if b.pick(8) == 0 {
                    None
                } else {
                    Some(on_truncate)
                },
            };
            // A NULL table is valid: only a misaligned one is an error.
            let mode = if b.pick(16) == 0 {
                Mode::Misaligned
            } else {
                Mode::Valid
            };
            Some((t, mode))
        }
    };
    let stream = SssStream {
        s: sss_kernel::rng::stream_state(b.u64(), b.u64()),
    };
    let stream_mode = mode(4);
    let out_mode = mode(5);
    WalkArgs {
        medium,
        medium_mode,
        surface,
        surface_mode,
        shape: honest.then_some(sh),
        config,
        config_mode,
        start,
        start_mode,
        tally,
        stream,
        stream_mode,
        out_mode,
        honest_start,
    }
}

/// The statuses the arguments of a walk call for (before any callback runs).
pub(crate) fn walk_expect(a: &WalkArgs) -> Expect {
    let mut e = Expect::new()
        .ptr(a.medium_mode)
        .ptr(a.surface_mode)
        .ptr(a.config_mode)
        .ptr(a.start_mode)
        .ptr(a.stream_mode)
        .ptr(a.out_mode);
    if a.medium_mode == Mode::Valid {
        e = e.status(expected(&a.medium).err().unwrap_or(SSS_OK));
    }
    let c = &a.config;
    if a.config_mode == Mode::Valid {
        let (t, s) = (c.roulette_threshold, c.roulette_survival);
        e = e
            .with(c.method > SSS_METHOD_HYBRID_NEAREST, SSS_ERR_DOMAIN)
            .with(c.absorption > SSS_ABSORPTION_ANALOG, SSS_ERR_DOMAIN)
            .f32(t, t.is_finite() && t >= 0.0)
            .f32(s, s > 0.0 && s <= 1.0);
    }
    if a.start_mode == Mode::Valid {
        let s = &a.start;
        e = e
            .finite(s.entry.point)
            .unit(s.entry.normal)
            .unit(s.direction)
            .f32(s.weight, s.weight.is_finite() && s.weight >= 0.0);
    }
    if let Some((t, mode)) = &a.tally {
        e = e.ptr(*mode).with(
            t.size as usize != core::mem::size_of::<SssTally>(),
            SSS_ERR_SIZE,
        );
    }
    if a.surface_mode == Mode::Valid && a.config_mode == Mode::Valid {
        let s = &a.surface;
        let p = s.parameter;
        let hybrid = c.method == SSS_METHOD_HYBRID_PAPER || c.method == SSS_METHOD_HYBRID_NEAREST;
        e = e.with(
            s.size as usize != core::mem::size_of::<SssSurface>(),
            SSS_ERR_SIZE,
        );
        e = match s.kind {
            SSS_SURFACE_HALF_SPACE => e,
            SSS_SURFACE_SLAB => e.f32(p, p.is_finite() && p > 0.0),
            SSS_SURFACE_WEDGE => e.f32(p, Wedge::new(p).is_ok()),
            SSS_SURFACE_CALLBACKS => e
                .with(s.intersect.is_none(), SSS_ERR_NULL)
                .with(hybrid && s.ball_is_free.is_none(), SSS_ERR_NULL)
                .with(
                    c.method == SSS_METHOD_HYBRID_NEAREST && s.closest_point.is_none(),
                    SSS_ERR_NULL,
                ),
            _ => e.with(true, SSS_ERR_DOMAIN),
        };
    }
    e
}

/// The pointer storage of one walk call.
pub(crate) struct WalkBufs {
    pub(crate) medium: Buf,
    pub(crate) surface: Buf,
    pub(crate) config: Buf,
    pub(crate) start: Buf,
    pub(crate) tally: Option<Buf>,
    pub(crate) stream: Buf,
    pub(crate) out: Buf,
}

impl WalkBufs {
    pub(crate) fn new(a: &WalkArgs, surface: SssSurface) -> Self {
        Self {
            medium: Buf::input(a.medium_mode, a.medium),
            surface: Buf::input(a.surface_mode, surface),
            config: Buf::input(a.config_mode, a.config),
            start: Buf::input(a.start_mode, a.start),
            tally: a.tally.map(|(t, mode)| Buf::input(mode, t)),
            stream: Buf::input(a.stream_mode, a.stream),
            out: Buf::out(a.out_mode),
        }
    }

    pub(crate) fn tally_ptr(&mut self) -> *const SssTally {
        self.tally.as_mut().map_or(core::ptr::null(), Buf::cptr)
    }
}

/// Checks a finished walk's summary against its configuration, its callback counts and
/// its ledger.
pub(crate) fn check_summary(
    what: &str,
    a: &WalkArgs,
    s: &SssWalkSummary,
    host: &Host,
    status: SssStatus,
) {
    let c = &a.config;
    let n = &host.counts;
    assert_eq!(
        status == SSS_OK,
        s.callback_faults == 0,
        "{what}: status {status} with {s:?}"
    );
    assert!(
        s.events <= c.max_events && s.reflections <= c.max_events,
        "{what}: {s:?}"
    );
    // One segment query per flight: every event and reflection, and the last flight.
    assert!(
        n.intersect <= s.events + s.reflections + 1,
        "{what}: {n:?} for {s:?}"
    );
    assert!(n.ball <= s.events, "{what}: {n:?} for {s:?}");
    assert!(n.closest <= 1, "{what}: {n:?} for {s:?}");
    assert!(
        n.absorb <= s.events && n.roulette <= s.events,
        "{what}: {n:?} for {s:?}"
    );
    assert!(
        n.exit + n.switch + n.truncate <= 1,
        "{what}: {n:?} for {s:?}"
    );
    let t = a.tally.map(|(t, _)| t);
    let reported = |f: bool| t.is_some() && f;
    match s.outcome {
        SSS_OUTCOME_EXITED => {
            assert_eq!(
                n.exit,
                u32::from(reported(t.is_some_and(|t| t.on_exit.is_some())))
            );
        }
        SSS_OUTCOME_SWITCHED => {
            assert!(c.method != SSS_METHOD_MONTE_CARLO, "{what}: MC switched");
            assert_eq!(
                n.switch,
                u32::from(reported(t.is_some_and(|t| t.on_switch.is_some())))
            );
        }
        SSS_OUTCOME_TRUNCATED => {
            assert!(
                s.events == c.max_events || s.reflections == c.max_events,
                "{what}: {s:?}"
            );
            assert_eq!(
                n.truncate,
                u32::from(reported(t.is_some_and(|t| t.on_truncate.is_some())))
            );
        }
        SSS_OUTCOME_ABSORBED => assert_eq!(c.absorption, SSS_ABSORPTION_ANALOG, "{what}"),
        SSS_OUTCOME_ROULETTED => assert_eq!(c.absorption, SSS_ABSORPTION_IMPLICIT, "{what}"),
        other => panic!("{what}: undocumented outcome {other}"),
    }
    if let Some(v) = host.violation {
        panic!("{what}: a callback received an argument outside its contract: {v}");
    }
    let l = &s.ledger;
    for (name, x) in [
        ("incident", l.incident),
        ("exited", l.exited),
        ("absorbed", l.absorbed),
        ("dipole", l.dipole),
        ("truncated", l.truncated),
    ] {
        finite_nonneg(name, x);
    }
    assert!(l.roulette.is_finite(), "{what}: {l:?}");
    let weight = if a.start.weight.is_finite() && a.start.weight > 0.0 {
        a.start.weight
    } else {
        0.0
    };
    assert_eq!(l.incident, f64::from(weight), "{what}: {l:?}");
    let mut imbalance = f64::NAN;
    // SAFETY: both pointers are live locals.
    let st = unsafe { sss_ledger_imbalance(l, &mut imbalance) };
    assert_eq!(st, SSS_OK, "{what}: ledger");
    let scale = l.incident.max(f64::from(host.max_weight)).max(1e-300);
    let steps = f64::from(s.events + s.reflections) + 1.0;
    assert!(
        imbalance.abs() <= 1e-13 * steps * scale,
        "{what}: ledger imbalance {imbalance:e} after {steps} steps: {l:?}"
    );
}

/// Calls `sss_photon_walk` on `a` with a fresh host; returns the status, buffers and host.
fn run<'d>(
    a: &WalkArgs,
    answers: Bytes<'d>,
    surface: SssSurface,
) -> (SssStatus, WalkBufs, Host<'d>) {
    let mut host = Host::new(answers, a.shape, true);
    let user: *mut c_void = (&mut host as *mut Host<'d>).cast();
    let mut surface = surface;
    surface.user = user;
    let mut args = *a;
    if let Some((t, _)) = &mut args.tally {
        t.user = user;
    }
    let mut bufs = WalkBufs::new(&args, surface);
    let tally = bufs.tally_ptr();
    // SAFETY: every pointer is NULL, misaligned (checked by the function) or a live buffer
    // of its type; the callbacks are this module's, of their declared types, and their
    // `user` is `host`, which lives across the call and is not touched meanwhile.
    let status = unsafe {
        sss_photon_walk(
            bufs.medium.cptr(),
            bufs.surface.cptr(),
            bufs.config.cptr(),
            bufs.start.cptr(),
            tally,
            bufs.stream.ptr(),
            bufs.out.ptr(),
        )
    };
    (status, bufs, host)
}

/// The photon-walk body.
///
/// Decodes a medium record, a surface (a kernel shape, built in or answered honestly by
/// the host's callbacks, or the host's callbacks answering from the input: return codes
/// other than 0 and 1, NaN, infinite, negative or too long distances, non-unit normals,
/// far-away points, outputs left unwritten, balls that lie), a table size, kind and
/// parameter in or out of range, callbacks left NULL, a configuration (any method,
/// absorption, threshold and survival; at most 2000 events), a start (made by
/// `refract_in`, or with any fields), a tally (NULL, misaligned, a wrong size, some
/// callbacks NULL), a stream, and pointer modes, and asserts for `sss_photon_walk`:
/// * the status is the one the arguments call for; on an error no callback ran, and the
///   summary and the stream are untouched;
/// * otherwise `SSS_OK` or `SSS_ERR_CALLBACK`, the latter exactly when `callback_faults`
///   is not 0, and `SSS_OK` for an honest host; at most `max_events` events and
///   reflections; at most one `intersect` per event and reflection and one more, one
///   `ball_is_free` per event, one `closest_point`, one `absorb` and one `roulette` per
///   event, one of exit, switch and truncation, and exactly the one the outcome names
///   (when its callback is set); a documented outcome, consistent with the method and the
///   absorption;
/// * every weight a tally callback receives is finite and ≥ 0, every direction unit,
///   every switched source at a depth > 0, after its second event and with a unit
///   normal; with an honest host, a start on its shape and a mean free path of at most
///   1000, every point and every source depth is finite (a longer path may overflow f32,
///   which the kernel's own fuzz bodies avoid with bounded media);
/// * the ledger's fields finite (≥ 0 but the roulette's), `incident` the start weight,
///   and `sss_ledger_imbalance` within f64 rounding of the steps taken;
/// * the same inputs give the same status, summary, stream and callback counts; an honest
///   host (start on its shape, mean free path at most 1000) gives `SSS_OK` and the same
///   bits as the built-in surface of its shape;
/// * for a switched path, `sss_dipole_corrected` of its source's depth succeeds.
pub fn walk(data: &[u8]) {
    let mut b = Bytes::new(data);
    let a = walk_args(&mut b, core::ptr::null_mut());
    let answers = b;
    let expect = walk_expect(&a);
    let (status, bufs, host) = run(&a, answers, a.surface);
    let (status2, bufs2, host2) = run(&a, answers, a.surface);
    assert_eq!(status, status2, "sss_photon_walk: not deterministic");
    assert_eq!(
        bufs.out.bytes(),
        bufs2.out.bytes(),
        "sss_photon_walk: not deterministic"
    );
    assert_eq!(
        bufs.stream.bytes(),
        bufs2.stream.bytes(),
        "sss_photon_walk: not deterministic"
    );
    assert_eq!(
        host.counts, host2.counts,
        "sss_photon_walk: callbacks not deterministic"
    );
    super::documented("sss_photon_walk", status);
    if !expect.ok() {
        expect.check("sss_photon_walk", status);
        assert!(
            bufs.out.untouched(),
            "sss_photon_walk: summary written on error"
        );
        let original = Buf::input(a.stream_mode, a.stream);
        assert_eq!(
            bufs.stream.bytes(),
            original.bytes(),
            "stream advanced on error"
        );
        assert_eq!(
            host.counts.total(),
            0,
            "callbacks ran on error: {:?}",
            host.counts
        );
        return;
    }
    assert!(
        status == SSS_OK || status == SSS_ERR_CALLBACK,
        "sss_photon_walk: status {status}"
    );
    let summary: SssWalkSummary = bufs.out.get();
    check_summary("sss_photon_walk", &a, &summary, &host, status);
    check_honest("sss_photon_walk", &a, &host);
    check_switch("sss_photon_walk", &a, &host, summary.outcome);
    if let (Some(shape), true) = (a.shape, bounded(&a)) {
        if a.surface.kind == SSS_SURFACE_CALLBACKS {
            assert_eq!(
                status, SSS_OK,
                "an honest host was counted as faulty: {summary:?}"
            );
            let (kind, parameter) = shape.kind();
            let built_in = SssSurface {
                kind,
                parameter,
                ..a.surface
            };
            let (s3, bufs3, host3) = run(&a, answers, built_in);
            assert_eq!(s3, SSS_OK, "built-in surface");
            assert_eq!(
                bufs3.out.bytes(),
                bufs.out.bytes(),
                "honest callbacks vs built-in"
            );
            assert_eq!(
                bufs3.stream.bytes(),
                bufs.stream.bytes(),
                "honest callbacks vs built-in"
            );
            assert_eq!(host3.counts.exit, host.counts.exit);
            assert_eq!(host3.counts.absorb, host.counts.absorb);
        }
    }
}

/// With an honest host, a start on its shape and a mean free path of at most 1000 (so that
/// no flight overflows f32 within [`MAX_EVENTS`] events): every point passed was finite.
pub(crate) fn check_honest(what: &str, a: &WalkArgs, host: &Host) {
    if bounded(a) {
        if let Some(g) = host.geometry {
            panic!("{what}: an honest callback received {g}");
        }
    }
}

/// Whether the host is honest, the start on its shape and the mean free path at most 1000
/// (no flight overflows f32 within [`MAX_EVENTS`] events).
pub(crate) fn bounded(a: &WalkArgs) -> bool {
    a.shape.is_some() && a.honest_start && expected(&a.medium).is_ok_and(|m| m.sigma_t() >= 1e-3)
}

/// For a switched path whose source was reported: its corrected pair exists.
pub(crate) fn check_switch(what: &str, a: &WalkArgs, host: &Host, outcome: u32) {
    if outcome != SSS_OUTCOME_SWITCHED || host.counts.switch == 0 {
        return;
    }
    if !host.source_depth.is_finite() && !bounded(a) {
        // An overflowed path (see `bounded`).
        return;
    }
    let mut pair = core::mem::MaybeUninit::uninit();
    // SAFETY: both pointers are live locals; the medium was valid for the walk.
    let status = unsafe { sss_dipole_corrected(&a.medium, host.source_depth, pair.as_mut_ptr()) };
    assert_eq!(
        status, SSS_OK,
        "{what}: no corrected pair at depth {}",
        host.source_depth
    );
}
