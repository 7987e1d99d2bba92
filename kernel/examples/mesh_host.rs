//! Hosting the kernel's hybrid on a renderer's own triangles: a 48 × 48 image of a
//! translucent icosphere under a point light, seen through a pinhole camera. Run with
//! `cargo run --release -p sss-kernel --example mesh_host`; it writes
//! `out/mesh_host.pfm` (linear radiance) and `out/mesh_host.ppm` (for viewing) under the
//! current directory and prints the mean pixel value.
//!
//! What the host writes, all of it below:
//!
//! * the kernel's `geometry::Surface` (where a flight leaves the medium, the core test,
//!   the closest surface point) and `geometry::ProbeSurface` (every crossing of a probe
//!   segment), here by brute force over a triangle list;
//! * a `walk::Connection`: next-event estimation from a point inside toward the light
//!   along a straight line (method §5.8);
//! * a `walk::Irradiance`: the light crossing into the medium at a surface point, for
//!   the dipole;
//! * the camera loop: the entry point, the refraction into the medium
//!   (`walk::refract_in`) and one `walk::eye_walk` per sample, with the kernel's
//!   `walk::ProbeHandoff` and `incidence::IncidenceSampler` doing the hybrid's
//!   hand-off on the mesh (method §6.11, §7).

// The host is std code; the libm rule binds the kernel.
#![allow(clippy::disallowed_methods)]
// NaN handling is deliberate: `!(x > 0.0)` is true for NaN.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

use std::io::Write;

use sss_kernel::dipole::Dipole;
use sss_kernel::exit::{ExitLobe, ExitWeight};
use sss_kernel::fresnel::{fresnel_transmittance, refract};
use sss_kernel::geometry::{HitBuffer, ProbeSurface, Surface, SurfacePoint};
use sss_kernel::hybrid::SourcePlacement;
use sss_kernel::incidence::IncidenceSampler;
use sss_kernel::rng::{stream, unit_f32};
use sss_kernel::walk::{
    eye_walk, refract_in, Connection, Irradiance, LightSample, Method, Outcome, PathStart,
    ProbeHandoff, WalkConfig,
};
use sss_kernel::{Medium, Rng, Vec3};

/// One triangle, with what the queries need precomputed.
struct Triangle {
    a: Vec3,
    e1: Vec3,
    e2: Vec3,
    /// Outward unit normal (flat).
    normal: Vec3,
    /// A bounding sphere, for the early-out of the ball and closest-point queries.
    centre: Vec3,
    radius: f32,
}

impl Triangle {
    fn new(a: Vec3, b: Vec3, c: Vec3) -> Self {
        let centre = (a + b + c) / 3.0;
        let radius = (a - centre)
            .length()
            .max((b - centre).length())
            .max((c - centre).length());
        Self {
            a,
            e1: b - a,
            e2: c - a,
            normal: (b - a).cross(c - a).normalize(),
            centre,
            radius,
        }
    }

    /// The parameter t of the line `o + t·d` through the triangle (Möller–Trumbore), if
    /// it crosses it.
    fn crossing(&self, o: Vec3, d: Vec3) -> Option<f32> {
        let p = d.cross(self.e2);
        let det = self.e1.dot(p);
        if det.abs() < 1e-12 {
            return None;
        }
        let inv = 1.0 / det;
        let s = o - self.a;
        let u = s.dot(p) * inv;
        if !(0.0..=1.0).contains(&u) {
            return None;
        }
        let q = s.cross(self.e1);
        let v = d.dot(q) * inv;
        if v < 0.0 || u + v > 1.0 {
            return None;
        }
        Some(self.e2.dot(q) * inv)
    }

    /// The point of the triangle nearest to `p` (Ericson, *Real-Time Collision
    /// Detection*, §5.1.5).
    fn closest(&self, p: Vec3) -> Vec3 {
        let (a, ab, ac) = (self.a, self.e1, self.e2);
        let ap = p - a;
        let (d1, d2) = (ab.dot(ap), ac.dot(ap));
        if d1 <= 0.0 && d2 <= 0.0 {
            return a;
        }
        let bp = p - (a + ab);
        let (d3, d4) = (ab.dot(bp), ac.dot(bp));
        if d3 >= 0.0 && d4 <= d3 {
            return a + ab;
        }
        let vc = d1 * d4 - d3 * d2;
        if vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0 {
            return a + ab * (d1 / (d1 - d3));
        }
        let cp = p - (a + ac);
        let (d5, d6) = (ab.dot(cp), ac.dot(cp));
        if d6 >= 0.0 && d5 <= d6 {
            return a + ac;
        }
        let vb = d5 * d2 - d1 * d6;
        if vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0 {
            return a + ac * (d2 / (d2 - d6));
        }
        let va = d3 * d6 - d5 * d4;
        if va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0 {
            return (a + ab) + (ac - ab) * ((d4 - d3) / ((d4 - d3) + (d5 - d6)));
        }
        let denom = 1.0 / (va + vb + vc);
        a + ab * (vb * denom) + ac * (vc * denom)
    }
}

