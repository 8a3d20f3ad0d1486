//! Saturation (issue 30): large counts of interventions and long horizons answer at once.
//! The values are derived by hand in the headers of `specs/games/handoff.toml` and
//! `specs/games/ladder.toml`; the answers read off a saturated smaller game are checked
//! against the engines run directly (no probing) at the larger K, and against runs at the
//! saturation point plus 1 and plus 5.

mod common;

use probsynth::config::{Limits, SolveConfig};
use probsynth::dfa::{Dfa, DfaLimits};
use probsynth::explicit::game::{solve_game, GameConfig};
use probsynth::explicit::sgame::solve_stochastic_game;
use probsynth::progress::Silent;
use serde_json::Value;

fn report(args: &[&str]) -> Value {
    let mut a = args.to_vec();
    a.extend(["--json", "-q"]);
    let out = common::run_ok(&a);
    serde_json::from_slice(&out.stdout).unwrap()
}

fn bounds(r: &Value) -> (f64, f64) {
    let b = r["pmax_bounds"].as_array().unwrap();
    (b[0].as_f64().unwrap(), b[1].as_f64().unwrap())
}

fn game_args<'a>(human: &'a str, k: &'a str, failures: bool, engine: &'a str) -> Vec<&'a str> {
    let mut a = vec![
        "synth",
        "specs/games/handoff.toml",
        "--human",
        human,
        "--max-interventions",
        k,
        "--engine",
        engine,
    ];
    if failures {
        a.push("--adversarial-failures");
    }
    a
}

#[test]
fn the_stochastic_game_saturates_where_its_header_says_and_any_larger_k_has_its_answer() {
    // (failures, saturated_at, the exact Pmaxmin_K there, nodes as a function of K).
    type Case = (bool, u64, f64, fn(u64) -> u64);
    let cases: [Case; 2] = [
        (false, 2, 0.9, |k| 6 + 3 * k),
        (true, 3, 0.0, |k| 6 * (k + 1)),
    ];
    for (failures, sat, exact, nodes) in cases {
        for engine in ["explicit", "symbolic"] {
            for k in [sat, sat + 1, sat + 5, 20, 1_000_000, u64::from(u32::MAX)] {
                let ks = k.to_string();
                let r = report(&game_args("stochastic-adversarial", &ks, failures, engine));
                let what = format!("handoff failures={failures} {engine} K={k}");
                let (lo, hi) = bounds(&r);
                assert!(
                    lo <= exact + 1e-12 && exact <= hi + 1e-12 && hi - lo <= 2e-6,
                    "{what}: [{lo}, {hi}] vs {exact}"
                );
                // The same answer as at the saturation point itself.
                let at = report(&game_args(
                    "stochastic-adversarial",
                    &sat.to_string(),
                    failures,
                    engine,
                ));
                let (slo, shi) = bounds(&at);
                assert!(
                    (lo - slo).abs() <= 1e-9 && (hi - shi).abs() <= 1e-9,
                    "{what}: [{lo}, {hi}] vs K = {sat}'s [{slo}, {shi}]"
                );
                assert_eq!(
                    r["saturated_at"].as_u64(),
                    Some(sat),
                    "{what}: saturated_at"
                );
                assert_eq!(
                    r["product_states"].as_u64(),
                    Some(nodes(k)),
                    "{what}: the nodes of the game with K"
                );
                // Runs up to K = 8 are direct; beyond, the answer is read off K = 8.
                let with = r["solved_with"].as_u64();
                assert_eq!(with, (k > 8).then_some(8), "{what}: solved_with");
            }
        }
    }
}

#[test]
fn a_probed_answer_equals_the_engine_run_directly_at_that_k() {
    let sc = probsynth::scenario::load(&common::root().join("specs/games/handoff.toml")).unwrap();
    let dfa = Dfa::from_formula(&sc.task.formula, &DfaLimits::default()).unwrap();
    for failures in [false, true] {
        let k = 23u32;
        let game = GameConfig {
            max_interventions: k,
            adversarial_failures: failures,
        };
        let direct = solve_stochastic_game(
            &sc.domain,
            &sc.task.resolved,
            &dfa,
            game,
            &SolveConfig::default(),
            &Limits::default(),
            &Silent,
        )
        .unwrap();
        let ks = k.to_string();
        for engine in ["explicit", "symbolic"] {
            let what = format!("failures={failures} {engine}");
            let r = report(&game_args("stochastic-adversarial", &ks, failures, engine));
            assert_eq!(r["solved_with"].as_u64(), Some(8), "{what}: probed");
            let (lo, hi) = bounds(&r);
            let (dlo, dhi) = direct.bounds();
            assert!(
                (lo - dlo).abs() <= 1e-9 && (hi - dhi).abs() <= 1e-9,
                "{what}: [{lo}, {hi}] vs the direct game's [{dlo}, {dhi}]"
            );
            assert_eq!(
                r["product_states"].as_u64(),
                Some(direct.arena.nodes.len() as u64),
                "{what}: nodes"
            );
            // The reactive game likewise.
            let r = report(&game_args("adversarial", &ks, failures, engine));
            let g = solve_game(
                &sc.domain,
                &sc.task.resolved,
                &dfa,
                game,
                &Limits::default(),
                &Silent,
            )
            .unwrap();
            assert_eq!(r["realizable"].as_bool(), Some(g.realizable()), "{what}");
            assert_eq!(
                r["product_states"].as_u64(),
                Some(g.nodes.len() as u64),
                "{what}: game states"
            );
            assert_eq!(
                r["winning_states"].as_u64(),
                Some(g.winning_states() as u64),
                "{what}: winning states"
            );
            assert_eq!(r["saturated_at"].as_u64(), Some(2), "{what}: saturated_at");
        }
    }
}

