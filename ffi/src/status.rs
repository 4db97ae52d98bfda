//! Status codes: the `alsm_status_t` every function returns, its names (`alsm_strerror`),
//! and the mapping from the core's errors.

use crate::*;
use alsm::{Error, PersistError};
use core::ffi::c_char;

/// The status every function that can fail returns: ALSM_OK (0) or a negative ALSM_ERR_*
/// code. `alsm_strerror` names it.
pub type alsm_status_t = i32;

/// cbindgen:ignore
///
/// The codes that refuse a blob or the buffer for one, which both lists end with.
const BLOB_CODES: [alsm_status_t; 7] = [
    ALSM_ERR_BUFFER_TOO_SMALL,
    ALSM_ERR_TRUNCATED,
    ALSM_ERR_BAD_MAGIC,
    ALSM_ERR_FORMAT_VERSION,
    ALSM_ERR_CRC,
    ALSM_ERR_INCOMPATIBLE,
    ALSM_ERR_CORRUPT,
];

/// `head` followed by BLOB_CODES.
const fn then_blob_codes<const H: usize, const N: usize>(
    head: [alsm_status_t; H],
) -> [alsm_status_t; N] {
    assert!(H + BLOB_CODES.len() == N);
    let mut all = [0; N];
    let mut i = 0;
    while i < N {
        all[i] = if i < H { head[i] } else { BLOB_CODES[i - H] };
        i += 1;
    }
    all
}

/// cbindgen:ignore
///
/// Every status code the C API returns, `ALSM_OK` first: for Rust tests and fuzzers, which
/// check each return code against it (not part of the C header; ffi/tests/header.rs checks that
/// it holds exactly the header's codes).
pub const ALSM_STATUS_CODES: [alsm_status_t; 17] = then_blob_codes([
    ALSM_OK,
    ALSM_ERR_NULL,
    ALSM_ERR_INVALID_ARG,
    ALSM_ERR_NOT_INITIALISED,
    ALSM_ERR_NON_FINITE,
    ALSM_ERR_LENGTH,
    ALSM_ERR_OBJECT_RANGE,
    ALSM_ERR_CONFIG,
    ALSM_ERR_ALIGN,
    ALSM_ERR_NOT_BUILT,
]);

/// cbindgen:ignore
///
/// The codes every call that takes a state can return before it looks at its other
/// arguments, in the order they are checked (Rust only, as `ALSM_STATUS_CODES`).
pub const ALSM_STATE_CODES: [alsm_status_t; 4] = [
    ALSM_ERR_NULL,
    ALSM_ERR_ALIGN,
    ALSM_ERR_NOT_INITIALISED,
    ALSM_ERR_CORRUPT,
];

/// cbindgen:ignore
///
/// The codes `alsm_load` returns, as its documentation lists them (Rust only, as
/// `ALSM_STATUS_CODES`).
pub const ALSM_LOAD_CODES: [alsm_status_t; 12] = then_blob_codes([
    ALSM_OK,
    ALSM_ERR_NULL,
    ALSM_ERR_INVALID_ARG,
    ALSM_ERR_ALIGN,
    ALSM_ERR_NOT_BUILT,
]);

/// What `alsm_strerror` says of a code the library does not return.
const UNKNOWN_STATUS: &core::ffi::CStr = c"unknown status";

