//! Dynamic reordering (issue 27): it changes no number. On every bundled scenario under
//! the concrete and the quotient encodings, `--reorder once` and `auto` (each search) give
//! the same state counts, sound bounds equal to the last bit (the sparse solver numbers
//! the undecided states independently of the variable order) and the same values at every
//! state of the policy table; the order a run ends with, saved as an ordering file's
//! `levels` and replayed, gives the same node counts; an ordering file's `reorder`, `reorder_method`
//! keys are used (the flags win), and bad `levels` or keys are errors naming them.
//! (That functions keep their truth tables across random orders and every search is the
//! property test in `src/dd/reorder.rs`.)

mod common;

use probsynth::config::{Limits, SolveConfig};
use probsynth::dfa::{Dfa, DfaLimits};
use probsynth::encoding::EncodingKind;
use probsynth::progress::Silent;
use probsynth::symbolic::{self, Reorder, ReorderMethod, ReorderWhen, SymbolicConfig};

#[test]
fn reordering_changes_no_number() {
    let methods = [
        ReorderMethod::Sift,
        ReorderMethod::GroupSift,
        ReorderMethod::Window2,
        ReorderMethod::Window3,
        ReorderMethod::Converge,
    ];
    let (mut reordered, mut automatic) = (0, 0);
    let (mut entries, mut same_actions) = (0usize, 0usize);
    for (i, path) in common::bundled().iter().enumerate() {
        let sc = probsynth::scenario::load(path).unwrap();
        let dfa = Dfa::from_formula(&sc.task.formula, &DfaLimits::default()).unwrap();
        let mut encs = vec![EncodingKind::Object, EncodingKind::Location];
        if sc.classes().0.len() < sc.domain.num_objects() {
            encs.push(EncodingKind::Class);
        }
        for (j, &enc) in encs.iter().enumerate() {
            let run = |reorder: Reorder| {
                let mut cfg = SymbolicConfig::new(enc);
                cfg.reorder = reorder;
                symbolic::solve(
                    &sc,
                    &dfa,
                    &cfg,
                    &SolveConfig::default(),
                    &Limits::default(),
                    &Silent,
                )
                .unwrap_or_else(|e| panic!("{} {enc:?}: {e}", sc.name))
            };
            let fixed = run(Reorder::default());
            // A different search per scenario and encoding, so that all are exercised.
            let method = methods[(i + j) % methods.len()];
            // Once and CUDD's automatic rule in turn.
            let when = if (i + j) % 2 == 0 {
                ReorderWhen::Once
            } else {
                ReorderWhen::Auto
            };
            let moved = run(Reorder {
                when,
                method,
                max_growth: 1.2,
                // No time budget: the same reorderings on any machine.
                budget: None,
            });
            let what = format!("{} {} {} {when:?}", sc.name, enc.name(), method.name());
            match moved.mdp.reordering() {
                Some(r) => {
                    if when == ReorderWhen::Once {
                        assert_eq!(r.runs, 1, "{what}");
                        assert!(
                            r.stats.nodes_after <= r.stats.nodes_before,
                            "{what}: {:?}",
                            r.stats
                        );
                    } else {
                        assert!(r.runs >= 1, "{what}");
                        automatic += r.runs;
                    }
                    assert_eq!(r.order, moved.mdp.level_names(), "{what}");
                    if r.order != fixed.mdp.level_names() {
                        reordered += 1;
                    }
                }
                // The automatic rule waits for 4004 live nodes.
                None => assert_eq!(when, ReorderWhen::Auto, "{what}"),
            }
            assert_eq!(fixed.mdp_states, moved.mdp_states, "{what}");
            assert_eq!(fixed.product_states, moved.product_states, "{what}");
            // Equal to the last bit: the system the numeric core solves is the same.
            let (a, b) = (fixed.bounds().unwrap(), moved.bounds().unwrap());
            assert_eq!(a.0.to_bits(), b.0.to_bits(), "{what}: {a:?} {b:?}");
            assert_eq!(a.1.to_bits(), b.1.to_bits(), "{what}: {a:?} {b:?}");
            let table = |s: &symbolic::SymbolicSolution| {
                s.policy_table(&sc.name, &sc.domain, &dfa, 1 << 20).unwrap()
            };
            // The values are equal at every state both policies reach; the actions may
            // differ only where optimal choices tie among the states the precomputation
            // decides (its strategies are read off diagrams in their order).
            let (tf, tm) = (table(&fixed), table(&moved));
            let at: std::collections::HashMap<(&str, usize), &probsynth::policy::PolicyEntry> = tf
                .entries
                .iter()
                .map(|e| ((e.state.as_str(), e.dfa), e))
                .collect();
            let mut shared = 0;
            for e in &tm.entries {
                if let Some(f) = at.get(&(e.state.as_str(), e.dfa)) {
                    shared += 1;
                    assert_eq!(
                        f.value.to_bits(),
                        e.value.to_bits(),
                        "{what}: {} q{}",
                        e.state,
                        e.dfa
                    );
                    if f.action == e.action {
                        same_actions += 1;
                    }
                }
            }
            assert!(shared > 0, "{what}");
            entries += shared;
        }
    }
    // The searches found other orders somewhere (else the test shows nothing).
    assert!(
        reordered >= 5,
        "only {reordered} runs ended in another order"
    );
    assert!(
        automatic >= 3,
        "the automatic rule reordered {automatic} times"
    );
    // Ties are the exception: most states keep their action.
    assert!(
        2 * same_actions > entries,
        "{same_actions} of {entries} actions kept"
    );
}

