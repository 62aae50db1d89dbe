//! Error codes, the thread-local message behind `texspace_last_error`, and
//! the guard every exported function runs in (no panic crosses the C
//! boundary).

use std::cell::RefCell;
use std::ffi::{c_char, c_int, CString};
use std::panic::{catch_unwind, AssertUnwindSafe};

/// Success.
pub const TEXSPACE_OK: c_int = 0;
/// A pointer that must not be NULL is NULL.
pub const TEXSPACE_ERROR_NULL: c_int = -1;
/// A triangle refers to a vertex `>= vertex_count`.
pub const TEXSPACE_ERROR_INDEX_OUT_OF_RANGE: c_int = -2;
/// A vertex coordinate or a light is infinite or NaN.
pub const TEXSPACE_ERROR_NON_FINITE: c_int = -3;
/// A field of `texspace_options` is outside its domain.
pub const TEXSPACE_ERROR_BAD_OPTION: c_int = -4;
/// `options->size` is not a size this library knows.
pub const TEXSPACE_ERROR_OPTIONS_SIZE: c_int = -5;
/// Counts, strides or lights that do not fit together (a soup whose vertex
/// count is not three per triangle, a stride smaller than one element, a
/// zero light direction, a size that overflows).
pub const TEXSPACE_ERROR_BAD_ARGUMENT: c_int = -6;
/// Scratch memory (for strided input) could not be allocated.
pub const TEXSPACE_ERROR_OUT_OF_MEMORY: c_int = -7;
/// A failure inside the library (a thread pool that could not start, a
/// bug caught before it reached the caller).
pub const TEXSPACE_ERROR_INTERNAL: c_int = -8;

/// A failed call: its code and the message `texspace_last_error` returns.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Error {
    /// One of the `TEXSPACE_ERROR_*` codes.
    pub code: c_int,
    /// What is wrong, naming the argument and the triangle or vertex.
    pub message: String,
}

impl Error {
    pub fn new(code: c_int, message: impl Into<String>) -> Error {
        Error { code, message: message.into() }
    }
}

thread_local! {
    static LAST_ERROR: RefCell<CString> = RefCell::new(CString::default());
}

fn set_last_error(message: &str) {
    // Interior NULs cannot occur in our messages; drop them if one does.
    let c = CString::new(message.replace('\0', "")).unwrap_or_default();
    LAST_ERROR.with(|slot| *slot.borrow_mut() = c);
}

/// This thread's last message; valid until this thread's next failed call.
pub fn last_error() -> *const c_char {
    LAST_ERROR.with(|slot| slot.borrow().as_ptr())
}

/// Run `f` for an exported function `name`: `0` on success; on failure the
/// code, with the message stored for `texspace_last_error`. A panic is
/// caught and reported as [`TEXSPACE_ERROR_INTERNAL`].
pub fn guard(name: &str, f: impl FnOnce() -> Result<(), Error>) -> c_int {
    match catch_unwind(AssertUnwindSafe(f)) {
        Ok(Ok(())) => TEXSPACE_OK,
        Ok(Err(e)) => {
            set_last_error(&format!("{name}: {}", e.message));
            e.code
        }
        Err(payload) => {
            let what = payload
                .downcast_ref::<&str>()
                .map(|s| s.to_string())
                .or_else(|| payload.downcast_ref::<String>().cloned())
                .unwrap_or_else(|| "unknown panic".into());
            set_last_error(&format!("{name}: internal error (please report): {what}"));
            TEXSPACE_ERROR_INTERNAL
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::ffi::CStr;

    fn message() -> String {
        unsafe { CStr::from_ptr(last_error()) }.to_string_lossy().into_owned()
    }

    #[test]
    fn a_panic_becomes_internal_error_with_its_message() {
        let code = guard("texspace_test", || panic!("boom {}", 42));
        assert_eq!(code, TEXSPACE_ERROR_INTERNAL);
        assert_eq!(message(), "texspace_test: internal error (please report): boom 42");
    }

    #[test]
    fn success_keeps_the_previous_message_and_errors_are_per_thread() {
        assert_eq!(guard("f", || Err(Error::new(TEXSPACE_ERROR_NULL, "x is NULL"))), TEXSPACE_ERROR_NULL);
        assert_eq!(guard("g", || Ok(())), TEXSPACE_OK);
        assert_eq!(message(), "f: x is NULL");
        let other = std::thread::spawn(message).join().unwrap();
        assert_eq!(other, "", "a fresh thread has no message");
    }
}
