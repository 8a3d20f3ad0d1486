//! The qualitative transition relation of the MDP or of the product, kept monolithic (one
//! BDD over `(a, s, s')`, `--relation monolithic`) or partitioned (the default).
//!
//! Eq. 1 has the shape `T(a, x, x') = [enabled_a(x)] (P_noop(x) P_s(x' | x, a) + H(x, x'))`:
//! the human's part `H` does not depend on the action. One BDD over `(a, x, x')` holds a
//! copy of the human's relation for every action, each under that action's guard (on a
//! 10-block tower, 111 copies: 898,530 ADD nodes, and 5 of 14 seconds to build). The
//! partitioned form keeps the pieces apart:
//!
//! ```text
//! T(a, x, q, x', q') = choices(a, x, q) and (robot(a, x, x') or human(x, x')) and delta(q, x', q')
//! ```
//!
//! with `robot` the robot's moves (at most two successors per enabled pair), `human` the
//! human's moves once, `delta` the DFA's step on the label of the next state (absent for
//! the MDP alone) and `choices` the enabled pairs of the rows kept (restricting the
//! relation to a set of states or of choices restricts only `choices`). Images and
//! pre-images quantify early: a pre-image first quantifies `q'` out of `delta and y'`,
//! then `x'` against each move piece, then the action against the choices; an image
//! conjoins the choices with the source set, quantifies `a` and `x` against each move
//! piece and `q` against `delta`. Both forms give the same sets (`tests/relation.rs`).

use crate::dd::{Add, Bdd, BddManager, DdError};
use crate::encoding::{Copy, Layout};

/// The cubes and renamings the relational products use.
#[derive(Clone)]
struct Vars {
    /// The action variables.
    act: Bdd,
    /// Current MDP-state variables `x`.
    x: Bdd,
    /// Current MDP-state variables `x` with the action variables.
    act_x: Bdd,
    /// Next MDP-state variables `x'`.
    xn: Bdd,
    /// Current DFA variables `q` (with a DFA).
    q: Option<Bdd>,
    /// Next DFA variables `q'` (with a DFA).
    qn: Option<Bdd>,
    /// Current and action variables of the whole state (monolithic images).
    cur_act: Bdd,
    /// Next variables of the whole state (monolithic pre-images).
    next: Bdd,
    /// The whole state, current to next.
    to_next: Vec<(u32, u32)>,
    /// The whole state, next to current.
    to_cur: Vec<(u32, u32)>,
}

#[derive(Clone)]
enum Form {
    /// `T(a, s, s')` in one BDD.
    Monolithic(Bdd),
    /// `choices and (robot or human) and delta`.
    Partitioned {
        robot: Bdd,
        /// `(exists a. robot) or human`: the moves through any action (`None` under
        /// `--relation split`: the robot's and the human's moves always apart).
        any: Option<Bdd>,
        human: Bdd,
        delta: Option<Bdd>,
    },
}

/// A transition relation over `(a, s, s')`, `s` the MDP state `x` or the product state
/// `(x, q)`.
#[derive(Clone)]
pub(crate) struct Transitions {
    /// `(a, s)`: the choices with rows, each with at least one successor.
    choices: Bdd,
    /// `s`: the states with a choice.
    rows: Bdd,
    /// The choices are all enabled choices of `rows` (restricted by states only), so
    /// `robot and choices = robot and rows` and images and pre-images may use `any`.
    whole: bool,
    form: Form,
    vars: Vars,
}

impl Vars {
    fn new(bm: &BddManager, lay: &Layout, product: bool) -> Result<Self, DdError> {
        let mut metas = lay.state.clone();
        if product {
            metas.push(lay.dfa);
        }
        let act = bm.cube(&lay.vars(&[lay.action], Copy::Cur))?;
        let x = bm.cube(&lay.vars(&lay.state, Copy::Cur))?;
        let dfa = |c| -> Result<Option<Bdd>, DdError> {
            Ok(if product {
                Some(bm.cube(&lay.vars(&[lay.dfa], c))?)
            } else {
                None
            })
        };
        Ok(Vars {
            act_x: x.and(&act)?,
            cur_act: bm.cube(&lay.vars(&metas, Copy::Cur))?.and(&act)?,
            x,
            act,
            xn: bm.cube(&lay.vars(&lay.state, Copy::Next))?,
            q: dfa(Copy::Cur)?,
            qn: dfa(Copy::Next)?,
            next: bm.cube(&lay.vars(&metas, Copy::Next))?,
            to_next: lay.cur_to_next(&metas),
            to_cur: lay.next_to_cur(&metas),
        })
    }
}

