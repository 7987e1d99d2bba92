//! The BVH's queries against its brute-force references, on any mesh: the `bvh_structured`
//! body (meshes generated directly, hostile geometry included) and [`check_queries`], which
//! the mesh-file bodies run on every valid mesh they parse.
//!
//! The properties, for each query (origin, direction, \[t_min, t_max\], facing) and point:
//! * [`Bvh::closest_hit`] equals [`Bvh::closest_hit_brute_force`]: both miss, or both hit
//!   at the same t (the same watertight test on the same f32 values), up to
//!   [`T_ROUNDINGS`] roundings of t where the box tests' rounding hides the nearer of two
//!   crossings that close; where the triangles or the t differ, the BVH's triangle is among
//!   the brute force's crossings ([`Bvh::all_hits_brute_force`]) at the BVH's t. The one exception: the BVH may miss a brute-force crossing that an f64 test does
//!   not confirm (a crossing that rounding alone makes, which the box tests exclude: seen
//!   on slivers across large coordinates; see [`CONFIRM_MARGIN`]). The hit's t lies in
//!   \[t_min, t_max\], and t, point, normal and barycentrics are finite. (Compared for
//!   directions whose non-zero components are at least [`DIRECTION_LEAST`] in magnitude,
//!   and a finite t_min and non-NaN t_max: the BVH clamps the bounds to ±f32::MAX.)
//! * [`Bvh::any_hit`] is true exactly when [`Bvh::closest_hit`] finds a hit.
//! * [`Bvh::closest_point`] exists exactly when the brute force's does, and its distance
//!   is finite and within [`distance_tolerance`] of the least distance over all triangles
//!   (the BVH prunes with f32 box and plane distances, loosened by a relative 10⁻⁵).
//! * [`Bvh::ball_intersects`] for radii below, near and above that least distance equals
//!   `distance ≤ radius`, wherever the two are farther apart than the tolerance.
//! * [`MeshSurface`]'s `intersect`, `ball_is_free` and `closest_point` do not panic
//!   and give finite (or the documented infinite "nowhere") answers.
//!
//! These hold for any triangles with finite corners, degenerate, duplicated, non-manifold
//! or inverted ones included. With NaN or infinite corners (which validation rejects
//! before a renderer builds a BVH) only the absence of panics, of endless loops and of NaN
//! answers is asserted.

use arbitrary::{Result, Unstructured};
use sss_harness::mesh::{Bvh, Facing, Hit, Mesh, MeshSurface};
use sss_kernel::geometry::Surface;
use sss_kernel::Vec3;

use crate::Budget;

/// The heap that [`Bvh::new`] may hold at its peak, per triangle (the `len` of
/// [`Budget::check`] is the number of triangles): the build's boxes, centroids and binary
/// nodes, the two 4-wide trees and the leaf packets. Measured: 1.3 kB for one triangle,
/// at most 458 bytes a triangle from 4 triangles on (on the seeds, the fuzz corpora and
/// soups of up to 4096 triangles, distinct or all identical); the bound allows about
/// twice that.
pub const BVH_BUDGET: Budget = Budget {
    fixed: 4 << 10,
    per_byte: 1 << 10,
};

/// The most triangles that get a BVH and the brute-force comparison in one execution (so
/// that one stays well under a second).
pub const MAX_BVH_TRIANGLES: usize = 4096;

/// One ray query.
#[derive(Clone, Copy, Debug)]
pub struct Ray {
    /// Origin.
    pub origin: Vec3,
    /// Direction (need not be unit).
    pub direction: Vec3,
    /// Least ray parameter.
    pub t_min: f32,
    /// Greatest ray parameter.
    pub t_max: f32,
    /// Which crossings count.
    pub facing: Facing,
}

/// How many f32 roundings of t the BVH's closest hit may lie beyond the brute force's: the
/// box tests' entry distances round too, so of two crossings less than that apart the
/// BVH may skip the nearer one's box (seen at t ≈ 10¹⁸, where crossings 0.02 apart have
/// the same t to a rounding).
pub const T_ROUNDINGS: f32 = 4.0;

/// The least barycentric coordinate (in f64) for which a brute-force crossing counts as
/// confirmed, so that the BVH must find it too (see `confirmed`).
pub const CONFIRM_MARGIN: f64 = 1e-4;

