//! The error budget of every kernel function in the golden tables (`tests/goldens.rs`),
//! in the manner of libm's precision table: function → how the error is measured, its
//! largest allowed value, and a one-line reason.
//!
//! The references (`reference/generate_goldens.py`, mpmath at 60 digits) are computed at
//! the exact binary inputs, so a budget covers the kernel's own rounding: for media, the
//! rounding of the derived quantities to f32 (6e-8 relative each) and how the function
//! amplifies it; for the f64 dipole functions, f64 rounding only. `measured` is the worst
//! error over the tables when the budget was set (see `goldens.rs`, which prints the
//! current worst errors with `--nocapture`); each budget leaves a margin of 1.5–4× over
//! it, so that a change that costs an ulp or two is seen, and one that costs digits fails.

/// How an error is measured against a reference `want`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Measure {
    /// |got − want| / |want|; a reference of 0 must be met exactly.
    Relative,
    /// |got − want| / max(|want|, floor): relative above the floor, absolute below it.
    RelativeAbove(f64),
    /// |got − want|.
    Absolute,
}

/// One function's budget.
#[derive(Clone, Copy, Debug)]
pub struct Budget {
    /// The function (or a field of its result) as the tables name it.
    pub function: &'static str,
    /// How the error is measured.
    pub measure: Measure,
    /// The largest allowed error.
    pub max: f64,
    /// The worst error measured when the budget was set.
    pub measured: f64,
    /// Why the budget is what it is.
    pub why: &'static str,
}

impl Budget {
    /// The error of `got` against the reference `want`, per [`Budget::measure`]. NaN, or
    /// an infinity that the reference does not have, is an infinite error.
    #[must_use]
    pub fn error(&self, got: f64, want: f64) -> f64 {
        if got == want {
            return 0.0;
        }
        if !got.is_finite() || !want.is_finite() {
            return f64::INFINITY;
        }
        let diff = (got - want).abs();
        match self.measure {
            Measure::Relative => {
                if want == 0.0 {
                    f64::INFINITY
                } else {
                    diff / want.abs()
                }
            }
            Measure::RelativeAbove(floor) => diff / want.abs().max(floor),
            Measure::Absolute => diff,
        }
    }
}

use Measure::{Absolute, Relative, RelativeAbove};

/// 2⁻²⁴, half an f32 ulp at 1: the relative error of one correct f32 rounding.
const HALF_ULP_F32: f64 = 5.960_464_477_539_063e-8;

