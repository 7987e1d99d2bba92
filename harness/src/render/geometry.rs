//! The renderer's view of the medium's surface: the kernel's [`ProbeSurface`] (the
//! [`Surface`] the walks ask from inside, plus the probe segments of the incidence-point
//! sampling of method §7) and the queries a renderer needs from outside.
//!
//! * [`Geometry::hit_from_outside`]: the closest point where a ray from outside (a camera
//!   ray) enters the medium, with the outward normal there;
//! * [`Geometry::occluded`]: whether the medium itself blocks a light ray leaving a
//!   surface point (self-shadowing; never for the convex analytic shapes).
//!
//! Implemented here for the kernel's analytic [`HalfSpace`], [`Slab`] and [`Wedge`], each
//! a convex intersection of half-spaces (the kernel implements their probes): a ray enters
//! where it is inside every half-space. A triangle mesh implements the same traits over its
//! BVH and plugs into [`SceneSurface::Custom`].

use std::sync::Arc;

use sss_kernel::geometry::{
    HalfSpace, HitBuffer, Plane, ProbeSurface, Slab, Surface, SurfacePoint, Wedge,
};
use sss_kernel::Vec3;

/// The renderer's geometry: the kernel's [`ProbeSurface`] plus outside queries.
///
/// Like [`Surface`], every method is total (no panic for finite input) and
/// deterministic; `Sync` because pixels are rendered in parallel.
pub trait Geometry: ProbeSurface + Sync {
    /// The first point where the ray `origin + t·direction`, `0 ≤ t ≤ t_max`, enters the
    /// medium from outside, with the outward normal there and `distance` = t; `None` if it
    /// misses. `direction` is unit and `origin` outside the medium (a camera).
    ///
    /// For a closed mesh this is the closest hit whose normal faces the ray
    /// (`normal · direction < 0`); an origin inside the medium returns `None` or a far hit,
    /// never a panic.
    fn hit_from_outside(&self, origin: Vec3, direction: Vec3, t_max: f32) -> Option<SurfacePoint>;

    /// Whether the medium blocks the segment from the surface point `from` (outward unit
    /// `normal`) to `to` (a light; for a directional light, a point far along its
    /// reversed direction). The caller has checked `normal · (to − from) > 0`.
    ///
    /// A convex medium never blocks it; a mesh answers with an any-hit query started a
    /// small offset along `normal`.
    fn occluded(&self, from: Vec3, normal: Vec3, to: Vec3) -> bool;
}

impl<G: Geometry + ?Sized> Geometry for &G {
    fn hit_from_outside(&self, origin: Vec3, direction: Vec3, t_max: f32) -> Option<SurfacePoint> {
        (**self).hit_from_outside(origin, direction, t_max)
    }
    fn occluded(&self, from: Vec3, normal: Vec3, to: Vec3) -> bool {
        (**self).occluded(from, normal, to)
    }
}

/// The face planes of an analytic shape (outward normals; the medium is where every
/// signed distance is ≤ 0).
fn halfspace_planes() -> [Plane; 1] {
    [Plane {
        normal: Vec3::Z,
        offset: 0.0,
    }]
}

fn slab_planes(slab: &Slab) -> [Plane; 2] {
    [
        Plane {
            normal: Vec3::Z,
            offset: 0.0,
        },
        Plane {
            normal: Vec3::NEG_Z,
            offset: slab.thickness(),
        },
    ]
}

/// Where a ray from outside enters a convex intersection of half-spaces.
///
/// The ray is inside every half-space for t in [t_in, t_out], with t_in the largest
/// entering crossing (planes it approaches from outside) and t_out the smallest leaving
/// one; it enters at t_in if t_in ≤ t_out. A plane it runs parallel to must have the
/// origin on its inner side. If the origin is already inside (t_in undefined), `None`.
fn convex_hit_from_outside(
    planes: &[Plane],
    origin: Vec3,
    direction: Vec3,
    t_max: f32,
) -> Option<SurfacePoint> {
    let mut t_in = f32::NEG_INFINITY;
    let mut entry: Option<&Plane> = None;
    let mut t_out = f32::INFINITY;
    for plane in planes {
        let cos = plane.normal.dot(direction);
        let signed = plane.signed_distance(origin);
        if cos < 0.0 {
            // Entering this half-space at t = signed / (−cos) (negative if already in).
            let t = signed / -cos;
            if t > t_in {
                t_in = t;
                entry = Some(plane);
            }
        } else if cos > 0.0 {
            let t = -signed / cos;
            if t < t_out {
                t_out = t;
            }
        } else if signed > 0.0 {
            return None; // parallel and outside: never enters
        }
    }
    let plane = entry?;
    if !(t_in >= 0.0 && t_in <= t_out && t_in <= t_max) {
        return None;
    }
    let point = plane.project(origin + direction * t_in).point;
    Some(SurfacePoint {
        point,
        normal: plane.normal,
        distance: t_in,
    })
}

impl Geometry for HalfSpace {
    fn hit_from_outside(&self, origin: Vec3, direction: Vec3, t_max: f32) -> Option<SurfacePoint> {
        convex_hit_from_outside(&halfspace_planes(), origin, direction, t_max)
    }
    fn occluded(&self, _: Vec3, _: Vec3, _: Vec3) -> bool {
        false
    }
}

