//! The lighting against its formulas, near the sphere and far from it.

use super::*;
use crate::recipe::{Light, Material};

fn recipe(lights: Vec<Light>, shininess: f64) -> Recipe {
    Recipe {
        material: Material {
            ka: 0.0,
            kd: 1.0,
            ks: 1.0,
            shininess,
            ambient: [1.0; 3],
            diffuse: [1.0; 3],
            specular: [1.0; 3],
        },
        lights,
        ..Recipe::default()
    }
}

fn finite(s: &Shade<f64>) -> bool {
    [s.diffuse, s.specular].iter().all(|v| v.x.is_finite() && v.y.is_finite() && v.z.is_finite())
}

#[test]
fn headlight_on_the_centre() {
    let l = Lighting::<f64>::new(&recipe(vec![Light::directional([0.0, 0.0, 5.0], [1.0; 3], 2.0)], 10.0));
    let s = l.shade(V3::new(0.0, 0.0, 1.0));
    assert!((s.diffuse.x - 2.0).abs() < 1e-12 && (s.specular.x - 2.0).abs() < 1e-12);
}

#[test]
fn light_straight_behind_gives_nothing() {
    let l = Lighting::<f64>::new(&recipe(vec![Light::directional([0.0, 0.0, -1.0], [1.0; 3], 1.0)], 0.0));
    for n in [V3::new(0.0, 0.0, 1.0), V3::new(1.0, 0.0, 0.0), V3::new(0.6, 0.0, 0.8)] {
        let s = l.shade(n);
        assert!(finite(&s));
        assert_eq!((s.diffuse.x, s.specular.x), (0.0, 0.0));
    }
}

#[test]
fn shininess_zero_and_huge() {
    let dir = Light::directional([0.0, 0.6, 0.8], [1.0; 3], 1.0);
    let lit = V3::new(0.0, 0.0, 1.0);
    let s0 = Lighting::<f64>::new(&recipe(vec![dir.clone()], 0.0)).shade(lit);
    assert_eq!(s0.specular.x, 1.0, "shininess 0: a flat highlight wherever N·L > 0");
    let unlit = V3::new(0.0, -0.8, -0.6);
    assert_eq!(Lighting::<f64>::new(&recipe(vec![dir.clone()], 0.0)).shade(unlit).specular.x, 0.0);
    let huge = Lighting::<f32>::new(&recipe(vec![dir], 1e4));
    // At the half vector itself the highlight survives even shininess 10⁴.
    let h = V3::new(0.0f32, 0.6, 1.8);
    let s = huge.shade(h.scale(1.0 / h.length()));
    assert!(s.specular.x.is_finite() && s.specular.x > 0.9, "{:?}", s.specular);
    assert_eq!(huge.shade(V3::new(0.0, 0.0, 1.0)).specular.x, 0.0);
}

#[test]
fn point_light_on_the_surface_is_finite() {
    let l = Lighting::<f32>::new(&recipe(vec![Light::point([0.0, 0.0, 1.0], [1.0; 3], 1.0)], 50.0));
    let s = l.shade(V3::new(0.0, 0.0, 1.0));
    assert!(s.diffuse.x.is_finite() && s.specular.x.is_finite());
    assert_eq!(s.diffuse.x, 1.0, "on the surface L = N");
}

fn inverse_square_light(position: [f64; 3], intensity: f64) -> Light {
    Light { falloff: Some(Falloff::InverseSquare), ..Light::point(position, [1.0; 3], intensity) }
}

