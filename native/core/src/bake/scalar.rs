//! The bake in the formulas' own scalar form, at any precision: the f64 reference's path
//! (docs/conventions.md#accuracy) and the fast path's twin, for tests and benchmarks only.

use std::ops::Range;

use super::{par_rows, Setup};
use crate::geometry::{equirect_uv, matcap_normal};
use crate::job::Job;
use crate::real::{Real, V3};

impl<T: Real> Setup<'_, T> {
    /// Pixels `cols` of row `r` into `diffuse` and `specular` (an RGB triple each per column
    /// of `cols`): every pixel the mean of `k`×`k` stratified sub-samples, one at the centre of
    /// each stratum, (i + ½)/k (docs/conventions.md#matcap-pixel-and-normal). The reference's path, in the formulas' own
    /// scalar form (the product's is `pixels`, its twin on the vector units). The pixels are
    /// worked one sub-sample row at a time in stages over whole arrays: normals, then texture
    /// coordinates, then texture and light.
    pub(crate) fn scalar_pixels(
        &self,
        r: usize,
        cols: &[u32],
        k: usize,
        scratch: &mut ScalarScratch<T>,
        diffuse: &mut [T],
        specular: &mut [T],
    ) {
        let size = self.size;
        let n = cols.len() * k;
        scratch.resize(n, cols.len());
        let ScalarScratch { nx, ny, nz, u, v, diffuse_sum, specular_sum } = scratch;
        diffuse_sum.fill(V3::splat(T::ZERO));
        specular_sum.fill(V3::splat(T::ZERO));
        let inv_k = T::ONE / T::of(k as f64);
        let half = T::of(0.5);
        let size_t = T::of(size as f64);
        for j in 0..k {
            let y = T::of(r as f64) + (T::of(j as f64) + half) * inv_k;
            for (p, &c) in cols.iter().enumerate() {
                for i in 0..k {
                    let x = T::of(c as f64) + (T::of(i as f64) + half) * inv_k;
                    let normal = matcap_normal(x, y, size_t, self.flip);
                    (nx[p * k + i], ny[p * k + i], nz[p * k + i]) = (normal.x, normal.y, normal.z);
                }
            }
            if self.texture.is_some() {
                // Equal-length slices let the compiler drop the bounds checks and vectorise.
                let (nx, ny, nz, u, v) = (&nx[..n], &ny[..n], &nz[..n], &mut u[..n], &mut v[..n]);
                for at in 0..n {
                    (u[at], v[at]) = equirect_uv(self.rotation.apply_transpose(V3::new(nx[at], ny[at], nz[at])));
                }
            }
            for p in 0..cols.len() {
                for at in p * k..(p + 1) * k {
                    let shade = self.lighting.shade(V3::new(nx[at], ny[at], nz[at]));
                    let lit = match self.texture {
                        Some(texture) => texture.sample(u[at], v[at]).hadamard(shade.diffuse),
                        None => shade.diffuse,
                    };
                    diffuse_sum[p] = diffuse_sum[p] + lit;
                    specular_sum[p] = specular_sum[p] + shade.specular;
                }
            }
        }
        let w = inv_k * inv_k;
        for p in 0..cols.len() {
            let (d, s) = (diffuse_sum[p].scale(w), specular_sum[p].scale(w));
            diffuse[p * 3..p * 3 + 3].copy_from_slice(&[d.x, d.y, d.z]);
            specular[p * 3..p * 3 + 3].copy_from_slice(&[s.x, s.y, s.z]);
        }
    }

    /// `band` in the formulas' scalar form, at precision `T`: the reference's.
    pub fn scalar_band(&self, k: usize, rows: Range<usize>, diffuse: &mut [T], specular: &mut [T]) {
        let all: Vec<u32> = (0..self.size as u32).collect();
        par_rows(
            self.size,
            rows,
            &Job::default(),
            diffuse,
            specular,
            ScalarScratch::default,
            |scratch, r, d_row, s_row| self.scalar_pixels(r, &all, k, scratch, d_row, s_row),
        );
    }
}

/// One thread's working arrays for `Setup::scalar_pixels`: a sub-sample row's normals and
/// texture coordinates as separate arrays, and the row's per-pixel sums.
pub(crate) struct ScalarScratch<T> {
    nx: Vec<T>,
    ny: Vec<T>,
    nz: Vec<T>,
    u: Vec<T>,
    v: Vec<T>,
    diffuse_sum: Vec<V3<T>>,
    specular_sum: Vec<V3<T>>,
}

impl<T: Real> Default for ScalarScratch<T> {
    fn default() -> Self {
        ScalarScratch {
            nx: vec![],
            ny: vec![],
            nz: vec![],
            u: vec![],
            v: vec![],
            diffuse_sum: vec![],
            specular_sum: vec![],
        }
    }
}

impl<T: Real> ScalarScratch<T> {
    fn resize(&mut self, samples: usize, pixels: usize) {
        for a in [&mut self.nx, &mut self.ny, &mut self.nz, &mut self.u, &mut self.v] {
            a.resize(samples, T::ZERO);
        }
        self.diffuse_sum.resize(pixels, V3::splat(T::ZERO));
        self.specular_sum.resize(pixels, V3::splat(T::ZERO));
    }
}
