//! proptest invariants of the kernel (method §2–6), with a fixed seed so that every run
//! draws the same cases (no failure persistence: a failure prints its minimal case, which
//! belongs in `goldens.rs` or here as a regression).
//!
//! - Henyey-Greenstein: the pdf of a sampled direction is its evaluation (exact
//!   sampling); the sampling round trip through the CDF; sampled directions are unit.
//! - Dipole: R_d ≥ 0 and non-increasing in r; the radial CDF is monotone and in [0, 1];
//!   ring integrals are additive.
//! - Fresnel: F_r in [0, 1] and reciprocal; 0 ≤ w_iso ≤ w.
//! - Walks (pure Monte Carlo, hybrid paper and nearest; half-space, slab, wedge; photon
//!   and eye): the energy ledger balances and the walk ends within the event bound.

use proptest::prelude::*;
use proptest::test_runner::{Config, RngAlgorithm, RngSeed};
use sss_kernel::dipole::Dipole;
use sss_kernel::exit::{ExitLobe, ExitWeight};
use sss_kernel::fresnel::fresnel_dielectric;
use sss_kernel::geometry::{HalfSpace, Slab, Surface, SurfacePoint, Wedge};
use sss_kernel::hybrid::{isotropic_weight, SourcePlacement};
use sss_kernel::phase::{
    hg_eval_from_ends, hg_pdf, invert_hg_cos, invert_hg_from_ends, sample_hg, sample_hg_cos,
};
use sss_kernel::rng::stream;
use sss_kernel::walk::{
    eye_walk, photon_walk, refract_in, Absorption, Connection, Irradiance, LightSample, Method,
    PathStart, PlanarHandoff, WalkConfig, WalkSummary,
};
use sss_kernel::{Medium, Rng, Vec3};
use sss_spec_tests::fuzz_bodies::reciprocity_tolerance;

/// The fixed configuration: `cases` cases from a fixed ChaCha seed, no persistence.
fn config(cases: u32) -> Config {
    Config {
        cases,
        failure_persistence: None,
        rng_algorithm: RngAlgorithm::ChaCha,
        rng_seed: RngSeed::Fixed(0x5eed_2005),
        ..Config::default()
    }
}

/// ξ in [0, 1) on the kernel's 2⁻²⁴ grid (what `rng::unit_f32` produces).
fn xi() -> impl Strategy<Value = f32> {
    (0_u32..(1 << 24)).prop_map(|k| k as f32 / 16_777_216.0)
}

/// g in (−1, 1): uniform, near the ends, and near 0.
fn g() -> impl Strategy<Value = f32> {
    prop_oneof![
        -0.999_f32..0.999,
        (-6.0_f32..-1.0).prop_map(|e| 1.0 - 10f32.powf(e)),
        (-6.0_f32..-1.0).prop_map(|e| 10f32.powf(e) - 1.0),
        (-7.0_f32..-1.0).prop_map(|e| 10f32.powf(e)),
        Just(0.0_f32),
    ]
}

/// A unit vector, uniform on the sphere.
fn unit_vector() -> impl Strategy<Value = Vec3> {
    (-1.0_f32..=1.0, 0.0_f32..std::f32::consts::TAU).prop_map(|(z, phi)| {
        let s = (1.0 - z * z).max(0.0).sqrt();
        Vec3::new(s * phi.cos(), s * phi.sin(), z)
    })
}

/// A valid medium: σt in [1e-2, 1e2], albedo with the edges 0 and 1, g, η.
fn medium() -> impl Strategy<Value = Medium> {
    (
        -2.0_f32..2.0,
        prop_oneof![0.0_f32..=1.0, Just(1.0), Just(0.0), Just(0.99)],
        prop_oneof![-0.95_f32..0.95, Just(0.0)],
        prop_oneof![0.6_f32..2.5, Just(1.0), Just(1.3)],
    )
        .prop_map(|(log_t, albedo, g, eta)| {
            let sigma_t = 10f32.powf(log_t);
            Medium::new(sigma_t * (1.0 - albedo), sigma_t * albedo, g, eta).expect("valid")
        })
}

