//! The stochastic game (issue 14): a probabilistic human who may turn adversarial up to K
//! times. Hand-computed values on `specs/games/handoff.toml`; on every bundled scenario
//! `Pmaxmin_0` equals the MDP's `Pmax`, `Pmaxmin_K` does not grow with K, and both
//! strategies fixed give a chain (solved by the MDP's code) whose value lies in the
//! reported bounds; the symbolic engine agrees with the explicit one (bounds, arena size,
//! strategy table) under every encoding; the CLI's policy file and errors.

mod common;

use probsynth::config::{Limits, SolveConfig};
use probsynth::dfa::{Dfa, DfaLimits};
use probsynth::explicit::game::GameConfig;
use probsynth::explicit::sgame::{evaluate_strategies, solve_stochastic_game};
use probsynth::progress::Silent;
use probsynth::scenario::Scenario;

/// A symbolic run: encoding, monolithic relation, streamed solver.
type Run = (probsynth::encoding::EncodingKind, bool, bool);

fn game(sc: &Scenario, k: u32, adversarial_failures: bool) -> (f64, f64, (f64, f64)) {
    let dfa = Dfa::from_formula(&sc.task.formula, &DfaLimits::default()).unwrap();
    let cfg = SolveConfig::default();
    let g = solve_stochastic_game(
        &sc.domain,
        &sc.task.resolved,
        &dfa,
        GameConfig {
            max_interventions: k,
            adversarial_failures,
        },
        &cfg,
        &Limits::default(),
        &Silent,
    )
    .unwrap();
    let (lo, hi) = g.bounds();
    let chain = evaluate_strategies(&g, &cfg, &Limits::default()).unwrap();
    (lo, hi, chain)
}

fn handoff() -> Scenario {
    probsynth::scenario::load(&common::root().join("specs/games/handoff.toml")).unwrap()
}

#[test]
fn handoff_has_the_values_derived_in_its_header() {
    let sc = handoff();
    // (K, adversarial failures, exact value), derived in the scenario's header.
    let cases = [
        (0, false, 72.0 / 77.0),
        (0, true, 72.0 / 77.0),
        (1, false, 0.9),
        (1, true, 27.0 / 77.0),
        (2, false, 0.9),
        (2, true, 0.0),
    ];
    for (k, af, exact) in cases {
        let (lo, hi, (clo, chi)) = game(&sc, k, af);
        assert!(
            lo <= exact + 1e-12 && exact <= hi + 1e-12 && hi - lo <= 2e-6,
            "K = {k}, failures {af}: bounds [{lo}, {hi}] vs exact {exact}"
        );
        assert!(
            clo <= exact + 1e-9 && exact <= chi + 1e-6,
            "K = {k}, failures {af}: the strategies' chain [{clo}, {chi}] vs exact {exact}"
        );
    }
}

#[test]
fn every_bundled_scenario_k0_is_pmax_and_values_fall_with_k() {
    for path in common::bundled() {
        let sc = probsynth::scenario::load(&path).unwrap();
        let dfa = Dfa::from_formula(&sc.task.formula, &DfaLimits::default()).unwrap();
        let mdp = probsynth::explicit::solve(
            &sc.domain,
            &sc.task.resolved,
            &dfa,
            &SolveConfig::default(),
            &Limits::default(),
            &Silent,
        )
        .unwrap();
        let (plo, phi) = mdp.bounds().unwrap();
        let mut prev = (plo, phi);
        for k in 0..=3 {
            let (lo, hi, (clo, chi)) = game(&sc, k, false);
            let name = &sc.name;
            assert!(lo <= hi + 1e-12, "{name} K = {k}: bounds [{lo}, {hi}]");
            if k == 0 {
                assert!(
                    lo <= phi + 1e-9 && plo <= hi + 1e-9,
                    "{name}: Pmaxmin_0 [{lo}, {hi}] vs Pmax [{plo}, {phi}]"
                );
            }
            assert!(
                lo <= prev.1 + 1e-9,
                "{name}: Pmaxmin_{k} >= {lo} above Pmaxmin_{} <= {}",
                k.saturating_sub(1),
                prev.1
            );
            // The strategies achieve the value: the chain's bounds meet the game's.
            assert!(
                clo <= hi + 1e-9 && lo <= chi + 1e-6 && chi - clo <= 1e-5,
                "{name} K = {k}: chain [{clo}, {chi}] vs game [{lo}, {hi}]"
            );
            prev = (lo, hi);
        }
    }
}

