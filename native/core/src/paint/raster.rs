//! Each shape's coverage and colour at a pixel centre, exact in f64 geometry and f32 colour
//! (docs/painting.md gives every profile).
//!
//! Anti-aliasing: a shape's coverage of a pixel is a one-pixel linear ramp across its edge,
//! centred on it: `clamp(0.5 + s, 0, 1)` with `s` the signed distance in pixels from the pixel
//! centre to the edge (positive inside). Squares use their exact box overlap instead.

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
    /// one farther in has full coverage.
    Cap {
        /// sin and cos of the centre's latitude and longitude.
        lat_sin_cos: (f64, f64),
        lon_sin_cos: (f64, f64),
        x_centre: f64,
        rho: f64,
        soft: f64,
        cos_outside: f64,
        cos_inside: f64,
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
    pub lon: Vec<(f64, f64)>,
    pub lat: Vec<(f64, f64)>,
}

impl SphereGrid {
    /// Texel centre (i + ½, j + ½) ↔ (u, v) ↔ longitude (u − ½)·2π, latitude (½ − v)·π
    /// (conventions §3: u = ½ faces the viewer, row 0 is the north pole).
    pub fn new(width: usize, height: usize) -> Self {
        let lon = (0..width)
            .map(|i| {
                let l = ((i as f64 + 0.5) / width as f64 - 0.5) * std::f64::consts::TAU;
                l.sin_cos()
            })
            .collect();
        let lat = (0..height)
            .map(|j| {
                let p = (0.5 - (j as f64 + 0.5) / height as f64) * std::f64::consts::PI;
                p.sin_cos()
            })
            .collect();
        SphereGrid { width, height, lon, lat }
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

/// Straight-alpha "over" of each column's (alpha, colour) onto an RGBA row; `shade` gets
/// the column and its pixel centre's shape x (exact: half-integers step by 1).
#[inline(always)]
fn over_each(
    line: &mut [f32],
    cols: std::ops::Range<usize>,
    dx: f64,
    mut shade: impl FnMut(usize, f64) -> (f32, [f32; 3]),
) {
    let mut x = cols.start as f64 + 0.5 - dx;
    for col in cols {
        let (alpha, colour) = shade(col, x);
        x += 1.0;
        if alpha > 0.0 {
            let px = &mut line[col * 4..col * 4 + 3];
            for k in 0..3 {
                px[k] += (colour[k] - px[k]) * alpha;
            }
        }
    }
}

/// Softness profile of discs and caps: opacity rises as smoothstep from the edge over a band
/// `soft` wide (given as 1/soft; 0 for no band, where the profile is 1 everywhere).
#[inline(always)]
fn soft_profile(inside: f64, inv_soft: f64) -> f32 {
    if inv_soft > 0.0 {
        smoothstep(inside * inv_soft)
    } else {
        1.0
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
                let kind = Kind::Cap {
                    lat_sin_cos: (sp, cp),
                    lon_sin_cos: (sl, cl),
                    x_centre,
                    rho,
                    soft: softness * rho,
                    cos_outside: (rho + pixel_angle).min(std::f64::consts::PI).cos(),
                    cos_inside: (rho - pixel_angle).max(0.0).cos(),
                    color: encode(*color),
                    edge: encode(edge_color.unwrap_or(*color)),
                };
                (kind, *opacity, x_centre - w / 2.0, x_centre + w / 2.0, y0, y1)
            }
        };
        if opacity <= 0.0 {
            return None;
        }
        Some(Prepared { kind, opacity: opacity as f32, x0, x1, y0, y1 })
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
            Kind::Cap { lat_sin_cos: (s0, c0), x_centre, cos_outside, .. } => {
                // cos δ = sin φ sin φ0 + cos φ cos φ0 cos Δλ ≥ cos_outside.
                let (sp, cp) = grid.lat[row];
                let w = grid.width as f64;
                let denominator = cp * c0;
                let reach = if denominator < 1e-12 {
                    if sp * s0 >= *cos_outside {
                        std::f64::consts::PI
                    } else {
                        return None;
                    }
                } else {
                    let q = (cos_outside - sp * s0) / denominator;
                    if q > 1.0 {
                        return None;
                    }
                    q.max(-1.0).acos()
                };
                let half = (reach / std::f64::consts::TAU * w + 1e-9).min(w / 2.0);
                if half >= w / 2.0 {
                    (x_centre - w / 2.0, x_centre + w / 2.0)
                } else {
                    (x_centre - half, x_centre + half)
                }
            }
        };
        (span.0 < span.1).then_some(span)
    }

    /// Composite this shape over canvas columns `cols` of one RGBA row `line` (working
    /// space) whose pixel centres are at height `y`; shape x = column + ½ − `dx`. One match
    /// per row, so each kind gets its own tight loop.
    #[inline]
    pub fn paint_row(
        &self,
        line: &mut [f32],
        cols: std::ops::Range<usize>,
        dx: f64,
        y: f64,
        row: usize,
        grid: &SphereGrid,
    ) {
        let opacity = self.opacity;
        match &self.kind {
            Kind::Square { cx, cy, half, color } => {
                let overlap = |p: f64, c: f64| ((p + 0.5).min(c + half) - (p - 0.5).max(c - half)).clamp(0.0, 1.0);
                let alpha_y = overlap(y, *cy) as f32 * opacity;
                over_each(line, cols, dx, |_, x| (overlap(x, *cx) as f32 * alpha_y, *color));
            }
            Kind::Disc { cx, cy, r, soft, color, edge } => {
                let dy2 = (y - cy) * (y - cy);
                let reach2 = (r + 0.5) * (r + 0.5);
                let (inv_r, inv_soft) = (1.0 / r, reciprocal_or_zero(*soft));
                over_each(line, cols, dx, |_, x| {
                    let d2 = (x - cx).powi(2) + dy2;
                    if d2 >= reach2 {
                        return (0.0, [0.0; 3]);
                    }
                    let d = d2.sqrt();
                    let alpha = ramp(r - d) * soft_profile(r - d, inv_soft) * opacity;
                    (alpha, lerp3(*color, *edge, (d * inv_r).min(1.0) as f32))
                });
            }
            Kind::Triangle { a, b, c, height, colors } => {
                let row_offset = [0, 1, 2].map(|i| b[i] * y + c[i]);
                over_each(line, cols, dx, |_, x| {
                    let w = [0, 1, 2].map(|i| a[i] * x + row_offset[i]);
                    let inside = (w[0] * height[0]).min(w[1] * height[1]).min(w[2] * height[2]);
                    if inside <= -0.5 {
                        return (0.0, [0.0; 3]);
                    }
                    // Inside, the weights sum to 1; in the anti-aliased fringe outside, clamp
                    // them to the triangle (the nearest edge's colours).
                    let wn = if inside >= 0.0 {
                        w.map(|v| v as f32)
                    } else {
                        let wc = w.map(|v| v.max(0.0));
                        let sum = wc[0] + wc[1] + wc[2];
                        wc.map(|v| (v / sum) as f32)
                    };
                    let colour = [0, 1, 2].map(|k| wn[0] * colors[0][k] + wn[1] * colors[1][k] + wn[2] * colors[2][k]);
                    (ramp(inside) * opacity, colour)
                });
            }
            Kind::Cap {
                lat_sin_cos: (s0, c0),
                lon_sin_cos: (sl0, cl0),
                rho,
                soft,
                cos_outside,
                cos_inside,
                color,
                edge,
                ..
            } => {
                // cos δ = sin φ sin φ0 + cos φ cos φ0 cos Δλ, with the grid's sines and cosines.
                let (sp, cp) = grid.lat[row];
                let (row_a, row_b) = (sp * s0, cp * c0);
                let plain = *soft == 0.0 && color == edge;
                let (inv_rho, inv_soft) = (1.0 / rho, reciprocal_or_zero(*soft));
                let (to_px_x, to_px_y) =
                    (std::f64::consts::TAU / grid.width as f64, std::f64::consts::PI / grid.height as f64);
                over_each(line, cols, dx, |col, _| {
                    let (sl, cl) = grid.lon[col];
                    let cos_dlon = cl * cl0 + sl * sl0;
                    let cos_d = row_a + row_b * cos_dlon;
                    if cos_d < *cos_outside {
                        return (0.0, [0.0; 3]);
                    }
                    let deep_inside = cos_d > *cos_inside;
                    if deep_inside && plain {
                        return (opacity, *color);
                    }
                    let delta = acos_approx(cos_d);
                    let coverage = if deep_inside {
                        1.0
                    } else {
                        // Within a pixel of the edge: δ's gradient in radians per pixel.
                        let sin_d = (1.0 - cos_d * cos_d).max(0.0).sqrt();
                        let sin_dlon = sl * cl0 - cl * sl0;
                        let per_px = if sin_d > 1e-12 {
                            let gx = row_b * sin_dlon / sin_d * to_px_x;
                            let gy = (cp * s0 - sp * c0 * cos_dlon) / sin_d * to_px_y;
                            (gx * gx + gy * gy).sqrt()
                        } else {
                            0.0
                        };
                        if per_px > 1e-15 {
                            ramp((rho - delta) / per_px)
                        } else if delta <= *rho {
                            1.0
                        } else {
                            0.0
                        }
                    };
                    let alpha = coverage * soft_profile(rho - delta, inv_soft) * opacity;
                    (alpha, lerp3(*color, *edge, (delta * inv_rho).min(1.0) as f32))
                });
            }
        }
    }
}
