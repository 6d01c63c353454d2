//! The accuracy reference and metrics of conventions §6, for tests and benchmarks only
//! (feature `reference`): the same model in f64 with 32×32 stratified sub-samples per pixel.

use crate::bake::Setup;
use crate::colour::linear_to_srgb;
use crate::geometry::pixel_centre_in_disk;
use crate::recipe::Recipe;
use crate::texture::Texture;

pub const REFERENCE_SAMPLES: usize = 32;

/// The reference passes, linear f64 RGB, rows from the top.
pub struct Reference {
    pub size: usize,
    pub diffuse: Vec<f64>,
    pub specular: Vec<f64>,
    pub combined: Vec<f64>,
}

pub fn bake_reference(recipe: &Recipe, texture: Option<&Texture>) -> Reference {
    let setup = Setup::<f64>::new(recipe, texture);
    let len = setup.size * setup.size * 3;
    let (mut diffuse, mut specular) = (vec![0.0; len], vec![0.0; len]);
    setup.scalar_band(REFERENCE_SAMPLES, 0..setup.size, &mut diffuse, &mut specular);
    let combined = diffuse.iter().zip(&specular).map(|(d, s)| d + s).collect();
    Reference { size: setup.size, diffuse, specular, combined }
}

/// Error statistics over the channels of the pixels whose centre is inside the disk.
#[derive(Clone, Copy, Debug)]
pub struct ErrorStats {
    pub rmse: f64,
    pub max: f64,
    pub p99: f64,
}

/// Error of a combined image in 8-bit sRGB code values (1 = one step of 255), both sides
/// encoded without quantisation so that the bake is measured, not the file's rounding.
pub fn srgb8_error(image: &[f32], reference: &[f64], size: usize) -> ErrorStats {
    let code = |v: f64| linear_to_srgb(v as f32) as f64 * 255.0;
    stats(image, reference, size, code)
}

/// Error of a pass in linear light.
pub fn linear_error(image: &[f32], reference: &[f64], size: usize) -> ErrorStats {
    stats(image, reference, size, |v| v)
}

fn stats(image: &[f32], reference: &[f64], size: usize, map: impl Fn(f64) -> f64) -> ErrorStats {
    let mut diffs = Vec::with_capacity(image.len());
    for r in 0..size {
        for c in 0..size {
            if !pixel_centre_in_disk(c, r, size) {
                continue;
            }
            for ch in 0..3 {
                let i = (r * size + c) * 3 + ch;
                diffs.push((map(image[i] as f64) - map(reference[i])).abs());
            }
        }
    }
    if diffs.is_empty() {
        return ErrorStats { rmse: 0.0, max: 0.0, p99: 0.0 };
    }
    let rmse = (diffs.iter().map(|d| d * d).sum::<f64>() / diffs.len() as f64).sqrt();
    diffs.sort_by(f64::total_cmp);
    let p99 = diffs[((diffs.len() - 1) as f64 * 0.99).round() as usize];
    ErrorStats { rmse, max: *diffs.last().unwrap(), p99 }
}

/// A UV sphere of radius `r` at `centre`, `rings` × 2·`rings` quads (4·`rings`² triangles),
/// smooth normals: the meshes of the GPU preview's tests and benchmark.
pub fn uv_sphere(rings: u32, r: f32, centre: [f32; 3]) -> crate::preview::Mesh {
    let (mut positions, mut normals, mut indices) = (Vec::new(), Vec::new(), Vec::new());
    let segments = rings * 2;
    for i in 0..=rings {
        let theta = std::f32::consts::PI * i as f32 / rings as f32;
        for j in 0..=segments {
            let phi = std::f32::consts::TAU * j as f32 / segments as f32;
            let n = [theta.sin() * phi.cos(), theta.sin() * phi.sin(), theta.cos()];
            normals.push(n);
            positions.push([centre[0] + r * n[0], centre[1] + r * n[1], centre[2] + r * n[2]]);
        }
    }
    for i in 0..rings {
        for j in 0..segments {
            let (a, b) = (i * (segments + 1) + j, (i + 1) * (segments + 1) + j);
            indices.push([a, b, a + 1]);
            indices.push([a + 1, b, b + 1]);
        }
    }
    crate::preview::Mesh::new("mesh", positions, Some(normals), indices).unwrap()
}

/// The fixed recipes every mode is reported on (conventions §6).
pub mod recipes {
    use crate::recipe::{Light, Material, Recipe};
    use crate::texture::Texture;

    pub fn plain() -> Recipe {
        Recipe::default()
    }

    /// The default recipe on a 16×8-square black-and-white checker (sRGB 0.1 / 0.9).
    pub fn checker_texture() -> Texture {
        let (w, h) = (1024, 512);
        let texels = (0..w * h)
            .map(|i| {
                let (x, y) = (i % w, i / w);
                let on = ((x / 64) + (y / 64)) % 2 == 0;
                let e: f32 = if on { 0.9 } else { 0.1 };
                [crate::colour::srgb_to_linear(e); 3]
            })
            .collect();
        Texture::new(w, h, texels).unwrap()
    }

