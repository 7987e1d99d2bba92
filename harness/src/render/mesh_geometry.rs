//! [`Geometry`] for a closed triangle mesh, over its [`Bvh`](crate::mesh::Bvh) ([`MeshSurface`] already
//! gives the kernel's [`Surface`]).
//!
//! * `hit_from_outside`: the BVH's closest entry-facing hit (`normal · direction < 0`);
//! * `segment_hits` (the kernel's [`ProbeSurface`]): every crossing of the segment in one
//!   BVH traversal ([`crate::mesh::Bvh::all_hits`], at most 4 · [`MAX_PROBE_HITS`]),
//!   nearest first, each pushed only if it lies at least the mesh's offset (a few
//!   millionths of its diagonal) beyond the last one pushed: crossings closer together
//!   than that merge (only at grazing edges, with a negligible effect on the incidence
//!   sampler). Equal-t crossings are ordered by triangle index. The kernel's
//!   [`HitBuffer`] keeps the first [`MAX_PROBE_HITS`] and counts the rest;
//! * `occluded`: the BVH's any-hit query from a point offset along the normal.
//!
//! The kernel's two hot queries first ask a [`DistanceGrid`] (a proven lower bound D(p)
//! on the distance to the surface): a segment from p no longer than D(p) cannot leave
//! the medium (`intersect` returns `None`) and a ball of radius below D(p) is free
//! (`ball_is_free` returns `true`). Only otherwise is the BVH asked, so the answers are
//! the BVH's, bit for bit; deep inside a thick medium most free flights, switch tests and
//! cut-off shadow rays are answered without a traversal.
//!
//! Normals are the triangles' flat outward normals.

// NaN handling is deliberate: `!(x > 0.0)` is true for NaN.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

use std::sync::Arc;

use sss_kernel::geometry::{HitBuffer, ProbeSurface, Surface, SurfacePoint, MAX_PROBE_HITS};
use sss_kernel::Vec3;

use super::geometry::{Geometry, SceneSurface};
use crate::mesh::{distance_grid, DistanceGrid, Facing, Mesh, MeshSurface, VertexKdTree};

/// A closed, outward-wound mesh as a renderer [`Geometry`].
#[derive(Clone, Debug)]
pub struct MeshGeometry {
    surface: MeshSurface,
    /// The offset for restarted and shadow queries (≥ the exit tolerance).
    offset: f32,
    /// Lower bounds on the distance to the surface (module docs); `None` asks the BVH
    /// every time.
    grid: Option<Arc<DistanceGrid>>,
    /// The paper's nearest-vertex k-d tree: when present it answers the core test and the
    /// closest point instead of the BVH (method §6, "Surface distance"; for comparison).
    vertices: Option<Arc<VertexKdTree>>,
}

impl MeshGeometry {
    /// Builds the BVH over a mesh (validated and oriented outward).
    #[must_use]
    pub fn new(mesh: &Mesh) -> Self {
        Self::from_surface(MeshSurface::new(mesh))
    }

    /// Wraps an existing [`MeshSurface`], with a [`DistanceGrid`] of
    /// [`distance_grid::DEFAULT_NODES`] nodes.
    #[must_use]
    pub fn from_surface(surface: MeshSurface) -> Self {
        let grid = DistanceGrid::new(surface.bvh(), distance_grid::DEFAULT_NODES).map(Arc::new);
        Self::with_grid(surface, grid)
    }

    /// Wraps an existing [`MeshSurface`] that asks its BVH every time (no grid): the
    /// reference that the grid's answers are tested against.
    #[must_use]
    pub fn without_grid(surface: MeshSurface) -> Self {
        Self::with_grid(surface, None)
    }

    /// Like [`Self::new`], but the core test and the closest point use the distance to the
    /// nearest mesh vertex (the paper's k-d tree) instead of the exact surface distance.
    /// A grid-proven free ball is free by that test too (every vertex lies on the
    /// surface), so the grid still answers first.
    #[must_use]
    pub fn with_vertex_distance(mesh: &Mesh) -> Self {
        let mut g = Self::new(mesh);
        g.vertices = Some(Arc::new(VertexKdTree::new(mesh)));
        g
    }