/// A short English description of `status`, for logs: a static string that is never NULL and
/// never changes. A code this library does not return gets "unknown status".
///
/// @param[in] status  a value returned by an alsm function.
/// @return a NUL-terminated string in static storage (do not free it).
#[no_mangle]
pub extern "C" fn alsm_strerror(status: alsm_status_t) -> *const c_char {
    let text = match status {
        ALSM_OK => c"ok",
        ALSM_ERR_NULL => c"a pointer argument is NULL",
        ALSM_ERR_INVALID_ARG => {
            c"an argument is not one of its allowed values, or points into the state"
        }
        ALSM_ERR_NOT_INITIALISED => c"the state was never initialised",
        ALSM_ERR_NON_FINITE => c"an input is NaN or infinite",
        ALSM_ERR_LENGTH => c"a buffer length differs from the number of objects",
        ALSM_ERR_OBJECT_RANGE => c"an object index is out of range",
        ALSM_ERR_CONFIG => c"a configuration value is out of range",
        ALSM_ERR_BUFFER_TOO_SMALL => c"the buffer is too small",
        ALSM_ERR_TRUNCATED => c"the saved state is truncated",
        ALSM_ERR_BAD_MAGIC => c"not a saved state (bad magic number)",
        ALSM_ERR_FORMAT_VERSION => c"the saved state's format version is not this library's",
        ALSM_ERR_CRC => c"the saved state's CRC does not match",
        ALSM_ERR_INCOMPATIBLE => c"the saved state is of a configuration this library cannot take",
        ALSM_ERR_CORRUPT => c"the state or saved state is inconsistent or out of bounds",
        ALSM_ERR_ALIGN => c"a pointer is not aligned for its type",
        ALSM_ERR_NOT_BUILT => c"the library was built without what this call needs",
        _ => UNKNOWN_STATUS,
    };
    text.as_ptr()
}

/// The status of a refused call of the core.
pub(crate) fn code(e: Error) -> alsm_status_t {
    match e {
        Error::Config => ALSM_ERR_CONFIG,
        Error::Length => ALSM_ERR_LENGTH,
        Error::NonFinite => ALSM_ERR_NON_FINITE,
        Error::ObjectRange => ALSM_ERR_OBJECT_RANGE,
        Error::InvalidArgument => ALSM_ERR_INVALID_ARG,
    }
}

/// The status of a refused save or load.
pub(crate) fn persist_code(e: PersistError) -> alsm_status_t {
    match e {
        PersistError::BufferTooSmall => ALSM_ERR_BUFFER_TOO_SMALL,
        PersistError::Truncated => ALSM_ERR_TRUNCATED,
        PersistError::BadMagic => ALSM_ERR_BAD_MAGIC,
        PersistError::FormatVersion => ALSM_ERR_FORMAT_VERSION,
        PersistError::Crc => ALSM_ERR_CRC,
        PersistError::Incompatible => ALSM_ERR_INCOMPATIBLE,
        PersistError::Corrupt => ALSM_ERR_CORRUPT,
    }
}

/// The status of a call that ran `f`: ALSM_OK, or the code it stopped with.
pub(crate) fn run(f: impl FnOnce() -> Result<(), alsm_status_t>) -> alsm_status_t {
    match f() {
        Ok(()) => ALSM_OK,
        Err(c) => c,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use core::ffi::CStr;

    fn text(status: alsm_status_t) -> &'static str {
        let p = alsm_strerror(status);
        assert!(!p.is_null());
        // SAFETY: alsm_strerror returns a pointer to one of the static C strings above.
        unsafe { CStr::from_ptr(p) }.to_str().unwrap()
    }

    #[test]
    fn the_status_code_lists_are_the_documented_codes() {
        // ALSM_OK and then every error from -1 down, without a gap but the retired -15.
        let mut sorted = ALSM_STATUS_CODES;
        sorted.sort_unstable_by(|a, b| b.cmp(a));
        let expected: heapless::Vec<i32, 17> = (0..=17).map(|i| -i).filter(|&c| c != -15).collect();
        assert_eq!(sorted[..], expected[..]);
        assert!(ALSM_LOAD_CODES
            .iter()
            .all(|c| ALSM_STATUS_CODES.contains(c)));
    }

    #[test]
    fn every_code_has_its_own_text_and_unknown_codes_one_fixed_text() {
        let texts: heapless::Vec<&str, 17> = ALSM_STATUS_CODES.iter().map(|&c| text(c)).collect();
        for (i, t) in texts.iter().enumerate() {
            assert!(!t.is_empty() && *t != "unknown status", "{t}");
            assert!(!texts[..i].contains(t), "{t} twice");
        }
        assert_eq!(text(ALSM_OK), "ok");
        for c in [1, -15, -18, i32::MIN, i32::MAX] {
            assert_eq!(text(c), "unknown status");
            assert_eq!(
                alsm_strerror(c),
                UNKNOWN_STATUS.as_ptr(),
                "one static string"
            );
        }
    }
}
