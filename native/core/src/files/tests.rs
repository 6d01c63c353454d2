//! Every format written whole and streamed, byte for byte; the atomic write's refusals and
//! leftovers; the preview marker.

use std::borrow::Cow;
use std::fs::File;
use std::io::BufWriter;
use std::path::Path;

use super::write::write_image;
use super::*;
use crate::bake::Matcap;
use crate::colour::{linear_to_srgb16, linear_to_srgb8};
use crate::limits::HALF_MAX;
use crate::recipe::{Light, Samples};
use crate::texture::Texture;
use crate::{bake, bake_with_texture, Recipe};
use exr::prelude::{f16, read_all_flat_layers_from_file, AnyChannel, AnyChannels, FlatSamples, Image, Layer};
use exr::prelude::{Encoding, LayerAttributes, SpecificChannels, WritableImage};
use image::ImageEncoder;

pub(crate) const FORMATS: [Format; 4] = [Format::Png8, Format::Png16, Format::Exr, Format::BlenderExr];

fn small() -> Matcap {
    bake(&Recipe { size: 16, samples: Samples::Fixed(1), ..Recipe::default() }).unwrap()
}

/// A matcap with HDR highlights (clamped in PNGs, kept in EXRs) and a texture.
pub(crate) fn textured(size: u32) -> (Recipe, Texture) {
    let texels = (0..64).map(|i| [(i % 8) as f32 / 8.0, (i / 8) as f32 / 8.0, 0.25]).collect();
    let recipe =
        Recipe { size, lights: vec![Light::directional([0.3, 0.5, 1.0], [1.0; 3], 40.0)], ..Recipe::default() };
    (recipe, Texture::new(8, 8, texels).unwrap())
}

/// The whole-image writers the streamed ones replace (the `image` crate's PNG encoder,
/// the `exr` crate's image writer), as `save` and `save_image` wrote every file before
/// they streamed.
fn whole_matcap_file(m: &Matcap, path: &Path, format: Format) {
    if format != Format::BlenderExr {
        let combined = ImageRef { width: m.size, height: m.size, channels: 3, data: &m.combined };
        return whole_image_file(combined, path, format);
    }
    let channel = |name: String, buf: &[f32], c: usize| {
        let half = buf.iter().skip(c).step_by(3).map(|v| f16::from_f32(v.clamp(0.0, HALF_MAX))).collect();
        AnyChannel::new(name.as_str(), FlatSamples::F16(half))
    };
    let channels = ["R", "G", "B"]
        .iter()
        .enumerate()
        .flat_map(|(c, rgb)| {
            [channel(format!("diffuse.{rgb}"), &m.diffuse, c), channel(format!("specular.{rgb}"), &m.specular, c)]
        })
        .collect();
    let size = (m.size, m.size);
    let layer = Layer::new(size, LayerAttributes::default(), Encoding::SMALL_LOSSLESS, AnyChannels::sort(channels));
    Image::from_layer(layer).write().to_file(path).unwrap();
}

