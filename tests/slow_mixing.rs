//! Slowly mixing chains (issue: the numeric core never stuck). Towers of named blocks with
//! a safety clause leave their large block after exponentially many expected steps (the
//! robot digs down to the bottom while the human keeps stacking interchangeable blocks:
//! 2.7e3 steps at 8 blocks, 7.7e7 at 11, 1.4e18 at 20), where value iteration cannot
//! close its bounds and an `f64` certificate cannot be tighter than 1e-16 times that
//! time. The `class` quotient of `guarded-tower` must answer with sound bounds within
//! 2 epsilon and few sweeps, under every sound method, and agree with `location` where
//! `location` still answers. Past what double-double certificates reach (25 and 30
//! blocks: 1e26 and more expected steps) quad-double ones answer, checked on a walk with
//! a closed form; past quad-double too (a tolerance of 1e-70), the run ends at once with a
//! limit error naming the precision, never at the iteration bound.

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
fn past_double_double_quad_double_certificates_answer() {
    // 25 blocks: a block of 646 states leaving after 8.7e25 expected steps (its choices
    // near the optimum), 30 blocks: 926 states after 1.5e27, and one of 18,850.
    for n in [25, 30] {
        let sc = tower(n, None);
        let (b, sweeps) = bounds(&sc, EncodingKind::Class, SoundMethod::Auto);
        assert_tight(b, &sc.name);
        assert!(sweeps < 1000, "{}: {sweeps} sweeps", sc.name);
    }
}

/// A walk on `1..=n` that drifts up (15/16) away from its one exit below (state 1 to
/// value 0 with 1/16) and leaves at the top rarely (state `n` to value 1 with 2^-96, and
/// stays otherwise); every state has a second choice that first stays with 1/2 and then
/// moves as the first, so the two tie and the second takes twice as long. At 25 states
/// the walk leaves after about 5e28 expected steps: a double-double certificate ends
/// near 1e-31 times that, far past 1e-6. The closed form below agrees with an exact
/// rational solution of the chain (by hand, in Python's `fractions`) to 16 digits at 3,
/// 5, 20 and 25 states.
fn slow_walk(n: u32) -> (probsynth::numeric::System, Vec<f64>) {
    let (up, down, top) = (15.0 / 16.0, 1.0 / 16.0, (2.0f64).powi(-96));
    let mut b = probsynth::numeric::SystemBuilder::new();
    for i in 1..=n {
        let s = i - 1;
        for slow in [1.0, 0.5] {
            if slow < 1.0 {
                b.own(s, 1.0 - slow);
            }
            let (mut one, mut zero) = (0.0, 0.0);
            if i < n {
                b.own(s + 1, slow * up);
            } else {
                one = slow * top;
                b.own(s, slow * (up - top));
            }
            if i > 1 {
                b.own(s - 1, slow * down);
            } else {
                zero = slow * down;
            }
            b.end_choice(one, zero);
        }
        b.end_state(0.0, 0.0);
    }
    // The closed form: from state j the walk reaches n before 0 with (1 - rho^j) / (1 -
    // rho^n), rho = 1/15; from n it leaves at the top with `top` per step and falls to 0
    // with `down` times the chance of missing n again from n - 1.
    let rho: f64 = 1.0 / 15.0;
    let reach = |j: u32| (1.0 - rho.powi(j as i32)) / (1.0 - rho.powi(n as i32));
    // 1 - reach(n - 1), without the cancellation.
    let miss = rho.powi(n as i32 - 1) * (1.0 - rho) / (1.0 - rho.powi(n as i32));
    let at_top = top / (top + down * miss);
    let exact = (1..=n).map(|j| reach(j) * at_top).collect();
    (b.finish(), exact)
}

#[test]
fn walks_past_f64_and_double_double_are_bounded_around_their_closed_form() {
    // 3 and 10 states: optimistic value iteration (before every update was rounded
    // outward, it "verified" [0, 9.7e-7] in two sweeps, and at 20 states the same against
    // 4.5e-6); 20: policy iteration in double-double; 25 (5e28 expected steps):
    // quad-double.
    for n in [3, 10, 15, 20, 25] {
        let (sys, exact) = slow_walk(n);
        let sol = probsynth::numeric::sound::solve(
            &sys,
            &SolveConfig::default(),
            &Limits::default(),
            &Silent,
        )
        .unwrap();
        let upper = sol.upper.unwrap();
        for (j, &x) in exact.iter().enumerate() {
            let (lo, hi) = (sol.lower[j], upper[j]);
            // The closed form in f64 is within a few ulps of the exact value.
            let slack = 1e-14 * x;
            assert!(
                lo - slack <= x && x <= hi + slack && hi - lo <= 2e-6,
                "{n} states, state {}: [{lo}, {hi}] against {x}",
                j + 1
            );
        }
        assert!(sol.iterations < 1000, "{n}: {} sweeps", sol.iterations);
    }
    assert!(
        slow_walk(25).1[24] > 0.5,
        "the value at the top is not small"
    );
}

#[test]
fn past_quad_double_the_run_names_the_precision_at_once() {
    let path = std::env::temp_dir().join(format!("probsynth-g11-{}.toml", std::process::id()));
    let text = gen::generate(&GenParams {
        family: Family::GuardedTower,
        blocks: 11,
        ..GenParams::default()
    })
    .unwrap();
    std::fs::write(&path, text).unwrap();
    let out = common::run_path(
        &[
            "synth",
            "--quiet",
            "--encoding",
            "class",
            "--epsilon",
            "1e-70",
        ],
        &path,
    );
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(
        err.contains("precision")
            && err.contains("expected steps")
            && err.contains("solve")
            && err.contains("quad-double"),
        "{err}"
    );
    assert!(!err.contains("--max-iterations"), "{err}");
    let _ = std::fs::remove_file(&path);
}
