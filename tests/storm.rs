//! The PRISM export checked by a real peer: Storm (stormpy) builds the one-step `object`
//! and `location` exports of the bundled scenarios up to blocks5 (and on the small ones
//! also the integer and the three-phase exports), one export of each larger one, and
//! checks `Pmax=? [ F "accept" ]`; its value must equal
//! probsynth's within 1e-6, its world module (all but the DFA) must reach exactly
//! probsynth's MDP states, and the one-step exports must give Storm the same product state
//! for state; so must Storm's value on the product that `export explicit`
//! writes, with the same number of states. This test fails, never skips, when Storm is missing:
//! `bash tests/run.sh` (the README's test command) installs it in `.venv`.

mod common;

use std::path::PathBuf;
use std::process::Command;

fn python() -> PathBuf {
    if let Ok(p) = std::env::var("PROBSYNTH_PYTHON") {
        return PathBuf::from(p);
    }
    common::root().join(".venv/bin/python")
}

fn storm(model: &std::path::Path, props: &std::path::Path) -> serde_json::Value {
    let py = python();
    let out = Command::new(&py)
        .arg(common::root().join("tests/storm/check.py"))
        .arg(model)
        .arg(props)
        .output()
        .unwrap_or_else(|e| {
            panic!(
                "cannot run {} ({e}): run `bash tests/run.sh`, which installs stormpy in .venv",
                py.display()
            )
        });
    assert!(
        out.status.success(),
        "Storm failed on {}:\n{}",
        model.display(),
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).unwrap()
}

