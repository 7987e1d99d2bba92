// TEMPORARY profiling driver (to be deleted).
use sss_harness::mesh::{Bvh, Facing, Mesh, MeshSurface};
use sss_kernel::geometry::Surface;
use sss_kernel::rng::{stream, unit_f32, Stream};
use sss_kernel::Vec3;
use std::time::Instant;

fn dir(rng: &mut Stream) -> Vec3 {
    let z = 1.0 - 2.0 * unit_f32(rng);
    let phi = std::f32::consts::TAU * unit_f32(rng);
    let s = (1.0 - z * z).max(0.0).sqrt();
    Vec3::new(s * phi.cos(), s * phi.sin(), z)
}
fn pt(rng: &mut Stream, a: Vec3, b: Vec3) -> Vec3 {
    a + (b - a) * Vec3::new(unit_f32(rng), unit_f32(rng), unit_f32(rng))
}
fn main() {
    let args: Vec<String> = std::env::args().collect();
    let what = args.get(1).map(String::as_str).unwrap_or("all");
    let reps: usize = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(5);
    let n = 1 << 16;
    let mesh = Mesh::load("out/meshes/bunny.obj").unwrap().mesh;
    let bvh = Bvh::new(&mesh);
    let s = MeshSurface::new(&mesh);
    let b = bvh.bounds();
    let diag = b.diagonal();
    let mut rng = stream(1, 0);
    let rays: Vec<(Vec3, Vec3)> = (0..n).map(|_| (pt(&mut rng, b.min, b.max), dir(&mut rng))).collect();
    let mut inside = Vec::new();
    while inside.len() < n {
        let p = pt(&mut rng, b.min, b.max);
        let d = dir(&mut rng);
        if let Some(h) = bvh.closest_hit(p, d, 0.0, f32::INFINITY, Facing::Both) {
            if h.normal.dot(d) > 0.0 { inside.push(p); }
        }
    }
    let short: Vec<(Vec3, Vec3, f32)> = inside.iter().map(|&o| (o, dir(&mut rng), -(1.0 - unit_f32(&mut rng)).ln() * diag / 100.0)).collect();
    let eye = b.center() + Vec3::new(0.0, 0.2, 2.5) * diag;
    let f = (b.center() - eye).normalize();
    let r = f.cross(Vec3::Y).normalize();
    let u = r.cross(f);
    let h = 13f32.to_radians().tan();
    let cam: Vec<(Vec3, Vec3)> = (0..n).map(|k| { let (i, j) = (k % 256, k / 256); let x = (2.0 * (i as f32 + 0.5) / 256.0 - 1.0) * h; let y = (1.0 - 2.0 * (j as f32 + 0.5) / 256.0) * h; (eye, (f + r * x + u * y).normalize()) }).collect();
    let time = |name: &str, f: &dyn Fn() -> usize| {
        if what != "all" && what != name { return; }
        let mut best = f64::INFINITY; let mut c = 0;
        for _ in 0..reps { let t = Instant::now(); c = f(); best = best.min(t.elapsed().as_secs_f64()); }
        println!("{name:10} {:8.3} M/s  ({c})", n as f64 / best / 1e6);
    };
    time("build", &|| { let t = Instant::now(); let _ = Bvh::new(&mesh); println!("  build {:?}", t.elapsed()); 0 });
    time("closest", &|| rays.iter().filter(|(o, d)| bvh.closest_hit(*o, *d, 0.0, f32::INFINITY, Facing::Both).is_some()).count());
    time("any", &|| rays.iter().filter(|(o, d)| bvh.any_hit(*o, *d, 0.0, f32::INFINITY, Facing::Both)).count());
    time("camera", &|| cam.iter().filter(|(o, d)| bvh.closest_hit(*o, *d, 0.0, f32::INFINITY, Facing::Both).is_some()).count());
    time("short", &|| short.iter().filter(|(o, d, t)| s.intersect(*o, *d, *t).is_some()).count());
    time("ball", &|| inside.iter().filter(|&&p| s.ball_is_free(p, diag / 100.0)).count());
    time("closestpt", &|| inside.iter().map(|&p| (s.closest_point(p).distance * 1000.0) as usize).sum());
}
