//! Each shape's coverage and colour at a pixel centre, exact in f64 geometry and f32 colour
//! (docs/painting.md gives every profile).
//!
//! Anti-aliasing: a shape's coverage of a pixel is a one-pixel linear ramp across its edge,
//! centred on it: `clamp(0.5 + s, 0, 1)` with `s` the signed distance in pixels from the pixel
//! centre to the edge (positive inside). Squares use their exact box overlap instead.

use std::ops::Range;

use super::band::{over, Span};
use super::spec::Shape;
use crate::real::acos_approx;

/// Shapes as the rasteriser evaluates them, colours already in the working space.
#[derive(Clone, Debug)]
pub(crate) enum Kind {
    /// An axis-aligned square of half side `half`.
    Square { cx: f64, cy: f64, half: f64, color: [f32; 3] },
    /// A disc with a radial colour ramp and a softness ramp `soft` pixels wide (0: none).
    Disc { cx: f64, cy: f64, r: f64, soft: f64, color: [f32; 3], edge: [f32; 3] },
    /// Barycentric weights w_i = a_i·x + b_i·y + c_i; `height[i]` converts w_i to pixels.
    Triangle { a: [f64; 3], b: [f64; 3], c: [f64; 3], height: [f64; 3], colors: [[f32; 3]; 3] },
    /// A spherical cap around unit vector `centre`, angular radius `rho` (radians), with a
    /// softness ramp `soft` radians wide. `cos_outside` / `cos_inside`: the cosines of ρ plus
    /// and minus the largest angle a pixel spans; a pixel centre farther out has no coverage,
    /// one farther in has full coverage. `cos_flat`: past it (cos δ > cos_flat) a pixel is
    /// flat, its colour at full opacity (2, above any cosine, where none is).
    Cap {
        /// sin and cos of the centre's latitude and longitude.
        lat_sin_cos: (f64, f64),
        lon_sin_cos: (f64, f64),
        x_centre: f64,
        rho: f64,
        soft: f64,
        cos_outside: f64,
        cos_inside: f64,
        cos_flat: f64,
        color: [f32; 3],
        edge: [f32; 3],
    },
}

#[derive(Clone, Debug)]
pub(crate) struct Prepared {
    pub kind: Kind,
    pub opacity: f32,
    /// Bounding box in canvas pixels, [x0, x1) × [y0, y1), possibly past the left/right edge.
    pub x0: f64,
    pub x1: f64,
    pub y0: f64,
    pub y1: f64,
}

/// The canvas's per-column longitude and per-row latitude (sines and cosines), which every
/// spherical cap shares.
pub(crate) struct SphereGrid {
    pub width: usize,
    pub height: usize,
    pub lon_sin: Vec<f64>,
    pub lon_cos: Vec<f64>,
    pub lat: Vec<(f64, f64)>,
}

impl SphereGrid {
    /// Texel centre (i + ½, j + ½) ↔ (u, v) ↔ longitude (u − ½)·2π, latitude (½ − v)·π
    /// (docs/conventions.md#texture-on-the-sphere: u = ½ faces the viewer, row 0 is the north pole).
    pub fn new(width: usize, height: usize) -> Self {
        let (lon_sin, lon_cos) = (0..width)
            .map(|i| {
                let l = ((i as f64 + 0.5) / width as f64 - 0.5) * std::f64::consts::TAU;
                l.sin_cos()
            })
            .unzip();
        let lat = (0..height)
            .map(|j| {
                let p = (0.5 - (j as f64 + 0.5) / height as f64) * std::f64::consts::PI;
                p.sin_cos()
            })
            .collect();
        SphereGrid { width, height, lon_sin, lon_cos, lat }
    }
}

#[inline(always)]
fn ramp(s: f64) -> f32 {
    (0.5 + s).clamp(0.0, 1.0) as f32
}

#[inline(always)]
fn smoothstep(t: f64) -> f32 {
    let t = t.clamp(0.0, 1.0);
    (t * t * (3.0 - 2.0 * t)) as f32
}

#[inline(always)]
fn lerp3(a: [f32; 3], b: [f32; 3], t: f32) -> [f32; 3] {
    [a[0] + (b[0] - a[0]) * t, a[1] + (b[1] - a[1]) * t, a[2] + (b[2] - a[2]) * t]
}

