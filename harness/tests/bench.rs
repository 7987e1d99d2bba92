//! `sss bench --quick --json`: the structure of the report and the sanity of its answers.
//! No timing assertions (rates depend on the machine and its load): only that every rate
//! is positive and finite, and that the counts and reflectances are right.

mod common;

use common::{f, sss, sss_json};
use serde_json::Value;

fn rows(v: &Value, key: &str) -> Vec<Value> {
    v[key]
        .as_array()
        .unwrap_or_else(|| panic!("{key} is not an array in {v}"))
        .clone()
}

fn positive(v: &Value, key: &str) -> f64 {
    let x = f(v, key);
    assert!(x.is_finite() && x > 0.0, "{key} = {x} in {v}");
    x
}

#[test]
fn quick_bench_reports_every_group_with_sane_answers() {
    let v = sss_json(&["bench", "--quick", "--threads", "2"]);
    assert_eq!(v["quick"], true);

    // The walk is the kernel's default: MCML's implicit capture and roulette.
    let cfg = &v["walk_settings"];
    assert_eq!(cfg["absorption"], "implicit");
    assert!((f(cfg, "roulette_threshold") - 1e-4).abs() < 1e-9);
    assert!((f(cfg, "roulette_survival") - 0.1).abs() < 1e-7);
    assert_eq!(cfg["threads"], 1);

    let walk = rows(&v, "walk");
    assert_eq!(walk.len(), 10, "5 media x (mc, hybrid)");
    for r in &walk {
        assert_eq!(r["photons"], 20_000, "--quick runs a fixed count: {r}");
        positive(r, "photons_per_s");
        positive(r, "events_per_s");
        positive(r, "events_per_photon");
        positive(r, "mean_exit_radius");
        let (rd, se) = (f(r, "rd_total"), positive(r, "rd_total_stderr"));
        assert!(rd > 0.0 && rd < 1.0, "{r}");
        assert!(se < 0.01, "{r}");
        assert_eq!(r["truncated"], 0, "{r}");
        let g = f(r, "g");
        assert_eq!(r["exact"].is_null(), g != 0.0, "exact only for g = 0: {r}");
        // Pure MC is unbiased: within 4 standard errors of Chandrasekhar's exact value.
        if r["method"] == "mc" && g == 0.0 {
            let z = f(r, "deviation_se");
            assert!(z.abs() <= 4.0, "MC reflectance off by {z} SE: {r}");
            assert!((f(r, "rd_total") - f(r, "exact")).abs() <= 4.0 * se);
        }
    }
    let find = |method: &str, ratio: f64, g: f64| {
        walk.iter()
            .find(|r| r["method"] == method && f(r, "ratio") == ratio && f(r, "g") == g)
            .unwrap_or_else(|| panic!("no {method} row at {ratio}, {g}"))
            .clone()
    };
    // Events per photon with implicit capture (about 28, 96, 315; 280 at g = 0.9).
    for (ratio, g, lo, hi) in [
        (10.0, 0.0, 24.0, 32.0),
        (100.0, 0.0, 88.0, 104.0),
        (1000.0, 0.0, 290.0, 340.0),
        (100.0, 0.9, 250.0, 310.0),
    ] {
        let e = f(&find("mc", ratio, g), "events_per_photon");
        assert!(
            e > lo && e < hi,
            "mc events per photon {e} at {ratio}, g {g}"
        );
    }
    let (mc, hybrid) = (find("mc", 1000.0, 0.0), find("hybrid", 1000.0, 0.0));
    assert!(f(&hybrid, "events_per_photon") < f(&mc, "events_per_photon"));
    let h = &v["hybrid_vs_mc"];
    assert_eq!(f(h, "ratio"), 1000.0);
    let events_ratio = f(h, "events_per_photon_ratio");
    assert!(
        (events_ratio - f(&mc, "events_per_photon") / f(&hybrid, "events_per_photon")).abs()
            < 1e-9 * events_ratio
    );
    assert!(
        events_ratio >= 50.0,
        "the target: >= 50x fewer events, got {events_ratio}"
    );
    positive(h, "photons_per_s_ratio");
    // The hybrid and MC agree on where the light leaves (the dipole's radial sampling).
    let (rm, rh) = (f(&mc, "mean_exit_radius"), f(&hybrid, "mean_exit_radius"));
    assert!(
        (rh / rm - 1.0).abs() < 0.25,
        "mean exit radius mc {rm}, hybrid {rh}"
    );

    // Scaling: a slab run and a render, 1 -> 2 threads, the same bits.
    let scaling = rows(&v, "scaling");
    assert_eq!(scaling.len(), 2);
    for (r, name) in scaling.iter().zip(["slab", "render"]) {
        assert_eq!(r["run"], name);
        assert_eq!(r["threads"], serde_json::json!([1, 2]));
        positive(r, "speedup");
        assert_eq!(
            r["identical"], true,
            "results must not depend on threads: {r}"
        );
    }

    // E5: thick and thin, four methods each.
    let e5 = rows(&v, "e5");
    assert_eq!(e5.len(), 8);
    for (i, r) in e5.iter().enumerate() {
        assert_eq!(r["variant"], ["thick", "thin"][i / 4]);
        assert_eq!(
            r["method"],
            ["mc", "hybrid", "hybrid-paper", "jensen"][i % 4]
        );
        assert_eq!(r["samples"], 16 * 16);
        positive(r, "samples_per_s");
    }
}

