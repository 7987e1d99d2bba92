//! The BVH's queries against brute force and against independent f64 references, the
//! watertightness of exits from inside a closed mesh, and the `Surface` implementations
//! against the kernel's analytic half-space.

use sss_harness::mesh::builtin::{self, box_mesh, icosphere};
use sss_harness::mesh::{Bvh, Facing, KdSurface, Mesh, MeshSurface, VertexKdTree};
use sss_kernel::geometry::{HalfSpace, Surface};
use sss_kernel::rng::{stream, unit_f32, Stream};
use sss_kernel::Vec3;

fn uniform_direction(rng: &mut Stream) -> Vec3 {
    let z = 1.0 - 2.0 * unit_f32(rng);
    let phi = std::f32::consts::TAU * unit_f32(rng);
    let s = (1.0 - z * z).max(0.0).sqrt();
    Vec3::new(s * phi.cos(), s * phi.sin(), z)
}

fn point_in(rng: &mut Stream, min: Vec3, max: Vec3) -> Vec3 {
    let u = Vec3::new(unit_f32(rng), unit_f32(rng), unit_f32(rng));
    min + (max - min) * u
}

/// Meshes to test on: the bunny, a sphere, a subdivided box (axis-aligned, so many rays
/// graze edges exactly) and a triangle soup (overlapping, open: the BVH takes any input).
fn meshes() -> Vec<(&'static str, Mesh)> {
    let mut rng = stream(99, 0);
    let mut soup = Mesh::default();
    for i in 0..300 {
        let c = point_in(&mut rng, Vec3::splat(-1.0), Vec3::splat(1.0));
        for _ in 0..3 {
            soup.positions
                .push(c + point_in(&mut rng, Vec3::splat(-0.2), Vec3::splat(0.2)));
        }
        soup.triangles.push([3 * i, 3 * i + 1, 3 * i + 2]);
    }
    vec![
        ("bunny", builtin::bunny()),
        ("sphere", icosphere(3, 1.0, Vec3::new(0.1, -0.2, 0.3))),
        (
            "box",
            box_mesh(Vec3::new(-1.0, -2.0, -0.5), Vec3::new(1.0, 0.0, 0.5), 3),
        ),
        ("soup", soup),
    ]
}

// ---------------------------------------------------------------------------------------
// f64 references, independent of the BVH's primitives
// ---------------------------------------------------------------------------------------

type D3 = [f64; 3];

fn d(p: Vec3) -> D3 {
    [f64::from(p.x), f64::from(p.y), f64::from(p.z)]
}
fn sub(a: D3, b: D3) -> D3 {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}
fn dot(a: D3, b: D3) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}
fn cross(a: D3, b: D3) -> D3 {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}
fn axpy(a: D3, s: f64, b: D3) -> D3 {
    [a[0] + s * b[0], a[1] + s * b[1], a[2] + s * b[2]]
}

/// Möller–Trumbore in f64: (t, least barycentric coordinate, n·d).
fn mt64(o: D3, dir: D3, [a, b, c]: [D3; 3]) -> Option<(f64, f64, f64)> {
    let e1 = sub(b, a);
    let e2 = sub(c, a);
    let p = cross(dir, e2);
    let det = dot(e1, p);
    if det == 0.0 {
        return None;
    }
    let s = sub(o, a);
    let u = dot(s, p) / det;
    let q = cross(s, e1);
    let v = dot(dir, q) / det;
    let t = dot(e2, q) / det;
    let n = cross(e1, e2);
    Some((t, u.min(v).min(1.0 - u - v), dot(n, dir)))
}

/// Distance from p to the segment [a, b].
fn segment_distance(p: D3, a: D3, b: D3) -> f64 {
    let ab = sub(b, a);
    let t = (dot(sub(p, a), ab) / dot(ab, ab)).clamp(0.0, 1.0);
    let q = axpy(a, t, ab);
    dot(sub(p, q), sub(p, q)).sqrt()
}

