//! The dipole diffusion profile of Jensen et al. 2001 (method §5) and the general pair of
//! unit-power sources that the corrected dipole R_da of Li et al. 2005 (method §6) reuses.
//!
//! Everything is closed form and computed in f64:
//!
//! * one source term `G_z(r) = (1/4π) z (1 + σtr d) e^(−σtr d) / d³`, `d = sqrt(r² + z²)`,
//!   its ring integral, total, radial CDF and exact inverse ([`source_term`],
//!   [`source_ring`], [`source_total`], [`source_cdf`], [`sample_source_radius`]);
//! * a [`DipolePair`]: a real source at depth `z_r` plus its image at `z_v`, both of unit
//!   power, `G_{z_r} + G_{z_v}` — the corrected dipole R_da(r; z_ra) of method §6 is exactly
//!   the pair (z_ra, z_ra + 4AD), see [`Dipole::corrected`];
//! * the [`Dipole`] of a medium: `R_d(r) = α' · pair(ℓ', ℓ' + 4AD)`.
//!
//! The radial profile is sampled exactly: pick a term with probability ∝ e^(−σtr z), then
//! invert its CDF with Lambert's W ([`crate::lambert_w::lambert_w0`]) where its argument
//! is a normal f64, and in the log domain with the Wright omega function
//! ([`crate::lambert_w::wright_omega`]) where it is not, so that no σtr·z can overflow.
//!
//! ## Totality
//! The functions are fuzzed, so each is total. Lengths and σtr outside their domain are
//! mapped into it the same way everywhere (see [`DipolePair::new`]): NaN → 0, negative →
//! |x|, and anything beyond 1e300 (including +∞) → 1e300, a "practical infinity" at which
//! every profile has vanished. Results are finite and ≥ 0; f64 results that would
//! overflow saturate at `f64::MAX`, f32 results at `f32::MAX` (only for media with
//! ℓ' < 1e−19, whose peak density exceeds the f32 range).
//!
//! A source at depth z = 0 is the limit z → 0+ of the profile: a point mass at r = 0 of
//! the same total e^0/2 = 1/2. It has no density ([`source_term`] is 0 for every r), but
//! its mass is in the ring [0, r_b) for r_b > 0, in the total and in the CDF, and it
//! samples r = 0. Rings are half-open, [r_a, r_b), and the CDF is P(R < r).

use core::f64::consts::PI;

use crate::lambert_w::{lambert_w0, wright_omega};
use crate::medium::Medium;

/// 1 / (4π).
const INV_4PI: f64 = 1.0 / (4.0 * PI);
/// 1 / (2π).
const INV_2PI: f64 = 1.0 / (2.0 * PI);
/// 2π.
const TWO_PI: f64 = 2.0 * PI;
/// Lengths and σtr are clamped to this "practical infinity" (see the module docs): every
/// sum and product of two of them stays finite except σtr·length, which is guarded.
const LENGTH_MAX: f64 = 1e300;
/// Above this optical length, (1 + x) e^(−x) underflows to 0 (it does from x ≈ 745).
const OPTICAL_MAX: f64 = 800.0;
/// Newton steps refining the optical excess τ = σtr (d − z) after the Wright omega guess,
/// where τ < σtr z (the guess y − σtr z then cancels). One is enough: on 400 000 random
/// (σtr, z, u) with σtr z from 1e−8 to 1e16, one and two steps gave radii within 1.2e−15
/// (relative) of each other, and the same f32 radius in every case.
const NEWTON_STEPS: usize = 1;
/// Above this optical depth a = σtr z, 1 + 1/a rounds to 1 and the inverse CDF has the
/// closed form σtr (d − z) = −ln u (the log1p term is below 1e−16 of it).
const DEEP_OPTICAL_DEPTH: f64 = 1e17;
/// Up to this optical depth a = σtr z, the sampler's W₀ argument (a/u)·e^a is formed
/// directly (a·e^a stays below 1e307).
const DIRECT_OPTICAL_DEPTH: f64 = 700.0;

/// A length or coefficient mapped into [0, 1e300]: NaN → 0, −x → x, +∞ → 1e300.
fn clean_length(x: f64) -> f64 {
    let a = x.abs();
    if a.is_nan() {
        0.0
    } else {
        a.min(LENGTH_MAX)
    }
}

/// A non-negative result made finite: NaN → 0 (only reachable through σtr·length
/// overflowing, see the module docs), +∞ → `f64::MAX`.
fn tame(x: f64) -> f64 {
    if x.is_nan() {
        0.0
    } else {
        x.min(f64::MAX)
    }
}

/// A non-negative result rounded to f32, saturating at `f32::MAX` instead of +∞.
pub(crate) fn to_f32(x: f64) -> f32 {
    tame(x).min(f64::from(f32::MAX)) as f32
}

/// A uniform variate mapped into [0, 1): NaN and negatives → 0, ≥ 1 → 1 − 2⁻²⁴ (the
/// largest f32 the generator of method §8 can produce).
fn unit(xi: f32) -> f64 {
    const LARGEST_BELOW_ONE: f32 = 1.0 - 1.0 / 16_777_216.0;
    if xi >= 1.0 {
        f64::from(LARGEST_BELOW_ONE)
    } else if xi > 0.0 {
        f64::from(xi)
    } else {
        0.0
    }
}

