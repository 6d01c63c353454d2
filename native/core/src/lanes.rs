//! Lanes: the fast path's unit of work, a fixed-width array of f32 sub-samples. Every loop over
//! one is branch-free (selects, not jumps), so the compiler turns it into vector instructions
//! of the width of the target that the bake's run-time dispatch picked: one AVX-512 register,
//! two AVX2, four NEON or SSE2 ones (`bake::lanes`).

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

/// 2^y for y ≤ 0 (or a rounding above), to within 2e-7 relative; 0 below 2⁻¹²⁶ (no subnormals): 2^trunc(y) from the
/// bits times e^(f ln 2) for the fraction f in (−1, 0] by its Taylor series to f⁹.
#[inline(always)]
fn exp2_nonpositive(y: f32) -> f32 {
    let tiny = y < -126.0;
    let y = if tiny { 0.0 } else { y };
    let whole = y as i32;
    let g = (y - whole as f32) * std::f32::consts::LN_2;
    // e^g = 1 + g(1 + g/2(1 + g/3(… (1 + g/9)))).
    let series = INVERSES.iter().rev().fold(1.0, |s, inv| 1.0 + g * s * inv);
    let scale = f32::from_bits(((whole + 127) as u32) << 23);
    if tiny {
        0.0
    } else {
        series * scale
    }
}

/// 1/k for k = 1..9.
const INVERSES: [f32; 9] =
    [1.0, 1.0 / 2.0, 1.0 / 3.0, 1.0 / 4.0, 1.0 / 5.0, 1.0 / 6.0, 1.0 / 7.0, 1.0 / 8.0, 1.0 / 9.0];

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
}
