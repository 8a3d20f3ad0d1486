//! The symbolic engine against the explicit one (issue: symbolic engine): for every
//! bundled scenario, every encoding and at least two orderings each, the same Pmax, the
//! same reachable MDP and product state counts (for `occupancy` and `class`, the
//! count of the quotient's orbits), and the symbolic policy, evaluated by the explicit engine, achieves Pmax;
//! both symbolic solvers (sparse and ADD) report intervals that contain the explicit
//! engine's value at epsilon 1e-10.

mod common;

use std::collections::HashSet;

use probsynth::config::{Limits, SolveConfig, Solver};
use probsynth::dfa::{Dfa, DfaLimits};
use probsynth::domain::{Classes, State};
use probsynth::encoding::{EncodingKind, Ordering};
use probsynth::explicit::{self, policy, ExplicitSolution};
use probsynth::progress::Silent;
use probsynth::scenario::Scenario;
use probsynth::symbolic::{self, SymbolicConfig, SymbolicSolution};

const EPS: f64 = 1e-10;

fn orderings(enc: EncodingKind) -> Vec<Ordering> {
    let dir = common::root().join("encodings");
    let mut v = Vec::new();
    for f in std::fs::read_dir(dir).unwrap() {
        let p = f.unwrap().path();
        let o = Ordering::from_toml(
            &std::fs::read_to_string(&p).unwrap(),
            &p.display().to_string(),
        )
        .unwrap();
        if o.encoding == enc && !o.interleave {
            continue; // the blocked layouts are compared in the benchmarks; they are slow here
        }
        if o.encoding == enc && o.state.is_empty() {
            v.push(o);
        }
    }
    v.sort_by(|a, b| a.source.cmp(&b.source));
    assert!(v.len() >= 2, "{enc:?}: fewer than two orderings");
    v
}

fn explicit_solution(sc: &Scenario, dfa: &Dfa, horizon: Option<u64>) -> ExplicitSolution {
    let cfg = SolveConfig {
        epsilon: EPS,
        horizon,
        ..SolveConfig::default()
    };
    explicit::solve(
        &sc.domain,
        &sc.task.resolved,
        dfa,
        &cfg,
        &Limits::default(),
        &Silent,
    )
    .unwrap()
}

fn symbolic_solution(
    sc: &Scenario,
    dfa: &Dfa,
    o: &Ordering,
    horizon: Option<u64>,
) -> SymbolicSolution {
    symbolic_with(sc, dfa, o, horizon, Solver::Auto)
}

fn symbolic_with(
    sc: &Scenario,
    dfa: &Dfa,
    o: &Ordering,
    horizon: Option<u64>,
    solver: Solver,
) -> SymbolicSolution {
    let mut cfg = SymbolicConfig::new(o.encoding);
    cfg.ordering = o.clone();
    cfg.solver = solver;
    let scfg = SolveConfig {
        epsilon: EPS,
        horizon,
        ..SolveConfig::default()
    };
    symbolic::solve(sc, dfa, &cfg, &scfg, &Limits::default(), &Silent)
        .unwrap_or_else(|e| panic!("{} {}: {e}", sc.name, o.source))
}

/// The symbolic policy as explicit choices: for each explicit product state, the choice
/// whose action the symbolic policy names there.
fn explicit_choices(
    sc: &Scenario,
    ex: &ExplicitSolution,
    sym: &SymbolicSolution,
    what: &str,
) -> policy::Choices {
    let d = &sc.domain;
    (0..ex.product.num_states())
        .map(|s| {
            if ex.product.target[s] {
                return None;
            }
            let (m, q) = ex.product.states[s];
            let state = &ex.mdp.states[m as usize];
            let e = sym.lookup(d, state, q as usize).unwrap_or_else(|| {
                panic!(
                    "{what}: symbolic engine lost reachable state {} q{q}",
                    d.show_state(state)
                )
            });
            let act = probsynth::policy::concrete_action(d, sym.classes(), &e, state)
                .unwrap_or_else(|| panic!("{what}: no action in {}", d.show_state(state)));
            let c = ex
                .product
                .matrix
                .choices(s)
                .find(|&c| ex.mdp.choice_action[ex.product.choice_mdp[c] as usize] == act);
            Some(c.unwrap_or_else(|| {
                panic!(
                    "{what}: symbolic action {} not enabled in {}",
                    d.show_action(act),
                    d.show_state(state)
                )
            }) as u32)
        })
        .collect()
}

