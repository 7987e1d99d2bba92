//! The Wright omega function ω(c), the solution x > 0 of x + ln x = c, and the principal
//! branch W₀ of Lambert's W on [0, ∞) (method §5: the exact inversion of the dipole's radial
//! CDF is solved in this log domain so that large σtr·z cannot overflow).
//!
//! Method: a closed-form initial guess followed by a fixed number of high-order
//! corrections (no data-dependent loop), after Lawrence, Corless and Jeffrey, "Algorithm
//! 917: Complex double-precision evaluation of the Wright ω function", ACM TOMS 38(3),
//! 2012, restricted to the real line:
//!
//! * c < −40: ω(c) = e^c (1 − e^c + …) and e^c < 2⁻⁵⁷, so ω(c) = e^c to rounding.
//! * −40 ≤ c ≤ 1 (so ω(c) ≤ 1): ω(c) = W₀(e^c).
//! * W₀(x) for e^−40 ≤ x ≤ 64 (W₀ up to 3.2): a rational guess in x (minimax fits, one
//!   on [0, e] and one on [e, 64], within 2.5e−6 relative) refined by one Halley step on
//!   w·eʷ = x. From a guess ε off, Halley's step leaves about ½ε³ (8e−18 here), so one step
//!   reaches the rounding floor. Working with w·eʷ rather than w + ln w keeps the residual
//!   free of the cancellation between ln w and ln x, so the result carries the full
//!   relative precision of x, and no logarithm is taken: W₀ of an x the caller already
//!   holds (as the dipole's sampler does) costs one `exp`. Above 64, W₀(x) = ω(ln x).
//! * c > 1: the guess is the asymptotic series c − ln c + ln c / c + ln c (ln c − 2)/(2c²);
//!   it is refined by two steps of the quartic iteration of Fritsch, Shafer and Crowley
//!   (CACM 16(2), 1973) on x + ln x = c.
//!
//! Every step is a `libm` call or a plain arithmetic operation (method §8), so the result is
//! bit-identical on every target. Accuracy, against 50-digit references (mpmath): W₀(x)
//! within 1.4 ulp on 220 000 x in (0, 64] (dense, uniform and log-spaced down to e^−40);
//! ω(c) within 1.8 ulp on 150 000 c in [−708, 50], and within 2.4 ulp up to f64::MAX
//! (`kernel/tests/dipole.rs` checks the references it carries to 4 ulp). The rational
//! guesses are fitted by `spec-tests/reference/fit_lambert_guess.py`.

/// Fritsch–Shafer–Crowley steps for c > 1 (each quadruples the number of correct digits;
/// the worst initial guess, near c = 1.26, is 4.5 % off). Two reach the final accuracy.
const FSC_STEPS: usize = 2;
/// Below this, ω(c) = e^c to within rounding (the first correction, −e^{2c}, is relative
/// e^c < 4.3e−18 < 2⁻⁵⁴).
const EXP_ONLY_BELOW: f64 = -40.0;
/// e^−40 rounded up (`EXP_ONLY_BELOW` for [`lambert_w0`]'s x): below it W₀(x) = x to
/// within rounding.
const IDENTITY_BELOW: f64 = 4.248_354_255_291_589e-18;
/// The rational guess W₀(x) ≈ x·P(x)/Q(x), P = 1 + p₁x + p₂x² + p₃x³ and
/// Q = 1 + q₁x + q₂x² + q₃x³, on 0 ≤ x ≤ e: a minimax fit of the relative error (Lawson
/// iterations on 4 300 points of [0, e]), at most 2.48e−6 relative. P/Q → 1 as x → 0, so
/// the guess keeps full relative precision for small x. Every coefficient is positive:
/// no cancellation.
const GUESS_P: [f64; 3] = [
    2.120_337_732_498_698_7,
    0.774_484_815_201_72,
    0.014_605_037_718_458_669,
];
const GUESS_Q: [f64; 3] = [
    3.120_215_660_230_652,
    2.397_494_469_470_279,
    0.375_496_230_160_478_2,
];
/// The upper end of the second rational guess, W₀(x) ≈ P(x)/Q(x) on e < x ≤ 64
/// (W₀ from 1 to 3.2): degree 4 over degree 4 (Q = 1 + q₁x + …, every coefficient
/// positive), fitted as [`GUESS_P`] is, at most 1.05e−6 relative. Above 64
/// (c = ln x > 4.16), ω(ln x).
const RATIONAL_ABOVE_E_MAX: f64 = 64.0;
const GUESS_ABOVE_E_P: [f64; 5] = [
    0.053_457_842_678_417_71,
    0.822_565_465_155_617_9,
    0.248_748_216_508_900_3,
    0.011_228_960_875_577_955,
    6.424_635_152_042_703e-5,
];
const GUESS_ABOVE_E_Q: [f64; 4] = [
    0.867_750_930_274_342_7,
    0.125_584_926_549_578_04,
    0.003_439_551_069_370_893_5,
    1.191_184_301_648_648e-5,
];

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
    w0_below_e(e)
}

