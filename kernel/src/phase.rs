//! The Henyey-Greenstein phase function: evaluation, exact sampling and its inverse
//! (method §2).
//!
//! Henyey & Greenstein, "Diffuse radiation in the galaxy" (ApJ 93, 1941):
//!
//! ```text
//! p(cos θ) = (1/4π) (1 − g²) / (1 + g² − 2g cos θ)^(3/2),     ∫ p dω = 1,
//! ```
//!
//! with cos θ = ω·ω' for propagation directions ω (incoming) and ω' (outgoing), so g > 0
//! scatters forward and g is the mean cosine.
//!
//! # The product-form sampler
//! The textbook inverse CDF divides by g and cancels at small |g|; its polynomial
//! rearrangement cancels at |g| → 1 instead. method §2 (and this module) write the two
//! distances to the ends of [−1, 1] as products of positive factors,
//!
//! ```text
//! a = 1 − cos θ = 2 (1 − ξ) (1 − g)² (1 + gξ)     / (1 − g + 2gξ)²
//! b = 1 + cos θ = 2 ξ       (1 + g)² (1 − g + gξ) / (1 − g + 2gξ)²
//! ```
//!
//! and form every factor as a sum of non-negative terms (for g < 0 through 1 − ξ, which
//! mirrors the g > 0 case: cos θ(−g, ξ) = −cos θ(g, 1 − ξ)). Each of a, b then carries a
//! relative error of a few f32 ulps for every g and ξ, cos θ = 1 − a (a ≤ 1) or b − 1
//! (a > 1) is accurate to a few ulps absolutely, and sin²θ = a·b keeps its relative
//! accuracy where 1 − cos²θ would lose every digit (the forward peak of g → 1). At g = 0 the
//! sampler is exactly cos θ = 2ξ − 1. `kernel/tests/phase.rs` checks all of this against
//! 50-digit mpmath references (`spec-tests/reference/hg_reference.py`).
//!
//! # Evaluating near the peaks
//! The denominator 1 + g² − 2g cos θ is evaluated as (1 − g)² + 2g·(1 − cos θ) for g ≥ 0
//! and as (1 + g)² + 2|g|·(1 + cos θ) for g < 0: both are sums of non-negative terms, so
//! the pdf keeps its relative accuracy at the peak (forward for g > 0, backward for g < 0),
//! provided the distance to that peak is known accurately. The `_from_ends` functions take
//! both distances, as the sampler returns them.
//!
//! # Domain and totality
//! Every function is total: g is clamped to [−[`G_LIMIT`], [`G_LIMIT`]] (NaN → 0), ξ to
//! [0, [`XI_MAX`]] (NaN and negatives → 0, ≥ 1 → [`XI_MAX`]), cosines to [−1, 1] (NaN → 1,
//! the forward direction) and the distances a, b to [0, 2] (NaN → 0), so no input,
//! however garbled, produces NaN or infinity. [`crate::Medium`] already rejects |g| ≥ 1;
//! the clamps are for fuzzers and for callers that bypass it.

use glam::Vec3;

use crate::frame::{spherical_around, unit_or_z};

/// The largest |g| the functions accept, 1 − 2⁻²⁴ (the largest f32 below 1,
/// bits `0x3f7fffff`). Larger |g| (including ±1 and ±∞) is clamped to ±`G_LIMIT`, where
/// the distribution is still a proper, finite, normalised density: its peak value is
/// about 4.5e13 and its half-width in 1 − cos θ about 1.8e-15.
pub const G_LIMIT: f32 = 1.0 - 1.0 / 16_777_216.0;

/// The largest ξ the samplers use, 1 − 2⁻²⁴ (bits `0x3f7fffff`), which is also the largest
/// output of [`crate::rng::unit_f32`]. ξ ≥ 1 is clamped to it.
pub const XI_MAX: f32 = 1.0 - 1.0 / 16_777_216.0;

/// 1/(4π), correctly rounded (1/π is; ×¼ is exact).
const INV_FOUR_PI: f32 = core::f32::consts::FRAC_1_PI * 0.25;

/// g clamped to [−G_LIMIT, G_LIMIT], NaN → 0 (isotropic).
#[inline]
fn clamp_g(g: f32) -> f32 {
    if g.is_nan() {
        0.0
    } else {
        g.clamp(-G_LIMIT, G_LIMIT)
    }
}

/// ξ clamped to [0, XI_MAX]; NaN, negatives and −0.0 → +0.0.
#[inline]
fn clamp_xi(xi: f32) -> f32 {
    if xi.is_nan() || xi <= 0.0 {
        0.0
    } else if xi > XI_MAX {
        XI_MAX
    } else {
        xi
    }
}

/// cos θ clamped to [−1, 1]; NaN → 1 (the forward direction).
fn clamp_cos(cos_theta: f32) -> f32 {
    if cos_theta.is_nan() {
        1.0
    } else {
        cos_theta.clamp(-1.0, 1.0)
    }
}

