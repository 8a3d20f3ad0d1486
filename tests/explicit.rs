//! The explicit engine (issue: explicit engine): hand-computed values, policies that
//! achieve the value, Jacobi against Gauss-Seidel, bounded values, simulation.

mod common;

use probsynth::config::{Limits, SolveConfig, ViMethod};
use probsynth::dfa::{Dfa, DfaLimits};
use probsynth::explicit::{policy, solve, ExplicitSolution};
use probsynth::progress::Silent;
use probsynth::scenario::Scenario;

fn run(sc: &Scenario, cfg: &SolveConfig) -> ExplicitSolution {
    let dfa = Dfa::from_formula(&sc.task.formula, &DfaLimits::default()).unwrap();
    solve(
        &sc.domain,
        &sc.task.resolved,
        &dfa,
        cfg,
        &Limits::default(),
        &Silent,
    )
    .unwrap()
}

fn tight() -> SolveConfig {
    SolveConfig {
        epsilon: 1e-12,
        ..SolveConfig::default()
    }
}

fn one_block(noop: f64, success: f64, task: &str) -> Scenario {
    common::parse(&format!(
        "[domain]\nlocations = [\"a\"]\nobjects = [{{ name = \"o\", at = \"else\" }}]\n[robot]\nsuccess = {success}\n[human]\nnoop = {noop}\n[task]\nltlf = \"{task}\"\n"
    ))
}

#[test]
fn one_block_bounded_values_have_a_closed_form() {
    // No human (noop = 1): the robot needs a successful pick and a successful place, each
    // succeeding with p per attempt, so within K steps: P(at least 2 successes in K
    // Bernoulli(p) trials) = 1 - (1-p)^K - K p (1-p)^(K-1).
    for p in [0.9, 0.55, 0.3] {
        let sc = one_block(1.0, p, "F at(o, a)");
        assert!((run(&sc, &tight()).pmax() - 1.0).abs() < 1e-12);
        for k in 0..=10u64 {
            let want = if k < 2 {
                0.0
            } else {
                1.0 - (1.0 - p).powi(k as i32) - k as f64 * p * (1.0 - p).powi(k as i32 - 1)
            };
            let got = run(
                &sc,
                &SolveConfig {
                    horizon: Some(k),
                    ..tight()
                },
            )
            .pmax();
            assert!((got - want).abs() < 1e-12, "p={p} K={k}: {got} vs {want}");
        }
    }
}

#[test]
fn a_helpful_human_has_a_closed_form() {
    // The block in else, noop q: in one step the only way to reach a is the human moving
    // it there (its only legal move), with probability 1 - q.
    for q in [0.4, 0.75] {
        let sc = one_block(q, 0.9, "F at(o, a)");
        let got = run(
            &sc,
            &SolveConfig {
                horizon: Some(1),
                ..tight()
            },
        )
        .pmax();
        assert!((got - (1.0 - q)).abs() < 1e-12, "q={q}: {got}");
        // Two steps: the human in step 1 (1-q); or the robot's pick failed unseen
        // (q (1-p)) and the human moves it in step 2 (1-q); or the pick succeeded (q p) and,
        // the block being in the gripper, the human has no legal move (noop 1) and the
        // place succeeds (p).
        let p = 0.9;
        let want = (1.0 - q) + q * (1.0 - p) * (1.0 - q) + q * p * p;
        let got2 = run(
            &sc,
            &SolveConfig {
                horizon: Some(2),
                ..tight()
            },
        )
        .pmax();
        assert!((got2 - want).abs() < 1e-12, "q={q}: {got2} vs {want}");
    }
}

#[test]
fn temporal3_has_the_hand_computed_value() {
    // Per block, the only risky step is the place while the human is away: it succeeds
    // with 0.4 * 0.9 = 0.36, the human returns (violating the safety clause while the robot
    // holds the block) with 0.6, and the failed place (0.04) repeats. Three blocks:
    // (0.36 / 0.96)^3 = 0.375^3.
    let sc = common::load("temporal3");
    let sol = run(&sc, &tight());
    assert!(
        (sol.pmax() - 0.375f64.powi(3)).abs() < 1e-9,
        "{}",
        sol.pmax()
    );
}

#[test]
fn fig6_first_step_values() {
    // arch3 with horizon 1: no single step completes the arch except the human putting
    // blue on top (0.2 under any robot action).
    let sc = common::load("arch3");
    let got = run(
        &sc,
        &SolveConfig {
            horizon: Some(1),
            ..tight()
        },
    )
    .pmax();
    assert!((got - 0.2).abs() < 1e-12, "{got}");
}

