//! The accuracy reference and metrics of docs/conventions.md#accuracy, for tests and benchmarks only
//! (feature `reference`): the same model in f64 with 32×32 stratified sub-samples per pixel.

#[cfg(test)]
mod tests;

use crate::bake::Setup;
use crate::colour::linear_to_srgb;
use crate::geometry::pixel_centre_in_disk;
use crate::recipe::Recipe;
use crate::texture::Texture;

pub const REFERENCE_SAMPLES: usize = 32;

/// The reference passes, linear f64 RGB, rows from the top.
pub struct Reference {
    pub size: usize,
    pub diffuse: Vec<f64>,
    pub specular: Vec<f64>,
    pub combined: Vec<f64>,
}

/// The reference of a recipe whose files exist (it panics otherwise: a test's or a
/// benchmark's helper); `texture` replaces the recipe's own texture.
pub fn bake_reference(recipe: &Recipe, texture: Option<&Texture>) -> Reference {
    let setup = Setup::<f64>::new(recipe, texture);
    let len = setup.size * setup.size * 3;
    let (mut diffuse, mut specular) = (vec![0.0; len], vec![0.0; len]);
    setup.scalar_band(REFERENCE_SAMPLES, 0..setup.size, &mut diffuse, &mut specular);
    if let Some(environment) = &recipe.environment {
        let path = environment.image.as_ref().expect("the reference reads environment.image");
        let image = Texture::load(path).expect("the reference's environment image loads");
        environment::add(recipe, &setup, &image, &mut diffuse, &mut specular);
    }
    let combined = diffuse.iter().zip(&specular).map(|(d, s)| d + s).collect();
    Reference { size: setup.size, diffuse, specular, combined }
}

/// The environment's share of each pixel in f64 (conventions, Environment), independent of
/// the bake's lobe maps: each lobe integrated over the image's texels by brute force (a
/// texel's light taken at its centre), where the lobe is above 10⁻⁹ of its peak, on ever
/// finer halvings of the image until two agree within 10⁻⁴, the image itself at the end;
/// each pixel the mean of k×k stratified samples, k large enough for the lobe's width and at
/// the rim.
mod environment {
    use std::f64::consts::{PI, TAU};

    use rayon::prelude::*;

    use crate::bake::Setup;
    use crate::environment::{reflect_view, view_to_world};
    use crate::geometry::{equirect_uv, matcap_normal, BLENDER_MATCAP_SCALE};
    use crate::real::V3;
    use crate::recipe::Recipe;
    use crate::texture::Texture;

    /// One halving of the image: each texel's light (radiance times solid angle, summed
    /// over the image's texels it holds) and where that light comes from (their
    /// light-weighted mean direction, in `equirect_uv`'s space), so that a coarse texel
    /// stands for its texels to second order.
    struct Level {
        w: usize,
        h: usize,
        energy: Vec<[f64; 3]>,
        direction: Vec<[f64; 3]>,
    }

    fn normalized(v: [f64; 3]) -> [f64; 3] {
        let len = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
        v.map(|c| c / len)
    }

    fn levels(image: &Texture) -> Vec<Level> {
        let (w, h) = (image.width, image.height);
        let solid =
            |i: usize| ((PI * i as f64 / h as f64).cos() - (PI * (i + 1) as f64 / h as f64).cos()) * TAU / w as f64;
        let direction = (0..w * h)
            .map(|t| {
                let theta = PI * ((t / w) as f64 + 0.5) / h as f64;
                let phi = TAU * ((t % w) as f64 + 0.5) / w as f64 - PI;
                [theta.sin() * phi.sin(), theta.cos(), theta.sin() * phi.cos()]
            })
            .collect();
        let energy = image.texels.iter().enumerate().map(|(t, l)| l.map(|c| c as f64 * solid(t / w))).collect();
        let mut levels = vec![Level { w, h, energy, direction }];
        while let Some(l) = levels.last().filter(|l| l.w >= 2 && l.h >= 2) {
            let (w, h) = (l.w.div_ceil(2), l.h.div_ceil(2));
            let (mut energy, mut direction) = (vec![[0.0; 3]; w * h], vec![[0.0; 3]; w * h]);
            for i in 0..h {
                for j in 0..w {
                    let (mut sum, mut towards, mut middle) = ([0.0; 3], [0.0; 3], [0.0; 3]);
                    for r in 2 * i..(2 * i + 2).min(l.h) {
                        for c in 2 * j..(2 * j + 2).min(l.w) {
                            let (e, d) = (l.energy[r * l.w + c], l.direction[r * l.w + c]);
                            let luminance = e[0] + e[1] + e[2];
                            for k in 0..3 {
                                sum[k] += e[k];
                                towards[k] += luminance * d[k];
                                middle[k] += d[k];
                            }
                        }
                    }
                    energy[i * w + j] = sum;
                    direction[i * w + j] = normalized(if sum.iter().sum::<f64>() > 0.0 { towards } else { middle });
                }
            }
            levels.push(Level { w, h, energy, direction });
        }
        levels
    }