impl Transitions {
    /// The MDP's relation (states `x`, no DFA) from where the robot's and the human's
    /// parts of Eq. 1 are positive and the enabled pairs: partitioned (with the all-moves
    /// piece unless `split`), or monolithic from the whole transition ADD `trans`.
    pub(crate) fn of_mdp(
        bm: &BddManager,
        lay: &Layout,
        (robot, human, enabled): (&Bdd, &Bdd, &Bdd),
        trans: Option<&Add>,
        split: bool,
    ) -> Result<Self, DdError> {
        let form = match trans {
            Some(t) => Form::Monolithic(t.to_bdd(bm, |v| v > 0.0)?),
            None => {
                let act = bm.cube(&lay.vars(&[lay.action], Copy::Cur))?;
                Form::Partitioned {
                    any: if split {
                        None
                    } else {
                        Some(robot.exists(&act)?.or(human)?)
                    },
                    robot: robot.clone(),
                    human: human.clone(),
                    delta: None,
                }
            }
        };
        Transitions::finish(bm, enabled, form, Vars::new(bm, lay, false)?)
    }

    /// The product's relation: this MDP relation stepped with the DFA's `delta(q, x', q')`,
    /// its rows the choices `(a, x, q)` given (this relation's choices restricted by a set
    /// of product states).
    pub(crate) fn with_dfa(
        &self,
        bm: &BddManager,
        lay: &Layout,
        delta: &Bdd,
        choices: &Bdd,
    ) -> Result<Self, DdError> {
        let form = match &self.form {
            Form::Monolithic(t) => Form::Monolithic(t.and(choices)?.and(delta)?),
            Form::Partitioned {
                robot, any, human, ..
            } => Form::Partitioned {
                robot: robot.clone(),
                any: any.clone(),
                human: human.clone(),
                delta: Some(delta.clone()),
            },
        };
        Transitions::finish(bm, choices, form, Vars::new(bm, lay, true)?)
    }

    /// Keeps the choices with a successor (drops DFA codes out of range and accepting
    /// states, whose `delta` is empty).
    fn finish(bm: &BddManager, choices: &Bdd, form: Form, vars: Vars) -> Result<Self, DdError> {
        let mut r = Transitions {
            choices: choices.clone(),
            rows: choices.exists(&vars.act)?,
            whole: true,
            form,
            vars,
        };
        if let Form::Monolithic(t) = &r.form {
            // Choice by choice, from the relation itself: the check of the shortcut below.
            r.choices = r.some_in(&bm.t())?;
            r.rows = r.choices.exists(&r.vars.act)?;
            r.form = Form::Monolithic(t.and(&r.choices)?);
        } else {
            // Every enabled choice has a move (Eq. 1 gives the robot's outcome or the
            // human's moves positive mass), and the DFA is complete: `delta(q, x', .)` is
            // one step for every `x'` where `q` is live, none where it is accepting or out
            // of range. So a row keeps all its choices or none, and the rows are the
            // states with a choice whose `q` has a step, no pre-image needed (tower11
            // under `object`: two pre-images of 1.3 M-node pieces); the unit test below
            // compares the result with the monolithic form's, made choice by choice.
            if let (Form::Partitioned { delta: Some(d), .. }, Some(qn)) = (&r.form, &r.vars.qn) {
                let live = d.exists(&r.vars.xn.and(qn)?)?;
                r.rows = r.rows.and(&live)?;
                r.choices = r.choices.and(&live)?;
            }
        }
        Ok(r)
    }

    /// The relation with its rows restricted to the states `c`.
    pub(crate) fn restrict_states(&self, c: &Bdd) -> Result<Self, DdError> {
        self.restrict(c, self.whole, true)
    }

    /// The relation with its rows restricted to the states `c`, a large part of them (the
    /// reachable states): the move pieces are left whole, as shrinking them would cost
    /// more than it saves.
    pub(crate) fn restrict_rows(&self, c: &Bdd) -> Result<Self, DdError> {
        self.restrict(c, self.whole, false)
    }

    /// The relation restricted to the choices `c` (a set of `(a, s)`).
    pub(crate) fn restrict_choices(&self, c: &Bdd) -> Result<Self, DdError> {
        self.restrict(c, false, true)
    }

