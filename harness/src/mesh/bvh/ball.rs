//! The ball query (method §6's core switch): whether a closed ball touches the surface.

// The four-lane loops index several arrays in lockstep (that is what vectorises).
#![allow(clippy::needless_range_loop)]

use sss_kernel::Vec3;
use wide::{f32x4, CmpGt, CmpLe};

use super::layout::{Node4, LINK_BITS, LINK_LANES};
use super::triangle::{closest_on_triangle, corners};
use super::{Bvh, SHORT_STACK, STACK};

/// The mask of the valid lanes of a node whose box is within squared distance `r2` of
/// `p`: the squared distances of [`distance4`] to the bit, from the point clamped to each
/// box (`p − clamp(p)` is `±` the same difference, so the same squares). The ball query's
/// own form: the ball query through `distance4` rewritten this way ran 1 % more
/// instructions and 1–4 % slower (5 of 5 alternated rounds), and the closest-point query
/// gained nothing in wall clock from the clamp form.
///
/// [`distance4`]: super::closest::distance4
#[inline(always)]
fn reach4(n: &Node4, p: &[f32x4; 3], r2: f32x4) -> u32 {
    let dx = p[0].fast_max(n.min_x).fast_min(n.max_x) - p[0];
    let dy = p[1].fast_max(n.min_y).fast_min(n.max_y) - p[1];
    let dz = p[2].fast_max(n.min_z).fast_min(n.max_z) - p[2];
    let d2 = dx * dx + dy * dy + dz * dz;
    d2.cmp_le(r2).move_mask() as u32 & n.valid
}

impl Bvh {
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
}