/// d = sqrt(r² + z²) for r, z in [0, 1e300], falling back to `hypot` where the squares
/// would overflow or underflow.
#[inline]
fn distance(z: f64, r: f64) -> f64 {
    let m = if r > z { r } else { z };
    if m > 1e-150 && m < 1e150 {
        libm::sqrt(r * r + z * z)
    } else {
        libm::hypot(r, z)
    }
}

/// d − z = r² / (d + z) without cancellation (0 at r = 0). Needs d + z > 0.
fn excess(z: f64, r: f64, d: f64) -> f64 {
    r * (r / (d + z))
}

/// (1 + x) e^(−x) for x ≥ 0, 0 beyond the underflow (also for x = +∞).
fn one_plus_x_exp_minus_x(x: f64) -> f64 {
    if x > OPTICAL_MAX {
        0.0
    } else {
        (1.0 + x) * libm::exp(-x)
    }
}

/// One source term of method §5: `G_z(r) = (1/4π) z (1 + σtr d) e^(−σtr d) / d³` with
/// `d = sqrt(r² + z²)`, the surface flux density at distance `r` from the point above a
/// unit-power isotropic source at depth `z` (per unit area; ≥ 0).
///
/// Finite at r = 0 (d = z): `(1/4π)(1 + σtr z) e^(−σtr z) / z²`. σtr = 0 (σa = 0) is the
/// non-absorbing limit `z / (4π d³)`. z = 0 returns 0 for every r: the source is then a
/// point mass at r = 0 with no density (module docs). Arguments outside the domain are
/// mapped into it as in [`DipolePair::new`] (r: NaN → 0, negative → |r|).
///
/// See also [`source_ring`] (exact integral over a ring), [`DipolePair::eval`].
#[must_use]
pub fn source_term(sigma_tr: f64, z: f64, r: f64) -> f64 {
    let (s, z, r) = (clean_length(sigma_tr), clean_length(z), clean_length(r));
    if z == 0.0 {
        return 0.0;
    }
    let d = distance(z, r);
    let h = one_plus_x_exp_minus_x(s * d);
    // z/d ≤ 1 and h ≤ 1 first, then the two divisions by d: no intermediate overflow.
    tame(z / d * h / d / d * INV_4PI)
}

/// Total of one source term over the surface: `∫₀^∞ G_z 2πr dr = e^(−σtr z) / 2` (method §5).
///
/// 1/2 for σtr = 0 or z = 0 (half of a unit source leaves the surface in the
/// non-absorbing diffusion limit); underflows to 0 for σtr z > 745. Arguments are mapped
/// as in [`DipolePair::new`].
#[must_use]
pub fn source_total(sigma_tr: f64, z: f64) -> f64 {
    let (s, z) = (clean_length(sigma_tr), clean_length(z));
    0.5 * libm::exp(-(s * z))
}

/// Exact integral of one source term over the ring [r_a, r_b):
/// `∫ G_z 2πr dr = (z/2) (e^(−σtr d_a)/d_a − e^(−σtr d_b)/d_b)` (method §5).
///
/// Computed without cancellation, so thin rings keep full relative precision:
/// `(1/2)(z/d_a) e^(−σtr d_a) · (−expm1(−σtr Δ + log1p(−Δ/d_b)))` with
/// `Δ = d_b − d_a = (r_b − r_a)(r_b + r_a)/(d_a + d_b)`. r_b = +∞ gives the tail beyond
/// r_a (0 when r_a maps to the practical infinity too); r_a = 0, r_b = +∞ gives
/// [`source_total`]. If r_a > r_b the result is the oriented integral, ≤ 0. z = 0 (a point
/// mass at r = 0, module docs) gives 1/2 for r_a = 0 < r_b and 0 otherwise. Arguments are
/// mapped as in [`DipolePair::new`].
#[must_use]
pub fn source_ring(sigma_tr: f64, z: f64, r_a: f64, r_b: f64) -> f64 {
    let (s, z, r_a, r_b) = (
        clean_length(sigma_tr),
        clean_length(z),
        clean_length(r_a),
        clean_length(r_b),
    );
    if r_a > r_b {
        return -ring_ordered(s, z, r_b, r_a);
    }
    ring_ordered(s, z, r_a, r_b)
}

/// [`source_ring`] for mapped arguments with r_a ≤ r_b.
fn ring_ordered(s: f64, z: f64, r_a: f64, r_b: f64) -> f64 {
    if z == 0.0 {
        return if r_a == 0.0 && r_b > 0.0 { 0.5 } else { 0.0 };
    }
    let d_a = distance(z, r_a);
    let d_b = distance(z, r_b);
    // (1/2)(z/d_a) e^(−σtr d_a): the complement of the CDF at r_a times the term's total.
    let head = 0.5 * (z / d_a) * libm::exp(-(s * d_a));
    if r_b >= LENGTH_MAX {
        // The tail: e^(−σtr d_b)/d_b = 0 at the practical infinity; nothing beyond it.
        return if r_a >= LENGTH_MAX { 0.0 } else { head };
    }
    let delta = (r_b - r_a) * ((r_b + r_a) / (d_a + d_b));
    // 1 − (d_a/d_b) e^(−σtr Δ), with d_a/d_b = 1 − Δ/d_b.
    let fraction = -libm::expm1(-(s * delta) + libm::log1p(-(delta / d_b)));
    tame(head * fraction)
}

