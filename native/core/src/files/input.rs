//! Opening the files a user names as inputs (textures, environments, matcaps, meshes, glTF
//! buffers, recipes). Only regular files are read: a FIFO, a terminal or `/dev/stdin` would
//! block `open()` or `read()` forever, out of reach of Ctrl+C and a job's cancel, so each is
//! refused by what it is before anything waits on it.

use std::fs::{File, Metadata};
use std::io::Read;
use std::path::Path;

use crate::error::{Error, Result};

/// What kind of file a path names, for a message, when it is not a regular one.
fn kind_of(metadata: &Metadata) -> &'static str {
    #[cfg(unix)]
    {
        use std::os::unix::fs::FileTypeExt;
        let t = metadata.file_type();
        if t.is_fifo() {
            return "a pipe (FIFO)";
        }
        if t.is_char_device() || t.is_block_device() {
            return "a device";
        }
        if t.is_socket() {
            return "a socket";
        }
    }
    if metadata.is_dir() {
        "a folder"
    } else {
        "not a regular file"
    }
}

fn not_regular(path: &Path, what: &str, metadata: &Metadata) -> Error {
    let errno = metadata.is_dir().then_some(libc::EISDIR);
    Error::File {
        path: path.to_path_buf(),
        message: format!("cannot open the {what}: it is {}", kind_of(metadata)),
        errno,
    }
}

/// Open the regular file at `path` for reading; `what` names it in errors ("texture",
/// "mesh"). A path that is no regular file is refused from its metadata, and the file is
/// opened non-blocking, so that one swapped for a FIFO between the two steps cannot block
/// either; its metadata is checked again once open.
pub fn open_input(path: &Path, what: &str) -> Result<File> {
    let io = |e: &std::io::Error| Error::io(path, &format!("cannot open the {what}"), e);
    let metadata = std::fs::metadata(path).map_err(|e| io(&e))?;
    if !metadata.is_file() {
        return Err(not_regular(path, what, &metadata));
    }
    let mut options = std::fs::OpenOptions::new();
    options.read(true);
    #[cfg(unix)]
    {
        use std::os::unix::fs::OpenOptionsExt;
        // O_NONBLOCK changes nothing for a regular file's reads.
        options.custom_flags(libc::O_NONBLOCK);
    }
    let file = options.open(path).map_err(|e| io(&e))?;
    let metadata = file.metadata().map_err(|e| io(&e))?;
    if !metadata.is_file() {
        return Err(not_regular(path, what, &metadata));
    }
    Ok(file)
}

/// The whole regular file at `path`, refused when it is over `limit` bytes (stated as
/// `limit_words` in the message) before any of it is read.
pub fn read_input(path: &Path, what: &str, limit: u64, limit_words: &str) -> Result<Vec<u8>> {
    let file = open_input(path, what)?;
    let io = |e: &std::io::Error| Error::io(path, &format!("cannot read the {what}"), e);
    let too_large = |size: u64| {
        Error::file(path, format!("the file is {size} bytes, over the {limit_words} a {what} file may have"))
    };
    let size = file.metadata().map_err(|e| io(&e))?.len();
    if size > limit {
        return Err(too_large(size));
    }
    let mut bytes = Vec::with_capacity(size as usize);
    // One byte past the limit at most, should the file grow while it is read.
    file.take(limit + 1).read_to_end(&mut bytes).map_err(|e| io(&e))?;
    if bytes.len() as u64 > limit {
        return Err(too_large(bytes.len() as u64));
    }
    Ok(bytes)
}

/// A FIFO made at `path` for a test: nobody writes to it, so an open() or read() that waited
/// on it would never return.
#[cfg(all(test, unix))]
pub(crate) fn make_fifo(path: &Path) {
    let name = std::ffi::CString::new(path.as_os_str().as_encoded_bytes()).expect("a path without NUL");
    assert_eq!(unsafe { libc::mkfifo(name.as_ptr(), 0o600) }, 0, "mkfifo {}", path.display());
}

#[cfg(test)]
mod tests {
    use super::*;

    #[cfg(unix)]
    #[test]
    fn a_fifo_is_refused_without_blocking() {
        let dir = tempfile::tempdir().unwrap();
        let fifo = dir.path().join("pipe.png");
        make_fifo(&fifo);
        let e = open_input(&fifo, "texture").unwrap_err().to_string();
        assert!(e.ends_with("pipe.png: cannot open the texture: it is a pipe (FIFO)"), "{e}");
        let e = read_input(&fifo, "recipe", 1 << 20, "1 MiB").unwrap_err().to_string();
        assert!(e.ends_with("cannot open the recipe: it is a pipe (FIFO)"), "{e}");
    }

    #[cfg(unix)]
    #[test]
    fn devices_and_folders_are_refused_by_what_they_are() {
        let e = open_input(Path::new("/dev/null"), "mesh").unwrap_err().to_string();
        assert_eq!(e, "/dev/null: cannot open the mesh: it is a device");
        let dir = tempfile::tempdir().unwrap();
        let Error::File { message, errno, .. } = open_input(dir.path(), "matcap").unwrap_err() else { panic!() };
        assert_eq!((message.as_str(), errno), ("cannot open the matcap: it is a folder", Some(libc::EISDIR)));
    }

    #[test]
    fn a_regular_file_is_read_and_its_bound_holds() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("r.json");
        std::fs::write(&path, b"{}").unwrap();
        assert_eq!(read_input(&path, "recipe", 2, "2 bytes").unwrap(), b"{}");
        let e = read_input(&path, "recipe", 1, "1 byte").unwrap_err().to_string();
        assert!(e.ends_with("r.json: the file is 2 bytes, over the 1 byte a recipe file may have"), "{e}");
        let Error::File { errno, .. } = open_input(&dir.path().join("missing"), "texture").unwrap_err() else {
            panic!()
        };
        assert_eq!(errno, Some(libc::ENOENT));
    }
}
