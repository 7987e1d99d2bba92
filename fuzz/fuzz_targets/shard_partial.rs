//! Fuzz target `shard_partial`: its body is `sss_fuzz_bodies::body("shard_partial")` (see the body's docs for
//! the properties); `harness/fuzz-bodies/tests/replay.rs` replays `fuzz/regressions/shard_partial/`.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| (sss_fuzz_bodies::body("shard_partial").expect("registered"))(data));
