//! A bounding-volume hierarchy over the triangles of a closed mesh, with the four queries the
//! walks and the renderer need: closest hit, any hit (occlusion), the exact
//! ball-versus-triangles test (SPEC §6's core switch) and the closest surface point (the
//! `nearest` source placement).
//!
//! ## Why our own BVH, not a crate
//! * `obvhs` 0.4 (glam `>=0.33, <0.35`, so glam 0.34 works) builds excellent trees (PLOC,
//!   reinsertion, CWBVH) but its fast traversal is ray-only: a ball or closest-point query
//!   would need our own traversal of its compressed 8-wide nodes anyway, it leans on
//!   `Vec3A` SIMD that the workspace's `scalar-math` glam turns off, it enables glam's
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

// The four-lane loops index several arrays in lockstep (that is what vectorises).
#![allow(clippy::needless_range_loop)]

mod build;
mod collapse;
mod layout;
mod ray;
mod surface;
mod triangle;

use sss_kernel::Vec3;
use wide::{f32x4, CmpGt, CmpLe};

use super::Aabb;
use layout::{Leaf, Node4, LINK_BITS, LINK_LANES};
use ray::{major_axis, RayData};
use triangle::{closest_on_triangle, corners, watertight};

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

/// A traversal stack entry: the entry distance (ray parameter, or squared distance for
/// point queries) used to skip it, and a child link. 8 bytes.
type Entry = (f32, u32);

/// Squared distances from `p` to the four boxes of a node, and the mask of the valid lanes
/// within `bound`.
#[inline(always)]
fn distance4(n: &Node4, p: &[f32x4; 3], bound: f32) -> (f32x4, u32) {
    let zero = f32x4::splat(0.0);
    let dx = (n.min_x - p[0]).fast_max(p[0] - n.max_x).fast_max(zero);
    let dy = (n.min_y - p[1]).fast_max(p[1] - n.max_y).fast_max(zero);
    let dz = (n.min_z - p[2]).fast_max(p[2] - n.max_z).fast_max(zero);
    let d2 = dx * dx + dy * dy + dz * dz;
    let take = d2.cmp_le(f32x4::splat(bound)).move_mask() as u32;
    (d2, take & n.valid)
}

/// The mask of the valid lanes of a node whose box is within squared distance `r2` of
/// `p`: the squared distances of [`distance4`] to the bit, from the point clamped to each
/// box (`p − clamp(p)` is `±` the same difference, so the same squares). The ball query's
/// own form: the ball query through `distance4` rewritten this way ran 1 % more
/// instructions and 1–4 % slower (5 of 5 alternated rounds), and the closest-point query
/// gained nothing in wall clock from the clamp form.
#[inline(always)]
fn reach4(n: &Node4, p: &[f32x4; 3], r2: f32x4) -> u32 {
    let dx = p[0].fast_max(n.min_x).fast_min(n.max_x) - p[0];
    let dy = p[1].fast_max(n.min_y).fast_min(n.max_y) - p[1];
    let dz = p[2].fast_max(n.min_z).fast_min(n.max_z) - p[2];
    let d2 = dx * dx + dy * dy + dz * dz;
    d2.cmp_le(r2).move_mask() as u32 & n.valid
}

/// The lanes of `mask` ordered for an ordered traversal: `out[..k]` in the order they are
/// pushed, so that the last (popped first) has the least key and equal keys pop the
/// higher lane first (the order of a stable insertion by decreasing key). Returns k.
#[inline(always)]
fn order_lanes(key: &[f32; 4], mut mask: u32, out: &mut [usize; 4]) -> usize {
    let mut k = 0;
    while mask != 0 {
        let i = mask.trailing_zeros() as usize & 3;
        mask &= mask - 1;
        // Insertion by decreasing key.
        let mut j = k;
        while j > 0 && key[out[j - 1]] < key[i] {
            out[j] = out[j - 1];
            j -= 1;
        }
        out[j] = i;
        k += 1;
    }
    k
}

