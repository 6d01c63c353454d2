//! Image-based light (docs/conventions.md, Environment): an equirectangular image around the
//! sphere lights it through two lobes, the cosine lobe about the normal N (diffuse, E(N)) and
//! the normalised Phong lobe about the reflection R of the view (specular). Each lobe's
//! integral is prefiltered into a map over directions (`prefilter`), made once per image and
//! exponent, and looked up bilinearly at every sub-sample.

mod prefilter;
pub mod worlds;

use std::collections::VecDeque;
use std::path::Path;
use std::sync::{Arc, Mutex};

use crate::error::Result;
use crate::file_cache::FileCache;
use crate::geometry::{equirect_uv, Rotation};
use crate::lanes::{Lanes3, LANES};
use crate::real::{Real, V3};
use crate::recipe::{Environment, Recipe};
use crate::texture::{Taps, Texture};

/// A loaded environment image: its pyramid, and the lobe maps made from it so far.
#[derive(Debug)]
pub struct EnvironmentImage {
    levels: Vec<Texture>,
    /// Maps by exponent (its bits), most recently used last.
    maps: Mutex<VecDeque<(u64, Arc<Texture>)>>,
}

/// Environment images decoded from files, their pyramids built (`EnvironmentImage::cached`).
static ENVIRONMENTS: FileCache<EnvironmentImage> = FileCache::new();

/// Lobe maps kept per image: the diffuse one and a few shininesses, so a slider that comes
/// back to a value finds its map.
const MAPS_KEPT: usize = 6;

impl EnvironmentImage {
    pub fn new(image: Texture) -> Self {
        EnvironmentImage { levels: prefilter::pyramid(image), maps: Mutex::new(VecDeque::new()) }
    }

    /// Decode the image file at `path` (as a texture is, its errors naming an environment image)
    /// and build its pyramid. `cached` keeps the result while the file is unchanged.
    pub fn load(path: &Path) -> Result<Self> {
        Ok(EnvironmentImage::new(Texture::load_as(path, "environment image")?))
    }

    /// The environment image at `path` (as `load`: decoded, its pyramid built, its lobe maps
    /// kept with it as they are made), from the cache while the file is unchanged.
    pub fn cached(path: &Path) -> Result<Arc<EnvironmentImage>> {
        ENVIRONMENTS.load(path, "cannot open the environment image", EnvironmentImage::load, EnvironmentImage::bytes)
    }

    /// The map of lobe exponent `n` (1: the irradiance), made at its first use.
    pub fn lobe(&self, n: f64) -> Arc<Texture> {
        let key = n.to_bits();
        let mut maps = self.maps.lock().unwrap_or_else(|p| p.into_inner());
        if let Some(at) = maps.iter().position(|(k, _)| *k == key) {
            let entry = maps.remove(at).expect("the position is in the list");
            let map = entry.1.clone();
            maps.push_back(entry);
            return map;
        }
        drop(maps);
        let map = Arc::new(prefilter::lobe_map(prefilter::level_for(&self.levels, n), n));
        let mut maps = self.maps.lock().unwrap_or_else(|p| p.into_inner());
        maps.push_back((key, map.clone()));
        if maps.len() > MAPS_KEPT {
            maps.pop_front();
        }
        map
    }

    /// The image as loaded.
    pub fn image(&self) -> &Texture {
        &self.levels[0]
    }

    /// The bytes its pyramid and maps hold (what its cache bounds).
    pub fn bytes(&self) -> usize {
        let maps = self.maps.lock().unwrap_or_else(|p| p.into_inner());
        let texels = self.levels.iter().chain(maps.iter().map(|(_, m)| &**m)).map(|t| t.texels.len()).sum::<usize>();
        texels * size_of::<[f32; 3]>()
    }
}

/// The environment image of a validated recipe's `environment` (a world's file found in the
/// worlds folder), decoded, its pyramid built, from the cache while the file is unchanged.
pub fn load(environment: &Environment) -> Result<Arc<EnvironmentImage>> {
    match (&environment.image, &environment.world) {
        (Some(image), _) => EnvironmentImage::cached(image),
        (None, world) => {
            EnvironmentImage::cached(&worlds::path(worlds::folder().as_deref(), world.as_deref().unwrap_or_default())?)
        }
    }
}

/// Load the environment image at `path` as a bake would (into the cache) and say what about
/// it is accepted but worth reporting (`warnings`).
pub fn check_image(path: &Path) -> Result<Vec<String>> {
    Ok(warnings(EnvironmentImage::cached(path)?.image()))
}

/// What an environment image may hold that is accepted but worth saying: a shape other
/// than equirectangular 2:1.
pub fn warnings(image: &Texture) -> Vec<String> {
    if image.width == 2 * image.height {
        return Vec::new();
    }
    vec![format!(
        "the environment image is {}×{}, not 2:1: it is read as equirectangular all the same, stretched to cover the sphere",
        image.width, image.height
    )]
}

