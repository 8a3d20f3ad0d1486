//! The symbolic engine on the command line: the report, orderings, and its errors.

mod common;

use common::json;

#[test]
fn symbolic_is_the_default_engine_and_reports_node_counts() {
    // The default encoding is `auto`: compound5's five blocks are alike, so `class`.
    let a = json(&["synth", "specs/compound5.toml", "--json"]);
    assert_eq!(a["engine"], "symbolic");
    assert_eq!(a["encoding"], "class");
    let why = a["encoding_choice"].as_str().unwrap();
    assert!(
        why.starts_with("auto chose class: 5 objects in 1 class"),
        "{why}"
    );
    let v = json(&[
        "synth",
        "specs/compound5.toml",
        "--encoding",
        "object",
        "--json",
    ]);
    assert_eq!(v["encoding"], "object");
    assert!(v["encoding_choice"].is_null());
    assert!(v["ordering"].as_str().unwrap().contains("default"));
    // The quotient is exact: its sound bounds overlap the concrete model's.
    let b = |r: &serde_json::Value, i: usize| r["pmax_bounds"][i].as_f64().unwrap();
    assert!(
        b(&a, 0) <= b(&v, 1) && b(&v, 0) <= b(&a, 1),
        "class {} object {}",
        a["pmax_bounds"],
        v["pmax_bounds"]
    );
    for k in ["transition", "reachable", "peak_live"] {
        assert!(v["dd"][k].as_u64().unwrap() > 0, "dd.{k}");
    }
    assert_eq!(v["mdp_states"], 4051);
    assert_eq!(v["product_states"], 5512);
    let e = json(&[
        "synth",
        "specs/compound5.toml",
        "--engine",
        "explicit",
        "--json",
    ]);
    assert!((v["pmax"].as_f64().unwrap() - e["pmax"].as_f64().unwrap()).abs() < 1e-6);
    // The partitioned relation is the default; `--relation monolithic` is the first
    // pipeline's, with the same answer to the last bit.
    assert_eq!(v["dd"]["relation"], "partitioned");
    let m = json(&[
        "synth",
        "specs/compound5.toml",
        "--encoding",
        "object",
        "--relation",
        "monolithic",
        "--json",
    ]);
    assert_eq!(m["dd"]["relation"], "monolithic");
    assert_eq!(m["pmax_bounds"], v["pmax_bounds"]);
    assert_eq!(m["product_states"], v["product_states"]);
}

#[test]
fn ordering_files_and_overrides() {
    let v = json(&[
        "synth",
        "specs/blocks4.toml",
        "--ordering",
        "encodings/location-dfa-low.toml",
        "--json",
    ]);
    assert_eq!(v["encoding"], "location");
    assert!(v["ordering"]
        .as_str()
        .unwrap()
        .contains("location-dfa-low.toml"));
    let v = json(&[
        "synth",
        "specs/blocks4.toml",
        "--encoding",
        "occupancy",
        "--groups",
        "state,dfa,action",
        "--interleave",
        "false",
        "--bits",
        "lsb",
        "--json",
    ]);
    assert!(
        v["ordering"].as_str().unwrap().contains("state,dfa,action"),
        "{}",
        v["ordering"]
    );
    assert!((v["pmax"].as_f64().unwrap() - 1.0).abs() < 1e-9);
}

#[test]
fn symbolic_user_errors_and_limits() {
    let bad = std::env::temp_dir().join(format!(
        "probsynth-bad-ordering-{}.toml",
        std::process::id()
    ));
    std::fs::write(
        &bad,
        "encoding = \"object\"\ngroups = [\"action\", \"dfa\"]\n",
    )
    .unwrap();
    let cases: Vec<(Vec<&str>, Vec<&str>)> = vec![
        (
            vec!["synth", "specs/arch3.toml", "--encoding", "occupancy"],
            vec!["occupancy", "interchangeable", "red"],
        ),
        (
            vec![
                "synth",
                "specs/arch3.toml",
                "--ordering",
                bad.to_str().unwrap(),
            ],
            vec!["groups", "all three"],
        ),
        (
            vec![
                "synth",
                "specs/arch3.toml",
                "--ordering",
                "encodings/location.toml",
                "--encoding",
                "object",
            ],
            vec!["location encoding", "--encoding is object"],
        ),
        (
            vec!["synth", "specs/arch3.toml", "--state-order", "purple"],
            vec!["unknown name `purple`"],
        ),
        (
            vec!["synth", "specs/arch3.toml", "--groups", "action,dfa,dfa"],
            vec!["twice"],
        ),
        (
            vec!["synth", "specs/arch3.toml", "--bits", "middle"],
            vec!["--bits middle"],
        ),
        (
            vec![
                "synth",
                "specs/arch3.toml",
                "--ordering",
                "encodings/nope.toml",
            ],
            vec!["cannot read ordering file"],
        ),
    ];
    for (args, expect) in &cases {
        common::assert_user_error(&common::run(args), expect, &format!("{args:?}"));
    }
    std::fs::remove_file(bad).ok();
    let out = common::run(&[
        "synth",
        "specs/blocks6.toml",
        "--encoding",
        "object",
        "--max-nodes",
        "2000",
    ]);
    assert_eq!(
        out.status.code(),
        Some(2),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("--max-nodes") || err.contains("decision-diagram memory"),
        "{err}"
    );
}

#[test]
fn the_symbolic_policy_file_and_lookups() {
    let pf = std::env::temp_dir().join(format!("probsynth-sym-{}.json", std::process::id()));
    let p = pf.to_str().unwrap();
    for enc in ["object", "occupancy"] {
        let v = json(&[
            "synth",
            "specs/temporal3.toml",
            "--encoding",
            enc,
            "--policy",
            p,
            "--json",
        ]);
        let t: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(&pf).unwrap()).unwrap();
        assert_eq!(t["engine"], "symbolic");
        assert_eq!(t["quotient"], enc == "occupancy");
        assert_eq!(t["entries"][0]["action"], v["initial_action"]);
        let sim = json(&[
            "simulate",
            "specs/temporal3.toml",
            "--runs",
            "3000",
            "--seed",
            "9",
            "--policy",
            p,
            "--json",
        ]);
        let pmax = v["pmax"].as_f64().unwrap();
        assert!(
            sim["ci_low"].as_f64().unwrap() <= pmax && pmax <= sim["ci_high"].as_f64().unwrap(),
            "{enc}: {sim}"
        );
    }
    std::fs::remove_file(pf).ok();
    let e = json(&[
        "policy",
        "specs/arch3.toml",
        "--state",
        "red=left,yellow=right,blue=gripper",
        "--json",
    ]);
    assert_eq!(e["action"], "place(blue,top)");
}
