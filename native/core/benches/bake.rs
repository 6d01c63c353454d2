//! Bake speed against error (docs/conventions.md#accuracy). First prints each mode's error against the f64
//! reference, then times it with criterion.
//!
//!     cargo bench -p matcap_core --features reference --bench bake
//!     MATCAP_BENCH_TIMES_ONLY=1 cargo bench -p matcap_core --features reference --bench bake -- preview

use std::time::Duration;

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use matcap_core::recipe::Samples;
use matcap_core::reference::{bake_reference, linear_error, recipes, srgb8_error};
use matcap_core::texture::Texture;
use matcap_core::{bake_with_texture, Recipe};

const SIZES: [u32; 3] = [256, 512, 1024];
const SAMPLES: [Samples; 4] = [Samples::Fixed(1), Samples::Fixed(2), Samples::Fixed(4), Samples::Adaptive];

fn label(samples: Samples) -> String {
    match samples {
        Samples::Fixed(k) => k.to_string(),
        Samples::Adaptive => "adaptive".into(),
    }
}

fn cases() -> Vec<(&'static str, Recipe, Option<Texture>)> {
    vec![
        ("plain", recipes::plain(), None),
        ("checker", recipes::plain(), Some(recipes::checker_texture())),
        ("shininess 800", recipes::high_shininess(), None),
        ("three lights", recipes::three_lights(), None),
        ("hdr", recipes::hdr(), None),
    ]
}

fn print_errors() {
    println!("\nerror against the f64 reference over the pixels inside the disk: combined in 8-bit sRGB");
    println!("steps (rmse, p99, max), and the passes in linear light (rmse / max)");
    println!(
        "{:<14} {:>5} {:>8} {:>8} {:>8} {:>8}  {:>19}  {:>19}",
        "recipe", "size", "samples", "rmse", "p99", "max", "diffuse lin", "specular lin"
    );
    for (name, recipe, texture) in cases() {
        let sizes: &[u32] = if name == "plain" { &SIZES } else { &[512] };
        for &size in sizes {
            let base = Recipe { size, ..recipe.clone() };
            let reference = bake_reference(&base, texture.as_ref());
            for samples in SAMPLES {
                let m = bake_with_texture(&Recipe { samples, ..base.clone() }, texture.as_ref());
                let e = srgb8_error(&m.combined, &reference.combined, size as usize);
                let d = linear_error(&m.diffuse, &reference.diffuse, size as usize);
                let s = linear_error(&m.specular, &reference.specular, size as usize);
                println!(
                    "{name:<14} {size:>5} {:>8} {:>8.3} {:>8.3} {:>8.3}  {:>9.2e}/{:>9.2e}  {:>9.2e}/{:>9.2e}",
                    label(samples),
                    e.rmse,
                    e.p99,
                    e.max,
                    d.rmse,
                    d.max,
                    s.rmse,
                    s.max
                );
            }
        }
    }
    println!();
}

fn bench(c: &mut Criterion) {
    // The error table takes minutes (f64 references at 32×32 samples); skip it when only
    // timing: MATCAP_BENCH_TIMES_ONLY=1.
    if std::env::var_os("MATCAP_BENCH_TIMES_ONLY").is_none() {
        print_errors();
    }
    let mut group = c.benchmark_group("bake");
    group.sample_size(20).measurement_time(Duration::from_secs(3)).warm_up_time(Duration::from_secs(1));
    for size in SIZES {
        for samples in SAMPLES {
            let recipe = Recipe { size, samples, ..recipes::plain() };
            group.bench_with_input(BenchmarkId::new(format!("plain/{size}"), label(samples)), &recipe, |b, r| {
                b.iter(|| bake_with_texture(r, None))
            });
        }
    }
    let checker = recipes::checker_texture();
    for (name, recipe, _) in cases() {
        let texture = if name == "checker" { Some(&checker) } else { None };
        for samples in [Samples::Fixed(4), Samples::Adaptive] {
            let recipe = Recipe { size: 512, samples, ..recipe.clone() };
            group.bench_with_input(BenchmarkId::new(format!("512/{name}"), label(samples)), &recipe, |b, r| {
                b.iter(|| bake_with_texture(r, texture))
            });
        }
    }
    // The add-on's live preview: 256², 2×2 samples (the target: ≤ 8 ms median).
    for (name, recipe, _) in cases() {
        let recipe = Recipe { size: 256, samples: Samples::Fixed(2), ..recipe };
        let texture = if name == "checker" { Some(&checker) } else { None };
        group.bench_with_input(BenchmarkId::new(format!("preview_256x2/{name}"), 2), &recipe, |b, r| {
            b.iter(|| bake_with_texture(r, texture))
        });
    }
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