/// A distance to an end of [−1, 1] (1 − cos θ or 1 + cos θ) clamped to [0, 2];
/// NaN and −0.0 → +0.0.
fn clamp_end(e: f32) -> f32 {
    if e.is_nan() || e <= 0.0 {
        0.0
    } else {
        e.min(2.0)
    }
}

/// The product form of method §2 for 0 ≤ h ≤ G_LIMIT: returns (a, b) = (1 − cos θ, 1 + cos θ)
/// at the quantile ξ = x, with y = 1 − x supplied by the caller (so that the mirrored call
/// for g < 0 passes ξ itself, unrounded, as y).
///
/// With d = (1 − h) + 2hx, s = (1 − h)/d ∈ (0, 1] and t = (1 + h)/d ∈ [1, 2²⁵]:
/// a = (2y·s)·(s·(1 + hx)) and b = (2x·t)·(t·((1 − h) + hx)). Every factor is a sum of
/// non-negative terms, and the grouping keeps each partial product within [2x, 2] or
/// [2y·s, 2], so nothing overflows and nothing underflows that the result does not.
#[inline]
fn ends_forward(h: f32, x: f32, y: f32) -> (f32, f32) {
    let one_minus_h = 1.0 - h;
    let one_plus_h = 1.0 + h;
    let hx = h * x;
    // d = 1 − g + 2gξ
    let d = one_minus_h + 2.0 * hx;
    let s = one_minus_h / d;
    let t = one_plus_h / d;
    // a = 2(1 − ξ)(1 − g)²(1 + gξ)/d²
    let a = (2.0 * y * s) * (s * (1.0 + hx));
    // b = 2ξ(1 + g)²(1 − g + gξ)/d²
    let b = (2.0 * x * t) * (t * (one_minus_h + hx));
    (a, b)
}

/// 1 + g² − 2g cos θ as a sum of non-negative terms, for |g| ≤ G_LIMIT and a, b ∈ [0, 2]:
/// (1 − g)² + 2g·a for g ≥ 0, (1 + g)² + 2|g|·b for g < 0. ≥ (1 − |g|)² ≥ 2⁻⁴⁸.
fn hg_denominator(g: f32, a: f32, b: f32) -> f32 {
    if g >= 0.0 {
        let one_minus_g = 1.0 - g;
        one_minus_g * one_minus_g + 2.0 * g * a
    } else {
        let one_plus_g = 1.0 + g;
        one_plus_g * one_plus_g + 2.0 * (-g) * b
    }
}

/// The Henyey-Greenstein phase function
/// `p(cos θ) = (1/4π)(1 − g²)/(1 + g² − 2g cos θ)^{3/2}`, a density over the sphere of
/// outgoing directions (per steradian).
///
/// Computed as [`hg_eval_from_ends`]`(g, 1 − cos θ, 1 + cos θ)`: a few ulps relative for
/// g ∈ (−1, 1), cos θ ∈ [−1, 1], except where an f32 cos θ cannot resolve the peak
/// (g → ±1, where the peak is narrower than the f32 spacing of cos θ near ±1; there use
/// [`hg_eval_one_minus_cos`] or [`hg_eval_from_ends`]).
///
/// # Edge cases
/// - g = 0: 1/(4π) for every cos θ.
/// - g → ±1: peaks at cos θ = ±1 with value (1/4π)(1 + |g|)/(1 − |g|)², finite for every
///   f32 since |g| is clamped to [`G_LIMIT`] (NaN g → 0).
/// - cos θ outside [−1, 1] is clamped; NaN is taken as 1 (forward).
///
/// See also [`hg_eval_one_minus_cos`], [`hg_pdf`] and [`sample_hg`].
#[must_use]
pub fn hg_eval(g: f32, cos_theta: f32) -> f32 {
    let c = clamp_cos(cos_theta);
    hg_eval_from_ends(g, 1.0 - c, 1.0 + c)
}

/// [`hg_eval`] from `one_minus_cos` = 1 − cos θ, accurate at the forward peak.
///
/// For g ≥ 0 the denominator is `(1 − g)² + 2g·(1 − cos θ)`, a sum of non-negative terms,
/// so the value is accurate to a few ulps relative wherever `one_minus_cos` is, even at the
/// forward peak of g → 1 where cos θ itself rounds to 1. For g < 0 it is
/// `(1 + g)² + 2|g|·(1 + cos θ)` with 1 + cos θ = 2 − `one_minus_cos`, which is exact in
/// f32 but inherits the absolute error of `one_minus_cos`: at the backward peak of g → −1
/// pass both distances to [`hg_eval_from_ends`] instead.
///
/// # Edge cases
/// - `one_minus_cos` outside [0, 2] is clamped; NaN is taken as 0 (forward).
/// - g as in [`hg_eval`]: clamped to ±[`G_LIMIT`], NaN → 0.
///
/// See also [`hg_eval`], [`hg_eval_from_ends`].
#[must_use]
pub fn hg_eval_one_minus_cos(g: f32, one_minus_cos: f32) -> f32 {
    let a = clamp_end(one_minus_cos);
    hg_eval_from_ends(g, a, 2.0 - a)
}

