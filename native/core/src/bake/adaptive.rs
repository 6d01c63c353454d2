//! Adaptive sampling, the default bake (docs/conventions.md#accuracy, whose table states each part
//! and its level): a pixel gets as many sub-samples as it needs. Every pixel Blender reads
//! first gets a sub-sample at each corner (shared with its neighbours: a corner line serves
//! the rows above and below it) and one at its centre, whose weighted mean (2/3 the centre,
//! 1/12 each corner) is exact for colour that varies quadratically across the pixel; one that
//! the criterion does not find converged is baked again with `COARSE`², `REFINED`² or
//! `FINEST`² stratified sub-samples. The criterion looks for what is not smooth, each part a
//! bound in 8-bit sRGB code values (`SPREAD_CODES`):
//! - curvature: the corners' mean and the centre differ, graded by how much
//!   (`curvature_level`), and at least `COARSE` where the silhouette crosses the pixel;
//! - a terminator (N·L = 0, where diffuse bends and the highlight is cut off) that may cross
//!   the pixel;
//! - a narrow highlight's core (a directional light's half vector, where the lobe is under
//!   `NARROW_LOBE_PX` pixels wide) inside or next to the pixel;
//! - texture detail under the pixel: magnified, where the bilinear texture bends inside the
//!   footprint (`bends_visibly`); minified, where the min/max pyramid's bound over the
//!   footprint spans more than a ramp through the sub-samples would;
//! - the rim with a texture, squeezed without bound there, where its texture varies out to the
//!   silhouette.

use std::ops::Range;

use multiversion::multiversion;

use super::vectorised::{Keep, RowScratch, SubSampleRow};
use super::{par_rows, Setup};
use crate::colour::SrgbEncoder;
use crate::geometry::{equirect_uv, Rotation, BLENDER_MATCAP_SCALE};
use crate::job::Job;
use crate::lanes::{floor_i32, Lanes, Lanes3, LANES};
use crate::real::V3;
use crate::shading::Lighting;
use crate::texture::Texture;

/// Sub-samples per axis for the mildest refinement: a magnified texture's bend, slight
/// curvature.
const COARSE: usize = 4;
const REFINED: usize = 8;
const FINEST: usize = 12;
/// A pixel whose first estimate may be off by about this many 8-bit code values is refined.
const SPREAD_CODES: f32 = 0.5;
/// How far past the rim, in pixels, pixels are read: Blender's bilinear lookup at the rim
/// reads the pixels around it.
const READ_PAST_RIM_PX: f32 = 1.5;
/// A pixel whose centre is within this many pixels of the rim holds the silhouette (half a
/// diagonal, about).
const RIM_PX: f32 = 0.75;
/// A pixel whose centre is within this many pixels of the rim has the silhouette in its
/// texture footprint.
const RIM_TEXTURE_PX: f32 = 1.5;
/// A highlight lobe narrower than this many pixels is refined around its core: sub-samples
/// half a pixel apart may miss its peak.
const NARROW_LOBE_PX: f32 = 8.0;

