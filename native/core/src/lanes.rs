//! Lanes: the fast path's unit of work, a fixed-width array of f32 sub-samples. Every loop over
//! one is branch-free (selects, not jumps), so the compiler turns it into vector instructions
//! of the width of the target that the bake's run-time dispatch picked: one AVX-512 register,
//! two AVX2, four NEON or SSE2 ones (`bake::vectorised`).

/// Sub-samples a chunk holds: a multiple of every target's vector width.
pub const LANES: usize = 16;

/// One value per sub-sample of a chunk.
pub type Lanes = [f32; LANES];

/// An RGB colour or a vector per sub-sample of a chunk.
pub type Lanes3 = [Lanes; 3];

/// log₂ x for normal positive finite x, to within 2e-9 of the true value near 1 (relative) and
/// 1e-7 elsewhere: the exponent from the bits, the mantissa reduced to [√½, √2) and
/// 2/ln 2 · atanh t with t = (m − 1)/(m + 1), |t| ≤ 0.172, by its series to t⁹.
#[inline(always)]
fn log2(x: f32) -> f32 {
    let bits = x.to_bits();
    let exponent = ((bits >> 23) & 0xff) as i32 - 127;
    let m = f32::from_bits((bits & 0x007f_ffff) | 0x3f80_0000);
    let big = m > std::f32::consts::SQRT_2;
    let (m, exponent) = if big { (m * 0.5, exponent + 1) } else { (m, exponent) };
    let t = (m - 1.0) / (m + 1.0);
    let t2 = t * t;
    let series = 1.0 + t2 * (1.0 / 3.0 + t2 * (1.0 / 5.0 + t2 * (1.0 / 7.0 + t2 * (1.0 / 9.0))));
    exponent as f32 + t * series * (2.0 / std::f32::consts::LN_2)
}

/// The nearest integer to x (ties to even) for |x| < 2²², as a float and as an integer: adding
/// 1.5·2²³ leaves it in the mantissa's low bits. Unlike a saturating `as i32`, which the
/// compiler does one lane at a time, this is vector code.
#[inline(always)]
fn round_i32(x: f32) -> (f32, i32) {
    const MAGIC: f32 = 12_582_912.0;
    let t = x + MAGIC;
    (t - MAGIC, t.to_bits() as i32 - MAGIC.to_bits() as i32)
}

/// ⌊x⌋ for |x| < 2²², as vector code (`round_i32`).
#[inline(always)]
pub fn floor_i32(x: f32) -> i32 {
    let (nearest, i) = round_i32(x);
    if nearest > x {
        i - 1
    } else {
        i
    }
}

/// 2^y for y ≤ 0 (or a rounding above), to within 2e-7 relative; 0 below 2⁻¹²⁶ (no
/// subnormals): 2^round(y) from the bits times e^(f ln 2) for the rest f in [−½, ½] by its
/// Taylor series to f⁷.
#[inline(always)]
fn exp2_nonpositive(y: f32) -> f32 {
    let tiny = y < -126.0;
    let y = if tiny { 0.0 } else { y };
    let (nearest, whole) = round_i32(y);
    // 2^f = Σ (f ln 2)^k / k!, to f⁷ (the next term is under 5e-9 for |f| ≤ ½).
    let f = y - nearest;
    let series = EXP2_TAYLOR.iter().rev().fold(0.0, |s, c| s * f + c);
    let scale = f32::from_bits(((whole + 127) as u32) << 23);
    if tiny {
        0.0
    } else {
        series * scale
    }
}

/// (ln 2)^k / k! for k = 0..7.
const EXP2_TAYLOR: [f32; 8] = [
    1.0,
    std::f32::consts::LN_2,
    0.240_226_5,
    0.055_504_11,
    0.009_618_129,
    0.001_333_355_8,
    0.000_154_035_3,
    0.000_015_252_73,
];

/// x^e for x in [0, 1] and e ≥ 0 (a Phong lobe), to within 4e-6 relative wherever the result
/// is above 1e-7; 0^0 = 1 as `powf` has it. Branch-free.
#[inline(always)]
pub fn pow_unit(x: f32, e: f32) -> f32 {
    let p = exp2_nonpositive(e * log2(x.max(f32::MIN_POSITIVE)));
    if x > 0.0 || e == 0.0 {
        p
    } else {
        0.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pow_unit_is_within_its_bound() {
        let exponents = [0.0f32, 1e-3, 0.5, 1.0, 7.3, 40.0, 200.0, 1e3, 1e4, 1e5, 1e6];
        for &e in &exponents {
            for i in 0..=20_000 {
                let x = (i as f32 / 20_000.0).powi(3);
                let want = (x as f64).powf(e as f64);
                let got = pow_unit(x, e) as f64;
                assert!(got.is_finite() && got >= 0.0, "{x}^{e} = {got}");
                if want > 1e-7 {
                    assert!((got - want).abs() <= 4e-6 * want, "{x}^{e}: {got} vs {want}");
                } else {
                    assert!(got <= 2e-7, "{x}^{e}: {got} vs {want}");
                }
            }
            assert_eq!(pow_unit(1.0, e), 1.0);
        }
        assert_eq!(pow_unit(0.0, 0.0), 1.0);
        assert_eq!(pow_unit(0.0, 1e-3), 0.0);
    }

    #[test]
    fn floor_i32_is_floor() {
        for x in [0.0f32, -0.0, 0.5, -0.5, 1.0, -1.0, 2.5, -2.5, 1e-9, -1e-9, 4_194_303.5, -4_194_303.5, 16383.999] {
            assert_eq!(floor_i32(x), x.floor() as i32, "{x}");
        }
        for i in 0..100_000 {
            let x = (i as f32 - 50_000.0) * 0.0137;
            assert_eq!(floor_i32(x), x.floor() as i32, "{x}");
        }
    }
}
