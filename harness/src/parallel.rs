//! Photons in parallel with results that do not depend on the thread count (method §8).
//!
//! The unit of work is the **chunk**: photons `[k·C, min((k+1)·C, N))` for chunk `k`, with
//! `C =` [`CHUNK_PHOTONS`] a constant. A chunk is tallied sequentially, photon `i` drawing
//! from its own stream `sss_kernel::rng::stream(seed, i)`, so a chunk's tally depends only
//! on (seed, k, N). The chunk tallies are then added strictly in chunk order
//! ([`Merge::merge`] of chunk 0, then 1, …), so the floating-point sums are the same for
//! any number of threads, and a run can be split across machines along chunk boundaries
//! ([`chunk_range`]) and merged in the same order to the same bits.
//!
//! Finished chunks wait in a small buffer until all chunks before them are merged, so
//! memory stays bounded for any photon count without changing the merge order.

use std::collections::BTreeMap;
use std::io::IsTerminal;
use std::ops::Range;
use std::sync::{Mutex, PoisonError};

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use rayon::prelude::*;

/// Photons per chunk: the unit of work and of reduction. A constant, independent of the
/// thread count (changing it changes the bits of every result: value-breaking).
pub const CHUNK_PHOTONS: u64 = 4096;

/// The number of chunks for `photons` photons: ⌈photons / [`CHUNK_PHOTONS`]⌉.
#[must_use]
pub fn chunk_count(photons: u64) -> u64 {
    photons.div_ceil(CHUNK_PHOTONS)
}

/// The photon indices of chunk `chunk` out of `photons`: `[k·C, min((k+1)·C, N))`, empty
/// for a chunk past the end.
#[must_use]
pub fn chunk_range(photons: u64, chunk: u64) -> Range<u64> {
    let start = chunk.saturating_mul(CHUNK_PHOTONS).min(photons);
    let end = start.saturating_add(CHUNK_PHOTONS).min(photons);
    start..end
}

/// A tally that can absorb another of the same shape: element-wise sums.
///
/// Floating-point addition is not associative, so the order of merges matters for the
/// bits; [`Pool::run`] always merges chunk 0, 1, 2, … into an empty tally.
pub trait Merge {
    /// Adds `other` into `self`.
    fn merge(&mut self, other: &Self);
}

/// Why a [`Pool`] could not be made.
#[derive(Debug, thiserror::Error)]
#[error("could not start the worker threads: {0}")]
pub struct PoolError(String);

/// The harness's one thread pool: a local rayon pool of a given size, or rayon's global
/// pool (one thread per core). Slab runs, E2 points and benchmarks go through
/// [`Pool::run`] and [`Pool::run_chunks`] (photons in chunks, folded in chunk order);
/// renders through [`Pool::install`] (rows of a pass in parallel).
pub struct Pool {
    pool: Option<rayon::ThreadPool>,
}

impl Pool {
    /// A pool of `threads` threads (`None`: rayon's global pool, one thread per core).
    ///
    /// # Errors
    /// [`PoolError`] if the operating system refuses the threads.
    pub fn new(threads: Option<usize>) -> Result<Self, PoolError> {
        let pool = match threads {
            None => None,
            Some(n) => Some(
                rayon::ThreadPoolBuilder::new()
                    .num_threads(n)
                    .build()
                    .map_err(|e| PoolError(e.to_string()))?,
            ),
        };
        Ok(Self { pool })
    }

    /// Runs `f` on the pool (rayon's parallel iterators inside it use its threads).
    pub fn install<T: Send>(&self, f: impl FnOnce() -> T + Send) -> T {
        match &self.pool {
            Some(p) => p.install(f),
            None => f(),
        }
    }

    /// Computes `chunk_tally(k)` for every chunk `k` of `photons` photons in parallel and
    /// merges the results into `empty` in chunk order ([`InOrderFold`]); `progress`
    /// advances by each chunk's photon count.
    ///
    /// The result is bit-identical for any thread count as long as `chunk_tally` depends
    /// only on `k` (see the module docs), and equal to the fold of the same chunk tallies
    /// computed anywhere else (one shard per machine, `sss merge`).
    pub fn run<T, F>(&self, photons: u64, progress: &ProgressBar, empty: T, chunk_tally: F) -> T
    where
        T: Merge + Send,
        F: Fn(u64) -> T + Sync,
    {
        let mut fold = InOrderFold::new(empty);
        self.run_chunks(
            photons,
            0..chunk_count(photons),
            progress,
            chunk_tally,
            |k, tally| fold.push(k, &tally),
        );
        fold.finish()
    }

