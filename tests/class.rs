//! The `class` encoding (issue: large block counts): the reader's classes and their
//! reasons, `occupancy` as its one-class case, and, by property test, that swapping
//! objects of one class changes neither the policy's value nor its abstract action, and
//! that the concrete action follows the swap. Agreement with `object` and the explicit
//! engine on every bundled scenario (Pmax, orbit counts, the policy achieving Pmax) is
//! in `crosscheck.rs`; games in `reactive.rs`.

mod common;

use std::sync::LazyLock;

use probsynth::config::{Limits, SolveConfig};
use probsynth::dfa::{Dfa, DfaLimits};
use probsynth::domain::{ObjId, RobotAction, State};
use probsynth::encoding::{EncodingKind, Ordering};
use probsynth::explicit::{self, ExplicitSolution};
use probsynth::progress::Silent;
use probsynth::scenario::Scenario;
use probsynth::symbolic::{self, SymbolicConfig, SymbolicSolution};
use proptest::prelude::*;

fn symbolic(sc: &Scenario, enc: EncodingKind) -> SymbolicSolution {
    let dfa = Dfa::from_formula(&sc.task.formula, &DfaLimits::default()).unwrap();
    let mut cfg = SymbolicConfig::new(enc);
    cfg.ordering = Ordering::default_for(enc);
    symbolic::solve(
        sc,
        &dfa,
        &cfg,
        &SolveConfig::default(),
        &Limits::default(),
        &Silent,
    )
    .unwrap()
}

fn names(sc: &Scenario) -> Vec<Vec<String>> {
    sc.classes().0.names(&sc.domain)
}

#[test]
fn the_reader_finds_the_classes_and_says_why() {
    let arch3 = common::load("arch3");
    assert_eq!(names(&arch3), vec![vec!["red"], vec!["yellow", "blue"]]);
    let why = arch3.classes().1;
    assert!(
        why[0].contains("{red}") && why[0].contains("success 0.8"),
        "{why:?}"
    );
    let gt = common::load("guarded-tower6");
    assert_eq!(
        names(&gt),
        vec![
            vec!["b1".to_string()],
            vec!["b2".into()],
            vec!["b3".into(), "b4".into(), "b5".into(), "b6".into()]
        ]
    );
    let why = gt.classes().1;
    assert!(why[0].contains("named by the task") && why[1].contains("named by the task"));
    let b4 = common::load("blocks4");
    assert_eq!(names(&b4).len(), 1, "no object named, all alike");
}

#[test]
fn occupancy_is_the_class_encoding_of_one_class() {
    for name in ["blocks4", "temporal3", "compound5"] {
        let sc = common::load(name);
        assert!(sc.occupancy_allowed().is_ok(), "{name}");
        let (occ, cls) = (
            symbolic(&sc, EncodingKind::Occupancy),
            symbolic(&sc, EncodingKind::Class),
        );
        assert_eq!(occ.mdp_states, cls.mdp_states, "{name}");
        assert_eq!(occ.product_states, cls.product_states, "{name}");
        assert_eq!(occ.bounds(), cls.bounds(), "{name}");
    }
}