/// Distance from p to the triangle, in f64: the plane if the projection falls inside,
/// else the nearest edge.
fn triangle_distance(p: D3, [a, b, c]: [D3; 3]) -> f64 {
    let n = cross(sub(b, a), sub(c, a));
    let nn = dot(n, n);
    let h = dot(sub(p, a), n) / nn;
    let q = axpy(p, -h, n);
    let inside = [(a, b), (b, c), (c, a)]
        .iter()
        .all(|&(x, y)| dot(cross(sub(y, x), sub(q, x)), n) >= 0.0);
    if inside {
        h.abs() * nn.sqrt()
    } else {
        segment_distance(p, a, b)
            .min(segment_distance(p, b, c))
            .min(segment_distance(p, c, a))
    }
}

fn mesh_distance64(mesh: &Mesh, p: Vec3) -> f64 {
    (0..mesh.triangles.len())
        .map(|i| triangle_distance(d(p), mesh.corners(i).map(d)))
        .fold(f64::INFINITY, f64::min)
}

// ---------------------------------------------------------------------------------------

#[test]
fn build_is_sound() {
    for (name, mesh) in meshes() {
        let bvh = Bvh::new(&mesh);
        assert_eq!(bvh.triangle_count(), mesh.triangles.len(), "{name}");
        assert!(bvh.depth() < 96, "{name}: depth {}", bvh.depth());
        assert!(
            (1..=mesh.triangles.len()).contains(&bvh.node_count()),
            "{name}"
        );
        assert_eq!(bvh.bounds(), {
            let mut b = sss_harness::mesh::Aabb::EMPTY;
            for i in 0..mesh.triangles.len() {
                for p in mesh.corners(i) {
                    b = b.grow(p);
                }
            }
            b
        });
        // Every triangle is stored exactly once, with its corners.
        for i in (0..mesh.triangles.len()).step_by(7) {
            assert_eq!(
                bvh.triangle_corners(i as u32),
                Some(mesh.corners(i)),
                "{name}"
            );
        }
    }
    // Empty input: every query answers "nothing".
    let empty = Bvh::new(&Mesh::default());
    assert_eq!(
        empty.closest_hit(Vec3::ZERO, Vec3::X, 0.0, f32::INFINITY, Facing::Both),
        None
    );
    assert!(!empty.any_hit(Vec3::ZERO, Vec3::X, 0.0, f32::INFINITY, Facing::Both));
    assert!(!empty.ball_intersects(Vec3::ZERO, 1e30));
    assert_eq!(empty.closest_point(Vec3::ZERO), None);
}

#[test]
fn closest_hit_equals_brute_force_and_any_hit_agrees() {
    for (name, mesh) in meshes() {
        let bvh = Bvh::new(&mesh);
        let b = bvh.bounds();
        let (lo, hi) = (b.min - b.extent() * 0.25, b.max + b.extent() * 0.25);
        let mut rng = stream(1, 0);
        let mut hits = 0;
        for i in 0..4000 {
            let o = point_in(&mut rng, lo, hi);
            let dir = uniform_direction(&mut rng);
            let facing = [Facing::Both, Facing::Exit, Facing::Entry][i % 3];
            let t_max = if i % 2 == 0 {
                f32::INFINITY
            } else {
                unit_f32(&mut rng) * b.diagonal()
            };
            let t_min = if i % 5 == 0 { -0.01 } else { 0.0 };
            let got = bvh.closest_hit(o, dir, t_min, t_max, facing);
            let want = bvh.closest_hit_brute_force(o, dir, t_min, t_max, facing);
            match (got, want) {
                (None, None) => {}
                (Some(g), Some(w)) => {
                    hits += 1;
                    assert_eq!(g.t.to_bits(), w.t.to_bits(), "{name} ray {i}");
                    if g.triangle == w.triangle {
                        assert_eq!(g, w, "{name} ray {i}");
                    }
                    let exits = g.normal.dot(dir) > 0.0;
                    match facing {
                        Facing::Exit => assert!(g.normal.dot(dir) >= 0.0, "{name} {i}"),
                        Facing::Entry => assert!(g.normal.dot(dir) <= 0.0, "{name} {i}"),
                        Facing::Both => {
                            let _ = exits;
                        }
                    }
                    let s = g.barycentric.iter().sum::<f32>();
                    assert!((s - 1.0).abs() < 1e-5, "{name} {i}: {:?}", g.barycentric);
                    let along = o + dir * g.t;
                    assert!(
                        (along - g.point).length() < 1e-5 * (1.0 + b.diagonal()),
                        "{name} {i}: {along} vs {}",
                        g.point
                    );
                }
                _ => panic!("{name} ray {i}: bvh {got:?} vs brute force {want:?}"),
            }
            assert_eq!(
                bvh.any_hit(o, dir, t_min, t_max, facing),
                got.is_some(),
                "{name} ray {i}"
            );
        }
        assert!(hits > 200, "{name}: only {hits} hits");
    }
}

