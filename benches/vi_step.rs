//! One value-iteration step (the fused matrix-vector product, the human part once, the
//! maximum over actions) on computed values.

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

fn vi_step(c: &mut Criterion) {
    let mut g = c.benchmark_group("symbolic_vi_step");
    for (name, enc) in [("temporal3", EncodingKind::Object), ("temporal3", EncodingKind::Occupancy), ("compound5", EncodingKind::Object)] {
        let (sc, dfa) = load(name);
        let sol = run(&sc, &dfa, enc, None);
        g.bench_function(BenchmarkId::new(name, enc.name()), |b| b.iter(|| sol.bellman_step().unwrap().node_count()));
    }
    g.finish();
}

criterion_group!(benches, vi_step);
criterion_main!(benches);
