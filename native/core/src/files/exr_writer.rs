//! EXR files written a band of rows at a time. The file is what the `exr` crate writes for a
//! whole image with `Encoding::SMALL_LOSSLESS`, byte for byte: ZIP-compressed blocks of 16
//! scan lines in increasing order, each compressed as soon as its band is at hand, and the
//! offset table, which needs every block's size, written last by seeking back. Nothing in the
//! format needs the whole image at once.

use std::borrow::Cow;
use std::io::{Seek, Write};
use std::ops::Range;

use exr::block::writer::ChunksWriter;
use exr::block::UncompressedBlock;
use exr::meta::Headers;
use exr::prelude::{f16, AnyChannel, AnyChannels, Encoding, FlatSamples, Image, Layer, LayerAttributes, WritableImage};

use super::{Failure, Shape};
use crate::limits::HALF_MAX;

/// One channel of a file: its name and where its samples are, component `component` of a
/// band's image `image`; half floats (clamped to what they hold) or full ones.
pub(super) struct Channel {
    name: String,
    image: usize,
    component: usize,
    half: bool,
}

impl Channel {
    /// The R, G, B (and A, for 4 channels) channels of image `image`, named `name("R")`, ...
    pub fn rgb(
        image: usize,
        channels: usize,
        name: impl Fn(&str) -> String,
        half: bool,
    ) -> impl Iterator<Item = Channel> {
        ["R", "G", "B", "A"][..channels].iter().enumerate().map(move |(component, rgba)| Channel {
            name: name(rgba),
            image,
            component,
            half,
        })
    }
}

/// Write an EXR of `shape` holding `channels`, taking the images' rows from `band(rows)`, a
/// band of `band_rows` rows (rounded up to whole blocks) at a time from the top; the first
/// band that fails ends the file there, with its failure.
pub(super) fn write<'a>(
    out: impl Write + Seek,
    shape: Shape,
    mut channels: Vec<Channel>,
    band_rows: usize,
    mut band: impl FnMut(Range<usize>) -> Result<Vec<Cow<'a, [f32]>>, Failure>,
) -> Result<(), Failure> {
    // The file's channels are in name order, as the crate's own writer sorts them.
    channels.sort_by(|a, b| a.name.cmp(&b.name));
    let mut failed = None;
    let written = exr::block::write(out, headers(shape, &channels), true, |meta, chunks| {
        let header = &meta.headers[0];
        let block_rows = header.max_block_pixel_size().height();
        // Whole blocks in every band: a block is compressed from one band's rows.
        let band_rows = band_rows.max(1).div_ceil(block_rows) * block_rows;
        let mut rows = 0..0;
        let mut images = Vec::new();
        let blocks = meta.enumerate_ordered_header_block_indices().map_while(|(index, block)| {
            let top = block.pixel_position.y();
            if top >= rows.end {
                rows = top..(top + band_rows).min(shape.height);
                match band(rows.clone()) {
                    Ok(band) => images = band,
                    // The blocks end here; the crate then refuses the unfinished file.
                    Err(failure) => {
                        failed = Some(failure);
                        return None;
                    }
                }
            }
            let data = UncompressedBlock::from_lines(&header.channels, block, |line| {
                let channel = &channels[line.location.channel];
                let row = (line.location.position.y() - rows.start) * shape.row_floats();
                let samples = &images[channel.image][row..row + shape.row_floats()];
                let sample = |x: usize| samples[x * shape.channels + channel.component];
                let written = if channel.half {
                    line.write_samples(|x| f16::from_f32(sample(x).clamp(0.0, HALF_MAX)))
                } else {
                    line.write_samples(sample)
                };
                written.expect("a line holds a row of samples");
            });
            Some((index, data))
        });
        // `on_progress` lends the writer by value, as `compress_all_blocks_parallel` takes it.
        chunks.on_progress(|_| ()).compress_all_blocks_parallel(&meta, blocks)
    });
    match failed {
        Some(failure) => Err(failure),
        None => written.map_err(Failure::from),
    }
}

/// The headers the crate's own writer makes for a whole image with these channels (the
/// samples are not needed to make them).
fn headers(shape: Shape, channels: &[Channel]) -> Headers {
    let described = channels
        .iter()
        .map(|c| {
            let samples = if c.half { FlatSamples::F16(Vec::new()) } else { FlatSamples::F32(Vec::new()) };
            AnyChannel::new(c.name.as_str(), samples)
        })
        .collect();
    let size = (shape.width, shape.height);
    let layer = Layer::new(size, LayerAttributes::default(), Encoding::SMALL_LOSSLESS, AnyChannels::sort(described));
    Image::from_layer(layer).write().infer_meta_data()
}
