//! method §7: the probe query of the analytic shapes, the hit buffer's capacity rule, the
//! incidence-point sampler (its density on a plane, its reach, its estimate on the wedge
//! and on a surface whose probes overflow the buffer), and the probe hand-off against the
//! exact planar one.

#![allow(clippy::disallowed_methods)] // tests run on std; the libm rule binds the kernel

use sss_kernel::dipole::{Dipole, DipolePair};
use sss_kernel::exit::{ExitLobe, ExitWeight};
use sss_kernel::geometry::{
    HalfSpace, HitBuffer, ProbeSurface, Slab, Surface, SurfacePoint, Wedge, MAX_PROBE_HITS,
};
use sss_kernel::hybrid::IsotropicSource;
use sss_kernel::incidence::{profile_reach, IncidenceSampler, PROFILE_TAIL};
use sss_kernel::rng::stream;
use sss_kernel::walk::{Handoff, Irradiance, PlanarHandoff, ProbeHandoff};
use sss_kernel::{Medium, Vec3};

fn hit(distance: f32) -> SurfacePoint {
    SurfacePoint {
        point: Vec3::new(0.0, 0.0, -distance),
        normal: Vec3::Z,
        distance,
    }
}

fn probe<S: ProbeSurface>(surface: &S, a: Vec3, b: Vec3) -> Vec<SurfacePoint> {
    let mut hits = HitBuffer::new();
    surface.segment_hits(a, b, &mut hits);
    assert!(!hits.is_truncated());
    hits.hits().to_vec()
}

#[test]
fn the_buffer_keeps_the_nearest_crossings_in_any_push_order() {
    // 3·MAX distinct distances in a scrambled order, with every distance pushed twice
    // (the two copies told apart by their normal).
    let n = 3 * MAX_PROBE_HITS;
    let mut order: Vec<usize> = (0..n).collect();
    let mut state = 12345_u64;
    for i in (1..n).rev() {
        state = state
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        order.swap(i, (state >> 33) as usize % (i + 1));
    }
    let mut buffer = HitBuffer::new();
    let mut pushes = 0;
    for &k in &order {
        for copy in [Vec3::Z, Vec3::X] {
            let mut h = hit(k as f32 * 0.5);
            h.normal = copy;
            buffer.push(h);
            pushes += 1;
        }
    }
    assert_eq!(buffer.len(), MAX_PROBE_HITS);
    assert_eq!(buffer.dropped() as usize, pushes - MAX_PROBE_HITS);
    assert!(buffer.is_truncated());
    // The same as a stable sort of all pushes by distance, cut at the capacity.
    let mut all = Vec::new();
    for &k in &order {
        for copy in [Vec3::Z, Vec3::X] {
            let mut h = hit(k as f32 * 0.5);
            h.normal = copy;
            all.push(h);
        }
    }
    all.sort_by(|p, q| p.distance.total_cmp(&q.distance));
    assert_eq!(buffer.hits(), &all[..MAX_PROBE_HITS]);
    // Equal distances stay in push order.
    assert_eq!(buffer.hits()[0].normal, Vec3::Z);
    assert_eq!(buffer.hits()[1].normal, Vec3::X);
    // A push beyond the farthest kept is dropped; a nearer one is kept.
    assert!(!buffer.push(hit(1e6)));
    assert!(buffer.push(hit(-1.0)));
    assert_eq!(buffer.hits()[0].distance, -1.0);
    buffer.clear();
    assert!(buffer.is_empty() && buffer.dropped() == 0);
    assert!(buffer.push(hit(2.0)) && buffer.push(hit(1.0)));
    assert_eq!(buffer.hits(), &[hit(1.0), hit(2.0)]);
}

