//! Bin and rasterise: each triangle listed for the bands of rows its box meets (its cost
//! bounded before anything is drawn), then rasterised band by band into the nearest
//! triangle and its weights at each sample.

use multiversion::multiversion;
use rayon::prelude::*;

use super::set_up::{ScreenVertex, Triangle};
use crate::error::{Error, Result};
use crate::job::Job;
use crate::limits::{MAX_BINNED_TRIANGLES, MAX_DRAWN_SAMPLES};
use crate::real::{greater, lesser};

/// The samples of a `width`×`height` screen that triangle `t`'s box reaches: its first and
/// last column, then row; None where it reaches none (it draws nothing).
#[inline(always)]
pub(super) fn screen_box(vertices: &[ScreenVertex], t: &Triangle, width: usize, height: usize) -> Option<[usize; 4]> {
    let [a, b, c] = t.vertices.map(|i| &vertices[i as usize]);
    let span = |p: f32, q: f32, r: f32, count| {
        let (p, q, r) = (p as f64, q as f64, r as f64);
        samples_within(lesser(lesser(p, q), r), greater(greater(p, q), r), count)
    };
    let (x_lo, x_hi) = span(a.x, b.x, c.x, width)?;
    let (y_lo, y_hi) = span(a.y, b.y, c.y, height)?;
    Some([x_lo, x_hi, y_lo, y_hi])
}

/// Runs of triangles worked in parallel by `Cost::of` and `Bins::new`, each in its order: the
/// same lists however many runs there are.
fn run_length(triangles: usize) -> usize {
    triangles.div_ceil(4 * rayon::current_num_threads()).max(1)
}

/// What drawing a scene's triangles costs, counted before anything is drawn.
pub(super) struct Cost {
    /// The samples their boxes cover on the screen (each box clipped to it), summed: what
    /// the rasteriser steps through.
    pub(super) samples: u64,
    /// The entries of the bands' lists: each triangle once for each band its box meets.
    pub(super) entries: u64,
    /// Per run of triangles (`run_length`), how many of them each band lists.
    per_run: Vec<Vec<usize>>,
}

impl Cost {
    /// The cost of `triangles` on a `width`×`height`-sample screen, in bands of `band_rows`
    /// rows.
    pub(super) fn of(
        vertices: &[ScreenVertex],
        triangles: &[Triangle],
        width: usize,
        height: usize,
        band_rows: usize,
    ) -> Cost {
        let count = height.div_ceil(band_rows);
        let counted: Vec<(Vec<usize>, u64)> = triangles
            .par_chunks(run_length(triangles.len()))
            .map(|run| {
                // Each box adds one at its first band and takes it off after its last: a
                // triangle's cost does not grow with the bands it meets.
                let mut changes = vec![0isize; count + 1];
                let mut samples = 0u64;
                for [x_lo, x_hi, y_lo, y_hi] in run.iter().filter_map(|t| screen_box(vertices, t, width, height)) {
                    samples = samples.saturating_add((x_hi - x_lo + 1) as u64 * (y_hi - y_lo + 1) as u64);
                    changes[y_lo / band_rows] += 1;
                    changes[y_hi / band_rows + 1] -= 1;
                }
                let mut listed = 0;
                let per_band = changes[..count]
                    .iter()
                    .map(|change| {
                        listed += change;
                        listed as usize
                    })
                    .collect();
                (per_band, samples)
            })
            .collect();
        let samples = counted.iter().fold(0u64, |sum, (_, samples)| sum.saturating_add(*samples));
        let entries = counted.iter().flat_map(|(per_band, _)| per_band).map(|&n| n as u64).sum();
        Cost { samples, entries, per_run: counted.into_iter().map(|(per_band, _)| per_band).collect() }
    }