/// The complement of one term's radial CDF, `P(R ≥ r) = (z/d) e^(−σtr (d − z))` (method §5),
/// computed with d − z = r²/(d + z) so that it is accurate where it is small (the tail).
///
/// 1 at r = 0, decreasing to 0. z = 0 (a point mass at r = 0): 1 at r = 0, 0 beyond.
/// Arguments are mapped as in [`DipolePair::new`]. See also [`source_cdf`].
#[must_use]
#[inline]
pub fn source_ccdf(sigma_tr: f64, z: f64, r: f64) -> f64 {
    let (s, z, r) = (clean_length(sigma_tr), clean_length(z), clean_length(r));
    if z == 0.0 {
        return if r == 0.0 { 1.0 } else { 0.0 };
    }
    let d = distance(z, r);
    tame(z / d * libm::exp(-(s * excess(z, r, d))))
}

/// One term's radial CDF, `P(R < r) = 1 − (z/d) e^(−σtr (d − z))` (method §5), computed as
/// `−expm1(−(log1p((d − z)/z) + σtr (d − z)))` so that it is accurate where it is small
/// (r → 0, where it is ≈ r² (1 + σtr z)/(2z²)).
///
/// 0 at r = 0, increasing to 1. z = 0 (a point mass at r = 0): 0 at r = 0, 1 beyond.
/// Arguments are mapped as in [`DipolePair::new`]. This is also the inverse of
/// [`sample_source_radius`]: `source_cdf(σtr, z, sample_source_radius(σtr, z, 1 − ξ)) = ξ`.
#[must_use]
pub fn source_cdf(sigma_tr: f64, z: f64, r: f64) -> f64 {
    let (s, z, r) = (clean_length(sigma_tr), clean_length(z), clean_length(r));
    if z == 0.0 {
        return if r == 0.0 { 0.0 } else { 1.0 };
    }
    let d = distance(z, r);
    let t = excess(z, r, d);
    tame(-libm::expm1(-(libm::log1p(t / z) + s * t)))
}

/// The normalised pdf of r for one source term: `2πr G_z(r) / (e^(−σtr z)/2)` (per unit
/// length), written as `(r/d)(z/d)(1 + σtr d) e^(−σtr (d − z)) / d` so that it cannot
/// underflow with the total when σtr z is large.
///
/// 0 at r = 0 and for z = 0 (a point mass has no density). Arguments are mapped as in
/// [`DipolePair::new`]. See also [`DipolePair::radius_pdf`].
#[must_use]
pub fn source_radius_pdf(sigma_tr: f64, z: f64, r: f64) -> f64 {
    let (s, z, r) = (clean_length(sigma_tr), clean_length(z), clean_length(r));
    tame(TWO_PI * r * source_area_density(s, z, r))
}

/// G_z(r) / (e^(−σtr z)/2) = (1/2π)(z/d)(1 + σtr d) e^(−σtr (d − z)) / d², for mapped
/// arguments; 0 for z = 0.
fn source_area_density(s: f64, z: f64, r: f64) -> f64 {
    if z == 0.0 {
        return 0.0;
    }
    let d = distance(z, r);
    let t = excess(z, r, d);
    let st = s * t;
    let decay = if st > OPTICAL_MAX {
        0.0
    } else {
        (1.0 + s * d) * libm::exp(-st)
    };
    tame(z / d * decay / d / d * INV_2PI)
}