    /// ((n + 1)/2π) Σ max(d·ω, 0)ⁿ·light over `level`'s texels where the lobe is above 10⁻⁹.
    fn integrate(level: &Level, d: [f64; 3], n: f64) -> [f64; 3] {
        let cut = if n > 0.0 { 1e-9f64.powf(1.0 / n) } else { 0.0 };
        let (theta_d, phi_d) = (d[1].clamp(-1.0, 1.0).acos(), d[0].atan2(d[2]));
        // A texel's light may sit anywhere in it: the rows and columns searched reach one
        // texel further than the lobe.
        let texel = PI / level.h as f64;
        let reach = cut.acos() + 2.0 * texel;
        let row = |theta: f64| (theta / texel).floor().clamp(0.0, level.h as f64 - 1.0) as usize;
        let mut sum = [0.0; 3];
        let mut add = |t: usize| {
            let x = d[0] * level.direction[t][0] + d[1] * level.direction[t][1] + d[2] * level.direction[t][2];
            if x <= 0.0 || x < cut {
                return;
            }
            let lobe = match n {
                0.0 => 1.0,
                1.0 => x,
                _ => x.powf(n),
            };
            (0..3).for_each(|k| sum[k] += lobe * level.energy[t][k]);
        };
        for i in row(theta_d - reach)..=row(theta_d + reach) {
            let theta = PI * (i as f64 + 0.5) / level.h as f64;
            let (sin_lo, sin_hi) = ((theta - texel).max(0.0).sin(), (theta + texel).min(PI).sin());
            let sin_r = sin_lo.max(sin_hi).max(theta.sin());
            let b = theta_d.sin() * sin_r;
            let half = if b <= 0.0 || reach >= PI {
                level.w as f64
            } else {
                // Azimuth within which a row of polar angles θ ± one texel can reach the lobe.
                let q = ((reach.min(PI)).cos() - (theta_d - theta).abs().max(0.0).cos() + b) / b;
                if q <= -1.0 {
                    level.w as f64
                } else {
                    q.min(1.0).acos() / TAU * level.w as f64 + 2.0
                }
            };
            if 2.0 * half + 1.0 >= level.w as f64 {
                (0..level.w).for_each(|j| add(i * level.w + j));
            } else {
                let centre = (phi_d + PI) / TAU * level.w as f64 - 0.5;
                for c in (centre - half).floor() as i64..=(centre + half).ceil() as i64 {
                    add(i * level.w + c.rem_euclid(level.w as i64) as usize);
                }
            }
        }
        sum.map(|s| s * (n + 1.0) / TAU)
    }

    /// The lobe's integral, on finer levels until two agree.
    fn lobe(levels: &[Level], d: [f64; 3], n: f64) -> [f64; 3] {
        let width = 2.0 / (n + 1.0).sqrt();
        let start = (0..levels.len())
            .rev()
            .find(|&l| levels[l].h >= 32.min(levels[0].h) && PI / levels[l].h as f64 <= width / 8.0)
            .unwrap_or(0);
        let mut value = integrate(&levels[start], d, n);
        for level in levels[..start].iter().rev() {
            let finer = integrate(level, d, n);
            let scale = finer.iter().chain(&value).fold(1e-6, |m: f64, v| m.max(v.abs()));
            let agree = (0..3).all(|k| (finer[k] - value[k]).abs() <= 5e-4 * scale);
            value = finer;
            if agree {
                break;
            }
        }
        value
    }