/// A row's first sub-samples: the lines of corners above and below it (each shared with the
/// row beside it; pixel `at`'s corners are at offset + at and offset + at + 1 in each) and the
/// line of its centres.
struct FirstLines<'a> {
    top: (&'a SubSampleRow, usize),
    bottom: (&'a SubSampleRow, usize),
    centres: &'a SubSampleRow,
}

impl<'a> FirstLines<'a> {
    /// Pixel `at`'s first sub-samples, each a line and an index in it: its corners (top left,
    /// top right, bottom left, bottom right), then its centre.
    fn of(&self, at: usize) -> [(&'a SubSampleRow, usize); 5] {
        let ((top, t), (bottom, b)) = (self.top, self.bottom);
        [(top, t + at), (top, t + at + 1), (bottom, b + at), (bottom, b + at + 1), (self.centres, at)]
    }
}

/// The texels under a pixel's first sub-samples, as the texture criterion reads them: the
/// bilinear cells (by their first texel) their texture coordinates fall in, columns from the
/// centre's across the seam the short way, and the pixel's width in texels along u and v.
/// At the rim the silhouette's coordinate takes the centre's place among the corners'.
#[derive(Clone, Copy, Default)]
struct Footprint {
    cols: (i32, i32),
    rows: (i32, i32),
    span: (f32, f32),
}

impl Footprint {
    /// No texel centre inside: one bilinear cell holds the footprint.
    fn in_one_cell(&self) -> bool {
        self.cols.0 == self.cols.1 && self.rows.0 == self.rows.1
    }
}

/// A line of pixel corners, at y = the row `y` names (pixels from the top), from column
/// `start` on; kept by a thread for the row below, which shares it.
#[derive(Default)]
struct CornerLine {
    y: Option<usize>,
    start: usize,
    samples: SubSampleRow,
}

impl Setup<'_, f32> {
    /// Make `line` the corners at y = `y` pixels: those of the pixels Blender reads in the
    /// rows above and below it (the same line whichever row asks first, so that the bake
    /// does not depend on how rows are shared out).
    fn corner_line(&self, criterion: &Criterion, y: usize, line: &mut CornerLine) {
        if line.y == Some(y) {
            return;
        }
        let [above, below] = [y.checked_sub(1), Some(y).filter(|&r| r < self.size)]
            .map(|r| r.map_or(0..0, |r| criterion.read_columns(r)));
        let spans = [above, below].into_iter().filter(|s| !s.is_empty());
        let (start, end) = spans.fold((usize::MAX, 0), |(a, b), s| (a.min(s.start), b.max(s.end)));
        // A pixel's corners are at its column and the next: one more than the columns.
        let (start, end) = if start > end { (0, 0) } else { (start, end + 1) };
        line.samples.place(start as u32..end as u32, &[0.0]);
        self.evaluate(y as f32, &mut line.samples, Keep::Inputs);
        // Room for a whole chunk read one corner to the right.
        line.samples.pad(LANES);
        (line.y, line.start) = (Some(y), start);
    }

    /// Rows `rows` of both passes, adaptively sampled, rows in parallel (as `band`).
    pub fn adaptive_band(&self, rows: Range<usize>, job: &Job, diffuse: &mut [f32], specular: &mut [f32]) {
        let criterion = Criterion::new(self);
        par_rows(self.size, rows, job, diffuse, specular, Refinement::default, |work, r, d_row, s_row| {
            work.clear();
            let read = criterion.read_columns(r);
            // Past the pixels Blender's lookup reads, the image only continues the rim
            // outwards (docs/conventions.md#matcap-pixel-and-normal): one sub-sample at each pixel's centre.
            let beyond = (0..read.start).chain(read.end..self.size).map(|c| c as u32);
            let unread = &mut work.unread;
            unread.place(beyond.clone(), &[0.5]);
            self.evaluate(r as f32 + 0.5, unread, Keep::Passes);
            for (at, c) in beyond.enumerate() {
                let c = c as usize;
                for axis in 0..3 {
                    d_row[c * 3 + axis] = unread.lit[axis][at];
                    s_row[c * 3 + axis] = unread.specular[axis][at];
                }
            }
            if read.is_empty() {
                return;
            }
            // The corners above and below the row (the line above is most often the row
            // above's line below, kept), and the centres.
            let [above, below] = &mut work.corners;
            if below.y == Some(r) {
                std::mem::swap(above, below);
            }
            self.corner_line(&criterion, r, above);
            self.corner_line(&criterion, r + 1, below);
            let centres = &mut work.centres;
            centres.place(read.start as u32..read.end as u32, &[0.5]);
            self.evaluate(r as f32 + 0.5, centres, Keep::Inputs);
            let lines = FirstLines {
                top: (&above.samples, read.start - above.start),
                bottom: (&below.samples, read.start - below.start),
                centres,
            };
            let (d_read, s_read) = (&mut d_row[read.start * 3..read.end * 3], &mut s_row[read.start * 3..read.end * 3]);
            let needs = &mut work.needs;
            first_pass(&criterion, &self.lighting, &lines, (read.start, r), d_read, s_read, needs);
            for (at, c) in read.enumerate() {
                let texture_level = criterion.texture.and_then(|texture| {
                    let (footprint, to_rim_px) = needs.footprints[at];
                    criterion.texture_level(texture, &footprint, to_rim_px, &lines.of(at))
                });
                // The most any part asks for: a magnified texture edge on a terminator needs 8×8.
                if let Some(k) = texture_level.max(needs.lighting[at]) {
                    work.columns[LEVELS.iter().position(|l| *l == k).expect("a level")].push(c as u32);
                }
            }
            // The refined pixels of the row together, through the bake's fast path.
            let Refinement { columns, scratch, diffuse, specular, .. } = work;
            for (cols, k) in columns.iter().zip(LEVELS) {
                diffuse.resize(cols.len() * 3, 0.0);
                specular.resize(cols.len() * 3, 0.0);
                self.pixels(r, cols, k, scratch, diffuse, specular);
                for (p, &c) in cols.iter().enumerate() {
                    let c = c as usize;
                    d_row[c * 3..c * 3 + 3].copy_from_slice(&diffuse[p * 3..p * 3 + 3]);
                    s_row[c * 3..c * 3 + 3].copy_from_slice(&specular[p * 3..p * 3 + 3]);
                }
            }
        });
    }
}

/// The first pass over pixels of a row from `first` (column, row) on, a chunk of pixels at a
/// time: every pixel's first estimate (its answer unless it is refined: 2/3 of the centre and
/// 1/12 of each corner, exact for colour quadratic across the pixel) into `d_row` and
/// `s_row`, and into `needs` per pixel the sub-samples per axis its shading asks for
/// (curvature, a terminator, a narrow highlight's core), if any, and with a texture the
/// texels under it.
// (Lane loops index several arrays at once.)
#[allow(clippy::needless_range_loop)]
#[multiversion(targets("x86_64+avx512f+avx512vl+avx2+fma", "x86_64+avx2+fma", "aarch64+neon"))]
fn first_pass(
    criterion: &Criterion,
    lighting: &Lighting<f32>,
    lines: &FirstLines,
    first: (usize, usize),
    d_row: &mut [f32],
    s_row: &mut [f32],
    needs: &mut FirstNeeds,
) {
    let size = d_row.len() / 3;
    let encoder = SrgbEncoder::new();
    let FirstNeeds { lighting: levels, footprints } = needs;
    levels.clear();
    footprints.clear();
    let samples = lines.of(0);
    for chunk in 0..size.div_ceil(LANES) {
        let at = chunk * LANES;
        // The chunk's lanes of one sample's values, read in place (copies of them were a
        // twelfth of a textured bake's instructions).
        let lanes = |k: usize, values: fn(&SubSampleRow, usize) -> &[f32], axis: usize| -> &Lanes {
            let (line, offset) = samples[k];
            values(line, axis)[offset + at..offset + at + LANES].try_into().expect("a whole chunk")
        };
        let normals: [[&Lanes; 3]; 5] =
            std::array::from_fn(|k| std::array::from_fn(|axis| lanes(k, |l, a| &l.normal[a], axis)));
        let (mut lit, mut specular): (Lanes3, Lanes3) = ([[0.0; LANES]; 3], [[0.0; LANES]; 3]);
        let mut curvature = [0.0f32; LANES];
        for axis in 0..3 {
            let [a, b, c, d, centre] = std::array::from_fn(|k| lanes(k, |l, a| &l.lit[a], axis));
            let [sa, sb, sc, sd, s_centre] = std::array::from_fn(|k| lanes(k, |l, a| &l.specular[a], axis));
            for i in 0..LANES {
                let (corners, s_corners) = (a[i] + b[i] + c[i] + d[i], sa[i] + sb[i] + sc[i] + sd[i]);
                lit[axis][i] = centre[i] * (2.0 / 3.0) + corners * (1.0 / 12.0);
                specular[axis][i] = s_centre[i] * (2.0 / 3.0) + s_corners * (1.0 / 12.0);
                let (mean, centre) = ((corners + s_corners) * 0.25, centre[i] + s_centre[i]);
                curvature[i] = curvature[i].max(255.0 * (encoder.encode(mean) - encoder.encode(centre)).abs());
            }
        }
        // The corners span the whole pixel.
        let terminators = lighting.terminators_near(&normals, 0.0);
        for i in 0..LANES {
            let c = at + i;
            if c < size {
                let (mx, my) = criterion.m(first.0 + c, first.1);
                // (Squared distances: f32 hypot would need a newer glibc than the wheel is built for.)
                let near_core =
                    criterion.cores.iter().any(|(m, reach)| (mx - m[0]).powi(2) + (my - m[1]).powi(2) <= reach * reach);
                // Where the silhouette crosses the pixel the colour has a kink (and inside it
                // N.z steepens without bound), whose error in the first estimate is up to twice
                // a quadratic's of the same d: at least `COARSE` there.
                let silhouette = ((mx * mx + my * my).sqrt() - 1.0).abs() <= RIM_PX * criterion.pixel_m;
                levels.push(if terminators[i] | near_core {
                    Some(REFINED)
                } else if silhouette {
                    Some(COARSE).max(curvature_level(2.0 * curvature[i]))
                } else {
                    curvature_level(curvature[i])
                });
                for axis in 0..3 {
                    d_row[c * 3 + axis] = lit[axis][i];
                    s_row[c * 3 + axis] = specular[axis][i];
                }
            }
        }
        if let Some(texture) = criterion.texture {
            let uv: [[&Lanes; 5]; 2] =
                std::array::from_fn(|axis| std::array::from_fn(|k| lanes(k, |l, a| &l.uv[a], axis)));
            footprints.extend(criterion.footprints(texture, (first.0 + at, first.1), &uv).into_iter().take(size - at));
        }
    }
}

/// The sub-samples per axis that smooth curvature needs, from the distance in code values, d,
/// between the corners' mean and the centre. The first pass's rule is exact for a quadratic,
/// but d is held to what the 2×2 mean would need: for a quadratic the k×k mean's error is
/// d/(3k²), so d/12 would be the 2×2 mean's, 4×4 leaves d/48 and 8×8 d/192; 4×4 serves where
/// that is within a quarter of `SPREAD_CODES`.
fn curvature_level(d: f32) -> Option<usize> {
    if d / 12.0 <= SPREAD_CODES / 3.0 {
        None
    } else if d / 48.0 <= SPREAD_CODES / 4.0 {
        Some(COARSE)
    } else {
        Some(REFINED)
    }
}

/// The sub-samples per axis a pixel may be refined to.
const LEVELS: [usize; 3] = [COARSE, REFINED, FINEST];

/// One thread's lists of a row's pixels to refine, per level, and the working arrays to
/// refine them.
#[derive(Default)]
struct Refinement {
    /// The corners above and below a row, and its pixels' centres: its first sub-samples.
    corners: [CornerLine; 2],
    centres: SubSampleRow,
    /// The centres of a row's pixels past those Blender reads.
    unread: SubSampleRow,
    needs: FirstNeeds,
    columns: [Vec<u32>; LEVELS.len()],
    scratch: RowScratch,
    diffuse: Vec<f32>,
    specular: Vec<f32>,
}

impl Refinement {
    fn clear(&mut self) {
        self.columns.iter_mut().for_each(Vec::clear);
    }
}

/// Per pixel of a row, what its first sub-samples say it needs.
#[derive(Default)]
struct FirstNeeds {
    /// The sub-samples per axis its shading asks for, if any.
    lighting: Vec<Option<usize>>,
    /// With a texture: the texels under it, and its centre's distance to the rim in pixels.
    footprints: Vec<(Footprint, f32)>,
}

/// What the criterion needs beyond the samples, prepared once per bake.
struct Criterion<'a> {
    texture: Option<&'a Texture>,
    size: f32,
    flip: bool,
    /// One pixel in matcap coordinates m.
    pixel_m: f32,
    rotation: Rotation<f32>,
    /// Normal-space positions (N.xy) of narrow highlights' cores, and their reach.
    cores: Vec<([f32; 2], f32)>,
}