/// [`hg_eval`] from both distances to the ends, `one_minus_cos` = 1 − cos θ and
/// `one_plus_cos` = 1 + cos θ, accurate at both peaks.
///
/// `p = (1/4π)·(1 − g)(1 + g)/(D·√D)` with `D = (1 − g)² + 2g·(1 − cos θ)` for g ≥ 0 and
/// `D = (1 + g)² + 2|g|·(1 + cos θ)` for g < 0: only the distance to the peak enters, so
/// the result is accurate to a few ulps relative wherever that distance is. The caller
/// keeps the two consistent (a + b = 2); the one not used is ignored.
/// [`sample_hg`] evaluates its pdf with this from the sampler's [`HgCosSample`].
///
/// # Edge cases
/// - Distances outside [0, 2] are clamped; NaN is taken as 0.
/// - g clamped to ±[`G_LIMIT`] (NaN → 0). D ≥ (1 − |g|)² ≥ 2⁻⁴⁸, so the value is finite
///   and positive: at most about 4.5e13 (at g = ±G_LIMIT on its peak), at least about
///   1.2e-9 (at g = ±G_LIMIT, opposite the peak).
///
/// See also [`hg_eval`], [`hg_eval_one_minus_cos`], [`invert_hg_from_ends`].
#[must_use]
pub fn hg_eval_from_ends(g: f32, one_minus_cos: f32, one_plus_cos: f32) -> f32 {
    let g = clamp_g(g);
    let den = hg_denominator(g, clamp_end(one_minus_cos), clamp_end(one_plus_cos));
    INV_FOUR_PI * ((1.0 - g) * (1.0 + g)) / (den * libm::sqrtf(den))
}

/// A sampled scattering cosine with its distances to the ends of [−1, 1].
///
/// `one_minus_cos` and `one_plus_cos` are computed independently, each to a few ulps
/// relative; they add to 2 only up to rounding. `cos_theta` is derived from the smaller
/// one, so it is accurate absolutely; `sin2_theta` is their product.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HgCosSample {
    /// cos θ ∈ [−1, 1].
    pub cos_theta: f32,
    /// a = 1 − cos θ ∈ [0, 2], to a few ulps relative (also where cos θ rounds to 1).
    pub one_minus_cos: f32,
    /// b = 1 + cos θ ∈ [0, 2], to a few ulps relative (also where cos θ rounds to −1).
    pub one_plus_cos: f32,
    /// sin²θ = a·b ∈ [0, 1] (up to rounding), to a few ulps relative.
    pub sin2_theta: f32,
}

/// The Henyey-Greenstein quantile at ξ, by the product form of method §2.
///
/// `a = 1 − cos θ = 2(1 − ξ)(1 − g)²(1 + gξ)/(1 − g + 2gξ)²`,
/// `b = 1 + cos θ = 2ξ(1 + g)²(1 − g + gξ)/(1 − g + 2gξ)²`, every factor formed as a sum of
/// non-negative terms (through 1 − ξ for g < 0); `cos θ = 1 − a` if a ≤ 1, else `b − 1`;
/// `sin²θ = a·b`. All in f32. This is the exact inverse of the HG CDF, so
/// P(cos θ ≤ μ) = [`invert_hg_cos`]`(g, μ)`. Error budget (method §2): |Δcos θ| ≤ 1e-6 and
/// 1e-6 relative for sin²θ. Measured for −0.99999994 ≤ g ≤ 0.99999994 (against 50-digit
/// references, and an f64 product form on 4·10⁵ random inputs; `kernel/tests/phase.rs`):
/// |Δcos θ| ≤ 3.2e-7, relative error of a and b ≤ 4.3e-7, of sin²θ ≤ 6.7e-7.
///
/// # Edge cases
/// - g = 0: exactly cos θ = 2ξ − 1, bit for bit (a = 2(1 − ξ), b = 2ξ).
/// - ξ = 0: exactly cos θ = −1, a = 2, b = 0, sin²θ = 0 (for every g).
/// - ξ → 1: cos θ → 1; at ξ = [`XI_MAX`] a is positive (≈ 2⁻²³(1 − g)²/(1 + g) where
///   1 + g ≫ 2⁻²³).
/// - g → 1: the mass concentrates at cos θ = 1; cos θ rounds to 1.0 for most ξ while
///   `one_minus_cos` and `sin2_theta` stay positive and accurate. g → −1 mirrors this at −1.
/// - ξ outside [0, 1) is clamped to [0, [`XI_MAX`]] (NaN → 0); g to ±[`G_LIMIT`]
///   (NaN → 0). The result is always finite.
///
/// See also [`invert_hg_cos`] (its inverse), [`hg_eval_from_ends`] (its pdf) and
/// [`sample_hg`] (a direction).
#[must_use]
#[inline]
pub fn sample_hg_cos(g: f32, xi: f32) -> HgCosSample {
    let g = clamp_g(g);
    let xi = clamp_xi(xi);
    // Exact for ξ on the 2⁻²⁴ grid of rng::unit_f32; off it, rounded (relative error ≤ ulp).
    let one_minus_xi = 1.0 - xi;
    let (a, b) = if g >= 0.0 {
        ends_forward(g, xi, one_minus_xi)
    } else {
        // g < 0 is g > 0 mirrored: ξ → 1 − ξ, cos θ → −cos θ, so a and b swap.
        let (a_mirror, b_mirror) = ends_forward(-g, one_minus_xi, xi);
        (b_mirror, a_mirror)
    };
    // Mathematically a, b ≤ 2; clamp the rounding excess so that both stay in [0, 2].
    let a = a.min(2.0);
    let b = b.min(2.0);
    let cos_theta = if a <= 1.0 { 1.0 - a } else { b - 1.0 };
    HgCosSample {
        cos_theta,
        one_minus_cos: a,
        one_plus_cos: b,
        sin2_theta: a * b,
    }
}

