//! The hybrid against pure Monte Carlo on E1 (σs/σa = 100), ring
//! averages pooled in the bands [0.2, 0.5), [0.5, 1), [1, 2), [2, 3), [3, 5) ℓ', for
//! (g, η) = (0, 1), (0, 1.3), (0.5, 1), with fixed seeds.
//!
//! - `paper` placement: every band below 1ℓ' within 3 % or 4 standard errors. Beyond it
//!   falls low, as the paper says; the deviations are printed (run with `--nocapture`)
//!   and recorded in the README, not tuned away.
//! - `nearest` placement: every band within 5 %, the total diffuse reflectance within
//!   1.5 %.
//!
//! The tolerances are the method's (an independent prototype of the method met them), with
//! the Monte Carlo error of 1e6 photons per run (about 0.3–0.7 % per band) inside them.

mod common;

use common::{f, sss_json};
use serde_json::Value;

const PHOTONS: &str = "1000000";

fn run(method: &str, placement: &str, g: &str, eta: &str) -> Value {
    sss_json(&[
        "slab",
        "--method",
        method,
        "--placement",
        placement,
        "--ratio",
        "100",
        "--g",
        g,
        "--eta",
        eta,
        "--photons",
        PHOTONS,
        "--seed",
        "2005",
    ])
}

/// The bands in units of ℓ', as the JSON lists them (its `from` and `to` are lengths).
const BANDS: [(f64, f64); 5] = [(0.2, 0.5), (0.5, 1.0), (1.0, 2.0), (2.0, 3.0), (3.0, 5.0)];

/// Per band: (from, to) in ℓ', the ratio hybrid/MC, and the combined standard error of
/// that ratio.
fn band_ratios(hybrid: &Value, mc: &Value) -> Vec<(f64, f64, f64, f64)> {
    let hb = hybrid["bands"].as_array().expect("bands");
    let mb = mc["bands"].as_array().expect("bands");
    assert_eq!(hb.len(), 5);
    hb.iter()
        .zip(mb)
        .zip(BANDS)
        .map(|((h, m), (from, to))| {
            let (hv, he) = (f(h, "R"), f(h, "R_stderr"));
            let (mv, me) = (f(m, "R"), f(m, "R_stderr"));
            assert!(mv > 0.0 && me > 0.0);
            (from, to, hv / mv, (he * he + me * me).sqrt() / mv)
        })
        .collect()
}

#[test]
fn hybrid_tracks_monte_carlo_band_by_band() {
    for (g, eta) in [("0", "1"), ("0", "1.3"), ("0.5", "1")] {
        let mc = run("mc", "paper", g, eta);

        let paper = run("hybrid", "paper", g, eta);
        for (from, to, ratio, err) in band_ratios(&paper, &mc) {
            eprintln!(
                "paper   g={g} eta={eta} [{from}, {to}) l': hybrid/MC = {ratio:.4} ± {err:.4}"
            );
            if to <= 1.0 {
                assert!(
                    (ratio - 1.0).abs() <= 0.03 || (ratio - 1.0).abs() <= 4.0 * err,
                    "paper, g={g} eta={eta}, band [{from}, {to}): ratio {ratio} ± {err}"
                );
            }
        }

        let nearest = run("hybrid", "nearest", g, eta);
        for (from, to, ratio, err) in band_ratios(&nearest, &mc) {
            eprintln!(
                "nearest g={g} eta={eta} [{from}, {to}) l': hybrid/MC = {ratio:.4} ± {err:.4}"
            );
            assert!(
                (ratio - 1.0).abs() <= 0.05,
                "nearest, g={g} eta={eta}, band [{from}, {to}): ratio {ratio} ± {err}"
            );
        }
        let total_ratio = f(&nearest, "rd_total") / f(&mc, "rd_total");
        eprintln!("nearest g={g} eta={eta} rd_total: hybrid/MC = {total_ratio:.4}");
        assert!(
            (total_ratio - 1.0).abs() <= 0.015,
            "nearest, g={g} eta={eta}: rd_total ratio {total_ratio}"
        );
    }
}
