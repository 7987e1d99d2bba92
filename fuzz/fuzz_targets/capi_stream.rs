//! Fuzz target `capi_stream`: the body is `sss_capi::fuzz_bodies::stream` (see its docs for the
//! properties), under a zero heap budget; `harness/fuzz-bodies/tests/replay.rs` replays
//! `fuzz/regressions/capi_stream/`.
#![no_main]
use libfuzzer_sys::fuzz_target;
fuzz_target!(|data: &[u8]| (sss_fuzz_bodies::body("capi_stream").expect("registered"))(data));