/// The Henyey-Greenstein CDF, P(cos θ' ≤ cos θ): the ξ for which [`sample_hg_cos`] returns
/// `cos_theta`.
///
/// Computed as [`invert_hg_from_ends`]`(g, 1 − cos θ, 1 + cos θ)`; a few ulps relative.
/// Near a peak of g → ±1 the CDF is steeper than an f32 cos θ can resolve; invert the
/// sampler's distances with [`invert_hg_from_ends`] there.
///
/// # Edge cases
/// - Returns 0 at cos θ = −1 and 1 at cos θ = 1, for every g; g = 0 gives (1 + cos θ)/2.
/// - cos θ outside [−1, 1] is clamped (NaN is taken as 1, returning 1); g is clamped to
///   ±[`G_LIMIT`] (NaN → 0). The result is always in [0, 1].
///
/// See also [`sample_hg_cos`], [`invert_hg_from_ends`].
#[must_use]
pub fn invert_hg_cos(g: f32, cos_theta: f32) -> f32 {
    let c = clamp_cos(cos_theta);
    invert_hg_from_ends(g, 1.0 - c, 1.0 + c)
}

/// The Henyey-Greenstein CDF from the distances `one_minus_cos` = 1 − cos θ and
/// `one_plus_cos` = 1 + cos θ: the inverse of [`sample_hg_cos`] on its
/// [`HgCosSample`].
///
/// The textbook CDF `ξ = (1 − g²)/(2g)·(D^{−1/2} − (1 + g)^{−1})` divides by g; with
/// `(1 + g)² − D = 2g(1 + cos θ)` it becomes, without division by g,
/// `ξ = (1 − g)(1 + cos θ) / (√D·((1 + g) + √D))`, D as in [`hg_eval_from_ends`], and by
/// the mirror symmetry `1 − ξ = (1 + g)(1 − cos θ) / (√D·((1 − g) + √D))`. Every factor is
/// positive, so both are accurate to a few ulps relative for every g, including at both
/// peaks; the first is returned where it is ≤ ½, else 1 minus the second.
///
/// # Edge cases
/// - `one_plus_cos` = 0 gives 0, `one_minus_cos` = 0 gives 1 (when the other distance is
///   at least 1); g = 0 gives `one_plus_cos`/2 (or 1 − `one_minus_cos`/2 above ½).
/// - Distances outside [0, 2] are clamped (NaN → 0); g to ±[`G_LIMIT`] (NaN → 0). The
///   result is in [0, 1].
///
/// See also [`invert_hg_cos`], [`sample_hg_cos`].
#[must_use]
pub fn invert_hg_from_ends(g: f32, one_minus_cos: f32, one_plus_cos: f32) -> f32 {
    let g = clamp_g(g);
    let a = clamp_end(one_minus_cos);
    let b = clamp_end(one_plus_cos);
    let den = hg_denominator(g, a, b);
    let sqrt_den = libm::sqrtf(den);
    let xi = ((1.0 - g) * b) / (sqrt_den * ((1.0 + g) + sqrt_den));
    if xi <= 0.5 {
        xi
    } else {
        // Near 1, return 1 − (1 − ξ) from the mirrored form, which is accurate relative to
        // 1 − ξ: the result is then within about an ulp of the exact CDF absolutely.
        let one_minus_xi = ((1.0 + g) * a) / (sqrt_den * ((1.0 - g) + sqrt_den));
        (1.0 - one_minus_xi).max(0.0)
    }
}

/// A sampled propagation direction with its cosine to the incoming one and its pdf.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PhaseSample {
    /// The new propagation direction ω', unit within 1e-6.
    pub direction: Vec3,
    /// cos θ = ω·ω', as sampled (not recomputed from `direction`).
    pub cos_theta: f32,
    /// p(cos θ) per steradian, the density with which `direction` was drawn.
    pub pdf: f32,
}

