//! `synth`, `simulate` and `policy` on the command line: the SPEC 8 report fields, the
//! policy file, the robot's lookup loop, and user errors.

mod common;

use common::json;

fn tmp(name: &str) -> std::path::PathBuf {
    std::env::temp_dir().join(format!("probsynth-{}-{name}", std::process::id()))
}

#[test]
fn synth_json_has_the_spec8_fields() {
    let v = json(&[
        "synth",
        "specs/compound5.toml",
        "--engine",
        "explicit",
        "--json",
    ]);
    for k in [
        "scenario",
        "engine",
        "encoding",
        "ordering",
        "pmax",
        "dfa_states",
        "mdp_states",
        "product_states",
        "iterations",
        "dd",
        "times_s",
        "peak_rss_bytes",
    ] {
        assert!(v.get(k).is_some(), "missing {k}: {v}");
    }
    for k in [
        "parse",
        "dfa",
        "build",
        "reach",
        "product",
        "precompute",
        "solve",
        "policy",
        "total",
    ] {
        assert!(v["times_s"][k].as_f64().is_some(), "missing times_s.{k}");
    }
    assert_eq!(v["scenario"], "compound5");
    assert_eq!(v["mdp_states"], 4051);
    assert_eq!(v["dfa_states"], 3);
    assert!((v["pmax"].as_f64().unwrap() - 0.02554275).abs() < 1e-6);
    assert!(v["peak_rss_bytes"].as_u64().unwrap() > 0);
}

#[test]
fn the_policy_file_drives_simulate_and_policy() {
    let pf = tmp("temporal3-policy.json");
    let p = pf.to_str().unwrap();
    let synth = json(&[
        "synth",
        "specs/temporal3.toml",
        "--epsilon",
        "1e-10",
        "--policy",
        p,
        "--json",
    ]);
    let table: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&pf).unwrap()).unwrap();
    let first = &table["entries"][0];
    assert_eq!(first["state"], "b1=r2c0,b2=r2c1,b3=else,human=near");
    assert_eq!(first["action"], synth["initial_action"]);
    // The lookup for the observed initial state gives the same action, with or without
    // the file.
    for extra in [vec![], vec!["--policy", p]] {
        let mut args = vec![
            "policy",
            "specs/temporal3.toml",
            "--state",
            "b1=r2c0,b2=r2c1,b3=else,human=near",
            "--json",
        ];
        args.extend(extra.iter());
        let e = json(&args);
        assert_eq!(e["action"], first["action"], "{args:?}");
    }
    // Simulation from the file: the interval contains Pmax.
    let sim = json(&[
        "simulate",
        "specs/temporal3.toml",
        "--runs",
        "4000",
        "--seed",
        "3",
        "--policy",
        p,
        "--json",
    ]);
    let pmax = synth["pmax"].as_f64().unwrap();
    assert!(
        sim["ci_low"].as_f64().unwrap() <= pmax && pmax <= sim["ci_high"].as_f64().unwrap(),
        "{sim}"
    );
    std::fs::remove_file(pf).ok();
}

#[test]
fn policy_follows_a_trace_of_observed_states() {
    // arch3: after blue was put on top (by the human), the arch is built: the task is done.
    let trace = tmp("arch3.trace");
    std::fs::write(
        &trace,
        "# observed so far\nred=left,yellow=right,blue=else\n",
    )
    .unwrap();
    let e = json(&[
        "policy",
        "specs/arch3.toml",
        "--state",
        "red=left,yellow=right,blue=top",
        "--trace",
        trace.to_str().unwrap(),
        "--json",
    ]);
    assert_eq!(e["target"], true);
    assert!(e["action"].is_null());
    // Holding blue with both supports in place: put it on top.
    let e = json(&[
        "policy",
        "specs/arch3.toml",
        "--state",
        "red=left,yellow=right,blue=gripper",
        "--json",
    ]);
    assert_eq!(e["action"], "place(blue,top)");
    std::fs::remove_file(trace).ok();
}

