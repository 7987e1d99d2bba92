//! The golden workload of method §8 (`spec-tests/golden`), for C programs that check
//! their platform against the committed hash (feature `golden`): the parts a program does
//! not drive through the C API itself run here, in Rust.

use core::ffi::c_char;

use crate::ptr;
use crate::status::{SssStatus, TextBuffer, SSS_ERR_DOMAIN, SSS_ERR_NULL, SSS_OK};

/// The length of [`SssGoldenPart::name`], its NUL included.
pub const SSS_GOLDEN_NAME_LEN: usize = 32;

/// What one part of the golden workload produced (`sss_golden::PartResult`).
#[repr(C)]
#[derive(Clone, Copy, Debug)]
pub struct SssGoldenPart {
    /// The part's name, NUL-terminated.
    pub name: [c_char; SSS_GOLDEN_NAME_LEN],
    /// The FNV-1a hash of its values.
    pub hash: u64,
    /// How many values it hashed.
    pub values: u32,
    /// How many of them were NaN (there should be none).
    pub nans: u32,
}

/// The number of parts of the golden workload.
#[no_mangle]
pub extern "C" fn sss_golden_part_count() -> u32 {
    sss_golden::PART_COUNT as u32
}

/// Writes the name of part `index` (0-based, in the workload's order) into `buf` with
/// `snprintf` semantics (at most `len − 1` bytes and a NUL) and returns its length; 0, and
/// an empty string, past the end.
///
/// # Safety
/// `buf` is NULL or writable for `len` bytes.
#[no_mangle]
pub unsafe extern "C" fn sss_golden_part_name(index: u32, buf: *mut c_char, len: usize) -> usize {
    // SAFETY: `buf` is NULL or writable for `len` bytes (this function's contract).
    let mut text = unsafe { TextBuffer::new(buf, len) };
    if let Some(part) = sss_golden::PARTS.get(index as usize) {
        text.write_bytes(part.name.as_bytes());
    }
    text.finish()
}

/// Runs part `index` (0-based, in the workload's order; `SSS_ERR_DOMAIN` past the end)
/// and writes its result to `*out`.
///
/// # Safety
/// `out` is NULL or writable as an `SssGoldenPart`.
#[no_mangle]
pub unsafe extern "C" fn sss_golden_run_part(index: u32, out: *mut SssGoldenPart) -> SssStatus {
    if !ptr::usable(out) {
        return SSS_ERR_NULL;
    }
    let Some(part) = sss_golden::PARTS.get(index as usize) else {
        return SSS_ERR_DOMAIN;
    };
    let result = sss_golden::run_part(part);
    let mut name = [0 as c_char; SSS_GOLDEN_NAME_LEN];
    for (slot, &b) in name
        .iter_mut()
        .take(SSS_GOLDEN_NAME_LEN - 1)
        .zip(result.name.as_bytes())
    {
        *slot = b as c_char;
    }
    let record = SssGoldenPart {
        name,
        hash: result.hash,
        values: result.values,
        nans: result.nans,
    };
    // SAFETY: `out` is usable (checked) and writable (this function's contract).
    unsafe { ptr::write(out, record) };
    SSS_OK
}

/// Runs the whole golden workload in Rust and returns its hash (the value in
/// `spec-tests/golden/EXPECTED_HASH`).
#[no_mangle]
pub extern "C" fn sss_golden_hash() -> u64 {
    sss_golden::golden_hash()
}
