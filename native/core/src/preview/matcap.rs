//! The matcap a preview looks up (docs/preview.md#what-it-draws): a diffuse image and, for Blender's two-pass
//! files and bakes, a specular one; read from a bake or a file as Blender reads it.

use std::path::Path;
use std::sync::Arc;

use exr::prelude::{FlatSamples, ReadChannels, ReadLayers};

use crate::bake::Matcap;
use crate::error::{Error, Result};
use crate::file_cache::FileCache;
use crate::lanes::{floor_i32, LANES};
use crate::texture::{exr_header, exr_sample, read_checked_exr, Texture, MAX_TEXEL};

/// Matcaps decoded from files (`MatcapImage::cached`).
static MATCAPS: FileCache<MatcapImage> = FileCache::new();

/// One pass: linear RGB texels, rows from the file's top.
#[derive(Clone, Debug, PartialEq)]
pub struct Pass {
    pub width: usize,
    pub height: usize,
    pub texels: Vec<[f32; 3]>,
}

/// A matcap as Workbench samples it: `diffuse ⊙ base colour + specular`.
#[derive(Clone, Debug, PartialEq)]
pub struct MatcapImage {
    pub diffuse: Pass,
    /// None for a single-pass file (PNG, JPEG, a plain EXR): no highlight is added.
    pub specular: Option<Pass>,
}

impl Pass {
    /// Workbench's lookup for a chunk of texture coordinates (v = 0 is the file's bottom row):
    /// bilinear between texel centres at (i + ½)/W, clamped to the edge, one level. RGB per
    /// lane: the arithmetic runs as vector code, the texels are read a lane at a time.
    #[inline(always)]
    pub(crate) fn sample_lanes(&self, u: &[f32; LANES], v: &[f32; LANES]) -> [[f32; LANES]; 3] {
        let (w, h) = (self.width as f32, self.height as f32);
        let (mut at, mut tx, mut ty) = ([[0i32; 4]; LANES], [0.0f32; LANES], [0.0f32; LANES]);
        for i in 0..LANES {
            // (Clamped by `max` and `min`, which take a NaN to 0 where `clamp` keeps it, so that
            // the index stays inside.)
            let fx = (u[i] * w - 0.5).max(0.0).min((self.width - 1) as f32);
            // Rows are stored from the top: v = 1 is row 0's top edge.
            let fy = ((1.0 - v[i]) * h - 0.5).max(0.0).min((self.height - 1) as f32);
            // (⌊⌋ by the vector code's rounding, where `as i32` would be converted one lane at
            // a time; it holds below 2²², and a pass read from a file or baked is at most
            // `MAX_TEXTURE_SIDE`, 16384, a side.)
            let (x0, y0) = (floor_i32(fx), floor_i32(fy));
            (tx[i], ty[i]) = (fx - x0 as f32, fy - y0 as f32);
            let (x1, y1) = ((x0 + 1).min(self.width as i32 - 1), (y0 + 1).min(self.height as i32 - 1));
            let row = |y: i32| y * self.width as i32;
            at[i] = [row(y0) + x0, row(y0) + x1, row(y1) + x0, row(y1) + x1];
        }
        let mut taps = [[[0.0f32; LANES]; 3]; 4];
        for i in 0..LANES {
            for (tap, at) in taps.iter_mut().zip(at[i]) {
                let texel = self.texels[at as usize];
                (tap[0][i], tap[1][i], tap[2][i]) = (texel[0], texel[1], texel[2]);
            }
        }
        let [a, b, c, d] = &taps;
        std::array::from_fn(|k| {
            std::array::from_fn(|i| {
                let top = a[k][i] + (b[k][i] - a[k][i]) * tx[i];
                let bottom = c[k][i] + (d[k][i] - c[k][i]) * tx[i];
                top + (bottom - top) * ty[i]
            })
        })
    }

    fn of_rgb(width: usize, height: usize, rgb: &[f32]) -> Pass {
        Pass { width, height, texels: rgb.chunks_exact(3).map(|c| [c[0], c[1], c[2]]).collect() }
    }
}

impl MatcapImage {
    /// A bake's passes, as Blender would read its two-pass file.
    pub fn of_bake(matcap: &Matcap) -> MatcapImage {
        MatcapImage::of_passes(matcap.size, &matcap.diffuse, &matcap.specular)
    }

    /// Square passes of `size`² linear RGB values, rows from the top.
    pub fn of_passes(size: usize, diffuse: &[f32], specular: &[f32]) -> MatcapImage {
        MatcapImage { diffuse: Pass::of_rgb(size, size, diffuse), specular: Some(Pass::of_rgb(size, size, specular)) }
    }

