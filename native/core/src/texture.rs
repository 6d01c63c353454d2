//! The sphere's texture: linear-light RGB texels and the bilinear lookup of docs/conventions.md#texture-on-the-sphere
//! (texel centres at i + 0.5, u wraps, v clamps).

use std::io::{Read, Seek};
use std::mem::MaybeUninit;
use std::path::Path;
use std::sync::{Arc, OnceLock};

use rayon::prelude::*;

use crate::colour::SrgbDecoder;
use crate::error::{Error, Result};
use crate::file_cache::FileCache;
use crate::lanes::{floor_i32, Lanes, Lanes3, LANES};
use crate::limits::HALF_MAX;
use crate::real::{Real, V3};

/// Largest texture side accepted from a file.
pub const MAX_TEXTURE_SIDE: u32 = 16384;
/// Most texels a texture file is kept at: 8192×4096, an equirectangular texture fine enough
/// for the largest bake. A larger file is averaged down by a power of two in each axis as it
/// is loaded, so the texture's floats (12 bytes a texel, its mip pyramid a third more) stay
/// near 0.5 GiB beside the decoder's own buffer.
pub const MAX_TEXTURE_TEXELS: u64 = 1 << 25;
/// Largest decoder allocation for a texture file.
pub const MAX_TEXTURE_ALLOC: u64 = 1 << 30;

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

