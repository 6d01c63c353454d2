//! A triangle mesh as the preview draws it: positions, a normal per vertex, and triangles as
//! index triples. A corner that needs its own normal (a flat face, a sharp edge) is its own
//! vertex, as glTF and Blender's loop triangles hand them over.

use glam::Vec3;

use crate::error::{Error, Result};

/// Largest coordinate accepted: far beyond any scene, small enough that the products of the
/// renderer's set-up stay finite in f32.
pub const MAX_COORDINATE: f32 = 1e12;
/// Most vertices and most triangles a mesh may have (what a 2 GiB file could hold; memory
/// stays bounded by what a caller can hand over).
pub const MAX_ELEMENTS: usize = 1 << 27;

#[derive(Clone, Debug, Default, PartialEq)]
pub struct Mesh {
    pub positions: Vec<[f32; 3]>,
    /// Unit normals, one per position.
    pub normals: Vec<[f32; 3]>,
    pub indices: Vec<[u32; 3]>,
}

impl Mesh {
    /// A mesh from its arrays, checked: finite coordinates within `MAX_COORDINATE`, indices
    /// within the positions, and `normals` one per position, or None to compute them
    /// (area-weighted over the triangles each vertex is in). `field` names the mesh in errors.
    pub fn new(
        field: &str,
        positions: Vec<[f32; 3]>,
        normals: Option<Vec<[f32; 3]>>,
        indices: Vec<[u32; 3]>,
    ) -> Result<Mesh> {
        if positions.len() > MAX_ELEMENTS || indices.len() > MAX_ELEMENTS {
            return Err(Error::invalid(field, format!("more than {MAX_ELEMENTS} vertices or triangles")));
        }
        if let Some(i) = positions.iter().position(|p| !p.iter().all(|c| c.is_finite() && c.abs() <= MAX_COORDINATE)) {
            return Err(Error::invalid(
                format!("{field}.positions[{i}]"),
                format!("must be finite and within ±{MAX_COORDINATE:e} (got {:?})", positions[i]),
            ));
        }
        let n = positions.len();
        if let Some(t) = indices.iter().position(|t| t.iter().any(|&i| i as usize >= n)) {
            return Err(Error::invalid(
                format!("{field}.indices[{t}]"),
                format!("{:?} refers past the last of {n} vertices", indices[t]),
            ));
        }
        let normals = match normals {
            None => area_weighted_normals(&positions, &indices),
            Some(normals) if normals.len() != n => {
                return Err(Error::invalid(
                    format!("{field}.normals"),
                    format!("needs one normal per vertex: {n} (got {})", normals.len()),
                ))
            }
            Some(normals) => {
                if let Some(i) = normals.iter().position(|v| !v.iter().all(|c| c.is_finite())) {
                    return Err(Error::invalid(format!("{field}.normals[{i}]"), "must be finite"));
                }
                // Unit length, as the lookup needs; a zero normal (a degenerate corner) stays
                // zero and is drawn with its face's normal.
                normals.into_iter().map(|v| Vec3::from(v).normalize_or_zero().to_array()).collect()
            }
        };
        Ok(Mesh { positions, normals, indices })
    }

    /// A UV sphere of radius 1 about the origin, `rings` × `segments` quads, with its exact
    /// normals: a mesh whose every normal is known, for the renderer's tests and the core's
    /// cross-check example.
    pub fn uv_sphere(rings: u32, segments: u32) -> Mesh {
        let mut positions = Vec::new();
        for r in 0..=rings {
            let theta = std::f32::consts::PI * r as f32 / rings as f32;
            for s in 0..=segments {
                let phi = std::f32::consts::TAU * s as f32 / segments as f32;
                positions.push([theta.sin() * phi.cos(), theta.sin() * phi.sin(), theta.cos()]);
            }
        }
        let mut indices = Vec::new();
        let row = segments + 1;
        for r in 0..rings {
            for s in 0..segments {
                let (a, b) = (r * row + s, (r + 1) * row + s);
                indices.push([a, b, b + 1]);
                indices.push([a, b + 1, a + 1]);
            }
        }
        let normals = positions.clone();
        Mesh::new("sphere", positions, Some(normals), indices).expect("a sphere's vertices are valid")
    }

    /// The corners of the triangles as separate vertices with their face's normal: the mesh
    /// drawn flat.
    pub fn flat(&self) -> Mesh {
        let mut flat = Mesh::default();
        for t in &self.indices {
            let [a, b, c] = t.map(|i| Vec3::from(self.positions[i as usize]));
            let normal = (b - a).cross(c - a).normalize_or_zero().to_array();
            let first = flat.positions.len() as u32;
            flat.positions.extend([a, b, c].map(|v| v.to_array()));
            flat.normals.extend([normal; 3]);
            flat.indices.push([first, first + 1, first + 2]);
        }
        flat
    }

