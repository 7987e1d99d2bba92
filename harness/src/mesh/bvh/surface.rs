//! [`MeshSurface`]: the kernel's [`Surface`] over a closed, outward-wound mesh, answered by
//! its [`Bvh`].

use sss_kernel::geometry::{Surface, SurfacePoint};
use sss_kernel::Vec3;

use super::{Bvh, Facing, EXIT_TOLERANCE};
use crate::mesh::Mesh;

/// The kernel's [`Surface`] over a closed, outward-wound mesh, through its [`Bvh`]: exits
/// by the exit-only watertight ray query, the exact ball query, and the exact closest
/// point. See the [`bvh`](super) module docs for the t = 0 and self-intersection rules.
#[derive(Clone, Debug)]
pub struct MeshSurface {
    bvh: Bvh,
    tolerance: f32,
}

impl MeshSurface {
    /// Builds the BVH over a mesh (which should have passed [`Mesh::validate`] and
    /// [`Mesh::orient_outward`]).
    #[must_use]
    pub fn new(mesh: &Mesh) -> Self {
        Self::from_bvh(Bvh::new(mesh))
    }

    /// Wraps an existing BVH.
    #[must_use]
    pub fn from_bvh(bvh: Bvh) -> Self {
        let tolerance = EXIT_TOLERANCE * bvh.bounds().diagonal();
        Self { bvh, tolerance }
    }

    /// The BVH.
    #[must_use]
    pub fn bvh(&self) -> &Bvh {
        &self.bvh
    }

    /// The exit tolerance ε (an exit at t ≥ −ε is reported at t = 0).
    #[must_use]
    pub fn tolerance(&self) -> f32 {
        self.tolerance
    }
}

/// A far-away point for the degenerate cases (empty mesh, NaN query) of `closest_point`.
pub(crate) const NOWHERE: SurfacePoint = SurfacePoint {
    point: Vec3::splat(f32::INFINITY),
    normal: Vec3::Z,
    distance: f32::INFINITY,
};

pub(crate) fn exit(bvh: &Bvh, tol: f32, o: Vec3, d: Vec3, t_max: f32) -> Option<SurfacePoint> {
    bvh.closest_hit(o, d, -tol, t_max, Facing::Exit)
        .map(|h| SurfacePoint {
            point: h.point,
            normal: h.normal,
            distance: if h.t > 0.0 { h.t } else { 0.0 },
        })
}

impl Surface for MeshSurface {
    fn intersect(&self, origin: Vec3, direction: Vec3, t_max: f32) -> Option<SurfacePoint> {
        exit(&self.bvh, self.tolerance, origin, direction, t_max)
    }

    fn ball_is_free(&self, point: Vec3, radius: f32) -> bool {
        !self.bvh.ball_intersects(point, radius)
    }

    fn closest_point(&self, point: Vec3) -> SurfacePoint {
        self.bvh
            .closest_point(point)
            .map_or(NOWHERE, |c| SurfacePoint {
                point: c.point,
                normal: c.normal,
                distance: c.distance,
            })
    }
}
