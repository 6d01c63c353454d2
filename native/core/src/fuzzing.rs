//! The fuzz targets' bodies. `fuzz/` runs them under libFuzzer (`cargo fuzz`, nightly); they
//! live here so that the stable test suite replays every saved input through the very same
//! code (`tests/fuzz_replay.rs`). Each takes any bytes: an input the parser refuses is fine,
//! one it accepts must then work (bake, paint, load) and give finite values; a panic is the
//! finding.

use std::io::Write;

use crate::environment::EnvironmentImage;
use crate::paint::{paint, PaintSpec};
use crate::preview::load_mesh;
use crate::preview::matcap::MatcapImage;
use crate::recipe::{Samples, TextureSource, ValidRecipe};
use crate::texture::Texture;
use crate::{bake, Recipe};

/// The largest bake and canvas a target makes of an accepted document: the fuzzer looks for
/// crashes, which do not need large images (the size checks are tested on their own).
const SIDE: u32 = 16;
const CANVAS: u32 = 64;

/// JSON text as a recipe: parsed, written and read back unchanged, then baked small.
pub fn recipe_json(data: &[u8]) {
    let Ok(text) = std::str::from_utf8(data) else { return };
    let Ok(mut recipe) = Recipe::from_json(text).map(ValidRecipe::into_recipe) else { return };
    let written = recipe.to_json().expect("a recipe read from JSON text has UTF-8 paths");
    assert_eq!(Recipe::from_json(&written).expect("a written recipe reads"), recipe, "{written}");
    recipe.size = recipe.size.min(SIDE);
    if let Samples::Fixed(k) = recipe.samples {
        recipe.samples = Samples::Fixed(k.min(4));
    }
    match &mut recipe.texture {
        // A path in the input could name any file (a fifo, /dev/zero): files have their own target.
        Some(TextureSource::Image(_)) => recipe.texture = None,
        Some(TextureSource::Paint(spec)) => shrink(spec),
        None => {}
    }
    // An environment is an image file too (or a Blender world only the add-on can find).
    recipe.environment = None;
    let m = bake(&recipe).expect("a valid recipe bakes");
    assert!(m.diffuse.iter().chain(&m.specular).chain(&m.combined).all(|v| v.is_finite()));
}

/// JSON text as a painting: parsed, then painted small.
pub fn painting_json(data: &[u8]) {
    let Ok(text) = std::str::from_utf8(data) else { return };
    let Ok(mut spec) = PaintSpec::from_json(text) else { return };
    shrink(&mut spec);
    let painting = paint(&spec).expect("a valid painting paints");
    assert!(painting.rgba.iter().all(|v| v.is_finite()));
}

fn shrink(spec: &mut PaintSpec) {
    spec.width = spec.width.min(CANVAS);
    spec.height = spec.height.min(CANVAS);
    spec.image = None;
}

/// A texture file: the first byte picks the name's extension (the decoders go by content, the
/// name only hints), the rest is the file.
pub fn texture_file(data: &[u8]) {
    let Some((pick, content)) = data.split_first() else { return };
    let extension = ["png", "jpg", "exr", "hdr"][usize::from(*pick) % 4];
    if let Ok(t) = Texture::load(scratch(extension, content).path()) {
        assert!(t.texels.iter().flatten().all(|v| v.is_finite()));
    }
}

/// An environment image (the first byte picks .exr or .hdr): loaded, its pyramid built and
/// lobe maps made for a diffuse, a glossy and a mirror-like exponent, every texel finite.
pub fn environment_file(data: &[u8]) {
    let Some((pick, content)) = data.split_first() else { return };
    let extension = ["exr", "hdr"][usize::from(*pick) % 2];
    if let Ok(image) = EnvironmentImage::load(scratch(extension, content).path()) {
        for n in [1.0, 50.0, 1e5] {
            assert!(image.lobe(n).texels.iter().flatten().all(|v| v.is_finite() && *v >= 0.0));
        }
    }
}

/// A matcap file (a two-pass EXR, or any image as its diffuse).
pub fn matcap_file(data: &[u8]) {
    if let Ok(m) = MatcapImage::load(scratch("exr", data).path()) {
        let passes = std::iter::once(&m.diffuse).chain(m.specular.as_ref());
        assert!(passes.flat_map(|p| p.texels.iter().flatten()).all(|v| v.is_finite()));
    }
}

/// A mesh file: the first byte picks .glb, .gltf or .obj.
pub fn mesh_file(data: &[u8]) {
    let Some((pick, content)) = data.split_first() else { return };
    let extension = ["glb", "gltf", "obj"][usize::from(*pick) % 3];
    if let Ok(mesh) = load_mesh(scratch(extension, content).path()) {
        assert_eq!(mesh.positions.len(), mesh.normals.len());
        assert!(mesh.positions.iter().chain(&mesh.normals).flatten().all(|v| v.is_finite()));
        let n = mesh.positions.len();
        assert!(mesh.indices.iter().flatten().all(|&i| (i as usize) < n));
    }
}

/// `content` as a temporary file ending in `.extension`, removed when dropped.
fn scratch(extension: &str, content: &[u8]) -> tempfile::NamedTempFile {
    let mut file = tempfile::Builder::new().suffix(&format!(".{extension}")).tempfile().expect("a scratch file");
    file.write_all(content).expect("the scratch file written");
    file
}