fn check(name: &str) {
    let sc = common::load(name);
    let dfa = Dfa::from_formula(&sc.task.formula, &DfaLimits::default()).unwrap();
    let ex = explicit_solution(&sc, &dfa, None);
    for enc in [
        EncodingKind::Integer,
        EncodingKind::Object,
        EncodingKind::Location,
        EncodingKind::Occupancy,
        EncodingKind::Class,
    ] {
        if enc == EncodingKind::Occupancy && sc.occupancy_allowed().is_err() {
            let mut cfg = SymbolicConfig::new(enc);
            cfg.ordering = Ordering::default_for(enc);
            let e = symbolic::solve(
                &sc,
                &dfa,
                &cfg,
                &SolveConfig::default(),
                &Limits::default(),
                &Silent,
            )
            .err()
            .expect("occupancy must be refused");
            assert!(e.to_string().contains("interchangeable"), "{e}");
            continue;
        }
        for o in orderings(enc) {
            let what = format!("{name} {}", o.source);
            let sym = symbolic_solution(&sc, &dfa, &o, None);
            assert!(
                (sym.pmax() - ex.pmax()).abs() < 1e-6,
                "{what}: symbolic {} vs explicit {}",
                sym.pmax(),
                ex.pmax()
            );
            if matches!(enc, EncodingKind::Occupancy | EncodingKind::Class) {
                // The quotient: one state per orbit under swaps within classes (and DFA
                // state); occupancy has one class.
                let part = match enc {
                    EncodingKind::Class => sc.classes().0,
                    _ => Classes::one(sc.domain.num_objects()),
                };
                let canonical = |s: &State| sc.domain.canonical_in(s, &part);
                let classes: HashSet<_> = ex
                    .product
                    .states
                    .iter()
                    .map(|&(m, q)| (canonical(&ex.mdp.states[m as usize]), q))
                    .collect();
                assert_eq!(
                    sym.product_states,
                    classes.len() as u128,
                    "{what}: quotient product states"
                );
                let mdp_classes: HashSet<_> = ex.mdp.states.iter().map(canonical).collect();
                assert_eq!(
                    sym.mdp_states,
                    mdp_classes.len() as u128,
                    "{what}: quotient MDP states"
                );
            } else {
                assert_eq!(
                    sym.mdp_states,
                    ex.mdp.num_states() as u128,
                    "{what}: MDP states"
                );
                assert_eq!(
                    sym.product_states,
                    ex.product.num_states() as u128,
                    "{what}: product states"
                );
            }
            let (lo, hi) = sym.bounds().unwrap_or_else(|| panic!("{what}: no bounds"));
            assert!(
                lo - 2e-10 <= ex.pmax() && ex.pmax() <= hi + 2e-10,
                "{what}: [{lo}, {hi}] misses {}",
                ex.pmax()
            );
            if o.source.ends_with(&format!("/{}.toml", enc.name())) && name != "guarded-tower6" {
                // The ADD and hybrid solvers on the default ordering (not on
                // guarded-tower6, where Jacobi interval iteration needs tens of thousands of
                // sweeps): their intervals contain the explicit value and their policies
                // (extracted from the ADD of lower bounds) achieve it.
                for solver in [Solver::Add, Solver::Hybrid] {
                    let other = symbolic_with(&sc, &dfa, &o, None, solver);
                    let what = format!("{what} {solver:?}");
                    assert_eq!(other.solver, solver, "{what}");
                    let (alo, ahi) = other
                        .bounds()
                        .unwrap_or_else(|| panic!("{what}: no bounds"));
                    assert!(
                        alo - 2e-10 <= ex.pmax() && ex.pmax() <= ahi + 2e-10,
                        "{what}: [{alo}, {ahi}] misses {}",
                        ex.pmax()
                    );
                    assert_policy_achieves(&sc, &ex, &other, &what);
                }
            }
            assert_policy_achieves(&sc, &ex, &sym, &what);
        }
    }
}

