//! Probe segments (method §7.1): every crossing of a segment with the surface, kept in a
//! fixed-capacity buffer, nearest first.

use core::cmp::Ordering;

use glam::Vec3;

use super::{Surface, SurfacePoint};

/// The most crossings a [`HitBuffer`] keeps for one probe segment: 64.
///
/// A probe through a closed surface crosses it an even number of times; real meshes
/// seldom give more than a handful. Past the capacity the farthest crossings are dropped
/// and counted ([`HitBuffer::push`]; method §7.3, "capacity").
pub const MAX_PROBE_HITS: usize = 64;

/// The crossings of one probe segment from `a` to `b`, in increasing
/// [`SurfacePoint::distance`] (the parameter along the segment measured from `a`), at most
/// [`MAX_PROBE_HITS`] of them; no allocation (about 1.8 KB inline).
///
/// **Capacity rule.** The buffer keeps the [`MAX_PROBE_HITS`] crossings nearest to `a`
/// (ordered by `f32::total_cmp` of the distance; equal distances in the order they were
/// pushed), whatever order the host pushes them in: the same set and order as sorting all
/// crossings stably by distance and keeping the first [`MAX_PROBE_HITS`]. Every crossing
/// beyond them is dropped and counted in [`HitBuffer::dropped`]. A buffer with
/// `dropped() > 0` is *truncated*.
#[derive(Clone)]
pub struct HitBuffer {
    hits: [SurfacePoint; MAX_PROBE_HITS],
    len: usize,
    dropped: u32,
}

/// The value of unused slots (never read through the public interface).
const EMPTY: SurfacePoint = SurfacePoint {
    point: Vec3::ZERO,
    normal: Vec3::Z,
    distance: 0.0,
};

impl core::fmt::Debug for HitBuffer {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.debug_struct("HitBuffer")
            .field("hits", &self.hits())
            .field("dropped", &self.dropped)
            .finish()
    }
}

impl Default for HitBuffer {
    fn default() -> Self {
        Self::new()
    }
}

impl HitBuffer {
    /// An empty buffer.
    #[must_use]
    pub const fn new() -> Self {
        Self {
            hits: [EMPTY; MAX_PROBE_HITS],
            len: 0,
            dropped: 0,
        }
    }

    /// Empties the buffer and resets the dropped count.
    pub fn clear(&mut self) {
        self.len = 0;
        self.dropped = 0;
    }

    /// Adds one crossing; `hit.distance` must be its parameter along the segment from `a`
    /// in length units.
    ///
    /// Inserted in distance order after every crossing of equal distance. When the buffer
    /// is full, the farthest of the [`MAX_PROBE_HITS`] + 1 crossings (the new one if it is
    /// not nearer than the last kept) is dropped and [`Self::dropped`] grows by one
    /// (saturating). Returns whether `hit` is kept. At most [`MAX_PROBE_HITS`] steps.
    pub fn push(&mut self, hit: SurfacePoint) -> bool {
        // Every access goes through `get`/`get_mut` on the fixed array (the indices are in
        // range by construction), so that no panic path is compiled in: a bare-metal build
        // links none.
        let len = self.len.min(MAX_PROBE_HITS);
        let mut at = len;
        while let Some(before) = at.checked_sub(1).and_then(|i| self.hits.get(i)) {
            if before.distance.total_cmp(&hit.distance) != Ordering::Greater {
                break;
            }
            at -= 1;
        }
        let end = if len == MAX_PROBE_HITS {
            self.dropped = self.dropped.saturating_add(1);
            if at == MAX_PROBE_HITS {
                return false;
            }
            MAX_PROBE_HITS - 1
        } else {
            self.len = len + 1;
            len
        };
        // Shift [at, end) one place up, farthest first, then insert.
        let mut i = end;
        while i > at {
            if let Some(&moved) = self.hits.get(i - 1) {
                if let Some(slot) = self.hits.get_mut(i) {
                    *slot = moved;
                }
            }
            i -= 1;
        }
        if let Some(slot) = self.hits.get_mut(at) {
            *slot = hit;
        }
        true
    }

    /// The crossings kept, nearest to `a` first.
    #[must_use]
    pub fn hits(&self) -> &[SurfacePoint] {
        self.hits.get(..self.len).unwrap_or(&[])
    }

    /// How many crossings are kept (≤ [`MAX_PROBE_HITS`]).
    #[must_use]
    pub const fn len(&self) -> usize {
        self.len
    }

    /// Whether no crossing is kept.
    #[must_use]
    pub const fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// How many crossings were dropped past the capacity since the last [`Self::clear`].
    #[must_use]
    pub const fn dropped(&self) -> u32 {
        self.dropped
    }

    /// Whether any crossing was dropped (`dropped() > 0`).
    #[must_use]
    pub const fn is_truncated(&self) -> bool {
        self.dropped > 0
    }
}

/// A [`Surface`] that also answers probe segments: the one query the incidence-point
/// sampler of method §7 needs beyond the walks' ([`crate::incidence`]).
///
/// Like [`Surface`], total (no panic for finite or non-finite input) and deterministic.
/// It takes a concrete buffer and has no generic method, so `dyn ProbeSurface` works and
/// a C host can implement it with one function pointer that pushes crossings.
pub trait ProbeSurface: Surface {
    /// Pushes into `hits` every point where the segment from `a` to `b` crosses the
    /// surface, each with its outward unit normal and `distance` = its parameter along the
    /// segment measured from `a` (in length units, 0 ≤ distance ≤ ‖b − a‖), in any order;
    /// `hits` is not cleared first (the caller clears it). The buffer applies the capacity
    /// rule of [`HitBuffer`]. A degenerate or non-finite segment has no crossings.
    fn segment_hits(&self, a: Vec3, b: Vec3, hits: &mut HitBuffer);
}

impl<S: ProbeSurface + ?Sized> ProbeSurface for &S {
    fn segment_hits(&self, a: Vec3, b: Vec3, hits: &mut HitBuffer) {
        (**self).segment_hits(a, b, hits);
    }
}
