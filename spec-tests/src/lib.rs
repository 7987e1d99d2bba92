//! # sss-spec-tests
//!
//! The test crate that locks down sss-kernel's numerics, in the manner of libm's test
//! crate (see the project's STYLE): golden tables from independent high-precision
//! references, each compared with a named error budget; property tests of the kernel's
//! invariants; value-stability snapshots; and the bodies of the fuzz targets, which run
//! both under libFuzzer (`fuzz/`, nightly) and as ordinary regression tests on stable
//! (`tests/fuzz_replay.rs`).
//!
//! | module | what |
//! |---|---|
//! | [`budgets`] | the error budget of every function in the golden tables, with its reason |
//! | [`golden`] | reads the CSV tables that `reference/generate_goldens.py` writes |
//! | [`ring_tally`] | a radial ring histogram for the E1 snapshot (method §9) |
//! | [`fuzz_bodies`] | one function per fuzz target, asserting the properties |
//! | [`bytes`] | deterministic pseudo-random byte strings for replaying the fuzz bodies |
//!
//! The tests live in `tests/`: `goldens.rs`, `invariants.rs`, `snapshots.rs`,
//! `fuzz_replay.rs`. std floating-point methods are allowed here (the kernel's clippy
//! rule against them binds the kernel only): the references are not part of the
//! determinism promise.

#![forbid(unsafe_code)]
#![deny(missing_docs)]

pub mod budgets;
pub mod bytes;
pub mod fuzz_bodies;
pub mod golden;
pub mod ring_tally;
