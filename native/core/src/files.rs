//! Matcap files (docs/conventions.md §5): PNG 8/16-bit sRGB, single-layer linear EXR, and the
//! Blender two-pass EXR. Every write is atomic and never replaces a file unless asked.

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::Path;
use std::str::FromStr;

use exr::prelude::{
    f16, AnyChannel, AnyChannels, Encoding, FlatSamples, Image, Layer, LayerAttributes, SpecificChannels, WritableImage,
};
use image::ImageEncoder;

use crate::bake::Matcap;
use crate::colour::{linear_to_srgb16, linear_to_srgb8};
use crate::error::{Error, Result};

/// The largest finite half float; brighter values are clamped to it in half-float files.
pub(crate) const HALF_MAX: f32 = 65504.0;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Format {
    /// 8-bit sRGB PNG of the combined image.
    Png8,
    /// 16-bit sRGB PNG of the combined image.
    Png16,
    /// Single-layer linear float EXR (R, G, B) of the combined image.
    Exr,
    /// Blender's two-pass matcap: one part, half-float `diffuse.R/G/B` and `specular.R/G/B`.
    BlenderExr,
}

impl FromStr for Format {
    type Err = Error;
    /// The names the batch command and the Python API use.
    fn from_str(s: &str) -> Result<Format> {
        match s {
            "png" => Ok(Format::Png8),
            "png16" => Ok(Format::Png16),
            "exr" => Ok(Format::Exr),
            "exr2" => Ok(Format::BlenderExr),
            other => Err(Error::invalid(
                "format",
                format!("unknown format {other:?} (expected \"png\", \"png16\", \"exr\" or \"exr2\")"),
            )),
        }
    }
}

/// A matcap's passes, borrowed: from a `Matcap` or from the Python module's arrays.
#[derive(Clone, Copy, Debug)]
pub struct Passes<'a> {
    pub size: usize,
    pub diffuse: &'a [f32],
    pub specular: &'a [f32],
    pub combined: &'a [f32],
}

impl Matcap {
    pub fn passes(&self) -> Passes<'_> {
        Passes { size: self.size, diffuse: &self.diffuse, specular: &self.specular, combined: &self.combined }
    }
}

/// A linear float image, borrowed: RGB or RGBA (straight alpha), rows from the top.
#[derive(Clone, Copy, Debug)]
pub struct ImageRef<'a> {
    pub width: usize,
    pub height: usize,
    pub channels: usize,
    pub data: &'a [f32],
}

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
    let size = passes.size;
    if format != Format::BlenderExr {
        let combined = ImageRef { width: size, height: size, channels: 3, data: passes.combined };
        return save_image(combined, path, format, overwrite);
    }
    write_atomic(path, overwrite, |out| {
        let channel = |name: &str, buf: &[f32], c: usize| {
            let half = buf.iter().skip(c).step_by(3).map(|v| f16::from_f32(v.clamp(0.0, HALF_MAX))).collect();
            AnyChannel::new(name, FlatSamples::F16(half))
        };
        let channels = AnyChannels::sort(
            ["R", "G", "B"]
                .iter()
                .enumerate()
                .flat_map(|(c, rgb)| {
                    [
                        channel(&format!("diffuse.{rgb}"), passes.diffuse, c),
                        channel(&format!("specular.{rgb}"), passes.specular, c),
                    ]
                })
                .collect(),
        );
        let layer = Layer::new((size, size), LayerAttributes::default(), Encoding::SMALL_LOSSLESS, channels);
        Image::from_layer(layer).write().to_buffered(out).map_err(Failure::from)
    })
}

