//! A fixed-ray driver for profiling the BVH under callgrind (exact, repeatable instruction
//! counts, where wall-clock on a shared machine is noise), with a checksum of every answer
//! so that an optimisation can be checked to give bit-identical results.
//!
//!     cargo build --release -p sss-harness --example bvh_profile
//!     valgrind --tool=callgrind --toggle-collect='*bvh_profile*run_*' \
//!         target/release/examples/bvh_profile short [out/meshes/bunny.obj] [queries] [passes]
//!
//! Kinds: `closest`, `any`, `camera`, `short`, `ball`, `point`, `build`, `all` (the
//! default; prints a checksum per kind). The ray sets are drawn as in `benches/bvh.rs`.
//! For wall-clock rates as `harness/scripts/bvh-vs-embree.py` measures Embree (65,536
//! queries, best of 7 passes):
//!
//!     target/release/examples/bvh_profile all out/meshes/bunny.obj 65536 7

use std::hash::{Hash, Hasher};
use std::time::Instant;

use sss_harness::mesh::{builtin, Bvh, Facing, Mesh, MeshSurface};
use sss_kernel::geometry::Surface;
use sss_kernel::rng::{stream, unit_f32, Stream};
use sss_kernel::Vec3;

fn uniform_direction(rng: &mut Stream) -> Vec3 {
    let z = 1.0 - 2.0 * unit_f32(rng);
    let phi = std::f32::consts::TAU * unit_f32(rng);
    let s = (1.0 - z * z).max(0.0).sqrt();
    Vec3::new(s * phi.cos(), s * phi.sin(), z)
}

fn point_in(rng: &mut Stream, min: Vec3, max: Vec3) -> Vec3 {
    min + (max - min) * Vec3::new(unit_f32(rng), unit_f32(rng), unit_f32(rng))
}

struct Sets {
    incoherent: Vec<(Vec3, Vec3)>,
    camera: Vec<(Vec3, Vec3)>,
    interior: Vec<Vec3>,
    short: Vec<(Vec3, Vec3, f32)>,
    radius: f32,
}

fn sets(bvh: &Bvh, n: usize) -> Sets {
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
    Sets {
        incoherent,
        camera,
        interior,
        short,
        radius: diagonal / 100.0,
    }
}

/// A cheap FNV-style fold (SipHash would cost as much as a short ray).
struct Fold(u64);

impl Fold {
    fn new() -> Self {
        Self(0xcbf2_9ce4_8422_2325)
    }
}

impl Hasher for Fold {
    fn finish(&self) -> u64 {
        self.0
    }
    fn write(&mut self, bytes: &[u8]) {
        for &b in bytes {
            self.write_u64(u64::from(b));
        }
    }
    fn write_u8(&mut self, x: u8) {
        self.write_u64(u64::from(x));
    }
    fn write_u32(&mut self, x: u32) {
        self.write_u64(u64::from(x));
    }
    fn write_u64(&mut self, x: u64) {
        self.0 = (self.0 ^ x).wrapping_mul(0x0000_0100_0000_01b3);
    }
    fn write_usize(&mut self, x: usize) {
        self.write_u64(x as u64);
    }
    fn write_isize(&mut self, x: isize) {
        self.write_u64(x as u64);
    }
}

fn hash_hit(h: &mut Fold, hit: Option<sss_harness::mesh::Hit>) {
    if let Some(hit) = hit {
        hit.t.to_bits().hash(h);
        hit.triangle.hash(h);
        for x in hit.normal.to_array().iter().chain(&hit.point.to_array()) {
            x.to_bits().hash(h);
        }
    } else {
        u32::MAX.hash(h);
    }
}

#[inline(never)]
fn run_closest(bvh: &Bvh, rays: &[(Vec3, Vec3)]) -> u64 {
    let mut h = Fold::new();
    for (o, d) in rays {
        hash_hit(
            &mut h,
            bvh.closest_hit(*o, *d, 0.0, f32::INFINITY, Facing::Both),
        );
    }
    h.finish()
}

#[inline(never)]
fn run_any(bvh: &Bvh, rays: &[(Vec3, Vec3)]) -> u64 {
    let mut h = Fold::new();
    for (o, d) in rays {
        bvh.any_hit(*o, *d, 0.0, f32::INFINITY, Facing::Both)
            .hash(&mut h);
    }
    h.finish()
}

#[inline(never)]
fn run_short(surface: &MeshSurface, rays: &[(Vec3, Vec3, f32)]) -> u64 {
    let mut h = Fold::new();
    for (o, d, t) in rays {
        let hit = surface.intersect(*o, *d, *t);
        hit.map(|s| {
            (
                s.distance.to_bits(),
                s.normal.x.to_bits(),
                s.point.x.to_bits(),
            )
        })
        .hash(&mut h);
    }
    h.finish()
}

#[inline(never)]
fn run_ball(surface: &MeshSurface, points: &[Vec3], r: f32) -> u64 {
    let mut h = Fold::new();
    for p in points {
        surface.ball_is_free(*p, r).hash(&mut h);
    }
    h.finish()
}

#[inline(never)]
fn run_point(surface: &MeshSurface, points: &[Vec3]) -> u64 {
    let mut h = Fold::new();
    for p in points {
        let c = surface.bvh().closest_point(*p);
        c.map(|c| (c.distance.to_bits(), c.triangle, c.point.x.to_bits()))
            .hash(&mut h);
    }
    h.finish()
}

#[inline(never)]
fn run_build(mesh: &Mesh) -> usize {
    Bvh::new(mesh).node_count()
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let kind = args.get(1).map_or("all", String::as_str);
    let mesh = match args.get(2).map(String::as_str) {
        Some("builtin") => builtin::bunny(),
        Some(path) => Mesh::load(path).expect("mesh").mesh,
        None => Mesh::load("out/meshes/bunny.obj").expect("mesh").mesh,
    };
    let n: usize = args.get(3).map_or(1 << 14, |s| s.parse().expect("count"));
    let reps: usize = args.get(4).map_or(1, |s| s.parse().expect("repetitions"));
    if kind == "build" {
        println!("nodes {}", run_build(&mesh));
        return;
    }
    let surface = MeshSurface::new(&mesh);
    let bvh = surface.bvh();
    let s = sets(bvh, n);
    let all = kind == "all";
    let report = |name: &str, count: usize, f: &dyn Fn() -> u64| {
        if all || kind == name {
            // Best of `reps` passes, as harness/scripts/bvh-vs-embree.py times Embree.
            let mut secs = f64::INFINITY;
            let mut sum = 0;
            for _ in 0..reps {
                let t = Instant::now();
                sum = f();
                secs = secs.min(t.elapsed().as_secs_f64());
            }
            println!("{name:8} {sum:016x}  {:.2} M/s", count as f64 / secs / 1e6);
        }
    };
    report("closest", s.incoherent.len(), &|| {
        run_closest(bvh, &s.incoherent)
    });
    report("any", s.incoherent.len(), &|| run_any(bvh, &s.incoherent));
    report("camera", s.camera.len(), &|| run_closest(bvh, &s.camera));
    report("short", s.short.len(), &|| run_short(&surface, &s.short));
    report("ball", s.interior.len(), &|| {
        run_ball(&surface, &s.interior, s.radius)
    });
    report("point", s.interior.len(), &|| {
        run_point(&surface, &s.interior)
    });
}
