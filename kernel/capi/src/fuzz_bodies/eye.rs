//! The eye-walk body: the walk's arguments of `walk.rs`, with the eye callbacks (the light
//! connection, the irradiance, the probe segments into the hit list) and their table.

use core::ffi::c_void;

use sss_kernel::geometry::HitBuffer;
use sss_kernel::Vec3;

use super::medium::expected;
use super::walk::{
    bounded, check_honest, check_summary, check_switch, code, walk_args, walk_expect, Host,
    WalkArgs, WalkBufs,
};
use super::{finite_nonneg, Buf, Bytes, Expect, Mode};
use crate::eye::{
    sss_eye_radiance, sss_eye_walk, SssEyeCallbacks, SssEyeSummary, SssIrradianceFn,
    SssLightSample, SssSampleLightFn, SSS_HANDOFF_NONE, SSS_HANDOFF_PLANAR, SSS_HANDOFF_PROBE,
};
use crate::probe::{
    sss_hit_list_dropped, sss_hit_list_get, sss_hit_list_len, sss_hit_list_push, SssHitList,
    SSS_MAX_PROBE_HITS,
};
use crate::status::{
    SssStatus, SSS_ERR_CALLBACK, SSS_ERR_DOMAIN, SSS_ERR_NULL, SSS_ERR_SIZE, SSS_OK,
};
use crate::stream::{sss_unit_f32, SssStream};
use crate::surface::SSS_SURFACE_CALLBACKS;
use crate::types::{SssSurfacePoint, SssVec3};
use crate::walk::{SSS_METHOD_MONTE_CARLO, SSS_OUTCOME_SWITCHED};

/// The eye-callback table of ABI 1.0, as a program built against that header declares it.
#[repr(C)]
#[derive(Clone, Copy)]
struct EyeCallbacksV0 {
    size: u32,
    handoff: u32,
    user: *mut c_void,
    sample_light: SssSampleLightFn,
    irradiance: SssIrradianceFn,
}

unsafe extern "C" fn sample_light(
    user: *mut c_void,
    point: SssVec3,
    stream: *mut SssStream,
    out: *mut SssLightSample,
) -> i32 {
    // SAFETY: `user` is the body's host (see `Host::of`).
    let host = unsafe { Host::of(user) };
    host.counts.light += 1;
    host.flag(out.is_null(), "sample_light: NULL out");
    host.flag(
        stream.is_null() || !stream.is_aligned(),
        "sample_light: stream not usable",
    );
    if host.honest.is_some() {
        host.flag_geometry(!point.is_finite(), "sample_light: point not finite");
    }
    if host.honest_light {
        // Shadowed one time in eight, drawn from the walk's own stream.
        // SAFETY: `stream` is the walk's live stream (the callback's contract).
        let xi = unsafe { sss_unit_f32(stream) };
        host.flag(
            !(0.0..1.0).contains(&xi),
            "sample_light: draw outside [0, 1)",
        );
        if xi < 0.125 {
            return 0;
        }
        let d = Vec3::new(0.3, 0.0, -1.0).normalize();
        let sample = SssLightSample {
            direction: d.into(),
            value: 0.5,
        };
        // SAFETY: `out` is the library's live output.
        unsafe { out.write(sample) };
        return 1;
    }
    let b = &mut host.answers;
    let code = code(b);
    if b.pick(8) != 0 {
        let value = match b.pick(4) {
            0 => b.f32(),
            1 => -b.unit(),
            _ => b.unit(),
        };
        let sample = SssLightSample {
            direction: b.direction(),
            value,
        };
        // SAFETY: as above.
        unsafe { out.write(sample) };
    }
    code
}

unsafe extern "C" fn irradiance(user: *mut c_void, point: SssVec3, normal: SssVec3) -> f32 {
    // SAFETY: `user` is the body's host.
    let host = unsafe { Host::of(user) };
    host.counts.irradiance += 1;
    host.flag(!normal.is_unit(), "irradiance: normal not unit");
    if host.honest.is_some() {
        host.flag_geometry(!point.is_finite(), "irradiance: point not finite");
    }
    if host.honest_light {
        return 1.0;
    }
    match host.answers.pick(4) {
        0 => host.answers.f32(),
        1 => f32::NAN,
        _ => host.answers.unit(),
    }
}

