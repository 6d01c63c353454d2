//! The recipe: one versioned data type that describes a matcap (docs/recipe.md). JSON on disk,
//! the same fields in the add-on, the batch command and the Python API. Parsing rejects unknown
//! fields; `validate` checks every value's domain and names the field it rejects. A recipe is
//! written as the oldest version that holds the fields it uses (`Recipe::version`).

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use crate::error::{shown_number, Error, Result};
use crate::limits::{
    MAX_COORDINATE, MAX_LEVEL, MAX_LIGHTS, MAX_RECIPE_FILE_BYTES, MAX_SAMPLES, MAX_SHININESS, MAX_SIZE, ON_THE_SURFACE,
};
use crate::paint::PaintSpec;
use crate::schema::{self, RECIPE};
use crate::validate::{
    check_colour, check_each, check_finite, check_int, check_range, must_be, whole_between, At,
    ONLY_PATHS_MAY_BE_OS_NAMES,
};

/// The newest recipe version this build reads.
pub const RECIPE_VERSION: u32 = 2;
/// The version of a recipe that uses no field added since the format began.
const FIRST_VERSION: u32 = 1;

/// A recipe's fields. Its version is not one of them: a file's `version` is checked when it is
/// read, and the version written is the one its fields need (`Recipe::version`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Recipe {
    /// Side of the square matcap in pixels, 1..=8192.
    pub size: u32,
    /// How many sub-samples each pixel gets: `"adaptive"` (the default: as many as it needs,
    /// docs/conventions.md#accuracy) or a fixed k×k, k in 1..=16.
    pub samples: Samples,
    /// Sphere rotation, Euler degrees in Blender's 'XYZ' order (docs/conventions.md#spaces).
    pub rotation: [f64; 3],
    /// Mirror the matcap left/right, as Blender's flip does.
    pub flip: bool,
    pub texture: Option<TextureSource>,
    pub material: Material,
    /// Linear RGB ambient light.
    pub ambient_light: [f64; 3],
    /// View-space lights, at most 16.
    pub lights: Vec<Light>,
    /// An HDRI that lights the sphere besides the lights and the ambient (conventions,
    /// Environment).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub environment: Option<Environment>,
}

/// Image-based light: an equirectangular image around the sphere, in Blender's world mapping.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Environment {
    /// The image file (EXR, HDR: linear; PNG, JPEG: sRGB). Relative paths are taken as a
    /// texture's are.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub image: Option<PathBuf>,
    /// One of Blender's bundled studio-light world HDRIs by file name ("forest.exr"), which
    /// the add-on and the batch command resolve to `image` before baking.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub world: Option<String>,
    /// Scales the environment's radiance.
    #[serde(default = "one")]
    pub strength: f64,
    /// The world's rotation, Euler degrees in Blender's 'XYZ' order.
    #[serde(default)]
    pub rotation: [f64; 3],
}

impl Environment {
    pub fn image(path: impl Into<PathBuf>) -> Self {
        Environment { image: Some(path.into()), world: None, strength: 1.0, rotation: [0.0; 3] }
    }

    fn validate(&self, at: &At) -> Result<()> {
        match (&self.image, &self.world) {
            (Some(_), Some(_)) | (None, None) => {
                return Err(at.invalid(
                    "needs exactly one of \"image\" (a file path) or \"world\" (a Blender world HDRI's name)",
                ))
            }
            (Some(image), None) if image.as_os_str().is_empty() => {
                return Err(at.field("image").invalid("must be a file path, not empty"))
            }
            (None, Some(world)) if !is_world_name(world) => {
                return Err(at.field("world").invalid(format!(
                    "must be the file name of one of Blender's studio-light world HDRIs, such as \"forest.exr\" (got {world:?})"
                )))
            }
            _ => {}
        }
        check_range(&at.field("strength"), self.strength, 0.0, MAX_LEVEL)?;
        check_each(&at.field("rotation"), self.rotation, -MAX_COORDINATE, MAX_COORDINATE)
    }
}

/// A bare file name (no folder, not hidden): what Blender lists in its studio-light folder.
fn is_world_name(name: &str) -> bool {
    !name.is_empty() && !name.starts_with('.') && !name.contains(['/', '\\', '\0'])
}

/// A pixel's sub-samples. JSON: the string `"adaptive"` or an integer k (k×k stratified).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(untagged, expecting = "\"adaptive\" or a whole number of sub-samples per axis")]
pub enum Samples {
    Fixed(u32),
    #[serde(with = "adaptive_word")]
    Adaptive,
}

/// `Samples::Adaptive` as the word "adaptive".
mod adaptive_word {
    use serde::{Deserialize, Deserializer, Serializer};