#[test]
fn ladder_saturates_as_its_header_derives() {
    for engine in ["explicit", "symbolic"] {
        for human in ["adversarial", "stochastic-adversarial"] {
            for (k, sat) in [
                (1u64, None),
                (2, None),
                (3, Some(3)),
                (9, Some(3)),
                (4_000_000_000, Some(3)),
            ] {
                let ks = k.to_string();
                let r = report(&[
                    "synth",
                    "specs/games/ladder.toml",
                    "--human",
                    human,
                    "--max-interventions",
                    &ks,
                    "--engine",
                    engine,
                ]);
                let what = format!("ladder {engine} {human} K={k}");
                assert_eq!(bounds(&r), (1.0, 1.0), "{what}");
                assert_eq!(r["saturated_at"].as_u64(), sat, "{what}: saturated_at");
                assert_eq!(r["product_states"].as_u64(), Some(4), "{what}: nodes");
            }
        }
    }
}

#[test]
fn a_saturated_horizon_is_every_longer_horizons_answer() {
    // ladder: saturated at 2 by its header, value 1.
    let runs: [&[&str]; 4] = [
        &["--engine", "explicit"],
        &["--solver", "sparse", "--encoding", "object"],
        &["--solver", "hybrid", "--encoding", "object"],
        &["--solver", "add", "--encoding", "object"],
    ];
    for extra in runs {
        let mut a = vec!["synth", "specs/games/ladder.toml", "--horizon", "100000000"];
        a.extend_from_slice(extra);
        let r = report(&a);
        assert_eq!(r["pmax"].as_f64(), Some(1.0), "ladder {extra:?}");
        assert_eq!(r["saturated_at"].as_u64(), Some(2), "ladder {extra:?}");
        // blocks3 with a horizon of 10^8 ends where its values stop changing, and that
        // horizon, one more step and five more give the same value to the last bit.
        let mut a = vec!["synth", "specs/blocks3.toml", "--horizon", "100000000"];
        a.extend_from_slice(extra);
        let r = report(&a);
        let t = r["saturated_at"].as_u64().expect("blocks3 saturates");
        assert!(t < 10_000, "blocks3 {extra:?}: saturated at {t}");
        for h in [t, t + 1, t + 5] {
            let hs = h.to_string();
            let mut a = vec!["synth", "specs/blocks3.toml", "--horizon", &hs];
            a.extend_from_slice(extra);
            let d = report(&a);
            assert_eq!(
                d["pmax"].as_f64(),
                r["pmax"].as_f64(),
                "blocks3 {extra:?}: horizon {h} against 10^8"
            );
        }
    }
}

