//! A bounding-volume hierarchy over the triangles of a closed mesh, with the four queries the
//! walks and the renderer need: closest hit, any hit (occlusion), the exact
//! ball-versus-triangles test (method §6's core switch) and the closest surface point (the
//! `nearest` source placement).
//!
//! ## Why our own BVH, not a crate
//! * `obvhs` 0.4 (glam `>=0.33, <0.35`, so glam 0.34 works) builds excellent trees (PLOC,
//!   reinsertion, CWBVH) but its fast traversal is ray-only: a ball or closest-point query
//!   would need our own traversal of its compressed 8-wide nodes anyway, it leans on
//!   `Vec3A` SIMD whose rounding differs between SSE2 and NEON, it enables glam's
//!   `std`/`bytemuck` features for the whole workspace (the kernel is `no_std`), and its
//!   triangle test is not watertight.
//! * `bvh` 0.13 (nalgebra-based) is several times slower and ray-only too.
//!
//! A BVH is a few hundred lines, and owning it gives what the walks need: the watertight
//! ray–triangle test of Woop, Benthin and Wald (JCGT 2013), so that a segment from inside a
//! closed mesh can never slip out through an edge or a vertex; exit-only culling (below);
//! exact ball and closest-point queries with the same pruning; a deterministic, sequential
//! build; and no `unsafe`.
//!
//! ## Layout
//! Binned SAH build of a binary tree (32 bins on each axis, 16 or 8 for small nodes; leaves
//! of at most [`MAX_LEAF`] triangles; object-median splits beyond depth 48), built into
//! 32-byte binary nodes held in 64-byte sibling pairs, then collapsed into 4-wide nodes
//! (each takes its binary children and opens the largest interior one until it has four),
//! twice: the closest-point query's tree has the binary tree's leaves (most hold two
//! triangles; 18,926 nodes on the bunny, 13,000 of them with only leaves), and the ray and
//! ball queries' tree may take any subtree of at most [`MAX_LEAF`] triangles as one leaf
//! and is collapsed by surface area instead (`collapse_sah`: 8,566 nodes, 76 % of them
//! full, against 10,556 for the greedy collapse with such leaves). The first keeps the closest-point query's order of visits, which decides
//! its ties (several triangles share a nearest vertex); the others' answers do not depend
//! on the order but exact ties in t, which the sets measured never had.
//! A 4-wide node keeps its children's boxes in SoA order, so that one pass of four-lane
//! SIMD arithmetic (`wide::f32x4`: SSE `minps`/`maxps` on x86_64, safe code) tests all
//! four, and a `movemask` gives the lanes hit as bits (ANDed with the node's valid lanes);
//! 128 bytes, two cache lines. Against the binary tree this made the incoherent
//! closest-hit rays about 1.5× and the camera and short rays about 1.6× faster on the
//! 69,666-triangle bunny. Triangles are copied in leaf order (nine floats each), with their
//! unit normals and original indices alongside (for the brute-force references), and the
//! queries read them from leaf packets: four lanes of corners and normals in SoA order (192
//! bytes, 64-byte aligned), into which the leaves of each node are packed first fit (most
//! leaves hold two triangles, so one packet a leaf was 2.7× the memory: packing made the
//! incoherent closest-hit rays about 1.35× faster in wall clock at the same instruction
//! count). The ray queries run the watertight test's edge functions on all four lanes at
//! once and the full scalar test only on the lanes of the leaf that survive (the same f32
//! operations, so the same answers). Traversal is ordered: the nearest child
//! hit is visited next without touching the stack, the others are pushed by decreasing
//! entry distance (8-byte entries), and popped entries beyond the current best are skipped.
//! Stacks are fixed arrays of 24 entries; a query that would overflow one starts again with
//! 64, and one that would overflow that (a pathologically deep tree, never seen on real
//! meshes) falls back to the linear scan, so answers stay exact. Any-hit and ball queries
//! keep node indices only, test the leaves a node reaches at once and descend into its
//! first inner child (no order: a miss or a free ball visits every node in reach anyway;
//! nearest-first made incoherent any-hit rays 14 % dearer), which made the ball query
//! about 1.7× faster than with ordered entries. The ball query then goes without the
//! branches of the push: it writes all four links to the stack, advances past the inner
//! lanes within reach and pops the next node (14 % more instructions, but half the
//! mispredicted branches of callgrind's model and about 5 % faster). The slab test is Ize's robust one (the far
//! distance grown by 2γ₃). Leaf and node indices share a `u32` with the leaf size, so a
//! mesh may have at most 2^28 triangles.
//!
//! ## Exits, self-intersection and t = 0
//! The kernel's [`Surface::intersect`] asks for the first point where a segment from inside
//! *leaves* the medium. Since the mesh is closed and wound outward, that is the nearest
//! crossing of a triangle whose outward normal faces along the segment
//! (`n · d > 0`); crossings of triangles facing the other way are entries and are culled
//! ([`Facing::Exit`]). This is also what makes self-intersection a non-issue: a segment that
//! starts on a triangle and heads into the medium has `n · d < 0` for that triangle, so it
//! can never report its own starting point, whatever the rounding of the start. A segment
//! that starts on the surface (or, by rounding, a hair outside) and heads out reports t = 0,
//! as the kernel's contract says: exits are accepted down to t = −ε with
//! ε = [`EXIT_TOLERANCE`] × the bounding-box diagonal, and t is clamped to 0. The hit point
//! is the barycentric point on the triangle (so the next segment starts on the surface, as
//! the analytic shapes snap theirs onto the plane) and the normal is the face's outward
//! geometric normal.
//!
//! [`Surface::intersect`]: sss_kernel::geometry::Surface::intersect
//!
//! ## Files
//! * `mod.rs`: the result types ([`Hit`], [`ClosestPoint`]), [`Facing`], the [`Bvh`] type
//!   with its accessors, and the constants the queries share.
//! * `layout.rs`: the node and packet layouts: the build's binary nodes and sibling pairs,
//!   the 4-wide nodes and their child links, and the leaf packets.
//! * `build.rs`: [`Bvh::new`] and the binned SAH build of the binary tree.
//! * `collapse.rs`: the binary tree collapsed into the two 4-wide trees (by largest area
//!   for the closest-point query, by surface area for the ray and ball queries) and the
//!   leaves packed into leaf packets.
//! * `ray.rs`: the per-ray constants and the robust four-lane slab test.
//! * `triangle.rs`: the watertight ray–triangle test (with its four-lane edge filter over a
//!   leaf packet) and the closest point on a triangle.
//! * `traverse.rs`: the ray queries [`Bvh::closest_hit`], [`Bvh::any_hit`] and
//!   [`Bvh::all_hits`].
//! * `ball.rs`: the ball query [`Bvh::ball_intersects`].
//! * `closest.rs`: the closest-point query [`Bvh::closest_point`].
//! * `reference.rs`: the brute-force references (the `*_brute_force` methods and
//!   [`Bvh::triangle_corners`]) that tests and benchmarks check the queries against, and
//!   that the queries fall back on when a stack would overflow.
//! * `surface.rs`: [`MeshSurface`], the kernel's `Surface` over a mesh.

