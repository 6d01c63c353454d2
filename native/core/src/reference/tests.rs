//! The product bakes against the f64 reference, within the documented error bounds.

use super::*;
use crate::bake_with_texture;
use crate::recipe::Samples;

/// Fixed 4×4 (f32, 512²) against the reference (RMSE ≤ 0.5, p99 ≤ 2 in 8-bit sRGB steps).
/// The checker's worst pixels are at the rim, where the texture is squeezed past what 4×4
/// samples resolve; they show in `max`, not in p99.
#[test]
fn fixed_4x4_is_within_its_tolerance_of_the_reference() {
    let checker = recipes::checker_texture();
    let cases: [(&str, Recipe, Option<&Texture>); 3] = [
        ("plain", recipes::plain(), None),
        ("checker", recipes::plain(), Some(&checker)),
        ("three lights", recipes::three_lights(), None),
    ];
    for (name, recipe, texture) in cases {
        let recipe = Recipe { samples: Samples::Fixed(4), ..recipe };
        let e = error_of(&recipe, texture);
        assert!(e.rmse <= 0.5, "{name}: rmse {}", e.rmse);
        assert!(e.p99 <= 2.0, "{name}: p99 {}", e.p99);
    }
}

fn error_of(recipe: &Recipe, texture: Option<&Texture>) -> ErrorStats {
    let m = bake_with_texture(recipe, texture);
    let r = bake_reference(recipe, texture);
    assert!(m.combined.iter().all(|v| v.is_finite()), "no NaN or Inf");
    srgb8_error(&m.combined, &r.combined, recipe.size as usize)
}

/// The default mode, adaptive at 512², on one recipe: RMSE ≤ 0.25 and p99 ≤ 1 (8-bit sRGB
/// steps) against the reference (docs/conventions.md#accuracy).
fn assert_adaptive_within_bounds(recipe: Recipe, texture: Option<&Texture>) {
    assert_eq!((recipe.size, recipe.samples), (512, Samples::Adaptive), "the default mode");
    let e = error_of(&recipe, texture);
    eprintln!("rmse {:.3} p99 {:.3} max {:.3}", e.rmse, e.p99, e.max);
    assert!(e.rmse <= 0.25 && e.p99 <= 1.0, "rmse {:.3} p99 {:.3} (max {:.3})", e.rmse, e.p99, e.max);
}

/// One test per case, so that each under-sampled case fails by name.
macro_rules! adaptive_cases {
    ($($name:ident: $case:expr;)*) => {$(
        #[test]
        fn $name() {
            let checker = recipes::checker_texture();
            let (recipe, textured) = recipes::case($case);
            assert_adaptive_within_bounds(recipe, textured.then_some(&checker));
        }
    )*};
}

adaptive_cases! {
    adaptive_plain: "plain";
    adaptive_checker: "checker";
    adaptive_high_shininess: "high shininess";
    adaptive_three_lights: "three lights";
    adaptive_three_lights_textured: "three lights, checker";
    adaptive_hdr: "HDR";
    adaptive_light_behind: "light behind";
    adaptive_shininess_zero: "shininess 0";
    adaptive_shininess_1e4: "shininess 1e4";
    adaptive_point_light_on_the_surface: "point light on the surface";
    adaptive_point_light_close_inverse_square: "point light close, inverse square";
    adaptive_point_light_near_the_rim: "point light near the rim";
    adaptive_poles: "poles";
    adaptive_seam: "seam";
    adaptive_sixteen_lights: "16 lights";
}