/// Storm on the product `export explicit` writes: the same states, the same value.
fn check_explicit_export(path: &str) {
    let (pmax, states) = ours(path);
    let name = std::path::Path::new(path)
        .file_stem()
        .unwrap()
        .to_str()
        .unwrap()
        .to_string();
    let dir = std::env::temp_dir().join(format!(
        "probsynth-storm-explicit-{}-{name}",
        std::process::id()
    ));
    let out = common::run(&["export", "explicit", path, "-o", dir.to_str().unwrap()]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let py = python();
    let out = Command::new(&py)
        .arg(common::root().join("tests/storm/check_explicit.py"))
        .arg(dir.join(format!("{name}.storm.tra")))
        .arg(dir.join(format!("{name}.storm.lab")))
        .arg("1e-10")
        .output()
        .unwrap_or_else(|e| panic!("cannot run {} ({e}): run `bash tests/run.sh`", py.display()));
    assert!(
        out.status.success(),
        "Storm failed on {name}:\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let r: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let v = r["value"].as_f64().unwrap();
    println!("{name:16} explicit: Storm {v:.9} ({} states, {:.3} s check) probsynth {pmax:.9} ({states} product states)", r["states"], r["check_s"].as_f64().unwrap());
    assert_eq!(
        r["states"].as_u64().unwrap(),
        states,
        "{name}: Storm's state count of the export differs from probsynth's product"
    );
    assert!(
        (v - pmax).abs() < 1e-6,
        "{name} explicit export: Storm {v} vs probsynth {pmax}"
    );
    // The PRISM files carry the same transitions and one line per state.
    let tra = std::fs::read_to_string(dir.join(format!("{name}.tra"))).unwrap();
    let sta = std::fs::read_to_string(dir.join(format!("{name}.sta"))).unwrap();
    assert_eq!(
        tra.lines()
            .next()
            .unwrap()
            .split(' ')
            .next()
            .unwrap()
            .parse::<u64>()
            .unwrap(),
        states
    );
    assert_eq!(sta.lines().count() as u64, states + 1);
    std::fs::remove_dir_all(dir).ok();
}

#[test]
fn storm_agrees_on_the_explicit_export_of_every_bundled_scenario() {
    for p in common::bundled() {
        check_explicit_export(&format!(
            "specs/{}",
            p.file_name().unwrap().to_str().unwrap()
        ));
    }
}

fn ours(path: &str) -> (f64, u64) {
    let (p, _, product) = ours_all(path);
    (p, product)
}

/// Pmax, MDP states and product states, from the explicit engine.
fn ours_all(path: &str) -> (f64, u64, u64) {
    let out = common::run(&[
        "synth",
        path,
        "--engine",
        "explicit",
        "--epsilon",
        "1e-10",
        "--json",
    ]);
    assert!(out.status.success());
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    (
        v["pmax"].as_f64().unwrap(),
        v["mdp_states"].as_u64().unwrap(),
        v["product_states"].as_u64().unwrap(),
    )
}

/// Every export: the integer one, both schema encodings in one step and in three.
const ALL: [(&str, &str); 5] = [
    ("integer", "one"),
    ("object", "one"),
    ("location", "one"),
    ("object", "three"),
    ("location", "three"),
];
/// The like-for-like exports (Storm's sparse builder takes minutes on the larger ones).
const ONE_STEP: [(&str, &str); 2] = [("object", "one"), ("location", "one")];

/// Storm on PRISM exports of a bundled scenario.
fn check_exports(name: &str, exports: &[(&str, &str)]) {
    let path = format!("specs/{name}.toml");
    let (pmax, mdp_states, states) = ours_all(&path);
    let tag: Vec<&str> = exports.iter().map(|e| e.0).collect();
    let dir = std::env::temp_dir().join(format!(
        "probsynth-storm-{}-{name}-{}",
        std::process::id(),
        tag.join("-")
    ));
    // Storm's product of the first one-step export, which the others must equal.
    let mut one_step_states = None;
    for &(enc, steps) in exports {
        let out = common::run(&[
            "export",
            "prism",
            &path,
            "--encoding",
            enc,
            "--steps",
            steps,
            "-o",
            dir.to_str().unwrap(),
        ]);
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let r = storm(
            &dir.join(format!("{name}-{enc}.nm")),
            &dir.join(format!("{name}.props")),
        );
        let v = r["value"].as_f64().unwrap();
        // Under one step, the encodings are the same model state for state.
        if steps == "one" {
            match one_step_states {
                None => one_step_states = r["states"].as_u64(),
                Some(n) => assert_eq!(
                    r["states"].as_u64(),
                    Some(n),
                    "{name} {enc}: Storm's product differs from the {}'s",
                    exports[0].0
                ),
            }
        }
        let enc = format!("{enc}/{steps}");
        println!("{name:10} {enc:14}: Storm {v:.9} ({} states, {} world states) probsynth {pmax:.9} ({mdp_states} MDP, {states} product states)", r["states"], r["world_states"]);
        // The world module reaches exactly probsynth's states (under one PRISM step per MDP
        // step, and under three once the phase is set aside).
        assert_eq!(
            r["world_states"].as_u64().unwrap(),
            mdp_states,
            "{name} {enc}: Storm's world states differ from probsynth's MDP"
        );
        assert!(
            (v - pmax).abs() < 1e-6,
            "{name} {enc}: Storm {v} vs probsynth {pmax}"
        );
        let b = r["bounds"].as_array().unwrap();
        assert!(
            b[0].as_f64().unwrap() - 1e-6 <= pmax && pmax <= b[1].as_f64().unwrap() + 1e-6,
            "{name} {enc}: {pmax} outside Storm's bounds {b:?}"
        );
    }
    std::fs::remove_dir_all(dir).ok();
}

#[test]
fn storm_agrees_on_the_small_scenarios() {
    for name in ["arch3", "blocks3", "blocks4"] {
        check_exports(name, &ALL);
    }
}

#[test]
fn storm_agrees_on_blocks5() {
    check_exports("blocks5", &ONE_STEP);
}

// The larger scenarios: one one-step export each, the one Storm builds faster (its sparse
// builder takes 9 s to 81 s on them, docs/RESULTS.md; the product's identity across the
// one-step encodings is checked on the scenarios above).
#[test]
fn storm_agrees_on_blocks6() {
    check_exports("blocks6", &ONE_STEP[1..]);
}

#[test]
fn storm_agrees_on_compound5() {
    check_exports("compound5", &ONE_STEP[1..]);
}

#[test]
fn storm_agrees_on_temporal3() {
    check_exports("temporal3", &ONE_STEP[..1]);
}

#[test]
fn storm_agrees_on_diagonal3() {
    check_exports("diagonal3", &ONE_STEP[..1]);
}

#[test]
fn storm_agrees_on_guarded_tower6() {
    check_exports("guarded-tower6", &ONE_STEP[1..]);
}

/// The stochastic game's PRISM-games export: Storm builds it (one state per arena node
/// and one per robot choice, where the adversary answers) and `tests/storm/game.py`
/// solves the game on Storm's matrix; the value must equal probsynth's bounds and, on
/// `handoff`, the values derived in its header.
#[test]
fn storm_builds_the_game_export_and_its_value_agrees() {
    use probsynth::explicit::game::GameConfig;
    let cases: [(&str, u32, bool, Option<f64>); 5] = [
        ("specs/games/handoff.toml", 0, false, Some(72.0 / 77.0)),
        ("specs/games/handoff.toml", 1, true, Some(27.0 / 77.0)),
        ("specs/games/handoff.toml", 2, false, Some(0.9)),
        ("specs/arch3.toml", 1, false, None),
        ("specs/blocks3.toml", 2, true, None),
    ];
    let dir = std::env::temp_dir().join(format!("probsynth-storm-game-{}", std::process::id()));
    for (path, k, af, exact) in cases {
        let sc = probsynth::scenario::load(&common::root().join(path)).unwrap();
        let dfa = probsynth::dfa::Dfa::from_formula(&sc.task.formula, &Default::default()).unwrap();
        let cfg = GameConfig {
            max_interventions: k,
            adversarial_failures: af,
        };
        let g = probsynth::explicit::sgame::solve_stochastic_game(
            &sc.domain,
            &sc.task.resolved,
            &dfa,
            cfg,
            &Default::default(),
            &Default::default(),
            &probsynth::progress::Silent,
        )
        .unwrap();
        let (lo, hi) = g.bounds();
        let k_s = k.to_string();
        let mut args = vec![
            "export",
            "prism",
            path,
            "--game",
            "--max-interventions",
            &k_s,
        ];
        if af {
            args.push("--adversarial-failures");
        }
        args.extend(["-o", dir.to_str().unwrap()]);
        let out = common::run(&args);
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let py = python();
        let name = &sc.name;
        let out = Command::new(&py)
            .arg(common::root().join("tests/storm/game.py"))
            .arg(dir.join(format!("{name}-game.prism")))
            .arg(dir.join(format!("{name}-game.props")))
            .output()
            .unwrap_or_else(|e| {
                panic!("cannot run {} ({e}): run `bash tests/run.sh`", py.display())
            });
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let r: serde_json::Value = serde_json::from_slice(
            out.stdout
                .split(|&b| b == b'\n')
                .find(|l| l.starts_with(b"{"))
                .unwrap(),
        )
        .unwrap();
        let v = r["value"].as_f64().unwrap();
        println!(
            "{name} K = {k} failures {af}: Storm's model {v:.12}, probsynth [{lo:.12}, {hi:.12}]"
        );
        assert_eq!(
            r["states"].as_u64().unwrap() as usize,
            g.arena.nodes.len() + g.arena.actions.len(),
            "{name}: Storm's states vs arena nodes and choices"
        );
        assert!(
            lo - 1e-9 <= v && v <= hi + 1e-9,
            "{name} K = {k}: {v} outside [{lo}, {hi}]"
        );
        if let Some(x) = exact {
            assert!(
                (v - x).abs() < 1e-9,
                "{name} K = {k}: Storm's model {v} vs exact {x}"
            );
        }
    }
    std::fs::remove_dir_all(dir).ok();
}
