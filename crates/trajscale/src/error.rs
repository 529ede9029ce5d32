//! Typed errors and the status vocabulary shared by Rust, C and Python.

/// What a per-tick update reports besides its outputs. The integer values are the C ABI's
/// status codes (non-negative: the call succeeded).
#[repr(i32)]
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Status {
    /// The motion is in progress (`s < T_orig`).
    Working = 0,
    /// `s` has reached `T_orig`; the reference holds the end point.
    Finished = 1,
    /// The clock went backwards or was not finite: no check fired, the map is unchanged and the
    /// last reference was returned again.
    ClockIgnored = 2,
}

/// Every error trajscale reports. Each variant names the offending field.
#[non_exhaustive]
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum Error {
    /// A configuration value is out of its valid range.
    #[error("invalid `{field}`: {reason}")]
    InvalidConfig {
        /// The offending field.
        field: &'static str,
        /// What is wrong with it.
        reason: String,
    },
    /// A buffer or array has the wrong length.
    #[error("`{field}` has length {got}, expected {expected}")]
    SizeMismatch {
        /// The offending buffer.
        field: &'static str,
        /// The length it must have.
        expected: usize,
        /// The length it has.
        got: usize,
    },
    /// A value that must be finite is NaN or infinite.
    #[error("`{field}` is not finite (index {index})")]
    NonFinite {
        /// The offending input.
        field: &'static str,
        /// Index of the first non-finite value.
        index: usize,
    },
    /// Sample or waypoint times are not strictly increasing.
    #[error("`{field}` must be strictly increasing (at index {index})")]
    NotIncreasing {
        /// The offending times.
        field: &'static str,
        /// Index of the first time not after its predecessor.
        index: usize,
    },
    /// Too few points to define the object.
    #[error("`{field}` needs at least {min} points, got {got}")]
    TooFewPoints {
        /// The offending input.
        field: &'static str,
        /// The fewest points allowed.
        min: usize,
        /// The number given.
        got: usize,
    },
    /// A long computation was stopped by its interrupt hook (e.g. Ctrl-C); its `field` is
    /// `"interrupt"`.
    #[error("interrupted at t = {t} s")]
    Interrupted {
        /// Clock time [s] the computation had reached.
        t: f64,
    },
}

impl Error {
    /// The field the error is about.
    pub fn field(&self) -> &'static str {
        match self {
            Error::InvalidConfig { field, .. }
            | Error::SizeMismatch { field, .. }
            | Error::NonFinite { field, .. }
            | Error::NotIncreasing { field, .. }
            | Error::TooFewPoints { field, .. } => field,
            Error::Interrupted { .. } => "interrupt",
        }
    }

    /// The C ABI's (negative) status code for this error (-7 is the C ABI's own: a caught panic).
    pub fn code(&self) -> i32 {
        match self {
            Error::InvalidConfig { .. } => -2,
            Error::SizeMismatch { .. } => -3,
            Error::NonFinite { .. } => -4,
            Error::NotIncreasing { .. } => -5,
            Error::TooFewPoints { .. } => -6,
            Error::Interrupted { .. } => -8,
        }
    }

    pub(crate) fn invalid(field: &'static str, reason: impl Into<String>) -> Self {
        Error::InvalidConfig { field, reason: one_short_line(reason.into()) }
    }
}

/// Longest reason an error carries [characters]: a reason may quote user data (a URDF's link
/// name, a parser's view of the document), which must not make the message unbounded.
const MAX_REASON: usize = 600;

/// Digits beyond which a number of a reason is written in exponent form.
const LONG_NUMBER: usize = 24;

/// `reason` on one line (control characters become spaces), its numbers written out in full
/// (`{}` of `1e300` has 301 digits) in exponent form, cut to [`MAX_REASON`] characters.
fn one_short_line(reason: String) -> String {
    let reason = compact_numbers(reason);
    if reason.len() <= MAX_REASON && !reason.chars().any(char::is_control) {
        return reason;
    }
    let mut line: String = reason.chars().take(MAX_REASON).map(|c| if c.is_control() { ' ' } else { c }).collect();
    if reason.chars().count() > MAX_REASON {
        line.push_str("...");
    }
    line
}

