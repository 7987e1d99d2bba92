//! Tests of the dipole (method §5), the corrected-dipole pair (method §6) and the Wright omega
//! / Lambert W solver that inverts the dipole's radial CDF.
//!
//! Every tolerance is named and justified where it is defined. Quadratures here are
//! composite Gauss–Legendre on geometrically growing panels, independent of the ring
//! formula under test. Random tests use fixed seeds (method §8).

use rand_core::{Rng, SeedableRng};
use rand_xoshiro::Xoshiro256PlusPlus;
use sss_kernel::dipole::{
    sample_source_radius, source_ccdf, source_cdf, source_radius_pdf, source_ring, source_term,
    source_total, Dipole, DipolePair, DipoleTerm,
};
use sss_kernel::lambert_w::{lambert_w0, wright_omega};
use sss_kernel::Medium;

// ---------------------------------------------------------------------------------------
// Tolerances.

/// Closed-form total vs quadrature of the f32 `rd`: the brief's budget; the f32 rounding
/// of each R_d value (6e−8) and of the medium's σtr, ℓ' (a few 1e−7 in the total) sit far
/// below it.
const TOTAL_VS_QUADRATURE: f64 = 1e-5;
/// `rd_total` (the method document's formula from σa/σt') vs α'·pair.total() (from the f32 σtr and ℓ'):
/// the two differ only by the f32 rounding of σtr and ℓ'.
const TOTAL_FORMS: f64 = 1e-6;
/// A partition's rings vs the total, both closed forms in f64: a few ulp per ring.
const PARTITION: f64 = 1e-12;
/// One ring vs its own quadrature (f64 on both sides; the quadrature is good to ~1e−14).
const RING_VS_QUADRATURE: f64 = 1e-10;
/// A thin ring vs the midpoint rule 2π r G(r) w: the midpoint error is O(w²) relative
/// (< 1e−12 for w ≤ 1e−6 at r = 10); the naive difference of two e^(−σtr d)/d would lose
/// ~1e−16/(w/d) relative, i.e. 1e−5 at w = 1e−10, so this budget catches it.
const THIN_RING: f64 = 1e-9;
/// Inverse CDF round trip, relative on the CDF and on its complement: conditioning
/// amplifies rounding by up to ln(1/u) ≈ 690 (u = 1e−300); measured 1.9e−13.
const ROUND_TRIP: f64 = 1e-12;
/// Residual of x + ln x = c relative to max(|c|, 1): a few ulp of the largest term.
const OMEGA_RESIDUAL: f64 = 1e-14;
/// ω and W₀ vs 50-digit references (mpmath 1.3): measured ≤ 2.4 ulp over 24 000 random c in [−745, 1.8e308].
const OMEGA_ULPS: f64 = 4.0;
/// α'·corrected(ℓ').eval vs rd: identical arithmetic, only the f32 rounding of rd.
const CORRECTED_IS_RD: f64 = 1e-6;
/// The sample's f32 pdf vs the f64 pdf at the same radius: one f32 rounding.
const F32_ROUNDING: f64 = 2.0 * f32::EPSILON as f64;

// ---------------------------------------------------------------------------------------
// Helpers.

/// method §8: an f32 in [0, 1) from the top 24 bits of a u32.
fn unit_f32(rng: &mut impl Rng) -> f32 {
    (rng.next_u32() >> 8) as f32 * (1.0 / 16_777_216.0)
}

fn rel(a: f64, b: f64) -> f64 {
    if a == b {
        0.0
    } else {
        (a - b).abs() / a.abs().max(b.abs())
    }
}

fn medium(ratio: f32, g: f32, eta: f32) -> Medium {
    // σt = 1: σa = 1/(1 + ratio), σs = ratio/(1 + ratio).
    let sigma_a = 1.0 / (1.0 + ratio);
    Medium::new(sigma_a, 1.0 - sigma_a, g, eta).unwrap()
}

/// The 18 media of the brief: σs/σa ∈ {10, 100, 1000} (σt = 1), g ∈ {0, 0.5, 0.9},
/// η ∈ {1, 1.3}.
fn media() -> impl Iterator<Item = (f32, f32, f32, Medium)> {
    [10.0f32, 100.0, 1000.0].into_iter().flat_map(|ratio| {
        [0.0f32, 0.5, 0.9].into_iter().flat_map(move |g| {
            [1.0f32, 1.3]
                .into_iter()
                .map(move |eta| (ratio, g, eta, medium(ratio, g, eta)))
        })
    })
}

/// Gauss–Legendre nodes and weights on [−1, 1] (Newton on P_n from Tricomi's guesses).
struct GaussLegendre {
    nodes: [f64; Self::N],
    weights: [f64; Self::N],
}

impl GaussLegendre {
    const N: usize = 20;

    fn new() -> Self {
        let n = Self::N;
        let mut nodes = [0.0; Self::N];
        let mut weights = [0.0; Self::N];
        for i in 0..n {
            let mut x = libm::cos(core::f64::consts::PI * (i as f64 + 0.75) / (n as f64 + 0.5));
            let mut dp = 0.0;
            for _ in 0..100 {
                let (mut p0, mut p1) = (1.0, x);
                for k in 2..=n {
                    let k = k as f64;
                    let p2 = ((2.0 * k - 1.0) * x * p1 - (k - 1.0) * p0) / k;
                    p0 = p1;
                    p1 = p2;
                }
                dp = n as f64 * (x * p1 - p0) / (x * x - 1.0);
                let dx = p1 / dp;
                x -= dx;
                if dx.abs() < 1e-17 {
                    break;
                }
            }
            nodes[i] = x;
            weights[i] = 2.0 / ((1.0 - x * x) * dp * dp);
        }
        Self { nodes, weights }
    }

