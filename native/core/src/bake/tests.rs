//! The bake: light where it is aimed, finite at the extremes, the texture where it belongs,
//! bands and threads giving the same rows.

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
