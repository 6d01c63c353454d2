use std::path::{Path, PathBuf};

use super::*;
use crate::bake::bake;
use crate::recipe::{Material, Samples};
use crate::reference::recipes::{sun_and_sky, write_exr};

fn lit_only_by(image: &Path, shininess: f64, size: u32) -> Recipe {
    Recipe {
        size,
        samples: Samples::Adaptive,
        material: Material {
            ka: 0.0,
            kd: 0.8,
            ks: 0.5,
            shininess,
            ambient: [0.0; 3],
            diffuse: [0.8, 0.78, 0.75],
            specular: [1.0; 3],
        },
        ambient_light: [0.0; 3],
        lights: vec![],
        environment: Some(Environment::image(image)),
        ..Recipe::default()
    }
}

fn sunset() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../tests/data/environment/sunset.exr")
}

/// The combined image's error against the reference at 128² for shininess 1, 10, 100 and
/// 1000 (the reference's diffuse pass is the same for all four: made once).
fn assert_within_bounds_of_the_reference(image: &Path) {
    use crate::reference::{bake_reference, srgb8_error};
    let mut diffuse_only = lit_only_by(image, 1.0, 128);
    diffuse_only.material.ks = 0.0;
    let diffuse = bake_reference(&diffuse_only, None).combined;
    for n in [1.0, 10.0, 100.0, 1000.0] {
        let recipe = lit_only_by(image, n, 128);
        let mut specular_only = recipe.clone();
        specular_only.material.kd = 0.0;
        let specular = bake_reference(&specular_only, None).combined;
        let reference: Vec<f64> = diffuse.iter().zip(&specular).map(|(d, s)| d + s).collect();
        let e = srgb8_error(&bake(&recipe).unwrap().combined, &reference, 128);
        eprintln!("{} shininess {n}: RMSE {:.3}, p99 {:.3}, max {:.2}", image.display(), e.rmse, e.p99, e.max);
        assert!(e.rmse <= 0.5 && e.p99 <= 2.0, "shininess {n}: {e:?}");
    }
}

#[test]
fn a_bundled_blender_hdri_is_within_bounds_of_the_reference() {
    assert_within_bounds_of_the_reference(&sunset());
}

#[test]
fn a_tiny_sun_is_within_bounds_of_the_reference() {
    let dir = tempfile::tempdir().unwrap();
    let sun = dir.path().join("sun.exr");
    // A sun of 2° radius: 0.03 % of the sphere.
    write_exr(&sun, 1024, 512, &sun_and_sky(1024, 512, [-0.5, -1.0, 0.6], 2.0, 200.0));
    assert_within_bounds_of_the_reference(&sun);
}

fn constant_image(dir: &Path, w: usize, h: usize, value: f32) -> PathBuf {
    let path = dir.join(format!("constant_{w}x{h}.exr"));
    write_exr(&path, w, h, &vec![[value; 3]; w * h]);
    path
}

#[test]
fn a_constant_environment_gives_irradiance_one_and_the_specular_colour() {
    let dir = tempfile::tempdir().unwrap();
    for (w, h) in [(64, 32), (1, 1), (7, 5)] {
        let image = constant_image(dir.path(), w, h, 1.0);
        for shininess in [0.0, 1.0, 40.0, 1e4, 1e6] {
            let mut recipe = lit_only_by(&image, shininess, 32);
            recipe.material.kd = 1.0;
            let m = bake(&recipe).unwrap();
            let (kd, ks) = (recipe.material.diffuse, recipe.material.ks);
            for (p, (d, s)) in m.diffuse.iter().zip(&m.specular).enumerate() {
                let (d, s) = (*d as f64, *s as f64);
                assert!((d - kd[p % 3]).abs() <= 1e-3 && (s - ks).abs() <= 1e-3, "{w}×{h}, n {shininess}: {d} {s}");
            }
        }
    }
}

/// An image lit only by a small bright patch in world direction `towards`.
fn spot(dir: &Path, towards: [f64; 3]) -> PathBuf {
    let path = dir.join(format!("spot_{towards:?}.exr"));
    let mut texels = sun_and_sky(512, 256, towards, 3.0, 100.0);
    for t in &mut texels {
        if t[0] < 1.0 {
            *t = [0.0; 3];
        }
    }
    write_exr(&path, 512, 256, &texels);
    path
}

/// The pixel (column, row) where the specular pass peaks.
fn highlight(recipe: &Recipe) -> (usize, usize) {
    let m = bake(recipe).unwrap();
    let at = (0..m.size * m.size).max_by(|a, b| m.specular[a * 3].total_cmp(&m.specular[b * 3])).unwrap();
    (at % m.size, at / m.size)
}

