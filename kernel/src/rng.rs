//! Random-number streams and unit floats (method §8).
//!
//! Every photon, and every (pixel, sample) of an image, draws from its own
//! `Xoshiro256PlusPlus` stream, seeded from (global seed, stream index) by a SplitMix64
//! mix, so a result depends only on the seed and the work: never on threads, tile order or
//! machine. The walks take `&mut impl Rng`, so an embedding renderer can bring its own
//! generator.

use rand_core::{Rng, SeedableRng};
use rand_xoshiro::Xoshiro256PlusPlus;

/// The kernel's generator: xoshiro256++ (Blackman & Vigna 2019), 256 bits of state.
pub type Stream = Xoshiro256PlusPlus;

/// SplitMix64's increment, 2⁶⁴/φ.
const GOLDEN_GAMMA: u64 = 0x9E37_79B9_7F4A_7C15;

/// SplitMix64's output function (Steele, Lea & Flood 2014, Stafford's mix 13): a
/// bijection of u64 with full avalanche.
#[must_use]
pub const fn mix64(mut z: u64) -> u64 {
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// The 256-bit xoshiro state of stream `index` under `seed`.
///
/// `s = mix64(mix64(seed) ^ index)`, then the state words are the SplitMix64 outputs
/// `mix64(s + k·γ)` for k = 1..4. For a fixed seed, distinct indices give distinct `s`
/// (both steps are bijections), hence distinct, unrelated streams.
#[must_use]
pub const fn stream_state(seed: u64, index: u64) -> [u64; 4] {
    let s = mix64(mix64(seed) ^ index);
    [
        mix64(s.wrapping_add(GOLDEN_GAMMA)),
        mix64(s.wrapping_add(GOLDEN_GAMMA.wrapping_mul(2))),
        mix64(s.wrapping_add(GOLDEN_GAMMA.wrapping_mul(3))),
        mix64(s.wrapping_add(GOLDEN_GAMMA.wrapping_mul(4))),
    ]
}

/// The generator of stream `index` under `seed` (see [`stream_state`]).
///
/// Value-stable: the outputs for a given (seed, index) are part of the kernel's contract
/// (see the `value_stability` tests).
#[must_use]
pub fn stream(seed: u64, index: u64) -> Stream {
    let words = stream_state(seed, index);
    let mut bytes = [0u8; 32];
    for (chunk, word) in bytes.chunks_exact_mut(8).zip(words) {
        chunk.copy_from_slice(&word.to_le_bytes());
    }
    Xoshiro256PlusPlus::from_seed(bytes)
}

/// 2⁻²⁴, the spacing of [`unit_f32`]'s outputs.
const F32_UNIT: f32 = 1.0 / 16_777_216.0;
/// 2⁻⁵³, the spacing of [`unit_f64`]'s outputs.
const F64_UNIT: f64 = 1.0 / 9_007_199_254_740_992.0;

/// A uniform f32 in [0, 1) from the top 24 bits of one `next_u32`: `(x >> 8) · 2⁻²⁴`.
///
/// Every output is exactly representable; the largest is 1 − 2⁻²⁴, never 1.0.
#[must_use]
#[inline]
pub fn unit_f32<R: Rng + ?Sized>(rng: &mut R) -> f32 {
    unit_f32_from_bits(rng.next_u32())
}

/// The [`unit_f32`] of the 32-bit output `x`: `(x >> 8) · 2⁻²⁴`, in [0, 1 − 2⁻²⁴].
#[must_use]
#[inline]
pub const fn unit_f32_from_bits(x: u32) -> f32 {
    (x >> 8) as f32 * F32_UNIT
}

/// Two uniform f32 in [0, 1) from one `next_u64`, each from the top 24 bits of one of its
/// 32-bit halves: `((x >> 40) · 2⁻²⁴, ((x as u32) >> 8) · 2⁻²⁴)`.
///
/// Each is a [`unit_f32`] of a u32 (method §8), at half the generator steps: the first
/// equals what [`unit_f32`] would return from the same state, since xoshiro256++'s
/// `next_u32` is the high half of its `next_u64`. The low half is as good as the high
/// one: the ++ scrambler (a rotation and an addition over all 64 bits) leaves no linear
/// artefacts in the low bits, unlike xoshiro256+, whose lowest bits are weak; rand_xoshiro
/// takes the high half for `next_u32` for all its variants alike. Bits 0–7 are not used.
/// The two values are independent and uniform on the grid k·2⁻²⁴ (for a generator whose
/// 64-bit outputs are), the largest 1 − 2⁻²⁴, never 1.0.
#[must_use]
#[inline]
pub fn unit_f32_pair<R: Rng + ?Sized>(rng: &mut R) -> (f32, f32) {
    let x = rng.next_u64();
    (
        unit_f32_from_bits((x >> 32) as u32),
        unit_f32_from_bits(x as u32),
    )
}

/// A uniform f64 in [0, 1) from the top 53 bits of one `next_u64`: `(x >> 11) · 2⁻⁵³`.
///
/// The largest output is 1 − 2⁻⁵³, never 1.0.
#[must_use]
#[inline]
pub fn unit_f64<R: Rng + ?Sized>(rng: &mut R) -> f64 {
    (rng.next_u64() >> 11) as f64 * F64_UNIT
}