#[test]
fn the_cli_writes_both_strategies_and_refuses_what_it_cannot_do() {
    let dir = std::env::temp_dir().join(format!("probsynth-sgame-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let policy = dir.join("p.json");
    let out = common::run_ok(&[
        "synth",
        "specs/games/handoff.toml",
        "--engine",
        "explicit",
        "--human",
        "stochastic-adversarial",
        "--max-interventions",
        "1",
        "--adversarial-failures",
        "--json",
        "--quiet",
        "--policy",
        policy.to_str().unwrap(),
    ]);
    let r: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let b = r["pmax_bounds"].as_array().unwrap();
    let exact = 27.0 / 77.0;
    assert!(b[0].as_f64().unwrap() <= exact + 1e-12 && exact <= b[1].as_f64().unwrap() + 1e-12);
    assert_eq!(r["max_interventions"], 1);
    let t: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&policy).unwrap()).unwrap();
    let first = &t["entries"][0];
    // Held at K = 1: the robot places, the adversary fails the place.
    assert_eq!(first["state"], "b=gripper");
    assert_eq!(first["interventions"], 1);
    assert_eq!(first["action"], "place(b,goal)");
    assert_eq!(first["adversary"], "fail");
    // In else with no intervention left the robot picks and Eq. 1 decides.
    let e0 = t["entries"]
        .as_array()
        .unwrap()
        .iter()
        .find(|e| e["state"] == "b=else" && e["interventions"] == 0)
        .expect("b in else at K = 0 is reachable");
    assert_eq!(e0["action"], "pick(b)");
    assert!(e0.get("adversary").is_none());
    // The symbolic engine writes the same table (the same nodes, actions, answers and
    // values up to the solvers' tolerance), with the sparse and the streamed solver.
    let key = |e: &serde_json::Value| {
        (
            e["state"].to_string(),
            e["dfa"].to_string(),
            e["interventions"].to_string(),
            e["action"].to_string(),
            e["adversary"].to_string(),
            e["target"].to_string(),
        )
    };
    let sorted = |t: &serde_json::Value| {
        let mut k: Vec<_> = t["entries"].as_array().unwrap().iter().map(key).collect();
        k.sort();
        k
    };
    let sym_policy = dir.join("s.json");
    let symbolic_table = |solver: &str| -> serde_json::Value {
        common::run_ok(&[
            "synth",
            "specs/games/handoff.toml",
            "--human",
            "stochastic-adversarial",
            "--max-interventions",
            "1",
            "--adversarial-failures",
            "--solver",
            solver,
            "--quiet",
            "--policy",
            sym_policy.to_str().unwrap(),
        ]);
        serde_json::from_str(&std::fs::read_to_string(&sym_policy).unwrap()).unwrap()
    };
    let a = sorted(&t);
    let s = symbolic_table("sparse");
    assert_eq!(a, sorted(&s), "explicit and symbolic strategy tables");
    assert_eq!(s["entries"][0]["state"], "b=gripper");
    let h = symbolic_table("hybrid");
    assert_eq!(
        a,
        sorted(&h),
        "explicit and streamed symbolic strategy tables"
    );
    // Refusals: the ADD solver, a horizon.
    let out = common::run(&[
        "synth",
        "specs/games/handoff.toml",
        "--human",
        "stochastic-adversarial",
        "--solver",
        "add",
    ]);
    common::assert_user_error(&out, &["--solver", "sparse", "hybrid"], "game solver");
    let out = common::run(&[
        "synth",
        "specs/games/handoff.toml",
        "--engine",
        "explicit",
        "--human",
        "stochastic-adversarial",
        "--horizon",
        "3",
    ]);
    common::assert_user_error(&out, &["--horizon"], "horizon");
    let _ = std::fs::remove_dir_all(&dir);
}