/// `text` with each number of more than 24 digits (as `f64`'s `Display` writes huge and tiny
/// values) in exponent form: `-1000…0` → `-1e300`, `0.000…01` → `1e-300`. Every error reason
/// of the core goes through it; the scenario crate's messages too.
pub fn compact_numbers(text: String) -> String {
    let bytes = text.as_bytes();
    let is_digit = |i: usize| bytes.get(i).is_some_and(u8::is_ascii_digit);
    let (mut out, mut copied, mut i) = (String::new(), 0, 0);
    while i < bytes.len() {
        let starts =
            is_digit(i) && (i == 0 || !(bytes[i - 1].is_ascii_alphanumeric() || b"._".contains(&bytes[i - 1])));
        if !starts {
            i += 1;
            continue;
        }
        let mut end = i;
        while is_digit(end) || (bytes.get(end) == Some(&b'.') && is_digit(end + 1)) {
            end += 1;
        }
        let start = if i > 0 && bytes[i - 1] == b'-' { i - 1 } else { i };
        if end - i > LONG_NUMBER {
            if let Ok(v) = text[start..end].parse::<f64>() {
                out.push_str(&text[copied..start]);
                out.push_str(&format!("{v:e}"));
                copied = end;
            }
        }
        i = end;
    }
    if copied == 0 {
        return text;
    }
    out.push_str(&text[copied..]);
    out
}

/// Shorthand for results carrying [`Error`].
pub type Result<T> = std::result::Result<T, Error>;

/// Fails with [`Error::SizeMismatch`] unless `got == expected`.
pub(crate) fn check_len(field: &'static str, expected: usize, got: usize) -> Result<()> {
    if got == expected {
        Ok(())
    } else {
        Err(Error::SizeMismatch { field, expected, got })
    }
}

/// Fails with [`Error::NonFinite`] at the first non-finite value.
pub(crate) fn check_finite(field: &'static str, values: &[f64]) -> Result<()> {
    match values.iter().position(|v| !v.is_finite()) {
        Some(index) => Err(Error::NonFinite { field, index }),
        None => Ok(()),
    }
}

/// Fails with [`Error::NonFinite`] or [`Error::InvalidConfig`] unless every value is finite and ≥ 0.
pub(crate) fn check_non_negative(field: &'static str, values: &[f64]) -> Result<()> {
    check_finite(field, values)?;
    if values.iter().any(|v| *v < 0.0) {
        return Err(Error::invalid(field, format!("must be ≥ 0, got {values:?}")));
    }
    Ok(())
}

/// Fails unless `value` is finite and strictly positive.
pub(crate) fn check_positive(field: &'static str, value: f64) -> Result<()> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(Error::invalid(field, format!("must be finite and > 0, got {value}")))
    }
}

#[cfg(test)]
mod tests {
    use super::compact_numbers;

    #[test]
    fn huge_and_tiny_numbers_of_a_reason_are_written_in_exponent_form() {
        let text = |v: f64| format!("must be in (0, 1], got {v}.");
        assert_eq!(compact_numbers(text(1e300)), "must be in (0, 1], got 1e300.");
        assert_eq!(compact_numbers(text(-1e300)), "must be in (0, 1], got -1e300.");
        assert_eq!(compact_numbers(text(1e-300)), "must be in (0, 1], got 1e-300.");
        assert_eq!(compact_numbers(text(-2.5e-200)), "must be in (0, 1], got -2.5e-200.");
        // Short numbers, names with digits and whole numbers up to 2^64 stay as written.
        for kept in ["got 0.77 at joint2", "e1 = 1, got 18446744073709551615", "link_123456789012345678901234567 is"] {
            assert_eq!(compact_numbers(kept.to_string()), kept);
        }
    }
}
