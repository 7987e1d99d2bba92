//! Fixed query workloads for the BVH's benchmark (`benches/bvh.rs`), its instruction-count
//! driver (`examples/bvh_profile.rs`) and tests: the benchmark's query kinds, drawn from one
//! seeded stream so that every tool measures the same queries.

use sss_kernel::rng::{stream, unit_f32, Stream};
use sss_kernel::Vec3;

use super::{Bvh, Facing};

/// A uniform direction on the unit sphere (two ξ).
#[must_use]
pub fn uniform_direction(rng: &mut Stream) -> Vec3 {
    let z = 1.0 - 2.0 * unit_f32(rng);
    let phi = std::f32::consts::TAU * unit_f32(rng);
    let s = (1.0 - z * z).max(0.0).sqrt();
    Vec3::new(s * phi.cos(), s * phi.sin(), z)
}

/// A uniform point in the box [min, max] (three ξ).
#[must_use]
pub fn point_in(rng: &mut Stream, min: Vec3, max: Vec3) -> Vec3 {
    min + (max - min) * Vec3::new(unit_f32(rng), unit_f32(rng), unit_f32(rng))
}

/// The query sets of one mesh.
#[derive(Clone, Debug)]
pub struct QuerySets {
    /// Incoherent rays: origins uniform in the bounding box, uniform directions.
    pub incoherent: Vec<(Vec3, Vec3)>,
    /// Coherent camera rays: a pinhole at 2.5 diagonals on the +z side looking at the
    /// centre, 26° field of view, √n × √n pixels in scanline order.
    pub camera: Vec<(Vec3, Vec3)>,
    /// Points inside the mesh (a ray's first crossing from them is an exit).
    pub interior: Vec<Vec3>,
    /// Short rays from the interior points: uniform directions, exponential lengths of
    /// mean diagonal/100 (the random walk's query).
    pub short: Vec<(Vec3, Vec3, f32)>,
    /// The ball query's radius, diagonal/100.
    pub radius: f32,
}

impl QuerySets {
    /// `n` queries of each kind over `bvh`'s mesh, from stream (2005, 0).
    #[must_use]
    pub fn new(bvh: &Bvh, n: usize) -> Self {
        let bounds = bvh.bounds();
        let diagonal = bounds.diagonal();
        let mut rng = stream(2005, 0);
        let incoherent = (0..n)
            .map(|_| {
                let o = point_in(&mut rng, bounds.min, bounds.max);
                (o, uniform_direction(&mut rng))
            })
            .collect();
        let side = (n as f64).sqrt() as usize;
        let eye = bounds.center() + Vec3::new(0.0, 0.2, 2.5) * diagonal;
        let forward = (bounds.center() - eye).normalize();
        let right = forward.cross(Vec3::Y).normalize();
        let up = right.cross(forward);
        let half = (13.0_f32).to_radians().tan();
        let camera = (0..side * side)
            .map(|k| {
                let (i, j) = (k % side, k / side);
                let x = (2.0 * (i as f32 + 0.5) / side as f32 - 1.0) * half;
                let y = (1.0 - 2.0 * (j as f32 + 0.5) / side as f32) * half;
                (eye, (forward + right * x + up * y).normalize())
            })
            .collect();
        let mut interior = Vec::with_capacity(n);
        while interior.len() < n {
            let p = point_in(&mut rng, bounds.min, bounds.max);
            let d = uniform_direction(&mut rng);
            if let Some(h) = bvh.closest_hit(p, d, 0.0, f32::INFINITY, Facing::Both) {
                if h.normal.dot(d) > 0.0 {
                    interior.push(p);
                }
            }
        }
        let short = interior
            .iter()
            .map(|&o| {
                let t = -(1.0 - unit_f32(&mut rng)).ln() * diagonal / 100.0;
                (o, uniform_direction(&mut rng), t)
            })
            .collect();
        Self {
            incoherent,
            camera,
            interior,
            short,
            radius: diagonal / 100.0,
        }
    }
}
