//! The one error type of the core. The Python binding converts it in one place:
//! `Invalid` → ValueError, `Exists` → FileExistsError, `File` → OSError.

use std::path::{Path, PathBuf};

#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// A recipe or argument value is out of its domain. `field` is its path, e.g.
    /// `lights[2].direction`.
    #[error("{field}: {message}")]
    Invalid { field: String, message: String },
    /// A file could not be read, decoded or written.
    #[error("{}: {message}", path.display())]
    File { path: PathBuf, message: String },
    /// The output file exists and the caller did not ask to overwrite it.
    #[error("{}: already exists (pass overwrite=True to replace it)", path.display())]
    Exists { path: PathBuf },
}

pub type Result<T> = std::result::Result<T, Error>;

impl Error {
    pub fn invalid(field: impl Into<String>, message: impl Into<String>) -> Self {
        Error::Invalid { field: field.into(), message: message.into() }
    }

    pub fn file(path: &Path, message: impl std::fmt::Display) -> Self {
        Error::File { path: path.to_path_buf(), message: message.to_string() }
    }
}