/// Whether the ray crosses the triangle in f64 (Möller–Trumbore on the f32 corners), with
/// every barycentric coordinate at least [`CONFIRM_MARGIN`] and t in \[t_min, t_max\]. The
/// f32 watertight test can report a crossing that rounding alone makes (a sliver across
/// large coordinates: the hit point then lies off the ray), and the box tests may exclude
/// it; such a crossing is not confirmed.
fn confirmed(origin: Vec3, direction: Vec3, [a, b, c]: [Vec3; 3], t_min: f32, t_max: f32) -> bool {
    let d = |p: Vec3| [f64::from(p.x), f64::from(p.y), f64::from(p.z)];
    let sub = |x: [f64; 3], y: [f64; 3]| [x[0] - y[0], x[1] - y[1], x[2] - y[2]];
    let dot = |x: [f64; 3], y: [f64; 3]| x[0] * y[0] + x[1] * y[1] + x[2] * y[2];
    let cross = |x: [f64; 3], y: [f64; 3]| {
        [
            x[1] * y[2] - x[2] * y[1],
            x[2] * y[0] - x[0] * y[2],
            x[0] * y[1] - x[1] * y[0],
        ]
    };
    let (o, dir, a, b, c) = (d(origin), d(direction), d(a), d(b), d(c));
    let e1 = sub(b, a);
    let e2 = sub(c, a);
    let p = cross(dir, e2);
    let det = dot(e1, p);
    if det == 0.0 || !det.is_finite() {
        return false;
    }
    let s = sub(o, a);
    let u = dot(s, p) / det;
    let q = cross(s, e1);
    let v = dot(dir, q) / det;
    let t = dot(e2, q) / det;
    let least = u.min(v).min(1.0 - u - v);
    least >= CONFIRM_MARGIN && t >= f64::from(t_min) && t <= f64::from(t_max)
}

/// The least non-zero direction component for which the ray queries are compared with
/// brute force: the box tests hold the inverse direction finite (at most f32::MAX) by
/// counting smaller components as 1/f32::MAX ≈ 2.9·10⁻³⁹.
pub const DIRECTION_LEAST: f32 = 1e-38;

/// The tolerance on a point's distance to the mesh: a relative 10⁻⁵ (the closest-point
/// query's pruning slack) of the distance, plus 64 f32 roundings of the coordinates
/// involved (the plane-distance filter works in f32 on coordinates as large as
/// `magnitude`, the largest absolute corner coordinate), plus 2⁻⁶³ (the f32 squared
/// distances of the box and ball tests underflow below it).
#[must_use]
pub fn distance_tolerance(distance: f32, point: Vec3, magnitude: f32) -> f32 {
    let scale = point.abs().max_element().max(magnitude);
    // 2⁻⁶³: below it a squared distance underflows f32's normal range.
    1e-5 * distance + 64.0 * f32::EPSILON * scale + 1.0 / (1_u64 << 63) as f32
}

/// Whether every corner coordinate is finite.
fn finite(mesh: &Mesh) -> bool {
    mesh.triangles
        .iter()
        .flatten()
        .all(|&v| mesh.positions[v as usize].is_finite())
}