/// Lambert's W on its principal branch for x ≥ 0: the w ≥ 0 with w·e^w = x.
///
/// Computed as the root of w·e^w = x directly for x ≤ 64 (a rational guess and one Halley
/// step; small x keep their full relative precision, and no logarithm is taken) and as
/// ω(ln x) (see [`wright_omega`]) above, where ln x cannot overflow. W₀(0) = 0,
/// W₀(+∞) = +∞; x < 0 (where W₀ is only defined down to −1/e, and not through the log
/// domain) and NaN return NaN.
#[must_use]
pub fn lambert_w0(x: f64) -> f64 {
    if !(x >= 0.0) {
        return f64::NAN;
    }
    if x > core::f64::consts::E {
        return if x <= RATIONAL_ABOVE_E_MAX {
            w0_above_e(x)
        } else {
            wright_omega(libm::log(x))
        };
    }
    if x < IDENTITY_BELOW {
        return x; // 0 included
    }
    w0_below_e(x)
}

/// W₀(x) for e^−40 ≤ x ≤ e: the rational guess [`GUESS_P`]/[`GUESS_Q`], then one Halley
/// step.
fn w0_below_e(x: f64) -> f64 {
    let x2 = x * x;
    let p = (1.0 + GUESS_P[0] * x) + x2 * (GUESS_P[1] + GUESS_P[2] * x);
    let q = (1.0 + GUESS_Q[0] * x) + x2 * (GUESS_Q[1] + GUESS_Q[2] * x);
    halley_step(x * p / q, x)
}

/// W₀(x) for e < x ≤ [`RATIONAL_ABOVE_E_MAX`]: the rational guess
/// [`GUESS_ABOVE_E_P`]/[`GUESS_ABOVE_E_Q`], then one Halley step.
fn w0_above_e(x: f64) -> f64 {
    let x2 = x * x;
    let x4 = x2 * x2;
    let [p0, p1, p2, p3, p4] = GUESS_ABOVE_E_P;
    let [q1, q2, q3, q4] = GUESS_ABOVE_E_Q;
    let p = (p0 + p1 * x) + x2 * (p2 + p3 * x) + x4 * p4;
    let q = (1.0 + q1 * x) + x2 * (q2 + q3 * x) + x4 * q4;
    halley_step(p / q, x)
}

/// One Halley step on f(w) = w·eʷ − x from a guess w > 0 within 1e−5 of the root (so the
/// step lands within rounding of it, and cannot leave (0, ∞)):
/// w − f / (eʷ(w + 1) − (w + 2) f / (2(w + 1))), written with one division. Working with
/// w·eʷ rather than w + ln w keeps the residual free of the cancellation between ln w and
/// ln x.
fn halley_step(w: f64, x: f64) -> f64 {
    let ew = libm::exp(w);
    let f = w * ew - x;
    let wp1 = w + 1.0;
    let stepped = w - (2.0 * wp1 * f) / (2.0 * ew * wp1 * wp1 - (w + 2.0) * f);
    // Clamp anyway, so that the contract W₀(x) > 0 for x > 0 cannot break silently.
    if stepped > 0.0 {
        stepped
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
