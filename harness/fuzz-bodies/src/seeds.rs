//! Seed inputs: the real files the project ships (the scenes under `harness/scenes/`, the
//! meshes and fixtures) and files the harness writes (shard partials), cut to the
//! fuzzer's input size. `fuzz/run.sh` writes them into each target's corpus
//! (`cargo run -p sss-fuzz-bodies --example seed -- fuzz/corpus`), and `tests/replay.rs`
//! runs every body over its seeds.

use std::path::Path;

/// The repository's root (seeds are read from the checkout).
fn root() -> &'static Path {
    Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../.."))
}

/// The files in `dir` (relative to the repository) whose names end in `suffix`, sorted.
fn files(dir: &str, suffix: &str) -> Vec<Vec<u8>> {
    let Ok(entries) = std::fs::read_dir(root().join(dir)) else {
        return Vec::new();
    };
    let mut paths: Vec<_> = entries
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.to_string_lossy().ends_with(suffix))
        .collect();
    paths.sort();
    paths.iter().filter_map(|p| std::fs::read(p).ok()).collect()
}

/// The seed inputs of target `name` (empty for a target without real files).
#[must_use]
pub fn seeds(name: &str) -> Vec<Vec<u8>> {
    match name {
        "scene_toml" => files("harness/scenes", ".toml"),
        "shard_partial" => crate::shard::original_partials(),
        _ => Vec::new(),
    }
}
