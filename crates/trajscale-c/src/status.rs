//! Status codes, the panic guard every exported function runs in, and the thread-local message
//! of the last failed call.

use std::cell::RefCell;
use std::ffi::c_char;
use std::fmt::{self, Write as _};
use std::panic::{catch_unwind, AssertUnwindSafe};

use trajscale::{Error, Status};

/// A status code: every function returns one (non-negative: the call succeeded). The values are
/// `trajscale::Status` (≥ 0) and `trajscale::Error::code()` (< 0), the same in Rust, C and Python.
pub type TsStatus = i32;

/// Success of a call that is not an update (the same value as `TS_WORKING`).
pub const TS_OK: TsStatus = 0;
/// Update: the motion is in progress (`s < T_orig`).
pub const TS_WORKING: TsStatus = 0;
/// Update: `s` has reached `T_orig`; the reference holds the end point with zero velocity.
pub const TS_FINISHED: TsStatus = 1;
/// Update: the clock went backwards or was not finite; no check fired, the map is unchanged and
/// the last reference was returned again.
pub const TS_CLOCK_IGNORED: TsStatus = 2;
/// A pointer argument is NULL; nothing was written.
pub const TS_ERR_NULL: TsStatus = -1;
/// A configuration value is out of its valid range (the message names the field).
pub const TS_ERR_INVALID_CONFIG: TsStatus = -2;
/// An array length or `dof` argument does not match.
pub const TS_ERR_SIZE_MISMATCH: TsStatus = -3;
/// A value that must be finite is NaN or infinite.
pub const TS_ERR_NON_FINITE: TsStatus = -4;
/// Sample or waypoint times are not strictly increasing.
pub const TS_ERR_NOT_INCREASING: TsStatus = -5;
/// Too few points to define a path.
pub const TS_ERR_TOO_FEW_POINTS: TsStatus = -6;
/// A Rust panic was caught at the boundary (a bug in trajscale: please report it).
pub const TS_ERR_PANIC: TsStatus = -7;
/// A long computation was stopped by its interrupt hook.
pub const TS_ERR_INTERRUPTED: TsStatus = -8;

const _: () = assert!(
    TS_WORKING == Status::Working as i32
        && TS_FINISHED == Status::Finished as i32
        && TS_CLOCK_IGNORED == Status::ClockIgnored as i32
);

/// The C code of a core status.
pub(crate) fn status_code(status: Status) -> TsStatus {
    status as TsStatus
}

/// Why a call failed: a NULL argument, or an error of the core.
#[derive(Debug)]
pub(crate) enum Fail {
    /// The named pointer argument is NULL.
    Null(&'static str),
    /// The core rejected the input.
    Core(Error),
}

impl From<Error> for Fail {
    fn from(err: Error) -> Self {
        Fail::Core(err)
    }
}

impl Fail {
    fn code(&self) -> TsStatus {
        match self {
            Fail::Null(_) => TS_ERR_NULL,
            Fail::Core(err) => err.code(),
        }
    }
}

impl fmt::Display for Fail {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Fail::Null(field) => write!(f, "`{field}` is a null pointer"),
            Fail::Core(err) => write!(f, "{err}"),
        }
    }
}

pub(crate) type Outcome = Result<TsStatus, Fail>;

/// Runs the body of exported function `name`: a failure or a caught panic becomes its code and
/// the thread's last error message. The success path neither allocates nor touches the message.
pub(crate) fn guard(name: &'static str, body: impl FnOnce() -> Outcome) -> TsStatus {
    match catch_unwind(AssertUnwindSafe(body)) {
        Ok(Ok(code)) => code,
        Ok(Err(fail)) => {
            set_message(format_args!("{name}: {fail}"));
            fail.code()
        }
        Err(payload) => {
            let what = payload
                .downcast_ref::<&str>()
                .copied()
                .or_else(|| payload.downcast_ref::<String>().map(String::as_str))
                .unwrap_or("unknown payload");
            set_message(format_args!("{name}: panic caught at the C boundary: {what}"));
            TS_ERR_PANIC
        }
    }
}

/// Borrows `*p`, or fails naming `field` if `p` is NULL.
///
/// # Safety
/// A non-null `p` must point to a valid `T` that outlives the returned borrow.
pub(crate) unsafe fn deref<'a, T>(p: *const T, field: &'static str) -> Result<&'a T, Fail> {
    p.as_ref().ok_or(Fail::Null(field))
}

