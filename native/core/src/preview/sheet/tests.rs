//! Contact sheets: their layout, their cells as single renders, and their refusals.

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
    // label took over a minute), a label now costs what fits its strip: these are drawn as the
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
