//! Reactive synthesis (issue: reactive baseline): the symbolic game against the explicit
//! one on every bundled scenario, every encoding and K = 0..3; known answers; the winning
//! strategy played against every adversary choice.

mod common;

use std::collections::HashSet;

use probsynth::config::Limits;
use probsynth::dfa::{Dfa, DfaLimits};
use probsynth::encoding::EncodingKind;
use probsynth::explicit::game::{solve_game, strategy_wins, GameConfig, GameSolution};
use probsynth::progress::Silent;
use probsynth::scenario::Scenario;
use probsynth::symbolic::game::{solve_game as solve_sym, SymbolicGame};
use probsynth::symbolic::SymbolicConfig;

fn explicit(sc: &Scenario, dfa: &Dfa, cfg: GameConfig) -> GameSolution {
    solve_game(
        &sc.domain,
        &sc.task.resolved,
        dfa,
        cfg,
        &Limits::default(),
        &Silent,
    )
    .unwrap()
}

fn symbolic(sc: &Scenario, dfa: &Dfa, enc: EncodingKind, cfg: GameConfig) -> SymbolicGame {
    solve_sym(
        sc,
        dfa,
        &SymbolicConfig::new(enc),
        cfg,
        &Limits::default(),
        &Silent,
    )
    .unwrap_or_else(|e| panic!("{} {enc:?}: {e}", sc.name))
}

/// The symbolic strategy played on the explicit game graph against every adversary choice.
fn symbolic_strategy_wins(sc: &Scenario, g: &GameSolution, sym: &SymbolicGame) -> bool {
    strategy_wins(g, &|v| {
        let n = &g.nodes[v];
        let e = sym.lookup(&sc.domain, &n.state, n.q as usize, n.left)?;
        probsynth::policy::concrete_action(&sc.domain, sym.mdp.classes.as_ref(), &e, &n.state)
    })
}

fn check(name: &str) {
    let sc = common::load(name);
    let dfa = Dfa::from_formula(&sc.task.formula, &DfaLimits::default()).unwrap();
    for k in 0..=3 {
        for adversarial_failures in [false, true] {
            if adversarial_failures && k != 1 {
                continue;
            }
            let cfg = GameConfig {
                max_interventions: k,
                adversarial_failures,
            };
            let ex = explicit(&sc, &dfa, cfg);
            assert!(
                strategy_wins(&ex, &|v| ex.strategy[v]) == ex.realizable(),
                "{name} K={k}: explicit strategy"
            );
            for enc in [
                EncodingKind::Integer,
                EncodingKind::Object,
                EncodingKind::Location,
                EncodingKind::Occupancy,
                EncodingKind::Class,
            ] {
                if enc == EncodingKind::Occupancy && sc.occupancy_allowed().is_err() {
                    continue;
                }
                let what = format!("{name} K={k} failures={adversarial_failures} {enc:?}");
                let sym = symbolic(&sc, &dfa, enc, cfg);
                assert_eq!(sym.realizable, ex.realizable(), "{what}: realizability");
                if matches!(enc, EncodingKind::Occupancy | EncodingKind::Class) {
                    let part = match enc {
                        EncodingKind::Class => sc.classes().0,
                        _ => probsynth::domain::Classes::one(sc.domain.num_objects()),
                    };
                    let canonical = |s: &probsynth::domain::State| sc.domain.canonical_in(s, &part);
                    let classes: HashSet<_> = ex
                        .nodes
                        .iter()
                        .map(|n| (canonical(&n.state), n.q, n.left))
                        .collect();
                    let win: HashSet<_> = ex
                        .nodes
                        .iter()
                        .zip(&ex.winning)
                        .filter(|(_, &w)| w)
                        .map(|(n, _)| (canonical(&n.state), n.q, n.left))
                        .collect();
                    assert_eq!(
                        sym.game_states,
                        classes.len() as u128,
                        "{what}: quotient game states"
                    );
                    assert_eq!(
                        sym.winning_states,
                        win.len() as u128,
                        "{what}: quotient winning states"
                    );
                } else {
                    assert_eq!(
                        sym.game_states,
                        ex.nodes.len() as u128,
                        "{what}: game states"
                    );
                    assert_eq!(
                        sym.winning_states,
                        ex.winning_states() as u128,
                        "{what}: winning states"
                    );
                    assert_eq!(sym.iterations, ex.iterations, "{what}: attractor layers");
                }
                if sym.realizable && ex.nodes.len() < 20_000 {
                    assert!(
                        symbolic_strategy_wins(&sc, &ex, &sym),
                        "{what}: the symbolic strategy loses a play"
                    );
                }
            }
        }
    }
}

