//! Wavefront OBJ: every model, triangulated, read by tobj after a check of the text by line,
//! so that what tobj would refuse without saying where (or read into a mesh we then refuse)
//! is told with its line.

use std::io::{BufRead, Read};
use std::str::SplitWhitespace;

use glam::Vec3;

use super::parts::{check_triangles, in_bounds, to_blender, Parts};
use super::{Content, QUOTE_CHARS};
use crate::error::shortened;
use crate::preview::mesh::{area_weighted_normals, MAX_COORDINATE};

/// What the OBJ pre-check calls the elements `v`, `vt` and `vn` lines define.
const OBJ_ELEMENTS: [&str; 3] = ["vertices", "texture coordinates", "normals"];

/// Every model of an OBJ file, triangulated, with corners that share a position and normal
/// sharing a vertex; normals the file lacks are area-weighted per model. Materials are not
/// drawn, so no .mtl is read (a missing one is no error).
pub(super) fn read_obj(bytes: &[u8]) -> Content<Parts> {
    // Names and comments in other encodings must not stop the numbers being read.
    let text = String::from_utf8_lossy(bytes);
    check_obj_lines(&text)?;
    let options = tobj::LoadOptions {
        triangulate: true,
        single_index: true,
        // Blender's importer makes loose vertices and edges of faces with one or two corners,
        // which draw nothing.
        ignore_points: true,
        ignore_lines: true,
    };
    let mut statements = Statements { rest: &text, line: &[], owed_newline: false };
    let (models, _materials) = tobj::load_obj_buf(&mut statements, &options, |_| Err(tobj::LoadError::OpenFileFailed))
        .map_err(|e| format!("not a readable OBJ file: {e}"))?;
    let mut parts = Parts::default();
    for model in models {
        let mesh = model.mesh;
        let triples = |values: &[f32]| -> Vec<[f32; 3]> {
            values.chunks_exact(3).map(|v| to_blender(Vec3::new(v[0], v[1], v[2]))).collect()
        };
        let positions = triples(&mesh.positions);
        let triangles: Vec<[u32; 3]> = mesh.indices.chunks_exact(3).map(|c| [c[0], c[1], c[2]]).collect();
        check_triangles(&triangles, positions.len())?;
        // A model whose corners give normals only in part has them misaligned: computed instead.
        let normals = if mesh.normals.len() == mesh.positions.len() {
            triples(&mesh.normals)
        } else {
            area_weighted_normals(&positions, &triangles)
        };
        parts.push(positions, normals, triangles)?;
    }
    Ok(parts)
}

/// Checks the text by line, as tobj reads it: every `v`, `vt` and `vn` line's numbers (tobj
/// says "position parse error" without a line, and a point the mesh refuses would be named by
/// its vertex number after tobj's reordering), and every face corner's indices as OBJ defines
/// them (from 1, or negative counting back from the last element defined so far): tobj
/// multiplies those unchecked, which overflows on absurd ones.
fn check_obj_lines(text: &str) -> Content<()> {
    let mut defined = [0u64; 3];
    // The largest forward index of each kind and its line, checked once all are defined.
    let mut furthest = [(0u64, 0usize); 3];
    for (line, content) in text.lines().enumerate().map(|(n, l)| (n + 1, l)) {
        let mut words = content.split_whitespace();
        let at_line = |e: String| format!("line {line}: {e}");
        match words.next() {
            Some("v") => {
                check_vertex(words).map_err(at_line)?;
                defined[0] += 1;
            }
            Some("vt") => {
                numbers::<2>(&mut words).ok_or_else(|| at_line("a texture coordinate needs 2 numbers (u v)".into()))?;
                defined[1] += 1;
            }
            Some("vn") => {
                let normal =
                    numbers::<3>(&mut words).ok_or_else(|| at_line("a normal needs 3 numbers (x y z)".into()))?;
                if !Vec3::from(normal).is_finite() {
                    return Err(at_line("a normal's coordinates must be finite".into()));
                }
                defined[2] += 1;
            }
            Some("f") => {
                for corner in words {
                    let not_a_corner = || {
                        let corner = shortened(corner, QUOTE_CHARS);
                        at_line(format!("{corner:?} is not a face corner (v, v/vt, v//vn or v/vt/vn)"))
                    };
                    for (kind, field) in corner.split('/').enumerate() {
                        if kind > 2 || (kind == 0 && field.is_empty()) {
                            return Err(not_a_corner());
                        }
                        if field.is_empty() {
                            continue;
                        }
                        let index: i64 = field.parse().map_err(|_| not_a_corner())?;
                        if index == 0 {
                            return Err(at_line("face index 0 (OBJ counts from 1)".into()));
                        }
                        if index < 0 && index.unsigned_abs() > defined[kind] {
                            return Err(at_line(format!(
                                "face index {index} refers before the first of the {} {} defined so far",
                                defined[kind], OBJ_ELEMENTS[kind]
                            )));
                        }
                        if index > 0 && index as u64 > furthest[kind].0 {
                            furthest[kind] = (index as u64, line);
                        }
                    }
                }
            }
            _ => {}
        }
    }
    for (kind, &(index, line)) in furthest.iter().enumerate() {
        // tobj ignores texture coordinate and normal indices where the file defines none.
        let ignored = kind > 0 && defined[kind] == 0;
        if index > defined[kind] && !ignored {
            return Err(format!(
                "line {line}: face index {index} refers past the last of {} {}",
                defined[kind], OBJ_ELEMENTS[kind]
            ));
        }
    }
    Ok(())
}