    fn restrict(&self, c: &Bdd, whole: bool, shrink: bool) -> Result<Self, DdError> {
        let choices = self.choices.and(c)?;
        let rows = choices.exists(&self.vars.act)?;
        let form = match &self.form {
            Form::Monolithic(t) => Form::Monolithic(t.and(c)?),
            f @ Form::Partitioned { .. } if !shrink => f.clone(),
            Form::Partitioned {
                robot,
                any,
                human,
                delta,
            } => {
                // The move pieces shrink with the rows (over MDP states: the DFA state
                // projected out), so products on a small piece of the relation stay small;
                // `choices and robot` is unchanged, as `choices` lies in the projection.
                let (pairs, states) = match &self.vars.q {
                    Some(q) => (choices.exists(q)?, rows.exists(q)?),
                    None => (choices.clone(), rows.clone()),
                };
                Form::Partitioned {
                    robot: robot.and(&pairs)?,
                    any: match any {
                        Some(a) => Some(a.and(&states)?),
                        None => None,
                    },
                    human: human.and(&states)?,
                    delta: delta.clone(),
                }
            }
        };
        Ok(Transitions {
            rows,
            whole,
            form,
            choices,
            vars: self.vars.clone(),
        })
    }

    /// `(a, s)`: the choices, each with a successor.
    pub(crate) fn choices(&self) -> &Bdd {
        &self.choices
    }

    /// `z(q, x')` (or `z(x')` without a DFA): some step into `y` from the next MDP state
    /// `x'` and the current DFA state `q`.
    fn step_to(&self, y: &Bdd, delta: Option<&Bdd>) -> Result<Bdd, DdError> {
        let yn = y.relabel(&self.vars.to_next)?;
        match (delta, &self.vars.qn) {
            (Some(d), Some(qn)) => d.and_exists(&yn, qn),
            _ => Ok(yn),
        }
    }

    /// `(a, s)` choices with some successor in `y` (a set of current states).
    pub(crate) fn some_in(&self, y: &Bdd) -> Result<Bdd, DdError> {
        self.some_in_among(y, &self.choices)
    }

    /// The choices of `among` (a subset of the choices) with some successor in `y`; the
    /// smaller `among`, the cheaper.
    pub(crate) fn some_in_among(&self, y: &Bdd, among: &Bdd) -> Result<Bdd, DdError> {
        match &self.form {
            Form::Monolithic(t) => t
                .and_exists(&y.relabel(&self.vars.to_next)?, &self.vars.next)?
                .and(among),
            Form::Partitioned {
                robot,
                human,
                delta,
                ..
            } => {
                let z = self.step_to(y, delta.as_ref())?;
                let r = robot.and_exists(&z, &self.vars.xn)?;
                let h = human.and_exists(&z, &self.vars.xn)?;
                among.and(&r)?.or(&among.and(&h)?)
            }
        }
    }

    /// The choices whose every successor is in `x` (the choices that surely stay in it).
    pub(crate) fn surely_in(&self, x: &Bdd) -> Result<Bdd, DdError> {
        self.choices.and_not(&self.some_in(&x.not()?)?)
    }

    /// The states with some successor in `y` through any choice.
    pub(crate) fn pre(&self, y: &Bdd) -> Result<Bdd, DdError> {
        match &self.form {
            Form::Monolithic(t) => t.and_exists(
                &y.relabel(&self.vars.to_next)?,
                &self.vars.next.and(&self.vars.act)?,
            ),
            Form::Partitioned {
                robot,
                any,
                human,
                delta,
            } => {
                let z = self.step_to(y, delta.as_ref())?;
                if let (true, Some(any)) = (self.whole, any) {
                    return any.and_exists(&z, &self.vars.xn)?.and(&self.rows);
                }
                let r = robot
                    .and_exists(&z, &self.vars.xn)?
                    .and_exists(&self.choices, &self.vars.act)?;
                let h = human.and_exists(&z, &self.vars.xn)?.and(&self.rows)?;
                r.or(&h)
            }
        }
    }

    /// The successors of the states `s` (over current variables), as current states.
    pub(crate) fn post(&self, s: &Bdd) -> Result<Bdd, DdError> {
        let img = match &self.form {
            Form::Monolithic(t) => t.and_exists(s, &self.vars.cur_act)?,
            Form::Partitioned {
                robot,
                any,
                human,
                delta,
            } => {
                // (q, x'): `a` and `x` go against the robot's piece, `x` against the human's.
                let from = self.rows.and(s)?;
                let u = if let (true, Some(any)) = (self.whole, any) {
                    any.and_exists(&from, &self.vars.x)?
                } else {
                    let r = robot.and_exists(&self.choices.and(s)?, &self.vars.act_x)?;
                    r.or(&human.and_exists(&from, &self.vars.x)?)?
                };
                match (delta, &self.vars.q) {
                    (Some(d), Some(q)) => d.and_exists(&u, q)?,
                    _ => u,
                }
            }
        };
        img.relabel(&self.vars.to_cur)
    }