fn norm64(v: Vec3) -> f64 {
    (f64::from(v.x).powi(2) + f64::from(v.y).powi(2) + f64::from(v.z).powi(2)).sqrt()
}

proptest! {
    #![proptest_config(config(4096))]

    /// Exact sampling: the pdf that `sample_hg` returns is the HG density evaluated at the
    /// sampled ends (bit for bit), and agrees with `hg_pdf` recomputed from the direction
    /// (to the direction's rounding: 2e-4 relative for |g| ≤ 0.99).
    #[test]
    fn hg_pdf_is_the_evaluation_of_the_sampled_direction(
        g in g(), w in unit_vector(), xi1 in xi(), xi2 in xi()
    ) {
        let s = sample_hg(g, w, xi1, xi2);
        let c = sample_hg_cos(g, xi1);
        prop_assert_eq!(s.pdf.to_bits(), hg_eval_from_ends(g, c.one_minus_cos, c.one_plus_cos).to_bits());
        if g.abs() <= 0.99 {
            let p = hg_pdf(g, w, s.direction);
            let rel = (f64::from(p) - f64::from(s.pdf)).abs() / f64::from(s.pdf);
            prop_assert!(rel <= 2e-4, "hg_pdf {} vs sampled pdf {} (rel {:e})", p, s.pdf, rel);
        }
    }

    /// The sampler inverts the CDF: the round trip through the ends is exact to 1e-6 for
    /// every g; through cos θ alone (which cannot resolve the peaks) to 2e-6 for |g| ≤ 0.9.
    #[test]
    fn hg_sampling_round_trips(g in g(), xi1 in xi()) {
        let s = sample_hg_cos(g, xi1);
        let back = invert_hg_from_ends(g, s.one_minus_cos, s.one_plus_cos);
        prop_assert!((back - xi1).abs() <= 1e-6, "ends: {} -> {:?} -> {}", xi1, s, back);
        if g.abs() <= 0.9 {
            let back = invert_hg_cos(g, s.cos_theta);
            prop_assert!((back - xi1).abs() <= 2e-6, "cos: {} -> {} -> {}", xi1, s.cos_theta, back);
        }
    }

    /// |ω'| = 1 within 1e-6 for unit ω (method §2), and ω·ω' is the sampled cos θ.
    #[test]
    fn sampled_directions_are_unit(g in g(), w in unit_vector(), xi1 in xi(), xi2 in xi()) {
        let s = sample_hg(g, w, xi1, xi2);
        prop_assert!((norm64(s.direction) - 1.0).abs() <= 1e-6, "{:?}", s);
        prop_assert!((s.direction.dot(w) - s.cos_theta).abs() <= 2e-6, "{:?}", s);
    }
}

