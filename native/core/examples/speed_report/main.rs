//! The native half of `make report` (scripts/report.py draws and writes it): times
//! the bake at each sample count, and the seed's per-vertex Gouraud sphere, on the bench's
//! three-light recipe with and without the bench's checker texture, and measures each one's
//! error against the f64 32×32 reference (docs/conventions.md#accuracy), computed once per size and case.
//!
//!     cargo run --release -p matcap_core --features reference --example speed_report -- \
//!         --json target/report/native.json [--sizes 256,512,1024]

mod gouraud;

use std::time::Instant;

use matcap_core::recipe::Samples;
use matcap_core::reference::{bake_reference, recipes, srgb8_error, ErrorStats};
use matcap_core::texture::Texture;
use matcap_core::{bake_with_texture, Recipe};
use serde::Serialize;

use gouraud::UvSphere;

const SAMPLES: [Samples; 5] =
    [Samples::Fixed(1), Samples::Fixed(2), Samples::Fixed(4), Samples::Fixed(8), Samples::Adaptive];
/// Meridians of the UV spheres: 960, 3,968, 16,128 and 65,024 triangles.
const SPHERE_SLICES: [usize; 4] = [32, 64, 128, 256];
/// A timing is the median of at least this many runs, and of this much time, after a warm-up.
const MIN_RUNS: usize = 5;
const MIN_SECONDS: f64 = 0.5;

#[derive(Serialize)]
struct Report {
    threads: usize,
    references: Vec<ReferenceRow>,
    bake: Vec<BakeRow>,
    gouraud: Vec<GouraudRow>,
}

#[derive(Serialize)]
struct ReferenceRow {
    size: u32,
    case: &'static str,
    seconds: f64,
}

#[derive(Serialize)]
struct BakeRow {
    size: u32,
    case: &'static str,
    textured: bool,
    /// "1", "2", "4", "8" (k×k) or "adaptive".
    samples: String,
    #[serde(flatten)]
    timing: Timing,
    #[serde(flatten)]
    accuracy: Accuracy,
}

#[derive(Serialize)]
struct GouraudRow {
    size: u32,
    case: &'static str,
    textured: bool,
    triangles: usize,
    /// Share of the disk's pixels the mesh's polygon outline leaves black.
    uncovered: f64,
    #[serde(flatten)]
    timing: Timing,
    #[serde(flatten)]
    accuracy: Accuracy,
}

#[derive(Serialize)]
struct Timing {
    median_ms: f64,
    runs: usize,
}

/// `ErrorStats` in 8-bit sRGB code values, as the JSON names them.
#[derive(Serialize)]
struct Accuracy {
    rmse: f64,
    p99: f64,
    max: f64,
}

impl From<ErrorStats> for Accuracy {
    fn from(e: ErrorStats) -> Self {
        Accuracy { rmse: e.rmse, p99: e.p99, max: e.max }
    }
}

/// The median wall time of `run` after one warm-up run.
fn time<R>(mut run: impl FnMut() -> R) -> Timing {
    std::hint::black_box(run());
    let start = Instant::now();
    let mut ms = Vec::new();
    while ms.len() < MIN_RUNS || start.elapsed().as_secs_f64() < MIN_SECONDS {
        let t = Instant::now();
        std::hint::black_box(run());
        ms.push(t.elapsed().as_secs_f64() * 1e3);
    }
    ms.sort_by(f64::total_cmp);
    let n = ms.len();
    Timing { median_ms: (ms[(n - 1) / 2] + ms[n / 2]) / 2.0, runs: n }
}

fn samples_label(samples: Samples) -> String {
    match samples {
        Samples::Fixed(k) => k.to_string(),
        Samples::Adaptive => "adaptive".into(),
    }
}

struct Args {
    json: String,
    sizes: Vec<u32>,
}

fn args() -> Args {
    let usage = "usage: speed_report --json PATH [--sizes 256,512,1024]";
    let mut args = Args { json: String::new(), sizes: vec![256, 512, 1024] };
    let mut it = std::env::args().skip(1);
    while let Some(flag) = it.next() {
        let value = it.next().unwrap_or_else(|| panic!("{flag} needs a value; {usage}"));
        match flag.as_str() {
            "--json" => args.json = value,
            "--sizes" => {
                args.sizes = value.split(',').map(|s| s.parse().unwrap_or_else(|_| panic!("bad size {s:?}"))).collect()
            }
            _ => panic!("unknown argument {flag:?}; {usage}"),
        }
    }
    assert!(!args.json.is_empty(), "{usage}");
    args
}

fn main() {
    let args = args();
    let checker = recipes::checker_texture();
    let cases: [(&str, Option<&Texture>); 2] = [("three lights", None), ("three lights, checker", Some(&checker))];
    let spheres: Vec<UvSphere> = SPHERE_SLICES.iter().map(|&s| UvSphere::new(s)).collect();
    let mut report =
        Report { threads: rayon::current_num_threads(), references: vec![], bake: vec![], gouraud: vec![] };
    for &size in &args.sizes {
        for (case, texture) in cases {
            let recipe = Recipe { size, ..recipes::three_lights() };
            let started = Instant::now();
            let reference = bake_reference(&recipe, texture).combined;
            let seconds = started.elapsed().as_secs_f64();
            eprintln!("{size}² {case}: the f64 reference took {seconds:.1} s");
            report.references.push(ReferenceRow { size, case, seconds });
            let accuracy = |image: &[f32]| Accuracy::from(srgb8_error(image, &reference, size as usize));
            for samples in SAMPLES {
                let recipe = Recipe { samples, ..recipe.clone() };
                let baked = bake_with_texture(&recipe, texture);
                report.bake.push(BakeRow {
                    size,
                    case,
                    textured: texture.is_some(),
                    samples: samples_label(samples),
                    timing: time(|| bake_with_texture(&recipe, texture)),
                    accuracy: accuracy(&baked.combined),
                });
            }
            for sphere in &spheres {
                let image = gouraud::render(&recipe, texture, sphere);
                report.gouraud.push(GouraudRow {
                    size,
                    case,
                    textured: texture.is_some(),
                    triangles: sphere.triangle_count(),
                    uncovered: uncovered_share(&image, size as usize),
                    timing: time(|| gouraud::render(&recipe, texture, sphere)),
                    accuracy: accuracy(&image),
                });
            }
        }
    }
    let json = serde_json::to_string_pretty(&report).expect("the report serialises");
    std::fs::write(&args.json, json).unwrap_or_else(|e| panic!("writing {}: {e}", args.json));
}

/// The share of the disk's pixels left black. Every pixel a triangle covers gets the recipe's
/// ambient light (and the checker has no black texel), so black means uncovered.
fn uncovered_share(image: &[f32], size: usize) -> f64 {
    let (mut disk, mut black) = (0usize, 0usize);
    for r in 0..size {
        for c in 0..size {
            if matcap_core::geometry::pixel_centre_in_disk(c, r, size) {
                disk += 1;
                black += usize::from(image[(r * size + c) * 3..][..3].iter().all(|&v| v == 0.0));
            }
        }
    }
    black as f64 / disk.max(1) as f64
}
