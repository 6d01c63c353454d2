//! The lighting conventions (docs/conventions.md#lighting): Phong per normal, in linear light, with
//! the viewer at infinity (V = +z) and the sphere of radius 1 at the origin (P = N).

#[cfg(test)]
mod tests;

use crate::environment::EnvironmentLight;
use crate::lanes::{pow_unit, Lanes, Lanes3, LANES};
use crate::real::{Real, V3};
use crate::recipe::{Falloff, LightKind, Recipe, DEFAULT_DIRECTION, DEFAULT_POSITION};

/// Below this length L + V (the light straight behind) or position − P (a point light on the
/// surface) are degenerate.
const DEGENERATE: f64 = 1e-6;
/// The least squared distance an inverse-square falloff divides by: a light on the surface
/// gives the point under it 10¹² times its intensity, as one `DEGENERATE` away would, never
/// an infinity (nor, times the largest colours and coefficients, more than f32 holds).
const NEAREST_SQUARED: f64 = DEGENERATE * DEGENERATE;

#[derive(Clone, Copy, Debug)]
pub(crate) enum Source<T> {
    /// Unit vector towards the light.
    Towards(V3<T>),
    Position(V3<T>, Falloff),
}

/// L from surface point (and normal) `n` towards a point light at `p`, and the squared
/// distance between them; a point light on the surface lights it head-on (L = N).
#[inline(always)]
fn towards_point<T: Real>(p: V3<T>, n: V3<T>) -> (V3<T>, T) {
    let d = p - n;
    let squared = d.dot(d);
    let len = squared.sqrt();
    let l = if len < T::of(DEGENERATE) { n } else { d.scale(T::ONE / len) };
    (l, squared)
}

/// The share of an inverse-square light's intensity that arrives `squared` (its distance
/// squared) away: 1/d², d at least `DEGENERATE`.
#[inline(always)]
fn inverse_square<T: Real>(squared: T) -> T {
    T::ONE / squared.max(T::of(NEAREST_SQUARED))
}

impl<T: Real> PreparedLight<T> {
    /// L at surface point (and normal) `n`: the direction towards the light.
    #[inline(always)]
    fn towards(&self, n: V3<T>) -> V3<T> {
        match self.source {
            Source::Towards(l) => l,
            Source::Position(p, _) => towards_point(p, n).0,
        }
    }

    /// L at surface point `n`, and the share of the light's intensity that arrives there (1
    /// but for an inverse-square point light).
    #[inline(always)]
    fn arriving(&self, n: V3<T>) -> (V3<T>, T) {
        match self.source {
            Source::Towards(l) => (l, T::ONE),
            Source::Position(p, Falloff::None) => (towards_point(p, n).0, T::ONE),
            Source::Position(p, Falloff::InverseSquare) => {
                let (l, squared) = towards_point(p, n);
                (l, inverse_square(squared))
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
    /// Below this N·H the highlight adds less than `NEGLIGIBLE` to any channel, wherever on the
    /// sphere: skip `powf`.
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
                let falloff = l.falloff.unwrap_or_default();
                let (source, most_arriving) = match l.kind {
                    LightKind::Directional => {
                        (Source::Towards(V3::of(normalize_f64(l.direction.unwrap_or(DEFAULT_DIRECTION)))), 1.0)
                    }
                    LightKind::Point => {
                        let p = l.position.unwrap_or(DEFAULT_POSITION);
                        // The surface comes within ||p| − 1| of the light.
                        let nearest = ((p[0] * p[0] + p[1] * p[1] + p[2] * p[2]).sqrt() - 1.0).abs();
                        let most = match falloff {
                            Falloff::None => 1.0,
                            Falloff::InverseSquare => inverse_square(nearest * nearest),
                        };
                        (Source::Position(V3::of(p), falloff), most)
                    }
                };
                let specular = hadamard3(m.specular, l.color, m.ks * l.intensity);
                let peak = specular.iter().cloned().fold(0.0f64, f64::max) * most_arriving;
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
    /// for the adaptive bake's criterion. Point lights' peaks move with the surface point; they
    /// and an inverse-square light's hot spot (about as wide as the light is far from the
    /// surface) are left to the curvature part, measured down to 0.02 of the radius
    /// (`adaptive_converges_at_a_close_light_s_hot_spot`).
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
            let (l, arriving) = light.arriving(n);
            let n_dot_l = n.dot(l);
            if n_dot_l <= T::ZERO {
                continue;
            }
            diffuse = diffuse + light.diffuse.scale(n_dot_l * arriving);
            let h = V3::new(l.x, l.y, l.z + T::ONE);
            let h_len = h.length();
            if h_len < eps {
                continue;
            }
            let n_dot_h = (n.dot(h) / h_len).max(T::ZERO);
            if n_dot_h < light.n_dot_h_cutoff {
                continue;
            }
            specular = specular + light.specular.scale(n_dot_h.powf(self.shininess) * arriving);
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
        let shininess = self.shininess;
        for light in &self.lights {
            // One loop per kind, so that a directional light's L and H stay loop constants, and
            // a light without a falloff multiplies by a constant 1 (which changes no bit).
            match light.source {
                Source::Towards(l) => light.add_lanes(n, |_| (l, 1.0), shininess, &mut diffuse, &mut specular),
                Source::Position(p, Falloff::None) => {
                    light.add_lanes(n, |n| (towards_point(p, n).0, 1.0), shininess, &mut diffuse, &mut specular)
                }
                Source::Position(_, Falloff::InverseSquare) => {
                    light.add_lanes(n, |n| light.arriving(n), shininess, &mut diffuse, &mut specular)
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
                Source::Position(..) => n_dot_l_range(normals, |n| light.towards(n)),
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
    /// Add this light's diffuse and specular terms at normals `n`, whose L and share of the
    /// light arriving are `arriving(N)`.
    #[inline(always)]
    fn add_lanes(
        &self,
        n: &Lanes3,
        arriving: impl Fn(V3<f32>) -> (V3<f32>, f32),
        shininess: f32,
        diffuse: &mut Lanes3,
        specular: &mut Lanes3,
    ) {
        let eps = DEGENERATE as f32;
        let (mut n_dot_h, mut highlight, mut share) = ([0.0; LANES], [false; LANES], [0.0; LANES]);
        for i in 0..LANES {
            let normal = V3::new(n[0][i], n[1][i], n[2][i]);
            let (l, arrives) = arriving(normal);
            share[i] = arrives;
            let n_dot_l = normal.dot(l);
            let lit = n_dot_l > 0.0;
            let h = V3::new(l.x, l.y, l.z + 1.0);
            let h_len = h.length();
            n_dot_h[i] = (normal.dot(h) / h_len.max(eps)).max(0.0);
            highlight[i] = lit & (h_len >= eps) & (n_dot_h[i] >= self.n_dot_h_cutoff);
            let d = if lit { n_dot_l * share[i] } else { 0.0 };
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
            let p = if highlight[i] { pow_unit(n_dot_h[i], shininess) * share[i] } else { 0.0 };
            for (c, light_s) in [self.specular.x, self.specular.y, self.specular.z].into_iter().enumerate() {
                specular[c][i] += light_s * p;
            }
        }
    }
}