pub(crate) fn unreadable_exr(path: &Path, e: &exr::error::Error) -> Error {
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
fn reduced_size(width: u32, height: u32) -> Option<(u32, u32)> {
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

/// How a texture's values are encoded.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Encoding {
    /// sRGB-encoded values in [0, 1] (8- and 16-bit images).
    Srgb,
    /// Linear light (float images).
    Linear,
}

/// The brightest texel: the largest half float (what Blender's matcap files and half-float
/// images hold), so that every product of the bake stays finite in f32 (texel ·
/// coefficient · colour · light colour · intensity · 16 lights < 2e22). Brighter values from
/// files or arrays (an HDR's sun) are clamped to it on decoding.
pub const MAX_TEXEL: f32 = HALF_MAX;

/// An equirectangular texture in linear light, row 0 = the north pole.
#[derive(Clone, Debug)]
pub struct Texture {
    pub width: usize,
    pub height: usize,
    /// `width·height` linear RGB texels, rows from the top.
    pub texels: Vec<[f32; 3]>,
    /// The min/max pyramid, built at its first use and kept with the texture (so a texture
    /// shared by bakes, a `matcap_native.Texture` or a cached file, builds it once).
    pyramid: OnceLock<MinMaxPyramid>,
}

/// Textures decoded from files (`Texture::cached`).
static TEXTURES: FileCache<Texture> = FileCache::new();

impl PartialEq for Texture {
    fn eq(&self, o: &Self) -> bool {
        (self.width, self.height, &self.texels) == (o.width, o.height, &o.texels)
    }
}

impl Texture {
    pub fn new(width: usize, height: usize, texels: Vec<[f32; 3]>) -> Result<Texture> {
        check_not_empty(width, height)?;
        if texels.len() != width * height {
            return Err(Error::invalid(
                "texture",
                format!("{width}×{height} needs {} texels (got {})", width * height, texels.len()),
            ));
        }
        // One branch-free pass (vectorised; `contains` short-circuits and halves the speed);
        // the position only when something is wrong.
        #[allow(clippy::manual_range_contains)]
        let valid = |c: f32| (c >= 0.0) & (c <= MAX_TEXEL);
        if !texels.iter().fold(true, |ok, t| ok & valid(t[0]) & valid(t[1]) & valid(t[2])) {
            let i = texels.iter().position(|t| !t.iter().all(|c| valid(*c))).unwrap_or_default();
            return Err(Error::invalid("texture", format!("texel {i} is negative, above {MAX_TEXEL} or not finite")));
        }
        Ok(Texture { width, height, texels, pyramid: Default::default() })
    }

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

    /// Bilinear lookup at texture coordinate (`u`, `v`) in [0, 1]: u wraps, v clamps.
    #[inline(always)]
    pub fn sample<T: Real>(&self, u: T, v: T) -> V3<T> {
        let half = T::of(0.5);
        let fx = u * T::of(self.width as f64) - half;
        let fy = v * T::of(self.height as f64) - half;
        let x0f = fx.floor();
        let y0f = fy.floor();
        let tx = fx - x0f;
        let ty = fy - y0f;
        let w = self.width as i64;
        let h = self.height as i64;
        // u in [0, 1] puts x0 in [−1, w − 1]: wrap without a division; others take rem_euclid.
        let mut x0 = x0f.to_f64() as i64;
        if x0 < 0 || x0 >= w {
            x0 = if x0 == -1 { w - 1 } else { x0.rem_euclid(w) };
        }
        let x0 = x0 as usize;
        let x1 = if x0 + 1 == self.width { 0 } else { x0 + 1 };
        let yi = y0f.to_f64() as i64;
        let y0 = yi.clamp(0, h - 1) as usize;
        let y1 = (yi + 1).clamp(0, h - 1) as usize;
        let t = |x: usize, y: usize| {
            let c = self.texels[y * self.width + x];
            V3::new(T::of(c[0] as f64), T::of(c[1] as f64), T::of(c[2] as f64))
        };
        let top = t(x0, y0).scale(T::ONE - tx) + t(x1, y0).scale(tx);
        let bottom = t(x0, y1).scale(T::ONE - tx) + t(x1, y1).scale(tx);
        top.scale(T::ONE - ty) + bottom.scale(ty)
    }
}

/// A chunk of bilinear lookups between reading the texels and blending them: the four taps'
/// texels (RGB per lane) and the weights along x and y. Kept by the caller from chunk to chunk:
/// made afresh for each, its 12 lane arrays were zeroed and copied out every time.
#[derive(Default)]
pub(crate) struct Taps {
    texels: [Lanes3; 4],
    tx: Lanes,
    ty: Lanes,
}

impl Texture {
    /// `sample`'s first half for a chunk of texture coordinates, its twin on the fast path, into
    /// `taps`: the texel indices and weights computed branch-free over the lanes, then the
    /// texels read one lane at a time. Its caller blends them later (`Taps::blend`): a vector
    /// read straight after a lane's scalar writes stalls until they reach the cache.
    #[inline(always)]
    pub(crate) fn taps_lanes(&self, u: &Lanes, v: &Lanes, taps: &mut Taps) {
        let at = self.tap_indices(u, v, taps);
        for i in 0..LANES {
            for (tap, at) in taps.texels.iter_mut().zip(&at) {
                // SAFETY: `tap_indices` keeps each index under the texels' length.
                let texel = unsafe { *self.texels.get_unchecked(at[i] as usize) };
                (tap[0][i], tap[1][i], tap[2][i]) = (texel[0], texel[1], texel[2]);
            }
        }
    }

    /// The four taps' texel indices (top left, top right, bottom left, bottom right) per lane,
    /// each under the texels' length, with the weights into `taps`.
    #[inline(always)]
    fn tap_indices(&self, u: &Lanes, v: &Lanes, taps: &mut Taps) -> [[i32; LANES]; 4] {
        // The clamps below keep every index under w·h: checked once here to be within the
        // texels, so that the reads need no check of their own (the checks were a twelfth of
        // a sub-sample's instructions).
        let fits = |n: usize| n <= self.texels.len() && n <= i32::MAX as usize;
        assert!(self.width.checked_mul(self.height).is_some_and(fits), "a texture holds width·height texels");
        let (w, h) = (self.width as i32, self.height as i32);
        let mut at = [[0i32; LANES]; 4];
        let Taps { tx, ty, .. } = taps;
        for i in 0..LANES {
            let fx = u[i] * w as f32 - 0.5;
            let fy = v[i] * h as f32 - 0.5;
            let (xi, yi) = (floor_i32(fx), floor_i32(fy));
            tx[i] = fx - xi as f32;
            ty[i] = fy - yi as f32;
            // u in [0, 1] puts x0 in [−1, w − 1]; a rounding past either end wraps too.
            let xi = if xi < 0 {
                xi + w
            } else if xi >= w {
                xi - w
            } else {
                xi
            };
            // x0 and x1 in [0, w − 1], the rows in [0, (h − 1)·w] (a zero side panics in
            // `clamp`): every index under w·h.
            let x0 = xi.clamp(0, w - 1);
            let x1 = if x0 + 1 == w { 0 } else { x0 + 1 };
            let (row0, row1) = (yi.clamp(0, h - 1) * w, (yi + 1).clamp(0, h - 1) * w);
            [at[0][i], at[1][i], at[2][i], at[3][i]] = [row0 + x0, row0 + x1, row1 + x0, row1 + x1];
        }
        at
    }
}

impl Taps {
    /// The bilinear blend of the taps, as vector code: RGB per lane.
    #[inline(always)]
    pub(crate) fn blend(&self) -> Lanes3 {
        let Taps { texels, tx, ty } = self;
        let mut rgb = [[0.0; LANES]; 3];
        for ch in 0..3 {
            let [a, b, c, d] = [&texels[0][ch], &texels[1][ch], &texels[2][ch], &texels[3][ch]];
            for i in 0..LANES {
                let top = a[i] * (1.0 - tx[i]) + b[i] * tx[i];
                let bottom = c[i] * (1.0 - tx[i]) + d[i] * tx[i];
                rgb[ch][i] = top * (1.0 - ty[i]) + bottom * ty[i];
            }
        }
        rgb
    }
}

impl Texture {
    /// Row `y`'s texels, the row clamped as v is.
    #[inline(always)]
    pub(crate) fn row(&self, y: i32) -> &[[f32; 3]] {
        let y = y.clamp(0, self.height as i32 - 1) as usize;
        &self.texels[y * self.width..(y + 1) * self.width]
    }

    /// Column `x` wrapped as u wraps.
    #[inline(always)]
    pub(crate) fn column(&self, x: i32) -> usize {
        wrap_column(x as i64, self.width as i64) as usize
    }
}

/// The min/max pyramid of a texture: each level holds the per-channel minimum and maximum of
/// 2×2 cells of the level below (level 0: the texels themselves, not copied), so the range of
/// any box of texels is read from a few cells. Built once per texture, when the adaptive
/// bake first asks.
#[derive(Clone, Debug)]
pub(crate) struct MinMaxPyramid {
    /// Levels 1, 2, ….
    levels: Vec<Level>,
}

/// (width, height, minima, maxima).
type Level = (usize, usize, Vec<V3<f32>>, Vec<V3<f32>>);

impl MinMaxPyramid {
    fn new(texture: &Texture) -> Self {
        let mut levels: Vec<Level> = Vec::new();
        let (mut width, mut height) = (texture.width, texture.height);
        while width > 1 || height > 1 {
            let (w, h) = (width.div_ceil(2), height.div_ceil(2));
            let mut lo = vec![V3::splat(f32::MAX); w * h];
            let mut hi = vec![V3::splat(f32::MIN); w * h];
            for y in 0..height {
                for x in 0..width {
                    let to = (y / 2) * w + x / 2;
                    let (below_lo, below_hi) = match levels.last() {
                        None => (V3::from(texture.texels[y * width + x]), V3::from(texture.texels[y * width + x])),
                        Some((_, _, l, h)) => (l[y * width + x], h[y * width + x]),
                    };
                    lo[to] = lo[to].min(below_lo);
                    hi[to] = hi[to].max(below_hi);
                }
            }
            levels.push((w, h, lo, hi));
            (width, height) = (w, h);
        }
        MinMaxPyramid { levels }
    }
}

impl Texture {
    /// The per-channel range of the texels in `columns` (inclusive, wrapping as u does) and
    /// `rows` (inclusive, clamped): a bound read from the min/max pyramid.
    pub(crate) fn range(&self, columns: (i32, i32), rows: (i32, i32)) -> (V3<f32>, V3<f32>) {
        let pyramid = self.pyramid.get_or_init(|| MinMaxPyramid::new(self));
        let (w, h) = (self.width as i64, self.height as i64);
        let rows = ((rows.0 as i64).clamp(0, h - 1), (rows.1 as i64).clamp(0, h - 1));
        let (c0, c1) = (columns.0 as i64, columns.1 as i64);
        // The columns as one or two spans that do not wrap.
        let (a, b) = (wrap_column(c0, w), wrap_column(c1, w));
        let spans = if c1 - c0 + 1 >= w {
            [(0, w - 1), (1, 0)]
        } else if a <= b {
            [(a, b), (1, 0)]
        } else {
            [(a, w - 1), (0, b)]
        };
        let mut out = (V3::splat(f32::MAX), V3::splat(f32::MIN));
        for (a, b) in spans.into_iter().filter(|(a, b)| a <= b) {
            let extent = (b - a + 1).max(rows.1 - rows.0 + 1);
            // Cells about a quarter of the extent wide: at most six a side, and the bound less
            // than twice as wide as the box (cells as wide as the box widen it up to threefold,
            // which refined smooth gradients for nothing).
            let level =
                ((64 - (extent as u64 - 1).leading_zeros()) as usize).saturating_sub(2).min(pyramid.levels.len());
            // (Each row's cells as a slice: a box is a few cells, and per-cell indexing and
            // inclusive ranges were most of a lookup's cost.)
            let (a, b) = (a as usize >> level, b as usize >> level);
            let rows = (rows.0 as usize >> level)..(rows.1 as usize >> level) + 1;
            if level == 0 {
                for y in rows {
                    for &t in &self.texels[y * self.width..][a..b + 1] {
                        out = (out.0.min(V3::from(t)), out.1.max(V3::from(t)));
                    }
                }
            } else {
                let (width, _, lo, hi) = &pyramid.levels[level - 1];
                for y in rows {
                    let (lo, hi) = (&lo[y * width..][a..b + 1], &hi[y * width..][a..b + 1]);
                    for (lo, hi) in lo.iter().zip(hi) {
                        out = (out.0.min(*lo), out.1.max(*hi));
                    }
                }
            }
        }
        out
    }
}

/// Column `x` wrapped into [0, `w`), as u wraps. (The criterion reads at most a texel past
/// either edge: a division only beyond that, where it costs more than the rest of a lookup.)
#[inline(always)]
fn wrap_column(x: i64, w: i64) -> i64 {
    match x {
        x if (0..w).contains(&x) => x,
        x if (-w..0).contains(&x) => x + w,
        x => x.rem_euclid(w),
    }
}

fn check_not_empty(width: usize, height: usize) -> Result<()> {
    if width == 0 || height == 0 {
        return Err(Error::invalid("texture", format!("must not be empty (got {width}×{height})")));
    }
    Ok(())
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

#[cfg(test)]
mod tests {
    use super::*;

    fn ramp() -> Texture {
        // 4×2: column index in red, row index in green.
        let texels = (0..8).map(|i| [(i % 4) as f32, (i / 4) as f32, 1.0]).collect();
        Texture::new(4, 2, texels).unwrap()
    }

    #[test]
    fn texel_centres_are_exact() {
        let t = ramp();
        let c = t.sample(2.5f64 / 4.0, 0.5 / 2.0);
        assert_eq!((c.x, c.y, c.z), (2.0, 0.0, 1.0));
    }

    #[test]
    fn u_wraps_across_the_seam() {
        let t = ramp();
        // u = 0 lies halfway between the last column (3) and the first (0).
        let c = t.sample(0.0f64, 0.25);
        assert!((c.x - 1.5).abs() < 1e-12);
        let c1 = t.sample(1.0f64, 0.25);
        assert!((c1.x - c.x).abs() < 1e-12);
    }

    #[test]
    fn v_clamps_at_the_poles() {
        let t = ramp();
        assert_eq!(t.sample(0.375f64, 0.0).y, 0.0);
        assert_eq!(t.sample(0.375f64, 1.0).y, 1.0);
    }

    fn write_png(path: &Path, width: u32, height: u32, bytes: &[u8], colour: image::ExtendedColorType) {
        image::save_buffer(path, bytes, width, height, colour).unwrap();
    }

    #[test]
    fn png_is_srgb_decoded_and_exr_is_linear() {
        let dir = tempfile::tempdir().unwrap();
        let png8 = dir.path().join("a.png");
        write_png(&png8, 1, 1, &[128, 0, 255], image::ExtendedColorType::Rgb8);
        let t = Texture::load(&png8).unwrap();
        assert!((t.texels[0][0] - 0.2158).abs() < 1e-4 && t.texels[0][2] == 1.0);
        let png16 = dir.path().join("b.png");
        let code: u16 = 32896; // 128·257: the 8-bit 128 in 16 bits
        let bytes: Vec<u8> = [code, 0, 65535].iter().flat_map(|v| v.to_ne_bytes()).collect();
        write_png(&png16, 1, 1, &bytes, image::ExtendedColorType::Rgb16);
        let t16 = Texture::load(&png16).unwrap();
        assert!((t16.texels[0][0] - t.texels[0][0]).abs() < 1e-6);
        let exr = dir.path().join("c.exr");
        exr::prelude::write_rgb_file(&exr, 2, 1, |x, _| (3.5f32 * (x + 1) as f32, 0.25f32, 0.0f32)).unwrap();
        let te = Texture::load(&exr).unwrap();
        assert_eq!(te.texels, vec![[3.5, 0.25, 0.0], [7.0, 0.25, 0.0]]);
    }

    #[test]
    fn files_over_the_texel_bound_are_averaged_down_by_powers_of_two() {
        assert_eq!(reduced_size(8192, 4096), None);
        assert_eq!(reduced_size(8193, 4096), Some((4097, 2048)));
        assert_eq!(reduced_size(16384, 16384), Some((4096, 4096)));
        assert_eq!(reduced_size(1, 16384), None);
        let dir = tempfile::tempdir().unwrap();
        // Left half black, right half white: the average survives the reduction.
        let (w, h) = (8200u32, 4100u32);
        let pixels: Vec<u8> = (0..h).flat_map(|_| (0..w).map(|x| if x < w / 2 { 0 } else { 255 })).collect();
        let path = dir.path().join("big.png");
        write_png(&path, w, h, &pixels, image::ExtendedColorType::L8);
        let t = Texture::load(&path).unwrap();
        assert_eq!((t.width, t.height), (4100, 2050));
        let mean = t.texels.iter().map(|c| f64::from(c[0])).sum::<f64>() / t.texels.len() as f64;
        assert!((mean - 0.5).abs() < 0.01, "{mean}");
    }

    #[test]
    fn grey_and_colour_exr_files_read_through_the_exr_crate() {
        use exr::prelude::{Image, SpecificChannels, WritableImage};
        let dir = tempfile::tempdir().unwrap();
        let grey = |x: usize, y: usize| 0.25 * x as f32 + 2.0 * y as f32;
        let y_only = dir.path().join("y.exr");
        let channels = SpecificChannels::build().with_channel("Y").with_pixel_fn(|p| (grey(p.x(), p.y()),));
        Image::from_channels((4, 2), channels).write().to_file(&y_only).unwrap();
        let y_alpha = dir.path().join("ya.exr");
        let channels = SpecificChannels::build()
            .with_channel("Y")
            .with_channel("A")
            .with_pixel_fn(|p| (grey(p.x(), p.y()), 0.5f32));
        Image::from_channels((4, 2), channels).write().to_file(&y_alpha).unwrap();
        for path in [&y_only, &y_alpha] {
            let t = Texture::load(path).unwrap();
            assert_eq!((t.width, t.height), (4, 2));
            for (i, texel) in t.texels.iter().enumerate() {
                assert_eq!(*texel, [grey(i % 4, i / 4); 3], "{path:?} texel {i}");
            }
        }
        let rgb = dir.path().join("rgb.exr");
        exr::prelude::write_rgb_file(&rgb, 2, 1, |x, _| (x as f32, 0.5f32, 0.25f32)).unwrap();
        assert_eq!(Texture::load(&rgb).unwrap().texels, vec![[0.0, 0.5, 0.25], [1.0, 0.5, 0.25]]);
    }

    #[test]
    fn an_exr_texture_is_its_data_window_whatever_display_window_it_declares() {
        use exr::prelude::{Image, IntegerBounds, SpecificChannels, Vec2, WritableImage};
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("small.exr");
        let channels = SpecificChannels::rgb(|p: Vec2<usize>| (p.x() as f32, p.y() as f32, 0.5f32));
        let mut image = Image::from_channels((3, 2), channels);
        // As a fuzzed 1 KB file had it: a huge display window around 3×2 pixels.
        image.attributes.display_window = IntegerBounds::new((0, 0), (1793, 8186));
        image.write().to_file(&path).unwrap();
        let t = Texture::load(&path).unwrap();
        assert_eq!((t.width, t.height), (3, 2));
        assert_eq!(t.texels[5], [2.0, 1.0, 0.5]);
        let none = dir.path().join("none.exr");
        let channels = SpecificChannels::build().with_channel("Z").with_pixel_fn(|_| (1.0f32,));
        Image::from_channels((2, 2), channels).write().to_file(&none).unwrap();
        let e = Texture::load(&none).unwrap_err().to_string();
        assert!(
            e.ends_with(
                "none.exr: not a readable texture: an OpenEXR texture needs R, G and B channels, or a Y (grey) one"
            ),
            "{e}"
        );
    }

    #[test]
    fn corrupt_truncated_and_oversized_files_name_the_file() {
        let dir = tempfile::tempdir().unwrap();
        let good = dir.path().join("good.png");
        write_png(&good, 8, 8, &[200; 8 * 8 * 3], image::ExtendedColorType::Rgb8);
        let bytes = std::fs::read(&good).unwrap();
        let truncated = dir.path().join("truncated.png");
        std::fs::write(&truncated, &bytes[..bytes.len() / 2]).unwrap();
        let corrupt = dir.path().join("corrupt.png");
        let mut garbled = bytes.clone();
        garbled[20..40].fill(0xAB);
        std::fs::write(&corrupt, &garbled).unwrap();
        let wide_png = dir.path().join("wide.png");
        write_png(
            &wide_png,
            MAX_TEXTURE_SIDE + 1,
            1,
            &vec![0; (MAX_TEXTURE_SIDE as usize + 1) * 3],
            image::ExtendedColorType::Rgb8,
        );
        let tall_exr = dir.path().join("tall.exr");
        exr::prelude::write_rgb_file(&tall_exr, 1, MAX_TEXTURE_SIDE as usize + 1, |_, _| (0.0f32, 0.0f32, 0.0f32))
            .unwrap();
        let text = dir.path().join("notes.jpg");
        std::fs::write(&text, b"hello").unwrap();
        for path in [&truncated, &corrupt, &wide_png, &tall_exr, &text, &dir.path().join("missing.png")] {
            let err = Texture::load(path).unwrap_err();
            assert!(matches!(err, Error::File { .. }), "{err}");
            assert!(err.to_string().starts_with(&path.display().to_string()), "{err}");
        }
        for path in [&wide_png, &tall_exr] {
            let e = Texture::load(path).unwrap_err().to_string();
            assert!(
                e.ends_with(
                    "not a readable texture: too large: at most 16384 pixels a side and 1024 MiB decoded are read"
                ),
                "{e}"
            );
        }
        let e = Texture::load(&corrupt).unwrap_err().to_string();
        assert!(
            e.contains("not a readable texture: the file is damaged or not a PNG image (the decoder says: "),
            "{e}"
        );
    }

    /// A file of `parts` small RGB parts, each header's data window then patched to declare
    /// `side`² pixels, as a hostile file of many ZIP parts of zeros declares them.
    pub(crate) fn many_parts_declaring(path: &Path, parts: usize, side: i32) {
        use exr::prelude::{AnyChannels, Encoding, Layer, LayerAttributes, WritableImage};
        let layer = |i: usize| {
            let channels = AnyChannels::sort(
                ["B", "G", "R"]
                    .map(|c| exr::prelude::AnyChannel::new(c, exr::prelude::FlatSamples::F32(vec![0.0; 4])))
                    .into_iter()
                    .collect(),
            );
            Layer::new((2, 2), LayerAttributes::named(format!("part{i}").as_str()), Encoding::SMALL_LOSSLESS, channels)
        };
        let layers: exr::prelude::Layers<_> = (0..parts).map(layer).collect();
        exr::prelude::Image::from_layers(
            exr::prelude::ImageAttributes::new(exr::prelude::IntegerBounds::from_dimensions((2, 2))),
            layers,
        )
        .write()
        .to_file(path)
        .unwrap();
        let mut bytes = std::fs::read(path).unwrap();
        let key = b"dataWindow\0box2i\0\x10\0\0\0";
        let mut at = 0;
        while let Some(found) = bytes[at..].windows(key.len()).position(|w| w == key) {
            let start = at + found + key.len();
            bytes[start + 8..start + 16]
                .copy_from_slice(&[(side - 1).to_le_bytes(), (side - 1).to_le_bytes()].concat());
            at = start;
        }
        std::fs::write(path, bytes).unwrap();
    }

    #[test]
    fn the_parts_of_an_exr_are_bounded_together() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("parts.exr");
        // Each part 8192² RGB floats, 768 MiB, under the bound; six of them 4.5 GiB.
        many_parts_declaring(&path, 6, 8192);
        let header = exr::meta::MetaData::read_from_file(&path, false).unwrap();
        assert_eq!(header.headers.len(), 6);
        assert_eq!(header.headers[5].layer_size.width(), 8192, "the patch declares the size");
        let e = Texture::load(&path).unwrap_err().to_string();
        assert!(e.ends_with("parts.exr: not a readable texture: too large: at most 16384 pixels a side and 1024 MiB decoded are read"), "{e}");
    }

    #[test]
    fn each_loader_names_its_file_and_the_system_s_words_are_ours() {
        let dir = tempfile::tempdir().unwrap();
        let truncated = dir.path().join("cut.exr");
        exr::prelude::write_rgb_file(&truncated, 64, 64, |x, y| (x as f32, y as f32, 0.5f32)).unwrap();
        let bytes = std::fs::read(&truncated).unwrap();
        std::fs::write(&truncated, &bytes[..bytes.len() - 100]).unwrap();
        let e = Texture::load_as(&truncated, "matcap").unwrap_err().to_string();
        assert!(!e.contains("failed to fill whole buffer") && !e.contains("os error"), "{e}");
        let hdr = dir.path().join("bad.hdr");
        std::fs::write(&hdr, b"#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n-Y 2 +X 2\n\x02").unwrap();
        let e = Texture::load_as(&hdr, "environment image").unwrap_err().to_string();
        assert!(e.contains("bad.hdr: not a readable environment image: "), "{e}");
        assert!(!e.contains("a HDR") && !e.contains("failed to fill whole buffer"), "{e}");
        let jpg = dir.path().join("bad.jpg");
        std::fs::write(&jpg, [0xFF, 0xD8, 0xFF, 0xE0, 0, 16, b'J', b'F']).unwrap();
        let e = Texture::load_as(&jpg, "matcap").unwrap_err().to_string();
        assert!(e.contains("bad.jpg: not a readable matcap: ") && !e.contains("a JPG"), "{e}");
        let folder = Texture::load_as(dir.path(), "environment image").unwrap_err().to_string();
        assert!(folder.ends_with("cannot open the environment image: it is a folder"), "{folder}");
    }

    #[cfg(unix)]
    #[test]
    fn a_texture_that_is_a_fifo_is_refused_without_blocking() {
        let dir = tempfile::tempdir().unwrap();
        let fifo = dir.path().join("sky.exr");
        crate::files::make_fifo(&fifo);
        for what in ["texture", "environment image", "matcap"] {
            let e = Texture::load_as(&fifo, what).unwrap_err().to_string();
            assert!(e.ends_with(&format!("cannot open the {what}: it is a pipe (FIFO)")), "{e}");
        }
    }

    #[test]
    fn pixels_decode_and_drop_alpha() {
        let rgba = [128.0 / 255.0, 0.0, 1.0, 0.25, 1.0, 0.5, 0.0, 1.0];
        let t = Texture::from_pixels(2, 1, 4, &rgba, Encoding::Srgb).unwrap();
        assert!((t.texels[0][0] - 0.2158).abs() < 1e-4 && t.texels[0][2] == 1.0 && t.texels[1][0] == 1.0);
        let linear = Texture::from_pixels(1, 2, 3, &[3.5, -0.01, 0.25, 0.0, 1.0, 2.0], Encoding::Linear).unwrap();
        assert_eq!(linear.texels, vec![[3.5, 0.0, 0.25], [0.0, 1.0, 2.0]]);
        let bright = Texture::from_pixels(1, 1, 3, &[1e24, f32::MAX, 5e3], Encoding::Linear).unwrap();
        assert_eq!(bright.texels, vec![[MAX_TEXEL, MAX_TEXEL, 5e3]], "bounded as colours are");
    }

    #[test]
    fn rows_decode_where_they_lie() {
        // Bottom-up rows, as Blender's pixels arrive, give the texture of the top-down copy.
        let (w, h) = (5usize, 3usize);
        let data: Vec<f32> = (0..w * h * 4).map(|i| (i % 7) as f32 / 6.0).collect();
        let flipped: Vec<f32> = data.chunks_exact(w * 4).rev().flatten().copied().collect();
        let top_down = Texture::from_pixels(w, h, 4, &data, Encoding::Srgb).unwrap();
        let rows = Texture::from_rows(w, h, 4, |y| &flipped[(h - 1 - y) * w * 4..][..w * 4], Encoding::Srgb).unwrap();
        assert_eq!(rows, top_down);
        let short = [0.0f32; 12];
        let err = Texture::from_rows(4, 2, 3, |y| if y == 1 { &short[..6] } else { &short }, Encoding::Linear);
        assert!(err.is_err_and(|e| e.to_string() == "texture: row 1 holds 6 values, not 12"));
        let mut nan = vec![0.5f32; 4 * 3 * 3];
        nan[(4 + 2) * 3 + 1] = f32::NAN;
        let err = Texture::from_pixels(4, 3, 3, &nan, Encoding::Linear).unwrap_err();
        assert_eq!(err.to_string(), "texture: pixel 6 is NaN or infinite");
    }

    #[test]
    fn bad_pixel_data_names_the_texture() {
        let cases: [(usize, usize, usize, Vec<f32>); 5] = [
            (2, 2, 4, vec![0.0; 15]),
            (1, 1, 2, vec![0.0; 2]),
            (0, 3, 3, vec![]),
            (1, 1, 4, vec![f32::NAN, 0.0, 0.0, 1.0]),
            (MAX_TEXTURE_SIDE as usize + 1, 1, 3, vec![0.0; (MAX_TEXTURE_SIDE as usize + 1) * 3]),
        ];
        for (w, h, c, data) in cases {
            let err = Texture::from_pixels(w, h, c, &data, Encoding::Linear).unwrap_err();
            assert!(err.to_string().starts_with("texture: "), "{err}");
        }
        // NaN alpha does not matter: alpha is ignored.
        assert!(Texture::from_pixels(1, 1, 4, &[0.0, 0.0, 0.0, f32::NAN], Encoding::Linear).is_ok());
    }

    #[test]
    fn the_pyramid_range_holds_every_texel_of_the_box() {
        let (w, h) = (37usize, 11usize);
        let texels: Vec<[f32; 3]> =
            (0..w * h).map(|i| [((i * 7919) % 101) as f32, (i % w) as f32, (i / w) as f32]).collect();
        let texture = Texture::new(w, h, texels.clone()).unwrap();
        let boxes = [
            (0, 0, 0, 0),
            (3, 9, 2, 5),
            (30, 40, 0, 10),
            (-5, 2, 4, 4),
            (0, 36, 0, 10),
            (12, 80, 1, 2),
            (5, 5, -3, 20),
        ];
        for (x0, x1, y0, y1) in boxes {
            let (lo, hi) = texture.range((x0, x1), (y0, y1));
            for y in y0.max(0)..=y1.min(h as i32 - 1) {
                for x in x0..=x1.min(x0 + w as i32 - 1) {
                    let t = texels[y as usize * w + x.rem_euclid(w as i32) as usize];
                    let inside = (0..3).all(|k| [lo.x, lo.y, lo.z][k] <= t[k] && t[k] <= [hi.x, hi.y, hi.z][k]);
                    assert!(inside, "box {x0}..{x1} × {y0}..{y1}: texel ({x}, {y}) {t:?} outside {lo:?}..{hi:?}");
                }
            }
        }
        // Tight: in a ramp along x (the second channel is the column), the bound over a box
        // that does not wrap is less than twice the box's width.
        for (x0, x1) in [(3, 9), (0, 36), (17, 21), (2, 30)] {
            let (lo, hi) = texture.range((x0, x1), (0, 10));
            assert!(hi.y - lo.y < 2.0 * (x1 - x0 + 1) as f32, "{x0}..{x1}: {}..{}", lo.y, hi.y);
        }
        // One texel is read exactly, at level 0.
        let (lo, hi) = texture.range((4, 4), (3, 3));
        assert_eq!([lo.x, lo.y, lo.z], texels[3 * w + 4]);
        assert_eq!([hi.x, hi.y, hi.z], texels[3 * w + 4]);
    }

    #[test]
    fn bad_texel_data_is_rejected() {
        assert!(Texture::new(0, 4, vec![]).is_err());
        assert!(Texture::new(2, 2, vec![[0.0; 3]; 3]).is_err());
        assert!(Texture::new(1, 1, vec![[f32::NAN, 0.0, 0.0]]).is_err());
        assert!(Texture::new(1, 1, vec![[0.0, 1e24, 0.0]]).is_err());
    }

    #[test]
    fn a_file_is_decoded_once_until_it_changes() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("t.png");
        image::save_buffer(&path, &[128; 4 * 2 * 3], 4, 2, image::ExtendedColorType::Rgb8).unwrap();
        let first = Texture::cached(&path).unwrap();
        assert!(Arc::ptr_eq(&first, &Texture::cached(&path).unwrap()), "the same decoded texture");
        // A new file (other content, other size): decoded anew.
        image::save_buffer(&path, &[255; 8 * 2 * 3], 8, 2, image::ExtendedColorType::Rgb8).unwrap();
        let second = Texture::cached(&path).unwrap();
        assert!(!Arc::ptr_eq(&first, &second) && second.width == 8 && second.texels[0][0] == 1.0);
        // Replaced by a copy with the same size and modification time (as `cp -p` makes).
        let copy = dir.path().join("copy.png");
        image::save_buffer(&copy, &[0; 8 * 2 * 3], 8, 2, image::ExtendedColorType::Rgb8).unwrap();
        let when = std::fs::metadata(&path).unwrap().modified().unwrap();
        std::fs::File::options().write(true).open(&copy).unwrap().set_modified(when).unwrap();
        std::fs::rename(&copy, &path).unwrap();
        assert_eq!(Texture::cached(&path).unwrap().texels[0][0], 0.0, "the replacement, not the cached texture");
        std::fs::remove_file(&path).unwrap();
        assert!(matches!(Texture::cached(&path), Err(Error::File { .. })), "a missing file is an error, cached or not");
    }
}
