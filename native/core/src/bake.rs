//! The bake: every matcap pixel is the average of k×k stratified sub-samples (docs/conventions.md#matcap-pixel-and-normal),
//! each a view normal whose sphere-space twin looks the texture up (docs/conventions.md#texture-on-the-sphere) and is lit
//! (docs/conventions.md#lighting).

use std::ops::Range;
use std::sync::Arc;

use rayon::prelude::*;

use crate::error::Result;
use crate::geometry::Rotation;
use crate::job::Job;
use crate::real::Real;
use crate::recipe::{Recipe, Samples, TextureSource};

mod adaptive;
mod lanes;
#[cfg(any(test, feature = "reference"))]
mod scalar;
use crate::environment::EnvironmentLight;
use crate::shading::Lighting;
use crate::texture::Texture;
use lanes::RowScratch;

/// A baked matcap: three `size`×`size` linear RGB float images, rows from the top.
#[derive(Clone, Debug, PartialEq)]
pub struct Matcap {
    pub size: usize,
    /// T ⊙ (ambient + diffuse).
    pub diffuse: Vec<f32>,
    /// The untinted specular pass.
    pub specular: Vec<f32>,
    /// diffuse + specular, for single-image outputs.
    pub combined: Vec<f32>,
}

/// Everything a pixel needs, at precision `T`.
pub(crate) struct Setup<'a, T> {
    pub size: usize,
    pub flip: bool,
    pub rotation: Rotation<T>,
    pub lighting: Lighting<T>,
    pub texture: Option<&'a Texture>,
}

impl<'a, T: Real> Setup<'a, T> {
    pub fn new(recipe: &Recipe, texture: Option<&'a Texture>) -> Self {
        Setup {
            size: recipe.size as usize,
            flip: recipe.flip,
            rotation: Rotation::from_euler_xyz_degrees(recipe.rotation),
            lighting: Lighting::new(recipe),
            texture,
        }
    }
}

impl Setup<'_, f32> {
    /// Rows `rows` of both passes (RGB triples, rows from the top) into `diffuse` and
    /// `specular`, `k`×`k` sub-samples a pixel (as `par_rows`, for `job`).
    pub fn band(&self, k: usize, rows: Range<usize>, job: &Job, diffuse: &mut [f32], specular: &mut [f32]) {
        let all: Vec<u32> = (0..self.size as u32).collect();
        par_rows(self.size, rows, job, diffuse, specular, RowScratch::default, |scratch, r, d_row, s_row| {
            self.pixels(r, &all, k, scratch, d_row, s_row)
        });
    }
}

/// Rows `rows` of a `size`-wide image's two passes, in parallel: `row` fills row r's RGB
/// triples of each, with a working state `S` per thread. Each row done advances `job` by one;
/// once it is cancelled the rows left are skipped (the caller checks it).
fn par_rows<T: Send, S>(
    size: usize,
    rows: Range<usize>,
    job: &Job,
    diffuse: &mut [T],
    specular: &mut [T],
    init: impl Fn() -> S + Send + Sync,
    row: impl Fn(&mut S, usize, &mut [T], &mut [T]) + Send + Sync,
) {
    diffuse.par_chunks_mut(size * 3).zip(specular.par_chunks_mut(size * 3)).zip(rows).for_each_init(
        init,
        |state, ((d_row, s_row), r)| {
            if !job.is_cancelled() {
                row(state, r, d_row, s_row);
                job.advance(1);
            }
        },
    );
}

/// Validate `recipe`, load its texture and bake it.
pub fn bake(recipe: &Recipe) -> Result<Matcap> {
    recipe.validate()?;
    let texture = load_texture(recipe, &Job::default())?;
    bake_cancellable(recipe, texture.as_deref(), &Job::default())
}

/// The recipe's texture, decoded to linear light (a file: once, while it is unchanged); a
/// painting is painted as `job`'s work.
pub fn load_texture(recipe: &Recipe, job: &Job) -> Result<Option<Arc<Texture>>> {
    match &recipe.texture {
        None => Ok(None),
        Some(TextureSource::Image(path)) => Texture::cached(path).map(Some),
        Some(TextureSource::Paint(spec)) => {
            Ok(Some(Arc::new(crate::paint::paint_cancellable(spec, job)?.to_texture())))
        }
    }
}

/// Bake a validated recipe with an already decoded texture (which replaces the recipe's own),
/// for callers that know its environment image, if it has one, loads (tests, benchmarks);
/// `bake_cancellable` returns that error instead.
pub fn bake_with_texture(recipe: &Recipe, texture: Option<&Texture>) -> Matcap {
    bake_cancellable(recipe, texture, &Job::default()).expect("the recipe's environment loads")
}