#[test]
fn the_command_line_names_the_classes_and_policy_files_keep_them() {
    let dir = std::env::temp_dir().join(format!("probsynth-class-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let pol = dir.join("arch3.json");
    let spec = common::root().join("specs/arch3.toml");
    let out = common::run(&[
        "synth",
        spec.to_str().unwrap(),
        "--encoding",
        "class",
        "--policy",
        pol.to_str().unwrap(),
        "--json",
        "--quiet",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["classes"].as_array().map(Vec::len), Some(2), "{v}");
    let t: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&pol).unwrap()).unwrap();
    assert_eq!(t["quotient"], true);
    assert_eq!(
        t["classes"],
        serde_json::json!([["red"], ["yellow", "blue"]])
    );
    // Both alike blocks in `else`: the table's class pick becomes a concrete pick of the
    // first of them.
    let out = common::run(&[
        "policy",
        spec.to_str().unwrap(),
        "--policy",
        pol.to_str().unwrap(),
        "--state",
        "red=left,yellow=else,blue=else",
    ]);
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(text.starts_with("action: "), "{text}");
    std::fs::remove_dir_all(&dir).ok();
}

struct Fixture {
    sc: Scenario,
    ex: ExplicitSolution,
    sym: SymbolicSolution,
}

fn fixture(name: &str) -> Fixture {
    let sc = common::load(name);
    let dfa = Dfa::from_formula(&sc.task.formula, &DfaLimits::default()).unwrap();
    let ex = explicit::solve(
        &sc.domain,
        &sc.task.resolved,
        &dfa,
        &SolveConfig::default(),
        &Limits::default(),
        &Silent,
    )
    .unwrap();
    let sym = symbolic(&sc, EncodingKind::Class);
    Fixture { sc, ex, sym }
}

static TOWER: LazyLock<Fixture> = LazyLock::new(|| fixture("guarded-tower6"));
static ARCH: LazyLock<Fixture> = LazyLock::new(|| fixture("arch3"));

/// Applies a permutation of the objects (`perm[o]` takes `o`'s place).
fn permuted(s: &State, perm: &[ObjId]) -> State {
    let mut t = s.clone();
    for (o, &p) in perm.iter().enumerate() {
        t = t.with_loc(p, s.loc(o as ObjId));
    }
    t
}

/// Swapping objects within classes: the same entry, and the concrete action moves the
/// object of the same class from the same place.
fn check_swap(f: &Fixture, state: usize, seed: u64) -> Result<(), TestCaseError> {
    let d = &f.sc.domain;
    let classes = f.sym.classes().expect("a quotient");
    let (m, q) = f.ex.product.states[state % f.ex.product.num_states()];
    let s = &f.ex.mdp.states[m as usize];
    // A permutation inside each class, from the seed.
    let mut perm: Vec<ObjId> = (0..d.num_objects() as ObjId).collect();
    let mut x = seed;
    for members in &classes.members {
        for i in (1..members.len()).rev() {
            x = x
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            let j = (x >> 33) as usize % (i + 1);
            perm.swap(members[i] as usize, members[j] as usize);
        }
    }
    let t = permuted(s, &perm);
    let (a, b) = (
        f.sym.lookup(d, s, q as usize).expect("reachable"),
        f.sym
            .lookup(d, &t, q as usize)
            .expect("a swap of a reachable state"),
    );
    prop_assert_eq!(&a.action, &b.action);
    prop_assert!((a.value - b.value).abs() < 1e-12);
    let act = |st: &State, e| probsynth::policy::concrete_action(d, Some(classes), e, st);
    match (act(s, &a), act(&t, &b)) {
        (None, None) => {}
        (Some(RobotAction::Pick(o)), Some(RobotAction::Pick(p))) => {
            prop_assert_eq!(s.loc(o), t.loc(p));
            prop_assert_eq!(classes.of[o as usize], classes.of[p as usize]);
        }
        (Some(RobotAction::Place(o, l)), Some(RobotAction::Place(p, k))) => {
            prop_assert_eq!(l, k);
            prop_assert_eq!(classes.of[o as usize], classes.of[p as usize]);
        }
        (Some(RobotAction::Wait), Some(RobotAction::Wait)) => {}
        (x, y) => prop_assert!(false, "{x:?} in {s:?} but {y:?} in {t:?}"),
    }
    // The concrete action is enabled in the concrete state.
    if let Some(c) = act(&t, &b) {
        prop_assert!(d.robot_actions(&t).contains(&c), "{c:?} in {t:?}");
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    #[test]
    fn swaps_within_a_class_keep_the_policy(state in 0usize..1_000_000, seed: u64) {
        check_swap(&TOWER, state, seed)?;
        check_swap(&ARCH, state, seed)?;
    }
}