mod ball;
mod build;
mod closest;
mod collapse;
mod layout;
mod ray;
mod reference;
mod surface;
mod traverse;
mod triangle;

use sss_kernel::Vec3;

use super::Aabb;
use layout::{Leaf, Node4};

pub use surface::MeshSurface;
pub(crate) use surface::{exit, NOWHERE};

/// Largest number of triangles in a leaf.
pub const MAX_LEAF: usize = 4;
/// Traversal stack entries. A ray query starts with [`SHORT_STACK`] entries (zeroing a
/// bigger stack is a measurable part of a short ray's cost); one that would overflow it
/// starts again with `STACK` (the same traversal, so the same answer), and one that would
/// overflow that (a pathologically deep tree: never seen on real meshes) falls back to
/// the linear scan, so answers stay exact.
const STACK: usize = 64;
const SHORT_STACK: usize = 24;
/// Exits are accepted down to t = −`EXIT_TOLERANCE` × diagonal (see the module docs).
pub const EXIT_TOLERANCE: f32 = 1e-6;

/// Which crossings a ray query reports, by the side of the triangle the ray comes from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Facing {
    /// Every crossing.
    Both,
    /// Crossings from inside to outside (`normal · direction > 0`): the exits of a segment
    /// that runs inside the medium.
    Exit,
    /// Crossings from outside to inside (`normal · direction < 0`): where a ray from the
    /// camera or a light enters the medium.
    Entry,
}

