//! The manipulation domain and its MDP (SPEC 2, 3, 9): hand-computed distributions, state
//! counts worked out by hand, and the invariants of every bundled scenario.

mod common;

use probsynth::config::Limits;
use probsynth::domain::{Domain, RobotAction, State};
use probsynth::explicit::explore;
use probsynth::gen::{generate, Family, GenParams, GridGoal};
use probsynth::progress::Silent;

fn dist(d: &Domain, s: &State, a: &str) -> Vec<(String, f64)> {
    let act = d.parse_action(a).unwrap_or_else(|| panic!("no action {a}"));
    let mut v: Vec<(String, f64)> = d
        .transition(s, act)
        .into_iter()
        .map(|(t, p)| (d.show_state(&t), p))
        .collect();
    v.sort_by(|a, b| a.0.cmp(&b.0));
    v
}

fn assert_dist(got: Vec<(String, f64)>, want: &[(&str, f64)]) {
    let mut want: Vec<(String, f64)> = want.iter().map(|(s, p)| (s.to_string(), *p)).collect();
    want.sort_by(|a, b| a.0.cmp(&b.0));
    assert_eq!(
        got.len(),
        want.len(),
        "outcomes differ:\n got {got:?}\nwant {want:?}"
    );
    for ((gs, gp), (ws, wp)) in got.iter().zip(&want) {
        assert_eq!(gs, ws);
        assert!((gp - wp).abs() < 1e-12, "{gs}: {gp} vs {wp}");
    }
}

#[test]
fn fig6_pick_blue_from_the_initial_state() {
    let sc = common::load("arch3");
    let d = &sc.domain;
    // noop 0.4 x success 0.9 = 0.36; 0.4 x 0.1 = 0.04; the human's 0.6 split over its
    // three legal moves (red or yellow to else; blue onto top, which both supports hold).
    assert_dist(
        dist(d, &d.initial, "pick(blue)"),
        &[
            ("red@left yellow@right blue@gripper", 0.36),
            ("red@left yellow@right blue@else", 0.04),
            ("red@else yellow@right blue@else", 0.2),
            ("red@left yellow@else blue@else", 0.2),
            ("red@left yellow@right blue@top", 0.2),
        ],
    );
    // Red has its own success 0.8: 0.32 and 0.08.
    assert_dist(
        dist(d, &d.initial, "pick(red)"),
        &[
            ("red@gripper yellow@right blue@else", 0.32),
            ("red@left yellow@right blue@else", 0.08),
            ("red@else yellow@right blue@else", 0.2),
            ("red@left yellow@else blue@else", 0.2),
            ("red@left yellow@right blue@top", 0.2),
        ],
    );
    let acts: Vec<String> = d
        .robot_actions(&d.initial)
        .into_iter()
        .map(|a| d.show_action(a))
        .collect();
    assert_eq!(acts, ["pick(red)", "pick(yellow)", "pick(blue)"]);
}

const TINY: &str = r#"
[domain]
locations = ["a", "b"]
objects = [{ name = "o", at = "gripper" }, { name = "p", at = "a" }]
[robot]
success = 0.5
on_failure = "drop"
wait = true
[human]
noop = 0.25
weights = { to = { b = 3.0 }, object = { p = 2.0 } }
[task]
ltlf = "F at(o, b)"
"#;

#[test]
fn drop_failure_weights_and_wait() {
    let sc = common::parse(TINY);
    let d = &sc.domain;
    let s = &d.initial; // o in the gripper, p at a
                        // Human: p may go a->else (weight 2*1*1) or a->b (2*1*3): 0.75 * 2/8 and 0.75 * 6/8.
                        // place(o,b): success 0.25*0.5 -> o@b; failure drops o into else: 0.25*0.5.
    assert_dist(
        dist(d, s, "place(o,b)"),
        &[
            ("o@b p@a", 0.125),
            ("o@else p@a", 0.125),
            ("o@gripper p@else", 0.1875),
            ("o@gripper p@b", 0.5625),
        ],
    );
    // place(o,else): success and dropped failure are the same state, merged.
    assert_dist(
        dist(d, s, "place(o,else)"),
        &[
            ("o@else p@a", 0.25),
            ("o@gripper p@else", 0.1875),
            ("o@gripper p@b", 0.5625),
        ],
    );
    // wait never fails.
    assert_dist(
        dist(d, s, "wait"),
        &[
            ("o@gripper p@a", 0.25),
            ("o@gripper p@else", 0.1875),
            ("o@gripper p@b", 0.5625),
        ],
    );
    let acts: Vec<String> = d
        .robot_actions(s)
        .into_iter()
        .map(|a| d.show_action(a))
        .collect();
    assert_eq!(acts, ["place(o,else)", "place(o,b)", "wait"]);
}

#[test]
fn zero_weights_leave_the_robot_alone() {
    let sc = common::parse(&TINY.replace("object = { p = 2.0 }", "object = { p = 0.0 }"));
    let d = &sc.domain;
    assert_dist(
        dist(d, &d.initial, "place(o,b)"),
        &[("o@b p@a", 0.5), ("o@else p@a", 0.5)],
    );
}