#[test]
fn only_runs_the_named_groups_and_markdown_has_the_tables() {
    let v = sss_json(&["bench", "--quick", "--only", "e5"]);
    assert!(v["walk"].is_null() && v["scaling"].is_null());
    assert_eq!(rows(&v, "e5").len(), 8);

    let out = sss(&["bench", "--only", "walk", "--photons", "4096"]);
    assert!(out.status.success());
    let text = String::from_utf8(out.stdout).unwrap();
    assert!(text.contains("| method | σs/σa | g | photons |"), "{text}");
    assert_eq!(text.matches("| mc | ").count(), 5, "{text}");
    assert!(text.contains("fewer events per photon"), "{text}");
}

#[test]
fn bad_options_fail_with_one_line_and_exit_code_2() {
    for args in [
        &["bench", "--photons", "0"][..],
        &["bench", "--seconds", "0"],
        &["bench", "--seconds", "NaN"],
        &["bench", "--threads", "0"],
        &["bench", "--e5-resolution", "0"],
        &["bench", "--scaling-spp", "0"],
        &["bench", "--rounds", "0"],
        &["bench", "--rounds", "-3"],
        &["bench", "--rounds", "101"],
    ] {
        let out = sss(args);
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        let err = String::from_utf8(out.stderr).unwrap();
        assert_eq!(err.trim().lines().count(), 1, "{args:?}: {err}");
        assert!(err.starts_with("error: invalid "), "{args:?}: {err}");
    }
}

#[test]
fn rounds_keep_each_rows_fastest_and_do_not_change_its_answers() {
    let args = ["bench", "--only", "walk", "--photons", "4096"];
    let one = sss_json(&args);
    let three = sss_json(&[&args[..], &["--rounds", "3"]].concat());
    assert_eq!(three["walk_settings"]["rounds"], 3);
    assert_eq!(one["walk_settings"]["rounds"], 1);
    let (a, b) = (rows(&one, "walk"), rows(&three, "walk"));
    assert_eq!(a.len(), b.len());
    for (r1, r3) in a.iter().zip(&b) {
        assert_eq!(r1["method"], r3["method"]);
        // A fixed photon count: every round traces the same photons, so the reported
        // round (whichever was fastest) has the one-round answers, bit for bit.
        for key in [
            "photons",
            "rd_total",
            "rd_total_stderr",
            "events_per_photon",
        ] {
            assert_eq!(r1[key], r3[key], "{key}: {r1} vs {r3}");
        }
        let rates: Vec<f64> = r3["round_rates"]
            .as_array()
            .unwrap_or_else(|| panic!("no round_rates in {r3}"))
            .iter()
            .map(|x| x.as_f64().expect("a rate"))
            .collect();
        assert_eq!(rates.len(), 3, "{r3}");
        assert!(rates.iter().all(|x| x.is_finite() && *x > 0.0), "{r3}");
        let best = rates.iter().copied().fold(f64::MIN, f64::max);
        let reported = r3["photons_per_cpu_s"]
            .as_f64()
            .unwrap_or_else(|| f(r3, "photons_per_s"));
        assert_eq!(reported, best, "the row is its fastest round: {r3}");
        assert_eq!(r1["round_rates"].as_array().map(Vec::len), Some(1), "{r1}");
    }
}
