//! Textures from texels, pixel arrays and files: the lookups, the decoding, the limits and
//! the pyramid's bounds.

use std::path::Path;
use std::sync::Arc;

use super::decode::reduced_size;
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
    let channels =
        SpecificChannels::build().with_channel("Y").with_channel("A").with_pixel_fn(|p| (grey(p.x(), p.y()), 0.5f32));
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
    exr::prelude::write_rgb_file(&tall_exr, 1, MAX_TEXTURE_SIDE as usize + 1, |_, _| (0.0f32, 0.0f32, 0.0f32)).unwrap();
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
            e.ends_with("not a readable texture: too large: at most 16384 pixels a side and 1024 MiB decoded are read"),
            "{e}"
        );
    }
    let e = Texture::load(&corrupt).unwrap_err().to_string();
    assert!(e.contains("not a readable texture: the file is damaged or not a PNG image (the decoder says: "), "{e}");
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
        bytes[start + 8..start + 16].copy_from_slice(&[(side - 1).to_le_bytes(), (side - 1).to_le_bytes()].concat());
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
    assert!(
        e.ends_with(
            "parts.exr: not a readable texture: too large: at most 16384 pixels a side and 1024 MiB decoded are read"
        ),
        "{e}"
    );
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
    let boxes =
        [(0, 0, 0, 0), (3, 9, 2, 5), (30, 40, 0, 10), (-5, 2, 4, 4), (0, 36, 0, 10), (12, 80, 1, 2), (5, 5, -3, 20)];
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