/// Every budget, by function. `tests/goldens.rs` fails if a table uses a function missing
/// here or if a budget is not used by any table.
pub const BUDGETS: &[Budget] = &[
    // ---- method §1: media (derived in f64, stored as f32) ----
    Budget {
        function: "medium.derived",
        measure: Relative,
        max: 1.0 * HALF_ULP_F32 + 1e-15,
        measured: 4.7e-8,
        why: "σt, α, σs', σt', α', ℓ', σtr: computed in f64 from the f32 inputs and rounded once to f32 (≤ ½ ulp)",
    },
    Budget {
        function: "medium.rounded_twice",
        measure: Relative,
        max: 2.0 * HALF_ULP_F32 + 1e-15,
        measured: 6.2e-8,
        why: "ℓ = 1/σt and D = ℓ'/3 are computed from the already rounded f32 σt and ℓ': two roundings",
    },
    Budget {
        function: "medium.boundary_a",
        measure: Relative,
        max: 3e-6,
        measured: 4.3e-7,
        why: "A = (1 + F)/(1 − F) from the f32-rounded F_dr: amplifies its ½ ulp by 2F/(1 − F²), 40× at F = 0.976 (η = 3.5)",
    },
    // ---- method §2: Henyey-Greenstein ----
    Budget {
        function: "hg_eval",
        measure: Relative,
        max: 5e-7,
        measured: 1.7e-7,
        why: "p from the f32 cos: D = (1 − g)² + 2g(1 − cos) to a few ulps, then D^(3/2) triples D's relative error",
    },
    Budget {
        function: "hg_eval_one_minus_cos",
        measure: Relative,
        max: 5e-7,
        measured: 2.1e-7,
        why: "as hg_eval: only the distance to the forward peak enters, so the peak keeps its relative accuracy",
    },
    Budget {
        function: "hg_eval_from_ends",
        measure: Relative,
        max: 5e-7,
        measured: 2.1e-7,
        why: "as hg_eval with the backward distance for g < 0: the backward peak keeps its relative accuracy",
    },
    Budget {
        function: "sample_hg_cos.cos_theta",
        measure: Absolute,
        max: 1e-6,
        measured: 1.9e-7,
        why: "method §2's requirement: |sampled quantile − exact quantile| ≤ 1e-6 for every g in (−1, 1)",
    },
    Budget {
        function: "sample_hg_cos.ends",
        measure: RelativeAbove(1e-37),
        max: 1e-6,
        measured: 3.3e-7,
        why: "a = 1 − cos and b = 1 + cos are products of positive factors, each a few ulps relative (method §2)",
    },
    Budget {
        function: "sample_hg_cos.sin2_theta",
        measure: RelativeAbove(1e-37),
        max: 1.5e-6,
        measured: 4.3e-7,
        why: "sin²θ = a·b: the sum of a's and b's relative errors plus one rounding",
    },
    Budget {
        function: "sample_hg.pdf",
        measure: Relative,
        max: 1.5e-6,
        measured: 4.4e-7,
        why: "the pdf from the sampler's ends: hg_eval's error plus 3/2 × the relative error of the peak distance",
    },
    Budget {
        function: "invert_hg_cos",
        measure: Absolute,
        max: 5e-7,
        measured: 1.2e-7,
        why: "the CDF at an f32 cos, division-free form: a few ulps relative, ≤ 1 ulp absolute near 1",
    },
    // ---- method §3: free flight ----
    Budget {
        function: "sample_free_flight",
        measure: Relative,
        max: 3.0 * HALF_ULP_F32,
        measured: 8.0e-8,
        why: "−ln(1 − ξ)/σt: libm's logf(1 − ξ) where 1 − ξ is exact (the unit_f32 grid, ξ ≥ ½), else log1pf(−ξ), both < 1 ulp, and one division",
    },
    // ---- method §4: Fresnel ----
    Budget {
        function: "fresnel.reflectance",
        measure: RelativeAbove(1e-30),
        max: 1.0 * HALF_ULP_F32 + 1e-12,
        measured: 5.4e-8,
        why: "computed in f64 from the f32 inputs, cancellation-free cos_t², rounded once to f32",
    },
    Budget {
        function: "fresnel.cos_t",
        measure: RelativeAbove(1e-30),
        max: 1.0 * HALF_ULP_F32 + 1e-12,
        measured: 5.0e-8,
        why: "cos_t = sqrt(((η² − 1) + cos_i²)/η²) in f64, rounded once to f32; 0 exactly under TIR",
    },
    Budget {
        function: "fresnel.transmittance",
        measure: Absolute,
        max: 1.2e-7,
        measured: 3.7e-8,
        why: "F_t = 1 − F_r in f32: the rounding of F_r plus the subtraction's, ≤ 1 ulp of 1",
    },
    Budget {
        function: "f_dr.fit",
        measure: Relative,
        max: 1.0 * HALF_ULP_F32 + 1e-14,
        measured: 3.6e-8,
        why: "the Egan-Hilgeman polynomial in f64 (decimal coefficients, exact to 1e-16), clamped, rounded once to f32",
    },
    Budget {
        function: "f_dr.exact",
        measure: Absolute,
        max: 1e-7,
        measured: 3.7e-8,
        why: "512-panel Simpson of 2∫F_r μ dμ, one f32 rounding; near η = 1 the grazing layer of F_r is under-resolved: 3.7e-8 at η = 1 ± 1e-4 (the kernel's doc says < 1e-9)",
    },
    // ---- method §5: the dipole (media in f32) ----
    Budget {
        function: "rd",
        measure: RelativeAbove(1.2e-38),
        max: 2e-6,
        measured: 1.3e-6,
        why: "f64 from the f32 σtr, ℓ', A, α': their ½ ulp amplified by σtr·d (≤ 120 here) through e^(−σtr d); absolute below the smallest normal f32",
    },
    Budget {
        function: "rd_ring",
        measure: Relative,
        max: 2e-6,
        measured: 8.8e-7,
        why: "exact ring integral in f64, cancellation-free for thin rings; the medium's f32 rounding amplified as in rd",
    },
    Budget {
        function: "rd_total",
        measure: Relative,
        max: 3e-7,
        measured: 2.4e-8,
        why: "the closed form from f32 α', A and 1 − α' = σa/σt' (not 1 − α'), so α' → 1 keeps its digits",
    },
    Budget {
        function: "pair_total",
        measure: Relative,
        max: 3e-7,
        measured: 4.8e-8,
        why: "(e^(−σtr z_r) + e^(−σtr z_v))/2 in f64 from f32 σtr, ℓ': their rounding times σtr z ≤ 3",
    },
    Budget {
        function: "rda",
        measure: RelativeAbove(1.2e-38),
        max: 2e-6,
        measured: 6.1e-7,
        why: "G_{z}(r) + G_{z + 4AD}(r) in f64 from the f32 medium and z_ra; amplified as in rd",
    },
    Budget {
        function: "sample_radius",
        measure: RelativeAbove(1e-30),
        max: 1e-6,
        measured: 8.6e-8,
        why: "the inverse CDF in f64 from f32 σtr and z, rounded to f32: the medium's rounding with condition ≈ 1 + σtr r",
    },
    // ---- method §5: one source term at f64 inputs ----
    Budget {
        function: "source_term",
        measure: Relative,
        max: 1e-13,
        measured: 2.9e-14,
        why: "z/d · (1 + x)e^(−x) / d² / 4π in f64: e^(−x) turns the rounding of x = σtr·d into x·ε relative (x = 300 here)",
    },
    Budget {
        function: "source_ring",
        measure: Relative,
        max: 1e-13,
        measured: 2.9e-14,
        why: "(z/2d_a)e^(−σtr d_a)·(−expm1(−σtr Δ + log1p(−Δ/d_b))): no cancellation, error ∝ σtr d_a ulps",
    },
    Budget {
        function: "source_cdf",
        measure: RelativeAbove(1e-300),
        max: 1e-14,
        measured: 3.6e-16,
        why: "−expm1(−(log1p(t/z) + σtr t)) with t = r²/(d + z): relative accuracy down to r → 0",
    },
    Budget {
        function: "source_ccdf",
        measure: RelativeAbove(1e-300),
        max: 1e-13,
        measured: 2.9e-14,
        why: "(z/d)e^(−σtr (d − z)) with d − z = r²/(d + z): relative accuracy in the far tail",
    },
    Budget {
        function: "sample_source_radius",
        measure: RelativeAbove(1e-300),
        max: 1e-14,
        measured: 1.4e-15,
        why: "Wright ω guess plus two Newton steps on τ + log1p(τ/a) = −ln u: full f64 precision of d − z, then r = sqrt(t(t + 2z))",
    },
    // ---- method §6 ----
    Budget {
        function: "w_iso",
        measure: Relative,
        max: 2.0 * HALF_ULP_F32 + 1e-15,
        measured: 8.1e-8,
        why: "w·α' in f32 with α' rounded once to f32: two roundings",
    },
];

