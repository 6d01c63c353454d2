//! Painter speed: a 1024×512 canvas with 1,000 and 10,000 mixed shapes (the targets:
//! ≤ 15 ms and ≤ 120 ms median on 2 cores, and 1,000 shapes ≤ 8 ms, aiming at 5).
//!
//!     cargo bench -p matcap_core --bench paint

use std::time::Duration;

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use matcap_core::paint::{paint, Interpolation, PaintSpec, Shape};

/// A deterministic mix: a quarter each of points (2–16 px), triangles (sides up to ~80 px),
/// circles (radius 4–40 px, some soft, with edge colours) and sphere circles (2–10°).
pub fn mixed_shapes(count: usize) -> Vec<Shape> {
    let mut state = 0x2545_f491_4f6c_dd1du64;
    let mut next = move || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        (state >> 11) as f64 / (1u64 << 53) as f64
    };
    (0..count)
        .map(|i| {
            let (x, y) = (next() * 1024.0, next() * 512.0);
            let color = [next(), next(), next()];
            match i % 4 {
                0 => Shape::Point {
                    position: [x, y],
                    size: 2.0 + 14.0 * next(),
                    color,
                    round: next() < 0.5,
                    opacity: 1.0,
                },
                1 => Shape::Triangle {
                    points: [
                        [x, y],
                        [x + 80.0 * (next() - 0.5), y + 80.0 * (next() - 0.5)],
                        [x + 80.0 * (next() - 0.5), y + 80.0 * (next() - 0.5)],
                    ],
                    colors: [color, [next(), next(), next()], [next(), next(), next()]],
                    opacity: 0.5 + 0.5 * next(),
                },
                2 => Shape::Circle {
                    center: [x, y],
                    radius: 4.0 + 36.0 * next(),
                    color,
                    edge_color: Some([next(), next(), next()]),
                    softness: if next() < 0.5 { 0.0 } else { next() },
                    opacity: 0.5 + 0.5 * next(),
                },
                _ => Shape::SphereCircle {
                    longitude: 360.0 * next() - 180.0,
                    latitude: 170.0 * next() - 85.0,
                    angular_radius: 2.0 + 8.0 * next(),
                    color,
                    edge_color: None,
                    softness: 0.3 * next(),
                    opacity: 1.0,
                },
            }
        })
        .collect()
}

fn bench(c: &mut Criterion) {
    let mut group = c.benchmark_group("paint");
    group.sample_size(30).measurement_time(Duration::from_secs(4)).warm_up_time(Duration::from_secs(1));
    for count in [0usize, 1_000, 10_000] {
        let spec =
            PaintSpec { shapes: mixed_shapes(count), interpolation: Interpolation::Srgb, ..PaintSpec::default() };
        group.bench_with_input(BenchmarkId::new("1024x512", count), &spec, |b, s| b.iter(|| paint(s).unwrap()));
    }
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