#[test]
fn positions_reach_and_steps() {
    let sc = common::parse(
        r#"
[domain]
locations = ["a", "b"]
objects = [{ name = "o", at = "a" }]
[robot]
success = 1.0
[human]
noop = 0.5
positions = [{ name = "near", reach = ["a", "else"] }, { name = "away", reach = ["else"] }]
weights = { to = { away = 3.0 } }
[task]
ltlf = "F human_at(away)"
"#,
    );
    let d = &sc.domain;
    // Near: o may go a->else (weight 1; b is out of reach) or the human steps away (3).
    assert_dist(
        dist(d, &d.initial, "pick(o)"),
        &[
            ("o@gripper human@near", 0.5),
            ("o@else human@near", 0.125),
            ("o@a human@away", 0.375),
        ],
    );
    // 4 object placements (gripper, else, a, b) x 2 positions, all reachable.
    let m = explore(d, &Limits::default(), &Silent).unwrap();
    assert_eq!(m.num_states(), 8);
}

#[test]
fn reachable_counts_of_tiny_domains_match_hand_counts() {
    let count = |text: &str| {
        explore(&common::parse(text).domain, &Limits::default(), &Silent)
            .unwrap()
            .num_states()
    };
    let one = |objs: &str| {
        format!("[domain]\nlocations = [\"a\"]\nobjects = [{objs}]\n[robot]\nsuccess = 0.9\n[human]\nnoop = 0.4\n[task]\nltlf = \"F occupied(a)\"\n")
    };
    // One object: gripper, else, a.
    assert_eq!(count(&one(r#"{ name = "o", at = "else" }"#)), 3);
    // Two objects, one location: 3 x 3 placements minus both in the gripper, both at a.
    assert_eq!(
        count(&one(
            r#"{ name = "o", at = "else" }, { name = "p", at = "else" }"#
        )),
        7
    );
    // arch3: by occupied bounded set {}, {g}, {L}, {R}, {g,L}, {g,R}, {L,R}, {g,L,R}, {L,R,T}:
    // 1 + 3*3 + 3*6 + 2*6 = 40.
    assert_eq!(
        explore(&common::load("arch3").domain, &Limits::default(), &Silent)
            .unwrap()
            .num_states(),
        40
    );
}

#[test]
fn every_bundled_distribution_sums_to_one_and_every_state_is_valid() {
    let files = common::bundled();
    assert!(files.len() >= 8, "bundled scenarios missing: {files:?}");
    for f in files {
        let sc = probsynth::scenario::load(&f).unwrap();
        let d = &sc.domain;
        let m = explore(d, &Limits::default(), &Silent).unwrap();
        for (i, s) in m.states.iter().enumerate() {
            d.check_valid(s)
                .unwrap_or_else(|e| panic!("{}: state {} invalid: {e}", sc.name, d.show_state(s)));
            assert!(!m.choices(i).is_empty());
            for c in m.choices(i) {
                let total: f64 = m.transitions(c).map(|(_, p)| p).sum();
                assert!(
                    (total - 1.0).abs() < 1e-12,
                    "{}: {} {} sums to {total}",
                    sc.name,
                    d.show_state(s),
                    d.show_action(m.choice_action[c])
                );
                assert!(m.transitions(c).all(|(_, p)| p > 0.0));
            }
        }
    }
}

#[test]
fn robot_preconditions_respect_rests_on() {
    let sc = common::load("arch3");
    let d = &sc.domain;
    // With blue on top, nothing can be taken from left or right: only blue can be picked.
    let s = d.parse_state("red=left,yellow=right,blue=top").unwrap();
    assert_eq!(d.robot_actions(&s), vec![RobotAction::Pick(2)]);
    // Holding blue with left empty: top is not available.
    let s = d.parse_state("red=else,yellow=right,blue=gripper").unwrap();
    let acts: Vec<String> = d
        .robot_actions(&s)
        .into_iter()
        .map(|a| d.show_action(a))
        .collect();
    assert_eq!(acts, ["place(blue,else)", "place(blue,left)"]);
    assert!(d.parse_state("red=top,yellow=left,blue=else").is_err());
    assert!(d.parse_state("red=left,yellow=left,blue=else").is_err());
    assert!(d
        .parse_state("red=left,yellow=right")
        .unwrap_err()
        .contains("blue"));
}

#[test]
fn generated_families_read_back_and_match_the_bundled_ones() {
    for fam in [Family::Tower, Family::Arches, Family::Pyramid, Family::Grid] {
        for n in 3..=7 {
            let mut p = GenParams {
                family: fam,
                blocks: n,
                ..GenParams::default()
            };
            if fam == Family::Grid {
                p.goal = if n % 2 == 0 {
                    GridGoal::Row
                } else {
                    GridGoal::Diagonal
                };
            }
            let text = generate(&p).unwrap();
            let sc = probsynth::scenario::parse_str(&text, "gen", "gen")
                .unwrap_or_else(|e| panic!("{fam:?} {n}: {e}\n{text}"));
            assert_eq!(sc.domain.num_objects(), n);
        }
    }
    // blocks3..5 are arches 3..5 and blocks6 is pyramid 6, up to comments and names.
    for (name, fam, n) in [
        ("blocks3", Family::Arches, 3),
        ("blocks4", Family::Arches, 4),
        ("blocks5", Family::Arches, 5),
        ("blocks6", Family::Pyramid, 6),
    ] {
        let g = probsynth::scenario::parse_str(
            &generate(&GenParams {
                family: fam,
                blocks: n,
                ..GenParams::default()
            })
            .unwrap(),
            "gen",
            "gen",
        )
        .unwrap();
        let b = common::load(name);
        assert_eq!(g.domain, b.domain, "{name}");
        assert_eq!(g.task.formula, b.task.formula, "{name}");
    }
    assert!(generate(&GenParams {
        family: Family::Grid,
        blocks: 4,
        rows: Some(3),
        cols: Some(3),
        ..GenParams::default()
    })
    .is_err());
}
