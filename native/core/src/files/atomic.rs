//! Writing a file atomically: through a temporary file in its folder, renamed into place, so
//! that a reader never sees half a file and a failure leaves the old one (or none).

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::Path;

use crate::error::{Error, Result};

/// Why writing a file's content failed: the system refused (a full disk), the encoder did, or
/// making the content did (a bake cancelled).
#[derive(Debug)]
pub enum Failure {
    Io(std::io::Error),
    Encode(String),
    Content(Error),
}

impl From<Error> for Failure {
    fn from(e: Error) -> Self {
        Failure::Content(e)
    }
}

impl From<exr::error::Error> for Failure {
    fn from(e: exr::error::Error) -> Self {
        match e {
            exr::error::Error::Io(io) => Failure::Io(io),
            other => Failure::Encode(other.to_string()),
        }
    }
}

/// Why `path` cannot be written (with `overwrite` as given), if it cannot: checked before
/// anything is baked for it.
pub fn check_target(path: &Path, overwrite: bool) -> Result<()> {
    if path.as_os_str().is_empty() {
        return Err(Error::invalid("path", "is empty: name the file to write"));
    }
    if path.is_dir() {
        let errno = crate::error::errno_of(std::io::ErrorKind::IsADirectory);
        return Err(Error::File { path: path.to_path_buf(), message: "is a folder, not a file".into(), errno });
    }
    if !overwrite && path.exists() {
        return Err(Error::Exists { path: path.to_path_buf() });
    }
    Ok(())
}

/// The longest file name most file systems take, in bytes.
const MAX_NAME_BYTES: usize = 255;
/// What a temporary file's name adds to the file's: ".", ".", six random characters, ".part".
const TEMPORARY_EXTRA: usize = 13;

/// Write through a temporary file in the target's folder, then rename it into place, so a
/// reader never sees half a file and a failure leaves the old file (or none) behind. Errors
/// name `path`, never the temporary file.
pub fn write_atomic(
    path: &Path,
    overwrite: bool,
    write: impl FnOnce(&mut BufWriter<File>) -> std::result::Result<(), Failure>,
) -> Result<()> {
    check_target(path, overwrite)?;
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    let name = path.file_name().ok_or_else(|| Error::file(path, "not a file path"))?;
    // The temporary name is the file's with 13 bytes more: a name near the system's 255-byte
    // limit is cut (at a character) so that its temporary file can still be made.
    let name = name.to_string_lossy();
    let kept = (0..=name.len().min(MAX_NAME_BYTES - TEMPORARY_EXTRA)).rev().find(|&i| name.is_char_boundary(i));
    let prefix = format!(".{}.", &name[..kept.unwrap_or_default()]);
    let mut builder = tempfile::Builder::new();
    builder.prefix(&prefix).suffix(".part");
    // An ordinary file's permissions (0666 less the umask), not a temporary file's 0600.
    #[cfg(unix)]
    builder.permissions(std::os::unix::fs::PermissionsExt::from_mode(0o666));
    let tmp = builder
        .tempfile_in(dir)
        .map_err(|e| Error::io(path, &format!("cannot create a file in {}", dir.display()), &e))?;
    let cannot_write = |e: std::io::Error| Error::io(path, "cannot write", &e);
    let mut out = BufWriter::new(tmp.reopen().map_err(cannot_write)?);
    write(&mut out).map_err(|failure| match failure {
        Failure::Io(e) => cannot_write(e),
        Failure::Encode(message) => Error::file(path, format!("cannot encode: {message}")),
        Failure::Content(e) => e,
    })?;
    out.flush().map_err(cannot_write)?;
    out.get_ref().sync_all().map_err(cannot_write)?;
    drop(out);
    let persisted = if overwrite { tmp.persist(path) } else { tmp.persist_noclobber(path) };
    persisted.map_err(|e| match e.error.kind() {
        std::io::ErrorKind::AlreadyExists => Error::Exists { path: path.to_path_buf() },
        _ => Error::io(path, "cannot move the new file into place", &e.error),
    })?;
    Ok(())
}