/// The exact inverse of one term's radial CDF: the r with `P(R ≥ r) = u`, u ∈ (0, 1]
/// (method §5). With a uniform ξ ∈ [0, 1), pass u = 1 − ξ.
///
/// Method: with a = σtr z, the optical excess t = σtr (d − z) solves
/// `t + ln(1 + t/a) = −ln u`. Lambert's W gives the guess σtr d = W₀(x) with
/// x = (a/u)·e^a (method §5), formed directly where it is a normal f64 (a ≤ 700): no
/// logarithm, and x carries at most 2 ulp. Elsewhere the guess is the log-domain form
/// σtr d = ω(c), c = ln(a/u) + a, which cannot overflow, and c carries about |c| ulp.
/// Where the guess may be more than 16 ulp off (σtr d − a cancels when t is small against
/// a), one Newton step on the equation in t, whose residual has no cancellation when
/// t ≪ a, restores it. Either way r is within 4e−15 (relative) of the exact inverse
/// (measured against mpmath on 400 000 random cases, σtr z from 1e−8 to 1e16 and u down
/// to 1e−300: at most 9.2e−16; the log-domain guess everywhere gave 2.0e−15).
/// σtr z > 1e17 starts Newton from t = −ln u; σtr z = 0 (σtr = 0) is the closed form
/// d = z/u. Finally r = sqrt((d − z)(d + z)).
///
/// u = 1 (and u > 1, and NaN) gives r = 0; u ≤ 0 is treated as the smallest positive
/// normal f64 (a far but finite radius). z = 0 (a point mass) gives r = 0. The result
/// saturates at `f64::MAX` (only for σtr = 0 and u < z/f64::MAX). σtr and z are mapped as
/// in [`DipolePair::new`].
///
/// See also [`source_cdf`] (its inverse) and [`DipolePair::sample_radius`].
#[must_use]
pub fn sample_source_radius(sigma_tr: f64, z: f64, u: f64) -> f64 {
    let (s, z) = (clean_length(sigma_tr), clean_length(z));
    if u.is_nan() || u >= 1.0 || z == 0.0 {
        return 0.0;
    }
    let u = if u > f64::MIN_POSITIVE {
        u
    } else {
        f64::MIN_POSITIVE
    };
    let a = s * z;
    // t = d − z, a length.
    let t = if a == 0.0 {
        // σtr = 0 (or σtr z below the f64 range): (z/d) = u, d − z = z (1 − u)/u.
        z * ((1.0 - u) / u)
    } else {
        // The optical excess τ = σtr (d − z) solves h(τ) = τ + log1p(τ/a) − L = 0 with
        // L = −ln u. Its guess is σtr d = W₀(x), x = (a/u)·e^a (method §5), taken directly
        // where x is a normal f64: no logarithm, and x carries at most 2 ulp of rounding
        // (e^a, the product and the quotient). Elsewhere (a > 700, or a/u out of range)
        // it is ω(c) with c = ln a + a + L = ln(a/u) + a, in the log domain, which cannot
        // overflow; c carries about |c| ulp.
        let guess = if a > DEEP_OPTICAL_DEPTH {
            None
        } else {
            let x = if a <= DIRECT_OPTICAL_DEPTH {
                a * libm::exp(a) / u
            } else {
                f64::INFINITY
            };
            let (y, rounding) = if x.is_finite() && x >= f64::MIN_POSITIVE {
                (lambert_w0(x), 2.0)
            } else {
                let a_over_u = a / u;
                let log_a_over_u = if a_over_u.is_finite() && a_over_u >= f64::MIN_POSITIVE {
                    libm::log(a_over_u)
                } else {
                    libm::log(a) - libm::log(u)
                };
                let c = log_a_over_u + a;
                (wright_omega(c), c.abs())
            };
            let tau = y - a;
            // y carries the rounding of its argument, besides its own 2.4 ulp; y − a = τ
            // multiplies that by y/τ = (a + τ)/τ. Within 16 ulp is enough (the radius is
            // within 4e−15), so the guess is kept when (rounding + 2.5)(a + τ) ≤ 16 τ
            // (which needs τ > 0).
            if (rounding + 2.5) * (a + tau) <= 16.0 * tau {
                return finish_radius(tau / s, z);
            }
            Some(tau)
        };
        // Otherwise Newton repairs it. The root lies in [L a/(1 + a), L]
        // (0 ≤ log1p(x) ≤ x); h is increasing and concave, so from any point Newton lands
        // left of the root and then climbs to it monotonically, and clamping to the
        // bracket keeps it there. The residual carries no cancellation between y and a.
        let big_l = -libm::log(u); // > 0
        let lower = if a > DEEP_OPTICAL_DEPTH {
            big_l
        } else {
            big_l * (a / (1.0 + a))
        };
        let mut tau = guess.unwrap_or(big_l).max(lower).min(big_l);
        for _ in 0..NEWTON_STEPS {
            let ratio = tau / a;
            let log_ratio = if ratio.is_finite() {
                libm::log1p(ratio)
            } else {
                // a subnormal: ln(1 + τ/a) = ln τ − ln a to rounding.
                libm::log(tau) - libm::log(a)
            };
            let h = tau + log_ratio - big_l;
            let slope = 1.0 + 1.0 / (a + tau);
            tau = (tau - h / slope).max(lower).min(big_l);
        }
        tau / s
    };
    finish_radius(t, z)
}

/// r = sqrt(t (t + 2z)) from the excess t = d − z of a source at depth z, in the product
/// form where t (t + 2z) would overflow or leave the normal range.
fn finish_radius(t: f64, z: f64) -> f64 {
    let p = t * (t + 2.0 * z);
    let r = if p.is_finite() && p >= f64::MIN_POSITIVE {
        libm::sqrt(p)
    } else {
        libm::sqrt(t) * libm::sqrt(t + 2.0 * z)
    };
    tame(r)
}

/// Which term of a [`DipolePair`] a radius sample came from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum DipoleTerm {
    /// The real source, at depth z_r.
    Real,
    /// The virtual (image) source, at depth z_v.
    Virtual,
}