#[test]
fn closest_hit_agrees_with_an_f64_reference_away_from_edges() {
    for (name, mesh) in meshes() {
        let bvh = Bvh::new(&mesh);
        let b = bvh.bounds();
        let scale = f64::from(b.diagonal());
        let (lo, hi) = (b.min - b.extent() * 0.25, b.max + b.extent() * 0.25);
        let mut rng = stream(2, 0);
        let mut compared = 0;
        for i in 0..3000 {
            let o = point_in(&mut rng, lo, hi);
            let dir = uniform_direction(&mut rng);
            let (od, dd) = (d(o), d(dir));
            let mut best: Option<(f64, usize)> = None;
            let mut ambiguous = false;
            for k in 0..mesh.triangles.len() {
                if let Some((t, margin, _)) = mt64(od, dd, mesh.corners(k).map(d)) {
                    if t > -1e-6 * scale && margin.abs() < 1e-5 {
                        ambiguous = true;
                    }
                    if t >= 0.0 && margin >= 0.0 && best.is_none_or(|(bt, _)| t < bt) {
                        best = Some((t, k));
                    }
                }
            }
            if ambiguous || best.is_some_and(|(t, _)| t < 1e-5 * scale) {
                continue;
            }
            compared += 1;
            let got = bvh.closest_hit(o, dir, 0.0, f32::INFINITY, Facing::Both);
            match (got, best) {
                (None, None) => {}
                (Some(g), Some((t, k))) => {
                    let rel = (f64::from(g.t) - t).abs() / t.max(1e-3 * scale);
                    assert!(rel < 1e-5, "{name} ray {i}: t {} vs {t}", g.t);
                    // Coincident triangles (the soup) may tie: compare t only then.
                    if g.triangle as usize != k {
                        assert!(rel < 1e-6, "{name} ray {i}: triangle {} vs {k}", g.triangle);
                    }
                }
                _ => panic!("{name} ray {i}: bvh {got:?} vs f64 {best:?}"),
            }
        }
        assert!(compared > 2500, "{name}: compared {compared}");
    }
}

#[test]
fn ball_query_is_exact() {
    for (name, mesh) in meshes() {
        let bvh = Bvh::new(&mesh);
        let b = bvh.bounds();
        let scale = f64::from(b.diagonal());
        let (lo, hi) = (b.min - b.extent() * 0.1, b.max + b.extent() * 0.1);
        let mut rng = stream(3, 0);
        let (mut inside, mut outside) = (0, 0);
        for i in 0..2000 {
            let p = point_in(&mut rng, lo, hi);
            let r = unit_f32(&mut rng).powi(2) * 0.2 * b.diagonal();
            let want = mesh_distance64(&mesh, p);
            let got = bvh.ball_intersects(p, r);
            if (want - f64::from(r)).abs() < 1e-6 * scale {
                continue;
            }
            assert_eq!(
                got,
                want <= f64::from(r),
                "{name} point {i}: distance {want}, r {r}"
            );
            if got {
                inside += 1;
            } else {
                outside += 1;
            }
            // The f32 brute force agrees with the f64 one.
            let bf = f64::from(bvh.distance_brute_force(p));
            assert!(
                (bf - want).abs() < 1e-6 * scale,
                "{name} {i}: {bf} vs {want}"
            );
        }
        assert!(
            inside > 100 && outside > 100,
            "{name}: {inside} / {outside}"
        );
        assert!(!bvh.ball_intersects(b.center(), -1.0));
        assert!(!bvh.ball_intersects(b.center(), f32::NAN));
        assert!(bvh.ball_intersects(b.center(), 2.0 * b.diagonal()));
    }
}