/// Near an inverse-square light the falloff bends fastest: over the pixels it lights
/// (brighter than the ambient), not only over the whole disk, the adaptive bake is within
/// the default's bound of the reference, on axis and off it, near the rim.
#[test]
fn adaptive_converges_at_a_close_light_s_hot_spot() {
    let off_axis = Recipe {
        material: crate::recipe::Material { shininess: 500.0, ks: 1.0, ..crate::recipe::Material::default() },
        lights: vec![recipes::close_light([0.45, 0.45, 0.8], 2.2e-4)],
        ..Recipe::default()
    };
    for recipe in [recipes::case("point light close, inverse square").0, off_axis] {
        let (m, r) = (bake_with_texture(&recipe, None), bake_reference(&recipe, None));
        let size = recipe.size as usize;
        let ambient = recipe.material.ka * recipe.material.ambient[0] * recipe.ambient_light[0];
        let code = |v: f64| linear_to_srgb(v as f32) as f64 * 255.0;
        let mut diffs: Vec<f64> = (0..size * size)
            .filter(|&p| pixel_centre_in_disk(p % size, p / size, size) && r.combined[p * 3] > ambient + 0.01)
            .flat_map(|p| p * 3..p * 3 + 3)
            .map(|i| (code(f64::from(m.combined[i])) - code(r.combined[i])).abs())
            .collect();
        assert!(diffs.len() > 1000, "the hot spot covers {} channels", diffs.len());
        diffs.sort_by(f64::total_cmp);
        let rmse = (diffs.iter().map(|d| d * d).sum::<f64>() / diffs.len() as f64).sqrt();
        let (p99, max) = (diffs[(diffs.len() - 1) * 99 / 100], diffs[diffs.len() - 1]);
        eprintln!("{:?}: lit pixels rmse {rmse:.3} p99 {p99:.3} max {max:.3}", recipe.lights[0].position);
        assert!(rmse <= 0.25 && p99 <= 1.0, "rmse {rmse:.3} p99 {p99:.3} (max {max:.3})");
    }
}

#[test]
fn every_case_is_tested_by_name() {
    // (The macro's list and `recipes::CASES` must not drift apart.)
    assert_eq!(recipes::CASES.len(), 15);
}

/// A painted texture: soft gradient circles, Gouraud triangles and sharp points (smooth
/// ramps the texture criterion must leave to the 2×2 mean, and edges it must not miss).
fn painted_texture() -> Texture {
    let mut shapes = Vec::new();
    for i in 0..60u32 {
        // A fixed scatter (no RNG crate): multiples of irrational-ish steps, wrapped.
        let (x, y) = ((i as f64 * 173.3) % 1024.0, (i as f64 * 97.7) % 512.0);
        let colour = [(i % 7) as f64 / 6.0, (i % 5) as f64 / 4.0, (i % 3) as f64 / 2.0];
        shapes.push(match i % 3 {
            0 => serde_json::json!({"type": "circle", "center": [x, y], "radius": 30.0 + (i % 9) as f64 * 12.0,
                "color": colour, "edge_color": [1.0 - colour[0], 0.2, 1.0 - colour[2]], "softness": 0.6}),
            1 => serde_json::json!({"type": "triangle", "points": [[x, y], [x + 150.0, y + 40.0], [x + 30.0, y + 130.0]],
                "colors": [colour, [0.1, 0.9, 0.2], [0.9, 0.1, 0.6]]}),
            _ => serde_json::json!({"type": "point", "position": [x, y], "size": 6.0 + (i % 4) as f64 * 5.0, "color": colour}),
        });
    }
    let spec = serde_json::json!({"width": 1024, "height": 512, "background": [0.4, 0.4, 0.45], "shapes": shapes});
    crate::paint::paint(&crate::paint::PaintSpec::from_value(spec).unwrap()).unwrap().to_texture()
}

/// At 256² the checker is minified over more of the disk, where a ramp's allowance must not
/// pass its edges (docs/conventions.md#accuracy, "texture, minified"): the bound asked for,
/// stated at 512², holds here too (RMSE 0.23, p99 0.67).
#[test]
fn adaptive_checker_at_256_does_not_pass_edges_as_ramps() {
    let recipe = Recipe { size: 256, ..recipes::three_lights() };
    let e = error_of(&recipe, Some(&recipes::checker_texture()));
    assert!(e.rmse <= 0.25 && e.p99 <= 1.0, "rmse {:.3} p99 {:.3} (max {:.3})", e.rmse, e.p99, e.max);
}

#[test]
fn adaptive_three_lights_painted() {
    assert_adaptive_within_bounds(recipes::three_lights(), Some(&painted_texture()));
}

#[test]
fn metrics_count_only_the_disk() {
    let size = 8;
    let reference = vec![0.5f64; size * size * 3];
    let mut image = vec![0.5f32; size * size * 3];
    image[0] = 1.0; // a corner pixel, outside the disk
    let e = linear_error(&image, &reference, size);
    assert_eq!((e.rmse, e.max), (0.0, 0.0));
    image[(4 * size + 4) * 3] = 0.75;
    let e = linear_error(&image, &reference, size);
    assert_eq!(e.max, 0.25);
    assert!(e.rmse > 0.0 && e.rmse < 0.25);
}