    /// Add the environment's light to every pixel's diffuse and specular pass.
    pub fn add(recipe: &Recipe, setup: &Setup<f64>, image: &Texture, diffuse: &mut [f64], specular: &mut [f64]) {
        let environment = recipe.environment.as_ref().expect("the recipe has an environment");
        let m = &recipe.material;
        let levels = levels(image);
        let to_world = view_to_world(environment.rotation);
        // World (x, y, z) is (−y, z, x) in `equirect_uv`'s space: Blender's world mapping.
        let to_map = |v: V3<f64>| {
            let w = to_world.map(|row| row[0] * v.x + row[1] * v.y + row[2] * v.z);
            [-w[1], w[2], w[0]]
        };
        let size = setup.size;
        let span = 2.0 / (BLENDER_MATCAP_SCALE * size as f64);
        let samples = |n: f64, rim: bool| {
            let k = (8.0 * span / (2.0 / (n + 1.0).sqrt())).ceil().clamp(1.0, 8.0) as usize;
            if rim {
                k.max(4)
            } else {
                k
            }
        };
        let strength = environment.strength;
        let pixels: Vec<(V3<f64>, V3<f64>)> = (0..size * size)
            .into_par_iter()
            .map(|p| {
                let (r, c) = (p / size, p % size);
                let centre = matcap_normal(c as f64 + 0.5, r as f64 + 0.5, size as f64, setup.flip);
                let rim = (centre.x * centre.x + centre.y * centre.y).sqrt() > 0.97;
                let mean = |k: usize, f: &dyn Fn(V3<f64>) -> V3<f64>| {
                    let mut sum = V3::splat(0.0);
                    for a in 0..k {
                        for b in 0..k {
                            let (x, y) = ((a as f64 + 0.5) / k as f64, (b as f64 + 0.5) / k as f64);
                            sum = sum + f(matcap_normal(c as f64 + x, r as f64 + y, size as f64, setup.flip));
                        }
                    }
                    sum.scale(1.0 / (k * k) as f64)
                };
                let none = V3::splat(0.0);
                let d = if m.kd * strength == 0.0 {
                    none
                } else {
                    mean(samples(1.0, rim), &|n| {
                        let e = V3::of(lobe(&levels, to_map(n), 1.0));
                        let tint = match setup.texture {
                            Some(t) => {
                                let (u, v) = equirect_uv(setup.rotation.apply_transpose(n));
                                t.sample(u, v)
                            }
                            None => V3::splat(1.0),
                        };
                        tint.hadamard(e).hadamard(V3::of(m.diffuse)).scale(m.kd * strength)
                    })
                };
                let s = if m.ks * strength == 0.0 {
                    none
                } else {
                    mean(samples(m.shininess, rim), &|n| {
                        let l = V3::of(lobe(&levels, to_map(reflect_view(n)), m.shininess));
                        l.hadamard(V3::of(m.specular)).scale(m.ks * strength)
                    })
                };
                (d, s)
            })
            .collect();
        for (p, (d, s)) in pixels.into_iter().enumerate() {
            for (k, (d, s)) in [(d.x, s.x), (d.y, s.y), (d.z, s.z)].into_iter().enumerate() {
                diffuse[p * 3 + k] += d;
                specular[p * 3 + k] += s;
            }
        }
    }
}

/// Error statistics over the channels of the pixels whose centre is inside the disk.
#[derive(Clone, Copy, Debug)]
pub struct ErrorStats {
    pub rmse: f64,
    pub max: f64,
    pub p99: f64,
}

/// Error of a combined image in 8-bit sRGB code values (1 = one step of 255), both sides
/// encoded without quantisation so that the bake is measured, not the file's rounding.
pub fn srgb8_error(image: &[f32], reference: &[f64], size: usize) -> ErrorStats {
    let code = |v: f64| linear_to_srgb(v as f32) as f64 * 255.0;
    stats(image, reference, size, code)
}

/// Error of a pass in linear light.
pub fn linear_error(image: &[f32], reference: &[f64], size: usize) -> ErrorStats {
    stats(image, reference, size, |v| v)
}

fn stats(image: &[f32], reference: &[f64], size: usize, map: impl Fn(f64) -> f64) -> ErrorStats {
    let mut diffs = Vec::with_capacity(image.len());
    for r in 0..size {
        for c in 0..size {
            if !pixel_centre_in_disk(c, r, size) {
                continue;
            }
            for ch in 0..3 {
                let i = (r * size + c) * 3 + ch;
                diffs.push((map(image[i] as f64) - map(reference[i])).abs());
            }
        }
    }
    if diffs.is_empty() {
        return ErrorStats { rmse: 0.0, max: 0.0, p99: 0.0 };
    }
    let rmse = (diffs.iter().map(|d| d * d).sum::<f64>() / diffs.len() as f64).sqrt();
    diffs.sort_by(f64::total_cmp);
    let p99 = diffs[((diffs.len() - 1) as f64 * 0.99).round() as usize];
    ErrorStats { rmse, max: *diffs.last().unwrap(), p99 }
}

