//! The bounds a recipe, a painting and the files written are held to, in one place: the
//! schema's words (`schema`), the checks (`validate`), the recipe, the painting, the texture
//! and the file writers all read them from here.

/// The largest finite half float; brighter values are clamped to it in half-float files.
pub const HALF_MAX: f32 = 65504.0;
/// Side of the square matcap, in pixels.
pub const MAX_SIZE: u32 = 8192;
/// Sub-samples per axis of a fixed k×k.
pub const MAX_SAMPLES: u32 = 16;
pub const MAX_LIGHTS: usize = 16;
/// Upper bound of colours, intensities and coefficients: far into HDR (Blender's brightest
/// bundled matcap peaks near 158) while products of them stay finite in f32.
pub const MAX_LEVEL: f64 = 1.0e4;
pub const MAX_SHININESS: f64 = 1.0e6;
/// Bound on angles (degrees), point-light coordinates and canvas coordinates, so f32 stays
/// exact enough.
pub const MAX_COORDINATE: f64 = 1.0e6;
/// How far inside the sphere's surface (radius 1) a point light may be and still count as on
/// it: a position meant to be on the surface and stored rounded (Blender's float properties)
/// may fall short of it by about 10⁻⁷.
pub const ON_THE_SURFACE: f64 = 1.0e-6;
/// Width and height of a painted canvas.
pub const MAX_CANVAS_SIDE: u32 = 8192;
pub const MAX_SHAPES: usize = 100_000;
/// The canvas pixels a painting's shapes may cover in all (each shape's box on the canvas,
/// summed): seconds of painting, where 100,000 soft circles of radius 3000 on an 8192² canvas
/// would be 3.6·10¹² (hours); 100 of them are 3.6·10⁹ (docs/reliability.md#scale has the
/// times).
pub const MAX_PAINTED_PIXELS: u64 = 1 << 33;
/// Largest recipe file read: a painting of `MAX_SHAPES` triangles, every field written out,
/// fits with room.
pub const MAX_RECIPE_FILE_BYTES: u64 = 64 << 20;
/// The samples a mesh preview's triangles may cover in all (each triangle's box on the
/// supersampled screen, summed): what the rasteriser steps through in seconds (8,192
/// full-screen faces at 1024²). 200,000 such faces at 512² would be 5.2·10¹⁰, six times as
/// many; the largest documented previews cover far less: a framed sphere at 4096² and 8×8
/// samples 1.3·10⁹ (docs/reliability.md#scale has the times).
pub const MAX_DRAWN_SAMPLES: u64 = 1 << 33;
/// The entries of a mesh preview's band lists (each triangle once for each band of rows its
/// box meets), 4 bytes each: 1 GiB, room for a mesh of the most triangles (`MAX_ELEMENTS`)
/// twice over, and seconds of rasterising the triangles' set-ups. A million full-height slivers
/// at 8192² would be 10⁹ (4 GiB).
pub const MAX_BINNED_TRIANGLES: u64 = 1 << 28;
/// Cells of a contact sheet: 64×64 of them, each a decoded matcap.
pub const MAX_SHEET_CELLS: usize = 4096;
