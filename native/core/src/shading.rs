//! The lighting conventions (docs/conventions.md §4): Phong per normal, in linear light, with
//! the viewer at infinity (V = +z) and the sphere of radius 1 at the origin (P = N).

use crate::environment::EnvironmentLight;
use crate::lanes::{pow_unit, Lanes, Lanes3, LANES};
use crate::real::{Real, V3};
use crate::recipe::{LightKind, Recipe, DEFAULT_DIRECTION, DEFAULT_POSITION};

/// Below this length L + V (the light straight behind) or position − P (a point light on the
/// surface) are degenerate.
const DEGENERATE: f64 = 1e-6;

#[derive(Clone, Copy, Debug)]
pub(crate) enum Source<T> {
    /// Unit vector towards the light.
    Towards(V3<T>),
    Position(V3<T>),
}

impl<T: Real> PreparedLight<T> {
    /// L at surface point (and normal) `n`: the direction towards the light; a point light on
    /// the surface lights it head-on (L = N).
    #[inline(always)]
    fn towards(&self, n: V3<T>) -> V3<T> {
        match self.source {
            Source::Towards(l) => l,
            Source::Position(p) => {
                let d = p - n;
                let len = d.length();
                if len < T::of(DEGENERATE) {
                    n
                } else {
                    d.scale(T::ONE / len)
                }
            }
        }
    }
}

#[derive(Clone, Copy, Debug)]
pub(crate) struct PreparedLight<T> {
    pub source: Source<T>,
    /// kd · material.diffuse ⊙ colour · intensity.
    pub diffuse: V3<T>,
    /// ks · material.specular ⊙ colour · intensity.
    pub specular: V3<T>,
    /// Below this N·H the highlight adds less than `NEGLIGIBLE` to any channel: skip `powf`.
    pub n_dot_h_cutoff: T,
}

/// Linear light this far below any channel's value is dropped (far under half-float's and
/// 16-bit's resolution even for HDR values).
const NEGLIGIBLE: f64 = 1e-7;

/// A recipe's lighting with every per-light constant folded in.
#[derive(Clone, Debug)]
pub struct Lighting<T> {
    /// ka · material.ambient ⊙ ambient_light.
    pub(crate) ambient: V3<T>,
    pub(crate) shininess: T,
    pub(crate) lights: Vec<PreparedLight<T>>,
    /// The recipe's environment, once its image is loaded (`bake_rows` sets it).
    pub(crate) environment: Option<EnvironmentLight<T>>,
}

/// The two light terms at one normal: what the texture tints and what it does not.
#[derive(Clone, Copy, Debug)]
pub struct Shade<T> {
    /// ambient + diffuse (the diffuse pass is the texture ⊙ this).
    pub diffuse: V3<T>,
    /// The specular pass.
    pub specular: V3<T>,
}

/// Unit vector along `v` (non-zero, finite); scaled first so huge or tiny inputs stay finite.
fn normalize_f64(v: [f64; 3]) -> [f64; 3] {
    let m = v.iter().fold(0.0f64, |m, c| m.max(c.abs()));
    let s = v.map(|c| c / m);
    let len = (s[0] * s[0] + s[1] * s[1] + s[2] * s[2]).sqrt();
    s.map(|c| c / len)
}

fn hadamard3(a: [f64; 3], b: [f64; 3], k: f64) -> [f64; 3] {
    [a[0] * b[0] * k, a[1] * b[1] * k, a[2] * b[2] * k]
}