#[test]
fn compare_lists_pmaxmin_until_saturated_and_plots_it() {
    let dir = std::env::temp_dir().join(format!("probsynth-sat-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let svg = dir.join("pmaxmin.svg");
    let out = common::run_ok(&[
        "compare",
        "specs/games/handoff.toml",
        "--adversarial-failures",
        "--until-saturated",
        "--svg",
        svg.to_str().unwrap(),
        "--json",
        "-q",
    ]);
    let v: Value = serde_json::from_slice(&out.stdout).unwrap();
    let rows = v["pmaxmin"].as_array().unwrap();
    // K = 0..3 by the header: 72/77, 27/77, 0, 0, and saturated at 3.
    let exact = [72.0 / 77.0, 27.0 / 77.0, 0.0, 0.0];
    assert_eq!(rows.len(), exact.len(), "{rows:?}");
    for (row, e) in rows.iter().zip(exact) {
        let b = row["bounds"].as_array().unwrap();
        let (lo, hi) = (b[0].as_f64().unwrap(), b[1].as_f64().unwrap());
        assert!(lo <= e + 1e-12 && e <= hi + 1e-12, "{row}");
    }
    assert_eq!(v["pmaxmin_saturated_at"].as_u64(), Some(3));
    let text = std::fs::read_to_string(&svg).unwrap();
    assert!(
        text.contains("<svg") && text.contains("Pmaxmin_K"),
        "the plot"
    );
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn max_memory_is_parsed_and_checked() {
    let out = common::run(&[
        "synth",
        "specs/blocks3.toml",
        "--human",
        "adversarial",
        "--max-memory",
        "12X",
    ]);
    assert!(!out.status.success(), "a usage error");
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(stderr.contains("K, M, G or T"), "{stderr}");
}

#[test]
fn game_policies_answer_by_the_interventions_left() {
    let dir = std::env::temp_dir().join(format!("probsynth-sat-pol-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("handoff-game.json");
    let f = file.to_str().unwrap();
    // K = 2 with failures: the value at G (b held) is 72/77 with 0 left, 27/77 with 1,
    // 0 with 2 (the header's derivation).
    common::run_ok(&[
        "synth",
        "specs/games/handoff.toml",
        "--human",
        "stochastic-adversarial",
        "--max-interventions",
        "2",
        "--adversarial-failures",
        "--policy",
        f,
        "-q",
    ]);
    let value_at = |left: Option<&str>| -> f64 {
        let mut a = vec![
            "policy",
            "specs/games/handoff.toml",
            "--policy",
            f,
            "--state",
            "b=gripper",
            "--json",
            "-q",
        ];
        if let Some(k) = left {
            a.extend(["--interventions", k]);
        }
        let out = common::run_ok(&a);
        let v: Value = serde_json::from_slice(&out.stdout).unwrap();
        v["value"].as_f64().unwrap()
    };
    let close = |a: f64, b: f64| (a - b).abs() < 1e-6;
    assert!(
        close(value_at(Some("0")), 72.0 / 77.0),
        "{}",
        value_at(Some("0"))
    );
    assert!(
        close(value_at(Some("1")), 27.0 / 77.0),
        "{}",
        value_at(Some("1"))
    );
    assert!(close(value_at(Some("2")), 0.0));
    // Without a count: the run's start, 2 left.
    assert!(close(value_at(None), 0.0));
    // `serve` likewise, the count set by a line of its own.
    let out = common::run_stdin(
        &["serve", "specs/games/handoff.toml", "--policy", f, "-q"],
        b"interventions 1\nb=gripper\nreset\ninterventions 0\nb=gripper\nreset\nintervened\nb=gripper\ninterventions x\n",
    );
    let lines: Vec<Value> = String::from_utf8(out.stdout)
        .unwrap()
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    let values: Vec<f64> = lines.iter().filter_map(|l| l["value"].as_f64()).collect();
    // The third: the run starts with 2 left, the adversary spends one: 1 left.
    assert_eq!(values.len(), 3, "{lines:?}");
    assert!(
        close(values[0], 27.0 / 77.0)
            && close(values[1], 72.0 / 77.0)
            && close(values[2], 27.0 / 77.0),
        "{values:?}"
    );
    assert!(lines.last().unwrap()["error"].is_string(), "{lines:?}");
    // A saturated table: counts from the saturated layer up read that layer.
    let sat = dir.join("handoff-sat.json");
    common::run_ok(&[
        "synth",
        "specs/games/handoff.toml",
        "--human",
        "stochastic-adversarial",
        "--max-interventions",
        "1000000",
        "--adversarial-failures",
        "--policy",
        sat.to_str().unwrap(),
        "-q",
    ]);
    for k in ["0", "1", "500", "1000000"] {
        let out = common::run_ok(&[
            "policy",
            "specs/games/handoff.toml",
            "--policy",
            sat.to_str().unwrap(),
            "--state",
            "b=gripper",
            "--interventions",
            k,
            "--json",
            "-q",
        ]);
        let v: Value = serde_json::from_slice(&out.stdout).unwrap();
        let want = match k {
            "0" => 72.0 / 77.0,
            "1" => 27.0 / 77.0,
            _ => 0.0,
        };
        assert!(close(v["value"].as_f64().unwrap(), want), "K left {k}: {v}");
    }
    // An MDP's policy has no counts.
    let mdp = dir.join("handoff-mdp.json");
    common::run_ok(&[
        "synth",
        "specs/games/handoff.toml",
        "--policy",
        mdp.to_str().unwrap(),
        "-q",
    ]);
    let out = common::run(&[
        "policy",
        "specs/games/handoff.toml",
        "--policy",
        mdp.to_str().unwrap(),
        "--state",
        "b=gripper",
        "--interventions",
        "1",
    ]);
    common::assert_user_error(&out, &["--interventions", "MDP"], "MDP table with a count");
    std::fs::remove_dir_all(&dir).ok();
}