impl<'a> Criterion<'a> {
    fn new(setup: &Setup<'a, f32>) -> Self {
        let size = setup.size as f32;
        let pixel_m = 1.0 / (BLENDER_MATCAP_SCALE as f32 * size);
        let cores = setup
            .lighting
            .highlight_cores()
            .into_iter()
            .filter(|(_, width)| width / pixel_m < NARROW_LOBE_PX)
            .map(|(half, width)| ([half.x, half.y], width + 2.0 * pixel_m))
            .collect();
        Criterion { texture: setup.texture, size, flip: setup.flip, pixel_m, rotation: setup.rotation, cores }
    }

    /// The columns of row `r` whose pixels Blender's lookup may read (docs/preview.md#what-it-draws): centres
    /// inside the disk or within `READ_PAST_RIM_PX` of its rim, a run since the disk is
    /// convex (empty past its top and bottom).
    fn read_columns(&self, r: usize) -> Range<usize> {
        let read = |c: usize| {
            let (mx, my) = self.m(c, r);
            let radius = (mx * mx + my * my).sqrt();
            radius <= 1.0 || (radius - 1.0) / self.pixel_m <= READ_PAST_RIM_PX
        };
        let size = self.size as usize;
        match (0..size).find(|&c| read(c)) {
            None => 0..0,
            Some(start) => start..(start..size).rev().find(|&c| read(c)).map_or(start, |end| end + 1),
        }
    }