/// Pushes `hit` and checks the answer against the contract of `sss_hit_list_push`;
/// returns whether it was accepted.
fn push(host: &mut Host, hits: *mut SssHitList, hit: SssSurfacePoint, length: f32) -> bool {
    // SAFETY: `hits` is the live list of the running callback.
    let status = unsafe { sss_hit_list_push(hits, hit) };
    let slack = 1e-4 * (1.0 + length);
    let d = hit.distance;
    let valid = hit.point.is_finite()
        && hit.normal.is_unit()
        && d.is_finite()
        && d >= -slack
        && d <= length + slack;
    host.flag(
        status != if valid { SSS_OK } else { SSS_ERR_DOMAIN },
        "sss_hit_list_push: wrong status",
    );
    host.counts.pushes += u32::from(status == SSS_OK);
    status == SSS_OK
}

/// Reads the list back and checks it: at most `SSS_MAX_PROBE_HITS` kept, in distance order,
/// kept + dropped = accepted, `_get` past the end `SSS_ERR_DOMAIN` (output untouched), a
/// NULL output `SSS_ERR_NULL`.
fn read_back(host: &mut Host, hits: *mut SssHitList, accepted: u32, extra: u32) {
    // SAFETY: `hits` is the live list of the running callback; the
    // outputs are live locals or NULL.
    let (len, dropped) = unsafe { (sss_hit_list_len(hits), sss_hit_list_dropped(hits)) };
    host.flag(
        len > SSS_MAX_PROBE_HITS,
        "hit list longer than its capacity",
    );
    host.flag(
        len + dropped != accepted,
        "hit list: kept + dropped != accepted",
    );
    let mut previous = f32::NEG_INFINITY;
    for i in 0..len {
        let mut out = SssSurfacePoint::nan();
        // SAFETY: see above.
        let s = unsafe { sss_hit_list_get(hits, i, &mut out) };
        host.flag(s != SSS_OK, "sss_hit_list_get: kept hit refused");
        host.flag(
            !(out.distance >= previous),
            "hit list not in distance order",
        );
        host.flag(!out.is_valid_point(), "hit list: kept hit not valid");
        previous = out.distance;
    }
    let mut out = Buf::out(Mode::Valid);
    // SAFETY: see above.
    let s = unsafe { sss_hit_list_get(hits, len.saturating_add(extra), out.ptr()) };
    host.flag(
        s != SSS_ERR_DOMAIN || !out.untouched(),
        "sss_hit_list_get past the end",
    );
    // SAFETY: see above.
    let s = unsafe { sss_hit_list_get(hits, 0, core::ptr::null_mut()) };
    host.flag(s != SSS_ERR_NULL, "sss_hit_list_get: NULL out");
}

impl SssSurfacePoint {
    /// A finite point, a unit normal, a finite distance (which may be slightly negative:
    /// the push slack).
    fn is_valid_point(&self) -> bool {
        self.point.is_finite() && self.normal.is_unit() && self.distance.is_finite()
    }
}

