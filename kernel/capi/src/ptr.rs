//! The only places where caller memory is read or written: each checks that the pointer is
//! non-null and aligned, and relies for the rest on the entry point's contract.

/// Whether `p` may be dereferenced as far as this library can tell: non-null and aligned.
pub(crate) fn usable<T>(p: *const T) -> bool {
    !p.is_null() && p.is_aligned()
}

/// A copy of `*p`, or `None` if `p` is NULL or misaligned.
///
/// # Safety
/// `p` is NULL, misaligned, or points to an initialised `T` that is readable for the
/// duration of the call. Every `T` used here is plain data (integers, floats, raw pointers
/// and optional function pointers), valid for any bit pattern the caller wrote.
pub(crate) unsafe fn read<T: Copy>(p: *const T) -> Option<T> {
    if !usable(p) {
        return None;
    }
    // SAFETY: non-null and aligned (checked above); readable and initialised (the caller's
    // contract). The value is copied, so no reference into caller memory outlives this.
    Some(unsafe { p.read() })
}

/// Writes `value` to `*p` (without reading or dropping the old value); does nothing if `p`
/// is NULL or misaligned.
///
/// # Safety
/// `p` is NULL, misaligned, or points to memory that is writable as a `T` for the duration
/// of the call.
pub(crate) unsafe fn write<T: Copy>(p: *mut T, value: T) {
    if usable(p) {
        // SAFETY: non-null and aligned (checked above); writable (the caller's contract).
        unsafe { p.write(value) };
    }
}
