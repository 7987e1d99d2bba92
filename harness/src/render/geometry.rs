//! The renderer's view of the medium's surface: the kernel's [`Surface`] (what the walks
//! ask from inside) plus the queries a renderer needs from outside and along probes.
//!
//! * [`Geometry::hit_from_outside`]: the closest point where a ray from outside (a camera
//!   ray) enters the medium, with the outward normal there;
//! * [`Geometry::probe`]: every crossing of a segment with the surface, for the
//!   incidence-point sampling of method §7 (pbrt-v3's `SeparableBSSRDF::Sample_Sp` chains
//!   intersections along its probe segment in the same way);
//! * [`Geometry::occluded`]: whether the medium itself blocks a light ray leaving a
//!   surface point (self-shadowing; never for the convex analytic shapes).
//!
//! Implemented here for the kernel's analytic [`HalfSpace`], [`Slab`] and [`Wedge`], each
//! a convex intersection of half-spaces: a hit on one face plane counts only where the
//! point lies inside every other half-space (so the wedge's two faces are finite
//! half-planes meeting at the edge, not two infinite planes). A triangle mesh implements
//! the same trait over its BVH and plugs into [`SceneSurface::Custom`].

use std::sync::Arc;

use sss_kernel::geometry::{HalfSpace, Plane, Slab, Surface, SurfacePoint, Wedge};
use sss_kernel::Vec3;

/// The renderer's geometry: the kernel's [`Surface`] plus outside and probe queries.
///
/// Like [`Surface`], every method is total (no panic for finite input) and
/// deterministic; `Sync` because pixels are rendered in parallel.
pub trait Geometry: Surface + Sync {
    /// The first point where the ray `origin + t·direction`, `0 ≤ t ≤ t_max`, enters the
    /// medium from outside, with the outward normal there and `distance` = t; `None` if it
    /// misses. `direction` is unit and `origin` outside the medium (a camera).
    ///
    /// For a closed mesh this is the closest hit whose normal faces the ray
    /// (`normal · direction < 0`); an origin inside the medium returns `None` or a far hit,
    /// never a panic.
    fn hit_from_outside(&self, origin: Vec3, direction: Vec3, t_max: f32) -> Option<SurfacePoint>;

    /// Appends to `hits` every point where the segment from `a` to `b` crosses the
    /// surface, each with its outward normal and `distance` = its parameter along the
    /// segment measured from `a` (in length units), in any order; `hits` is not cleared.
    /// Used by the incidence-point sampler (method §7); a degenerate segment (`a == b`) has
    /// no hits.
    fn probe(&self, a: Vec3, b: Vec3, hits: &mut Vec<SurfacePoint>);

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
    fn probe(&self, a: Vec3, b: Vec3, hits: &mut Vec<SurfacePoint>) {
        (**self).probe(a, b, hits);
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

/// Every crossing of the segment a→b with the faces of a convex intersection: a crossing
/// of one face plane counts where the point is inside all the other half-spaces (to a
/// rounding tolerance relative to the segment's length).
fn convex_probe(planes: &[Plane], a: Vec3, b: Vec3, hits: &mut Vec<SurfacePoint>) {
    let ab = b - a;
    let length = ab.length();
    if !(length > 0.0 && length.is_finite()) {
        return;
    }
    let direction = ab / length;
    let tolerance = 1e-5 * (1.0 + a.abs().max_element() + length);
    for (i, plane) in planes.iter().enumerate() {
        let (da, db) = (plane.signed_distance(a), plane.signed_distance(b));
        // A proper crossing: the endpoints on opposite sides (or one exactly on it).
        if (da > 0.0 && db > 0.0) || (da < 0.0 && db < 0.0) || da == db {
            continue;
        }
        let s = da / (da - db); // in [0, 1]
        let point = plane.project(a + ab * s).point;
        let inside_others = planes
            .iter()
            .enumerate()
            .all(|(j, other)| j == i || other.signed_distance(point) <= tolerance);
        if inside_others {
            hits.push(SurfacePoint {
                point,
                normal: plane.normal,
                distance: (point - a).dot(direction),
            });
        }
    }
}

impl Geometry for HalfSpace {
    fn hit_from_outside(&self, origin: Vec3, direction: Vec3, t_max: f32) -> Option<SurfacePoint> {
        convex_hit_from_outside(&halfspace_planes(), origin, direction, t_max)
    }
    fn probe(&self, a: Vec3, b: Vec3, hits: &mut Vec<SurfacePoint>) {
        convex_probe(&halfspace_planes(), a, b, hits);
    }
    fn occluded(&self, _: Vec3, _: Vec3, _: Vec3) -> bool {
        false
    }
}

impl Geometry for Slab {
    fn hit_from_outside(&self, origin: Vec3, direction: Vec3, t_max: f32) -> Option<SurfacePoint> {
        convex_hit_from_outside(&slab_planes(self), origin, direction, t_max)
    }
    fn probe(&self, a: Vec3, b: Vec3, hits: &mut Vec<SurfacePoint>) {
        convex_probe(&slab_planes(self), a, b, hits);
    }
    fn occluded(&self, _: Vec3, _: Vec3, _: Vec3) -> bool {
        false
    }
}

impl Geometry for Wedge {
    fn hit_from_outside(&self, origin: Vec3, direction: Vec3, t_max: f32) -> Option<SurfacePoint> {
        convex_hit_from_outside(&self.faces(), origin, direction, t_max)
    }
    fn probe(&self, a: Vec3, b: Vec3, hits: &mut Vec<SurfacePoint>) {
        convex_probe(&self.faces(), a, b, hits);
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

impl Geometry for SceneSurface {
    fn hit_from_outside(&self, origin: Vec3, direction: Vec3, t_max: f32) -> Option<SurfacePoint> {
        dispatch!(self, s => s.hit_from_outside(origin, direction, t_max))
    }
    fn probe(&self, a: Vec3, b: Vec3, hits: &mut Vec<SurfacePoint>) {
        dispatch!(self, s => s.probe(a, b, hits))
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
        let mut hits = Vec::new();
        slab.probe(
            Vec3::new(0.0, 0.0, 1.0),
            Vec3::new(0.0, 0.0, -3.0),
            &mut hits,
        );
        assert_eq!(hits.len(), 2);
    }

    #[test]
    fn wedge_faces_are_half_planes() {
        let wedge = Wedge::new(std::f32::consts::FRAC_PI_4).unwrap();
        // A vertical line at x = 1 crosses the top face at z = 0 and the tilted face at
        // z = −1; at x = −1 the planes cross outside the wedge: no hits.
        let mut hits = Vec::new();
        wedge.probe(
            Vec3::new(1.0, 0.0, 3.0),
            Vec3::new(1.0, 0.0, -3.0),
            &mut hits,
        );
        assert_eq!(hits.len(), 2);
        hits.sort_by(|a, b| a.distance.total_cmp(&b.distance));
        assert!((hits[0].point.z - 0.0).abs() < 1e-6);
        assert!((hits[1].point.z + 1.0).abs() < 1e-5, "{:?}", hits[1]);
        hits.clear();
        wedge.probe(
            Vec3::new(-1.0, 0.0, 3.0),
            Vec3::new(-1.0, 0.0, -3.0),
            &mut hits,
        );
        assert!(hits.is_empty(), "{hits:?}");
        // From below, a camera ray enters through the tilted face.
        let hit = wedge
            .hit_from_outside(Vec3::new(1.0, 0.0, -5.0), Vec3::Z, 100.0)
            .unwrap();
        assert!((hit.point.z + 1.0).abs() < 1e-5);
        assert!(hit.normal.z < 0.0);
    }
}