/// The budget of `function`.
///
/// # Panics
/// If there is none (every function a table checks must have a named budget).
#[must_use]
pub fn budget(function: &str) -> &'static Budget {
    BUDGETS
        .iter()
        .find(|b| b.function == function)
        .unwrap_or_else(|| panic!("no error budget named {function}"))
}

/// The worst error seen per function, and every violation, over a run of checks.
#[derive(Debug, Default)]
pub struct Tracker {
    worst: Vec<(&'static Budget, f64, String, usize)>,
    violations: Vec<String>,
}

impl Tracker {
    /// An empty tracker.
    #[must_use]
    pub fn new() -> Self {
        Self::default()
    }

    /// Checks `got` against the reference `want` under `function`'s budget; `label` says
    /// where (a table row, a case).
    pub fn check(&mut self, function: &str, got: f64, want: f64, label: &str) {
        let budget = budget(function);
        let error = budget.error(got, want);
        let entry = match self.worst.iter().position(|e| e.0.function == function) {
            Some(i) => &mut self.worst[i],
            None => {
                self.worst.push((budget, -1.0, String::new(), 0));
                self.worst.last_mut().expect("just pushed")
            }
        };
        entry.3 += 1;
        if error > entry.1 {
            entry.1 = error;
            entry.2 = label.to_owned();
        }
        // NaN errors count as violations.
        if error.is_nan() || error > budget.max {
            self.violations.push(format!(
                "{function}: {label}: got {got:e}, want {want:e}, error {error:.3e} > budget {:.3e} ({:?})",
                budget.max, budget.measure
            ));
        }
    }

    /// Records a failure that is not a numeric comparison.
    pub fn fail(&mut self, message: String) {
        self.violations.push(message);
    }

    /// The functions checked so far.
    pub fn functions(&self) -> impl Iterator<Item = &'static str> + '_ {
        self.worst.iter().map(|e| e.0.function)
    }

    /// Prints the worst error per function (`cargo test -- --nocapture` shows it) and
    /// panics with every violation, if any.
    ///
    /// # Panics
    /// If any check exceeded its budget or [`Tracker::fail`] was called.
    pub fn finish(self, what: &str) {
        println!("{what}: worst error per function");
        for (budget, worst, label, count) in &self.worst {
            println!(
                "  {:<26} {:>10.3e} of {:>9.3e} ({:?}) over {count} checks, worst at {label}",
                budget.function, worst, budget.max, budget.measure
            );
        }
        assert!(
            self.violations.is_empty(),
            "{what}: {} violations:\n{}",
            self.violations.len(),
            self.violations.join("\n")
        );
    }
}