#[test]
fn user_errors_of_the_solving_commands() {
    let cases: &[(&[&str], &[&str])] = &[
        (
            &[
                "policy",
                "specs/arch3.toml",
                "--state",
                "red=top,yellow=left,blue=else",
            ],
            &["not a physically valid state", "top"],
        ),
        (
            &[
                "policy",
                "specs/arch3.toml",
                "--state",
                "red=left,purple=right",
            ],
            &["unknown object `purple`"],
        ),
        (
            &[
                "policy",
                "specs/arch3.toml",
                "--state",
                "red=left,yellow=right,blue=else",
                "--dfa",
                "9",
            ],
            &["--dfa 9"],
        ),
        (
            &["synth", "specs/arch3.toml", "--epsilon", "2"],
            &["--epsilon"],
        ),
        (
            &[
                "synth",
                "specs/arch3.toml",
                "--horizon",
                "3",
                "--policy",
                "/tmp/x.json",
            ],
            &["--horizon", "stationary"],
        ),
        (
            &["simulate", "specs/arch3.toml", "--runs", "0"],
            &["--runs 0"],
        ),
        (
            &["simulate", "specs/arch3.toml", "--policy", "Cargo.toml"],
            &["not a probsynth policy file"],
        ),
        (
            &["synth", "specs/arch3.toml", "--engine", "quantum"],
            &["invalid value 'quantum'"],
        ),
    ];
    for (args, expect) in cases {
        common::assert_user_error(&common::run(args), expect, &format!("{args:?}"));
    }
}

#[test]
fn the_iteration_bound_exits_with_status_2() {
    let out = common::run(&[
        "synth",
        "specs/temporal3.toml",
        "--epsilon",
        "1e-12",
        "--max-iterations",
        "3",
    ]);
    assert_eq!(
        out.status.code(),
        Some(2),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(String::from_utf8_lossy(&out.stderr).contains("--max-iterations"));
}

#[test]
fn fastest_takes_blue_first_in_arch3() {
    // Blue on top finishes the arch; with --fastest the robot does not first take red
    // (a support) away, which the attractor's smallest-action tie-break allows.
    for engine in ["explicit", "symbolic"] {
        let v = json(&[
            "synth",
            "specs/arch3.toml",
            "--engine",
            engine,
            "--fastest",
            "--json",
        ]);
        assert_eq!(v["initial_action"], "pick(blue)", "{engine}");
        assert_eq!(v["pmax"], 1.0);
    }
}

/// `--dfa-form` (issue 15): `auto` keeps a large DFA symbolic (and says so in the report),
/// `symbolic` and `enumerated` give the same interval, and the forms that cannot apply are
/// refused with a message.
#[test]
fn the_dfa_form_on_the_command_line() {
    let path = tmp("subgoals13.toml");
    let out = common::run(&[
        "gen",
        "subgoals",
        "--blocks",
        "13",
        "-o",
        path.to_str().unwrap(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let p = path.to_str().unwrap();
    let auto = json(&["synth", p, "--json", "--quiet"]);
    // 13 two-state parts and the three-state safety part: 3 * 2^13 codes > 4096.
    assert_eq!(
        auto["dfa_parts"].as_array().map(Vec::len),
        Some(14),
        "{auto}"
    );
    assert_eq!(auto["dfa_states"], 3 * 8192);
    let exact = 0.375f64.powi(13);
    let b = &auto["pmax_bounds"];
    assert!(
        b[0].as_f64().unwrap() <= exact && exact <= b[1].as_f64().unwrap(),
        "{b}"
    );
    // The small bundled task: `auto` enumerates; `symbolic` gives the same interval.
    let t = "specs/temporal3.toml";
    let en = json(&["synth", t, "--json", "--quiet"]);
    assert!(en.get("dfa_parts").is_none(), "{en}");
    let sy = json(&["synth", t, "--json", "--quiet", "--dfa-form", "symbolic"]);
    assert_eq!(sy["dfa_parts"], serde_json::json!([4, 3]));
    assert_eq!(en["pmax_bounds"], sy["pmax_bounds"]);
    for (args, want) in [
        (
            vec!["synth", t, "--engine", "explicit", "--dfa-form", "symbolic"],
            "the explicit engine enumerates the DFA",
        ),
        (
            vec![
                "simulate",
                t,
                "--runs",
                "3",
                "--seed",
                "1",
                "--dfa-form",
                "symbolic",
            ],
            "number the enumerated DFA's states",
        ),
    ] {
        let out = common::run(&args);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(1), "{args:?}: {err}");
        assert!(err.contains(want), "{args:?}: {err}");
    }
    let _ = std::fs::remove_file(&path);
}
