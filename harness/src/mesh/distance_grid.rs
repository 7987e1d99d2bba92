//! A lower bound on the distance from a point to the mesh, from a grid of exact distances.
//!
//! The unsigned distance d(p) from p to the surface is 1-Lipschitz: for any grid node g,
//! d(p) ≥ d(g) − ‖p − g‖. The grid stores d(g) at the nodes of a regular lattice over the
//! mesh's bounding box (grown by one spacing), computed once by the BVH's exact
//! closest-point query; a query takes the nearest node. The bound is shrunk by a relative
//! [`SAFETY`] and an absolute millionth of the diagonal, far above the rounding of the
//! stored distances and of ‖p − g‖, so that it never exceeds the true distance.
//!
//! What it buys: deep inside a thick medium most queries have an answer that the bound
//! already gives. A segment shorter than the bound cannot reach the surface, and a ball
//! with a radius below it is free. [`super::super::render::mesh_geometry::MeshGeometry`]
//! answers those at once and asks the BVH only otherwise, so the answers are the BVH's
//! own, bit for bit.

// NaN handling is deliberate: `!(x > 0.0)` is true for NaN.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

use rayon::prelude::*;
use sss_kernel::Vec3;

use super::Bvh;

/// The relative shrink of every bound (module docs).
pub const SAFETY: f32 = 1e-4;

/// About how many nodes a grid has by default.
pub const DEFAULT_NODES: usize = 1 << 16;

/// The grid: distances at the nodes origin + spacing·(i, j, k).
#[derive(Clone, Debug)]
pub struct DistanceGrid {
    origin: Vec3,
    spacing: f32,
    inverse_spacing: f32,
    dims: [usize; 3],
    /// d(g) at the nodes, x fastest, then y, then z.
    distance: Vec<f32>,
    /// The absolute shrink (a millionth of the diagonal).
    slack: f32,
}

impl DistanceGrid {
    /// A grid of about `nodes` nodes over the BVH's mesh (at least 2 per axis), or `None`
    /// for an empty or degenerate mesh. The nodes are computed in parallel; the values do
    /// not depend on the thread count.
    #[must_use]
    pub fn new(bvh: &Bvh, nodes: usize) -> Option<Self> {
        let bounds = bvh.bounds();
        let extent = bounds.extent();
        let diagonal = bounds.diagonal();
        if bvh.triangle_count() == 0 || !(diagonal > 0.0) || !diagonal.is_finite() {
            return None;
        }
        // Spacing h with about `nodes` nodes over the box grown by h on every side; a flat
        // box gets a thickness of one spacing.
        let volume = extent.max(Vec3::splat(1e-3 * diagonal));
        let h = (volume.x * volume.y * volume.z / nodes.max(8) as f32).cbrt();
        if !(h > 0.0) || !h.is_finite() {
            return None;
        }
        let origin = bounds.min - Vec3::splat(h);
        let count = |e: f32| ((e + 2.0 * h) / h).ceil() as usize + 1;
        let dims = [count(extent.x), count(extent.y), count(extent.z)];
        let slice = dims[0] * dims[1];
        let mut distance = vec![0.0_f32; slice * dims[2]];
        distance
            .par_chunks_mut(slice)
            .enumerate()
            .for_each(|(k, plane)| {
                for (index, d) in plane.iter_mut().enumerate() {
                    let (i, j) = (index % dims[0], index / dims[0]);
                    let g = origin + Vec3::new(i as f32, j as f32, k as f32) * h;
                    *d = bvh.closest_point(g).map_or(0.0, |c| c.distance);
                }
            });
        Some(Self {
            origin,
            spacing: h,
            inverse_spacing: 1.0 / h,
            dims,
            distance,
            slack: 1e-6 * diagonal,
        })
    }

    /// The nearest node to `p`: its stored distance d(g) and ‖p − g‖², or `None` outside
    /// the grid or for a non-finite `p`.
    #[inline]
    fn nearest(&self, p: Vec3) -> Option<(f32, f32)> {
        let q = (p - self.origin) * self.inverse_spacing + Vec3::splat(0.5);
        // Truncation is the floor for q ≥ 0; NaN fails the test.
        if !(q.x >= 0.0 && q.y >= 0.0 && q.z >= 0.0) {
            return None;
        }
        let (i, j, k) = (q.x as usize, q.y as usize, q.z as usize);
        if i >= self.dims[0] || j >= self.dims[1] || k >= self.dims[2] {
            return None;
        }
        let d = *self
            .distance
            .get(i + self.dims[0] * (j + self.dims[1] * k))?;
        let g = self.origin + Vec3::new(i as f32, j as f32, k as f32) * self.spacing;
        Some((d, (p - g).length_squared()))
    }