/// The symbolic policy, evaluated exactly on the explicit product, achieves the value.
fn assert_policy_achieves(
    sc: &Scenario,
    ex: &ExplicitSolution,
    sym: &SymbolicSolution,
    what: &str,
) {
    let choices = explicit_choices(sc, ex, sym, what);
    let eval = policy::evaluate(
        &ex.product.matrix,
        &ex.product.target,
        &choices,
        0,
        10_000_000,
    )
    .unwrap();
    assert!(
        (eval.values[0] - ex.pmax()).abs() < 1e-6,
        "{what}: the symbolic policy achieves {} of {}",
        eval.values[0],
        ex.pmax()
    );
}

#[test]
fn arch3() {
    check("arch3");
}
#[test]
fn blocks3_and_blocks4() {
    check("blocks3");
    check("blocks4");
}
#[test]
fn blocks5() {
    check("blocks5");
}
#[test]
fn blocks6() {
    check("blocks6");
}
#[test]
fn temporal3() {
    check("temporal3");
}
#[test]
fn diagonal3() {
    check("diagonal3");
}
#[test]
fn compound5() {
    check("compound5");
}
#[test]
fn guarded_tower6() {
    check("guarded-tower6");
}

#[test]
fn bounded_values_agree() {
    for name in ["temporal3", "compound5", "arch3"] {
        let sc = common::load(name);
        let dfa = Dfa::from_formula(&sc.task.formula, &DfaLimits::default()).unwrap();
        for k in [0u64, 1, 3, 10, 25] {
            let ex = explicit_solution(&sc, &dfa, Some(k));
            for enc in [EncodingKind::Object, EncodingKind::Location] {
                for solver in [Solver::Sparse, Solver::Hybrid] {
                    let o = Ordering::default_for(enc);
                    let sym = symbolic_with(&sc, &dfa, &o, Some(k), solver);
                    assert!(
                        (sym.pmax() - ex.pmax()).abs() < 1e-9,
                        "{name} K={k} {enc:?} {solver:?}: {} vs {}",
                        sym.pmax(),
                        ex.pmax()
                    );
                }
            }
        }
    }
}

#[test]
fn a_generated_instance_agrees() {
    // A member of a scalable family with a human who has positions and drops.
    let text = probsynth::gen::generate(&probsynth::gen::GenParams {
        family: probsynth::gen::Family::Tower,
        blocks: 3,
        ..Default::default()
    })
    .unwrap();
    let text = text.replace(
        "on_failure = \"stay\"",
        "on_failure = \"drop\"\nwait = true",
    );
    let sc = common::parse(&text);
    let dfa = Dfa::from_formula(&sc.task.formula, &DfaLimits::default()).unwrap();
    let ex = explicit_solution(&sc, &dfa, Some(6));
    for enc in [
        EncodingKind::Object,
        EncodingKind::Location,
        EncodingKind::Occupancy,
        EncodingKind::Class,
        EncodingKind::Integer,
    ] {
        let sym = symbolic_solution(&sc, &dfa, &Ordering::default_for(enc), Some(6));
        assert!(
            (sym.pmax() - ex.pmax()).abs() < 1e-9,
            "{enc:?}: {} vs {}",
            sym.pmax(),
            ex.pmax()
        );
    }
}

