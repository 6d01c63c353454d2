//! The bake's fast path (the vector units). A row of sub-samples is worked a chunk of
//! `LANES` at a time, every stage (normal, texture coordinate, texture, light) a branch-free
//! loop over the chunk, so the whole kernel is vector code. It is compiled once per vector
//! extension and the best one the CPU has is picked at run time (`multiversion`), so one
//! portable wheel runs AVX-512 or AVX2+FMA on x86-64 and NEON on arm64, and SSE2 or scalar
//! code elsewhere. No step fuses a multiply and an add or approximates a division or square
//! root, so every target gives the same bits. The f64 reference keeps the scalar formulas
//! (`Setup::scalar_pixels`), which are this path's twin.

use multiversion::multiversion;

use super::Setup;
use crate::geometry::{equirect_uv, matcap_normal};
use crate::lanes::{Lanes, Lanes3, LANES};
use crate::real::V3;
use crate::texture::Taps;

/// One row of sub-samples, all at one height, in structure-of-arrays form: positions in, and
/// what each stage leaves for the caller (the adaptive criterion reads all of it). Padded to
/// whole chunks; the padding's results are never read.
#[derive(Default)]
pub(crate) struct SubSampleRow {
    /// Positions along the row, in pixels.
    x: Vec<f32>,
    pub normal: [Vec<f32>; 3],
    pub uv: [Vec<f32>; 2],
    /// ambient + diffuse light, what the texture tints.
    pub light: [Vec<f32>; 3],
    /// texture ⊙ light: the diffuse pass.
    pub lit: [Vec<f32>; 3],
    pub specular: [Vec<f32>; 3],
}

impl SubSampleRow {
    /// Sub-samples at x = c + offset for every column c of `columns`, offset by offset: the
    /// first offset's for every column, then the next's.
    pub fn place(&mut self, columns: impl Iterator<Item = u32> + Clone, offsets: &[f32]) {
        self.x.clear();
        // One `extend` per offset, not one over a `flat_map`: of a column iterator of known
        // length (a range or a slice's), each is a vector loop.
        for o in offsets {
            self.x.extend(columns.clone().map(|c| c as f32 + o));
        }
        let padded = self.x.len().div_ceil(LANES) * LANES;
        self.x.resize(padded, 0.0);
        let outputs = self.normal.iter_mut().chain(&mut self.uv).chain(&mut self.light);
        for a in outputs.chain(&mut self.lit).chain(&mut self.specular) {
            a.resize(padded, 0.0);
        }
    }

    /// `extra` more padding after the sub-samples, for reads of a whole chunk from an offset.
    pub fn pad(&mut self, extra: usize) {
        let len = self.x.len() + extra;
        let outputs = self.normal.iter_mut().chain(&mut self.uv).chain(&mut self.light);
        for a in outputs.chain(&mut self.lit).chain(&mut self.specular) {
            a.resize(len, 0.0);
        }
    }

    pub fn lit(&self, at: usize) -> V3<f32> {
        V3::new(self.lit[0][at], self.lit[1][at], self.lit[2][at])
    }

    pub fn light(&self, at: usize) -> V3<f32> {
        V3::new(self.light[0][at], self.light[1][at], self.light[2][at])
    }

    pub fn specular(&self, at: usize) -> V3<f32> {
        V3::new(self.specular[0][at], self.specular[1][at], self.specular[2][at])
    }
}

/// One thread's working arrays for `Setup::pixels`: a sub-sample row and, per sub-sample
/// position along it, the sums over the sub-sample rows (diffuse R, G, B, specular R, G, B).
#[derive(Default)]
pub(crate) struct RowScratch {
    row: SubSampleRow,
    sums: [Vec<f32>; 6],
}

/// What `Setup::evaluate` leaves in a row besides the two passes.
#[derive(Clone, Copy, PartialEq, Eq)]
pub(crate) enum Keep {
    /// The passes only: all a pixel's mean reads.
    Passes,
    /// The normal, texture coordinate and light too, which the adaptive criterion reads.
    Inputs,
}

