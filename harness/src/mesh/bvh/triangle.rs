//! The triangle tests: the watertight ray–triangle test of Woop, Benthin and Wald, with its
//! edge tests run on the four lanes of a leaf packet first, and the closest point on a
//! triangle (Ericson).

use sss_kernel::Vec3;
use wide::{f32x4, CmpEq, CmpGt, CmpLt};

use super::layout::{Leaf, EMPTY_LEAF, LINK_BITS, LINK_LANES};
use super::ray::RayData;
use super::{Bvh, Facing};

/// Woop–Benthin–Wald watertight ray–triangle test, for the ray's major axis `KZ`.
/// Returns (U, V, W, det, T) with the hit at t = T/det, or `None` for a miss, a triangle
/// facing the wrong way, or t outside [t_min, t_max].
#[inline(always)]
pub(super) fn watertight<const KZ: usize>(
    tri: &[f32; 9],
    r: &RayData,
    t_min: f32,
    t_max: f32,
    facing: Facing,
    flip: bool,
) -> Option<(f32, f32, f32, f32, f32)> {
    let kx = (KZ + 1) % 3;
    let ky = (KZ + 2) % 3;
    let o = &r.o;
    let a = [tri[0] - o[0], tri[1] - o[1], tri[2] - o[2]];
    let b = [tri[3] - o[0], tri[4] - o[1], tri[5] - o[2]];
    let c = [tri[6] - o[0], tri[7] - o[1], tri[8] - o[2]];
    let ax = a[kx] - r.sx * a[KZ];
    let ay = a[ky] - r.sy * a[KZ];
    let bx = b[kx] - r.sx * b[KZ];
    let by = b[ky] - r.sy * b[KZ];
    let cx = c[kx] - r.sx * c[KZ];
    let cy = c[ky] - r.sy * c[KZ];
    let mut u = cx * by - cy * bx;
    let mut v = ax * cy - ay * cx;
    let mut w = bx * ay - by * ax;
    if u == 0.0 || v == 0.0 || w == 0.0 {
        // On an edge to f32 precision: decide in f64, exactly as the paper prescribes.
        let f = f64::from;
        u = (f(cx) * f(by) - f(cy) * f(bx)) as f32;
        v = (f(ax) * f(cy) - f(ay) * f(cx)) as f32;
        w = (f(bx) * f(ay) - f(by) * f(ax)) as f32;
    }
    if (u < 0.0 || v < 0.0 || w < 0.0) && (u > 0.0 || v > 0.0 || w > 0.0) {
        return None;
    }
    if !(u.is_finite() && v.is_finite() && w.is_finite()) {
        // The products overflowed f32 (coordinates beyond about 10¹⁹ from the origin).
        return watertight_wide(
            [ax, ay, bx, by, cx, cy],
            [a[KZ], b[KZ], c[KZ]],
            r,
            t_min,
            t_max,
            facing,
            flip,
        );
    }
    let det = u + v + w;
    // det < 0 ⟺ the ray leaves through the triangle (n · d > 0), for kx, ky, kz a cyclic
    // permutation and d[kz] > 0; a negative d[kz] mirrors the projection.
    let exit = (det < 0.0) != flip;
    match facing {
        Facing::Both => {}
        Facing::Exit if exit => {}
        Facing::Entry if !exit => {}
        _ => return None,
    }
    if det == 0.0 || det.is_nan() {
        return None;
    }
    let az = r.sz * a[KZ];
    let bz = r.sz * b[KZ];
    let cz = r.sz * c[KZ];
    let t = u * az + v * bz + w * cz;
    if !(t.is_finite() && det.is_finite()) {
        return watertight_wide(
            [ax, ay, bx, by, cx, cy],
            [a[KZ], b[KZ], c[KZ]],
            r,
            t_min,
            t_max,
            facing,
            flip,
        );
    }
    // Sign-normalise so that det > 0.
    let (t, det, u, v, w) = if det < 0.0 {
        (-t, -det, -u, -v, -w)
    } else {
        (t, det, u, v, w)
    };
    if t >= t_min * det && t <= t_max * det {
        Some((u, v, w, det, t))
    } else {
        None
    }
}