    /// The rasteriser's bound: `MAX_DRAWN_SAMPLES` (a `width`×`height`-sample screen).
    pub(super) fn check_samples(&self, width: usize, height: usize) -> Result<()> {
        if self.samples <= MAX_DRAWN_SAMPLES {
            return Ok(());
        }
        Err(Error::invalid(
            "meshes",
            format!(
                "cover {:.1} billion samples in all (each triangle's box on the {width}×{height}-sample screen, \
                 summed); at most {:.1} billion can be drawn: use fewer or smaller triangles, a smaller size or \
                 fewer samples",
                self.samples as f64 / 1e9,
                MAX_DRAWN_SAMPLES as f64 / 1e9
            ),
        ))
    }

    /// Both bounds: the samples, and the band lists' memory (`MAX_BINNED_TRIANGLES`, bands of
    /// `band_rows` sample rows).
    pub(super) fn check(&self, width: usize, height: usize, band_rows: usize) -> Result<()> {
        self.check_samples(width, height)?;
        if self.entries <= MAX_BINNED_TRIANGLES {
            return Ok(());
        }
        Err(Error::invalid(
            "meshes",
            format!(
                "reach {:.1} million bands of rows in all (each triangle's box counted once for each band of \
                 {band_rows} sample rows it meets); at most {:.1} million can be drawn: use fewer or shorter \
                 triangles, a smaller size or fewer samples",
                self.entries as f64 / 1e6,
                MAX_BINNED_TRIANGLES as f64 / 1e6
            ),
        ))
    }
}

/// Per band of rows, the triangles whose box meets it, in order: one list after another.
pub(super) struct Bins {
    triangles: Vec<u32>,
    /// Where each band's list starts in `triangles`, and where the last ends.
    starts: Vec<usize>,
}

impl Bins {
    /// The lists for bands of `band_rows` rows of a `width`×`height`-sample screen, once the
    /// scene's `Cost` is within both bounds (else its error, with nothing allocated).
    pub(super) fn new(
        vertices: &[ScreenVertex],
        triangles: &[Triangle],
        width: usize,
        height: usize,
        band_rows: usize,
    ) -> Result<Bins> {
        let cost = Cost::of(vertices, triangles, width, height, band_rows);
        cost.check(width, height, band_rows)?;
        let count = height.div_ceil(band_rows);
        let mut listed = vec![0u32; cost.entries as usize];
        let mut starts = Vec::with_capacity(count + 1);
        // Each run's share of each band's list: a band's list holds the runs' triangles one
        // run after another, each run's in its order.
        let mut shares: Vec<Vec<std::slice::IterMut<u32>>> =
            cost.per_run.iter().map(|_| Vec::with_capacity(count)).collect();
        let mut rest = listed.as_mut_slice();
        for band in 0..count {
            starts.push(cost.entries as usize - rest.len());
            for (share, per_band) in shares.iter_mut().zip(&cost.per_run) {
                let (head, tail) = std::mem::take(&mut rest).split_at_mut(per_band[band]);
                share.push(head.iter_mut());
                rest = tail;
            }
        }
        starts.push(cost.entries as usize);
        let run = run_length(triangles.len());
        triangles.par_chunks(run).zip_eq(shares.into_par_iter()).enumerate().for_each(|(r, (triangles, mut share))| {
            for (i, t) in triangles.iter().enumerate() {
                if let Some([_, _, y_lo, y_hi]) = screen_box(vertices, t, width, height) {
                    for band in &mut share[y_lo / band_rows..=y_hi / band_rows] {
                        // (Counted by `Cost::of` from the same boxes.)
                        if let Some(slot) = band.next() {
                            *slot = (r * run + i) as u32;
                        }
                    }
                }
            }
        });
        Ok(Bins { triangles: listed, starts })
    }

    pub(super) fn count(&self) -> usize {
        self.starts.len() - 1
    }

    pub(super) fn list(&self, band: usize) -> &[u32] {
        &self.triangles[self.starts[band]..self.starts[band + 1]]
    }
}