    /// ∫_a^b f with `pieces` equal panels.
    fn integrate(&self, f: &impl Fn(f64) -> f64, a: f64, b: f64, pieces: usize) -> f64 {
        let h = (b - a) / pieces as f64;
        let mut sum = 0.0;
        for p in 0..pieces {
            let lo = a + h * p as f64;
            let (mid, half) = (lo + 0.5 * h, 0.5 * h);
            let mut s = 0.0;
            for (x, w) in self.nodes.iter().zip(&self.weights) {
                s += w * f(mid + half * x);
            }
            sum += s * half;
        }
        sum
    }

    /// ∫_0^{r_max} f on panels [0, r0], then geometric panels growing by 1.25.
    fn integrate_radial(&self, f: &impl Fn(f64) -> f64, r0: f64, r_max: f64) -> f64 {
        let mut sum = self.integrate(f, 0.0, r0, 4);
        let mut lo = r0;
        while lo < r_max {
            let hi = lo * 1.25;
            sum += self.integrate(f, lo, hi, 1);
            lo = hi;
        }
        sum
    }
}

/// A radius beyond which the profile's remaining mass is below e^(−60) of the total
/// (σtr > 0), or the given cap.
fn r_max(pair: &DipolePair) -> f64 {
    pair.z_v() + 60.0 / pair.sigma_tr()
}

/// The 0.999 quantile of χ² with k degrees of freedom (Wilson–Hilferty).
fn chi2_quantile_999(k: f64) -> f64 {
    const Z_999: f64 = 3.090_232_306_167_813;
    let a = 2.0 / (9.0 * k);
    let c = 1.0 - a + Z_999 * libm::sqrt(a);
    k * c * c * c
}

