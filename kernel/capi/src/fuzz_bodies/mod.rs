//! The bodies of the C ABI's fuzz targets (feature `fuzz-bodies`): one `pub fn(&[u8])` per
//! target, registered in `sss-fuzz-bodies` (`harness/fuzz-bodies`), run by
//! `fuzz/fuzz_targets/capi_<name>.rs` under libFuzzer and replayed on stable over
//! `fuzz/regressions/capi_<name>/`.
//!
//! They live in this crate because they call the `extern "C"` functions through raw
//! pointers, which only this crate may do. Every argument is decoded from the input by
//! [`Bytes`]: float arguments are arbitrary bit patterns, edge values or realistic
//! magnitudes; pointers are valid, NULL or misaligned ([`Buf`]); enumerators and table
//! sizes are in or out of range; the host callbacks answer from the same bytes. Each body
//! asserts (panics on failure, which libFuzzer reports as a crash):
//! * every status is one the function documents, and the one the arguments call for: a
//!   NULL or misaligned required pointer is `SSS_ERR_NULL`, a NaN `SSS_ERR_NAN`, a value
//!   outside its domain `SSS_ERR_DOMAIN`, a bad table size `SSS_ERR_SIZE` (when several
//!   arguments are bad, any of their statuses), a valid call `SSS_OK`;
//! * on an error, every output is left as it was (each output buffer is filled with a
//!   sentinel, and checked byte for byte);
//! * on success, every output is finite and in its documented range;
//! * the same arguments give the same bits (every call is made twice);
//! * for the walks, the event bounds and the callback counts that follow from them, and
//!   the energy ledger.
//!
//! The bodies allocate nothing (`sss-fuzz-bodies` checks a zero heap budget around them):
//! every buffer is on the stack. Callbacks never panic (a panic cannot unwind through an
//! `extern "C"` function): they record what they saw, and the body asserts afterwards.
//!
//! | file | bodies |
//! |---|---|
//! | `medium.rs` | [`medium`] |
//! | `dipole.rs` | [`dipole`] |
//! | `stream.rs` | [`stream`] |
//! | `misc.rs` | [`misc`] |
//! | `walk.rs` | [`walk`], and the host surface and tally of both walks |
//! | `eye.rs` | [`eye`] |

// The bodies are test code: they assert with messages, and compare bits on purpose.
#![allow(clippy::float_cmp, clippy::missing_panics_doc)]

mod dipole;
mod eye;
mod medium;
mod misc;
mod stream;
mod walk;

pub use dipole::dipole;
pub use eye::eye;
pub use medium::medium;
pub use misc::misc;
pub use stream::stream;
pub use walk::walk;

use crate::status::{
    SssStatus, SSS_ERR_CALLBACK, SSS_ERR_DOMAIN, SSS_ERR_NAN, SSS_ERR_NULL, SSS_ERR_SIZE, SSS_OK,
};
use crate::types::SssVec3;

/// A fuzz body: decodes its input and asserts its properties (panics on failure).
pub type Body = fn(&[u8]);

/// Every body, by the name of its fuzz target.
pub const BODIES: &[(&str, Body)] = &[
    ("capi_medium", medium),
    ("capi_dipole", dipole),
    ("capi_stream", stream),
    ("capi_misc", misc),
    ("capi_walk", walk),
    ("capi_eye", eye),
];

/// The input, read front to back; past its end every read gives zeros.
#[derive(Clone, Copy, Debug)]
pub struct Bytes<'a> {
    data: &'a [u8],
    pos: usize,
}

/// Floats that the domains of the ABI turn on.
const SPECIAL_F32: [f32; 24] = [
    0.0,
    -0.0,
    1.0,
    -1.0,
    0.5,
    2.0,
    f32::NAN,
    -f32::NAN,
    f32::INFINITY,
    f32::NEG_INFINITY,
    f32::MAX,
    f32::MIN,
    f32::MIN_POSITIVE,
    -f32::MIN_POSITIVE,
    1e-45,
    f32::EPSILON,
    1.0 - f32::EPSILON / 2.0,
    1.0 + f32::EPSILON,
    0.999_999,
    1e-30,
    1e30,
    1.33,
    core::f32::consts::PI,
    0.1,
];