proptest! {
    #![proptest_config(config(4096))]

    /// R_d(r) ≥ 0 and non-increasing in r (both terms decrease with d).
    #[test]
    fn rd_is_nonnegative_and_non_increasing(m in medium(), a in 0.0_f32..50.0, b in 0.0_f32..50.0) {
        let dipole = Dipole::new(&m);
        let mfp = m.transport_mfp();
        let (r1, r2) = (a.min(b) * mfp, a.max(b) * mfp);
        let (v1, v2) = (dipole.rd(r1), dipole.rd(r2));
        prop_assert!(v1 >= 0.0 && v2 >= 0.0 && v1.is_finite());
        prop_assert!(v1 >= v2, "R_d({}) = {} < R_d({}) = {}", r1, v1, r2, v2);
    }

    /// The radial CDF P(R < r) is monotone and in [0, 1] (to an ulp above 1: see the
    /// ignored `pair_cdf_never_exceeds_one` in fuzz_replay.rs), 0 at r = 0, → 1.
    #[test]
    fn dipole_cdf_is_monotone_in_unit_interval(m in medium(), a in 0.0_f64..100.0, b in 0.0_f64..100.0) {
        let dipole = Dipole::new(&m);
        let pair = dipole.pair();
        let mfp = f64::from(m.transport_mfp());
        let (r1, r2) = (a.min(b) * mfp, a.max(b) * mfp);
        let (c1, c2) = (pair.cdf(r1), pair.cdf(r2));
        prop_assert!((0.0..=1.0 + 2.0 * f64::EPSILON).contains(&c1), "cdf {}", c1);
        prop_assert!((0.0..=1.0 + 2.0 * f64::EPSILON).contains(&c2), "cdf {}", c2);
        prop_assert!(c1 <= c2, "cdf({}) = {} > cdf({}) = {}", r1, c1, r2, c2);
        prop_assert_eq!(pair.cdf(0.0), 0.0);
    }

    /// ring(a, b) + ring(b, c) = ring(a, c) to f64 rounding, for f32 and f64 radii.
    #[test]
    fn ring_integrals_are_additive(m in medium(), r in proptest::array::uniform3(0.0_f32..30.0)) {
        let dipole = Dipole::new(&m);
        let mfp = m.transport_mfp();
        let mut r = r.map(|x| x * mfp);
        r.sort_by(f32::total_cmp);
        let [a, b, c] = r;
        let (ab, bc, ac) = (dipole.rd_ring(a, b), dipole.rd_ring(b, c), dipole.rd_ring(a, c));
        prop_assert!(ab >= 0.0 && bc >= 0.0);
        prop_assert!((ab + bc - ac).abs() <= 1e-13 * ac + 1e-300, "{} + {} vs {}", ab, bc, ac);
        let pair = dipole.pair();
        let (a, b, c) = (f64::from(a) * 0.7, f64::from(b) * 1.3, f64::from(c) * 2.1);
        let (ab, bc, ac) = (pair.ring(a, b), pair.ring(b, c), pair.ring(a, c));
        prop_assert!((ab + bc - ac).abs() <= 1e-13 * ac.abs() + 1e-300, "{} + {} vs {}", ab, bc, ac);
    }

    /// F_r ∈ [0, 1]; F_r(η, cos_i) = F_r(1/η, cos_t) within the change of F_r over the
    /// f32 rounding of its inputs on both trips (`reciprocity_tolerance`).
    #[test]
    fn fresnel_is_in_unit_interval_and_reciprocal(eta in 0.3_f32..4.0, cos_i in 1e-3_f32..=1.0) {
        let t = fresnel_dielectric(eta, cos_i);
        prop_assert!((0.0..=1.0).contains(&t.reflectance) && (0.0..=1.0).contains(&t.cos_t));
        if t.cos_t > 0.0 {
            let back = fresnel_dielectric(1.0 / eta, t.cos_t);
            let tolerance = reciprocity_tolerance(eta, cos_i, t.cos_t);
            prop_assert!(
                (t.reflectance - back.reflectance).abs() <= tolerance,
                "{} vs {} (tolerance {:e})", t.reflectance, back.reflectance, tolerance
            );
        }
    }

    /// 0 ≤ w_iso = w·α' ≤ w.
    #[test]
    fn w_iso_is_between_zero_and_w(m in medium(), w in 0.0_f32..10.0) {
        let w_iso = isotropic_weight(w, m.reduced_albedo());
        prop_assert!(w_iso >= 0.0 && w_iso <= w, "w_iso {} for w {}", w_iso, w);
    }
}

/// A walk's surface.
#[derive(Clone, Copy, Debug)]
enum Shape {
    HalfSpace,
    Slab(f32),
    Wedge(f32),
}

fn shape() -> impl Strategy<Value = Shape> {
    prop_oneof![
        Just(Shape::HalfSpace),
        (0.05_f32..20.0).prop_map(Shape::Slab),
        (0.05_f32..3.0).prop_map(Shape::Wedge),
    ]
}

fn method() -> impl Strategy<Value = Method> {
    prop_oneof![
        Just(Method::MonteCarlo),
        Just(Method::Hybrid(SourcePlacement::Paper)),
        Just(Method::Hybrid(SourcePlacement::Nearest)),
    ]
}

fn walk_config() -> impl Strategy<Value = WalkConfig> {
    (
        method(),
        prop_oneof![Just(Absorption::Implicit), Just(Absorption::Analog)],
        0_u32..=2000,
    )
        .prop_map(|(method, absorption, max_events)| WalkConfig {
            method,
            absorption,
            max_events,
            ..WalkConfig::default()
        })
}

