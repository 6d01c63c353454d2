//! A matcap's rows or an image written as a format (PNG 8/16-bit sRGB, linear EXR, Blender's
//! two-pass EXR), a band at a time, through the atomic write.

use std::borrow::Cow;
use std::ops::Range;
use std::path::Path;

use super::exr_writer::{self, Channel};
use super::png_writer;
use super::{matcap_band_rows, write_atomic, Failure, Format, ImageRef, MatcapRows, Passes, Shape};
use crate::error::{Error, Result};

/// Write `passes` to `path` as `format`, atomically; an existing file is replaced only when
/// `overwrite` is set. PNG and single-layer EXR hold the combined image.
pub fn save(passes: Passes<'_>, path: &Path, format: Format, overwrite: bool) -> Result<()> {
    let n = passes.size * passes.size * 3;
    for (name, buf) in [("diffuse", passes.diffuse), ("specular", passes.specular), ("combined", passes.combined)] {
        if buf.len() != n {
            return Err(Error::invalid(
                name,
                format!("a {s}×{s} matcap needs {n} floats (got {})", buf.len(), s = passes.size),
            ));
        }
    }
    write_matcap(&passes, path, format, overwrite, matcap_band_rows(passes.size))
}

/// Write a matcap's rows as `format`, `band_rows` rows at a time.
pub(crate) fn write_matcap(
    rows: &impl MatcapRows,
    path: &Path,
    format: Format,
    overwrite: bool,
    band_rows: usize,
) -> Result<()> {
    let shape = Shape::square_rgb(rows.size());
    if format != Format::BlenderExr {
        return write_image(shape, path, format, overwrite, false, band_rows, |r| Ok(rows.combined(r)?));
    }
    let channels = ["diffuse", "specular"]
        .into_iter()
        .enumerate()
        .flat_map(|(image, pass)| Channel::rgb(image, shape.channels, move |rgb| format!("{pass}.{rgb}"), true))
        .collect();
    write_atomic(path, overwrite, |out| {
        exr_writer::write(out, shape, channels, band_rows, |r| Ok(rows.passes(r)?.into()))
    })
}

/// Write a linear image as PNG (sRGB-encoded colour, linear alpha) or single-layer float EXR;
/// a `preview` PNG carries the preview marker (`is_preview`).
pub fn save_image(image: ImageRef<'_>, path: &Path, format: Format, overwrite: bool, preview: bool) -> Result<()> {
    let ImageRef { width, height, channels, data } = image;
    if channels != 3 && channels != 4 {
        return Err(Error::invalid("image", format!("must have 3 (RGB) or 4 (RGBA) channels (got {channels})")));
    }
    if width == 0 || height == 0 {
        return Err(Error::invalid("image", format!("is empty ({width}×{height}): an image needs a pixel at least")));
    }
    if data.len() != width * height * channels {
        return Err(Error::invalid(
            "image",
            format!(
                "a {width}×{height}×{channels} image needs {} floats (got {})",
                width * height * channels,
                data.len()
            ),
        ));
    }
    if format == Format::BlenderExr {
        return Err(Error::invalid("format", "exr2 (two-pass) needs a matcap's diffuse and specular passes"));
    }
    // (PNG would clamp them to a colour, EXR keep them: either hides a fault upstream.)
    if let Some(at) = data.iter().position(|v| !v.is_finite()) {
        let pixel = at / channels;
        return Err(Error::invalid(
            "image",
            format!("holds NaN or infinite values (the first at row {}, column {})", pixel / width, pixel % width),
        ));
    }
    let shape = image.shape();
    write_image(shape, path, format, overwrite, preview, shape.band_rows(), |rows| {
        Ok(Cow::Borrowed(&data[shape.floats_of(rows)]))
    })
}

/// Write one image as PNG or single-layer EXR, `band_rows` rows at a time from `band(rows)`.
pub(super) fn write_image<'a>(
    shape: Shape,
    path: &Path,
    format: Format,
    overwrite: bool,
    preview: bool,
    band_rows: usize,
    mut band: impl FnMut(Range<usize>) -> std::result::Result<Cow<'a, [f32]>, Failure>,
) -> Result<()> {
    write_atomic(path, overwrite, |out| match format {
        Format::Png8 => png_writer::write(out, shape, png::BitDepth::Eight, preview, band_rows, band),
        Format::Png16 => png_writer::write(out, shape, png::BitDepth::Sixteen, preview, band_rows, band),
        Format::Exr => {
            let channels = Channel::rgb(0, shape.channels, str::to_owned, false).collect();
            exr_writer::write(out, shape, channels, band_rows, |rows| Ok(vec![band(rows)?]))
        }
        Format::BlenderExr => unreachable!("a two-pass file holds two images: write_matcap writes it"),
    })
}