/// Softness profile of discs and caps: opacity rises as smoothstep from the edge over a band
/// `soft` wide (given as 1/soft; 0 for no band, where the profile is 1 everywhere).
#[inline(always)]
fn soft_profile(inside: f64, inv_soft: f64) -> f32 {
    // Both sides computed, then one chosen: a select, not a branch, in a vectorised loop.
    let rising = smoothstep(inside * inv_soft);
    if inv_soft > 0.0 {
        rising
    } else {
        1.0
    }
}

/// A cap's `cos_flat`: past it a pixel is deep inside (coverage 1) and, with a soft edge,
/// farther inside the softness band than `acos_approx`'s error (2e-8 rad) can blur, with a
/// margin (1e-6 rad), so that its profile is exactly 1; its colour is flat where the edge
/// colour is the centre's.
fn cap_cos_flat(rho: f64, soft: f64, cos_inside: f64, one_colour: bool) -> f64 {
    const MARGIN: f64 = 1e-6;
    let past_soft = rho - soft - MARGIN;
    if !one_colour {
        2.0
    } else if soft == 0.0 {
        cos_inside
    } else if past_soft > 0.0 {
        cos_inside.max(past_soft.cos())
    } else {
        2.0
    }
}

/// 1/x, or 0 for 0 (no softness band).
fn reciprocal_or_zero(x: f64) -> f64 {
    if x > 0.0 {
        1.0 / x
    } else {
        0.0
    }
}

impl Prepared {
    /// Prepare `shape` for a `width`×`height` canvas; `encode` maps linear colours into the
    /// working space. None for shapes that draw nothing (zero size, radius or area).
    pub fn new(shape: &Shape, width: usize, height: usize, encode: &dyn Fn([f64; 3]) -> [f32; 3]) -> Option<Prepared> {
        const MARGIN: f64 = 1.0;
        let (kind, opacity, x0, x1, y0, y1) = match shape {
            Shape::Point { position: [x, y], size, color, round, opacity } => {
                if *size <= 0.0 {
                    return None;
                }
                let half = size / 2.0;
                let kind = if *round {
                    Kind::Disc { cx: *x, cy: *y, r: half, soft: 0.0, color: encode(*color), edge: encode(*color) }
                } else {
                    Kind::Square { cx: *x, cy: *y, half, color: encode(*color) }
                };
                (kind, *opacity, x - half - MARGIN, x + half + MARGIN, y - half - MARGIN, y + half + MARGIN)
            }
            Shape::Triangle { points, colors, opacity } => {
                let [p0, p1, p2] = *points;
                let area2 = (p1[0] - p0[0]) * (p2[1] - p0[1]) - (p1[1] - p0[1]) * (p2[0] - p0[0]);
                if area2.abs() < 1e-9 {
                    return None;
                }
                // w_i is the weight of vertex i: 1 at it, 0 on the opposite edge (j, k).
                let mut a = [0.0; 3];
                let mut b = [0.0; 3];
                let mut c = [0.0; 3];
                let mut height = [0.0; 3];
                for i in 0..3 {
                    let (pj, pk) = (points[(i + 1) % 3], points[(i + 2) % 3]);
                    a[i] = (pj[1] - pk[1]) / area2;
                    b[i] = (pk[0] - pj[0]) / area2;
                    c[i] = (pj[0] * pk[1] - pk[0] * pj[1]) / area2;
                    let edge = ((pk[0] - pj[0]).powi(2) + (pk[1] - pj[1]).powi(2)).sqrt();
                    height[i] = area2.abs() / edge;
                }
                let xs = [p0[0], p1[0], p2[0]];
                let ys = [p0[1], p1[1], p2[1]];
                let min = |v: [f64; 3]| v.iter().cloned().fold(f64::INFINITY, f64::min);
                let max = |v: [f64; 3]| v.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
                let kind = Kind::Triangle { a, b, c, height, colors: colors.map(encode) };
                (kind, *opacity, min(xs) - MARGIN, max(xs) + MARGIN, min(ys) - MARGIN, max(ys) + MARGIN)
            }
            Shape::Circle { center: [x, y], radius, color, edge_color, softness, opacity } => {
                if *radius <= 0.0 {
                    return None;
                }
                let kind = Kind::Disc {
                    cx: *x,
                    cy: *y,
                    r: *radius,
                    soft: softness * radius,
                    color: encode(*color),
                    edge: encode(edge_color.unwrap_or(*color)),
                };
                (kind, *opacity, x - radius - MARGIN, x + radius + MARGIN, y - radius - MARGIN, y + radius + MARGIN)
            }
            Shape::SphereCircle { longitude, latitude, angular_radius, color, edge_color, softness, opacity } => {
                if *angular_radius <= 0.0 {
                    return None;
                }
                let (w, h) = (width as f64, height as f64);
                let (lon, lat, rho) = (longitude.to_radians(), latitude.to_radians(), angular_radius.to_radians());
                let (sl, cl) = lon.sin_cos();
                let (sp, cp) = lat.sin_cos();
                let top = (latitude + angular_radius).min(90.0);
                let bottom = (latitude - angular_radius).max(-90.0);
                let y0 = (90.0 - top) / 180.0 * h - MARGIN;
                let y1 = (90.0 - bottom) / 180.0 * h + MARGIN;
                // Exactly one canvas width around the centre's column: `row_span` keeps each
                // row's span inside it, and the two placements of `instances` tile the row.
                // The longitude reduced to one turn first: the cap's placement is then exact
                // (x_centre ± w/2 spans exactly one width, never a rounding more).
                let x_centre = (longitude.rem_euclid(360.0) / 360.0 + 0.5) * w;
                let pixel_angle = (std::f64::consts::TAU / w).max(std::f64::consts::PI / h);
                let (soft, cos_inside) = (softness * rho, (rho - pixel_angle).max(0.0).cos());
                let (color, edge) = (encode(*color), encode(edge_color.unwrap_or(*color)));
                let kind = Kind::Cap {
                    lat_sin_cos: (sp, cp),
                    lon_sin_cos: (sl, cl),
                    x_centre,
                    rho,
                    soft,
                    cos_outside: (rho + pixel_angle).min(std::f64::consts::PI).cos(),
                    cos_inside,
                    cos_flat: cap_cos_flat(rho, soft, cos_inside, color == edge),
                    color,
                    edge,
                };
                (kind, *opacity, x_centre - w / 2.0, x_centre + w / 2.0, y0, y1)
            }
        };
        if opacity <= 0.0 {
            return None;
        }
        Some(Prepared { kind, opacity: opacity as f32, x0, x1, y0, y1 })
    }

