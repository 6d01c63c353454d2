//! The one error type of the core. The Python binding converts it in one place
//! (`native/python/src/errors.rs`): `Invalid` → `RecipeError`, `Exists` →
//! `MatcapFileExistsError`, `File` → the `MatcapFileError` its `errno` selects (each also the
//! builtin OSError subclass it stands for), `Unavailable` → `BackendError`, `Cancelled` →
//! `matcap_native.Cancelled` (or the KeyboardInterrupt that cancelled it).

use std::borrow::Cow;
use std::path::{Path, PathBuf};

#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// A recipe or argument value is out of its domain. `field` is its path, e.g.
    /// `lights[2].direction`.
    #[error("{field}: {message}")]
    Invalid { field: String, message: String },
    /// A file could not be read, decoded or written. `errno` is the operating system's error
    /// number where the system refused (missing file, no permission, disk full), None where
    /// the content was at fault.
    #[error("{}: {message}", path.display())]
    File { path: PathBuf, message: String, errno: Option<i32> },
    /// The output file exists and the caller did not ask to overwrite it.
    #[error("{}: already exists (pass overwrite=True to replace it)", path.display())]
    Exists { path: PathBuf },
    /// What the caller asked for (`field`, e.g. `backend`) cannot be had on this machine: no
    /// GPU adapter, a lost device, a job over the adapter's limits.
    #[error("{field}: {message}")]
    Unavailable { field: String, message: String },
    /// The work's `Job` was cancelled before it finished; nothing was kept or written.
    #[error("cancelled")]
    Cancelled,
}

pub type Result<T> = std::result::Result<T, Error>;

impl Error {
    pub fn invalid(field: impl Into<String>, message: impl Into<String>) -> Self {
        Error::Invalid { field: field.into(), message: message.into() }
    }

    pub fn unavailable(field: impl Into<String>, message: impl Into<String>) -> Self {
        Error::Unavailable { field: field.into(), message: message.into() }
    }

    /// A file whose content (or name) is at fault.
    pub fn file(path: &Path, message: impl std::fmt::Display) -> Self {
        Error::File { path: path.to_path_buf(), message: message.to_string(), errno: None }
    }

    /// A file the system refused: `context` says what was being done. The message is the
    /// system's own, never a path some library added (a temporary file's name means nothing
    /// to the user).
    pub fn io(path: &Path, context: &str, error: &std::io::Error) -> Self {
        let system = os_error(error);
        let errno = system.and_then(|e| e.raw_os_error()).filter(|_| cfg!(unix)).or_else(|| errno_of(error.kind()));
        // The system's words, without Rust's " (os error N)": Python shows the number itself.
        let words = |e: &std::io::Error| {
            e.to_string().trim_end_matches(&format!(" (os error {})", e.raw_os_error().unwrap_or_default())).to_owned()
        };
        let reason = match errno {
            Some(n) if cfg!(unix) => words(&std::io::Error::from_raw_os_error(n)),
            _ => system.map_or_else(|| error.kind().to_string(), words),
        };
        Error::File { path: path.to_path_buf(), message: format!("{context}: {reason}"), errno }
    }
}

/// The operating system's error inside `error`: itself, or one a library wrapped (`tempfile`
/// adds its temporary file's path, and hides the number; the kind survives).
fn os_error(error: &std::io::Error) -> Option<&std::io::Error> {
    if error.raw_os_error().is_some() {
        return Some(error);
    }
    let mut source = error.get_ref().map(|e| e as &(dyn std::error::Error + 'static));
    while let Some(e) = source {
        if let Some(io) = e.downcast_ref::<std::io::Error>().filter(|io| io.raw_os_error().is_some()) {
            return Some(io);
        }
        source = e.source();
    }
    None
}

/// The C library's error number for a kind of failure, where the system's own is not at hand
/// (wrapped away, or a Windows code rather than an errno): what Python's OSError needs to
/// pick its subclass.
pub(crate) fn errno_of(kind: std::io::ErrorKind) -> Option<i32> {
    use std::io::ErrorKind::*;
    Some(match kind {
        NotFound => libc::ENOENT,
        PermissionDenied => libc::EACCES,
        AlreadyExists => libc::EEXIST,
        IsADirectory => libc::EISDIR,
        NotADirectory => libc::ENOTDIR,
        ReadOnlyFilesystem => libc::EROFS,
        StorageFull => libc::ENOSPC,
        _ => return None,
    })
}

/// At most `chars` characters of `text` that a message echoes (a field's name, a URI, a label),
/// "…" standing for the rest: a 10 MB name is no message.
pub fn shortened(text: &str, chars: usize) -> Cow<'_, str> {
    match text.char_indices().nth(chars) {
        Some((end, _)) => Cow::Owned(format!("{}…", &text[..end])),
        None => Cow::Borrowed(text),
    }
}

/// A number as a message shows it: as written up to 16 digits, else in scientific notation
/// (1e300, not its 301 digits).
pub fn shown_number(v: f64) -> String {
    if v == 0.0 || !v.is_finite() || (1e-6..1e16).contains(&v.abs()) {
        v.to_string()
    } else {
        format!("{v:e}")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn echoes_are_short_and_numbers_readable() {
        assert_eq!(shortened("lights", 5), "light…");
        assert_eq!(shortened("light", 5), "light");
        assert_eq!(shortened(&"é".repeat(10_000_000), 3), "ééé…");
        assert_eq!(shown_number(1e300), "1e300");
        assert_eq!(shown_number(-2.5e-9), "-2.5e-9");
        assert_eq!(shown_number(12.5), "12.5");
        assert_eq!(shown_number(8193.0), "8193");
        assert_eq!(shown_number(f64::INFINITY), "inf");
    }
}
