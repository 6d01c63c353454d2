//! The GPU path against the CPU's, whole jobs as a caller meets them (the GPU's uploads and
//! read-back included): bakes at 256² to 4096², 1×1 and 4×4 (and adaptive up to 1024²), and the
//! mesh preview of a 250k-triangle mesh at 1024². The tables in docs/speed.md, printed as
//! Markdown, then where the GPU started to gain, for Automatic's threshold. Run by
//! scripts/gpu_check.sh and `make report`; `cargo run --release -p matcap_core --features
//! gpu,reference --example gpu_speed [largest size]`.

use std::time::{Duration, Instant};

use matcap_core::backend::{bake_on, gpu_samples_per_axis, render_on, Backend, MadeBy, AUTO_MIN_SUB_SAMPLES};
use matcap_core::preview::{Camera, MatcapImage, Object, Settings};
use matcap_core::recipe::{Recipe, Samples, ValidRecipe};
use matcap_core::reference::recipes;
use matcap_core::texture::Texture;
use matcap_core::{bake_with_texture, Job};

/// Each cell is timed for about this long (at least three runs), and its median reported.
const CELL_BUDGET: Duration = Duration::from_secs(2);

/// The bench's three lights (native/core/src/reference.rs) at `size`², `k`×`k`.
fn recipe(size: u32, k: u32) -> Recipe {
    Recipe { size, samples: Samples::Fixed(k), ..recipes::three_lights() }
}

/// The largest size baked adaptive (16×16 on the GPU: a 2048² one holds 2³⁰ sub-samples, minutes
/// on a software adapter).
const ADAPTIVE_UP_TO: u32 = 1024;

/// The median wall time of `job` in ms (at least three runs, else as many as
/// `CELL_BUDGET` holds), and who made its last result.
fn median_ms(mut job: impl FnMut() -> MadeBy) -> (f64, MadeBy) {
    let mut times = Vec::new();
    let start = Instant::now();
    let mut made_by = None;
    while times.len() < 3 || (start.elapsed() < CELL_BUDGET && times.len() < 50) {
        let t = Instant::now();
        made_by = Some(job());
        times.push(t.elapsed().as_secs_f64() * 1e3);
    }
    times.sort_by(f64::total_cmp);
    (times[times.len() / 2], made_by.expect("at least one run"))
}

/// `median_ms` of baking `recipe` on `backend`.
fn bake_ms(recipe: &Recipe, texture: &Texture, backend: Backend) -> (f64, MadeBy) {
    let recipe = ValidRecipe::new(recipe.clone()).expect("a valid recipe");
    median_ms(|| {
        let (matcap, made_by) = bake_on(&recipe, Some(texture), backend, &Job::default()).expect("a bake");
        std::hint::black_box(matcap);
        made_by
    })
}

/// "from N sub-samples on": the smallest job of `rows` (sub-samples, whether the GPU was the
/// faster) from which on every larger one measured was faster on the GPU.
fn faster_from(mut rows: Vec<(u64, bool)>) -> String {
    rows.sort_unstable();
    let from = match rows.iter().rposition(|&(_, faster)| !faster) {
        None => rows.first(),
        Some(slower) => rows.get(slower + 1),
    };
    from.map_or_else(|| "at no size measured".to_owned(), |(n, _)| format!("from {n} sub-samples on"))
}

fn main() {
    let largest: u32 = std::env::args().nth(1).map_or(4096, |s| s.parse().expect("a size"));
    let texture = recipes::checker_texture();
    // The first GPU bake opens the device and builds the kernel: its cost, once per process.
    let t = Instant::now();
    let (_, made_by) = bake_on(
        &ValidRecipe::new(recipe(16, 1)).expect("a valid recipe"),
        Some(&texture),
        Backend::Gpu,
        &Job::default(),
    )
    .expect("a GPU adapter");
    let first = t.elapsed().as_secs_f64() * 1e3;
    let steady = bake_ms(&recipe(16, 1), &texture, Backend::Gpu).0;
    println!("GPU: {made_by}; CPU: {} threads", rayon::current_num_threads());
    println!("First GPU bake after start-up (device and kernel): {first:.0} ms, then {steady:.2} ms a bake.\n");
    println!("| size | samples | CPU ms | GPU ms | GPU / CPU |");
    println!("|---|---|---|---|---|");
    // Each row's sub-samples (as Automatic counts them: the GPU's) and whether the GPU was the
    // faster there, fixed and adaptive apart: the CPU bakes adaptive its own way.
    let (mut fixed, mut adaptive) = (Vec::new(), Vec::new());
    for size in [256, 512, 1024, 2048, 4096].into_iter().filter(|s| *s <= largest) {
        let adaptive_row = (size <= ADAPTIVE_UP_TO).then_some(Samples::Adaptive);
        for samples in [Samples::Fixed(1), Samples::Fixed(4)].into_iter().chain(adaptive_row) {
            let recipe = Recipe { samples, ..recipe(size, 1) };
            let (cpu, _) = bake_ms(&recipe, &texture, Backend::Cpu);
            let (gpu, _) = bake_ms(&recipe, &texture, Backend::Gpu);
            let (named, gained) = match samples {
                Samples::Fixed(k) => (format!("{k}×{k}"), &mut fixed),
                Samples::Adaptive => ("adaptive (GPU: 16×16)".to_owned(), &mut adaptive),
            };
            println!("| {size}² | {named} | {cpu:.1} | {gpu:.1} | {:.2} |", gpu / cpu);
            let k = u64::from(gpu_samples_per_axis(samples));
            gained.push(((size as u64 * k).pow(2), gpu < cpu));
        }
    }
    println!(
        "\nAutomatic takes a hardware GPU from {AUTO_MIN_SUB_SAMPLES} sub-samples (backend::AUTO_MIN_SUB_SAMPLES); \
         here the GPU was the faster {} for fixed sampling and {} for adaptive.",
        faster_from(fixed),
        faster_from(adaptive)
    );
    // The preview speed report's mesh size: a 250k-triangle sphere, 1024², with a 512² bake.
    let mesh = matcap_core::reference::uv_sphere(250, 1.0, [0.0; 3]);
    let matcap = MatcapImage::of_bake(&bake_with_texture(&recipe(512, 2), Some(&texture)));
    let camera = Camera::frame(&mesh, 1024, 1024, glam::Vec3::new(0.3, -1.0, 0.4)).expect("a camera");
    let objects = [Object { mesh: &mesh, matrix: glam::Mat4::IDENTITY, base_color: [0.8; 3] }];
    println!("\n| mesh preview, {} triangles, 1024² | CPU ms | GPU ms | GPU / CPU |", mesh.indices.len());
    println!("|---|---|---|---|");
    for samples in [1, 2] {
        let settings =
            Settings { width: 1024, height: 1024, background: [0.05, 0.05, 0.05, 1.0], flip: false, samples };
        let render = |backend| {
            median_ms(|| {
                let (image, made_by) =
                    render_on(&objects, &matcap, &camera, &settings, backend, &Job::default()).expect("a preview");
                std::hint::black_box(image);
                made_by
            })
        };
        let (cpu, gpu) = (render(Backend::Cpu).0, render(Backend::Gpu).0);
        println!("| {samples}×{samples} samples | {cpu:.1} | {gpu:.1} | {:.2} |", gpu / cpu);
    }
}