    /// What painting a pixel of its box costs, against a hard-edged shape's: what the painting
    /// bound counts (docs/reliability.md, "Painting bound", has the measured ratios). A soft
    /// edge blends along a distance, and a soft sphere circle's takes an angle on the sphere at
    /// every pixel.
    pub fn cost_per_pixel(&self) -> u64 {
        match &self.kind {
            Kind::Cap { soft, .. } if *soft > 0.0 => 4,
            Kind::Disc { soft, .. } if *soft > 0.0 => 2,
            _ => 1,
        }
    }

    /// The interval [x0, x1) of shape x (pixel centres) where row `row` (centre `y`) may have
    /// coverage; None where it has none.
    #[inline]
    pub fn row_span(&self, y: f64, row: usize, grid: &SphereGrid) -> Option<(f64, f64)> {
        let span = match &self.kind {
            Kind::Square { cx, half, .. } => (cx - half - 0.5, cx + half + 0.5),
            Kind::Disc { cx, cy, r, .. } => {
                let (reach, dy) = (r + 0.5, y - cy);
                if dy.abs() >= reach {
                    return None;
                }
                let h = (reach * reach - dy * dy).sqrt();
                (cx - h, cx + h)
            }
            Kind::Triangle { a, b, c, height, .. } => {
                // Each edge: (w_i·height_i) > −½, linear in x.
                let (mut lo, mut hi) = (f64::NEG_INFINITY, f64::INFINITY);
                for i in 0..3 {
                    let slope = a[i] * height[i];
                    let offset = (b[i] * y + c[i]) * height[i] + 0.5;
                    if slope.abs() < 1e-12 {
                        if offset <= 0.0 {
                            return None;
                        }
                    } else if slope > 0.0 {
                        lo = lo.max(-offset / slope);
                    } else {
                        hi = hi.min(-offset / slope);
                    }
                }
                (lo, hi)
            }
            Kind::Cap { x_centre, cos_outside, .. } => {
                let half = self.cap_half_width(*cos_outside, row, grid)?;
                (x_centre - half, x_centre + half)
            }
        };
        (span.0 < span.1).then_some(span)
    }

