//! The hash: 64-bit FNV-1a (Fowler, Noll, Vo) over little-endian bit patterns.
//!
//! FNV-1a is chosen for being explicit and tiny: offset basis 0xcbf29ce484222325, prime
//! 0x100000001b3, one xor and one wrapping multiply per byte, no tables, no platform
//! dependence. It is not a cryptographic hash; it only has to change when any hashed bit
//! changes, which it does for single-bit changes with overwhelming probability.
//!
//! Floats are hashed by their bit patterns (`to_bits`, little-endian), so +0.0 and −0.0
//! differ and every ulp counts. NaNs are canonicalised first (to 0x7fc00000 and
//! 0x7ff8000000000000): x86 and ARM produce different NaN payloads and signs for the same
//! invalid operation, and wasm leaves them unspecified. There should be none; each
//! [`Hasher`] counts the NaNs it canonicalised so that a report can say so.

use sss_kernel::Vec3;

/// FNV-1a's 64-bit offset basis.
pub const FNV_OFFSET_BASIS: u64 = 0xcbf2_9ce4_8422_2325;
/// FNV-1a's 64-bit prime, 2⁴⁰ + 2⁸ + 0xb3.
pub const FNV_PRIME: u64 = 0x0000_0100_0000_01b3;
/// The bit pattern every f32 NaN is hashed as (the quiet NaN with no payload).
pub const CANONICAL_NAN_F32: u32 = 0x7fc0_0000;
/// The bit pattern every f64 NaN is hashed as (the quiet NaN with no payload).
pub const CANONICAL_NAN_F64: u64 = 0x7ff8_0000_0000_0000;

/// The f32 bit pattern that is hashed: `to_bits`, with every NaN mapped to
/// [`CANONICAL_NAN_F32`].
#[must_use]
pub fn canonical_bits_f32(x: f32) -> u32 {
    if x.is_nan() {
        CANONICAL_NAN_F32
    } else {
        x.to_bits()
    }
}

/// The f64 bit pattern that is hashed: `to_bits`, with every NaN mapped to
/// [`CANONICAL_NAN_F64`].
#[must_use]
pub fn canonical_bits_f64(x: f64) -> u64 {
    if x.is_nan() {
        CANONICAL_NAN_F64
    } else {
        x.to_bits()
    }
}

/// A running FNV-1a hash that also counts the values fed to it and the NaNs among them.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Hasher {
    state: u64,
    values: u32,
    nans: u32,
}

impl Default for Hasher {
    fn default() -> Self {
        Self::new()
    }
}

impl Hasher {
    /// An empty hash (state = the offset basis).
    #[must_use]
    pub const fn new() -> Self {
        Self {
            state: FNV_OFFSET_BASIS,
            values: 0,
            nans: 0,
        }
    }

    /// Feeds raw bytes, in order (not counted as values).
    pub fn bytes(&mut self, bytes: &[u8]) {
        let mut state = self.state;
        for &b in bytes {
            state ^= u64::from(b);
            state = state.wrapping_mul(FNV_PRIME);
        }
        self.state = state;
    }

    /// Feeds a u32 as 4 little-endian bytes.
    pub fn u32(&mut self, x: u32) {
        self.values = self.values.wrapping_add(1);
        self.bytes(&x.to_le_bytes());
    }

    /// Feeds a u64 as 8 little-endian bytes.
    pub fn u64(&mut self, x: u64) {
        self.values = self.values.wrapping_add(1);
        self.bytes(&x.to_le_bytes());
    }

    /// Feeds a bool as the u32 0 or 1.
    pub fn bool(&mut self, x: bool) {
        self.u32(u32::from(x));
    }

    /// Feeds an f32's canonical bit pattern ([`canonical_bits_f32`]).
    pub fn f32(&mut self, x: f32) {
        if x.is_nan() {
            self.nans = self.nans.wrapping_add(1);
        }
        self.u32(canonical_bits_f32(x));
    }

    /// Feeds an f64's canonical bit pattern ([`canonical_bits_f64`]).
    pub fn f64(&mut self, x: f64) {
        if x.is_nan() {
            self.nans = self.nans.wrapping_add(1);
        }
        self.u64(canonical_bits_f64(x));
    }

    /// Feeds x, y, z as three f32.
    pub fn vec3(&mut self, v: Vec3) {
        self.f32(v.x);
        self.f32(v.y);
        self.f32(v.z);
    }

    /// The hash of everything fed so far.
    #[must_use]
    pub const fn finish(&self) -> u64 {
        self.state
    }

    /// How many values (u32, u64, bool, f32, f64; a Vec3 is three) were fed.
    #[must_use]
    pub const fn values(&self) -> u32 {
        self.values
    }

    /// How many of the floats fed were NaN (and hashed as the canonical NaN).
    #[must_use]
    pub const fn nans(&self) -> u32 {
        self.nans
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fnv1a_reference_values() {
        // The published FNV-1a 64 test vectors: "" and "a" and "foobar".
        let mut h = Hasher::new();
        assert_eq!(h.finish(), 0xcbf2_9ce4_8422_2325);
        h.bytes(b"a");
        assert_eq!(h.finish(), 0xaf63_dc4c_8601_ec8c);
        let mut h = Hasher::new();
        h.bytes(b"foobar");
        assert_eq!(h.finish(), 0x8594_4171_f739_67e8);
    }

    #[test]
    fn nans_are_canonical_and_counted() {
        let mut a = Hasher::new();
        let mut b = Hasher::new();
        a.f32(f32::from_bits(0x7fc0_0001));
        b.f32(f32::from_bits(0xffc0_0000));
        assert_eq!(a.finish(), b.finish());
        assert_eq!(a.nans(), 1);
        let mut c = Hasher::new();
        let mut d = Hasher::new();
        c.f64(f64::from_bits(0x7ff0_0000_0000_0001));
        d.f64(-f64::NAN);
        assert_eq!(c.finish(), d.finish());
        // Signed zeros are distinct values and hash differently.
        let mut e = Hasher::new();
        let mut f = Hasher::new();
        e.f32(0.0);
        f.f32(-0.0);
        assert_ne!(e.finish(), f.finish());
    }
}