/// The environment's light on the sphere at precision `T`, with the recipe's constants folded
/// in: what `Lighting` adds at a normal.
#[derive(Clone, Debug)]
pub(crate) struct EnvironmentLight<T> {
    /// View space to the maps' texture space (`equirect_uv`'s): M = P·R·B, B the front
    /// view's basis, R the environment's rotation, P Blender's world mapping.
    to_map: Rotation<T>,
    diffuse_map: Arc<Texture>,
    specular_map: Arc<Texture>,
    /// kd · material.diffuse · strength.
    diffuse: V3<T>,
    /// ks · material.specular · strength.
    specular: V3<T>,
}

/// View space to world space for the front view: view x → world X, view y → world Z,
/// view z → world −Y (rows).
const FRONT_VIEW: [[f64; 3]; 3] = [[1.0, 0.0, 0.0], [0.0, 0.0, -1.0], [0.0, 1.0, 0.0]];
/// World space to the texture space `equirect_uv` reads, so that its (u, v) is Blender's
/// world mapping: u = 0.5 − atan2(y, x)/2π, v from the top = acos(z)/π (rows).
const WORLD_MAPPING: [[f64; 3]; 3] = [[0.0, -1.0, 0.0], [0.0, 0.0, 1.0], [1.0, 0.0, 0.0]];

fn product(a: [[f64; 3]; 3], b: [[f64; 3]; 3]) -> [[f64; 3]; 3] {
    std::array::from_fn(|i| std::array::from_fn(|j| (0..3).map(|k| a[i][k] * b[k][j]).sum()))
}

/// The world direction (Blender's axes) that view direction `v` faces in a front view with
/// the world turned by `rotation` (Euler XYZ degrees): ω_world = R·B·v.
pub fn view_to_world(rotation: [f64; 3]) -> [[f64; 3]; 3] {
    let r = Rotation::<f64>::from_euler_xyz_degrees(rotation).rows.map(|v| [v.x, v.y, v.z]);
    product(r, FRONT_VIEW)
}

/// The highest exponent a `size`² bake's specular map is made with: its lobe, 2/√n wide,
/// spans two pixels' change of the reflection (2/(0.496·size) a pixel at the centre), so a
/// sun's highlight is never narrower than the sub-samples that find it (it would come and
/// go as the world turns). A mirror's highlight is as sharp as the pixels show.
pub fn sharpest_lobe(size: u32) -> f64 {
    let half_width = crate::geometry::BLENDER_MATCAP_SCALE * size as f64 / 2.0;
    half_width * half_width
}

/// The view-space reflection of V = (0, 0, 1) about unit normal `n`: R = 2(N·V)N − V.
#[inline(always)]
pub fn reflect_view<T: Real>(n: V3<T>) -> V3<T> {
    let two_z = n.z + n.z;
    V3::new(two_z * n.x, two_z * n.y, two_z * n.z - T::ONE)
}

impl<T: Real> EnvironmentLight<T> {
    pub fn new(recipe: &Recipe, image: &EnvironmentImage) -> Option<Self> {
        let environment = recipe.environment.as_ref()?;
        let m = &recipe.material;
        let k = environment.strength;
        let to_map = product(WORLD_MAPPING, view_to_world(environment.rotation));
        Some(EnvironmentLight {
            to_map: Rotation { rows: to_map.map(V3::of) },
            diffuse_map: image.lobe(1.0),
            specular_map: image.lobe(m.shininess.min(sharpest_lobe(recipe.size))),
            diffuse: V3::of(m.diffuse.map(|c| c * m.kd * k)),
            specular: V3::of(m.specular.map(|c| c * m.ks * k)),
        })
    }

    /// (diffuse light, specular) at view-space unit normal `n`.
    #[inline(always)]
    pub fn shade(&self, n: V3<T>) -> (V3<T>, V3<T>) {
        let (u, v) = equirect_uv(self.to_map.apply(n));
        let (ur, vr) = equirect_uv(self.to_map.apply(reflect_view(n)));
        (self.diffuse.hadamard(self.diffuse_map.sample(u, v)), self.specular.hadamard(self.specular_map.sample(ur, vr)))
    }
}

impl EnvironmentLight<f32> {
    /// `shade` for a chunk of normals, added into `diffuse` and `specular`.
    #[inline(always)]
    pub(crate) fn add_lanes(&self, n: &Lanes3, diffuse: &mut Lanes3, specular: &mut Lanes3) {
        let (mut u, mut v, mut ur, mut vr) = ([0.0; LANES], [0.0; LANES], [0.0; LANES], [0.0; LANES]);
        for i in 0..LANES {
            let normal = V3::new(n[0][i], n[1][i], n[2][i]);
            (u[i], v[i]) = equirect_uv(self.to_map.apply(normal));
            (ur[i], vr[i]) = equirect_uv(self.to_map.apply(reflect_view(normal)));
        }
        let mut taps = Taps::default();
        self.diffuse_map.taps_lanes(&u, &v, &mut taps);
        let irradiance = taps.blend();
        self.specular_map.taps_lanes(&ur, &vr, &mut taps);
        let reflected = taps.blend();
        for (c, (kd, ks)) in
            [(self.diffuse.x, self.specular.x), (self.diffuse.y, self.specular.y), (self.diffuse.z, self.specular.z)]
                .into_iter()
                .enumerate()
        {
            for i in 0..LANES {
                diffuse[c][i] += kd * irradiance[c][i];
                specular[c][i] += ks * reflected[c][i];
            }
        }
    }
}

#[cfg(test)]
mod tests;