#[test]
fn closest_point_is_exact() {
    for (name, mesh) in meshes() {
        let bvh = Bvh::new(&mesh);
        let b = bvh.bounds();
        let scale = b.diagonal();
        let (lo, hi) = (b.min - b.extent() * 0.3, b.max + b.extent() * 0.3);
        let mut rng = stream(4, 0);
        for i in 0..1500 {
            let p = point_in(&mut rng, lo, hi);
            let c = bvh.closest_point(p).unwrap();
            let want = mesh_distance64(&mesh, p);
            assert!(
                (f64::from(c.distance) - want).abs() < 1e-6 * f64::from(scale),
                "{name} point {i}: {} vs {want}",
                c.distance
            );
            assert!(((c.point - p).length() - c.distance).abs() < 1e-5 * scale);
            // The point lies on the triangle named, whose normal is reported.
            let tri = mesh.corners(c.triangle as usize);
            let on = triangle_distance(d(c.point), tri.map(d));
            assert!(
                on < 1e-5 * f64::from(scale),
                "{name} {i}: {on} off its triangle"
            );
            let n = (tri[1] - tri[0]).cross(tri[2] - tri[0]).normalize();
            assert!(
                c.normal.dot(n) > 1.0 - 1e-5,
                "{name} {i}: {} vs {n}",
                c.normal
            );
        }
        assert_eq!(bvh.closest_point(Vec3::NAN), None);
    }
}

/// Exits from inside a closed sphere mesh, in every direction, never escape: 100k random
/// rays from random interior points, plus rays aimed exactly at every vertex and edge
/// midpoint, through the `Surface` implementation.
#[test]
fn exits_from_inside_are_watertight() {
    let center = Vec3::new(0.25, -0.5, 0.125);
    let mesh = icosphere(4, 1.0, center);
    let surface = MeshSurface::new(&mesh);
    let mut rng = stream(5, 0);
    for i in 0..100_000 {
        let o = loop {
            let q = point_in(&mut rng, Vec3::splat(-0.95), Vec3::splat(0.95));
            if q.length() < 0.95 {
                break center + q;
            }
        };
        let dir = uniform_direction(&mut rng);
        let hit = surface
            .intersect(o, dir, f32::INFINITY)
            .unwrap_or_else(|| panic!("ray {i} from {o} along {dir} escaped"));
        assert!(hit.normal.dot(dir) > 0.0);
        let r = (hit.point - center).length();
        assert!((0.99..=1.000_01).contains(&r), "ray {i}: hit at radius {r}");
    }
    // Rays from the centre through every vertex and every edge midpoint (exactly on the
    // triangles' edges, where a non-watertight test may miss both neighbours).
    let mut targets: Vec<Vec3> = mesh.positions.clone();
    for t in &mesh.triangles {
        for k in 0..3 {
            let (a, b) = (
                mesh.positions[t[k] as usize],
                mesh.positions[t[(k + 1) % 3] as usize],
            );
            targets.push((a + b) * 0.5);
        }
    }
    for (origin, scale) in [(center, 1.0), (center + Vec3::new(0.3, 0.1, -0.2), 1.0)] {
        for (i, &target) in targets.iter().enumerate() {
            let dir = ((target - origin) * scale).normalize();
            assert!(
                surface.intersect(origin, dir, f32::INFINITY).is_some(),
                "ray {i} towards {target} escaped"
            );
        }
    }

    // A box: axis-aligned faces and rays through its edges, vertices and face diagonals.
    let boxm = box_mesh(Vec3::new(-1.0, -1.0, -1.0), Vec3::new(1.0, 1.0, 1.0), 4);
    let surface = MeshSurface::new(&boxm);
    for origin in [
        Vec3::ZERO,
        Vec3::new(0.5, 0.0, 0.0),
        Vec3::new(0.25, 0.5, -0.5),
    ] {
        for &target in &boxm.positions {
            for mid in [target, (target + boxm.positions[0]) * 0.5] {
                let dir = (mid - origin).normalize();
                if !dir.is_finite() {
                    continue;
                }
                assert!(
                    surface.intersect(origin, dir, f32::INFINITY).is_some(),
                    "box ray from {origin} towards {mid} escaped"
                );
            }
        }
    }
}