    /// [`Pool::run`], abandoned when `stop()` turns true: no chunk is handed out after that,
    /// the chunks in progress finish, and the result is `None`. Run to the end, it is
    /// [`Pool::run`]'s total bit for bit.
    pub fn run_until<T, F>(
        &self,
        photons: u64,
        progress: &ProgressBar,
        empty: T,
        stop: &(dyn Fn() -> bool + Sync),
        chunk_tally: F,
    ) -> Option<T>
    where
        T: Merge + Send,
        F: Fn(u64) -> T + Sync,
    {
        let mut fold = InOrderFold::new(empty);
        let complete = self.run_chunks_until(
            photons,
            0..chunk_count(photons),
            progress,
            stop,
            chunk_tally,
            |k, tally| fold.push(k, &tally),
        );
        complete.then(|| fold.finish())
    }

    /// Computes `chunk_tally(k)` for every chunk `k` in `chunks` in parallel and hands each
    /// tally to `sink` strictly in index order (`chunks.start`, then the next, …), under a
    /// lock; `progress` advances by each chunk's photon count (`photons` is the run's
    /// total, for [`chunk_range`]).
    ///
    /// Chunks are handed to the workers in index order (`par_bridge`); a finished chunk
    /// waits in a small buffer until every chunk before it has reached the sink, so memory
    /// stays bounded (about one tally per thread) for any photon count.
    pub fn run_chunks<T, F, S>(
        &self,
        photons: u64,
        chunks: Range<u64>,
        progress: &ProgressBar,
        chunk_tally: F,
        sink: S,
    ) where
        T: Send,
        F: Fn(u64) -> T + Sync,
        S: FnMut(u64, T) + Send,
    {
        self.run_chunks_until(photons, chunks, progress, &|| false, chunk_tally, sink);
    }

    /// [`Pool::run_chunks`], stopped when `stop()` turns true: it is asked before each chunk
    /// is handed out, so the chunks handed out are a prefix of `chunks`; they all finish
    /// and reach the sink in order, and the rest never start. Returns whether every chunk
    /// ran. A caller on another thread stops a run this way (the Python binding, on
    /// Ctrl-C) within one chunk per thread.
    pub fn run_chunks_until<T, F, S>(
        &self,
        photons: u64,
        chunks: Range<u64>,
        progress: &ProgressBar,
        stop: &(dyn Fn() -> bool + Sync),
        chunk_tally: F,
        sink: S,
    ) -> bool
    where
        T: Send,
        F: Fn(u64) -> T + Sync,
        S: FnMut(u64, T) + Send,
    {
        let end = chunks.end.max(chunks.start);
        let state = Mutex::new(Ordered {
            next: chunks.start,
            pending: BTreeMap::new(),
            sink,
        });
        let work = || {
            chunks.take_while(|_| !stop()).par_bridge().for_each(|k| {
                let tally = chunk_tally(k);
                let range = chunk_range(photons, k);
                progress.inc(range.end - range.start);
                // A poisoned lock means another worker panicked; its panic propagates
                // anyway, so keep going with the data.
                let mut state = state.lock().unwrap_or_else(PoisonError::into_inner);
                state.pending.insert(k, tally);
                state.drain();
            });
        };
        self.install(work);
        let state = state.into_inner().unwrap_or_else(PoisonError::into_inner);
        debug_assert!(state.pending.is_empty());
        state.next == end
    }
}

/// The reduction rule of every run, in one place: start from an empty tally and merge the
/// chunk tallies into it in increasing chunk index. [`Pool::run`] folds with it as the
/// chunks finish, and `sss merge` folds the chunk tallies read from partial files with it,
/// so both give the same bits.
pub struct InOrderFold<T> {
    total: T,
    next: u64,
}

impl<T: Merge> InOrderFold<T> {
    /// A fold starting from `empty`.
    pub const fn new(empty: T) -> Self {
        Self {
            total: empty,
            next: 0,
        }
    }

    /// Merges the tally of chunk `chunk` into the total.
    ///
    /// # Panics
    /// If `chunk` is below a chunk already pushed (chunks may be skipped, as a merge of an
    /// incomplete set does, but never reordered).
    pub fn push(&mut self, chunk: u64, tally: &T) {
        assert!(
            chunk >= self.next,
            "chunk {chunk} folded after chunk {}",
            self.next.saturating_sub(1)
        );
        self.total.merge(tally);
        self.next = chunk + 1;
    }

    /// The total.
    pub fn finish(self) -> T {
        self.total
    }
}

/// The in-order hand-off: chunk tallies wait in `pending` until `next` reaches them.
struct Ordered<T, S> {
    next: u64,
    pending: BTreeMap<u64, T>,
    sink: S,
}

impl<T, S: FnMut(u64, T)> Ordered<T, S> {
    /// Hands every pending tally that is next in chunk order to the sink.
    fn drain(&mut self) {
        while let Some(tally) = self.pending.remove(&self.next) {
            (self.sink)(self.next, tally);
            self.next += 1;
        }
    }
}

