//! Fuzz target `mesh_off`: the body is `sss_fuzz_bodies::mesh::off` (see its docs for the
//! properties); `harness/fuzz-bodies/tests/replay.rs` replays `fuzz/regressions/mesh_off/`.
#![no_main]
use libfuzzer_sys::fuzz_target;
fuzz_target!(|data: &[u8]| (sss_fuzz_bodies::body("mesh_off").expect("registered"))(data));