/// A segment that starts on the surface and heads in does not report its start; one that
/// heads out reports t = 0.
#[test]
fn starting_on_the_surface() {
    let mesh = icosphere(3, 1.0, Vec3::ZERO);
    let surface = MeshSurface::new(&mesh);
    let mut rng = stream(6, 0);
    for i in 0..20_000 {
        let dir = uniform_direction(&mut rng);
        let hit = surface.intersect(Vec3::ZERO, dir, f32::INFINITY).unwrap();
        // Reflect inward about the face normal: the next exit is a chord away.
        let n = hit.normal;
        let inward = dir - n * (2.0 * dir.dot(n));
        let next = surface.intersect(hit.point, inward, f32::INFINITY).unwrap();
        let cos = -inward.dot(n);
        if cos > 0.1 {
            assert!(next.distance > 0.1, "ray {i}: re-hit at {}", next.distance);
        }
        // Heading out from the hit point (on the surface up to rounding): the exit is
        // right there (t = 0, or a rounding above it if the point fell a hair inside).
        let out = surface.intersect(hit.point, dir, f32::INFINITY).unwrap();
        assert!(out.distance < 1e-6, "ray {i}: {}", out.distance);
        // A hair outside (by rounding) heading out: still t = 0.
        let outside = hit.point + n * 1e-6;
        let out = surface.intersect(outside, dir, f32::INFINITY).unwrap();
        assert_eq!(out.distance, 0.0, "ray {i}");
    }
}

/// The mesh path on a large closed box agrees with the analytic half-space near the
/// centre of its top face (the configuration of E1 through the mesh code).
#[test]
fn box_mesh_surface_agrees_with_half_space() {
    let l = 100.0;
    let mesh = box_mesh(Vec3::new(-l, -l, -2.0 * l), Vec3::new(l, l, 0.0), 4);
    mesh.validate("box").unwrap();
    let surfaces: [(&str, &dyn Surface); 1] = [("bvh", &MeshSurface::new(&mesh))];
    let half = HalfSpace;
    let mut rng = stream(7, 0);
    for (name, surface) in surfaces {
        let mut exits = 0;
        for i in 0..50_000 {
            let xy = point_in(&mut rng, Vec3::splat(-1.0), Vec3::splat(1.0));
            let depth = if i % 10 == 0 {
                0.0
            } else {
                2.0 * unit_f32(&mut rng)
            };
            let p = Vec3::new(xy.x, xy.y, -depth);
            let dir = uniform_direction(&mut rng);
            let t_max = (-(1.0 - unit_f32(&mut rng)).ln()).min(10.0);
            let a = surface.intersect(p, dir, t_max);
            let b = half.intersect(p, dir, t_max);
            match (a, b) {
                (Some(a), Some(b)) => {
                    exits += 1;
                    assert!(
                        (a.distance - b.distance).abs() <= 1e-5 * (1.0 + b.distance),
                        "{name} {i}: {} vs {}",
                        a.distance,
                        b.distance
                    );
                    assert_eq!(a.normal, b.normal, "{name} {i}");
                    assert!((a.point - b.point).length() < 1e-4, "{name} {i}");
                    assert_eq!(a.point.z, 0.0, "{name} {i}: the hit lies on the face");
                }
                (None, None) => {}
                (a, Some(b)) if (b.distance - t_max).abs() < 1e-5 * (1.0 + t_max) => {
                    let _ = a;
                }
                (Some(a), None) if (a.distance - t_max).abs() < 1e-5 * (1.0 + t_max) => {}
                (a, b) => panic!(
                    "{name} {i}: p {p}, dir {dir}, t_max {t_max}: mesh {a:?} vs half-space {b:?}"
                ),
            }
            let r = 3.0 * unit_f32(&mut rng);
            if (depth - r).abs() > 1e-5 {
                assert_eq!(
                    surface.ball_is_free(p, r),
                    half.ball_is_free(p, r),
                    "{name} {i}: depth {depth}, r {r}"
                );
            }
            let (ca, cb) = (surface.closest_point(p), half.closest_point(p));
            assert!((ca.distance - cb.distance).abs() < 1e-5, "{name} {i}");
            assert_eq!(ca.normal, cb.normal, "{name} {i}");
            // f32 arithmetic on corners at ±100: a few ulp of 100.
            assert!(
                (ca.point - cb.point).length() < 1e-6 * l,
                "{name} {i}: {} vs {}",
                ca.point,
                cb.point
            );
        }
        assert!(exits > 5_000, "{name}: {exits}");
    }
}

