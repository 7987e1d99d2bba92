//! Fuzz target `mesh_obj`: the body is `sss_fuzz_bodies::mesh::obj` (see its docs for the
//! properties); `harness/fuzz-bodies/tests/replay.rs` replays `fuzz/regressions/mesh_obj/`.
#![no_main]
use libfuzzer_sys::fuzz_target;
fuzz_target!(|data: &[u8]| (sss_fuzz_bodies::body("mesh_obj").expect("registered"))(data));
