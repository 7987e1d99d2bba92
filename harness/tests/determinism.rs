//! Same seed ⇒ bit-identical JSON (apart from timings) for `--threads 1` and
//! `--threads 2` (method §8). The photon counts span several chunks and
//! end in a partial one, so the chunk order of the reduction is exercised.

mod common;

use common::{sss_json, without_timings};

fn same_for_one_and_two_threads(args: &[&str]) {
    let one = [args, &["--threads", "1"]].concat();
    let two = [args, &["--threads", "2"]].concat();
    let a = without_timings(sss_json(&one));
    let b = without_timings(sss_json(&two));
    assert!(a["R"].as_array().is_some_and(|r| !r.is_empty()));
    // Compare the text: serde_json writes the shortest round-trip form, so equal text is
    // equal bits.
    assert_eq!(a.to_string(), b.to_string(), "{args:?}");
}

#[test]
fn monte_carlo_is_bit_identical_across_thread_counts() {
    same_for_one_and_two_threads(&[
        "slab",
        "--method",
        "mc",
        "--photons",
        "20000",
        "--seed",
        "11",
    ]);
}

#[test]
fn hybrid_paper_is_bit_identical_across_thread_counts() {
    same_for_one_and_two_threads(&[
        "slab",
        "--method",
        "hybrid",
        "--placement",
        "paper",
        "--photons",
        "20000",
        "--seed",
        "12",
    ]);
}

#[test]
fn hybrid_nearest_is_bit_identical_across_thread_counts() {
    same_for_one_and_two_threads(&[
        "slab",
        "--method",
        "hybrid",
        "--placement",
        "nearest",
        "--photons",
        "20000",
        "--seed",
        "13",
        "--eta",
        "1.3",
        "--g",
        "0.5",
    ]);
}

#[test]
fn events_are_identical_across_thread_counts() {
    same_for_one_and_two_threads_events();
}

fn same_for_one_and_two_threads_events() {
    let args = [
        "events",
        "--photons",
        "9000",
        "--ratios",
        "10,1000",
        "--g",
        "0,0.9",
    ];
    let a = without_timings(sss_json(&[&args[..], &["--threads", "1"]].concat()));
    let b = without_timings(sss_json(&[&args[..], &["--threads", "2"]].concat()));
    assert_eq!(a.as_array().map(Vec::len), Some(8));
    assert_eq!(a.to_string(), b.to_string());
}

#[test]
fn another_seed_gives_other_numbers() {
    // Guards the test above against comparing constants.
    let base = ["slab", "--method", "mc", "--photons", "5000"];
    let a = without_timings(sss_json(&[&base[..], &["--seed", "1"]].concat()));
    let b = without_timings(sss_json(&[&base[..], &["--seed", "2"]].concat()));
    assert_ne!(a["R"], b["R"]);
}