/// Builds the BVH within [`BVH_BUDGET`] and checks every query (see the module docs).
///
/// # Panics
/// On a property that fails.
pub fn check_queries(mesh: &Mesh, rays: &[Ray], points: &[Vec3]) {
    let n = mesh.triangles.len();
    let bvh = BVH_BUDGET.check("Bvh::new", n, || Bvh::new(mesh));
    assert_eq!(bvh.triangle_count(), n, "triangle count");
    let exact = finite(mesh);
    let magnitude = mesh
        .triangles
        .iter()
        .flatten()
        .map(|&v| mesh.positions[v as usize].abs().max_element())
        .fold(0.0_f32, f32::max);
    if exact && n > 0 {
        let b = bvh.bounds();
        for (i, t) in mesh.triangles.iter().enumerate() {
            for &v in t {
                let p = mesh.positions[v as usize];
                assert!(
                    p.cmpge(b.min).all() && p.cmple(b.max).all(),
                    "triangle {i}'s corner {p} is outside the BVH's bounds {b:?}"
                );
            }
        }
    }
    for ray in rays {
        check_ray(&bvh, ray, exact);
    }
    for &p in points {
        check_point(&bvh, p, exact, magnitude);
    }
    let surface = MeshSurface::from_bvh(bvh);
    for ray in rays {
        if let Some(s) = surface.intersect(ray.origin, ray.direction, ray.t_max) {
            assert!(
                s.distance.is_finite() && s.distance >= 0.0,
                "MeshSurface::intersect {ray:?}: distance {}",
                s.distance
            );
            assert!(
                !s.point.is_nan() && !s.normal.is_nan(),
                "intersect {ray:?}: {s:?}"
            );
        }
    }
    for &p in points {
        let c = surface.closest_point(p);
        assert!(
            !c.distance.is_nan() && !c.point.is_nan() && !c.normal.is_nan(),
            "MeshSurface::closest_point({p}) = {c:?}"
        );
        if p.is_finite()
            && n > 0
            && exact
            && p.abs().max(Vec3::splat(magnitude)).max_element() < 5e37
        {
            assert!(
                c.distance.is_finite(),
                "MeshSurface::closest_point({p}) = {c:?}"
            );
        }
        let _ = surface.ball_is_free(p, c.distance * 0.5);
    }
}

fn check_ray(bvh: &Bvh, ray: &Ray, exact: bool) {
    let Ray {
        origin,
        direction,
        t_min,
        t_max,
        facing,
    } = *ray;
    let hit = bvh.closest_hit(origin, direction, t_min, t_max, facing);
    let any = bvh.any_hit(origin, direction, t_min, t_max, facing);
    if let Some(h) = &hit {
        // A NaN bound is no bound (the queries clamp it to ±f32::MAX).
        assert!(
            h.t.is_finite() && (t_min.is_nan() || h.t >= t_min) && (t_max.is_nan() || h.t <= t_max),
            "closest_hit {ray:?}: t = {} outside [t_min, t_max]",
            h.t
        );
        assert!(
            h.point.is_finite()
                && h.normal.is_finite()
                && h.barycentric.iter().all(|b| b.is_finite()),
            "closest_hit {ray:?}: non-finite hit {h:?}"
        );
        assert!(
            any,
            "closest_hit {ray:?} hits {h:?} but any_hit says no hit"
        );
    }
    // The brute force takes the bounds as given, the BVH clamps them to ±f32::MAX: they
    // agree for a finite t_min and a t_max that is not NaN.
    if !exact
        || !t_min.is_finite()
        || t_max.is_nan()
        || direction == Vec3::ZERO
        || !direction
            .to_array()
            .iter()
            .all(|x| *x == 0.0 || x.abs() >= DIRECTION_LEAST)
        || !origin.is_finite()
    {
        return;
    }
    let reference = bvh.closest_hit_brute_force(origin, direction, t_min, t_max, facing);
    // A crossing the BVH may miss: one that rounding alone makes (see [`confirmed`]).
    let marginal = |h: &Hit| {
        bvh.triangle_corners(h.triangle)
            .is_none_or(|corners| !confirmed(origin, direction, corners, t_min, t_max))
    };
    match (&hit, &reference) {
        (None, None) => {}
        (Some(h), Some(r)) if (h.t - r.t).abs() <= t_rounding(origin, direction, r.t) => {
            if h.triangle != r.triangle || h.t != r.t {
                let mut all = Vec::new();
                bvh.all_hits_brute_force(origin, direction, t_min, t_max, usize::MAX, &mut all);
                assert!(
                    all.iter().any(|a| a.triangle == h.triangle && a.t == h.t),
                    "closest_hit {ray:?}: triangle {} at t = {} is no crossing of the brute \
                     force (which found triangle {})",
                    h.triangle,
                    h.t,
                    r.triangle
                );
            }
        }
        (Some(h), Some(r)) if h.t > r.t && marginal(r) => {}
        (None, Some(r)) if marginal(r) => {}
        _ => panic!("closest_hit {ray:?}: BVH {hit:?}, brute force {reference:?}"),
    }
}

