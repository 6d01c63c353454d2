//! Where a file's rows come from, a band at a time: a whole bake or image borrowed, or a
//! recipe baked as the file needs it (`export`); and how many rows a band holds.

use std::borrow::Cow;
use std::ops::Range;

use crate::error::Result;

/// About how many floats of each image a band holds: 4 MiB, a few dozen rows of an 8192²
/// matcap, where the whole image is 805 MB (RGB f32).
const BAND_FLOATS: usize = 1 << 20;

/// A matcap's passes, borrowed: from a `Matcap` or from the Python module's arrays.
#[derive(Clone, Copy, Debug)]
pub struct Passes<'a> {
    pub size: usize,
    pub diffuse: &'a [f32],
    pub specular: &'a [f32],
    pub combined: &'a [f32],
}

/// A linear float image, borrowed: RGB or RGBA (straight alpha), rows from the top.
#[derive(Clone, Copy, Debug)]
pub struct ImageRef<'a> {
    pub width: usize,
    pub height: usize,
    pub channels: usize,
    pub data: &'a [f32],
}

impl ImageRef<'_> {
    pub(super) fn shape(self) -> Shape {
        Shape { width: self.width, height: self.height, channels: self.channels }
    }
}

/// The size of the image (or images) a file holds: `channels` floats a pixel, 3 (RGB) or 4
/// (RGBA).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct Shape {
    pub width: usize,
    pub height: usize,
    pub channels: usize,
}

impl Shape {
    pub(super) fn square_rgb(size: usize) -> Shape {
        Shape { width: size, height: size, channels: 3 }
    }

    pub(super) fn row_floats(self) -> usize {
        self.width * self.channels
    }

    /// The floats of rows `rows`, in an image of this shape.
    pub(super) fn floats_of(self, rows: Range<usize>) -> Range<usize> {
        rows.start * self.row_floats()..rows.end * self.row_floats()
    }

    /// How many rows a band holds: about `BAND_FLOATS` floats of an image, but at least four
    /// rows for each thread, so that baking a band keeps them all busy (rows near the rim take
    /// longer than others).
    pub(super) fn band_rows(self) -> usize {
        (BAND_FLOATS / self.row_floats().max(1)).max(4 * rayon::current_num_threads())
    }
}

/// Where a matcap file's rows come from, a band at a time: a whole bake in memory
/// (`Passes`), or a recipe baked as the file needs it (`export`).
pub(crate) trait MatcapRows {
    /// Side of the square matcap, in pixels.
    fn size(&self) -> usize;

    /// Rows `rows` of the diffuse and specular passes (an error: making them failed, a bake
    /// cancelled).
    fn passes(&self, rows: Range<usize>) -> Result<[Cow<'_, [f32]>; 2]>;

    /// Rows `rows` of the combined image.
    fn combined(&self, rows: Range<usize>) -> Result<Cow<'_, [f32]>> {
        let [diffuse, specular] = self.passes(rows)?;
        let mut combined = diffuse.into_owned();
        combined.iter_mut().zip(specular.iter()).for_each(|(c, s)| *c += s);
        Ok(Cow::Owned(combined))
    }
}

/// A whole bake in memory: its rows are borrowed.
impl MatcapRows for Passes<'_> {
    fn size(&self) -> usize {
        self.size
    }

    fn passes(&self, rows: Range<usize>) -> Result<[Cow<'_, [f32]>; 2]> {
        let at = Shape::square_rgb(self.size).floats_of(rows);
        Ok([Cow::Borrowed(&self.diffuse[at.clone()]), Cow::Borrowed(&self.specular[at])])
    }

    fn combined(&self, rows: Range<usize>) -> Result<Cow<'_, [f32]>> {
        Ok(Cow::Borrowed(&self.combined[Shape::square_rgb(self.size).floats_of(rows)]))
    }
}

/// How many rows a band of a `size`² matcap file holds.
pub(crate) fn matcap_band_rows(size: usize) -> usize {
    Shape::square_rgb(size).band_rows()
}
