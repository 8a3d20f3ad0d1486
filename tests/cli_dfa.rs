//! `probsynth dfa`: text, JSON (SPEC 8) and DOT output, and formula errors.

mod common;

use probsynth::ltlf::{parse_formula, satisfies, Atom};

use common::json;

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

/// A label of the HOA format (`t`, `f`, atomic proposition numbers, `!`, `&`, `|`,
/// parentheses), evaluated on a letter; a reader written here, apart from the writer.
fn hoa_label(s: &str, letter: u64) -> bool {
    fn or(t: &[char], i: &mut usize, l: u64) -> bool {
        let mut v = and(t, i, l);
        while t.get(*i) == Some(&'|') {
            *i += 1;
            v |= and(t, i, l);
        }
        v
    }
    fn and(t: &[char], i: &mut usize, l: u64) -> bool {
        let mut v = not(t, i, l);
        while t.get(*i) == Some(&'&') {
            *i += 1;
            v &= not(t, i, l);
        }
        v
    }
    fn not(t: &[char], i: &mut usize, l: u64) -> bool {
        match t[*i] {
            '!' => {
                *i += 1;
                !not(t, i, l)
            }
            '(' => {
                *i += 1;
                let v = or(t, i, l);
                assert_eq!(t[*i], ')');
                *i += 1;
                v
            }
            't' => {
                *i += 1;
                true
            }
            'f' => {
                *i += 1;
                false
            }
            _ => {
                let mut n = 0u32;
                while *i < t.len() && t[*i].is_ascii_digit() {
                    n = n * 10 + t[*i].to_digit(10).unwrap();
                    *i += 1;
                }
                letter_bit(l, n)
            }
        }
    }
    fn letter_bit(l: u64, n: u32) -> bool {
        l >> n & 1 == 1
    }
    let t: Vec<char> = s.chars().filter(|c| !c.is_whitespace()).collect();
    let mut i = 0;
    let v = or(&t, &mut i, letter);
    assert_eq!(i, t.len(), "label `{s}` read to its end");
    v
}

#[test]
fn hoa_output_reads_back_as_the_same_automaton() {
    for f in ["G (a -> X (b U c)) & F d", "F a & F b", "a U (b & X !a)"] {
        let out = common::run_ok(&["dfa", "--formula", f, "--format", "hoa"]);
        let text = String::from_utf8(out.stdout).unwrap();
        let dfa = probsynth::dfa::Dfa::from_formula(
            &parse_formula(f).unwrap(),
            &probsynth::dfa::DfaLimits::default(),
        )
        .unwrap();
        let header = |key: &str| {
            text.lines()
                .find_map(|l| l.strip_prefix(key))
                .unwrap_or_else(|| panic!("{f}: no `{key}` in\n{text}"))
                .trim()
                .to_string()
        };
        assert!(text.starts_with("HOA: v1\n"), "{text}");
        assert_eq!(header("States:"), dfa.num_states().to_string(), "{f}");
        assert_eq!(header("Start:"), "0");
        assert_eq!(header("Acceptance:"), "1 Inf(0)");
        let ap = header("AP:");
        let names: Vec<String> = dfa
            .atom_names()
            .iter()
            .map(|n| format!("\"{n}\""))
            .collect();
        assert_eq!(ap, format!("{} {}", names.len(), names.join(" ")), "{f}");
        // The body: each state's acceptance and, on every letter, exactly one edge, to
        // the DFA's successor.
        let body = text.split("--BODY--\n").nth(1).unwrap();
        let body = body.strip_suffix("--END--\n").expect("--END--");
        let mut state: Option<usize> = None;
        let mut edges: Vec<Vec<(String, usize)>> = vec![Vec::new(); dfa.num_states()];
        let mut accepting = vec![false; dfa.num_states()];
        for line in body.lines() {
            if let Some(rest) = line.strip_prefix("State: ") {
                let mut it = rest.split_whitespace();
                let q: usize = it.next().unwrap().parse().unwrap();
                accepting[q] = it.next() == Some("{0}");
                state = Some(q);
            } else {
                let line = line.trim();
                let (label, target) = line
                    .strip_prefix('[')
                    .and_then(|l| l.split_once(']'))
                    .unwrap_or_else(|| panic!("{f}: edge line `{line}`"));
                edges[state.unwrap()].push((label.to_string(), target.trim().parse().unwrap()));
            }
        }
        for q in 0..dfa.num_states() {
            assert_eq!(accepting[q], dfa.accepting[q], "{f}: acceptance of {q}");
            for l in 0..(1u64 << dfa.atoms.len()) {
                let hit: Vec<usize> = edges[q]
                    .iter()
                    .filter(|(g, _)| hoa_label(g, l))
                    .map(|e| e.1)
                    .collect();
                assert_eq!(hit, vec![dfa.step(q, l)], "{f}: state {q}, letter {l:b}");
            }
        }
    }
}

