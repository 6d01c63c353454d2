//! A band of rows as the painter works on it: one plane per colour channel, in the working
//! space, so that shading and compositing a row span is a loop over plain arrays, which the
//! compiler turns into SIMD. The band is written out once, as linear RGBA, when its shapes
//! are done.

use std::mem::MaybeUninit;
use std::ops::Range;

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
        let [r, g, b] = self.planes.each_ref().map(|p| &p[..out.len() / 4]);
        let pixels = out.chunks_exact_mut(4).zip(r).zip(g).zip(b);
        match decoder {
            Some(decoder) => {
                // Most values repeat their left neighbour (the background, flat shapes): each
                // channel's last decode is remembered.
                let mut last = [(f32::NAN, 0.0f32); 3];
                for (((px, r), g), b) in pixels {
                    for ((v, memo), out) in [r, g, b].into_iter().zip(&mut last).zip(&mut *px) {
                        if *v != memo.0 {
                            *memo = (*v, decoder.decode(*v));
                        }
                        out.write(memo.1);
                    }
                    px[3].write(1.0);
                }
            }
            None => {
                for (((px, r), g), b) in pixels {
                    px.iter_mut().zip([*r, *g, *b, 1.0]).for_each(|(out, v)| _ = out.write(v));
                }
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
