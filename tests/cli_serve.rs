//! `probsynth serve`: the run-time loop of a robot stack. Its answers are checked against
//! `policy --trace`, which replays the same observations from a file in a fresh process,
//! and against the domain's own action rules.

mod common;

use std::io::Write;
use std::process::{Command, Stdio};

/// Runs `serve ARGS` with `input` on stdin; the JSON lines it printed and its exit status.
fn serve(args: &[&str], input: &str) -> (Vec<serde_json::Value>, std::process::ExitStatus) {
    serve_bytes(args, input.as_bytes())
}

/// [`serve`] with any bytes on stdin.
fn serve_bytes(args: &[&str], input: &[u8]) -> (Vec<serde_json::Value>, std::process::ExitStatus) {
    let mut child = Command::new(env!("CARGO_BIN_EXE_probsynth"))
        .arg("serve")
        .args(args)
        .arg("--quiet")
        .current_dir(common::root())
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    child.stdin.take().unwrap().write_all(input).unwrap();
    let out = child.wait_with_output().unwrap();
    let lines = String::from_utf8(out.stdout)
        .unwrap()
        .lines()
        .map(|l| serde_json::from_str(l).unwrap_or_else(|e| panic!("{e}: {l}")))
        .collect();
    (lines, out.status)
}

fn tmp(name: &str) -> std::path::PathBuf {
    std::env::temp_dir().join(format!("probsynth-serve-{}-{name}", std::process::id()))
}

/// temporal3, observed step by step: the human walks away, the robot picks b3 and puts it on
/// the first spot (the DFA advances), the human walks back.
const TRACE: [&str; 5] = [
    "b1=r2c0,b2=r2c1,b3=else,human=near",
    "b1=r2c0,b2=r2c1,b3=else,human=away",
    "b1=r2c0,b2=r2c1,b3=gripper,human=away",
    "b1=r2c0,b2=r2c1,b3=r0c0,human=away",
    "b1=r2c0,b2=r2c1,b3=r0c0,human=near",
];

#[test]
fn serve_tracks_the_dfa_as_policy_trace_replays_it() {
    // Both engines, and the symbolic engine's hybrid solver (its policy comes from the ADD
    // of lower bounds, as the ADD solver's does; that one is too slow for a test here).
    for setting in [
        &["--engine", "explicit"][..],
        &["--engine", "symbolic"],
        &["--engine", "symbolic", "--solver", "hybrid"],
    ] {
        let engine = setting.join(" ");
        let input = TRACE.join("\n") + "\n";
        let args: Vec<&str> = ["specs/temporal3.toml"]
            .iter()
            .chain(setting)
            .copied()
            .collect();
        let (lines, status) = serve(&args, &input);
        assert!(status.success(), "{engine}");
        assert_eq!(lines[0]["ready"], true);
        assert!(
            (lines[0]["pmax"].as_f64().unwrap() - 0.052734375).abs() < 1e-4,
            "{}",
            lines[0]
        );
        assert_eq!(lines.len(), TRACE.len() + 1);
        let trace = tmp(&format!("{}.trace", engine.replace(' ', "_")));
        for (k, state) in TRACE.iter().enumerate() {
            std::fs::write(&trace, TRACE[..k].join("\n")).unwrap();
            let mut args = vec!["policy", "specs/temporal3.toml"];
            args.extend(setting);
            args.extend([
                "--state",
                state,
                "--trace",
                trace.to_str().unwrap(),
                "--json",
                "--quiet",
            ]);
            let out = common::run(&args);
            assert!(
                out.status.success(),
                "{engine} {state}: {}",
                String::from_utf8_lossy(&out.stderr)
            );
            let want: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
            let got = &lines[k + 1];
            assert_eq!(got["line"], k + 1);
            assert_eq!(got["action"], want["action"], "{engine} step {k}");
            assert_eq!(got["dfa"], want["dfa"], "{engine} step {k}");
            assert!(
                (got["value"].as_f64().unwrap() - want["value"].as_f64().unwrap()).abs() < 1e-9
            );
        }
        std::fs::remove_file(trace).ok();
        // Placing b3 on the first spot while the human is away advances the DFA.
        assert_ne!(lines[4]["dfa"], lines[1]["dfa"], "{engine}");
    }
}