#[test]
fn formula_files_stdin_sizes_only_and_json_errors() {
    let dir = std::env::temp_dir().join(format!("probsynth-dfa-ff-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("f.ltlf");
    std::fs::write(&file, "F a &\n  G (b -> X c)\n").unwrap();
    let from_file = json(&["dfa", "--json", "--formula-file", file.to_str().unwrap()]);
    let inline = json(&["dfa", "--json", "--formula", "F a & G (b -> X c)"]);
    assert_eq!(from_file["states"], inline["states"]);
    assert_eq!(from_file["transitions"], inline["transitions"]);
    // `-` reads standard input.
    let out = common::run_stdin(
        &["dfa", "--json", "--formula-file", "-"],
        b"F a & G (b -> X c)",
    );
    assert!(out.status.success());
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["transitions"], inline["transitions"]);
    // Sizes only: the same sizes, no transitions written.
    let sizes = json(&[
        "dfa",
        "--json",
        "--no-transitions",
        "--formula",
        "F a & G (b -> X c)",
    ]);
    assert_eq!(sizes["states"], inline["states"]);
    assert_eq!(sizes["transition_count"], inline["transition_count"]);
    assert_eq!(
        inline["transition_count"].as_u64(),
        Some(inline["transitions"].as_array().unwrap().len() as u64)
    );
    assert!(sizes.get("transitions").is_none());
    // Errors with --json are JSON objects: a syntax error, and a limit.
    for (args, status) in [
        (vec!["dfa", "--json", "--formula", "F a & ("], "error"),
        (
            vec![
                "dfa",
                "--json",
                "--formula",
                "F a & G b & F c",
                "--max-states",
                "2",
            ],
            "limit",
        ),
        (
            vec!["dfa", "--json", "--formula-file", "/nonexistent/f.ltlf"],
            "error",
        ),
    ] {
        let out = common::run(&args);
        assert!(!out.status.success(), "{args:?}");
        let v: serde_json::Value = serde_json::from_slice(&out.stdout)
            .unwrap_or_else(|e| panic!("{args:?}: not JSON ({e}): {:?}", out.stdout));
        assert_eq!(v["status"], status, "{args:?}: {v}");
        assert!(v["error"].as_str().is_some_and(|e| !e.is_empty()), "{v}");
        if status == "limit" {
            assert_eq!(out.status.code(), Some(2));
            assert!(v["limit"].is_string() && v["phase"].is_string(), "{v}");
        }
    }
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn the_input_limits_are_in_the_help() {
    let out = common::run_ok(&["dfa", "--help"]);
    let help = String::from_utf8_lossy(&out.stdout);
    for phrase in [
        "64 distinct atoms",
        "4,000,000 tokens",
        "1000 deep",
        "256 operands",
    ] {
        assert!(
            help.contains(phrase),
            "dfa --help lacks `{phrase}`:\n{help}"
        );
    }
}
