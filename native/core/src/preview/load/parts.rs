//! The readers' shared ground: the merged mesh as it grows part by part, within
//! `MAX_ELEMENTS`, and the checks and turn to Blender's axes every part goes through.

use std::path::Path;

use glam::Vec3;

use super::Content;
use crate::error::{Error, Result};
use crate::preview::mesh::{Mesh, MAX_COORDINATE, MAX_ELEMENTS};

/// Whether a point is one `Mesh::new` accepts: checked by the readers first, where they can
/// still say which accessor element or line holds it.
pub(super) fn in_bounds(point: Vec3) -> bool {
    point.is_finite() && point.abs().max_element() <= MAX_COORDINATE
}

/// The merged mesh as it grows, part by part (a glTF primitive, an OBJ model), in Blender's
/// space, within `MAX_ELEMENTS`.
#[derive(Default)]
pub(super) struct Parts {
    positions: Vec<[f32; 3]>,
    normals: Vec<[f32; 3]>,
    triangles: Vec<[u32; 3]>,
}

impl Parts {
    /// Refuses a part that would take the totals past `MAX_ELEMENTS`: checked from its
    /// declared sizes before it is read, so that a small file cannot make us allocate much.
    pub(super) fn make_room(&self, vertices: usize, triangles: usize) -> Content<()> {
        if self.positions.len().saturating_add(vertices) > MAX_ELEMENTS
            || self.triangles.len().saturating_add(triangles) > MAX_ELEMENTS
        {
            return Err(format!("the file holds more than {MAX_ELEMENTS} vertices or triangles"));
        }
        Ok(())
    }

    /// Appends a part whose triangles index its own vertices (already checked against them).
    pub(super) fn push(
        &mut self,
        positions: Vec<[f32; 3]>,
        normals: Vec<[f32; 3]>,
        triangles: Vec<[u32; 3]>,
    ) -> Content<()> {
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
    pub(super) fn into_mesh(self, path: &Path) -> Result<Mesh> {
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
pub(super) fn check_triangles(triangles: &[[u32; 3]], count: usize) -> Content<()> {
    for (k, t) in triangles.iter().enumerate() {
        if let Some(i) = t.iter().find(|&&i| i as usize >= count) {
            return Err(format!("triangle {k} refers to vertex {i}, past the last of {count} vertices"));
        }
    }
    Ok(())
}

/// glTF's and OBJ's +Y up to Blender's +Z up, as Blender's importers turn them (OBJ with its
/// default forward −Z, up Y): (x, y, z) → (x, −z, y), a rotation, for points and normals alike.
pub(super) fn to_blender(v: Vec3) -> [f32; 3] {
    [v.x, -v.z, v.y]
}