fn whole_image_file(image: ImageRef<'_>, path: &Path, format: Format) {
    let ImageRef { width, height, channels, data } = image;
    let alpha = |i: usize| channels == 4 && i % 4 == 3;
    let rgba = channels == 4;
    let png = |bytes: &[u8], colour| {
        let out = BufWriter::new(File::create(path).unwrap());
        image::codecs::png::PngEncoder::new(out).write_image(bytes, width as u32, height as u32, colour).unwrap()
    };
    match format {
        Format::Png8 => {
            let code = |(i, v): (usize, &f32)| {
                if alpha(i) {
                    (v.clamp(0.0, 1.0) * 255.0 + 0.5) as u8
                } else {
                    linear_to_srgb8(*v)
                }
            };
            let bytes: Vec<u8> = data.iter().enumerate().map(code).collect();
            png(&bytes, if rgba { image::ExtendedColorType::Rgba8 } else { image::ExtendedColorType::Rgb8 })
        }
        Format::Png16 => {
            let code = |(i, v): (usize, &f32)| {
                if alpha(i) {
                    (v.clamp(0.0, 1.0) * 65535.0 + 0.5) as u16
                } else {
                    linear_to_srgb16(*v)
                }
            };
            let bytes: Vec<u8> = data.iter().enumerate().map(code).flat_map(u16::to_ne_bytes).collect();
            png(&bytes, if rgba { image::ExtendedColorType::Rgba16 } else { image::ExtendedColorType::Rgb16 })
        }
        Format::Exr => {
            let at = |p: exr::math::Vec2<usize>, c: usize| data[(p.y() * width + p.x()) * channels + c];
            let size = (width, height);
            let encoding = Encoding::SMALL_LOSSLESS;
            if rgba {
                let pixels = SpecificChannels::rgba(|p| (at(p, 0), at(p, 1), at(p, 2), at(p, 3)));
                let layer = Layer::new(size, LayerAttributes::default(), encoding, pixels);
                Image::from_layer(layer).write().to_file(path).unwrap()
            } else {
                let pixels = SpecificChannels::rgb(|p| (at(p, 0), at(p, 1), at(p, 2)));
                let layer = Layer::new(size, LayerAttributes::default(), encoding, pixels);
                Image::from_layer(layer).write().to_file(path).unwrap()
            }
        }
        Format::BlenderExr => unreachable!("one image"),
    }
}

/// Whether two files hold the same image: EXRs the same bytes, PNGs the same samples at
/// the same depth (the stream writer cuts the compressed data into other IDAT chunks).
fn assert_same_file(a: &Path, b: &Path, format: Format, case: &str) {
    let (a_bytes, b_bytes) = (std::fs::read(a).unwrap(), std::fs::read(b).unwrap());
    if matches!(format, Format::Exr | Format::BlenderExr) {
        assert!(a_bytes == b_bytes, "{case}: {format:?} files differ");
        return;
    }
    let decode = |bytes: &[u8]| image::load_from_memory_with_format(bytes, image::ImageFormat::Png).unwrap();
    let (a_image, b_image) = (decode(&a_bytes), decode(&b_bytes));
    assert_eq!(a_image.color(), b_image.color(), "{case}");
    assert!(a_image.as_bytes() == b_image.as_bytes(), "{case}: {format:?} pixels differ");
}

#[test]
fn every_format_is_the_whole_image_writers_file() {
    let dir = tempfile::tempdir().unwrap();
    for size in [1, 15, 40] {
        let (recipe, texture) = textured(size);
        let m = bake_with_texture(&recipe, Some(&texture));
        for format in FORMATS {
            let (whole, saved) = (dir.path().join("whole"), dir.path().join("saved"));
            whole_matcap_file(&m, &whole, format);
            save(m.passes(), &saved, format, true).unwrap();
            assert_same_file(&whole, &saved, format, &format!("{size}²"));
        }
    }
}

#[test]
fn writers_ask_for_each_band_once_top_to_bottom() {
    let dir = tempfile::tempdir().unwrap();
    let shape = Shape { width: 3, height: 40, channels: 4 };
    let data = vec![0.5; 3 * 40 * 4];
    for (format, band_rows, expected) in [
        (Format::Png8, 7, vec![0..7, 7..14, 14..21, 21..28, 28..35, 35..40]),
        (Format::Exr, 7, vec![0..16, 16..32, 32..40]),
        (Format::Exr, 17, vec![0..32, 32..40]),
    ] {
        let mut asked = Vec::new();
        let path = dir.path().join("m");
        write_image(shape, &path, format, true, false, band_rows, |rows| {
            asked.push(rows.clone());
            Ok(Cow::Borrowed(&data[shape.floats_of(rows)]))
        })
        .unwrap();
        assert_eq!(asked, expected, "{format:?}");
    }
    // An 8192² band is a few MB of each pass, not the 805 MB image.
    let rows = Shape::square_rgb(8192).band_rows();
    let band_bytes = rows * 8192 * 3 * 4;
    assert!(band_bytes <= 8 << 20 || rows == 4 * rayon::current_num_threads(), "{rows} rows");
}

