//! Robustness (issue: robustness): malformed inputs of every kind are user errors, every
//! limit ends the run with status 2 naming itself, `--sound` bounds contain exact values,
//! runs are deterministic, and no input makes the readers panic.

mod common;

use probsynth::config::{Limits, SolveConfig};
use probsynth::dfa::{Dfa, DfaLimits};
use probsynth::encoding::EncodingKind;
use probsynth::numeric::{Class, System};
use probsynth::progress::Silent;
use proptest::prelude::*;

fn lines(file: &str) -> Vec<(String, Vec<String>)> {
    std::fs::read_to_string(common::root().join("tests/malformed").join(file))
        .unwrap()
        .lines()
        .filter(|l| !l.starts_with('#') && !l.trim().is_empty())
        .map(|l| {
            let (input, expect) = l
                .split_once('\t')
                .unwrap_or_else(|| panic!("no tab in `{l}`"));
            (
                input.to_string(),
                expect.split('|').map(|s| s.trim().to_string()).collect(),
            )
        })
        .collect()
}

#[test]
fn the_malformed_corpus_gives_user_errors() {
    let mut count = 0;
    for (formula, expect) in lines("formulas.txt") {
        let e: Vec<&str> = expect.iter().map(String::as_str).collect();
        common::assert_user_error(
            &common::run(&["dfa", "--formula", &formula]),
            &e,
            &format!("formula {formula:?}"),
        );
        count += 1;
    }
    for (cmd, expect) in lines("commands.txt") {
        let args: Vec<&str> = cmd.split_whitespace().collect();
        let e: Vec<&str> = expect.iter().map(String::as_str).collect();
        common::assert_user_error(&common::run(&args), &e, &format!("command {cmd:?}"));
        count += 1;
    }
    let dir = common::root().join("tests/malformed/orderings");
    for f in std::fs::read_dir(&dir).unwrap() {
        let p = f.unwrap().path();
        let expect = common::expectations(&std::fs::read_to_string(&p).unwrap());
        let e: Vec<&str> = expect.iter().map(String::as_str).collect();
        common::assert_user_error(
            &common::run(&[
                "synth",
                "specs/arch3.toml",
                "--ordering",
                p.to_str().unwrap(),
            ]),
            &e,
            &p.display().to_string(),
        );
        count += 1;
    }
    count += std::fs::read_dir(common::root().join("tests/malformed/scenarios"))
        .unwrap()
        .count();
    assert!(count >= 40 + 40, "corpus of {count} inputs");
}

fn limit_run(args: &[&str], words: &[&str]) {
    let out = common::run(args);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
    assert!(!err.contains("panicked"), "{err}");
    for w in words {
        assert!(err.contains(w), "{args:?}: `{w}` missing in: {err}");
    }
    // With --json the report says which limit ended the run.
    let mut with_json: Vec<&str> = args.to_vec();
    with_json.push("--json");
    let out = common::run(&with_json);
    assert_eq!(out.status.code(), Some(2));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout)
        .unwrap_or_else(|e| panic!("{args:?}: no JSON report: {e}"));
    assert_eq!(v["status"], "limit");
    assert!(
        v["limit"].as_str().is_some() && v["phase"].as_str().is_some(),
        "{v}"
    );
}