/// A ray–triangle hit.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Hit {
    /// The ray parameter (`origin + t·direction`).
    pub t: f32,
    /// The triangle's index in the mesh.
    pub triangle: u32,
    /// Barycentric weights of the triangle's three corners (summing to 1).
    pub barycentric: [f32; 3],
    /// The hit point, interpolated from the corners (on the triangle up to rounding).
    pub point: Vec3,
    /// The triangle's unit outward normal.
    pub normal: Vec3,
}

/// The surface point nearest to a query point.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ClosestPoint {
    /// The nearest point on the surface.
    pub point: Vec3,
    /// The unit outward normal of the triangle it lies on.
    pub normal: Vec3,
    /// The Euclidean distance from the query point.
    pub distance: f32,
    /// The triangle's index in the mesh.
    pub triangle: u32,
}

/// The BVH. Built once from a mesh; queries take `&self` and are thread-safe.
#[derive(Clone, Debug)]
pub struct Bvh {
    /// 4-wide nodes of the closest-point query (the binary tree's leaves); the root is
    /// node 0.
    nodes: Vec<Node4>,
    /// 4-wide nodes of the ray and ball queries, whose leaves are the binary tree's
    /// subtrees of at most [`MAX_LEAF`] triangles.
    ray_nodes: Vec<Node4>,
    /// The leaf packets, with their triangles in SoA order.
    leaves: Vec<Leaf>,
    /// Mesh index of each packet lane's triangle.
    leaf_ids: Vec<[u32; 4]>,
    /// Triangle corners in leaf order: a.xyz, b.xyz, c.xyz.
    tris: Vec<[f32; 9]>,
    /// Unit outward normals in leaf order.
    normals: Vec<Vec3>,
    /// Mesh index of each leaf-order triangle.
    ids: Vec<u32>,
    bounds: Aabb,
    /// Depth of the binary tree the 4-wide one was collapsed from.
    depth: usize,
}

impl Bvh {
    /// The bounding box of all triangles.
    #[must_use]
    pub fn bounds(&self) -> Aabb {
        self.bounds
    }

    /// Number of triangles.
    #[must_use]
    pub fn triangle_count(&self) -> usize {
        self.tris.len()
    }

    /// Number of 4-wide nodes.
    #[must_use]
    pub fn node_count(&self) -> usize {
        if self.tris.is_empty() {
            0
        } else {
            self.nodes.len()
        }
    }

    /// Depth of the binary tree that was collapsed into the 4-wide one (1 for a single
    /// leaf).
    #[must_use]
    pub fn depth(&self) -> usize {
        self.depth
    }

    /// The heap bytes the BVH holds, by the queries that read them.
    #[must_use]
    pub fn memory(&self) -> BvhMemory {
        fn bytes<T>(v: &Vec<T>) -> usize {
            v.capacity() * std::mem::size_of::<T>()
        }
        BvhMemory {
            ray_and_ball: bytes(&self.ray_nodes) + bytes(&self.leaves) + bytes(&self.leaf_ids),
            closest_point: bytes(&self.nodes)
                + bytes(&self.tris)
                + bytes(&self.normals)
                + bytes(&self.ids),
        }
    }
}

/// The heap bytes of a [`Bvh`], split by the queries that read them.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct BvhMemory {
    /// The collapsed 4-wide tree of the ray and ball queries, its leaf packets (corners
    /// and normals in SoA order) and their mesh indices.
    pub ray_and_ball: usize,
    /// The closest-point query's 4-wide tree and the triangles, normals and mesh indices
    /// in leaf order.
    pub closest_point: usize,
}

impl BvhMemory {
    /// All of it.
    #[must_use]
    pub fn total(&self) -> usize {
        self.ray_and_ball + self.closest_point
    }
}