#[test]
fn degenerate_queries_do_not_panic() {
    let surface = MeshSurface::new(&builtin::bunny());
    let kd = KdSurface::new(&builtin::bunny());
    let bad = [
        Vec3::NAN,
        Vec3::INFINITY,
        Vec3::ZERO,
        Vec3::new(1e30, -1e30, 0.0),
    ];
    for s in [&surface as &dyn Surface, &kd] {
        for &o in &bad {
            for &dir in &bad {
                let _ = s.intersect(o, dir, 1.0);
                let _ = s.intersect(o, dir, f32::INFINITY);
                let _ = s.intersect(o, dir, f32::NAN);
            }
            let _ = s.ball_is_free(o, 1.0);
            let _ = s.ball_is_free(o, f32::NAN);
            let _ = s.closest_point(o);
        }
    }
}

#[test]
fn vertex_kd_tree_is_the_nearest_vertex() {
    let mesh = builtin::bunny();
    let tree = VertexKdTree::new(&mesh);
    assert_eq!(tree.len(), mesh.positions.len());
    let normals = mesh.vertex_normals();
    let kd = KdSurface::new(&mesh);
    let exact = MeshSurface::new(&mesh);
    let b = mesh.bounds();
    let mut rng = stream(8, 0);
    for i in 0..2000 {
        let p = point_in(&mut rng, b.min, b.max);
        let (k, dist) = mesh
            .positions
            .iter()
            .enumerate()
            .map(|(k, q)| (k, (*q - p).length()))
            .min_by(|x, y| x.1.total_cmp(&y.1))
            .unwrap();
        let n = tree.nearest(p).unwrap();
        assert!(
            (n.distance - dist).abs() < 1e-5,
            "{i}: {} vs {dist}",
            n.distance
        );
        if n.point == mesh.positions[k] {
            assert_eq!(n.normal, normals[k]);
        }
        let r = 0.1 * unit_f32(&mut rng);
        if (dist - r).abs() > 1e-5 {
            assert_eq!(tree.ball_is_free(p, r), dist > r, "{i}");
            assert_eq!(kd.ball_is_free(p, r), dist > r, "{i}");
        }
        // The nearest vertex is never nearer than the nearest surface point.
        assert!(kd.closest_point(p).distance >= exact.closest_point(p).distance - 1e-6);
        let dir = uniform_direction(&mut rng);
        assert_eq!(kd.intersect(p, dir, 1.0), exact.intersect(p, dir, 1.0));
    }
}