/// A new propagation direction after scattering, drawn exactly from the Henyey-Greenstein
/// distribution around `incoming` (method §2).
///
/// cos θ from [`sample_hg_cos`]`(g, xi1)`, φ = 2π·`xi2` (sin φ, cos φ by [`sample_azimuth`]),
/// and in the frame (t, b, n) = [`crate::frame::Frame::from_direction_or_z`]`(incoming)` (Duff et al.
/// 2017) `ω' = sin θ·(cos φ·t + sin φ·b) + cos θ·n`, evaluated in the factored form of
/// [`crate::frame::spherical_around`] (no frame is built), with sin θ = √(sin²θ) from the
/// sampler's `a·b` (never √(1 − cos²θ)). `pdf` = [`hg_eval_from_ends`] of the sampler's
/// (1 − cos θ, 1 + cos θ): for g ≥ 0 this is bit for bit
/// [`hg_eval_one_minus_cos`]`(g, 1 − cos θ)`, accurate at the forward peak; for g < 0 it
/// uses 1 + cos θ, accurate at the backward peak.
///
/// |ω'| is within 1e-6 of 1 without renormalisation (measured: see `kernel/tests/phase.rs`)
/// when `incoming` is unit within [`crate::frame::UNIT_NORM2_TOLERANCE`].
///
/// # Edge cases
/// - `incoming` farther from unit than that tolerance is normalised first; zero, NaN or
///   infinite `incoming` is taken as +z.
/// - g, `xi1` as in [`sample_hg_cos`]; `xi2` clamped to [0, [`XI_MAX`]] (NaN → 0). g = 0
///   samples the sphere uniformly (pdf 1/(4π)); `xi1` = 0 gives ω' = −n exactly.
/// - Always finite.
///
/// See also [`hg_pdf`] (the pdf of a given direction) and [`sample_hg_cos`].
#[must_use]
pub fn sample_hg(g: f32, incoming: Vec3, xi1: f32, xi2: f32) -> PhaseSample {
    let s = sample_hg_cos(g, xi1);
    PhaseSample {
        direction: {
            let (sin_phi, cos_phi) = sample_azimuth(xi2);
            direction_from_cos(&s, incoming, sin_phi, cos_phi)
        },
        cos_theta: s.cos_theta,
        pdf: hg_eval_from_ends(g, s.one_minus_cos, s.one_plus_cos),
    }
}

/// The direction of [`sample_hg`] without its pdf, bit for bit: the walks' hot path,
/// which never needs the density of an exactly sampled phase function.
#[must_use]
#[inline]
pub fn scatter_hg(g: f32, incoming: Vec3, xi1: f32, xi2: f32) -> Vec3 {
    let (sin_phi, cos_phi) = sample_azimuth(xi2);
    scatter_hg_with_azimuth(g, incoming, xi1, sin_phi, cos_phi)
}

/// The direction of [`scatter_hg`] from a precomputed azimuth, `(sin_phi, cos_phi)` as
/// [`sample_azimuth`] or [`sample_azimuth_bits`] return it: bit for bit
/// `scatter_hg(g, incoming, xi1, xi2)` when `(sin_phi, cos_phi) = sample_azimuth(xi2)`.
///
/// For callers that draw the azimuth themselves, e.g. from raw generator bits with
/// [`sample_azimuth_bits`] (as [`HgScatter`] does). The pair is used as given: a pair off
/// the unit circle gives a direction off the unit sphere by as much.
///
/// See also [`scatter_hg`], [`isotropic_with_azimuth`].
#[must_use]
#[inline]
pub fn scatter_hg_with_azimuth(
    g: f32,
    incoming: Vec3,
    xi1: f32,
    sin_phi: f32,
    cos_phi: f32,
) -> Vec3 {
    direction_from_cos(&sample_hg_cos(g, xi1), incoming, sin_phi, cos_phi)
}

/// ω' = sin θ·(cos φ·t + sin φ·b) + cos θ·n around `incoming`, with (t, b, n) the frame of
/// [`crate::frame::Frame::from_direction_or_z`], evaluated without building it
/// ([`spherical_around`]).
#[inline]
fn direction_from_cos(s: &HgCosSample, incoming: Vec3, sin_phi: f32, cos_phi: f32) -> Vec3 {
    let n = unit_or_z(incoming);
    let sin_theta = libm::sqrtf(s.sin2_theta);
    spherical_around(n, s.cos_theta, sin_theta, sin_phi, cos_phi)
}

/// π/4 rounded to f32 (bits `0x3f490fdb`, 2.2e-8 above π/4).
const FRAC_PI_4: f32 = core::f32::consts::FRAC_PI_4;

