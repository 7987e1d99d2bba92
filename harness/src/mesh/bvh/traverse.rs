//! The ray queries: the closest hit (ordered traversal), any hit (occlusion) and all hits,
//! over the ray and ball queries' 4-wide tree.

use sss_kernel::Vec3;
use wide::f32x4;

use super::layout::{LINK_BITS, LINK_LANES};
use super::ray::{major_axis, RayData};
use super::triangle::{corners, watertight};
use super::{Bvh, Facing, Hit, SHORT_STACK, STACK};

/// A traversal stack entry: the entry distance (ray parameter, or squared distance for
/// point queries) used to skip it, and a child link. 8 bytes.
pub(super) type Entry = (f32, u32);

/// The lanes of `mask` ordered for an ordered traversal: `out[..k]` in the order they are
/// pushed, so that the last (popped first) has the least key and equal keys pop the
/// higher lane first (the order of a stable insertion by decreasing key). Returns k.
#[inline(always)]
pub(super) fn order_lanes(key: &[f32; 4], mut mask: u32, out: &mut [usize; 4]) -> usize {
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

/// The barycentric weights from the watertight test's (U, V, W) and det > 0 (which is
/// their sum): by the reciprocal of det, or for a subnormal det, whose reciprocal is +∞,
/// by division (so that they stay finite, in [0, 1]).
#[inline(always)]
fn barycentric(u: f32, v: f32, w: f32, det: f32) -> (f32, f32, f32) {
    let inv = 1.0 / det;
    if inv.is_finite() {
        (u * inv, v * inv, w * inv)
    } else {
        (u / det, v / det, w / det)
    }
}

impl Bvh {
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
        let (u, v, w) = barycentric(u, v, w, det);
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
    pub(super) fn hit_dense(&self, tri: usize, t: f32, u: f32, v: f32, w: f32, det: f32) -> Hit {
        let (u, v, w) = barycentric(u, v, w, det);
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
}
