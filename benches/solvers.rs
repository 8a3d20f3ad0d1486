//! The quantitative solvers (issue: quantitative synthesis): each sound method of the
//! numeric core on the explicit engine, and the symbolic engine's sparse and ADD solvers,
//! on the bundled quantitative scenarios. Ratios within one run are the figures to quote.

mod common;

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use probsynth::config::{Limits, SolveConfig, Solver, SoundMethod};
use probsynth::encoding::EncodingKind;
use probsynth::progress::Silent;
use probsynth::symbolic::{self, SymbolicConfig};

fn bench(c: &mut Criterion) {
    let mut g = c.benchmark_group("explicit_sound_method");
    g.sample_size(10);
    for name in ["temporal3", "compound5", "guarded-tower6"] {
        let (sc, dfa) = common::load(name);
        for (label, m) in [
            ("auto", SoundMethod::Auto),
            ("optimistic", SoundMethod::Optimistic),
            ("policy", SoundMethod::Policy),
        ] {
            let cfg = SolveConfig {
                sound_method: m,
                ..SolveConfig::default()
            };
            g.bench_with_input(
                BenchmarkId::new(label, name),
                &(&sc, &dfa),
                |b, (sc, dfa)| {
                    b.iter(|| {
                        probsynth::explicit::solve(
                            &sc.domain,
                            &sc.task.resolved,
                            dfa,
                            &cfg,
                            &Limits::default(),
                            &Silent,
                        )
                        .unwrap()
                        .pmax()
                    })
                },
            );
        }
    }
    g.finish();
    let mut g = c.benchmark_group("symbolic_solver");
    g.sample_size(10);
    for (name, enc) in [
        ("temporal3", EncodingKind::Occupancy),
        ("temporal3", EncodingKind::Location),
        ("compound5", EncodingKind::Location),
    ] {
        let (sc, dfa) = common::load(name);
        for (label, solver) in [("sparse", Solver::Sparse), ("add", Solver::Add)] {
            let cfg = SolveConfig::default();
            let mut sym = SymbolicConfig::new(enc);
            sym.solver = solver;
            g.bench_with_input(
                BenchmarkId::new(label, format!("{name}-{}", enc.name())),
                &(&sc, &dfa),
                |b, (sc, dfa)| {
                    b.iter(|| {
                        symbolic::solve(sc, dfa, &sym, &cfg, &Limits::default(), &Silent)
                            .unwrap()
                            .pmax()
                    })
                },
            );
        }
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
