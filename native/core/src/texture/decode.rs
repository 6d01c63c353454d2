//! Decoding: image files (OpenEXR through the exr crate, the rest through the image crate)
//! and callers' pixel arrays to linear-light texels, every value checked, within the
//! texture limits, each error naming the file or field in our words.

use std::io::{Read, Seek};
use std::mem::MaybeUninit;
use std::path::Path;
use std::sync::Arc;

use rayon::prelude::*;

use super::{check_not_empty, Encoding, Texture, MAX_TEXEL, MAX_TEXTURE_ALLOC, MAX_TEXTURE_SIDE, MAX_TEXTURE_TEXELS};
use crate::colour::SrgbDecoder;
use crate::error::{Error, Result};
use crate::file_cache::FileCache;

/// Textures decoded from files (`Texture::cached`).
static TEXTURES: FileCache<Texture> = FileCache::new();

impl Texture {
    /// Decode an image file: 8/16-bit files are taken as sRGB and linearised, float files
    /// (EXR, HDR) as linear; alpha is ignored, as Blender ignores it.
    pub fn load(path: &Path) -> Result<Texture> {
        Texture::load_as(path, "texture")
    }

    /// The decoded texture of the file at `path` (as `load`), from the cache while the file
    /// is unchanged.
    pub fn cached(path: &Path) -> Result<Arc<Texture>> {
        TEXTURES.load(path, "cannot open the texture", Texture::load, |t| t.texels.len() * size_of::<[f32; 3]>())
    }

    /// `load`, the file called a `what` in errors ("environment image", "matcap").
    pub fn load_as(path: &Path, what: &str) -> Result<Texture> {
        if let Some(exr) = read_exr(path, what)? {
            return Ok(exr);
        }
        let file = std::io::BufReader::new(crate::files::open_input(path, what)?);
        let mut reader = image::ImageReader::new(file);
        if let Ok(format) = image::ImageFormat::from_path(path) {
            reader.set_format(format);
        }
        let mut reader =
            reader.with_guessed_format().map_err(|e| Error::io(path, &format!("cannot read the {what}"), &e))?;
        let mut limits = image::Limits::default();
        limits.max_image_width = Some(MAX_TEXTURE_SIDE);
        limits.max_image_height = Some(MAX_TEXTURE_SIDE);
        limits.max_alloc = Some(MAX_TEXTURE_ALLOC);
        reader.limits(limits);
        let decoded = reader.decode().map_err(|e| unreadable(path, what, &e))?;
        let decoded = match reduced_size(decoded.width(), decoded.height()) {
            Some((width, height)) => {
                let smaller = decoded.thumbnail_exact(width, height);
                drop(decoded);
                smaller
            }
            None => decoded,
        };
        let is_float = matches!(decoded.color(), image::ColorType::Rgb32F | image::ColorType::Rgba32F);
        let (width, height) = (decoded.width() as usize, decoded.height() as usize);
        let rgb = decoded.into_rgb32f();
        let encoding = if is_float { Encoding::Linear } else { Encoding::Srgb };
        Texture::from_pixels(width, height, 3, rgb.as_raw(), encoding)
            .map_err(|_| Error::file(path, format!("the {what} holds NaN or infinite values")))
    }

    /// A texture from `width`×`height` pixels of `channels` interleaved values (3: RGB, 4:
    /// RGBA, whose alpha is ignored as Blender ignores it), rows from the top, decoded to
    /// linear light. Linear values are clamped to [0, MAX_TEXEL]; NaN and infinities are
    /// refused.
    pub fn from_pixels(
        width: usize,
        height: usize,
        channels: usize,
        data: &[f32],
        encoding: Encoding,
    ) -> Result<Texture> {
        if data.len() != width * height * channels {
            return Err(Error::invalid(
                "texture",
                format!("{width}×{height}×{channels} needs {} values (got {})", width * height * channels, data.len()),
            ));
        }
        let row_values = width * channels;
        Texture::from_rows(width, height, channels, |y| &data[y * row_values..][..row_values], encoding)
    }

