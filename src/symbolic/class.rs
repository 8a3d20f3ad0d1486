//! The `class` encoding and its special case `occupancy`: the exact quotient of MDP_manip
//! by classes of interchangeable objects ([`crate::domain::Classes`]). One variable per
//! location but `else` (the gripper first) holds 0 when the location is empty or one
//! plus the class of its object; `occupancy` is the case of one class, where the variable
//! is the occupancy bit.
//!
//! Why the quotient is exact: swapping two objects of one class is an automorphism of
//! MDP_manip (SPEC 3 reads an object only through its location, its success probability
//! and its human weight, equal within a class) that keeps every atom of the task (a named
//! object is a class of its own). So the relation "equal up to swaps within classes" is a
//! probabilistic bisimulation that respects the labels, and the states of the quotient,
//! which record per bounded location only the class of its object, carry the same
//! `Pmax`. The class counts in `else` follow from the rest: a class's size minus its
//! objects on bounded locations.
//!
//! Actions of the quotient: "pick from l" for a bounded location l, "pick a class-c
//! object from `else`", "place the held object at l", and `wait`. A human move out of
//! `else` stands for one move per object of the class there, so its weight is multiplied
//! by that count, as the concrete model sums them.

use super::build::state_cube;
use super::model::{Dd, SymAction, SymbolicMdp};
use super::rules::{Case, HumanTerm, RobotRule, Rules};
use crate::dd::{Add, Bdd, DdError};
use crate::domain::{Classes, Domain, DomainAtom, LocId, OnFailure, PosId, State, ELSE, GRIPPER};
use crate::encoding::{Copy, EncodingKind, Layout};

struct Cls<'a> {
    d: &'a Domain,
    layout: &'a Layout,
    classes: &'a Classes,
    same: Vec<Bdd>,
}

impl Cls<'_> {
    fn meta(&self, l: LocId) -> usize {
        let i = if l > ELSE { l as usize - 1 } else { l as usize };
        self.layout.state[i]
    }
    fn human(&self) -> Option<usize> {
        if self.d.human.positions.is_empty() {
            None
        } else {
            self.layout.state.last().copied()
        }
    }
    /// Bounded location `l` holds code `v` (0 empty, `c + 1` an object of class `c`).
    fn is(&self, dd: &Dd, l: LocId, c: Copy, v: u64) -> Result<Bdd, DdError> {
        self.layout.cube(&dd.bm, self.meta(l), c, v)
    }
    /// Nothing changes but the given state meta-variables.
    fn unchanged_but(&self, dd: &Dd, except: &[usize]) -> Result<Bdd, DdError> {
        super::build::unchanged_but(dd, self.layout, &self.same, except)
    }
    /// An object of class `c` leaves `from` (`else`: one of those there) and arrives at
    /// `to`.
    fn moved(&self, dd: &Dd, c: u16, from: LocId, to: LocId) -> Result<Bdd, DdError> {
        let mut f = dd.bm.t();
        let mut changed = Vec::new();
        if from != ELSE {
            f = f.and(&self.is(dd, from, Copy::Next, 0)?)?;
            changed.push(self.meta(from));
        }
        if to != ELSE {
            f = f.and(&self.is(dd, to, Copy::Next, u64::from(c) + 1)?)?;
            changed.push(self.meta(to));
        }
        f.and(&self.unchanged_but(dd, &changed)?)
    }
    fn human_at(&self, dd: &Dd, p: PosId) -> Result<Bdd, DdError> {
        match self.human() {
            Some(h) => self.layout.cube(&dd.bm, h, Copy::Cur, u64::from(p)),
            None => Ok(if p == 0 { dd.bm.t() } else { dd.bm.f() }),
        }
    }
}

/// The class code (meta-variable values) of a concrete state.
pub(crate) fn class_values(d: &Domain, classes: &Classes, s: &State) -> Vec<u64> {
    let mut v = d.class_code(s, classes);
    if !d.human.positions.is_empty() {
        v.push(u64::from(s.human()));
    }
    v
}

/// The abstract actions of the quotient: a pick of each class from `else`, picks from
/// each named location, places there and in `else`, and `wait`.
pub(crate) fn class_actions(d: &Domain, classes: &Classes) -> Vec<SymAction> {
    let nl = d.num_locations() as LocId;
    let mut v: Vec<SymAction> = (0..classes.len() as u16)
        .map(SymAction::PickClass)
        .collect();
    v.extend((ELSE + 1..nl).map(SymAction::PickFrom));
    v.extend((ELSE..nl).map(SymAction::PlaceAt));
    v.push(SymAction::Wait);
    v
}