/// What the nearest triangle at each sample of a band is: its index and the perspective-
/// correct barycentric weights of its second and third vertices (set only where a triangle
/// is); and the depth the rasteriser tests against.
#[derive(Default)]
pub(super) struct Hits {
    pub(super) triangle: Vec<u32>,
    pub(super) weights: Vec<[f32; 2]>,
    pub(super) depth: Vec<f32>,
}

impl Hits {
    /// `n` samples, none of them drawn yet. The weights are left as the last band left them:
    /// they are read only where a triangle is.
    fn clear(&mut self, n: usize) {
        self.triangle.clear();
        self.triangle.resize(n, NO_TRIANGLE);
        self.depth.clear();
        self.depth.resize(n, f32::INFINITY);
        self.weights.resize(n, [0.0; 2]);
    }
}

pub(super) const NO_TRIANGLE: u32 = u32::MAX;

/// Samples a band's rasteriser steps through (each triangle's set-up counted as
/// `SET_UP_SAMPLES`) between looks at the job's cancel switch: a few milliseconds, however
/// many triangles overlap there.
const SAMPLES_PER_CHECK: usize = 1 << 22;
const SET_UP_SAMPLES: usize = 64;

/// Rasterise the band's triangles (`list`) into `hits` for rows `rows` of a `width`-sample
/// screen: samples at pixel centres, GL's depth range (−1 ≤ z ≤ 1) and test (nearer wins, the
/// first drawn on a tie), and a top-left rule so that a shared edge's samples are drawn once.
/// False where `job` was cancelled on the way (`hits` left part drawn).
#[multiversion(targets("x86_64+avx512f+avx512vl+avx2+fma", "x86_64+avx2+fma", "aarch64+neon"))]
pub(super) fn rasterise(
    vertices: &[ScreenVertex],
    triangles: &[Triangle],
    list: &[u32],
    width: usize,
    rows: std::ops::Range<usize>,
    hits: &mut Hits,
    job: &Job,
) -> bool {
    hits.clear(width * rows.len());
    let depth = &mut hits.depth;
    let mut since_check = 0;
    for &t in list {
        since_check += SET_UP_SAMPLES;
        if since_check >= SAMPLES_PER_CHECK {
            since_check = 0;
            if job.is_cancelled() {
                return false;
            }
        }
        let triangle = &triangles[t as usize];
        let [a, b, c] = triangle.vertices.map(|i| &vertices[i as usize]);
        // Wound so that the edge functions are positive inside.
        let (b, c) = if triangle.back_facing { (b, c) } else { (c, b) };
        let [(ax, ay), (bx, by), (cx, cy)] = [a, b, c].map(|v| (v.x as f64, v.y as f64));
        let area = (bx - ax) * (cy - ay) - (by - ay) * (cx - ax);
        let edges = [(b, c), (c, a), (a, b)].map(|(p, q)| Edge::new(p, q));
        let Some((x_lo, x_hi)) = samples_within(lesser(lesser(ax, bx), cx), greater(greater(ax, bx), cx), width) else {
            continue;
        };
        let Some((y_lo, y_hi)) = samples_within(lesser(lesser(ay, by), cy), greater(greater(ay, by), cy), rows.end)
        else {
            continue;
        };
        let y_lo = y_lo.max(rows.start);
        if y_lo > y_hi {
            continue;
        }
        since_check += (x_hi - x_lo + 1) * (y_hi - y_lo + 1);
        let inv_area = 1.0 / area;
        // The edge functions at the box's first sample, stepped along rows and columns (each
        // is linear in the sample's position).
        let mut row_start = edges.map(|edge| edge.at(x_lo as f64 + 0.5, y_lo as f64 + 0.5));
        let (step_x, step_y) = (edges.map(|edge| -edge.d.1), edges.map(|edge| edge.d.0));
        for y in y_lo..=y_hi {
            let mut e = row_start;
            row_start = std::array::from_fn(|k| row_start[k] + step_y[k]);
            for x in x_lo..=x_hi {
                let here = e;
                e = std::array::from_fn(|k| e[k] + step_x[k]);
                let e = here;
                // Inside all three edges or on one; only a sample on an edge (rare) is given to
                // the tie rule.
                let nearest = lesser(lesser(e[0], e[1]), e[2]);
                if nearest < 0.0
                    || (nearest == 0.0 && !(edges[0].covers(e[0]) & edges[1].covers(e[1]) & edges[2].covers(e[2])))
                {
                    continue;
                }
                let l = e.map(|e| (e * inv_area) as f32);
                let z = l[0] * a.z + l[1] * b.z + l[2] * c.z;
                let at = (y - rows.start) * width + x;
                if !(-1.0..=1.0).contains(&z) || z >= depth[at] {
                    continue;
                }
                depth[at] = z;
                // Perspective-correct weights: screen weights over w, normalised.
                let p = [l[0] * a.inv_w, l[1] * b.inv_w, l[2] * c.inv_w];
                let sum = p[0] + p[1] + p[2];
                let (wb, wc) = (p[1] / sum, p[2] / sum);
                // Stored against the triangle's own vertex order.
                hits.weights[at] = if triangle.back_facing { [wb, wc] } else { [wc, wb] };
                hits.triangle[at] = t;
            }
        }
    }
    true
}

