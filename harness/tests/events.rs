//! E2: the hybrid's mean events per photon reach a plateau as σs/σa
//! grows, while pure Monte Carlo's (analog absorption) keep growing.

mod common;

use common::{f, sss_json};
use serde_json::Value;

fn row<'a>(rows: &'a [Value], method: &str, ratio: f64, g: f64) -> &'a Value {
    rows.iter()
        .find(|r| r["method"] == method && f(r, "ratio") == ratio && (f(r, "g") - g).abs() < 1e-6)
        .unwrap_or_else(|| panic!("no row {method} {ratio} {g}"))
}

#[test]
fn hybrid_events_plateau_while_monte_carlo_events_grow() {
    let v = sss_json(&[
        "events",
        "--photons",
        "20000",
        "--ratios",
        "100,1000",
        "--g",
        "0,0.9",
        "--seed",
        "5",
    ]);
    let rows = v.as_array().expect("an array");
    assert_eq!(rows.len(), 8);
    for r in rows {
        for key in [
            "ratio",
            "g",
            "method",
            "photons",
            "mean_events",
            "mean_events_stderr",
            "seconds_per_photon",
            "truncated",
        ] {
            assert!(r.get(key).is_some(), "{key} missing in {r}");
        }
        assert_eq!(r["photons"], 20000);
        assert_eq!(r["truncated"], 0);
        assert!(f(r, "seconds_per_photon") > 0.0);
    }
    for g in [0.0, 0.9] {
        let h100 = f(row(rows, "hybrid", 100.0, g), "mean_events");
        let h1000 = f(row(rows, "hybrid", 1000.0, g), "mean_events");
        assert!(
            (h1000 / h100 - 1.0).abs() < 0.3,
            "hybrid g {g}: {h100} -> {h1000}"
        );
        let m100 = f(row(rows, "mc", 100.0, g), "mean_events");
        let m1000 = f(row(rows, "mc", 1000.0, g), "mean_events");
        assert!(m1000 > 3.0 * m100, "mc g {g}: {m100} -> {m1000}");
    }
    // The plateau is a few events for g = 0 and more for g = 0.9 (the paper's Fig. 6a).
    let h0 = f(row(rows, "hybrid", 1000.0, 0.0), "mean_events");
    let h9 = f(row(rows, "hybrid", 1000.0, 0.9), "mean_events");
    assert!((2.0..6.0).contains(&h0), "{h0}");
    assert!(h9 > 2.0 * h0, "{h9} vs {h0}");
}