/// Borrows `*p` mutably, or fails naming `field` if `p` is NULL.
///
/// # Safety
/// A non-null `p` must point to a valid `T`, not aliased during the returned borrow.
pub(crate) unsafe fn deref_mut<'a, T>(p: *mut T, field: &'static str) -> Result<&'a mut T, Fail> {
    p.as_mut().ok_or(Fail::Null(field))
}

/// The `len` values at `p`, or fails naming `field` if `p` is NULL (or `len` is beyond any array).
///
/// # Safety
/// A non-null `p` must point to `len` valid values that outlive the returned borrow.
pub(crate) unsafe fn slice<'a>(p: *const f64, len: usize, field: &'static str) -> Result<&'a [f64], Fail> {
    if p.is_null() {
        return Err(Fail::Null(field));
    }
    let max = isize::MAX as usize / std::mem::size_of::<f64>();
    if len > max {
        return Err(Error::SizeMismatch { field, expected: max, got: len }.into());
    }
    Ok(std::slice::from_raw_parts(p, len))
}

/// Fails naming `field` if `p` is NULL (an output checked before anything is computed).
pub(crate) fn non_null<T>(p: *mut T, field: &'static str) -> Result<*mut T, Fail> {
    if p.is_null() {
        Err(Fail::Null(field))
    } else {
        Ok(p)
    }
}

/// Fails with a size mismatch naming `field` unless `got == expected`.
pub(crate) fn check_len(field: &'static str, expected: usize, got: usize) -> Result<(), Fail> {
    if got == expected {
        Ok(())
    } else {
        Err(Error::SizeMismatch { field, expected, got }.into())
    }
}

/// Runs constructor `name`: `*out` is NULL until `build` succeeds, then the new handle (release it
/// with [`free`]).
///
/// # Safety
/// `out` must be NULL or writable.
pub(crate) unsafe fn construct<T>(
    name: &'static str,
    out: *mut *mut T,
    build: impl FnOnce() -> Result<T, Fail>,
) -> TsStatus {
    guard(name, || {
        let out = deref_mut(out, "out")?;
        *out = std::ptr::null_mut();
        *out = Box::into_raw(Box::new(build()?));
        Ok(TS_OK)
    })
}

/// Releases a handle from [`construct`]; NULL is ignored.
///
/// # Safety
/// `h` must be NULL or a handle from [`construct`] not yet freed.
pub(crate) unsafe fn free<T>(h: *mut T) {
    if !h.is_null() {
        drop(Box::from_raw(h));
    }
}

/// Runs getter `name`: writes `f(*h)` into `*out` (both checked first).
///
/// # Safety
/// `h` must be NULL or a live handle; `out` NULL or writable.
pub(crate) unsafe fn get<H, T>(
    name: &'static str,
    h: *const H,
    out: *mut T,
    f: impl FnOnce(&H) -> Result<T, Fail>,
) -> TsStatus {
    guard(name, || {
        let out = non_null(out, "out")?;
        out.write(f(deref(h, "h")?)?);
        Ok(TS_OK)
    })
}

/// Runs operation `name` on the handle `h`, mutably.
///
/// # Safety
/// `h` must be NULL or a live handle.
pub(crate) unsafe fn act<H>(name: &'static str, h: *mut H, f: impl FnOnce(&mut H) -> Result<(), Fail>) -> TsStatus {
    guard(name, || {
        f(deref_mut(h, "h")?)?;
        Ok(TS_OK)
    })
}

/// Capacity of the last error message [bytes, with the terminating NUL].
const MESSAGE_CAPACITY: usize = 512;

thread_local! {
    static MESSAGE: RefCell<[u8; MESSAGE_CAPACITY]> = const { RefCell::new([0; MESSAGE_CAPACITY]) };
}

/// Writes into a fixed buffer, truncating at a character boundary, always leaving room for a NUL.
struct Truncating<'a> {
    buf: &'a mut [u8],
    len: usize,
}

impl fmt::Write for Truncating<'_> {
    fn write_str(&mut self, s: &str) -> fmt::Result {
        let room = self.buf.len() - 1 - self.len;
        let mut take = s.len().min(room);
        while !s.is_char_boundary(take) {
            take -= 1;
        }
        self.buf[self.len..self.len + take].copy_from_slice(&s.as_bytes()[..take]);
        self.len += take;
        Ok(())
    }
}

fn set_message(args: fmt::Arguments<'_>) {
    MESSAGE.with(|m| {
        let mut buf = m.borrow_mut();
        let mut w = Truncating { buf: &mut buf[..], len: 0 };
        let _ = w.write_fmt(args);
        let len = w.len;
        buf[len] = 0;
    });
}

