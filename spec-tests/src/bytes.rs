//! Deterministic pseudo-random byte strings, for replaying the fuzz bodies on stable.
//!
//! SplitMix64 (Steele, Lea & Flood 2014) from a fixed seed: the same strings on every run
//! and machine, so a failure in `tests/fuzz_replay.rs` reproduces by its index alone.

/// SplitMix64's state step and output.
fn splitmix64(state: &mut u64) -> u64 {
    *state = state.wrapping_add(0x9E37_79B9_7F4A_7C15);
    let mut z = *state;
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// The `index`-th byte string of the family `seed`: length in `0..=max_len`, bytes from
/// SplitMix64. A quarter of the strings mix in runs of 0x00 and 0xff and a few special
/// f32 patterns (±0, ±∞, NaN, 1.0, the largest f32 below 1), the bytes that break
/// numerical code most often.
#[must_use]
pub fn pseudo_random_bytes(seed: u64, index: u64, max_len: usize) -> Vec<u8> {
    let mut state = seed ^ index.wrapping_mul(0xD1B5_4A32_D192_ED03);
    let len = (splitmix64(&mut state) % (max_len as u64 + 1)) as usize;
    let mut out = Vec::with_capacity(len + 8);
    let special = splitmix64(&mut state) % 4 == 0;
    const PATTERNS: [u32; 9] = [
        0x0000_0000,
        0x8000_0000,
        0x7f80_0000,
        0xff80_0000,
        0x7fc0_0000,
        0x3f80_0000,
        0x3f7f_ffff,
        0x0000_0001,
        0x7f7f_ffff,
    ];
    while out.len() < len {
        let word = splitmix64(&mut state);
        if special && word % 3 == 0 {
            let p = PATTERNS[(word >> 8) as usize % PATTERNS.len()];
            out.extend_from_slice(&p.to_le_bytes());
        } else if special && word % 5 == 0 {
            let fill = if word & 1 == 0 { 0x00 } else { 0xff };
            out.extend(std::iter::repeat_n(fill, 1 + (word >> 16) as usize % 16));
        } else {
            out.extend_from_slice(&word.to_le_bytes());
        }
    }
    out.truncate(len);
    out
}
