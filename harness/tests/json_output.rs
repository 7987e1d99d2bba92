//! The JSON of `sss slab`: the documented keys in the documented order, array lengths,
//! the dipole's closed form, the energy ledger, and the CSV and plot files.

mod common;

use common::{f, sss, sss_json};
use serde_json::Value;

/// The documented keys, in their order; `placement` only for the hybrid, `ledger` and `bands`
/// are this harness's extensions (before `seconds`).
const KEYS: &[&str] = &[
    "method",
    "placement",
    "medium",
    "photons",
    "seed",
    "dr",
    "r",
    "R",
    "R_stderr",
    "rd_total",
    "rd_total_stderr",
    "specular",
    "mean_events",
    "truncated",
    "ledger",
    "bands",
    "seconds",
];

fn keys_in_order(text: &str, expected: &[&str]) {
    let mut last = 0;
    for key in expected {
        let at = text
            .find(&format!("\"{key}\":"))
            .unwrap_or_else(|| panic!("no key {key} in {text}"));
        assert!(at >= last, "key {key} out of order in {text}");
        last = at;
    }
}

fn raw_json(args: &[&str]) -> String {
    let out = sss(&[args, &["--json"]].concat());
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout).unwrap()
}

#[test]
fn single_method_prints_one_object_with_the_documented_keys() {
    for (method, expected) in [
        (
            "mc",
            KEYS.iter()
                .filter(|k| **k != "placement")
                .copied()
                .collect::<Vec<_>>(),
        ),
        ("hybrid", KEYS.to_vec()),
        (
            "dipole",
            KEYS.iter()
                .filter(|k| !matches!(**k, "placement" | "ledger"))
                .copied()
                .collect(),
        ),
    ] {
        let text = raw_json(&[
            "slab",
            "--method",
            method,
            "--photons",
            "3000",
            "--bins",
            "37",
            "--dr",
            "0.25",
        ]);
        assert_eq!(text.trim().lines().count(), 1);
        keys_in_order(&text, &expected);
        let v: Value = serde_json::from_str(&text).unwrap();
        let object = v.as_object().expect("one JSON object");
        assert_eq!(
            object.len(),
            expected.len(),
            "{method}: {:?}",
            object.keys()
        );
        assert_eq!(v["method"], method);
        for key in ["r", "R", "R_stderr"] {
            assert_eq!(v[key].as_array().map(Vec::len), Some(37), "{method} {key}");
        }
        let r = v["r"].as_array().unwrap();
        for (i, ri) in r.iter().enumerate() {
            assert!((ri.as_f64().unwrap() - (i as f64 + 0.5) * 0.25).abs() < 1e-12);
        }
        assert_eq!(v["dr"], 0.25);
        assert_eq!(v["seed"], 1);
        let m = &v["medium"];
        assert!((f(m, "sigma_s") - 100.0 / 101.0).abs() < 1e-6);
        assert!((f(m, "sigma_a") - 1.0 / 101.0).abs() < 1e-7);
        assert_eq!(m["g"], 0.0);
        assert_eq!(m["eta"], 1.0);
        assert_eq!(f(&v, "specular"), 0.0); // η = 1
        if method == "dipole" {
            assert_eq!(v["photons"], 0);
            assert!(v["R_stderr"].as_array().unwrap().iter().all(|x| x == 0.0));
        } else {
            assert_eq!(v["photons"], 3000);
            assert!(f(&v, "mean_events") >= 1.0);
            assert!(f(&v, "rd_total_stderr") > 0.0);
            assert_eq!(v["truncated"], 0);
        }
        if method == "hybrid" {
            assert_eq!(v["placement"], "paper");
        }
    }
}

#[test]
fn method_all_prints_an_array_mc_hybrid_dipole() {
    let v = sss_json(&["slab", "--photons", "3000", "--placement", "nearest"]);
    let items = v.as_array().expect("an array");
    let methods: Vec<&str> = items
        .iter()
        .map(|i| i["method"].as_str().unwrap())
        .collect();
    assert_eq!(methods, ["mc", "hybrid", "dipole"]);
    assert_eq!(items[1]["placement"], "nearest");
    for item in items {
        assert_eq!(item["R"].as_array().map(Vec::len), Some(200));
    }
}

#[test]
fn specular_is_the_normal_incidence_fresnel_term() {
    let v = sss_json(&[
        "slab",
        "--method",
        "mc",
        "--photons",
        "2000",
        "--eta",
        "1.3",
    ]);
    let expected = ((1.3_f64 - 1.0) / (1.3 + 1.0)).powi(2);
    assert!(
        (f(&v, "specular") - expected).abs() < 1e-6,
        "{}",
        v["specular"]
    );
    // Diffuse reflectance excludes the specular part and cannot exceed what got in.
    assert!(f(&v, "rd_total") < 1.0 - expected);
}

/// method §4 and §5: F_dr fit, A, and the total diffuse reflectance of the dipole.
fn dipole_total(sigma_s: f64, sigma_a: f64, g: f64, eta: f64) -> f64 {
    let f_dr = -1.440 / (eta * eta) + 0.710 / eta + 0.668 + 0.0636 * eta;
    let a = (1.0 + f_dr) / (1.0 - f_dr);
    let reduced_s = sigma_s * (1.0 - g);
    let albedo = reduced_s / (reduced_s + sigma_a);
    let q = (3.0 * (1.0 - albedo)).sqrt();
    0.5 * albedo * (1.0 + (-(4.0 / 3.0) * a * q).exp()) * (-q).exp()
}

