//! Random-number streams (method §8) in caller-owned state: the kernel's xoshiro256++
//! generator, stored as its four state words.

use core::convert::Infallible;

use rand_core::{Rng, SeedableRng, TryRng};
use sss_kernel::rng::{self, Stream};

use crate::ptr;
use crate::status::{SssStatus, SSS_ERR_NULL, SSS_OK};

/// The 256-bit state of one xoshiro256++ stream (32 bytes), owned by the caller: the
/// state words of `sss_kernel::rng::Stream`.
///
/// Made by [`sss_stream_init`]; advanced in place by the draws and by the walks, which
/// leave it where the walk stopped drawing. An all-zero state (which no seed produces) is
/// read as xoshiro's fallback seed, as the kernel's generator reads it.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct SssStream {
    /// The four state words s₀ … s₃.
    pub s: [u64; 4],
}

/// The kernel's generator in the state `s`.
pub(crate) fn load(s: &SssStream) -> Stream {
    let mut bytes = [0u8; 32];
    for (chunk, word) in bytes.chunks_exact_mut(8).zip(s.s) {
        chunk.copy_from_slice(&word.to_le_bytes());
    }
    Stream::from_seed(bytes)
}

/// The state of the kernel's generator `g`.
pub(crate) fn store(g: &Stream) -> SssStream {
    let bytes = g.state();
    let mut s = [0u64; 4];
    for (word, chunk) in s.iter_mut().zip(bytes.chunks_exact(8)) {
        let mut b = [0u8; 8];
        b.copy_from_slice(chunk);
        *word = u64::from_le_bytes(b);
    }
    SssStream { s }
}

/// Writes the state of stream `index` under `seed`, `sss_kernel::rng::stream(seed,
/// index)`, to `*out`: distinct indices give distinct, unrelated streams.
///
/// # Safety
/// `out` is NULL or writable as an `SssStream`.
#[no_mangle]
pub unsafe extern "C" fn sss_stream_init(seed: u64, index: u64, out: *mut SssStream) -> SssStatus {
    if !ptr::usable(out) {
        return SSS_ERR_NULL;
    }
    // SAFETY: `out` is usable (checked) and writable (this function's contract).
    unsafe { ptr::write(out, store(&rng::stream(seed, index))) };
    SSS_OK
}

/// Runs `f` on the generator in `*stream` and stores its new state; `None` if `stream` is
/// NULL or misaligned.
///
/// # Safety
/// `stream` is NULL or readable and writable as an `SssStream`.
unsafe fn draw<T>(stream: *mut SssStream, f: impl FnOnce(&mut Stream) -> T) -> Option<T> {
    // SAFETY: the caller's contract, passed on.
    let state = unsafe { ptr::read(stream) }?;
    let mut g = load(&state);
    let value = f(&mut g);
    // SAFETY: `stream` was readable above, so it is non-null and aligned; writable by the
    // caller's contract.
    unsafe { ptr::write(stream, store(&g)) };
    Some(value)
}

/// The next 64-bit output of the stream (`Rng::next_u64`); 0 for a NULL or misaligned
/// `stream`, which is not touched.
///
/// # Safety
/// `stream` is NULL or readable and writable as an `SssStream`.
#[no_mangle]
pub unsafe extern "C" fn sss_stream_next_u64(stream: *mut SssStream) -> u64 {
    // SAFETY: this function's contract, passed on.
    unsafe { draw(stream, |g| g.next_u64()) }.unwrap_or(0)
}

/// The next 32-bit output (`Rng::next_u32`: the high half of one 64-bit output); 0 for a
/// NULL or misaligned `stream`.
///
/// # Safety
/// `stream` is NULL or readable and writable as an `SssStream`.
#[no_mangle]
pub unsafe extern "C" fn sss_stream_next_u32(stream: *mut SssStream) -> u32 {
    // SAFETY: this function's contract, passed on.
    unsafe { draw(stream, |g| g.next_u32()) }.unwrap_or(0)
}

/// A uniform float in [0, 1) from one 32-bit output, `sss_kernel::rng::unit_f32`; 0 for a
/// NULL or misaligned `stream`.
///
/// # Safety
/// `stream` is NULL or readable and writable as an `SssStream`.
#[no_mangle]
pub unsafe extern "C" fn sss_unit_f32(stream: *mut SssStream) -> f32 {
    // SAFETY: this function's contract, passed on.
    unsafe { draw(stream, rng::unit_f32) }.unwrap_or(0.0)
}

/// A uniform double in [0, 1) from one 64-bit output, `sss_kernel::rng::unit_f64`; 0 for
/// a NULL or misaligned `stream`.
///
/// # Safety
/// `stream` is NULL or readable and writable as an `SssStream`.
#[no_mangle]
pub unsafe extern "C" fn sss_unit_f64(stream: *mut SssStream) -> f64 {
    // SAFETY: this function's contract, passed on.
    unsafe { draw(stream, rng::unit_f64) }.unwrap_or(0.0)
}

/// SplitMix64's output function, `sss_kernel::rng::mix64` (the mix behind the stream
/// seeding).
#[no_mangle]
pub extern "C" fn sss_mix64(z: u64) -> u64 {
    rng::mix64(z)
}

/// The generator of a walk whose callbacks draw from the same stream: every draw goes
/// through the caller's `SssStream`, so the walk and the callbacks (which receive the same
/// pointer) advance one sequence, in order.
pub(crate) struct SharedStream {
    /// Checked usable when built; never turned into a reference.
    ptr: *mut SssStream,
}

impl SharedStream {
    /// # Safety
    /// `ptr` is non-null, aligned, and readable and writable as an `SssStream` for as long
    /// as the `SharedStream` is used; nothing holds a reference to it meanwhile.
    pub(crate) unsafe fn new(ptr: *mut SssStream) -> Self {
        Self { ptr }
    }

    pub(crate) fn as_ptr(&self) -> *mut SssStream {
        self.ptr
    }

    fn with<T>(&mut self, f: impl FnOnce(&mut Stream) -> T) -> T {
        // SAFETY: `new`'s contract: the pointer stays valid for reads and writes, and no
        // reference to it is alive while this copies the state in and out.
        let mut g = load(&unsafe { self.ptr.read() });
        let value = f(&mut g);
        // SAFETY: as above.
        unsafe { self.ptr.write(store(&g)) };
        value
    }
}

impl TryRng for SharedStream {
    type Error = Infallible;

    fn try_next_u32(&mut self) -> Result<u32, Infallible> {
        Ok(self.with(|g| g.next_u32()))
    }

    fn try_next_u64(&mut self) -> Result<u64, Infallible> {
        Ok(self.with(|g| g.next_u64()))
    }

    fn try_fill_bytes(&mut self, dst: &mut [u8]) -> Result<(), Infallible> {
        self.with(|g| g.fill_bytes(dst));
        Ok(())
    }
}