/// The pixel whose normal reflects the view towards view direction `r`.
fn pixel_reflecting(r: [f64; 3], size: usize) -> (f64, f64) {
    let n = V3::new(r[0], r[1], r[2] + 1.0);
    let n = n.scale(1.0 / n.length());
    let s = size as f64;
    ((0.5 + 0.496 * n.x) * s, (0.5 - 0.496 * n.y) * s)
}

#[test]
fn the_world_is_seen_from_the_front_view_in_blenders_mapping() {
    let dir = tempfile::tempdir().unwrap();
    // World +X is the image's centre column, and the viewer's right in a front view; world +Z
    // is up; world −Y faces the viewer.
    for (world, view) in
        [([1.0, 0.0, 0.0], [1.0, 0.0, 0.0]), ([0.0, 0.0, 1.0], [0.0, 1.0, 0.0]), ([0.0, -1.0, 0.0], [0.0, 0.0, 1.0])]
    {
        let recipe = lit_only_by(&spot(dir.path(), world), 1000.0, 256);
        let (c, r) = highlight(&recipe);
        let (x, y) = pixel_reflecting(view, 256);
        assert!(
            (c as f64 + 0.5 - x).abs() <= 2.0 && (r as f64 + 0.5 - y).abs() <= 2.0,
            "{world:?}: {c}, {r} for {x}, {y}"
        );
    }
    // Turned 90° about Z, world +X comes round to face the viewer (ω_world = R·B·ω).
    let mut turned = lit_only_by(&spot(dir.path(), [1.0, 0.0, 0.0]), 1000.0, 256);
    turned.environment.as_mut().unwrap().rotation = [0.0, 0.0, 90.0];
    let (c, r) = highlight(&turned);
    assert!((c as i64 - 128).abs() <= 2 && (r as i64 - 128).abs() <= 2, "{c}, {r}");
}

#[test]
fn the_diffuse_term_faces_the_light() {
    let dir = tempfile::tempdir().unwrap();
    let mut recipe = lit_only_by(&spot(dir.path(), [1.0, 0.0, 0.0]), 10.0, 64);
    recipe.material.ks = 0.0;
    let m = bake(&recipe).unwrap();
    let at = |c: usize, r: usize| m.diffuse[(r * 64 + c) * 3];
    assert!(
        at(60, 32) > at(32, 32) && at(32, 32) > at(4, 32) && at(4, 32) == 0.0,
        "{} {} {}",
        at(60, 32),
        at(32, 32),
        at(4, 32)
    );
}

#[test]
fn a_tiny_sun_neither_vanishes_nor_aliases() {
    // A sun of 0.5° radius (0.002 % of the sphere), turned a quarter degree at a time: the
    // highlight's light moves with it, smoothly, for a mirror and for a broad lobe.
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("tiny.exr");
    let mut texels = sun_and_sky(2048, 1024, [0.3, -1.0, 0.4], 0.5, 5e4);
    texels.iter_mut().filter(|t| t[0] < 100.0).for_each(|t| *t = [0.0; 3]);
    write_exr(&path, 2048, 1024, &texels);
    for shininess in [100.0, 1e4] {
        let totals: Vec<f64> = (0..8)
            .map(|step| {
                let mut recipe = lit_only_by(&path, shininess, 128);
                recipe.environment.as_mut().unwrap().rotation = [0.0, 0.0, step as f64 * 0.25];
                let m = bake(&recipe).unwrap();
                assert!(m.specular.iter().all(|v| v.is_finite()));
                m.specular.iter().map(|v| *v as f64).sum()
            })
            .collect();
        let (lo, hi) = totals.iter().fold((f64::MAX, 0.0f64), |(lo, hi), t| (lo.min(*t), hi.max(*t)));
        assert!(lo > 0.0 && hi / lo < 1.1, "shininess {shininess}: {totals:?}");
    }
}

