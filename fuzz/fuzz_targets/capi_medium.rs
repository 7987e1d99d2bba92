//! Fuzz target `capi_medium`: the body is `sss_capi::fuzz_bodies::medium` (see its docs for the
//! properties), under a zero heap budget; `harness/fuzz-bodies/tests/replay.rs` replays
//! `fuzz/regressions/capi_medium/`.
#![no_main]
use libfuzzer_sys::fuzz_target;
fuzz_target!(|data: &[u8]| (sss_fuzz_bodies::body("capi_medium").expect("registered"))(data));
