//! The fuzz bodies on stable: for every target, each file in `fuzz/regressions/<target>/`
//! (the crashes the fuzzer found, committed), its seed inputs (the project's real files)
//! and a few thousand deterministic pseudo-random byte strings. A failure names the target
//! and the input, which reproduces with `cargo +nightly fuzz run <target> <file>`.

use std::path::Path;
use std::sync::{Mutex, MutexGuard, PoisonError};

use sss_fuzz_bodies::{seeds::seeds, Body, TARGETS};
use sss_spec_tests::bytes::pseudo_random_bytes;

/// The heap budgets are measured process-wide: one test at a time, so that no other test
/// thread allocates while a body is measured.
fn serial() -> MutexGuard<'static, ()> {
    static SERIAL: Mutex<()> = Mutex::new(());
    SERIAL.lock().unwrap_or_else(PoisonError::into_inner)
}

/// Pseudo-random inputs per target.
const CASES: u64 = 1000;

fn run_case(target: &str, body: Body, input: &[u8], what: &str) {
    if let Err(e) = std::panic::catch_unwind(|| body(input)) {
        let message = e
            .downcast_ref::<String>()
            .cloned()
            .or_else(|| e.downcast_ref::<&str>().map(|s| (*s).to_owned()))
            .unwrap_or_default();
        let shown = &input[..input.len().min(512)];
        panic!(
            "fuzz body {target} failed on {what} ({} bytes, first {}: {:?}): {message}",
            input.len(),
            shown.len(),
            String::from_utf8_lossy(shown)
        );
    }
}

#[test]
fn every_target_has_a_fuzz_target_file_and_a_bin_entry() {
    let _serial = serial();
    let fuzz = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fuzz");
    let manifest = std::fs::read_to_string(fuzz.join("Cargo.toml")).expect("fuzz/Cargo.toml");
    // Each [[bin]] table names one target (two names in one table do not parse).
    for table in manifest.split("[[bin]]").skip(1) {
        let names = table.lines().filter(|l| l.starts_with("name = ")).count();
        assert_eq!(
            names, 1,
            "a [[bin]] table of fuzz/Cargo.toml with {names} names:{table}"
        );
    }
    for (target, _) in TARGETS {
        let file = fuzz.join(format!("fuzz_targets/{target}.rs"));
        let text =
            std::fs::read_to_string(&file).unwrap_or_else(|e| panic!("{}: {e}", file.display()));
        assert!(
            text.contains(&format!("body(\"{target}\")")),
            "{} does not call its body",
            file.display()
        );
        assert!(
            manifest.contains(&format!("name = \"{target}\"")),
            "fuzz/Cargo.toml has no [[bin]] {target}"
        );
    }
}

#[test]
fn regressions_and_seeds_replay() {
    let _serial = serial();
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fuzz/regressions");
    for (target, body) in TARGETS {
        let seeds = seeds(target);
        for (i, input) in seeds.iter().enumerate() {
            run_case(target, *body, input, &format!("seed {i}"));
        }
        let Ok(entries) = std::fs::read_dir(root.join(target)) else {
            continue;
        };
        let mut files: Vec<_> = entries.map(|e| e.expect("dir entry").path()).collect();
        files.sort();
        for file in files.iter().filter(|f| f.is_file()) {
            let input = std::fs::read(file).expect("readable");
            run_case(target, *body, &input, &file.display().to_string());
        }
    }
}

#[test]
fn pseudo_random_inputs() {
    let _serial = serial();
    for (target, body) in TARGETS {
        for index in 0..CASES {
            let input = pseudo_random_bytes(0x5eed_f019, index, 512);
            run_case(
                target,
                *body,
                &input,
                &format!("pseudo-random input {index}"),
            );
        }
    }
}

/// Inputs under `fuzz/known-bugs/<target>/` fail their body on a bug not fixed yet; each
/// file moves to `fuzz/regressions/` with its fix. Run with `--ignored` to see them fail.
#[test]
#[ignore = "known bugs, not fixed yet: fuzz/known-bugs/"]
fn known_bugs_still_fail() {
    let _serial = serial();
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fuzz/known-bugs");
    for (target, body) in TARGETS {
        let Ok(entries) = std::fs::read_dir(root.join(target)) else {
            continue;
        };
        for file in entries.filter_map(|e| e.ok().map(|e| e.path())) {
            let input = std::fs::read(&file).expect("readable");
            assert!(
                std::panic::catch_unwind(|| body(&input)).is_err(),
                "{} no longer fails: move it to fuzz/regressions/{target}/",
                file.display()
            );
        }
    }
}
