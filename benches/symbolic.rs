//! The symbolic engine end to end: every Table I scenario under its best encoding (and two
//! under object and location for comparison).

mod common;

use common::{load, run};
use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use probsynth::encoding::EncodingKind;

fn table1(c: &mut Criterion) {
    let mut g = c.benchmark_group("symbolic_synth");
    g.sample_size(10);
    for (name, enc) in [
        ("arch3", EncodingKind::Object),
        ("blocks3", EncodingKind::Occupancy),
        ("blocks4", EncodingKind::Occupancy),
        ("blocks5", EncodingKind::Occupancy),
        ("blocks6", EncodingKind::Occupancy),
        ("temporal3", EncodingKind::Occupancy),
        ("diagonal3", EncodingKind::Occupancy),
        ("compound5", EncodingKind::Occupancy),
        ("blocks6", EncodingKind::Object),
        ("compound5", EncodingKind::Location),
    ] {
        let (sc, dfa) = load(name);
        g.bench_with_input(
            BenchmarkId::new(name, enc.name()),
            &(sc, dfa),
            |b, (sc, dfa)| b.iter(|| run(sc, dfa, enc, None).pmax()),
        );
    }
    g.finish();
}

criterion_group!(benches, table1);
criterion_main!(benches);
