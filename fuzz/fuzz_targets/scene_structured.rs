//! Fuzz target `scene_structured`: its body is `sss_fuzz_bodies::body("scene_structured")` (see the body's docs for
//! the properties); `harness/fuzz-bodies/tests/replay.rs` replays `fuzz/regressions/scene_structured/`.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| (sss_fuzz_bodies::body("scene_structured").expect("registered"))(data));
