//! The bounds a recipe and a painting are held to, in one place: the schema's words
//! (`schema`), the checks (`validate`), the recipe and the painting all read them from here.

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
/// Width and height of a painted canvas.
pub const MAX_CANVAS_SIDE: u32 = 8192;
pub const MAX_SHAPES: usize = 100_000;
/// The canvas pixels a painting's shapes may cover in all (each shape's box on the canvas,
/// summed): about 10 s of painting on two cores. 100,000 soft circles of radius 3000 on an
/// 8192² canvas would be 3.6·10¹² (hours); 100 of them, 3.6·10⁹, paint in 3.7 s
/// (docs/reliability.md, "Scale").
pub const MAX_PAINTED_PIXELS: u64 = 1 << 33;