/// A closed, outward-wound triangle mesh: the medium is its inside.
struct Mesh {
    triangles: Vec<Triangle>,
    /// How far behind its origin a query still counts a crossing (rounding), and the
    /// offset of shadow rays off the surface.
    tolerance: f32,
}

impl Mesh {
    /// A sphere of `radius` around the origin: an icosahedron subdivided `levels` times
    /// (20 · 4^levels triangles), vertices pushed onto the sphere.
    fn icosphere(radius: f32, levels: u32) -> Self {
        let t = (1.0 + 5f32.sqrt()) / 2.0;
        let v = [
            [-1.0, t, 0.0],
            [1.0, t, 0.0],
            [-1.0, -t, 0.0],
            [1.0, -t, 0.0],
            [0.0, -1.0, t],
            [0.0, 1.0, t],
            [0.0, -1.0, -t],
            [0.0, 1.0, -t],
            [t, 0.0, -1.0],
            [t, 0.0, 1.0],
            [-t, 0.0, -1.0],
            [-t, 0.0, 1.0],
        ]
        .map(|p| Vec3::from_array(p).normalize());
        let faces = [
            [0, 11, 5],
            [0, 5, 1],
            [0, 1, 7],
            [0, 7, 10],
            [0, 10, 11],
            [1, 5, 9],
            [5, 11, 4],
            [11, 10, 2],
            [10, 7, 6],
            [7, 1, 8],
            [3, 9, 4],
            [3, 4, 2],
            [3, 2, 6],
            [3, 6, 8],
            [3, 8, 9],
            [4, 9, 5],
            [2, 4, 11],
            [6, 2, 10],
            [8, 6, 7],
            [9, 8, 1],
        ];
        let mut soup: Vec<[Vec3; 3]> = faces.iter().map(|f| f.map(|i| v[i])).collect();
        for _ in 0..levels {
            soup = soup
                .iter()
                .flat_map(|&[a, b, c]| {
                    let (ab, bc, ca) = (
                        (a + b).normalize(),
                        (b + c).normalize(),
                        (c + a).normalize(),
                    );
                    [[a, ab, ca], [ab, b, bc], [ca, bc, c], [ab, bc, ca]]
                })
                .collect();
        }
        let triangles = soup
            .into_iter()
            .map(|[a, b, c]| {
                let (a, b, c) = (a * radius, b * radius, c * radius);
                // Wind every face outward (its normal away from the centre).
                if (b - a).cross(c - a).dot(a + b + c) > 0.0 {
                    Triangle::new(a, b, c)
                } else {
                    Triangle::new(a, c, b)
                }
            })
            .collect();
        Self {
            triangles,
            tolerance: 1e-5 * radius,
        }
    }

    /// The nearest crossing with `t` in [−tolerance, t_max] of a triangle that `keep`
    /// accepts (by the sign of `normal · d`), with t clamped to ≥ 0.
    fn nearest(
        &self,
        o: Vec3,
        d: Vec3,
        t_max: f32,
        keep: impl Fn(f32) -> bool,
    ) -> Option<SurfacePoint> {
        let mut best: Option<(f32, &Triangle)> = None;
        for tri in &self.triangles {
            if !keep(tri.normal.dot(d)) {
                continue;
            }
            if let Some(t) = tri.crossing(o, d) {
                if t >= -self.tolerance && t <= t_max && best.is_none_or(|(b, _)| t < b) {
                    best = Some((t, tri));
                }
            }
        }
        best.map(|(t, tri)| {
            let t = t.max(0.0);
            SurfacePoint {
                point: o + d * t,
                normal: tri.normal,
                distance: t,
            }
        })
    }

    /// Where a camera ray enters the medium: the nearest front-facing crossing.
    fn hit_from_outside(&self, o: Vec3, d: Vec3) -> Option<SurfacePoint> {
        self.nearest(o, d, f32::INFINITY, |cos| cos < 0.0)
    }