/// How far apart the BVH's and the brute force's t of one closest crossing may be:
/// [`T_ROUNDINGS`] roundings of the hit point, whose coordinates are as large as the
/// origin's or t·|d| (a point 2.5e5 from the origin is known to 0.016), over |d|.
fn t_rounding(origin: Vec3, direction: Vec3, t: f32) -> f32 {
    // In f64: |d| and t·|d| may overflow f32.
    let d = direction
        .to_array()
        .iter()
        .map(|&x| f64::from(x) * f64::from(x))
        .sum::<f64>()
        .sqrt();
    let reach = f64::from(origin.abs().max_element()) + f64::from(t.abs()) * d;
    let rounding = f64::from(T_ROUNDINGS * f32::EPSILON) * (f64::from(t.abs()) + reach / d);
    if rounding.is_finite() {
        rounding as f32
    } else {
        0.0
    }
}

fn check_point(bvh: &Bvh, p: Vec3, exact: bool, magnitude: f32) {
    let closest = bvh.closest_point(p);
    if let Some(c) = &closest {
        assert!(
            !c.distance.is_nan() && !c.point.is_nan() && !c.normal.is_nan(),
            "closest_point({p}) = {c:?}"
        );
    }
    for radius in [0.0, 1.0, f32::MAX, f32::INFINITY, f32::NAN, -1.0] {
        let _ = bvh.ball_intersects(p, radius);
    }
    if !exact || !p.is_finite() {
        return;
    }
    let reference = bvh.closest_point_brute_force(p);
    let least = bvh.distance_brute_force(p);
    match (&closest, &reference) {
        (None, None) => {
            assert_eq!(
                bvh.triangle_count(),
                0,
                "closest_point({p}): none on a non-empty BVH"
            );
        }
        (Some(c), Some(r)) => {
            // Infinite only where the distance is beyond f32's range.
            assert!(
                c.distance.is_finite() || r.distance == f32::INFINITY,
                "closest_point({p}): distance {} not finite, brute force {}",
                c.distance,
                r.distance
            );
            let tolerance = distance_tolerance(r.distance, p, magnitude);
            assert!(
                c.distance == r.distance || (c.distance - r.distance).abs() <= tolerance,
                "closest_point({p}): distance {} (triangle {}), brute force {} (triangle {}, \
                 tolerance {tolerance:e})",
                c.distance,
                c.triangle,
                r.distance,
                r.triangle
            );
            assert!(c.point.is_finite(), "closest_point({p}): point {}", c.point);
        }
        _ => panic!("closest_point({p}): BVH {closest:?}, brute force {reference:?}"),
    }
    if !least.is_finite() {
        return;
    }
    let tolerance = distance_tolerance(least, p, magnitude);
    for radius in [
        0.0,
        least * 0.5,
        least * (1.0 - 1e-3),
        least,
        least * (1.0 + 1e-3),
        least * 2.0,
    ] {
        if (radius - least).abs() <= tolerance {
            continue;
        }
        let touches = bvh.ball_intersects(p, radius);
        assert_eq!(
            touches,
            least <= radius,
            "ball_intersects({p}, {radius}): {touches}, least distance {least} (tolerance \
             {tolerance:e})"
        );
    }
}

