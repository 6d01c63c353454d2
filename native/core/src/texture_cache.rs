//! Texture files decoded once: a bounded cache of decoded textures keyed by the file's
//! absolute path, size, modification time and (on Unix) inode and change time, so a recipe
//! baked again (the live preview, a batch of recipes sharing a texture) does not decode its
//! file again, and a file edited or replaced, even with its old size and time, is read anew.

use std::collections::VecDeque;
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex};
use std::time::SystemTime;

use crate::error::{Error, Result};
use crate::texture::Texture;

/// The decoded bytes the cache may hold; a texture larger than this is decoded every time.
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

/// Most recently used last.
static CACHE: Mutex<VecDeque<(Key, Arc<Texture>)>> = Mutex::new(VecDeque::new());

fn bytes(texture: &Texture) -> usize {
    texture.texels.len() * std::mem::size_of::<[f32; 3]>()
}

/// The decoded texture of the file at `path` (as `Texture::load`), from the cache while the
/// file's size and modification time are unchanged.
pub fn load(path: &Path) -> Result<Arc<Texture>> {
    let meta = std::fs::metadata(path).map_err(|e| Error::io(path, "cannot open the texture", &e))?;
    let key = Key::of(path, &meta);
    // A poisoned lock only means another thread panicked mid-update: the entries are whole.
    let mut cache = CACHE.lock().unwrap_or_else(|p| p.into_inner());
    if let Some(at) = cache.iter().position(|(k, _)| *k == key) {
        let entry = cache.remove(at).expect("the position is in the cache");
        let texture = entry.1.clone();
        cache.push_back(entry);
        return Ok(texture);
    }
    drop(cache);
    let texture = Arc::new(Texture::load(path)?);
    if bytes(&texture) <= CACHE_BYTES {
        let mut cache = CACHE.lock().unwrap_or_else(|p| p.into_inner());
        cache.retain(|(k, _)| k.path != key.path);
        cache.push_back((key, texture.clone()));
        while cache.iter().map(|(_, t)| bytes(t)).sum::<usize>() > CACHE_BYTES {
            cache.pop_front();
        }
    }
    Ok(texture)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn write(path: &Path, value: u8) {
        image::save_buffer(path, &[value; 4 * 2 * 3], 4, 2, image::ExtendedColorType::Rgb8).unwrap();
    }

    #[test]
    fn a_file_is_decoded_once_until_it_changes() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("t.png");
        write(&path, 128);
        let first = load(&path).unwrap();
        assert!(Arc::ptr_eq(&first, &load(&path).unwrap()), "the same decoded texture");
        // A new file (other content, other size): decoded anew.
        image::save_buffer(&path, &[255; 8 * 2 * 3], 8, 2, image::ExtendedColorType::Rgb8).unwrap();
        let second = load(&path).unwrap();
        assert!(!Arc::ptr_eq(&first, &second) && second.width == 8 && second.texels[0][0] == 1.0);
        // Replaced by a copy with the same size and modification time (as `cp -p` makes).
        let copy = dir.path().join("copy.png");
        image::save_buffer(&copy, &[0; 8 * 2 * 3], 8, 2, image::ExtendedColorType::Rgb8).unwrap();
        let when = std::fs::metadata(&path).unwrap().modified().unwrap();
        std::fs::File::options().write(true).open(&copy).unwrap().set_modified(when).unwrap();
        std::fs::rename(&copy, &path).unwrap();
        assert_eq!(load(&path).unwrap().texels[0][0], 0.0, "the replacement, not the cached texture");
        std::fs::remove_file(&path).unwrap();
        assert!(matches!(load(&path), Err(Error::File { .. })), "a missing file is an error, cached or not");
    }
}