#[test]
fn a_bad_line_is_answered_with_an_error_and_the_session_goes_on() {
    // A policy file holds only the states reachable under the policy: find a reachable
    // state of the MDP that it does not hold.
    let pf = tmp("arch3-bad-lines.json");
    let out = common::run(&[
        "synth",
        "specs/arch3.toml",
        "--engine",
        "explicit",
        "--policy",
        pf.to_str().unwrap(),
        "--quiet",
    ]);
    assert!(out.status.success());
    let table: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&pf).unwrap()).unwrap();
    let held: Vec<&str> = table["entries"]
        .as_array()
        .unwrap()
        .iter()
        .map(|e| e["state"].as_str().unwrap())
        .collect();
    let sc = common::load("arch3");
    let d = &sc.domain;
    let mdp =
        probsynth::explicit::explore(d, &Default::default(), &probsynth::progress::Silent).unwrap();
    let off = mdp
        .states
        .iter()
        .map(|s| d.state_assignment(s))
        .find(|s| !held.contains(&s.as_str()))
        .expect("some state is off the policy");
    let init = d.state_assignment(&d.initial);
    let input = format!("{init}\nred=nowhere\n# a comment\n\n{off}\nreset\n{init}\n");
    let (lines, status) = serve(
        &["specs/arch3.toml", "--policy", pf.to_str().unwrap()],
        &input,
    );
    assert!(status.success());
    assert_eq!(lines.len(), 6, "{lines:?}");
    let first = lines[1]["action"].clone();
    assert!(first.is_string());
    assert!(
        lines[2]["error"].as_str().unwrap().contains("nowhere"),
        "{}",
        lines[2]
    );
    assert_eq!(lines[2]["line"], 2);
    let e = lines[3]["error"]
        .as_str()
        .unwrap_or_else(|| panic!("{}", lines[3]));
    assert!(
        e.contains("not reachable") && e.contains("policy file"),
        "{e}"
    );
    assert_eq!(lines[3]["line"], 5);
    assert_eq!(lines[4]["reset"], true);
    assert_eq!(lines[5]["action"], first);
    std::fs::remove_file(pf).ok();
}

#[test]
fn occupancy_answers_with_the_concrete_action_of_the_observed_state() {
    let sc = common::load("blocks4");
    let d = &sc.domain;
    let init = d.state_assignment(&d.initial);
    let (lines, status) = serve(
        &["specs/blocks4.toml", "--encoding", "occupancy"],
        &format!("{init}\n"),
    );
    assert!(status.success());
    let a = lines[1]["action"]
        .as_str()
        .unwrap_or_else(|| panic!("{}", lines[1]));
    let act = d
        .parse_action(a)
        .unwrap_or_else(|| panic!("not a concrete action: {a}"));
    assert!(
        d.robot_actions(&d.initial).contains(&act),
        "{a} is not enabled in {init}"
    );
    assert!(
        lines[1]["policy_action"]
            .as_str()
            .is_some_and(|p| p.contains("_from(") || p.contains("_at(")),
        "{}",
        lines[1]
    );
    // `policy` says the same concrete action.
    let out = common::run(&[
        "policy",
        "specs/blocks4.toml",
        "--encoding",
        "occupancy",
        "--state",
        &init,
        "--json",
        "--quiet",
    ]);
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["action"], lines[1]["action"]);
}

#[test]
fn serve_answers_from_a_policy_file() {
    let pf = tmp("arch3-policy.json");
    let out = common::run(&[
        "synth",
        "specs/arch3.toml",
        "--engine",
        "explicit",
        "--policy",
        pf.to_str().unwrap(),
        "--json",
        "--quiet",
    ]);
    assert!(out.status.success());
    let synth: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let (lines, status) = serve(
        &["specs/arch3.toml", "--policy", pf.to_str().unwrap()],
        "red=left,yellow=right,blue=else\n",
    );
    assert!(status.success());
    assert_eq!(lines[1]["action"], synth["initial_action"]);
    std::fs::remove_file(pf).ok();
}

#[test]
fn a_line_that_is_not_utf8_or_too_long_is_answered_and_the_session_goes_on() {
    let mut input = Vec::new();
    input.extend_from_slice(TRACE[0].as_bytes());
    input.extend_from_slice(b"\nred=le\xfft,yellow=else\n");
    input.extend(std::iter::repeat_n(b'x', 70 * 1024));
    input.push(b'\n');
    input.extend_from_slice(TRACE[1].as_bytes());
    input.push(b'\n');
    let (lines, status) = serve_bytes(&["specs/temporal3.toml"], &input);
    assert!(status.success());
    assert_eq!(lines.len(), 5, "{lines:?}");
    assert!(lines[1]["action"].is_string(), "{}", lines[1]);
    assert_eq!(lines[2]["line"], 2);
    assert!(
        lines[2]["error"].as_str().unwrap().contains("UTF-8"),
        "{}",
        lines[2]
    );
    assert_eq!(lines[3]["line"], 3);
    assert!(
        lines[3]["error"].as_str().unwrap().contains("longer than"),
        "{}",
        lines[3]
    );
    // The lines after them are answered, the DFA tracked across the bad ones.
    assert_eq!(lines[4]["line"], 4);
    assert!(lines[4]["action"].is_string(), "{}", lines[4]);
}
