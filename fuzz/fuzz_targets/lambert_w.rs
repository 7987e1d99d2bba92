//! Fuzz target `lambert_w`: the body is `sss_spec_tests::fuzz_bodies::lambert_w` (see its docs
//! for the properties); `spec-tests/tests/fuzz_replay.rs` replays
//! `fuzz/regressions/lambert_w/` through it on stable.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| sss_spec_tests::fuzz_bodies::lambert_w(data));