/// Rays and points for a mesh: fixed ones about its bounds (through the centre, along the
/// axes and diagonals, from corners, vertices and centroids) and `extra` pseudo-random
/// ones from `seed`.
#[must_use]
pub fn queries_for(mesh: &Mesh, seed: u64, extra: usize) -> (Vec<Ray>, Vec<Vec3>) {
    let b = mesh.bounds();
    let (lo, hi) = if b.is_empty() || !b.min.is_finite() || !b.max.is_finite() {
        (Vec3::splat(-1.0), Vec3::splat(1.0))
    } else {
        (b.min, b.max)
    };
    let centre = lo * 0.5 + hi * 0.5;
    let mut state = seed;
    let mut next = || {
        // splitmix64
        state = state.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = state;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    };
    let mut unit = move || (next() >> 40) as f32 / (1_u64 << 24) as f32;
    let mut points = vec![centre, lo, hi, lo * 1.5 - hi * 0.5];
    let vertex = |k: u64| -> Option<Vec3> {
        let t = mesh
            .triangles
            .get((k % mesh.triangles.len().max(1) as u64) as usize)?;
        Some(mesh.positions[t[0] as usize])
    };
    for k in 0..4 {
        if let Some(v) = vertex(k * 7919) {
            points.push(v);
        }
    }
    let mut rays = Vec::new();
    let directions = [
        Vec3::X,
        Vec3::NEG_Y,
        Vec3::Z,
        Vec3::new(1.0, 1.0, 1.0),
        Vec3::new(-0.3, 0.7, -0.2),
    ];
    let facings = [Facing::Both, Facing::Exit, Facing::Entry];
    for (k, &d) in directions.iter().enumerate() {
        rays.push(Ray {
            origin: centre,
            direction: d,
            t_min: 0.0,
            t_max: f32::INFINITY,
            facing: facings[k % 3],
        });
        rays.push(Ray {
            origin: lo - (hi - lo) * 0.25,
            direction: hi - lo + d * 1e-3,
            t_min: -1.0,
            t_max: 2.0,
            facing: facings[(k + 1) % 3],
        });
    }
    for k in 0..extra {
        let p = lo + (hi - lo) * Vec3::new(unit(), unit(), unit()) * 1.5 - (hi - lo) * 0.25;
        points.push(p);
        let d = Vec3::new(unit() - 0.5, unit() - 0.5, unit() - 0.5);
        let to_vertex = vertex(next_index(k)).map_or(d, |v| v - p);
        rays.push(Ray {
            origin: p,
            direction: if k % 2 == 0 { d } else { to_vertex },
            t_min: if k % 3 == 0 { -1e-3 } else { 0.0 },
            t_max: if k % 4 == 0 { 0.5 } else { f32::INFINITY },
            facing: facings[k % 3],
        });
    }
    (rays, points)
}

fn next_index(k: usize) -> u64 {
    (k as u64).wrapping_mul(0x9E37_79B9) >> 3
}

/// A coordinate from a palette of hostile values, or raw bits.
fn coordinate(u: &mut Unstructured) -> Result<f32> {
    Ok(match u.int_in_range(0_u8..=15)? {
        0 => 0.0,
        1 => -0.0,
        2 => 1.0,
        3 => -1.0,
        4 => 1e30,
        5 => -1e30,
        6 => f32::from_bits(1),        // the least subnormal
        7 => -f32::MIN_POSITIVE / 3.0, // a subnormal
        8 => f32::from(u.int_in_range(-8_i8..=8)?) * 0.125,
        9 => f32::from(u.int_in_range(-8_i8..=8)?) * 1e20,
        10 => f32::from(u.int_in_range(-100_i16..=100)?) * 1e-3,
        11 => 1.0 + f32::EPSILON * f32::from(u.int_in_range(0_u8..=4)?),
        _ => {
            let x = f32::from_bits(u.arbitrary()?);
            if x.is_finite() {
                x
            } else {
                0.5
            }
        }
    })
}

/// Any raw f32, NaN and infinities included.
fn raw(u: &mut Unstructured) -> Result<f32> {
    Ok(f32::from_bits(u.arbitrary()?))
}

fn point(u: &mut Unstructured) -> Result<Vec3> {
    Ok(Vec3::new(coordinate(u)?, coordinate(u)?, coordinate(u)?))
}