/// A static, NUL-terminated English name of status `code` (`"unknown status"` for an unknown
/// code). Never NULL; never free it.
#[no_mangle]
pub extern "C" fn ts_status_string(code: TsStatus) -> *const c_char {
    let text = match code {
        TS_WORKING => c"working",
        TS_FINISHED => c"finished",
        TS_CLOCK_IGNORED => c"clock ignored",
        TS_ERR_NULL => c"null pointer",
        TS_ERR_INVALID_CONFIG => c"invalid configuration",
        TS_ERR_SIZE_MISMATCH => c"size mismatch",
        TS_ERR_NON_FINITE => c"not finite",
        TS_ERR_NOT_INCREASING => c"not strictly increasing",
        TS_ERR_TOO_FEW_POINTS => c"too few points",
        TS_ERR_PANIC => c"panic caught",
        TS_ERR_INTERRUPTED => c"interrupted",
        _ => c"unknown status",
    };
    text.as_ptr()
}

/// The message of the last call on this thread that returned a negative code, naming the function
/// and the offending field (e.g. "ts_time_scaler_new: invalid `slowdown`: must be in (0, 1], got
/// 0"); `""` before any failure. Successful calls leave it as it is. NUL-terminated, valid until
/// the next failing call on this thread; never NULL, never free it.
#[no_mangle]
pub extern "C" fn ts_last_error_message() -> *const c_char {
    MESSAGE.with(|m| m.borrow().as_ptr().cast())
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::ffi::CStr;

    fn last_message() -> String {
        unsafe { CStr::from_ptr(ts_last_error_message()) }.to_str().unwrap().to_owned()
    }

    #[test]
    fn codes_match_the_core() {
        let errors = [
            (Error::InvalidConfig { field: "f", reason: String::new() }, TS_ERR_INVALID_CONFIG),
            (Error::SizeMismatch { field: "f", expected: 1, got: 2 }, TS_ERR_SIZE_MISMATCH),
            (Error::NonFinite { field: "f", index: 0 }, TS_ERR_NON_FINITE),
            (Error::NotIncreasing { field: "f", index: 0 }, TS_ERR_NOT_INCREASING),
            (Error::TooFewPoints { field: "f", min: 2, got: 0 }, TS_ERR_TOO_FEW_POINTS),
            (Error::Interrupted { t: 1.0 }, TS_ERR_INTERRUPTED),
        ];
        for (err, code) in errors {
            assert_eq!(err.code(), code, "{err}");
        }
        assert_eq!(status_code(Status::Working), TS_WORKING);
        assert_eq!(status_code(Status::Finished), TS_FINISHED);
        assert_eq!(status_code(Status::ClockIgnored), TS_CLOCK_IGNORED);
    }

    #[test]
    fn a_panic_becomes_a_code_and_a_message() {
        let code = guard("ts_test", || panic!("boom {}", 42));
        assert_eq!(code, TS_ERR_PANIC);
        assert_eq!(last_message(), "ts_test: panic caught at the C boundary: boom 42");
        let code = guard("ts_test", || panic!("static"));
        assert_eq!(code, TS_ERR_PANIC);
        assert!(last_message().ends_with(": static"));
    }

    #[test]
    fn success_leaves_the_message_alone() {
        assert_eq!(guard("ts_a", || Err(Fail::Null("out"))), TS_ERR_NULL);
        assert_eq!(guard("ts_b", || Ok(TS_FINISHED)), TS_FINISHED);
        assert_eq!(last_message(), "ts_a: `out` is a null pointer");
    }

    #[test]
    fn long_messages_are_truncated_at_a_char_boundary() {
        let long = "é".repeat(MESSAGE_CAPACITY);
        assert_eq!(guard("ts_long", || panic!("{long}")), TS_ERR_PANIC);
        let message = last_message();
        assert!(message.len() < MESSAGE_CAPACITY);
        assert!(message.len() >= MESSAGE_CAPACITY - 2);
    }

    #[test]
    fn every_code_has_a_name() {
        for code in -8..=2 {
            let name = unsafe { CStr::from_ptr(ts_status_string(code)) };
            assert_ne!(name.to_bytes(), b"unknown status", "code {code}");
        }
        let name = unsafe { CStr::from_ptr(ts_status_string(99)) };
        assert_eq!(name.to_bytes(), b"unknown status");
    }
}
