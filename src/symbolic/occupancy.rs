//! The `occupancy` encoding: one bit per location but `else` (occupied or not), objects
//! interchangeable. The MDP is the exact quotient of MDP_manip when every object has the
//! same success probability and weight and the task names no object: robot actions
//! become "pick from l" and "place at l", and a human move out of `else` stands for one
//! move per object there, so its weight is multiplied by the number of objects in `else`
//! (the object count minus the occupied bits).

use super::build::{human_part, state_cube, HumanTerm};
use super::model::{Dd, SymAction, SymbolicMdp};
use crate::dd::{Add, Bdd, DdError};
use crate::domain::{Domain, DomainAtom, LocId, OnFailure, PosId, State, ELSE, GRIPPER};
use crate::encoding::{Copy, EncodingKind, Layout};

struct Occ<'a> {
    d: &'a Domain,
    layout: &'a Layout,
    same: Vec<Bdd>,
}

impl Occ<'_> {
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
    fn bit(&self, dd: &Dd, l: LocId, c: Copy, v: bool) -> Result<Bdd, DdError> {
        self.layout.cube(&dd.bm, self.meta(l), c, u64::from(v))
    }
    /// Nothing changes but the given state meta-variables.
    fn unchanged_but(&self, dd: &Dd, except: &[usize]) -> Result<Bdd, DdError> {
        let mut f = dd.bm.t();
        for (i, &m) in self.layout.state.iter().enumerate() {
            if !except.contains(&m) {
                f = f.and(&self.same[i])?;
            }
        }
        Ok(f)
    }
    /// One object leaves `from` (`else`: one of those there) and arrives at `to`.
    fn moved(&self, dd: &Dd, from: LocId, to: LocId) -> Result<Bdd, DdError> {
        let mut f = dd.bm.t();
        let mut changed = Vec::new();
        if from != ELSE {
            f = f.and(&self.bit(dd, from, Copy::Next, false)?)?;
            changed.push(self.meta(from));
        }
        if to != ELSE {
            f = f.and(&self.bit(dd, to, Copy::Next, true)?)?;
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
    fn values(&self, s: &State) -> Vec<u64> {
        let c = self.d.counts(s);
        let mut v: Vec<u64> = (0..self.d.num_locations())
            .filter(|&l| l != ELSE as usize)
            .map(|l| u64::from(c[l] > 0))
            .collect();
        if self.human().is_some() {
            v.push(u64::from(s.human()));
        }
        v
    }
}

/// The occupancy code (meta-variable values) of a concrete state.
pub(crate) fn occupancy_values(d: &Domain, s: &State) -> Vec<u64> {
    let c = d.counts(s);
    let mut v: Vec<u64> = (0..d.num_locations())
        .filter(|&l| l != ELSE as usize)
        .map(|l| u64::from(c[l] > 0))
        .collect();
    if !d.human.positions.is_empty() {
        v.push(u64::from(s.human()));
    }
    v
}

/// The abstract actions of the quotient: picks from `else` and each named location,
/// places there, and `wait`.
pub(crate) fn occupancy_actions(d: &Domain) -> Vec<SymAction> {
    let nl = d.num_locations() as LocId;
    let mut v: Vec<SymAction> = (ELSE..nl).map(SymAction::PickFrom).collect();
    v.extend((ELSE..nl).map(SymAction::PlaceAt));
    v.push(SymAction::Wait);
    v
}

/// Builds the occupancy quotient from the rules.
pub(crate) fn build_occupancy(
    dd: Dd,
    d: &Domain,
    layout: Layout,
    atoms: &[DomainAtom],
) -> Result<SymbolicMdp, DdError> {
    let same = layout
        .state
        .iter()
        .map(|&m| layout.unchanged(&dd.bm, m))
        .collect::<Result<Vec<_>, _>>()?;
    let e = Occ {
        d,
        layout: &layout,
        same,
    };
    let (bm, am) = (&dd.bm, &dd.am);
    let nl = d.num_locations() as LocId;
    let n = d.num_objects() as f64;
    // Number of objects in else: n minus the occupied bits.
    let mut in_else: Add = am.constant(n)?;
    for l in (0..nl).filter(|&l| l != ELSE) {
        in_else = in_else.minus(&am.from_bdd(&e.bit(&dd, l, Copy::Cur, true)?)?)?;
    }
    let occ_else = in_else.to_bdd(bm, |x| x > 0.5)?;
    let occ: Vec<Bdd> = (0..nl)
        .map(|l| {
            if l == ELSE {
                Ok(occ_else.clone())
            } else {
                e.bit(&dd, l, Copy::Cur, true)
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
    let w_obj = h.w_object.first().copied().unwrap_or(1.0);
    let mut terms = Vec::new();
    for f in ELSE..nl {
        for t in (ELSE..nl).filter(|&t| t != f) {
            let legal = occ[f as usize]
                .and(&reach(f)?)?
                .and(&free[f as usize])?
                .and(&reach(t)?)?
                .and(&put_ok(t, Some(f))?)?;
            if legal.is_false() {
                continue;
            }
            let mult = if f == ELSE {
                in_else.clone()
            } else {
                am.constant(1.0)?
            };
            let weight = am
                .from_bdd(&legal)?
                .times(&mult)?
                .scale(w_obj * h.w_from[f as usize] * h.w_to[t as usize])?;
            terms.push(HumanTerm {
                legal,
                weight,
                effect: e.moved(&dd, f, t)?,
            });
        }
    }
    for p in 0..h.positions.len() as PosId {
        let legal = e.human_at(&dd, p)?.not()?;
        let weight = am.from_bdd(&legal)?.scale(h.w_step[p as usize])?;
        let hm = e.human().expect("positions imply a human variable");
        let effect = layout
            .cube(bm, hm, Copy::Next, u64::from(p))?
            .and(&e.unchanged_but(&dd, &[hm])?)?;
        terms.push(HumanTerm {
            legal,
            weight,
            effect,
        });
    }
    let (pnoop, human) = human_part(&dd, d, &terms)?;
    let human_rel = super::build::human_relation(&dd, &terms)?;
    drop(terms);
    let ps = d.objects.first().map(|o| o.success).unwrap_or(1.0);
    let stay_rel = e.unchanged_but(&dd, &[])?;
    let stay = am.from_bdd(&stay_rel)?;
    let (mut succ_rel, mut fail_rel) = (bm.f(), bm.f());
    let actions = occupancy_actions(d);
    let mut robot = Vec::new();
    for (id, a) in actions.iter().enumerate() {
        let (enabled, succ_b, fail_b) = match *a {
            SymAction::PickFrom(l) => {
                let en = occ[GRIPPER as usize]
                    .not()?
                    .and(&occ[l as usize])?
                    .and(&free[l as usize])?;
                (en, e.moved(&dd, l, GRIPPER)?, Some(stay_rel.clone()))
            }
            SymAction::PlaceAt(l) => {
                let en = occ[GRIPPER as usize].and(&put_ok(l, None)?)?;
                let fail = match d.robot.on_failure {
                    OnFailure::Stay => stay_rel.clone(),
                    OnFailure::Drop => e.moved(&dd, GRIPPER, ELSE)?,
                };
                (en, e.moved(&dd, GRIPPER, l)?, Some(fail))
            }
            SymAction::Wait => (
                if d.robot.wait || d.num_objects() == 0 {
                    bm.t()
                } else {
                    bm.f()
                },
                stay_rel.clone(),
                None,
            ),
            SymAction::Robot(_) => unreachable!("occupancy actions are abstract"),
        };
        if enabled.is_false() {
            continue;
        }
        let sel = layout
            .cube(bm, layout.action, Copy::Cur, id as u64)?
            .and(&enabled)?;
        succ_rel = succ_rel.or(&sel.and(&succ_b)?)?;
        let outcome = match &fail_b {
            Some(f) => {
                if ps < 1.0 {
                    fail_rel = fail_rel.or(&sel.and(f)?)?;
                }
                am.from_bdd(&succ_b)?
                    .scale(ps)?
                    .plus(&am.from_bdd(f)?.scale(1.0 - ps)?)?
            }
            None => stay.clone(),
        };
        robot.push((id, enabled, outcome));
    }
    let asm = super::build::assemble(&dd, &layout, &robot, &pnoop, &human)?;
    let initial = state_cube(&dd, &layout, &e.values(&d.initial))?;
    let labels = atoms
        .iter()
        .map(|a| match *a {
            DomainAtom::Occupied(l) => Ok(occ[l as usize].clone()),
            DomainAtom::Empty(l) => occ[l as usize].not(),
            DomainAtom::HumanAt(p) => e.human_at(&dd, p),
            DomainAtom::Const(b) => Ok(if b { bm.t() } else { bm.f() }),
            // Excluded before building (the task must not name objects).
            DomainAtom::At(..) | DomainAtom::Holding(_) => Ok(bm.f()),
        })
        .collect::<Result<Vec<_>, DdError>>()?;
    drop(e);
    let game = super::model::GameRelations {
        succ: succ_rel,
        fail: fail_rel,
        human: human_rel,
    };
    Ok(SymbolicMdp {
        dd,
        layout,
        encoding: EncodingKind::Occupancy,
        actions,
        trans: asm.trans,
        robot: asm.robot,
        human,
        enabled: asm.enabled,
        initial,
        labels,
        integer_states: Vec::new(),
        game,
    })
}