/// The end of [`watertight`] in f64, for a triangle whose f32 edge functions or ray
/// parameter overflow: the same sheared corners (so edges shared with triangles tested
/// in f32 stay watertight), the edge functions, determinant and t in f64, returned
/// normalised (det = 1). `None` also where t is beyond f32's range.
#[cold]
fn watertight_wide(
    [ax, ay, bx, by, cx, cy]: [f32; 6],
    z: [f32; 3],
    r: &RayData,
    t_min: f32,
    t_max: f32,
    facing: Facing,
    flip: bool,
) -> Option<(f32, f32, f32, f32, f32)> {
    let f = f64::from;
    let u = f(cx) * f(by) - f(cy) * f(bx);
    let v = f(ax) * f(cy) - f(ay) * f(cx);
    let w = f(bx) * f(ay) - f(by) * f(ax);
    if (u < 0.0 || v < 0.0 || w < 0.0) && (u > 0.0 || v > 0.0 || w > 0.0) {
        return None;
    }
    let det = u + v + w;
    let exit = (det < 0.0) != flip;
    match facing {
        Facing::Both => {}
        Facing::Exit if exit => {}
        Facing::Entry if !exit => {}
        _ => return None,
    }
    if det == 0.0 || !det.is_finite() {
        return None;
    }
    let sz = f(r.sz);
    let t = (u * (sz * f(z[0])) + v * (sz * f(z[1])) + w * (sz * f(z[2]))) / det;
    let t32 = t as f32;
    if t32.is_finite() && t32 >= t_min && t32 <= t_max {
        Some((
            (u / det) as f32,
            (v / det) as f32,
            (w / det) as f32,
            1.0,
            t32,
        ))
    } else {
        None
    }
}

impl Bvh {
    /// The triangles of the leaf `link` that can pass the watertight test's edge tests,
    /// as a lane mask (lane k: triangle `first + k`), and `first`. Four lanes at once, the
    /// same f32 operations as [`watertight`]: a lane is dropped only if its U, V, W are
    /// all non-zero and of mixed signs, where the scalar test gives `None` too; the lanes
    /// kept go through the scalar test, so the answers are the same bit for bit.
    #[inline(always)]
    pub(super) fn leaf_candidates<const KZ: usize>(&self, link: u32, r: &RayData) -> (&Leaf, u32) {
        let Some(leaf) = self.leaves.get((link >> LINK_BITS) as usize) else {
            return (&EMPTY_LEAF, 0);
        };
        let kx = (KZ + 1) % 3;
        let ky = (KZ + 2) % 3;
        let v = &leaf.v;
        let o = &r.o4;
        let (sx, sy) = (f32x4::splat(r.sx), f32x4::splat(r.sy));
        let (az, bz, cz) = (v[KZ] - o[KZ], v[3 + KZ] - o[KZ], v[6 + KZ] - o[KZ]);
        let ax = (v[kx] - o[kx]) - sx * az;
        let ay = (v[ky] - o[ky]) - sy * az;
        let bx = (v[3 + kx] - o[kx]) - sx * bz;
        let by = (v[3 + ky] - o[ky]) - sy * bz;
        let cx = (v[6 + kx] - o[kx]) - sx * cz;
        let cy = (v[6 + ky] - o[ky]) - sy * cz;
        let u = cx * by - cy * bx;
        let vv = ax * cy - ay * cx;
        let w = bx * ay - by * ax;
        let zero = f32x4::splat(0.0);
        let any_zero = u.cmp_eq(zero) | vv.cmp_eq(zero) | w.cmp_eq(zero);
        let neg = u.cmp_lt(zero) | vv.cmp_lt(zero) | w.cmp_lt(zero);
        let pos = u.cmp_gt(zero) | vv.cmp_gt(zero) | w.cmp_gt(zero);
        let rejected = (neg & pos).move_mask() as u32 & !(any_zero.move_mask() as u32);
        (leaf, link & LINK_LANES & !rejected)
    }
}

/// Least and greatest coordinate magnitudes (of the edges and of `p − a`) for which
/// [`closest_in_f32`] neither overflows nor underflows: its region tests multiply pairs of
/// dot products, fourth powers of the coordinates (≤ 216 m⁴ for a magnitude m).
const F32_LEAST: f32 = 1.0 / (1 << 30) as f32;
const F32_GREATEST: f32 = (1 << 29) as f32;

/// The point of the triangle (a, b, c) nearest to `p`: Ericson, *Real-Time Collision
/// Detection*, §5.1.5 (Voronoi regions of the vertices, then of the edges, then the face),
/// in f32 where its fourth-power products fit, else in f64 (edges or a distance beyond
/// about 5·10⁸, or below 10⁻⁹, in the units of the mesh), and for a degenerate triangle
/// whose face region divides by zero, the nearest point of its three edges. Always
/// finite for finite arguments.
#[inline(always)]
pub(super) fn closest_on_triangle(p: Vec3, a: Vec3, b: Vec3, c: Vec3) -> Vec3 {
    let m = (b - a)
        .abs()
        .max((c - a).abs())
        .max((p - a).abs())
        .max_element();
    if (F32_LEAST..=F32_GREATEST).contains(&m) {
        let q = closest_in_f32(p, a, b, c);
        if q.is_finite() {
            return q;
        }
    }
    closest_in_f64(p, a, b, c)
}

