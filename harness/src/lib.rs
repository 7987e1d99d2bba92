//! # sss-harness
//!
//! The `sss` command line over [`sss_kernel`]: the paper's experiments (method §9), run in
//! parallel with results that do not depend on the thread count, and written out as
//! tables, JSON, CSV and plots.
//!
//! Floors, each above what it uses (see ARCHITECTURE):
//!
//! * [`cli`]: one module a subcommand: options, validation, printing (`sss slab`,
//!   `sss events`);
//! * [`experiment`]: the estimators of the experiments, callable without the command
//!   line (E1 [`experiment::slab`], E2 [`experiment::events`]);
//! * [`parallel`]: rayon over fixed chunks of photons, one RNG stream per photon,
//!   reductions in chunk order, progress bars;
//! * [`output`]: JSON, CSV and plots (PNG or SVG, with a bundled font);
//! * [`shard`]: sharded runs: partial files (a versioned, checksummed format) and
//!   their bit-identical merge (`sss slab --shard I/N --partial FILE`, `sss merge`).
//!
//! ## Determinism
//! A run's numbers depend on its inputs and its seed only: photon `i` draws from
//! `sss_kernel::rng::stream(seed, i)`, photons are grouped in chunks of
//! [`parallel::CHUNK_PHOTONS`] (a constant, not a function of the thread count), each chunk
//! is tallied sequentially and the chunk tallies are added in chunk order. So `--threads 1`
//! and `--threads 2` print the same bits (only the timings differ).
#![forbid(unsafe_code)]
#![deny(missing_docs)]

pub mod cli;
pub mod experiment;
pub mod ledger;
pub mod mesh;
pub mod method;
pub mod output;
pub mod parallel;
pub mod render;
pub mod scene;
pub mod shard;
pub mod stats;
