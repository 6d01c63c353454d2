//! A band of rows as the painter works on it: one plane per colour channel, in the working
//! space, so that shading and compositing a row span is a loop over plain arrays, which the
//! compiler turns into SIMD. The band is written out once, as linear RGBA, when its shapes
//! are done.

use std::mem::MaybeUninit;
use std::ops::Range;

use multiversion::multiversion;

use crate::colour::SrgbDecoder;

/// Rows of the canvas (as many as it was made for, or fewer), one plane per channel, in the
/// working space.
pub(crate) struct Band {
    width: usize,
    planes: [Vec<f32>; 3],
}

/// The pixels of one row span of a band: each channel's.
pub(crate) struct Span<'a>(pub [&'a mut [f32]; 3]);

impl Band {
    pub fn new(width: usize, rows: usize) -> Band {
        Band { width, planes: std::array::from_fn(|_| vec![0.0; width * rows]) }
    }

    /// Set the first `rows` rows to `colour`.
    pub fn fill(&mut self, rows: usize, colour: [f32; 3]) {
        for (plane, v) in self.planes.iter_mut().zip(colour) {
            plane[..rows * self.width].fill(v);
        }
    }

    /// Set the first pixels, as many as `texels` holds, to `texels` mapped by `encode`.
    pub fn fill_from(&mut self, texels: &[[f32; 3]], encode: impl Fn(f32) -> f32) {
        for (i, texel) in texels.iter().enumerate() {
            for (plane, v) in self.planes.iter_mut().zip(texel) {
                plane[i] = encode(*v);
            }
        }
    }

    /// Columns `cols` of row `row`.
    pub fn span(&mut self, row: usize, cols: Range<usize>) -> Span<'_> {
        let at = row * self.width + cols.start..row * self.width + cols.end;
        let [r, g, b] = &mut self.planes;
        Span([&mut r[at.clone()], &mut g[at.clone()], &mut b[at]])
    }

    /// Write every value of `out`: the band as RGBA rows (as many as `out` holds), decoded
    /// from sRGB to linear light by `decoder`, or as they are without one. Alpha is 1.
    pub fn write_rgba(&self, out: &mut [MaybeUninit<f32>], decoder: Option<&SrgbDecoder>) {
        let planes = self.planes.each_ref().map(|p| &p[..out.len() / 4]);
        match decoder {
            Some(decoder) => write_decoded(planes, out, decoder),
            None => {
                let [r, g, b] = planes;
                for (((px, r), g), b) in out.chunks_exact_mut(4).zip(r).zip(g).zip(b) {
                    px.iter_mut().zip([*r, *g, *b, 1.0]).for_each(|(out, v)| _ = out.write(v));
                }
            }
        }
    }
}

/// `planes` decoded as `SrgbDecoder::decode` decodes them, interleaved into RGBA `out`: the
/// table's lookups as vector code, then the few values outside [0, 1] (HDR) again through the
/// exact curve.
#[multiversion(targets("x86_64+avx2+fma", "aarch64+neon"))]
fn write_decoded([r, g, b]: [&[f32]; 3], out: &mut [MaybeUninit<f32>], decoder: &SrgbDecoder) {
    let mut outside = false;
    for (((px, r), g), b) in out.chunks_exact_mut(4).zip(r).zip(g).zip(b) {
        for (out, v) in px.iter_mut().zip([*r, *g, *b]) {
            outside |= !(0.0..=1.0).contains(&v);
            out.write(decoder.decode_unit(v));
        }
        px[3].write(1.0);
    }
    if outside {
        for (i, v) in r.iter().zip(g).zip(b).flat_map(|((r, g), b)| [*r, *g, *b]).enumerate() {
            if !(0.0..=1.0).contains(&v) {
                out[i / 3 * 4 + i % 3].write(crate::colour::srgb_to_linear(v));
            }
        }
    }
}

impl Span<'_> {
    /// Composite one colour at one alpha over every pixel.
    pub fn over_all(self, (alpha, colour): (f32, [f32; 3])) {
        for (plane, c) in self.0.into_iter().zip(colour) {
            plane.iter_mut().for_each(|p| over(p, c, alpha));
        }
    }
}

/// Straight-alpha "over" of `colour` at `alpha` onto a pixel's channel `p` (an opaque canvas:
/// its alpha stays 1); alpha 0 or less leaves it.
#[inline(always)]
pub(crate) fn over(p: &mut f32, colour: f32, alpha: f32) {
    // Computed, then chosen: a select rather than a branch, so that loops vectorise.
    let over = *p + (colour - *p) * alpha;
    *p = if alpha > 0.0 { over } else { *p };
}
