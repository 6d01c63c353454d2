//! Python documents, a recipe or a painting, read into the core's types: any Mapping of
//! plain values (numbers, numpy scalars and arrays, text, os.PathLike, lists, tuples) or JSON
//! text. The one reader of Python values: a painting of plain values is read by serde straight
//! into its types (`deserializer`); anything else, or anything wrong, goes through a JSON value
//! (`json_value`), whose checks name what is wrong as the core does.

mod deserializer;
mod json_value;

use std::path::PathBuf;

use matcap_core::paint::PaintSpec;
use matcap_core::{At, Error, Recipe, ValidRecipe};
use pyo3::prelude::*;
use pyo3::types::{PyMapping, PyString};
use serde::Deserialize;
use serde_json::Value;

use crate::errors::to_py;
use json_value::ToJson;

/// The most values (numbers, text, lists, objects) a recipe or painting given as Python
/// values may hold in all: a painting of `MAX_SHAPES` triangles holds about 3 million. Counted
/// as they are converted, and a sequence's length checked before it is read, so that a
/// `range(10**10)` is refused at once rather than filling memory.
const MAX_DOCUMENT_VALUES: usize = 1 << 23;

/// The deepest nesting a recipe may have. Its own deepest field is 7 levels down
/// (`texture.paint.shapes[i].points[j][k]`); the bound keeps the conversion's recursion far
/// below any thread's stack, Blender's smaller ones included.
const MAX_DEPTH: usize = 32;

/// A recipe or painting given as a Mapping, as a JSON value and the OS paths set aside by
/// `ToJson`.
fn document_of(obj: &Bound<'_, PyAny>, root: &'static str) -> PyResult<(Value, Vec<(String, PathBuf)>)> {
    if obj.cast::<PyMapping>().is_err() {
        return Err(to_py(Error::invalid(root, "must be a mapping (a dict) or JSON text")));
    }
    let mut convert = ToJson::new(obj.py(), root)?;
    let value = convert.value(obj, &At::root(""))?;
    Ok((value, convert.os_paths))
}

/// JSON text given for the document `root`, which must be UTF-8 (no lone surrogates).
fn json_text<'a>(text: &'a Bound<'_, PyString>, root: &str) -> PyResult<&'a str> {
    text.to_str().map_err(|_| to_py(Error::invalid(root, "is not valid text: the JSON holds a lone surrogate")))
}

/// A recipe from a dict (or any Mapping) or a JSON string, validated.
pub fn recipe_of(recipe: &Bound<'_, PyAny>) -> PyResult<ValidRecipe> {
    if let Ok(text) = recipe.cast::<PyString>() {
        return Recipe::from_json(json_text(text, "recipe")?).map_err(to_py);
    }
    let (value, os_paths) = document_of(recipe, "recipe")?;
    let mut recipe = Recipe::from_value(value).map_err(to_py)?;
    for (field, path) in os_paths {
        recipe.set_path(&field, path).map_err(to_py)?;
    }
    Ok(recipe)
}

/// A painting (the object under a recipe's `texture.paint`) from a dict or JSON string.
pub fn painting_of(spec: &Bound<'_, PyAny>) -> PyResult<PaintSpec> {
    if let Ok(text) = spec.cast::<PyString>() {
        return PaintSpec::from_json(json_text(text, "painting")?).map_err(to_py);
    }
    // Plain values straight into the types (`deserializer`); anything else, or anything wrong, through
    // the JSON value, whose checks name what is wrong.
    if let Ok(typed) = PaintSpec::deserialize(deserializer::Plain::new(spec)) {
        if let Ok(spec) = typed.checked() {
            return Ok(spec);
        }
    }
    let (value, os_paths) = document_of(spec, "painting")?;
    let mut spec = PaintSpec::from_value(value).map_err(to_py)?;
    for (field, path) in os_paths {
        spec.set_path(&field, path).map_err(to_py)?;
    }
    Ok(spec)
}
