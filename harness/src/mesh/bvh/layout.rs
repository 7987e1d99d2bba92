//! The node and packet layouts: the binary nodes of the build (in 64-byte sibling pairs),
//! the 4-wide nodes of the queries with their child links, and the leaf packets that hold
//! the triangles in SoA order.

use sss_kernel::Vec3;
use wide::f32x4;

use crate::mesh::Aabb;

/// A node: its box, and either its children (`count == 0`: `first` names the sibling pair)
/// or its triangles (`count` of them, from `first` in leaf order). 32 bytes.
#[derive(Clone, Copy, Debug)]
#[repr(C)]
pub(super) struct Node {
    pub(super) min: [f32; 3],
    pub(super) first: u32,
    pub(super) max: [f32; 3],
    pub(super) count: u32,
}

/// Two sibling nodes in one 64-byte line.
#[derive(Clone, Copy, Debug)]
#[repr(C, align(64))]
pub(super) struct Pair(pub(super) [Node; 2]);

pub(super) const EMPTY_NODE: Node = Node {
    min: [f32::INFINITY; 3],
    first: 0,
    max: [f32::NEG_INFINITY; 3],
    count: 0,
};

impl Node {
    pub(super) fn aabb(&self) -> Aabb {
        Aabb {
            min: Vec3::from_array(self.min),
            max: Vec3::from_array(self.max),
        }
    }
}

/// A 4-wide node: the boxes of up to four children in SoA order (so that one pass of
/// four-lane SIMD arithmetic tests them all), and for each child a [link](LINK_BITS): a
/// node index or a run of triangles in leaf order. `valid` has a bit for each used lane.
/// 128 bytes, two cache lines.
#[derive(Clone, Copy, Debug)]
#[repr(C, align(64))]
pub(super) struct Node4 {
    pub(super) min_x: f32x4,
    pub(super) min_y: f32x4,
    pub(super) min_z: f32x4,
    pub(super) max_x: f32x4,
    pub(super) max_y: f32x4,
    pub(super) max_z: f32x4,
    pub(super) link: [u32; 4],
    pub(super) valid: u32,
    /// The lanes that are leaves.
    pub(super) leaves: u32,
}

/// A child link: `index << LINK_BITS | lanes`, where `lanes == 0` names the node `index`
/// and `lanes > 0` the triangles of leaf packet `index` in those lanes (a contiguous
/// run; during the build, before packing, `lanes` holds the leaf's triangle count and
/// `index` its first triangle in leaf order).
pub(super) const LINK_BITS: u32 = 4;
pub(super) const LINK_LANES: u32 = (1 << LINK_BITS) - 1;
/// Largest node or triangle index a link can hold.
pub(super) const MAX_LINK_INDEX: usize = (u32::MAX >> LINK_BITS) as usize;

/// Unused lanes have the box {(+∞, +∞, +∞)} (squared distance +∞) and are masked out by
/// `valid`.
pub(super) const EMPTY_NODE4: Node4 = Node4 {
    min_x: f32x4::new([f32::INFINITY; 4]),
    min_y: f32x4::new([f32::INFINITY; 4]),
    min_z: f32x4::new([f32::INFINITY; 4]),
    max_x: f32x4::new([f32::INFINITY; 4]),
    max_y: f32x4::new([f32::INFINITY; 4]),
    max_z: f32x4::new([f32::INFINITY; 4]),
    link: [0; 4],
    valid: 0,
    leaves: 0,
};

/// A leaf packet: the triangles of up to four leaves (siblings in one node where they
/// fit), one triangle a lane, their corners in SoA order (a.x, a.y, a.z, b.x, …, c.z;
/// unused lanes are zero and masked out), so that one pass of four-lane arithmetic runs
/// the edge tests of the watertight test on all of them; a leaf is a run of lanes. 192
/// bytes, three cache lines.
#[derive(Clone, Copy, Debug)]
#[repr(C, align(64))]
pub(super) struct Leaf {
    pub(super) v: [f32x4; 9],
    /// The unit normals, in SoA order (the plane-distance filters, and the hit's normal).
    pub(super) n: [f32x4; 3],
}

pub(super) const EMPTY_LEAF: Leaf = Leaf {
    v: [f32x4::new([0.0; 4]); 9],
    n: [f32x4::new([0.0; 4]); 3],
};

impl Leaf {
    /// The corners of lane `k` (as in `Bvh::tris`).
    #[inline(always)]
    pub(super) fn triangle(&self, k: usize) -> [f32; 9] {
        // In place (`map` would copy the vectors out and back through the stack).
        std::array::from_fn(|c| self.v[c].as_array_ref()[k & 3])
    }

    /// The unit normal of lane `k` (as in `Bvh::normals`).
    #[inline(always)]
    pub(super) fn normal(&self, k: usize) -> Vec3 {
        let [x, y, z] = std::array::from_fn(|c| self.n[c].as_array_ref()[k & 3]);
        Vec3::new(x, y, z)
    }
}
