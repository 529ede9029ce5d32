//! Reading the files a scenario names: regular files only (a FIFO, a device or a folder would
//! block or never end), up to a size limit, as UTF-8 text. The one place this crate opens a file.

use std::fs::File;
use std::io::Read;
use std::path::Path;

/// Largest scenario file [bytes].
pub const MAX_SCENARIO_BYTES: u64 = 16 << 20;
/// Largest URDF file [bytes] (the shipped ones are below 100 kB).
pub const MAX_URDF_BYTES: u64 = 64 << 20;
/// Largest CSV trajectory [bytes].
pub const MAX_CSV_BYTES: u64 = 256 << 20;

/// The text of the regular file at `path`, at most `limit` bytes; `what` names the kind of file
/// ("scenario file") in messages. `Err` is a one-line message without the file's name (the caller
/// names the file and the key).
pub fn read_text(path: &Path, limit: u64, what: &str) -> Result<String, String> {
    // The type is checked before opening: opening a FIFO for reading blocks until a writer comes.
    let meta = std::fs::metadata(path).map_err(|e| format!("cannot be read: {}", io_message(&e)))?;
    check_kind(&meta, what)?;
    let file = File::open(path).map_err(|e| format!("cannot be read: {}", io_message(&e)))?;
    // The same check on what was opened (the path may have been replaced in between).
    check_kind(&file.metadata().map_err(|e| format!("cannot be read: {}", io_message(&e)))?, what)?;
    if meta.len() > limit {
        return Err(too_large(limit));
    }
    let mut bytes = Vec::new();
    bytes.try_reserve(meta.len() as usize).map_err(|_| format!("is {} bytes, more than fits in memory", meta.len()))?;
    file.take(limit + 1).read_to_end(&mut bytes).map_err(|e| format!("cannot be read: {}", io_message(&e)))?;
    if bytes.len() as u64 > limit {
        return Err(too_large(limit));
    }
    String::from_utf8(bytes).map_err(|e| format!("is not UTF-8 text (byte {})", e.utf8_error().valid_up_to()))
}

fn check_kind(meta: &std::fs::Metadata, what: &str) -> Result<(), String> {
    if meta.is_dir() {
        Err(format!("is a folder, not a {what}"))
    } else if !meta.is_file() {
        Err(format!("is not a regular file (a FIFO, socket or device), not a {what}"))
    } else {
        Ok(())
    }
}

fn too_large(limit: u64) -> String {
    format!("is larger than {} MiB, the most trajscale reads", limit >> 20)
}

/// An I/O error in words, without the OS error number.
pub(crate) fn io_message(err: &std::io::Error) -> String {
    use std::io::ErrorKind;
    match err.kind() {
        ErrorKind::NotFound => "no such file".into(),
        ErrorKind::PermissionDenied => "permission denied".into(),
        _ => {
            let text = err.to_string();
            text.split(" (os error").next().unwrap_or(&text).to_lowercase()
        }
    }
}
