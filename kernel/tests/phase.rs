//! Henyey-Greenstein phase function and orthonormal frames (method §2): normalisation,
//! exactness of the product-form sampler against 50-digit references, moments, round
//! trips, unit directions, totality on garbage input, and value stability.
//!
//! Error budgets (all in f32 units; u = 2⁻²⁴ ≈ 5.96e-8, the unit roundoff):
//! - quantile: |Δcos θ| ≤ 1e-6 and relative error of sin²θ ≤ 1e-6 (method §2's targets);
//!   the distances a = 1 − cos θ and b = 1 + cos θ carry ≤ 1e-6 relative as well, since
//!   cos θ and sin²θ are built from them.
//! - pdf at the sampled quantile: 2e-6 relative (evaluation ~4u, plus 1.5× the relative
//!   error of the distance to the peak).
//! - inverse CDF: 1e-6 relative (products and one square root of positive terms).
//! - unit directions: |‖ω'‖ − 1| ≤ 1e-6 (method §2); frames orthonormal within 1e-6.

use rand_core::{Rng, SeedableRng};
use rand_xoshiro::Xoshiro256PlusPlus;
use sss_kernel::frame::{spherical_around, unit_or_z, Frame, UNIT_NORM2_TOLERANCE};
use sss_kernel::phase::{
    hg_eval, hg_eval_from_ends, hg_eval_one_minus_cos, hg_pdf, invert_hg_cos, invert_hg_from_ends,
    isotropic_with_azimuth, sample_azimuth, sample_azimuth_bits, sample_hg, sample_hg_cos,
    sample_isotropic, scatter_hg, scatter_hg_with_azimuth, HgScatter, G_LIMIT, XI_MAX,
};
use sss_kernel::Vec3;

/// The reference table written by `spec-tests/reference/hg_reference.py`.
const HG_QUANTILES: &str = include_str!("../../spec-tests/reference/hg_quantiles.csv");

/// method §2: |sampled quantile − exact quantile| ≤ 1e-6 in f32.
const QUANTILE_COS_TOL: f64 = 1e-6;
/// Relative error of sin²θ and of the distances a, b (method §2 measured 7e-7 for sin²θ).
const QUANTILE_REL_TOL: f64 = 1e-6;
/// Relative error of the pdf at the sampled quantile against the pdf at the exact one.
const PDF_REL_TOL: f64 = 2e-6;
/// Relative error of the inverse CDF.
const INVERSE_REL_TOL: f64 = 1e-6;
/// method §2: |‖ω'‖ − 1| ≤ 1e-6; also the orthonormality budget of a frame.
const UNIT_TOL: f64 = 1e-6;
/// Normalisation by quadrature: the f32 evaluation (~4u relative at each node) dominates
/// the Simpson error on octave panels; measured max |2π∫p − 1| ≈ 7e-8.
const NORMALISATION_TOL: f64 = 1e-5;

/// f32 unit roundoff 2⁻²⁴.
const U: f64 = 1.0 / 16_777_216.0;

/// method §8's unit float: the top 24 bits of a u32, times 2⁻²⁴. Never 1.0.
fn unit_f32(rng: &mut Xoshiro256PlusPlus) -> f32 {
    (rng.next_u32() >> 8) as f32 * (1.0 / 16_777_216.0)
}

/// A uniformly distributed unit vector, normalised in f64 and rounded to f32 (so its norm
/// is 1 within about 1e-7).
fn random_unit(rng: &mut Xoshiro256PlusPlus) -> Vec3 {
    let z = 2.0 * f64::from(unit_f32(rng)) - 1.0;
    let phi = std::f64::consts::TAU * f64::from(unit_f32(rng));
    let r = libm::sqrt((1.0 - z * z).max(0.0));
    let v = [r * libm::cos(phi), r * libm::sin(phi), z];
    let n = libm::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
    Vec3::new((v[0] / n) as f32, (v[1] / n) as f32, (v[2] / n) as f32)
}

fn to_f64(v: Vec3) -> [f64; 3] {
    [f64::from(v.x), f64::from(v.y), f64::from(v.z)]
}

