//! The painter against its twin (`reference_painter`) and the formulas: shapes, backgrounds, bounds and
//! cancelling.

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
    let big = |n: usize| canvas(8192, 8192, Interpolation::Srgb, vec![circle([4096.0, 4096.0], 3000.0, [1.0; 3]); n]);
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
        let p =
            paint(&canvas(256, 256, interpolation, vec![Shape::Triangle { points, colors, opacity: 1.0 }])).unwrap();
        for (w0, w1) in [(0.6, 0.2), (0.2, 0.6), (0.34, 0.33), (0.1, 0.1), (0.5, 0.45)] {
            let w = [w0, w1, 1.0 - w0 - w1];
            let x = w[0] * points[0][0] + w[1] * points[1][0] + w[2] * points[2][0];
            let y = w[0] * points[0][1] + w[1] * points[1][1] + w[2] * points[2][1];
            // The pixel whose centre is nearest; its own barycentric weights.
            let (cx, cy) = ((x - 0.5).round(), (y - 0.5).round());
            let (fx, fy) = (cx + 0.5, cy + 0.5);
            let area =
                |a: [f64; 2], b: [f64; 2], c: [f64; 2]| (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]);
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
    let tri =
        Shape::Triangle { points: [[0.0, -20.0], [130.0, 120.0], [200.0, -10.0]], colors: [[1.0; 3]; 3], opacity: 1.0 };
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
    let shape =
        Shape::Circle { center: [64.0, 32.0], radius: r, color: [1.0; 3], edge_color: None, softness: s, opacity: 1.0 };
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
    let red = Shape::Point { position: [8.0, 8.0], size: 10.0, color: [1.0, 0.0, 0.0], round: false, opacity: 0.25 };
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
    let inf =
        Shape::Triangle { points: [[0.0, 0.0], [1.0, f64::INFINITY], [2.0, 0.0]], colors: [[1.0; 3]; 3], opacity: 1.0 };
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
    exr::prelude::write_rgb_file(&path, 16, 8, |x, _| (2.0f32, 60000.0f32, if x < 8 { 0.0f32 } else { 4.0 })).unwrap();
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
    let at = |x: f64| paint(&canvas(64, 32, Interpolation::Linear, vec![circle([x, 16.0], 6.0, [1.0; 3])])).unwrap();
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
    let a = paint(&PaintSpec { background: [0.0, 0.0, 1.0], ..canvas(32, 32, Interpolation::Srgb, shapes.clone()) })
        .unwrap();
    let b = paint(&PaintSpec { background: [0.0, 1.0, 0.0], ..canvas(32, 32, Interpolation::Srgb, shapes) }).unwrap();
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
