//! Fuzz target `dipole_ring`: the body is `sss_spec_tests::fuzz_bodies::dipole_ring` (see its docs
//! for the properties); `spec-tests/tests/fuzz_replay.rs` replays
//! `fuzz/regressions/dipole_ring/` through it on stable.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| sss_spec_tests::fuzz_bodies::dipole_ring(data));
