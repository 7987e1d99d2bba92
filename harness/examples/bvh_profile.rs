//! A fixed-ray driver for profiling the BVH under callgrind (exact, repeatable instruction
//! counts, where wall-clock on a shared machine is noise), with a checksum of every answer
//! so that an optimisation can be checked to give bit-identical results.
//!
//!     cargo build --release -p sss-harness --example bvh_profile
//!     valgrind --tool=callgrind --toggle-collect='*bvh_profile*run_*' \
//!         target/release/examples/bvh_profile short [out/meshes/bunny.obj] [queries] [passes]
//!
//! Kinds: `closest`, `any`, `camera`, `short`, `ball`, `point`, `build`, `memory` (the
//! BVH's bytes per triangle), `all` (the
//! default; prints a checksum per kind). The ray sets are drawn as in `benches/bvh.rs`.
//! For wall-clock rates as `harness/scripts/bvh-vs-embree.py` measures Embree (65,536
//! queries, best of 7 passes):
//!
//!     target/release/examples/bvh_profile all out/meshes/bunny.obj 65536 7

use std::hash::{Hash, Hasher};
use std::time::Instant;

use sss_harness::mesh::query_sets::QuerySets;
use sss_harness::mesh::{builtin, Bvh, Facing, Mesh, MeshSurface};
use sss_kernel::geometry::Surface;
use sss_kernel::Vec3;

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
    let all = kind == "all";
    if all || kind == "memory" {
        let memory = bvh.memory();
        let triangles = bvh.triangle_count().max(1) as f64;
        println!(
            "memory   {} triangles: rays and balls {:.1} B/triangle, closest point {:.1}, total {:.1} ({:.1} MB)",
            bvh.triangle_count(),
            memory.ray_and_ball as f64 / triangles,
            memory.closest_point as f64 / triangles,
            memory.total() as f64 / triangles,
            memory.total() as f64 / 1e6
        );
        if kind == "memory" {
            return;
        }
    }
    let s = QuerySets::new(bvh, n);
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
