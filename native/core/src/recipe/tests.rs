//! Recipes read, written and validated: defaults, versions, and every refusal by field.

use super::*;

fn err(json: &str) -> String {
    Recipe::from_json(json).unwrap_err().to_string()
}

#[test]
fn empty_object_is_the_default_recipe() {
    assert_eq!(Recipe::from_json("{}").unwrap(), Recipe::default());
}

#[test]
fn samples_are_adaptive_by_default_or_a_fixed_count() {
    assert_eq!(Recipe::default().samples, Samples::Adaptive);
    assert!(Recipe::default().to_json().unwrap().contains(r#""samples": "adaptive""#));
    assert_eq!(Recipe::from_json(r#"{"samples": 4}"#).unwrap().samples, Samples::Fixed(4));
    assert_eq!(Recipe::from_json(r#"{"samples": "adaptive"}"#).unwrap().samples, Samples::Adaptive);
}

#[test]
fn round_trips_through_json() {
    let mut r = Recipe { texture: Some(TextureSource::Image("checker.png".into())), ..Recipe::default() };
    r.lights.push(Light::point([0.0, 2.0, 2.0], [1.0, 0.5, 0.0], 3.0));
    assert_eq!(Recipe::from_json(&r.to_json().unwrap()).unwrap(), r);
    r.lights.push(Light { falloff: Some(Falloff::InverseSquare), ..Light::point([0.0, 0.0, 1.05], [1.0; 3], 0.01) });
    assert_eq!(Recipe::from_json(&r.to_json().unwrap()).unwrap(), r);
}

/// A point light and a directional one as every build before the falloff wrote them.
const VERSION_1_TEXT: &str = r#"{
  "version": 1,
  "size": 64,
  "samples": "adaptive",
  "rotation": [
    0.0,
    0.0,
    0.0
  ],
  "flip": false,
  "texture": null,
  "material": {
    "ka": 1.0,
    "kd": 1.0,
    "ks": 0.5,
    "shininess": 40.0,
    "ambient": [
      0.8,
      0.8,
      0.8
    ],
    "diffuse": [
      0.8,
      0.78,
      0.75
    ],
    "specular": [
      1.0,
      1.0,
      1.0
    ]
  },
  "ambient_light": [
    0.05,
    0.05,
    0.06
  ],
  "lights": [
    {
      "type": "directional",
      "direction": [
        -0.5,
        0.6,
        0.6
      ],
      "color": [
        1.0,
        1.0,
        1.0
      ],
      "intensity": 1.0
    },
    {
      "type": "point",
      "position": [
        0.5,
        -2.0,
        3.0
      ],
      "color": [
        1.0,
        0.5,
        0.25
      ],
      "intensity": 0.5
    }
  ]
}"#;

fn version_1_recipe() -> Recipe {
    Recipe {
        size: 64,
        lights: vec![
            Light::directional([-0.5, 0.6, 0.6], [1.0; 3], 1.0),
            Light::point([0.5, -2.0, 3.0], [1.0, 0.5, 0.25], 0.5),
        ],
        ..Recipe::default()
    }
}

#[test]
fn a_recipe_that_uses_no_newer_field_is_written_as_version_1_as_before() {
    let r = version_1_recipe();
    assert_eq!(r.version(), 1);
    assert_eq!(r.to_json().unwrap(), VERSION_1_TEXT);
    assert_eq!(Recipe::from_json(VERSION_1_TEXT).unwrap(), r);
    // A falloff given as "none" is the default, written as it was: not at all.
    let none = VERSION_1_TEXT.replace(r#""type": "point","#, r#""type": "point", "falloff": "none","#);
    assert_eq!(Recipe::from_json(&none).unwrap(), r);
    assert_eq!(Recipe::from_json(&none).unwrap().to_json().unwrap(), VERSION_1_TEXT);
    // A version-2 file that uses nothing newer is written as version 1, which every build reads.
    let two = VERSION_1_TEXT.replace(r#""version": 1"#, r#""version": 2"#);
    assert_eq!(Recipe::from_json(&two).unwrap().to_json().unwrap(), VERSION_1_TEXT);
    assert_eq!(Recipe::default().version(), 1);
    assert!(Recipe::default().to_json().unwrap().starts_with("{\n  \"version\": 1,\n  \"size\": 512,"));
}

#[test]
fn a_recipe_with_a_falloff_is_written_as_version_2_and_reads_back() {
    let mut r = version_1_recipe();
    r.lights[1].falloff = Some(Falloff::InverseSquare);
    assert_eq!(r.version(), 2);
    let written = r.to_json().unwrap();
    let expected = VERSION_1_TEXT
        .replace(r#""version": 1"#, r#""version": 2"#)
        .replace("        3.0\n      ],\n", "        3.0\n      ],\n      \"falloff\": \"inverse_square\",\n");
    assert_eq!(written, expected);
    assert_eq!(Recipe::from_json(&written).unwrap(), r);
    // A version-1 file that uses the falloff is read all the same, and written as version 2.
    let one = written.replace(r#""version": 2"#, r#""version": 1"#);
    assert_eq!(Recipe::from_json(&one).unwrap(), r);
    assert_eq!(Recipe::from_json(&one).unwrap().to_json().unwrap(), written);
    // A file without a version reads as the fields say.
    assert_eq!(
        Recipe::from_json(r#"{"lights": [{"type": "point", "falloff": "inverse_square"}]}"#).unwrap().version(),
        2
    );
}

#[test]
fn a_recipe_using_every_newer_field_needs_the_newest_version() {
    let r = Recipe {
        lights: vec![Light { falloff: Some(Falloff::InverseSquare), ..Light::point([0.0, 0.0, 2.0], [1.0; 3], 1.0) }],
        ..Recipe::default()
    };
    assert_eq!(r.version(), RECIPE_VERSION);
}

#[test]
fn a_newer_version_is_refused_by_its_version_before_its_fields() {
    let e = err(r#"{"version": 3, "lights": [{"type": "point", "glow": "rim"}], "ramp": [0, 1]}"#);
    assert!(
        e.starts_with("version: the recipe is version 3, from a newer MatCap Creator; this one reads versions up to 2"),
        "{e}"
    );
    let e = Recipe::from_value(serde_json::json!({"version": 7, "colour": 1})).unwrap_err().to_string();
    assert!(e.starts_with("version: the recipe is version 7, from a newer MatCap Creator"), "{e}");
}

#[test]
fn a_point_light_on_the_surface_is_allowed_and_one_inside_is_refused() {
    let at = |p: [f64; 3]| Recipe { lights: vec![Light::point(p, [1.0; 3], 1.0)], ..Recipe::default() }.validate();
    // On the surface, exactly or as float32 rounding leaves it (Blender's properties).
    for p in [[0.0, 0.0, 1.0], [0.6, 0.0, 0.8], [f64::from(0.707_106_77f32), f64::from(0.707_106_77f32), 0.0]] {
        assert!(at(p).is_ok(), "{p:?}");
    }
    assert!(at([0.0, 0.0, 1.0 + 1e-9]).is_ok() && at([0.0, 0.0, 1.0 - 1e-7]).is_ok());
    for (p, shown) in [([0.0, 0.0, 0.0], "0"), ([0.0, 0.42, 0.0], "0.42"), ([0.0, 0.0, -0.9999], "0.999")] {
        let e = at(p).unwrap_err().to_string();
        assert_eq!(
            e,
            format!("lights[0].position: is inside the sphere (|position| = {shown} < 1), where it lights nothing the matcap shows: place it on or outside the sphere")
        );
    }
    // The default position (no position given) is outside.
    assert!(Recipe::from_json(r#"{"lights": [{"type": "point"}]}"#).is_ok());
}

#[test]
fn errors_name_the_field_and_say_what_is_allowed() {
    let cases = [
        (r#"{"size": 0}"#, "size: must be a whole number between 1 and 8192 (got 0); at line 1, column 10"),
        (r#"{"size": -5}"#, "size: must be a whole number between 1 and 8192 (got -5); at line 1, column 10"),
        (r#"{"samples": "fast"}"#, "samples: must be \"adaptive\" or a whole number between 1 and 16 (got the text \"fast\"); at line 1, column 13"),
        (r#"{"material": {"shininess": -1}}"#, "material.shininess: must be a number between 0 and 1000000 (got -1); at line 1, column 28"),
        (r#"{"material": {"colour": [1,1,1]}}"#, "material.colour: unknown field; the material has ka, kd, ks, shininess, ambient, diffuse, specular; at line 1, column 25"),
        (r#"{"lights": [{}, {}, {"type": "directional", "direction": [0, 0, 0]}]}"#, "lights[2].direction: must be non-zero; at line 1, column 58"),
        (r#"{"lights": [{"type": "spot"}]}"#, "lights[0].type: must be \"directional\" or \"point\" (got the text \"spot\"); at line 1, column 22"),
        (r#"{"lights": [{"color": [1, -1, 1]}]}"#, "lights[0].color[1]: must be a number between 0 and 10000 (got -1); at line 1, column 27"),
        (r#"{"version": 3}"#, "version: the recipe is version 3, from a newer MatCap Creator; this one reads versions up to 2: update the add-on to use it; at line 1, column 13"),
        (r#"{"version": 0}"#, "version: must be a whole number between 1 and 2 (got 0); at line 1, column 13"),
        (r#"{"lights": [{}, {}, {"type": "point", "falloff": "quadratic"}]}"#, "lights[2].falloff: must be \"none\" or \"inverse_square\" (got the text \"quadratic\"); at line 1, column 50"),
        (r#"{"lights": [{"type": "directional", "falloff": "inverse_square"}]}"#, "lights[0].falloff: only point lights have a falloff (a directional light's light never dims); at line 1, column 48"),
        (r#"{"lights": [{"falloff": "none"}]}"#, "lights[0].falloff: only point lights have a falloff (a directional light's light never dims); at line 1, column 25"),
        (r#"{"lights": [{}, {"type": "point", "position": [0.1, 0.2, 0.3]}]}"#, "lights[1].position: is inside the sphere (|position| = 0.374 < 1), where it lights nothing the matcap shows: place it on or outside the sphere; at line 1, column 47"),
        (r#"{"texture": {"video": "a.mp4"}}"#, "texture.video: unknown field; a texture has image, paint; at line 1, column 23"),
        ("{", "recipe: not valid JSON at line 1, column 1: the text ends too soon (a closing bracket or quote is missing)"),
        ("{} {}", "recipe: not valid JSON at line 1, column 4: more text after the end of the document"),
        ("{\n  \"material\": {\"ks\": NaN}\n}", "recipe: not valid JSON at line 2, column 22: NaN and infinity are not numbers JSON can hold: write a finite number"),
        (r#"{"texture": {"paint": {"shapes": [{"type": "circle", "colour": [1,1,1]}]}}}"#,
         "texture.paint.shapes[0].colour: unknown field (did you mean \"color\"?); a circle has type, center, radius, color, edge_color, softness, opacity; at line 1, column 64"),
    ];
    for (json, message) in cases {
        assert_eq!(err(json), message);
    }
    let mixed = r#"{"lights": [{"type": "directional", "position": [0, 0, 1]}]}"#;
    assert!(err(mixed).starts_with("lights[0].position: only point lights"));
    assert!(err(r#"{"texture": {"image": ""}}"#).starts_with("texture.image: "));
    // A byte-order mark, as Windows editors write one, is no error.
    assert_eq!(Recipe::from_json("\u{feff}{\"size\": 64}").unwrap().size, 64);
}

#[test]
fn objects_must_be_objects_not_arrays() {
    assert_eq!(err("[]"), "recipe: must be an object (the recipe, a dict in Python), got an empty list");
    assert!(err(r#"{"material": [2.0, 1, 0.5, 40]}"#).starts_with("material: must be an object (the material"));
    assert!(err(r#"{"lights": [{}, []]}"#).starts_with("lights[1]: must be an object (a light"));
    let shape = r#"{"texture": {"paint": {"shapes": [{"type": "point", "position": [1, 1]}, ["circle", [5, 5], 3]]}}}"#;
    assert!(err(shape).starts_with("texture.paint.shapes[1]: must be an object (a shape)"), "{}", err(shape));
    assert!(err(r#"{"texture": {"paint": [8, 4]}}"#).starts_with("texture.paint: must be an object (a painting"));
    // Arrays stay arrays.
    assert!(err(r#"{"rotation": {"x": 1}}"#)
        .starts_with("rotation: must be 3 numbers (degrees about X, Y, Z), got an object"));
}

#[cfg(unix)]
#[test]
fn a_path_json_cannot_hold_names_its_field() {
    use std::os::unix::ffi::OsStrExt;
    let odd = PathBuf::from(std::ffi::OsStr::from_bytes(b"x\xff.png"));
    let mut r = Recipe::from_json(r#"{"texture": {"image": "placeholder"}}"#).unwrap();
    r.set_path("texture.image", odd.clone()).unwrap();
    assert_eq!(r.texture, Some(TextureSource::Image(odd.clone())));
    assert!(r.to_json().unwrap_err().to_string().starts_with("texture.image: "), "{:?}", r.to_json());
    let mut painted = Recipe::from_json(r#"{"texture": {"paint": {"image": "p"}}}"#).unwrap();
    painted.set_path("texture.paint.image", odd.clone()).unwrap();
    assert!(painted.to_json().unwrap_err().to_string().starts_with("texture.paint.image: "));
    let e = Recipe::default().set_path("lights[0].type", odd).unwrap_err().to_string();
    assert!(e.starts_with("lights[0].type: must be UTF-8 text"), "{e}");
}

#[test]
fn too_many_lights() {
    let r = Recipe { lights: vec![Light::directional([0.0, 0.0, 1.0], [1.0; 3], 1.0); 17], ..Default::default() };
    assert!(r.validate().unwrap_err().to_string().starts_with("lights: at most 16"));
}

#[test]
fn non_finite_values_from_rust_callers_are_rejected() {
    let mut r = Recipe::default();
    r.material.shininess = f64::NAN;
    assert!(r.validate().unwrap_err().to_string().starts_with("material.shininess: must be a finite number (got NaN)"));
    let mut r = Recipe::default();
    r.lights[1].direction = Some([0.0, f64::INFINITY, 0.0]);
    assert!(r.validate().unwrap_err().to_string().starts_with("lights[1].direction[1]: "));
}

#[test]
fn relative_texture_paths_follow_the_recipe_file() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("r.json");
    std::fs::write(&path, r#"{"texture": {"image": "tex/a.png"}}"#).unwrap();
    let r = Recipe::from_file(&path).unwrap();
    assert_eq!(r.texture, Some(TextureSource::Image(dir.path().join("tex/a.png"))));
}
