//! The painter: a texture from an ordered list of shapes over a background (docs/painting.md).
//! Coverage and colour are computed per pixel in f32/f64; shapes composite with straight-alpha
//! "over" in the painting's working space (sRGB-encoded by default, or linear light).

mod raster;
pub mod spec;

use rayon::prelude::*;

use crate::colour::{encode_srgb, linear_to_srgb8, srgb_to_linear};
use crate::error::Result;
use crate::texture::Texture;
use raster::{Prepared, SphereGrid};
pub use spec::{Interpolation, PaintSpec, Shape, MAX_CANVAS_SIDE, MAX_SHAPES};

/// Rows per parallel band: small enough to balance two cores, large enough that a shape's
/// set-up is shared by many rows.
const BAND_ROWS: usize = 16;

/// A painted texture: `width·height` RGBA pixels, linear light, straight alpha, rows from the
/// top. The background is opaque, so alpha is 1 everywhere.
#[derive(Clone, Debug, PartialEq)]
pub struct Painting {
    pub width: usize,
    pub height: usize,
    pub rgba: Vec<f32>,
}

impl Painting {
    /// The painting as the bake's texture (linear RGB), without a file round trip.
    pub fn to_texture(&self) -> Texture {
        let texels = self.rgba.chunks_exact(4).map(|p| [p[0], p[1], p[2]]).collect();
        Texture::new(self.width, self.height, texels).expect("a painting is finite, non-negative and non-empty")
    }

    /// 8-bit sRGB RGBA, what a PNG of the painting holds.
    pub fn to_srgb8(&self) -> Vec<u8> {
        self.rgba
            .chunks_exact(4)
            .flat_map(|p| [linear_to_srgb8(p[0]), linear_to_srgb8(p[1]), linear_to_srgb8(p[2]), (p[3].clamp(0.0, 1.0) * 255.0 + 0.5) as u8])
            .collect()
    }
}

/// One placement of a shape: a shape crossing the left or right edge is placed again one
/// canvas width over, so it wraps around the sphere's seam (u wraps).
struct Instance {
    shape: usize,
    /// Shape x = canvas x − dx.
    dx: f64,
    cols: (usize, usize),
    rows: (usize, usize),
}

fn instances(prepared: &[Prepared], width: usize, height: usize) -> Vec<Instance> {
    let (w, h) = (width as f64, height as f64);
    let mut out = Vec::new();
    for (i, p) in prepared.iter().enumerate() {
        let rows = (p.y0.max(0.0).floor() as usize, p.y1.min(h).ceil().max(0.0) as usize);
        if rows.0 >= rows.1 {
            continue;
        }
        let shifts: &[f64] = if p.x1 - p.x0 >= w { &[0.0] } else { &[-1.0, 0.0, 1.0] };
        for k in shifts {
            let dx = k * w;
            let (x0, x1) = ((p.x0 + dx).max(0.0), (p.x1 + dx).min(w));
            if x0 < x1 {
                out.push(Instance { shape: i, dx, cols: (x0.floor() as usize, x1.ceil() as usize), rows });
            }
        }
    }
    out
}

/// Paint a validated (or to be validated) painting; the image background, if any, is loaded
/// and resampled here.
pub fn paint(spec: &PaintSpec) -> Result<Painting> {
    spec.validate("")?;
    let (width, height) = (spec.width as usize, spec.height as usize);
    let srgb = spec.interpolation == Interpolation::Srgb;
    let encode_one = |v: f32| if srgb { encode_srgb(v) } else { v };
    let encode = |c: [f64; 3]| c.map(|v| encode_one(v as f32));

    let mut canvas: Vec<[f32; 3]> = match &spec.image {
        Some(path) => resample(&Texture::load(path)?, width, height).into_iter().map(|t| t.map(encode_one)).collect(),
        None => vec![encode(spec.background); width * height],
    };

    let prepared: Vec<Prepared> = spec.shapes.iter().filter_map(|s| Prepared::new(s, width, height, &encode)).collect();
    let placed = instances(&prepared, width, height);
    let bands = height.div_ceil(BAND_ROWS);
    let mut per_band: Vec<Vec<u32>> = vec![Vec::new(); bands];
    for (i, inst) in placed.iter().enumerate() {
        for band in per_band.iter_mut().take((inst.rows.1 - 1) / BAND_ROWS + 1).skip(inst.rows.0 / BAND_ROWS) {
            band.push(i as u32);
        }
    }
    let grid = SphereGrid::new(width, height);

    canvas.par_chunks_mut(BAND_ROWS * width).zip(per_band.par_iter()).enumerate().for_each(|(b, (band, list))| {
        let first = b * BAND_ROWS;
        let last = first + band.len() / width;
        for &i in list {
            let inst = &placed[i as usize];
            let shape = &prepared[inst.shape];
            for row in inst.rows.0.max(first)..inst.rows.1.min(last) {
                let y = row as f64 + 0.5;
                let line = &mut band[(row - first) * width..(row - first + 1) * width];
                for col in inst.cols.0..inst.cols.1 {
                    let (alpha, colour) = shape.eval(col as f64 + 0.5 - inst.dx, y, col, row, &grid);
                    if alpha > 0.0 {
                        let px = &mut line[col];
                        for k in 0..3 {
                            px[k] += (colour[k] - px[k]) * alpha;
                        }
                    }
                }
            }
        }
    });

    let decode = |v: f32| if srgb { srgb_to_linear(v) } else { v };
    let rgba = canvas.iter().flat_map(|p| [decode(p[0]), decode(p[1]), decode(p[2]), 1.0]).collect();
    Ok(Painting { width, height, rgba })
}

/// A texture resampled to `width`×`height` in linear light with a triangle filter whose
/// support widens when shrinking (an area average, not nearest).
fn resample(texture: &Texture, width: usize, height: usize) -> Vec<[f32; 3]> {
    if texture.width == width && texture.height == height {
        return texture.texels.clone();
    }
    let flat: Vec<f32> = texture.texels.iter().flatten().cloned().collect();
    let source = image::Rgb32FImage::from_raw(texture.width as u32, texture.height as u32, flat)
        .expect("a texture holds width·height texels");
    let resized = image::imageops::resize(&source, width as u32, height as u32, image::imageops::FilterType::Triangle);
    resized.pixels().map(|p| p.0.map(|v| v.max(0.0))).collect()
}