    /// `from_pixels` with each row's `width·channels` values from `row(y)`, so that a
    /// caller's rows (a numpy array's, bottom-up or not) are decoded where they lie, without
    /// a copy first. Rows are decoded in parallel; the texels do not depend on the threads.
    pub fn from_rows<'a>(
        width: usize,
        height: usize,
        channels: usize,
        row: impl Fn(usize) -> &'a [f32] + Sync,
        encoding: Encoding,
    ) -> Result<Texture> {
        check_not_empty(width, height)?;
        if !(channels == 3 || channels == 4) {
            return Err(Error::invalid("texture", format!("needs 3 or 4 channels (got {channels})")));
        }
        if width > MAX_TEXTURE_SIDE as usize || height > MAX_TEXTURE_SIDE as usize {
            return Err(Error::invalid(
                "texture",
                format!("{width}×{height} is over the limit of {MAX_TEXTURE_SIDE} pixels a side"),
            ));
        }
        let texels = match encoding {
            Encoding::Linear => decode_rows(width, height, channels, row, |v| v.clamp(0.0, MAX_TEXEL))?,
            Encoding::Srgb => {
                let srgb = SrgbDecoder::new();
                decode_rows(width, height, channels, row, |v| srgb.decode_unit(v))?
            }
        };
        // Decoded values are finite and non-negative: what `new` checks.
        Ok(Texture { width, height, texels, pyramid: Default::default() })
    }
}

/// The OpenEXR header of the file at `path` (a `what`: "texture", "matcap", ...), or None when
/// the file is not an OpenEXR one (or too short to be: the image decoder then says what it
/// is). The samples of all its parts and channels together are checked against the texture
/// limits before any pixel is read: a small file of many parts, each under the bound, would
/// otherwise decode to many times it.
pub(crate) fn exr_header(path: &Path, what: &str) -> Result<Option<exr::meta::MetaData>> {
    let mut file = std::io::BufReader::new(crate::files::open_input(path, what)?);
    let mut magic = [0u8; 4];
    let is_exr = file.read_exact(&mut magic).is_ok_and(|_| magic == [0x76, 0x2f, 0x31, 0x01]);
    if !is_exr {
        return Ok(None);
    }
    file.rewind().map_err(|e| Error::io(path, &format!("cannot read the {what}"), &e))?;
    let meta = exr::meta::MetaData::read_from_buffered(file, false).map_err(|e| unreadable_exr(path, &e))?;
    let mut samples = 0u64;
    for h in &meta.headers {
        let (w, hgt) = (h.layer_size.width() as u64, h.layer_size.height() as u64);
        if w > MAX_TEXTURE_SIDE.into() || hgt > MAX_TEXTURE_SIDE.into() {
            return Err(Error::file(path, format!("not a readable {what}: {}", too_large())));
        }
        samples = samples.saturating_add(w * hgt * h.channels.list.len() as u64);
    }
    if samples.saturating_mul(4) > MAX_TEXTURE_ALLOC {
        return Err(Error::file(path, format!("not a readable {what}: {}", too_large())));
    }
    Ok(Some(meta))
}

/// The OpenEXR file at `path`, whose header `exr_header` has checked, read by `reader`.
pub(crate) fn read_checked_exr<T>(
    path: &Path,
    what: &str,
    reader: impl FnOnce(std::io::BufReader<std::fs::File>) -> exr::error::Result<T>,
) -> Result<T> {
    let file = std::io::BufReader::new(crate::files::open_input(path, what)?);
    reader(file).map_err(|e| unreadable_exr(path, &e))
}

fn unreadable_exr(path: &Path, e: &exr::error::Error) -> Error {
    match e {
        exr::error::Error::Io(io) if io.kind() == std::io::ErrorKind::UnexpectedEof => {
            Error::file(path, "not a readable OpenEXR file: it ends early (truncated)")
        }
        exr::error::Error::Io(io) => Error::io(path, "cannot read the OpenEXR file", io),
        other => Error::file(path, format!("not a readable OpenEXR file: {other}")),
    }
}

/// Sample `i` of an OpenEXR channel, as f32, read where it lies: copying a 16384² grey file's
/// one channel out three times, as R, G and B, took three times its size again.
pub(crate) fn exr_sample(samples: &exr::prelude::FlatSamples, i: usize) -> f32 {
    samples.value_by_flat_index(i).to_f32()
}

