//! The painter: a texture from an ordered list of shapes over a background (docs/painting.md).
//! Coverage and colour are computed per pixel in f32/f64; shapes composite with straight-alpha
//! "over" in the painting's working space (sRGB-encoded by default, or linear light).

mod band;
#[cfg(test)]
mod plain;
mod raster;
pub mod spec;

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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::colour::{encode_srgb, srgb_to_linear};
    use crate::limits::MAX_SHAPES;

    fn canvas(width: u32, height: u32, interpolation: Interpolation, shapes: Vec<Shape>) -> PaintSpec {
        PaintSpec { width, height, background: [0.0; 3], interpolation, image: None, shapes }
    }

    fn px(p: &Painting, x: usize, y: usize) -> [f32; 3] {
        let i = (y * p.width + x) * 4;
        [p.rgba[i], p.rgba[i + 1], p.rgba[i + 2]]
    }

    fn circle(center: [f64; 2], radius: f64, color: [f64; 3]) -> Shape {
        Shape::Circle { center, radius, color, edge_color: None, softness: 0.0, opacity: 1.0 }
    }

    #[test]
    fn a_painting_that_would_take_hours_is_refused_naming_its_shapes() {
        let big =
            |n: usize| canvas(8192, 8192, Interpolation::Srgb, vec![circle([4096.0, 4096.0], 3000.0, [1.0; 3]); n]);
        let e = paint(&big(100_000)).unwrap_err().to_string();
        // Each box is 6,002 pixels square (a pixel of antialiasing each side).
        assert!(e.starts_with("shapes: cover 3602.4 billion canvas pixels in all"), "{e}");
        assert!(e.contains("at most 8.6 billion can be painted"), "{e}");
        // Soft sphere circles cost four times a hard shape's pixel: 128 hemispheres (4.3 billion
        // box pixels) took far longer than the bound means to allow when counted as hard shapes.
        let caps = (0..128)
            .map(|_| Shape::SphereCircle {
                longitude: 0.0,
                latitude: 90.0,
                angular_radius: 90.0,
                color: [1.0; 3],
                edge_color: None,
                softness: 0.5,
                opacity: 0.5,
            })
            .collect();
        let e = paint(&canvas(8192, 8192, Interpolation::Srgb, caps)).unwrap_err().to_string();
        assert!(e.starts_with("shapes: cover 17.2 billion canvas pixels in all"), "{e}");
        // Just under the bound: planned, then cancelled before a band is painted.
        let job = Job::default();
        job.cancel();
        assert!(matches!(paint_cancellable(&big(238), &job), Err(Error::Cancelled)));
        assert!(matches!(paint(&big(239)), Err(Error::Invalid { .. })));
    }

    #[test]
    fn a_painting_counts_its_bands_and_a_cancelled_one_stops() {
        let spec = canvas(64, 40, Interpolation::Srgb, vec![circle([20.0, 20.0], 10.0, [1.0, 0.0, 0.0])]);
        let job = Job::default();
        assert_eq!(paint_cancellable(&spec, &job).unwrap(), paint(&spec).unwrap());
        assert_eq!(job.progress(), 1.0);
        let heavy = canvas(8192, 8192, Interpolation::Srgb, vec![circle([4096.0, 4096.0], 3000.0, [1.0; 3]); 100]);
        let job = Job::default();
        let outcome = std::thread::scope(|s| {
            let painting = s.spawn(|| paint_cancellable(&heavy, &job));
            while job.progress() == 0.0 {
                std::thread::yield_now();
            }
            job.cancel();
            painting.join().unwrap()
        });
        assert!(matches!(outcome, Err(Error::Cancelled)));
        assert!(job.progress() < 0.5, "stopped after {} of the bands", job.progress());
    }

    #[test]
    fn gouraud_matches_barycentric_interpolation_in_either_space() {
        let points = [[10.0, 10.0], [200.0, 30.0], [60.0, 180.0]];
        let colors = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.2, 1.0]];
        for interpolation in [Interpolation::Srgb, Interpolation::Linear] {
            let p = paint(&canvas(256, 256, interpolation, vec![Shape::Triangle { points, colors, opacity: 1.0 }]))
                .unwrap();
            for (w0, w1) in [(0.6, 0.2), (0.2, 0.6), (0.34, 0.33), (0.1, 0.1), (0.5, 0.45)] {
                let w = [w0, w1, 1.0 - w0 - w1];
                let x = w[0] * points[0][0] + w[1] * points[1][0] + w[2] * points[2][0];
                let y = w[0] * points[0][1] + w[1] * points[1][1] + w[2] * points[2][1];
                // The pixel whose centre is nearest; its own barycentric weights.
                let (cx, cy) = ((x - 0.5).round(), (y - 0.5).round());
                let (fx, fy) = (cx + 0.5, cy + 0.5);
                let area = |a: [f64; 2], b: [f64; 2], c: [f64; 2]| {
                    (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])
                };
                let total = area(points[0], points[1], points[2]);
                let q = [fx, fy];
                let bw = [
                    area(q, points[1], points[2]) / total,
                    area(points[0], q, points[2]) / total,
                    area(points[0], points[1], q) / total,
                ];
                let got = px(&p, cx as usize, cy as usize);
                for k in 0..3 {
                    let want = match interpolation {
                        Interpolation::Linear => (0..3).map(|i| bw[i] * colors[i][k]).sum::<f64>() as f32,
                        Interpolation::Srgb => {
                            let e: f64 = (0..3).map(|i| bw[i] * encode_srgb(colors[i][k] as f32) as f64).sum();
                            srgb_to_linear(e as f32)
                        }
                    };
                    let got_code = encode_srgb(got[k]) * 255.0;
                    let want_code = encode_srgb(want) * 255.0;
                    assert!(
                        (got_code - want_code).abs() <= 1.0,
                        "{interpolation:?} w={w:?} ch{k}: {got_code} vs {want_code}"
                    );
                }
            }
        }
    }

    #[test]
    fn edge_coverage_rises_monotonically_across_an_edge() {
        // A slanted edge; walk a row from outside to inside (linear space: value = coverage).
        let tri = Shape::Triangle {
            points: [[0.0, -20.0], [130.0, 120.0], [200.0, -10.0]],
            colors: [[1.0; 3]; 3],
            opacity: 1.0,
        };
        let p = paint(&canvas(128, 64, Interpolation::Linear, vec![tri])).unwrap();
        for y in [5, 20, 40] {
            let row: Vec<f32> = (0..60).map(|x| px(&p, x, y)[0]).collect();
            // (Barycentric weights sum to 1 within an ulp: 1e-6 of slack.)
            assert!(row.windows(2).all(|w| w[1] >= w[0] - 1e-6), "row {y}: {row:?}");
            assert_eq!(row[0], 0.0);
            assert!((row[59] - 1.0).abs() < 1e-6);
            assert!(row.iter().any(|v| *v > 0.05 && *v < 0.95), "anti-aliased, not a hard step");
        }
    }

    #[test]
    fn circle_softness_follows_the_documented_profile() {
        let (r, s) = (30.0, 0.5);
        let shape = Shape::Circle {
            center: [64.0, 32.0],
            radius: r,
            color: [1.0; 3],
            edge_color: None,
            softness: s,
            opacity: 1.0,
        };
        let p = paint(&canvas(128, 64, Interpolation::Linear, vec![shape])).unwrap();
        for x in 64..100 {
            let d = (x as f64 + 0.5 - 64.0).hypot(32.5 - 32.0);
            let t = ((r - d) / (s * r)).clamp(0.0, 1.0);
            let want = (0.5 + r - d).clamp(0.0, 1.0) * t * t * (3.0 - 2.0 * t);
            assert!((px(&p, x, 32)[0] as f64 - want).abs() < 1e-5, "x = {x}");
        }
    }

    #[test]
    fn circle_colour_goes_from_centre_to_edge_colour() {
        let shape = Shape::Circle {
            center: [64.0, 64.0],
            radius: 40.0,
            color: [1.0, 0.0, 0.0],
            edge_color: Some([0.0, 0.0, 1.0]),
            softness: 0.0,
            opacity: 1.0,
        };
        let p = paint(&canvas(128, 128, Interpolation::Linear, vec![shape])).unwrap();
        let at = px(&p, 64 + 19, 63); // d = 20 from the centre: halfway
        let d = (19.5f64).hypot(0.5) / 40.0;
        assert!((at[0] as f64 - (1.0 - d)).abs() < 1e-5 && (at[2] as f64 - d).abs() < 1e-5);
    }

    #[test]
    fn opacity_composites_over_in_the_working_space() {
        let red =
            Shape::Point { position: [8.0, 8.0], size: 10.0, color: [1.0, 0.0, 0.0], round: false, opacity: 0.25 };
        for interpolation in [Interpolation::Linear, Interpolation::Srgb] {
            let spec = PaintSpec { background: [0.0, 0.0, 0.5], ..canvas(16, 16, interpolation, vec![red.clone()]) };
            let got = px(&paint(&spec).unwrap(), 8, 8);
            let want = match interpolation {
                Interpolation::Linear => [0.25, 0.0, 0.375],
                Interpolation::Srgb => [srgb_to_linear(0.25), 0.0, srgb_to_linear(0.75 * encode_srgb(0.5))],
            };
            for k in 0..3 {
                assert!((got[k] - want[k]).abs() < 1e-6, "{interpolation:?}: {got:?} vs {want:?}");
            }
        }
    }

    #[test]
    fn shapes_wrap_across_the_left_and_right_edges() {
        let p = paint(&canvas(64, 32, Interpolation::Linear, vec![circle([0.0, 16.0], 6.0, [1.0; 3])])).unwrap();
        for dx in 0..6 {
            assert_eq!(px(&p, dx, 16), px(&p, 63 - dx, 16), "mirror pair {dx}");
        }
        assert_eq!(px(&p, 0, 16)[0], 1.0);
        assert_eq!(px(&p, 32, 16)[0], 0.0);
    }

    #[test]
    fn degenerate_shapes_draw_nothing() {
        let shapes = vec![
            Shape::Triangle { points: [[1.0, 1.0], [10.0, 10.0], [20.0, 20.0]], colors: [[1.0; 3]; 3], opacity: 1.0 },
            circle([16.0, 16.0], 0.0, [1.0; 3]),
            Shape::Point { position: [5.0, 5.0], size: 0.0, color: [1.0; 3], round: true, opacity: 1.0 },
            Shape::SphereCircle {
                longitude: 0.0,
                latitude: 0.0,
                angular_radius: 0.0,
                color: [1.0; 3],
                edge_color: None,
                softness: 0.0,
                opacity: 1.0,
            },
            circle([16.0, 16.0], 5.0, [1.0; 3]).with_opacity(0.0),
        ];
        let p = paint(&canvas(32, 32, Interpolation::Srgb, shapes)).unwrap();
        assert!(p.rgba.chunks(4).all(|c| c[..3] == [0.0; 3] && c[3] == 1.0));
    }

    impl Shape {
        fn with_opacity(self, o: f64) -> Shape {
            match self {
                Shape::Circle { center, radius, color, edge_color, softness, .. } => {
                    Shape::Circle { center, radius, color, edge_color, softness, opacity: o }
                }
                other => other,
            }
        }
    }

    #[test]
    fn bad_values_name_the_shape_and_field() {
        let err = |spec: PaintSpec| paint(&spec).unwrap_err().to_string();
        let nan = circle([f64::NAN, 1.0], 3.0, [1.0; 3]);
        assert!(err(canvas(8, 8, Interpolation::Srgb, vec![circle([1.0, 1.0], 2.0, [1.0; 3]), nan]))
            .starts_with("shapes[1].center[0]: must be a finite"));
        let inf = Shape::Triangle {
            points: [[0.0, 0.0], [1.0, f64::INFINITY], [2.0, 0.0]],
            colors: [[1.0; 3]; 3],
            opacity: 1.0,
        };
        assert!(err(canvas(8, 8, Interpolation::Srgb, vec![inf])).starts_with("shapes[0].points[1][1]: "));
        assert!(err(canvas(0, 0, Interpolation::Srgb, vec![]))
            .starts_with("width: must be a whole number between 1 and 8192 (got 0)"));
        assert!(err(canvas(8, 9000, Interpolation::Srgb, vec![])).starts_with("height: "));
        let soft = Shape::Circle {
            center: [1.0, 1.0],
            radius: 1.0,
            color: [1.0; 3],
            edge_color: None,
            softness: 2.0,
            opacity: 1.0,
        };
        assert!(err(canvas(8, 8, Interpolation::Srgb, vec![soft])).starts_with("shapes[0].softness: "));
        let lat = Shape::SphereCircle {
            longitude: 0.0,
            latitude: 95.0,
            angular_radius: 1.0,
            color: [1.0; 3],
            edge_color: None,
            softness: 0.0,
            opacity: 1.0,
        };
        assert!(err(canvas(8, 8, Interpolation::Srgb, vec![lat])).starts_with("shapes[0].latitude: "));
        let too_many = vec![circle([1.0, 1.0], 1.0, [1.0; 3]); MAX_SHAPES + 1];
        assert!(err(canvas(8, 8, Interpolation::Srgb, too_many)).starts_with("shapes: at most 100000"));
        let json = serde_json::json!({"shapes": [{"type": "circle", "center": [1, 1]}, {"type": "blob"}]});
        let e = PaintSpec::from_value(json).unwrap_err().to_string();
        assert!(e.starts_with("shapes[1].type: ") && e.contains("blob"), "{e}");
        let json = serde_json::json!({"shapes": [{"type": "point", "position": [1, 1], "colour": [1, 0, 0]}]});
        let e = PaintSpec::from_value(json).unwrap_err().to_string();
        assert!(e.starts_with("shapes[0].colour: unknown field (did you mean \"color\"?)"), "{e}");
    }

    #[test]
    fn the_most_shapes_allowed_still_paint() {
        let shapes =
            (0..MAX_SHAPES).map(|i| circle([(i % 256) as f64, (i / 256 % 128) as f64], 1.5, [1.0, 0.5, 0.0])).collect();
        let p = paint(&canvas(256, 128, Interpolation::Srgb, shapes)).unwrap();
        assert!(p.rgba.iter().all(|v| v.is_finite()));
    }

    #[test]
    fn bit_identical_at_every_thread_count() {
        let shapes: Vec<Shape> = (0..300)
            .map(|i| {
                let f = i as f64;
                match i % 4 {
                    0 => circle([(f * 37.0) % 300.0, (f * 11.0) % 150.0], 5.0 + f % 20.0, [f % 3.0 / 3.0, 0.5, 1.0]),
                    1 => Shape::Triangle {
                        points: [[f % 290.0, f % 140.0], [(f * 3.0) % 300.0, 5.0], [40.0, (f * 7.0) % 150.0]],
                        colors: [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
                        opacity: 0.7,
                    },
                    2 => Shape::Point {
                        position: [(f * 13.0) % 300.0, (f * 5.0) % 150.0],
                        size: 6.0,
                        color: [0.2, 0.9, 0.4],
                        round: i % 8 == 2,
                        opacity: 0.9,
                    },
                    _ => Shape::SphereCircle {
                        longitude: f * 7.0,
                        latitude: (f % 170.0) - 85.0,
                        angular_radius: 8.0,
                        color: [1.0; 3],
                        edge_color: Some([0.0; 3]),
                        softness: 0.3,
                        opacity: 0.8,
                    },
                }
            })
            .collect();
        let spec = canvas(300, 150, Interpolation::Srgb, shapes);
        let one = rayon::ThreadPoolBuilder::new().num_threads(1).build().unwrap();
        let three = rayon::ThreadPoolBuilder::new().num_threads(3).build().unwrap();
        let a = one.install(|| paint(&spec).unwrap());
        let b = three.install(|| paint(&spec).unwrap());
        let c = paint(&spec).unwrap();
        assert!(a.rgba.iter().zip(&b.rgba).all(|(x, y)| x.to_bits() == y.to_bits()));
        assert_eq!(b, c);
    }

    #[test]
    fn image_backgrounds_are_filtered_not_point_sampled() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("stripes.png");
        // One-pixel black and white columns, halved: a proper filter gives mid grey.
        let bytes: Vec<u8> = (0..64 * 32).flat_map(|i| if i % 2 == 0 { [0u8; 3] } else { [255u8; 3] }).collect();
        image::save_buffer(&path, &bytes, 64, 32, image::ExtendedColorType::Rgb8).unwrap();
        let spec = PaintSpec { image: Some(path), ..canvas(32, 16, Interpolation::Linear, vec![]) };
        let p = paint(&spec).unwrap();
        for x in 1..31 {
            assert!((px(&p, x, 8)[0] - 0.5).abs() < 0.02, "x = {x}: {:?}", px(&p, x, 8));
        }
    }

    #[test]
    fn resized_image_backgrounds_keep_hdr_values() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("rgb.exr");
        exr::prelude::write_rgb_file(&path, 16, 8, |x, _| (2.0f32, 60000.0f32, if x < 8 { 0.0f32 } else { 4.0 }))
            .unwrap();
        for interpolation in [Interpolation::Srgb, Interpolation::Linear] {
            for (w, h) in [(8, 4), (16, 8), (40, 20), (1, 1)] {
                let spec = PaintSpec { image: Some(path.clone()), ..canvas(w, h, interpolation, vec![]) };
                let p = paint(&spec).unwrap();
                let c = px(&p, 0, 0);
                assert!(
                    (c[0] - 2.0).abs() < 1e-3 && (c[1] / 60000.0 - 1.0).abs() < 1e-5,
                    "{interpolation:?} {w}×{h}: {c:?}"
                );
                // Blue's mean is 2 whatever the size: an area filter, HDR not clipped.
                let blue: f32 = (0..w as usize).map(|x| px(&p, x, 0)[2]).sum::<f32>() / w as f32;
                assert!((blue - 2.0).abs() < 1e-3, "{interpolation:?} {w}×{h}: mean blue {blue}");
            }
        }
    }

    #[test]
    fn resampled_columns_wrap_like_u() {
        // One bright column at the left edge: shrunk, its light spills across the seam onto
        // the last column too, as it does on the sphere.
        let mut texels = vec![[0.0f32; 3]; 8 * 2];
        texels[0] = [1.0; 3];
        texels[8] = [1.0; 3];
        let shrunk = resample(&Texture::new(8, 2, texels).unwrap(), 4, 2);
        assert!(shrunk[0][0] > 0.0 && shrunk[3][0] > 0.0 && shrunk[1][0] == 0.0, "{shrunk:?}");
        assert!((shrunk[0][0] + shrunk[3][0] - 0.5).abs() < 1e-6, "energy kept: {shrunk:?}");
    }

    #[test]
    fn shapes_wrap_by_the_period_whatever_the_multiple() {
        let at =
            |x: f64| paint(&canvas(64, 32, Interpolation::Linear, vec![circle([x, 16.0], 6.0, [1.0; 3])])).unwrap();
        let home = at(10.0);
        for turns in [1.0, 2.0, 5.0, -1.0, -3.0, 15000.0] {
            assert_eq!(at(10.0 + turns * 64.0), home, "{turns} turns");
        }
        let cap = |longitude: f64| {
            let shape = Shape::SphereCircle {
                longitude,
                latitude: 10.0,
                angular_radius: 30.0,
                color: [1.0; 3],
                edge_color: None,
                softness: 0.0,
                opacity: 1.0,
            };
            paint(&canvas(128, 64, Interpolation::Linear, vec![shape])).unwrap()
        };
        let centre = cap(0.0);
        let covered = |p: &Painting| p.rgba.chunks(4).map(|c| c[0]).sum::<f32>();
        assert!(covered(&centre) > 100.0);
        for longitude in [360.0, 720.0, -720.0, 999_720.0] {
            let p = cap(longitude);
            assert!((covered(&p) - covered(&centre)).abs() < 1e-2, "longitude {longitude}");
        }
        // Half a turn more is the same cap on the far side: all of it, not half; also where
        // the placement rounds (538.5°).
        assert!((covered(&cap(540.0)) - covered(&cap(180.0))).abs() < 1e-2);
        for (far, near) in [(538.5, 178.5), (-901.25, 178.75), (1e6 - 0.5, 1e6 % 360.0 - 0.5)] {
            assert!((covered(&cap(far)) - covered(&cap(near))).abs() < 1e-2, "{far} vs {near}");
        }
        assert!((covered(&cap(180.0)) - covered(&centre)).abs() < 0.5);
    }

    #[test]
    fn the_background_changes_under_the_same_shapes() {
        let shapes = vec![circle([16.0, 16.0], 6.0, [1.0, 0.0, 0.0])];
        let a =
            paint(&PaintSpec { background: [0.0, 0.0, 1.0], ..canvas(32, 32, Interpolation::Srgb, shapes.clone()) })
                .unwrap();
        let b =
            paint(&PaintSpec { background: [0.0, 1.0, 0.0], ..canvas(32, 32, Interpolation::Srgb, shapes) }).unwrap();
        assert_eq!(px(&a, 16, 16), px(&b, 16, 16));
        assert_eq!(px(&a, 2, 2), [0.0, 0.0, 1.0]);
        assert_eq!(px(&b, 2, 2), [0.0, 1.0, 0.0]);
    }

    mod on_the_sphere {
        use super::*;
        use crate::recipe::{Light, Material, Recipe, Samples, TextureSource};

        fn bake_painting(spec: PaintSpec, rotation: [f64; 3], size: u32) -> crate::Matcap {
            let recipe = Recipe {
                size,
                samples: Samples::Fixed(2),
                rotation,
                texture: Some(TextureSource::Paint(spec)),
                material: Material { ks: 0.0, ..Material::default() },
                lights: vec![Light::directional([0.0, 0.0, 1.0], [1.0; 3], 1.0)],
                ..Recipe::default()
            };
            crate::bake(&recipe).unwrap()
        }

        fn rgb(m: &crate::Matcap, x: usize, y: usize) -> [f32; 3] {
            let i = (y * m.size + x) * 3;
            [m.diffuse[i], m.diffuse[i + 1], m.diffuse[i + 2]]
        }

        fn red_on_blue(shapes: Vec<Shape>) -> PaintSpec {
            PaintSpec { background: [0.0, 0.0, 1.0], ..canvas(1024, 512, Interpolation::Srgb, shapes) }
        }

        #[test]
        fn a_circle_on_the_seam_is_continuous_on_the_sphere() {
            let spec = red_on_blue(vec![circle([0.0, 256.0], 60.0, [1.0, 0.0, 0.0])]);
            let m = bake_painting(spec, [0.0, 180.0, 0.0], 256);
            let row = 128;
            // The seam is the centre column; the circle straddles it symmetrically.
            let red = |x: usize| rgb(&m, x, row)[0];
            assert!(red(128) > 0.5 && red(127) > 0.5);
            for d in 0..40 {
                assert!((red(128 + d) - red(127 - d)).abs() < 0.02, "asymmetric at ±{d}");
            }
            for x in 100..156 {
                assert!((red(x + 1) - red(x)).abs() < 0.05, "jump at column {x}");
            }
        }

        /// Width and height, in pixels, of the red region through pixel (cx, cy).
        fn extent(m: &crate::Matcap, cx: usize, cy: usize) -> (usize, usize) {
            let red = |x: usize, y: usize| {
                let c = rgb(m, x, y);
                c[0] > c[2]
            };
            let width = (0..m.size).filter(|x| red(*x, cy)).count();
            let height = (0..m.size).filter(|y| red(cx, *y)).count();
            (width, height)
        }

        #[test]
        fn a_sphere_circle_is_round_on_the_matcap_even_at_the_pole() {
            for (latitude, rotation_x) in [(90.0, 90.0), (70.0, 70.0), (-85.0, -85.0)] {
                let cap = Shape::SphereCircle {
                    longitude: 0.0,
                    latitude,
                    angular_radius: 20.0,
                    color: [1.0, 0.0, 0.0],
                    edge_color: None,
                    softness: 0.0,
                    opacity: 1.0,
                };
                let m = bake_painting(red_on_blue(vec![cap]), [rotation_x, 0.0, 0.0], 512);
                let (w, h) = extent(&m, 256, 256);
                let aspect = w as f64 / h as f64;
                assert!((aspect - 1.0).abs() <= 0.02, "latitude {latitude}: {w}×{h}");
                // Radius: sin 20° of the sphere's 0.496·512 pixels.
                let want = 2.0 * 20f64.to_radians().sin() * 0.496 * 512.0;
                assert!((w as f64 - want).abs() <= 3.0, "latitude {latitude}: width {w}, want {want:.1}");
            }
        }

        #[test]
        fn painted_dots_land_where_the_viewer_expects() {
            let dot = |x: f64| Shape::Point {
                position: [x, 256.0],
                size: 120.0,
                color: [1.0, 0.0, 0.0],
                round: true,
                opacity: 1.0,
            };
            let m = bake_painting(red_on_blue(vec![dot(512.0)]), [0.0; 3], 256);
            let c = rgb(&m, 128, 128);
            assert!(c[0] > 0.5 && c[2] < 0.01, "canvas centre → matcap centre: {c:?}");
            let m = bake_painting(red_on_blue(vec![dot(768.0)]), [0.0; 3], 256);
            let rim = 128 + (0.496 * 256.0 * 0.97) as usize;
            let (right, left) = (rgb(&m, rim, 128), rgb(&m, 255 - rim, 128));
            assert!(right[0] > right[2] && left[2] > left[0], "3/4 width → the viewer's right: {right:?} {left:?}");
            assert!(rgb(&m, 128, 128)[0] < 0.01);
        }
    }
}
