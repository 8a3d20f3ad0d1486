//! The symbolic engine (issue: symbolic engine): every Table I scenario end to end under
//! its best encoding, the build of one model under each encoding, and one value-iteration
//! step.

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

fn build(c: &mut Criterion) {
    // The model and product only: a horizon of 0 skips the iterations.
    let mut g = c.benchmark_group("symbolic_build");
    g.sample_size(10);
    let (sc, dfa) = load("blocks6");
    for enc in [EncodingKind::Integer, EncodingKind::Object, EncodingKind::Location, EncodingKind::Occupancy] {
        g.bench_with_input(BenchmarkId::new("blocks6", enc.name()), &enc, |b, &enc| b.iter(|| run(&sc, &dfa, enc, Some(0)).product_states));
    }
    g.finish();
}

fn vi_step(c: &mut Criterion) {
    let mut g = c.benchmark_group("symbolic_vi_step");
    for (name, enc) in [("temporal3", EncodingKind::Object), ("temporal3", EncodingKind::Occupancy), ("compound5", EncodingKind::Object)] {
        let (sc, dfa) = load(name);
        let sol = run(&sc, &dfa, enc, None);
        g.bench_function(BenchmarkId::new(name, enc.name()), |b| b.iter(|| sol.bellman_step().unwrap().node_count()));
    }
    g.finish();
}

criterion_group!(benches, table1, build, vi_step);
criterion_main!(benches);
