//! The paper's nearest-vertex k-d tree (method §6, "Surface distance"): the distance to the
//! surface is approximated by the distance to the nearest mesh vertex, which is good when
//! the vertex spacing is well below the core depth ℓ'. Kept as an option, for comparison
//! with the exact BVH queries.

use kiddo::immutable::float::kdtree::ImmutableKdTree;
use kiddo::SquaredEuclidean;
use sss_kernel::geometry::{Surface, SurfacePoint};
use sss_kernel::Vec3;

use super::bvh::{exit, Bvh, NOWHERE};
use super::Mesh;

/// Points per k-d tree leaf bucket.
const BUCKET: usize = 32;

/// A k-d tree over the vertices that triangles use, with their area-weighted normals.
#[derive(Clone, Debug)]
pub struct VertexKdTree {
    /// kiddo's immutable tree (balanced, and it copes with many equal coordinates).
    tree: ImmutableKdTree<f32, u32, 3, BUCKET>,
    positions: Vec<Vec3>,
    normals: Vec<Vec3>,
}

impl VertexKdTree {
    /// Builds the tree over the vertices used by the mesh's triangles.
    #[must_use]
    pub fn new(mesh: &Mesh) -> Self {
        let normals_all = mesh.vertex_normals();
        let mut used = vec![false; mesh.positions.len()];
        for t in &mesh.triangles {
            for &v in t {
                used[v as usize] = true;
            }
        }
        let mut positions = Vec::new();
        let mut normals = Vec::new();
        for (i, p) in mesh.positions.iter().enumerate() {
            if used[i] {
                positions.push(*p);
                normals.push(normals_all[i]);
            }
        }
        let points: Vec<[f32; 3]> = positions.iter().map(|p| p.to_array()).collect();
        let tree = ImmutableKdTree::new_from_slice(&points);
        Self {
            tree,
            positions,
            normals,
        }
    }

    /// Number of vertices in the tree.
    #[must_use]
    pub fn len(&self) -> usize {
        self.positions.len()
    }

    /// Whether the tree holds no vertex.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.positions.is_empty()
    }

    /// The nearest vertex (its position, area-weighted unit normal and distance), or `None`
    /// for an empty tree or a non-finite point.
    #[must_use]
    pub fn nearest(&self, point: Vec3) -> Option<SurfacePoint> {
        if self.positions.is_empty() || !point.is_finite() {
            return None;
        }
        let n = self.tree.nearest_one::<SquaredEuclidean>(&point.to_array());
        let k = n.item as usize;
        Some(SurfacePoint {
            point: self.positions[k],
            normal: self.normals[k],
            distance: n.distance.sqrt(),
        })
    }

    /// The paper's approximate core test: the nearest vertex is farther than `radius`.
    #[must_use]
    pub fn ball_is_free(&self, point: Vec3, radius: f32) -> bool {
        self.nearest(point).is_none_or(|n| n.distance > radius)
    }
}

/// A [`Surface`] that finds exits with the BVH (exactly) but answers the core test and the
/// closest point with the nearest vertex, as the paper does.
#[derive(Clone, Debug)]
pub struct KdSurface {
    bvh: Bvh,
    tolerance: f32,
    vertices: VertexKdTree,
}

impl KdSurface {
    /// Builds both structures over a (validated, outward) mesh.
    #[must_use]
    pub fn new(mesh: &Mesh) -> Self {
        let bvh = Bvh::new(mesh);
        let tolerance = super::bvh::EXIT_TOLERANCE * bvh.bounds().diagonal();
        Self {
            bvh,
            tolerance,
            vertices: VertexKdTree::new(mesh),
        }
    }

    /// The BVH used for exits.
    #[must_use]
    pub fn bvh(&self) -> &Bvh {
        &self.bvh
    }

    /// The vertex tree used for the distance queries.
    #[must_use]
    pub fn vertices(&self) -> &VertexKdTree {
        &self.vertices
    }
}

impl Surface for KdSurface {
    fn intersect(&self, origin: Vec3, direction: Vec3, t_max: f32) -> Option<SurfacePoint> {
        exit(&self.bvh, self.tolerance, origin, direction, t_max)
    }

    fn ball_is_free(&self, point: Vec3, radius: f32) -> bool {
        self.vertices.ball_is_free(point, radius)
    }

    fn closest_point(&self, point: Vec3) -> SurfacePoint {
        self.vertices.nearest(point).unwrap_or(NOWHERE)
    }
}