#[test]
fn the_shapes_report_their_crossings() {
    // The half-space: one crossing of z = 0, none for a segment that stays inside.
    let hits = probe(
        &HalfSpace,
        Vec3::new(1.0, 2.0, 1.0),
        Vec3::new(1.0, 2.0, -3.0),
    );
    assert_eq!(hits.len(), 1);
    assert_eq!(hits[0].point, Vec3::new(1.0, 2.0, 0.0));
    assert_eq!((hits[0].normal, hits[0].distance), (Vec3::Z, 1.0));
    assert!(probe(
        &HalfSpace,
        Vec3::new(0.0, 0.0, -1.0),
        Vec3::new(5.0, 0.0, -2.0)
    )
    .is_empty());
    // The slab: both faces, nearest first.
    let slab = Slab::new(2.0);
    let hits = probe(&slab, Vec3::new(0.0, 0.0, 1.0), Vec3::new(0.0, 0.0, -3.0));
    assert_eq!(hits.len(), 2);
    assert_eq!((hits[0].point.z, hits[0].normal), (0.0, Vec3::Z));
    assert_eq!((hits[1].point.z, hits[1].normal), (-2.0, Vec3::NEG_Z));
    // Reversed, the same crossings in the other order.
    let back = probe(&slab, Vec3::new(0.0, 0.0, -3.0), Vec3::new(0.0, 0.0, 1.0));
    assert_eq!((back[0].point.z, back[1].point.z), (-2.0, 0.0));
    // The wedge's faces are half-planes: a vertical line at x = 1 crosses the top face at
    // z = 0 and the tilted face at z = −1; at x = −1 the planes cross outside the wedge.
    let wedge = Wedge::new(std::f32::consts::FRAC_PI_4).unwrap();
    let hits = probe(&wedge, Vec3::new(1.0, 0.0, 3.0), Vec3::new(1.0, 0.0, -3.0));
    assert_eq!(hits.len(), 2);
    assert!((hits[0].point.z - 0.0).abs() < 1e-6);
    assert!((hits[1].point.z + 1.0).abs() < 1e-5, "{:?}", hits[1]);
    assert!(hits[1].normal.z < 0.0 && hits[1].normal.x < 0.0);
    assert!(probe(
        &wedge,
        Vec3::new(-1.0, 0.0, 3.0),
        Vec3::new(-1.0, 0.0, -3.0)
    )
    .is_empty());
    // Degenerate and non-finite segments have none.
    let p = Vec3::new(0.0, 0.0, 0.5);
    assert!(probe(&slab, p, p).is_empty());
    assert!(probe(&slab, Vec3::new(0.0, 0.0, f32::NAN), Vec3::NEG_Z).is_empty());
    assert!(probe(&wedge, Vec3::splat(f32::INFINITY), Vec3::NEG_Z).is_empty());
}

#[test]
fn on_a_plane_the_density_is_half_the_profile() {
    let pair = DipolePair::new(0.17, 1.0, 3.0);
    let mut sampler = IncidenceSampler::new();
    let mut found = 0;
    let n = 4000;
    for i in 0..n {
        let mut rng = stream(7, i);
        if let Some(s) = sampler.sample(&HalfSpace, Vec3::ZERO, Vec3::Z, &pair, &mut rng) {
            found += 1;
            assert!(s.point.point.z.abs() < 1e-6);
            let expected = 0.5 * pair.area_pdf(s.distance);
            assert!(
                (s.pdf - expected).abs() <= 1e-6 * expected,
                "{} {expected}",
                s.pdf
            );
            // The public density agrees with the sample's.
            let pdf = sampler.pdf(&HalfSpace, Vec3::ZERO, Vec3::Z, &pair, &s.point);
            assert_eq!(pdf, s.pdf);
        }
    }
    // About half the samples pick the normal axis.
    assert!((found as f64 / n as f64 - 0.5).abs() < 0.05, "{found}");
    assert_eq!(sampler.truncated_probes(), 0);
    assert!(sampler.probes() >= found);
}

#[test]
fn reach_leaves_the_stated_tail() {
    let pair = DipolePair::new(0.17, 1.0, 3.0);
    let r = profile_reach(&pair);
    let tail = pair.ccdf(r);
    assert!(
        tail <= PROFILE_TAIL * 1.0001 && tail > 0.2 * PROFILE_TAIL,
        "{tail}"
    );
}

/// The sampler's estimate of ∫ g dA over the points it can reach, with its mean and
/// standard error, and its counters.
fn estimate<S: ProbeSurface>(
    surface: &S,
    centre: Vec3,
    pair: &DipolePair,
    n: u64,
    seed: u64,
    keep: impl Fn(&SurfacePoint) -> bool,
) -> (f64, f64, IncidenceSampler) {
    let mut sampler = IncidenceSampler::new();
    let (mut sum, mut sq) = (0.0, 0.0);
    for i in 0..n {
        let mut rng = stream(seed, i);
        if let Some(s) = sampler.sample(surface, centre, Vec3::Z, pair, &mut rng) {
            if keep(&s.point) {
                let v = pair.eval(s.distance) / s.pdf;
                sum += v;
                sq += v * v;
            }
        }
    }
    let mean = sum / n as f64;
    let se = ((sq / n as f64 - mean * mean) / n as f64).sqrt();
    (mean, se, sampler)
}