/// An OpenEXR file's first layer as a texture: its R, G and B channels, or a grey one's Y (with
/// or without A); None for any other file. Read by the exr crate over the header's data window,
/// as Blender reads it (the image decoder would allocate the whole display window, which a
/// 1 KB file may declare 1793×8186 while holding 8×8 pixels).
fn read_exr(path: &Path, what: &str) -> Result<Option<Texture>> {
    use exr::prelude::{ReadChannels, ReadLayers};
    if exr_header(path, what)?.is_none() {
        return Ok(None);
    }
    let image = read_checked_exr(path, what, |file| {
        exr::prelude::read()
            .no_deep_data()
            .largest_resolution_level()
            .all_channels()
            .first_valid_layer()
            .all_attributes()
            .from_buffered(file)
    })?;
    let layer = &image.layer_data;
    let (width, height) = (layer.size.width(), layer.size.height());
    let channel =
        |name: &str| layer.channel_data.list.iter().find(|c| c.name.to_string() == name).map(|c| &c.sample_data);
    let [r, g, b] = match (channel("R"), channel("G"), channel("B"), channel("Y")) {
        (Some(r), Some(g), Some(b), _) => [r, g, b],
        (None, None, None, Some(y)) => [y, y, y],
        _ => {
            return Err(Error::file(
                path,
                format!("not a readable {what}: an OpenEXR {what} needs R, G and B channels, or a Y (grey) one"),
            ))
        }
    };
    if [r, g, b].iter().any(|c| c.len() != width * height) {
        return Err(Error::file(path, format!("not a readable {what}: a channel is truncated")));
    }
    let texel = |i: usize| [exr_sample(r, i), exr_sample(g, i), exr_sample(b, i)];
    if !(0..width * height).all(|i| texel(i).iter().all(|v| v.is_finite())) {
        return Err(Error::file(path, format!("the {what} holds NaN or infinite values")));
    }
    let Some((w, h)) = reduced_size(width as u32, height as u32) else {
        let texels = (0..width * height).map(|i| texel(i).map(|v| v.clamp(0.0, MAX_TEXEL))).collect();
        return Texture::new(width, height, texels).map(Some);
    };
    // Averaged down as the image decoder's files are (`reduced_size`): each texel the mean of
    // its block of the file.
    let (w, h) = (w as usize, h as usize);
    let (fx, fy) = (width.div_ceil(w), height.div_ceil(h));
    let texels = (0..w * h)
        .map(|i| {
            let (x0, y0) = (i % w * fx, i / w * fy);
            let (x1, y1) = ((x0 + fx).min(width), (y0 + fy).min(height));
            let sum = (y0..y1).flat_map(|y| y * width + x0..y * width + x1).fold([0.0f32; 3], |sum, i| {
                let t = texel(i);
                [sum[0] + t[0], sum[1] + t[1], sum[2] + t[2]]
            });
            sum.map(|v| (v / ((x1 - x0) * (y1 - y0)) as f32).clamp(0.0, MAX_TEXEL))
        })
        .collect();
    Texture::new(w, h, texels).map(Some)
}

/// The size a `width`×`height` file is averaged down to (halved in both axes until it holds
/// at most `MAX_TEXTURE_TEXELS`), or None when it fits as it is.
pub(super) fn reduced_size(width: u32, height: u32) -> Option<(u32, u32)> {
    let mut factor = 1u32;
    while u64::from(width.div_ceil(factor)) * u64::from(height.div_ceil(factor)) > MAX_TEXTURE_TEXELS {
        factor *= 2;
    }
    (factor > 1).then(|| (width.div_ceil(factor), height.div_ceil(factor)))
}

/// (No noun: each loader says what its file is.)
fn too_large() -> String {
    format!("too large: at most {MAX_TEXTURE_SIDE} pixels a side and {} MiB decoded are read", MAX_TEXTURE_ALLOC >> 20)
}

/// A format as the user knows it, with its article.
fn format_words(format: image::ImageFormat) -> &'static str {
    use image::ImageFormat::*;
    match format {
        Png => "a PNG",
        Jpeg => "a JPEG",
        OpenExr => "an OpenEXR",
        Hdr => "a Radiance HDR",
        _ => "a known",
    }
}