/// [`closest_on_triangle`] in f64, with the edges' nearest point for a degenerate
/// triangle (where a region's division is by zero).
#[cold]
#[allow(clippy::many_single_char_names)]
fn closest_in_f64(p: Vec3, a: Vec3, b: Vec3, c: Vec3) -> Vec3 {
    use crate::mesh::{dot, dvec, sub, D3};
    let axpy = |x: D3, s: f64, y: D3| [x[0] + s * y[0], x[1] + s * y[1], x[2] + s * y[2]];
    let to32 = |q: D3| Vec3::new(q[0] as f32, q[1] as f32, q[2] as f32);
    let (p, a, b, c) = (dvec(p), dvec(a), dvec(b), dvec(c));
    let on_segment = |x: D3, y: D3| {
        let xy = sub(y, x);
        let l2 = dot(xy, xy);
        let t = if l2 > 0.0 {
            (dot(sub(p, x), xy) / l2).clamp(0.0, 1.0)
        } else {
            0.0
        };
        axpy(x, t, xy)
    };
    let edges = || {
        [on_segment(a, b), on_segment(b, c), on_segment(c, a)]
            .into_iter()
            .map(|q| (dot(sub(p, q), sub(p, q)), q))
            .min_by(|x, y| x.0.total_cmp(&y.0))
            .map_or(a, |(_, q)| q)
    };
    let q = ericson64(p, a, b, c);
    if q.iter().all(|x| x.is_finite()) {
        to32(q)
    } else {
        to32(edges())
    }
}

/// Ericson's algorithm in f64 (non-finite for a degenerate triangle where a region's
/// division is by zero).
#[allow(clippy::many_single_char_names)]
fn ericson64(p: [f64; 3], a: [f64; 3], b: [f64; 3], c: [f64; 3]) -> [f64; 3] {
    use crate::mesh::{dot, sub, D3};
    let axpy = |x: D3, s: f64, y: D3| [x[0] + s * y[0], x[1] + s * y[1], x[2] + s * y[2]];
    let ab = sub(b, a);
    let ac = sub(c, a);
    let ap = sub(p, a);
    let d1 = dot(ab, ap);
    let d2 = dot(ac, ap);
    if d1 <= 0.0 && d2 <= 0.0 {
        return a;
    }
    let bp = sub(p, b);
    let d3 = dot(ab, bp);
    let d4 = dot(ac, bp);
    if d3 >= 0.0 && d4 <= d3 {
        return b;
    }
    let vc = d1 * d4 - d3 * d2;
    if vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0 {
        return axpy(a, d1 / (d1 - d3), ab);
    }
    let cp = sub(p, c);
    let d5 = dot(ab, cp);
    let d6 = dot(ac, cp);
    if d6 >= 0.0 && d5 <= d6 {
        return c;
    }
    let vb = d5 * d2 - d1 * d6;
    if vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0 {
        return axpy(a, d2 / (d2 - d6), ac);
    }
    let va = d3 * d6 - d5 * d4;
    if va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0 {
        let w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
        return axpy(b, w, sub(c, b));
    }
    let sum = va + vb + vc;
    axpy(axpy(a, vb / sum, ab), vc / sum, ac)
}

/// [`closest_on_triangle`] in f32 (NaN for a degenerate triangle whose face region
/// divides by zero).
#[inline(always)]
#[allow(clippy::many_single_char_names)]
fn closest_in_f32(p: Vec3, a: Vec3, b: Vec3, c: Vec3) -> Vec3 {
    let ab = b - a;
    let ac = c - a;
    let ap = p - a;
    let d1 = ab.dot(ap);
    let d2 = ac.dot(ap);
    if d1 <= 0.0 && d2 <= 0.0 {
        return a;
    }
    let bp = p - b;
    let d3 = ab.dot(bp);
    let d4 = ac.dot(bp);
    if d3 >= 0.0 && d4 <= d3 {
        return b;
    }
    let vc = d1 * d4 - d3 * d2;
    if vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0 {
        let v = d1 / (d1 - d3);
        return a + ab * v;
    }
    let cp = p - c;
    let d5 = ab.dot(cp);
    let d6 = ac.dot(cp);
    if d6 >= 0.0 && d5 <= d6 {
        return c;
    }
    let vb = d5 * d2 - d1 * d6;
    if vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0 {
        let w = d2 / (d2 - d6);
        return a + ac * w;
    }
    let va = d3 * d6 - d5 * d4;
    if va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0 {
        let w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
        return b + (c - b) * w;
    }
    let denom = 1.0 / (va + vb + vc);
    let v = vb * denom;
    let w = vc * denom;
    a + ab * v + ac * w
}

pub(super) fn corners(t: &[f32; 9]) -> [Vec3; 3] {
    [
        Vec3::new(t[0], t[1], t[2]),
        Vec3::new(t[3], t[4], t[5]),
        Vec3::new(t[6], t[7], t[8]),
    ]
}
