//! The PRISM export checked by a real peer: Storm (stormpy) builds every exported model of
//! every bundled scenario, in each encoding, and checks `Pmax=? [ F "accept" ]`; its value
//! must equal probsynth's within 1e-6. This test fails, never skips, when Storm is missing:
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
        .unwrap_or_else(|e| panic!("cannot run {} ({e}): run `bash tests/run.sh`, which installs stormpy in .venv", py.display()));
    assert!(out.status.success(), "Storm failed on {}:\n{}", model.display(), String::from_utf8_lossy(&out.stderr));
    serde_json::from_slice(&out.stdout).unwrap()
}

fn ours(path: &str) -> (f64, u64) {
    let out = common::run(&["synth", path, "--engine", "explicit", "--epsilon", "1e-10", "--json"]);
    assert!(out.status.success());
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    (v["pmax"].as_f64().unwrap(), v["product_states"].as_u64().unwrap())
}

fn check_scenario(name: &str) {
    let path = format!("specs/{name}.toml");
    let (pmax, states) = ours(&path);
    let dir = std::env::temp_dir().join(format!("probsynth-storm-{}-{name}", std::process::id()));
    for enc in ["integer", "object", "location"] {
        let out = common::run(&["export", "prism", &path, "--encoding", enc, "-o", dir.to_str().unwrap()]);
        assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
        let r = storm(&dir.join(format!("{name}-{enc}.nm")), &dir.join(format!("{name}.props")));
        let v = r["value"].as_f64().unwrap();
        println!("{name:10} {enc:8}: Storm {v:.9} ({} states) probsynth {pmax:.9} ({states} product states)", r["states"]);
        assert!((v - pmax).abs() < 1e-6, "{name} {enc}: Storm {v} vs probsynth {pmax}");
        let b = r["bounds"].as_array().unwrap();
        assert!(b[0].as_f64().unwrap() - 1e-6 <= pmax && pmax <= b[1].as_f64().unwrap() + 1e-6, "{name} {enc}: {pmax} outside Storm's bounds {b:?}");
    }
    std::fs::remove_dir_all(dir).ok();
}

#[test]
fn storm_agrees_on_the_small_scenarios() {
    for name in ["arch3", "blocks3", "blocks4", "blocks5"] {
        check_scenario(name);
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
    check_scenario("temporal3");
}

#[test]
fn storm_agrees_on_diagonal3() {
    check_scenario("diagonal3");
}