/// A candidate hit inside the triangle loop: t = `t_num / det` (both sign-normalised).
#[derive(Clone, Copy)]
struct Candidate {
    tri: u32,
    u: f32,
    v: f32,
    w: f32,
    det: f32,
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

    /// The nearest hit of the ray `origin + t·direction` with t in [t_min, t_max] among the
    /// triangles facing as asked. `direction` need not be unit (t is in its units) but
    /// must be non-zero. Watertight: a ray through an edge or vertex hits at least one of
    /// the triangles that share it.
    #[must_use]
    pub fn closest_hit(
        &self,
        origin: Vec3,
        direction: Vec3,
        t_min: f32,
        t_max: f32,
        facing: Facing,
    ) -> Option<Hit> {
        match major_axis(direction) {
            0 => self.closest_impl::<0, SHORT_STACK>(origin, direction, t_min, t_max, facing),
            1 => self.closest_impl::<1, SHORT_STACK>(origin, direction, t_min, t_max, facing),
            _ => self.closest_impl::<2, SHORT_STACK>(origin, direction, t_min, t_max, facing),
        }
    }

    /// Whether any triangle facing as asked is hit with t in [t_min, t_max] (occlusion).
    #[must_use]
    pub fn any_hit(
        &self,
        origin: Vec3,
        direction: Vec3,
        t_min: f32,
        t_max: f32,
        facing: Facing,
    ) -> bool {
        match major_axis(direction) {
            0 => self.any_impl::<0, SHORT_STACK>(origin, direction, t_min, t_max, facing),
            1 => self.any_impl::<1, SHORT_STACK>(origin, direction, t_min, t_max, facing),
            _ => self.any_impl::<2, SHORT_STACK>(origin, direction, t_min, t_max, facing),
        }
    }

    /// The hit on the triangle in lane `slot & 3` of packet `slot >> 2` at ray parameter `t`,
    /// from the watertight test's unnormalised barycentrics (u, v, w) and determinant
    /// `det` (the same values as [`Bvh::hit_dense`] for that triangle).
    #[inline]
    fn hit(&self, slot: usize, t: f32, u: f32, v: f32, w: f32, det: f32) -> Hit {
        let (packet, lane) = (slot >> 2, slot & 3);
        let inv = 1.0 / det;
        let (u, v, w) = (u * inv, v * inv, w * inv);
        let leaf = &self.leaves[packet];
        let [pa, pb, pc] = corners(&leaf.triangle(lane));
        Hit {
            t,
            triangle: self.leaf_ids[packet][lane & 3],
            barycentric: [u, v, w],
            point: pa * u + pb * v + pc * w,
            normal: leaf.normal(lane),
        }
    }

    /// The hit on leaf-order triangle `tri` (see [`Bvh::hit`]).
    #[inline]
    fn hit_dense(&self, tri: usize, t: f32, u: f32, v: f32, w: f32, det: f32) -> Hit {
        let inv = 1.0 / det;
        let (u, v, w) = (u * inv, v * inv, w * inv);
        let [pa, pb, pc] = corners(&self.tris[tri]);
        Hit {
            t,
            triangle: self.ids[tri],
            barycentric: [u, v, w],
            point: pa * u + pb * v + pc * w,
            normal: self.normals[tri],
        }
    }