impl Setup<'_, f32> {
    /// Every sub-sample of `row`, at height `y` (pixels from the top).
    pub(crate) fn evaluate(&self, y: f32, row: &mut SubSampleRow, keep: Keep) {
        evaluate_row(self, y, row, keep)
    }

    /// `scalar_pixels` on the fast path: pixels `cols` of row `r`, each the mean of `k`×`k`
    /// sub-samples at the strata's centres, into `diffuse` and `specular` (RGB per column).
    pub(crate) fn pixels(
        &self,
        r: usize,
        cols: &[u32],
        k: usize,
        scratch: &mut RowScratch,
        diffuse: &mut [f32],
        specular: &mut [f32],
    ) {
        let inv_k = 1.0 / k as f32;
        let offsets: Vec<f32> = (0..k).map(|i| (i as f32 + 0.5) * inv_k).collect();
        let RowScratch { row, sums } = scratch;
        let n = cols.len() * k;
        // The positions along the row are the same for every sub-sample row: placed once.
        row.place(cols.iter().copied(), &offsets);
        for sum in sums.iter_mut() {
            sum.clear();
            sum.resize(n, 0.0);
        }
        // Each sub-sample position summed over the sub-sample rows (vector adds), then each
        // pixel's k positions once at the end.
        for dy in &offsets {
            self.evaluate(r as f32 + dy, row, Keep::Passes);
            add_passes(sums, row, n);
        }
        pixel_means(sums, k, inv_k * inv_k, diffuse, specular);
    }
}

/// Add `row`'s first `n` sub-samples of both passes into `sums`.
#[multiversion(targets("x86_64+avx512f+avx512vl+avx2+fma", "x86_64+avx2+fma", "aarch64+neon"))]
fn add_passes(sums: &mut [Vec<f32>; 6], row: &SubSampleRow, n: usize) {
    for (sum, pass) in sums.iter_mut().zip(row.lit.iter().chain(&row.specular)) {
        for (total, v) in sum[..n].iter_mut().zip(&pass[..n]) {
            *total += v;
        }
    }
}

/// Each pixel's mean from `sums` (its `k` sub-sample positions, each summed over `k` rows,
/// weighted `w` = 1/k²) into `diffuse` and `specular`, RGB per pixel; `sums` is spent.
#[multiversion(targets("x86_64+avx512f+avx512vl+avx2+fma", "x86_64+avx2+fma", "aarch64+neon"))]
fn pixel_means(sums: &mut [Vec<f32>; 6], k: usize, w: f32, diffuse: &mut [f32], specular: &mut [f32]) {
    // The positions were placed offset by offset (`SubSampleRow::place`): pixel p's are p,
    // p + pixels, p + 2·pixels, ..., added in that order into the first, as vectors over the
    // pixels.
    let pixels = sums[0].len() / k;
    if pixels == 0 {
        // (A row may refine no pixel at some level.)
        return;
    }
    for (i, sum) in sums.iter_mut().enumerate() {
        let (total, rest) = sum.split_at_mut(pixels);
        for more in rest.chunks_exact(pixels) {
            for (t, v) in total.iter_mut().zip(more) {
                *t += v;
            }
        }
        let (out, c) = if i < 3 { (&mut *diffuse, i) } else { (&mut *specular, i - 3) };
        for (p, t) in total.iter().enumerate() {
            out[p * 3 + c] = t * w;
        }
    }
}