/// A radius sampled from a [`DipolePair`]'s radial profile, with its densities.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RadiusSample {
    /// The distance r from the centre on the surface, ≥ 0.
    pub radius: f32,
    /// The pdf of r per unit length, [`DipolePair::radius_pdf`] at `radius`.
    pub pdf: f32,
    /// The pdf per unit surface area of the point at distance `radius` (with a uniform
    /// angle): `eval(r) / total()` = `pdf / (2π r)`, [`DipolePair::area_pdf`]; finite at
    /// r = 0.
    pub area_pdf: f32,
    /// The term that was inverted.
    pub term: DipoleTerm,
}

/// A pair of unit-power isotropic point sources below a surface point: the real source at
/// depth `z_r` and the virtual source at `z_v`, `pair(r) = G_{z_r}(r) + G_{z_v}(r)` (method
/// §5; see [`source_term`]).
///
/// The Jensen dipole is `α' · pair(ℓ', ℓ' + 4AD)` ([`Dipole`]); the corrected dipole
/// R_da(r; z_ra) of method §6 is the pair (z_ra, z_ra + 4AD) itself, without α'
/// ([`Dipole::corrected`]). Construct with [`DipolePair::new`]; the fields are private so
/// that the cached term probabilities stay consistent.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DipolePair {
    sigma_tr: f64,
    z_r: f64,
    z_v: f64,
    /// The term probabilities and the ratio of the terms' totals.
    split: TermSplit,
}

/// How a pair's total divides between its terms, from the optical gap
/// σtr (z_v − z_r) alone: with q = e^(−|gap|), the nearer term has probability 1/(1 + q)
/// and the farther q/(1 + q). One `exp`; exact when both totals underflow.
#[derive(Clone, Copy, Debug, PartialEq)]
struct TermSplit {
    /// P(real) = e^(−σtr z_r) / (e^(−σtr z_r) + e^(−σtr z_v)).
    p_real: f64,
    /// P(virtual) = 1 − P(real), computed on its own so that a small one is accurate.
    p_virtual: f64,
    /// e^(−σtr |z_v − z_r|) ∈ [0, 1]: the far term's total over the near term's.
    far_over_near: f64,
}

impl TermSplit {
    /// The split for `gap` = σtr (z_v − z_r) (±∞ allowed, not NaN).
    fn of_gap(gap: f64) -> Self {
        let q = libm::exp(-gap.abs()); // in [0, 1]; 0 for an infinite gap
        let (near, far) = (1.0 / (1.0 + q), q / (1.0 + q));
        let (p_real, p_virtual) = if gap >= 0.0 { (near, far) } else { (far, near) };
        Self {
            p_real,
            p_virtual,
            far_over_near: q,
        }
    }
}

impl DipolePair {
    /// The pair with effective transport coefficient `sigma_tr` and source depths `z_r`,
    /// `z_v` (normally z_v = z_r + 4AD > z_r, but any order works).
    ///
    /// Total: each argument is mapped into [0, 1e300] (NaN → 0, negative → |x|, larger and
    /// +∞ → 1e300); every method maps its lengths the same way. σtr = 0 is the
    /// non-absorbing medium, z = 0 a point mass at r = 0 (module docs).
    ///
    /// The term probabilities are computed in the log domain, from the ratio
    /// q = e^(−σtr |z_v − z_r|) of the two terms' totals: the nearer term has probability
    /// `1/(1 + q)` and the farther `q/(1 + q)`, so they stay exact when both e^(−σtr z)
    /// underflow (σtr z_r > 745) and the small one keeps its relative precision: the choice
    /// of term never degenerates. One `exp` in all.
    #[must_use]
    pub fn new(sigma_tr: f64, z_r: f64, z_v: f64) -> Self {
        let (s, z_r, z_v) = (clean_length(sigma_tr), clean_length(z_r), clean_length(z_v));
        Self {
            sigma_tr: s,
            z_r,
            z_v,
            // The gap may be ±∞, never NaN: both factors are finite.
            split: TermSplit::of_gap(s * (z_v - z_r)),
        }
    }

    /// The pair (z, z + gap_length) with σtr and the split of σtr · gap_length already known
    /// (the pairs of one medium share it): [`DipolePair::new`] with the gap taken as
    /// σtr · gap_length exactly rather than σtr · ((z + gap_length) − z).
    fn with_split(sigma_tr: f64, z: f64, gap_length: f64, split: TermSplit) -> Self {
        let z = clean_length(z);
        Self {
            sigma_tr,
            z_r: z,
            z_v: clean_length(z + gap_length),
            split,
        }
    }

    /// σtr [1/length].
    #[must_use]
    pub const fn sigma_tr(&self) -> f64 {
        self.sigma_tr
    }
    /// The depth of the real source \[length\].
    #[must_use]
    pub const fn z_r(&self) -> f64 {
        self.z_r
    }
    /// The depth of the virtual source \[length\].
    #[must_use]
    pub const fn z_v(&self) -> f64 {
        self.z_v
    }
    /// The probability of sampling the real term, ∝ e^(−σtr z_r) (1/2 when σtr = 0).
    #[must_use]
    pub const fn p_real(&self) -> f64 {
        self.split.p_real
    }
    /// The probability of sampling the virtual term, ∝ e^(−σtr z_v).
    #[must_use]
    pub const fn p_virtual(&self) -> f64 {
        self.split.p_virtual
    }