#[test]
fn on_a_wedge_the_estimator_integrates_the_profile_over_the_far_face() {
    // ∫ over the tilted face of R(‖x − c‖) dA, by the sampler and by quadrature.
    let phi = 30f32.to_radians();
    let wedge = Wedge::new(phi).unwrap();
    let pair = DipolePair::new(0.172, 1.5, 2.83);
    let c = Vec3::new(3.0, 0.0, 0.0);
    let r_max = profile_reach(&pair);
    let (mean, se, sampler) = estimate(&wedge, c, &pair, 400_000, 9, |p| p.normal.z < 0.0);
    assert_eq!(sampler.truncated_probes(), 0);
    // Quadrature over the face (s cos φ, y, −s sin φ), s ≥ 0, within the sphere.
    let (cp, sp) = (f64::from(phi.cos()), f64::from(phi.sin()));
    let h = 0.02;
    let mut exact = 0.0;
    let steps = (r_max / h) as i64 + 2;
    for i in 0..(2 * steps) {
        let s = (i as f64 + 0.5) * h;
        for j in -steps..steps {
            let y = (j as f64 + 0.5) * h;
            let d = ((s * cp - 3.0).powi(2) + y * y + (s * sp).powi(2)).sqrt();
            if d < r_max {
                exact += pair.eval(d) * h * h;
            }
        }
    }
    assert!(
        (mean - exact).abs() < 4.0 * se,
        "sampled {mean} ± {se}, quadrature {exact}"
    );
}

/// Infinitely many parallel sheets m·x = j·h (every integer j), all with normal m: not
/// the boundary of a medium, but a probe query whose central probes cross more sheets
/// than the hit buffer keeps.
struct Sheets {
    m: Vec3,
    h: f32,
}

impl Surface for Sheets {
    fn intersect(&self, _: Vec3, _: Vec3, _: f32) -> Option<SurfacePoint> {
        None
    }
    fn ball_is_free(&self, _: Vec3, _: f32) -> bool {
        true
    }
    fn closest_point(&self, point: Vec3) -> SurfacePoint {
        SurfacePoint {
            point,
            normal: self.m,
            distance: 0.0,
        }
    }
}

impl ProbeSurface for Sheets {
    fn segment_hits(&self, a: Vec3, b: Vec3, hits: &mut HitBuffer) {
        let (sa, sb) = (f64::from(self.m.dot(a)), f64::from(self.m.dot(b)));
        let length = (b - a).length();
        if !(length > 0.0 && length.is_finite() && sa != sb) {
            return;
        }
        let h = f64::from(self.h);
        let (lo, hi) = (
            (sa.min(sb) / h).ceil() as i64,
            (sa.max(sb) / h).floor() as i64,
        );
        // Nearest to a first (the buffer's ordering is tested on its own above).
        let ordered: Vec<i64> = if sa > sb {
            (lo..=hi).rev().collect()
        } else {
            (lo..=hi).collect()
        };
        for j in ordered.into_iter().take(10_000) {
            let f = (j as f64 * h - sa) / (sb - sa);
            let distance = (f * f64::from(length)) as f32;
            let point = a + (b - a) * f as f32;
            hits.push(SurfacePoint {
                point,
                normal: self.m,
                distance,
            });
        }
    }
}

