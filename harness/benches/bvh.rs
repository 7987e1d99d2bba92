//! BVH speed (issue 7's BVH targets), one thread: build time; incoherent closest-hit and
//! any-hit rays (origins uniform in the bounding box, uniform directions); coherent camera
//! rays; short rays from inside with exponential lengths of mean diagonal/100 (the random
//! walk's query, through `Surface::intersect`); ball queries of radius diagonal/100 and
//! closest-point queries from interior points; and the paper's k-d tree for comparison.
//!
//! On the built-in bunny (3,674 triangles) and, if `harness/scripts/fetch-meshes.sh` has
//! been run, on the glmark2 bunny (69,666 triangles, `out/meshes/bunny.obj`).
//!
//!     cargo bench -p sss-harness --bench bvh
//!
//! Each iteration answers a batch of [`BATCH`] precomputed queries; criterion's throughput
//! line ("thrpt") is in queries per second.

use std::hint::black_box;
use std::path::PathBuf;
use std::time::Duration;

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use sss_harness::mesh::{builtin, Bvh, Facing, KdSurface, Mesh, MeshSurface};
use sss_kernel::geometry::Surface;
use sss_kernel::rng::{stream, unit_f32, Stream};
use sss_kernel::Vec3;

const BATCH: usize = 1 << 14;

fn uniform_direction(rng: &mut Stream) -> Vec3 {
    let z = 1.0 - 2.0 * unit_f32(rng);
    let phi = std::f32::consts::TAU * unit_f32(rng);
    let s = (1.0 - z * z).max(0.0).sqrt();
    Vec3::new(s * phi.cos(), s * phi.sin(), z)
}

fn point_in(rng: &mut Stream, min: Vec3, max: Vec3) -> Vec3 {
    min + (max - min) * Vec3::new(unit_f32(rng), unit_f32(rng), unit_f32(rng))
}

/// Points inside the mesh: a ray's first crossing is an exit.
fn interior_points(bvh: &Bvh, n: usize, rng: &mut Stream) -> Vec<Vec3> {
    let b = bvh.bounds();
    let mut points = Vec::with_capacity(n);
    while points.len() < n {
        let p = point_in(rng, b.min, b.max);
        let d = uniform_direction(rng);
        if let Some(h) = bvh.closest_hit(p, d, 0.0, f32::INFINITY, Facing::Both) {
            if h.normal.dot(d) > 0.0 {
                points.push(p);
            }
        }
    }
    points
}

fn meshes() -> Vec<(String, Mesh)> {
    let mut out = vec![("builtin-bunny-3674".to_string(), builtin::bunny())];
    let glmark = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../out/meshes/bunny.obj");
    match Mesh::load(&glmark) {
        Ok(loaded) => out.push(("glmark2-bunny-69666".to_string(), loaded.mesh)),
        Err(e) => {
            eprintln!("skipping the glmark2 bunny: {e} (run harness/scripts/fetch-meshes.sh)")
        }
    }
    out
}

