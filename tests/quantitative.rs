//! Quantitative synthesis (Pmax < 1): sound answers by default in both engines and every
//! solver. The temporal family's exact value is 0.375^N (argued in the scenario header);
//! elsewhere the reference is the explicit engine at epsilon 1e-10, which Storm confirms on
//! the exports (tests/storm.rs). Every reported interval must contain the reference, be at
//! most 2 epsilon wide, and the extracted policy must achieve the value.

mod common;

use probsynth::config::{Limits, SolveConfig, Solver, SoundMethod};
use probsynth::dfa::{Dfa, DfaLimits};
use probsynth::encoding::{EncodingKind, Ordering};
use probsynth::explicit::{self, policy};
use probsynth::gen::{Family, GenParams};
use probsynth::progress::Silent;
use probsynth::scenario::Scenario;
use probsynth::symbolic::{self, SymbolicConfig};

const EPS: f64 = 1e-6;

fn temporal(n: usize) -> Scenario {
    common::parse(
        &probsynth::gen::generate(&GenParams {
            family: Family::Temporal,
            blocks: n,
            ..Default::default()
        })
        .unwrap(),
    )
}

fn dfa(sc: &Scenario) -> Dfa {
    Dfa::from_formula(&sc.task.formula, &DfaLimits::default()).unwrap()
}

/// Checks an interval against a reference: it contains it (up to `slack`), is at most
/// 2 epsilon wide, and its midpoint is within epsilon.
fn assert_interval(what: &str, b: Option<(f64, f64)>, pmax: f64, reference: f64, slack: f64) {
    let (lo, hi) = b.unwrap_or_else(|| panic!("{what}: no bounds by default"));
    assert!(
        lo - slack <= reference && reference <= hi + slack,
        "{what}: [{lo}, {hi}] misses {reference}"
    );
    assert!(
        hi - lo <= 2.0 * EPS * (1.0 + 1e-9),
        "{what}: [{lo}, {hi}] wider than 2 epsilon"
    );
    assert!(
        (pmax - reference).abs() <= EPS,
        "{what}: Pmax {pmax} is not within epsilon of {reference}"
    );
}

fn symbolic_run(
    sc: &Scenario,
    d: &Dfa,
    enc: EncodingKind,
    solver: Solver,
) -> probsynth::symbolic::SymbolicSolution {
    let mut cfg = SymbolicConfig::new(enc);
    cfg.ordering = Ordering::default_for(enc);
    cfg.solver = solver;
    symbolic::solve(
        sc,
        d,
        &cfg,
        &SolveConfig::default(),
        &Limits::default(),
        &Silent,
    )
    .unwrap_or_else(|e| panic!("{} {enc:?} {solver:?}: {e}", sc.name))
}

#[test]
fn the_temporal_family_hits_its_exact_value_in_every_engine_and_solver() {
    for n in [3usize, 4] {
        let sc = temporal(n);
        let d = dfa(&sc);
        let exact = 0.375f64.powi(n as i32);
        for method in [
            SoundMethod::Auto,
            SoundMethod::Optimistic,
            SoundMethod::Interval,
            SoundMethod::Policy,
        ] {
            let cfg = SolveConfig {
                sound_method: method,
                ..SolveConfig::default()
            };
            let ex = explicit::solve(
                &sc.domain,
                &sc.task.resolved,
                &d,
                &cfg,
                &Limits::default(),
                &Silent,
            )
            .unwrap();
            assert_interval(
                &format!("temporal{n} explicit {method:?}"),
                ex.bounds(),
                ex.pmax(),
                exact,
                1e-12,
            );
        }
        // The sparse and hybrid solvers under every encoding that applies; the ADD solver
        // where it is fast enough for a test (occupancy; temporal3 under object too).
        for enc in [
            EncodingKind::Object,
            EncodingKind::Location,
            EncodingKind::Occupancy,
        ] {
            for solver in [Solver::Sparse, Solver::Hybrid] {
                let s = symbolic_run(&sc, &d, enc, solver);
                assert_eq!(s.solver, solver);
                assert_interval(
                    &format!("temporal{n} {enc:?} {solver:?}"),
                    s.bounds(),
                    s.pmax(),
                    exact,
                    1e-12,
                );
            }
        }
        let adds: &[EncodingKind] = if n == 3 {
            &[EncodingKind::Object, EncodingKind::Occupancy]
        } else {
            &[EncodingKind::Occupancy]
        };
        for &enc in adds {
            let s = symbolic_run(&sc, &d, enc, Solver::Add);
            assert_eq!(s.solver, Solver::Add);
            assert_interval(
                &format!("temporal{n} {enc:?} add"),
                s.bounds(),
                s.pmax(),
                exact,
                1e-12,
            );
        }
    }
}

#[test]
fn the_bundled_temporal3_is_the_family_member() {
    let a = temporal(3);
    let b = common::load("temporal3");
    assert_eq!(a.task.formula.to_string(), b.task.formula.to_string());
    let (ea, eb) = (dfa(&a), dfa(&b));
    let cfg = SolveConfig::default();
    let x = explicit::solve(
        &a.domain,
        &a.task.resolved,
        &ea,
        &cfg,
        &Limits::default(),
        &Silent,
    )
    .unwrap();
    let y = explicit::solve(
        &b.domain,
        &b.task.resolved,
        &eb,
        &cfg,
        &Limits::default(),
        &Silent,
    )
    .unwrap();
    assert_eq!(x.product.num_states(), y.product.num_states());
    assert_eq!(x.bounds(), y.bounds());
}

