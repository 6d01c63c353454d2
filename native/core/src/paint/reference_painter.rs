//! The painter written plainly, for tests: pixel by pixel, each placed shape in turn, its
//! alpha and colour by docs/painting.md's formulas, branches and all, on the row spans the
//! painter documents; then composited where alpha > 0 and decoded. No channel planes, no
//! vectorised loops, no flat runs, no AVX2: `paint` must match it bit for bit.

use std::f64::consts::{PI, TAU};

use super::raster::{Kind, Prepared, SphereGrid};
use super::spec::{Interpolation, Shape};
use super::{encode_in, PaintSpec, Plan};
use crate::colour::SrgbDecoder;
use crate::real::acos_approx;

/// `spec` (valid) painted plainly: RGBA, linear, as `Painting::rgba`. Shares the painter's
/// preparation and placement of shapes, which the plan holds.
fn paint(spec: &PaintSpec) -> Vec<f32> {
    let plan = Plan::new(spec).unwrap();
    let width = plan.width;
    let mut canvas: Vec<[f32; 3]> = match &plan.image {
        Some(texels) => texels.iter().map(|t| t.map(|v| encode_in(plan.srgb, v))).collect(),
        None => vec![plan.background; width * plan.height],
    };
    for inst in &plan.placed {
        let shape = &plan.prepared[inst.shape];
        for row in inst.rows.0..inst.rows.1 {
            let y = row as f64 + 0.5;
            let Some(span) = shape.row_span(y, row, &plan.grid) else { continue };
            for col in inst.columns(span) {
                let (alpha, colour) = pixel(shape, col as f64 + 0.5 - inst.dx, y, col, row, &plan.grid);
                if alpha > 0.0 {
                    let p = &mut canvas[row * width + col];
                    for k in 0..3 {
                        p[k] += (colour[k] - p[k]) * alpha;
                    }
                }
            }
        }
    }
    let decoder = SrgbDecoder::new();
    let decode = |v: f32| if plan.srgb { decoder.decode(v) } else { v };
    canvas.iter().flat_map(|p| [decode(p[0]), decode(p[1]), decode(p[2]), 1.0]).collect()
}