    /// The whole relation `T(a, s, s')` as one BDD (for comparisons).
    #[cfg(test)]
    pub(crate) fn full(&self) -> Result<Bdd, DdError> {
        match &self.form {
            Form::Monolithic(t) => Ok(t.clone()),
            Form::Partitioned {
                robot,
                human,
                delta,
                ..
            } => {
                let mut t = robot.or(human)?.and(&self.choices)?;
                if let Some(d) = delta {
                    t = t.and(d)?;
                }
                Ok(t)
            }
        }
    }

    /// Nodes of the stored pieces (the one BDD when monolithic).
    pub(crate) fn node_count(&self) -> usize {
        match &self.form {
            Form::Monolithic(t) => t.node_count(),
            Form::Partitioned {
                robot,
                any,
                human,
                delta,
            } => {
                robot.node_count()
                    + any.as_ref().map_or(0, Bdd::node_count)
                    + human.node_count()
                    + delta.as_ref().map_or(0, Bdd::node_count)
                    + self.choices.node_count()
            }
        }
    }
}

#[cfg(test)]
mod tests {
    //! Partitioned (with the all-moves piece, and split) against monolithic in one
    //! manager, so every set compares exactly (BDDs are canonical): the relation itself, reachability, the product, `prob0a`,
    //! `prob1e` with its choices, the DFA stages and the maximal end components, on every
    //! bundled scenario under every encoding that applies.
    use super::super::settings::Relation;
    use super::super::{build_model, precompute, product, sound, SymbolicConfig};
    use super::Form;
    use crate::dfa::{Conjuncts, DfaLimits};
    use crate::encoding::EncodingKind;
    use crate::limits::Limits;
    use crate::progress::Silent;

    /// A human that never idles (`noop = 0`: the robot acts only where the human has no
    /// move) with zero weights on some moves, positions and `drop` on failure.
    const EAGER_HUMAN: &str = r#"
name = "eager"
[domain]
locations = ["a", "b", "c"]
rests_on = { c = ["a", "b"] }
objects = [{ name = "x", at = "a" }, { name = "y", at = "else" }, { name = "z", at = "else", success = 0.5 }]
[robot]
success = 0.9
on_failure = "drop"
wait = true
[human]
noop = 0.0
weights = { to = { c = 0.0, near = 2.0 }, from = { b = 0.0 }, object = { y = 0.0 } }
positions = [{ name = "near", reach = ["a", "b", "c", "else"] }, { name = "far", reach = ["else"] }]
[task]
ltlf = "F occupied(c)"
"#;

    fn specs() -> Vec<std::path::PathBuf> {
        let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("specs");
        let mut v: Vec<_> = std::fs::read_dir(dir)
            .unwrap()
            .map(|e| e.unwrap().path())
            .filter(|p| p.extension().is_some_and(|e| e == "toml"))
            .collect();
        v.sort();
        v
    }