fn bench(c: &mut Criterion) {
    for (name, mesh) in meshes() {
        let mut group = c.benchmark_group(format!("bvh/{name}"));
        group
            .sample_size(20)
            .warm_up_time(Duration::from_millis(500))
            .measurement_time(Duration::from_secs(3));

        group.throughput(Throughput::Elements(mesh.triangles.len() as u64));
        group.bench_function("build", |b| b.iter(|| Bvh::new(black_box(&mesh))));

        let surface = MeshSurface::new(&mesh);
        let kd = KdSurface::new(&mesh);
        let bvh = surface.bvh();
        let bounds = bvh.bounds();
        let diagonal = bounds.diagonal();
        let mut rng = stream(2005, 0);

        let incoherent: Vec<(Vec3, Vec3)> = (0..BATCH)
            .map(|_| {
                let o = point_in(&mut rng, bounds.min, bounds.max);
                (o, uniform_direction(&mut rng))
            })
            .collect();
        // A pinhole camera at 2.5 diagonals on the +z side, looking at the centre, 26° fov,
        // 128 × 128 pixels in scanline order.
        let side = (BATCH as f64).sqrt() as usize;
        let eye = bounds.center() + Vec3::new(0.0, 0.2, 2.5) * diagonal;
        let forward = (bounds.center() - eye).normalize();
        let right = forward.cross(Vec3::Y).normalize();
        let up = right.cross(forward);
        let half = (13.0_f32).to_radians().tan();
        let camera: Vec<(Vec3, Vec3)> = (0..side * side)
            .map(|k| {
                let (i, j) = (k % side, k / side);
                let x = (2.0 * (i as f32 + 0.5) / side as f32 - 1.0) * half;
                let y = (1.0 - 2.0 * (j as f32 + 0.5) / side as f32) * half;
                (eye, (forward + right * x + up * y).normalize())
            })
            .collect();
        let interior = interior_points(bvh, BATCH, &mut rng);
        let short: Vec<(Vec3, Vec3, f32)> = interior
            .iter()
            .map(|&o| {
                let t = -(1.0 - unit_f32(&mut rng)).ln() * diagonal / 100.0;
                (o, uniform_direction(&mut rng), t)
            })
            .collect();
        let radius = diagonal / 100.0;
        let hit_rate = camera
            .iter()
            .filter(|(o, d)| bvh.any_hit(*o, *d, 0.0, f32::INFINITY, Facing::Both))
            .count() as f64
            / camera.len() as f64;
        let exits = short
            .iter()
            .filter(|(o, d, t)| surface.intersect(*o, *d, *t).is_some())
            .count() as f64
            / short.len() as f64;
        let touching = interior
            .iter()
            .filter(|&&p| !surface.ball_is_free(p, radius))
            .count() as f64
            / interior.len() as f64;
        eprintln!(
            "{name}: {} nodes, depth {}; camera rays hitting {:.0} %, short rays exiting {:.1} %, \
             balls touching {:.1} %",
            bvh.node_count(),
            bvh.depth(),
            100.0 * hit_rate,
            100.0 * exits,
            100.0 * touching
        );

        group.throughput(Throughput::Elements(BATCH as u64));
        group.bench_function("closest-hit incoherent", |b| {
            b.iter(|| {
                incoherent
                    .iter()
                    .filter(|(o, d)| {
                        bvh.closest_hit(*o, *d, 0.0, f32::INFINITY, Facing::Both)
                            .is_some()
                    })
                    .count()
            })
        });
        group.bench_function("any-hit incoherent", |b| {
            b.iter(|| {
                incoherent
                    .iter()
                    .filter(|(o, d)| bvh.any_hit(*o, *d, 0.0, f32::INFINITY, Facing::Both))
                    .count()
            })
        });
        group.bench_function("closest-hit camera", |b| {
            b.iter(|| {
                camera
                    .iter()
                    .filter(|(o, d)| {
                        bvh.closest_hit(*o, *d, 0.0, f32::INFINITY, Facing::Both)
                            .is_some()
                    })
                    .count()
            })
        });
        for (label, s) in [("bvh", &surface as &dyn Surface), ("kd", &kd)] {
            if label == "bvh" {
                group.bench_function("short rays from inside (Surface::intersect)", |b| {
                    b.iter(|| {
                        short
                            .iter()
                            .filter(|(o, d, t)| s.intersect(*o, *d, *t).is_some())
                            .count()
                    })
                });
            }
            group.bench_function(BenchmarkId::new("ball_is_free r=diag/100", label), |b| {
                b.iter(|| {
                    interior
                        .iter()
                        .filter(|&&p| s.ball_is_free(p, radius))
                        .count()
                })
            });
            group.bench_function(BenchmarkId::new("closest_point", label), |b| {
                b.iter(|| {
                    interior
                        .iter()
                        .map(|&p| s.closest_point(p).distance)
                        .sum::<f32>()
                })
            });
        }
        group.finish();
    }
}

criterion_group!(benches, bench);
criterion_main!(benches);
