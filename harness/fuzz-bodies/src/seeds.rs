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
        "mesh_obj" | "mesh_ply" | "mesh_off" | "bvh_structured" => mesh_seeds(name),
        _ => Vec::new(),
    }
}

/// Small closed meshes (an icosphere, a subdivided box, a tetrahedron), the OBJ test
/// fixture, and the head of the built-in bunny's OFF file.
fn mesh_seeds(name: &str) -> Vec<Vec<u8>> {
    use crate::mesh::write::{self, Ply};
    use sss_harness::mesh::builtin::{box_mesh, icosphere};
    use sss_harness::mesh::Mesh;
    use sss_kernel::Vec3;

    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let tetrahedron = Mesh {
        positions: vec![Vec3::ZERO, Vec3::X, Vec3::Y, Vec3::Z],
        triangles: vec![[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]],
    };
    let meshes = [
        icosphere(1, 1.0, Vec3::new(0.1, -0.2, 0.3)),
        box_mesh(Vec3::new(-1.0, -2.0, -0.5), Vec3::new(1.0, 0.0, 0.5), 1),
        tetrahedron,
    ];
    let mut out = Vec::new();
    for m in &meshes {
        match name {
            "mesh_obj" => out.push(write::obj(m)),
            "mesh_ply" => {
                for e in [Ply::Ascii, Ply::LittleEndian, Ply::BigEndian] {
                    out.push(write::ply(m, e));
                }
            }
            "mesh_off" => out.push(write::off(m)),
            _ => {}
        }
    }
    match name {
        "mesh_obj" => {
            if let Ok(b) = std::fs::read(root.join("tests/fixtures/ellipsoid.obj")) {
                out.push(b);
            }
        }
        "mesh_off" => {
            if let Ok(b) = std::fs::read(root.join("assets/bunny.off")) {
                out.push(b[..b.len().min(16 << 10)].to_vec());
            }
        }
        _ => {}
    }
    out
}
