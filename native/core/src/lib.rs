//! MatCap Creator's core: the recipe, the bake and its files, the painter, and previews on
//! meshes. No Python here: the PyO3 module
//! in `native/python` only converts types and errors.

pub mod adapter;
pub mod backend;
pub mod bake;
pub mod colour;
pub mod environment;
pub mod error;
pub mod export;
pub mod file_cache;
pub mod files;
#[doc(hidden)]
pub mod fuzzing;
pub mod geometry;
#[cfg(feature = "gpu")]
mod gpu;
pub mod job;
mod lanes;
pub mod limits;
pub mod paint;
pub mod preview;
pub mod real;
pub mod recipe;
#[cfg(any(test, feature = "reference"))]
pub mod reference;
mod schema;
pub mod shading;
pub mod texture;
mod validate;

pub use backend::{bake_on, bake_to_file_on, render_on, Backend, MadeBy};
pub use bake::{bake, bake_rows, bake_with_texture, Band, Matcap};
pub use error::{Error, Result};
pub use job::Job;
pub use recipe::{Recipe, ValidRecipe};
pub use validate::At;
