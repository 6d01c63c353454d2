//! Files decoded once: bounded caches of decoded textures and matcaps keyed by the file's
//! absolute path, size, modification time and (on Unix) inode and change time, so a recipe
//! baked again (the live preview, a batch of recipes sharing a texture) or a matcap previewed
//! again (a contact sheet, thumbnails) is not decoded again, and a file edited or replaced,
//! even with its old size and time, is read anew.

use std::collections::VecDeque;
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex};
use std::time::SystemTime;

use crate::environment::EnvironmentImage;
use crate::error::{Error, Result};
use crate::preview::MatcapImage;
use crate::texture::Texture;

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

/// Decoded files, most recently used last.
struct FileCache<T> {
    entries: Mutex<VecDeque<(Key, Arc<T>)>>,
}

impl<T> FileCache<T> {
    const fn new() -> Self {
        FileCache { entries: Mutex::new(VecDeque::new()) }
    }

    /// The file at `path` decoded by `decode`, from the cache while the file is unchanged;
    /// `bytes` is what a decoded one holds, `context` what an unreadable file's error says.
    fn load(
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

static TEXTURES: FileCache<Texture> = FileCache::new();
static MATCAPS: FileCache<MatcapImage> = FileCache::new();
static ENVIRONMENTS: FileCache<EnvironmentImage> = FileCache::new();

/// The decoded texture of the file at `path` (as `Texture::load`), from the cache while the
/// file is unchanged.
pub fn texture(path: &Path) -> Result<Arc<Texture>> {
    TEXTURES.load(path, "cannot open the texture", Texture::load, |t| t.texels.len() * size_of::<[f32; 3]>())
}

/// The matcap file at `path` (as `MatcapImage::load`), from the cache while it is unchanged.
pub fn matcap(path: &Path) -> Result<Arc<MatcapImage>> {
    let texels = |m: &MatcapImage| m.diffuse.texels.len() + m.specular.as_ref().map_or(0, |s| s.texels.len());
    MATCAPS.load(path, "cannot open the matcap", MatcapImage::load, |m| texels(m) * size_of::<[f32; 3]>())
}

/// The environment image at `path` (as `EnvironmentImage::load`: decoded, its pyramid built,
/// its lobe maps kept with it as they are made), from the cache while the file is unchanged.
pub fn environment(path: &Path) -> Result<Arc<EnvironmentImage>> {
    ENVIRONMENTS.load(path, "cannot open the environment image", EnvironmentImage::load, EnvironmentImage::bytes)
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
        let first = texture(&path).unwrap();
        assert!(Arc::ptr_eq(&first, &texture(&path).unwrap()), "the same decoded texture");
        // A new file (other content, other size): decoded anew.
        image::save_buffer(&path, &[255; 8 * 2 * 3], 8, 2, image::ExtendedColorType::Rgb8).unwrap();
        let second = texture(&path).unwrap();
        assert!(!Arc::ptr_eq(&first, &second) && second.width == 8 && second.texels[0][0] == 1.0);
        // Replaced by a copy with the same size and modification time (as `cp -p` makes).
        let copy = dir.path().join("copy.png");
        image::save_buffer(&copy, &[0; 8 * 2 * 3], 8, 2, image::ExtendedColorType::Rgb8).unwrap();
        let when = std::fs::metadata(&path).unwrap().modified().unwrap();
        std::fs::File::options().write(true).open(&copy).unwrap().set_modified(when).unwrap();
        std::fs::rename(&copy, &path).unwrap();
        assert_eq!(texture(&path).unwrap().texels[0][0], 0.0, "the replacement, not the cached texture");
        std::fs::remove_file(&path).unwrap();
        assert!(matches!(texture(&path), Err(Error::File { .. })), "a missing file is an error, cached or not");
    }

    #[test]
    fn an_environment_is_prefiltered_once_until_its_file_changes() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("sky.png");
        write(&path, 128);
        let first = environment(&path).unwrap();
        assert!(Arc::ptr_eq(&first, &environment(&path).unwrap()), "the same pyramid and maps");
        image::save_buffer(&path, &[255; 8 * 2 * 3], 8, 2, image::ExtendedColorType::Rgb8).unwrap();
        let second = environment(&path).unwrap();
        assert!(!Arc::ptr_eq(&first, &second) && second.image().width == 8);
    }

    #[test]
    fn a_matcap_file_is_decoded_once_until_it_changes() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("m.exr");
        let baked = crate::bake(&crate::Recipe { size: 8, ..crate::Recipe::default() }).unwrap();
        crate::files::save(baked.passes(), &path, crate::files::Format::BlenderExr, false).unwrap();
        let first = matcap(&path).unwrap();
        assert!(Arc::ptr_eq(&first, &matcap(&path).unwrap()));
        // Replaced by a PNG (read by its content, whatever its name).
        let png = dir.path().join("m.png");
        write(&png, 7);
        std::fs::rename(&png, &path).unwrap();
        let second = matcap(&path).unwrap();
        assert!(second.specular.is_none() && second.diffuse.width == 4, "the new file, a PNG now");
    }
}