impl<'a> Bytes<'a> {
    /// A reader at the start of `data`.
    #[must_use]
    pub fn new(data: &'a [u8]) -> Self {
        Self { data, pos: 0 }
    }

    /// Whether every byte has been read.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.pos >= self.data.len()
    }

    /// The next byte (0 past the end).
    pub fn u8(&mut self) -> u8 {
        let b = self.data.get(self.pos).copied().unwrap_or(0);
        self.pos = self.pos.saturating_add(1);
        b
    }

    /// The next byte as a choice among `n` (n ≥ 1).
    pub fn pick(&mut self, n: u8) -> u8 {
        self.u8() % n
    }

    /// The next four bytes, little-endian.
    pub fn u32(&mut self) -> u32 {
        u32::from_le_bytes([self.u8(), self.u8(), self.u8(), self.u8()])
    }

    /// The next eight bytes, little-endian.
    pub fn u64(&mut self) -> u64 {
        u64::from(self.u32()) | u64::from(self.u32()) << 32
    }

    /// A uniform float in [0, 1].
    pub fn unit(&mut self) -> f32 {
        f32::from(u16::from_le_bytes([self.u8(), self.u8()])) / 65535.0
    }

    /// A float in [lo, hi] (finite bounds).
    pub fn in_range(&mut self, lo: f32, hi: f32) -> f32 {
        (lo + (hi - lo) * self.unit()).clamp(lo, hi)
    }

    /// A positive float 10^e for e uniform in [lo, hi].
    pub fn log_range(&mut self, lo: f32, hi: f32) -> f32 {
        libm::powf(10.0, self.in_range(lo, hi))
    }

    /// Any f32: an arbitrary bit pattern, an edge value, or a realistic magnitude.
    pub fn f32(&mut self) -> f32 {
        match self.pick(4) {
            0 => f32::from_bits(self.u32()),
            1 => SPECIAL_F32[usize::from(self.pick(SPECIAL_F32.len() as u8))],
            2 => self.in_range(-2.0, 2.0),
            _ => self.log_range(-3.0, 3.0),
        }
    }

    /// Usually a sane value from `sane`, sometimes any f32.
    pub fn mostly(&mut self, sane: impl FnOnce(&mut Self) -> f32) -> f32 {
        if self.pick(8) == 0 {
            self.f32()
        } else {
            sane(self)
        }
    }

    /// Any f64: an arbitrary bit pattern, an f32 of [`Bytes::f32`], or a realistic one.
    pub fn f64(&mut self) -> f64 {
        match self.pick(3) {
            0 => f64::from_bits(self.u64()),
            1 => f64::from(self.f32()),
            _ => f64::from(self.log_range(-3.0, 3.0)),
        }
    }

    /// A vector of three [`Bytes::f32`].
    pub fn vec3(&mut self) -> SssVec3 {
        SssVec3 {
            x: self.f32(),
            y: self.f32(),
            z: self.f32(),
        }
    }

    /// A unit vector, sometimes a non-unit one or garbage.
    pub fn direction(&mut self) -> SssVec3 {
        match self.pick(8) {
            0 => self.vec3(),
            1 => SssVec3 {
                x: 0.0,
                y: 0.0,
                z: if self.pick(2) == 0 { 1.0 } else { -1.0 },
            },
            _ => {
                let cos = self.in_range(-1.0, 1.0);
                let phi = self.in_range(0.0, core::f32::consts::TAU);
                let sin = libm::sqrtf((1.0 - cos * cos).max(0.0));
                let v = SssVec3 {
                    x: sin * libm::cosf(phi),
                    y: sin * libm::sinf(phi),
                    z: cos,
                };
                let len = libm::sqrtf(v.x * v.x + v.y * v.y + v.z * v.z);
                SssVec3 {
                    x: v.x / len,
                    y: v.y / len,
                    z: v.z / len,
                }
            }
        }
    }

    /// A pointer mode: mostly valid, sometimes NULL or misaligned.
    pub fn mode(&mut self) -> Mode {
        match self.pick(16) {
            0 => Mode::Null,
            1 => Mode::Misaligned,
            _ => Mode::Valid,
        }
    }
}

