//! Files decoded once: a bounded cache of decoded files keyed by the file's absolute path,
//! size, modification time and (on Unix) inode and change time, so a recipe baked again (the
//! live preview, a batch of recipes sharing a texture) or a matcap previewed again (a contact
//! sheet, thumbnails) is not decoded again, and a file edited or replaced, even with its old
//! size and time, is read anew. Each decoded type keeps its own cache beside it
//! (`Texture::cached`, `MatcapImage::cached`, `EnvironmentImage::cached`).

use std::collections::VecDeque;
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex};
use std::time::SystemTime;

use crate::error::{Error, Result};

/// The decoded bytes each cache may hold; a file larger than this decoded is decoded every
/// time.
pub const CACHE_BYTES: usize = 512 << 20;

#[derive(Clone, PartialEq, Eq)]
struct Key {
    path: PathBuf,
    len: u64,
    modified: Option<SystemTime>,
    /// Device, inode and change time (seconds, nanoseconds): a copy that kept the old file's
    /// time (`cp -p`, `rsync -t`) is another inode, or changed the change time.
    identity: [i64; 4],
}

impl Key {
    fn of(path: &Path, meta: &std::fs::Metadata) -> Key {
        #[cfg(unix)]
        let identity = {
            use std::os::unix::fs::MetadataExt;
            [meta.dev() as i64, meta.ino() as i64, meta.ctime(), meta.ctime_nsec()]
        };
        #[cfg(not(unix))]
        let identity = [0; 4];
        // Absolute, so a relative name means the same file whatever the working folder.
        let path = std::fs::canonicalize(path).unwrap_or_else(|_| path.to_path_buf());
        Key { path, len: meta.len(), modified: meta.modified().ok(), identity }
    }
}

/// Decoded files of one type, most recently used last.
pub(crate) struct FileCache<T> {
    entries: Mutex<VecDeque<(Key, Arc<T>)>>,
}

impl<T> FileCache<T> {
    pub(crate) const fn new() -> Self {
        FileCache { entries: Mutex::new(VecDeque::new()) }
    }

    /// The file at `path` decoded by `decode`, from the cache while the file is unchanged;
    /// `bytes` is what a decoded one holds, `context` what an unreadable file's error says.
    pub(crate) fn load(
        &self,
        path: &Path,
        context: &str,
        decode: impl FnOnce(&Path) -> Result<T>,
        bytes: impl Fn(&T) -> usize,
    ) -> Result<Arc<T>> {
        let meta = std::fs::metadata(path).map_err(|e| Error::io(path, context, &e))?;
        let key = Key::of(path, &meta);
        // A poisoned lock only means another thread panicked mid-update: the entries are whole.
        let mut cache = self.entries.lock().unwrap_or_else(|p| p.into_inner());
        if let Some(at) = cache.iter().position(|(k, _)| *k == key) {
            let entry = cache.remove(at).expect("the position is in the cache");
            let decoded = entry.1.clone();
            cache.push_back(entry);
            return Ok(decoded);
        }
        drop(cache);
        let decoded = Arc::new(decode(path)?);
        if bytes(&decoded) <= CACHE_BYTES {
            let mut cache = self.entries.lock().unwrap_or_else(|p| p.into_inner());
            cache.retain(|(k, _)| k.path != key.path);
            cache.push_back((key, decoded.clone()));
            while cache.iter().map(|(_, d)| bytes(d)).sum::<usize>() > CACHE_BYTES {
                cache.pop_front();
            }
        }
        Ok(decoded)
    }
}
