//! What a recipe and a painting may hold, and what is wrong with one that holds something
//! else, in the user's words: `shapes[0].color: must be 3 numbers (red, green, blue), got 4`.
//!
//! serde reads the documents; this walk runs first, over the JSON value, so that every error
//! names the full path (serde loses it inside a shape: the `type` tag makes it buffer the
//! object), says what is allowed, and never speaks serde's language (`u32`, `invalid type:
//! map`, `expected struct Recipe`). It also holds objects to being objects: serde would read a
//! struct from an array, field by field in order (`[2.0, 1, 0.5]` as a material). Domain
//! checks on typed values (ranges, a non-zero direction) are `validate`'s, which recipes built
//! in Rust go through too. JSON text gets a byte-order mark forgiven, syntax errors in our
//! words, and the line and column of the value at fault.
//!
//! The field tables say what each object holds (`tables`), the walk holds a value to them
//! (`walk`), and JSON text's errors are told in our words at their line and column
//! (`json_text`).

mod json_text;
mod tables;
#[cfg(test)]
mod tests;
mod walk;

use serde::de::DeserializeOwned;
use serde_json::Value;

use crate::error::{Error, Result};
use crate::validate::At;
use json_text::{locate, syntax};
pub(crate) use tables::{Kind, PAINTING, RECIPE};
use walk::check;

/// `T` from a JSON value checked against `kind`; `root` names the whole document in errors.
pub(crate) fn parse<T: DeserializeOwned>(mut value: Value, kind: &Kind, root: &str) -> Result<T> {
    check(&mut value, kind, &At::root("")).map_err(|e| match e {
        Error::Invalid { field, message } if field.is_empty() => Error::invalid(root, message),
        other => other,
    })?;
    // Reached only if the schema above and the types disagree, which a test guards against.
    T::deserialize(&value).map_err(|e| Error::invalid(root, format!("{e} (a schema gap: please report it)")))
}

/// A document from JSON text the user wrote, `read` from its value: a byte-order mark is
/// forgiven, syntax errors say what is wrong in our words, and an error in a value says where
/// the value is (line and column).
pub(crate) fn parse_text<T>(text: &str, root: &str, read: impl FnOnce(Value) -> Result<T>) -> Result<T> {
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let value: Value = serde_json::from_str(text).map_err(|e| Error::invalid(root, syntax(&e, text)))?;
    read(value).map_err(|e| match e {
        Error::Invalid { field, message } => match locate(text, &field) {
            Some((line, column)) if field != root => {
                Error::Invalid { field, message: format!("{message}; at line {line}, column {column}") }
            }
            _ => Error::Invalid { field, message },
        },
        other => other,
    })
}