#[test]
fn images_stream_as_the_whole_image_writers_wrote_them() {
    let dir = tempfile::tempdir().unwrap();
    for (width, height, channels) in [(5, 19, 4), (1, 1, 4), (33, 2, 3)] {
        let data: Vec<f32> = (0..width * height * channels).map(|i| (i % 23) as f32 / 11.0).collect();
        let image = ImageRef { width, height, channels, data: &data };
        for format in [Format::Png8, Format::Png16, Format::Exr] {
            let (whole, streamed) = (dir.path().join("whole"), dir.path().join("streamed"));
            whole_image_file(image, &whole, format);
            save_image(image, &streamed, format, true, false).unwrap();
            assert_same_file(&whole, &streamed, format, &format!("{width}×{height}×{channels}"));
            for band_rows in [1, 7] {
                let band = |rows| Ok(Cow::Borrowed(&data[image.shape().floats_of(rows)]));
                write_image(image.shape(), &streamed, format, true, false, band_rows, band).unwrap();
                assert_same_file(&whole, &streamed, format, &format!("{width}×{height}×{channels}, {band_rows}"));
            }
        }
    }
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
    assert!(save(short, Path::new("x.png"), Format::Png8, false).unwrap_err().to_string().starts_with("combined: "));
    assert!("tiff"
        .parse::<Format>()
        .unwrap_err()
        .to_string()
        .starts_with("format: must be one of \"png\", \"png16\", \"exr\" or \"exr2\" (got \"tiff\")"));
    let err = save(m.passes(), Path::new(""), Format::Png8, false).unwrap_err();
    assert!(matches!(err, Error::Invalid { .. }) && err.to_string().starts_with("path: "), "{err}");
}

#[test]
fn images_that_are_empty_or_not_finite_are_refused_by_what_is_wrong() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("x.exr");
    let empty = ImageRef { width: 0, height: 0, channels: 4, data: &[] };
    let e = save_image(empty, &path, Format::Exr, false, false).unwrap_err().to_string();
    assert_eq!(e, "image: is empty (0×0): an image needs a pixel at least");
    let mut data = vec![0.5f32; 3 * 2 * 3];
    data[3 * 4 + 1] = f32::NAN;
    for format in [Format::Exr, Format::Png8] {
        let image = ImageRef { width: 3, height: 2, channels: 3, data: &data };
        let e = save_image(image, &path, format, false, false).unwrap_err().to_string();
        assert_eq!(e, "image: holds NaN or infinite values (the first at row 1, column 1)");
    }
    assert!(!path.exists(), "nothing is written");
}

#[test]
fn a_preview_png_carries_the_marker_that_tells_it_from_a_matcap() {
    let dir = tempfile::tempdir().unwrap();
    let data = vec![0.25f32; 4 * 3 * 4];
    let image = ImageRef { width: 4, height: 3, channels: 4, data: &data };
    let (preview, plain, exr) = (dir.path().join("p.png"), dir.path().join("m.png"), dir.path().join("m.exr"));
    save_image(image, &preview, Format::Png8, false, true).unwrap();
    save_image(image, &plain, Format::Png16, false, false).unwrap();
    save_image(image, &exr, Format::Exr, false, true).unwrap();
    assert!(is_preview(&preview));
    assert!(!is_preview(&plain) && !is_preview(&exr) && !is_preview(&dir.path().join("none.png")));
    // The pixels are the same either way: the marker is a text chunk before them.
    let decoded = |p: &Path| image::open(p).unwrap().to_rgba16().into_raw();
    save_image(image, &plain, Format::Png8, true, false).unwrap();
    assert_eq!(decoded(&preview), decoded(&plain));
}

#[test]
fn a_name_near_the_systems_limit_is_written() {
    let dir = tempfile::tempdir().unwrap();
    for length in [243, 250, 255] {
        // 'é' is two bytes: the cut falls between characters.
        let name = format!("{}{}.png", "é".repeat((length - 5) / 2), "m".repeat((length - 5) % 2 + 1));
        assert_eq!(name.len(), length);
        let path = dir.path().join(&name);
        save(small().passes(), &path, Format::Png8, false).unwrap();
        assert!(path.is_file(), "{length} bytes");
    }
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 3, "no temporary file is left");
}