/// How a pointer argument is passed.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Mode {
    /// A valid, aligned pointer.
    Valid,
    /// NULL.
    Null,
    /// One byte past an aligned address (inside a buffer large enough for the object).
    Misaligned,
}

/// The byte every output buffer is filled with before a call.
const SENTINEL: u8 = 0xa5;

/// The capacity of a [`Buf`], in bytes.
const BUF_LEN: usize = 256;

/// Storage behind one pointer argument: aligned, filled with a sentinel byte, large enough
/// for the object at offset 0 or 1 (the misaligned mode).
#[repr(C, align(16))]
#[derive(Clone, Copy)]
pub struct Buf {
    bytes: [u8; BUF_LEN],
    mode: Mode,
}

impl Buf {
    /// An output buffer in `mode`, every byte the sentinel.
    #[must_use]
    pub fn out(mode: Mode) -> Self {
        Self {
            bytes: [SENTINEL; BUF_LEN],
            mode,
        }
    }

    /// An input buffer in `mode` holding `value` (at its offset; nothing for NULL).
    #[must_use]
    pub fn input<T: Copy>(mode: Mode, value: T) -> Self {
        let mut b = Self::out(mode);
        if mode != Mode::Null {
            b.set(value);
        }
        b
    }

    fn offset(&self) -> usize {
        usize::from(self.mode == Mode::Misaligned)
    }

    /// The pointer to pass: NULL, aligned, or misaligned by one byte.
    pub fn ptr<T>(&mut self) -> *mut T {
        assert!(
            core::mem::size_of::<T>() < BUF_LEN,
            "object too large for a Buf"
        );
        match self.mode {
            Mode::Null => core::ptr::null_mut(),
            Mode::Valid => self.bytes.as_mut_ptr().cast(),
            Mode::Misaligned => self.bytes.as_mut_ptr().wrapping_add(1).cast(),
        }
    }

    /// [`Buf::ptr`], as a const pointer.
    pub fn cptr<T>(&mut self) -> *const T {
        self.ptr::<T>().cast_const()
    }

    /// The object at the buffer's offset (plain data: any bit pattern is a value).
    #[must_use]
    pub fn get<T: Copy>(&self) -> T {
        assert!(
            core::mem::size_of::<T>() < BUF_LEN,
            "object too large for a Buf"
        );
        // SAFETY: the object lies inside `bytes` (size checked), read unaligned; every `T`
        // used by the bodies is plain data (integers, floats, arrays of them), valid for
        // any bit pattern.
        unsafe {
            self.bytes
                .as_ptr()
                .add(self.offset())
                .cast::<T>()
                .read_unaligned()
        }
    }

    /// Writes `value` at the buffer's offset.
    pub fn set<T: Copy>(&mut self, value: T) {
        assert!(
            core::mem::size_of::<T>() < BUF_LEN,
            "object too large for a Buf"
        );
        // SAFETY: the object lies inside `bytes` (size checked), written unaligned.
        unsafe {
            self.bytes
                .as_mut_ptr()
                .add(self.offset())
                .cast::<T>()
                .write_unaligned(value);
        }
    }

    /// Whether every byte is still the sentinel (nothing was written).
    #[must_use]
    pub fn untouched(&self) -> bool {
        self.bytes.iter().all(|&b| b == SENTINEL)
    }

    /// The raw bytes, for bit-for-bit comparisons.
    #[must_use]
    pub fn bytes(&self) -> &[u8; BUF_LEN] {
        &self.bytes
    }

    /// Whether the mode is [`Mode::Valid`].
    #[must_use]
    pub fn valid(&self) -> bool {
        self.mode == Mode::Valid
    }
}

