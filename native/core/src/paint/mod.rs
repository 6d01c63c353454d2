//! The painter: a texture from an ordered list of shapes over a background (docs/painting.md).
//! Coverage and colour are computed per pixel in f32/f64; shapes composite with straight-alpha
//! "over" in the painting's working space (sRGB-encoded by default, or linear light).

mod band;
mod raster;
#[cfg(test)]
mod reference_painter;
pub mod spec;
#[cfg(test)]
mod tests;

use std::ops::Range;

use multiversion::multiversion;
use rayon::prelude::*;

use crate::colour::{encode_srgb, linear_to_srgb8, SrgbDecoder};
use crate::error::{Error, Result};
use crate::job::Job;
use crate::limits::MAX_PAINTED_PIXELS;
use crate::texture::{Texture, MAX_TEXEL};
use band::Band;
use raster::{Prepared, SphereGrid};
pub use spec::{Interpolation, PaintSpec, Shape};

/// Rows per parallel band: small enough to balance two cores, large enough that a shape's
/// set-up is shared by many rows.
const BAND_ROWS: usize = 8;

/// A painted texture: `width·height` RGBA pixels, linear light, straight alpha, rows from the
/// top. The background is opaque, so alpha is 1 everywhere.
#[derive(Clone, Debug, PartialEq)]
pub struct Painting {
    pub width: usize,
    pub height: usize,
    pub rgba: Vec<f32>,
}

impl Painting {
    /// The painting as the bake's texture (linear RGB), without a file round trip. (Colours
    /// and image backgrounds are bounded by MAX_TEXEL; the clamp only takes off what an sRGB
    /// round trip may add.)
    pub fn to_texture(&self) -> Texture {
        let texels = self.rgba.chunks_exact(4).map(|p| [p[0], p[1], p[2]].map(|v| v.min(MAX_TEXEL))).collect();
        Texture::new(self.width, self.height, texels)
            .expect("a painting is finite, non-negative, bounded and non-empty")
    }

    /// 8-bit sRGB RGBA, what a PNG of the painting holds.
    pub fn to_srgb8(&self) -> Vec<u8> {
        let mut codes = vec![0u8; self.rgba.len()];
        codes.par_chunks_mut(4 * self.width).zip(self.rgba.par_chunks(4 * self.width)).for_each(|(codes, row)| {
            for (code, p) in codes.chunks_exact_mut(4).zip(row.chunks_exact(4)) {
                code.copy_from_slice(&[
                    linear_to_srgb8(p[0]),
                    linear_to_srgb8(p[1]),
                    linear_to_srgb8(p[2]),
                    (p[3].clamp(0.0, 1.0) * 255.0 + 0.5) as u8,
                ]);
            }
        });
        codes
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
        // Shapes repeat every canvas width, whatever the multiple: the copy whose left edge
        // is in [0, w) and the one a width to its left, which brings back what passes the
        // right edge. A shape wider than the canvas (only planar ones can be) is clipped, not
        // wrapped: the copy whose centre is on the canvas.
        // (The slack keeps a shape exactly one width wide, a cap, wrapped despite rounding.)
        let (base, shifts): (f64, &[f64]) = if p.x1 - p.x0 > w * (1.0 + 1e-9) {
            (-((p.x0 + p.x1) / (2.0 * w)).floor() * w, &[0.0])
        } else {
            (-(p.x0 / w).floor() * w, &[0.0, -1.0])
        };
        for k in shifts {
            let dx = base + k * w;
            let (x0, x1) = ((p.x0 + dx).max(0.0), (p.x1 + dx).min(w));
            if x0 < x1 {
                out.push(Instance { shape: i, dx, cols: (x0.floor() as usize, x1.ceil() as usize), rows });
            }
        }
    }
    out
}

impl Instance {
    /// The canvas columns whose pixel centres are in [x0, x1) of shape x, within the
    /// placement's columns: column c when x0 ≤ c + ½ − dx < x1.
    fn columns(&self, (x0, x1): (f64, f64)) -> Range<usize> {
        let c0 = (x0 + self.dx - 0.5).ceil().max(self.cols.0 as f64) as usize;
        let c1 = (x1 + self.dx - 0.5).ceil().min(self.cols.1 as f64).max(0.0) as usize;
        c0..c1.max(c0)
    }
}

/// A painting ready for its bands: the canvas, its working space and background, and the
/// shapes prepared, placed and listed by the bands they touch.
struct Plan {
    width: usize,
    height: usize,
    srgb: bool,
    /// The background colour, encoded; or the image's texels resampled to the canvas, still
    /// linear (each band encodes its own).
    background: [f32; 3],
    image: Option<Vec<[f32; 3]>>,
    prepared: Vec<Prepared>,
    placed: Vec<Instance>,
    /// Each band's placements, in painting order.
    per_band: Vec<Vec<u32>>,
    grid: SphereGrid,
}