    pub fn serialize<S: Serializer>(s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str("adaptive")
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<(), D::Error> {
        match String::deserialize(d)?.as_str() {
            "adaptive" => Ok(()),
            other => Err(serde::de::Error::custom(format!("unknown sampling {other:?}"))),
        }
    }
}

/// Where the sphere's texture comes from.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, rename_all = "lowercase")]
pub enum TextureSource {
    /// An image file (PNG, JPEG: sRGB; EXR, HDR: linear). Relative paths are taken from the
    /// recipe file's folder (see `Recipe::from_file`), else from the working directory.
    Image(PathBuf),
    /// A texture painted from shapes (docs/painting.md).
    Paint(PaintSpec),
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Material {
    pub ka: f64,
    pub kd: f64,
    pub ks: f64,
    pub shininess: f64,
    pub ambient: [f64; 3],
    pub diffuse: [f64; 3],
    pub specular: [f64; 3],
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum LightKind {
    Directional,
    Point,
}

/// How a point light dims with its distance d from the surface point (docs/conventions.md,
/// Lighting).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Falloff {
    /// Not at all: `intensity` arrives wherever the light shines.
    #[default]
    None,
    /// As 1/d²: `intensity` is what arrives at unit distance (the sphere's radius).
    InverseSquare,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Light {
    #[serde(rename = "type", default = "default_light_kind")]
    pub kind: LightKind,
    /// Directional lights: the view-space direction *towards* the light (any non-zero length).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub direction: Option<[f64; 3]>,
    /// Point lights: the view-space position (the sphere has radius 1 at the origin), on or
    /// outside the sphere.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub position: Option<[f64; 3]>,
    /// Point lights: the distance falloff; not given, `Falloff::None`, which is written by
    /// leaving it out (a version-1 recipe has no such field).
    #[serde(default, skip_serializing_if = "is_no_falloff")]
    pub falloff: Option<Falloff>,
    #[serde(default = "white")]
    pub color: [f64; 3],
    #[serde(default = "one")]
    pub intensity: f64,
}

fn default_light_kind() -> LightKind {
    LightKind::Directional
}
fn is_no_falloff(falloff: &Option<Falloff>) -> bool {
    falloff.unwrap_or_default() == Falloff::None
}
fn white() -> [f64; 3] {
    [1.0; 3]
}
fn one() -> f64 {
    1.0
}

/// A directional light without a direction is a headlight, from the viewer.
pub const DEFAULT_DIRECTION: [f64; 3] = [0.0, 0.0, 1.0];
/// A point light without a position sits in front of the sphere, on the view axis.
pub const DEFAULT_POSITION: [f64; 3] = [0.0, 0.0, 3.0];

impl Light {
    pub fn directional(direction: [f64; 3], color: [f64; 3], intensity: f64) -> Self {
        Light {
            kind: LightKind::Directional,
            direction: Some(direction),
            position: None,
            falloff: None,
            color,
            intensity,
        }
    }

    /// A point light without a distance falloff.
    pub fn point(position: [f64; 3], color: [f64; 3], intensity: f64) -> Self {
        Light { kind: LightKind::Point, direction: None, position: Some(position), falloff: None, color, intensity }
    }
}

impl Default for Material {
    /// A warm light grey with a moderate, white highlight.
    fn default() -> Self {
        Material {
            ka: 1.0,
            kd: 1.0,
            ks: 0.5,
            shininess: 40.0,
            ambient: [0.8, 0.8, 0.8],
            diffuse: [0.8, 0.78, 0.75],
            specular: [1.0, 1.0, 1.0],
        }
    }
}

impl Default for Recipe {
    /// A studio look: a key light from the upper left, a cool fill from the lower right.
    fn default() -> Self {
        Recipe {
            size: 512,
            samples: Samples::Adaptive,
            rotation: [0.0; 3],
            flip: false,
            texture: None,
            material: Material::default(),
            ambient_light: [0.05, 0.05, 0.06],
            lights: vec![
                Light::directional([-0.55, 0.65, 0.55], [1.0, 0.98, 0.95], 1.0),
                Light::directional([0.7, -0.3, 0.35], [0.6, 0.7, 1.0], 0.3),
            ],
            environment: None,
        }
    }
}

impl Recipe {
    /// Parse and validate a JSON recipe; errors say where in the text.
    pub fn from_json(text: &str) -> Result<Recipe> {
        schema::parse_text(text, "recipe", Recipe::from_value)
    }

    /// Parse and validate a recipe given as a JSON value (what the Python binding builds).
    /// A recipe from a newer version is refused before its fields are read: they may be
    /// ones this build does not know. Any version this build reads may hold any field it
    /// knows (a version-1 file with a later field is read, and written as the version the
    /// field needs).
    pub fn from_value(value: serde_json::Value) -> Result<Recipe> {
        if let Some(version) = value.get("version").and_then(serde_json::Value::as_u64) {
            check_version(version)?;
        }
        let mut recipe: Recipe = schema::parse(value, &RECIPE, "recipe")?;
        recipe.validate()?;
        // A falloff given as "none" is the default: held as not given, which is how it is
        // written.
        for light in &mut recipe.lights {
            light.falloff = light.falloff.filter(|f| *f != Falloff::None);
        }
        Ok(recipe)
    }

    /// The version this recipe is written as: the oldest that holds every field it uses, so
    /// that one using nothing newer is read by every build. A field added since version 1
    /// joins the list with the version that brought it (and `RECIPE_VERSION` follows).
    pub fn version(&self) -> u32 {
        let uses = [
            // A point light's distance falloff.
            (2, self.lights.iter().any(|l| l.falloff.unwrap_or_default() != Falloff::None)),
        ];
        uses.into_iter().filter(|&(_, used)| used).fold(FIRST_VERSION, |newest, (version, _)| newest.max(version))
    }

    /// Read a recipe file; a relative texture path is taken from the file's folder.
    pub fn from_file(path: &Path) -> Result<Recipe> {
        let bytes = crate::files::read_input(path, "recipe", MAX_RECIPE_FILE_BYTES, "64 MiB")?;
        let text = String::from_utf8(bytes).map_err(|e| {
            Error::file(
                path,
                format!("not a recipe: the file is not UTF-8 text (at byte {})", e.utf8_error().valid_up_to()),
            )
        })?;
        let mut recipe = Recipe::from_json(&text)?;
        let relative: Vec<_> = recipe
            .image_paths()
            .filter(|(_, image)| image.is_relative())
            .map(|(field, image)| (field, path.parent().unwrap_or(Path::new("")).join(image)))
            .collect();
        for (field, resolved) in relative {
            recipe.set_path(field, resolved)?;
        }
        Ok(recipe)
    }

    /// The image files the recipe reads (its texture's, its environment's), with their fields.
    pub fn image_paths(&self) -> impl Iterator<Item = (&'static str, &Path)> {
        let texture = match &self.texture {
            Some(TextureSource::Image(image)) => Some(("texture.image", image.as_path())),
            Some(TextureSource::Paint(PaintSpec { image: Some(image), .. })) => {
                Some(("texture.paint.image", image.as_path()))
            }
            _ => None,
        };
        let environment = self.environment.as_ref().and_then(|e| e.image.as_deref()).map(|p| ("environment.image", p));
        texture.into_iter().chain(environment)
    }

    /// The recipe as JSON text, its `version` first (`Recipe::version`). A texture path that
    /// is not UTF-8 (a file name some systems allow) cannot be JSON text: an error that names
    /// the field.
    pub fn to_json(&self) -> Result<String> {
        if let Some((field, image)) = self.image_paths().find(|(_, image)| image.to_str().is_none()) {
            return Err(Error::invalid(
                field,
                format!("{} is not UTF-8, which JSON text must be: rename the file", image.display()),
            ));
        }
        /// A recipe as a file holds it.
        #[derive(Serialize)]
        struct Written<'a> {
            version: u32,
            #[serde(flatten)]
            recipe: &'a Recipe,
        }
        let written = Written { version: self.version(), recipe: self };
        Ok(serde_json::to_string_pretty(&written).expect("a recipe with UTF-8 paths always serialises"))
    }

    /// Give the path field `field` (`texture.image`, `texture.paint.image` or
    /// `environment.image`, as the recipe names it) an operating-system path that JSON cannot
    /// hold. Other fields must be text.
    pub fn set_path(&mut self, field: &str, path: PathBuf) -> Result<()> {
        let image = match (field, &mut self.texture, &mut self.environment) {
            ("texture.image", Some(TextureSource::Image(image)), _) => image,
            ("texture.paint.image", Some(TextureSource::Paint(PaintSpec { image: Some(image), .. })), _) => image,
            ("environment.image", _, Some(Environment { image: Some(image), .. })) => image,
            _ => return Err(Error::invalid(field, ONLY_PATHS_MAY_BE_OS_NAMES)),
        };
        *image = path;
        Ok(())
    }

    /// Check every value's domain (docs/recipe.md); the error names the field.
    pub fn validate(&self) -> Result<()> {
        let root = At::root("");
        check_int(&root.field("size"), self.size, 1, MAX_SIZE)?;
        if let Samples::Fixed(k) = self.samples {
            check_int(&root.field("samples"), k, 1, MAX_SAMPLES)?;
        }
        check_each(&root.field("rotation"), self.rotation, -MAX_COORDINATE, MAX_COORDINATE)?;
        let texture = root.field("texture");
        match &self.texture {
            Some(TextureSource::Image(path)) if path.as_os_str().is_empty() => {
                return Err(texture.field("image").invalid("must be a file path, not empty"));
            }
            Some(TextureSource::Paint(spec)) => spec.validate(&texture.field("paint"))?,
            _ => {}
        }
        let m = &self.material;
        let material = root.field("material");
        for (name, v) in [("ka", m.ka), ("kd", m.kd), ("ks", m.ks)] {
            check_range(&material.field(name), v, 0.0, MAX_LEVEL)?;
        }
        check_range(&material.field("shininess"), m.shininess, 0.0, MAX_SHININESS)?;
        check_colour(&material.field("ambient"), m.ambient)?;
        check_colour(&material.field("diffuse"), m.diffuse)?;
        check_colour(&material.field("specular"), m.specular)?;
        check_colour(&root.field("ambient_light"), self.ambient_light)?;
        let lights = root.field("lights");
        if self.lights.len() > MAX_LIGHTS {
            return Err(lights.invalid(format!("at most {MAX_LIGHTS} lights (got {})", self.lights.len())));
        }
        for (i, light) in self.lights.iter().enumerate() {
            light.validate(&lights.index(i))?;
        }
        match &self.environment {
            Some(environment) => environment.validate(&root.field("environment")),
            None => Ok(()),
        }
    }
}

impl Light {
    fn validate(&self, at: &At) -> Result<()> {
        match self.kind {
            LightKind::Directional => {
                if self.position.is_some() {
                    return Err(at
                        .field("position")
                        .invalid("only point lights have a position (a directional light has a direction)"));
                }
                if self.falloff.is_some() {
                    return Err(at
                        .field("falloff")
                        .invalid("only point lights have a falloff (a directional light's light never dims)"));
                }
                let d = self.direction.unwrap_or(DEFAULT_DIRECTION);
                let direction = at.field("direction");
                for (j, c) in d.iter().enumerate() {
                    check_finite(&direction.index(j), *c)?;
                }
                if d.iter().all(|c| *c == 0.0) {
                    return Err(direction.invalid("must be non-zero"));
                }
            }
            LightKind::Point => {
                if self.direction.is_some() {
                    return Err(at
                        .field("direction")
                        .invalid("only directional lights have a direction (a point light has a position)"));
                }
                let p = self.position.unwrap_or(DEFAULT_POSITION);
                let position = at.field("position");
                check_each(&position, p, -MAX_COORDINATE, MAX_COORDINATE)?;
                let distance = (p[0] * p[0] + p[1] * p[1] + p[2] * p[2]).sqrt();
                if distance < 1.0 - ON_THE_SURFACE {
                    // (Shown rounded down, so that it never reads as 1.)
                    let shown = shown_number((distance * 1000.0).floor() / 1000.0);
                    return Err(position.invalid(format!(
                        "is inside the sphere (|position| = {shown} < 1), where it lights nothing the matcap shows: place it on or outside the sphere"
                    )));
                }
            }
        }
        check_colour(&at.field("color"), self.color)?;
        check_range(&at.field("intensity"), self.intensity, 0.0, MAX_LEVEL)
    }
}

/// Versions up to this build's are read: a newer one may hold fields this build does not know,
/// or mean them differently.
fn check_version(version: u64) -> Result<()> {
    match version {
        v if v > u64::from(RECIPE_VERSION) => Err(Error::invalid(
            "version",
            format!("the recipe is version {v}, from a newer MatCap Creator; this one reads versions up to {RECIPE_VERSION}: update the add-on to use it"),
        )),
        v if v < u64::from(FIRST_VERSION) => {
            Err(Error::invalid("version", must_be(&whole_between(FIRST_VERSION, RECIPE_VERSION), v)))
        }
        _ => Ok(()),
    }
}

#[cfg(test)]
mod tests {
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
        r.lights
            .push(Light { falloff: Some(Falloff::InverseSquare), ..Light::point([0.0, 0.0, 1.05], [1.0; 3], 0.01) });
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
            lights: vec![Light {
                falloff: Some(Falloff::InverseSquare),
                ..Light::point([0.0, 0.0, 2.0], [1.0; 3], 1.0)
            }],
            ..Recipe::default()
        };
        assert_eq!(r.version(), RECIPE_VERSION);
    }

    #[test]
    fn a_newer_version_is_refused_by_its_version_before_its_fields() {
        let e = err(r#"{"version": 3, "lights": [{"type": "point", "glow": "rim"}], "ramp": [0, 1]}"#);
        assert!(
            e.starts_with(
                "version: the recipe is version 3, from a newer MatCap Creator; this one reads versions up to 2"
            ),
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
        let shape =
            r#"{"texture": {"paint": {"shapes": [{"type": "point", "position": [1, 1]}, ["circle", [5, 5], 3]]}}}"#;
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
        assert!(r
            .validate()
            .unwrap_err()
            .to_string()
            .starts_with("material.shininess: must be a finite number (got NaN)"));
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
}