unsafe extern "C" fn segment_hits(
    user: *mut c_void,
    a: SssVec3,
    b: SssVec3,
    hits: *mut SssHitList,
) {
    // SAFETY: `user` is the body's host.
    let host = unsafe { Host::of(user) };
    host.counts.segments += 1;
    host.flag(hits.is_null(), "segment_hits: NULL list");
    // SAFETY: see `read_back`.
    let empty = unsafe { sss_hit_list_len(hits) == 0 && sss_hit_list_dropped(hits) == 0 };
    host.flag(!empty, "segment_hits: list not empty on entry");
    let (va, vb) = (Vec3::from(a), Vec3::from(b));
    let length = (vb - va).length();
    host.flag(
        !(length > 0.0 && length.is_finite()),
        "segment_hits: degenerate segment",
    );
    let mut accepted = 0;
    if let Some(shape) = host.honest {
        let mut buffer = HitBuffer::new();
        shape.segment_hits(va, vb, &mut buffer);
        for hit in buffer.hits() {
            accepted += u32::from(push(host, hits, (*hit).into(), length));
        }
        let extra = u32::from(host.answers.pick(4));
        read_back(host, hits, accepted, extra);
        return;
    }
    let n = match host.answers.pick(8) {
        0 => 64 + u32::from(host.answers.pick(64)),
        1 => 0,
        _ => u32::from(host.answers.pick(6)),
    };
    for _ in 0..n {
        let bts = &mut host.answers;
        let t = match bts.pick(4) {
            0 => bts.f32(),
            _ => length * bts.unit(),
        };
        let dir = (vb - va) / length;
        let hit = SssSurfacePoint {
            point: if bts.pick(8) == 0 {
                bts.vec3()
            } else {
                (va + dir * t).into()
            },
            normal: bts.direction(),
            distance: t,
        };
        accepted += u32::from(push(host, hits, hit, length));
    }
    let extra = host.answers.u32() % 4;
    read_back(host, hits, accepted, extra);
}

/// The eye table as passed: the current layout, the ABI 1.0 one, or an unknown size.
#[derive(Clone, Copy)]
enum Table {
    Current(SssEyeCallbacks, Mode),
    V0(EyeCallbacksV0),
    Null,
}

fn eye_table(b: &mut Bytes) -> Table {
    let handoff = match b.pick(16) {
        0 => b.u32(),
        1..=4 => SSS_HANDOFF_NONE,
        5..=9 => SSS_HANDOFF_PLANAR,
        _ => SSS_HANDOFF_PROBE,
    };
    let table = SssEyeCallbacks {
        size: core::mem::size_of::<SssEyeCallbacks>() as u32,
        handoff,
        user: core::ptr::null_mut(),
        sample_light: if b.pick(8) == 0 {
            None
        } else {
            Some(sample_light)
        },
        irradiance: if b.pick(16) == 0 {
            None
        } else {
            Some(irradiance)
        },
        segment_hits: if b.pick(4) == 0 {
            None
        } else {
            Some(segment_hits)
        },
    };
    match b.pick(16) {
        0 => Table::Null,
        1 => Table::Current(table, Mode::Misaligned),
        2 => Table::Current(
            SssEyeCallbacks {
                size: b.u32(),
                ..table
            },
            Mode::Valid,
        ),
        3 | 4 => Table::V0(EyeCallbacksV0 {
            size: core::mem::size_of::<EyeCallbacksV0>() as u32,
            handoff,
            user: core::ptr::null_mut(),
            sample_light: table.sample_light,
            irradiance: table.irradiance,
        }),
        _ => Table::Current(table, Mode::Valid),
    }
}

/// The statuses the eye table calls for, with the walk's arguments.
fn eye_expect(a: &WalkArgs, t: &Table) -> Expect {
    let e = walk_expect(a);
    let (size, handoff, irr, seg) = match t {
        Table::Null => return e.with(true, SSS_ERR_NULL),
        Table::Current(_, Mode::Misaligned) | Table::Current(_, Mode::Null) => {
            return e.with(true, SSS_ERR_NULL)
        }
        Table::Current(c, Mode::Valid) => (
            c.size,
            c.handoff,
            c.irradiance.is_some(),
            c.segment_hits.is_some(),
        ),
        Table::V0(v) => (v.size, v.handoff, v.irradiance.is_some(), false),
    };
    let known = size as usize == core::mem::size_of::<SssEyeCallbacks>()
        || size as usize == core::mem::size_of::<EyeCallbacksV0>();
    let e = e.with(!known, SSS_ERR_SIZE);
    let lit = handoff == SSS_HANDOFF_PLANAR || handoff == SSS_HANDOFF_PROBE;
    let callbacks_surface =
        a.surface_mode == Mode::Valid && a.surface.kind == SSS_SURFACE_CALLBACKS;
    e.with(handoff > SSS_HANDOFF_PROBE, SSS_ERR_DOMAIN)
        .with(lit && !irr, SSS_ERR_NULL)
        .with(
            handoff == SSS_HANDOFF_PROBE && !seg && callbacks_surface,
            SSS_ERR_NULL,
        )
}