/// A mesh whose boxes have areas beyond f32's range (a box 10²⁰ across: areas of 10⁴⁰)
/// makes every SAH cost of the collapse +∞; the root must still not become one leaf of
/// all the triangles (whose count would spill out of its link), and the queries must
/// still equal brute force.
#[test]
fn bvh_on_coordinates_whose_areas_overflow_f32() {
    let mut mesh = box_mesh(Vec3::splat(-1.0), Vec3::splat(1.0), 2);
    mesh.transform(1e20, Vec3::ZERO);
    let bvh = Bvh::new(&mesh);
    assert_eq!(bvh.triangle_count(), mesh.triangles.len());
    let mut rng = stream(7, 0);
    for _ in 0..200 {
        let o = point_in(&mut rng, Vec3::splat(-2e20), Vec3::splat(2e20));
        let d = uniform_direction(&mut rng);
        for facing in [Facing::Both, Facing::Exit, Facing::Entry] {
            let hit = bvh.closest_hit(o, d, 0.0, f32::INFINITY, facing);
            let reference = bvh.closest_hit_brute_force(o, d, 0.0, f32::INFINITY, facing);
            assert_eq!(
                hit.map(|h| h.t),
                reference.map(|h| h.t),
                "{o} {d} {facing:?}"
            );
            assert_eq!(
                bvh.any_hit(o, d, 0.0, f32::INFINITY, facing),
                reference.is_some()
            );
        }
        // Squared distances of 10⁴⁰ are beyond f32: the f64 brute force is the reference.
        let reference = bvh.closest_point_brute_force(o).expect("a closest point");
        let c = bvh.closest_point(o).expect("a closest point");
        assert!(
            (c.distance - reference.distance).abs() <= 1e-5 * reference.distance,
            "{o}: {c:?} vs {reference:?}"
        );
    }
    // Near the surface (squared distances within f32), the ball query is exact too.
    for _ in 0..200 {
        let o = point_in(&mut rng, Vec3::splat(-1.0e20), Vec3::splat(1.0e20))
            * Vec3::new(1.0, 1.0, 1e-12)
            + Vec3::new(0.0, 0.0, 1e20 - 1e18);
        let least = bvh.distance_brute_force(o);
        assert!(least.is_finite(), "{o}: {least}");
        assert!(bvh.ball_intersects(o, least * 1.001), "{o}: {least}");
        assert!(!bvh.ball_intersects(o, least * 0.999), "{o}: {least}");
    }
}

/// A triangle with a repeated corner: the closest point is on its one edge (Ericson's
/// edge region divides 0 by 0 there), and the BVH and the brute force agree on it.
#[test]
fn closest_point_on_a_triangle_with_a_repeated_corner() {
    let mesh = Mesh {
        positions: vec![Vec3::ZERO, Vec3::ZERO, Vec3::X],
        triangles: vec![[0, 1, 2]],
    };
    let bvh = Bvh::new(&mesh);
    let p = Vec3::new(0.5, 1.0, 0.0);
    let c = bvh.closest_point(p).expect("a closest point");
    assert!((c.distance - 1.0).abs() < 1e-6, "{c:?}");
    assert!(
        (c.point - Vec3::new(0.5, 0.0, 0.0)).length() < 1e-6,
        "{c:?}"
    );
    let reference = bvh.closest_point_brute_force(p).expect("a closest point");
    assert_eq!(reference.distance, c.distance);
    assert!((bvh.distance_brute_force(p) - 1.0).abs() < 1e-6);
    assert!(bvh.ball_intersects(p, 1.001));
    assert!(!bvh.ball_intersects(p, 0.999));
}

/// A ray 10³² from a triangle 10³⁰ across: the f32 edge functions overflow, and the hit
/// must still come back with a finite t (it came back with t = +∞).
#[test]
fn closest_hit_with_coordinates_whose_products_overflow_f32() {
    let mesh = Mesh {
        positions: vec![
            Vec3::new(-1e30, 0.0, -1e30),
            Vec3::new(1e30, 0.0, -1e30),
            Vec3::new(0.0, 0.0, 1e30),
        ],
        triangles: vec![[0, 1, 2]],
    };
    let bvh = Bvh::new(&mesh);
    let (o, d) = (Vec3::new(0.0, 1e32, 0.0), Vec3::NEG_Y);
    let hit = bvh
        .closest_hit(o, d, 0.0, f32::INFINITY, Facing::Both)
        .expect("a hit");
    assert!((hit.t - 1e32).abs() <= 1e26, "{hit:?}");
    assert!(hit.point.is_finite() && hit.barycentric.iter().all(|b| b.is_finite()));
    let reference = bvh.closest_hit_brute_force(o, d, 0.0, f32::INFINITY, Facing::Both);
    assert_eq!(reference.map(|h| h.t), Some(hit.t));
    assert!(bvh.any_hit(o, d, 0.0, f32::INFINITY, Facing::Both));
}

