//! Slowly mixing chains (issue: the numeric core never stuck). Towers of named blocks with
//! a safety clause leave their large block after exponentially many expected steps (the
//! robot digs down to the bottom while the human keeps stacking interchangeable blocks:
//! 2.7e3 steps at 8 blocks, 7.7e7 at 11, 1.4e18 at 20), where value iteration cannot
//! close its bounds and an `f64` certificate cannot be tighter than 1e-16 times that
//! time. The `class` quotient of `guarded-tower` must answer with sound bounds within
//! 2 epsilon and few sweeps, under every sound method, and agree with `location` where
//! `location` still answers; past what double-double certificates reach, the run ends at
//! once with a limit error naming the precision, never at the iteration bound.

mod common;

use probsynth::config::{Limits, SolveConfig, SoundMethod};
use probsynth::dfa::{Dfa, DfaLimits};
use probsynth::encoding::{EncodingKind, Ordering};
use probsynth::gen::{self, Family, GenParams};
use probsynth::progress::Silent;
use probsynth::scenario::Scenario;
use probsynth::symbolic::{self, SymbolicConfig};

/// `guarded-tower` of `n` blocks, with its task replaced by `task` (`{top}` the top
/// location) when given.
fn tower(n: usize, task: Option<&str>) -> Scenario {
    let text = gen::generate(&GenParams {
        family: Family::GuardedTower,
        blocks: n,
        ..GenParams::default()
    })
    .unwrap();
    let text = match task {
        None => text,
        Some(t) => {
            let t = t.replace("{top}", &format!("t{n}"));
            let start = text.find("ltlf = ").unwrap();
            let end = start + text[start..].find('\n').unwrap();
            format!("{}ltlf = \"{t}\"{}", &text[..start], &text[end..])
        }
    };
    common::parse(&text)
}

/// Bounds at the initial state, and the sweeps the solver took.
fn bounds(sc: &Scenario, enc: EncodingKind, method: SoundMethod) -> ((f64, f64), u64) {
    let dfa = Dfa::from_formula(&sc.task.formula, &DfaLimits::default()).unwrap();
    let mut cfg = SymbolicConfig::new(enc);
    cfg.ordering = Ordering::default_for(enc);
    let solve = SolveConfig {
        sound_method: method,
        ..SolveConfig::default()
    };
    let sol = symbolic::solve(sc, &dfa, &cfg, &solve, &Limits::default(), &Silent)
        .unwrap_or_else(|e| panic!("{} under {enc:?}, {method:?}: {e}", sc.name));
    (sol.initial_bounds.unwrap(), sol.iterations)
}

fn assert_tight((lo, hi): (f64, f64), what: &str) {
    assert!(
        0.0 < lo && lo <= hi && hi < 1.0 && hi - lo <= 2e-6,
        "{what}: [{lo}, {hi}]"
    );
}

fn assert_overlap(a: (f64, f64), b: (f64, f64), what: &str) {
    assert!(
        a.0 <= b.1 && b.0 <= a.1,
        "{what}: {a:?} and {b:?} are disjoint"
    );
}

/// The tasks: the family's own, a third named block that must stay at `t2` once there,
/// and a third named block that must end at `t2` (elsewhere than where it starts).
const TASKS: [Option<&str>; 3] = [
    None,
    Some("F (at(b1, t1) & at(b2, {top})) & G (at(b1, t1) -> G at(b1, t1)) & G (at(b3, t2) -> G at(b3, t2))"),
    Some("F (at(b1, t1) & at(b2, {top}) & at(b3, t2)) & G (at(b1, t1) -> G at(b1, t1))"),
];

#[test]
fn the_class_quotient_of_large_guarded_towers_answers_in_few_sweeps() {
    for n in [11, 15, 20] {
        let sc = tower(n, None);
        let (b, sweeps) = bounds(&sc, EncodingKind::Class, SoundMethod::Auto);
        assert_tight(b, &sc.name);
        // 1,000,068 sweeps before the fix, at the iteration bound.
        assert!(sweeps < 1000, "{}: {sweeps} sweeps", sc.name);
    }
}

#[test]
fn every_sound_method_answers_where_value_iteration_stalls() {
    let sc = tower(11, None);
    let all: Vec<((f64, f64), SoundMethod)> = [
        SoundMethod::Auto,
        SoundMethod::Interval,
        SoundMethod::Optimistic,
        SoundMethod::Policy,
    ]
    .into_iter()
    .map(|m| {
        let (b, sweeps) = bounds(&sc, EncodingKind::Class, m);
        assert_tight(b, &format!("{m:?}"));
        assert!(sweeps < 1000, "{m:?}: {sweeps} sweeps");
        (b, m)
    })
    .collect();
    for (a, m) in &all {
        for (b, k) in &all {
            assert_overlap(*a, *b, &format!("{m:?} against {k:?}"));
        }
    }
}

#[test]
fn the_quotient_agrees_with_location_on_named_towers() {
    for task in TASKS {
        for n in [6, 7] {
            let sc = tower(n, task);
            let q = bounds(&sc, EncodingKind::Class, SoundMethod::Auto).0;
            let l = bounds(&sc, EncodingKind::Location, SoundMethod::Auto).0;
            let what = format!("{} with {task:?}", sc.name);
            assert_tight(q, &what);
            assert_tight(l, &what);
            assert_overlap(q, l, &what);
        }
        // Past where location answers in a test's time, the quotient still does.
        let sc = tower(14, task);
        let (b, sweeps) = bounds(&sc, EncodingKind::Class, SoundMethod::Auto);
        assert_tight(b, &format!("{} with {task:?}", sc.name));
        assert!(sweeps < 1000, "{}: {sweeps} sweeps", sc.name);
    }
}

#[test]
fn past_double_double_the_run_names_the_precision_at_once() {
    let path = std::env::temp_dir().join(format!("probsynth-g25-{}.toml", std::process::id()));
    let text = gen::generate(&GenParams {
        family: Family::GuardedTower,
        blocks: 25,
        ..GenParams::default()
    })
    .unwrap();
    std::fs::write(&path, text).unwrap();
    let out = common::run_path(&["synth", "--quiet", "--encoding", "class"], &path);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(
        err.contains("precision") && err.contains("expected steps") && err.contains("solve"),
        "{err}"
    );
    assert!(!err.contains("--max-iterations"), "{err}");
    let _ = std::fs::remove_file(&path);
}