/// With probes that overflow the buffer, the sampler's estimate is ∫ g dA over exactly the
/// points that some axis keeps (method §7.3): the density counts N_a over the kept
/// crossings, and on a truncated probe an axis counts only if it keeps x_i.
#[test]
fn past_the_capacity_the_density_is_that_of_what_is_sampled() {
    let pair = DipolePair::new(0.17, 1.0, 3.0);
    let r_max = profile_reach(&pair);
    // About 1.4 r_max / h crossings on a probe through the centre along n or t.
    let h = (r_max / 200.0) as f32;
    let m = (Vec3::X + Vec3::Z).normalize(); // the frame around +z is (x, y, z)
    let sheets = Sheets { m, h };
    let (mean, se, sampler) = estimate(&sheets, Vec3::ZERO, &pair, 300_000, 21, |_| true);
    let (probes, truncated) = (sampler.probes(), sampler.truncated_probes());
    assert!(
        truncated > probes / 4 && truncated < probes,
        "{truncated} of {probes}"
    );

    // Quadrature over every sheet within the sphere. A point x of sheet j is kept by the
    // probe along a ∈ {n = z, t = x} through it iff fewer than MAX sheets lie between it
    // and the probe's start, where m·x is largest (m·a = 1/√2 > 0); the probe along y runs
    // parallel to the sheets.
    let (h, r2) = (f64::from(h), r_max * r_max);
    let inv_sqrt2 = std::f64::consts::FRAC_1_SQRT_2;
    let kept_along = |x: [f64; 3], along: usize, j: i64| {
        let mut disc = x;
        disc[along] = 0.0;
        let rr = disc[0] * disc[0] + disc[1] * disc[1] + disc[2] * disc[2];
        if rr >= r2 {
            return false;
        }
        let top = (disc[0] + disc[2]) * inv_sqrt2 + (r2 - rr).sqrt() * inv_sqrt2;
        (top / h).floor() as i64 - j < MAX_PROBE_HITS as i64
    };
    let step = r_max / 60.0;
    let (mut kept, mut everything) = (0.0, 0.0);
    let sheets_reached = (r_max / h) as i64;
    for j in -sheets_reached..=sheets_reached {
        // Sheet j: x = j·h·m + u·e + v·y, e = (1, 0, −1)/√2, within the sphere.
        let s = j as f64 * h;
        let rho2 = r2 - s * s;
        if rho2 <= 0.0 {
            continue;
        }
        let n = (rho2.sqrt() / step) as i64 + 1;
        for iu in -n..n {
            let u = (iu as f64 + 0.5) * step;
            for iv in -n..n {
                let v = (iv as f64 + 0.5) * step;
                if u * u + v * v >= rho2 {
                    continue;
                }
                let x = [(s + u) * inv_sqrt2, v, (s - u) * inv_sqrt2];
                let g = pair.eval((s * s + u * u + v * v).sqrt()) * step * step;
                everything += g;
                if kept_along(x, 2, j) || kept_along(x, 0, j) {
                    kept += g;
                }
            }
        }
    }
    println!("sampled {mean} ± {se}; kept {kept}, everything {everything}; {truncated} of {probes} probes truncated");
    assert!(
        (mean - kept).abs() < 4.0 * se,
        "sampled {mean} ± {se}, quadrature over the kept points {kept}"
    );
    // The test resolves the rule: the capacity loses a visible share.
    assert!(
        everything - kept > 10.0 * se,
        "{everything} vs {kept} ± {se}"
    );
}

/// A non-uniform irradiance on the plane z = 0: a shadow edge at x = 0.3.
struct Edge;

impl Irradiance for Edge {
    fn irradiance(&mut self, point: Vec3, _normal: Vec3, _exit: &ExitLobe) -> f32 {
        if point.x > 0.3 {
            1.0
        } else {
            0.2
        }
    }
}

fn mean_and_stderr(v: &[f64]) -> (f64, f64) {
    let n = v.len() as f64;
    let m = v.iter().sum::<f64>() / n;
    let var = v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (n - 1.0);
    (m, (var / n).sqrt())
}

#[test]
fn the_probe_handoff_on_a_plane_matches_the_planar_handoff() {
    let medium = Medium::new(1.0 / 101.0, 100.0 / 101.0, 0.0, 1.3).unwrap();
    let dipole = Dipole::new(&medium);
    let n = 200_000u64;
    let mut sampler = IncidenceSampler::new();
    for (k, (x, depth)) in [(-1.0f32, 1.0f32), (0.3, 2.5), (1.5, 0.7)]
        .into_iter()
        .enumerate()
    {
        let source = IsotropicSource {
            position: Vec3::new(x, 0.0, -depth),
            centre: Vec3::new(x, 0.0, 0.0),
            normal: Vec3::Z,
            depth,
            weight: 0.8,
            events: 3,
        };
        let probe: Vec<f64> = (0..n)
            .map(|i| {
                let mut h = ProbeHandoff {
                    surface: &HalfSpace,
                    dipole: &dipole,
                    irradiance: Edge,
                    sampler: &mut sampler,
                    exit: ExitWeight::diffuse(&medium),
                };
                f64::from(h.uniform_diffuse(&source, &mut stream(40 + k as u64, i)))
            })
            .collect();
        let planar: Vec<f64> = (0..n)
            .map(|i| {
                let mut h = PlanarHandoff {
                    dipole: &dipole,
                    irradiance: Edge,
                    exit: ExitWeight::diffuse(&medium),
                };
                f64::from(h.uniform_diffuse(&source, &mut stream(80 + k as u64, i)))
            })
            .collect();
        let (mp, sp) = mean_and_stderr(&probe);
        let (mq, sq) = mean_and_stderr(&planar);
        let se = (sp * sp + sq * sq).sqrt();
        assert!(
            (mp - mq).abs() < 4.0 * se,
            "source at x = {x}: probe {mp} ± {sp}, planar {mq} ± {sq}"
        );
        assert!(se < 0.02 * mq, "the test resolves 2 %: {se} vs {mq}");
    }
    assert_eq!(sampler.truncated_probes(), 0);
}
