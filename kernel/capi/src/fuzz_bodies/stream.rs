//! The stream body: the RNG streams in caller-owned state, and SplitMix64's mix.

use rand_core::{Rng, SeedableRng};
use sss_kernel::rng::{self, Stream};

use super::{Buf, Bytes, Expect, Mode};
use crate::status::SSS_OK;
use crate::stream::{
    sss_mix64, sss_stream_init, sss_stream_next_u32, sss_stream_next_u64, sss_unit_f32,
    sss_unit_f64, SssStream,
};

/// The kernel's generator in the state `s` (its words little-endian, as the kernel
/// seeds xoshiro256++).
fn reference(s: &SssStream) -> Stream {
    let mut bytes = [0u8; 32];
    for (chunk, word) in bytes.chunks_exact_mut(8).zip(s.s) {
        chunk.copy_from_slice(&word.to_le_bytes());
    }
    Stream::from_seed(bytes)
}

/// One draw and its result as bits.
fn draw(op: u8, p: *mut SssStream) -> u64 {
    // SAFETY: `p` is NULL, misaligned (the functions check) or a live state.
    match op {
        // SAFETY: see above: each pointer is NULL, misaligned (the function checks) or valid.
        0 => unsafe { sss_stream_next_u64(p) },
        // SAFETY: see above: each pointer is NULL, misaligned (the function checks) or valid.
        1 => u64::from(unsafe { sss_stream_next_u32(p) }),
        // SAFETY: see above: each pointer is NULL, misaligned (the function checks) or valid.
        2 => u64::from(unsafe { sss_unit_f32(p) }.to_bits()),
        // SAFETY: see above: each pointer is NULL, misaligned (the function checks) or valid.
        _ => unsafe { sss_unit_f64(p) }.to_bits(),
    }
}

/// The same draw from the reference generator.
fn draw_reference(op: u8, g: &mut Stream) -> u64 {
    match op {
        0 => g.next_u64(),
        1 => u64::from(g.next_u32()),
        2 => u64::from(rng::unit_f32(g).to_bits()),
        _ => rng::unit_f64(g).to_bits(),
    }
}

/// The stream body.
///
/// Decodes a seed and index (or an arbitrary state, the all-zero one included), pointer
/// modes, and up to 64 draws, and asserts:
/// * `sss_stream_init`: `SSS_ERR_NULL` and nothing written for a NULL or misaligned
///   `out`; else `SSS_OK` and the kernel's `rng::stream_state(seed, index)`;
/// * `sss_stream_next_u64`, `_next_u32`, `sss_unit_f32`, `sss_unit_f64`: the same values
///   as the kernel's generator from the same state, and the same state after; the unit
///   draws in [0, 1); a NULL or misaligned stream gives 0 and its memory is untouched;
/// * `sss_mix64` equals `rng::mix64`;
/// * every sequence twice, with the same bits.
pub fn stream(data: &[u8]) {
    let mut b = Bytes::new(data);
    let (seed, index, mode) = (b.u64(), b.u64(), b.mode());
    let init = || {
        let mut out = Buf::out(mode);
        // SAFETY: `out` is NULL, misaligned or writable as a stream.
        let s = unsafe { sss_stream_init(seed, index, out.ptr()) };
        (s, out)
    };
    let ((s, out), (s2, out2)) = (init(), init());
    assert_eq!(
        (s, out.bytes()),
        (s2, out2.bytes()),
        "sss_stream_init: not deterministic"
    );
    Expect::new().ptr(mode).check("sss_stream_init", s);
    if s == SSS_OK {
        let state: SssStream = out.get();
        assert_eq!(state.s, rng::stream_state(seed, index), "sss_stream_init");
    } else {
        assert!(out.untouched(), "sss_stream_init: wrote on error");
    }

    let start = match b.pick(4) {
        0 => SssStream::default(),
        1 => SssStream {
            s: [b.u64(), b.u64(), b.u64(), b.u64()],
        },
        _ => SssStream {
            s: rng::stream_state(seed, index),
        },
    };
    let ops: [(u8, Mode); 64] = core::array::from_fn(|_| (b.pick(4), b.mode()));
    let n = usize::from(b.u8() % 65);
    let run = || {
        let mut state = start;
        let mut g = reference(&start);
        let mut results = [0u64; 64];
        for (i, &(op, mode)) in ops.iter().take(n).enumerate() {
            let got = if mode == Mode::Valid {
                let v = draw(op, &mut state);
                assert_eq!(v, draw_reference(op, &mut g), "draw {i} (op {op})");
                assert_eq!(state, crate::stream::store(&g), "state after draw {i}");
                v
            } else {
                let mut buf = Buf::input(mode, state);
                let before = *buf.bytes();
                let v = draw(op, buf.ptr());
                assert_eq!(v, 0, "draw {i} (op {op}) from a NULL or misaligned stream");
                assert_eq!(
                    *buf.bytes(),
                    before,
                    "a NULL or misaligned stream was written"
                );
                v
            };
            match op {
                2 => assert!((0.0..1.0).contains(&f32::from_bits(got as u32)), "unit_f32"),
                3 => assert!((0.0..1.0).contains(&f64::from_bits(got)), "unit_f64"),
                _ => {}
            }
            results[i] = got;
        }
        (results, state)
    };
    assert_eq!(run(), run(), "draws not deterministic");

    let z = b.u64();
    // `sss_mix64` takes no pointer.
    assert_eq!(sss_mix64(z), rng::mix64(z), "sss_mix64");
    assert_eq!(sss_mix64(z), sss_mix64(z), "sss_mix64: not deterministic");
}
