//! Model build per encoding: the symbolic MDP and its product with the DFA for blocks6
//! (a horizon of 0 skips the iterations).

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

criterion_group!(benches, build);
criterion_main!(benches);
