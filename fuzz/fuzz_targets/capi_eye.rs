//! Fuzz target `capi_eye`: the body is `sss_capi::fuzz_bodies::eye` (see its docs for the
//! properties), under a zero heap budget; `harness/fuzz-bodies/tests/replay.rs` replays
//! `fuzz/regressions/capi_eye/`.
#![no_main]
use libfuzzer_sys::fuzz_target;
fuzz_target!(|data: &[u8]| (sss_fuzz_bodies::body("capi_eye").expect("registered"))(data));