/// A triangle 10⁻²⁰ across: the watertight test's determinant is subnormal and its
/// reciprocal +∞; the barycentrics and the hit point must still be finite (they were NaN).
#[test]
fn hit_on_a_triangle_with_a_subnormal_determinant() {
    let mesh = Mesh {
        positions: vec![
            Vec3::new(0.0, 1e-20, 0.0),
            Vec3::new(0.0, -1e-20, 1e-20),
            Vec3::new(0.0, -1e-20, -1e-20),
        ],
        triangles: vec![[0, 1, 2]],
    };
    let bvh = Bvh::new(&mesh);
    let hit = bvh
        .closest_hit(Vec3::X, Vec3::NEG_X, 0.0, f32::INFINITY, Facing::Both)
        .expect("a hit");
    assert_eq!(hit.t, 1.0);
    let sum: f32 = hit.barycentric.iter().sum();
    assert!((sum - 1.0).abs() < 1e-5, "{hit:?}");
    assert!(
        hit.point.is_finite() && hit.point.length() < 1e-19,
        "{hit:?}"
    );
}

/// An axis-aligned ray inside the z slab of a triangle, hitting it at t ≈ 1.8·10³⁷: the
/// slab test's inverse of the zero direction components was clamped to 10³⁰, which ended
/// the slab at t = 10³⁰ and missed the hit the brute force finds.
#[test]
fn closest_hit_far_along_an_axis_aligned_ray() {
    let mesh = Mesh {
        positions: vec![
            Vec3::new(0.0, -1.0, -1.0),
            Vec3::new(0.0, 1.0, -1.0),
            Vec3::new(0.0, 0.0, 1.0),
        ],
        triangles: vec![[0, 1, 2]],
    };
    let bvh = Bvh::new(&mesh);
    let o = Vec3::new(-1.8e37, 0.0, 0.0);
    let hit = bvh.closest_hit(o, Vec3::X, 0.0, f32::INFINITY, Facing::Both);
    let reference = bvh.closest_hit_brute_force(o, Vec3::X, 0.0, f32::INFINITY, Facing::Both);
    assert!(reference.is_some());
    assert_eq!(hit.map(|h| h.t), reference.map(|h| h.t));
    assert!(bvh.any_hit(o, Vec3::X, 0.0, f32::INFINITY, Facing::Both));
}

#[test]
fn memory_counts_every_triangle_in_both_structures() {
    // Each structure holds every triangle's corners at least once: 36 bytes in the
    // closest-point arrays, and in the ray packets 9 + 3 floats (corners and normal) a
    // lane, 48 bytes, plus a mesh index. The total grows in step with the mesh.
    let mut previous = None;
    for level in 1..4 {
        let mesh = icosphere(level, 1.0, Vec3::ZERO);
        let bvh = Bvh::new(&mesh);
        let triangles = bvh.triangle_count();
        let memory = bvh.memory();
        assert!(
            memory.closest_point >= triangles * (36 + 12 + 4),
            "level {level}: {memory:?} for {triangles} triangles"
        );
        assert!(
            memory.ray_and_ball >= triangles * (48 + 4),
            "level {level}: {memory:?} for {triangles} triangles"
        );
        let per_triangle = memory.total() as f64 / triangles as f64;
        assert!(
            per_triangle < 400.0,
            "level {level}: {per_triangle} B/triangle"
        );
        if let Some(p) = previous {
            let ratio = per_triangle / p;
            assert!(
                (0.7..1.4).contains(&ratio),
                "level {level}: {per_triangle} against {p}"
            );
        }
        previous = Some(per_triangle);
    }
}