/// A UV sphere of radius `r` at `centre`, `rings` × 2·`rings` quads (4·`rings`² triangles),
/// smooth normals: the meshes of the GPU preview's tests and benchmark.
pub fn uv_sphere(rings: u32, r: f32, centre: [f32; 3]) -> crate::preview::Mesh {
    let (mut positions, mut normals, mut indices) = (Vec::new(), Vec::new(), Vec::new());
    let segments = rings * 2;
    for i in 0..=rings {
        let theta = std::f32::consts::PI * i as f32 / rings as f32;
        for j in 0..=segments {
            let phi = std::f32::consts::TAU * j as f32 / segments as f32;
            let n = [theta.sin() * phi.cos(), theta.sin() * phi.sin(), theta.cos()];
            normals.push(n);
            positions.push([centre[0] + r * n[0], centre[1] + r * n[1], centre[2] + r * n[2]]);
        }
    }
    for i in 0..rings {
        for j in 0..segments {
            let (a, b) = (i * (segments + 1) + j, (i + 1) * (segments + 1) + j);
            indices.push([a, b, a + 1]);
            indices.push([a + 1, b, b + 1]);
        }
    }
    crate::preview::Mesh::new("mesh", positions, Some(normals), indices).unwrap()
}

/// The fixed recipes every mode is reported on (docs/conventions.md#accuracy).
pub mod recipes {
    /// Write `texels` (`w`×`h` linear RGB) as an EXR file.
    pub fn write_exr(path: &std::path::Path, w: usize, h: usize, texels: &[[f32; 3]]) {
        let data: Vec<f32> = texels.iter().flatten().copied().collect();
        image::Rgb32FImage::from_raw(w as u32, h as u32, data).unwrap().save(path).unwrap();
    }

    /// A sky whose radiance rises from 0.05 at the nadir to 0.6 at the zenith, with a sun of
    /// angular radius `radius` (degrees) and radiance `sun` at world direction `towards`.
    pub fn sun_and_sky(w: usize, h: usize, towards: [f64; 3], radius: f64, sun: f32) -> Vec<[f32; 3]> {
        let len = towards.iter().map(|c| c * c).sum::<f64>().sqrt();
        let s = towards.map(|c| c / len);
        let cos_radius = radius.to_radians().cos();
        (0..w * h)
            .map(|i| {
                let (x, y) = ((i % w) as f64 + 0.5, (i / w) as f64 + 0.5);
                // Blender's world mapping: u = 0.5 − atan2(y, x)/2π, v = 1 at the top.
                let (u, v) = (x / w as f64, 1.0 - y / h as f64);
                let (phi, z) = ((0.5 - u) * std::f64::consts::TAU, ((v - 0.5) * std::f64::consts::PI).sin());
                let r = (1.0 - z * z).max(0.0).sqrt();
                let d = [r * phi.cos(), r * phi.sin(), z];
                let sky = (0.05 + 0.55 * (z + 1.0) / 2.0) as f32;
                if d[0] * s[0] + d[1] * s[1] + d[2] * s[2] >= cos_radius {
                    [sun, sun * 0.9, sun * 0.75]
                } else {
                    [sky * 0.7, sky * 0.85, sky]
                }
            })
            .collect()
    }

    use crate::recipe::{Falloff, Light, Material, Recipe};
    use crate::texture::Texture;

    pub fn plain() -> Recipe {
        Recipe::default()
    }

    /// The default recipe on a 16×8-square black-and-white checker (sRGB 0.1 / 0.9).
    pub fn checker_texture() -> Texture {
        let (w, h) = (1024, 512);
        let texels = (0..w * h)
            .map(|i| {
                let (x, y) = (i % w, i / w);
                let on = ((x / 64) + (y / 64)) % 2 == 0;
                let e: f32 = if on { 0.9 } else { 0.1 };
                [crate::colour::srgb_to_linear(e); 3]
            })
            .collect();
        Texture::new(w, h, texels).unwrap()
    }

    pub fn high_shininess() -> Recipe {
        Recipe { material: Material { shininess: 800.0, ks: 1.0, ..Material::default() }, ..Recipe::default() }
    }

