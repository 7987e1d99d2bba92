//! BVH speed, one thread: build time; incoherent closest-hit and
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
use sss_harness::mesh::query_sets::QuerySets;
use sss_harness::mesh::{builtin, Bvh, Facing, KdSurface, Mesh, MeshSurface};
use sss_kernel::geometry::Surface;

const BATCH: usize = 1 << 14;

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
        let QuerySets {
            incoherent,
            camera,
            interior,
            short,
            radius,
        } = QuerySets::new(bvh, BATCH);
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
