//! Status codes, their messages, and the text buffer that the message functions fill.

use core::ffi::c_char;
use core::fmt;

/// The result of an entry point: [`SSS_OK`] or one of the `SSS_ERR_*` codes.
pub type SssStatus = i32;

/// Success.
pub const SSS_OK: SssStatus = 0;
/// A required pointer argument is NULL or misaligned (also: a callback the call needs is
/// NULL). Nothing was written.
pub const SSS_ERR_NULL: SssStatus = 1;
/// A floating-point argument (or a float field of an argument struct) is NaN. Nothing was
/// written.
pub const SSS_ERR_NAN: SssStatus = 2;
/// An argument is outside its domain: a negative σ, |g| ≥ 1, η ≤ 0, an infinity where a
/// finite number is needed, a non-unit direction or normal, ξ outside [0, 1), an unknown
/// enumerator. Nothing was written.
pub const SSS_ERR_DOMAIN: SssStatus = 3;
/// A callback table's `size` is not a size this library accepts (it must be the `sizeof`
/// of the table as some published header declares it). Nothing was written.
pub const SSS_ERR_SIZE: SssStatus = 4;
/// A callback returned a value outside its contract; the value was replaced by the
/// conservative answer and counted in the summary's `callback_faults`, the walk ran to its
/// end and its summary *was* written.
pub const SSS_ERR_CALLBACK: SssStatus = 5;

/// A static, NUL-terminated, one-line description of `status` (never NULL; an unknown
/// code gives "unknown status code").
#[no_mangle]
pub extern "C" fn sss_status_message(status: SssStatus) -> *const c_char {
    let text: &'static [u8] = match status {
        SSS_OK => b"ok\0",
        SSS_ERR_NULL => b"a required pointer argument is NULL or misaligned\0",
        SSS_ERR_NAN => b"a floating-point argument is NaN\0",
        SSS_ERR_DOMAIN => b"an argument is outside its domain\0",
        SSS_ERR_SIZE => b"a callback table's size field is not one this library accepts\0",
        SSS_ERR_CALLBACK => {
            b"a callback returned values outside its contract; they were replaced and counted\0"
        }
        _ => b"unknown status code\0",
    };
    text.as_ptr().cast()
}

/// A `fmt::Write` into a caller's `char` buffer with `snprintf` semantics: it writes at
/// most `len − 1` bytes and a terminating NUL (nothing if `len` is 0), and counts the
/// length the whole text would have.
pub(crate) struct TextBuffer {
    buf: *mut c_char,
    len: usize,
    written: usize,
    total: usize,
}

impl TextBuffer {
    /// A writer into `buf[0..len]`; a NULL `buf` writes nothing and only counts.
    ///
    /// # Safety
    /// `buf` is NULL or writable for `len` bytes while the writer is in use.
    pub(crate) unsafe fn new(buf: *mut c_char, len: usize) -> Self {
        let len = if buf.is_null() { 0 } else { len };
        Self {
            buf,
            len,
            written: 0,
            total: 0,
        }
    }

    /// Appends `bytes`, as much as fits.
    pub(crate) fn write_bytes(&mut self, bytes: &[u8]) {
        for &b in bytes {
            if self.written + 1 < self.len {
                // SAFETY: written + 1 < len, so the byte lands inside the `len` bytes that
                // `new`'s caller vouched for, one byte kept for the NUL.
                unsafe { self.buf.add(self.written).write(b as c_char) };
                self.written += 1;
            }
        }
        self.total = self.total.saturating_add(bytes.len());
    }

    /// Writes the terminating NUL and returns the length of the whole text (without it).
    pub(crate) fn finish(self) -> usize {
        if self.len > 0 {
            // SAFETY: written ≤ len − 1, so the NUL lands inside the `len` bytes that
            // `new`'s caller vouched for.
            unsafe { self.buf.add(self.written).write(0) };
        }
        self.total
    }
}

impl fmt::Write for TextBuffer {
    fn write_str(&mut self, s: &str) -> fmt::Result {
        self.write_bytes(s.as_bytes());
        Ok(())
    }
}