/// `bake_with_texture` as `job`'s work: a unit of progress a row, `Error::Cancelled` once it
/// is cancelled (within a row's time on each thread).
pub fn bake_cancellable(recipe: &Recipe, texture: Option<&Texture>, job: &Job) -> Result<Matcap> {
    job.expect(recipe.size as u64);
    let Band { diffuse, specular, .. } = bake_rows(recipe, texture, 0..recipe.size as usize, job)?;
    let combined = diffuse.iter().zip(&specular).map(|(d, s)| d + s).collect();
    Ok(Matcap { size: recipe.size as usize, diffuse, specular, combined })
}

/// The recipe's environment light: its image loaded and its lobe maps made (each once, from
/// the caches after that).
pub(crate) fn environment_light(recipe: &Recipe) -> Result<Option<EnvironmentLight<f32>>> {
    match &recipe.environment {
        None => Ok(None),
        Some(environment) => Ok(EnvironmentLight::new(recipe, &*crate::environment::load(environment)?)),
    }
}

/// Some rows of a matcap's two passes: what a writer that streams bands of rows holds.
#[derive(Clone, Debug, PartialEq)]
pub struct Band {
    pub rows: Range<usize>,
    /// `rows.len()` rows of `size` RGB triples, T ⊙ (ambient + diffuse).
    pub diffuse: Vec<f32>,
    pub specular: Vec<f32>,
}