    /// The depth of one term.
    #[must_use]
    pub const fn depth(&self, term: DipoleTerm) -> f64 {
        match term {
            DipoleTerm::Real => self.z_r,
            DipoleTerm::Virtual => self.z_v,
        }
    }

    /// The surface density `G_{z_r}(r) + G_{z_v}(r)` at distance `r` (per unit area, ≥ 0,
    /// finite at r = 0). r is mapped as in [`DipolePair::new`]. A point-mass term (z = 0)
    /// contributes no density. See [`source_term`].
    #[must_use]
    pub fn eval(&self, r: f64) -> f64 {
        tame(source_term(self.sigma_tr, self.z_r, r) + source_term(self.sigma_tr, self.z_v, r))
    }

    /// The exact integral of [`DipolePair::eval`] over the ring [r_a, r_b) (r_b = +∞ for
    /// the tail), accurate for thin rings; oriented (≤ 0) if r_a > r_b. See
    /// [`source_ring`].
    #[must_use]
    pub fn ring(&self, r_a: f64, r_b: f64) -> f64 {
        source_ring(self.sigma_tr, self.z_r, r_a, r_b)
            + source_ring(self.sigma_tr, self.z_v, r_a, r_b)
    }

    /// The integral over the whole surface, `(e^(−σtr z_r) + e^(−σtr z_v)) / 2` (1 for
    /// σtr = 0; underflows to 0 when both exponents exceed 745, while the normalised
    /// quantities — [`DipolePair::cdf`], [`DipolePair::radius_pdf`], sampling — do not).
    #[must_use]
    pub fn total(&self) -> f64 {
        // (e^(−σtr z_near) + e^(−σtr z_far)) / 2 = e^(−σtr z_near) (1 + q) / 2: one exp.
        let near = if self.z_r <= self.z_v {
            self.z_r
        } else {
            self.z_v
        };
        source_total(self.sigma_tr, near) * (1.0 + self.split.far_over_near)
    }

    /// The normalised radial CDF `P(R < r) = ring(0, r) / total()`, as the mixture
    /// `P(real) cdf_r + P(virtual) cdf_v` so that it is defined when the total underflows.
    /// 0 at r = 0 (unless a term is a point mass), → 1 as r → ∞. r is mapped as in
    /// [`DipolePair::new`].
    #[must_use]
    pub fn cdf(&self, r: f64) -> f64 {
        // p_real + p_virtual may round to 1 + 2⁻⁵²: clamp so the mixture stays in [0, 1].
        (self.split.p_real * source_cdf(self.sigma_tr, self.z_r, r)
            + self.split.p_virtual * source_cdf(self.sigma_tr, self.z_v, r))
        .min(1.0)
    }

    /// The complement `P(R ≥ r)` of [`DipolePair::cdf`], accurate in the tail.
    #[must_use]
    #[inline]
    pub fn ccdf(&self, r: f64) -> f64 {
        (self.split.p_real * source_ccdf(self.sigma_tr, self.z_r, r)
            + self.split.p_virtual * source_ccdf(self.sigma_tr, self.z_v, r))
        .min(1.0)
    }

    /// The pdf per unit area of the sampled surface point, `eval(r) / total()`, computed
    /// per term in the log domain (no underflow for large σtr z). Finite at r = 0; a
    /// point-mass term contributes 0. r is mapped as in [`DipolePair::new`].
    #[must_use]
    pub fn area_pdf(&self, r: f64) -> f64 {
        let r = clean_length(r);
        tame(
            self.split.p_real * source_area_density(self.sigma_tr, self.z_r, r)
                + self.split.p_virtual * source_area_density(self.sigma_tr, self.z_v, r),
        )
    }

    /// The pdf of the radius per unit length, `2πr · eval(r) / total()` =
    /// `2πr · area_pdf(r)`, the density of [`DipolePair::sample_radius`]. 0 at r = 0.
    #[must_use]
    pub fn radius_pdf(&self, r: f64) -> f64 {
        let r = clean_length(r);
        tame(TWO_PI * r * self.area_pdf(r))
    }

    /// Samples a radius exactly from the normalised profile (method §5): `xi_term` picks the
    /// real term if `xi_term < P(real)`, else the virtual one; the chosen term's CDF is
    /// inverted at `xi_radius` ([`sample_source_radius`] with u = 1 − ξ).
    ///
    /// ξ ∈ [0, 1) as method §8 produces them; NaN and negatives are treated as 0 and values
    /// ≥ 1 as 1 − 2⁻²⁴. xi_radius = 0 gives r = 0, 1 − 2⁻²⁴ the farthest radius (finite).
    /// The densities are evaluated at the returned f32 radius, so
    /// `pdf == radius_pdf(f64::from(radius))` up to the f32 rounding of the pdf. A
    /// point-mass term (z = 0) samples r = 0 with `pdf = area_pdf = f32::MAX`
    /// (saturated: its density is infinite).
    ///
    /// See also [`DipolePair::radius_pdf`], [`DipolePair::invert_radius`].
    #[must_use]
    pub fn sample_radius(&self, xi_term: f32, xi_radius: f32) -> RadiusSample {
        let (radius, term) = self.sample_radius_and_term(xi_term, xi_radius);
        if self.depth(term) == 0.0 {
            return RadiusSample {
                radius,
                pdf: f32::MAX,
                area_pdf: f32::MAX,
                term,
            };
        }
        let rr = f64::from(radius);
        let area_pdf = self.area_pdf(rr);
        RadiusSample {
            radius,
            pdf: to_f32(TWO_PI * rr * area_pdf),
            area_pdf: to_f32(area_pdf),
            term,
        }
    }