/// `shape`'s alpha and working-space colour at the pixel centre (x, y) in shape space,
/// canvas column `col` and row `row`.
fn pixel(shape: &Prepared, x: f64, y: f64, col: usize, row: usize, grid: &SphereGrid) -> (f32, [f32; 3]) {
    let opacity = shape.opacity;
    let ramp = |s: f64| (0.5 + s).clamp(0.0, 1.0) as f32;
    let soft = |inside: f64, band: f64| {
        if band > 0.0 {
            let t = (inside * (1.0 / band)).clamp(0.0, 1.0);
            (t * t * (3.0 - 2.0 * t)) as f32
        } else {
            1.0
        }
    };
    let mix = |a: [f32; 3], b: [f32; 3], t: f32| [0, 1, 2].map(|k| a[k] + (b[k] - a[k]) * t);
    match &shape.kind {
        Kind::Square { cx, cy, half, color } => {
            let overlap = |p: f64, c: f64| ((p + 0.5).min(c + half) - (p - 0.5).max(c - half)).clamp(0.0, 1.0);
            (overlap(x, *cx) as f32 * (overlap(y, *cy) as f32 * opacity), *color)
        }
        Kind::Disc { cx, cy, r, soft: band, color, edge } => {
            let d2 = (x - cx).powi(2) + (y - cy) * (y - cy);
            if d2 >= (r + 0.5) * (r + 0.5) {
                return (0.0, [0.0; 3]);
            }
            let d = d2.sqrt();
            (ramp(r - d) * soft(r - d, *band) * opacity, mix(*color, *edge, (d * (1.0 / r)).min(1.0) as f32))
        }
        Kind::Triangle { a, b, c, height, colors } => {
            let w = [0, 1, 2].map(|i| a[i] * x + (b[i] * y + c[i]));
            let inside = (w[0] * height[0]).min(w[1] * height[1]).min(w[2] * height[2]);
            if inside <= -0.5 {
                return (0.0, [0.0; 3]);
            }
            let wn = if inside >= 0.0 {
                w.map(|v| v as f32)
            } else {
                let wc = w.map(|v| v.max(0.0));
                let sum = wc[0] + wc[1] + wc[2];
                wc.map(|v| (v / sum) as f32)
            };
            (
                ramp(inside) * opacity,
                [0, 1, 2].map(|k| wn[0] * colors[0][k] + wn[1] * colors[1][k] + wn[2] * colors[2][k]),
            )
        }
        Kind::Cap {
            lat_sin_cos: (s0, c0),
            lon_sin_cos: (sl0, cl0),
            rho,
            soft: band,
            cos_outside,
            cos_inside,
            color,
            edge,
            ..
        } => {
            let (sp, cp) = grid.lat[row];
            let (sl, cl) = (grid.lon_sin[col], grid.lon_cos[col]);
            let cos_dlon = cl * cl0 + sl * sl0;
            let cos_d = sp * s0 + cp * c0 * cos_dlon;
            if cos_d < *cos_outside {
                return (0.0, [0.0; 3]);
            }
            let deep = cos_d > *cos_inside;
            if deep && *band == 0.0 && color == edge {
                return (opacity, *color);
            }
            let delta = acos_approx(cos_d);
            let coverage = if deep {
                1.0
            } else {
                let sin_d = (1.0 - cos_d * cos_d).max(0.0).sqrt();
                let sin_dlon = sl * cl0 - cl * sl0;
                let per_px = if sin_d > 1e-12 {
                    let gx = cp * c0 * sin_dlon / sin_d * (TAU / grid.width as f64);
                    let gy = (cp * s0 - sp * c0 * cos_dlon) / sin_d * (PI / grid.height as f64);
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
            (coverage * soft(rho - delta, *band) * opacity, mix(*color, *edge, (delta * (1.0 / rho)).min(1.0) as f32))
        }
    }
}

/// A deterministic mix of every kind and option: points round and square, triangles
/// (some slivers, some wider than the canvas), circles hard and soft with and without an
/// edge colour, caps everywhere (poles, the seam, past a turn), HDR colours, opacities.
fn mixed(count: usize, width: f64, height: f64) -> Vec<Shape> {
    // SplitMix64: the k-th draw is a hash of k.
    let mut k = 0u64;
    let mut next = move || {
        k = k.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let z = (k ^ (k >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        let z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    };
    (0..count)
        .map(|i| {
            let (x, y) = (next() * width * 1.2 - 0.1 * width, next() * height * 1.2 - 0.1 * height);
            let color = [next() * 1.5, next(), next() * 4.0];
            let opacity = if i % 5 == 0 { 1.0 } else { 0.3 + 0.7 * next() };
            let edge_color = (i % 3 != 0).then(|| [next(), next(), next()]);
            let softness = if i % 2 == 0 { 0.0 } else { next() };
            match i % 5 {
                0 => Shape::Point { position: [x, y], size: 1.0 + 20.0 * next(), color, round: i % 10 < 5, opacity },
                1 => {
                    let reach = if i % 7 == 0 { 2.0 * width } else { 90.0 };
                    let corner =
                        |next: &mut dyn FnMut() -> f64| [x + reach * (next() - 0.5), y + reach * (next() - 0.5)];
                    Shape::Triangle {
                        points: [[x, y], corner(&mut next), corner(&mut next)],
                        colors: [color, [next(), next(), next()], [0.0, next(), 2.0]],
                        opacity,
                    }
                }
                2 => {
                    Shape::Circle { center: [x, y], radius: 0.3 + 50.0 * next(), color, edge_color, softness, opacity }
                }
                _ => Shape::SphereCircle {
                    longitude: 1000.0 * next() - 500.0,
                    latitude: 180.0 * next() - 90.0,
                    angular_radius: if i % 9 == 3 { 100.0 * next() } else { 0.5 + 15.0 * next() },
                    color,
                    edge_color,
                    softness,
                    opacity,
                },
            }
        })
        .collect()
}

fn specs() -> Vec<PaintSpec> {
    let grey = PaintSpec { shapes: mixed(1500, 1024.0, 512.0), ..PaintSpec::default() };
    let black_linear = PaintSpec {
        width: 301,
        height: 149,
        background: [0.0; 3],
        interpolation: Interpolation::Linear,
        shapes: mixed(600, 301.0, 149.0),
        image: None,
    };
    let black_srgb = PaintSpec { interpolation: Interpolation::Srgb, ..black_linear.clone() };
    vec![grey, black_linear, black_srgb]
}

fn assert_same_bits(got: &[f32], want: &[f32], what: &str) {
    assert_eq!(got.len(), want.len());
    let differ = got.iter().zip(want).position(|(a, b)| a.to_bits() != b.to_bits());
    if let Some(i) = differ {
        panic!("{what}: value {i} (pixel {}, channel {}): {} vs {}", i / 4, i % 4, got[i], want[i]);
    }
}

#[test]
fn paint_matches_the_reference_painter_bit_for_bit() {
    for (i, spec) in specs().iter().enumerate() {
        assert_same_bits(&super::paint(spec).unwrap().rgba, &paint(spec), &format!("spec {i}"));
    }
}

#[test]
fn paint_over_an_hdr_image_matches_the_reference_painter() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("hdr.exr");
    exr::prelude::write_rgb_file(&path, 50, 20, |x, y| (x as f32 / 10.0, 0.2, if y < 10 { 3.0f32 } else { 0.01 }))
        .unwrap();
    for interpolation in [Interpolation::Srgb, Interpolation::Linear] {
        let spec = PaintSpec {
            width: 97,
            height: 43,
            interpolation,
            image: Some(path.clone()),
            shapes: mixed(200, 97.0, 43.0),
            ..PaintSpec::default()
        };
        assert_same_bits(&super::paint(&spec).unwrap().rgba, &paint(&spec), &format!("{interpolation:?}"));
    }
}