    /// Matcap coordinates m of pixel (`c`, `r`)'s centre.
    #[inline(always)]
    fn m(&self, c: usize, r: usize) -> (f32, f32) {
        let inv = 1.0 / BLENDER_MATCAP_SCALE as f32;
        let mx = ((c as f32 + 0.5) / self.size - 0.5) * inv;
        let my = (0.5 - (r as f32 + 0.5) / self.size) * inv;
        (if self.flip { -mx } else { mx }, my)
    }

    /// The footprints of a chunk of pixels from `first` (column, row) on, whose first
    /// sub-samples' texture coordinates are `uv` (u, then v; corners, then centres, as
    /// `FirstLines::of`), each with the pixel's distance to the rim in pixels: vector code
    /// but for the pixels at the rim, where the silhouette's coordinate is looked up.
    // (Lane loops index several arrays at once.)
    #[allow(clippy::needless_range_loop)]
    #[inline(always)]
    fn footprints(&self, texture: &Texture, first: (usize, usize), uv: &[[&Lanes; 5]; 2]) -> [(Footprint, f32); LANES] {
        let [u, v] = uv;
        let (mut last_u, mut last_v) = (*u[4], *v[4]);
        let mut to_rim_px = [0.0f32; LANES];
        for i in 0..LANES {
            let (mx, my) = self.m(first.0 + i, first.1);
            to_rim_px[i] = ((mx * mx + my * my).sqrt() - 1.0).abs() / self.pixel_m;
        }
        for i in 0..LANES {
            if to_rim_px[i] <= RIM_TEXTURE_PX {
                // At the rim the texture is squeezed without bound: the pixel's normals run out
                // to the silhouette's, whose texel joins the footprint.
                let (mx, my) = self.m(first.0 + i, first.1);
                let radius = (mx * mx + my * my).sqrt();
                let silhouette = self.rotation.apply_transpose(V3::new(mx / radius, my / radius, 0.0));
                (last_u[i], last_v[i]) = equirect_uv(silhouette);
            }
        }
        let (w, h) = (texture.width as f32, texture.height as f32);
        let mut out = [(Footprint::default(), 0.0); LANES];
        for i in 0..LANES {
            let (u0, v0) = (u[4][i], v[4][i]);
            let (mut du_lo, mut du_hi, mut v_lo, mut v_hi) = (0.0f32, 0.0f32, v0, v0);
            for (uk, vk) in
                [(u[0][i], v[0][i]), (u[1][i], v[1][i]), (u[2][i], v[2][i]), (u[3][i], v[3][i]), (last_u[i], last_v[i])]
            {
                // u relative to the centre, across the seam the short way (|u − u0| < 1).
                let d = uk - u0;
                let d = if d > 0.5 {
                    d - 1.0
                } else if d < -0.5 {
                    d + 1.0
                } else {
                    d
                };
                // (Comparisons: the values are finite, and f32::min's NaN care is slower.)
                du_lo = if d < du_lo { d } else { du_lo };
                du_hi = if d > du_hi { d } else { du_hi };
                v_lo = if vk < v_lo { vk } else { v_lo };
                v_hi = if vk > v_hi { vk } else { v_hi };
            }
            // A bilinear lookup at x reads the texels at floor(x·w − ½) and the next.
            let (x0, x1) = ((u0 + du_lo) * w - 0.5, (u0 + du_hi) * w - 0.5);
            let (y0, y1) = (v_lo * h - 0.5, v_hi * h - 0.5);
            let footprint = Footprint {
                cols: (floor_i32(x0), floor_i32(x1)),
                rows: (floor_i32(y0), floor_i32(y1)),
                // The corners span the pixel.
                span: ((du_hi - du_lo) * w, (v_hi - v_lo) * h),
            };
            out[i] = (footprint, to_rim_px[i]);
        }
        out
    }