    fn closest_impl<const KZ: usize, const N: usize>(
        &self,
        origin: Vec3,
        direction: Vec3,
        t_min: f32,
        t_max: f32,
        facing: Facing,
    ) -> Option<Hit> {
        if self.tris.is_empty() || !origin.is_finite() || !direction.is_finite() {
            return None;
        }
        let r = RayData::new(origin, direction, KZ);
        let t_min = t_min.max(-f32::MAX);
        let t_min4 = f32x4::splat(t_min);
        let flip = direction[KZ] < 0.0;
        // Finite, so that a missed box (entry +∞) never passes `t <= best_t`.
        let mut best_t = t_max.min(f32::MAX);
        let mut best: Option<Candidate> = None;
        let mut leaf = |link: u32, best_t: &mut f32| {
            let (leaf, mut lanes) = self.leaf_candidates::<KZ>(link, &r);
            let packet = (link >> LINK_BITS) << 2;
            while lanes != 0 {
                let k = lanes.trailing_zeros() as usize & 3;
                lanes &= lanes - 1;
                if let Some((u, v, w, det, t)) =
                    watertight::<KZ>(&leaf.triangle(k), &r, t_min, *best_t, facing, flip)
                {
                    *best_t = t / det;
                    best = Some(Candidate {
                        tri: packet | k as u32,
                        u,
                        v,
                        w,
                        det,
                    });
                }
            }
        };
        // Ordered traversal: the nearest child is visited next, the others pushed by
        // decreasing entry distance, and popped entries beyond the current best skipped.
        // (The order, ties included, is that of pushing all hit children sorted and
        // popping the nearest: the same triangles are tested in the same order.)
        let mut stack: [Entry; N] = [(0.0, 0); N];
        let mut sp = 0;
        let mut node = 0_usize;
        'nodes: loop {
            let n = &self.ray_nodes[node];
            let (near, mask) = r.slab4(n, t_min4, f32x4::splat(best_t));
            let rest = mask & mask.wrapping_sub(1);
            let next = if rest == 0 {
                // One child (or none).
                (mask != 0).then(|| n.link[mask.trailing_zeros() as usize & 3])
            } else {
                if sp + 3 > N {
                    return if N < STACK {
                        self.closest_impl::<KZ, STACK>(origin, direction, t_min, t_max, facing)
                    } else {
                        self.closest_hit_brute_force(origin, direction, t_min, t_max, facing)
                    };
                }
                let near = near.to_array();
                if rest & rest.wrapping_sub(1) == 0 {
                    // Two children, lanes i < j: the nearer is visited, j on a tie.
                    let i = mask.trailing_zeros() as usize & 3;
                    let j = rest.trailing_zeros() as usize & 3;
                    let (far, nearer) = if near[i] < near[j] { (j, i) } else { (i, j) };
                    stack[sp] = (near[far], n.link[far]);
                    sp += 1;
                    Some(n.link[nearer])
                } else {
                    let mut order = [0; 4];
                    let k = order_lanes(&near, mask, &mut order);
                    for &i in &order[..k - 1] {
                        stack[sp] = (near[i], n.link[i]);
                        sp += 1;
                    }
                    Some(n.link[order[k - 1]])
                }
            };
            let mut next = next;
            loop {
                if let Some(link) = next {
                    if link & LINK_LANES == 0 {
                        node = (link >> LINK_BITS) as usize;
                        continue 'nodes;
                    }
                    leaf(link, &mut best_t);
                }
                if sp == 0 {
                    break 'nodes;
                }
                sp -= 1;
                let (key, link) = stack[sp];
                next = (key <= best_t).then_some(link);
            }
        }
        let c = best?;
        Some(self.hit(c.tri as usize, best_t, c.u, c.v, c.w, c.det))
    }

    fn any_impl<const KZ: usize, const N: usize>(
        &self,
        origin: Vec3,
        direction: Vec3,
        t_min: f32,
        t_max: f32,
        facing: Facing,
    ) -> bool {
        if self.tris.is_empty() || !origin.is_finite() || !direction.is_finite() {
            return false;
        }
        let r = RayData::new(origin, direction, KZ);
        let t_min = t_min.max(-f32::MAX);
        let flip = direction[KZ] < 0.0;
        let t_max = t_max.min(f32::MAX);
        let (t_min4, t_max4) = (f32x4::splat(t_min), f32x4::splat(t_max));
        let hits = |link: u32| {
            let (leaf, mut lanes) = self.leaf_candidates::<KZ>(link, &r);
            while lanes != 0 {
                let k = lanes.trailing_zeros() as usize & 3;
                lanes &= lanes - 1;
                if watertight::<KZ>(&leaf.triangle(k), &r, t_min, t_max, facing, flip).is_some() {
                    return true;
                }
            }
            false
        };
        // Node indices only; leaves are tested as soon as their box is hit, then the
        // traversal goes on into the first inner child hit, the others pushed.
        let mut stack = [0_u32; N];
        let mut sp = 0;
        let mut node = 0_usize;
        loop {
            let n = &self.ray_nodes[node];
            let (_, mask) = r.slab4(n, t_min4, t_max4);
            let mut leaves = mask & n.leaves;
            while leaves != 0 {
                let i = leaves.trailing_zeros() as usize & 3;
                leaves &= leaves - 1;
                if hits(n.link[i]) {
                    return true;
                }
            }
            let mut inner = mask & !n.leaves;
            if inner == 0 {
                if sp == 0 {
                    return false;
                }
                sp -= 1;
                node = stack[sp] as usize;
                continue;
            }
            if sp + 3 > N {
                return if N < STACK {
                    self.any_impl::<KZ, STACK>(origin, direction, t_min, t_max, facing)
                } else {
                    self.closest_hit_brute_force(origin, direction, t_min, t_max, facing)
                        .is_some()
                };
            }
            node = (n.link[inner.trailing_zeros() as usize & 3] >> LINK_BITS) as usize;
            inner &= inner - 1;
            while inner != 0 {
                let i = inner.trailing_zeros() as usize & 3;
                inner &= inner - 1;
                stack[sp] = n.link[i] >> LINK_BITS;
                sp += 1;
            }
        }
    }

    /// Every crossing of the segment from `origin` along the unit `direction` with t in
    /// [t_min, t_max] (triangles facing either way), appended to `out` in no particular
    /// order, at most `limit` of them: one traversal, where repeated closest-hit queries
    /// would restart from the root for every crossing (the incidence sampler's probes).
    /// Each hit's t and point are those [`Bvh::closest_hit`] reports for that triangle.
    pub fn all_hits(
        &self,
        origin: Vec3,
        direction: Vec3,
        t_min: f32,
        t_max: f32,
        limit: usize,
        out: &mut Vec<Hit>,
    ) {
        match major_axis(direction) {
            0 => self.all_impl::<0>(origin, direction, t_min, t_max, limit, out),
            1 => self.all_impl::<1>(origin, direction, t_min, t_max, limit, out),
            _ => self.all_impl::<2>(origin, direction, t_min, t_max, limit, out),
        }
    }

    fn all_impl<const KZ: usize>(
        &self,
        origin: Vec3,
        direction: Vec3,
        t_min: f32,
        t_max: f32,
        limit: usize,
        out: &mut Vec<Hit>,
    ) {
        if self.tris.is_empty() || !origin.is_finite() || !direction.is_finite() {
            return;
        }
        let r = RayData::new(origin, direction, KZ);
        let t_min = t_min.max(-f32::MAX);
        let flip = direction[KZ] < 0.0;
        let t_max = t_max.min(f32::MAX);
        let (t_min4, t_max4) = (f32x4::splat(t_min), f32x4::splat(t_max));
        let start = out.len();
        let leaf = |link: u32, out: &mut Vec<Hit>| {
            let (leaf, mut lanes) = self.leaf_candidates::<KZ>(link, &r);
            while lanes != 0 {
                let k = lanes.trailing_zeros() as usize & 3;
                lanes &= lanes - 1;
                if out.len() - start >= limit {
                    return;
                }
                if let Some((u, v, w, det, t)) =
                    watertight::<KZ>(&leaf.triangle(k), &r, t_min, t_max, Facing::Both, flip)
                {
                    let slot = ((link >> LINK_BITS) << 2) as usize | k;
                    out.push(self.hit(slot, t / det, u, v, w, det));
                }
            }
        };
        let mut stack = [0_u32; STACK];
        let mut sp = 0;
        let mut node = 0_usize;
        loop {
            let n = &self.ray_nodes[node];
            let (_, mask) = r.slab4(n, t_min4, t_max4);
            let mut leaves = mask & n.leaves;
            while leaves != 0 {
                let i = leaves.trailing_zeros() as usize & 3;
                leaves &= leaves - 1;
                leaf(n.link[i], out);
            }
            let mut inner = mask & !n.leaves;
            if inner == 0 {
                if sp == 0 {
                    return;
                }
                sp -= 1;
                node = stack[sp] as usize;
                continue;
            }
            if sp + 3 > STACK {
                // Impossible for a tree of this depth; answer by brute force.
                out.truncate(start);
                self.all_hits_brute_force(origin, direction, t_min, t_max, limit, out);
                return;
            }
            node = (n.link[inner.trailing_zeros() as usize & 3] >> LINK_BITS) as usize;
            inner &= inner - 1;
            while inner != 0 {
                let i = inner.trailing_zeros() as usize & 3;
                inner &= inner - 1;
                stack[sp] = n.link[i] >> LINK_BITS;
                sp += 1;
            }
        }
    }

    /// [`Bvh::all_hits`] by testing every triangle (for tests, and the overflow fallback).
    pub fn all_hits_brute_force(
        &self,
        origin: Vec3,
        direction: Vec3,
        t_min: f32,
        t_max: f32,
        limit: usize,
        out: &mut Vec<Hit>,
    ) {
        let kz = major_axis(direction);
        let r = RayData::new(origin, direction, kz);
        let flip = direction[kz] < 0.0;
        let start = out.len();
        for (k, tri) in self.tris.iter().enumerate() {
            if out.len() - start >= limit {
                return;
            }
            let hit = match kz {
                0 => watertight::<0>(tri, &r, t_min, t_max, Facing::Both, flip),
                1 => watertight::<1>(tri, &r, t_min, t_max, Facing::Both, flip),
                _ => watertight::<2>(tri, &r, t_min, t_max, Facing::Both, flip),
            };
            if let Some((u, v, w, det, t)) = hit {
                out.push(self.hit_dense(k, t / det, u, v, w, det));
            }
        }
    }

    /// Whether some triangle comes within distance `radius` of `point` (the closed ball
    /// touches the surface). Exact up to the rounding of the point–triangle distance
    /// (Ericson §5.1.5); stops at the first such triangle. A negative or NaN radius touches
    /// nothing.
    #[must_use]
    pub fn ball_intersects(&self, point: Vec3, radius: f32) -> bool {
        if self.tris.is_empty() || radius.is_nan() || radius < 0.0 || !point.is_finite() {
            return false;
        }
        self.ball_impl::<SHORT_STACK>(point, radius)
    }

    fn ball_impl<const N: usize>(&self, point: Vec3, radius: f32) -> bool {
        let r2 = (radius * radius).min(f32::MAX);
        let p = point.to_array();
        let p4 = p.map(f32x4::splat);
        let r2x4 = f32x4::splat(r2);
        let touches = |link: u32| {
            let Some(leaf) = self.leaves.get((link >> LINK_BITS) as usize) else {
                return false;
            };
            // The distance to the plane bounds the distance to the triangle below: four
            // lanes at once, then the exact test on the lanes within reach.
            let (v, n) = (&leaf.v, &leaf.n);
            let h = n[0] * (p4[0] - v[0]) + n[1] * (p4[1] - v[1]) + n[2] * (p4[2] - v[2]);
            let far = (h * h).cmp_gt(r2x4).move_mask() as u32;
            let mut lanes = link & LINK_LANES & !far;
            while lanes != 0 {
                let k = lanes.trailing_zeros() as usize & 3;
                lanes &= lanes - 1;
                let [a, b, c] = corners(&leaf.triangle(k));
                if closest_on_triangle(point, a, b, c).distance_squared(point) <= r2 {
                    return true;
                }
            }
            false
        };
        // Node indices only: leaves within reach are tested as soon as they are seen, and
        // the order of the nodes does not matter for a free ball (the common answer), which
        // must visit every node within reach anyway; so every lane is written to the stack
        // and the stack pointer advanced past the inner ones within reach, without a branch.
        // The entry popped next is this node's highest inner lane in reach (the last one
        // written) if it has one, else the entry below: both are read before the stores,
        // from the node and from the stack, and one is selected without a branch, so that
        // the next node's address does not wait for the stores and the stack pointer.
        // `stack[0]` is a sentinel, so that the entry below always has an index.
        let mut stack = [0_u32; N];
        let mut sp = 1;
        let mut node = 0_usize;
        loop {
            let n = &self.ray_nodes[node];
            let mask = reach4(n, &p4, r2x4);
            let mut leaves = mask & n.leaves;
            while leaves != 0 {
                let i = leaves.trailing_zeros() as usize & 3;
                leaves &= leaves - 1;
                if touches(n.link[i]) {
                    return true;
                }
            }
            if sp + 4 > N {
                return if N < STACK {
                    self.ball_impl::<STACK>(point, radius)
                } else {
                    f64::from(self.distance_brute_force(point)) <= f64::from(radius)
                };
            }
            let inner = mask & !n.leaves;
            let below = stack[sp - 1];
            let last = n.link[(31 - (inner | 1).leading_zeros()) as usize & 3];
            for i in 0..4 {
                stack[sp] = n.link[i];
                sp += (inner >> i) as usize & 1;
            }
            if sp == 1 {
                return false;
            }
            sp -= 1;
            let own = 0_u32.wrapping_sub(u32::from(inner != 0));
            node = ((below ^ ((below ^ last) & own)) >> LINK_BITS) as usize;
        }
    }

    /// The surface point nearest to `point` (branch and bound, nearer child first). `None`
    /// for an empty BVH or a non-finite point.
    #[must_use]
    pub fn closest_point(&self, point: Vec3) -> Option<ClosestPoint> {
        if self.tris.is_empty() || !point.is_finite() {
            return None;
        }
        let p = point.to_array();
        let p4 = p.map(f32x4::splat);
        // The best squared distance in f64 (f32 cannot tell a face point at depth 1 from an
        // edge point 3e-4 beside it), and an f32 bound for pruning, loosened by the
        // rounding of the f32 box and plane distances.
        let mut best64 = f64::INFINITY;
        let mut bound = f32::MAX;
        let mut best: Option<(u32, Vec3)> = None;
        let mut stack: [Entry; STACK] = [(0.0, 0); STACK];
        let mut sp = 1;
        while sp > 0 {
            sp -= 1;
            let (key, link) = stack[sp];
            if key > bound {
                continue;
            }
            if link & LINK_LANES != 0 {
                // From the SoA leaf (the same values as `tris` and `normals`: one array
                // touched, not three).
                let Some(leaf) = self.leaves.get((link >> LINK_BITS) as usize) else {
                    continue;
                };
                // The plane-distance filter on four lanes first, against the bound at
                // the leaf's entry (the bound only shrinks, so a lane it drops the scalar
                // test below would drop too).
                let (v, nv) = (&leaf.v, &leaf.n);
                let h = nv[0] * (p4[0] - v[0]) + nv[1] * (p4[1] - v[1]) + nv[2] * (p4[2] - v[2]);
                let far = (h * h).cmp_gt(f32x4::splat(bound)).move_mask() as u32;
                let mut lanes = link & LINK_LANES & !far;
                while lanes != 0 {
                    let lane = lanes.trailing_zeros() as usize & 3;
                    lanes &= lanes - 1;
                    let k = ((link >> LINK_BITS) as usize) << 2 | lane;
                    let tri = &leaf.triangle(lane);
                    let n = leaf.normal(lane);
                    let h = n.x * (p[0] - tri[0]) + n.y * (p[1] - tri[1]) + n.z * (p[2] - tri[2]);
                    if h * h > bound {
                        continue;
                    }
                    let [a, b, c] = corners(tri);
                    let q = closest_on_triangle(point, a, b, c);
                    let d2 = distance_squared64(q, point);
                    if d2 < best64 {
                        best64 = d2;
                        bound = (d2 as f32 * PRUNE_SLACK).min(f32::MAX);
                        best = Some((k as u32, q));
                    }
                }
                continue;
            }
            let n = &self.nodes[(link >> LINK_BITS) as usize];
            let (d2, mask) = distance4(n, &p4, bound);
            if sp + 4 > STACK {
                return self.closest_point_brute_force(point);
            }
            let d2 = d2.to_array();
            let mut order = [0; 4];
            let k = order_lanes(&d2, mask, &mut order);
            for &i in &order[..k] {
                stack[sp] = (d2[i], n.link[i]);
                sp += 1;
            }
        }
        let (k, q) = best?;
        let (packet, lane) = (k as usize >> 2, k as usize & 3);
        Some(ClosestPoint {
            point: q,
            normal: self.leaves[packet].normal(lane),
            distance: best64.sqrt() as f32,
            triangle: self.leaf_ids[packet][lane],
        })
    }
}

