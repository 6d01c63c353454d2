//! The colour conventions (docs/conventions.md §5): the exact sRGB curve, nothing else.

/// sRGB-encoded value in [0, 1] → linear light.
#[inline]
pub fn srgb_to_linear(e: f32) -> f32 {
    if e <= 0.04045 {
        e / 12.92
    } else {
        ((e + 0.055) / 1.055).powf(2.4)
    }
}

/// Linear light → sRGB-encoded value, clamped to [0, 1] first (PNG outputs, conventions §5).
#[inline]
pub fn linear_to_srgb(l: f32) -> f32 {
    encode_srgb(if l.is_nan() { 0.0 } else { l.clamp(0.0, 1.0) })
}

/// The sRGB curve without clamping: values above 1 (HDR colours painted in sRGB space) follow
/// the same power law, so `srgb_to_linear(encode_srgb(l)) == l` for every l ≥ 0.
#[inline]
pub fn encode_srgb(l: f32) -> f32 {
    if l <= 0.0031308 {
        l * 12.92
    } else {
        1.055 * l.powf(1.0 / 2.4) - 0.055
    }
}

/// The 8-bit sRGB code value of a linear value (round to nearest).
#[inline]
pub fn linear_to_srgb8(l: f32) -> u8 {
    (linear_to_srgb(l) * 255.0 + 0.5) as u8
}

/// The 16-bit sRGB code value of a linear value (round to nearest).
#[inline]
pub fn linear_to_srgb16(l: f32) -> u16 {
    (linear_to_srgb(l) * 65535.0 + 0.5) as u16
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn blender_linearises_128_to_0_2158() {
        assert!((srgb_to_linear(128.0 / 255.0) - 0.2158).abs() < 1e-4);
    }

    #[test]
    fn every_8_bit_code_round_trips() {
        for code in 0..=255u8 {
            assert_eq!(linear_to_srgb8(srgb_to_linear(code as f32 / 255.0)), code);
        }
    }

    #[test]
    fn unclamped_curve_round_trips_hdr() {
        for l in [0.0, 0.002, 0.5, 1.0, 4.0, 150.0f32] {
            assert!((srgb_to_linear(encode_srgb(l)) - l).abs() <= l * 1e-5 + 1e-7, "{l}");
        }
    }

    #[test]
    fn encoding_clamps_hdr_negative_and_nan() {
        assert_eq!(linear_to_srgb8(158.0), 255);
        assert_eq!(linear_to_srgb8(-1.0), 0);
        assert_eq!(linear_to_srgb8(f32::NAN), 0);
        assert_eq!(linear_to_srgb16(1.0), 65535);
    }
}