/// The r with pair.cdf(r) = p, by bisection (test-side, not the sampler under test).
fn cdf_quantile(pair: &DipolePair, p: f64) -> f64 {
    let (mut lo, mut hi) = (0.0f64, pair.z_v().max(1e-300));
    while pair.cdf(hi) < p {
        hi *= 2.0;
    }
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if pair.cdf(mid) < p {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

// ---------------------------------------------------------------------------------------
// method §5: totals, rings, quadrature.

#[test]
fn rd_total_matches_quadrature_and_closed_form() {
    let gl = GaussLegendre::new();
    let (mut worst_quad, mut worst_forms) = (0.0f64, 0.0f64);
    for (ratio, g, eta, m) in media() {
        let dipole = Dipole::new(&m);
        let pair = dipole.pair();
        let integrand = |r: f64| 2.0 * core::f64::consts::PI * r * f64::from(dipole.rd(r as f32));
        // rd takes f32 radii, so the integrand is a step function with steps of relative
        // width 6e−8: a perturbation of the integral far below the budget.
        let quad = gl.integrate_radial(&integrand, pair.z_r() / 8.0, r_max(pair));
        let closed = dipole.rd_total();
        let err = rel(quad, closed);
        worst_quad = worst_quad.max(err);
        assert!(
            err < TOTAL_VS_QUADRATURE,
            "ratio {ratio} g {g} eta {eta}: quadrature {quad} vs closed form {closed} ({err:e})"
        );
        let forms = rel(closed, dipole.reduced_albedo() * pair.total());
        worst_forms = worst_forms.max(forms);
        assert!(
            forms < TOTAL_FORMS,
            "ratio {ratio} g {g} eta {eta}: {forms:e}"
        );
    }
    println!(
        "worst quadrature vs closed form {worst_quad:e}; rd_total vs α'·pair.total {worst_forms:e}"
    );
}

#[test]
fn pair_total_matches_f64_quadrature() {
    // The same check on the f64 pair, to a much tighter budget.
    let gl = GaussLegendre::new();
    let mut worst = 0.0f64;
    for (_, _, _, m) in media() {
        let pair = *Dipole::new(&m).pair();
        let integrand = |r: f64| 2.0 * core::f64::consts::PI * r * pair.eval(r);
        let quad = gl.integrate_radial(&integrand, pair.z_r() / 8.0, r_max(&pair));
        worst = worst.max(rel(quad, pair.total()));
    }
    println!("worst f64 pair quadrature vs total {worst:e}");
    assert!(worst < RING_VS_QUADRATURE, "{worst:e}");
}

#[test]
fn ring_partition_sums_to_total_and_rings_match_quadrature() {
    let gl = GaussLegendre::new();
    let (mut worst_sum, mut worst_ring, mut worst_rd_sum) = (0.0f64, 0.0f64, 0.0f64);
    for (ratio, g, eta, m) in media() {
        let dipole = Dipole::new(&m);
        let pair = *dipole.pair();
        // Edges 0, 0.1, …, 20 (in units of the medium, σt = 1), then +∞.
        let edges: Vec<f64> = (0..=200).map(|k| f64::from(k as f32 * 0.1f32)).collect();
        let mut sum = 0.0;
        let mut rd_sum = 0.0;
        for w in edges.windows(2) {
            let ring = pair.ring(w[0], w[1]);
            sum += ring;
            rd_sum += dipole.rd_ring(w[0] as f32, w[1] as f32);
            let quad = gl.integrate(
                &|r: f64| 2.0 * core::f64::consts::PI * r * pair.eval(r),
                w[0],
                w[1],
                4,
            );
            let err = rel(ring, quad);
            worst_ring = worst_ring.max(err);
            assert!(
                err < RING_VS_QUADRATURE,
                "ratio {ratio} g {g} eta {eta} ring [{}, {}): {ring} vs {quad}",
                w[0],
                w[1]
            );
        }
        sum += pair.ring(20.0f32.into(), f64::INFINITY);
        rd_sum += dipole.rd_ring(20.0, f32::INFINITY);
        let err = rel(sum, pair.total());
        worst_sum = worst_sum.max(err);
        assert!(
            err < PARTITION,
            "ratio {ratio} g {g} eta {eta}: {sum} vs {}",
            pair.total()
        );
        let rd_err = rel(rd_sum, dipole.reduced_albedo() * pair.total());
        worst_rd_sum = worst_rd_sum.max(rd_err);
        assert!(rd_err < PARTITION, "rd rings {rd_sum}: {rd_err:e}");
    }
    println!(
        "worst partition sum {worst_sum:e} (rd {worst_rd_sum:e}); worst ring vs quadrature {worst_ring:e}"
    );
}

#[test]
fn thin_rings_keep_relative_precision() {
    let mut worst = 0.0f64;
    for (_, _, _, m) in media() {
        let pair = *Dipole::new(&m).pair();
        for width in [1e-6, 1e-8, 1e-10] {
            let (a, b) = (10.0, 10.0 + width);
            let mid = 0.5 * (a + b);
            let midpoint = pair.eval(mid) * 2.0 * core::f64::consts::PI * mid * (b - a);
            let ring = pair.ring(a, b);
            let err = rel(ring, midpoint);
            worst = worst.max(err);
            assert!(
                err < THIN_RING,
                "width {width}: ring {ring} vs midpoint {midpoint}"
            );
            // And for one source term alone.
            let one = source_ring(pair.sigma_tr(), pair.z_r(), a, b);
            let one_mid = source_term(pair.sigma_tr(), pair.z_r(), mid)
                * 2.0
                * core::f64::consts::PI
                * mid
                * (b - a);
            assert!(rel(one, one_mid) < THIN_RING);
        }
    }
    println!("worst thin ring vs midpoint {worst:e}");
}

#[test]
fn source_total_and_ring_closed_forms() {
    // A ring from 0 to ∞ is the total; an empty ring is 0; reversed rings are negative.
    for (s, z) in [(0.0, 1.0), (0.3, 2.0), (5.0, 0.01), (1e3, 1.0)] {
        let total = source_total(s, z);
        assert!(rel(source_ring(s, z, 0.0, f64::INFINITY), total) < 1e-15);
        assert_eq!(source_ring(s, z, 1.5, 1.5), 0.0);
        assert_eq!(source_ring(s, z, 2.0, 1.0), -source_ring(s, z, 1.0, 2.0));
        assert!(rel(total, 0.5 * libm::exp(-s * z)) < 1e-15);
    }
    // σa = 0: each unit source returns half its power.
    assert_eq!(source_total(0.0, 3.0), 0.5);
}

// ---------------------------------------------------------------------------------------
// method §5: exact sampling.

#[test]
fn sampled_radii_follow_the_profile() {
    const N: usize = 100_000;
    const BINS: usize = 200; // 500 expected per bin
    let mut cases: Vec<(String, DipolePair, f64)> = Vec::new();
    for (ratio, g, eta) in [(10.0, 0.0, 1.0), (100.0, 0.5, 1.3), (1000.0, 0.9, 1.3)] {
        let d = Dipole::new(&medium(ratio, g, eta));
        cases.push((
            format!("ratio {ratio} g {g} eta {eta}"),
            *d.pair(),
            d.reduced_albedo(),
        ));
    }
    let no_absorption = Dipole::new(&Medium::new(0.0, 1.0, 0.5, 1.3).unwrap());
    cases.push(("sigma_a = 0".into(), *no_absorption.pair(), 1.0));
    // Both totals underflow (σtr z_r = 800): the term choice and CDF are in the log domain.
    cases.push(("deep pair".into(), DipolePair::new(1.0, 800.0, 800.5), 1.0));
    // A corrected pair (z_ra = 3ℓ').
    let d = Dipole::new(&medium(100.0, 0.0, 1.3));
    cases.push((
        "corrected 3l'".into(),
        d.corrected(3.0 * d.pair().z_r() as f32),
        1.0,
    ));

    for (seed, (name, pair, _)) in cases.iter().enumerate() {
        let edges: Vec<f64> = (1..BINS)
            .map(|k| cdf_quantile(pair, k as f64 / BINS as f64))
            .collect();
        let mut counts = [0usize; BINS];
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(0x5eed_0000 + seed as u64);
        let mut radii = Vec::with_capacity(N);
        for _ in 0..N {
            let s = pair.sample_radius(unit_f32(&mut rng), unit_f32(&mut rng));
            let r = f64::from(s.radius);
            assert!(r.is_finite() && r >= 0.0);
            // The sample's densities are the profile's, at the returned radius.
            assert!(
                rel(f64::from(s.pdf), pair.radius_pdf(r)) < F32_ROUNDING,
                "{name} {s:?}"
            );
            assert!(rel(f64::from(s.area_pdf), pair.area_pdf(r)) < F32_ROUNDING);
            counts[edges.partition_point(|&e| e <= r)] += 1;
            radii.push(r);
        }
        // χ² against the ring probabilities (ring / total, or the CDF where the total
        // underflows).
        let prob = |a: f64, b: f64| {
            if pair.total() > 0.0 {
                pair.ring(a, b) / pair.total()
            } else {
                pair.cdf(b) - pair.cdf(a)
            }
        };
        let mut chi2 = 0.0;
        let mut lo = 0.0;
        for (k, &count) in counts.iter().enumerate() {
            let hi = if k + 1 < BINS {
                edges[k]
            } else {
                f64::INFINITY
            };
            let expected = N as f64 * prob(lo, hi);
            assert!(expected > 100.0, "{name}: bin {k} expects {expected}");
            chi2 += (count as f64 - expected) * (count as f64 - expected) / expected;
            lo = hi;
        }
        let threshold = chi2_quantile_999((BINS - 1) as f64);
        // Kolmogorov–Smirnov against the exact CDF; K(0.999) = 1.9495.
        radii.sort_by(f64::total_cmp);
        let mut ks = 0.0f64;
        for (i, &r) in radii.iter().enumerate() {
            let f = pair.cdf(r);
            ks = ks
                .max((f - i as f64 / N as f64).abs())
                .max(((i + 1) as f64 / N as f64 - f).abs());
        }
        let ks_scaled = ks * libm::sqrt(N as f64);
        println!("{name}: chi2 {chi2:.1} (threshold {threshold:.1}), KS sqrt(n)·D {ks_scaled:.3}");
        assert!(chi2 < threshold, "{name}: chi2 {chi2} >= {threshold}");
        assert!(ks_scaled < 1.9495, "{name}: KS {ks_scaled}");
    }
}

#[test]
fn source_inversion_round_trips() {
    let mut worst = 0.0f64;
    let us: Vec<f64> = {
        let mut v = vec![
            1.0,
            1.0 - 1.0 / 16_777_216.0,
            0.999,
            0.5,
            0.1,
            1e-3,
            1.0 / 16_777_216.0,
        ];
        v.extend([1e-10, 1e-100, 1e-300]);
        v
    };
    for (s, z) in [
        (0.0, 1.0),
        (0.3, 1.0),
        (1.0, 1e-3),
        (1.0, 1.0),
        (1.0, 30.0),
        (1.0, 1e3),
        (1e6, 1e-6),
        (1e6, 1.0),
        (1e-20, 1.0),
        (1.0, 1e-200),
        (1e-200, 1.0),
    ] {
        for &u in &us {
            let r = sample_source_radius(s, z, u);
            assert!(r.is_finite() && r >= 0.0, "s {s} z {z} u {u}: {r}");
            if u == 1.0 {
                assert_eq!(r, 0.0);
                continue;
            }
            let ccdf = source_ccdf(s, z, r);
            let cdf = source_cdf(s, z, r);
            let xi = 1.0 - u;
            let e = rel(ccdf, u).max(rel(cdf, xi));
            worst = worst.max(e);
            assert!(
                e < ROUND_TRIP,
                "s {s} z {z} u {u}: r {r}, ccdf {ccdf}, cdf {cdf} ({e:e})"
            );
            assert!(rel(source_cdf(s, z, r) + source_ccdf(s, z, r), 1.0) < 1e-15);
        }
    }
    println!("worst inverse-CDF round trip {worst:e}");
}

#[test]
fn pair_inversion_round_trips() {
    let d = Dipole::new(&medium(100.0, 0.5, 1.3));
    let pair = d.pair();
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(7);
    for _ in 0..10_000 {
        let (xt, xr) = (unit_f32(&mut rng), unit_f32(&mut rng));
        let s = pair.sample_radius(xt, xr);
        // The term follows xi_term; inverting at the (f32) radius gives back xi_radius to
        // the f32 rounding of the radius (dξ/ξ ≤ 2 dr/r near 0).
        assert_eq!(s.term == DipoleTerm::Real, f64::from(xt) < pair.p_real());
        let back = pair.invert_radius(f64::from(s.radius), s.term);
        assert!(
            rel(back, f64::from(xr)) < 4.0 * f64::from(f32::EPSILON),
            "{xr} -> {s:?} -> {back}"
        );
    }
}

#[test]
fn radius_pdf_integrates_to_cdf() {
    let gl = GaussLegendre::new();
    let no_absorption = *Dipole::new(&Medium::new(0.0, 1.0, 0.0, 1.0).unwrap()).pair();
    let mut worst = 0.0f64;
    for pair in [
        *Dipole::new(&medium(10.0, 0.0, 1.0)).pair(),
        *Dipole::new(&medium(1000.0, 0.9, 1.3)).pair(),
        no_absorption,
        DipolePair::new(1.0, 800.0, 800.5),
    ] {
        // ∫₀^R pdf = cdf(R) for a finite R (the σtr = 0 profile has a 1/r² tail), and the
        // tail beyond R is the ccdf.
        for big_r in [pair.z_r(), 10.0 * pair.z_v(), 1e3 * pair.z_v()] {
            let quad = {
                let mut sum = gl.integrate(&|r| pair.radius_pdf(r), 0.0, pair.z_r() / 8.0, 4);
                let mut lo = pair.z_r() / 8.0;
                while lo < big_r {
                    let hi = (lo * 1.25).min(big_r);
                    sum += gl.integrate(&|r| pair.radius_pdf(r), lo, hi, 1);
                    lo = hi;
                }
                sum
            };
            let e = rel(quad, pair.cdf(big_r));
            worst = worst.max(e);
            assert!(
                e < RING_VS_QUADRATURE,
                "R {big_r}: {quad} vs {}",
                pair.cdf(big_r)
            );
            assert!(rel(pair.cdf(big_r) + pair.ccdf(big_r), 1.0) < 1e-15);
        }
        // pdf = 2πr · area_pdf exactly; area_pdf = eval/total where the total is normal.
        for r in [0.0, 0.1, 1.0, 10.0] {
            let r = r * pair.z_r();
            assert_eq!(
                pair.radius_pdf(r),
                2.0 * core::f64::consts::PI * r * pair.area_pdf(r)
            );
            if pair.total() > 1e-300 {
                assert!(rel(pair.area_pdf(r), pair.eval(r) / pair.total()) < 1e-14);
            }
        }
    }
    println!("worst ∫pdf vs cdf {worst:e}");
    // One source's pdf also integrates to its CDF.
    let quad = gl.integrate(&|r| source_radius_pdf(0.5, 2.0, r), 0.0, 3.0, 16);
    assert!(rel(quad, source_cdf(0.5, 2.0, 3.0)) < RING_VS_QUADRATURE);
}

#[test]
fn rd_over_area_pdf_is_constant() {
    // Exact sampling: every sample's weight rd / area_pdf is α'·pair.total().
    let d = Dipole::new(&medium(100.0, 0.5, 1.3));
    let expected = d.reduced_albedo() * d.pair().total();
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(11);
    for _ in 0..10_000 {
        let s = d.sample_radius(unit_f32(&mut rng), unit_f32(&mut rng));
        let w = f64::from(d.rd(s.radius)) / f64::from(s.area_pdf);
        assert!(
            rel(w, expected) < 4.0 * f64::from(f32::EPSILON),
            "{s:?}: {w} vs {expected}"
        );
    }
}

// ---------------------------------------------------------------------------------------
// The Wright omega function and Lambert W.

/// (c, ω(c)) from mpmath 1.3 at 50 digits (ω(c) = W₀(e^c) for c < 1, else the root of
/// x + ln x = c by Newton); c are the f64 values shown.
const OMEGA_REFERENCE: [(f64, f64); 25] = [
    (-700.0, 9.85967654375977e-305),
    (-400.0, 1.9151695967140057e-174),
    (-100.0, 3.720075976020836e-44),
    (-40.5, 2.576757109154981e-18),
    (-40.0, 4.248354255291589e-18),
    (-39.5, 7.004352026168645e-18),
    (-36.0, 2.3195228302435686e-16),
    (-10.0, 4.539786874921543e-05),
    (-2.5, 0.07607221340790256),
    (-2.0, 0.12002823898764123),
    (-1.0, 0.2784645427610738),
    (-0.5, 0.4046738485459385),
    (0.0, 0.5671432904097838),
    (0.5, 0.7662486081617502),
    (1.0, 1.0),
    (1.0000001, 1.0000000500000006),
    (1.5, 1.2649597201255005),
    (2.0, 1.5571455989976115),
    (3.0, 2.207940031569323),
    (10.0, 7.929420095019697),
    (100.0, 95.44148664557584),
    (1e4, 9990.790580994251),
    (1e10, 9999999976.97415),
    (1e100, 1e100),
    (1e300, 1e300),
];

/// (x, W₀(x)) from mpmath 1.3 at 50 digits.
const W0_REFERENCE: [(f64, f64); 16] = [
    (1e-300, 1e-300),
    (1e-20, 1e-20),
    (1e-5, 9.999900001499974e-06),
    (0.5, 0.35173371124919584),
    (1.0, 0.567_143_290_409_783_8), // 0.56714329040978387...
    (2.7, 0.996_628_734_265_477_5),
    (core::f64::consts::E, 1.0),
    // The second rational guess, (e, 64], and its upper end.
    (3.0, 1.049_908_894_964_04),
    (10.0, 1.7455280027406994),
    (20.0, 2.205_003_278_024_06),
    (50.0, 2.860_890_177_982_211),
    (64.0, 3.045_287_702_937_726),
    (64.5, 3.051_147_480_742_383),
    (1e5, 9.284571428622108),
    (1e100, 224.8431064451185),
    (1e300, 684.2472086297608),
];

fn ulps(got: f64, want: f64) -> f64 {
    (got - want).abs() / (want.abs() * f64::EPSILON)
}

#[test]
fn wright_omega_matches_references() {
    let mut worst = 0.0f64;
    for (c, want) in OMEGA_REFERENCE {
        let got = wright_omega(c);
        let e = ulps(got, want);
        worst = worst.max(e);
        assert!(
            e <= OMEGA_ULPS,
            "omega({c}) = {got:e}, want {want:e} ({e} ulp)"
        );
    }
    for (x, want) in W0_REFERENCE {
        let got = lambert_w0(x);
        let e = ulps(got, want);
        worst = worst.max(e);
        assert!(
            e <= OMEGA_ULPS,
            "W0({x}) = {got:e}, want {want:e} ({e} ulp)"
        );
    }
    println!("worst omega / W0 vs reference {worst} ulp");
}

/// W₀ takes three routes (a rational guess on [0, e], another on (e, 64], ω(ln x) above):
/// on a dense grid across both seams it must agree with ω(ln x), which takes the others,
/// and stay monotone.
#[test]
fn lambert_w0_routes_agree_across_their_seams() {
    let mut worst = 0.0f64;
    let mut prev = 0.0;
    for i in 0..=40_000 {
        let x = libm::exp(-5.0 + 10.0 * f64::from(i) / 40_000.0); // [e^−5, e^5], 148 > 64
        let w = lambert_w0(x);
        let via_omega = wright_omega(libm::log(x));
        // ω(ln x) carries the rounding of ln x, |ln x|·2⁻⁵³ absolute, over 1 + ω.
        let allowed = 2.0 * OMEGA_ULPS + libm::log(x).abs() / (1.0 + w);
        let e = ulps(w, via_omega);
        worst = worst.max(e);
        assert!(
            e <= allowed,
            "W0({x}) = {w:e}, omega(ln x) = {via_omega:e} ({e} ulp)"
        );
        assert!(w >= prev, "W0 not monotone at {x}");
        prev = w;
    }
    println!("worst W0 vs omega(ln x) {worst} ulp");
}

#[test]
fn wright_omega_residual_is_small_over_wide_range() {
    let mut worst = 0.0f64;
    let mut check = |c: f64| {
        let x = wright_omega(c);
        assert!(x > 0.0 && x.is_finite(), "omega({c}) = {x}");
        let residual = (x + libm::log(x) - c).abs() / c.abs().max(1.0);
        worst = worst.max(residual);
        assert!(
            residual < OMEGA_RESIDUAL,
            "omega({c}) = {x:e}: residual {residual:e}"
        );
        // Monotone: ω is increasing.
        x
    };
    let mut prev = 0.0;
    for i in 0..=20_000 {
        let c = -700.0 + 701.0 * f64::from(i) / 20_000.0; // [−700, 1]
        let x = check(c);
        assert!(x >= prev, "not monotone at {c}");
        prev = x;
    }
    for i in 0..=10_000 {
        let c = libm::exp(23.03 * f64::from(i) / 10_000.0); // [1, 1e10]
        let x = check(c);
        assert!(x >= prev, "not monotone at {c}");
        prev = x;
    }
    println!("worst omega residual {worst:e}");
}

#[test]
fn wright_omega_edges() {
    assert!(wright_omega(f64::NAN).is_nan());
    assert_eq!(wright_omega(f64::INFINITY), f64::INFINITY);
    assert_eq!(wright_omega(f64::NEG_INFINITY), 0.0);
    assert_eq!(wright_omega(-800.0), 0.0); // e^−800 underflows
    assert!(wright_omega(-740.0) > 0.0); // subnormal
    assert_eq!(wright_omega(f64::MAX), f64::MAX); // ω(c) = c − ln c rounds to c
    assert_eq!(lambert_w0(0.0), 0.0);
    assert_eq!(lambert_w0(f64::INFINITY), f64::INFINITY);
    assert!(lambert_w0(-1.0).is_nan());
    assert!(lambert_w0(f64::NAN).is_nan());
    assert!(ulps(lambert_w0(f64::MAX), 703.227_033_104_770_5) < OMEGA_ULPS);
}

// ---------------------------------------------------------------------------------------
// method §6: the corrected dipole reduces to R_d.

#[test]
fn corrected_dipole_at_mfp_weighted_by_albedo_is_rd() {
    let mut worst = 0.0f64;
    for (_, _, _, m) in media() {
        let d = Dipole::new(&m);
        let corrected = d.corrected(m.transport_mfp());
        assert_eq!(corrected, *d.pair());
        for i in 0..200 {
            let r = m.transport_mfp() * 0.05 * i as f32;
            let a = d.reduced_albedo() * corrected.eval(f64::from(r));
            let b = f64::from(d.rd(r));
            let e = rel(a, b);
            worst = worst.max(e);
            assert!(e < CORRECTED_IS_RD, "r {r}: {a} vs {b}");
        }
    }
    println!("worst alpha'·R_da(l') vs R_d {worst:e}");
}

// ---------------------------------------------------------------------------------------
// Edges: every public function is total.

fn assert_finite_pair(name: &str, pair: &DipolePair) {
    let radii = [
        0.0,
        1e-30,
        1e-3,
        1.0,
        1e3,
        1e30,
        f64::MAX,
        f64::INFINITY,
        f64::NAN,
        -1.0,
    ];
    for r in radii {
        for v in [
            pair.eval(r),
            pair.cdf(r),
            pair.ccdf(r),
            pair.area_pdf(r),
            pair.radius_pdf(r),
        ] {
            assert!(v.is_finite() && v >= 0.0, "{name}: r {r}: {v}");
        }
        for r2 in radii {
            assert!(pair.ring(r, r2).is_finite(), "{name}: ring({r}, {r2})");
        }
    }
    assert!(pair.total().is_finite());
    let xis = [
        0.0,
        1e-7,
        0.5,
        1.0 - 1.0 / 16_777_216.0,
        1.0,
        2.0,
        -1.0,
        f32::NAN,
    ];
    for xt in xis {
        for xr in xis {
            let s = pair.sample_radius(xt, xr);
            assert!(
                s.radius.is_finite() && s.pdf.is_finite() && s.area_pdf.is_finite(),
                "{name}: xi ({xt}, {xr}): {s:?}"
            );
            assert!(s.radius >= 0.0 && s.pdf >= 0.0 && s.area_pdf >= 0.0);
        }
    }
    assert_eq!(pair.sample_radius(0.5, 0.0).radius, 0.0);
}

#[test]
fn edge_media_are_finite() {
    let cases = [
        ("sigma_a = 0", Medium::new(0.0, 1.0, 0.0, 1.3).unwrap()),
        ("alpha' tiny", Medium::new(1.0, 1e-7, 0.0, 1.3).unwrap()),
        ("alpha' = 0", Medium::new(1.0, 0.0, 0.9, 1.0).unwrap()),
        ("sigma_t = 1e6", Medium::new(1e4, 1e6, 0.5, 1.3).unwrap()),
        ("sigma_t = 1e30", Medium::new(1e28, 1e30, 0.9, 1.5).unwrap()),
        (
            "sigma_t = 1e-30",
            Medium::new(1e-32, 1e-30, 0.0, 1.0).unwrap(),
        ),
        ("g = 0.999", Medium::new(1e-3, 1.0, 0.999, 2.0).unwrap()),
    ];
    for (name, m) in cases {
        let d = Dipole::new(&m);
        assert_finite_pair(name, d.pair());
        assert_finite_pair(name, &d.corrected(0.0));
        assert_finite_pair(name, &d.corrected(f32::NAN));
        assert_finite_pair(name, &d.corrected(f32::INFINITY));
        for r in [0.0f32, 1e-30, 1.0, f32::MAX, f32::INFINITY, f32::NAN, -1.0] {
            assert!(d.rd(r).is_finite() && d.rd(r) >= 0.0, "{name}: rd({r})");
            assert!(d.rd_ring(0.0, r).is_finite(), "{name}: rd_ring(0, {r})");
        }
        assert!(d.rd_total().is_finite() && d.rd_total() >= 0.0);
        assert!(
            rel(d.rd_total(), d.reduced_albedo() * d.pair().total()) < TOTAL_FORMS,
            "{name}"
        );
    }
    // σa = 0: σtr = 0, everything returns: the unit pair's total is 1 and R_d's is α' = 1.
    let d = Dipole::new(&Medium::new(0.0, 1.0, 0.0, 1.3).unwrap());
    assert_eq!(d.pair().sigma_tr(), 0.0);
    assert_eq!(d.pair().total(), 1.0);
    assert_eq!(d.rd_total(), 1.0);
    assert_eq!(d.pair().p_real(), 0.5);
    // σs = 0: α' = 0, R_d ≡ 0.
    let d = Dipole::new(&Medium::new(1.0, 0.0, 0.0, 1.0).unwrap());
    assert_eq!(d.rd(0.0), 0.0);
    assert_eq!(d.rd_total(), 0.0);
}

#[test]
fn single_source_edges() {
    // z = 0: a point mass of 1/2 at r = 0 (no density, but mass in ring, total, CDF).
    assert_eq!(source_term(1.0, 0.0, 0.0), 0.0);
    assert_eq!(source_term(1.0, 0.0, 1.0), 0.0);
    assert_eq!(source_ring(1.0, 0.0, 0.0, 1.0), 0.5);
    assert_eq!(source_ring(1.0, 0.0, 0.5, 1.0), 0.0);
    assert_eq!(source_total(1.0, 0.0), 0.5);
    assert_eq!(source_cdf(1.0, 0.0, 0.0), 0.0);
    assert_eq!(source_cdf(1.0, 0.0, 1e-300), 1.0);
    assert_eq!(source_ccdf(1.0, 0.0, 0.0), 1.0);
    assert_eq!(sample_source_radius(1.0, 0.0, 0.5), 0.0);
    // r = 0 is finite: (1/4π)(1 + σtr z) e^(−σtr z) / z².
    let g0 = source_term(2.0, 0.5, 0.0);
    let want = (1.0 + 1.0) * libm::exp(-1.0) / 0.25 / (4.0 * core::f64::consts::PI);
    assert!(rel(g0, want) < 1e-15);
    // Garbage: NaN → 0, negatives → |x|, u outside (0, 1].
    assert_eq!(source_term(1.0, 1.0, f64::NAN), source_term(1.0, 1.0, 0.0));
    assert_eq!(source_term(1.0, 1.0, -2.0), source_term(1.0, 1.0, 2.0));
    assert_eq!(source_term(f64::NAN, 1.0, 1.0), source_term(0.0, 1.0, 1.0));
    assert_eq!(sample_source_radius(1.0, 1.0, f64::NAN), 0.0);
    assert_eq!(sample_source_radius(1.0, 1.0, 2.0), 0.0);
    for u in [0.0, -1.0, f64::NEG_INFINITY, 1e-320] {
        let r = sample_source_radius(1.0, 1.0, u);
        assert!(r.is_finite() && r > 0.0, "u {u}: {r}");
    }
    // Huge σtr·z: nothing overflows; the pdf is still normalised.
    for (s, z) in [
        (1e300, 1e300),
        (1e300, 1e-300),
        (f64::INFINITY, 1.0),
        (1.0, f64::INFINITY),
    ] {
        for r in [0.0, 1.0, 1e300, f64::INFINITY] {
            for v in [
                source_term(s, z, r),
                source_cdf(s, z, r),
                source_ccdf(s, z, r),
                source_radius_pdf(s, z, r),
                source_ring(s, z, 0.0, r),
            ] {
                assert!(v.is_finite() && v >= 0.0, "s {s} z {z} r {r}: {v}");
            }
        }
        for u in [1.0, 0.5, 1e-300, 0.0] {
            let r = sample_source_radius(s, z, u);
            assert!(r.is_finite() && r >= 0.0, "s {s} z {z} u {u}: {r}");
        }
    }
}

#[test]
fn random_bit_patterns_give_finite_results() {
    // What the fuzzer does: arbitrary f64 / f32 bit patterns (NaN, ±∞, subnormals, huge)
    // for every argument. Everything must be finite (and ≥ 0 except oriented rings).
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(0xf022);
    let any = |rng: &mut Xoshiro256PlusPlus| {
        // Half raw bits, half "reasonable" magnitudes with random sign, to hit both.
        if rng.next_u32() & 1 == 0 {
            f64::from_bits(rng.next_u64())
        } else {
            let e = f64::from(rng.next_u32() % 1400) - 700.0;
            let sign = if rng.next_u32() & 1 == 0 { 1.0 } else { -1.0 };
            sign * libm::exp(e * 0.5) * (1.0 + f64::from(unit_f32(rng)))
        }
    };
    for _ in 0..100_000 {
        let (s, z, r, r2, u) = (
            any(&mut rng),
            any(&mut rng),
            any(&mut rng),
            any(&mut rng),
            any(&mut rng),
        );
        for v in [
            source_term(s, z, r),
            source_total(s, z),
            source_cdf(s, z, r),
            source_ccdf(s, z, r),
            source_radius_pdf(s, z, r),
            sample_source_radius(s, z, u),
        ] {
            assert!(
                v.is_finite() && v >= 0.0,
                "s {s:e} z {z:e} r {r:e} u {u:e}: {v}"
            );
        }
        assert!(
            source_ring(s, z, r, r2).is_finite(),
            "ring s {s:e} z {z:e} {r:e} {r2:e}"
        );
        let pair = DipolePair::new(s, z, r2);
        assert!(pair.p_real().is_finite() && pair.p_virtual().is_finite());
        for v in [
            pair.eval(r),
            pair.cdf(r),
            pair.ccdf(r),
            pair.area_pdf(r),
            pair.radius_pdf(r),
        ] {
            assert!(v.is_finite() && v >= 0.0, "pair {pair:?} r {r:e}: {v}");
        }
        let sample = pair.sample_radius(u as f32, r as f32);
        assert!(
            sample.radius.is_finite() && sample.pdf.is_finite() && sample.area_pdf.is_finite(),
            "pair {pair:?} xi ({}, {}): {sample:?}",
            u as f32,
            r as f32
        );
        assert!(wright_omega(s).is_finite() || s.is_nan() || s == f64::INFINITY);
    }
}

// ---------------------------------------------------------------------------------------
// Value stability (method §8): a change to these bits is a value-breaking change.

#[test]
fn dipole_value_stability() {
    // A pair built from literals, so that the bits depend on this module and libm only
    // (not on the medium's F_dr fit): σtr = 0.25, z_r = 1, z_v = 1 + 4AD with A = 2.5.
    let pair = DipolePair::new(0.25, 1.0, 1.0 + 4.0 * 2.5 / 3.0);
    let s = pair.sample_radius(0.25, 0.5);
    let t = pair.sample_radius(0.99, 0.999);
    let got = [
        pair.eval(0.5).to_bits(),
        pair.ring(0.5, 0.75).to_bits(),
        u64::from(s.radius.to_bits()),
        u64::from(s.pdf.to_bits()),
        u64::from(t.radius.to_bits()),
        u64::from(t.area_pdf.to_bits()),
        wright_omega(3.0).to_bits(),
    ];
    println!("value stability bits: {got:#018x?}");
    assert_eq!(got, VALUE_BITS);
}

/// Recorded on x86_64 with libm 0.2.16; ω(3) is the correctly rounded 0x1.1a9dc7698f4a2p+1
/// (mpmath).
const VALUE_BITS: [u64; 7] = [
    0x3fad_b36a_03d1_3f96, // pair.eval(0.5)
    0x3fa8_c01a_e27b_f9d8, // pair.ring(0.5, 0.75)
    0x3fad_9dab,           // sample (0.25, 0.5): radius
    0x3e8c_e21e,           // sample (0.25, 0.5): pdf
    0x41c4_a6fe,           // sample (0.99, 0.999): radius
    0x353d_8f07,           // sample (0.99, 0.999): area_pdf
    0x4001_a9dc_7698_f4a2, // ω(3)
];

// ---------------------------------------------------------------------------------------
// The shortcuts of the per-source path: they must give what the general
// constructors and samplers give.

#[test]
fn sample_radius_only_is_sample_radius_without_densities() {
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(41);
    let mut pairs: Vec<DipolePair> = media()
        .flat_map(|(_, _, _, m)| {
            let d = Dipole::new(&m);
            [*d.pair(), d.corrected(0.1), d.corrected(7.0)]
        })
        .collect();
    // A point-mass real term, σtr = 0, and a virtual source above the real one.
    pairs.extend([
        DipolePair::new(0.3, 0.0, 1.0),
        DipolePair::new(0.0, 1.0, 2.0),
        DipolePair::new(2.0, 3.0, 1.0),
    ]);
    for pair in &pairs {
        for _ in 0..2_000 {
            let (xt, xr) = (unit_f32(&mut rng), unit_f32(&mut rng));
            let full = pair.sample_radius(xt, xr);
            let only = pair.sample_radius_only(xt, xr);
            assert_eq!(
                only.to_bits(),
                full.radius.to_bits(),
                "{pair:?} ({xt}, {xr})"
            );
        }
    }
}

#[test]
fn corrected_pairs_split_like_the_general_constructor() {
    // Dipole::corrected reuses R_d's term split (gap σtr·4AD) instead of computing the gap
    // of each pair: the probabilities and totals must agree with DipolePair::new's, whose gap
    // σtr·((z + 4AD) − z) differs only by the rounding of the sum.
    let mut worst = 0.0f64;
    for (_, _, _, m) in media() {
        let d = Dipole::new(&m);
        for z in [1e-6f32, 0.01, 0.5, 1.0, 3.0, 40.0, 1e4] {
            let fast = d.corrected(z);
            let zr = f64::from(z);
            let general = DipolePair::new(fast.sigma_tr(), zr, zr + d.four_a_d());
            assert_eq!((fast.z_r(), fast.z_v()), (general.z_r(), general.z_v()));
            let e = rel(fast.p_real(), general.p_real())
                .max(rel(fast.p_virtual(), general.p_virtual()))
                .max(rel(fast.total(), general.total()));
            worst = worst.max(e);
            // The gap differs by the rounding of z + 4AD: up to ulp(z + 4AD) / 4AD, 3e−13 here.
            assert!(e < 1e-12, "z {z}: {fast:?} vs {general:?} ({e:e})");
        }
    }
    println!("worst corrected split vs DipolePair::new {worst:e}");
}

#[test]
fn term_split_keeps_small_probabilities_and_totals_exact() {
    // P(virtual) = q/(1 + q) with q = e^(−σtr (z_v − z_r)) and the total
    // e^(−σtr z_r)(1 + q)/2, against the same closed forms in 50-digit arithmetic (mpmath):
    // σtr = 2, z_r = 1, z_v = 1 + gap/2.
    for (gap, p_virtual, total) in [
        // (σtr (z_v − z_r), 1/(1 + e^gap), (e^−2 + e^(−2 − gap))/2)
        (1.0, 0.268_941_421_369_995_1, 0.092_561_175_802_238_32),
        (40.0, 4.248_354_255_291_589e-18, 0.067_667_641_618_306_35),
        (700.0, 9.859_676_543_759_769e-305, 0.067_667_641_618_306_35),
    ] {
        let pair = DipolePair::new(2.0, 1.0, 1.0 + gap / 2.0);
        assert!(rel(pair.p_virtual(), p_virtual) < 4e-16, "{gap}: {pair:?}");
        assert!(rel(pair.p_real() + pair.p_virtual(), 1.0) < 3e-16);
        assert!(rel(pair.total(), total) < 4e-16, "{gap}: {}", pair.total());
    }
}