/// The symbolic engine's game against the explicit engine's on every bundled scenario
/// and K = 0..3: the same number of nodes, overlapping bounds each at most `2 epsilon`
/// wide, the strategies' chain inside them; `Pmaxmin_0` against the symbolic MDP's Pmax.
/// The object encoding everywhere, the other encodings (and the monolithic relation) on
/// the small scenarios, with adversarial failures on some; the sparse and the streamed
/// (hybrid) solver.
#[test]
fn the_symbolic_engine_agrees_with_the_explicit_one() {
    use probsynth::encoding::EncodingKind;
    use probsynth::symbolic::{sgame, SymbolicConfig};
    let cfg = SolveConfig::default();
    let sym = |sc: &Scenario, dfa: &Dfa, (enc, mono, hybrid): Run, g: GameConfig| {
        let mut scfg = SymbolicConfig::new(enc);
        if mono {
            scfg.relation = probsynth::config::Relation::Monolithic;
        }
        scfg.solver = if hybrid {
            probsynth::config::Solver::Hybrid
        } else {
            probsynth::config::Solver::Sparse
        };
        let s = sgame::solve_stochastic_game(sc, dfa, &scfg, g, &cfg, &Limits::default(), &Silent)
            .unwrap_or_else(|e| panic!("{} {enc:?}: {e}", sc.name));
        let chain = probsynth::numeric::layered::evaluate(
            &s.layers,
            &s.layered,
            s.start(),
            &cfg,
            &Limits::default(),
        )
        .unwrap();
        (s.bounds(), s.nodes, chain)
    };
    let mut paths = common::bundled();
    paths.push(common::root().join("specs/games/handoff.toml"));
    for path in paths {
        let sc = probsynth::scenario::load(&path).unwrap();
        let dfa = Dfa::from_formula(&sc.task.formula, &DfaLimits::default()).unwrap();
        let small = sc.domain.num_objects() <= 3;
        for k in 0..=3 {
            for af in [false, true] {
                if af && !small && k != 2 {
                    continue;
                }
                let g = GameConfig {
                    max_interventions: k,
                    adversarial_failures: af,
                };
                let ex = solve_stochastic_game(
                    &sc.domain,
                    &sc.task.resolved,
                    &dfa,
                    g,
                    &cfg,
                    &Limits::default(),
                    &Silent,
                )
                .unwrap();
                let (elo, ehi) = ex.bounds();
                let mut runs = vec![(EncodingKind::Object, false, false)];
                // The streamed solver (its layer 0 is the MDP's hybrid solver, which takes
                // 40,000 sweeps on guarded-tower6: once there).
                if sc.name != "guarded-tower6" || (k == 1 && !af) {
                    runs.push((EncodingKind::Object, false, true));
                }
                if small {
                    runs.extend([
                        (EncodingKind::Location, false, false),
                        (EncodingKind::Location, true, false),
                        (EncodingKind::Integer, false, false),
                        (EncodingKind::Location, false, true),
                    ]);
                }
                for run in runs {
                    let ((lo, hi), nodes, (clo, chi)) = sym(&sc, &dfa, run, g);
                    let what = format!("{} K = {k} failures {af} {run:?}", sc.name);
                    assert_eq!(nodes, ex.arena.nodes.len() as u128, "{what}: nodes");
                    assert!(
                        lo <= ehi + 1e-12
                            && elo <= hi + 1e-12
                            && hi - lo <= 2.0 * cfg.epsilon + 1e-12,
                        "{what}: symbolic [{lo}, {hi}] vs explicit [{elo}, {ehi}]"
                    );
                    assert!(
                        clo <= hi + 1e-9 && lo <= chi + 1e-6,
                        "{what}: chain [{clo}, {chi}] vs game [{lo}, {hi}]"
                    );
                }
            }
        }
        // K = 0 is the symbolic MDP's Pmax (its sparse solver).
        let mdp = probsynth::symbolic::solve(
            &sc,
            &dfa,
            &SymbolicConfig::new(EncodingKind::Object),
            &cfg,
            &Limits::default(),
            &Silent,
        )
        .unwrap();
        let (plo, phi) = mdp.bounds().unwrap();
        let ((lo, hi), _, _) = sym(
            &sc,
            &dfa,
            (EncodingKind::Object, false, false),
            GameConfig {
                max_interventions: 0,
                adversarial_failures: false,
            },
        );
        assert!(
            lo <= phi + 1e-12 && plo <= hi + 1e-12,
            "{}: symbolic Pmaxmin_0 [{lo}, {hi}] vs Pmax [{plo}, {phi}]",
            sc.name
        );
    }
}

/// The quotient encodings solve the quotient game: the same bounds as the explicit game
/// of the concrete scenario (class on every scenario it applies to, occupancy where the
/// task names no object).
#[test]
fn the_quotient_encodings_give_the_concrete_games_value() {
    use probsynth::encoding::EncodingKind;
    use probsynth::symbolic::{sgame, SymbolicConfig};
    let cfg = SolveConfig::default();
    for name in ["temporal3", "diagonal3", "blocks4", "arch3"] {
        let sc = common::load(name);
        let dfa = Dfa::from_formula(&sc.task.formula, &DfaLimits::default()).unwrap();
        for k in [1, 2] {
            let g = GameConfig {
                max_interventions: k,
                adversarial_failures: true,
            };
            let ex = solve_stochastic_game(
                &sc.domain,
                &sc.task.resolved,
                &dfa,
                g,
                &cfg,
                &Limits::default(),
                &Silent,
            )
            .unwrap();
            let (elo, ehi) = ex.bounds();
            for enc in [EncodingKind::Class, EncodingKind::Occupancy] {
                let scfg = SymbolicConfig::new(enc);
                let s = match sgame::solve_stochastic_game(
                    &sc,
                    &dfa,
                    &scfg,
                    g,
                    &cfg,
                    &Limits::default(),
                    &Silent,
                ) {
                    Ok(s) => s,
                    // Occupancy refuses tasks that name an object.
                    Err(probsynth::symbolic::SymbolicError::Unsupported(_))
                        if enc == EncodingKind::Occupancy =>
                    {
                        continue
                    }
                    Err(e) => panic!("{name} {enc:?}: {e}"),
                };
                let (lo, hi) = s.bounds();
                assert!(
                    lo <= ehi + 1e-12 && elo <= hi + 1e-12,
                    "{name} K = {k} {enc:?}: [{lo}, {hi}] vs explicit [{elo}, {ehi}]"
                );
                assert!(s.nodes <= ex.arena.nodes.len() as u128);
            }
        }
    }
}
