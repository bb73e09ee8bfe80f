//! Drawing one realization (positions, steering vectors, Rician links) at L = 30 and 256.

use bdris_channel::{Preset, ScenarioConfig};
use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use std::hint::black_box;

fn draw(c: &mut Criterion) {
    let mut group = c.benchmark_group("realize");
    for l in [30usize, 256] {
        let mut cfg = ScenarioConfig::preset(Preset::Default);
        cfg.ris_elements = l;
        let s = cfg.validate().unwrap();
        let mut idx = 0u64;
        group.bench_with_input(BenchmarkId::from_parameter(l), &s, |b, s| {
            b.iter(|| {
                idx += 1;
                black_box(s.realize(1, idx))
            })
        });
    }
    group.finish();
}

criterion_group!(benches, draw);
criterion_main!(benches);
