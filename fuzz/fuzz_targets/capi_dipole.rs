//! Fuzz target `capi_dipole`: the body is `sss_capi::fuzz_bodies::dipole` (see its docs for the
//! properties), under a zero heap budget; `harness/fuzz-bodies/tests/replay.rs` replays
//! `fuzz/regressions/capi_dipole/`.
#![no_main]
use libfuzzer_sys::fuzz_target;
fuzz_target!(|data: &[u8]| (sss_fuzz_bodies::body("capi_dipole").expect("registered"))(data));