    /// Read a matcap file as Blender does: an EXR with `diffuse` and `specular` passes (any
    /// layer prefix) is a two-pass matcap; any other image (PNG and JPEG as sRGB, EXR and HDR
    /// linear) is the diffuse alone.
    pub fn load(path: &Path) -> Result<MatcapImage> {
        if let Some(two_pass) = read_two_pass_exr(path)? {
            return Ok(two_pass);
        }
        let t = Texture::load_as(path, "matcap")?;
        Ok(MatcapImage { diffuse: Pass { width: t.width, height: t.height, texels: t.texels }, specular: None })
    }

    /// The matcap file at `path` (as `load`), from the cache while it is unchanged.
    pub fn cached(path: &Path) -> Result<Arc<MatcapImage>> {
        let texels = |m: &MatcapImage| m.diffuse.texels.len() + m.specular.as_ref().map_or(0, |s| s.texels.len());
        MATCAPS.load(path, "cannot open the matcap", MatcapImage::load, |m| texels(m) * size_of::<[f32; 3]>())
    }
}

/// The `diffuse` and `specular` passes of an OpenEXR file, or None when it is not an EXR or
/// has no diffuse pass (then it is read as a plain image). Sizes are checked from the header
/// before any pixel is read.
fn read_two_pass_exr(path: &Path) -> Result<Option<MatcapImage>> {
    let Some(meta) = exr_header(path, "matcap")? else { return Ok(None) };
    let pass_of = |name: &exr::prelude::Text| {
        let name = name.to_string();
        let mut parts = name.rsplit('.');
        let (channel, pass) = (parts.next().unwrap_or_default().to_owned(), parts.next().map(str::to_owned));
        (pass, channel)
    };
    let has_diffuse =
        meta.headers.iter().any(|h| h.channels.list.iter().any(|c| pass_of(&c.name).0.as_deref() == Some("diffuse")));
    if !has_diffuse {
        return Ok(None);
    }
    let image = read_checked_exr(path, "matcap", |file| {
        exr::prelude::read()
            .no_deep_data()
            .largest_resolution_level()
            .all_channels()
            .all_layers()
            .all_attributes()
            .from_buffered(file)
    })?;
    let mut passes: [Option<Pass>; 2] = [None, None];
    for layer in &image.layer_data {
        let (width, height) = (layer.size.width(), layer.size.height());
        for (slot, wanted) in passes.iter_mut().zip(["diffuse", "specular"]) {
            let channel = |c: &str| {
                layer.channel_data.list.iter().find(|ch| pass_of(&ch.name) == (Some(wanted.to_owned()), c.to_owned()))
            };
            let (Some(r), Some(g), Some(b)) = (channel("R"), channel("G"), channel("B")) else { continue };
            let [r, g, b]: [&FlatSamples; 3] = [&r.sample_data, &g.sample_data, &b.sample_data];
            if [r, g, b].iter().any(|c| c.len() != width * height) {
                return Err(Error::file(path, format!("the {wanted} pass is truncated")));
            }
            let mut texels = Vec::with_capacity(width * height);
            for i in 0..width * height {
                let texel = [exr_sample(r, i), exr_sample(g, i), exr_sample(b, i)];
                if !texel.iter().all(|v| v.is_finite()) {
                    return Err(Error::file(path, format!("the {wanted} pass holds NaN or infinite values")));
                }
                // As Blender's half-float upload: negative light clamped, the brightest kept.
                texels.push(texel.map(|v| v.clamp(0.0, MAX_TEXEL)));
            }
            slot.get_or_insert(Pass { width, height, texels });
        }
    }
    let [diffuse, specular] = passes;
    let Some(diffuse) = diffuse else {
        return Err(Error::file(path, "the diffuse pass lacks one of its R, G and B channels"));
    };
    Ok(Some(MatcapImage { diffuse, specular }))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sampling_is_bilinear_clamped_with_v_up() {
        // 2×2: top row red, green; bottom row blue, white.
        let pass = Pass {
            width: 2,
            height: 2,
            texels: vec![[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0], [1.0, 1.0, 1.0]],
        };
        let cases = [
            ((0.25, 0.75), [1.0, 0.0, 0.0], "the top-left texel's centre"),
            ((0.75, 0.25), [1.0, 1.0, 1.0], "the bottom-right one's"),
            ((0.0, 1.0), [1.0, 0.0, 0.0], "clamped past the corner"),
            ((-5.0, 9.0), [1.0, 0.0, 0.0], "clamped far past it"),
            ((0.5, 0.75), [0.5, 0.5, 0.0], "halfway along the top row"),
            ((0.5, 0.5), [0.5, 0.5, 0.5], "the middle"),
            ((f32::NAN, f32::NAN), [1.0, 0.0, 0.0], "NaN: the first texel, not outside the pass"),
            ((f32::INFINITY, f32::NEG_INFINITY), [1.0, 1.0, 1.0], "infinities: clamped"),
        ];
        // Every case in every lane, so that each lane is checked.
        for shift in 0..cases.len() {
            let case = |i: usize| cases[(i + shift) % cases.len()];
            let (u, v) = (std::array::from_fn(|i| case(i).0 .0), std::array::from_fn(|i| case(i).0 .1));
            let [r, g, b] = pass.sample_lanes(&u, &v);
            for (i, ((r, g), b)) in r.into_iter().zip(g).zip(b).enumerate() {
                assert_eq!([r, g, b], case(i).1, "{}, lane {i}", case(i).2);
            }
        }
    }

    #[test]
    fn a_two_pass_file_reads_back_as_written_and_a_png_as_its_diffuse() {
        let dir = tempfile::tempdir().unwrap();
        let recipe = crate::Recipe { size: 16, ..crate::Recipe::default() };
        let baked = crate::bake(&recipe).unwrap();
        let exr = dir.path().join("m.exr");
        crate::files::save(baked.passes(), &exr, crate::files::Format::BlenderExr, false).unwrap();
        let read = MatcapImage::load(&exr).unwrap();
        let expected = MatcapImage::of_bake(&baked);
        let specular = read.specular.as_ref().expect("a specular pass");
        for (pass, want) in [(&read.diffuse, &expected.diffuse), (specular, expected.specular.as_ref().unwrap())] {
            assert_eq!((pass.width, pass.height), (16, 16));
            for (a, b) in pass.texels.iter().flatten().zip(want.texels.iter().flatten()) {
                assert!((a - b).abs() <= 1e-3 * b.max(1.0), "half-float rounding only: {a} vs {b}");
            }
        }
        let png = dir.path().join("m.png");
        crate::files::save(baked.passes(), &png, crate::files::Format::Png8, false).unwrap();
        let read = MatcapImage::load(&png).unwrap();
        assert!(read.specular.is_none());
        assert_eq!((read.diffuse.width, read.diffuse.height), (16, 16));
        let plain_exr = dir.path().join("plain.exr");
        crate::files::save(baked.passes(), &plain_exr, crate::files::Format::Exr, false).unwrap();
        assert!(MatcapImage::load(&plain_exr).unwrap().specular.is_none(), "a single-layer EXR");
    }

    #[test]
    fn files_that_are_not_matcaps_are_refused_by_name() {
        let dir = tempfile::tempdir().unwrap();
        let text = dir.path().join("notes.png");
        std::fs::write(&text, "not an image").unwrap();
        let e = MatcapImage::load(&text).unwrap_err().to_string();
        assert!(e.starts_with(&text.display().to_string()), "{e}");
        let truncated = dir.path().join("cut.exr");
        let recipe = crate::Recipe { size: 16, ..crate::Recipe::default() };
        let full = dir.path().join("full.exr");
        crate::files::save(crate::bake(&recipe).unwrap().passes(), &full, crate::files::Format::BlenderExr, false)
            .unwrap();
        let bytes = std::fs::read(&full).unwrap();
        std::fs::write(&truncated, &bytes[..bytes.len() / 2]).unwrap();
        assert!(MatcapImage::load(&truncated).is_err());
        assert!(MatcapImage::load(&dir.path().join("missing.exr")).is_err());
    }

    #[test]
    fn a_matcap_file_is_decoded_once_until_it_changes() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("m.exr");
        let baked = crate::bake(&crate::Recipe { size: 8, ..crate::Recipe::default() }).unwrap();
        crate::files::save(baked.passes(), &path, crate::files::Format::BlenderExr, false).unwrap();
        let first = MatcapImage::cached(&path).unwrap();
        assert!(Arc::ptr_eq(&first, &MatcapImage::cached(&path).unwrap()));
        // Replaced by a PNG (read by its content, whatever its name).
        let png = dir.path().join("m.png");
        image::save_buffer(&png, &[7; 4 * 2 * 3], 4, 2, image::ExtendedColorType::Rgb8).unwrap();
        std::fs::rename(&png, &path).unwrap();
        let second = MatcapImage::cached(&path).unwrap();
        assert!(second.specular.is_none() && second.diffuse.width == 4, "the new file, a PNG now");
    }
}
