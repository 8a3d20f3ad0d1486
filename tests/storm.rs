//! The PRISM export checked by a real peer: Storm (stormpy) builds every exported model of
//! every bundled scenario, in each encoding, and checks `Pmax=? [ F "accept" ]`; its value
//! must equal probsynth's within 1e-6 and its world module (all but the DFA) must reach
//! exactly probsynth's MDP states; so must Storm's value on the product that `export explicit`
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

/// Storm on the PRISM exports of a bundled scenario: the one-step exports of every
/// encoding, and with `three_phase` also the three-phase ones of the schema encodings.
fn check_scenario(name: &str) {
    check_exports(name, false)
}

fn check_exports(name: &str, three_phase: bool) {
    let path = format!("specs/{name}.toml");
    let (pmax, mdp_states, states) = ours_all(&path);
    let dir = std::env::temp_dir().join(format!("probsynth-storm-{}-{name}", std::process::id()));
    let mut integer_states = None;
    for (enc, steps) in [
        ("integer", "one"),
        ("object", "one"),
        ("location", "one"),
        ("object", "three"),
        ("location", "three"),
    ] {
        if steps == "three" && !three_phase {
            continue;
        }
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
        // Under one step, the schema encodings are the integer model state for state.
        match (enc, steps) {
            ("integer", _) => integer_states = r["states"].as_u64(),
            (_, "one") => assert_eq!(
                r["states"].as_u64(),
                integer_states,
                "{name} {enc}: Storm's product differs from the integer export's"
            ),
            _ => {}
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
    for name in ["arch3", "blocks3", "blocks4", "blocks5"] {
        check_exports(name, true);
    }
}

#[test]
fn storm_agrees_on_blocks6() {
    check_scenario("blocks6");
}

#[test]
fn storm_agrees_on_compound5() {
    check_scenario("compound5");
}

#[test]
fn storm_agrees_on_temporal3() {
    check_exports("temporal3", true);
}

#[test]
fn storm_agrees_on_diagonal3() {
    check_scenario("diagonal3");
}

#[test]
fn storm_agrees_on_guarded_tower6() {
    check_scenario("guarded-tower6");
}
