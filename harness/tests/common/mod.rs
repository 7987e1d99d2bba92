//! Running the `sss` binary from the integration tests.
#![allow(dead_code)] // each test crate uses a part

use std::process::{Command, Output};

use serde_json::Value;

/// Runs `sss` with `args` (always `--quiet`), returning its output.
pub fn sss(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_sss"))
        .args(args)
        .arg("--quiet")
        .output()
        .expect("the sss binary runs")
}

/// Runs `sss ARGS --json`, asserts success, and parses stdout.
pub fn sss_json(args: &[&str]) -> Value {
    let mut all = args.to_vec();
    all.push("--json");
    let out = sss(&all);
    assert!(
        out.status.success(),
        "sss {all:?} failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let stdout = String::from_utf8(out.stdout).expect("UTF-8 stdout");
    serde_json::from_str(stdout.trim()).unwrap_or_else(|e| panic!("bad JSON ({e}): {stdout}"))
}

/// The value with every `"seconds"` and `"seconds_per_photon"` key removed (recursively).
pub fn without_timings(mut v: Value) -> Value {
    strip(&mut v);
    v
}

fn strip(v: &mut Value) {
    match v {
        Value::Object(map) => {
            map.remove("seconds");
            map.remove("seconds_per_photon");
            map.values_mut().for_each(strip);
        }
        Value::Array(items) => items.iter_mut().for_each(strip),
        _ => {}
    }
}

/// A float field.
pub fn f(v: &Value, key: &str) -> f64 {
    v[key]
        .as_f64()
        .unwrap_or_else(|| panic!("{key} is not a number in {v}"))
}

/// Asserts a refusal (exit 2, no panic, nothing on stdout) of a merge with
/// `--allow-partial`: its warning line about the incomplete set may come first, the
/// refusal containing `needle` is the last line.
pub fn refused_allowing_partial(out: &Output, needle: &str) {
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "expected a refusal: {stderr}");
    assert!(!stderr.contains("panicked"), "{stderr}");
    let last = stderr.lines().last().unwrap_or_default();
    assert!(
        last.starts_with("error: ") && last.contains(needle),
        "{stderr:?} lacks {needle:?}"
    );
    assert!(
        stderr.lines().count() <= 2,
        "more than a warning and an error: {stderr}"
    );
    assert!(out.stdout.is_empty(), "printed a result: {out:?}");
}
