//! The explicit engine end to end (explore, product, precompute, value iteration, policy)
//! on bundled scenarios (issue: explicit engine).

use std::path::Path;

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use probsynth::config::{Limits, SolveConfig};
use probsynth::dfa::{Dfa, DfaLimits};
use probsynth::progress::Silent;

fn bench(c: &mut Criterion) {
    let mut g = c.benchmark_group("explicit_synth");
    g.sample_size(10);
    for name in [
        "arch3",
        "blocks5",
        "blocks6",
        "compound5",
        "temporal3",
        "diagonal3",
    ] {
        let sc = probsynth::scenario::load(
            &Path::new(env!("CARGO_MANIFEST_DIR"))
                .join("specs")
                .join(format!("{name}.toml")),
        )
        .unwrap();
        let dfa = Dfa::from_formula(&sc.task.formula, &DfaLimits::default()).unwrap();
        g.bench_with_input(
            BenchmarkId::from_parameter(name),
            &(sc, dfa),
            |b, (sc, dfa)| {
                b.iter(|| {
                    probsynth::explicit::solve(
                        &sc.domain,
                        &sc.task.resolved,
                        dfa,
                        &SolveConfig::default(),
                        &Limits::default(),
                        &Silent,
                    )
                    .unwrap()
                    .pmax()
                })
            },
        );
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