impl<T: Real> Lighting<T> {
    /// Fold a validated recipe's material and lights into per-light constants.
    pub fn new(recipe: &Recipe) -> Self {
        let m = &recipe.material;
        let lights = recipe
            .lights
            .iter()
            .map(|l| {
                let source = match l.kind {
                    LightKind::Directional => {
                        Source::Towards(V3::of(normalize_f64(l.direction.unwrap_or(DEFAULT_DIRECTION))))
                    }
                    LightKind::Point => Source::Position(V3::of(l.position.unwrap_or(DEFAULT_POSITION))),
                };
                let specular = hadamard3(m.specular, l.color, m.ks * l.intensity);
                let peak = specular.iter().cloned().fold(0.0f64, f64::max);
                // peak · c^s < NEGLIGIBLE ⇔ c < (NEGLIGIBLE / peak)^(1/s).
                let cutoff = if m.shininess > 0.0 && peak > NEGLIGIBLE {
                    (NEGLIGIBLE / peak).powf(1.0 / m.shininess)
                } else if m.shininess > 0.0 {
                    1.0
                } else {
                    0.0
                };
                PreparedLight {
                    source,
                    diffuse: V3::of(hadamard3(m.diffuse, l.color, m.kd * l.intensity)),
                    specular: V3::of(specular),
                    n_dot_h_cutoff: T::of(cutoff),
                }
            })
            .collect();
        Lighting {
            ambient: V3::of(hadamard3(m.ambient, recipe.ambient_light, m.ka)),
            shininess: T::of(m.shininess),
            lights,
            environment: None,
        }
    }

    /// Where directional lights' highlights peak (N = H, the unit half vector, in view space)
    /// and how wide their cores are (radians, where the lobe falls below about a quarter):
    /// for the adaptive bake's criterion. Point lights' peaks move with the surface point.
    pub fn highlight_cores(&self) -> Vec<(V3<T>, T)> {
        if self.shininess <= T::ZERO {
            return Vec::new();
        }
        let width = T::of(2.0) / self.shininess.sqrt();
        self.lights
            .iter()
            .filter_map(|light| match light.source {
                Source::Towards(l) if light.specular.dot(V3::splat(T::ONE)) > T::ZERO => {
                    let h = V3::new(l.x, l.y, l.z + T::ONE);
                    let len = h.length();
                    (len >= T::of(DEGENERATE)).then(|| (h.scale(T::ONE / len), width))
                }
                _ => None,
            })
            .collect()
    }

    /// Phong at view-space unit normal `n` (which is also the surface point).
    #[inline(always)]
    pub fn shade(&self, n: V3<T>) -> Shade<T> {
        let mut diffuse = self.ambient;
        let mut specular = V3::splat(T::ZERO);
        let eps = T::of(DEGENERATE);
        for light in &self.lights {
            let l = light.towards(n);
            let n_dot_l = n.dot(l);
            if n_dot_l <= T::ZERO {
                continue;
            }
            diffuse = diffuse + light.diffuse.scale(n_dot_l);
            let h = V3::new(l.x, l.y, l.z + T::ONE);
            let h_len = h.length();
            if h_len < eps {
                continue;
            }
            let n_dot_h = (n.dot(h) / h_len).max(T::ZERO);
            if n_dot_h < light.n_dot_h_cutoff {
                continue;
            }
            specular = specular + light.specular.scale(n_dot_h.powf(self.shininess));
        }
        if let Some(environment) = &self.environment {
            let (d, s) = environment.shade(n);
            (diffuse, specular) = (diffuse + d, specular + s);
        }
        Shade { diffuse, specular }
    }
}

impl Lighting<f32> {
    /// `shade` for a chunk of normals, its twin on the fast path: branch-free (a light's terms
    /// are masked, not skipped) and with `pow_unit` for `powf`. Returns (diffuse, specular).
    #[inline(always)]
    pub(crate) fn shade_lanes(&self, n: &Lanes3) -> (Lanes3, Lanes3) {
        let mut diffuse = [[self.ambient.x; LANES], [self.ambient.y; LANES], [self.ambient.z; LANES]];
        let mut specular = [[0.0; LANES]; 3];
        for light in &self.lights {
            // One loop per kind, so that a directional light's L and H stay loop constants.
            match light.source {
                Source::Towards(l) => light.add_lanes(n, |_| l, self.shininess, &mut diffuse, &mut specular),
                Source::Position(_) => {
                    light.add_lanes(n, |n| light.towards(n), self.shininess, &mut diffuse, &mut specular)
                }
            }
        }
        if let Some(environment) = &self.environment {
            environment.add_lanes(n, &mut diffuse, &mut specular);
        }
        (diffuse, specular)
    }
}