/// `(sin φ, cos φ)` of a uniform azimuth φ = 2π·ξ, reduced to an octant without branches.
///
/// With w = 8ξ, octant k = ⌊w⌋ ∈ {0, …, 7} and u = w − k ∈ [0, 1) (both exact), the
/// angle inside the octant is x = (π/4)·v with v = u for even k and v = 1 − u for odd k
/// (exact on the 2⁻²⁴ grid of [`crate::rng::unit_f32`]); `libm::sinf(x)` then runs its
/// |x| ≤ π/4 kernel with no argument reduction, cos x = √(1 − sin²x) ≥ 1/√2 (no
/// cancellation: 1 − sin²x ≥ ½), and φ = kπ/4 + (π/4)u follows from the
/// exact symmetries of the octants: swap sine and cosine for k ∈ {1, 2, 5, 6}, negate the
/// sine for k ≥ 4 and the cosine for k ∈ {2, 3, 4, 5}. The only rounding before sincosf
/// is that of (π/4)·v (≤ 3e-8 in angle, where 2π·ξ in f32 rounds by up to 2.4e-7), so
/// both values are within about 2 ulps of sin 2πξ and cos 2πξ (measured over every third
/// ξ of the 2⁻²⁴ grid: 1.2e-7 absolute; the old 2π·ξ in f32 alone rounded φ by up to
/// 2.4e-7), and |sin² + cos² − 1| ≤ 1e-7.
///
/// # Edge cases
/// - ξ is clamped to [0, [`XI_MAX`]] (NaN → 0): ξ = 0 gives exactly (0, 1); ξ = ¼, ½, ¾
///   give exactly (1, 0), (0, −1), (−1, 0) up to the sign of the zero.
/// - Always finite, |sin φ|, |cos φ| ≤ 1.
///
/// See also [`sample_isotropic`] and [`sample_hg`], which use it for their azimuth.
#[must_use]
#[inline]
pub fn sample_azimuth(xi: f32) -> (f32, f32) {
    let w = 8.0 * clamp_xi(xi);
    // 0 ≤ w < 8, so the truncation is the floor and k ≤ 7; u = w − k is exact.
    let k = w as u32;
    azimuth_in_octant(k, w - k as f32)
}

/// [`sample_azimuth`] of ξ = m·2⁻²⁴ from its 24-bit integer m (`bits & 0xffffff`; higher
/// bits are ignored), bit for bit: the octant is k = m >> 21 and u = (m mod 2²¹)·2⁻²¹,
/// both exact, with no float-to-integer conversion. For the walks, which hold the raw
/// generator output (m is what [`crate::rng::unit_f32`] scales by 2⁻²⁴).
///
/// See also [`sample_azimuth`].
#[must_use]
#[inline]
pub fn sample_azimuth_bits(bits: u32) -> (f32, f32) {
    let m = bits & 0x00ff_ffff;
    let k = m >> 21;
    let r = m & 0x001f_ffff;
    // v = u = r·2⁻²¹ for even k and 1 − u = (2²¹ − r)·2⁻²¹ for odd k, formed in integers:
    // 2²¹ − r = (r ^ (2²¹ − 1)) + 1. The same values as azimuth_in_octant's float form
    // (both exact), and r < 2²² converts exactly through i32 (one instruction on x86).
    let odd = k & 1;
    let r_v = (r ^ (0u32.wrapping_sub(odd) & 0x001f_ffff)) + odd;
    octant_from_v(k, r_v as i32 as f32 * (1.0 / 2_097_152.0))
}

/// (sin φ, cos φ) for φ = (π/4)(k + u), k ∈ {0, …, 7}, u ∈ [0, 1) (see [`sample_azimuth`]).
#[inline]
fn azimuth_in_octant(k: u32, u: f32) -> (f32, f32) {
    // v = u for even k, 1 − u for odd k, as j + (1 − 2j)·u with j ∈ {0, 1}: exact products.
    let j = (k & 1) as f32;
    octant_from_v(k, j + (1.0 - 2.0 * j) * u)
}

/// (sin φ, cos φ) for octant k and x = (π/4)·v, v ∈ [0, 1] (see [`sample_azimuth`]).
#[inline]
fn octant_from_v(k: u32, v: f32) -> (f32, f32) {
    // 0 ≤ x ≤ π/4: sinf runs its kernel without argument reduction, and cos x ≥ 1/√2 is
    // √(1 − sin²x) without cancellation (1 − s² ≥ ½), at about half the cost of sincosf.
    let s = libm::sinf(FRAC_PI_4 * v);
    let c = libm::sqrtf(1.0 - s * s);
    let (s, c) = (s.to_bits(), c.to_bits());
    // Swap for k ∈ {1, 2, 5, 6}, i.e. bit 0 of (k + 1)/2; by masks, not branches (the
    // octant is random, a branch on it mispredicts half the time).
    let swap = 0u32.wrapping_sub(((k + 1) >> 1) & 1);
    let sin_bits = (s & !swap) | (c & swap);
    let cos_bits = (c & !swap) | (s & swap);
    // Signs: sin φ < 0 for k ≥ 4, cos φ < 0 for k ∈ {2, 3, 4, 5}, i.e. bit 0 of (k + 2)/4.
    let sin_sign = (k >> 2) << 31;
    let cos_sign = (((k + 2) >> 2) & 1) << 31;
    (
        f32::from_bits(sin_bits ^ sin_sign),
        f32::from_bits(cos_bits ^ cos_sign),
    )
}