#[test]
fn bad_environments_are_clear_errors() {
    let dir = tempfile::tempdir().unwrap();
    let missing = bake(&lit_only_by(&dir.path().join("nowhere.exr"), 10.0, 8)).unwrap_err().to_string();
    assert!(missing.contains("nowhere.exr") && missing.contains("environment image"), "{missing}");
    let tall = dir.path().join("tall.exr");
    exr::prelude::write_rgb_file(&tall, 1, crate::texture::MAX_TEXTURE_SIDE as usize + 1, |_, _| (0.0f32, 0.0, 0.0))
        .unwrap();
    let e = bake(&lit_only_by(&tall, 10.0, 8)).unwrap_err().to_string();
    assert!(e.ends_with("tall.exr: not a readable environment image: too large: at most 16384 pixels a side and 1024 MiB decoded are read"), "{e}");
    let nan = dir.path().join("nan.exr");
    let mut texels = vec![[1.0f32; 3]; 8 * 4];
    texels[5][1] = f32::NAN;
    write_exr(&nan, 8, 4, &texels);
    let e = bake(&lit_only_by(&nan, 10.0, 8)).unwrap_err().to_string();
    assert!(e.contains("nan.exr") && e.contains("NaN"), "{e}");
    let mut world = lit_only_by(&nan, 10.0, 8);
    world.environment = Some(Environment { image: None, world: Some("forest.exr".into()), ..Environment::image("") });
    let e = bake(&world).unwrap_err().to_string();
    assert!(e.starts_with("environment.world: \"forest.exr\" names one of Blender's bundled world HDRIs"), "{e}");
}

#[test]
fn negative_and_huge_texels_give_a_defined_finite_result() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("wild.exr");
    let mut texels = vec![[0.5f32; 3]; 16 * 8];
    texels[3] = [-5.0, 1e30, 0.0];
    write_exr(&path, 16, 8, &texels);
    let m = bake(&lit_only_by(&path, 50.0, 16)).unwrap();
    assert!(m.combined.iter().all(|v| v.is_finite() && *v >= 0.0));
}

#[test]
fn an_image_that_is_not_2_to_1_is_read_and_reported() {
    let square = Texture::new(4, 4, vec![[1.0; 3]; 16]).unwrap();
    assert_eq!(warnings(&square).len(), 1);
    assert!(warnings(&square)[0].contains("4×4, not 2:1"));
    assert!(warnings(&Texture::new(8, 4, vec![[1.0; 3]; 32]).unwrap()).is_empty());
}

#[test]
fn recipes_name_their_environment_fields() {
    let cases = [
        (
            r#"{"environment": {"strength": 1}}"#,
            "environment: needs exactly one of \"image\" (a file path) or \"world\"",
        ),
        (r#"{"environment": {"image": "a.exr", "world": "forest.exr"}}"#, "environment: needs exactly one of"),
        (
            r#"{"environment": {"image": "a.exr", "strength": -1}}"#,
            "environment.strength: must be a number between 0 and 10000 (got -1)",
        ),
        (
            r#"{"environment": {"world": "../x.exr"}}"#,
            "environment.world: must be the file name of one of Blender's studio-light world HDRIs",
        ),
        (r#"{"environment": {"image": "a.exr", "rotation": [0, 0]}}"#, "environment.rotation: must be 3 numbers"),
        (
            r#"{"environment": {"image": "a.exr", "blur": 2}}"#,
            "environment.blur: unknown field; an environment has image, world, strength, rotation",
        ),
    ];
    for (json, start) in cases {
        let e = Recipe::from_json(json).unwrap_err().to_string();
        assert!(e.starts_with(start), "{json}: {e}");
    }
    let r = Recipe::from_json(r#"{"environment": {"world": "forest.exr", "rotation": [0, 0, 45]}}"#).unwrap();
    assert_eq!(Recipe::from_json(&r.to_json().unwrap()).unwrap(), r);
    assert_eq!(r.environment.as_ref().unwrap().strength, 1.0);
}

#[test]
fn a_relative_environment_path_follows_the_recipe_file() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("r.json");
    std::fs::write(&path, r#"{"environment": {"image": "hdri/sky.exr"}}"#).unwrap();
    let r = Recipe::from_file(&path).unwrap();
    assert_eq!(r.into_recipe().environment.unwrap().image, Some(dir.path().join("hdri/sky.exr")));
}

#[test]
fn an_environment_is_prefiltered_once_until_its_file_changes() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("sky.png");
    image::save_buffer(&path, &[128; 4 * 2 * 3], 4, 2, image::ExtendedColorType::Rgb8).unwrap();
    let first = EnvironmentImage::cached(&path).unwrap();
    assert!(Arc::ptr_eq(&first, &EnvironmentImage::cached(&path).unwrap()), "the same pyramid and maps");
    image::save_buffer(&path, &[255; 8 * 2 * 3], 8, 2, image::ExtendedColorType::Rgb8).unwrap();
    let second = EnvironmentImage::cached(&path).unwrap();
    assert!(!Arc::ptr_eq(&first, &second) && second.image().width == 8);
}