/// Reference answers by a linear scan over all triangles with the same primitives (for
/// tests and benchmarks): the BVH's answers must be identical.
impl Bvh {
    /// [`Bvh::closest_hit`] by brute force. Ties in t go to the lowest mesh index.
    #[must_use]
    pub fn closest_hit_brute_force(
        &self,
        origin: Vec3,
        direction: Vec3,
        t_min: f32,
        t_max: f32,
        facing: Facing,
    ) -> Option<Hit> {
        let kz = major_axis(direction);
        let r = RayData::new(origin, direction, kz);
        let flip = direction[kz] < 0.0;
        let mut best: Option<(f32, usize, f32, f32, f32, f32)> = None;
        for (k, tri) in self.tris.iter().enumerate() {
            let hit = match kz {
                0 => watertight::<0>(tri, &r, t_min, t_max, facing, flip),
                1 => watertight::<1>(tri, &r, t_min, t_max, facing, flip),
                _ => watertight::<2>(tri, &r, t_min, t_max, facing, flip),
            };
            if let Some((u, v, w, det, t)) = hit {
                let t = t / det;
                let better = best
                    .is_none_or(|(bt, bk, ..)| t < bt || (t == bt && self.ids[k] < self.ids[bk]));
                if better {
                    best = Some((t, k, u, v, w, det));
                }
            }
        }
        best.map(|(t, k, u, v, w, det)| self.hit_dense(k, t, u, v, w, det))
    }

