//! The marker that tells a preview PNG (a picture drawn with matcaps) from a matcap.

use std::path::Path;

use super::open_input;

/// The text chunk that marks a PNG as a picture MatCap Creator drew with matcaps (a preview of a
/// mesh, a contact sheet), not a matcap: a folder of matcaps skips such files.
pub const PREVIEW_MARKER: (&str, &str) = ("MatCap Creator", "preview");

/// Whether the file at `path` is a PNG that carries the preview marker. Only its header and
/// the chunks before its image data are read; a file that is not a PNG, or not readable, is
/// no preview (whoever reads it as a matcap says what is wrong with it).
pub fn is_preview(path: &Path) -> bool {
    let Ok(file) = open_input(path, "image") else { return false };
    let Ok(reader) = png::Decoder::new(std::io::BufReader::new(file)).read_info() else { return false };
    let (keyword, text) = PREVIEW_MARKER;
    reader.info().uncompressed_latin1_text.iter().any(|chunk| chunk.keyword == keyword && chunk.text == text)
}