    /// Three coloured lights at shininess 200.
    pub fn three_lights() -> Recipe {
        Recipe {
            material: Material { shininess: 200.0, ..Material::default() },
            lights: vec![
                Light::directional([-0.6, 0.6, 0.5], [1.0, 0.9, 0.8], 1.0),
                Light::directional([0.8, 0.1, 0.3], [0.3, 0.5, 1.0], 0.7),
                Light::point([0.2, -1.5, 1.5], [1.0, 0.4, 0.2], 0.8),
            ],
            ..Recipe::default()
        }
    }

    fn one_light(light: Light, shininess: f64) -> Recipe {
        Recipe {
            material: Material { shininess, ks: 1.0, ..Material::default() },
            lights: vec![light],
            ..Recipe::default()
        }
    }

    /// The reference set and the hard cases (rim, poles, seam, light behind, shininess 0 and
    /// 10⁴, HDR, point light on and near the surface, 16 lights), by name, at 512², the
    /// default mode: each recipe, and whether it is baked on `checker_texture`. Every mode
    /// and backend is held to its bound on all of them.
    pub const CASES: [&str; 15] = [
        "plain",
        "checker",
        "high shininess",
        "three lights",
        "three lights, checker",
        "HDR",
        "light behind",
        "shininess 0",
        "shininess 1e4",
        "point light on the surface",
        "point light close, inverse square",
        "point light near the rim",
        "poles",
        "seam",
        "16 lights",
    ];

    /// The case `name` of `CASES`.
    pub fn case(name: &str) -> (Recipe, bool) {
        match name {
            "plain" => (plain(), false),
            "checker" => (plain(), true),
            "high shininess" => (high_shininess(), false),
            "three lights" => (three_lights(), false),
            "three lights, checker" => (three_lights(), true),
            "HDR" => (hdr(), false),
            "light behind" => (one_light(Light::directional([0.0, 0.3, -1.0], [1.0; 3], 1.0), 30.0), false),
            "shininess 0" => (one_light(Light::directional([0.3, 0.5, 0.8], [1.0; 3], 1.0), 0.0), false),
            "shininess 1e4" => (one_light(Light::directional([0.3, 0.5, 0.8], [1.0; 3], 3.0), 1e4), false),
            "point light on the surface" => (one_light(Light::point([0.6, 0.0, 0.8], [1.0; 3], 1.0), 50.0), false),
            // A hot spot 400 times the light's intensity under it, at 0.05 of the radius.
            "point light close, inverse square" => (one_light(close_light([0.0, 0.0, 1.05], 0.001), 50.0), false),
            "point light near the rim" => (one_light(Light::point([0.9, 0.3, 0.6], [1.0; 3], 2.0), 80.0), false),
            "poles" => (Recipe { rotation: [-90.0, 0.0, 0.0], ..plain() }, true),
            "seam" => (Recipe { rotation: [0.0, 180.0, 0.0], ..plain() }, true),
            "16 lights" => (sixteen_lights(), false),
            _ => panic!("no case {name:?}"),
        }
    }

    /// An inverse-square point light at `position` whose light at unit distance is `intensity`.
    pub fn close_light(position: [f64; 3], intensity: f64) -> Light {
        Light { falloff: Some(Falloff::InverseSquare), ..Light::point(position, [1.0; 3], intensity) }
    }

    /// The most lights a recipe may have, all around the sphere, points and directions, some
    /// behind it.
    pub fn sixteen_lights() -> Recipe {
        let lights = (0..16)
            .map(|i| {
                let a = i as f64 * 2.399963; // the golden angle: spread without a pattern
                let (x, y, z) = (a.cos() * 0.8, a.sin() * 0.8, 1.0 - i as f64 / 8.0);
                let colour = [0.3 + (i % 3) as f64 * 0.3, 0.4 + (i % 2) as f64 * 0.4, 1.0 - (i % 4) as f64 * 0.2];
                if i % 2 == 0 {
                    Light::directional([x, y, z], colour, 0.3)
                } else {
                    Light::point([x * 2.0, y * 2.0, z + 0.5], colour, 0.4)
                }
            })
            .collect();
        Recipe { material: Material { shininess: 60.0, ..Material::default() }, lights, ..Recipe::default() }
    }

    /// Intensities far above 1, as HDR studio matcaps have.
    pub fn hdr() -> Recipe {
        Recipe {
            material: Material { shininess: 120.0, ..Material::default() },
            lights: vec![
                Light::directional([-0.4, 0.7, 0.6], [1.0, 1.0, 1.0], 20.0),
                Light::directional([0.9, -0.2, 0.2], [1.0, 0.6, 0.3], 4.0),
            ],
            ..Recipe::default()
        }
    }
}
