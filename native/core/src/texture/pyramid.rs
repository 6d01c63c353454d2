//! The adaptive bake's bound on a box of texels: a min/max pyramid over the texture.

use super::{wrap_column, Texture};
use crate::real::V3;

/// The min/max pyramid of a texture: each level holds the per-channel minimum and maximum of
/// 2×2 cells of the level below (level 0: the texels themselves, not copied), so the range of
/// any box of texels is read from a few cells. Built once per texture, when the adaptive
/// bake first asks.
#[derive(Clone, Debug)]
pub(crate) struct MinMaxPyramid {
    /// Levels 1, 2, ….
    levels: Vec<Level>,
}

/// (width, height, minima, maxima).
type Level = (usize, usize, Vec<V3<f32>>, Vec<V3<f32>>);

impl MinMaxPyramid {
    fn new(texture: &Texture) -> Self {
        let mut levels: Vec<Level> = Vec::new();
        let (mut width, mut height) = (texture.width, texture.height);
        while width > 1 || height > 1 {
            let (w, h) = (width.div_ceil(2), height.div_ceil(2));
            let mut lo = vec![V3::splat(f32::MAX); w * h];
            let mut hi = vec![V3::splat(f32::MIN); w * h];
            for y in 0..height {
                for x in 0..width {
                    let to = (y / 2) * w + x / 2;
                    let (below_lo, below_hi) = match levels.last() {
                        None => (V3::from(texture.texels[y * width + x]), V3::from(texture.texels[y * width + x])),
                        Some((_, _, l, h)) => (l[y * width + x], h[y * width + x]),
                    };
                    lo[to] = lo[to].min(below_lo);
                    hi[to] = hi[to].max(below_hi);
                }
            }
            levels.push((w, h, lo, hi));
            (width, height) = (w, h);
        }
        MinMaxPyramid { levels }
    }
}

impl Texture {
    /// The per-channel range of the texels in `columns` (inclusive, wrapping as u does) and
    /// `rows` (inclusive, clamped): a bound read from the min/max pyramid.
    pub(crate) fn range(&self, columns: (i32, i32), rows: (i32, i32)) -> (V3<f32>, V3<f32>) {
        let pyramid = self.pyramid.get_or_init(|| MinMaxPyramid::new(self));
        let (w, h) = (self.width as i64, self.height as i64);
        let rows = ((rows.0 as i64).clamp(0, h - 1), (rows.1 as i64).clamp(0, h - 1));
        let (c0, c1) = (columns.0 as i64, columns.1 as i64);
        // The columns as one or two spans that do not wrap.
        let (a, b) = (wrap_column(c0, w), wrap_column(c1, w));
        let spans = if c1 - c0 + 1 >= w {
            [(0, w - 1), (1, 0)]
        } else if a <= b {
            [(a, b), (1, 0)]
        } else {
            [(a, w - 1), (0, b)]
        };
        let mut out = (V3::splat(f32::MAX), V3::splat(f32::MIN));
        for (a, b) in spans.into_iter().filter(|(a, b)| a <= b) {
            let extent = (b - a + 1).max(rows.1 - rows.0 + 1);
            // Cells about a quarter of the extent wide: at most six a side, and the bound less
            // than twice as wide as the box (cells as wide as the box widen it up to threefold,
            // which refined smooth gradients for nothing).
            let level =
                ((64 - (extent as u64 - 1).leading_zeros()) as usize).saturating_sub(2).min(pyramid.levels.len());
            // (Each row's cells as a slice: a box is a few cells, and per-cell indexing and
            // inclusive ranges were most of a lookup's cost.)
            let (a, b) = (a as usize >> level, b as usize >> level);
            let rows = (rows.0 as usize >> level)..(rows.1 as usize >> level) + 1;
            if level == 0 {
                for y in rows {
                    for &t in &self.texels[y * self.width..][a..b + 1] {
                        out = (out.0.min(V3::from(t)), out.1.max(V3::from(t)));
                    }
                }
            } else {
                let (width, _, lo, hi) = &pyramid.levels[level - 1];
                for y in rows {
                    let (lo, hi) = (&lo[y * width..][a..b + 1], &hi[y * width..][a..b + 1]);
                    for (lo, hi) in lo.iter().zip(hi) {
                        out = (out.0.min(*lo), out.1.max(*hi));
                    }
                }
            }
        }
        out
    }
}