/// 1/d² against values worked by hand (shininess 10, kd = ks = 1, white): at unit distance
/// it is the light's intensity, twice as far a quarter of it.
#[test]
fn inverse_square_falloff_matches_hand_values() {
    let cases = [
        // From the centre, d = 1: N·L = N·H = 1.
        ([0.0, 0.0, 2.0], [0.0, 0.0, 1.0], 1.0, 1.0),
        // d = 2: a quarter.
        ([0.0, 0.0, 3.0], [0.0, 0.0, 1.0], 0.25, 0.25),
        // d = (0, −1.4, 0.2), d² = 2, N·L = 1/√2: diffuse 1/(2√2); N·H = 0.99747…, ^10 / 2.
        ([0.0, -2.0, 1.0], [0.0, -0.6, 0.8], 0.353_553_390_593, 0.487_562_499_998),
        // d = (−0.6, 0, 1.2), d² = 1.8, N·L = 0.6/√1.8.
        ([0.0, 0.0, 2.0], [0.6, 0.0, 0.8], 0.248_451_997_500, 0.006_480_317_536),
        // Along N at unit distance: N·L = 1, N·H = 0.9^½, ^10 = 0.9⁵.
        ([1.2, 0.0, 1.6], [0.6, 0.0, 0.8], 1.0, 0.590_49),
    ];
    for (position, n, diffuse, specular) in cases {
        let l = Lighting::<f64>::new(&recipe(vec![inverse_square_light(position, 1.0)], 10.0));
        let s = l.shade(V3::of(n));
        assert!((s.diffuse.x - diffuse).abs() < 1e-11, "{position:?} at {n:?}: diffuse {}", s.diffuse.x);
        assert!((s.specular.x - specular).abs() < 1e-11, "{position:?} at {n:?}: specular {}", s.specular.x);
        // Without the falloff the same light is d² times brighter.
        let plain = Lighting::<f64>::new(&recipe(vec![Light::point(position, [1.0; 3], 1.0)], 10.0)).shade(V3::of(n));
        let d = V3::<f64>::of(position) - V3::of(n);
        assert!((plain.diffuse.x - diffuse * d.dot(d)).abs() < 1e-11);
    }
}

/// The f32 formulas against the f64 ones for lights close to the sphere and far from it.
#[test]
fn inverse_square_falloff_in_f32_matches_f64() {
    let lights = vec![
        inverse_square_light([0.0, 0.0, 1.05], 0.01),
        inverse_square_light([-1.5, 0.4, 0.3], 2.0),
        inverse_square_light([0.0, 0.0, 40.0], 1e3),
    ];
    let r = recipe(lights, 60.0);
    let (single, double) = (Lighting::<f32>::new(&r), Lighting::<f64>::new(&r));
    for i in 0..=40 {
        for j in 0..=40 {
            let (x, y) = (i as f64 / 20.0 - 1.0, j as f64 / 20.0 - 1.0);
            if x * x + y * y > 1.0 {
                continue;
            }
            let n = [x, y, (1.0 - x * x - y * y).max(0.0).sqrt()];
            let (a, b) = (single.shade(V3::of(n)), double.shade(V3::of(n)));
            for (f, d) in [(a.diffuse.x, b.diffuse.x), (a.specular.x, b.specular.x)] {
                assert!((f64::from(f) - d).abs() <= 1e-4 * (d + 1e-3), "at {n:?}: {f} vs {d}");
            }
        }
    }
}

#[test]
fn an_inverse_square_light_on_the_surface_is_finite() {
    let l = Lighting::<f32>::new(&recipe(vec![inverse_square_light([0.0, 0.0, 1.0], 1.0)], 50.0));
    let s = l.shade(V3::new(0.0, 0.0, 1.0));
    assert!((s.diffuse.x / 1e12 - 1.0).abs() < 1e-6, "as if a millionth of the radius away: {}", s.diffuse.x);
    assert!(s.specular.x.is_finite() && s.specular.x > 0.0);
    let next = l.shade(V3::new(0.0, 0.001, 0.999_999_5));
    assert!(next.diffuse.x.is_finite() && next.diffuse.x < 1e12);
}

/// A highlight's cutoff holds for the most light an inverse-square light sends (at the
/// point nearest it): no highlight that adds more than `NEGLIGIBLE` is skipped.
#[test]
fn the_highlight_cutoff_allows_for_the_falloff() {
    let near = Lighting::<f64>::new(&recipe(vec![inverse_square_light([0.0, 0.0, 1.01], 1.0)], 1e4));
    let plain = Lighting::<f64>::new(&recipe(vec![Light::point([0.0, 0.0, 1.01], [1.0; 3], 1.0)], 1e4));
    assert!(near.lights[0].n_dot_h_cutoff < plain.lights[0].n_dot_h_cutoff);
    let cutoff = near.lights[0].n_dot_h_cutoff;
    assert!(near.lights[0].specular.x * cutoff.powf(1e4) / 0.01f64.powi(2) <= 1.000_001 * NEGLIGIBLE);
}

#[test]
fn huge_and_tiny_directions_normalise() {
    for d in [[1e300, 1e300, 0.0], [1e-300, 0.0, 1e-300]] {
        let l = Lighting::<f64>::new(&recipe(vec![Light::directional(d, [1.0; 3], 1.0)], 1.0));
        assert!(finite(&l.shade(V3::new(0.6, 0.0, 0.8))));
    }
}
