//! Meshes from files (docs/preview.md#what-it-draws): glTF 2.0 (.gltf with its buffers, .glb) and Wavefront
//! OBJ, merged into one `Mesh` in world space with Blender's axes (+Z up), as Blender's
//! importers place them. Whatever a file holds, reading it ends in a mesh or an error naming
//! the file, and what it makes us allocate stays bounded by its size and `MAX_ELEMENTS`.
//! Messages never quote the numbers a file holds, and cut what they quote of its text.

mod gltf;
mod obj;
mod parts;
#[cfg(test)]
mod tests;

use std::path::Path;

use super::mesh::Mesh;
use crate::error::{Error, Result};
use crate::files::read_input;

/// Largest mesh file read, and most bytes a glTF's buffers may declare in all: what a mesh of
/// `MAX_ELEMENTS` needs, and a bound on what a file can make us allocate.
pub const MAX_FILE_BYTES: u64 = 2 << 30;

/// Most characters of a name, URI or word of a file that a message quotes (as other messages
/// quote names): a hostile file's may be megabytes long.
const QUOTE_CHARS: usize = 40;

/// Most characters of a parser's own message, which may quote the file at any length.
const PARSER_MESSAGE_CHARS: usize = 160;

/// What reading a file's content gives: the error is a message about the content, which the
/// caller tells against the file (`Error::file`).
type Content<T> = std::result::Result<T, String>;

/// Read a mesh file: glTF 2.0 (.gltf with its buffers, .glb) or Wavefront .obj, chosen by
/// the file's content (GLB magic "glTF", JSON starting with '{' for .gltf) or extension.
pub fn load_mesh(path: &Path) -> Result<Mesh> {
    let bytes = read_input(path, "mesh", MAX_FILE_BYTES, "2147483648 (2 GiB)")?;
    let bad = |message: String| Error::file(path, message);
    let parts = match format_of(path, &bytes)? {
        Format::Glb => {
            let (json, bin) = gltf::split_glb(&bytes).map_err(bad)?;
            gltf::read_gltf(path, json, bin, bytes.len())?
        }
        Format::Gltf => gltf::read_gltf(path, strip_bom(&bytes), None, bytes.len())?,
        Format::Obj => obj::read_obj(&bytes).map_err(bad)?,
    };
    parts.into_mesh(path)
}

/// The kinds of file `load_mesh` reads.
enum Format {
    Glb,
    Gltf,
    Obj,
}

/// The file's kind from its first bytes, else from its extension: a .gltf exported with an
/// odd name still loads, and a file of the wrong kind is told apart from a damaged one.
fn format_of(path: &Path, bytes: &[u8]) -> Result<Format> {
    if bytes.is_empty() {
        return Err(Error::file(path, "the file is empty"));
    }
    if bytes.starts_with(b"glTF") {
        return Ok(Format::Glb);
    }
    if strip_bom(bytes).trim_ascii_start().starts_with(b"{") {
        return Ok(Format::Gltf);
    }
    let extension = path.extension().map(|e| e.to_string_lossy().to_ascii_lowercase());
    match extension.as_deref() {
        Some("obj") => Ok(Format::Obj),
        // Their parsers say what is wrong with them.
        Some("glb") => Ok(Format::Glb),
        Some("gltf") => Ok(Format::Gltf),
        _ => Err(Error::file(path, "not a glTF or OBJ file")),
    }
}

/// `bytes` without a leading UTF-8 byte order mark, which some editors write and JSON forbids.
fn strip_bom(bytes: &[u8]) -> &[u8] {
    bytes.strip_prefix(b"\xEF\xBB\xBF").unwrap_or(bytes)
}
