//! [`Geometry`] for a closed triangle mesh, over its [`Bvh`] ([`MeshSurface`] already
//! gives the kernel's [`Surface`]).
//!
//! * `hit_from_outside`: the BVH's closest entry-facing hit (`normal · direction < 0`);
//! * `probe`: the BVH has no all-hits query, so the closest hit (either facing) is taken
//!   repeatedly, each time from just past the previous one (by the mesh's exit tolerance,
//!   a millionth of its diagonal), at most [`MAX_PROBE_HITS`] times; crossings closer
//!   together than that step merge (only at grazing edges, with a negligible effect on
//!   the incidence sampler);
//! * `occluded`: the BVH's any-hit query from a point offset along the normal.
//!
//! Normals are the triangles' flat outward normals.

// NaN handling is deliberate: `!(x > 0.0)` is true for NaN.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

use std::sync::Arc;

use sss_kernel::geometry::{Surface, SurfacePoint};
use sss_kernel::Vec3;

use super::geometry::{Geometry, SceneSurface};
use crate::mesh::{Facing, Mesh, MeshSurface};

/// The most crossings one probe collects (a probe segment through a closed mesh crosses
/// it an even number of times; real meshes seldom exceed a handful).
pub const MAX_PROBE_HITS: usize = 64;

/// A closed, outward-wound mesh as a renderer [`Geometry`].
#[derive(Clone, Debug)]
pub struct MeshGeometry {
    surface: MeshSurface,
    /// The offset for restarted and shadow queries (≥ the exit tolerance).
    offset: f32,
}

impl MeshGeometry {
    /// Builds the BVH over a mesh (validated and oriented outward).
    #[must_use]
    pub fn new(mesh: &Mesh) -> Self {
        Self::from_surface(MeshSurface::new(mesh))
    }

    /// Wraps an existing [`MeshSurface`].
    #[must_use]
    pub fn from_surface(surface: MeshSurface) -> Self {
        let diagonal = surface.bvh().bounds().diagonal();
        let offset = (surface.tolerance() * 4.0)
            .max(1e-5 * diagonal)
            .max(f32::MIN_POSITIVE);
        Self { surface, offset }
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
        self.surface.intersect(origin, direction, t_max)
    }

    fn ball_is_free(&self, point: Vec3, radius: f32) -> bool {
        self.surface.ball_is_free(point, radius)
    }

    fn closest_point(&self, point: Vec3) -> SurfacePoint {
        self.surface.closest_point(point)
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

    fn probe(&self, a: Vec3, b: Vec3, hits: &mut Vec<SurfacePoint>) {
        let ab = b - a;
        let length = ab.length();
        if !(length > 0.0 && length.is_finite() && a.is_finite()) {
            return;
        }
        let direction = ab / length;
        let bvh = self.surface.bvh();
        let mut t_min = 0.0;
        for _ in 0..MAX_PROBE_HITS {
            let Some(h) = bvh.closest_hit(a, direction, t_min, length, Facing::Both) else {
                break;
            };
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