    fn with_grid(surface: MeshSurface, grid: Option<Arc<DistanceGrid>>) -> Self {
        let diagonal = surface.bvh().bounds().diagonal();
        let offset = (surface.tolerance() * 4.0)
            .max(1e-5 * diagonal)
            .max(f32::MIN_POSITIVE);
        Self {
            surface,
            offset,
            grid,
            vertices: None,
        }
    }

    /// Whether the grid proves every point within `r` of `p` inside the medium's open
    /// interior or exterior (no surface within r); `false` without a grid.
    #[inline]
    fn proven_free(&self, p: Vec3, r: f32) -> bool {
        self.grid.as_ref().is_some_and(|g| g.exceeds(p, r))
    }

    /// The mesh surface (and its BVH).
    #[must_use]
    pub fn surface(&self) -> &MeshSurface {
        &self.surface
    }

    /// This geometry as a scene surface.
    #[must_use]
    pub fn into_scene_surface(self) -> SceneSurface {
        SceneSurface::Custom(Arc::new(self))
    }
}

impl Surface for MeshGeometry {
    fn intersect(&self, origin: Vec3, direction: Vec3, t_max: f32) -> Option<SurfacePoint> {
        // A unit direction moves at most t_max: inside the free ball.
        if self.proven_free(origin, t_max) && direction.length_squared() <= 1.0 + 1e-5 {
            return None;
        }
        self.surface.intersect(origin, direction, t_max)
    }

    fn ball_is_free(&self, point: Vec3, radius: f32) -> bool {
        if radius >= 0.0 && self.proven_free(point, radius) {
            return true;
        }
        match &self.vertices {
            Some(v) => v.ball_is_free(point, radius),
            // A ball wider than the grid's bound on the distance reaches the surface: the
            // BVH would say so too (a core deeper than the part is thick, every event).
            None if self
                .grid
                .as_ref()
                .is_some_and(|g| g.falls_short(point, radius)) =>
            {
                false
            }
            None => self.surface.ball_is_free(point, radius),
        }
    }

    fn closest_point(&self, point: Vec3) -> SurfacePoint {
        match self.vertices.as_ref().and_then(|v| v.nearest(point)) {
            Some(nearest) => nearest,
            None => self.surface.closest_point(point),
        }
    }
}

impl Geometry for MeshGeometry {
    fn hit_from_outside(&self, origin: Vec3, direction: Vec3, t_max: f32) -> Option<SurfacePoint> {
        if !(t_max >= 0.0) || direction == Vec3::ZERO || !direction.is_finite() {
            return None;
        }
        self.surface
            .bvh()
            .closest_hit(origin, direction, 0.0, t_max, Facing::Entry)
            .map(|h| SurfacePoint {
                point: h.point,
                normal: h.normal,
                distance: h.t,
            })
    }

    fn occluded(&self, from: Vec3, normal: Vec3, to: Vec3) -> bool {
        let start = from + normal * self.offset;
        let d = to - start;
        let length = d.length();
        if !(length > 0.0 && length.is_finite()) {
            return false;
        }
        self.surface
            .bvh()
            .any_hit(start, d / length, 0.0, length, Facing::Both)
    }
}