    /// The radius of [`DipolePair::sample_radius`] for the same ξ, bit for bit, without
    /// its densities (they cost two more `exp`): for callers whose estimator needs only
    /// the point, as every exact sampler of the profile does (`R_da(r) / area_pdf(r)` is
    /// the constant `total()`).
    #[must_use]
    pub fn sample_radius_only(&self, xi_term: f32, xi_radius: f32) -> f32 {
        self.sample_radius_and_term(xi_term, xi_radius).0
    }

    /// The sampled radius (rounded to f32) and the term it came from.
    fn sample_radius_and_term(&self, xi_term: f32, xi_radius: f32) -> (f32, DipoleTerm) {
        let term = if unit(xi_term) < self.split.p_real {
            DipoleTerm::Real
        } else {
            DipoleTerm::Virtual
        };
        let r = sample_source_radius(self.sigma_tr, self.depth(term), 1.0 - unit(xi_radius));
        (to_f32(r), term)
    }

    /// The `xi_radius` that makes [`DipolePair::sample_radius`] return `r` from `term`:
    /// that term's CDF at r ([`source_cdf`]), in [0, 1]. (The mixture CDF is
    /// [`DipolePair::cdf`].)
    #[must_use]
    pub fn invert_radius(&self, r: f64, term: DipoleTerm) -> f64 {
        source_cdf(self.sigma_tr, self.depth(term), r)
    }
}

/// The dipole diffusion profile of a medium (Jensen et al. 2001, method §5):
/// `R_d(r) = α' · pair(r)` with the pair at z_r = ℓ' and z_v = ℓ' + 4AD.
///
/// Built in f64 from the medium's f32 σtr, ℓ', A and α'. 4AD is computed as (4/3)·A·ℓ' in
/// f64 (not from the f32-rounded D), so that σtr·4AD is the (4/3)A·sqrt(3(1 − α')) of the
/// closed-form total. If ℓ' overflowed f32 (σt' < 3e−39), 1/σt' is used in f64.
///
/// # Example
/// ```
/// use sss_kernel::dipole::Dipole;
/// use sss_kernel::Medium;
///
/// let medium = Medium::new(0.01, 1.0, 0.0, 1.3)?; // σa, σs [1/mm], g, η
/// let dipole = Dipole::new(&medium);
///
/// // R_d(r) [1/mm²] falls off with the distance r [mm] from the point of incidence.
/// assert!(dipole.rd(0.0) > dipole.rd(1.0) && dipole.rd(1.0) > dipole.rd(10.0));
///
/// // The closed-form total is the integral of R_d over the whole surface (the ring
/// // [0, ∞)), to the f32 rounding of the medium's σtr and ℓ'.
/// let total = dipole.rd_total();
/// assert!((dipole.rd_ring(0.0, f32::INFINITY) - total).abs() < 1e-6 * total);
///
/// // Sampling is exact: R_d(r) over the sample's area density is the same for every
/// // sample, the total of R_d.
/// for (xi_term, xi_radius) in [(0.3, 0.6), (0.9, 0.01), (0.1, 0.99)] {
///     let sample = dipole.sample_radius(xi_term, xi_radius);
///     let estimate = f64::from(dipole.rd(sample.radius)) / f64::from(sample.area_pdf);
///     assert!((estimate - total).abs() < 1e-5 * total);
/// }
///
/// // ... and it draws radii with R_d's own distribution: on a 64 × 64 grid of (ξ_term,
/// // ξ_radius), the share of radii below 2 mm is R_d's share of the disc of radius 2 mm.
/// let grid = 64;
/// let below = (0..grid * grid)
///     .filter(|k| {
///         let xi = |i: i32| (i as f32 + 0.5) / grid as f32;
///         dipole.sample_radius_only(xi(k / grid), xi(k % grid)) < 2.0
///     })
///     .count();
/// let share = below as f64 / f64::from(grid * grid);
/// assert!((share - dipole.rd_ring(0.0, 2.0) / total).abs() < 0.01);
/// # Ok::<(), sss_kernel::MediumError>(())
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Dipole {
    pair: DipolePair,
    reduced_albedo: f64,
    four_a_d: f64,
    /// 3 (1 − α') = 3 σa / σt', the square of σtr ℓ', from σa and σt' directly.
    three_absorption: f64,
    boundary_a: f64,
}

