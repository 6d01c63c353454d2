//! The recipe: one versioned data type that describes a matcap (docs/recipe.md). JSON on disk,
//! the same fields in the add-on, the batch command and the Python API. Parsing rejects unknown
//! fields; `validate` (`valid`) checks every value's domain and names the field it rejects,
//! and reading a recipe gives a `ValidRecipe`, which the bakes take. A recipe is written as
//! the oldest version that holds the fields it uses (`Recipe::version`).

#[cfg(test)]
mod tests;
mod valid;

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};
use crate::limits::MAX_RECIPE_FILE_BYTES;
use crate::paint::PaintSpec;
use crate::schema::{self, RECIPE};
use crate::validate::{must_be, whole_between, ONLY_PATHS_MAY_BE_OS_NAMES};
#[cfg(test)]
pub(crate) use valid::validations;
pub use valid::ValidRecipe;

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
    /// One of Blender's bundled studio-light world HDRIs by file name ("forest.exr"), found
    /// in the worlds folder as the bake loads it (`environment::worlds`).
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
    pub fn from_json(text: &str) -> Result<ValidRecipe> {
        schema::parse_text(text, "recipe", Recipe::from_value)
    }

    /// Parse and validate a recipe given as a JSON value (what the Python binding builds).
    /// A recipe from a newer version is refused before its fields are read: they may be
    /// ones this build does not know. Any version this build reads may hold any field it
    /// knows (a version-1 file with a later field is read, and written as the version the
    /// field needs).
    pub fn from_value(value: serde_json::Value) -> Result<ValidRecipe> {
        if let Some(version) = value.get("version").and_then(serde_json::Value::as_u64) {
            check_version(version)?;
        }
        let mut recipe = ValidRecipe::new(schema::parse(value, &RECIPE, "recipe")?)?;
        // A falloff given as "none" is the default: held as not given, which is how it is
        // written (and valid either way).
        for light in &mut recipe.0.lights {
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
    pub fn from_file(path: &Path) -> Result<ValidRecipe> {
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