impl Lighting<f32> {
    /// Per lane: whether some light's terminator (N·L = 0, where its diffuse bends and its
    /// highlight is cut off) may cross the pixel whose sub-sample normals are that lane of
    /// `normals`: N·L's range over them, widened by `pad` times itself (to the pixel's whole
    /// extent), holds 0.
    #[inline(always)]
    pub(crate) fn terminators_near(&self, normals: &[[&Lanes; 3]], pad: f32) -> [bool; LANES] {
        let mut near = [false; LANES];
        for light in &self.lights {
            let (lo, hi) = match light.source {
                Source::Towards(l) => n_dot_l_range(normals, |_| l),
                Source::Position(_) => n_dot_l_range(normals, |n| light.towards(n)),
            };
            for i in 0..LANES {
                let widen = (hi[i] - lo[i]) * pad;
                near[i] |= (lo[i] - widen <= 0.0) & (hi[i] + widen >= 0.0);
            }
        }
        near
    }
}

/// Per lane, the least and greatest N·L over `normals`, L being `towards(N)`.
#[inline(always)]
fn n_dot_l_range(normals: &[[&Lanes; 3]], towards: impl Fn(V3<f32>) -> V3<f32>) -> (Lanes, Lanes) {
    let (mut lo, mut hi) = ([f32::MAX; LANES], [f32::MIN; LANES]);
    for n in normals {
        for i in 0..LANES {
            let normal = V3::new(n[0][i], n[1][i], n[2][i]);
            let d = normal.dot(towards(normal));
            (lo[i], hi[i]) = (lo[i].min(d), hi[i].max(d));
        }
    }
    (lo, hi)
}

impl PreparedLight<f32> {
    /// Add this light's diffuse and specular terms at normals `n`, whose L is `towards(N)`.
    #[inline(always)]
    fn add_lanes(
        &self,
        n: &Lanes3,
        towards: impl Fn(V3<f32>) -> V3<f32>,
        shininess: f32,
        diffuse: &mut Lanes3,
        specular: &mut Lanes3,
    ) {
        let eps = DEGENERATE as f32;
        let (mut n_dot_h, mut highlight) = ([0.0; LANES], [false; LANES]);
        for i in 0..LANES {
            let normal = V3::new(n[0][i], n[1][i], n[2][i]);
            let l = towards(normal);
            let n_dot_l = normal.dot(l);
            let lit = n_dot_l > 0.0;
            let h = V3::new(l.x, l.y, l.z + 1.0);
            let h_len = h.length();
            n_dot_h[i] = (normal.dot(h) / h_len.max(eps)).max(0.0);
            highlight[i] = lit & (h_len >= eps) & (n_dot_h[i] >= self.n_dot_h_cutoff);
            let d = if lit { n_dot_l } else { 0.0 };
            for (c, light_d) in [self.diffuse.x, self.diffuse.y, self.diffuse.z].into_iter().enumerate() {
                diffuse[c][i] += light_d * d;
            }
        }
        // A highlight covers a small part of the disk (N·H above the cutoff): most chunks
        // have no lane in it, and their `pow_unit`, most of a light's cost, would add only
        // zeros (a specular sum is never −0, so adding +0 changes no bit).
        if !highlight.iter().fold(false, |any, &h| any | h) {
            return;
        }
        for i in 0..LANES {
            let p = if highlight[i] { pow_unit(n_dot_h[i], shininess) } else { 0.0 };
            for (c, light_s) in [self.specular.x, self.specular.y, self.specular.z].into_iter().enumerate() {
                specular[c][i] += light_s * p;
            }
        }
    }
}

#[cfg(test)]
mod tests {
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

    #[test]
    fn huge_and_tiny_directions_normalise() {
        for d in [[1e300, 1e300, 0.0], [1e-300, 0.0, 1e-300]] {
            let l = Lighting::<f64>::new(&recipe(vec![Light::directional(d, [1.0; 3], 1.0)], 1.0));
            assert!(finite(&l.shade(V3::new(0.6, 0.0, 0.8))));
        }
    }
}
