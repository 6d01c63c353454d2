//! Environment light (conventions, Environment): a 512² bake lit by a 2048×1024 HDRI, cold
//! (the file decoded, its pyramid and both lobe maps made), after a shininess change (one
//! lobe map made) and with everything cached (a coefficient or colour changed).
//!
//!     cargo bench -p matcap_core --features reference --bench environment

use std::time::Duration;

use criterion::{criterion_group, criterion_main, Criterion};
use matcap_core::bake;
use matcap_core::recipe::{Environment, Material, Recipe};
use matcap_core::reference::recipes::{sun_and_sky, write_exr};

fn environment(c: &mut Criterion) {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("sky.exr");
    write_exr(&path, 2048, 1024, &sun_and_sky(2048, 1024, [-0.5, -1.0, 0.6], 2.0, 200.0));
    let recipe = Recipe { lights: vec![], environment: Some(Environment::image(&path)), ..Recipe::default() };
    let mut group = c.benchmark_group("environment");
    group.sample_size(10).measurement_time(Duration::from_secs(8));
    group.bench_function("cold", |b| {
        b.iter(|| {
            // A new modification time: the file is decoded and prefiltered again.
            std::fs::File::options()
                .write(true)
                .open(&path)
                .unwrap()
                .set_modified(std::time::SystemTime::now())
                .unwrap();
            bake(&recipe).unwrap()
        })
    });
    let mut shininess = 10.0;
    group.bench_function("new shininess", |b| {
        b.iter(|| {
            // A shininess not seen yet, so its map is made.
            shininess += 1.0;
            bake(&Recipe { material: Material { shininess, ..recipe.material.clone() }, ..recipe.clone() }).unwrap()
        })
    });
    let mut kd = 0.5;
    group.bench_function("cached", |b| {
        b.iter(|| {
            kd = if kd > 0.9 { 0.5 } else { kd + 0.01 };
            bake(&Recipe { material: Material { kd, ..recipe.material.clone() }, ..recipe.clone() }).unwrap()
        })
    });
    group.finish();
}

criterion_group!(benches, environment);
criterion_main!(benches);
