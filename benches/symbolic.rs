//! The symbolic engine end to end: every Table I scenario under its best encoding (and two
//! under object and location for comparison).

use std::path::Path;

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use probsynth::config::{Limits, SolveConfig};
use probsynth::dfa::{Dfa, DfaLimits};
use probsynth::encoding::EncodingKind;
use probsynth::progress::Silent;
use probsynth::scenario::Scenario;
use probsynth::symbolic::{self, SymbolicConfig};

fn load(name: &str) -> (Scenario, Dfa) {
    let sc = probsynth::scenario::load(&Path::new(env!("CARGO_MANIFEST_DIR")).join("specs").join(format!("{name}.toml"))).unwrap();
    let dfa = Dfa::from_formula(&sc.task.formula, &DfaLimits::default()).unwrap();
    (sc, dfa)
}

fn run(sc: &Scenario, dfa: &Dfa, enc: EncodingKind, horizon: Option<u64>) -> symbolic::SymbolicSolution {
    let cfg = SymbolicConfig::new(enc);
    symbolic::solve(sc, dfa, &cfg, &SolveConfig { horizon, ..SolveConfig::default() }, &Limits::default(), &Silent).unwrap()
}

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
        g.bench_with_input(BenchmarkId::new(name, enc.name()), &(sc, dfa), |b, (sc, dfa)| b.iter(|| run(sc, dfa, enc, None).pmax()));
    }
    g.finish();
}

criterion_group!(benches, table1);
criterion_main!(benches);