fn dot64(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

fn norm64(a: Vec3) -> f64 {
    let a = to_f64(a);
    libm::sqrt(dot64(a, a))
}

fn cross64(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

/// (1 − cos, 1 + cos) of the angle between two f32 vectors, exactly enough: f64,
/// normalised, from the chords ½|â − b̂|² and ½|â + b̂|² (each accurate near its own end).
fn ends64(a: Vec3, b: Vec3) -> (f64, f64) {
    let (a, b) = (to_f64(a), to_f64(b));
    let (na, nb) = (libm::sqrt(dot64(a, a)), libm::sqrt(dot64(b, b)));
    let m = [
        a[0] / na - b[0] / nb,
        a[1] / na - b[1] / nb,
        a[2] / na - b[2] / nb,
    ];
    let p = [
        a[0] / na + b[0] / nb,
        a[1] / na + b[1] / nb,
        a[2] / na + b[2] / nb,
    ];
    (0.5 * dot64(m, m), 0.5 * dot64(p, p))
}

/// 1 − cos of the angle between two f32 vectors.
fn one_minus_cos64(a: Vec3, b: Vec3) -> f64 {
    ends64(a, b).0
}

fn rel_err(x: f64, reference: f64) -> f64 {
    if x == reference {
        0.0
    } else {
        (x - reference).abs() / reference.abs()
    }
}

/// The g values of the random tests: both signs, tiny, moderate, and the two peaks.
const G_SET: [f32; 15] = [
    -G_LIMIT, -0.999_999, -0.99, -0.9, -0.5, -1e-3, -1e-7, 0.0, 1e-7, 1e-3, 0.3, 0.9, 0.99,
    0.999_999, G_LIMIT,
];

// ---------------------------------------------------------------------------------------
// Normalisation
// ---------------------------------------------------------------------------------------

/// 2π ∫₀² f(d) dd by composite Simpson on octave panels [2⁻ᵏ⁻¹·2, 2⁻ᵏ·2] down to 1e-20
/// (32 subintervals each), which resolves a peak of any width at d = 0.
fn integrate_over_distance(f: impl Fn(f64) -> f64) -> f64 {
    const SUB: usize = 32;
    let mut hi = 2.0_f64;
    let mut total = 0.0;
    while hi > 1e-20 {
        let lo = 0.5 * hi;
        let h = (hi - lo) / SUB as f64;
        let mut s = f(lo) + f(hi);
        for k in 1..SUB {
            let w = if k % 2 == 1 { 4.0 } else { 2.0 };
            s += w * f(lo + h * k as f64);
        }
        total += s * h / 3.0;
        hi = lo;
    }
    // [0, 1e-20]: the integrand is bounded by its peak value (< 5e13).
    total += f(0.0) * hi;
    std::f64::consts::TAU * total
}

#[test]
fn hg_is_normalised_by_quadrature() {
    let mut worst = 0.0_f64;
    for &g in &[
        0.0, 0.3, 0.9, 0.99, 0.999, 0.999_999, G_LIMIT, -0.3, -0.9, -0.99, -0.999_999, -G_LIMIT,
    ] {
        // d is the distance to the peak: 1 − cos θ for g ≥ 0, 1 + cos θ for g < 0.
        let from_ends = integrate_over_distance(|d| {
            let (near, far) = (d as f32, (2.0 - d) as f32);
            let p = if g >= 0.0 {
                hg_eval_from_ends(g, near, far)
            } else {
                hg_eval_from_ends(g, far, near)
            };
            f64::from(p)
        });
        assert!(
            (from_ends - 1.0).abs() <= NORMALISATION_TOL,
            "g = {g}: 2π∫p = {from_ends} (hg_eval_from_ends)"
        );
        worst = worst.max((from_ends - 1.0).abs());
        if g >= 0.0 {
            let from_a = integrate_over_distance(|d| f64::from(hg_eval_one_minus_cos(g, d as f32)));
            assert!(
                (from_a - 1.0).abs() <= NORMALISATION_TOL,
                "g = {g}: 2π∫p = {from_a} (hg_eval_one_minus_cos)"
            );
            worst = worst.max((from_a - 1.0).abs());
        }
        // hg_eval in cos θ: only where an f32 cos θ resolves the peak.
        if g.abs() <= 0.99 {
            let from_cos = integrate_over_distance(|d| {
                let c = if g >= 0.0 { 1.0 - d } else { d - 1.0 };
                f64::from(hg_eval(g, c as f32))
            });
            assert!(
                (from_cos - 1.0).abs() <= NORMALISATION_TOL,
                "g = {g}: 2π∫p = {from_cos} (hg_eval)"
            );
            worst = worst.max((from_cos - 1.0).abs());
        }
    }
    eprintln!("normalisation: max |2π∫p − 1| = {worst:.3e}");
}

// ---------------------------------------------------------------------------------------
// Quantiles against the mpmath references
// ---------------------------------------------------------------------------------------

struct Reference {
    g: f32,
    xi: f32,
    cos: f64,
    one_minus_cos: f64,
    one_plus_cos: f64,
    sin2: f64,
    pdf: f64,
    cos_f32: f32,
    xi_at_cos_f32: f64,
}

fn references() -> Vec<Reference> {
    let mut lines = HG_QUANTILES.lines().filter(|l| !l.starts_with('#'));
    let header = lines.next().expect("header");
    assert_eq!(
        header,
        "g_bits_hex,xi_bits_hex,g,xi,cos_ref,one_minus_cos_ref,one_plus_cos_ref,sin2_ref,\
         pdf_ref,cos_f32_bits_hex,xi_at_cos_f32"
    );
    let bits = |s: &str| f32::from_bits(u32::from_str_radix(s, 16).expect("hex bits"));
    let num = |s: &str| s.parse::<f64>().expect("number");
    let rows: Vec<Reference> = lines
        .map(|line| {
            let c: Vec<&str> = line.split(',').collect();
            assert_eq!(c.len(), 11, "{line}");
            let r = Reference {
                g: bits(c[0]),
                xi: bits(c[1]),
                cos: num(c[4]),
                one_minus_cos: num(c[5]),
                one_plus_cos: num(c[6]),
                sin2: num(c[7]),
                pdf: num(c[8]),
                cos_f32: bits(c[9]),
                xi_at_cos_f32: num(c[10]),
            };
            // The decimal columns are the same numbers as the bit columns.
            assert_eq!(num(c[2]), f64::from(r.g), "{line}");
            assert_eq!(num(c[3]), f64::from(r.xi), "{line}");
            r
        })
        .collect();
    assert!(rows.len() >= 600, "table too short: {}", rows.len());
    rows
}

#[test]
fn hg_quantiles_match_mpmath_references() {
    let (mut max_cos, mut max_sin2, mut max_a, mut max_b) = (0.0_f64, 0.0_f64, 0.0_f64, 0.0_f64);
    let (mut max_pdf, mut max_inv, mut max_inv_ends) = (0.0_f64, 0.0_f64, 0.0_f64);
    let mut failures = Vec::new();
    for r in references() {
        let s = sample_hg_cos(r.g, r.xi);
        let case = format!("g = {:e} ({:08x}), xi = {:e}", r.g, r.g.to_bits(), r.xi);
        let e_cos = (f64::from(s.cos_theta) - r.cos).abs();
        max_cos = max_cos.max(e_cos);
        if e_cos > QUANTILE_COS_TOL {
            failures.push(format!(
                "{case}: cos {} vs {} ({e_cos:.2e})",
                s.cos_theta, r.cos
            ));
        }
        // sin²θ and b vanish exactly at ξ = 0; the sampler must return exact zeros there.
        for (name, got, want, max) in [
            ("sin2", s.sin2_theta, r.sin2, &mut max_sin2),
            ("1-cos", s.one_minus_cos, r.one_minus_cos, &mut max_a),
            ("1+cos", s.one_plus_cos, r.one_plus_cos, &mut max_b),
        ] {
            if want == 0.0 {
                if got != 0.0 {
                    failures.push(format!("{case}: {name} = {got}, want exactly 0"));
                }
                continue;
            }
            let e = rel_err(f64::from(got), want);
            *max = max.max(e);
            if e > QUANTILE_REL_TOL {
                failures.push(format!("{case}: {name} {got:e} vs {want:e} (rel {e:.2e})"));
            }
        }
        // The pdf of the sample, as sample_hg computes it.
        let pdf = f64::from(hg_eval_from_ends(r.g, s.one_minus_cos, s.one_plus_cos));
        let e_pdf = rel_err(pdf, r.pdf);
        max_pdf = max_pdf.max(e_pdf);
        if e_pdf > PDF_REL_TOL {
            failures.push(format!(
                "{case}: pdf {pdf:e} vs {:e} (rel {e_pdf:.2e})",
                r.pdf
            ));
        }
        // The CDF at an exact f32 cosine.
        let xi_c = f64::from(invert_hg_cos(r.g, r.cos_f32));
        let e_inv = if r.xi_at_cos_f32 == 0.0 {
            xi_c
        } else {
            rel_err(xi_c, r.xi_at_cos_f32)
        };
        max_inv = max_inv.max(e_inv);
        if e_inv > INVERSE_REL_TOL {
            failures.push(format!(
                "{case}: invert_hg_cos({:e}) = {xi_c:e} vs {:e} (rel {e_inv:.2e})",
                r.cos_f32, r.xi_at_cos_f32
            ));
        }
        // The CDF at the sampled distances recovers ξ (exact sampling: ξ → (a, b) → ξ).
        let xi_back = f64::from(invert_hg_from_ends(r.g, s.one_minus_cos, s.one_plus_cos));
        let e_back = if r.xi == 0.0 {
            xi_back
        } else {
            rel_err(xi_back, f64::from(r.xi))
        };
        max_inv_ends = max_inv_ends.max(e_back);
        if e_back > 2.0 * INVERSE_REL_TOL {
            failures.push(format!(
                "{case}: invert_hg_from_ends = {xi_back:e} (rel {e_back:.2e})"
            ));
        }
    }
    eprintln!(
        "quantiles: max |Δcos| = {max_cos:.3e}, max rel sin² = {max_sin2:.3e}, \
         max rel a = {max_a:.3e}, max rel b = {max_b:.3e}, max rel pdf = {max_pdf:.3e}, \
         max rel invert_hg_cos = {max_inv:.3e}, max rel ξ round trip = {max_inv_ends:.3e}"
    );
    assert!(
        failures.is_empty(),
        "{} failures:\n{}",
        failures.len(),
        failures.join("\n")
    );
}

/// The f64 product form (method §2) as a reference: about 1e-15 relative, 10⁸ times finer
/// than the f32 budgets, so it stands in for the 50-digit table on many random inputs.
fn ends_f64(g: f32, xi: f32) -> (f64, f64) {
    let (g, x) = (f64::from(g), f64::from(xi));
    let d = 1.0 - g + 2.0 * g * x;
    let a = 2.0 * (1.0 - x) * (1.0 - g) * (1.0 - g) * (1.0 + g * x) / (d * d);
    let b = 2.0 * x * (1.0 + g) * (1.0 + g) * (1.0 - g + g * x) / (d * d);
    (a, b)
}

#[test]
fn hg_quantiles_match_f64_product_form_on_many_inputs() {
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(0x5eed_0001);
    let (mut max_cos, mut max_sin2, mut max_ab) = (0.0_f64, 0.0_f64, 0.0_f64);
    for k in 0..400_000 {
        // Half the g from G_SET, half uniform in (−1, 1) with a log-spread magnitude.
        let g = if k % 2 == 0 {
            G_SET[(k / 2) % G_SET.len()]
        } else {
            let m = libm::exp2(-24.0 * f64::from(unit_f32(&mut rng)));
            let sign = if rng.next_u32() & 1 == 0 { 1.0 } else { -1.0 };
            (sign * (1.0 - m)) as f32
        };
        let xi = unit_f32(&mut rng);
        let s = sample_hg_cos(g, xi);
        let (a, b) = ends_f64(g, xi);
        let cos = if a <= 1.0 { 1.0 - a } else { b - 1.0 };
        let case = format!("g = {g:e} ({:08x}), xi = {xi:e}", g.to_bits());
        let e_cos = (f64::from(s.cos_theta) - cos).abs();
        assert!(
            e_cos <= QUANTILE_COS_TOL,
            "{case}: cos {} vs {cos} ({e_cos:.2e})",
            s.cos_theta
        );
        max_cos = max_cos.max(e_cos);
        if xi > 0.0 {
            let e_sin2 = rel_err(f64::from(s.sin2_theta), a * b);
            assert!(e_sin2 <= QUANTILE_REL_TOL, "{case}: sin² rel {e_sin2:.2e}");
            max_sin2 = max_sin2.max(e_sin2);
            let e_ab =
                rel_err(f64::from(s.one_minus_cos), a).max(rel_err(f64::from(s.one_plus_cos), b));
            assert!(e_ab <= QUANTILE_REL_TOL, "{case}: a, b rel {e_ab:.2e}");
            max_ab = max_ab.max(e_ab);
        }
    }
    eprintln!(
        "quantiles (f64 reference, 4e5 inputs): max |Δcos| = {max_cos:.3e}, \
         max rel sin² = {max_sin2:.3e}, max rel a, b = {max_ab:.3e}"
    );
}

// ---------------------------------------------------------------------------------------
// Exact special cases
// ---------------------------------------------------------------------------------------

#[test]
fn hg_g_zero_is_exactly_two_xi_minus_one() {
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(0x5eed_0002);
    let mut xis = vec![
        0.0,
        1.0 / 16_777_216.0,
        1e-30,
        1e-6,
        0.25,
        0.5,
        0.5 + 1.0 / 16_777_216.0,
        0.75,
        0.9,
        XI_MAX,
    ];
    xis.extend((0..1000).map(|_| unit_f32(&mut rng)));
    for xi in xis {
        for g in [0.0_f32, -0.0] {
            let s = sample_hg_cos(g, xi);
            let want = 2.0 * xi - 1.0;
            assert_eq!(s.cos_theta, want, "g = {g}, xi = {xi:e}: cos");
            assert_eq!(s.one_plus_cos, 2.0 * xi, "g = {g}, xi = {xi:e}: 1 + cos");
            assert_eq!(
                s.one_minus_cos,
                2.0 * (1.0 - xi),
                "g = {g}, xi = {xi:e}: 1 − cos"
            );
        }
    }
}

#[test]
fn hg_xi_zero_is_exactly_backward() {
    for &g in &G_SET {
        let s = sample_hg_cos(g, 0.0);
        assert_eq!(
            (s.cos_theta, s.one_minus_cos, s.one_plus_cos, s.sin2_theta),
            (-1.0, 2.0, 0.0, 0.0),
            "g = {g}"
        );
        let n = Vec3::new(0.6, 0.0, -0.8);
        let d = sample_hg(g, n, 0.0, 0.37);
        assert_eq!(d.direction, -n, "g = {g}");
        assert_eq!(invert_hg_cos(g, -1.0), 0.0, "g = {g}");
        assert_eq!(invert_hg_cos(g, 1.0), 1.0, "g = {g}");
    }
}

/// cos θ(−g, ξ) = −cos θ(g, 1 − ξ): the g < 0 branch is the g > 0 one mirrored, so a and
/// b swap bit for bit (1 − ξ is exact on the 2⁻²⁴ grid).
#[test]
fn hg_negative_g_mirrors_positive_g() {
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(0x5eed_0003);
    for &g in G_SET.iter().filter(|g| **g > 0.0) {
        for _ in 0..2000 {
            let xi = unit_f32(&mut rng);
            let neg = sample_hg_cos(-g, xi);
            let pos = sample_hg_cos(g, 1.0 - xi);
            assert_eq!(neg.one_minus_cos, pos.one_plus_cos, "g = {g}, xi = {xi}");
            assert_eq!(neg.one_plus_cos, pos.one_minus_cos, "g = {g}, xi = {xi}");
            assert!(
                (neg.cos_theta + pos.cos_theta).abs() <= 2.0 * f32::EPSILON,
                "g = {g}, xi = {xi}: {} vs {}",
                neg.cos_theta,
                pos.cos_theta
            );
        }
    }
}

// ---------------------------------------------------------------------------------------
// Statistics and round trips
// ---------------------------------------------------------------------------------------

#[test]
fn hg_mean_cosine_is_g() {
    const N: usize = 100_000;
    for (seed, &g) in [-0.7_f32, -0.2, 0.0, 0.3, 0.9, 0.99].iter().enumerate() {
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(0x5eed_1000 + seed as u64);
        let (mut sum, mut sum2) = (0.0_f64, 0.0_f64);
        for _ in 0..N {
            let c = f64::from(sample_hg_cos(g, unit_f32(&mut rng)).cos_theta);
            sum += c;
            sum2 += c * c;
        }
        let mean = sum / N as f64;
        let var = (sum2 / N as f64 - mean * mean) * N as f64 / (N as f64 - 1.0);
        let se = libm::sqrt(var / N as f64);
        assert!(
            (mean - f64::from(g)).abs() <= 4.0 * se,
            "g = {g}: mean cos = {mean}, standard error {se:e}"
        );
        // E[cos²θ] of HG is (1 + 2g²)/3 as well: check it with the same standard.
        let m2 = sum2 / N as f64;
        let want = (1.0 + 2.0 * f64::from(g) * f64::from(g)) / 3.0;
        assert!(
            (m2 - want).abs() <= 4.0 * libm::sqrt(1.0 / N as f64),
            "g = {g}: E[cos²] = {m2}, want {want}"
        );
    }
}

#[test]
fn hg_sampling_round_trips_and_pdf_matches_eval() {
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(0x5eed_0004);
    let mut max_ends = 0.0_f64;
    for &g in &G_SET {
        for _ in 0..20_000 {
            let xi = unit_f32(&mut rng);
            let s = sample_hg_cos(g, xi);
            // ξ → (a, b) → ξ, to the inverse's relative accuracy (plus the sampler's).
            let back = f64::from(invert_hg_from_ends(g, s.one_minus_cos, s.one_plus_cos));
            let e = if xi == 0.0 {
                back
            } else {
                rel_err(back, f64::from(xi))
            };
            max_ends = max_ends.max(e);
            assert!(
                e <= 2.0 * INVERSE_REL_TOL,
                "g = {g}, xi = {xi}: {back} ({e:.2e})"
            );
            // ξ → cos θ → ξ: the f32 cos θ costs |dξ/dcos|·|Δcos| = 2π p·|Δcos|.
            let back_cos = f64::from(invert_hg_cos(g, s.cos_theta));
            let slope = std::f64::consts::TAU * f64::from(hg_eval(g, s.cos_theta));
            let tol = 2.0 * INVERSE_REL_TOL * f64::from(xi) + slope * QUANTILE_COS_TOL;
            assert!(
                (back_cos - f64::from(xi)).abs() <= tol,
                "g = {g}, xi = {xi}: invert_hg_cos(sample) = {back_cos} (tol {tol:e})"
            );
            // The sampled direction's pdf is hg_eval of the sampled cosine.
            let d = sample_hg(g, Vec3::Z, xi, 0.5);
            assert_eq!(d.cos_theta, s.cos_theta);
            assert_eq!(
                d.pdf,
                hg_eval_from_ends(g, s.one_minus_cos, s.one_plus_cos),
                "g = {g}, xi = {xi}"
            );
            if g >= 0.0 {
                assert_eq!(d.pdf, hg_eval_one_minus_cos(g, s.one_minus_cos), "g = {g}");
            }
            // Against hg_eval(cos θ): cos θ rounded to f32 moves the pdf by
            // |d ln p/d cos|·|Δcos| = 3|g|/D·|Δcos|, with |Δcos| ≤ 2u near ±1.
            let den =
                1.0 + f64::from(g) * f64::from(g) - 2.0 * f64::from(g) * f64::from(s.cos_theta);
            let tol = PDF_REL_TOL + 3.0 * f64::from(g.abs()) / den * (2.0 * U);
            let e = rel_err(f64::from(d.pdf), f64::from(hg_eval(g, s.cos_theta)));
            assert!(
                e <= tol,
                "g = {g}, xi = {xi}: pdf vs hg_eval rel {e:.2e} (tol {tol:.2e})"
            );
        }
    }
    eprintln!("round trip: max rel |invert(sample(ξ)) − ξ| = {max_ends:.3e}");
}

#[test]
fn hg_cdf_is_monotone_from_zero_to_one() {
    // invert_hg_cos is non-decreasing in cos θ, 0 at −1 and 1 at 1.
    for &g in &G_SET {
        let mut prev = 0.0_f32;
        for k in 0..=4096 {
            let c = -1.0 + 2.0 * (k as f32) / 4096.0;
            let xi = invert_hg_cos(g, c);
            assert!((0.0..=1.0).contains(&xi), "g = {g}, cos = {c}: {xi}");
            assert!(
                xi >= prev,
                "g = {g}, cos = {c}: CDF decreased {prev} → {xi}"
            );
            prev = xi;
        }
        assert_eq!(prev, 1.0, "g = {g}");
    }
}

// ---------------------------------------------------------------------------------------
// Directions and frames
// ---------------------------------------------------------------------------------------

/// Normals that exercise the frame: the axes, ±0 in z, Frisvad's failure at n ≈ −z,
/// and near-axis directions.
fn special_normals() -> Vec<Vec3> {
    let mut v = vec![
        Vec3::Z,
        -Vec3::Z,
        Vec3::X,
        -Vec3::X,
        Vec3::Y,
        -Vec3::Y,
        Vec3::new(1.0, 0.0, -0.0),
        Vec3::new(0.0, 1.0, -0.0),
        Vec3::new(0.6, 0.8, 0.0),
        Vec3::new(-0.6, -0.8, -0.0),
    ];
    for &t in &[1e-3_f32, 1e-4, 1e-5, 1e-7, 1e-20] {
        let z = libm::sqrt(1.0 - 2.0 * f64::from(t) * f64::from(t)) as f32;
        v.push(Vec3::new(t, t, z));
        v.push(Vec3::new(t, -t, -z));
        v.push(Vec3::new(0.0, t, -z));
        v.push(Vec3::new(-t, 0.0, -z));
    }
    v
}

fn assert_orthonormal(f: &Frame, what: &str) {
    let (t, b, n) = (to_f64(f.tangent), to_f64(f.bitangent), to_f64(f.normal));
    for (name, x) in [("|t|", dot64(t, t)), ("|b|", dot64(b, b))] {
        assert!(
            (libm::sqrt(x) - 1.0).abs() <= UNIT_TOL,
            "{what}: {name} = {}",
            libm::sqrt(x)
        );
    }
    for (name, x) in [
        ("t·b", dot64(t, b)),
        ("t·n", dot64(t, n)),
        ("b·n", dot64(b, n)),
    ] {
        assert!(x.abs() <= UNIT_TOL, "{what}: {name} = {x:e}");
    }
    let c = cross64(t, b);
    for k in 0..3 {
        assert!(
            (c[k] - n[k]).abs() <= UNIT_TOL,
            "{what}: t × b = {c:?} ≠ n = {n:?}"
        );
    }
}

#[test]
fn frame_is_orthonormal_and_right_handed() {
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(0x5eed_0005);
    let mut normals = special_normals();
    normals.extend((0..200_000).map(|_| random_unit(&mut rng)));
    for n in normals {
        let f = Frame::from_normal(n);
        assert_eq!(f.normal, n);
        assert_orthonormal(&f, &format!("n = {n:?}"));
        // to_local inverts to_world.
        let v = Vec3::new(0.3, -0.5, 0.8);
        let back = f.to_local(f.to_world(v));
        assert!(
            (back - v).abs().max_element() <= 1e-6,
            "n = {n:?}: {back:?}"
        );
    }
    // The two axes the doc comment names.
    let up = Frame::from_normal(Vec3::Z);
    assert_eq!((up.tangent, up.bitangent), (Vec3::X, Vec3::Y));
    let down = Frame::from_normal(-Vec3::Z);
    assert_eq!((down.tangent, down.bitangent), (Vec3::X, -Vec3::Y));
}

#[test]
fn unit_or_z_is_total() {
    let nan = f32::NAN;
    let inf = f32::INFINITY;
    for v in [
        Vec3::ZERO,
        Vec3::new(-0.0, 0.0, -0.0),
        Vec3::new(nan, 0.0, 1.0),
        Vec3::new(0.0, inf, 0.0),
        Vec3::new(-inf, inf, nan),
    ] {
        assert_eq!(unit_or_z(v), Vec3::Z, "{v:?}");
    }
    for v in [
        Vec3::new(3.0, 4.0, 0.0),
        Vec3::new(1e-40, 0.0, -1e-42),
        Vec3::new(f32::MAX, -f32::MAX, f32::MAX),
        Vec3::new(1e-20, 2e-20, 3e-20),
        Vec3::new(1.0, 1e-3, 0.0),
    ] {
        let u = unit_or_z(v);
        assert!((norm64(u) - 1.0).abs() <= 2.0 * U, "{v:?} → {u:?}");
        // Same direction.
        assert!(one_minus_cos64(u, v) <= 1e-12, "{v:?} → {u:?}");
        assert_orthonormal(&Frame::from_direction_or_z(v), &format!("{v:?}"));
    }
    // Unit inputs pass through bit for bit.
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(0x5eed_0006);
    for _ in 0..10_000 {
        let n = random_unit(&mut rng);
        assert_eq!(unit_or_z(n), n);
    }
    // The tolerance is what it says.
    let inside = Vec3::new(1.0 + 0.4 * UNIT_NORM2_TOLERANCE, 0.0, 0.0);
    assert_eq!(unit_or_z(inside), inside);
    let outside = Vec3::new(1.0 + 2.0 * UNIT_NORM2_TOLERANCE, 0.0, 0.0);
    assert_eq!(unit_or_z(outside), Vec3::X);
}

#[test]
fn sampled_directions_are_unit_and_have_the_sampled_cosine() {
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(0x5eed_0007);
    let (mut max_norm, mut max_cos, mut max_pdf) = (0.0_f64, 0.0_f64, 0.0_f64);
    let mut incoming = special_normals();
    incoming.extend((0..2000).map(|_| random_unit(&mut rng)));
    for n in incoming {
        for &g in &G_SET {
            for _ in 0..8 {
                let (xi1, xi2) = (unit_f32(&mut rng), unit_f32(&mut rng));
                let s = sample_hg(g, n, xi1, xi2);
                let d = s.direction;
                let e_norm = (norm64(d) - 1.0).abs();
                max_norm = max_norm.max(e_norm);
                assert!(
                    e_norm <= UNIT_TOL,
                    "g = {g}, n = {n:?}: |ω'| − 1 = {e_norm:e}"
                );
                // The angle to the incoming direction is the sampled one.
                let e_cos = (dot64(to_f64(d), to_f64(n)) - f64::from(s.cos_theta)).abs();
                max_cos = max_cos.max(e_cos);
                assert!(
                    e_cos <= UNIT_TOL,
                    "g = {g}, n = {n:?}: ω·ω' − cos θ = {e_cos:e}"
                );
                // hg_pdf of the actual f32 vectors, against the exact pdf of their angle.
                let (a, b) = ends64(n, d);
                let g64 = f64::from(g);
                let den = if g >= 0.0 {
                    (1.0 - g64) * (1.0 - g64) + 2.0 * g64 * a
                } else {
                    (1.0 + g64) * (1.0 + g64) + 2.0 * (-g64) * b
                };
                let p = (1.0 - g64 * g64) / (4.0 * std::f64::consts::PI * den * libm::sqrt(den));
                let e_pdf = rel_err(f64::from(hg_pdf(g, n, d)), p);
                // An f32 vector fixes its direction only to about u radians, so the chord
                // carries an absolute error of order (δ − δ')²/2 ≤ 8u² whatever the
                // arithmetic: |Δp/p| ≈ 3|g|·8u²/D on top of the evaluation's PDF_REL_TOL.
                // (A dot product would carry ~u, 10⁷ times more, and fail at g = 0.999999.)
                let tol = PDF_REL_TOL + 3.0 * g64.abs() * 8.0 * U * U / den;
                if g.abs() <= 0.99 {
                    max_pdf = max_pdf.max(e_pdf);
                }
                assert!(
                    e_pdf <= tol,
                    "g = {g}, n = {n:?}, d = {d:?}: hg_pdf rel {e_pdf:.2e} (tol {tol:.2e})"
                );
            }
        }
    }
    eprintln!(
        "directions: max |‖ω'‖ − 1| = {max_norm:.3e}, max |ω·ω' − cos θ| = {max_cos:.3e}, \
         max rel hg_pdf (|g| ≤ 0.99) = {max_pdf:.3e}"
    );
}

/// A random walk feeds each sampled direction back in as the next incoming one: the norm
/// must not drift (unit_or_z renormalises once rounding accumulates past its tolerance).
#[test]
fn chained_sampling_does_not_drift() {
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(0x5eed_0008);
    for &g in &[0.0_f32, 0.9, 0.99, 0.999_999, -0.9] {
        let mut w = Vec3::Z;
        for step in 0..200_000 {
            let s = sample_hg(g, w, unit_f32(&mut rng), unit_f32(&mut rng));
            w = s.direction;
            let e = (norm64(w) - 1.0).abs();
            assert!(e <= UNIT_TOL, "g = {g}, step {step}: |ω| − 1 = {e:e}");
        }
    }
}

// ---------------------------------------------------------------------------------------
// Totality
// ---------------------------------------------------------------------------------------

#[test]
fn hg_is_total_on_garbage() {
    let nan = f32::NAN;
    let inf = f32::INFINITY;
    let gs = [
        nan, inf, -inf, 1.0, -1.0, 2.0, -2.0, 1e30, -1e30, 0.0, -0.0, 1e-45, -1e-45, G_LIMIT,
        -G_LIMIT,
    ];
    let xis = [
        nan, inf, -inf, -1.0, -0.0, 0.0, 1e-45, 1e-38, 0.5, XI_MAX, 1.0, 1.5, 1e30,
    ];
    let dirs = [
        Vec3::Z,
        Vec3::ZERO,
        Vec3::new(nan, 0.0, 0.0),
        Vec3::new(inf, 1.0, 0.0),
        Vec3::new(f32::MAX, f32::MAX, 0.0),
        Vec3::new(1e-44, 0.0, 0.0),
        Vec3::new(3.0, -4.0, 12.0),
    ];
    for &g in &gs {
        for &xi in &xis {
            let s = sample_hg_cos(g, xi);
            for x in [s.cos_theta, s.one_minus_cos, s.one_plus_cos, s.sin2_theta] {
                assert!(x.is_finite(), "g = {g}, xi = {xi}: {s:?}");
            }
            assert!(
                (-1.0..=1.0).contains(&s.cos_theta),
                "g = {g}, xi = {xi}: {s:?}"
            );
            assert!(
                (0.0..=2.0).contains(&s.one_minus_cos),
                "g = {g}, xi = {xi}: {s:?}"
            );
            assert!(
                (0.0..=2.0).contains(&s.one_plus_cos),
                "g = {g}, xi = {xi}: {s:?}"
            );
            let c = xi; // reuse the garbage as a cosine and as distances
            for p in [
                hg_eval(g, c),
                hg_eval_one_minus_cos(g, c),
                hg_eval_from_ends(g, c, xi),
            ] {
                assert!(p.is_finite() && p > 0.0, "g = {g}, x = {c}: pdf {p}");
            }
            for x in [invert_hg_cos(g, c), invert_hg_from_ends(g, c, 2.0 * xi)] {
                assert!((0.0..=1.0).contains(&x), "g = {g}, x = {c}: ξ = {x}");
            }
            for &n in &dirs {
                let d = sample_hg(g, n, xi, xi);
                assert!(
                    (norm64(d.direction) - 1.0).abs() <= UNIT_TOL,
                    "g = {g}, xi = {xi}, n = {n:?}: {d:?}"
                );
                assert!(d.pdf.is_finite() && d.pdf > 0.0, "{d:?}");
                let p = hg_pdf(g, n, d.direction);
                assert!(p.is_finite() && p > 0.0, "g = {g}, n = {n:?}: {p}");
                let p = hg_pdf(g, n, Vec3::new(nan, inf, 0.0));
                assert!(p.is_finite() && p > 0.0, "g = {g}, n = {n:?}: {p}");
            }
        }
    }
    // Documented clamps: g beyond ±1 behaves as ±G_LIMIT, NaN as 0; ξ ≥ 1 as XI_MAX, NaN as 0.
    assert_eq!(sample_hg_cos(2.0, 0.3), sample_hg_cos(G_LIMIT, 0.3));
    assert_eq!(sample_hg_cos(-inf, 0.3), sample_hg_cos(-G_LIMIT, 0.3));
    assert_eq!(sample_hg_cos(nan, 0.3), sample_hg_cos(0.0, 0.3));
    assert_eq!(sample_hg_cos(0.5, 1.0), sample_hg_cos(0.5, XI_MAX));
    assert_eq!(sample_hg_cos(0.5, nan), sample_hg_cos(0.5, 0.0));
    assert_eq!(sample_hg_cos(0.5, -3.0), sample_hg_cos(0.5, 0.0));
    assert_eq!(hg_eval(0.5, nan), hg_eval(0.5, 1.0));
    assert_eq!(hg_eval(0.5, 7.0), hg_eval(0.5, 1.0));
    assert_eq!(
        sample_hg(0.5, Vec3::ZERO, 0.3, 0.6),
        sample_hg(0.5, Vec3::Z, 0.3, 0.6)
    );
}

// ---------------------------------------------------------------------------------------
// Value stability (method §8): a change to these bits is a value-breaking change.
// ---------------------------------------------------------------------------------------

#[test]
fn hg_value_stability() {
    // (g, ξ, cos θ, 1 − cos θ, 1 + cos θ, sin²θ, sample_hg direction, pdf) as f32 bits,
    // for incoming (0.48, −0.6, 0.64) and ξ₂ = 1 − ξ.
    #[allow(clippy::type_complexity)]
    const CASES: [(f32, f32, u32, u32, u32, u32, [u32; 3], u32); 6] = [
        (
            0.9,
            0.3,
            0x3f74e333,
            0x3d31ccd2,
            0x3ffa7199,
            0x3dadf0eb,
            [0x3eaa8a2c, 0xbf4e5c4e, 0x3efa714c],
            0x3f13eea2,
        ),
        (
            0.99,
            0.999,
            0x3f7ffffe,
            0x33d82597,
            0x40000000,
            0x34582597,
            [0x3ef5f529, 0xbf19944a, 0x3f23c908],
            0x44c55bed,
        ),
        (
            -0.5,
            0.25,
            0xbf63d70a,
            0x3ff1eb87,
            0x3de147af,
            0x3e54e3bf,
            [0xbf01dc85, 0x3e366744, 0xbf57da68],
            0x3e8d7896,
        ),
        (
            0.001,
            0.7,
            0x3ecd71de,
            0x3f194711,
            0x3fb35c76,
            0x3f56c81a,
            [0x3dd182d8, 0x3ec765af, 0x3f6a545c],
            0x3da32baf,
        ),
        (
            0.999999,
            0.5,
            0x3f800000,
            0x2bd8bffc,
            0x40000000,
            0x2c58bffc,
            [0x3ef5c25c, 0xbf19999f, 0x3f23d718],
            0x50905d80,
        ),
        (
            -0.999,
            0.1,
            0xbf7ffffe,
            0x40000000,
            0x33fbf6a6,
            0x347bf6a6,
            [0xbef59cf4, 0x3f198f8b, 0xbf23ee8f],
            0x47e28a20,
        ),
    ];
    for (g, xi, cos, a, b, sin2, dir, pdf) in CASES {
        let s = sample_hg_cos(g, xi);
        let bits = [s.cos_theta, s.one_minus_cos, s.one_plus_cos, s.sin2_theta].map(f32::to_bits);
        assert_eq!(bits, [cos, a, b, sin2], "g = {g}, xi = {xi}");
        let d = sample_hg(g, Vec3::new(0.48, -0.6, 0.64), xi, 1.0 - xi);
        let got = [d.direction.x, d.direction.y, d.direction.z].map(f32::to_bits);
        assert_eq!(got, dir, "g = {g}, xi = {xi}: direction");
        assert_eq!(d.pdf.to_bits(), pdf, "g = {g}, xi = {xi}: pdf");
    }
}

// ---------------------------------------------------------------------------------------
// The walks' fast paths: octant azimuth, isotropic sampling at g = 0.
// ---------------------------------------------------------------------------------------

/// Absolute error of sample_azimuth against sin, cos of 2πξ in f64: (π/4)·v rounds by
/// ≤ 3e-8 in angle, sinf is < 1 ulp and √(1 − s²) adds about 1 ulp (measured 1.2e-7 over
/// every third grid ξ); the old φ = 2π·ξ in f32 alone rounded by up to 2.4e-7.
const AZIMUTH_TOL: f64 = 1.5e-7;

#[test]
fn azimuth_matches_sin_and_cos_of_two_pi_xi() {
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(7);
    // Octant boundaries and their neighbours, then random grid values, then off-grid ones.
    let mut xis: Vec<f32> = Vec::new();
    for k in 0..8 {
        let b = k as f32 / 8.0;
        xis.extend([b, b + U as f32, (b - U as f32).max(0.0)]);
    }
    xis.extend((0..200_000).map(|_| unit_f32(&mut rng)));
    xis.extend((0..10_000).map(|_| unit_f32(&mut rng) * 1e-3 + 1e-9));
    xis.push(XI_MAX);
    for xi in xis {
        let (s, c) = sample_azimuth(xi);
        let phi = std::f64::consts::TAU * f64::from(xi);
        let (es, ec) = (libm::sin(phi), libm::cos(phi));
        assert!(
            (f64::from(s) - es).abs() <= AZIMUTH_TOL && (f64::from(c) - ec).abs() <= AZIMUTH_TOL,
            "xi = {xi}: ({s}, {c}) vs ({es}, {ec})"
        );
        let norm2 = f64::from(s) * f64::from(s) + f64::from(c) * f64::from(c);
        assert!(
            (norm2 - 1.0).abs() <= 4.0 * U,
            "xi = {xi}: sin² + cos² = {norm2}"
        );
    }
    assert_eq!(sample_azimuth(0.0), (0.0, 1.0));
    for bad in [f32::NAN, -1.0, 1.0, f32::INFINITY] {
        let (s, c) = sample_azimuth(bad);
        assert!(s.is_finite() && c.is_finite(), "xi = {bad}");
    }
}

/// sample_azimuth_bits(m) is sample_azimuth(m·2⁻²⁴) bit for bit, for every 24-bit m
/// (stride 5 over all 2²⁴, plus every octant edge), and ignores the bits above 24.
#[test]
fn azimuth_bits_is_the_azimuth_of_the_grid_value() {
    let check = |m: u32| {
        let (a, b) = sample_azimuth_bits(m);
        let (c, d) = sample_azimuth(m as f32 * U as f32);
        assert_eq!(
            (a.to_bits(), b.to_bits()),
            (c.to_bits(), d.to_bits()),
            "m = {m}"
        );
        assert_eq!(
            sample_azimuth_bits(m | 0xff00_0000),
            (a, b),
            "m = {m}: high bits"
        );
    };
    (0..1 << 24).step_by(5).for_each(check);
    for k in 0..8_u32 {
        for m in [k << 21, (k << 21) + 1, ((k + 1) << 21) - 1] {
            check(m);
        }
    }
}

/// The isotropic sampler is HG at g = 0 in the identity frame: equal to
/// scatter_hg(0, +z, ξ₁, ξ₂) (up to the sign of a zero), and the `_with_azimuth` forms
/// are bit for bit the plain ones.
#[test]
fn isotropic_is_hg_at_g_zero_around_z() {
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(11);
    for _ in 0..100_000 {
        let (xi1, xi2) = (unit_f32(&mut rng), unit_f32(&mut rng));
        let d = sample_isotropic(xi1, xi2);
        let h = scatter_hg(0.0, Vec3::Z, xi1, xi2);
        assert!(d == h, "xi = ({xi1}, {xi2}): {d} vs {h}");
        let (s, c) = sample_azimuth(xi2);
        let w = isotropic_with_azimuth(xi1, s, c);
        assert_eq!(
            d.to_array().map(f32::to_bits),
            w.to_array().map(f32::to_bits)
        );
        let norm = libm::sqrt(to_f64(d).iter().map(|x| x * x).sum::<f64>());
        assert!((norm - 1.0).abs() <= UNIT_TOL, "|ω'| = {norm}");
        assert_eq!(d.z, 2.0 * xi1 - 1.0, "cos θ = 2ξ₁ − 1 exactly");
        // And the HG path with a precomputed azimuth is scatter_hg bit for bit.
        let g = 2.0 * unit_f32(&mut rng) - 1.0;
        let incoming = random_unit(&mut rng);
        let a = scatter_hg_with_azimuth(g, incoming, xi1, s, c);
        let b = scatter_hg(g, incoming, xi1, xi2);
        assert_eq!(
            a.to_array().map(f32::to_bits),
            b.to_array().map(f32::to_bits)
        );
    }
    assert_eq!(sample_isotropic(0.0, 0.3), Vec3::NEG_Z);
    for bad in [f32::NAN, -1.0, 1.0, f32::INFINITY] {
        assert!(sample_isotropic(bad, bad).is_finite(), "xi = {bad}");
    }
}

/// Moments of the isotropic sampler with a fixed seed: every component has mean 0 and
/// second moment 1/3, within 4 standard errors of 10⁶ samples (Var x = 1/3, Var x² = 4/45).
#[test]
fn isotropic_mean_cosine_vanishes() {
    let n = 1_000_000;
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(2026);
    let (mut sum, mut sum2) = ([0.0_f64; 3], [0.0_f64; 3]);
    for _ in 0..n {
        let d = to_f64(sample_isotropic(unit_f32(&mut rng), unit_f32(&mut rng)));
        for k in 0..3 {
            sum[k] += d[k];
            sum2[k] += d[k] * d[k];
        }
    }
    let n = n as f64;
    for k in 0..3 {
        let mean = sum[k] / n;
        let second = sum2[k] / n;
        assert!(
            mean.abs() < 4.0 * libm::sqrt(1.0 / 3.0 / n),
            "component {k}: mean {mean}"
        );
        assert!(
            (second - 1.0 / 3.0).abs() < 4.0 * libm::sqrt(4.0 / 45.0 / n),
            "component {k}: second moment {second}"
        );
    }
}

/// Uniformity over the sphere: 16 bands of equal cos θ by 16 equal azimuth sectors are
/// 256 cells of equal solid angle; χ² of 2·10⁶ samples with a fixed seed against 255
/// degrees of freedom (mean 255, sd 22.6) must stay below 255 + 5 sd.
#[test]
fn isotropic_is_uniform_chi_square() {
    let (bands, sectors, n) = (16_usize, 16_usize, 2_000_000_usize);
    let mut counts = vec![0_u64; bands * sectors];
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(5);
    for _ in 0..n {
        let d = to_f64(sample_isotropic(unit_f32(&mut rng), unit_f32(&mut rng)));
        let band = (((d[2] + 1.0) / 2.0 * bands as f64) as usize).min(bands - 1);
        let phi = libm::atan2(d[1], d[0]).rem_euclid(std::f64::consts::TAU);
        let sector = ((phi / std::f64::consts::TAU * sectors as f64) as usize).min(sectors - 1);
        counts[band * sectors + sector] += 1;
    }
    let expected = n as f64 / (bands * sectors) as f64;
    let chi2: f64 = counts
        .iter()
        .map(|&c| (c as f64 - expected) * (c as f64 - expected) / expected)
        .sum();
    let dof = (bands * sectors - 1) as f64;
    assert!(
        chi2 < dof + 5.0 * libm::sqrt(2.0 * dof),
        "χ² = {chi2} for {dof} dof"
    );
}

/// HgScatter::scatter_bits is scatter_hg of the pair of unit floats of the same 64-bit
/// output, bit for bit, for g ≠ 0 (both signs, tiny and extreme |g| included), and
/// sample_isotropic of them at g = ±0.0.
#[test]
fn hg_scatter_bits_is_scatter_hg_of_the_unit_pair() {
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(99);
    let gs = [
        0.9_f32, -0.9, 0.5, 1e-7, -1e-7, 1e-3, -0.999, 0.999_999, G_LIMIT, -G_LIMIT, 0.0, -0.0,
    ];
    for g in gs {
        let phase = HgScatter::new(g);
        assert_eq!(phase.is_isotropic(), g == 0.0);
        for _ in 0..20_000 {
            let bits = rng.next_u64();
            let xi1 = ((bits >> 40) as f32) * U as f32;
            let xi2 = (((bits as u32) >> 8) as f32) * U as f32;
            let incoming = random_unit(&mut rng);
            let got = phase.scatter_bits(incoming, bits);
            let want = if g == 0.0 {
                sample_isotropic(xi1, xi2)
            } else {
                scatter_hg(g, incoming, xi1, xi2)
            };
            assert_eq!(
                got.to_array().map(f32::to_bits),
                want.to_array().map(f32::to_bits),
                "g = {g}, bits = {bits:#x}"
            );
        }
    }
    // Edge bits: ξ₁ = 0 and the largest ξ₁, for both signs of g.
    for g in [0.7_f32, -0.7] {
        let phase = HgScatter::new(g);
        for bits in [0_u64, u64::MAX, 0xffff_ff00_0000_0000, 0xff] {
            let v = phase.scatter_bits(Vec3::new(0.0, 0.6, 0.8), bits);
            assert!(v.is_finite(), "g = {g}, bits = {bits:#x}");
        }
    }
    assert_eq!(HgScatter::new(f32::NAN).g(), 0.0);
    assert_eq!(HgScatter::new(2.0).g(), G_LIMIT);
}

/// The factored rotation against the Duff frame it factors, in f64: for random unit n and
/// angles, |spherical_around − frame.to_world| ≤ 4e-7 per component (each form rounds a
/// handful of bounded terms, ≤ 2 ulps of 1 each; measured 1.9e-7), and the result is unit
/// within 1e-6.
#[test]
fn spherical_around_matches_the_frame() {
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(314);
    let mut worst = 0.0_f64;
    let mut normals: Vec<Vec3> = (0..200_000).map(|_| random_unit(&mut rng)).collect();
    normals.extend([
        Vec3::Z,
        Vec3::NEG_Z,
        Vec3::X,
        Vec3::Y,
        Vec3::new(0.0, 0.6, -0.8),
    ]);
    for n in normals {
        let cos_theta = 2.0 * unit_f32(&mut rng) - 1.0;
        let sin_theta = libm::sqrtf((1.0 - cos_theta) * (1.0 + cos_theta));
        let (sin_phi, cos_phi) = sample_azimuth(unit_f32(&mut rng));
        let got = to_f64(spherical_around(n, cos_theta, sin_theta, sin_phi, cos_phi));
        // The frame's product in f64 from the f32 frame vectors.
        let f = Frame::from_normal(n);
        let (t, b, nn) = (to_f64(f.tangent), to_f64(f.bitangent), to_f64(f.normal));
        let (p, q) = (
            f64::from(sin_theta) * f64::from(cos_phi),
            f64::from(sin_theta) * f64::from(sin_phi),
        );
        for k in 0..3 {
            let want = p * t[k] + q * b[k] + f64::from(cos_theta) * nn[k];
            worst = worst.max((got[k] - want).abs());
        }
        let norm = libm::sqrt(got.iter().map(|x| x * x).sum::<f64>());
        assert!((norm - 1.0).abs() <= UNIT_TOL, "n = {n}: |ω'| = {norm}");
    }
    assert!(worst <= 4e-7, "largest component difference {worst:e}");
    let v = spherical_around(Vec3::NEG_Z, 0.6, 0.8, 1.0, 0.0);
    assert_eq!(v, Vec3::new(0.0, -0.8, -0.6));
}
