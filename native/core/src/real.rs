//! The scalar type the bake is generic over: `f32` for the product, `f64` for the reference
//! (docs/conventions.md#accuracy). Both run the same formulas, so the reference measures precision and
//! sampling error, not a second reading of the conventions.

use std::ops::{Add, Div, Mul, Neg, Sub};

pub trait Real:
    Copy
    + PartialOrd
    + Send
    + Sync
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
{
    const ZERO: Self;
    const ONE: Self;
    const PI: Self;
    fn of(x: f64) -> Self;
    fn to_f32(self) -> f32;
    fn to_f64(self) -> f64;
    fn sqrt(self) -> Self;
    fn atan2(self, x: Self) -> Self;
    fn acos(self) -> Self;
    fn powf(self, e: Self) -> Self;
    fn floor(self) -> Self;
    fn abs(self) -> Self;
    fn max(self, o: Self) -> Self;
    fn min(self, o: Self) -> Self;
}

macro_rules! impl_real {
    ($t:ty, atan2: $atan2:expr, acos: $acos:expr) => {
        impl Real for $t {
            const ZERO: Self = 0.0;
            const ONE: Self = 1.0;
            const PI: Self = core::f64::consts::PI as $t;
            #[inline(always)]
            fn of(x: f64) -> Self {
                x as $t
            }
            #[inline(always)]
            fn to_f32(self) -> f32 {
                self as f32
            }
            #[inline(always)]
            fn to_f64(self) -> f64 {
                self as f64
            }
            #[inline(always)]
            fn sqrt(self) -> Self {
                <$t>::sqrt(self)
            }
            #[inline(always)]
            fn atan2(self, x: Self) -> Self {
                $atan2(self, x)
            }
            #[inline(always)]
            fn acos(self) -> Self {
                $acos(self)
            }
            #[inline(always)]
            fn powf(self, e: Self) -> Self {
                <$t>::powf(self, e)
            }
            /// Exact floor without libm's call (x86-64 has no floor instruction before SSE4.1):
            /// truncation, less one for negative non-integers. From 2^(mantissa bits) up every
            /// value is an integer already.
            #[inline(always)]
            fn floor(self) -> Self {
                const INTEGERS_FROM: $t = (1u64 << (<$t>::MANTISSA_DIGITS - 1)) as $t;
                // Also NaN and the infinities.
                if self.is_nan() || self.abs() >= INTEGERS_FROM {
                    return self;
                }
                let t = self as i64 as $t;
                if t > self {
                    t - 1.0
                } else {
                    t
                }
            }
            #[inline(always)]
            fn abs(self) -> Self {
                <$t>::abs(self)
            }
            #[inline(always)]
            fn max(self, o: Self) -> Self {
                <$t>::max(self, o)
            }
            #[inline(always)]
            fn min(self, o: Self) -> Self {
                <$t>::min(self, o)
            }
        }
    };
}
// The product's f32 path uses polynomial atan2 and acos (errors near 2e-8 rad, below f32's own
// rounding) instead of libm's, which dominated textured bakes; the f64 reference keeps libm.
impl_real!(f32, atan2: atan2_approx::<f32>, acos: acos_approx::<f32>);
impl_real!(f64, atan2: f64::atan2, acos: f64::acos);

/// acos to within 2e-8 rad (Abramowitz & Stegun 4.4.46); |x| > 1 is clamped. Branch-free, so
/// that loops over arrays of normals vectorise.
#[inline(always)]
pub fn acos_approx<T: Real>(x: T) -> T {
    const A: [f64; 8] = [
        1.5707963050,
        -0.2145988016,
        0.0889789874,
        -0.0501743046,
        0.0308918810,
        -0.0170881256,
        0.0066700901,
        -0.0012624911,
    ];
    let ax = x.abs();
    let ax = if ax > T::ONE { T::ONE } else { ax };
    let poly = A.iter().rev().fold(T::ZERO, |acc, a| acc * ax + T::of(*a));
    let r = (T::ONE - ax).sqrt() * poly;
    if x < T::ZERO {
        T::PI - r
    } else {
        r
    }
}