/// A progress bar on stderr of `len` steps of `unit` (photons, samples) labelled
/// `label`, with an ETA; hidden with `quiet` or when stderr is not a terminal (pipes, CI,
/// tests).
#[must_use]
pub fn progress_bar_of(len: u64, unit: &str, label: &str, quiet: bool) -> ProgressBar {
    if quiet || !std::io::stderr().is_terminal() {
        return ProgressBar::hidden();
    }
    let bar = ProgressBar::with_draw_target(Some(len), ProgressDrawTarget::stderr());
    let template = format!(
        "{{msg:>14}} [{{bar:40}}] {{human_pos}}/{{human_len}} {unit}, {{elapsed}} (eta {{eta}})"
    );
    let style = ProgressStyle::with_template(&template)
        .unwrap_or_else(|_| ProgressStyle::default_bar())
        .progress_chars("=> ");
    bar.set_style(style);
    bar.set_message(label.to_string());
    bar
}

/// [`progress_bar_of`] photons.
#[must_use]
pub fn progress_bar(len: u64, label: &str, quiet: bool) -> ProgressBar {
    progress_bar_of(len, "photons", label, quiet)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[derive(Default)]
    struct Sum(Vec<u64>);

    impl Merge for Sum {
        fn merge(&mut self, other: &Self) {
            self.0.extend_from_slice(&other.0);
        }
    }

    #[test]
    fn chunks_cover_the_photons_once_in_order() {
        for photons in [1, 4095, 4096, 4097, 3 * 4096 + 5] {
            let mut next = 0;
            for k in 0..chunk_count(photons) {
                let r = chunk_range(photons, k);
                assert_eq!(r.start, next);
                assert!(r.end > r.start);
                next = r.end;
            }
            assert_eq!(next, photons);
            assert!(chunk_range(photons, chunk_count(photons)).is_empty());
        }
    }

    #[test]
    fn merge_order_is_chunk_order_for_any_pool() {
        let photons = 300 * CHUNK_PHOTONS + 1;
        let expected: Vec<u64> = (0..chunk_count(photons)).collect();
        for threads in [Some(1), Some(2), Some(3), None] {
            let pool = Pool::new(threads).unwrap();
            let got = pool.run(photons, &ProgressBar::hidden(), Sum::default(), |k| {
                Sum(vec![k])
            });
            assert_eq!(got.0, expected, "threads {threads:?}");
        }
    }

    #[test]
    fn a_sub_range_reaches_the_sink_in_order() {
        let photons = 40 * CHUNK_PHOTONS;
        for threads in [Some(1), Some(2), None] {
            let pool = Pool::new(threads).unwrap();
            let mut seen = Vec::new();
            pool.run_chunks(
                photons,
                3..29,
                &ProgressBar::hidden(),
                |k| k * 10,
                |k, t| {
                    seen.push((k, t));
                },
            );
            let expected: Vec<(u64, u64)> = (3..29).map(|k| (k, k * 10)).collect();
            assert_eq!(seen, expected, "threads {threads:?}");
            let mut none = 0;
            pool.run_chunks(
                photons,
                5..5,
                &ProgressBar::hidden(),
                |k| k,
                |_, _| none += 1,
            );
            assert_eq!(none, 0);
        }
    }

    #[test]
    fn a_stopped_run_hands_out_a_prefix_and_says_so() {
        use std::sync::atomic::{AtomicU64, Ordering};
        let photons = 1_000_000 * CHUNK_PHOTONS;
        for threads in [Some(1), Some(2)] {
            let pool = Pool::new(threads).unwrap();
            let asked = AtomicU64::new(0);
            let stop = || asked.fetch_add(1, Ordering::Relaxed) >= 7;
            let mut seen = Vec::new();
            let complete = pool.run_chunks_until(
                photons,
                0..chunk_count(photons),
                &ProgressBar::hidden(),
                &stop,
                |k| k,
                |k, t| seen.push((k, t)),
            );
            assert!(!complete);
            assert_eq!(seen, (0..7).map(|k| (k, k)).collect::<Vec<_>>());
            let never = pool.run_until(
                10 * CHUNK_PHOTONS,
                &ProgressBar::hidden(),
                Sum::default(),
                &|| false,
                |k| Sum(vec![k]),
            );
            assert_eq!(never.map(|s| s.0), Some((0..10).collect()));
            let at_once = pool.run_until(
                10 * CHUNK_PHOTONS,
                &ProgressBar::hidden(),
                Sum::default(),
                &|| true,
                |k| Sum(vec![k]),
            );
            assert!(at_once.is_none());
        }
    }
}