/// Rows `rows` (within 0..size) of a validated recipe's bake, each exactly as the whole
/// bake's. Each row advances `job` by one (the caller says how many to expect);
/// `Error::Cancelled` once it is cancelled.
pub fn bake_rows(recipe: &Recipe, texture: Option<&Texture>, rows: Range<usize>, job: &Job) -> Result<Band> {
    let mut setup = Setup::<f32>::new(recipe, texture);
    setup.lighting.environment = environment_light(recipe)?;
    // A flipped bake is the unflipped one with each row reversed, exactly: baking with
    // m.x → −m.x instead would round a few values differently.
    let flip = std::mem::take(&mut setup.flip);
    let rows = rows.start.min(setup.size)..rows.end.min(setup.size);
    let len = rows.len() * setup.size * 3;
    let (mut diffuse, mut specular) = (vec![0.0; len], vec![0.0; len]);
    match recipe.samples {
        Samples::Adaptive => setup.adaptive_band(rows.clone(), job, &mut diffuse, &mut specular),
        Samples::Fixed(k) => setup.band(k as usize, rows.clone(), job, &mut diffuse, &mut specular),
    }
    job.check()?;
    if flip {
        for pass in [&mut diffuse, &mut specular] {
            pass.par_chunks_mut(setup.size * 3).for_each(|row| {
                row.reverse();
                // Reversing the floats reversed each pixel's RGB too: put it back.
                row.chunks_exact_mut(3).for_each(|rgb| rgb.reverse());
            });
        }
    }
    Ok(Band { rows, diffuse, specular })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::pixel_centre_in_disk;
    use crate::recipe::{Falloff, Light, Material, Samples};

    fn luminance(m: &Matcap, c: usize, r: usize) -> f32 {
        let i = (r * m.size + c) * 3;
        m.combined[i] + m.combined[i + 1] + m.combined[i + 2]
    }

    fn assert_finite_and_bounded(m: &Matcap, bound: f32) {
        for buf in [&m.diffuse, &m.specular, &m.combined] {
            assert_eq!(buf.len(), m.size * m.size * 3);
            assert!(buf.iter().all(|v| v.is_finite() && *v >= 0.0 && *v <= bound), "out of [0, {bound}]");
        }
    }

    fn one_light(light: Light, shininess: f64) -> Recipe {
        Recipe {
            size: 64,
            samples: Samples::Fixed(2),
            material: Material { shininess, ..Material::default() },
            lights: vec![light],
            ..Recipe::default()
        }
    }

    #[test]
    fn upper_left_light_makes_the_upper_left_brightest() {
        let m = bake(&one_light(Light::directional([-1.0, 1.0, 1.0], [1.0; 3], 1.0), 30.0)).unwrap();
        assert!(luminance(&m, 16, 16) > luminance(&m, 48, 16));
        assert!(luminance(&m, 16, 16) > luminance(&m, 16, 48));
        assert!(luminance(&m, 16, 16) > luminance(&m, 48, 48));
    }

    #[test]
    fn combined_is_diffuse_plus_specular() {
        let m = bake(&Recipe { size: 32, ..Recipe::default() }).unwrap();
        for i in 0..m.combined.len() {
            assert_eq!(m.combined[i], m.diffuse[i] + m.specular[i]);
        }
    }

    #[test]
    fn the_rim_fill_reaches_the_corners() {
        // Light from the right: the right corners show the lit rim, not black.
        let m = bake(&one_light(Light::directional([1.0, 0.0, 0.0], [1.0; 3], 1.0), 10.0)).unwrap();
        assert!(luminance(&m, 63, 0) > 0.5 && luminance(&m, 63, 63) > 0.5);
        assert!(!pixel_centre_in_disk(63, 0, 64));
    }

    #[test]
    fn light_straight_behind_leaves_only_ambient() {
        let r = one_light(Light::directional([0.0, 0.0, -1.0], [1.0; 3], 5.0), 0.0);
        let m = bake(&r).unwrap();
        assert_finite_and_bounded(&m, 1.0);
        let ambient = (r.material.ka * r.material.ambient[0] * r.ambient_light[0]) as f32;
        let centre = (32 * 64 + 32) * 3;
        assert!((m.combined[centre] - ambient).abs() < 1e-6);
        assert!(m.specular.iter().all(|v| *v == 0.0));
    }

    #[test]
    fn hard_cases_stay_finite() {
        let cases = [
            one_light(Light::directional([0.3, 0.2, 1.0], [1.0; 3], 1.0), 0.0),
            one_light(Light::directional([0.3, 0.2, 1.0], [1.0; 3], 1.0), 1e4),
            one_light(Light::directional([0.3, 0.2, 1.0], [1.0; 3], 1.0), 1e6),
            one_light(Light::point([0.0, 0.0, 1.0], [1.0; 3], 1.0), 20.0),
            one_light(Light::point([0.6, 0.0, 0.8], [1.0; 3], 1.0), 20.0),
            // An inverse-square light on the surface: 10¹² times its intensity right under it.
            one_light(
                Light { falloff: Some(Falloff::InverseSquare), ..Light::point([0.0, 0.0, 1.0], [1.0; 3], 1.0) },
                20.0,
            ),
            one_light(Light::directional([0.0, 1.0, 0.0], [1e4; 3], 1e4), 5.0),
        ];
        for r in &cases {
            assert_finite_and_bounded(&bake(r).unwrap(), 1e4 * 1e4 * 2.0);
        }
    }

    #[test]
    fn the_brightest_texture_with_the_largest_coefficients_stays_finite() {
        use crate::limits::{MAX_LEVEL, MAX_LIGHTS};
        use crate::recipe::Material;
        use crate::texture::Encoding;
        let texture = Texture::from_pixels(4, 4, 3, &[1e24; 48], Encoding::Linear).unwrap();
        let light = Light::directional([0.2, 0.3, 1.0], [MAX_LEVEL; 3], MAX_LEVEL);
        let r = Recipe {
            size: 8,
            material: Material {
                ka: MAX_LEVEL,
                kd: MAX_LEVEL,
                ks: MAX_LEVEL,
                shininess: 1.0,
                ambient: [MAX_LEVEL; 3],
                diffuse: [MAX_LEVEL; 3],
                specular: [MAX_LEVEL; 3],
            },
            ambient_light: [MAX_LEVEL; 3],
            lights: vec![light; MAX_LIGHTS],
            ..Recipe::default()
        };
        let m = bake_with_texture(&r, Some(&texture));
        assert_finite_and_bounded(&m, 2e22);
    }

    #[test]
    fn hdr_values_are_kept() {
        let m = bake(&one_light(Light::directional([0.0, 0.0, 1.0], [1.0; 3], 150.0), 50.0)).unwrap();
        let peak = m.specular.iter().cloned().fold(0.0f32, f32::max);
        assert!(peak > 50.0, "ks 0.5 × intensity 150: {peak}");
    }

    #[test]
    fn one_by_one() {
        let m = bake(&Recipe { size: 1, samples: Samples::Fixed(16), ..Recipe::default() }).unwrap();
        assert_finite_and_bounded(&m, 10.0);
        assert!(m.combined[0] > 0.0);
    }

    #[test]
    fn largest_size() {
        let m = bake(&Recipe { size: 8192, samples: Samples::Fixed(1), ..Recipe::default() }).unwrap();
        assert_finite_and_bounded(&m, 10.0);
    }

    #[test]
    fn poles_and_seam_are_finite_and_continuous() {
        // Rotated so the north pole faces the viewer (x = −90°) or the seam does (y = 180°).
        let texture =
            Texture::new(8, 4, (0..32).map(|i| [(i % 8) as f32 / 8.0, (i / 8) as f32 / 4.0, 0.5]).collect()).unwrap();
        for rotation in [[-90.0, 0.0, 0.0], [90.0, 0.0, 0.0], [0.0, 180.0, 0.0]] {
            let r = Recipe { size: 65, rotation, ..one_light(Light::directional([0.0, 0.0, 1.0], [1.0; 3], 1.0), 1.0) };
            let m = bake_with_texture(&r, Some(&texture));
            assert_finite_and_bounded(&m, 10.0);
            // Across the centre column the colour changes smoothly (no jump at pole or seam).
            let g = |c: usize| m.diffuse[(32 * 65 + c) * 3 + 1];
            let b = |c: usize| m.diffuse[(32 * 65 + c) * 3 + 2];
            for c in 28..36 {
                assert!((g(c + 1) - g(c)).abs() < 0.05, "{rotation:?} green jumps at {c}");
                assert!((b(c + 1) - b(c)).abs() < 0.05, "{rotation:?} blue jumps at {c}");
            }
        }
    }

    #[test]
    fn texture_left_half_shows_on_the_left() {
        // Left half of the front (u in 0.25..0.5) red, right half (0.5..0.75) blue.
        let w = 16;
        let texels = (0..w * 8).map(|i| if (i % w) * 2 < w { [1.0, 0.0, 0.0] } else { [0.0, 0.0, 1.0] }).collect();
        let texture = Texture::new(w, 8, texels).unwrap();
        let r = one_light(Light::directional([0.0, 0.0, 1.0], [1.0; 3], 1.0), 10.0);
        let m = bake_with_texture(&r, Some(&texture));
        let at = |c: usize| (32 * 64 + c) * 3;
        assert!(m.diffuse[at(16)] > 0.3 && m.diffuse[at(16) + 2] == 0.0, "left is red");
        assert!(m.diffuse[at(48) + 2] > 0.3 && m.diffuse[at(48)] == 0.0, "right is blue");
        // Flip mirrors it.
        let flipped = bake_with_texture(&Recipe { flip: true, ..r }, Some(&texture));
        assert!(flipped.diffuse[at(16) + 2] > 0.3 && flipped.diffuse[at(48)] > 0.3);
    }

    #[test]
    fn bands_of_rows_are_the_whole_bake_s_rows() {
        for samples in [Samples::Adaptive, Samples::Fixed(3)] {
            let r = Recipe { size: 40, samples, ..Recipe::default() };
            let whole = bake(&r).unwrap();
            for rows in [0..1, 7..23, 39..40, 30..40] {
                let band = bake_rows(&r, None, rows.clone(), &Job::default()).unwrap();
                let at = rows.start * 40 * 3..rows.end * 40 * 3;
                assert_eq!(band.diffuse, whole.diffuse[at.clone()], "{samples:?} {rows:?}");
                assert_eq!(band.specular, whole.specular[at], "{samples:?} {rows:?}");
            }
        }
    }

    #[test]
    fn a_bake_counts_its_rows_and_a_cancelled_one_stops() {
        let recipe = Recipe { size: 64, ..Recipe::default() };
        let job = Job::default();
        let matcap = bake_cancellable(&recipe, None, &job).unwrap();
        assert_eq!(matcap, bake_with_texture(&recipe, None));
        assert_eq!(job.progress(), 1.0);
        let cancelled = Job::default();
        cancelled.cancel();
        assert!(matches!(bake_cancellable(&recipe, None, &cancelled), Err(crate::Error::Cancelled)));
        assert_eq!(cancelled.progress(), 0.0, "no row is baked once cancelled");
    }

    #[test]
    fn a_bake_cancelled_from_another_thread_stops_within_rows() {
        let recipe = Recipe { size: 2048, samples: Samples::Fixed(16), ..Recipe::default() };
        let job = Job::default();
        let outcome = std::thread::scope(|s| {
            let bake = s.spawn(|| bake_cancellable(&recipe, None, &job));
            while job.progress() == 0.0 {
                std::thread::yield_now();
            }
            job.cancel();
            bake.join().unwrap()
        });
        assert!(matches!(outcome, Err(crate::Error::Cancelled)));
        let done = job.progress();
        assert!(done > 0.0 && done < 0.5, "stopped after {done} of the rows");
    }

    #[test]
    fn same_output_at_every_thread_count() {
        let r = Recipe { size: 48, ..Recipe::default() };
        let one = rayon::ThreadPoolBuilder::new().num_threads(1).build().unwrap();
        let a = one.install(|| bake(&r).unwrap());
        let b = bake(&r).unwrap();
        assert_eq!(a, b);
    }
}
