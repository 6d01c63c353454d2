//! Properties of the bake and the painter over random valid recipes and paintings (proptest),
//! beside the example tests: what must hold for every recipe, not only the ones we thought of.

use matcap_core::paint::{paint, Interpolation, PaintSpec, Shape};
use matcap_core::recipe::{Falloff, Light, Material, Samples};
use matcap_core::{bake, Matcap, Recipe};
use proptest::prelude::*;

fn colour() -> impl Strategy<Value = [f64; 3]> {
    [0.0..2.0f64, 0.0..2.0, 0.0..2.0]
}

fn length(v: [f64; 3]) -> f64 {
    (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt()
}

fn light() -> impl Strategy<Value = Light> {
    let direction = [-1.0..1.0f64, -1.0..1.0, -1.0..1.0].prop_filter("non-zero", |d| d.iter().any(|c| c.abs() > 1e-3));
    // Point lights on or outside the sphere (inside one is refused), some with a falloff.
    let position = [-3.0..3.0f64, -3.0..3.0, -3.0..3.0].prop_filter("outside the sphere", |p| length(*p) >= 1.0);
    let falloff = prop_oneof![Just(None), Just(Some(Falloff::None)), Just(Some(Falloff::InverseSquare))];
    prop_oneof![
        (direction, colour(), 0.0..3.0f64).prop_map(|(d, c, e)| Light::directional(d, c, e)),
        (position, falloff, colour(), 0.0..3.0f64)
            .prop_map(|(p, falloff, c, e)| Light { falloff, ..Light::point(p, c, e) }),
    ]
}

/// An untextured recipe, small enough to bake in milliseconds; `samples` as given.
fn recipe(samples: impl Strategy<Value = Samples>) -> impl Strategy<Value = Recipe> {
    let material = (
        0.0..2.0f64,
        0.0..2.0f64,
        0.0..2.0f64,
        prop_oneof![Just(0.0), 0.0..10.0f64, 1.0..1e4f64],
        colour(),
        colour(),
        colour(),
    )
        .prop_map(|(ka, kd, ks, shininess, ambient, diffuse, specular)| Material {
            ka,
            kd,
            ks,
            shininess,
            ambient,
            diffuse,
            specular,
        });
    let rotation = [-360.0..360.0f64, -360.0..360.0, -360.0..360.0];
    (1u32..24, samples, rotation, any::<bool>(), material, colour(), prop::collection::vec(light(), 0..5)).prop_map(
        |(size, samples, rotation, flip, material, ambient_light, lights)| Recipe {
            size,
            samples,
            rotation,
            flip,
            material,
            ambient_light,
            lights,
            ..Recipe::default()
        },
    )
}

fn any_samples() -> impl Strategy<Value = Samples> {
    prop_oneof![Just(Samples::Adaptive), (1u32..5).prop_map(Samples::Fixed)]
}

fn fixed_samples() -> impl Strategy<Value = Samples> {
    (1u32..5).prop_map(Samples::Fixed)
}

/// The brightest each pass may be, per channel, by docs/conventions.md#lighting (untextured: T = 1; every
/// N·L, N·H at most 1; an inverse-square light's share at most 1/d², d the nearest the
/// surface comes to it, |p| − 1, less 10⁻⁶ for f32's rounding of the position and the normal,
/// and at least 10⁻⁶).
fn bounds(r: &Recipe) -> ([f64; 3], [f64; 3]) {
    let m = &r.material;
    let (mut d, mut s) = ([0.0; 3], [0.0; 3]);
    for c in 0..3 {
        d[c] = m.ka * m.ambient[c] * r.ambient_light[c];
        for l in &r.lights {
            let most = match (l.falloff, l.position) {
                (Some(Falloff::InverseSquare), Some(p)) => 1.0 / (length(p) - 1.0 - 1e-6).max(1e-6).powi(2),
                _ => 1.0,
            };
            d[c] += m.kd * m.diffuse[c] * l.color[c] * l.intensity * most;
            s[c] += m.ks * m.specular[c] * l.color[c] * l.intensity * most;
        }
    }
    (d, s)
}

fn mirrored(pass: &[f32], size: usize) -> Vec<f32> {
    pass.chunks_exact(size * 3).flat_map(|row| row.chunks_exact(3).rev().flatten().copied()).collect()
}

fn close(a: f32, b: f32) -> bool {
    (a - b).abs() <= 1e-5 * a.abs().max(b.abs()).max(1.0)
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    #[test]
    fn every_value_is_finite_and_within_what_the_lights_allow(r in recipe(any_samples())) {
        let m = bake(&r).unwrap();
        let (d, s) = bounds(&r);
        for (pass, bound) in [(&m.diffuse, d), (&m.specular, s)] {
            for px in pass.chunks_exact(3) {
                for c in 0..3 {
                    prop_assert!(px[c].is_finite() && px[c] >= 0.0, "{px:?}");
                    prop_assert!(f64::from(px[c]) <= bound[c] * (1.0 + 1e-5) + 1e-6, "{} over {}", px[c], bound[c]);
                }
            }
        }
    }

    #[test]
    fn combined_is_diffuse_plus_specular(r in recipe(any_samples())) {
        let m = bake(&r).unwrap();
        for ((c, d), s) in m.combined.iter().zip(&m.diffuse).zip(&m.specular) {
            prop_assert!(close(*c, d + s), "{c} ≠ {d} + {s}");
        }
    }

    #[test]
    fn an_untextured_bake_is_unchanged_by_rotation(r in recipe(any_samples())) {
        let turned = bake(&r).unwrap();
        let straight = bake(&Recipe { rotation: [0.0; 3], ..r }).unwrap();
        prop_assert_eq!(turned, straight);
    }

    #[test]
    fn flip_mirrors_exactly(r in recipe(fixed_samples())) {
        let plain = bake(&Recipe { flip: false, ..r.clone() }).unwrap();
        let flipped = bake(&Recipe { flip: true, ..r }).unwrap();
        for (a, b) in [(&plain.diffuse, &flipped.diffuse), (&plain.specular, &flipped.specular)] {
            prop_assert_eq!(&mirrored(a, plain.size), b);
        }
    }

    #[test]
    fn doubling_every_light_doubles_diffuse_less_ambient_and_specular(r in recipe(fixed_samples())) {
        let scaled = |k: f64| {
            let lights = r.lights.iter().map(|l| Light { intensity: l.intensity * k, ..l.clone() }).collect();
            bake(&Recipe { lights, ..r.clone() }).unwrap()
        };
        let (dark, one, two): (Matcap, Matcap, Matcap) = (scaled(0.0), scaled(1.0), scaled(2.0));
        for i in 0..one.diffuse.len() {
            // D(2e) − D(0) = 2·(D(e) − D(0)): the ambient (and the disk's coverage) cancel.
            let (d0, d1, d2) = (dark.diffuse[i], one.diffuse[i], two.diffuse[i]);
            prop_assert!(close(d2 - d0, 2.0 * (d1 - d0)) || (d2 - d0 - 2.0 * (d1 - d0)).abs() < 1e-5, "{d0} {d1} {d2}");
            prop_assert!(close(two.specular[i], 2.0 * one.specular[i]), "{} {}", one.specular[i], two.specular[i]);
        }
    }

    #[test]
    fn a_recipe_round_trips_through_json(r in recipe(any_samples())) {
        let written = r.to_json().unwrap();
        // (A falloff of "none" is the default, read back as not given.)
        let lights = r.lights.iter().map(|l| Light { falloff: l.falloff.filter(|f| *f != Falloff::None), ..l.clone() });
        prop_assert_eq!(Recipe::from_json(&written).unwrap(), Recipe { lights: lights.collect(), ..r.clone() });
        let uses_falloff = r.lights.iter().any(|l| l.falloff == Some(Falloff::InverseSquare));
        let version = if uses_falloff { 2 } else { 1 };
        prop_assert_eq!(r.version(), version);
        prop_assert!(written.starts_with(&format!("{{\n  \"version\": {version},")), "{}", written);
    }

    #[test]
    fn the_painter_is_independent_of_the_thread_count(shapes in prop::collection::vec(shape(), 0..40), linear in any::<bool>()) {
        let spec = PaintSpec {
            width: 64,
            height: 32,
            interpolation: if linear { Interpolation::Linear } else { Interpolation::Srgb },
            shapes,
            ..PaintSpec::default()
        };
        let on = |threads| rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap().install(|| paint(&spec).unwrap().rgba);
        prop_assert_eq!(on(1), on(3));
    }
}

fn shape() -> impl Strategy<Value = Shape> {
    let point = [-10.0..74.0f64, -10.0..42.0];
    prop_oneof![
        (point.clone(), 0.0..12.0f64, colour(), any::<bool>(), 0.0..=1.0f64)
            .prop_map(|(position, size, color, round, opacity)| Shape::Point { position, size, color, round, opacity }),
        ([point.clone(), point.clone(), point.clone()], [colour(), colour(), colour()], 0.0..=1.0f64)
            .prop_map(|(points, colors, opacity)| Shape::Triangle { points, colors, opacity }),
        (point, 0.0..30.0f64, colour(), prop::option::of(colour()), 0.0..=1.0f64, 0.0..=1.0f64).prop_map(
            |(center, radius, color, edge_color, softness, opacity)| Shape::Circle {
                center,
                radius,
                color,
                edge_color,
                softness,
                opacity
            }
        ),
        (-180.0..180.0f64, -90.0..=90.0f64, 0.0..=180.0f64, colour(), 0.0..=1.0f64).prop_map(
            |(longitude, latitude, angular_radius, color, softness)| Shape::SphereCircle {
                longitude,
                latitude,
                angular_radius,
                color,
                edge_color: None,
                softness,
                opacity: 1.0
            }
        ),
    ]
}