    /// Whether the mesh blocks the segment from the surface point `from` (outward
    /// `normal`) to `to`.
    fn occluded(&self, from: Vec3, normal: Vec3, to: Vec3) -> bool {
        let start = from + normal * self.tolerance;
        let d = to - start;
        let length = d.length();
        let d = d / length;
        self.triangles.iter().any(|tri| {
            tri.crossing(start, d)
                .is_some_and(|t| t > 0.0 && t < length)
        })
    }
}

impl Surface for Mesh {
    /// Leaving from inside: the nearest crossing of a triangle the segment runs out
    /// through (`normal · direction > 0`). A flight that starts on the surface heading in
    /// ignores its own triangle; one heading out reports t = 0.
    fn intersect(&self, origin: Vec3, direction: Vec3, t_max: f32) -> Option<SurfacePoint> {
        self.nearest(origin, direction, t_max, |cos| cos > 0.0)
    }

    fn ball_is_free(&self, point: Vec3, radius: f32) -> bool {
        self.triangles.iter().all(|tri| {
            (point - tri.centre).length() - tri.radius > radius
                || (tri.closest(point) - point).length() > radius
        })
    }

    fn closest_point(&self, point: Vec3) -> SurfacePoint {
        let mut best = SurfacePoint {
            point,
            normal: Vec3::Z,
            distance: f32::INFINITY,
        };
        for tri in &self.triangles {
            if (point - tri.centre).length() - tri.radius >= best.distance {
                continue;
            }
            let q = tri.closest(point);
            let distance = (q - point).length();
            if distance < best.distance {
                best = SurfacePoint {
                    point: q,
                    normal: tri.normal,
                    distance,
                };
            }
        }
        best
    }
}

impl ProbeSurface for Mesh {
    /// Every crossing of the segment, in any order: the kernel's buffer sorts them.
    fn segment_hits(&self, a: Vec3, b: Vec3, hits: &mut HitBuffer) {
        let length = (b - a).length();
        if !(length > 0.0 && length.is_finite()) {
            return;
        }
        let d = (b - a) / length;
        for tri in &self.triangles {
            if let Some(t) = tri.crossing(a, d) {
                if (0.0..=length).contains(&t) {
                    hits.push(SurfacePoint {
                        point: a + d * t,
                        normal: tri.normal,
                        distance: t,
                    });
                }
            }
        }
    }
}

/// A point light of radiant intensity `intensity` [W/sr].
#[derive(Clone, Copy)]
struct PointLight {
    position: Vec3,
    intensity: f32,
}

/// Next-event estimation from inside the medium (method §5.8): straight toward the light,
/// out through the surface point x_b found on the way, with F_t there and the
/// attenuation e^(−σt s') over the refracted length s'.
struct ToLight<'a> {
    mesh: &'a Mesh,
    light: PointLight,
    medium: &'a Medium,
}

impl Connection for ToLight<'_> {
    fn sample_light<R: Rng + ?Sized>(&mut self, point: Vec3, _: &mut R) -> Option<LightSample> {
        let to = self.light.position - point;
        let distance = to.length();
        let w = to / distance;
        let exit = self.mesh.intersect(point, w, distance)?;
        let cos_b = w.dot(exit.normal);
        if !(cos_b > 0.0)
            || self
                .mesh
                .occluded(exit.point, exit.normal, self.light.position)
        {
            return None;
        }
        let eta = self.medium.eta();
        let direction = refract(-w, exit.normal, eta)?;
        let sin2 = (1.0 - cos_b * cos_b) / (eta * eta);
        let s = exit.distance * cos_b / (1.0 - sin2).sqrt();
        let value = self.light.intensity / (distance * distance)
            * fresnel_transmittance(eta, cos_b)
            * (-self.medium.sigma_t() * s).exp();
        Some(LightSample { direction, value })
    }
}

/// The irradiance at a surface point weighted by the exit weight: I cos / d² · W(cos).
struct SurfaceLight<'a> {
    mesh: &'a Mesh,
    light: PointLight,
}

impl Irradiance for SurfaceLight<'_> {
    fn irradiance(&mut self, point: Vec3, normal: Vec3, exit: &ExitLobe) -> f32 {
        let to = self.light.position - point;
        let d2 = to.length_squared();
        let cos = normal.dot(to) / d2.sqrt();
        if !(cos > 0.0) || self.mesh.occluded(point, normal, self.light.position) {
            return 0.0;
        }
        self.light.intensity * cos / d2 * exit.weight(to / d2.sqrt())
    }
}

