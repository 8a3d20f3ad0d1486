//! Model build per encoding: the symbolic MDP and its product with the DFA for blocks6
//! (a horizon of 0 skips the iterations).

mod common;

use common::{load, run};
use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use probsynth::encoding::EncodingKind;

fn build(c: &mut Criterion) {
    // The model and product only: a horizon of 0 skips the iterations.
    let mut g = c.benchmark_group("symbolic_build");
    g.sample_size(10);
    let (sc, dfa) = load("blocks6");
    for enc in [
        EncodingKind::Integer,
        EncodingKind::Object,
        EncodingKind::Location,
        EncodingKind::Occupancy,
    ] {
        g.bench_with_input(BenchmarkId::new("blocks6", enc.name()), &enc, |b, &enc| {
            b.iter(|| run(&sc, &dfa, enc, Some(0)).product_states)
        });
    }
    g.finish();
}

criterion_group!(benches, build);
criterion_main!(benches);
