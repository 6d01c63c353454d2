//! Matcap files (docs/conventions.md#colour): PNG 8/16-bit sRGB, single-layer linear EXR, and the
//! Blender two-pass EXR. Every file is written a band of rows at a time from a row source
//! (`MatcapRows`), so a recipe can be baked straight into one without its whole float passes
//! in memory (`export::bake_to_file`); a whole bake (`save`) or image (`save_image`) is
//! written the same way, from slices. Every write is atomic and never replaces a file unless
//! asked.
//!
//! The row sources and their bands are `rows`'s, the writes of a matcap or an image as a
//! format `write`'s (which hands the rows to the encoders, `png_writer` and `exr_writer`),
//! the atomic write through a temporary file `atomic`'s, the marker that tells a preview
//! from a matcap `preview_marker`'s; reading a file the user names (no pipe or device,
//! within a size) is `input`'s.

mod atomic;
mod exr_writer;
mod input;
mod png_writer;
mod preview_marker;
mod rows;
#[cfg(test)]
pub(crate) mod tests;
mod write;

pub use atomic::{check_target, write_atomic, Failure};
#[cfg(all(test, unix))]
pub(crate) use input::make_fifo;
pub use input::{open_input, read_input};
pub use preview_marker::{is_preview, PREVIEW_MARKER};
pub(crate) use rows::{matcap_band_rows, MatcapRows, Shape};
pub use rows::{ImageRef, Passes};
pub(crate) use write::write_matcap;
pub use write::{save, save_image};

use std::str::FromStr;

use crate::error::{Error, Result};

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Format {
    /// 8-bit sRGB PNG of the combined image.
    Png8,
    /// 16-bit sRGB PNG of the combined image.
    Png16,
    /// Single-layer linear float EXR (R, G, B) of the combined image.
    Exr,
    /// Blender's two-pass matcap: one part, half-float `diffuse.R/G/B` and `specular.R/G/B`.
    BlenderExr,
}

impl FromStr for Format {
    type Err = Error;
    /// The names the batch command and the Python API use.
    fn from_str(s: &str) -> Result<Format> {
        match s {
            "png" => Ok(Format::Png8),
            "png16" => Ok(Format::Png16),
            "exr" => Ok(Format::Exr),
            "exr2" => Ok(Format::BlenderExr),
            other => Err(Error::invalid(
                "format",
                crate::validate::must_be("one of \"png\", \"png16\", \"exr\" or \"exr2\"", format!("{other:?}")),
            )),
        }
    }
}