impl Plan {
    /// The plan of a validated painting; its image background, if any, is loaded and
    /// resampled here.
    fn new(spec: &PaintSpec) -> Result<Plan> {
        let (width, height) = (spec.width as usize, spec.height as usize);
        let srgb = spec.interpolation == Interpolation::Srgb;
        let encode = |c: [f64; 3]| c.map(|v| encode_in(srgb, v as f32));
        let image = match &spec.image {
            Some(path) => Some(resample(&*Texture::cached(path)?, width, height)),
            None => None,
        };
        let prepared: Vec<Prepared> =
            spec.shapes.iter().filter_map(|s| Prepared::new(s, width, height, &encode)).collect();
        let placed = instances(&prepared, width, height);
        let covered: u64 = placed
            .iter()
            .map(|p| ((p.cols.1 - p.cols.0) * (p.rows.1 - p.rows.0)) as u64 * prepared[p.shape].cost_per_pixel())
            .sum();
        if covered > MAX_PAINTED_PIXELS {
            return Err(Error::invalid(
                "shapes",
                format!(
                    "cover {:.1} billion canvas pixels in all (each shape's box on the canvas, summed; a soft \
                     circle's counted twice, a soft sphere circle's four times); at most {:.1} billion can be \
                     painted: use fewer or smaller shapes, or a smaller canvas",
                    covered as f64 / 1e9,
                    MAX_PAINTED_PIXELS as f64 / 1e9
                ),
            ));
        }
        let mut per_band: Vec<Vec<u32>> = vec![Vec::new(); height.div_ceil(BAND_ROWS)];
        for (i, inst) in placed.iter().enumerate() {
            for band in per_band.iter_mut().take((inst.rows.1 - 1) / BAND_ROWS + 1).skip(inst.rows.0 / BAND_ROWS) {
                band.push(i as u32);
            }
        }
        let background = encode(spec.background);
        Ok(Plan {
            width,
            height,
            srgb,
            background,
            image,
            prepared,
            placed,
            per_band,
            grid: SphereGrid::new(width, height),
        })
    }

    /// The canvas rows of band `b`.
    fn rows(&self, b: usize) -> Range<usize> {
        b * BAND_ROWS..((b + 1) * BAND_ROWS).min(self.height)
    }

    /// Start band `b` at the background.
    fn fill(&self, band: &mut Band, b: usize) {
        let rows = self.rows(b);
        match &self.image {
            Some(texels) => {
                band.fill_from(&texels[rows.start * self.width..rows.end * self.width], |v| encode_in(self.srgb, v))
            }
            None => band.fill(rows.len(), self.background),
        }
    }
}

/// Paint band `b`'s placements of `plan` over it, in order. Compiled per vector extension and
/// picked at run time, as the bake's fast path is: the shapes' f64 loops vectorise four wide
/// with AVX2, where with the baseline's SSE2 the compiler leaves the heaviest (caps) scalar.
/// The operations are the same IEEE ones on every target (Rust never fuses a multiply and an
/// add), so the output is too. (No AVX-512 build: it measured slower here than AVX2, for a
/// few shapes and for many.)
/// Once `job` is cancelled the shapes left are skipped.
#[multiversion(targets("x86_64+avx2+fma", "aarch64+neon"))]
fn paint_shapes(plan: &Plan, band: &mut Band, b: usize, job: &Job) {
    for &i in &plan.per_band[b] {
        if job.is_cancelled() {
            return;
        }
        let inst = &plan.placed[i as usize];
        paint_instance(band, inst, &plan.prepared[inst.shape], plan.rows(b), &plan.grid);
    }
}

/// A linear value in the working space: sRGB-encoded (`srgb`) or as it is.
fn encode_in(srgb: bool, v: f32) -> f32 {
    if srgb {
        encode_srgb(v)
    } else {
        v
    }
}

/// Paint one placed shape over the canvas rows `rows` held by `band`, on each row's exact
/// span; where the shape is flat (one colour at one alpha) it is composited as such.
#[inline(always)]
fn paint_instance(band: &mut Band, inst: &Instance, shape: &Prepared, rows: Range<usize>, grid: &SphereGrid) {
    for row in inst.rows.0.max(rows.start)..inst.rows.1.min(rows.end) {
        let y = row as f64 + 0.5;
        let Some(span) = shape.row_span(y, row, grid) else { continue };
        let cols = inst.columns(span);
        // A column of slack each side of the flat run's estimate, which is checked exactly.
        let flat = shape
            .flat_span(row, grid)
            .map(|flat| inst.columns(flat))
            .map(|f| (f.start + 1).max(cols.start)..(f.end.saturating_sub(1)).min(cols.end));
        let (shaded, flat) = match flat {
            Some(flat) if flat.start < flat.end && shape.is_flat(flat.clone(), row, grid) => {
                ([cols.start..flat.start, flat.end..cols.end], Some(flat))
            }
            _ => ([cols, 0..0], None),
        };
        let at = row - rows.start;
        for part in shaded.into_iter().filter(|part| !part.is_empty()) {
            shape.paint_span(band.span(at, part.clone()), part, inst.dx, y, row, grid);
        }
        if let Some(flat) = flat {
            band.span(at, flat).over_all(shape.flat_pixel());
        }
    }
}

