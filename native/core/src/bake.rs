//! The bake: every matcap pixel is the average of k×k stratified sub-samples (docs/conventions.md#matcap-pixel-and-normal),
//! each a view normal whose sphere-space twin looks the texture up (docs/conventions.md#texture-on-the-sphere) and is lit
//! (docs/conventions.md#lighting).

mod adaptive;
#[cfg(any(test, feature = "reference"))]
mod scalar;
#[cfg(test)]
mod tests;
mod vectorised;

use std::ops::Range;
use std::sync::Arc;

use rayon::prelude::*;

use crate::environment::EnvironmentLight;
use crate::error::Result;
use crate::files::Passes;
use crate::geometry::Rotation;
use crate::job::Job;
use crate::real::Real;
use crate::recipe::{Recipe, Samples, TextureSource};
use crate::shading::Lighting;
use crate::texture::Texture;
use vectorised::RowScratch;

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

impl Matcap {
    /// Its passes, borrowed, as a file's writer takes them (`files::save`).
    pub fn passes(&self) -> Passes<'_> {
        Passes { size: self.size, diffuse: &self.diffuse, specular: &self.specular, combined: &self.combined }
    }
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

/// The texture a bake of `recipe` uses: `given`, else the recipe's own (`load_texture`),
/// which `own` keeps while the bake borrows it.
pub fn chosen_texture<'a>(
    recipe: &Recipe,
    given: Option<&'a Texture>,
    own: &'a mut Option<Arc<Texture>>,
    job: &Job,
) -> Result<Option<&'a Texture>> {
    if given.is_none() {
        *own = load_texture(recipe, job)?;
    }
    Ok(given.or(own.as_deref()))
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