#[test]
fn every_limit_ends_the_run_with_status_2() {
    let big = std::env::temp_dir().join(format!("probsynth-limits-{}.toml", std::process::id()));
    std::fs::write(
        &big,
        probsynth::gen::generate(&probsynth::gen::GenParams {
            family: probsynth::gen::Family::Arches,
            blocks: 7,
            ..Default::default()
        })
        .unwrap(),
    )
    .unwrap();
    let b = big.to_str().unwrap();
    limit_run(
        &["synth", b, "--engine", "explicit", "--timeout", "0.05"],
        &["--timeout"],
    );
    // Under `--encoding auto` the arches take the `class` quotient and end in about 0.05 s,
    // so a timeout of 0.05 s was a race; the concrete `object` model takes about 0.35 s.
    limit_run(
        &["synth", b, "--encoding", "object", "--timeout", "0.02"],
        &["--timeout"],
    );
    limit_run(
        &["synth", b, "--engine", "explicit", "--max-states", "1000"],
        &["--max-states", "explore"],
    );
    limit_run(
        &[
            "synth",
            "specs/temporal3.toml",
            "--engine",
            "explicit",
            "--max-iterations",
            "3",
            "--epsilon",
            "1e-12",
        ],
        &["--max-iterations", "solve"],
    );
    limit_run(
        &[
            "synth",
            "specs/temporal3.toml",
            "--max-iterations",
            "3",
            "--epsilon",
            "1e-12",
        ],
        &["--max-iterations", "solve"],
    );
    limit_run(
        &[
            "synth",
            "specs/temporal3.toml",
            "--sound",
            "--max-iterations",
            "3",
        ],
        &["--max-iterations", "sound"],
    );
    // A node limit below the model: the manager is made that small, so the build runs out
    // of decision-diagram memory; a limit just above the capacity floor trips the count
    // (blocks6's build holds 23,295 live nodes under `object`; since 841f014 the product no
    // longer builds the rows' one diagram, and the live nodes it checks stay under 40,000).
    limit_run(
        &["synth", b, "--encoding", "object", "--max-nodes", "1000"],
        &["decision-diagram memory", "build"],
    );
    limit_run(
        &[
            "synth",
            "specs/blocks6.toml",
            "--encoding",
            "object",
            "--max-nodes",
            "20000",
        ],
        &["--max-nodes"],
    );
    // The watchdog reads the resident memory every 50 ms: a limit below what the process
    // holds at its start ends the run at its next check (arches7's explicit run takes
    // about 1 s).
    limit_run(
        &["synth", b, "--engine", "explicit", "--max-memory", "1M"],
        &["--max-memory", "MiB passed 1.0 MiB"],
    );
    limit_run(
        &["synth", b, "--encoding", "object", "--max-memory", "1M"],
        &["--max-memory"],
    );
    std::fs::remove_file(big).ok();
}

fn explicit(
    sc: &probsynth::scenario::Scenario,
    cfg: &SolveConfig,
) -> probsynth::explicit::ExplicitSolution {
    let dfa = Dfa::from_formula(&sc.task.formula, &DfaLimits::default()).unwrap();
    probsynth::explicit::solve(
        &sc.domain,
        &sc.task.resolved,
        &dfa,
        cfg,
        &Limits::default(),
        &Silent,
    )
    .unwrap()
}

fn symbolic(
    sc: &probsynth::scenario::Scenario,
    enc: EncodingKind,
    cfg: &SolveConfig,
) -> probsynth::symbolic::SymbolicSolution {
    let dfa = Dfa::from_formula(&sc.task.formula, &DfaLimits::default()).unwrap();
    probsynth::symbolic::solve(
        sc,
        &dfa,
        &probsynth::symbolic::SymbolicConfig::new(enc),
        cfg,
        &Limits::default(),
        &Silent,
    )
    .unwrap()
}

#[test]
fn sound_bounds_contain_exact_values_where_end_components_abound() {
    let sound = SolveConfig {
        sound: true,
        ..SolveConfig::default()
    };
    // temporal3: waiting loops everywhere; exact 0.375^3 (see the scenario's header).
    let sc = common::load("temporal3");
    let exact = 0.375f64.powi(3);
    let plain = explicit(
        &sc,
        &SolveConfig {
            sound: false,
            ..SolveConfig::default()
        },
    )
    .pmax();
    assert!(
        (plain - exact).abs() > SolveConfig::default().epsilon,
        "plain value iteration was expected to stop early here: {plain}"
    );
    let e = explicit(&sc, &sound).bounds().unwrap();
    assert!(
        e.0 <= exact && exact <= e.1 && e.1 - e.0 < 1e-6,
        "explicit {e:?}"
    );
    for enc in [EncodingKind::Object, EncodingKind::Occupancy] {
        let s = symbolic(&sc, enc, &sound).bounds().unwrap();
        assert!(
            s.0 <= exact && exact <= s.1 && s.1 - s.0 < 1e-6,
            "{enc:?} {s:?}"
        );
    }
    // A robot that can wait forever (an end component) and whose one risky place drops
    // the block into else on failure, which the task forbids: Pmax = p exactly.
    let p = 0.7;
    let sc = common::parse(&format!(
        "[domain]\nlocations = [\"a\", \"b\"]\nobjects = [{{ name = \"o\", at = \"a\" }}]\n[robot]\nsuccess = {p}\non_failure = \"drop\"\nwait = true\n[human]\nnoop = 1.0\n[task]\nltlf = \"F at(o, b) & G !at(o, else)\"\n"
    ));
    let e = explicit(&sc, &sound);
    let (lo, hi) = e.bounds().unwrap();
    assert!(lo <= p && p <= hi && hi - lo < 1e-6, "{lo} {hi}");
    let class = Class::of_states(e.product.num_states(), |s| e.prob1[s], |s| e.prob0[s]);
    let sys = System::from_rows(&e.product.matrix, &class);
    let mecs =
        probsynth::numeric::graph::maximal_end_components(&sys, &vec![true; sys.num_states()]);
    assert!(!mecs.is_empty(), "the waiting loop is an end component");
    let (lo, hi) = symbolic(&sc, EncodingKind::Object, &sound)
        .bounds()
        .unwrap();
    assert!(lo <= p && p <= hi && hi - lo < 1e-6, "symbolic {lo} {hi}");
}

