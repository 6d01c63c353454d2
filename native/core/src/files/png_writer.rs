//! PNG files written a band of rows at a time through the `png` crate's stream writer, with the
//! settings the `image` crate's encoder uses (fast compression, adaptive filter): each row is
//! filtered and compressed as it comes, so only a band of codes is ever held.

use std::borrow::Cow;
use std::io::Write;
use std::ops::Range;

use png::BitDepth;

use super::{Failure, Shape};
use crate::colour::{linear_to_srgb16, linear_to_srgb8};

/// How much compressed data one IDAT chunk holds (the crate's default is 4 KiB, 0.3 % of it
/// chunk headers).
const IDAT_BYTES: usize = 1 << 20;

/// Write a PNG of `shape` (sRGB-encoded colour, linear alpha) at `depth` (8 or 16 bits),
/// taking rows from `band(rows)`, `band_rows` at a time from the top; a `preview` carries
/// `PREVIEW_MARKER`.
pub(super) fn write<'a>(
    out: impl Write,
    shape: Shape,
    depth: BitDepth,
    preview: bool,
    band_rows: usize,
    band: impl FnMut(Range<usize>) -> Result<Cow<'a, [f32]>, Failure>,
) -> Result<(), Failure> {
    let mut file = FirstError { out, error: None };
    let written = write_rows(&mut file, shape, depth, preview, band_rows, band);
    match file.error {
        Some(system) if written.is_err() => Err(Failure::Io(system)),
        _ => written,
    }
}

fn write_rows<'a>(
    out: impl Write,
    shape: Shape,
    depth: BitDepth,
    preview: bool,
    band_rows: usize,
    mut band: impl FnMut(Range<usize>) -> Result<Cow<'a, [f32]>, Failure>,
) -> Result<(), Failure> {
    let mut encoder = png::Encoder::new(out, shape.width as u32, shape.height as u32);
    encoder.set_color(if shape.channels == 4 { png::ColorType::Rgba } else { png::ColorType::Rgb });
    encoder.set_depth(depth);
    encoder.set_compression(png::Compression::Fast);
    encoder.set_filter(png::Filter::Adaptive);
    if preview {
        let (keyword, text) = super::PREVIEW_MARKER;
        encoder.add_text_chunk(keyword.to_owned(), text.to_owned())?;
    }
    let mut writer = encoder.write_header()?;
    let mut stream = writer.stream_writer_with_size(IDAT_BYTES)?;
    let mut codes = Vec::new();
    for top in (0..shape.height).step_by(band_rows.max(1)) {
        let floats = band(top..(top + band_rows).min(shape.height))?;
        codes.clear();
        encode(&floats, shape.channels, depth, &mut codes);
        stream.write_all(&codes).map_err(Failure::Io)?;
    }
    stream.finish()?;
    writer.finish()?;
    Ok(())
}

/// The file under the encoder, keeping the first error the system gave: the png crate's
/// stream writer hands write errors back re-made, without the system's error number (a full
/// disk must still say ENOSPC).
struct FirstError<W> {
    out: W,
    error: Option<std::io::Error>,
}

impl<W> FirstError<W> {
    fn keep(&mut self, error: std::io::Error) -> std::io::Error {
        let passed_on = std::io::Error::from(error.kind());
        self.error.get_or_insert(error);
        passed_on
    }
}

impl<W: Write> Write for FirstError<W> {
    fn write(&mut self, bytes: &[u8]) -> std::io::Result<usize> {
        self.out.write(bytes).map_err(|e| self.keep(e))
    }

    fn flush(&mut self) -> std::io::Result<()> {
        self.out.flush().map_err(|e| self.keep(e))
    }
}

/// A band's floats as PNG sample bytes: colour sRGB-encoded, alpha (the 4th of 4 channels)
/// linear; 16-bit samples big-endian, as PNG stores them.
fn encode(floats: &[f32], channels: usize, depth: BitDepth, codes: &mut Vec<u8>) {
    let alpha = |i: usize| channels == 4 && i % 4 == 3;
    let samples = floats.iter().enumerate();
    match depth {
        BitDepth::Sixteen => codes.extend(
            samples
                .map(|(i, v)| if alpha(i) { (v.clamp(0.0, 1.0) * 65535.0 + 0.5) as u16 } else { linear_to_srgb16(*v) })
                .flat_map(u16::to_be_bytes),
        ),
        BitDepth::Eight => codes.extend(samples.map(|(i, v)| {
            if alpha(i) {
                (v.clamp(0.0, 1.0) * 255.0 + 0.5) as u8
            } else {
                linear_to_srgb8(*v)
            }
        })),
        other => unreachable!("matcap PNGs have 8 or 16 bits, not {other:?}"),
    }
}

impl From<png::EncodingError> for Failure {
    fn from(e: png::EncodingError) -> Self {
        match e {
            png::EncodingError::IoError(io) => Failure::Io(io),
            other => Failure::Encode(other.to_string()),
        }
    }
}
