//! The sphere's texture: linear-light RGB texels and the bilinear lookup of docs/conventions.md#texture-on-the-sphere
//! (texel centres at i + 0.5, u wraps, v clamps).
//!
//! Files and pixel arrays are decoded in `decode`, bilinear lookups of a chunk of lanes
//! split in `taps`, and the adaptive bake's bounds read from `pyramid`.

mod decode;
mod pyramid;
mod taps;
#[cfg(test)]
mod tests;

use std::sync::OnceLock;

use crate::error::{Error, Result};
use crate::limits::HALF_MAX;
use crate::real::{Real, V3};
pub(crate) use decode::{exr_header, exr_sample, read_checked_exr};
use pyramid::MinMaxPyramid;
pub(crate) use taps::Taps;

/// Largest texture side accepted from a file.
pub const MAX_TEXTURE_SIDE: u32 = 16384;
/// Most texels a texture file is kept at: 8192×4096, an equirectangular texture fine enough
/// for the largest bake. A larger file is averaged down by a power of two in each axis as it
/// is loaded, so the texture's floats (12 bytes a texel, its mip pyramid a third more) stay
/// near 0.5 GiB beside the decoder's own buffer.
pub const MAX_TEXTURE_TEXELS: u64 = 1 << 25;
/// Largest decoder allocation for a texture file.
pub const MAX_TEXTURE_ALLOC: u64 = 1 << 30;

/// How a texture's values are encoded.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Encoding {
    /// sRGB-encoded values in [0, 1] (8- and 16-bit images).
    Srgb,
    /// Linear light (float images).
    Linear,
}

/// The brightest texel: the largest half float (what Blender's matcap files and half-float
/// images hold), so that every product of the bake stays finite in f32 (texel ·
/// coefficient · colour · light colour · intensity · 16 lights < 2e22). Brighter values from
/// files or arrays (an HDR's sun) are clamped to it on decoding.
pub const MAX_TEXEL: f32 = HALF_MAX;

/// An equirectangular texture in linear light, row 0 = the north pole.
#[derive(Clone, Debug)]
pub struct Texture {
    pub width: usize,
    pub height: usize,
    /// `width·height` linear RGB texels, rows from the top.
    pub texels: Vec<[f32; 3]>,
    /// The min/max pyramid, built at its first use and kept with the texture (so a texture
    /// shared by bakes, a `matcap_native.Texture` or a cached file, builds it once).
    pyramid: OnceLock<MinMaxPyramid>,
}

impl PartialEq for Texture {
    fn eq(&self, o: &Self) -> bool {
        (self.width, self.height, &self.texels) == (o.width, o.height, &o.texels)
    }
}

impl Texture {
    pub fn new(width: usize, height: usize, texels: Vec<[f32; 3]>) -> Result<Texture> {
        check_not_empty(width, height)?;
        if texels.len() != width * height {
            return Err(Error::invalid(
                "texture",
                format!("{width}×{height} needs {} texels (got {})", width * height, texels.len()),
            ));
        }
        // One branch-free pass (vectorised; `contains` short-circuits and halves the speed);
        // the position only when something is wrong.
        #[allow(clippy::manual_range_contains)]
        let valid = |c: f32| (c >= 0.0) & (c <= MAX_TEXEL);
        if !texels.iter().fold(true, |ok, t| ok & valid(t[0]) & valid(t[1]) & valid(t[2])) {
            let i = texels.iter().position(|t| !t.iter().all(|c| valid(*c))).unwrap_or_default();
            return Err(Error::invalid("texture", format!("texel {i} is negative, above {MAX_TEXEL} or not finite")));
        }
        Ok(Texture { width, height, texels, pyramid: Default::default() })
    }

    /// Bilinear lookup at texture coordinate (`u`, `v`) in [0, 1]: u wraps, v clamps.
    #[inline(always)]
    pub fn sample<T: Real>(&self, u: T, v: T) -> V3<T> {
        let half = T::of(0.5);
        let fx = u * T::of(self.width as f64) - half;
        let fy = v * T::of(self.height as f64) - half;
        let x0f = fx.floor();
        let y0f = fy.floor();
        let tx = fx - x0f;
        let ty = fy - y0f;
        let w = self.width as i64;
        let h = self.height as i64;
        // u in [0, 1] puts x0 in [−1, w − 1]: wrap without a division; others take rem_euclid.
        let mut x0 = x0f.to_f64() as i64;
        if x0 < 0 || x0 >= w {
            x0 = if x0 == -1 { w - 1 } else { x0.rem_euclid(w) };
        }
        let x0 = x0 as usize;
        let x1 = if x0 + 1 == self.width { 0 } else { x0 + 1 };
        let yi = y0f.to_f64() as i64;
        let y0 = yi.clamp(0, h - 1) as usize;
        let y1 = (yi + 1).clamp(0, h - 1) as usize;
        let t = |x: usize, y: usize| {
            let c = self.texels[y * self.width + x];
            V3::new(T::of(c[0] as f64), T::of(c[1] as f64), T::of(c[2] as f64))
        };
        let top = t(x0, y0).scale(T::ONE - tx) + t(x1, y0).scale(tx);
        let bottom = t(x0, y1).scale(T::ONE - tx) + t(x1, y1).scale(tx);
        top.scale(T::ONE - ty) + bottom.scale(ty)
    }
}

impl Texture {
    /// Row `y`'s texels, the row clamped as v is.
    #[inline(always)]
    pub(crate) fn row(&self, y: i32) -> &[[f32; 3]] {
        let y = y.clamp(0, self.height as i32 - 1) as usize;
        &self.texels[y * self.width..(y + 1) * self.width]
    }

    /// Column `x` wrapped as u wraps.
    #[inline(always)]
    pub(crate) fn column(&self, x: i32) -> usize {
        wrap_column(x as i64, self.width as i64) as usize
    }
}

/// Column `x` wrapped into [0, `w`), as u wraps. (The criterion reads at most a texel past
/// either edge: a division only beyond that, where it costs more than the rest of a lookup.)
#[inline(always)]
fn wrap_column(x: i64, w: i64) -> i64 {
    match x {
        x if (0..w).contains(&x) => x,
        x if (-w..0).contains(&x) => x + w,
        x => x.rem_euclid(w),
    }
}

fn check_not_empty(width: usize, height: usize) -> Result<()> {
    if width == 0 || height == 0 {
        return Err(Error::invalid("texture", format!("must not be empty (got {width}×{height})")));
    }
    Ok(())
}