#[test]
fn every_bundled_scenario_policy_achieves_the_value_and_methods_agree() {
    for f in common::bundled() {
        let sc = probsynth::scenario::load(&f).unwrap();
        let gs = run(
            &sc,
            &SolveConfig {
                epsilon: 1e-10,
                ..SolveConfig::default()
            },
        );
        let jac = run(
            &sc,
            &SolveConfig {
                epsilon: 1e-10,
                method: ViMethod::Jacobi,
                ..SolveConfig::default()
            },
        );
        assert!(
            (gs.pmax() - jac.pmax()).abs() < 1e-6,
            "{}: GS {} vs Jacobi {}",
            sc.name,
            gs.pmax(),
            jac.pmax()
        );
        let p = gs.policy.as_ref().unwrap();
        let eval =
            policy::evaluate(&gs.product.matrix, &gs.product.target, p, 0, 10_000_000).unwrap();
        assert!(
            (eval.values[0] - gs.pmax()).abs() < 1e-6,
            "{}: policy {} vs Pmax {}",
            sc.name,
            eval.values[0],
            gs.pmax()
        );
        // The policy is optimal everywhere it is used, not only at the start.
        for s in 0..gs.product.num_states() {
            if eval.reachable[s] {
                assert!(
                    eval.values[s] >= gs.values[s] - 1e-6,
                    "{}: state {s}",
                    sc.name
                );
            }
        }
        // Prob0/Prob1 agree with the values.
        for s in 0..gs.product.num_states() {
            if gs.prob1[s] {
                assert_eq!(gs.values[s], 1.0);
            }
            if gs.prob0[s] {
                assert_eq!(gs.values[s], 0.0);
            }
        }
    }
}

#[test]
fn bounded_values_increase_towards_pmax() {
    for name in ["compound5", "temporal3", "blocks4"] {
        let sc = common::load(name);
        let pmax = run(&sc, &tight()).pmax();
        let mut last = 0.0;
        for k in [0u64, 1, 2, 4, 8, 16, 32, 64, 128, 256, 512] {
            let v = run(
                &sc,
                &SolveConfig {
                    horizon: Some(k),
                    ..tight()
                },
            )
            .pmax();
            assert!(v >= last - 1e-12, "{name}: K={k} gives {v} < {last}");
            assert!(v <= pmax + 1e-9, "{name}: K={k} gives {v} > Pmax {pmax}");
            last = v;
        }
        let far = run(
            &sc,
            &SolveConfig {
                horizon: Some(4000),
                ..tight()
            },
        )
        .pmax();
        assert!(
            (far - pmax).abs() < 1e-4,
            "{name}: K=4000 gives {far}, Pmax {pmax}"
        );
    }
}

#[test]
fn the_iteration_bound_ends_with_an_error() {
    let sc = common::load("temporal3");
    let dfa = Dfa::from_formula(&sc.task.formula, &DfaLimits::default()).unwrap();
    let cfg = SolveConfig {
        epsilon: 1e-12,
        max_iterations: 5,
        ..SolveConfig::default()
    };
    let e = solve(
        &sc.domain,
        &sc.task.resolved,
        &dfa,
        &cfg,
        &Limits::default(),
        &Silent,
    )
    .unwrap_err();
    assert!(
        e.is_limit() && e.to_string().contains("--max-iterations"),
        "{e}"
    );
}

#[test]
fn simulation_intervals_contain_pmax() {
    for (name, runs) in [
        ("arch3", 2000u64),
        ("temporal3", 20000),
        ("compound5", 20000),
    ] {
        let sc = common::load(name);
        let dfa = Dfa::from_formula(&sc.task.formula, &DfaLimits::default()).unwrap();
        let sol = run(&sc, &tight());
        let table = sol.policy_table(&sc.name, &sc.domain, &dfa, false);
        let out = probsynth::simulate::simulate(
            &sc.domain,
            &sc.task.resolved,
            &dfa,
            &table,
            probsynth::simulate::Runs {
                runs,
                seed: 42,
                max_steps: 100_000,
            },
            &Silent,
        )
        .unwrap();
        assert!(
            out.ci_low <= sol.pmax() && sol.pmax() <= out.ci_high,
            "{name}: {out:?} vs {}",
            sol.pmax()
        );
        assert_eq!(out.unfinished, 0);
    }
}