/// A generated mesh: vertices from the hostile palette (non-finite ones only when `wild`),
/// triangles from a few shapes: arbitrary triples (degenerate, repeated-index,
/// non-manifold), copies of earlier triangles (duplicated, or with the winding inverted),
/// fans about one vertex, and runs of one triangle repeated (identical centroids, up to
/// [`MAX_BVH_TRIANGLES`]).
fn mesh(u: &mut Unstructured, wild: bool) -> Result<Mesh> {
    let mut mesh = Mesh::default();
    let vertices = u.int_in_range(1_usize..=48)?;
    for _ in 0..vertices {
        let mut p = point(u)?;
        if wild && u.ratio(1_u8, 8)? {
            p[usize::from(u.int_in_range(0_u8..=2)?)] = raw(u)?;
        }
        // Duplicated vertices: a copy of an earlier one.
        if !mesh.positions.is_empty() && u.ratio(1_u8, 8)? {
            p = mesh.positions[u.choose_index(mesh.positions.len())?];
        }
        mesh.positions.push(p);
    }
    let index = |u: &mut Unstructured| -> Result<u32> { Ok(u.choose_index(vertices)? as u32) };
    let groups = u.int_in_range(0_usize..=24)?;
    for _ in 0..groups {
        match u.int_in_range(0_u8..=4)? {
            0 | 1 => mesh.triangles.push([index(u)?, index(u)?, index(u)?]),
            2 if !mesh.triangles.is_empty() => {
                let [a, b, c] = mesh.triangles[u.choose_index(mesh.triangles.len())?];
                mesh.triangles
                    .push(if u.arbitrary()? { [a, b, c] } else { [a, c, b] });
            }
            3 => {
                let centre = index(u)?;
                let around = u.int_in_range(2_usize..=12)?;
                let ring: Vec<u32> = (0..around).map(|_| index(u)).collect::<Result<_>>()?;
                for k in 0..around - 1 {
                    mesh.triangles.push([centre, ring[k], ring[k + 1]]);
                }
            }
            _ => {
                let t = [index(u)?, index(u)?, index(u)?];
                let room = MAX_BVH_TRIANGLES - mesh.triangles.len().min(MAX_BVH_TRIANGLES);
                let copies = usize::from(u.arbitrary::<u16>()?).min(room);
                mesh.triangles.extend(vec![t; copies]);
            }
        }
    }
    mesh.triangles.truncate(MAX_BVH_TRIANGLES);
    Ok(mesh)
}

fn ray(u: &mut Unstructured, mesh: &Mesh, wild: bool) -> Result<Ray> {
    let vertex = |u: &mut Unstructured| -> Result<Vec3> {
        Ok(mesh.positions[u.choose_index(mesh.positions.len())?])
    };
    let origin = match u.int_in_range(0_u8..=3)? {
        0 => vertex(u)?,
        1 => (vertex(u)? + vertex(u)?) * 0.5,
        2 if wild => Vec3::new(raw(u)?, raw(u)?, raw(u)?),
        _ => point(u)?,
    };
    let direction = match u.int_in_range(0_u8..=3)? {
        0 => vertex(u)? - origin,
        1 => [Vec3::X, Vec3::NEG_X, Vec3::Y, Vec3::NEG_Z][u.choose_index(4)?],
        2 if wild => Vec3::new(raw(u)?, raw(u)?, raw(u)?),
        _ => point(u)?,
    };
    let t_min = match u.int_in_range(0_u8..=3)? {
        0 => 0.0,
        1 => -1e-4,
        2 if wild => raw(u)?,
        _ => coordinate(u)?,
    };
    let t_max = match u.int_in_range(0_u8..=3)? {
        0 => f32::INFINITY,
        1 => 1.0,
        2 if wild => raw(u)?,
        _ => coordinate(u)?,
    };
    let facing = [Facing::Both, Facing::Exit, Facing::Entry][u.choose_index(3)?];
    Ok(Ray {
        origin,
        direction,
        t_min,
        t_max,
        facing,
    })
}

/// The `bvh_structured` body: a mesh generated from the bytes (`mesh`: hostile
/// coordinates ±10³⁰, ±10²⁰ multiples and subnormals, degenerate, zero-area, duplicated,
/// non-manifold and inverted triangles, fans, up to [`MAX_BVH_TRIANGLES`] copies of one
/// triangle; NaN and infinite coordinates when the first byte is odd), built into a BVH
/// without validation within [`BVH_BUDGET`], and queried by generated rays and points
/// plus those of [`queries_for`]: the module's properties.
pub fn structured(data: &[u8]) {
    let mut u = Unstructured::new(data);
    let Ok(wild) = u.arbitrary::<u8>().map(|b| b & 1 == 1) else {
        return;
    };
    let Ok(mesh) = self::mesh(&mut u, wild) else {
        return;
    };
    let mut rays = Vec::new();
    let mut points = Vec::new();
    for _ in 0..8 {
        let Ok(r) = ray(&mut u, &mesh, wild) else {
            break;
        };
        rays.push(r);
        points.push(r.origin);
    }
    let (more_rays, more_points) = queries_for(&mesh, data.len() as u64, 4);
    rays.extend(more_rays);
    points.extend(more_points);
    check_queries(&mesh, &rays, &points);
}
