//! The closest-point query: branch and bound over the closest-point query's 4-wide tree,
//! nearer child first.

use sss_kernel::Vec3;
use wide::{f32x4, CmpGt, CmpLe};

use super::layout::{Node4, LINK_BITS, LINK_LANES};
use super::traverse::{order_lanes, Entry};
use super::triangle::{closest_on_triangle, corners};
use super::{Bvh, ClosestPoint, STACK};

/// Squared distances from `p` to the four boxes of a node, and the mask of the valid lanes
/// within `bound`.
#[inline(always)]
pub(super) fn distance4(n: &Node4, p: &[f32x4; 3], bound: f32) -> (f32x4, u32) {
    let zero = f32x4::splat(0.0);
    let dx = (n.min_x - p[0]).fast_max(p[0] - n.max_x).fast_max(zero);
    let dy = (n.min_y - p[1]).fast_max(p[1] - n.max_y).fast_max(zero);
    let dz = (n.min_z - p[2]).fast_max(p[2] - n.max_z).fast_max(zero);
    let d2 = dx * dx + dy * dy + dz * dz;
    let take = d2.cmp_le(f32x4::splat(bound)).move_mask() as u32;
    (d2, take & n.valid)
}

/// Slack of the closest-point pruning bound over the best squared distance found.
const PRUNE_SLACK: f32 = 1.0 + 1e-5;

pub(super) fn distance_squared64(a: Vec3, b: Vec3) -> f64 {
    let d = [
        f64::from(a.x) - f64::from(b.x),
        f64::from(a.y) - f64::from(b.y),
        f64::from(a.z) - f64::from(b.z),
    ];
    d[0] * d[0] + d[1] * d[1] + d[2] * d[2]
}

impl Bvh {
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
        // rounding of the f32 box and plane distances. The bound stays +∞ while the best
        // squared distance is beyond f32's range, where the f32 box distances are +∞ too
        // and prune nothing (a finite bound would prune every box).
        let mut best64 = f64::INFINITY;
        let mut bound = f32::INFINITY;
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
                        bound = d2 as f32 * PRUNE_SLACK;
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
