//! The surface of the medium, as the walks see it (method §6): where a segment leaves the
//! medium, whether a ball around a point is free of surface (the core-region test), and the
//! surface point nearest to a point (the `nearest` source placement); and, for the
//! incidence-point sampler (method §7), every crossing of a probe segment
//! ([`ProbeSurface`], into a fixed-capacity [`HitBuffer`]).
//!
//! An embedding renderer implements [`Surface`] and [`ProbeSurface`] over its own geometry
//! (the harness does so with a BVH over triangles); the kernel ships exact analytic ones:
//! [`HalfSpace`], [`Slab`] and [`Wedge`].

mod plane;
mod probe;
mod shapes;

pub use plane::Plane;
pub use probe::{HitBuffer, ProbeSurface, MAX_PROBE_HITS};
pub use shapes::{HalfSpace, Slab, Wedge, WedgeError};

use glam::Vec3;

/// A point on the surface with its outward unit normal.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SurfacePoint {
    /// The point on the surface.
    pub point: Vec3,
    /// The unit normal at `point`, pointing out of the medium.
    pub normal: Vec3,
    /// Distance from the query's origin to `point`: the segment parameter for
    /// [`Surface::intersect`] and [`ProbeSurface::segment_hits`], the Euclidean distance
    /// for [`Surface::closest_point`].
    pub distance: f32,
}

/// The boundary of a medium, as the walks query it.
///
/// Points passed in are inside the medium or on its surface. Implementations must be
/// total (no panic for any finite input) and deterministic.
pub trait Surface {
    /// The first point where the segment `origin + t·direction`, 0 ≤ t ≤ `t_max`, leaves
    /// the medium, or `None` if it stays inside. `direction` is unit.
    ///
    /// A segment that starts on the surface and heads into the medium must not report its
    /// own starting point; one that starts on the surface (or, by rounding, just outside)
    /// heading out reports t = 0.
    fn intersect(&self, origin: Vec3, direction: Vec3, t_max: f32) -> Option<SurfacePoint>;

    /// Whether the closed ball of radius `radius` around `point` contains no surface: the
    /// core-region test of method §6 (`point` is in the core iff this holds for the core
    /// depth). Exact for the analytic shapes.
    fn ball_is_free(&self, point: Vec3, radius: f32) -> bool;

    /// The surface point nearest to `point`, with its outward normal and the distance.
    fn closest_point(&self, point: Vec3) -> SurfacePoint;
}

impl<S: Surface + ?Sized> Surface for &S {
    fn intersect(&self, origin: Vec3, direction: Vec3, t_max: f32) -> Option<SurfacePoint> {
        (**self).intersect(origin, direction, t_max)
    }
    fn ball_is_free(&self, point: Vec3, radius: f32) -> bool {
        (**self).ball_is_free(point, radius)
    }
    fn closest_point(&self, point: Vec3) -> SurfacePoint {
        (**self).closest_point(point)
    }
}
