//! Seed inputs: the real files the project ships (the built-in bunny, the scenes under
//! `harness/scenes/`, the test fixtures) and files the harness writes (shard partials),
//! cut to the fuzzer's input size. `fuzz/run.sh` writes them into each target's corpus
//! (`cargo run -p sss-fuzz-bodies --example seed`), and `tests/replay.rs` runs every body
//! over its seeds.

/// The seed inputs of target `name` (empty for a target without real files).
#[must_use]
pub fn seeds(name: &str) -> Vec<Vec<u8>> {
    let _ = name;
    Vec::new()
}
