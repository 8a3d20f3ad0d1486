//! The stochastic game (issue 14) against the MDP it extends, same group, same scenario,
//! per engine: the MDP solve (the baseline: `explicit::solve`, and `symbolic::solve` under
//! `object` with its default sparse solver) and the game with K = 1 and K = 3 (the
//! explicit arena; the symbolic arena with layers numbered by ODDs), blocks6 and
//! temporal3.

mod common;

use common::load;
use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use probsynth::config::{Limits, SolveConfig};
use probsynth::explicit::game::GameConfig;
use probsynth::progress::Silent;

fn bench(c: &mut Criterion) {
    let mut g = c.benchmark_group("stochastic_game");
    g.sample_size(10);
    for name in ["blocks6", "temporal3"] {
        let (sc, dfa) = load(name);
        g.bench_with_input(BenchmarkId::new(name, "mdp"), &(), |b, _| {
            b.iter(|| {
                probsynth::explicit::solve(
                    &sc.domain,
                    &sc.task.resolved,
                    &dfa,
                    &SolveConfig::default(),
                    &Limits::default(),
                    &Silent,
                )
                .unwrap()
                .pmax()
            })
        });
        for k in [1, 3] {
            g.bench_with_input(BenchmarkId::new(name, format!("game-k{k}")), &k, |b, &k| {
                b.iter(|| {
                    probsynth::explicit::sgame::solve_stochastic_game(
                        &sc.domain,
                        &sc.task.resolved,
                        &dfa,
                        GameConfig {
                            max_interventions: k,
                            adversarial_failures: false,
                        },
                        &SolveConfig::default(),
                        &Limits::default(),
                        &Silent,
                    )
                    .unwrap()
                    .bounds()
                })
            });
        }
        let scfg =
            probsynth::symbolic::SymbolicConfig::new(probsynth::encoding::EncodingKind::Object);
        g.bench_with_input(BenchmarkId::new(name, "symbolic-mdp"), &(), |b, _| {
            b.iter(|| {
                probsynth::symbolic::solve(
                    &sc,
                    &dfa,
                    &scfg,
                    &SolveConfig::default(),
                    &Limits::default(),
                    &Silent,
                )
                .unwrap()
                .pmax()
            })
        });
        for k in [1, 3] {
            g.bench_with_input(
                BenchmarkId::new(name, format!("symbolic-game-k{k}")),
                &k,
                |b, &k| {
                    b.iter(|| {
                        probsynth::symbolic::sgame::solve_stochastic_game(
                            &sc,
                            &dfa,
                            &scfg,
                            GameConfig {
                                max_interventions: k,
                                adversarial_failures: false,
                            },
                            &SolveConfig::default(),
                            &Limits::default(),
                            &Silent,
                        )
                        .unwrap()
                        .bounds()
                    })
                },
            );
        }
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