/// Paint a validated (or to be validated) painting; the image background, if any, is loaded
/// and resampled here.
pub fn paint(spec: &PaintSpec) -> Result<Painting> {
    paint_cancellable(spec, &Job::default())
}

/// `paint` as `job`'s work: a unit of progress a band of rows, `Error::Cancelled` once it is
/// cancelled (within a shape's time on each thread).
pub fn paint_cancellable(spec: &PaintSpec, job: &Job) -> Result<Painting> {
    spec.validate(&crate::validate::At::root(""))?;
    let plan = Plan::new(spec)?;
    job.expect(plan.per_band.len() as u64);
    let decoder = plan.srgb.then(SrgbDecoder::new);
    // Allocated, not zeroed: the bands write each value once (an 8 MB memset would otherwise
    // come first, on one thread).
    let (width, len) = (plan.width, plan.width * plan.height * 4);
    let mut canvas = Vec::with_capacity(len);
    let bands = canvas.spare_capacity_mut()[..len].par_chunks_mut(BAND_ROWS * width * 4).enumerate();
    bands.for_each_init(
        || Band::new(width, BAND_ROWS),
        |band, (b, out)| {
            if job.is_cancelled() {
                return;
            }
            plan.fill(band, b);
            paint_shapes(&plan, band, b, job);
            band.write_rgba(out, decoder.as_ref());
            job.advance(1);
        },
    );
    // A cancelled painting skipped bands: the canvas is dropped unset.
    job.check()?;
    // SAFETY: the bands tile the first `len` values, and `write_rgba` wrote every value of
    // its band (none was skipped: the job was not cancelled).
    unsafe { canvas.set_len(len) };
    Ok(Painting { width, height: plan.height, rgba: canvas })
}

/// A texture resampled to `width`×`height` in linear light with a triangle filter whose
/// support widens when shrinking (an area average, not nearest). Columns wrap, as u does on
/// the sphere; rows clamp, as v does. Values are not clamped: HDR backgrounds stay HDR.
fn resample(texture: &Texture, width: usize, height: usize) -> Vec<[f32; 3]> {
    if texture.width == width && texture.height == height {
        return texture.texels.clone();
    }
    let (columns, rows) = (tent_taps(texture.width, width, true), tent_taps(texture.height, height, false));
    let mut across = vec![[0.0f32; 3]; texture.height * width];
    across.par_chunks_mut(width).zip(texture.texels.par_chunks(texture.width)).for_each(|(out, source)| {
        for (px, taps) in out.iter_mut().zip(&columns) {
            *px = weighted_sum(taps.iter().map(|&(i, w)| (source[i], w)));
        }
    });
    let mut out = vec![[0.0f32; 3]; width * height];
    out.par_chunks_mut(width).zip(rows.par_iter()).for_each(|(line, taps)| {
        for (x, px) in line.iter_mut().enumerate() {
            *px = weighted_sum(taps.iter().map(|&(i, w)| (across[i * width + x], w)));
        }
    });
    out
}

fn weighted_sum(taps: impl Iterator<Item = ([f32; 3], f32)>) -> [f32; 3] {
    taps.fold([0.0; 3], |sum, (c, w)| [sum[0] + c[0] * w, sum[1] + c[1] * w, sum[2] + c[2] * w])
}

/// For each of `to` samples along an axis of `from` texels (centres at i + ½), the texels and
/// normalised weights of a tent filter as wide as the larger of one texel and one sample;
/// indices past the ends wrap (`wrap`) or clamp.
fn tent_taps(from: usize, to: usize, wrap: bool) -> Vec<Vec<(usize, f32)>> {
    let scale = from as f64 / to as f64;
    let reach = scale.max(1.0);
    (0..to)
        .map(|j| {
            let centre = (j as f64 + 0.5) * scale;
            let first = (centre - reach - 0.5).floor() as i64;
            let last = (centre + reach - 0.5).ceil() as i64;
            let mut taps: Vec<(usize, f64)> = (first..=last)
                .filter_map(|i| {
                    let w = 1.0 - ((i as f64 + 0.5 - centre) / reach).abs();
                    let index = if wrap { i.rem_euclid(from as i64) } else { i.clamp(0, from as i64 - 1) };
                    (w > 0.0).then_some((index as usize, w))
                })
                .collect();
            let total: f64 = taps.iter().map(|t| t.1).sum();
            taps.iter_mut().for_each(|t| t.1 /= total);
            taps.into_iter().map(|(i, w)| (i, w as f32)).collect()
        })
        .collect()
}
