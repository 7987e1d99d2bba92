//! Fuzz target `mesh_ply`: the body is `sss_fuzz_bodies::mesh::ply` (see its docs for the
//! properties); `harness/fuzz-bodies/tests/replay.rs` replays `fuzz/regressions/mesh_ply/`.
#![no_main]
use libfuzzer_sys::fuzz_target;
fuzz_target!(|data: &[u8]| (sss_fuzz_bodies::body("mesh_ply").expect("registered"))(data));