    /// The sub-samples per axis a pixel needs for its texture (under it `footprint`, its
    /// centre `to_rim_px` pixels from the rim, its first sub-samples `first`), or None when its
    /// first ones suffice.
    fn texture_level(
        &self,
        texture: &Texture,
        footprint: &Footprint,
        to_rim_px: f32,
        first: &[(&SubSampleRow, usize); 5],
    ) -> Option<usize> {
        let level = self.texture_varies(texture, footprint, first);
        if to_rim_px <= RIM_TEXTURE_PX {
            // Detail at the rim needs the most sub-samples where the pixel holds the
            // silhouette itself (its centre within about half a diagonal of it), and 8×8 next
            // to it.
            return level.map(|_| if to_rim_px <= RIM_PX { FINEST } else { REFINED });
        }
        level
    }

    /// The sub-samples per axis the texture under the pixel needs (the sub-samples' footprint
    /// widened to the whole pixel and the bilinear taps, lit as at the centre), where it spans
    /// more than `SPREAD_CODES`.
    fn texture_varies(
        &self,
        texture: &Texture,
        footprint: &Footprint,
        first: &[(&SubSampleRow, usize); 5],
    ) -> Option<usize> {
        let (centre, at) = first[4];
        let Footprint { cols, rows, span: (span_u, span_v) } = *footprint;
        if footprint.in_one_cell() {
            // One bilinear cell holds the footprint (no texel centre inside it): there the
            // texture is a smooth polynomial, which the curvature part judges with the light.
            return None;
        }
        let (t_lo, t_hi) = texture.range((cols.0, cols.1 + 1), (rows.0, rows.1 + 1));
        if t_lo == t_hi {
            // One colour under the whole footprint (most of a painted or checker texture): no
            // spread, as below, without its look-ups.
            return None;
        }
        let (shade, specular) = (centre.light(at), centre.specular(at));
        let lo = t_lo.hadamard(shade) + specular;
        let hi = t_hi.hadamard(shade) + specular;
        let footprint = channel_spreads([lo, hi].into_iter());
        if footprint.iter().all(|f| *f <= SPREAD_CODES / 2.0) {
            // Too flat to bend or to hide detail.
            return None;
        }
        if span_u < 1.0 && span_v < 1.0 {
            // Magnified: smooth but bent; `COARSE` resolves the bends.
            return bends_visibly(texture, cols, rows, (span_u, span_v), centre, at).then_some(COARSE);
        }
        // Detail the sub-samples may have missed: what the footprint spans beyond what a ramp
        // through them would. The corners span the pixel, so a ramp spans their range over it
        // (which the first estimate integrates; what it misses shows as curvature). The box
        // reaches up to a texel further at each end (the bilinear taps), so a ramp spans up
        // to 1 + 2/span times their range there, span the pixel's narrower side in texels:
        // allowed where the texels show no edge (`bends_visibly`).
        if footprint.iter().all(|f| *f <= SPREAD_CODES) {
            return None;
        }
        let sampled = channel_spreads(first.iter().map(|(line, i)| line.lit(*i) + line.specular(*i)));
        let within = |factor: f32| footprint.iter().zip(sampled).all(|(f, s)| *f <= factor * s + SPREAD_CODES);
        if within(1.0) {
            return None;
        }
        let ramp = 1.0 + 2.0 / span_u.min(span_v).max(f32::MIN_POSITIVE);
        if within(ramp) && !bends_visibly(texture, cols, rows, (span_u, span_v), centre, at) {
            return None;
        }
        // Minified, detail may be anywhere in the pixel.
        Some(REFINED)
    }
}