    pub fn high_shininess() -> Recipe {
        Recipe { material: Material { shininess: 800.0, ks: 1.0, ..Material::default() }, ..Recipe::default() }
    }

    /// Three coloured lights at shininess 200.
    pub fn three_lights() -> Recipe {
        Recipe {
            material: Material { shininess: 200.0, ..Material::default() },
            lights: vec![
                Light::directional([-0.6, 0.6, 0.5], [1.0, 0.9, 0.8], 1.0),
                Light::directional([0.8, 0.1, 0.3], [0.3, 0.5, 1.0], 0.7),
                Light::point([0.2, -1.5, 1.5], [1.0, 0.4, 0.2], 0.8),
            ],
            ..Recipe::default()
        }
    }

    fn one_light(light: Light, shininess: f64) -> Recipe {
        Recipe {
            material: Material { shininess, ks: 1.0, ..Material::default() },
            lights: vec![light],
            ..Recipe::default()
        }
    }

    /// The reference set and the hard cases (rim, poles, seam, light behind, shininess 0 and
    /// 10⁴, HDR, point light on and inside the surface, 16 lights), by name, at 512², the
    /// default mode: each recipe, and whether it is baked on `checker_texture`. Every mode
    /// and backend is held to its bound on all of them.
    pub const CASES: [&str; 15] = [
        "plain",
        "checker",
        "high shininess",
        "three lights",
        "three lights, checker",
        "HDR",
        "light behind",
        "shininess 0",
        "shininess 1e4",
        "point light on the surface",
        "point light inside",
        "point light near the rim",
        "poles",
        "seam",
        "16 lights",
    ];

    /// The case `name` of `CASES`.
    pub fn case(name: &str) -> (Recipe, bool) {
        match name {
            "plain" => (plain(), false),
            "checker" => (plain(), true),
            "high shininess" => (high_shininess(), false),
            "three lights" => (three_lights(), false),
            "three lights, checker" => (three_lights(), true),
            "HDR" => (hdr(), false),
            "light behind" => (one_light(Light::directional([0.0, 0.3, -1.0], [1.0; 3], 1.0), 30.0), false),
            "shininess 0" => (one_light(Light::directional([0.3, 0.5, 0.8], [1.0; 3], 1.0), 0.0), false),
            "shininess 1e4" => (one_light(Light::directional([0.3, 0.5, 0.8], [1.0; 3], 3.0), 1e4), false),
            "point light on the surface" => (one_light(Light::point([0.6, 0.0, 0.8], [1.0; 3], 1.0), 50.0), false),
            "point light inside" => (one_light(Light::point([0.1, 0.2, 0.3], [1.0; 3], 1.0), 50.0), false),
            "point light near the rim" => (one_light(Light::point([0.9, 0.3, 0.6], [1.0; 3], 2.0), 80.0), false),
            "poles" => (Recipe { rotation: [-90.0, 0.0, 0.0], ..plain() }, true),
            "seam" => (Recipe { rotation: [0.0, 180.0, 0.0], ..plain() }, true),
            "16 lights" => (sixteen_lights(), false),
            _ => panic!("no case {name:?}"),
        }
    }

    /// The most lights a recipe may have, all around the sphere, points and directions, some
    /// behind it.
    pub fn sixteen_lights() -> Recipe {
        let lights = (0..16)
            .map(|i| {
                let a = i as f64 * 2.399963; // the golden angle: spread without a pattern
                let (x, y, z) = (a.cos() * 0.8, a.sin() * 0.8, 1.0 - i as f64 / 8.0);
                let colour = [0.3 + (i % 3) as f64 * 0.3, 0.4 + (i % 2) as f64 * 0.4, 1.0 - (i % 4) as f64 * 0.2];
                if i % 2 == 0 {
                    Light::directional([x, y, z], colour, 0.3)
                } else {
                    Light::point([x * 2.0, y * 2.0, z + 0.5], colour, 0.4)
                }
            })
            .collect();
        Recipe { material: Material { shininess: 60.0, ..Material::default() }, lights, ..Recipe::default() }
    }

    /// Intensities far above 1, as HDR studio matcaps have.
    pub fn hdr() -> Recipe {
        Recipe {
            material: Material { shininess: 120.0, ..Material::default() },
            lights: vec![
                Light::directional([-0.4, 0.7, 0.6], [1.0, 1.0, 1.0], 20.0),
                Light::directional([0.9, -0.2, 0.2], [1.0, 0.6, 0.3], 4.0),
            ],
            ..Recipe::default()
        }
    }
}

#[cfg(test)]
mod tests {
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
    /// steps) against the reference (docs/conventions.md §6).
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
        adaptive_point_light_inside: "point light inside";
        adaptive_point_light_near_the_rim: "point light near the rim";
        adaptive_poles: "poles";
        adaptive_seam: "seam";
        adaptive_sixteen_lights: "16 lights";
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
    /// pass its edges (docs/conventions.md §6, "texture, minified"): the bound of the issue,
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
}