    /// The smallest and largest corner of the box around the positions that triangles use,
    /// or None for a mesh without triangles.
    pub fn bounds(&self) -> Option<(Vec3, Vec3)> {
        self.indices.iter().flatten().map(|&i| Vec3::from(self.positions[i as usize])).fold(None, |b, p| match b {
            None => Some((p, p)),
            Some((lo, hi)) => Some((lo.min(p), hi.max(p))),
        })
    }
}

/// Each vertex's normal as the area-weighted mean of its triangles' normals (the
/// unnormalised cross product is twice the area along the normal), for meshes without any.
pub fn area_weighted_normals(positions: &[[f32; 3]], indices: &[[u32; 3]]) -> Vec<[f32; 3]> {
    let mut sums = vec![Vec3::ZERO; positions.len()];
    for t in indices {
        let [a, b, c] = t.map(|i| Vec3::from(positions[i as usize]));
        let weighted = (b - a).cross(c - a);
        for &i in t {
            sums[i as usize] += weighted;
        }
    }
    sums.into_iter().map(|s| s.normalize_or_zero().to_array()).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn quad() -> (Vec<[f32; 3]>, Vec<[u32; 3]>) {
        // Two triangles of a unit square in z = 0, and a vertex no triangle uses.
        (
            vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [1.0, 1.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
            vec![[0, 1, 2], [0, 2, 3]],
        )
    }

    #[test]
    fn normals_are_area_weighted() {
        // A vertex shared by a small triangle facing +z and a large one facing +y.
        let positions = vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, -3.0], [3.0, 0.0, 0.0]];
        let n = area_weighted_normals(&positions, &[[0, 1, 2], [0, 4, 3]]);
        // Weights 1 (area ½) and 9 (area 4.5): the normal leans 9:1 towards +y.
        let expected = Vec3::new(0.0, 9.0, 1.0).normalize();
        assert!(Vec3::from(n[0]).abs_diff_eq(expected, 1e-6), "{:?}", n[0]);
        assert_eq!(n[2], [0.0, 0.0, 1.0]);
    }

    #[test]
    fn a_mesh_without_normals_gets_them_and_given_ones_are_made_unit() {
        let (p, i) = quad();
        let m = Mesh::new("mesh", p.clone(), None, i.clone()).unwrap();
        assert_eq!(m.normals[1], [0.0, 0.0, 1.0]);
        assert_eq!(m.normals[4], [0.0, 0.0, 0.0], "a vertex in no triangle");
        let m = Mesh::new("mesh", p, Some(vec![[0.0, 0.0, 2.0]; 5]), i).unwrap();
        assert_eq!(m.normals[0], [0.0, 0.0, 1.0]);
    }

    #[test]
    fn bad_arrays_are_refused_by_name() {
        let (p, i) = quad();
        let err = |r: Result<Mesh>| r.unwrap_err().to_string();
        let mut nan = p.clone();
        nan[3][1] = f32::NAN;
        assert!(err(Mesh::new("mesh", nan, None, i.clone())).starts_with("mesh.positions[3]: must be finite"));
        let mut huge = p.clone();
        huge[0][0] = 1e30;
        assert!(err(Mesh::new("mesh", huge, None, i.clone())).starts_with("mesh.positions[0]"));
        assert!(err(Mesh::new("mesh", p.clone(), None, vec![[0, 1, 5]])).starts_with("mesh.indices[0]: [0, 1, 5]"));
        assert!(err(Mesh::new("mesh", p.clone(), Some(vec![[0.0; 3]; 2]), i.clone())).contains("needs one normal"));
        let bad_normal = Some(vec![[f32::INFINITY, 0.0, 0.0]; 5]);
        assert!(err(Mesh::new("mesh", p, bad_normal, i)).starts_with("mesh.normals[0]"));
    }

    #[test]
    fn flat_gives_each_corner_its_face_normal_and_bounds_skip_unused_vertices() {
        let (p, i) = quad();
        let m = Mesh::new("mesh", p, None, i).unwrap();
        let flat = m.flat();
        assert_eq!((flat.positions.len(), flat.indices.len()), (6, 2));
        assert!(flat.normals.iter().all(|n| *n == [0.0, 0.0, 1.0]));
        assert_eq!(m.bounds(), Some((Vec3::ZERO, Vec3::new(1.0, 1.0, 0.0))));
        assert_eq!(Mesh::default().bounds(), None);
    }
}