impl ProbeSurface for MeshGeometry {
    fn segment_hits(&self, a: Vec3, b: Vec3, hits: &mut HitBuffer) {
        let ab = b - a;
        let length = ab.length();
        if !(length > 0.0 && length.is_finite() && a.is_finite()) {
            return;
        }
        let direction = ab / length;
        // One traversal for all crossings, then the order and merging of the repeated
        // closest-hit queries this replaces: nearest first, each next crossing at least
        // `offset` beyond the last one pushed. Pushed in increasing distance, so the
        // buffer keeps the first MAX_PROBE_HITS of them.
        let mut all = Vec::new();
        self.surface
            .bvh()
            .all_hits(a, direction, 0.0, length, 4 * MAX_PROBE_HITS, &mut all);
        all.sort_by(|p, q| p.t.total_cmp(&q.t).then(p.triangle.cmp(&q.triangle)));
        let mut t_min = 0.0_f32;
        for h in all {
            if h.t < t_min {
                continue;
            }
            hits.push(SurfacePoint {
                point: h.point,
                normal: h.normal,
                distance: h.t,
            });
            let next = h.t + self.offset;
            if !(next > t_min) {
                break;
            }
            t_min = next;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::builtin;
    use sss_kernel::rng::{stream, unit_f32};

    use crate::mesh::query_sets::uniform_direction as unit;

    /// With and without the distance grid, the kernel's queries give the same answers
    /// bit for bit, from points inside, near and outside the mesh, for segment lengths
    /// and ball radii from a thousandth of the diagonal to the whole of it; and the grid
    /// does answer a good share of them itself.
    #[test]
    fn the_grid_changes_no_answer() {
        let mesh = builtin::bunny();
        let with = MeshGeometry::new(&mesh);
        let without = MeshGeometry::without_grid(MeshSurface::new(&mesh));
        let b = with.surface().bvh().bounds();
        let diagonal = b.diagonal();
        let mut rng = stream(11, 0);
        let mut answered = 0;
        let n = 30_000;
        for _ in 0..n {
            let t = Vec3::new(unit_f32(&mut rng), unit_f32(&mut rng), unit_f32(&mut rng));
            let p = b.min - b.extent() * 0.05 + b.extent() * 1.1 * t;
            let d = unit(&mut rng);
            let length = diagonal * 1e-3 * 1e3_f32.powf(unit_f32(&mut rng));
            if length < with.grid.as_ref().map_or(0.0, |g| g.lower_bound(p)) {
                answered += 1;
            }
            assert_eq!(
                with.intersect(p, d, length),
                without.intersect(p, d, length),
                "intersect from {p} along {d} to {length}"
            );
            assert_eq!(
                with.ball_is_free(p, length),
                without.ball_is_free(p, length),
                "ball at {p} of radius {length}"
            );
        }
        assert!(answered > n / 10, "{answered} of {n}");
    }

    /// With the paper's k-d tree, the core test and the closest point are the nearest
    /// vertex's, whether or not the grid answers first.
    #[test]
    fn the_vertex_option_answers_by_the_nearest_vertex() {
        let mesh = builtin::bunny();
        let geometry = MeshGeometry::with_vertex_distance(&mesh);
        let tree = VertexKdTree::new(&mesh);
        let b = geometry.surface().bvh().bounds();
        let mut rng = stream(12, 0);
        let mut differs = 0;
        for _ in 0..5_000 {
            let t = Vec3::new(unit_f32(&mut rng), unit_f32(&mut rng), unit_f32(&mut rng));
            let p = b.min + b.extent() * t;
            let r = b.diagonal() * 0.1 * unit_f32(&mut rng);
            assert_eq!(
                geometry.ball_is_free(p, r),
                tree.ball_is_free(p, r),
                "{p} {r}"
            );
            assert_eq!(geometry.closest_point(p), tree.nearest(p).unwrap());
            if geometry.ball_is_free(p, r) != geometry.surface().ball_is_free(p, r) {
                differs += 1;
            }
        }
        // The approximation is visible: some balls touch a triangle but no vertex.
        assert!(differs > 0);
    }

    /// The one-traversal probe finds the crossings that repeated closest-hit queries
    /// (each from just past the previous crossing) find, in the same order, with the
    /// same points and normals.
    #[test]
    fn the_probe_matches_repeated_closest_hits() {
        let mesh = builtin::bunny();
        let geometry = MeshGeometry::new(&mesh);
        let bvh = geometry.surface().bvh();
        let b = bvh.bounds();
        let mut rng = stream(13, 0);
        let mut crossings = 0;
        for _ in 0..5_000 {
            let t = Vec3::new(unit_f32(&mut rng), unit_f32(&mut rng), unit_f32(&mut rng));
            let a = b.min + b.extent() * t;
            let d = unit(&mut rng);
            let length = b.diagonal() * unit_f32(&mut rng);
            let mut probe = HitBuffer::new();
            geometry.segment_hits(a, a + d * length, &mut probe);
            let direction = ((a + d * length) - a) / ((a + d * length) - a).length();
            let span = ((a + d * length) - a).length();
            let mut repeated = Vec::new();
            let mut t_min = 0.0;
            while let Some(h) = bvh.closest_hit(a, direction, t_min, span, Facing::Both) {
                repeated.push((h.t, h.point, h.normal));
                t_min = h.t + geometry.offset;
            }
            let probed: Vec<_> = probe
                .hits()
                .iter()
                .map(|p| (p.distance, p.point, p.normal))
                .collect();
            assert_eq!(probed, repeated, "from {a} along {d}");
            crossings += probe.len();
        }
        assert!(crossings > 2_000, "{crossings}");
    }
}