/// A uniformly distributed direction on the unit sphere (pdf 1/(4π) per steradian):
/// `(sin θ cos φ, sin θ sin φ, cos θ)` with cos θ = 2ξ₁ − 1, sin θ = √((2ξ₁)·(2(1 − ξ₁)))
/// and (sin φ, cos φ) = [`sample_azimuth`]`(ξ₂)`.
///
/// This is Henyey-Greenstein sampling at g = 0 exactly, without the frame: at g = 0 the
/// scattered direction does not depend on the incoming one, and [`sample_hg_cos`]`(0, ξ₁)`
/// returns exactly this cos θ and sin²θ, so the result equals
/// [`scatter_hg`]`(0.0, Vec3::Z, ξ₁, ξ₂)` (the frame around +z is the identity; the
/// frame's products with zero can only change the sign of a zero component). The
/// walks take this path only when g is exactly 0 (±0.0): for any g ≠ 0, however small,
/// the HG density differs from uniform (by 3g·cos θ to first order), so no threshold is
/// used.
///
/// |ω'| is within 1e-6 of 1. ξ₁, ξ₂ are clamped to [0, [`XI_MAX`]] (NaN → 0); ξ₁ = 0
/// gives exactly −z. Always finite.
///
/// See also [`sample_azimuth`], [`scatter_hg`].
#[must_use]
#[inline]
pub fn sample_isotropic(xi1: f32, xi2: f32) -> Vec3 {
    let (sin_phi, cos_phi) = sample_azimuth(xi2);
    isotropic_with_azimuth(xi1, sin_phi, cos_phi)
}

/// [`sample_isotropic`] from a precomputed azimuth (see [`scatter_hg_with_azimuth`]): bit
/// for bit `sample_isotropic(xi1, xi2)` when `(sin_phi, cos_phi) = sample_azimuth(xi2)`.
///
/// cos θ = 2ξ₁ − 1 is formed directly: at g = 0 [`sample_hg_cos`] returns 1 − a for
/// ξ₁ ≥ ½ and b − 1 below, and both equal 2ξ₁ − 1 (for ξ₁ ≥ ½, 1 − ξ₁ and 2ξ₁ − 1 are exact
/// by Sterbenz's lemma). `xi1` is clamped as in [`sample_isotropic`].
#[must_use]
#[inline]
pub fn isotropic_with_azimuth(xi1: f32, sin_phi: f32, cos_phi: f32) -> Vec3 {
    let xi1 = clamp_xi(xi1);
    // a = 1 − cos θ = 2(1 − ξ), b = 1 + cos θ = 2ξ, as in sample_hg_cos at g = 0.
    let a = 2.0 * (1.0 - xi1);
    let b = 2.0 * xi1;
    let sin_theta = libm::sqrtf(a * b);
    Vec3::new(sin_theta * cos_phi, sin_theta * sin_phi, b - 1.0)
}

/// The density per steradian with which [`sample_hg`] draws `outgoing` around `incoming`:
/// p(cos θ), cos θ = ω·ω'.
///
/// The value is [`hg_eval`]`(g, ω·ω')`, but computed from the chords
/// `1 − cos θ = |ω − ω'|²/2` and `1 + cos θ = |ω + ω'|²/2` through
/// [`hg_eval_from_ends`]: for near-unit vectors (|ω|² = 1 + 2δ) the chord carries the norm
/// error only to second order, (δ − δ')²/2, where the dot product carries δ + δ' in full,
/// so the pdf stays accurate at the peaks of g → ±1, where an f32 dot product cannot
/// resolve the angle.
///
/// # Edge cases
/// - Each vector farther from unit than [`crate::frame::UNIT_NORM2_TOLERANCE`] is
///   normalised first; zero, NaN or infinite vectors are taken as +z.
/// - g clamped to ±[`G_LIMIT`] (NaN → 0). Always finite and positive.
///
/// See also [`sample_hg`], [`hg_eval`].
#[must_use]
pub fn hg_pdf(g: f32, incoming: Vec3, outgoing: Vec3) -> f32 {
    let w = unit_or_z(incoming);
    let w_out = unit_or_z(outgoing);
    let minus = w - w_out;
    let plus = w + w_out;
    hg_eval_from_ends(g, 0.5 * minus.dot(minus), 0.5 * plus.dot(plus))
}

