//! A recipe's domain checks (docs/recipe.md): every value in its range, each refusal naming
//! its field; and `ValidRecipe`, a recipe that has passed them, which the bakes and exports
//! take, so that a call validates its recipe once, where it enters the core.

use std::ops::Deref;
use std::path::PathBuf;

use super::{Environment, Light, LightKind, Recipe, Samples, TextureSource, DEFAULT_DIRECTION, DEFAULT_POSITION};
use crate::error::{shown_number, Error, Result};
use crate::limits::{MAX_COORDINATE, MAX_LEVEL, MAX_LIGHTS, MAX_SAMPLES, MAX_SHININESS, MAX_SIZE, ON_THE_SURFACE};
use crate::validate::{check_colour, check_each, check_finite, check_int, check_range, At};

/// A recipe that `Recipe::validate` has passed: what reading a recipe gives
/// (`Recipe::from_value`, `from_json`, `from_file`) and what `bake_on`, `bake_to_file_on`
/// and `export::bake_to_file` take. Only `new` and the readers make one, and it is never
/// changed but by `set_path` and by the readers' marking of a falloff not given (which no
/// check reads), so holding one is the proof that its recipe is valid and nothing on a
/// call's way down validates it again.
#[derive(Clone, Debug, PartialEq)]
pub struct ValidRecipe(pub(super) Recipe);

impl ValidRecipe {
    /// `recipe`, validated.
    pub fn new(recipe: Recipe) -> Result<ValidRecipe> {
        recipe.validate()?;
        Ok(ValidRecipe(recipe))
    }

    pub fn into_recipe(self) -> Recipe {
        self.0
    }

    /// `Recipe::set_path` on the valid recipe: the path replaces one already checked, and is
    /// refused as `validate` refuses it where it is empty.
    pub fn set_path(&mut self, field: &str, path: PathBuf) -> Result<()> {
        if path.as_os_str().is_empty() {
            return Err(Error::invalid(field, "must be a file path, not empty"));
        }
        self.0.set_path(field, path)
    }
}

/// A valid recipe equals a recipe of the same fields.
impl PartialEq<Recipe> for ValidRecipe {
    fn eq(&self, recipe: &Recipe) -> bool {
        self.0 == *recipe
    }
}

impl Deref for ValidRecipe {
    type Target = Recipe;

    fn deref(&self) -> &Recipe {
        &self.0
    }
}

#[cfg(test)]
thread_local! {
    /// How many times `Recipe::validate` ran on this thread: the tests hold each call to one.
    static VALIDATIONS: std::cell::Cell<usize> = const { std::cell::Cell::new(0) };
}

/// How many recipes this thread has validated so far.
#[cfg(test)]
pub(crate) fn validations() -> usize {
    VALIDATIONS.with(std::cell::Cell::get)
}

impl Recipe {
    /// Check every value's domain (docs/recipe.md); the error names the field.
    pub fn validate(&self) -> Result<()> {
        #[cfg(test)]
        VALIDATIONS.with(|count| count.set(count.get() + 1));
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

impl Environment {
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