    #[test]
    fn partitioned_equals_monolithic_on_every_bundled_scenario() {
        let mut compared = 0;
        let mut scenarios: Vec<_> = specs()
            .iter()
            .map(|p| crate::scenario::load(p).unwrap())
            .collect();
        scenarios.push(crate::scenario::parse_str(EAGER_HUMAN, "inline", "eager").unwrap());
        for sc in scenarios {
            // The DFA as conjuncts (several parts where the task is a conjunction), so that
            // the symbolic DFA's relation is compared under both forms too.
            let dfa = Conjuncts::from_formula(&sc.task.formula, &DfaLimits::default()).unwrap();
            let q0 = dfa.step(
                dfa.initial(),
                sc.domain.label_bits(&sc.domain.initial, &sc.task.resolved),
            );
            for enc in [
                EncodingKind::Integer,
                EncodingKind::Object,
                EncodingKind::Location,
                EncodingKind::Class,
                EncodingKind::Occupancy,
            ] {
                let mut cfg = SymbolicConfig::new(enc);
                cfg.relation = Relation::Monolithic;
                cfg.node_capacity = 1 << 22;
                let Ok((mut m, mut ck)) =
                    build_model(&sc, &dfa, &cfg, None, &Limits::default(), &Silent)
                else {
                    assert_eq!(enc, EncodingKind::Occupancy, "{}", sc.name);
                    continue;
                };
                let what = format!("{} {}", sc.name, enc.name());
                assert!(m.trans.is_some());
                let mono = product::build(&m, &dfa, q0, &mut ck, &Silent).unwrap();
                m.trans = None;
                for relation in [Relation::Partitioned, Relation::Split] {
                    m.relation = relation;
                    let what = format!("{what} {}", relation.name());
                    let part = product::build(&m, &dfa, q0, &mut ck, &Silent).unwrap();
                    assert!(matches!(mono.rel.form, Form::Monolithic(_)), "{what}");
                    let split = matches!(part.rel.form, Form::Partitioned { any: None, .. });
                    assert!(matches!(part.rel.form, Form::Partitioned { .. }), "{what}");
                    assert_eq!(split, relation == Relation::Split, "{what}");
                    assert!(
                        mono.rel.full().unwrap() == part.rel.full().unwrap(),
                        "{what}: relation"
                    );
                    assert!(mono.reach_mdp == part.reach_mdp, "{what}: MDP reachability");
                    assert!(mono.reach == part.reach, "{what}: product reachability");
                    assert!(mono.enabled == part.enabled, "{what}: enabled choices");
                    assert!(mono.target == part.target, "{what}: targets");
                    let (mm, pm) = (mono.matrices(&m).unwrap(), part.matrices(&m).unwrap());
                    assert!(
                        mm.robot == pm.robot && mm.human == pm.human,
                        "{what}: matrices"
                    );
                    // The relation's BDDs made from the rules are where Eq. 1 is positive.
                    let eq1 = m.eq1().unwrap();
                    let pos = |a: &crate::dd::Add| a.to_bdd(&m.dd.bm, |v| v > 0.0).unwrap();
                    assert!(pos(&eq1.robot) == m.robot01, "{what}: robot moves");
                    assert!(pos(&eq1.human) == m.human01, "{what}: human moves");
                    let lay = &m.layout;
                    let sp = precompute::Spaces::new(&m.dd.bm, lay).unwrap();
                    let z = precompute::prob0a(&mono, &mut ck, &Silent).unwrap();
                    assert!(
                        z == precompute::prob0a(&part, &mut ck, &Silent).unwrap(),
                        "{what}"
                    );
                    let (one, att) = precompute::prob1e(&mono, &sp, &z, &mut ck, &Silent).unwrap();
                    let (one2, att2) =
                        precompute::prob1e(&part, &sp, &z, &mut ck, &Silent).unwrap();
                    assert!(one == one2 && att == att2, "{what}: prob1e");
                    let maybe = mono.reach.and_not(&z).unwrap().and_not(&one).unwrap();
                    let st = sound::dfa_stages(&mono, lay, &m.dd.bm, &maybe).unwrap();
                    let st2 = sound::dfa_stages(&part, lay, &m.dd.bm, &maybe).unwrap();
                    assert!(st == st2, "{what}: DFA stages");
                    let mecs =
                        sound::maximal_end_components(&mono, &sp, lay, &m.dd.bm, &st, &mut ck)
                            .unwrap();
                    let mecs2 =
                        sound::maximal_end_components(&part, &sp, lay, &m.dd.bm, &st, &mut ck)
                            .unwrap();
                    assert_eq!(mecs.len(), mecs2.len(), "{what}: end components");
                    for (a, b) in mecs.iter().zip(&mecs2) {
                        assert!(
                            a.states == b.states && a.exits == b.exits,
                            "{what}: an end component"
                        );
                    }
                    // The pre-image and image of an arbitrary set agree too (not only fixpoints).
                    let half =
                        m.dd.bm
                            .var(lay.vars(&lay.state, crate::encoding::Copy::Cur)[0])
                            .unwrap();
                    let some = mono.reach.and(&half).unwrap();
                    assert!(
                        mono.rel.pre(&some).unwrap() == part.rel.pre(&some).unwrap(),
                        "{what}"
                    );
                    assert!(
                        mono.rel.post(&some).unwrap() == part.rel.post(&some).unwrap(),
                        "{what}"
                    );
                    let pol = att.or(&mono.enabled.and(&z).unwrap()).unwrap();
                    let (a, b) = (
                        mono.rel.restrict_choices(&pol).unwrap(),
                        part.rel.restrict_choices(&pol).unwrap(),
                    );
                    assert!(
                        a.post(&some).unwrap() == b.post(&some).unwrap(),
                        "{what}: restricted image"
                    );
                    assert!(
                        a.pre(&some).unwrap() == b.pre(&some).unwrap(),
                        "{what}: restricted pre-image"
                    );
                }
                compared += 1;
            }
        }
        assert!(compared >= 35, "only {compared} combinations compared");
    }
}