/// The entry on the shape's top face (z = 0, at x = 2 so that the wedge is 2 tan Φ thick
/// there), light arriving at `cos_i` from outside.
fn start(medium: &Medium, cos_i: f32) -> PathStart {
    let sin_i = (1.0 - cos_i * cos_i).sqrt();
    let r = refract_in(Vec3::new(sin_i, 0.0, -cos_i), Vec3::Z, medium.eta());
    PathStart {
        entry: SurfacePoint {
            point: Vec3::new(2.0, 0.0, 0.0),
            normal: Vec3::Z,
            distance: 0.0,
        },
        direction: r.direction,
        weight: r.transmittance,
    }
}

fn check_walk(summary: &WalkSummary, config: &WalkConfig) -> Result<(), TestCaseError> {
    prop_assert!(summary.events <= config.max_events, "{:?}", summary);
    prop_assert!(summary.reflections <= config.max_events, "{:?}", summary);
    let l = summary.ledger;
    let steps = f64::from(summary.events + summary.reflections) + 1.0;
    prop_assert!(
        l.imbalance().abs() <= 1e-15 * steps * l.incident.max(1.0),
        "imbalance {:e}: {:?}",
        l.imbalance(),
        l
    );
    Ok(())
}

fn with_surface<R>(shape: Shape, f: impl FnOnce(&dyn Surface) -> R) -> R {
    match shape {
        Shape::HalfSpace => f(&HalfSpace),
        Shape::Slab(t) => f(&Slab::new(t)),
        Shape::Wedge(a) => f(&Wedge::new(a).expect("0 < angle < pi")),
    }
}

/// Overhead light: radiance e^(−σt depth) along −z, for next-event estimation.
struct Overhead(f32);
impl Connection for Overhead {
    fn sample_light<R: Rng + ?Sized>(&mut self, point: Vec3, _: &mut R) -> Option<LightSample> {
        Some(LightSample {
            direction: Vec3::NEG_Z,
            value: (-self.0 * (-point.z).max(0.0)).exp(),
        })
    }
}
struct UnitIrradiance;
impl Irradiance for UnitIrradiance {
    fn irradiance(&mut self, _: Vec3, _: Vec3, _exit: &ExitLobe) -> f32 {
        1.0
    }
}

proptest! {
    #![proptest_config(config(1024))]

    /// Photon walks balance their energy ledger and end within the event bound.
    #[test]
    fn photon_walks_conserve_energy_and_are_bounded(
        m in medium(), shape in shape(), config in walk_config(),
        cos_i in 0.05_f32..=1.0, seed in any::<u64>(), photons in 1_u64..8
    ) {
        with_surface(shape, |surface| {
            let start = start(&m, cos_i);
            for k in 0..photons {
                let summary = photon_walk(&m, surface, &config, &start, &mut (), &mut stream(seed, k));
                check_walk(&summary, &config)?;
            }
            Ok::<(), TestCaseError>(())
        })?;
    }

    /// Eye walks (next-event estimation, planar hand-off) balance their ledger, end within
    /// the bound, and return finite, non-negative radiance.
    #[test]
    fn eye_walks_conserve_energy_and_are_bounded(
        m in medium(), shape in shape(), config in walk_config(),
        cos_i in 0.05_f32..=1.0, seed in any::<u64>()
    ) {
        with_surface(shape, |surface| {
            let start = start(&m, cos_i);
            let dipole = Dipole::new(&m);
            let mut handoff = PlanarHandoff { dipole: &dipole, irradiance: UnitIrradiance, exit: ExitWeight::diffuse(&m) };
            let eye = eye_walk(
                &m, surface, &config, &start, &mut Overhead(m.sigma_t()), &mut handoff, &mut (),
                &mut stream(seed, 0),
            );
            check_walk(&eye.walk, &config)?;
            prop_assert!(eye.directional.is_finite() && eye.directional >= 0.0, "{:?}", eye);
            prop_assert!(eye.diffuse.is_finite() && eye.diffuse >= 0.0, "{:?}", eye);
            Ok::<(), TestCaseError>(())
        })?;
    }
}