/// Builds the quotient by `classes` from the rules (`occupancy` when `kind` says so and
/// there is one class).
pub(crate) fn build_class(
    dd: Dd,
    d: &Domain,
    layout: Layout,
    atoms: &[DomainAtom],
    classes: &Classes,
    kind: EncodingKind,
) -> Result<SymbolicMdp, DdError> {
    let same = layout
        .state
        .iter()
        .map(|&m| layout.unchanged(&dd.bm, m))
        .collect::<Result<Vec<_>, _>>()?;
    let e = Cls {
        d,
        layout: &layout,
        classes,
        same,
    };
    let (bm, am) = (&dd.bm, &dd.am);
    let nl = d.num_locations() as LocId;
    let k = classes.len() as u16;
    let bounded: Vec<LocId> = (0..nl).filter(|&l| l != ELSE).collect();
    // Objects of each class in else: its size minus its objects on bounded locations.
    let mut in_else: Vec<Add> = Vec::with_capacity(k as usize);
    for c in 0..k {
        let mut n = am.constant(e.classes.members[c as usize].len() as f64)?;
        for &l in &bounded {
            n = n.minus(&am.from_bdd(&e.is(&dd, l, Copy::Cur, u64::from(c) + 1)?)?)?;
        }
        in_else.push(n);
    }
    let else_has: Vec<Bdd> = in_else
        .iter()
        .map(|n| n.to_bdd(bm, |x| x > 0.5))
        .collect::<Result<_, _>>()?;
    // Class c at l (`else`: some object of class c there).
    let holds = |c: u16, l: LocId| -> Result<Bdd, DdError> {
        if l == ELSE {
            Ok(else_has[c as usize].clone())
        } else {
            e.is(&dd, l, Copy::Cur, u64::from(c) + 1)
        }
    };
    let mut occ_else = bm.f();
    for b in &else_has {
        occ_else = occ_else.or(b)?;
    }
    let occ: Vec<Bdd> = (0..nl)
        .map(|l| {
            if l == ELSE {
                Ok(occ_else.clone())
            } else {
                e.is(&dd, l, Copy::Cur, 0)?.not()
            }
        })
        .collect::<Result<_, _>>()?;
    let free: Vec<Bdd> = (0..nl)
        .map(|l| {
            let mut f = bm.t();
            if l != ELSE {
                for &a in &d.locations[l as usize].below_of {
                    f = f.and_not(&occ[a as usize])?;
                }
            }
            Ok(f)
        })
        .collect::<Result<_, DdError>>()?;
    let put_ok = |l: LocId, from: Option<LocId>| -> Result<Bdd, DdError> {
        if l == ELSE {
            return Ok(bm.t());
        }
        let mut f = occ[l as usize].not()?;
        for &r in &d.locations[l as usize].rests_on {
            if Some(r) == from {
                return Ok(bm.f()); // the object leaving r was what l would rest on
            }
            f = f.and(&occ[r as usize])?;
        }
        Ok(f)
    };
    let reach = |l: LocId| -> Result<Bdd, DdError> {
        if d.human.positions.is_empty() {
            return Ok(bm.t());
        }
        let mut f = bm.f();
        for (p, pos) in d.human.positions.iter().enumerate() {
            if pos.reach[l as usize] {
                f = f.or(&e.human_at(&dd, p as PosId)?)?;
            }
        }
        Ok(f)
    };
    let h = &d.human;
    let first = |c: u16| e.classes.members[c as usize][0] as usize;
    let mut terms = Vec::new();
    for c in 0..k {
        let w_obj = h.w_object[first(c)];
        for f in ELSE..nl {
            for t in (ELSE..nl).filter(|&t| t != f) {
                let legal = holds(c, f)?
                    .and(&reach(f)?)?
                    .and(&free[f as usize])?
                    .and(&reach(t)?)?
                    .and(&put_ok(t, Some(f))?)?;
                if legal.is_false() {
                    continue;
                }
                // From `else` the weight counts the class's objects there, at least
                // one where the move is legal.
                let w = w_obj * h.w_from[f as usize] * h.w_to[t as usize];
                terms.push(HumanTerm {
                    positive: if w > 0.0 { legal.clone() } else { bm.f() },
                    legal,
                    effect: e.moved(&dd, c, f, t)?,
                    factor: (f == ELSE).then(|| in_else[c as usize].clone()),
                    scale: w,
                });
            }
        }
    }
    for p in 0..h.positions.len() as PosId {
        let legal = e.human_at(&dd, p)?.not()?;
        let w = h.w_step[p as usize];
        let hm = e.human().expect("positions imply a human variable");
        let effect = layout
            .cube(bm, hm, Copy::Next, u64::from(p))?
            .and(&e.unchanged_but(&dd, &[hm])?)?;
        terms.push(HumanTerm {
            positive: if w > 0.0 { legal.clone() } else { bm.f() },
            legal,
            effect,
            factor: None,
            scale: w,
        });
    }
    let stay_rel = e.unchanged_but(&dd, &[])?;
    let actions = class_actions(d, classes);
    let mut robot = Vec::new();
    // Per class of the moved object: the condition, success and failure relations.
    let moves = |cond: &dyn Fn(u16) -> Result<Bdd, DdError>,
                 from: LocId,
                 to: LocId,
                 drop_on_failure: bool|
     -> Result<Vec<Case>, DdError> {
        (0..k)
            .map(|c| {
                let fail = if drop_on_failure {
                    e.moved(&dd, c, from, ELSE)?
                } else {
                    stay_rel.clone()
                };
                Ok(Case {
                    cond: cond(c)?,
                    succ: e.moved(&dd, c, from, to)?,
                    fail,
                    ps: d.objects[first(c)].success,
                })
            })
            .collect()
    };
    for (id, a) in actions.iter().enumerate() {
        let (enabled, cases) = match *a {
            SymAction::PickClass(c) => {
                let en = occ[GRIPPER as usize].not()?.and(&else_has[c as usize])?;
                let ps = d.objects[first(c)].success;
                (
                    en,
                    vec![Case::always(
                        &dd,
                        e.moved(&dd, c, ELSE, GRIPPER)?,
                        stay_rel.clone(),
                        ps,
                    )],
                )
            }
            SymAction::PickFrom(l) => {
                let en = occ[GRIPPER as usize]
                    .not()?
                    .and(&occ[l as usize])?
                    .and(&free[l as usize])?;
                (en, moves(&|c| holds(c, l), l, GRIPPER, false)?)
            }
            SymAction::PlaceAt(l) => {
                let en = occ[GRIPPER as usize].and(&put_ok(l, None)?)?;
                let drop = d.robot.on_failure == OnFailure::Drop;
                (en, moves(&|c| holds(c, GRIPPER), GRIPPER, l, drop)?)
            }
            SymAction::Wait => (
                if d.robot.wait || d.num_objects() == 0 {
                    bm.t()
                } else {
                    bm.f()
                },
                vec![Case::always(&dd, stay_rel.clone(), stay_rel.clone(), 1.0)],
            ),
            SymAction::Robot(_) => unreachable!("quotient actions are abstract"),
        };
        if enabled.is_false() {
            continue;
        }
        // A case whose condition never meets the enabled states adds nothing.
        let mut kept = Vec::with_capacity(cases.len());
        for c in cases {
            if !enabled.and(&c.cond)?.is_false() {
                kept.push(c);
            }
        }
        robot.push(RobotRule {
            id,
            enabled,
            cases: kept,
        });
    }
    let rules = Rules {
        terms,
        robot,
        noop: d.human.noop,
    };
    let initial = state_cube(&dd, &layout, &class_values(d, classes, &d.initial))?;
    let labels = atoms
        .iter()
        .map(|a| match *a {
            DomainAtom::Occupied(l) => Ok(occ[l as usize].clone()),
            DomainAtom::Empty(l) => occ[l as usize].not(),
            DomainAtom::HumanAt(p) => e.human_at(&dd, p),
            DomainAtom::Const(b) => Ok(if b { bm.t() } else { bm.f() }),
            // A named object is a class of its own.
            DomainAtom::At(o, l) => holds(classes.of[o as usize], l),
            DomainAtom::Holding(o) => holds(classes.of[o as usize], GRIPPER),
        })
        .collect::<Result<Vec<_>, DdError>>()?;
    drop(e);
    SymbolicMdp::from_rules(
        dd,
        layout,
        kind,
        actions,
        rules,
        super::model::Parts {
            initial,
            labels,
            classes: Some(classes.clone()),
        },
    )
}
