//! One value-iteration step (the fused matrix-vector product, the human part once, the
//! maximum over actions) on computed values.

mod common;

use common::{load, run};
use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use probsynth::encoding::EncodingKind;

fn vi_step(c: &mut Criterion) {
    let mut g = c.benchmark_group("symbolic_vi_step");
    for (name, enc) in [
        ("temporal3", EncodingKind::Object),
        ("temporal3", EncodingKind::Occupancy),
        ("compound5", EncodingKind::Object),
    ] {
        let (sc, dfa) = load(name);
        let sol = run(&sc, &dfa, enc, None);
        g.bench_function(BenchmarkId::new(name, enc.name()), |b| {
            b.iter(|| sol.bellman_step().unwrap().node_count())
        });
    }
    g.finish();
}

criterion_group!(benches, vi_step);
criterion_main!(benches);