#[test]
fn runs_are_deterministic() {
    let dir = std::env::temp_dir();
    for engine in ["symbolic", "explicit"] {
        let mut outs = Vec::new();
        for k in 0..2 {
            let pf = dir.join(format!(
                "probsynth-det-{}-{engine}-{k}.json",
                std::process::id()
            ));
            let out = common::run(&[
                "synth",
                "specs/compound5.toml",
                "--engine",
                engine,
                "--json",
                "--policy",
                pf.to_str().unwrap(),
            ]);
            assert!(out.status.success());
            let mut v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
            v.as_object_mut().unwrap().remove("times_s");
            v.as_object_mut().unwrap().remove("peak_rss_bytes");
            outs.push((v, std::fs::read(&pf).unwrap()));
            std::fs::remove_file(pf).ok();
        }
        assert_eq!(outs[0].0, outs[1].0, "{engine}: reports differ");
        assert!(outs[0].1 == outs[1].1, "{engine}: policy files differ");
    }
}

fn mutate(text: &str, ops: &[(usize, u8, u8)]) -> String {
    let mut bytes = text.as_bytes().to_vec();
    for &(pos, kind, val) in ops {
        if bytes.is_empty() {
            break;
        }
        let i = pos % bytes.len();
        match kind % 4 {
            0 => bytes[i] = val,
            1 => {
                bytes.remove(i);
            }
            2 => bytes.insert(i, b"[]{}=,\"#.-0123456789abc_ \n"[val as usize % 26]),
            _ => {
                let j = (i + val as usize) % bytes.len();
                bytes.swap(i, j);
            }
        }
    }
    String::from_utf8_lossy(&bytes).into_owned()
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(400))]

    #[test]
    fn random_text_never_panics_the_readers(s in ".{0,300}") {
        let _ = probsynth::scenario::parse_str(&s, "fuzz", "fuzz");
        if let Ok(f) = probsynth::ltlf::parse_formula(&s) {
            let _ = Dfa::from_formula(&f, &DfaLimits { max_states: 2000, deadline: None, cancel: None, max_nodes: None, ..DfaLimits::default() });
            let _ = probsynth::ltlf::parse_formula(&f.to_string()).unwrap();
        }
        let _ = probsynth::encoding::Ordering::from_toml(&s, "fuzz");
    }

    #[test]
    fn mutated_bundled_files_never_panic(idx in 0usize..8, ops in prop::collection::vec((any::<usize>(), any::<u8>(), any::<u8>()), 1..8)) {
        let files = common::bundled();
        let text = std::fs::read_to_string(&files[idx % files.len()]).unwrap();
        let m = mutate(&text, &ops);
        if let Ok(sc) = probsynth::scenario::parse_str(&m, "mutant", "mutant") {
            // A mutant that still reads must still build its automaton.
            let _ = Dfa::from_formula(&sc.task.formula, &DfaLimits { max_states: 5000, deadline: None, cancel: None, max_nodes: None, ..DfaLimits::default() });
        }
    }

    #[test]
    fn mutated_formulas_never_panic(idx in 0usize..8, ops in prop::collection::vec((any::<usize>(), any::<u8>(), any::<u8>()), 1..6)) {
        let files = common::bundled();
        let sc = probsynth::scenario::load(&files[idx % files.len()]).unwrap();
        let m = mutate(&sc.task.text, &ops);
        if let Ok(f) = probsynth::ltlf::parse_formula(&m) {
            let _ = Dfa::from_formula(&f, &DfaLimits { max_states: 5000, deadline: None, cancel: None, max_nodes: None, ..DfaLimits::default() });
        }
    }
}
