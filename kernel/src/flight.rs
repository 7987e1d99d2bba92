//! Free flight between events in a homogeneous medium (method §3): exponential distances.

/// Samples a free-flight distance `t = −ln(1 − ξ)/σt` for ξ in [0, 1), computed as
/// `−log1p(−ξ)/σt`.
///
/// `1 − ξ` lies in (0, 1] for ξ in [0, 1), so t is finite and ≥ 0 (t = 0 at ξ = 0; at the
/// largest f32 below 1, t = 24 ln 2 / σt ≈ 16.6/σt). ξ outside [0, 1) is clamped into it
/// (NaN → 0); `sigma_t` must be > 0 (a valid `Medium` guarantees it), otherwise the
/// result is `f32::MAX` (no interaction: the flight leaves any finite medium).
///
/// See also [`transmittance`] and [`free_flight_pdf`].
#[must_use]
#[inline]
pub fn sample_free_flight(sigma_t: f32, xi: f32) -> f32 {
    if !(sigma_t > 0.0) {
        return f32::MAX;
    }
    // ln(1 − ξ) as log1p(−ξ): exact to an ulp for small ξ, where 1 − ξ would round.
    let xi = if xi > 0.0 {
        if xi < 1.0 {
            xi
        } else {
            1.0 - f32::EPSILON * 0.5
        }
    } else {
        0.0
    };
    // On the 2⁻²⁴ grid of `rng::unit_f32` (and for every ξ ≥ ½, by Sterbenz) 1 − ξ is exact,
    // and libm's logf of it is as accurate as log1pf(−ξ) (< 1 ulp) at half the cost. Off
    // the grid 1 − ξ rounds, which would lose the digits of a small ξ: use log1pf there.
    let u = 1.0 - xi;
    let log_u = if 1.0 - u == xi {
        libm::logf(u)
    } else {
        libm::log1pf(-xi)
    };
    let t = -log_u / sigma_t;
    if t < f32::MAX {
        t + 0.0
    } else {
        f32::MAX
    }
}

/// [`sample_free_flight`] of the unit float of a raw 32-bit generator output, bit for bit:
/// `sample_free_flight(sigma_t, rng::unit_f32_from_bits(bits))`, the walks' hot path.
///
/// With m = `bits >> 8`, 1 − ξ = (2²⁴ − m)·2⁻²⁴ is formed exactly in integers, in
/// [2⁻²⁴, 1], and t = −logf(1 − ξ)/σt: no clamp and no exactness test are needed. t is
/// finite and ≥ 0 (+0.0 at m = 0, 24 ln 2/σt at m = 2²⁴ − 1); `sigma_t` as in
/// [`sample_free_flight`] (not > 0 → `f32::MAX`, and a result that would overflow is
/// `f32::MAX`).
///
/// See also [`sample_free_flight`], [`crate::rng::unit_f32_from_bits`].
#[must_use]
#[inline]
pub fn sample_free_flight_bits(sigma_t: f32, bits: u32) -> f32 {
    if !(sigma_t > 0.0) {
        return f32::MAX;
    }
    // 2²⁴ − m ∈ [1, 2²⁴] converts exactly through i32 (one instruction on x86).
    let one_minus_xi = (0x0100_0000 - (bits >> 8)) as i32 as f32 * (1.0 / 16_777_216.0);
    let t = -libm::logf(one_minus_xi) / sigma_t;
    if t < f32::MAX {
        t + 0.0
    } else {
        f32::MAX
    }
}

/// Transmittance `T(t) = exp(−σt t)` for σt ≥ 0, in [0, 1]; 1 at t ≤ 0 (NaN t → 1) and
/// at σt = 0 (t = ∞ included: no extinction at any distance), 0 for σt > 0 and t = ∞.
#[must_use]
pub fn transmittance(sigma_t: f32, t: f32) -> f32 {
    if !(t > 0.0) || sigma_t == 0.0 {
        return 1.0;
    }
    libm::expf(-sigma_t * t)
}

/// Density of the sampled distance, `pdf(t) = σt exp(−σt t)` [1/length]; 0 for t < 0.
#[must_use]
pub fn free_flight_pdf(sigma_t: f32, t: f32) -> f32 {
    if t < 0.0 {
        return 0.0;
    }
    sigma_t * transmittance(sigma_t, t)
}

/// The ξ that [`sample_free_flight`] maps to `t`: the CDF `1 − exp(−σt t)`, via expm1 so
/// that short flights keep their digits. In [0, 1]; 0 for t ≤ 0.
#[must_use]
pub fn invert_free_flight(sigma_t: f32, t: f32) -> f32 {
    if !(t > 0.0) {
        return 0.0;
    }
    -libm::expm1f(-sigma_t * t)
}
