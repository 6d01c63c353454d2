//! Lobe maps: for an exponent n, P_n(d) = ((n + 1)/2π) ∫ L(ω) max(d·ω, 0)ⁿ dω at every texel
//! direction d of one level of the environment's pyramid, so that a bilinear lookup of the
//! map gives the lobe's integral in any direction. P_1 is the irradiance E(N).
//!
//! Equirectangular rows turn about the pole, so the lobe's weight between a texel of output
//! row i and one of source row r depends only on their column offset: each row pair is one
//! weight per offset, applied to the whole source row at once (a vector multiply-add).

use std::f64::consts::{PI, SQRT_2, TAU};

use multiversion::multiversion;
use rayon::prelude::*;

use crate::texture::{Texture, MAX_TEXEL};

/// Lobe values under this fraction of the peak are left out of the integral.
const NEGLIGIBLE_LOBE: f64 = 1e-6;
/// A map's texels: about this many across the lobe's width, 2/√(n + 1) radians.
const TEXELS_PER_LOBE: f64 = 6.0;
/// The fewest rows a map has (the diffuse map's: a sun's terminator bends E there).
const MIN_ROWS: f64 = 64.0;
/// The most rows a map has: narrower lobes read the 1024×512 level nearly texel for texel.
const MAX_ROWS: f64 = 512.0;

/// Solid angle of one texel of row `i` of a `w`×`h` equirectangular image.
pub(crate) fn texel_solid_angle(i: usize, w: usize, h: usize) -> f64 {
    let (top, bottom) = (PI * i as f64 / h as f64, PI * (i + 1) as f64 / h as f64);
    (top.cos() - bottom.cos()) * TAU / w as f64
}

/// The image, then halves of it (sides rounded up) down to a single row or column, each
/// texel the solid-angle-weighted mean of those it covers, so every level holds the light
/// the image holds.
pub(crate) fn pyramid(image: Texture) -> Vec<Texture> {
    let mut levels = vec![image];
    loop {
        let top = levels.last().expect("the image is the first level");
        // Each axis is halved while it has two texels: a 1×16384 strip comes down to rows a
        // lobe map can afford, as a 2:1 image does.
        if top.width < 2 && top.height < 2 {
            return levels;
        }
        levels.push(halve(top));
    }
}

fn halve(t: &Texture) -> Texture {
    let (fx, fy) = (if t.width < 2 { 1 } else { 2 }, if t.height < 2 { 1 } else { 2 });
    let (w, h) = (t.width.div_ceil(fx), t.height.div_ceil(fy));
    let weights: Vec<f64> = (0..t.height).map(|r| texel_solid_angle(r, t.width, t.height)).collect();
    let texels: Vec<[f32; 3]> = (0..h)
        .into_par_iter()
        .flat_map_iter(|i| {
            let rows = fy * i..(fy * i + fy).min(t.height);
            let weights = &weights;
            (0..w).map(move |j| {
                let (mut sum, mut total) = ([0.0f64; 3], 0.0);
                for r in rows.clone() {
                    for c in fx * j..(fx * j + fx).min(t.width) {
                        let texel = t.texels[r * t.width + c];
                        for (s, v) in sum.iter_mut().zip(texel) {
                            *s += weights[r] * v as f64;
                        }
                        total += weights[r];
                    }
                }
                sum.map(|s| mean_texel(s / total))
            })
        })
        .collect();
    Texture::new(w, h, texels).expect("means of valid texels are valid")
}

/// A weighted mean of texels as a texel. The mean of values in [0, MAX_TEXEL] lies in that
/// range, but rounded sums need not: a sky at the half-float clamp over an area averages a
/// few units in the last place above it.
fn mean_texel(mean: f64) -> f32 {
    (mean as f32).clamp(0.0, MAX_TEXEL)
}