/// A `v` line's words after the keyword, as tobj reads them: x y z, then nothing, a w that
/// divides them, or r g b (not drawn). The point they make must be one the mesh accepts.
fn check_vertex(mut words: SplitWhitespace) -> Content<()> {
    let xyz = numbers::<3>(&mut words).ok_or("a vertex needs 3 numbers (x y z)")?;
    let more = words.clone().count();
    let w = match more {
        0 | 3 => 1.0,
        1 => match words.next().map(str::parse::<f32>) {
            Some(Ok(w)) if w != 0.0 => w,
            Some(Ok(_)) => return Err("a vertex's w (its 4th number) is 0".into()),
            _ => return Err("a vertex's w (its 4th number) is not a number".into()),
        },
        _ => return Err(format!("a vertex has x y z, then w or r g b, not {more} more values")),
    };
    if !in_bounds(Vec3::from(xyz) / w) {
        return Err(format!("a vertex's coordinates must be finite and within ±{MAX_COORDINATE:e}"));
    }
    Ok(())
}

/// The next K words as numbers, as tobj reads them; None where one is missing or no number.
fn numbers<const K: usize>(words: &mut SplitWhitespace) -> Option<[f32; K]> {
    let mut values = [0.0; K];
    for value in &mut values {
        *value = words.next()?.parse().ok()?;
    }
    Some(values)
}

/// An OBJ text as tobj is to read it: without `l` (polyline) statements, of which it would
/// make triangles where Blender makes edges, which draw nothing; and without vertex colours,
/// which are not drawn and which tobj indexes as if all vertices had them or none, so that a
/// file colouring some (one model of two) would be refused.
struct Statements<'a> {
    /// The text after the current line.
    rest: &'a str,
    /// What is left of the current line, with its '\n'.
    line: &'a [u8],
    /// Whether a '\n' is owed after `line`, which was cut short of its own.
    owed_newline: bool,
}

impl Read for Statements<'_> {
    fn read(&mut self, out: &mut [u8]) -> std::io::Result<usize> {
        let line = self.fill_buf()?;
        let n = line.len().min(out.len());
        out[..n].copy_from_slice(&line[..n]);
        self.consume(n);
        Ok(n)
    }
}

impl BufRead for Statements<'_> {
    fn fill_buf(&mut self) -> std::io::Result<&[u8]> {
        while self.line.is_empty() {
            if std::mem::take(&mut self.owed_newline) {
                self.line = b"\n";
                break;
            }
            if self.rest.is_empty() {
                break;
            }
            let end = self.rest.find('\n').map_or(self.rest.len(), |i| i + 1);
            let (line, rest) = self.rest.split_at(end);
            self.rest = rest;
            let mut words = line.split_whitespace();
            match (words.next(), words.count()) {
                (Some("l"), _) => {}
                // x y z r g b (check_vertex has read them): the colours left out.
                (Some("v"), 6) => {
                    self.line = &line.as_bytes()[..end_of_words(line, 4)];
                    self.owed_newline = true;
                }
                _ => self.line = line.as_bytes(),
            }
        }
        Ok(self.line)
    }

    fn consume(&mut self, n: usize) {
        self.line = self.line.get(n..).unwrap_or_default();
    }
}

/// Where the first `n` words of `line` end, words split as tobj splits them (at Unicode
/// white space).
fn end_of_words(line: &str, n: usize) -> usize {
    let mut words = 0;
    let mut in_word = false;
    for (i, c) in line.char_indices() {
        if c.is_whitespace() && in_word {
            words += 1;
            if words == n {
                return i;
            }
        }
        in_word = !c.is_whitespace();
    }
    line.len()
}
