//! Probe segments from the host (method §7.1): the crossings a host's `segment_hits`
//! callback pushes into an [`SssHitList`], checked one by one, for the kernel's mesh
//! hand-off (`walk::ProbeHandoff`).

use core::cell::Cell;
use core::ffi::c_void;

use sss_kernel::geometry::{
    HalfSpace, HitBuffer, ProbeSurface, Surface, SurfacePoint, MAX_PROBE_HITS,
};
use sss_kernel::Vec3;

use crate::ptr;
use crate::status::{SssStatus, SSS_ERR_DOMAIN, SSS_ERR_NULL, SSS_OK};
use crate::surface::AnySurface;
use crate::types::SssSurfacePoint;

/// The most crossings a hit list keeps for one probe segment (the kernel's
/// `geometry::MAX_PROBE_HITS`): the nearest to the segment's start, whatever order they
/// are pushed in.
pub const SSS_MAX_PROBE_HITS: u32 = 64;

const _: () = assert!(SSS_MAX_PROBE_HITS as usize == MAX_PROBE_HITS);

/// The crossings of one probe segment, as the host's `segment_hits` callback reports them
/// with [`sss_hit_list_push`] and may read them back ([`sss_hit_list_len`],
/// [`sss_hit_list_get`], [`sss_hit_list_dropped`]). Owned by the library, valid during
/// the callback only; its layout is not part of the ABI.
pub struct SssHitList {
    /// The probe's buffer (the sampler's, live for the callback).
    buffer: *mut HitBuffer,
    /// ‖b − a‖ of the segment.
    length: f32,
    /// Pushes refused as outside the contract.
    rejected: u32,
}

/// Reports every crossing of the segment from `a` to `b` with the surface by calling
/// `sss_hit_list_push(hits, crossing)` once per crossing, in any order: the crossing
/// point, its outward unit normal, and `distance` = its parameter along the segment from
/// `a` in length units (0 ≤ distance ≤ ‖b − a‖). The list is empty on entry.
pub type SssSegmentHitsFn = Option<
    unsafe extern "C" fn(
        user: *mut c_void,
        a: crate::types::SssVec3,
        b: crate::types::SssVec3,
        hits: *mut SssHitList,
    ),
>;

/// How far a pushed distance may stray outside [0, ‖b − a‖] by rounding and still be
/// accepted: 1e-4 · (1 + ‖b − a‖).
fn slack(length: f32) -> f32 {
    1e-4 * (1.0 + length)
}

/// Adds one crossing to the hit list of the probe being answered.
///
/// The list keeps the `SSS_MAX_PROBE_HITS` crossings nearest to the segment's start, in
/// distance order, and counts the others as dropped (`SSS_OK` all the same). A crossing
/// whose point is not finite, whose normal is not unit (`SSS_UNIT_TOLERANCE`) or whose
/// distance is NaN, infinite or outside [0, ‖b − a‖] (beyond a rounding slack of
/// 1e-4 · (1 + ‖b − a‖)) is refused with `SSS_ERR_DOMAIN` and counted as a callback fault
/// of the walk; a NULL list is `SSS_ERR_NULL`.
///
/// # Safety
/// `hits` is NULL or the list passed to the running `segment_hits` callback.
#[no_mangle]
pub unsafe extern "C" fn sss_hit_list_push(
    hits: *mut SssHitList,
    hit: SssSurfacePoint,
) -> SssStatus {
    if !ptr::usable(hits) {
        return SSS_ERR_NULL;
    }
    // SAFETY: `hits` is the live list of the running callback (contract), usable (checked).
    let list = unsafe { &mut *hits };
    let d = hit.distance;
    let s = slack(list.length);
    let valid = hit.point.is_finite()
        && hit.normal.is_unit()
        && d.is_finite()
        && d >= -s
        && d <= list.length + s;
    if !valid {
        list.rejected = list.rejected.saturating_add(1);
        return SSS_ERR_DOMAIN;
    }
    // SAFETY: `buffer` is the sampler's buffer, live and not otherwise borrowed while the
    // callback runs (see `ProbeView::segment_hits`).
    unsafe { (*list.buffer).push(hit.into()) };
    SSS_OK
}