    /// Half the width, in pixels, of the run of row `row` around a cap's centre where
    /// cos δ ≥ `threshold`, at most half the canvas; None where there is none.
    fn cap_half_width(&self, threshold: f64, row: usize, grid: &SphereGrid) -> Option<f64> {
        let Kind::Cap { lat_sin_cos: (s0, c0), .. } = self.kind else { return None };
        // cos δ = sin φ sin φ0 + cos φ cos φ0 cos Δλ ≥ threshold.
        let (sp, cp) = grid.lat[row];
        let w = grid.width as f64;
        let denominator = cp * c0;
        let reach = if denominator < 1e-12 {
            if sp * s0 >= threshold {
                std::f64::consts::PI
            } else {
                return None;
            }
        } else {
            let q = (threshold - sp * s0) / denominator;
            if q > 1.0 {
                return None;
            }
            // The approximation (within 2e-8 rad, some 3e-6 px) is close enough even for the
            // row's span: a pixel with any coverage lies at least half a pixel inside it.
            acos_approx(q.max(-1.0))
        };
        Some((reach / std::f64::consts::TAU * w + 1e-9).min(w / 2.0))
    }

    /// The interval of shape x where row `row` is likely flat (each pixel this shape's
    /// `flat_pixel`), for `is_flat` to confirm; None where there is none. Only caps have
    /// one: in a painting's spherical caps most pixels are.
    pub fn flat_span(&self, row: usize, grid: &SphereGrid) -> Option<(f64, f64)> {
        let Kind::Cap { x_centre, cos_flat, .. } = self.kind else { return None };
        let half = self.cap_half_width(cos_flat, row, grid)?;
        Some((x_centre - half, x_centre + half))
    }

    /// Whether each pixel of canvas columns `cols` of row `row` is flat: the exact test, the
    /// one `paint_span` makes.
    #[inline(always)]
    pub fn is_flat(&self, cols: Range<usize>, row: usize, grid: &SphereGrid) -> bool {
        let Kind::Cap { lat_sin_cos: (s0, c0), lon_sin_cos: (sl0, cl0), cos_flat, .. } = self.kind else {
            return false;
        };
        let (sp, cp) = grid.lat[row];
        let (row_a, row_b) = (sp * s0, cp * c0);
        let (lon_sin, lon_cos) = (&grid.lon_sin[cols.clone()], &grid.lon_cos[cols]);
        // A fold, not `all`: it vectorises.
        lon_sin
            .iter()
            .zip(lon_cos)
            .fold(true, |flat, (sl, cl)| flat & (row_a + row_b * (cl * cl0 + sl * sl0) > cos_flat))
    }

    /// A flat pixel's alpha and colour (see `flat_span`).
    pub fn flat_pixel(&self) -> (f32, [f32; 3]) {
        match &self.kind {
            Kind::Cap { color, .. } => (self.opacity, *color),
            _ => unreachable!("only caps have flat runs"),
        }
    }