    /// The least distance from `point` to any triangle, by brute force (f32, the same
    /// primitive as [`Bvh::ball_intersects`] and [`Bvh::closest_point`]).
    #[must_use]
    pub fn distance_brute_force(&self, point: Vec3) -> f32 {
        self.tris
            .iter()
            .map(|tri| {
                let [a, b, c] = corners(tri);
                closest_on_triangle(point, a, b, c).distance_squared(point)
            })
            .fold(f32::INFINITY, f32::min)
            .sqrt()
    }

    /// [`Bvh::closest_point`] by brute force.
    #[must_use]
    pub fn closest_point_brute_force(&self, point: Vec3) -> Option<ClosestPoint> {
        if !point.is_finite() {
            return None;
        }
        let mut best: Option<(f64, usize, Vec3)> = None;
        for (k, tri) in self.tris.iter().enumerate() {
            let [a, b, c] = corners(tri);
            let q = closest_on_triangle(point, a, b, c);
            let d2 = distance_squared64(q, point);
            if best.is_none_or(|(bd, ..)| d2 < bd) {
                best = Some((d2, k, q));
            }
        }
        best.map(|(d2, k, q)| ClosestPoint {
            point: q,
            normal: self.normals[k],
            distance: d2.sqrt() as f32,
            triangle: self.ids[k],
        })
    }

    /// The corners of mesh triangle `triangle` as stored (for checks).
    #[must_use]
    pub fn triangle_corners(&self, triangle: u32) -> Option<[Vec3; 3]> {
        self.ids
            .iter()
            .position(|&i| i == triangle)
            .map(|k| corners(&self.tris[k]))
    }
}

/// Slack of the closest-point pruning bound over the best squared distance found.
const PRUNE_SLACK: f32 = 1.0 + 1e-5;

fn distance_squared64(a: Vec3, b: Vec3) -> f64 {
    let d = [
        f64::from(a.x) - f64::from(b.x),
        f64::from(a.y) - f64::from(b.y),
        f64::from(a.z) - f64::from(b.z),
    ];
    d[0] * d[0] + d[1] * d[1] + d[2] * d[2]
}