    /// A lower bound on the distance from `p` to the surface: 0 outside the grid or for a
    /// non-finite `p` (no information), else max(0, (d(g) − ‖p − g‖)(1 − SAFETY) − slack)
    /// with g the nearest node.
    #[must_use]
    pub fn lower_bound(&self, p: Vec3) -> f32 {
        self.nearest(p).map_or(0.0, |(d, g2)| {
            ((d - g2.sqrt()) * (1.0 - SAFETY) - self.slack).max(0.0)
        })
    }

    /// Whether `r < lower_bound(p)`, without the square root: with
    /// m = d(g) − (r + slack)/(1 − SAFETY), whether m > 0 and ‖p − g‖² < m². (Both sides
    /// are the same inequality; the squared form may differ from the other in the last
    /// ulp, and both stay below the true distance by the margins.)
    #[must_use]
    #[inline]
    pub fn exceeds(&self, p: Vec3, r: f32) -> bool {
        match self.nearest(p) {
            Some((d, g2)) => {
                let m = d - (r + self.slack) / (1.0 - SAFETY);
                m > 0.0 && g2 < m * m
            }
            None => false,
        }
    }

    /// Whether the grid proves that the closed ball of radius `r` around `p` meets the
    /// surface: d(p) ≤ d(g) + ‖p − g‖ (the distance is 1-Lipschitz) for the nearest node
    /// g, so the ball reaches the surface if r exceeds that bound grown by the margins,
    /// r > (d(g) + ‖p − g‖)(1 + SAFETY) + slack. `false` outside the grid or for a
    /// non-finite `p` (no information).
    #[must_use]
    #[inline]
    pub fn falls_short(&self, p: Vec3, r: f32) -> bool {
        match self.nearest(p) {
            Some((d, g2)) => r > (d + g2.sqrt()) * (1.0 + SAFETY) + self.slack,
            None => false,
        }
    }

    /// The node spacing.
    #[must_use]
    pub fn spacing(&self) -> f32 {
        self.spacing
    }

    /// The number of nodes.
    #[must_use]
    pub fn node_count(&self) -> usize {
        self.distance.len()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::builtin;
    use sss_kernel::rng::{stream, unit_f32};

    /// The bound never exceeds the BVH's exact distance, is positive deep inside, and is
    /// 0 outside the grid and for NaN.
    #[test]
    fn the_bound_is_below_the_exact_distance() {
        let mesh = builtin::bunny();
        let bvh = Bvh::new(&mesh);
        let grid = DistanceGrid::new(&bvh, 4096).unwrap();
        let b = bvh.bounds();
        let mut rng = stream(3, 0);
        let mut positive = 0;
        for _ in 0..20_000 {
            let t = Vec3::new(unit_f32(&mut rng), unit_f32(&mut rng), unit_f32(&mut rng));
            let p = b.min - b.extent() * 0.1 + b.extent() * 1.2 * t;
            let exact = bvh.closest_point(p).unwrap().distance;
            let bound = grid.lower_bound(p);
            assert!(bound <= exact, "{p}: bound {bound} > distance {exact}");
            assert!(
                !grid.exceeds(p, exact),
                "{p}: a ball of the exact radius is not free"
            );
            assert_eq!(grid.exceeds(p, 0.5 * bound), bound > 0.0, "{p}");
            if bound > 0.5 * exact {
                positive += 1;
            }
        }
        // Most points are more than a spacing from the surface: the bound is informative.
        assert!(positive > 5_000, "{positive}");
        assert_eq!(grid.lower_bound(b.max + b.extent() * 3.0), 0.0);
        assert_eq!(grid.lower_bound(Vec3::NAN), 0.0);
        assert!(!grid.exceeds(Vec3::NAN, 0.0));
    }

    /// A ball the grid says falls short of a free one does reach the surface, and the
    /// test says so for most balls a little wider than the exact distance.
    #[test]
    fn a_ball_wider_than_the_upper_bound_reaches_the_surface() {
        let mesh = builtin::bunny();
        let bvh = Bvh::new(&mesh);
        let grid = DistanceGrid::new(&bvh, 4096).unwrap();
        let b = bvh.bounds();
        let mut rng = stream(4, 0);
        let mut proven = 0;
        for _ in 0..20_000 {
            let t = Vec3::new(unit_f32(&mut rng), unit_f32(&mut rng), unit_f32(&mut rng));
            let p = b.min - b.extent() * 0.1 + b.extent() * 1.2 * t;
            let exact = bvh.closest_point(p).unwrap().distance;
            for r in [0.5 * exact, exact, 2.0 * exact + grid.spacing()] {
                if grid.falls_short(p, r) {
                    assert!(r >= exact, "{p}: r = {r} < distance {exact}");
                    proven += 1;
                }
            }
            assert!(!grid.falls_short(p, 0.5 * exact), "{p}");
        }
        assert!(proven > 10_000, "{proven}");
        assert!(!grid.falls_short(Vec3::NAN, 1e30));
        assert!(!grid.falls_short(b.max + b.extent() * 3.0, 1e30));
    }
}