/// The level of `levels` whose texels suit lobe `n`: about `TEXELS_PER_LOBE` across its width,
/// within `MIN_ROWS`..`MAX_ROWS` rows where the image has them.
pub(crate) fn level_for(levels: &[Texture], n: f64) -> &Texture {
    let rows = (TEXELS_PER_LOBE * PI * (n + 1.0).sqrt() / 2.0).clamp(MIN_ROWS, MAX_ROWS);
    levels.iter().rev().find(|l| l.height as f64 * SQRT_2 >= rows).unwrap_or(&levels[0])
}

/// The map of P_n over `level`'s texel directions (row i at polar angle π(i + ½)/h, column j
/// at azimuth 2π(j + ½)/w), each value the lobe-weighted mean of the level's texels: the
/// weights' sum stands for the lobe's integral, so a constant environment maps to itself.
pub(crate) fn lobe_map(level: &Texture, n: f64) -> Texture {
    let (w, h) = (level.width, level.height);
    let planes: [Vec<f32>; 3] = std::array::from_fn(|c| level.texels.iter().map(|t| t[c]).collect());
    let polar: Vec<(f64, f64)> = (0..h).map(|i| (PI * (i as f64 + 0.5) / h as f64).sin_cos()).collect();
    let solid_angles: Vec<f64> = (0..h).map(|r| texel_solid_angle(r, w, h)).collect();
    // The support: where the lobe is above NEGLIGIBLE_LOBE of its peak (n = 0: the hemisphere).
    let support = if n > 0.0 { NEGLIGIBLE_LOBE.powf(1.0 / n) } else { 0.0 };
    let lobe = |x: f64| {
        if x <= 0.0 {
            0.0
        } else if n > 0.0 {
            x.powf(n)
        } else {
            1.0
        }
    };
    let step = TAU / w as f64;
    let texels: Vec<[f32; 3]> = (0..h)
        .into_par_iter()
        .flat_map_iter(|i| {
            let (sin_i, cos_i) = polar[i];
            let mut sums: [Vec<f32>; 3] = std::array::from_fn(|_| vec![0.0; w]);
            let mut total = 0.0f64;
            for r in 0..h {
                let (sin_r, cos_r) = polar[r];
                // d·ω = a + b·cos Δφ between the rows' texels Δφ apart.
                let (a, b) = (cos_i * cos_r, sin_i * sin_r);
                let reach = match (support - a) / b {
                    q if q > 1.0 => continue,
                    q if q <= -1.0 => w,
                    q => (q.acos() / step).floor() as usize,
                };
                let offsets: Box<dyn Iterator<Item = isize>> = if 2 * reach + 1 >= w {
                    Box::new(0..w as isize)
                } else {
                    Box::new(-(reach as isize)..=reach as isize)
                };
                for offset in offsets {
                    let weight = lobe(a + b * (step * offset as f64).cos()) * solid_angles[r];
                    if weight <= 0.0 {
                        continue;
                    }
                    total += weight;
                    let shift = offset.rem_euclid(w as isize) as usize;
                    for (sum, plane) in sums.iter_mut().zip(&planes) {
                        add_shifted(sum, &plane[r * w..][..w], shift, weight as f32);
                    }
                }
            }
            // The texel's own direction is always in its support (d·d = 1), so total > 0.
            let inverse = (1.0 / total) as f32;
            (0..w).map(move |j| [0, 1, 2].map(|c| mean_texel(f64::from(sums[c][j] * inverse))))
        })
        .collect();
    Texture::new(w, h, texels).expect("weighted means of valid texels are valid")
}

