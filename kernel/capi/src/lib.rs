//! # sss-capi
//!
//! The C ABI of [`sss_kernel`]: media, the Jensen and corrected dipoles, the RNG streams,
//! and the photon and eye walks with host callbacks for the surface, the tally, the light
//! connection and the hybrid hand-off. Its header, `include/sss.h`, is generated from this
//! crate by cbindgen (`cbindgen.toml`) and committed; `docs/embedding.md` in the repository
//! is the guide for C and Rust embedders.
//!
//! `#![no_std]`, no allocation, no global or static mutable state: every object
//! ([`SssMedium`], [`SssStream`], [`SssDipolePair`], the callback tables) is a fixed-size
//! `#[repr(C)]` struct that the caller owns, so every function is re-entrant and may run on
//! any number of threads at once, on distinct objects. The staticlib builds for
//! `thumbv7em-none-eabihf` as for the host.
//!
//! ## Arguments are validated first
//! Every entry point checks its arguments before it does anything else, and answers a bad
//! one with a status code ([`SSS_ERR_NULL`], [`SSS_ERR_NAN`], [`SSS_ERR_DOMAIN`],
//! [`SSS_ERR_SIZE`]; [`sss_status_message`] names them) without writing its outputs. A
//! pointer that is NULL or misaligned is [`SSS_ERR_NULL`]; a NaN argument is
//! [`SSS_ERR_NAN`]; a value outside its domain (a negative σ, |g| ≥ 1, a non-unit direction,
//! an unknown enumerator, …) is [`SSS_ERR_DOMAIN`]. A medium's error is explained, naming
//! the parameter and its domain, by [`sss_medium_error_message`].
//!
//! Objects a caller may have edited by hand are validated again where they are used: a
//! [`SssMedium`] is rebuilt through [`sss_kernel::Medium::new`] by every function that
//! takes one, so a medium whose fields were overwritten with nonsense is
//! [`SSS_ERR_DOMAIN`], never undefined behaviour.
//!
//! ## Callback outputs are validated too
//! A host callback that returns garbage (a NaN or negative distance, a hit beyond the
//! segment, a non-unit or NaN normal, an infinite irradiance, a return code other than 0
//! or 1, an output it never wrote) does not reach the kernel: the value is replaced by the
//! conservative answer (no hit, not free, no light, zero irradiance; for a closest point,
//! the query point itself with normal +z at distance 0), the replacement is counted in
//! [`SssWalkSummary::callback_faults`], the walk runs to its end, and the walk returns
//! [`SSS_ERR_CALLBACK`] with its summary written. Every walk is bounded by
//! [`SssWalkConfig::max_events`] scattering events and as many reflections, whatever the
//! callbacks say.
//!
//! ## Panic policy
//! No panic crosses the C boundary. The kernel's functions do not panic on any input (they
//! are total, and fuzzed), and every entry point here validates its arguments before it
//! calls them, with no indexing, unwrapping or arithmetic that could panic in between. If a
//! panic were ever reached all the same, it would not unwind into C: on hosted targets the
//! crate links std's panic runtime and a panic in an `extern "C"` function aborts the
//! process; on bare-metal targets (`target_os = "none"`) the crate's own
//! `#[panic_handler]` (feature `panic-handler`, on by default) parks the core in an
//! endless loop. A Rust firmware that links the rlib with a handler of its own builds this
//! crate with `default-features = false`.
//!
//! ## The ABI version
//! [`sss_abi_version`] returns [`SSS_ABI_VERSION`], `major << 16 | minor`. Within one major
//! version, every function, constant, struct layout and callback contract of the header
//! stays as it is; a minor version only adds: new functions, new constants and enumerator
//! values, and new fields at the end of a callback table (whose `size` then grows, and
//! whose earlier sizes stay accepted). A program built against header version `h` runs
//! with a library of version `l` when `l >> 16 == h >> 16` and `(l & 0xffff) >= (h &
//! 0xffff)`. The numerical values are covered by the kernel's determinism promise, not by
//! the ABI version: a change of the bits for a fixed seed is announced in the changelog.
//!
//! ## Determinism
//! Every function returns the same bits as the Rust API of [`sss_kernel`] for the same
//! inputs, on every target (method §8); a walk whose callbacks compute their answers the
//! way the kernel's analytic surfaces do returns the same bits as the kernel's walk on
//! that surface. That holds for C callbacks compiled without contraction of `a * b + c`
//! into a fused multiply-add (`-ffp-contract=off`, the default of `-std=c11` in GCC) and
//! without `-ffast-math`.
#![no_std]
#![deny(missing_docs)]
#![deny(unsafe_op_in_unsafe_fn)]
#![deny(clippy::undocumented_unsafe_blocks)]
// NaN handling is deliberate: `!(x > 0.0)` is true for NaN, which is the point.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

// Hosted targets link std for its panic runtime only (a panic aborts at the `extern "C"`
// boundary); nothing in this crate uses std.
#[cfg(not(target_os = "none"))]
extern crate std;

mod dipole;
mod eye;
#[cfg(all(feature = "fuzz-bodies", not(target_os = "none")))]
pub mod fuzz_bodies;
#[cfg(feature = "golden")]
mod golden;
mod medium;
mod probe;
mod ptr;
mod status;
mod stream;
mod surface;
mod types;
mod walk;

pub use dipole::*;
pub use eye::*;
#[cfg(feature = "golden")]
pub use golden::*;
pub use medium::*;
pub use probe::*;
pub use status::*;
pub use stream::*;
pub use surface::*;
pub use types::*;
pub use walk::*;

/// The ABI version of the header this library was built from: `major << 16 | minor`
/// (see [`sss_abi_version`]).
pub const SSS_ABI_VERSION: u32 = 1 << 16 | 1;

/// The ABI version of the library, [`SSS_ABI_VERSION`]: `major << 16 | minor`.
///
/// Within one major version every function, constant, struct layout and callback contract
/// stays as it is; a minor version only adds (functions, constants, enumerator values,
/// fields at the end of a callback table, whose earlier sizes stay accepted). A program
/// built against the header's `SSS_ABI_VERSION` `h` may use a library of version `l` when
/// `l >> 16 == h >> 16` and `(l & 0xffff) >= (h & 0xffff)`.
#[no_mangle]
pub extern "C" fn sss_abi_version() -> u32 {
    SSS_ABI_VERSION
}

/// The panic handler of bare-metal builds: unreachable (see the crate docs, "Panic
/// policy"); if it were reached, it would park the core rather than return into C.
#[cfg(all(target_os = "none", feature = "panic-handler", not(test)))]
#[panic_handler]
fn panic(_: &core::panic::PanicInfo) -> ! {
    loop {
        core::hint::spin_loop();
    }
}