    /// Composite this shape over `span`, canvas columns `cols` of the row whose pixel centres
    /// are at height `y` (canvas row `row`); shape x = column + ½ − `dx`. One match per row,
    /// so each kind gets its own tight loop.
    #[inline(always)]
    pub fn paint_span(&self, span: Span, cols: Range<usize>, dx: f64, y: f64, row: usize, grid: &SphereGrid) {
        let x0 = cols.start as f64 + 0.5 - dx;
        let opacity = self.opacity;
        match &self.kind {
            Kind::Square { cx, cy, half, color } => {
                let alpha_y = box_overlap(y, *cy, *half) as f32 * opacity;
                over_span(span, x0, &SquareRow { cx: *cx, half: *half, alpha_y, color: *color });
            }
            Kind::Disc { cx, cy, r, soft, color, edge } => {
                let disc = DiscRow {
                    cx: *cx,
                    dy2: (y - cy) * (y - cy),
                    r: *r,
                    reach2: (r + 0.5) * (r + 0.5),
                    inv_r: 1.0 / r,
                    inv_soft: reciprocal_or_zero(*soft),
                    opacity,
                    color: *color,
                    edge: *edge,
                };
                over_span(span, x0, &disc);
            }
            Kind::Triangle { a, b, c, height, colors } => {
                let row_offset = [0, 1, 2].map(|i| b[i] * y + c[i]);
                over_span(span, x0, &TriangleRow { a: *a, row_offset, height: *height, colors: *colors, opacity });
            }
            Kind::Cap {
                lat_sin_cos: (s0, c0),
                lon_sin_cos,
                rho,
                soft,
                cos_outside,
                cos_inside,
                cos_flat,
                color,
                edge,
                ..
            } => {
                let (sp, cp) = grid.lat[row];
                let cap = CapRow {
                    lon_sin: &grid.lon_sin[cols.clone()],
                    lon_cos: &grid.lon_cos[cols.clone()],
                    centre_lon: *lon_sin_cos,
                    row_a: sp * s0,
                    row_b: cp * c0,
                    gy_terms: (cp * s0, sp * c0),
                    to_px: (std::f64::consts::TAU / grid.width as f64, std::f64::consts::PI / grid.height as f64),
                    rho: *rho,
                    inv_rho: 1.0 / rho,
                    inv_soft: reciprocal_or_zero(*soft),
                    cos_outside: *cos_outside,
                    cos_inside: *cos_inside,
                    cos_flat: *cos_flat,
                    opacity,
                    color: *color,
                    edge: *edge,
                };
                over_span(span, x0, &cap);
            }
        }
    }
}

/// How one kind of shape covers the pixels of one row: what it works out once for the row,
/// and `pixel`, for pixel `i` of the span, whose centre is at shape x `x`.
///
/// `pixel` is branch-free (where the formula branches, both sides are computed and one
/// chosen), so that `over_span`'s loop vectorises; each pixel's result is the formula's.
trait RowShader {
    fn pixel(&self, i: usize, x: f64) -> Pixel;
}

/// A shape at one pixel: its alpha (0 or less where it draws nothing; the colour may then be
/// anything, NaN too) and working-space colour.
struct Pixel {
    alpha: f32,
    colour: [f32; 3],
}

/// Composite a shape over `span`, pixel i's centre at shape x x0 + i (exact: half-integers).
#[inline(always)]
fn over_span(span: Span, x0: f64, shader: &impl RowShader) {
    let Span([r, g, b]) = span;
    let n = r.len();
    let (g, b) = (&mut g[..n], &mut b[..n]);
    for i in 0..n {
        let Pixel { alpha, colour: [cr, cg, cb] } = shader.pixel(i, x0 + i as f64);
        over(&mut r[i], cr, alpha);
        over(&mut g[i], cg, alpha);
        over(&mut b[i], cb, alpha);
    }
}

/// The overlap of the unit pixel around `p` with the interval `c ± half`, along one axis.
#[inline(always)]
fn box_overlap(p: f64, c: f64, half: f64) -> f64 {
    ((p + 0.5).min(c + half) - (p - 0.5).max(c - half)).clamp(0.0, 1.0)
}

struct SquareRow {
    cx: f64,
    half: f64,
    /// The row's overlap times the opacity.
    alpha_y: f32,
    color: [f32; 3],
}

impl RowShader for SquareRow {
    #[inline(always)]
    fn pixel(&self, _: usize, x: f64) -> Pixel {
        Pixel { alpha: box_overlap(x, self.cx, self.half) as f32 * self.alpha_y, colour: self.color }
    }
}

struct DiscRow {
    cx: f64,
    /// The row's squared distance from the centre.
    dy2: f64,
    r: f64,
    /// (r + ½)²: no coverage from there out.
    reach2: f64,
    inv_r: f64,
    inv_soft: f64,
    opacity: f32,
    color: [f32; 3],
    edge: [f32; 3],
}

impl RowShader for DiscRow {
    #[inline(always)]
    fn pixel(&self, _: usize, x: f64) -> Pixel {
        let d2 = (x - self.cx).powi(2) + self.dy2;
        let d = d2.sqrt();
        let alpha = ramp(self.r - d) * soft_profile(self.r - d, self.inv_soft) * self.opacity;
        let colour = lerp3(self.color, self.edge, (d * self.inv_r).min(1.0) as f32);
        Pixel { alpha: if d2 >= self.reach2 { 0.0 } else { alpha }, colour }
    }
}