/// The samples `k` of `0..count` (centres at k + ½) that the finite span [`lo`, `hi`]
/// reaches, first and last; None if it reaches none.
#[inline(always)]
fn samples_within(lo: f64, hi: f64, count: usize) -> Option<(usize, usize)> {
    let n = count as f64;
    // The first is ⌈lo − ½⌉, the last ⌊hi − ½⌋, each clamped first (into [0, count] and
    // [−1, count − 1]), where `floor_to_i32` holds.
    let first = -floor_to_i32(-lesser(greater(lo - 0.5, 0.0), n));
    let last = floor_to_i32(greater(lesser(hi - 0.5, n - 1.0), -1.0));
    (first <= last).then_some((first as usize, last as usize))
}

/// ⌊x⌋ for |x| < 2³⁰ (a side is at most MAX_SIDE · MAX_SAMPLES samples): 1.5·2⁵² added leaves
/// the nearest integer in the mantissa's low bits, adjusted. (`as i32` adds saturation
/// checks and `f64::floor` is a call on the baseline target, on every triangle.)
#[inline(always)]
fn floor_to_i32(x: f64) -> i32 {
    const MAGIC: f64 = 6_755_399_441_055_744.0;
    let t = x + MAGIC;
    t.to_bits() as i32 - ((t - MAGIC) > x) as i32
}

/// An edge function: positive on the triangle's side, with GL's top-left tie rule.
#[derive(Clone, Copy)]
struct Edge {
    from: (f64, f64),
    d: (f64, f64),
    /// Samples exactly on the edge are drawn only for a top or left edge.
    inclusive: bool,
}

impl Edge {
    fn new(p: &ScreenVertex, q: &ScreenVertex) -> Edge {
        let d = (q.x as f64 - p.x as f64, q.y as f64 - p.y as f64);
        // With y down and the inside on the positive side: a top edge runs along +x, a left
        // edge upwards (−y).
        let inclusive = (d.1 == 0.0 && d.0 > 0.0) || d.1 < 0.0;
        Edge { from: (p.x as f64, p.y as f64), d, inclusive }
    }

    #[inline(always)]
    fn at(&self, x: f64, y: f64) -> f64 {
        self.d.0 * (y - self.from.1) - self.d.1 * (x - self.from.0)
    }

    #[inline(always)]
    fn covers(&self, e: f64) -> bool {
        (e > 0.0) | ((e == 0.0) & self.inclusive)
    }
}
