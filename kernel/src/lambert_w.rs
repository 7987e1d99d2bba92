//! The Wright omega function ω(c), the solution x > 0 of x + ln x = c, and the principal
//! branch W₀ of Lambert's W on [0, ∞) (SPEC §5: the exact inversion of the dipole's radial
//! CDF is solved in this log domain so that large σtr·z cannot overflow).
//!
//! Method: a closed-form initial guess followed by a fixed number of high-order
//! corrections (no data-dependent loop), after Lawrence, Corless and Jeffrey, "Algorithm
//! 917: Complex double-precision evaluation of the Wright ω function", ACM TOMS 38(3),
//! 2012, restricted to the real line:
//!
//! * c < −40: ω(c) = e^c (1 − e^c + …) and e^c < 2⁻⁵⁷, so ω(c) = e^c to rounding.
//! * −40 ≤ c ≤ 1 (so ω(c) ≤ 1): the guess is the series of ω about −∞ (c ≤ −2) or about
//!   c = 1 (−2 < c ≤ 1); it is refined by two Halley steps on x·eˣ = e^c. Working with
//!   x·eˣ rather than x + ln x keeps the residual free of the cancellation between ln x and
//!   c, so the result carries the full relative precision of e^c.
//! * c > 1: the guess is the asymptotic series c − ln c + ln c / c + ln c (ln c − 2)/(2c²);
//!   it is refined by two steps of the quartic iteration of Fritsch, Shafer and Crowley
//!   (CACM 16(2), 1973) on x + ln x = c.
//!
//! Every step is a `libm` call or a plain arithmetic operation (SPEC §8), so the result is
//! bit-identical on every target. Accuracy (tested against 50-digit references in
//! `kernel/tests/dipole.rs`, and measured on 24 000 random c): within 2.4 ulp for
//! c ∈ [−708, f64::MAX].

/// Halley steps for −40 ≤ c ≤ 1 (each roughly triples the number of correct digits; the
/// worst initial guess, at c = −2, is 4.4 % off). Two reach the final accuracy: measured
/// against mpmath at 3,000 of the 12,264 c where two and three steps differ (a dense grid
/// of [−45, 15] and a log grid up to 1e308), at most 2.4 ulp with two steps of either kind
/// and 2.0 with three.
const HALLEY_STEPS: usize = 2;
/// Fritsch–Shafer–Crowley steps for c > 1 (each quadruples the number of correct digits;
/// the worst initial guess, near c = 1.26, is 4.5 % off). Two reach the final accuracy
/// (measured with the Halley steps above).
const FSC_STEPS: usize = 2;
/// Below this, ω(c) = e^c to within rounding (the first correction, −e^{2c}, is relative
/// e^c < 4.3e−18 < 2⁻⁵⁴).
const EXP_ONLY_BELOW: f64 = -40.0;

/// The Wright omega function: the unique x > 0 with x + ln x = c, i.e. ω(c) = W₀(e^c).
///
/// Total on f64:
/// * finite c: ω(c) > 0, within a few ulp of the exact value, for c ≥ −708 (where e^c is
///   normal). Below, ω(c) = e^c is subnormal and has the absolute precision of a
///   subnormal; for c < −745.13 it underflows to `0.0`.
/// * ω(−∞) = 0, ω(+∞) = +∞, ω(NaN) = NaN.
///
/// For large c, ω(c) ≈ c − ln c; for c → −∞, ω(c) ≈ e^c. See also [`lambert_w0`].
#[must_use]
pub fn wright_omega(c: f64) -> f64 {
    if c.is_nan() {
        return f64::NAN;
    }
    if c > 1.0 {
        if c == f64::INFINITY {
            return f64::INFINITY;
        }
        // Asymptotic series of ω about +∞ (exact at c = 1, at most 4.5 % off, near c = 1.26).
        let l = libm::log(c);
        let mut w = c - l + l / c + l * (l - 2.0) / (2.0 * c * c);
        for _ in 0..FSC_STEPS {
            w = fsc_step(w, c);
        }
        return w;
    }
    let e = libm::exp(c); // 0 for c < −745.13 (and for c = −∞)
    if c < EXP_ONLY_BELOW {
        return e;
    }
    halley_product(initial_guess_small(c, e), e)
}

/// Lambert's W on its principal branch for x ≥ 0: the w ≥ 0 with w·e^w = x.
///
/// Computed as the root of w·e^w = x directly for x ≤ e (so that small x keep their full
/// relative precision) and as ω(ln x) (see [`wright_omega`]) above, where ln x cannot
/// overflow. W₀(0) = 0, W₀(+∞) = +∞; x < 0 (where W₀ is only defined down to −1/e, and
/// not through the log domain) and NaN return NaN.
#[must_use]
pub fn lambert_w0(x: f64) -> f64 {
    if !(x >= 0.0) {
        return f64::NAN;
    }
    if x == 0.0 {
        return 0.0;
    }
    let c = libm::log(x);
    if c > 1.0 {
        return wright_omega(c);
    }
    if c < EXP_ONLY_BELOW {
        return x;
    }
    halley_product(initial_guess_small(c, x), x)
}

/// Initial guess of ω(c) for −40 ≤ c ≤ 1, where e = e^c.
fn initial_guess_small(c: f64, e: f64) -> f64 {
    if c <= -2.0 {
        // Series about −∞: ω = e − e² + (3/2) e³ − (8/3) e⁴ + …; relative error < 0.6 %
        // for e ≤ e⁻².
        e * (1.0 - e * (1.0 - 1.5 * e))
    } else {
        // Series about c = 1 (Lawrence et al. 2012): 4.4 % off at c = −2.
        let t = c - 1.0;
        1.0 + t
            * (1.0 / 2.0
                + t * (1.0 / 16.0
                    + t * (-1.0 / 192.0 + t * (-1.0 / 3072.0 + t * (13.0 / 61440.0)))))
    }
}

/// Halley's method on f(w) = w·e^w − e for w in [0, 1] (e ≤ e¹), a fixed number of steps.
fn halley_product(mut w: f64, e: f64) -> f64 {
    for _ in 0..HALLEY_STEPS {
        let ew = libm::exp(w);
        let f = w * ew - e;
        let wp1 = w + 1.0;
        // w_{n+1} = w − f / (e^w (w + 1) − (w + 2) f / (2 (w + 1))).
        let denom = ew * wp1 - (w + 2.0) * f / (2.0 * wp1);
        w -= f / denom;
    }
    // A step can only undershoot below 0 from a far guess; the guesses above are close.
    // Clamp anyway so the contract ω > 0 (or 0 on underflow) cannot break silently.
    if w < 0.0 {
        0.0
    } else {
        w
    }
}

/// One Fritsch–Shafer–Crowley step for x + ln x = c (x > 0): error O(r⁴).
fn fsc_step(w: f64, c: f64) -> f64 {
    let r = c - w - libm::log(w);
    let wp1 = 1.0 + w;
    // With k = r/(1 + w) and q' = q/(1 + w) = 2 (1 + w + 2r/3), the step
    // w (1 + k (q − r)/(q − 2r)) reads w (1 + k (1 + k/(q' − 2k))): dividing by 1 + w
    // keeps q from overflowing for w > 1e154, and the form 1 + k/(q' − 2k) stays exact
    // when q' itself overflows (w > f64::MAX/2, where the correction is 0).
    let k = r / wp1;
    let q = 2.0 * (wp1 + (2.0 / 3.0) * r);
    w * (1.0 + k * (1.0 + k / (q - 2.0 * k)))
}
