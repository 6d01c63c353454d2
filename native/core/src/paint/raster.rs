//! Each shape's coverage and colour at a pixel centre, exact in f64 geometry and f32 colour
//! (docs/painting.md gives every profile).
//!
//! Anti-aliasing: a shape's coverage of a pixel is a one-pixel linear ramp across its edge,
//! centred on it: `clamp(0.5 + s, 0, 1)` with `s` the signed distance in pixels from the pixel
//! centre to the edge (positive inside). Squares use their exact box overlap instead.

use super::spec::Shape;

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
    /// softness ramp `soft` radians wide.
    Cap { centre: [f64; 3], rho: f64, soft: f64, color: [f32; 3], edge: [f32; 3] },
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

/// The sphere direction of longitude λ and latitude φ, in the texture convention's axes:
/// n = (cos φ sin λ, sin φ, cos φ cos λ).
pub(crate) fn direction(sin_lon: f64, cos_lon: f64, sin_lat: f64, cos_lat: f64) -> [f64; 3] {
    [cos_lat * sin_lon, sin_lat, cos_lat * cos_lon]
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

/// Softness profile of discs and caps: opacity rises as smoothstep from the edge (distance
/// `r`) over a band `soft` wide; 1 everywhere when `soft` is 0.
#[inline(always)]
fn soft_profile(inside: f64, soft: f64) -> f32 {
    if soft > 0.0 {
        smoothstep(inside / soft)
    } else {
        1.0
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
                let over_a_pole = top >= 90.0 || bottom <= -90.0 || *angular_radius >= 90.0;
                let (x0, x1) = if over_a_pole {
                    (0.0, w)
                } else {
                    // The cap's half-width in longitude, seen from the sphere's axis.
                    let half = (rho.sin() / lat.cos()).min(1.0).asin().to_degrees();
                    let centre = (longitude / 360.0 + 0.5) * w;
                    let half_px = half / 360.0 * w + MARGIN + 0.5;
                    if 2.0 * half_px >= w { (0.0, w) } else { (centre - half_px, centre + half_px) }
                };
                let kind = Kind::Cap {
                    centre: direction(sl, cl, sp, cp),
                    rho,
                    soft: softness * rho,
                    color: encode(*color),
                    edge: encode(edge_color.unwrap_or(*color)),
                };
                (kind, *opacity, x0, x1, y0, y1)
            }
        };
        if opacity <= 0.0 {
            return None;
        }
        Some(Prepared { kind, opacity: opacity as f32, x0, x1, y0, y1 })
    }

    /// Alpha and working-space colour at pixel centre (x, y) (shape coordinates) of canvas
    /// pixel (`col`, `row`).
    #[inline(always)]
    pub fn eval(&self, x: f64, y: f64, col: usize, row: usize, grid: &SphereGrid) -> (f32, [f32; 3]) {
        match &self.kind {
            Kind::Square { cx, cy, half, color } => {
                let overlap = |p: f64, c: f64| ((p + 0.5).min(c + half) - (p - 0.5).max(c - half)).clamp(0.0, 1.0);
                ((overlap(x, *cx) * overlap(y, *cy)) as f32 * self.opacity, *color)
            }
            Kind::Disc { cx, cy, r, soft, color, edge } => {
                let d = ((x - cx).powi(2) + (y - cy).powi(2)).sqrt();
                let alpha = ramp(r - d) * soft_profile(r - d, *soft) * self.opacity;
                (alpha, lerp3(*color, *edge, (d / r).min(1.0) as f32))
            }
            Kind::Triangle { a, b, c, height, colors } => {
                let w = [0, 1, 2].map(|i| a[i] * x + b[i] * y + c[i]);
                let inside = (0..3).map(|i| w[i] * height[i]).fold(f64::INFINITY, f64::min);
                let alpha = ramp(inside) * self.opacity;
                if alpha <= 0.0 {
                    return (0.0, [0.0; 3]);
                }
                // In the anti-aliased fringe outside, the nearest point's colour.
                let wc = w.map(|v| v.max(0.0));
                let sum = wc[0] + wc[1] + wc[2];
                let wn = wc.map(|v| (v / sum) as f32);
                let mut colour = [0.0f32; 3];
                for (k, out) in colour.iter_mut().enumerate() {
                    *out = wn[0] * colors[0][k] + wn[1] * colors[1][k] + wn[2] * colors[2][k];
                }
                (alpha, colour)
            }
            Kind::Cap { centre, rho, soft, color, edge } => {
                let (sl, cl) = grid.lon[col];
                let (sp, cp) = grid.lat[row];
                let n = direction(sl, cl, sp, cp);
                let cross = [
                    n[1] * centre[2] - n[2] * centre[1],
                    n[2] * centre[0] - n[0] * centre[2],
                    n[0] * centre[1] - n[1] * centre[0],
                ];
                let sin_d = (cross[0] * cross[0] + cross[1] * cross[1] + cross[2] * cross[2]).sqrt();
                let cos_d = n[0] * centre[0] + n[1] * centre[1] + n[2] * centre[2];
                let delta = sin_d.atan2(cos_d);
                // Radians per pixel of δ: its gradient along longitude and latitude.
                let dn_dlon = [cp * cl, 0.0, -cp * sl];
                let dn_dlat = [-sp * sl, cp, -sp * cl];
                let dot = |u: [f64; 3]| u[0] * centre[0] + u[1] * centre[1] + u[2] * centre[2];
                let per_px = if sin_d > 1e-12 {
                    let gx = -dot(dn_dlon) / sin_d * std::f64::consts::TAU / grid.width as f64;
                    let gy = dot(dn_dlat) / sin_d * std::f64::consts::PI / grid.height as f64;
                    (gx * gx + gy * gy).sqrt()
                } else {
                    0.0
                };
                let coverage = if per_px > 1e-15 {
                    ramp((rho - delta) / per_px)
                } else if delta <= *rho {
                    1.0
                } else {
                    0.0
                };
                let alpha = coverage * soft_profile(rho - delta, *soft) * self.opacity;
                (alpha, lerp3(*color, *edge, (delta / rho).min(1.0) as f32))
            }
        }
    }
}