/// What a decoder's own error says, in our words where it is one of the system's.
fn decoder_detail(e: &(dyn std::error::Error + 'static)) -> String {
    match e.downcast_ref::<std::io::Error>() {
        Some(io) if io.kind() == std::io::ErrorKind::UnexpectedEof => "the file ends early (truncated)".into(),
        Some(io) => io.kind().to_string(),
        None => e.to_string(),
    }
}

/// Why a `what` file could not be decoded, as an error in our words, the decoder's detail after
/// them.
fn unreadable(path: &Path, what: &str, e: &image::ImageError) -> Error {
    use image::error::{ImageError, ImageFormatHint};
    let said = match e {
        ImageError::Decoding(d) => {
            let format = match d.format_hint() {
                ImageFormatHint::Exact(f) => format_words(f),
                _ => "a known",
            };
            let detail = std::error::Error::source(d)
                .map_or_else(String::new, |s| format!(" (the decoder says: {})", decoder_detail(s)));
            format!("the file is damaged or not {format} image{detail}")
        }
        ImageError::Unsupported(_) => "not an image this build reads (PNG, JPEG, OpenEXR or Radiance HDR)".into(),
        ImageError::Limits(_) => too_large(),
        ImageError::IoError(io) if io.kind() == std::io::ErrorKind::UnexpectedEof => {
            "the file ends early (truncated)".into()
        }
        ImageError::IoError(io) => return Error::io(path, &format!("cannot read the {what}"), io),
        other => other.to_string(),
    };
    Error::file(path, format!("not a readable {what}: {said}"))
}

/// The RGB of each `channels`-value pixel of each row through `decode`, refusing NaN and
/// infinities and rows of the wrong length. The first bad pixel is looked for only when a
/// row has one.
fn decode_rows<'a>(
    width: usize,
    height: usize,
    channels: usize,
    row: impl Fn(usize) -> &'a [f32] + Sync,
    decode: impl Fn(f32) -> f32 + Sync,
) -> Result<Vec<[f32; 3]>> {
    let len = width * height;
    // Allocated, not zeroed: every row writes each of its texels once (a memset would
    // otherwise come first, on one thread).
    let mut texels = Vec::with_capacity(len);
    let rows = texels.spare_capacity_mut()[..len].par_chunks_mut(width).enumerate();
    let decoded = match channels {
        3 => rows.map(|(y, out)| decode_row::<3>(out, row(y), &decode)).reduce(|| Row::Finite, Row::max),
        _ => rows.map(|(y, out)| decode_row::<4>(out, row(y), &decode)).reduce(|| Row::Finite, Row::max),
    };
    // SAFETY: the rows tile the first `len` texels, and `decode_row` wrote every texel of
    // its row.
    unsafe { texels.set_len(len) };
    let row_values = width * channels;
    match decoded {
        Row::Finite => Ok(texels),
        Row::Short => {
            let y = (0..height).position(|y| row(y).len() != row_values).unwrap_or_default();
            Err(Error::invalid("texture", format!("row {y} holds {} values, not {row_values}", row(y).len())))
        }
        Row::NotFinite => {
            let bad = (0..height)
                .flat_map(|y| row(y).chunks_exact(channels))
                .position(|p| !p[..3].iter().all(|v| v.is_finite()))
                .unwrap_or_default();
            Err(Error::invalid("texture", format!("pixel {bad} is NaN or infinite")))
        }
    }
}

/// What decoding a row found, from best to worst (the rows' worst is their `max`).
#[derive(Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
enum Row {
    Finite,
    NotFinite,
    Short,
}

/// One row of `decode_rows`, for pixels of `C` values, writing every texel of `out`: a
/// branch-free pass (the check folds instead of returning early), whose constant pixel size
/// lets the loop vectorise.
#[inline(always)]
fn decode_row<const C: usize>(out: &mut [MaybeUninit<[f32; 3]>], values: &[f32], decode: impl Fn(f32) -> f32) -> Row {
    if values.len() != out.len() * C {
        out.fill(MaybeUninit::new([0.0; 3]));
        return Row::Short;
    }
    let mut finite = true;
    for (t, p) in out.iter_mut().zip(values.chunks_exact(C)) {
        finite &= p[0].is_finite() & p[1].is_finite() & p[2].is_finite();
        t.write([decode(p[0]), decode(p[1]), decode(p[2])]);
    }
    if finite {
        Row::Finite
    } else {
        Row::NotFinite
    }
}
