//! The per-ray constants (the origin and inverse direction for the slab test, the shear of
//! the watertight triangle test) and Ize's robust slab test on the four boxes of a node.

use sss_kernel::Vec3;
use wide::{f32x4, CmpLe};

use super::layout::Node4;

/// Ize's robust slab test ("Robust BVH Ray Traversal", JCGT 2013): the far distance grown
/// by 2γ₃ (γₙ = nε/(1 − nε), ε = 2⁻²⁴) of the magnitudes involved.
const ROBUST_MARGIN: f32 = 2.0 * (3.0 * f32::EPSILON * 0.5) / (1.0 - 3.0 * f32::EPSILON * 0.5);

/// Per-ray constants.
pub(super) struct RayData {
    pub(super) o: [f32; 3],
    /// The origin and inverse direction, each component splatted over four lanes.
    pub(super) o4: [f32x4; 3],
    pub(super) inv4: [f32x4; 3],
    /// Shear constants of the watertight test (for the axis `kz` of the largest |d|).
    pub(super) sx: f32,
    pub(super) sy: f32,
    pub(super) sz: f32,
}

impl RayData {
    pub(super) fn new(o: Vec3, d: Vec3, kz: usize) -> Self {
        // A zero component gives ±∞ and 0·∞ = NaN in the slab test: keep the inverse finite,
        // but as large as f32 allows (±f32::MAX), so that the slab of an axis the ray runs
        // parallel to within never ends before t = f32::MAX × its distance to the planes
        // (a clamp to 10³⁰ missed hits beyond t = 10³⁰ × that distance).
        let inv = |x: f32| 1.0 / x.abs().max(1.0 / f32::MAX).copysign(x);
        let d = d.to_array();
        let (kx, ky) = ((kz + 1) % 3, (kz + 2) % 3);
        let sz = 1.0 / d[kz];
        let o = o.to_array();
        Self {
            o,
            o4: o.map(f32x4::splat),
            inv4: d.map(|x| f32x4::splat(inv(x))),
            sx: d[kx] * sz,
            sy: d[ky] * sz,
            sz,
        }
    }

    /// Entry distances into the four boxes of a node, clipped below to t_min, and the bit
    /// mask of the valid lanes whose clipped interval [entry, min(exit, t_max)] is not
    /// empty. `min`/`max` are SSE's `minps`/`maxps` (`a < b ? a : b`), lane for lane the
    /// same operations as a scalar `if a < b { a } else { b }`.
    #[inline(always)]
    pub(super) fn slab4(&self, n: &Node4, t_min: f32x4, t_max: f32x4) -> (f32x4, u32) {
        let [ox, oy, oz] = self.o4;
        let [ix, iy, iz] = self.inv4;
        let tx0 = (n.min_x - ox) * ix;
        let tx1 = (n.max_x - ox) * ix;
        let ty0 = (n.min_y - oy) * iy;
        let ty1 = (n.max_y - oy) * iy;
        let tz0 = (n.min_z - oz) * iz;
        let tz1 = (n.max_z - oz) * iz;
        let tn = (tx0.fast_min(tx1).fast_max(ty0.fast_min(ty1)))
            .fast_max(tz0.fast_min(tz1).fast_max(t_min));
        let tf = tx0
            .fast_max(tx1)
            .fast_min(ty0.fast_max(ty1))
            .fast_min(tz0.fast_max(tz1));
        // Grown by the rounding of both ends, whatever their signs (t_min may be < 0).
        let tf = tf + (tf.abs() + tn.abs()) * f32x4::splat(ROBUST_MARGIN);
        let hit = tn.cmp_le(tf.fast_min(t_max)).move_mask() as u32;
        (tn, hit & n.valid)
    }
}

/// The axis of the largest |component| (the watertight test's `kz`).
pub(super) fn major_axis(d: Vec3) -> usize {
    let a = d.abs();
    if a.x >= a.y && a.x >= a.z {
        0
    } else if a.y >= a.z {
        1
    } else {
        2
    }
}
