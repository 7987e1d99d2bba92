//! The brute-force references: every query answered by a linear scan over all triangles
//! with the same primitives, for tests and benchmarks to check the BVH's answers against,
//! and for the queries to fall back on when a traversal stack would overflow.

use sss_kernel::Vec3;

use super::closest::distance_squared64;
use super::ray::{major_axis, RayData};
use super::triangle::{closest_on_triangle, corners, watertight};
use super::{Bvh, ClosestPoint, Facing, Hit};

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

    /// The corners of mesh triangle `triangle` as stored (for checks).
    #[must_use]
    pub fn triangle_corners(&self, triangle: u32) -> Option<[Vec3; 3]> {
        self.ids
            .iter()
            .position(|&i| i == triangle)
            .map(|k| corners(&self.tris[k]))
    }
}