/// Henyey-Greenstein scattering for one medium, with everything that depends only on g
/// computed once: the walks' per-event sampler.
///
/// [`HgScatter::scatter_bits`] draws the new direction from one raw 64-bit generator
/// output and gives exactly what [`scatter_hg`] gives for the two unit floats of
/// [`crate::rng::unit_f32_pair`] (bit for bit), or, when g is exactly 0,
/// [`sample_isotropic`] of them (the same distribution, no frame). What it saves per event:
/// the clamps of g and ξ, the terms 1 ± |g|, the sign test of g, the subtraction 1 − ξ
/// (formed exactly in integers) and the float-to-integer step of the azimuth.
///
/// See also [`scatter_hg`], [`sample_isotropic`], [`sample_azimuth_bits`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HgScatter {
    /// g clamped as in [`sample_hg_cos`].
    g: f32,
    /// |g|, 1 − |g| and 1 + |g|: the forward sampler's constants.
    h: f32,
    one_minus_h: f32,
    one_plus_h: f32,
}

impl HgScatter {
    /// The sampler for anisotropy `g`, clamped to ±[`G_LIMIT`] (NaN → 0) as everywhere in
    /// this module.
    #[must_use]
    #[inline]
    pub fn new(g: f32) -> Self {
        let g = clamp_g(g);
        // For g ≥ 0 (−0.0 included) sample_hg_cos runs ends_forward(g, …), else
        // ends_forward(−g, …) mirrored: h is the g that ends_forward sees.
        let h = if g >= 0.0 { g } else { -g };
        Self {
            g,
            h,
            one_minus_h: 1.0 - h,
            one_plus_h: 1.0 + h,
        }
    }

    /// The clamped g.
    #[must_use]
    pub fn g(&self) -> f32 {
        self.g
    }

    /// Whether g is exactly 0 (±0.0), where [`HgScatter::scatter_bits`] samples the sphere
    /// uniformly without looking at the incoming direction.
    #[must_use]
    pub fn is_isotropic(&self) -> bool {
        self.g == 0.0
    }

    /// The new propagation direction after scattering from `incoming`, from one 64-bit
    /// generator output `bits`: ξ₁ = (bits >> 40)·2⁻²⁴ (cos θ) and ξ₂ = the top 24 bits of
    /// the low half (the azimuth), the pair of [`crate::rng::unit_f32_pair`].
    ///
    /// For g ≠ 0 this is bit for bit `scatter_hg(g, incoming, ξ₁, ξ₂)`; for g = 0 (exactly)
    /// it is `sample_isotropic(ξ₁, ξ₂)`, which has the same (uniform) distribution and
    /// ignores `incoming`. Always finite; unit within 1e-6 when `incoming` is unit within
    /// [`crate::frame::UNIT_NORM2_TOLERANCE`] (otherwise normalised first, as in
    /// [`scatter_hg`]).
    #[must_use]
    // Always: left to itself the compiler calls it out of line from the walk loop, passing
    // the directions through the stack (17 instructions an event more, measured).
    #[inline(always)]
    pub fn scatter_bits(&self, incoming: Vec3, bits: u64) -> Vec3 {
        // m < 2²⁴ and 2²⁴ − m ≤ 2²⁴ convert exactly through i32 (one instruction on x86).
        let m = (bits >> 40) as i32;
        let (sin_phi, cos_phi) = sample_azimuth_bits((bits as u32) >> 8);
        // ξ = m·2⁻²⁴ and 1 − ξ = (2²⁴ − m)·2⁻²⁴, both exact (as 1.0 − ξ is on the grid).
        let xi = m as f32 * (1.0 / 16_777_216.0);
        if self.g == 0.0 {
            return isotropic_with_azimuth(xi, sin_phi, cos_phi);
        }
        let one_minus_xi = (0x0100_0000 - m) as f32 * (1.0 / 16_777_216.0);
        let (a, b) = if self.g >= 0.0 {
            self.ends_forward(xi, one_minus_xi)
        } else {
            let (a_mirror, b_mirror) = self.ends_forward(one_minus_xi, xi);
            (b_mirror, a_mirror)
        };
        let a = a.min(2.0);
        let b = b.min(2.0);
        let s = HgCosSample {
            cos_theta: if a <= 1.0 { 1.0 - a } else { b - 1.0 },
            one_minus_cos: a,
            one_plus_cos: b,
            sin2_theta: a * b,
        };
        direction_from_cos(&s, incoming, sin_phi, cos_phi)
    }

    /// [`ends_forward`] with the constants of h precomputed: the same operations in the
    /// same order, hence the same bits.
    #[inline]
    fn ends_forward(&self, x: f32, y: f32) -> (f32, f32) {
        let hx = self.h * x;
        let d = self.one_minus_h + 2.0 * hx;
        let s = self.one_minus_h / d;
        let t = self.one_plus_h / d;
        let a = (2.0 * y * s) * (s * (1.0 + hx));
        let b = (2.0 * x * t) * (t * (self.one_minus_h + hx));
        (a, b)
    }
}