use common::json;

#[test]
fn a_saved_order_replays_with_the_same_node_counts() {
    let dir = std::env::temp_dir().join(format!("probsynth-reorder-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let saved = dir.join("blocks6-location.toml");
    let saved_s = saved.to_str().unwrap();
    let a = json(&[
        "synth",
        "specs/blocks6.toml",
        "--encoding",
        "location",
        "--reorder",
        "once",
        "--reorder-method",
        "group-sift",
        "--save-ordering",
        saved_s,
        "--json",
    ]);
    let r = &a["dd"]["reordering"];
    assert_eq!(r["method"], "group-sift");
    assert_eq!(r["reorderings"], 1);
    assert!(
        r["nodes_after"].as_u64().unwrap() < r["nodes_before"].as_u64().unwrap(),
        "{r}"
    );
    let text = std::fs::read_to_string(&saved).unwrap();
    assert!(text.contains("levels = ["), "{text}");
    let b = json(&[
        "synth",
        "specs/blocks6.toml",
        "--ordering",
        saved_s,
        "--json",
    ]);
    assert!(b["dd"]["reordering"].is_null());
    assert_eq!(a["dd"]["transition"], b["dd"]["transition"]);
    assert_eq!(a["dd"]["reachable"], b["dd"]["reachable"]);
    assert_eq!(a["pmax_bounds"], b["pmax_bounds"]);
    assert!(
        b["ordering"].as_str().unwrap().contains("levels as listed"),
        "{}",
        b["ordering"]
    );
    // The saved levels are the reordered run's order, and the replay keeps them.
    let order: Vec<String> = r["order"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_str().unwrap().to_string())
        .collect();
    let replay = dir.join("replay.toml");
    let c = json(&[
        "synth",
        "specs/blocks6.toml",
        "--ordering",
        saved_s,
        "--save-ordering",
        replay.to_str().unwrap(),
        "--json",
    ]);
    assert_eq!(c["dd"]["transition"], a["dd"]["transition"]);
    let replayed = probsynth::encoding::Ordering::from_toml(
        &std::fs::read_to_string(&replay).unwrap(),
        "replay",
    )
    .unwrap();
    assert_eq!(replayed.levels, order);
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn ordering_file_keys_work_and_bad_ones_are_errors_naming_them() {
    let dir = std::env::temp_dir().join(format!("probsynth-levels-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let write = |name: &str, body: &str| {
        let p = dir.join(name);
        std::fs::write(&p, format!("encoding = \"location\"\n{body}\n")).unwrap();
        p.to_str().unwrap().to_string()
    };
    // A file with `body`, refused with a message naming the file and `expect`.
    let refused = |name: &str, body: &str, expect: &[&str], what: &str| {
        let path = write(name, body);
        let out = common::run(&["synth", "specs/blocks3.toml", "--ordering", &path]);
        let mut all = vec![name];
        all.extend_from_slice(expect);
        common::assert_user_error(&out, &all, what);
    };
    refused(
        "unknown.toml",
        "levels = [\"nowhere.0\"]",
        &["no variable `nowhere.0`"],
        "unknown level",
    );
    refused(
        "twice.toml",
        "levels = [\"q.0\", \"q.0\"]",
        &["`q.0` is listed twice"],
        "repeated level",
    );
    refused(
        "short.toml",
        "levels = [\"q.0\"]",
        &["is missing"],
        "missing level",
    );
    refused(
        "bad.toml",
        "reorder = \"sometimes\"",
        &["reorder: unknown value `sometimes`"],
        "reorder key",
    );
    refused(
        "bad-method.toml",
        "reorder_method = \"shuffle\"",
        &["reorder_method: unknown search `shuffle`"],
        "method key",
    );
    // The keys of a good file are used; the flags win over them.
    let good = write(
        "good.toml",
        "reorder = \"auto\"\nreorder_method = \"window2\"",
    );
    let r = json(&["synth", "specs/blocks6.toml", "--ordering", &good, "--json"]);
    assert_eq!(r["dd"]["reordering"]["method"], "window2", "{}", r["dd"]);
    let r = json(&[
        "synth",
        "specs/blocks6.toml",
        "--ordering",
        &good,
        "--reorder-method",
        "sift",
        "--json",
    ]);
    assert_eq!(r["dd"]["reordering"]["method"], "sift", "{}", r["dd"]);
    let r = json(&[
        "synth",
        "specs/blocks6.toml",
        "--ordering",
        &good,
        "--reorder",
        "none",
        "--json",
    ]);
    assert!(r["dd"]["reordering"].is_null(), "{}", r["dd"]);
    let out = common::run(&[
        "synth",
        "specs/blocks3.toml",
        "--engine",
        "explicit",
        "--save-ordering",
        dir.join("x.toml").to_str().unwrap(),
    ]);
    common::assert_user_error(&out, &["--save-ordering"], "explicit engine");
    let out = common::run(&[
        "synth",
        "specs/blocks3.toml",
        "--reorder",
        "once",
        "--max-growth",
        "0.5",
    ]);
    common::assert_user_error(&out, &["--max-growth 0.5"], "growth below 1");
    refused(
        "bad-budget.toml",
        "reorder_budget = -1.0",
        &["reorder_budget: -1", "above 0"],
        "budget key",
    );
    let out = common::run(&[
        "synth",
        "specs/blocks3.toml",
        "--reorder",
        "auto",
        "--reorder-budget",
        "0",
    ]);
    common::assert_user_error(&out, &["--reorder-budget", "above 0"], "budget flag");
    // `inf` from the file: CUDD's rule alone; the first reordering runs on every block.
    let unbounded = write("unbounded.toml", "reorder = \"auto\"\nreorder_budget = inf");
    let r = json(&[
        "synth",
        "specs/blocks6.toml",
        "--ordering",
        &unbounded,
        "--json",
    ]);
    assert_eq!(r["dd"]["reordering"]["budget_cut"], false, "{}", r["dd"]);
    // The exact search refuses models of more than 10 meta-variables, naming the limit
    // (temporal3 under `location` has 13), before anything is built.
    let out = common::run(&[
        "synth",
        "specs/temporal3.toml",
        "--encoding",
        "location",
        "--reorder",
        "once",
        "--reorder-method",
        "exact",
    ]);
    common::assert_user_error(
        &out,
        &["--reorder-method exact", "at most 10", "has 13"],
        "exact too large",
    );
    std::fs::remove_dir_all(&dir).ok();
}

/// The exact search is a minimum: no group order it could take has fewer live nodes, so
/// group sifting (which searches the same orders) never ends below it.
#[test]
fn the_exact_order_is_no_larger_than_group_sifting() {
    for (sc, enc) in [
        ("specs/blocks3.toml", "location"),
        ("specs/blocks4.toml", "object"),
    ] {
        let after = |method: &str| {
            let r = json(&[
                "synth",
                sc,
                "--encoding",
                enc,
                "--reorder",
                "once",
                "--reorder-method",
                method,
                "--json",
            ]);
            r["dd"]["reordering"]["nodes_after"].as_u64().unwrap()
        };
        let (exact, group) = (after("exact"), after("group-sift"));
        assert!(
            exact <= group,
            "{sc} {enc}: exact {exact}, group-sift {group}"
        );
    }
}

/// The poor ordering (groups dfa, state, action; current bits blocked above the
/// next ones; lsb first) makes the frame conditions `m = m'` exponential in the unchanged
/// bits, and `--reorder auto` must be asked between the conjunctions that make them.
/// Asked only between whole frames, the first reordering met 2.7 M live nodes on blocks6
/// under `location` and 1.2 M on the 8-block named tower under `class`; between the
/// conjunctions, neither run holds 200,000, and blocks6 ends with a relation within 1.5x
/// of the default ordering's (the tower's quotient at 1.6x: 8,215 against 5,125).
#[test]
fn auto_mends_a_blocked_order_before_its_frames_explode() {
    let dir = std::env::temp_dir().join(format!("probsynth-frames-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let tower = dir.join("named-tower8.toml");
    let tower = tower.to_str().unwrap();
    common::run_ok(&["gen", "named-tower", "--blocks", "8", "-o", tower]);
    for (path, encoding, factor) in [
        ("specs/blocks6.toml", "location", 1.5),
        (tower, "class", 2.0),
    ] {
        let default = json(&["synth", path, "--encoding", encoding, "--json"]);
        let poor = json(&[
            "synth",
            path,
            "--encoding",
            encoding,
            "--groups",
            "dfa,state,action",
            "--interleave",
            "false",
            "--bits",
            "lsb",
            "--reorder",
            "auto",
            "--max-nodes",
            "200000",
            "--json",
        ]);
        assert_eq!(poor["pmax_bounds"], default["pmax_bounds"], "{path}");
        assert_eq!(poor["product_states"], default["product_states"], "{path}");
        let (p, d) = (
            poor["dd"]["transition"].as_f64().unwrap(),
            default["dd"]["transition"].as_f64().unwrap(),
        );
        assert!(
            p <= factor * d,
            "{path}: transition nodes {p} against the default's {d}"
        );
        assert!(poor["dd"]["reordering"]["reorderings"].as_u64().unwrap() >= 1);
    }
    std::fs::remove_dir_all(&dir).ok();
}