/// Whether the bilinear texture over the footprint (whose bilinear cells are `cols` and
/// `rows`, by their first texel; the pixel is `span` texels wide) bends more than its first
/// estimate can follow. It bends where a texel centre line crosses the footprint, by the
/// texels' second difference there; the estimate (along a line, Simpson's rule) misses at
/// most 1/24 of a bend times the pixel's width (a kink at the centre). Magnified (under a
/// texel) at most one line crosses; minified, a pixel `span` texels wide crosses about `span`
/// of them, so up to span²/24. Doubled for the
/// other axis: visible where that, lit as at the centre (sub-sample `at` of `centre`), is more
/// than half of `SPREAD_CODES`.
fn bends_visibly(
    texture: &Texture,
    cols: (i32, i32),
    rows: (i32, i32),
    span: (f32, f32),
    centre: &SubSampleRow,
    at: usize,
) -> bool {
    let (along_x, along_y) = texel_bends(texture, cols, rows);
    let reach = |s: f32| s * s.max(1.0) / 12.0;
    misses_visibly(along_x.scale(reach(span.0)).max(along_y.scale(reach(span.1))), centre, at)
}

/// Per channel, the largest second difference of the texels across the box's inner texel
/// lines (columns `cols.0 + 1..=cols.1`, rows likewise; the box reaches a texel past each
/// end, the bilinear taps): along x and along y.
fn texel_bends(texture: &Texture, cols: (i32, i32), rows: (i32, i32)) -> (V3<f32>, V3<f32>) {
    let bend = |a: V3<f32>, b: V3<f32>, c: V3<f32>| {
        let d = a - b.scale(2.0) + c;
        V3::new(d.x.abs(), d.y.abs(), d.z.abs())
    };
    let (mut along_x, mut along_y) = (V3::splat(0.0f32), V3::splat(0.0f32));
    // Each line's columns wrapped and rows clamped once, not per texel. (The clamped rows of
    // a run are the run between its ends' clamps, each once: the largest is the same.)
    let height = texture.height as i32;
    let (first, last) = (rows.0.clamp(0, height - 1), (rows.1 + 1).clamp(0, height - 1));
    for k in cols.0 + 1..cols.1 + 1 {
        let [a, b, c] = [k - 1, k, k + 1].map(|x| texture.column(x));
        for y in first..last + 1 {
            let row = texture.row(y);
            along_x = along_x.max(bend(V3::from(row[a]), V3::from(row[b]), V3::from(row[c])));
        }
    }
    for k in rows.0 + 1..rows.1 + 1 {
        let [a, b, c] = [k - 1, k, k + 1].map(|y| texture.row(y));
        for x in cols.0..cols.1 + 2 {
            let x = texture.column(x);
            along_y = along_y.max(bend(V3::from(a[x]), V3::from(b[x]), V3::from(c[x])));
        }
    }
    (along_x, along_y)
}