fn main() -> std::io::Result<()> {
    const SIZE: u32 = 48;
    const SPP: u32 = 16;
    let mesh = Mesh::icosphere(1.0, 3); // 1280 triangles, radius 1 mm
                                        // A skim-milk-like medium in 1/mm: σa, σs, g, η.
    let medium = Medium::new(0.02, 8.0, 0.0, 1.3).expect("valid medium");
    let dipole = Dipole::new(&medium);
    let light = PointLight {
        position: Vec3::new(3.0, 4.0, 3.0),
        intensity: 30.0,
    };
    let config = WalkConfig::with_method(Method::Hybrid(SourcePlacement::Paper));
    // The camera: a pinhole at (0, 0, 4) looking down −z, 40° field of view.
    let eye = Vec3::new(0.0, 0.0, 4.0);
    let half_width = (20f32.to_radians()).tan();
    let mut sampler = IncidenceSampler::new();
    let mut image = vec![0.0_f64; (SIZE * SIZE) as usize];
    let (mut switched, mut paths) = (0_u64, 0_u64);
    for row in 0..SIZE {
        for column in 0..SIZE {
            let pixel = u64::from(row * SIZE + column);
            let mut sum = 0.0;
            for sample in 0..SPP {
                let mut rng = stream(1, pixel * u64::from(SPP) + u64::from(sample));
                let (jx, jy) = (unit_f32(&mut rng), unit_f32(&mut rng));
                let x = (2.0 * (column as f32 + jx) / SIZE as f32 - 1.0) * half_width;
                let y = (1.0 - 2.0 * (row as f32 + jy) / SIZE as f32) * half_width;
                let ray = Vec3::new(x, y, -1.0).normalize();
                let Some(entry) = mesh.hit_from_outside(eye, ray) else {
                    continue; // background: 0
                };
                let into = refract_in(ray, entry.normal, medium.eta());
                let start = PathStart {
                    entry,
                    direction: into.direction,
                    weight: into.transmittance,
                };
                let mut connection = ToLight {
                    mesh: &mesh,
                    light,
                    medium: &medium,
                };
                let mut handoff = ProbeHandoff {
                    surface: &mesh,
                    dipole: &dipole,
                    irradiance: SurfaceLight { mesh: &mesh, light },
                    sampler: &mut sampler,
                    exit: ExitWeight::diffuse(&medium),
                };
                let eye_path = eye_walk(
                    &medium,
                    &mesh,
                    &config,
                    &start,
                    &mut connection,
                    &mut handoff,
                    &mut (),
                    &mut rng,
                );
                paths += 1;
                switched += u64::from(eye_path.walk.outcome == Outcome::Switched);
                sum += eye_path.radiance(medium.eta());
            }
            image[pixel as usize] = sum / f64::from(SPP);
        }
    }

    std::fs::create_dir_all("out")?;
    // PFM: a text header, then little-endian f32 rows from the bottom up.
    let mut pfm = std::io::BufWriter::new(std::fs::File::create("out/mesh_host.pfm")?);
    write!(pfm, "Pf\n{SIZE} {SIZE}\n-1.0\n")?;
    for row in (0..SIZE).rev() {
        for column in 0..SIZE {
            pfm.write_all(&(image[(row * SIZE + column) as usize] as f32).to_le_bytes())?;
        }
    }
    pfm.flush()?;
    // PPM: grey, scaled so that the brightest pixel is white, with a 1/2.2 gamma.
    let max = image.iter().copied().fold(0.0_f64, f64::max).max(1e-30);
    let mut ppm = std::io::BufWriter::new(std::fs::File::create("out/mesh_host.ppm")?);
    write!(ppm, "P6\n{SIZE} {SIZE}\n255\n")?;
    for &v in &image {
        let byte = ((v / max).powf(1.0 / 2.2) * 255.0).round() as u8;
        ppm.write_all(&[byte; 3])?;
    }
    ppm.flush()?;

    let mean = image.iter().sum::<f64>() / image.len() as f64;
    println!(
        "mesh_host: {SIZE}x{SIZE}, {SPP} spp, {} triangles; mean pixel {mean:.6e}; \
         {paths} eye paths, {switched} handed off to the dipole; {} probes, {} truncated \
         -> out/mesh_host.pfm, out/mesh_host.ppm",
        mesh.triangles.len(),
        sampler.probes(),
        sampler.truncated_probes(),
    );
    Ok(())
}