/// Checks that `choices` on the explicit product takes, from every value-1 state, the fewest
/// expected steps to a target among the choices that keep the task certain: the expected
/// steps of the policy's own chain (Gauss-Seidel here), then policy iteration's optimality
/// test (no almost-sure choice improves on them by one step of lookahead). Returns the
/// expected steps from the initial state.
fn assert_fewest_expected_steps(
    ex: &ExplicitSolution,
    choices: &policy::Choices,
    what: &str,
) -> f64 {
    let m = &ex.product.matrix;
    let n = m.num_states();
    let target = &ex.product.target;
    let good: Vec<bool> = (0..n).map(|s| ex.prob1[s] || target[s]).collect();
    let region: Vec<usize> = (0..n).filter(|&s| ex.prob1[s] && !target[s]).collect();
    let steps = |c: usize, t: &[f64]| 1.0 + m.entries(c).map(|(u, p)| p * t[u]).sum::<f64>();
    let mut t = vec![0.0; n];
    let mut converged = false;
    for _ in 0..100_000 {
        let mut change = 0.0f64;
        for &s in &region {
            let c = choices[s].unwrap_or_else(|| panic!("{what}: a value-1 state without a choice"))
                as usize;
            assert!(
                m.entries(c).all(|(u, _)| good[u]),
                "{what}: a value-1 state's choice can lose the task"
            );
            let v = steps(c, &t);
            change = change.max((v - t[s]).abs());
            t[s] = v;
        }
        if change < 1e-12 {
            converged = true;
            break;
        }
    }
    assert!(
        converged,
        "{what}: the policy's expected steps do not converge (it loops)"
    );
    for &s in &region {
        for c in m.choices(s).filter(|&c| m.entries(c).all(|(u, _)| good[u])) {
            assert!(
                steps(c, &t) >= t[s] - 1e-6,
                "{what}: a choice with {} expected steps beats the policy's {}",
                steps(c, &t),
                t[s]
            );
        }
    }
    t[0]
}

#[test]
fn fastest_policies_take_the_fewest_expected_steps_in_both_engines() {
    for (name, enc) in [
        ("arch3", EncodingKind::Object),
        ("blocks4", EncodingKind::Location),
        ("diagonal3", EncodingKind::Object),
        ("compound5", EncodingKind::Location),
    ] {
        let sc = common::load(name);
        let dfa = Dfa::from_formula(&sc.task.formula, &DfaLimits::default()).unwrap();
        let fast = SolveConfig {
            epsilon: EPS,
            fastest: true,
            ..SolveConfig::default()
        };
        let ex = explicit::solve(
            &sc.domain,
            &sc.task.resolved,
            &dfa,
            &fast,
            &Limits::default(),
            &Silent,
        )
        .unwrap();
        let ex_steps = assert_fewest_expected_steps(
            &ex,
            ex.policy.as_ref().unwrap(),
            &format!("{name} explicit"),
        );
        let mut cfg = SymbolicConfig::new(enc);
        cfg.ordering = Ordering::default_for(enc);
        let sym = symbolic::solve(&sc, &dfa, &cfg, &fast, &Limits::default(), &Silent).unwrap();
        let what = format!("{name} symbolic {enc:?}");
        let choices = explicit_choices(&sc, &ex, &sym, &what);
        let sym_steps = assert_fewest_expected_steps(&ex, &choices, &what);
        if ex.prob1[0] {
            assert!(
                (ex_steps - sym_steps).abs() < 1e-6,
                "{name}: {ex_steps} against {sym_steps} expected steps"
            );
        }
        // Still optimal in probability.
        assert_policy_achieves(&sc, &ex, &sym, &what);
        // The default (attractor) policy is no faster.
        let plain = explicit_solution(&sc, &dfa, None);
        if ex.prob1[0] {
            let m = &plain.product.matrix;
            let n = m.num_states();
            let mut t = vec![0.0; n];
            for _ in 0..100_000 {
                let mut change = 0.0f64;
                for s in (0..n).filter(|&s| plain.prob1[s] && !plain.product.target[s]) {
                    let c = plain.policy.as_ref().unwrap()[s].unwrap() as usize;
                    let v = 1.0 + m.entries(c).map(|(u, p)| p * t[u]).sum::<f64>();
                    change = change.max((v - t[s]).abs());
                    t[s] = v;
                }
                if change < 1e-12 {
                    break;
                }
            }
            assert!(
                t[0] >= ex_steps - 1e-9,
                "{name}: the attractor policy takes {} steps, fewer than {ex_steps}",
                t[0]
            );
        }
    }
    // arch3: blue first and on top; taking red first would remove a support of the arch.
    let sc = common::load("arch3");
    let dfa = Dfa::from_formula(&sc.task.formula, &DfaLimits::default()).unwrap();
    let ex = explicit::solve(
        &sc.domain,
        &sc.task.resolved,
        &dfa,
        &SolveConfig {
            fastest: true,
            ..SolveConfig::default()
        },
        &Limits::default(),
        &Silent,
    )
    .unwrap();
    let t = ex.policy_table("arch3", &sc.domain, &dfa, false);
    assert_eq!(t.entries[0].action.as_deref(), Some("pick(blue)"));
}

