//! `probsynth dfa`: text, JSON (SPEC 8) and DOT output, and formula errors.

mod common;

use probsynth::ltlf::{parse_formula, satisfies, Atom};

fn json(args: &[&str]) -> serde_json::Value {
    let out = common::run(args);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).unwrap()
}

#[test]
fn json_guards_parse_back_and_partition_the_alphabet() {
    for args in [
        vec!["dfa", "--json", "--formula", "G (a -> X (b U c)) & F d"],
        vec!["dfa", "--json", "specs/arch3.toml"],
        vec!["dfa", "--json", "specs/temporal3.toml"],
    ] {
        let v = json(&args);
        let atoms: Vec<Atom> = v["atoms"]
            .as_array()
            .unwrap()
            .iter()
            .map(|a| match parse_formula(a.as_str().unwrap()).unwrap() {
                probsynth::ltlf::Formula::Atom(a) => a,
                other => panic!("atom {other:?}"),
            })
            .collect();
        let states = v["states"].as_u64().unwrap() as usize;
        assert_eq!(v["initial"], 0);
        let trans = v["transitions"].as_array().unwrap();
        for q in 0..states {
            for letter in 0..(1u64 << atoms.len()) {
                let hits = trans
                    .iter()
                    .filter(|t| t["from"] == q)
                    .filter(|t| {
                        let g = parse_formula(t["guard"].as_str().unwrap()).unwrap();
                        satisfies(&g, &[letter], &atoms)
                    })
                    .count();
                assert_eq!(hits, 1, "{args:?}: state {q} letter {letter:b}");
            }
        }
        assert!(v["accepting"]
            .as_array()
            .unwrap()
            .iter()
            .all(|a| (a.as_u64().unwrap() as usize) < states));
    }
}

#[test]
fn text_and_dot_outputs() {
    let dot = std::env::temp_dir().join(format!("probsynth-dfa-{}.dot", std::process::id()));
    let out = common::run(&[
        "dfa",
        "--formula",
        "F a & G b",
        "--dot",
        dot.to_str().unwrap(),
    ]);
    assert!(out.status.success());
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(text.contains("states: 3"), "{text}");
    let d = std::fs::read_to_string(&dot).unwrap();
    assert!(
        d.starts_with("digraph") && d.contains("doublecircle") && d.contains("init -> q0"),
        "{d}"
    );
    std::fs::remove_file(dot).ok();
}

#[test]
fn formula_errors_name_the_column() {
    let out = common::run(&["dfa", "--formula", "F (a & ) U b"]);
    common::assert_user_error(
        &out,
        &["column 8", "^", "expected a formula"],
        "dfa --formula",
    );
    let out = common::run(&["dfa"]);
    common::assert_user_error(&out, &["--formula"], "dfa without input");
}

/// The translation's decision diagrams obey `--max-nodes` (a limit error, exit 2, naming
/// the limit and the DFA construction) and `--timeout`; without them it runs to the end.
#[test]
fn the_translation_stops_at_its_node_limit() {
    let f: Vec<String> = (1..=10).map(|i| format!("F a{i}")).collect();
    let f = f.join(" & ");
    // The compositional translation's products hold no decision diagrams (each part's
    // progression is small); `--max-states` bounds them.
    let out = common::run(&["dfa", "--formula", &f, "--max-states", "100"]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(
        err.contains("100 states") && !err.contains("panicked"),
        "{err}"
    );
    // Progression of the whole conjunction builds one large diagram.
    let out = common::run(&[
        "dfa",
        "--formula",
        &f,
        "--max-nodes",
        "200",
        "--translation",
        "progression",
    ]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(
        err.contains("--max-nodes")
            && err.contains("DFA construction")
            && !err.contains("panicked"),
        "{err}"
    );
    let out = common::run(&["dfa", "--formula", &f, "--max-nodes", "100000000"]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(String::from_utf8_lossy(&out.stdout).contains("states: 1024"));
    let out = common::run(&["dfa", "--formula", &f, "--timeout=-1"]);
    common::assert_user_error(&out, &["--timeout"], "a negative timeout");
}