/// How many crossings the hit list keeps (at most `SSS_MAX_PROBE_HITS`); 0 for NULL.
///
/// # Safety
/// `hits` is NULL or the list passed to the running `segment_hits` callback.
#[no_mangle]
pub unsafe extern "C" fn sss_hit_list_len(hits: *const SssHitList) -> u32 {
    if !ptr::usable(hits) {
        return 0;
    }
    // SAFETY: the live list and its buffer (contract; see `sss_hit_list_push`).
    unsafe { (*(*hits).buffer).len() as u32 }
}

/// How many crossings the hit list dropped past its capacity; 0 for NULL.
///
/// # Safety
/// `hits` is NULL or the list passed to the running `segment_hits` callback.
#[no_mangle]
pub unsafe extern "C" fn sss_hit_list_dropped(hits: *const SssHitList) -> u32 {
    if !ptr::usable(hits) {
        return 0;
    }
    // SAFETY: the live list and its buffer (contract; see `sss_hit_list_push`).
    unsafe { (*(*hits).buffer).dropped() }
}

/// Writes the kept crossing `index` (0 = nearest to the segment's start) to `*out`:
/// `SSS_OK`, `SSS_ERR_NULL` for a NULL list or output, `SSS_ERR_DOMAIN` for an index
/// ≥ [`sss_hit_list_len`].
///
/// # Safety
/// `hits` is NULL or the list passed to the running `segment_hits` callback; `out` is
/// NULL or writable.
#[no_mangle]
pub unsafe extern "C" fn sss_hit_list_get(
    hits: *const SssHitList,
    index: u32,
    out: *mut SssSurfacePoint,
) -> SssStatus {
    if !ptr::usable(hits) || !ptr::usable(out) {
        return SSS_ERR_NULL;
    }
    // SAFETY: the live list and its buffer (contract; see `sss_hit_list_push`).
    let kept = unsafe { (*(*hits).buffer).hits() };
    let Some(hit) = kept.get(index as usize) else {
        return SSS_ERR_DOMAIN;
    };
    // SAFETY: `out` is usable (checked) and writable (contract).
    unsafe { ptr::write(out, (*hit).into()) };
    SSS_OK
}

/// The segment callback, known not to be NULL.
pub(crate) type SegmentHits = unsafe extern "C" fn(
    *mut c_void,
    crate::types::SssVec3,
    crate::types::SssVec3,
    *mut SssHitList,
);

/// The walk's surface with probe segments: the host's `segment_hits`, or, for a built-in
/// shape without one, the kernel's own.
pub(crate) struct ProbeView<'a> {
    pub(crate) surface: &'a AnySurface<'a>,
    pub(crate) user: *mut c_void,
    pub(crate) segment_hits: Option<SegmentHits>,
    pub(crate) faults: &'a Cell<u32>,
}

impl Surface for ProbeView<'_> {
    fn intersect(&self, origin: Vec3, direction: Vec3, t_max: f32) -> Option<SurfacePoint> {
        self.surface.intersect(origin, direction, t_max)
    }
    fn ball_is_free(&self, point: Vec3, radius: f32) -> bool {
        self.surface.ball_is_free(point, radius)
    }
    fn closest_point(&self, point: Vec3) -> SurfacePoint {
        self.surface.closest_point(point)
    }
}

impl ProbeSurface for ProbeView<'_> {
    fn segment_hits(&self, a: Vec3, b: Vec3, hits: &mut HitBuffer) {
        let Some(f) = self.segment_hits else {
            match self.surface {
                AnySurface::HalfSpace => HalfSpace.segment_hits(a, b, hits),
                AnySurface::Slab(s) => s.segment_hits(a, b, hits),
                AnySurface::Wedge(w) => w.segment_hits(a, b, hits),
                AnySurface::Callbacks(_) => {}
            }
            return;
        };
        let length = (b - a).length();
        if !(length > 0.0 && length.is_finite()) {
            // A degenerate or non-finite segment has no crossings (the trait's contract).
            return;
        }
        let mut list = SssHitList {
            buffer: hits,
            length,
            rejected: 0,
        };
        // SAFETY: `f` is a function of this signature (`sss_eye_walk`'s contract); `list`
        // is a live local whose buffer pointer comes from `hits`, which is not used until
        // the callback has returned.
        unsafe { f(self.user, a.into(), b.into(), &mut list) };
        self.faults
            .set(self.faults.get().saturating_add(list.rejected));
    }
}
