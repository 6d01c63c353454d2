//! Contact sheets: one mesh drawn with several matcaps in a labelled grid, for choosing among
//! variants or browsing a folder of matcaps. Each cell is a preview render; its label is set
//! in DejaVu Sans Mono (bundled in `fonts/`, its licence beside it) with `ab_glyph`, in a strip
//! under the cell.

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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::preview::matcap::Pass;
    use crate::preview::Mesh;
    use glam::Mat4;

    fn flat_matcap(rgb: [f32; 3]) -> MatcapImage {
        MatcapImage { diffuse: Pass { width: 1, height: 1, texels: vec![rgb] }, specular: None }
    }

    fn square() -> Mesh {
        let p = vec![[-1.0, -1.0, 0.0], [1.0, -1.0, 0.0], [1.0, 1.0, 0.0], [-1.0, 1.0, 0.0]];
        Mesh::new("square", p, None, vec![[0, 1, 2], [0, 2, 3]]).unwrap()
    }

    fn layout(columns: Option<usize>) -> Layout {
        let render = Settings { width: 40, height: 32, background: [0.0, 0.0, 0.0, 1.0], flip: false, samples: 1 };
        Layout { columns, render }
    }

    fn camera() -> Camera {
        let view = Mat4::from_translation(glam::Vec3::new(0.0, 0.0, -5.0));
        Camera::new(view, glam::camera::rh::proj::opengl::orthographic(-2.0, 2.0, -2.0, 2.0, 0.1, 10.0)).unwrap()
    }

    fn pixel(image: &Image, x: usize, y: usize) -> &[f32] {
        &image.rgba[(y * image.width + x) * 4..][..4]
    }

    #[test]
    fn cells_are_laid_out_in_a_grid_each_with_its_matcap_and_a_label() {
        let mesh = square();
        let matcaps = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]].map(flat_matcap);
        let labels = ["red", "green", "a very long label that cannot fit"];
        let cells: Vec<Cell> = matcaps.iter().zip(labels).map(|(matcap, label)| Cell { matcap, label }).collect();
        let object = Object { mesh: &mesh, matrix: Mat4::IDENTITY, base_color: [1.0; 3] };
        let sheet = contact_sheet(object, &cells, &camera(), &layout(None)).unwrap();
        // Three cells: two columns, two rows of 32 + a 12-pixel strip.
        assert_eq!((sheet.width, sheet.height), (80, 88));
        assert_eq!(pixel(&sheet, 20, 16), [1.0, 0.0, 0.0, 1.0]);
        assert_eq!(pixel(&sheet, 60, 16), [0.0, 1.0, 0.0, 1.0]);
        assert_eq!(pixel(&sheet, 20, 60), [0.0, 0.0, 1.0, 1.0]);
        assert_eq!(pixel(&sheet, 60, 60), [0.0, 0.0, 0.0, 1.0], "the empty fourth cell is background");
        // Each label strip holds text (some pixels lit), the long one shortened to its cell.
        for (x0, y0) in [(0, 32), (40, 32), (0, 76)] {
            let lit = (y0..y0 + 12).flat_map(|y| (x0..x0 + 40).map(move |x| (x, y)));
            assert!(lit.filter(|&(x, y)| pixel(&sheet, x, y)[0] > 0.2).count() > 10, "a label at ({x0}, {y0})");
        }
        let one_row = contact_sheet(object, &cells, &camera(), &layout(Some(5))).unwrap();
        assert_eq!((one_row.width, one_row.height), (120, 44), "columns capped by the count");
    }

    #[test]
    fn a_label_of_any_length_is_cut_to_its_cell_at_the_cost_of_what_is_shown() {
        // Laid out in a time that grew with the square of its length (a 100,000-character
        // label: 70 s), a label now costs what fits its strip: these are drawn as the
        // 40-character one is, each cut to the same start and "…".
        let mesh = square();
        let object = Object { mesh: &mesh, matrix: Mat4::IDENTITY, base_color: [1.0; 3] };
        let matcap = flat_matcap([0.2, 0.4, 0.6]);
        let sheet_with =
            |label: &str| contact_sheet(object, &[Cell { matcap: &matcap, label }], &camera(), &layout(None)).unwrap();
        let short = sheet_with(&"m".repeat(40));
        assert_ne!(short, sheet_with("m"), "the label is drawn");
        assert_eq!(sheet_with(&"m".repeat(100_000)), short);
        assert_eq!(sheet_with(&"m".repeat(10_000_000)), short);
        // Glyphs of no width (combining marks) cannot run on past the strip's columns.
        let marks = format!("m{}", "\u{0301}".repeat(5_000_000));
        let _ = sheet_with(&marks);
    }

    #[test]
    fn labels_fit_their_room_whole_or_cut_with_an_ellipsis() {
        let advance = |c: char| {
            if c == '…' {
                2.0
            } else if c == '\u{0301}' {
                0.0
            } else {
                1.0
            }
        };
        assert_eq!(fitted("abcd", 4.0, 100, advance), "abcd");
        assert_eq!(fitted("abcde", 4.0, 100, advance), "ab…");
        assert_eq!(fitted("abcde", 1.5, 100, advance), "…");
        assert_eq!(fitted("", 0.0, 100, advance), "");
        assert_eq!(fitted("né\u{0301}e", 3.0, 100, advance), "né\u{0301}e", "a mark takes no room");
        assert_eq!(fitted(&"\u{0301}".repeat(50), 3.0, 10, advance), format!("{}…", "\u{0301}".repeat(10)));
    }

    #[test]
    fn a_sheet_reports_its_cells_bands_as_progress_and_stops_once_cancelled() {
        let mesh = square();
        let object = Object { mesh: &mesh, matrix: Mat4::IDENTITY, base_color: [1.0; 3] };
        let matcap = flat_matcap([0.5; 3]);
        let cells: Vec<Cell> = (0..3).map(|_| Cell { matcap: &matcap, label: "x" }).collect();
        let job = Job::default();
        let sheet = contact_sheet_cancellable(object, &cells, &camera(), &layout(None), &job).unwrap();
        assert_eq!(sheet, contact_sheet(object, &cells, &camera(), &layout(None)).unwrap());
        assert_eq!(job.progress(), 1.0);
        let cancelled = Job::default();
        cancelled.cancel();
        let stopped = contact_sheet_cancellable(object, &cells, &camera(), &layout(None), &cancelled);
        assert!(matches!(stopped, Err(Error::Cancelled)));
        assert_eq!(cancelled.progress(), 0.0, "no cell was drawn");
    }

    #[test]
    fn bad_layouts_are_refused_by_name() {
        let mesh = square();
        let object = Object { mesh: &mesh, matrix: Mat4::IDENTITY, base_color: [1.0; 3] };
        let matcap = flat_matcap([1.0; 3]);
        let err = |cells: &[Cell], l: Layout| contact_sheet(object, cells, &camera(), &l).unwrap_err().to_string();
        assert!(err(&[], layout(None)).starts_with("matcaps"));
        let one = [Cell { matcap: &matcap, label: "x" }];
        assert!(err(&one, layout(Some(0))).starts_with("columns"));
        let many: Vec<Cell> = (0..600).map(|_| Cell { matcap: &matcap, label: "x" }).collect();
        let big = Layout { render: Settings { width: 2000, height: 2000, ..layout(None).render }, columns: None };
        assert!(err(&many, big).starts_with("cell"));
    }
}