/// The statuses that the arguments of a call allow: [`SSS_OK`] if none is bad, else the
/// status of any bad one.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Expect {
    bad: u8,
}

impl Expect {
    /// No bad argument yet.
    #[must_use]
    pub fn new() -> Self {
        Self::default()
    }

    /// Adds `status` as allowed (when `bad`).
    #[must_use]
    pub fn with(mut self, bad: bool, status: SssStatus) -> Self {
        if bad {
            self.bad |= 1 << status;
        }
        self
    }

    /// A pointer argument in `mode`: NULL and misaligned are [`SSS_ERR_NULL`].
    #[must_use]
    pub fn ptr(self, mode: Mode) -> Self {
        self.with(mode != Mode::Valid, SSS_ERR_NULL)
    }

    /// A float that must satisfy `ok`: NaN is [`SSS_ERR_NAN`], else not `ok` is
    /// [`SSS_ERR_DOMAIN`].
    #[must_use]
    pub fn f32(self, x: f32, ok: bool) -> Self {
        self.with(x.is_nan(), SSS_ERR_NAN)
            .with(!x.is_nan() && !ok, SSS_ERR_DOMAIN)
    }

    /// [`Expect::f32`] for an f64.
    #[must_use]
    pub fn f64(self, x: f64, ok: bool) -> Self {
        self.with(x.is_nan(), SSS_ERR_NAN)
            .with(!x.is_nan() && !ok, SSS_ERR_DOMAIN)
    }

    /// A vector that must be finite.
    #[must_use]
    pub fn finite(self, v: SssVec3) -> Self {
        let nan = v.x.is_nan() || v.y.is_nan() || v.z.is_nan();
        let inf = v.x.is_infinite() || v.y.is_infinite() || v.z.is_infinite();
        self.with(nan, SSS_ERR_NAN)
            .with(!nan && inf, SSS_ERR_DOMAIN)
    }

    /// A vector that must be unit within `SSS_UNIT_TOLERANCE`.
    #[must_use]
    pub fn unit(self, v: SssVec3) -> Self {
        let nan = v.x.is_nan() || v.y.is_nan() || v.z.is_nan();
        self.with(nan, SSS_ERR_NAN)
            .with(!nan && !v.is_unit(), SSS_ERR_DOMAIN)
    }

    /// Another call's error status (from a sub-object checked the same way), if any.
    #[must_use]
    pub fn status(self, status: SssStatus) -> Self {
        self.with(status != SSS_OK, status)
    }

    /// Whether no argument is bad.
    #[must_use]
    pub fn ok(self) -> bool {
        self.bad == 0
    }

    /// Asserts that `status` is one this call allows.
    ///
    /// # Panics
    /// If it is not.
    pub fn check(self, what: &str, status: SssStatus) {
        let allowed = if self.bad == 0 {
            status == SSS_OK
        } else {
            (0..8).contains(&status) && self.bad & (1 << status) != 0
        };
        assert!(
            allowed,
            "{what}: status {status}, expected {} (mask {:#b})",
            if self.bad == 0 { "SSS_OK" } else { "an error" },
            self.bad
        );
    }
}

/// Asserts that `status` is a documented code.
pub fn documented(what: &str, status: SssStatus) {
    assert!(
        [
            SSS_OK,
            SSS_ERR_NULL,
            SSS_ERR_NAN,
            SSS_ERR_DOMAIN,
            SSS_ERR_SIZE,
            SSS_ERR_CALLBACK
        ]
        .contains(&status),
        "{what}: undocumented status {status}"
    );
}

/// Asserts `x` finite and ≥ 0.
pub fn finite_nonneg(what: &str, x: f64) {
    assert!(x.is_finite() && x >= 0.0, "{what} = {x:e}");
}

/// Asserts `x` finite.
pub fn finite(what: &str, x: f64) {
    assert!(x.is_finite(), "{what} = {x:e}");
}

/// Asserts `x` ∈ [0, 1].
pub fn probability(what: &str, x: f64) {
    assert!((0.0..=1.0).contains(&x), "{what} = {x:e}");
}
