//! The core's outputs on whatever machine runs this, for comparing two builds of it: a few
//! bakes (adaptive and fixed, textured and not), a painting and a mesh preview, each written
//! as raw little-endian f32 to `<folder>/<name>.f32`. tests/test_cross_check.py runs it
//! natively and as the arm64 build under qemu-user, so the arm64 binary (NEON) is run, not
//! only inspected.
//!
//!     cargo run --release -p matcap_core --example cross_check -- FOLDER

use std::path::PathBuf;

use glam::{Mat4, Vec3};
use matcap_core::paint::{paint, PaintSpec};
use matcap_core::preview::{render, Camera, MatcapImage, Mesh, Object, Settings};
use matcap_core::{bake_with_texture, Recipe};

const LIGHTS: &str = r#""lights": [
    {"type": "directional", "direction": [-0.5, 0.6, 0.7], "color": [1.0, 0.9, 0.8], "intensity": 1.2},
    {"type": "directional", "direction": [0.3, -0.2, -1.0], "intensity": 0.6},
    {"type": "point", "position": [0.8, 0.5, 1.5], "color": [0.4, 0.6, 1.0], "intensity": 2.0}]"#;

const PAINTING: &str = r#"{"width": 256, "height": 128, "background": [0.3, 0.35, 0.4], "shapes": [
    {"type": "circle", "center": [60, 50], "radius": 30, "color": [1, 0.2, 0.1], "edge_color": [0.1, 0.1, 0.9], "softness": 0.5},
    {"type": "triangle", "points": [[120, 10], [230, 40], [150, 120]], "colors": [[1, 0, 0], [0, 1, 0], [0, 0, 1]]},
    {"type": "point", "position": [200, 100], "size": 9, "color": [1, 1, 0.2]},
    {"type": "sphere_circle", "longitude": 30, "latitude": 60, "angular_radius": 12, "color": [0.9, 0.9, 0.9]}]}"#;

fn write(folder: &std::path::Path, name: &str, values: &[f32]) {
    let bytes: Vec<u8> = values.iter().flat_map(|v| v.to_le_bytes()).collect();
    std::fs::write(folder.join(format!("{name}.f32")), bytes).expect("the folder is writable");
}

fn main() {
    let folder = PathBuf::from(std::env::args().nth(1).expect("usage: cross_check FOLDER"));
    std::fs::create_dir_all(&folder).expect("the folder can be made");
    let painting = paint(&PaintSpec::from_value(serde_json::from_str(PAINTING).unwrap()).unwrap()).unwrap();
    write(&folder, "painting", &painting.rgba);
    let texture = painting.to_texture();
    let recipes = [
        ("default", "{\"size\": 96}".to_string(), false),
        (
            "three_lights_adaptive_textured",
            format!("{{\"size\": 96, {LIGHTS}, \"material\": {{\"shininess\": 40}}}}"),
            true,
        ),
        (
            "three_lights_fixed_3",
            format!("{{\"size\": 64, \"samples\": 3, {LIGHTS}, \"rotation\": [20, -35, 5]}}"),
            true,
        ),
        ("flip_hdr", format!("{{\"size\": 48, \"flip\": true, {LIGHTS}, \"material\": {{\"shininess\": 0}}}}"), false),
    ];
    let mut last = None;
    for (name, json, textured) in recipes {
        let recipe = Recipe::from_json(&json).unwrap();
        let matcap = bake_with_texture(&recipe, textured.then_some(&texture));
        write(&folder, &format!("{name}_diffuse"), &matcap.diffuse);
        write(&folder, &format!("{name}_specular"), &matcap.specular);
        last = Some(matcap);
    }
    let matcap = MatcapImage::of_bake(&last.expect("a bake"));
    let mesh = Mesh::uv_sphere(24, 48);
    let camera = Camera::frame(&mesh, 80, 60, Vec3::new(0.3, -1.0, 0.4)).unwrap();
    let settings = Settings { width: 80, height: 60, background: [0.05, 0.05, 0.05, 1.0], flip: false, samples: 2 };
    let objects = [Object { mesh: &mesh, matrix: Mat4::IDENTITY, base_color: [0.8, 0.7, 0.6] }];
    write(&folder, "preview", &render(&objects, &matcap, &camera, &settings).unwrap().rgba);
}