/// Write a linear image as PNG (sRGB-encoded colour, linear alpha) or single-layer float EXR.
pub fn save_image(image: ImageRef<'_>, path: &Path, format: Format, overwrite: bool) -> Result<()> {
    let ImageRef { width, height, channels, data } = image;
    if channels != 3 && channels != 4 {
        return Err(Error::invalid("image", format!("must have 3 (RGB) or 4 (RGBA) channels (got {channels})")));
    }
    if width == 0 || height == 0 || data.len() != width * height * channels {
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
    let alpha = |i: usize| channels == 4 && i % 4 == 3;
    write_atomic(path, overwrite, |out| match format {
        Format::Png8 => {
            let bytes: Vec<u8> = data
                .iter()
                .enumerate()
                .map(|(i, v)| if alpha(i) { (v.clamp(0.0, 1.0) * 255.0 + 0.5) as u8 } else { linear_to_srgb8(*v) })
                .collect();
            let colour = if channels == 4 { image::ExtendedColorType::Rgba8 } else { image::ExtendedColorType::Rgb8 };
            write_png(out, width, height, &bytes, colour)
        }
        Format::Png16 => {
            let bytes: Vec<u8> = data
                .iter()
                .enumerate()
                .map(|(i, v)| if alpha(i) { (v.clamp(0.0, 1.0) * 65535.0 + 0.5) as u16 } else { linear_to_srgb16(*v) })
                .flat_map(u16::to_ne_bytes)
                .collect();
            let colour = if channels == 4 { image::ExtendedColorType::Rgba16 } else { image::ExtendedColorType::Rgb16 };
            write_png(out, width, height, &bytes, colour)
        }
        Format::Exr => {
            let at = |p: exr::math::Vec2<usize>, c: usize| data[(p.y() * width + p.x()) * channels + c];
            let result = if channels == 4 {
                let pixels =
                    SpecificChannels::rgba(|p: exr::math::Vec2<usize>| (at(p, 0), at(p, 1), at(p, 2), at(p, 3)));
                let layer = Layer::new((width, height), LayerAttributes::default(), Encoding::SMALL_LOSSLESS, pixels);
                Image::from_layer(layer).write().to_buffered(out)
            } else {
                let pixels = SpecificChannels::rgb(|p: exr::math::Vec2<usize>| (at(p, 0), at(p, 1), at(p, 2)));
                let layer = Layer::new((width, height), LayerAttributes::default(), Encoding::SMALL_LOSSLESS, pixels);
                Image::from_layer(layer).write().to_buffered(out)
            };
            result.map_err(Failure::from)
        }
        Format::BlenderExr => unreachable!("rejected above"),
    })
}

fn write_png(
    out: &mut BufWriter<File>,
    width: usize,
    height: usize,
    bytes: &[u8],
    colour: image::ExtendedColorType,
) -> std::result::Result<(), Failure> {
    let encoder = image::codecs::png::PngEncoder::new(out);
    encoder.write_image(bytes, width as u32, height as u32, colour).map_err(Failure::from)
}

/// Why writing a file's content failed: the system refused (a full disk), or the encoder did.
#[derive(Debug)]
pub enum Failure {
    Io(std::io::Error),
    Encode(String),
}

impl From<image::ImageError> for Failure {
    fn from(e: image::ImageError) -> Self {
        match e {
            image::ImageError::IoError(io) => Failure::Io(io),
            other => Failure::Encode(other.to_string()),
        }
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

/// Write through a temporary file in the target's folder, then rename it into place, so a
/// reader never sees half a file and a failure leaves the old file (or none) behind. Errors
/// name `path`, never the temporary file.
pub fn write_atomic(
    path: &Path,
    overwrite: bool,
    write: impl FnOnce(&mut BufWriter<File>) -> std::result::Result<(), Failure>,
) -> Result<()> {
    if path.is_dir() {
        let errno = crate::error::errno_of(std::io::ErrorKind::IsADirectory);
        return Err(Error::File { path: path.to_path_buf(), message: "is a folder, not a file".into(), errno });
    }
    if !overwrite && path.exists() {
        return Err(Error::Exists { path: path.to_path_buf() });
    }
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    let name = path.file_name().ok_or_else(|| Error::file(path, "not a file path"))?;
    let prefix = format!(".{}.", name.to_string_lossy());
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::recipe::Samples;
    use crate::{bake, Recipe};
    use exr::prelude::{read_all_flat_layers_from_file, FlatSamples};

    fn small() -> Matcap {
        bake(&Recipe { size: 16, samples: Samples::Fixed(1), ..Recipe::default() }).unwrap()
    }

    #[test]
    fn png8_is_srgb_encoded() {
        let dir = tempfile::tempdir().unwrap();
        let m = small();
        let path = dir.path().join("m.png");
        save(m.passes(), &path, Format::Png8, false).unwrap();
        let img = image::open(&path).unwrap().into_rgb8();
        assert_eq!(img.dimensions(), (16, 16));
        let i = (8 * 16 + 8) * 3;
        assert_eq!(img.get_pixel(8, 8).0[0], linear_to_srgb8(m.combined[i]));
    }

    #[test]
    fn png16_round_trips_16_bit_codes() {
        let dir = tempfile::tempdir().unwrap();
        let m = small();
        let path = dir.path().join("m.png");
        save(m.passes(), &path, Format::Png16, false).unwrap();
        let img = image::open(&path).unwrap();
        assert_eq!(img.color(), image::ColorType::Rgb16);
        let i = (3 * 16 + 5) * 3 + 1;
        assert_eq!(img.into_rgb16().get_pixel(5, 3).0[1], linear_to_srgb16(m.combined[i]));
    }

    #[test]
    fn exr_keeps_linear_hdr_values() {
        let dir = tempfile::tempdir().unwrap();
        let mut m = small();
        m.combined[0] = 158.25;
        let path = dir.path().join("m.exr");
        save(m.passes(), &path, Format::Exr, false).unwrap();
        let img = image::open(&path).unwrap().into_rgb32f();
        assert_eq!(img.get_pixel(0, 0).0[0], 158.25);
        assert_eq!(img.get_pixel(9, 4).0[2], m.combined[(4 * 16 + 9) * 3 + 2]);
    }

    #[test]
    fn blender_exr_has_exactly_the_two_pass_channels() {
        let dir = tempfile::tempdir().unwrap();
        let m = small();
        let path = dir.path().join("m.exr");
        save(m.passes(), &path, Format::BlenderExr, false).unwrap();
        let img = read_all_flat_layers_from_file(&path).unwrap();
        assert_eq!(img.layer_data.len(), 1, "one part");
        let layer = &img.layer_data[0];
        assert_eq!(layer.attributes.layer_name, None);
        let names: Vec<String> = layer.channel_data.list.iter().map(|c| c.name.to_string()).collect();
        assert_eq!(names, ["diffuse.B", "diffuse.G", "diffuse.R", "specular.B", "specular.G", "specular.R"]);
        let pixel = 7 * 16 + 3;
        for (ch, (buf, c)) in layer.channel_data.list.iter().zip([
            (&m.diffuse, 2),
            (&m.diffuse, 1),
            (&m.diffuse, 0),
            (&m.specular, 2),
            (&m.specular, 1),
            (&m.specular, 0),
        ]) {
            let FlatSamples::F16(samples) = &ch.sample_data else { panic!("{} is not half float", ch.name) };
            let want = buf[pixel * 3 + c];
            assert!((samples[pixel].to_f32() - want).abs() <= want * 1e-3 + 1e-4, "{}", ch.name);
        }
    }

    #[test]
    fn half_float_files_clamp_instead_of_overflowing() {
        let dir = tempfile::tempdir().unwrap();
        let mut m = small();
        m.specular[0] = 1e9;
        let path = dir.path().join("m.exr");
        save(m.passes(), &path, Format::BlenderExr, false).unwrap();
        let img = read_all_flat_layers_from_file(&path).unwrap();
        for ch in &img.layer_data[0].channel_data.list {
            let FlatSamples::F16(s) = &ch.sample_data else { panic!() };
            assert!(s.iter().all(|v| v.to_f32().is_finite()));
        }
    }

    #[test]
    fn never_overwrites_unasked_and_leaves_no_temporary_files() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("keep.png");
        std::fs::write(&path, b"precious").unwrap();
        let err = save(small().passes(), &path, Format::Png8, false).unwrap_err();
        assert!(matches!(err, Error::Exists { .. }), "{err}");
        assert_eq!(std::fs::read(&path).unwrap(), b"precious");
        save(small().passes(), &path, Format::Png8, true).unwrap();
        assert!(image::open(&path).is_ok());
        let names: Vec<_> = std::fs::read_dir(dir.path()).unwrap().map(|e| e.unwrap().file_name()).collect();
        assert_eq!(names, ["keep.png"]);
    }

    #[cfg(unix)]
    #[test]
    fn written_files_get_ordinary_permissions() {
        use std::os::unix::fs::PermissionsExt;
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("m.png");
        save(small().passes(), &path, Format::Png8, false).unwrap();
        let plain = dir.path().join("plain");
        std::fs::File::create(&plain).unwrap();
        let mode = |p: &Path| std::fs::metadata(p).unwrap().permissions().mode() & 0o777;
        assert_eq!(mode(&path), mode(&plain), "as std::fs::File::create makes them (0666 less the umask)");
    }

    #[test]
    fn a_failed_encode_leaves_nothing_behind() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("x.png");
        let err = write_atomic(&path, false, |_| Err(Failure::Encode("boom".into()))).unwrap_err();
        assert!(err.to_string().contains("boom"));
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 0);
    }

    #[test]
    fn system_refusals_carry_their_error_number_and_never_a_temporary_name() {
        let dir = tempfile::tempdir().unwrap();
        let missing = dir.path().join("no/such/m.png");
        let err = save(small().passes(), &missing, Format::Png8, false).unwrap_err();
        let Error::File { errno, ref message, .. } = err else { panic!("{err}") };
        assert_eq!(errno, Some(std::io::Error::from(std::io::ErrorKind::NotFound).raw_os_error().unwrap_or(2)));
        assert!(!message.contains(".part"), "{message}");
        let folder = dir.path().join("a folder");
        std::fs::create_dir(&folder).unwrap();
        for overwrite in [false, true] {
            let err = save(small().passes(), &folder, Format::Png8, overwrite).unwrap_err();
            assert!(err.to_string().ends_with("is a folder, not a file"), "{err}");
            assert!(matches!(err, Error::File { errno: Some(_), .. }), "{err:?}");
        }
        assert!(folder.is_dir());
    }

    #[test]
    fn missing_folder_and_bad_lengths_are_clear_errors() {
        let err = save(small().passes(), Path::new("/nonexistent/dir/m.png"), Format::Png8, false).unwrap_err();
        assert!(err.to_string().starts_with("/nonexistent/dir/m.png: "), "{err}");
        let m = small();
        let short = Passes { combined: &m.combined[..10], ..m.passes() };
        assert!(save(short, Path::new("x.png"), Format::Png8, false)
            .unwrap_err()
            .to_string()
            .starts_with("combined: "));
        assert!("tiff".parse::<Format>().unwrap_err().to_string().starts_with("format: unknown format"));
    }
}