impl Dipole {
    /// The dipole of `medium` (any valid medium; σa = 0 gives σtr = 0 and a profile that
    /// integrates to α' = 1; σs = 0 gives α' = 0 and R_d ≡ 0).
    #[must_use]
    pub fn new(medium: &Medium) -> Self {
        let mut mfp = f64::from(medium.transport_mfp());
        if !mfp.is_finite() {
            mfp = 1.0 / f64::from(medium.reduced_sigma_t());
        }
        let boundary_a = f64::from(medium.boundary_a());
        let four_a_d = 4.0 * boundary_a * mfp / 3.0;
        let sigma_tr = clean_length(f64::from(medium.sigma_tr()));
        let split = TermSplit::of_gap(sigma_tr * four_a_d);
        Self {
            pair: DipolePair::with_split(sigma_tr, mfp, four_a_d, split),
            reduced_albedo: f64::from(medium.reduced_albedo()),
            four_a_d,
            three_absorption: 3.0 * f64::from(medium.sigma_a())
                / f64::from(medium.reduced_sigma_t()),
            boundary_a,
        }
    }

    /// The unit-power pair at (ℓ', ℓ' + 4AD): `R_d = α' · pair`.
    #[must_use]
    pub const fn pair(&self) -> &DipolePair {
        &self.pair
    }
    /// α', the reduced albedo, as f64.
    #[must_use]
    pub const fn reduced_albedo(&self) -> f64 {
        self.reduced_albedo
    }
    /// 4AD = z_v − z_r, the distance from the real to the virtual source \[length\].
    #[must_use]
    pub const fn four_a_d(&self) -> f64 {
        self.four_a_d
    }

    /// `R_d(r)`, the diffuse reflectance per unit area at distance `r` (method §5), ≥ 0.
    ///
    /// Finite at r = 0; r is mapped as in [`DipolePair::new`] (NaN → 0, negative → |r|).
    /// Saturates at `f32::MAX` (only for ℓ' < 1e−19). See also [`Dipole::rd_ring`].
    #[must_use]
    pub fn rd(&self, r: f32) -> f32 {
        to_f32(self.reduced_albedo * self.pair.eval(f64::from(r)))
    }

    /// The exact integral of R_d over the ring [r_a, r_b): `α' · pair.ring(r_a, r_b)`,
    /// accurate for thin rings (f64, for f64 histogram accumulators). r_b = +∞ for the
    /// tail; oriented if r_a > r_b. See [`source_ring`].
    #[must_use]
    pub fn rd_ring(&self, r_a: f32, r_b: f32) -> f64 {
        self.reduced_albedo * self.pair.ring(f64::from(r_a), f64::from(r_b))
    }

    /// The total diffuse reflectance, method §5's closed form
    /// `(α'/2)(1 + e^(−(4/3) A sqrt(3(1 − α')))) e^(−sqrt(3(1 − α')))`, with
    /// 1 − α' = σa/σt' computed from σa and σt' (so that it keeps its precision when α' is
    /// close to 1). Equals `α' · pair().total()` to the f32 rounding of the medium's σtr
    /// and ℓ' (a few 1e−7 relative).
    #[must_use]
    pub fn rd_total(&self) -> f64 {
        let q = libm::sqrt(self.three_absorption); // sqrt(3(1 − α')) = σtr ℓ'
        0.5 * self.reduced_albedo
            * (1.0 + libm::exp(-(4.0 / 3.0) * self.boundary_a * q))
            * libm::exp(-q)
    }

    /// Samples a radius exactly from R_d's normalised profile; see
    /// [`DipolePair::sample_radius`]. Sampling is exact: `rd(r) / area_pdf` is the same,
    /// `α' · pair().total()`, for every sample.
    #[must_use]
    pub fn sample_radius(&self, xi_term: f32, xi_radius: f32) -> RadiusSample {
        self.pair.sample_radius(xi_term, xi_radius)
    }

    /// The radius of [`Dipole::sample_radius`] without its densities; see
    /// [`DipolePair::sample_radius_only`].
    #[must_use]
    pub fn sample_radius_only(&self, xi_term: f32, xi_radius: f32) -> f32 {
        self.pair.sample_radius_only(xi_term, xi_radius)
    }

    /// The corrected dipole R_da of Li et al. 2005 §3.4.2 (method §6) for a source at
    /// distance `z_ra` from the entry point: the unit-power pair (z_ra, z_ra + 4AD), with
    /// this medium's σtr and 4AD. **Choice (where α' lives):** no α' here — it is carried
    /// by the path weight w_iso — so `α' · corrected(ℓ').eval(r)` is exactly R_d(r).
    ///
    /// z_ra is mapped as in [`DipolePair::new`]; z_ra = 0 makes the real term a point mass
    /// at r = 0 (module docs).
    #[must_use]
    pub fn corrected(&self, z_ra: f32) -> DipolePair {
        // The term split depends only on σtr · 4AD, so it is R_d's own (no exp per source).
        let pair = &self.pair;
        DipolePair::with_split(pair.sigma_tr, f64::from(z_ra), self.four_a_d, pair.split)
    }
}
