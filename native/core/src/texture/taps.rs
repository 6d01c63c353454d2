//! A chunk of bilinear lookups in two halves: the texels read, then blended, so that the
//! bake can work out its light between them.

use super::Texture;
use crate::lanes::{floor_i32, Lanes, Lanes3, LANES};

/// A chunk of bilinear lookups between reading the texels and blending them: the four taps'
/// texels (RGB per lane) and the weights along x and y. Kept by the caller from chunk to chunk:
/// made afresh for each, its 12 lane arrays were zeroed and copied out every time.
#[derive(Default)]
pub(crate) struct Taps {
    texels: [Lanes3; 4],
    tx: Lanes,
    ty: Lanes,
}

impl Texture {
    /// `sample`'s first half for a chunk of texture coordinates, its twin on the fast path, into
    /// `taps`: the texel indices and weights computed branch-free over the lanes, then the
    /// texels read one lane at a time. Its caller blends them later (`Taps::blend`): a vector
    /// read straight after a lane's scalar writes stalls until they reach the cache.
    #[inline(always)]
    pub(crate) fn taps_lanes(&self, u: &Lanes, v: &Lanes, taps: &mut Taps) {
        let at = self.tap_indices(u, v, taps);
        for i in 0..LANES {
            for (tap, at) in taps.texels.iter_mut().zip(&at) {
                // SAFETY: `tap_indices` keeps each index under the texels' length.
                let texel = unsafe { *self.texels.get_unchecked(at[i] as usize) };
                (tap[0][i], tap[1][i], tap[2][i]) = (texel[0], texel[1], texel[2]);
            }
        }
    }

    /// The four taps' texel indices (top left, top right, bottom left, bottom right) per lane,
    /// each under the texels' length, with the weights into `taps`.
    #[inline(always)]
    fn tap_indices(&self, u: &Lanes, v: &Lanes, taps: &mut Taps) -> [[i32; LANES]; 4] {
        // The clamps below keep every index under w·h: checked once here to be within the
        // texels, so that the reads need no check of their own (the checks were a twelfth of
        // a sub-sample's instructions).
        let fits = |n: usize| n <= self.texels.len() && n <= i32::MAX as usize;
        assert!(self.width.checked_mul(self.height).is_some_and(fits), "a texture holds width·height texels");
        let (w, h) = (self.width as i32, self.height as i32);
        let mut at = [[0i32; LANES]; 4];
        let Taps { tx, ty, .. } = taps;
        for i in 0..LANES {
            let fx = u[i] * w as f32 - 0.5;
            let fy = v[i] * h as f32 - 0.5;
            let (xi, yi) = (floor_i32(fx), floor_i32(fy));
            tx[i] = fx - xi as f32;
            ty[i] = fy - yi as f32;
            // u in [0, 1] puts x0 in [−1, w − 1]; a rounding past either end wraps too.
            let xi = if xi < 0 {
                xi + w
            } else if xi >= w {
                xi - w
            } else {
                xi
            };
            // x0 and x1 in [0, w − 1], the rows in [0, (h − 1)·w] (a zero side panics in
            // `clamp`): every index under w·h.
            let x0 = xi.clamp(0, w - 1);
            let x1 = if x0 + 1 == w { 0 } else { x0 + 1 };
            let (row0, row1) = (yi.clamp(0, h - 1) * w, (yi + 1).clamp(0, h - 1) * w);
            [at[0][i], at[1][i], at[2][i], at[3][i]] = [row0 + x0, row0 + x1, row1 + x0, row1 + x1];
        }
        at
    }
}

impl Taps {
    /// The bilinear blend of the taps, as vector code: RGB per lane.
    #[inline(always)]
    pub(crate) fn blend(&self) -> Lanes3 {
        let Taps { texels, tx, ty } = self;
        let mut rgb = [[0.0; LANES]; 3];
        for ch in 0..3 {
            let [a, b, c, d] = [&texels[0][ch], &texels[1][ch], &texels[2][ch], &texels[3][ch]];
            for i in 0..LANES {
                let top = a[i] * (1.0 - tx[i]) + b[i] * tx[i];
                let bottom = c[i] * (1.0 - tx[i]) + d[i] * tx[i];
                rgb[ch][i] = top * (1.0 - ty[i]) + bottom * ty[i];
            }
        }
        rgb
    }
}
