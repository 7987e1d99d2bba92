//! The bodies of the fuzz targets for what `sss` reads from its users: TOML scenes, OBJ,
//! PLY and OFF meshes, the BVH built on what they parse, shard partial files and
//! `sss merge`, and every entry point of the C ABI.
//!
//! `fuzz/fuzz_targets/<name>.rs` calls the body under libFuzzer (nightly), and
//! `tests/replay.rs` calls the same function on stable over every file in
//! `fuzz/regressions/<name>/`, over the seed inputs of [`seeds`], and over a few thousand
//! deterministic pseudo-random byte strings, so every crash the fuzzer finds becomes an
//! ordinary regression test.
//!
//! Each body asserts (panics on failure, which libFuzzer reports as a crash):
//! * no panic in the code under test: bad input is a typed error;
//! * every answer finite where it is a number, and the query answers of the BVH equal a
//!   brute-force reference;
//! * the resource bounds of [`Budget`]: the peak heap use of one call stays under a stated
//!   affine function of the input's length (docs/fuzzing.md lists them).
//!
//! The heap is measured by a counting global allocator that this crate installs
//! ([`peak_alloc::PeakAlloc`]), so every binary that links the bodies measures the same way.
//! The measurement is process-wide: run the bodies one at a time ([`Budget::check`] holds a
//! lock for the call).

#![forbid(unsafe_code)]
#![deny(missing_docs)]

use std::sync::Mutex;

use peak_alloc::PeakAlloc;

pub mod bvh;
pub mod capi;
pub mod mesh;
pub mod scene;
pub mod seeds;
pub mod shard;

/// The counting allocator under every binary that links this crate.
#[global_allocator]
static HEAP: PeakAlloc = PeakAlloc;

/// Serialises measured calls: the allocator's counters are process-wide.
static MEASURE: Mutex<()> = Mutex::new(());

/// A fuzz body: decodes `data` and asserts its properties (panics on failure).
pub type Body = fn(&[u8]);

/// Every target, by its name in `fuzz/Cargo.toml`, with its body.
pub const TARGETS: &[(&str, Body)] = &[
    ("scene_toml", scene::scene_toml),
    ("scene_structured", scene::scene_structured),
    ("shard_partial", shard::shard_partial),
    ("shard_merge", shard::shard_merge),
    ("capi_medium", capi::medium),
    ("capi_dipole", capi::dipole),
    ("capi_stream", capi::stream),
    ("capi_misc", capi::misc),
    ("capi_walk", capi::walk),
    ("capi_eye", capi::eye),
    ("mesh_obj", mesh::obj),
    ("mesh_ply", mesh::ply),
    ("mesh_off", mesh::off),
    ("bvh_structured", bvh::structured),
];

/// An upper bound on the heap one call may hold at its peak: `fixed + per_byte × len` bytes
/// for an input of `len` bytes.
#[derive(Clone, Copy, Debug)]
pub struct Budget {
    /// What the call may hold whatever its input (tables, the built-in bunny, ...), in bytes.
    pub fixed: usize,
    /// What each input byte may add, in bytes.
    pub per_byte: usize,
}

impl Budget {
    /// The bound for an input of `len` bytes.
    #[must_use]
    pub fn bound(self, len: usize) -> usize {
        self.fixed.saturating_add(self.per_byte.saturating_mul(len))
    }

    /// Runs `call` and returns its result, asserting that the heap it held at its peak (above
    /// what was held before it) stays within [`Budget::bound`] for `len` input bytes.
    ///
    /// # Panics
    /// If the bound is exceeded; `what` names the call in the message.
    pub fn check<T>(self, what: &str, len: usize, call: impl FnOnce() -> T) -> T {
        let (result, peak) = peak_heap(call);
        if RECORDING.load(std::sync::atomic::Ordering::Relaxed) {
            PEAKS.with(|p| p.borrow_mut().push((what.to_string(), len, peak)));
        }
        let bound = self.bound(len);
        assert!(
            peak <= bound,
            "{what}: peak heap {peak} bytes for a {len}-byte input, above the bound {bound} \
             ({} + {} per byte)",
            self.fixed,
            self.per_byte
        );
        result
    }
}

/// Whether [`Budget::check`] records its measurements ([`record_peaks`]).
static RECORDING: std::sync::atomic::AtomicBool = std::sync::atomic::AtomicBool::new(false);

/// From now on, [`Budget::check`] records every measurement for [`take_peaks`] (off by
/// default, so that a long fuzzing run keeps nothing).
pub fn record_peaks() {
    RECORDING.store(true, std::sync::atomic::Ordering::Relaxed);
}

thread_local! {
    /// Every measured call of this thread: (what, input length, peak heap in bytes).
    static PEAKS: std::cell::RefCell<Vec<(String, usize, usize)>> = const {
        std::cell::RefCell::new(Vec::new())
    };
}

/// Runs `call` and returns its result with the heap it held at its peak, in bytes above
/// what was held before it (process-wide: the caller keeps other threads quiet).
pub fn peak_heap<T>(call: impl FnOnce() -> T) -> (T, usize) {
    let guard = MEASURE
        .lock()
        .unwrap_or_else(std::sync::PoisonError::into_inner);
    let before = HEAP.current_usage();
    HEAP.reset_peak_usage();
    let result = call();
    let peak = HEAP.peak_usage().saturating_sub(before);
    drop(guard);
    (result, peak)
}

/// The measurements [`Budget::check`] made on this thread since the last call (after
/// [`record_peaks`]), taken:
/// (what, input length, peak heap in bytes). For measuring the budgets
/// (`examples/peaks.rs`).
#[must_use]
pub fn take_peaks() -> Vec<(String, usize, usize)> {
    PEAKS.with(|p| std::mem::take(&mut *p.borrow_mut()))
}

/// The body of target `name`, if there is one.
#[must_use]
pub fn body(name: &str) -> Option<Body> {
    TARGETS.iter().find(|(t, _)| *t == name).map(|(_, b)| *b)
}