#[test]
fn dipole_rd_total_is_the_entry_transmittance_times_the_closed_form() {
    for (ratio, g, eta) in [
        ("100", "0", "1"),
        ("100", "0.5", "1.3"),
        ("10", "0.9", "1.5"),
    ] {
        let v = sss_json(&[
            "slab", "--method", "dipole", "--ratio", ratio, "--g", g, "--eta", eta, "--bins",
            "4000", "--dr", "0.25",
        ]);
        let m = &v["medium"];
        let (s, a, g, eta) = (f(m, "sigma_s"), f(m, "sigma_a"), f(m, "g"), f(m, "eta"));
        let f_t = 1.0 - ((eta - 1.0) / (eta + 1.0)).powi(2);
        let expected = f_t * dipole_total(s, a, g, eta);
        let got = f(&v, "rd_total");
        assert!(
            (got - expected).abs() <= 1e-5 * expected,
            "{got} vs {expected}"
        );
        assert_eq!(f(&v, "rd_total_stderr"), 0.0);
        // The ring integrals add up to the same total (the tail beyond r = 1000 is nil).
        let dr = 0.25;
        let ring_power: f64 = v["R"]
            .as_array()
            .unwrap()
            .iter()
            .enumerate()
            .map(|(i, x)| {
                x.as_f64().unwrap() * std::f64::consts::PI * (2.0 * i as f64 + 1.0) * dr * dr
            })
            .sum();
        // (1e-6: the closed form and the ring integrals use the f32-rounded σtr and ℓ' differently.)
        assert!(
            (ring_power - got).abs() <= 1e-6 * got,
            "{ring_power} vs {got}"
        );
    }
}

#[test]
fn the_energy_ledger_balances_for_mc_and_hybrid() {
    for args in [
        &["--method", "mc"][..],
        &["--method", "hybrid", "--placement", "paper"],
        &[
            "--method",
            "hybrid",
            "--placement",
            "nearest",
            "--eta",
            "1.3",
            "--g",
            "0.5",
        ],
    ] {
        let v = sss_json(&[&["slab", "--photons", "5000"][..], args].concat());
        let l = &v["ledger"];
        let incident = f(l, "incident");
        assert!(incident > 0.0);
        let sum = f(l, "exited")
            + f(l, "absorbed")
            + f(l, "dipole")
            + f(l, "truncated")
            + f(l, "roulette");
        assert!((incident - sum).abs() <= 1e-9 * incident, "{args:?}: {l}");
        assert!(f(l, "imbalance").abs() <= 1e-9 * incident);
        assert!(f(l, "max_photon_imbalance") <= 1e-9);
        // Incident weight is F_t per photon.
        let f_t = 1.0 - f(&v, "specular");
        assert!((incident - 5000.0 * f_t).abs() < 1e-3, "{incident}");
        if args[1] == "mc" {
            assert_eq!(f(l, "dipole"), 0.0);
            // Pure MC: every exit is diffuse reflectance.
            assert!((f(l, "exited") / 5000.0 - f(&v, "rd_total")).abs() < 1e-9);
        } else {
            assert!(f(l, "dipole") > 0.0);
        }
    }
}

#[test]
fn csv_and_plots_are_written_creating_directories() {
    let dir = std::env::temp_dir().join(format!("sss-harness-test-{}", std::process::id()));
    let csv = dir.join("a/r.csv");
    let png = dir.join("b/slab.png");
    let svg = dir.join("c/slab.svg");
    for plot in [&png, &svg] {
        let out = sss(&[
            "slab",
            "--photons",
            "3000",
            "--bins",
            "50",
            "--csv",
            csv.to_str().unwrap(),
            "--plot",
            plot.to_str().unwrap(),
        ]);
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
    }
    let text = std::fs::read_to_string(&csv).unwrap();
    let mut lines = text.lines();
    assert_eq!(
        lines.next(),
        Some("r,R_mc,R_stderr_mc,R_hybrid_paper,R_stderr_hybrid_paper,R_dipole,R_stderr_dipole")
    );
    assert_eq!(lines.clone().count(), 50);
    assert!(
        lines.all(|l| l.split(',').count() == 7 && l.split(',').all(|x| x.parse::<f64>().is_ok()))
    );
    let png_bytes = std::fs::read(&png).unwrap();
    assert_eq!(&png_bytes[..8], b"\x89PNG\r\n\x1a\n");
    assert!(png_bytes.len() > 10_000);
    let svg_text = std::fs::read_to_string(&svg).unwrap();
    assert!(svg_text.starts_with("<svg") && svg_text.contains("hybrid (paper)"));
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn the_readable_table_names_the_methods_and_bands() {
    let out = sss(&["slab", "--photons", "3000"]);
    assert!(out.status.success());
    let text = String::from_utf8(out.stdout).unwrap();
    for needle in [
        "mc",
        "hybrid (paper)",
        "dipole",
        "rd_total",
        "mean events",
        "[0.2, 0.5)",
        "[3.0, 5.0)",
    ] {
        assert!(text.contains(needle), "{needle} missing from\n{text}");
    }
}