/// atan2 to within 2e-8 rad (Abramowitz & Stegun 4.4.49 on [0, 1] with octant reduction);
/// atan2(0, 0) = 0. Branch-free, as `acos_approx`.
#[inline(always)]
pub fn atan2_approx<T: Real>(y: T, x: T) -> T {
    const A: [f64; 8] = [
        -0.3333314528,
        0.1999355085,
        -0.1420889944,
        0.1065626393,
        -0.0752896400,
        0.0429096138,
        -0.0161657367,
        0.0028662257,
    ];
    let (ax, ay) = (x.abs(), y.abs());
    let steep = ay > ax;
    let big = if steep { ay } else { ax };
    let small = if steep { ax } else { ay };
    let t = small / if big == T::ZERO { T::ONE } else { big };
    let t2 = t * t;
    let poly = A.iter().rev().fold(T::ZERO, |acc, a| acc * t2 + T::of(*a));
    let r = t + t * t2 * poly;
    let r = if steep { T::of(std::f64::consts::FRAC_PI_2) - r } else { r };
    let r = if x < T::ZERO { T::PI - r } else { r };
    if y < T::ZERO {
        -r
    } else {
        r
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn approximations_are_within_their_bounds() {
        for i in 0..=20_000 {
            let x = -1.0 + i as f64 / 10_000.0;
            assert!((acos_approx(x) - x.acos()).abs() < 3e-8, "acos {x}");
        }
        for i in 0..360 * 8 {
            let a = (i as f64 / 8.0).to_radians() - std::f64::consts::PI;
            for r in [1e-30, 1e-3, 1.0, 1e6] {
                let (y, x) = (r * a.sin(), r * a.cos());
                let d = (atan2_approx(y, x) - y.atan2(x)).abs();
                // ±π are the same angle.
                assert!(d < 3e-8 || (d - 2.0 * std::f64::consts::PI).abs() < 3e-8, "atan2({y}, {x})");
            }
        }
        assert_eq!(atan2_approx(0.0f32, 0.0), 0.0);
        assert!((atan2_approx(0.0f32, -1.0) - std::f32::consts::PI).abs() < 1e-6);
    }

    #[test]
    fn floor_is_exact() {
        let mut values = vec![0.0f32, -0.5, 0.5, -1.0, 1.0, -1e-9, 16383.5, -2.5, 1e30, -1e30, 8388607.5, -8388607.5];
        values.extend((0..10_000).map(|i| (i as f32 - 5000.0) * 0.37));
        for x in values {
            assert_eq!(Real::floor(x), x.floor(), "f32 {x}");
            assert_eq!(Real::floor(x as f64), (x as f64).floor(), "f64 {x}");
        }
        assert!(Real::floor(f32::NAN).is_nan());
        assert_eq!(Real::floor(f64::INFINITY), f64::INFINITY);
        assert_eq!(Real::floor(-4503599627370495.5f64), -4503599627370496.0);
    }
}

/// A 3-vector of `T`: a direction, a point or a linear RGB colour.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct V3<T> {
    pub x: T,
    pub y: T,
    pub z: T,
}

/// A texel or colour's three channels.
impl<T: Real> From<[T; 3]> for V3<T> {
    #[inline(always)]
    fn from([x, y, z]: [T; 3]) -> Self {
        V3::new(x, y, z)
    }
}

impl<T: Real> V3<T> {
    #[inline(always)]
    pub fn new(x: T, y: T, z: T) -> Self {
        V3 { x, y, z }
    }
    #[inline(always)]
    pub fn splat(v: T) -> Self {
        V3::new(v, v, v)
    }
    pub fn of(a: [f64; 3]) -> Self {
        V3::new(T::of(a[0]), T::of(a[1]), T::of(a[2]))
    }
    #[inline(always)]
    pub fn dot(self, o: Self) -> T {
        self.x * o.x + self.y * o.y + self.z * o.z
    }
    #[inline(always)]
    pub fn length(self) -> T {
        self.dot(self).sqrt()
    }
    /// Component-wise product (⊙ in the conventions).
    #[inline(always)]
    pub fn hadamard(self, o: Self) -> Self {
        V3::new(self.x * o.x, self.y * o.y, self.z * o.z)
    }
    #[inline(always)]
    pub fn scale(self, s: T) -> Self {
        V3::new(self.x * s, self.y * s, self.z * s)
    }
    /// Component-wise minimum and maximum of finite values (`lesser`, `greater`).
    #[inline(always)]
    pub fn min(self, o: Self) -> Self {
        V3::new(lesser(self.x, o.x), lesser(self.y, o.y), lesser(self.z, o.z))
    }
    #[inline(always)]
    pub fn max(self, o: Self) -> Self {
        V3::new(greater(self.x, o.x), greater(self.y, o.y), greater(self.z, o.z))
    }
}

/// The lesser of two finite values, by plain comparison: `f32::min`'s care for NaN, which no
/// value here is, took a third of the texture criterion's time, and `f64::min`'s is on every
/// triangle of a preview.
#[inline(always)]
pub fn lesser<T: PartialOrd>(a: T, b: T) -> T {
    if b < a {
        b
    } else {
        a
    }
}

/// The greater of two finite values, by plain comparison (`lesser`).
#[inline(always)]
pub fn greater<T: PartialOrd>(a: T, b: T) -> T {
    if b > a {
        b
    } else {
        a
    }
}

impl<T: Real> Add for V3<T> {
    type Output = Self;
    #[inline(always)]
    fn add(self, o: Self) -> Self {
        V3::new(self.x + o.x, self.y + o.y, self.z + o.z)
    }
}

impl<T: Real> Sub for V3<T> {
    type Output = Self;
    #[inline(always)]
    fn sub(self, o: Self) -> Self {
        V3::new(self.x - o.x, self.y - o.y, self.z - o.z)
    }
}