#[test]
fn arch3_blocks3_blocks4() {
    check("arch3");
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

fn tiny(task: &str, success: f64) -> Scenario {
    common::parse(&format!(
        "[domain]\nlocations = [\"a\", \"b\"]\nobjects = [{{ name = \"o\", at = \"a\" }}]\n[robot]\nsuccess = {success}\n[human]\nnoop = 0.5\n[task]\nltlf = \"{task}\"\n"
    ))
}

#[test]
fn known_answers() {
    let k0 = GameConfig {
        max_interventions: 0,
        adversarial_failures: false,
    };
    // K = 0 with actions that cannot fail: realizable exactly when the task is reachable.
    for (task, reachable) in [
        ("F at(o, b)", true),
        ("F (at(o, a) & at(o, b))", false),
        ("F holding(o)", true),
        ("F false", false),
    ] {
        let sc = tiny(task, 1.0);
        let dfa = Dfa::from_formula(&sc.task.formula, &DfaLimits::default()).unwrap();
        assert_eq!(explicit(&sc, &dfa, k0).realizable(), reachable, "{task}");
        assert_eq!(
            symbolic(&sc, &dfa, EncodingKind::Object, k0).realizable,
            reachable,
            "{task}"
        );
    }
    // One intervention always spoils the task: the human takes the block to else at once.
    let sc = tiny("F at(o, b) & G !at(o, else)", 1.0);
    let dfa = Dfa::from_formula(&sc.task.formula, &DfaLimits::default()).unwrap();
    assert!(explicit(&sc, &dfa, k0).realizable());
    for k in 1..=3 {
        let cfg = GameConfig {
            max_interventions: k,
            adversarial_failures: false,
        };
        assert!(!explicit(&sc, &dfa, cfg).realizable(), "K={k}");
        for enc in [
            EncodingKind::Object,
            EncodingKind::Location,
            EncodingKind::Integer,
        ] {
            assert!(!symbolic(&sc, &dfa, enc, cfg).realizable, "K={k} {enc:?}");
        }
    }
    // With adversarial failures, a pick that can fail keeps the robot from ever being sure.
    let sc = tiny("F at(o, b)", 0.9);
    let dfa = Dfa::from_formula(&sc.task.formula, &DfaLimits::default()).unwrap();
    let cfg = GameConfig {
        max_interventions: 0,
        adversarial_failures: true,
    };
    assert!(!explicit(&sc, &dfa, cfg).realizable());
    assert!(!symbolic(&sc, &dfa, EncodingKind::Object, cfg).realizable);
}

#[test]
fn compare_reports_the_fig7_situation() {
    let out = common::run(&[
        "compare",
        "specs/compound5.toml",
        "--max-interventions",
        "1",
        "--json",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["realizable"], false);
    assert!(v["pmax"].as_f64().unwrap() > 0.0);
    assert!(v["verdict"].as_str().unwrap().contains("Fig. 7"), "{v}");
    let out = common::run(&[
        "synth",
        "specs/arch3.toml",
        "--encoding",
        "object",
        "--human",
        "adversarial",
        "--max-interventions",
        "2",
        "--json",
    ]);
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["realizable"], true);
    assert_eq!(v["winning_states"], 120);
    // The strategy file has the policy format with the interventions left.
    let pf = std::env::temp_dir().join(format!("probsynth-strategy-{}.json", std::process::id()));
    for engine in ["symbolic", "explicit"] {
        let out = common::run(&[
            "synth",
            "specs/blocks4.toml",
            "--human",
            "adversarial",
            "--max-interventions",
            "1",
            "--engine",
            engine,
            "--policy",
            pf.to_str().unwrap(),
        ]);
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let t = probsynth::policy::PolicyTable::from_json(&std::fs::read_to_string(&pf).unwrap())
            .unwrap();
        assert_eq!(t.entries[0].interventions, Some(1), "{engine}");
        assert!(
            t.entries.iter().all(|e| e.target || e.action.is_some()),
            "{engine}"
        );
    }
    std::fs::remove_file(pf).ok();
}

#[test]
fn repro_has_a_reactive_column_per_bound() {
    let dir = std::env::temp_dir().join(format!("probsynth-repro-reactive-{}", std::process::id()));
    let out = common::run(&[
        "repro",
        "--scenarios",
        "blocks3",
        "--encodings",
        "object",
        "--engines",
        "symbolic",
        "--reactive",
        "1,3",
        "-o",
        dir.to_str().unwrap(),
        "--quiet",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let table = std::fs::read_to_string(dir.join("table1.md")).unwrap();
    assert!(
        table.contains("| Time Reactive-k1 |") && table.contains("| Time Reactive-k3 |"),
        "{table}"
    );
    std::fs::remove_dir_all(dir).ok();
}

/// The game's moves kept apart with early quantification (the default) against their
/// conjunction with the DFA's and the counter's step (`--relation monolithic`): the same
/// reachable and winning states, the same realizability and the same strategy table, on
/// every bundled scenario under `object` and `class`, K = 0..2, failures adversarial or not.
#[test]
fn partitioned_and_monolithic_games_agree() {
    use probsynth::config::Relation;
    for path in common::bundled() {
        let sc = probsynth::scenario::load(&path).unwrap();
        let dfa = Dfa::from_formula(&sc.task.formula, &DfaLimits::default()).unwrap();
        for enc in [EncodingKind::Object, EncodingKind::Class] {
            for (k, adversarial_failures) in [(0, false), (1, false), (1, true), (2, false)] {
                let gcfg = GameConfig {
                    max_interventions: k,
                    adversarial_failures,
                };
                let run = |relation| {
                    let mut cfg = SymbolicConfig::new(enc);
                    cfg.relation = relation;
                    solve_sym(&sc, &dfa, &cfg, gcfg, &Limits::default(), &Silent).unwrap()
                };
                let (p, m) = (run(Relation::Partitioned), run(Relation::Monolithic));
                let what = format!("{} {enc:?} k={k} failures={adversarial_failures}", sc.name);
                assert_eq!(p.realizable, m.realizable, "{what}");
                assert_eq!(p.game_states, m.game_states, "{what}");
                assert_eq!(p.winning_states, m.winning_states, "{what}");
                assert_eq!(p.iterations, m.iterations, "{what}");
                let t = |g: &SymbolicGame| {
                    g.strategy_table(&sc.name, &sc.domain, &dfa, 1 << 20)
                        .unwrap()
                };
                assert!(t(&p) == t(&m), "{what}: strategy tables differ");
            }
        }
    }
}
