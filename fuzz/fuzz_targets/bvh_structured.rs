//! Fuzz target `bvh_structured`: the body is `sss_fuzz_bodies::bvh::structured` (see its docs for the
//! properties); `harness/fuzz-bodies/tests/replay.rs` replays `fuzz/regressions/bvh_structured/`.
#![no_main]
use libfuzzer_sys::fuzz_target;
fuzz_target!(|data: &[u8]| (sss_fuzz_bodies::body("bvh_structured").expect("registered"))(data));