/// The partitioned transition relation against the monolithic one (issue: large block
/// counts): on every bundled scenario under every encoding that applies, the same
/// reachable counts, the same bounds to the last bit and the same policy table, with the
/// sparse solver and (where it is fast) the ADD solver (the sets themselves are compared in one manager by the unit
/// test in `symbolic::relation`).
#[test]
fn partitioned_and_monolithic_relations_agree_exactly() {
    use probsynth::config::Relation;
    for path in common::bundled() {
        let sc = probsynth::scenario::load(&path).unwrap();
        let dfa = Dfa::from_formula(&sc.task.formula, &DfaLimits::default()).unwrap();
        for enc in [
            EncodingKind::Integer,
            EncodingKind::Object,
            EncodingKind::Location,
            EncodingKind::Class,
        ] {
            // The ADD solver where its sweeps converge in seconds (not on the slowly
            // mixing guarded tower or the 3-spot temporal task).
            let slow = ["guarded-tower6", "temporal3", "blocks6"].contains(&sc.name.as_str());
            let solvers: &[Solver] = if slow {
                &[Solver::Sparse]
            } else {
                &[Solver::Sparse, Solver::Add]
            };
            for &solver in solvers {
                let run = |relation| {
                    let mut cfg = SymbolicConfig::new(enc);
                    cfg.relation = relation;
                    cfg.solver = solver;
                    let scfg = SolveConfig::default();
                    symbolic::solve(&sc, &dfa, &cfg, &scfg, &Limits::default(), &Silent)
                        .unwrap_or_else(|e| panic!("{} {enc:?}: {e}", sc.name))
                };
                let (p, m) = (run(Relation::Partitioned), run(Relation::Monolithic));
                let what = format!("{} {} {}", sc.name, enc.name(), solver.name());
                assert_eq!(p.mdp_states, m.mdp_states, "{what}");
                assert_eq!(p.product_states, m.product_states, "{what}");
                let (bp, bm) = (p.bounds().unwrap(), m.bounds().unwrap());
                assert_eq!(bp.0.to_bits(), bm.0.to_bits(), "{what}: lower bound");
                assert_eq!(bp.1.to_bits(), bm.1.to_bits(), "{what}: upper bound");
                let table = |s: &SymbolicSolution| {
                    s.policy_table(&sc.name, &sc.domain, &dfa, 1 << 20).unwrap()
                };
                assert!(table(&p) == table(&m), "{what}: policy tables differ");
            }
        }
    }
}