/// Every interval contains the explicit engine's value at epsilon 1e-10, and the policy
/// achieves the value, on the quantitative bundled scenarios and a generated pyramid.
#[test]
fn every_interval_contains_the_precise_value() {
    let mut scenarios: Vec<Scenario> = ["compound5", "guarded-tower6", "temporal3"]
        .iter()
        .map(|n| common::load(n))
        .collect();
    scenarios.push(common::parse(
        &probsynth::gen::generate(&GenParams {
            family: Family::GuardedPyramid,
            blocks: 5,
            ..Default::default()
        })
        .unwrap(),
    ));
    for sc in &scenarios {
        let d = dfa(sc);
        let precise = explicit::solve(
            &sc.domain,
            &sc.task.resolved,
            &d,
            &SolveConfig {
                epsilon: 1e-10,
                ..SolveConfig::default()
            },
            &Limits::default(),
            &Silent,
        )
        .unwrap();
        let (plo, phi) = precise.bounds().unwrap();
        assert!(
            phi - plo <= 2e-10 + 1e-15,
            "{}: precise run [{plo}, {phi}]",
            sc.name
        );
        let reference = precise.pmax();
        for method in [
            SoundMethod::Auto,
            SoundMethod::Optimistic,
            SoundMethod::Interval,
            SoundMethod::Policy,
        ] {
            for topological in [true, false] {
                let cfg = SolveConfig {
                    sound_method: method,
                    topological,
                    ..SolveConfig::default()
                };
                let ex = explicit::solve(
                    &sc.domain,
                    &sc.task.resolved,
                    &d,
                    &cfg,
                    &Limits::default(),
                    &Silent,
                )
                .unwrap();
                let what = format!("{} explicit {method:?} topological={topological}", sc.name);
                assert_interval(&what, ex.bounds(), ex.pmax(), reference, 2e-10);
                let eval = policy::evaluate(
                    &ex.product.matrix,
                    &ex.product.target,
                    ex.policy.as_ref().unwrap(),
                    0,
                    100_000_000,
                )
                .unwrap();
                assert!(
                    (eval.values[0] - reference).abs() < 1e-6,
                    "{what}: the policy achieves {} of {reference}",
                    eval.values[0]
                );
            }
        }
        // The ADD and hybrid solvers sweep Jacobi-style without policy iteration: tens of
        // thousands of sweeps on guarded-tower6, too slow for a test (docs/RESULTS.md has
        // their figures).
        let solvers: &[Solver] = if sc.name == "guarded-tower6" {
            &[Solver::Sparse]
        } else {
            &[Solver::Sparse, Solver::Add, Solver::Hybrid]
        };
        for enc in [EncodingKind::Object, EncodingKind::Location] {
            for &solver in solvers {
                let s = symbolic_run(sc, &d, enc, solver);
                assert_interval(
                    &format!("{} {enc:?} {solver:?}", sc.name),
                    s.bounds(),
                    s.pmax(),
                    reference,
                    2e-10,
                );
            }
        }
    }
}

#[test]
fn the_plain_rule_is_opt_in_and_says_it_is_no_bound() {
    // guarded-tower6 converges slowly: the plain rule stops 7e-4 short, the default does not.
    let out = common::run(&[
        "synth",
        "specs/guarded-tower6.toml",
        "--engine",
        "explicit",
        "--plain",
        "--json",
    ]);
    assert!(out.status.success());
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert!(v["pmax_bounds"].is_null(), "{v}");
    assert!(
        v["method"]
            .as_str()
            .unwrap()
            .contains("plain stopping rule"),
        "{v}"
    );
    let plain = v["pmax"].as_f64().unwrap();
    for engine in ["explicit", "symbolic"] {
        let out = common::run(&[
            "synth",
            "specs/guarded-tower6.toml",
            "--engine",
            engine,
            "--json",
        ]);
        assert!(out.status.success());
        let d: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
        let b = d["pmax_bounds"]
            .as_array()
            .unwrap_or_else(|| panic!("{engine}: no bounds by default: {d}"));
        let (lo, hi) = (b[0].as_f64().unwrap(), b[1].as_f64().unwrap());
        assert!(
            plain < lo - 1e-4,
            "{engine}: the plain rule {plain} was expected far below the sound {lo}"
        );
        assert!(hi - lo <= 2e-6, "{engine}: [{lo}, {hi}]");
        assert!(d["method"].as_str().unwrap().contains("optimistic"), "{d}");
        if engine == "symbolic" {
            assert_eq!(d["solver"], "sparse", "{d}");
        }
    }
}

#[test]
fn the_horizon_stays_exact_with_a_degenerate_interval() {
    let out = common::run(&["synth", "specs/temporal3.toml", "--horizon", "12", "--json"]);
    assert!(out.status.success());
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let b = v["pmax_bounds"].as_array().unwrap();
    assert_eq!(b[0], b[1]);
    assert_eq!(b[0], v["pmax"]);
}
