//! Scenario errors: one line `FILE: key.path: message` naming the file and the key (or the row).

use std::fmt;

/// A scenario error: where (file and key path, or a CSV row) and what is wrong.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Error {
    /// The file the error is in (the scenario, or a file it names).
    pub file: String,
    /// The key path in the scenario (`plant.payload.mass`, `runs[1].scaler.e2`), empty for the
    /// file as a whole.
    pub key: String,
    /// What is wrong, on one line.
    pub message: String,
    /// Whether the run was interrupted (cancelled) rather than invalid.
    pub interrupted: bool,
}

impl Error {
    /// An error at `key` of `file`.
    pub fn new(file: impl Into<String>, key: impl Into<String>, message: impl Into<String>) -> Self {
        let message: String = message.into();
        // One line, whatever a library's message holds, its numbers short (serde writes a float
        // of the wrong type in full: 301 digits for 1e300).
        let message = trajscale::compact_numbers(message.split_whitespace().collect::<Vec<_>>().join(" "));
        Self { file: file.into(), key: key.into(), message, interrupted: false }
    }

    /// The run was cancelled.
    pub fn interrupted(file: impl Into<String>) -> Self {
        Self { interrupted: true, ..Self::new(file, "", "interrupted") }
    }
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.key.is_empty() {
            write!(f, "{}: {}", self.file, self.message)
        } else {
            write!(f, "{}: {}: {}", self.file, self.key, self.message)
        }
    }
}

impl std::error::Error for Error {}

/// An error at a key path, before the file is known.
#[derive(Debug, Clone, PartialEq, Eq)]
pub(crate) struct KeyError {
    pub key: String,
    pub message: String,
}

impl KeyError {
    pub(crate) fn new(key: impl Into<String>, message: impl Into<String>) -> Self {
        Self { key: key.into(), message: message.into() }
    }

    /// The same error with `prefix.` in front of its key.
    pub(crate) fn under(self, prefix: &str) -> Self {
        let key = match (prefix.is_empty(), self.key.is_empty()) {
            (true, _) => self.key,
            (false, true) => prefix.to_string(),
            (false, false) if self.key.starts_with('[') => format!("{prefix}{}", self.key),
            (false, false) => format!("{prefix}.{}", self.key),
        };
        Self { key, ..self }
    }

    pub(crate) fn in_file(self, file: &str) -> Error {
        Error::new(file, self.key, self.message)
    }
}

/// A core error at `key`: the core names its own field, kept in the message unless the key path
/// ends with the same name (`robot.tool_frame: the robot has no link ...`, not `robot.tool_frame:
/// invalid `urdf.tool_frame`: the robot has no link ...`).
pub(crate) fn core(key: impl Into<String>, err: trajscale::Error) -> KeyError {
    let key = key.into();
    let message = match &err {
        trajscale::Error::InvalidConfig { field, reason } if last_name(&key) == last_name(field) => reason.clone(),
        _ => err.to_string(),
    };
    KeyError::new(key, message)
}

/// The last name of a key path (`tool_frame` of `robot.tool_frame`).
fn last_name(key: &str) -> &str {
    key.rsplit('.').next().unwrap_or(key)
}

pub(crate) type KeyResult<T> = std::result::Result<T, KeyError>;

/// Shorthand for results carrying [`Error`].
pub type Result<T> = std::result::Result<T, Error>;
