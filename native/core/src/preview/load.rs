//! Meshes from files (docs/preview.md#what-it-draws): glTF 2.0 (.gltf with its buffers, .glb) and Wavefront
//! OBJ, merged into one `Mesh` in world space with Blender's axes (+Z up), as Blender's
//! importers place them. Whatever a file holds, reading it ends in a mesh or an error naming
//! the file, and what it makes us allocate stays bounded by its size and `MAX_ELEMENTS`.
//! Messages never quote the numbers a file holds, and cut what they quote of its text.

mod gltf;
mod obj;
#[cfg(test)]
mod tests;

use std::path::Path;

use glam::Vec3;

use super::mesh::{Mesh, MAX_COORDINATE, MAX_ELEMENTS};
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

/// Whether a point is one `Mesh::new` accepts: checked by the readers first, where they can
/// still say which accessor element or line holds it.
fn in_bounds(point: Vec3) -> bool {
    point.is_finite() && point.abs().max_element() <= MAX_COORDINATE
}

/// The merged mesh as it grows, part by part (a glTF primitive, an OBJ model), in Blender's
/// space, within `MAX_ELEMENTS`.
#[derive(Default)]
struct Parts {
    positions: Vec<[f32; 3]>,
    normals: Vec<[f32; 3]>,
    triangles: Vec<[u32; 3]>,
}

impl Parts {
    /// Refuses a part that would take the totals past `MAX_ELEMENTS`: checked from its
    /// declared sizes before it is read, so that a small file cannot make us allocate much.
    fn make_room(&self, vertices: usize, triangles: usize) -> Content<()> {
        if self.positions.len().saturating_add(vertices) > MAX_ELEMENTS
            || self.triangles.len().saturating_add(triangles) > MAX_ELEMENTS
        {
            return Err(format!("the file holds more than {MAX_ELEMENTS} vertices or triangles"));
        }
        Ok(())
    }

    /// Appends a part whose triangles index its own vertices (already checked against them).
    fn push(&mut self, positions: Vec<[f32; 3]>, normals: Vec<[f32; 3]>, triangles: Vec<[u32; 3]>) -> Content<()> {
        self.make_room(positions.len(), triangles.len())?;
        // Within MAX_ELEMENTS, so the offset indices fit u32.
        let first = self.positions.len() as u32;
        self.positions.extend(positions);
        self.normals.extend(normals);
        self.triangles.extend(triangles.into_iter().map(|t| t.map(|i| i + first)));
        Ok(())
    }

    /// The mesh, checked by `Mesh::new` (finite coordinates within bounds) with its errors
    /// told against the file.
    fn into_mesh(self, path: &Path) -> Result<Mesh> {
        if self.triangles.is_empty() {
            return Err(Error::file(path, "the file holds no triangles"));
        }
        Mesh::new("mesh", self.positions, Some(self.normals), self.triangles).map_err(|e| match e {
            Error::Invalid { field, message } => Error::file(path, format!("{field}: {message}")),
            other => other,
        })
    }
}

/// A part's triangles checked against its `count` vertices: area_weighted_normals and the
/// renderer index with them.
fn check_triangles(triangles: &[[u32; 3]], count: usize) -> Content<()> {
    for (k, t) in triangles.iter().enumerate() {
        if let Some(i) = t.iter().find(|&&i| i as usize >= count) {
            return Err(format!("triangle {k} refers to vertex {i}, past the last of {count} vertices"));
        }
    }
    Ok(())
}

/// glTF's and OBJ's +Y up to Blender's +Z up, as Blender's importers turn them (OBJ with its
/// default forward −Z, up Y): (x, y, z) → (x, −z, y), a rotation, for points and normals alike.
fn to_blender(v: Vec3) -> [f32; 3] {
    [v.x, -v.z, v.y]
}