impl Geometry for Slab {
    fn hit_from_outside(&self, origin: Vec3, direction: Vec3, t_max: f32) -> Option<SurfacePoint> {
        convex_hit_from_outside(&slab_planes(self), origin, direction, t_max)
    }
    fn occluded(&self, _: Vec3, _: Vec3, _: Vec3) -> bool {
        false
    }
}

impl Geometry for Wedge {
    fn hit_from_outside(&self, origin: Vec3, direction: Vec3, t_max: f32) -> Option<SurfacePoint> {
        convex_hit_from_outside(&self.faces(), origin, direction, t_max)
    }
    fn occluded(&self, _: Vec3, _: Vec3, _: Vec3) -> bool {
        false
    }
}

/// The surface of a scene: one of the analytic shapes, or any other [`Geometry`] (a mesh
/// BVH) behind an `Arc`.
///
/// The analytic variants are matched per query (a well-predicted branch), so the renderer
/// is compiled once for every scene.
#[derive(Clone)]
pub enum SceneSurface {
    /// The half-space z ≤ 0.
    HalfSpace(HalfSpace),
    /// The slab −thickness ≤ z ≤ 0.
    Slab(Slab),
    /// The wedge of E4 (top face z = 0, edge along y).
    Wedge(Wedge),
    /// Any other geometry (a triangle mesh).
    Custom(Arc<dyn Geometry + Send + Sync>),
}

impl std::fmt::Debug for SceneSurface {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::HalfSpace(_) => f.write_str("HalfSpace"),
            Self::Slab(s) => write!(f, "Slab {{ thickness: {} }}", s.thickness()),
            Self::Wedge(w) => write!(f, "Wedge {{ opening_angle: {} }}", w.opening_angle()),
            Self::Custom(_) => f.write_str("Custom"),
        }
    }
}

macro_rules! dispatch {
    ($self:ident, $s:ident => $e:expr) => {
        match $self {
            SceneSurface::HalfSpace($s) => $e,
            SceneSurface::Slab($s) => $e,
            SceneSurface::Wedge($s) => $e,
            SceneSurface::Custom($s) => $e,
        }
    };
}

impl Surface for SceneSurface {
    fn intersect(&self, origin: Vec3, direction: Vec3, t_max: f32) -> Option<SurfacePoint> {
        dispatch!(self, s => s.intersect(origin, direction, t_max))
    }
    fn ball_is_free(&self, point: Vec3, radius: f32) -> bool {
        dispatch!(self, s => s.ball_is_free(point, radius))
    }
    fn closest_point(&self, point: Vec3) -> SurfacePoint {
        dispatch!(self, s => s.closest_point(point))
    }
}

impl ProbeSurface for SceneSurface {
    fn segment_hits(&self, a: Vec3, b: Vec3, hits: &mut HitBuffer) {
        dispatch!(self, s => s.segment_hits(a, b, hits))
    }
}

impl Geometry for SceneSurface {
    fn hit_from_outside(&self, origin: Vec3, direction: Vec3, t_max: f32) -> Option<SurfacePoint> {
        dispatch!(self, s => s.hit_from_outside(origin, direction, t_max))
    }
    fn occluded(&self, from: Vec3, normal: Vec3, to: Vec3) -> bool {
        dispatch!(self, s => s.occluded(from, normal, to))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn camera_ray_enters_the_half_space_from_above() {
        let hit = HalfSpace
            .hit_from_outside(Vec3::new(1.0, 2.0, 5.0), Vec3::NEG_Z, f32::INFINITY)
            .unwrap();
        assert_eq!(hit.point, Vec3::new(1.0, 2.0, 0.0));
        assert_eq!(hit.normal, Vec3::Z);
        assert_eq!(hit.distance, 5.0);
        assert!(HalfSpace
            .hit_from_outside(Vec3::new(0.0, 0.0, 5.0), Vec3::Z, f32::INFINITY)
            .is_none());
    }

    #[test]
    fn slab_is_entered_through_either_face() {
        let slab = Slab::new(2.0);
        let top = slab
            .hit_from_outside(Vec3::new(0.0, 0.0, 1.0), Vec3::NEG_Z, 10.0)
            .unwrap();
        assert_eq!((top.point.z, top.normal), (0.0, Vec3::Z));
        let bottom = slab
            .hit_from_outside(Vec3::new(0.0, 0.0, -5.0), Vec3::Z, 10.0)
            .unwrap();
        assert_eq!((bottom.point.z, bottom.normal), (-2.0, Vec3::NEG_Z));
    }

    #[test]
    fn wedge_is_entered_from_below_through_the_tilted_face() {
        let wedge = Wedge::new(std::f32::consts::FRAC_PI_4).unwrap();
        // From below, a camera ray enters through the tilted face.
        let hit = wedge
            .hit_from_outside(Vec3::new(1.0, 0.0, -5.0), Vec3::Z, 100.0)
            .unwrap();
        assert!((hit.point.z + 1.0).abs() < 1e-5);
        assert!(hit.normal.z < 0.0);
    }
}
