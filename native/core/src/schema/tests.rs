//! The schema against the types serde reads, and its messages and locator.

use super::json_text::locate;
use super::walk::{check, looks_like};
use super::*;
use crate::paint::PaintSpec;
use crate::Recipe;
use serde_json::json;

/// A recipe with every field there is, each optional one given: the documents the schema
/// is held to.
fn full_recipes() -> Vec<Value> {
    let shapes = json!([
        {"type": "point", "position": [1, 2], "size": 3, "color": [1, 0, 0], "round": false, "opacity": 0.5},
        {"type": "triangle", "points": [[0, 0], [4, 0], [0, 4]], "colors": [[1, 0, 0], [0, 1, 0], [0, 0, 1]], "opacity": 1},
        {"type": "circle", "center": [5, 5], "radius": 3, "color": [1, 1, 1], "edge_color": [0, 0, 0],
         "softness": 0.5, "opacity": 1},
        {"type": "sphere_circle", "longitude": 10, "latitude": 20, "angular_radius": 5, "color": [1, 1, 0],
         "edge_color": [0, 1, 1], "softness": 0.2, "opacity": 0.9},
    ]);
    let common = json!({
        "version": 2, "size": 64, "samples": 4, "rotation": [1, 2, 3], "flip": true,
        "material": {"ka": 1, "kd": 1, "ks": 0.5, "shininess": 40, "ambient": [0.8, 0.8, 0.8],
                     "diffuse": [0.8, 0.7, 0.6], "specular": [1, 1, 1]},
        "ambient_light": [0.1, 0.1, 0.1],
        "lights": [
            {"type": "directional", "direction": [0, 0, 1], "color": [1, 1, 1], "intensity": 1},
            {"type": "point", "position": [0, 2, 2], "falloff": "inverse_square", "color": [1, 0.5, 0], "intensity": 2},
        ],
    });
    let with = |texture: Value| {
        let mut recipe = common.clone();
        recipe["texture"] = texture;
        recipe
    };
    vec![
        with(json!({"paint": {"width": 16, "height": 8, "background": [0.5, 0.5, 0.5],
                              "interpolation": "linear", "image": "under.png", "shapes": shapes}})),
        with(json!({"image": "checker.png"})),
    ]
}

/// Every value in `v` by its JSON pointer, containers included.
fn pointers(v: &Value, at: String, out: &mut Vec<String>) {
    match v {
        Value::Object(map) => map.iter().for_each(|(k, v)| pointers(v, format!("{at}/{k}"), out)),
        Value::Array(items) => items.iter().enumerate().for_each(|(i, v)| pointers(v, format!("{at}/{i}"), out)),
        _ => {}
    }
    out.push(at);
}

#[test]
fn the_full_recipes_pass_and_hold_every_field_a_recipe_writes() {
    for recipe in full_recipes() {
        let parsed = Recipe::from_value(recipe.clone()).unwrap();
        let written: Value = serde_json::from_str(&parsed.to_json().unwrap()).unwrap();
        let (mut given, mut wrote) = (Vec::new(), Vec::new());
        pointers(&recipe, String::new(), &mut given);
        pointers(&written, String::new(), &mut wrote);
        given.sort();
        wrote.sort();
        assert_eq!(given, wrote, "the test's recipe and what the types write differ");
    }
}

/// The schema stands between the user and serde: whatever serde would refuse, it refuses
/// first (in our words), so serde's messages never reach anyone.
#[test]
fn the_schema_refuses_whatever_serde_would_and_speaks_no_parser_jargon() {
    let wrong = [
        json!(null),
        json!(true),
        json!("x"),
        json!(1.5),
        json!(-5),
        json!(7),
        json!(1e12),
        json!([]),
        json!([1, 2, 3]),
        json!([1, 2]),
        json!([[1, 2]]),
        json!({}),
        json!({"zz": 1}),
        json!({"type": "circle"}),
    ];
    let jargon = ["u32", "u64", "f64", "invalid type", "expected", "struct", "variant", "map", "sequence", "`"];
    let mut refused = 0;
    for recipe in full_recipes() {
        let mut at = Vec::new();
        pointers(&recipe, String::new(), &mut at);
        for pointer in at.iter().filter(|p| !p.is_empty()) {
            for bad in &wrong {
                let mut v = recipe.clone();
                *v.pointer_mut(pointer).unwrap() = bad.clone();
                match check(&mut v, &RECIPE, &At::root("")) {
                    Ok(()) => assert!(
                        serde_json::from_value::<Recipe>(v.clone()).is_ok(),
                        "{pointer} = {bad}: the schema passed what serde refuses"
                    ),
                    Err(e) => {
                        refused += 1;
                        let text = e.to_string();
                        assert!(!jargon.iter().any(|j| text.contains(j)), "{pointer} = {bad}: {text}");
                    }
                }
            }
            // An extra field in every object.
            let mut v = recipe.clone();
            if let Some(Value::Object(map)) = v.pointer_mut(pointer) {
                map.insert("zz".into(), json!(1));
                let e = check(&mut v, &RECIPE, &At::root("")).unwrap_err().to_string();
                assert!(e.contains(".zz: unknown field") || e.starts_with("zz: "), "{pointer}: {e}");
            }
        }
    }
    assert!(refused > 1000, "only {refused} mutations refused");
}

#[test]
fn whole_floats_are_whole_numbers() {
    let r = Recipe::from_json(r#"{"size": 512.0, "samples": 4.0, "texture": {"paint": {"width": 64.0}}}"#).unwrap();
    assert_eq!((r.size, r.samples), (512, crate::recipe::Samples::Fixed(4)));
}

#[test]
fn slips_get_a_suggestion_and_others_do_not() {
    assert!(looks_like("color", "colour"));
    assert!(looks_like("shininess", "Shininess"));
    assert!(looks_like("intensity", "intensty"));
    assert!(!looks_like("ka", "kz"));
    assert!(!looks_like("radius", "center"));
}

#[test]
fn positions_point_at_the_value() {
    let text = "{\n  \"lights\": [\n    {},\n    {\"direction\": [0, \"up\", 0]}\n  ]\n}";
    assert_eq!(locate(text, "lights[1].direction[1]"), Some((4, 23)));
    assert_eq!(locate(text, "lights[1]"), Some((4, 5)));
    assert_eq!(locate(text, "lights[2]"), None);
    assert_eq!(locate(r#"{"a": {"b]": 1}, "a": {"c": "}"}}"#, "a.c"), Some((1, 29)));
}

#[test]
fn a_painting_speaks_for_itself() {
    let e = PaintSpec::from_json("null").unwrap_err().to_string();
    assert_eq!(e, "painting: must be an object (a painting, a dict in Python), got null");
    let e = PaintSpec::from_json("{\"shapes\": [{\"type\": \"circle\", \"center\": [1, 1], \"radius\": \"big\"}]}")
        .unwrap_err();
    assert_eq!(e.to_string(), "shapes[0].radius: must be a number (got the text \"big\"); at line 1, column 60");
}