#[test]
fn the_policy_file_is_closed_under_the_policy() {
    let sc = common::load("compound5");
    let dfa = Dfa::from_formula(&sc.task.formula, &DfaLimits::default()).unwrap();
    let sol = run(&sc, &tight());
    let table = sol.policy_table(&sc.name, &sc.domain, &dfa, false);
    let back =
        probsynth::policy::PolicyTable::from_json(&serde_json::to_string(&table).unwrap()).unwrap();
    assert_eq!(back.entries, table.entries);
    back.check_matches(&sc.domain, &dfa).unwrap();
    let d = &sc.domain;
    for e in &back.entries {
        let s = d.parse_state(&e.state).unwrap();
        if e.target {
            assert!(e.action.is_none() && dfa.accepting[e.dfa]);
            continue;
        }
        let a = back.action(d, e, &s).unwrap();
        assert!(
            d.robot_actions(&s).contains(&a),
            "{} not enabled in {}",
            d.show_action(a),
            e.state
        );
        for (t, _) in d.transition(&s, a) {
            let q = dfa.step(e.dfa, d.label_bits(&t, &sc.task.resolved));
            assert!(
                back.lookup(d, &t, q).is_some(),
                "successor {} (q {q}) missing",
                d.show_state(&t)
            );
        }
    }
}

/// The exporter's product (its states alone, each row made again from the MDP as it is
/// written) is the product the engine solves: the same states in the same order, the same
/// targets, and row by row the same choices (by MDP choice), successors and probabilities,
/// on every bundled scenario.
#[test]
fn the_streamed_product_rows_are_the_stored_ones() {
    use probsynth::explicit::{build_product, explore, letters, product_states};
    for path in common::bundled() {
        let sc = probsynth::scenario::load(&path).unwrap();
        let dfa = Dfa::from_formula(&sc.task.formula, &DfaLimits::default()).unwrap();
        let mdp = explore(&sc.domain, &Limits::default(), &Silent).unwrap();
        let l = letters(&sc.domain, &mdp, &sc.task.resolved);
        let stored = build_product(&mdp, &l, &dfa, &Limits::default(), &Silent).unwrap();
        let streamed = product_states(&mdp, &l, &dfa, &Limits::default(), &Silent).unwrap();
        assert_eq!(stored.states, streamed.states, "{}", sc.name);
        assert_eq!(stored.target, streamed.target, "{}", sc.name);
        for s in 0..stored.num_states() {
            let mut want = Vec::new();
            for c in stored.matrix.choices(s) {
                for (t, p) in stored.matrix.entries(c) {
                    want.push((stored.choice_mdp[c] as usize, t as u32, p.to_bits()));
                }
            }
            let mut got = Vec::new();
            streamed.row(&mdp, &l, s, &mut |c, t, p| got.push((c, t, p.to_bits())));
            assert_eq!(want, got, "{} state {s}", sc.name);
        }
    }
}

/// The explored MDP numbers each human result once for all actions of a state and merges
/// outcomes by number; its rows must be Eq. 1 as `Domain::transition` computes it on
/// states, entry for entry and to the bit, in every bundled scenario and in the guide's
/// example with human positions, failures that drop the object and `wait` (with `noop` 0.6,
/// 0 and 1).
#[test]
fn the_explored_rows_are_eq1_on_states() {
    let example =
        std::fs::read_to_string(common::root().join("docs/guide/examples/handover.toml")).unwrap();
    let mut scenarios: Vec<Scenario> = common::bundled()
        .iter()
        .map(|p| probsynth::scenario::load(p).unwrap())
        .collect();
    for noop in ["0.6", "0.0", "1.0"] {
        scenarios.push(common::parse(
            &example.replace("noop = 0.6", &format!("noop = {noop}")),
        ));
    }
    for sc in &scenarios {
        let d = &sc.domain;
        let m = probsynth::explicit::explore(d, &Limits::default(), &Silent).unwrap();
        let mut rows = 0;
        for (i, s) in m.states.iter().enumerate() {
            let actions = d.robot_actions(s);
            assert_eq!(m.choices(i).len(), actions.len(), "{}", sc.name);
            for (c, a) in m.choices(i).zip(actions) {
                assert_eq!(m.choice_action[c], a);
                let row: Vec<(probsynth::domain::State, f64)> = m
                    .transitions(c)
                    .map(|(t, p)| (m.states[t].clone(), p))
                    .collect();
                assert_eq!(row, d.transition(s, a), "{}: {s:?}, {a:?}", sc.name);
                rows += 1;
            }
        }
        assert!(rows > 0, "{}", sc.name);
    }
}