/// Whether a texture error of `missed`, lit as at sub-sample `at` of `centre`, moves the
/// pixel by more than half of `SPREAD_CODES` in some channel.
fn misses_visibly(missed: V3<f32>, centre: &SubSampleRow, at: usize) -> bool {
    let base = centre.lit(at) + centre.specular(at);
    let spreads = channel_spreads([base, base + missed.hadamard(centre.light(at))].into_iter());
    spreads.iter().any(|s| *s > SPREAD_CODES / 2.0)
}

/// The difference of two linear values in 8-bit sRGB code values (0 above 1, where PNG clips;
/// half-float files keep it, and there a code value is far under the eye's threshold).
fn codes(hi: f32, lo: f32) -> f32 {
    if hi == lo {
        // (The common case of a flat texture, without the look-ups.)
        return 0.0;
    }
    // (SrgbEncoder::new is a look-up of a table built once.)
    let encoder = SrgbEncoder::new();
    255.0 * (encoder.encode(hi) - encoder.encode(lo)).abs()
}

/// Per channel, the difference in code values between the colours' largest and smallest.
fn channel_spreads(colours: impl Iterator<Item = V3<f32>>) -> [f32; 3] {
    let (lo, hi) = colours.fold((V3::splat(f32::MAX), V3::splat(f32::MIN)), |(lo, hi), c| (lo.min(c), hi.max(c)));
    [codes(hi.x, lo.x), codes(hi.y, lo.y), codes(hi.z, lo.z)]
}
