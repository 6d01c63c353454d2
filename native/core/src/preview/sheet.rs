//! Contact sheets: one mesh drawn with several matcaps in a labelled grid, for choosing among
//! variants or browsing a folder of matcaps. Each cell is a preview render; its label is set
//! in DejaVu Sans Mono (bundled in `fonts/`, its licence beside it) with `ab_glyph`, in a strip
//! under the cell.

#[cfg(test)]
mod tests;

use ab_glyph::{point, Font, FontRef, PxScale, ScaleFont};

use super::camera::Camera;
use super::matcap::MatcapImage;
use super::render::{band_count, draw, Image, Object, Settings, MAX_SIDE};
use crate::error::{Error, Result};
use crate::job::Job;

const FONT: &[u8] = include_bytes!("../../fonts/DejaVuSansMono.ttf");
/// The labels' colour, linear light: a light grey that reads on dark and mid backgrounds.
const LABEL_COLOUR: [f32; 3] = [0.8, 0.8, 0.8];

/// One cell: a matcap and its label.
pub struct Cell<'a> {
    pub matcap: &'a MatcapImage,
    pub label: &'a str,
}

/// The sheet's layout and how each cell is drawn (`render.width`/`height`: a cell's picture).
pub struct Layout {
    /// Cells per row; None: as square a grid as the count allows.
    pub columns: Option<usize>,
    pub render: Settings,
}

impl Layout {
    /// The height of the label strip under each cell: an eighth of the cell, at least 12 px.
    fn strip(&self) -> usize {
        (self.render.height / 8).max(12)
    }
}

/// Draw `object` once per cell, with the cell's matcap, from `camera`, in a grid with each
/// cell's label under it: linear RGBA, straight alpha, rows from the top.
pub fn contact_sheet(object: Object, cells: &[Cell], camera: &Camera, layout: &Layout) -> Result<Image> {
    contact_sheet_cancellable(object, cells, camera, layout, &Job::default())
}

/// `contact_sheet` as `job`'s work: a unit of progress a band of a cell's rows,
/// `Error::Cancelled` once it is cancelled (within a band, as a preview's).
pub fn contact_sheet_cancellable(
    object: Object,
    cells: &[Cell],
    camera: &Camera,
    layout: &Layout,
    job: &Job,
) -> Result<Image> {
    if cells.is_empty() {
        return Err(Error::invalid("matcaps", "needs at least one matcap"));
    }
    let columns = match layout.columns {
        Some(0) => return Err(Error::invalid("columns", "must be at least 1")),
        Some(c) => c.min(cells.len()),
        None => (cells.len() as f64).sqrt().ceil() as usize,
    };
    let rows = cells.len().div_ceil(columns);
    let (cell_w, cell_h) = (layout.render.width, layout.render.height + layout.strip());
    let (width, height) = (columns * cell_w, rows * cell_h);
    if width > MAX_SIDE || height > MAX_SIDE {
        return Err(Error::invalid(
            "cell",
            format!(
                "{columns}×{rows} cells of {cell_w}×{cell_h} make a {width}×{height} sheet, over {MAX_SIDE} a side"
            ),
        ));
    }
    let background = layout.render.background;
    let mut sheet = Image { width, height, rgba: background.repeat(width * height) };
    let font = FontRef::try_from_slice(FONT).expect("the bundled font parses");
    job.expect(cells.len() as u64 * band_count(&layout.render));
    for (i, cell) in cells.iter().enumerate() {
        let (x0, y0) = ((i % columns) * cell_w, (i / columns) * cell_h);
        let picture = draw(&[object], cell.matcap, camera, &layout.render, job)?;
        for (r, row) in picture.rgba.chunks_exact(picture.width * 4).enumerate() {
            let at = ((y0 + r) * width + x0) * 4;
            sheet.rgba[at..at + row.len()].copy_from_slice(row);
        }
        draw_label(&mut sheet, &font, cell.label, (x0, y0 + layout.render.height), (cell_w, layout.strip()));
    }
    Ok(sheet)
}

/// `text` centred in the strip at `origin` of `size`, shortened with "…" to fit, blended over
/// what is there by the glyphs' coverage.
fn draw_label(sheet: &mut Image, font: &FontRef, text: &str, origin: (usize, usize), size: (usize, usize)) {
    let scale = PxScale::from(size.1 as f32 * 0.75);
    let scaled = font.as_scaled(scale);
    let shown = fitted(text, size.0 as f32 - 4.0, size.0, |c| scaled.h_advance(font.glyph_id(c)));
    let width = shown.chars().map(|c| scaled.h_advance(font.glyph_id(c))).sum::<f32>();
    let mut x = origin.0 as f32 + ((size.0 as f32 - width) / 2.0).max(2.0);
    let baseline = origin.1 as f32 + (size.1 as f32 + scaled.ascent() + scaled.descent()) / 2.0;
    for c in shown.chars() {
        let glyph = font.glyph_id(c).with_scale_and_position(scale, point(x, baseline));
        x += scaled.h_advance(glyph.id);
        let Some(outline) = font.outline_glyph(glyph) else { continue };
        let bounds = outline.px_bounds();
        outline.draw(|gx, gy, coverage| {
            let (px, py) = (bounds.min.x as i64 + gx as i64, bounds.min.y as i64 + gy as i64);
            let inside_strip = (origin.0 as i64..(origin.0 + size.0) as i64).contains(&px)
                && (origin.1 as i64..(origin.1 + size.1) as i64).contains(&py);
            if !inside_strip {
                return;
            }
            let at = (py as usize * sheet.width + px as usize) * 4;
            let pixel = &mut sheet.rgba[at..at + 4];
            for (channel, text) in pixel.iter_mut().zip(LABEL_COLOUR) {
                *channel += (text - *channel) * coverage;
            }
            pixel[3] = pixel[3].max(coverage.min(1.0));
        });
    }
}

/// `text` whole where its characters' `advance`s fit in `room`, else its longest start that
/// fits with "…" after it (the start may be empty). Only the characters up to where the room
/// runs out are looked at, and at most `most_chars` (a strip's pixel columns: more could not
/// be told apart), so a label of any length costs what its shown part does.
fn fitted(text: &str, room: f32, most_chars: usize, advance: impl Fn(char) -> f32) -> String {
    let ellipsis = advance('…');
    let (mut width, mut with_ellipsis) = (0.0, 0);
    for (count, (at, c)) in text.char_indices().enumerate() {
        if width + ellipsis <= room {
            with_ellipsis = at;
        }
        let wider = width + advance(c);
        if wider > room || count == most_chars {
            return format!("{}…", &text[..with_ellipsis]);
        }
        width = wider;
    }
    text.to_owned()
}