/// sum[j] += weight · row[(j + shift) mod w], as two contiguous runs.
#[multiversion(targets("x86_64+avx512f+avx512vl+avx2+fma", "x86_64+avx2+fma", "aarch64+neon"))]
fn add_shifted(sum: &mut [f32], row: &[f32], shift: usize, weight: f32) {
    let (head, tail) = sum.split_at_mut(row.len() - shift);
    for (s, v) in head.iter_mut().zip(&row[shift..]) {
        *s += weight * v;
    }
    for (s, v) in tail.iter_mut().zip(&row[..shift]) {
        *s += weight * v;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn constant(w: usize, h: usize, value: f32) -> Texture {
        Texture::new(w, h, vec![[value, value * 0.5, value * 0.25]; w * h]).unwrap()
    }

    #[test]
    fn a_constant_environment_maps_to_itself_for_every_lobe() {
        let image = constant(64, 32, 2.0);
        for n in [0.0, 1.0, 10.0, 1000.0, 1e6] {
            let map = lobe_map(&image, n);
            for t in &map.texels {
                for (v, want) in t.iter().zip([2.0, 1.0, 0.5]) {
                    assert!((v - want).abs() <= 1e-5 * want, "n = {n}: {t:?}");
                }
            }
        }
    }

    #[test]
    fn levels_keep_the_light_and_end_at_one_row() {
        let mut image = constant(32, 16, 0.0);
        image.texels[5 * 32 + 7] = [100.0; 3];
        let levels = pyramid(image.clone());
        let energy = |t: &Texture| -> f64 {
            (0..t.height)
                .map(|r| {
                    texel_solid_angle(r, t.width, t.height)
                        * (0..t.width).map(|c| t.texels[r * t.width + c][0] as f64).sum::<f64>()
                })
                .sum()
        };
        assert_eq!((levels.last().unwrap().width, levels.last().unwrap().height), (1, 1));
        for level in &levels {
            assert!((energy(level) - energy(&image)).abs() < 1e-4 * energy(&image), "{}×{}", level.width, level.height);
        }
    }

    #[test]
    fn an_odd_sized_or_single_texel_image_has_a_pyramid_and_maps() {
        for (w, h) in [(1, 1), (3, 1), (5, 3), (7, 7)] {
            let image = constant(w, h, 1.0);
            let levels = pyramid(image);
            let map = lobe_map(level_for(&levels, 1.0), 1.0);
            assert!(map.texels.iter().all(|t| (t[0] - 1.0).abs() < 1e-5), "{w}×{h}");
        }
    }

    #[test]
    fn texels_at_the_half_float_clamp_give_maps_at_the_clamp() {
        // Rounded f32 sums of such texels came out a few units above MAX_TEXEL, which a
        // texture refuses.
        let mut sky = constant(512, 256, 0.5);
        for t in &mut sky.texels[..512 * 40] {
            *t = [MAX_TEXEL; 3];
        }
        for image in [Texture::new(8, 4, vec![[MAX_TEXEL; 3]; 32]).unwrap(), sky] {
            let levels = pyramid(image);
            for n in [0.0, 1.0, 7.0, 100.0, 1e4] {
                let map = lobe_map(level_for(&levels, n), n);
                assert!(map.texels.iter().flatten().all(|v| (0.0..=MAX_TEXEL).contains(v)), "n = {n}");
            }
        }
    }

    #[test]
    fn a_strip_one_texel_wide_is_halved_down_its_rows() {
        // Its lobe maps read a level of at most 1024 rows, not all 16384 (minutes of work).
        let levels = pyramid(constant(1, 16384, 1.0));
        assert_eq!((levels.last().unwrap().width, levels.last().unwrap().height), (1, 1));
        for n in [1.0, 1e6] {
            let level = level_for(&levels, n);
            assert!(level.height <= 1024, "n = {n}: {} rows", level.height);
            let map = lobe_map(level, n);
            assert!(map.texels.iter().all(|t| (t[0] - 1.0).abs() < 1e-4), "n = {n}");
        }
    }

    #[test]
    fn wider_lobes_read_coarser_levels() {
        let levels = pyramid(constant(2048, 1024, 1.0));
        let rows = |n| level_for(&levels, n).height;
        assert_eq!(rows(0.0), 64);
        assert_eq!(rows(1.0), 64);
        assert!(rows(10.0) <= rows(100.0) && rows(100.0) <= rows(1000.0));
        assert_eq!(rows(1e6), 512);
    }
}