/// Calls `sss_eye_walk` with a fresh host.
fn run<'d>(
    a: &WalkArgs,
    table: Table,
    answers: Bytes<'d>,
    honest_light: bool,
    surface: crate::surface::SssSurface,
) -> (SssStatus, WalkBufs, Host<'d>) {
    let mut host = Host::new(answers, a.shape, honest_light);
    let user: *mut c_void = (&mut host as *mut Host<'d>).cast();
    let mut args = *a;
    if let Some((t, _)) = &mut args.tally {
        t.user = user;
    }
    let mut surface = surface;
    surface.user = user;
    let mut bufs = WalkBufs::new(&args, surface);
    let tally = bufs.tally_ptr();
    let mut v0;
    let mut current;
    let eye: *const SssEyeCallbacks = match table {
        Table::Null => core::ptr::null(),
        Table::V0(t) => {
            // A table of the 1.0 size, in an object of that size.
            v0 = EyeCallbacksV0 { user, ..t };
            (&mut v0 as *mut EyeCallbacksV0).cast_const().cast()
        }
        Table::Current(t, mode) => {
            current = Buf::input(mode, SssEyeCallbacks { user, ..t });
            current.cptr()
        }
    };
    // SAFETY: every pointer is NULL, misaligned (checked by the function) or a live object
    // of its type (the 1.0 table as large as its size says); the callbacks are this
    // module's and `walk.rs`'s, of their declared types, with `user` the live `host`.
    let status = unsafe {
        sss_eye_walk(
            bufs.medium.cptr(),
            bufs.surface.cptr(),
            bufs.config.cptr(),
            bufs.start.cptr(),
            eye,
            tally,
            bufs.stream.ptr(),
            bufs.out.ptr(),
        )
    };
    (status, bufs, host)
}

/// The eye-walk body.
///
/// Decodes the photon walk's arguments (see [`super::walk`]), an eye table (NULL,
/// misaligned, of the current or the ABI 1.0 layout, of an unknown size; any hand-off
/// code; some callbacks NULL), and host answers: lights with any return code, direction
/// and value (NaN, infinite, negative), outputs left unwritten, irradiance of any bits,
/// probe segments with up to 127 crossings (more than the list keeps), some outside the
/// segment or not unit; or honest answers (a kernel shape, a light that draws from the
/// walk's stream, unit irradiance). Asserts for `sss_eye_walk`:
/// * everything `walk` asserts of the photon walk, for the walk part of the summary, and
///   the statuses of the eye table (`SSS_ERR_NULL` for a NULL or misaligned table, a
///   missing irradiance or segment callback the hand-off needs; `SSS_ERR_SIZE`;
///   `SSS_ERR_DOMAIN` for an unknown hand-off);
/// * `directional` and `diffuse` finite and ≥ 0; `diffuse` 0 without a hand-off or for
///   pure Monte Carlo, `directional` 0 without a light; at most one light sample per
///   event, one irradiance and three probe segments per switch;
/// * inside `segment_hits`: the list empty on entry; `sss_hit_list_push` `SSS_OK` exactly
///   for crossings inside the contract, else `SSS_ERR_DOMAIN`; `sss_hit_list_len` at most
///   `SSS_MAX_PROBE_HITS`, kept + `sss_hit_list_dropped` = accepted; `sss_hit_list_get`
///   in distance order for every kept index, `SSS_ERR_DOMAIN` past the end (output
///   untouched), `SSS_ERR_NULL` for a NULL output;
/// * `sss_eye_radiance` of the summary succeeds and is finite and ≥ 0;
/// * the same inputs give the same bits; honest callbacks give the bits of the built-in
///   surface with the kernel's own probes.
pub fn eye(data: &[u8]) {
    let mut b = Bytes::new(data);
    let a = walk_args(&mut b, core::ptr::null_mut());
    let table = eye_table(&mut b);
    let honest_light = b.pick(2) == 0;
    let answers = b;
    let expect = eye_expect(&a, &table);
    let (status, bufs, host) = run(&a, table, answers, honest_light, a.surface);
    let (status2, bufs2, host2) = run(&a, table, answers, honest_light, a.surface);
    assert_eq!(status, status2, "sss_eye_walk: not deterministic");
    assert_eq!(
        bufs.out.bytes(),
        bufs2.out.bytes(),
        "sss_eye_walk: not deterministic"
    );
    assert_eq!(
        bufs.stream.bytes(),
        bufs2.stream.bytes(),
        "sss_eye_walk: not deterministic"
    );
    assert_eq!(
        host.counts, host2.counts,
        "sss_eye_walk: callbacks not deterministic"
    );
    super::documented("sss_eye_walk", status);
    if !expect.ok() {
        expect.check("sss_eye_walk", status);
        assert!(
            bufs.out.untouched(),
            "sss_eye_walk: summary written on error"
        );
        let original = Buf::input(a.stream_mode, a.stream);
        assert_eq!(
            bufs.stream.bytes(),
            original.bytes(),
            "stream advanced on error"
        );
        assert_eq!(
            host.counts.light + host.counts.intersect,
            0,
            "callbacks ran on error"
        );
        return;
    }
    assert!(
        status == SSS_OK || status == SSS_ERR_CALLBACK,
        "sss_eye_walk: status {status}"
    );
    let summary: SssEyeSummary = bufs.out.get();
    let w = &summary.walk;
    check_summary("sss_eye_walk", &a, w, &host, status);
    check_honest("sss_eye_walk", &a, &host);
    check_switch("sss_eye_walk", &a, &host, w.outcome);
    finite_nonneg("directional", summary.directional);
    finite_nonneg("diffuse", summary.diffuse);
    let (handoff, light) = match table {
        Table::Current(t, _) => (t.handoff, t.sample_light.is_some()),
        Table::V0(t) => (t.handoff, t.sample_light.is_some()),
        Table::Null => unreachable!("a NULL table is an error"),
    };
    if handoff == SSS_HANDOFF_NONE || a.config.method == SSS_METHOD_MONTE_CARLO {
        assert_eq!(summary.diffuse, 0.0, "diffuse without a hand-off");
    }
    if !light {
        assert_eq!(summary.directional, 0.0, "directional without a light");
    }
    let n = &host.counts;
    assert!(n.light <= w.events, "{n:?} for {w:?}");
    let switched = u32::from(w.outcome == SSS_OUTCOME_SWITCHED);
    assert!(
        n.irradiance <= switched && n.segments <= 3 * switched,
        "{n:?} for {w:?}"
    );
    let mut radiance = f64::NAN;
    let eta = expected(&a.medium).map_or(1.0, |m| m.eta());
    // SAFETY: both pointers are live locals.
    let s = unsafe { sss_eye_radiance(&summary, eta, &mut radiance) };
    assert_eq!(s, SSS_OK, "sss_eye_radiance of a walk's summary");
    finite_nonneg("radiance", radiance);

    if let (Some(shape), true, true, Table::Current(t, Mode::Valid)) =
        (a.shape, honest_light, bounded(&a), table)
    {
        if a.surface.kind == SSS_SURFACE_CALLBACKS
            && t.size as usize == core::mem::size_of::<SssEyeCallbacks>()
        {
            assert_eq!(
                status, SSS_OK,
                "honest callbacks counted as faulty: {summary:?}"
            );
            let (kind, parameter) = shape.kind();
            let built_in = crate::surface::SssSurface {
                kind,
                parameter,
                ..a.surface
            };
            let table = Table::Current(
                SssEyeCallbacks {
                    segment_hits: None,
                    ..t
                },
                Mode::Valid,
            );
            let (s3, bufs3, _) = run(&a, table, answers, true, built_in);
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
        }
    }
}
