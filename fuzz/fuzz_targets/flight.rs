//! Fuzz target `flight`: the body is `sss_spec_tests::fuzz_bodies::flight` (see its docs
//! for the properties); `spec-tests/tests/fuzz_replay.rs` replays
//! `fuzz/regressions/flight/` through it on stable.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| sss_spec_tests::fuzz_bodies::flight(data));
