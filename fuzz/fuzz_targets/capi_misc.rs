//! Fuzz target `capi_misc`: the body is `sss_capi::fuzz_bodies::misc` (see its docs for the
//! properties), under a zero heap budget; `harness/fuzz-bodies/tests/replay.rs` replays
//! `fuzz/regressions/capi_misc/`.
#![no_main]
use libfuzzer_sys::fuzz_target;
fuzz_target!(|data: &[u8]| (sss_fuzz_bodies::body("capi_misc").expect("registered"))(data));