#[multiversion(targets("x86_64+avx512f+avx512vl+avx2+fma", "x86_64+avx2+fma", "aarch64+neon"))]
fn evaluate_row<'a>(setup: &Setup<'a, f32>, y: f32, row: &mut SubSampleRow, keep: Keep) {
    let size = setup.size as f32;
    let mut taps = Taps::default();
    for chunk in 0..row.x.len() / LANES {
        let at = chunk * LANES..(chunk + 1) * LANES;
        let x: &Lanes = row.x[at.clone()].try_into().expect("a whole chunk");
        let mut n: Lanes3 = [[0.0; LANES]; 3];
        for i in 0..LANES {
            let normal = matcap_normal(x[i], y, size, setup.flip);
            (n[0][i], n[1][i], n[2][i]) = (normal.x, normal.y, normal.z);
        }
        // The texels are read before the light is worked out and blended after it (`Taps`).
        let textured = setup.texture.map(|texture| {
            let (mut u, mut v): (Lanes, Lanes) = ([0.0; LANES], [0.0; LANES]);
            for i in 0..LANES {
                let sphere = setup.rotation.apply_transpose(V3::new(n[0][i], n[1][i], n[2][i]));
                (u[i], v[i]) = equirect_uv(sphere);
            }
            if keep == Keep::Inputs {
                row.uv[0][at.clone()].copy_from_slice(&u);
                row.uv[1][at.clone()].copy_from_slice(&v);
            }
            texture.taps_lanes(&u, &v, &mut taps)
        });
        let (light, specular) = setup.lighting.shade_lanes(&n);
        let lit = match textured {
            None => light,
            Some(()) => {
                let t = taps.blend();
                let mut lit = light;
                for c in 0..3 {
                    for i in 0..LANES {
                        lit[c][i] = t[c][i] * light[c][i];
                    }
                }
                lit
            }
        };
        for c in 0..3 {
            if keep == Keep::Inputs {
                row.normal[c][at.clone()].copy_from_slice(&n[c]);
                row.light[c][at.clone()].copy_from_slice(&light[c]);
            }
            row.lit[c][at.clone()].copy_from_slice(&lit[c]);
            row.specular[c][at.clone()].copy_from_slice(&specular[c]);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::bake::scalar::ScalarScratch;
    use crate::recipe::{Falloff, Light, Material, Recipe, Samples};
    use crate::texture::Texture;

    /// The fast path against its scalar twin at f32: the same formulas, so the same values to
    /// within the approximations' rounding (`pow_unit`'s 4e-6 relative).
    #[test]
    fn pixels_match_the_scalar_formulas() {
        let texture = Texture::new(
            37,
            19,
            (0..37 * 19)
                .map(|i| [(i % 37) as f32 / 37.0, (i / 37) as f32 / 19.0, ((i * 7) % 11) as f32 / 11.0])
                .collect(),
        )
        .unwrap();
        let lights = vec![
            Light::directional([-0.6, 0.6, 0.5], [1.0, 0.9, 0.8], 1.0),
            Light::directional([0.0, 0.0, -1.0], [1.0; 3], 2.0),
            Light::point([0.2, -1.5, 1.5], [1.0, 0.4, 0.2], 0.8),
            Light::point([0.6, 0.0, 0.8], [0.5; 3], 3.0),
            Light { falloff: Some(Falloff::InverseSquare), ..Light::point([0.0, 0.3, 1.1], [1.0, 0.8, 0.6], 0.02) },
            Light { falloff: Some(Falloff::InverseSquare), ..Light::point([-2.0, 0.5, 1.0], [0.4; 3], 4.0) },
            // On the surface: 10¹² times its intensity right under it.
            Light { falloff: Some(Falloff::InverseSquare), ..Light::point([-0.6, 0.0, 0.8], [0.5; 3], 1e-6) },
        ];
        for (shininess, flip, rotation) in
            [(0.0, false, [0.0; 3]), (37.0, true, [20.0, -70.0, 5.0]), (1e4, false, [-90.0, 0.0, 0.0])]
        {
            let recipe = Recipe {
                size: 45,
                samples: Samples::Fixed(3),
                flip,
                rotation,
                material: Material { shininess, ..Material::default() },
                lights: lights.clone(),
                ..Recipe::default()
            };
            for texture in [None, Some(&texture)] {
                let setup = Setup::<f32>::new(&recipe, texture);
                let cols: Vec<u32> = (0..45).collect();
                let (mut fast, mut slow) =
                    ([vec![0.0; 45 * 3], vec![0.0; 45 * 3]], [vec![0.0; 45 * 3], vec![0.0; 45 * 3]]);
                for r in 0..45 {
                    let [fd, fs] = &mut fast;
                    setup.pixels(r, &cols, 3, &mut RowScratch::default(), fd, fs);
                    let [sd, ss] = &mut slow;
                    setup.scalar_pixels(r, &cols, 3, &mut ScalarScratch::default(), sd, ss);
                    for (f, s) in fast.iter().flatten().zip(slow.iter().flatten()) {
                        assert!(f.is_finite() && (f - s).abs() <= 1e-5 * (1.0 + s.abs()), "row {r}: {f} vs {s}");
                    }
                }
            }
        }
    }
}
