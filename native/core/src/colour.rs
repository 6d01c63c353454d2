//! The colour conventions (docs/conventions.md#colour): the exact sRGB curve, nothing else.

use crate::lanes::floor_i32;

/// sRGB-encoded value in [0, 1] → linear light.
#[inline]
pub fn srgb_to_linear(e: f32) -> f32 {
    // In f64, so that 1 stays exactly 1 both ways.
    let e = e as f64;
    (if e <= 0.04045 { e / 12.92 } else { ((e + 0.055) / 1.055).powf(2.4) }) as f32
}

/// A curve on [0, 1] through a 4096-interval table with linear interpolation: STEPS + 1
/// samples, plus a copy of the last so that x = 1 interpolates from index STEPS with weight 0
/// (exactly the curve's value at 1, no clamp needed).
#[derive(Clone, Copy)]
struct CurveTable(&'static [f32; CurveTable::STEPS + 2]);

impl CurveTable {
    const STEPS: usize = 4096;

    fn of(cell: &'static std::sync::OnceLock<[f32; CurveTable::STEPS + 2]>, curve: fn(f32) -> f32) -> Self {
        CurveTable(cell.get_or_init(|| std::array::from_fn(|i| curve(i.min(Self::STEPS) as f32 / Self::STEPS as f32))))
    }

    /// The curve at `x` in [0, 1].
    #[inline(always)]
    fn at(&self, x: f32) -> f32 {
        let x = x * Self::STEPS as f32;
        // 0 ≤ x ≤ STEPS here; the clamp lets the compiler drop the bounds checks, and
        // `floor_i32`, unlike `as`, keeps loops over lanes vector code.
        let i = floor_i32(x).clamp(0, Self::STEPS as i32) as usize;
        let (a, b) = (self.0[i], self.0[i + 1]);
        a + (b - a) * (x - i as f32)
    }
}

/// `srgb_to_linear` through a table (error below 2e-7, far under one 16-bit step) on [0, 1],
/// and the exact curve outside it (HDR): for decoding whole canvases, where the exact curve's
/// `powf` per channel would dominate.
#[derive(Clone, Copy)]
pub struct SrgbDecoder(CurveTable);

impl SrgbDecoder {
    pub fn new() -> Self {
        static TABLE: std::sync::OnceLock<[f32; CurveTable::STEPS + 2]> = std::sync::OnceLock::new();
        SrgbDecoder(CurveTable::of(&TABLE, srgb_to_linear))
    }

    #[inline(always)]
    pub fn decode(&self, e: f32) -> f32 {
        if !(0.0..=1.0).contains(&e) {
            return srgb_to_linear(e);
        }
        self.0.at(e)
    }

    /// The table's value at `e` clamped into [0, 1]: `decode` without its branch, for loops
    /// that handle values outside [0, 1] apart.
    #[inline(always)]
    pub fn decode_unit(&self, e: f32) -> f32 {
        self.0.at(e.clamp(0.0, 1.0))
    }
}

impl Default for SrgbDecoder {
    fn default() -> Self {
        Self::new()
    }
}

/// `encode_srgb` on [0, 1] through a table (under 2e-5 off, 0.005 of an 8-bit step), for
/// judging code-value differences per pixel where the curve's `powf` would dominate; values
/// past 1 read as 1, below 0 as 0.
#[derive(Clone, Copy)]
pub struct SrgbEncoder(CurveTable);

impl SrgbEncoder {
    pub fn new() -> Self {
        static TABLE: std::sync::OnceLock<[f32; CurveTable::STEPS + 2]> = std::sync::OnceLock::new();
        SrgbEncoder(CurveTable::of(&TABLE, encode_srgb))
    }

    #[inline(always)]
    pub fn encode(&self, l: f32) -> f32 {
        self.0.at(l.clamp(0.0, 1.0))
    }
}

impl Default for SrgbEncoder {
    fn default() -> Self {
        Self::new()
    }
}

/// Linear light → sRGB-encoded value, clamped to [0, 1] first (PNG outputs, docs/conventions.md#colour).
#[inline]
pub fn linear_to_srgb(l: f32) -> f32 {
    encode_srgb(if l.is_nan() { 0.0 } else { l.clamp(0.0, 1.0) })
}

/// The sRGB curve without clamping: values above 1 (HDR colours painted in sRGB space) follow
/// the same power law, so `srgb_to_linear(encode_srgb(l)) == l` for every l ≥ 0.
#[inline]
pub fn encode_srgb(l: f32) -> f32 {
    let l = l as f64;
    (if l <= 0.0031308 { l * 12.92 } else { 1.055 * l.powf(1.0 / 2.4) - 0.055 }) as f32
}

/// The 8-bit sRGB code value of a linear value (round to nearest), exactly as the curve gives
/// it (`srgb8_by_curve`), through a table of the linear values where each code begins: PNGs
/// and 8-bit arrays of whole images, where a `powf` per channel would dominate.
#[inline]
pub fn linear_to_srgb8(l: f32) -> u8 {
    let l = if l.is_nan() { 0.0 } else { l.clamp(0.0, 1.0) };
    let table = Srgb8Table::get();
    // × 4096 is exact, so the bucket's start is ≤ l and its code ≤ l's; near black, where
    // codes come fastest, a bucket spans under one code.
    let mut code = table.bucket_code[(l * Srgb8Table::BUCKETS as f32) as usize];
    while code < 255 && l >= table.code_start[code as usize + 1] {
        code += 1;
    }
    code
}

/// The 8-bit code of `l` by the curve itself: what `linear_to_srgb8` reproduces.
fn srgb8_by_curve(l: f32) -> u8 {
    (linear_to_srgb(l) * 255.0 + 0.5) as u8
}

struct Srgb8Table {
    /// `code_start[c]`: the least linear value in [0, 1] whose code is c or more.
    code_start: [f32; 256],
    /// The code of i / BUCKETS.
    bucket_code: [u8; Srgb8Table::BUCKETS + 1],
}

impl Srgb8Table {
    const BUCKETS: usize = 4096;

    fn get() -> &'static Srgb8Table {
        static TABLE: std::sync::OnceLock<Srgb8Table> = std::sync::OnceLock::new();
        TABLE.get_or_init(|| {
            // The curve rises with l, so each code's start is found by bisecting the bit
            // patterns of [0, 1] (ordered as the values are, for non-negative floats).
            let code_start = std::array::from_fn(|c| {
                let (mut lo, mut hi) = (0.0f32.to_bits(), 1.0f32.to_bits());
                while lo < hi {
                    let mid = lo + (hi - lo) / 2;
                    if srgb8_by_curve(f32::from_bits(mid)) as usize >= c {
                        hi = mid;
                    } else {
                        lo = mid + 1;
                    }
                }
                f32::from_bits(lo)
            });
            let bucket_code = std::array::from_fn(|i| srgb8_by_curve(i as f32 / Self::BUCKETS as f32));
            Srgb8Table { code_start, bucket_code }
        })
    }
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
    fn the_encoding_table_follows_the_curve() {
        let table = SrgbEncoder::new();
        for i in 0..=20000 {
            let l = i as f32 / 20000.0;
            assert!((table.encode(l) - encode_srgb(l)).abs() < 2e-5, "{l}");
        }
        assert_eq!((table.encode(0.0), table.encode(1.0), table.encode(7.0), table.encode(-1.0)), (0.0, 1.0, 1.0, 0.0));
    }

    #[test]
    fn blender_linearises_128_to_0_2158() {
        assert!((srgb_to_linear(128.0 / 255.0) - 0.2158).abs() < 1e-4);
    }

    #[test]
    fn the_8_bit_table_gives_the_curves_codes() {
        // Each code's first value and the float just below it: where the two could differ.
        for code in 1..=255usize {
            let start = Srgb8Table::get().code_start[code];
            let below = f32::from_bits(start.to_bits() - 1);
            assert_eq!((linear_to_srgb8(start), linear_to_srgb8(below)), (code as u8, code as u8 - 1), "{code}");
            assert_eq!((srgb8_by_curve(start), srgb8_by_curve(below)), (code as u8, code as u8 - 1), "{code}");
        }
        for i in 0..=1_000_000 {
            let l = i as f32 / 1_000_000.0;
            assert_eq!(linear_to_srgb8(l), srgb8_by_curve(l), "{l}");
        }
        for l in [f32::MIN_POSITIVE, 1e-30, 1.0 - f32::EPSILON, 1.5, f32::INFINITY, f32::NEG_INFINITY, -0.0] {
            assert_eq!(linear_to_srgb8(l), srgb8_by_curve(l), "{l}");
        }
    }

    #[test]
    fn every_8_bit_code_round_trips() {
        for code in 0..=255u8 {
            assert_eq!(linear_to_srgb8(srgb_to_linear(code as f32 / 255.0)), code);
        }
    }

    #[test]
    fn black_and_white_are_exact() {
        let fast = SrgbDecoder::new();
        assert_eq!((encode_srgb(1.0), srgb_to_linear(1.0), fast.decode(1.0)), (1.0, 1.0, 1.0));
        assert_eq!((encode_srgb(0.0), srgb_to_linear(0.0), fast.decode(0.0)), (0.0, 0.0, 0.0));
    }

    #[test]
    fn table_decode_matches_the_curve() {
        let fast = SrgbDecoder::new();
        for i in 0..=100_000 {
            let e = i as f32 / 100_000.0;
            assert!((fast.decode(e) - srgb_to_linear(e)).abs() < 2e-7, "{e}");
        }
        assert_eq!(fast.decode(2.0), srgb_to_linear(2.0));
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