struct TriangleRow {
    a: [f64; 3],
    /// The row's b_i·y + c_i of each barycentric weight.
    row_offset: [f64; 3],
    height: [f64; 3],
    colors: [[f32; 3]; 3],
    opacity: f32,
}

impl RowShader for TriangleRow {
    #[inline(always)]
    fn pixel(&self, _: usize, x: f64) -> Pixel {
        let w = [0, 1, 2].map(|i| self.a[i] * x + self.row_offset[i]);
        let inside = (w[0] * self.height[0]).min(w[1] * self.height[1]).min(w[2] * self.height[2]);
        // Inside, the weights sum to 1; in the anti-aliased fringe outside, clamp them to the
        // triangle (the nearest edge's colours).
        let wc = w.map(|v| v.max(0.0));
        let sum = wc[0] + wc[1] + wc[2];
        let (plain, clamped) = (w.map(|v| v as f32), wc.map(|v| (v / sum) as f32));
        let wn = if inside >= 0.0 { plain } else { clamped };
        let colour =
            [0, 1, 2].map(|k| wn[0] * self.colors[0][k] + wn[1] * self.colors[1][k] + wn[2] * self.colors[2][k]);
        let alpha = ramp(inside) * self.opacity;
        Pixel { alpha: if inside <= -0.5 { 0.0 } else { alpha }, colour }
    }
}

struct CapRow<'a> {
    /// The span's columns' longitudes.
    lon_sin: &'a [f64],
    lon_cos: &'a [f64],
    centre_lon: (f64, f64),
    /// cos δ = row_a + row_b·cos Δλ on this row: sin φ sin φ0 and cos φ cos φ0.
    row_a: f64,
    row_b: f64,
    /// The two terms of δ's latitude derivative: cos φ sin φ0 and sin φ cos φ0.
    gy_terms: (f64, f64),
    /// Radians per pixel along x and y.
    to_px: (f64, f64),
    rho: f64,
    inv_rho: f64,
    inv_soft: f64,
    cos_outside: f64,
    cos_inside: f64,
    cos_flat: f64,
    opacity: f32,
    color: [f32; 3],
    edge: [f32; 3],
}

impl RowShader for CapRow<'_> {
    #[inline(always)]
    fn pixel(&self, i: usize, _: f64) -> Pixel {
        let (sl, cl) = (self.lon_sin[i], self.lon_cos[i]);
        let (sl0, cl0) = self.centre_lon;
        let cos_dlon = cl * cl0 + sl * sl0;
        let cos_d = self.row_a + self.row_b * cos_dlon;
        let delta = acos_approx(cos_d);
        // Deep inside (farther in than a pixel) the coverage is 1; within a pixel of the
        // edge it is a ramp over δ's gradient, in radians per pixel. (A division by sin δ = 0
        // gives an infinity or NaN that is never chosen.)
        let sin_d = (1.0 - cos_d * cos_d).max(0.0).sqrt();
        let sin_dlon = sl * cl0 - cl * sl0;
        let gx = self.row_b * sin_dlon / sin_d * self.to_px.0;
        let gy = (self.gy_terms.0 - self.gy_terms.1 * cos_dlon) / sin_d * self.to_px.1;
        let gradient = (gx * gx + gy * gy).sqrt();
        let per_px = if sin_d > 1e-12 { gradient } else { 0.0 };
        let (ramped, step) = (ramp((self.rho - delta) / per_px), if delta <= self.rho { 1.0 } else { 0.0 });
        let edge_coverage = if per_px > 1e-15 { ramped } else { step };
        let coverage = if cos_d > self.cos_inside { 1.0 } else { edge_coverage };
        let alpha = coverage * soft_profile(self.rho - delta, self.inv_soft) * self.opacity;
        let colour = lerp3(self.color, self.edge, (delta * self.inv_rho).min(1.0) as f32);
        // Past cos_flat, the formula's result is exactly the colour at full opacity.
        let flat = cos_d > self.cos_flat;
        Pixel {
            alpha: if flat {
                self.opacity
            } else if cos_d < self.cos_outside {
                0.0
            } else {
                alpha
            },
            colour: if flat { self.color } else { colour },
        }
    }
}
