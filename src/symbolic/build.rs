//! The transition ADD from the action rules (SPEC 3, Eq. 1) for the `object` and
//! `location` encodings, and the state predicates both share. No state is enumerated:
//! every guard, update and weight is a decision diagram built from the domain's rules.

use super::model::{Dd, SymAction, SymbolicMdp};
use super::rules::{Case, HumanTerm, RobotRule, Rules};
use crate::dd::{Bdd, DdError};
use crate::domain::{
    Domain, DomainAtom, LocId, ObjId, OnFailure, PosId, RobotAction, State, ELSE, GRIPPER,
};
use crate::encoding::{Copy, EncodingKind, Layout};

/// The state predicates and updates of one encoding.
pub(crate) trait StateEnc {
    /// Object `o` is at `l` (current copy).
    fn at(&self, dd: &Dd, o: ObjId, l: LocId) -> Result<Bdd, DdError>;
    /// Location `l` holds an object (current copy).
    fn occupied(&self, dd: &Dd, l: LocId) -> Result<Bdd, DdError>;
    /// The human stands at `p` (current copy).
    fn human_at(&self, dd: &Dd, p: PosId) -> Result<Bdd, DdError>;
    /// The relation: object `o` moves to `to`, nothing else changes.
    fn moved(&self, dd: &Dd, o: ObjId, to: LocId) -> Result<Bdd, DdError>;
    /// The relation: the human walks to `p`, nothing else changes.
    fn stepped(&self, dd: &Dd, p: PosId) -> Result<Bdd, DdError>;
    /// The relation: nothing changes.
    fn unchanged(&self, dd: &Dd) -> Result<Bdd, DdError>;
    /// The values of the state meta-variables for a concrete state.
    fn values(&self, s: &State) -> Vec<u64>;
}

/// The meta-variable names and domains of an encoding's state, in its own order.
pub(crate) fn state_metas(
    d: &Domain,
    enc: EncodingKind,
    integer_states: usize,
    classes: usize,
) -> Vec<(String, u64)> {
    if enc == EncodingKind::Integer {
        return vec![("s".into(), integer_states as u64)];
    }
    // The names are the layout's (`encoding::state_names`: the encoding's variables, then
    // `human` when the human has positions); each variable's domain here.
    let own = match enc {
        EncodingKind::Object => d.num_locations() as u64,
        EncodingKind::Location => d.num_objects() as u64 + 1,
        _ => classes as u64 + 1,
    };
    let names = crate::encoding::state_names(d, enc);
    let human = (!d.human.positions.is_empty()).then_some(names.len() - 1);
    names
        .into_iter()
        .enumerate()
        .map(|(i, n)| {
            let v = if Some(i) == human {
                d.human.positions.len() as u64
            } else {
                own
            };
            (n, v)
        })
        .collect()
}

/// The frame: every state meta-variable of `layout` unchanged (`same[i]` is `m = m'` for
/// the `i`-th) except those in `except`.
pub(crate) fn unchanged_but(
    dd: &Dd,
    layout: &Layout,
    same: &[Bdd],
    except: &[usize],
) -> Result<Bdd, DdError> {
    let mut f = dd.bm.t();
    for (i, &m) in layout.state.iter().enumerate() {
        if !except.contains(&m) {
            f = f.and(&same[i])?;
            // A step per conjunction: the frame is exponential in the unchanged bits when
            // the current bits lie above all next ones, and `--reorder auto` must be asked
            // before that (asked only between whole frames, blocks6's first reordering
            // under `location` met 2.7 M live nodes).
            dd.step()?;
        }
    }
    Ok(f)
}

/// Shared pieces: the layout and the per-meta `unchanged` relations.
pub(crate) struct Common<'a> {
    pub d: &'a Domain,
    pub layout: &'a Layout,
    /// `m = m'` for each state meta-variable.
    pub same: Vec<Bdd>,
    /// The human's meta-variable, if it has positions.
    pub human: Option<usize>,
}

impl<'a> Common<'a> {
    pub fn new(dd: &Dd, d: &'a Domain, layout: &'a Layout) -> Result<Self, DdError> {
        let same = layout
            .state
            .iter()
            .map(|&m| layout.unchanged(&dd.bm, m))
            .collect::<Result<Vec<_>, _>>()?;
        let human = if d.human.positions.is_empty() {
            None
        } else {
            Some(*layout.state.last().expect("a human meta-variable"))
        };
        Ok(Common {
            d,
            layout,
            same,
            human,
        })
    }

    /// All state meta-variables unchanged except those in `except`.
    pub fn unchanged_but(&self, dd: &Dd, except: &[usize]) -> Result<Bdd, DdError> {
        unchanged_but(dd, self.layout, &self.same, except)
    }

    pub fn human_at(&self, dd: &Dd, p: PosId) -> Result<Bdd, DdError> {
        match self.human {
            Some(h) => self.layout.cube(&dd.bm, h, Copy::Cur, u64::from(p)),
            None => Ok(if p == 0 { dd.bm.t() } else { dd.bm.f() }),
        }
    }

    pub fn stepped(&self, dd: &Dd, p: PosId) -> Result<Bdd, DdError> {
        let h = self.human.expect("steps exist only with positions");
        self.layout
            .cube(&dd.bm, h, Copy::Next, u64::from(p))?
            .and(&self.unchanged_but(dd, &[h])?)
    }
}

/// `object`: one meta-variable per object holding its location.
pub(crate) struct ObjectEnc<'a>(pub Common<'a>);

impl StateEnc for ObjectEnc<'_> {
    fn at(&self, dd: &Dd, o: ObjId, l: LocId) -> Result<Bdd, DdError> {
        self.0.layout.cube(
            &dd.bm,
            self.0.layout.state[o as usize],
            Copy::Cur,
            u64::from(l),
        )
    }
    fn occupied(&self, dd: &Dd, l: LocId) -> Result<Bdd, DdError> {
        let mut f = dd.bm.f();
        for o in 0..self.0.d.num_objects() as ObjId {
            f = f.or(&self.at(dd, o, l)?)?;
        }
        Ok(f)
    }
    fn human_at(&self, dd: &Dd, p: PosId) -> Result<Bdd, DdError> {
        self.0.human_at(dd, p)
    }
    fn moved(&self, dd: &Dd, o: ObjId, to: LocId) -> Result<Bdd, DdError> {
        let m = self.0.layout.state[o as usize];
        self.0
            .layout
            .cube(&dd.bm, m, Copy::Next, u64::from(to))?
            .and(&self.0.unchanged_but(dd, &[m])?)
    }
    fn stepped(&self, dd: &Dd, p: PosId) -> Result<Bdd, DdError> {
        self.0.stepped(dd, p)
    }
    fn unchanged(&self, dd: &Dd) -> Result<Bdd, DdError> {
        self.0.unchanged_but(dd, &[])
    }
    fn values(&self, s: &State) -> Vec<u64> {
        let mut v: Vec<u64> = s.locs().iter().map(|&l| u64::from(l)).collect();
        if self.0.human.is_some() {
            v.push(u64::from(s.human()));
        }
        v
    }
}

/// `location`: one meta-variable per location but `else`, holding its occupant plus 1.
pub(crate) struct LocationEnc<'a>(pub Common<'a>);

impl LocationEnc<'_> {
    /// The meta-variable of location `l` (not `else`).
    fn meta(&self, l: LocId) -> usize {
        let i = if l > ELSE { l as usize - 1 } else { l as usize };
        self.0.layout.state[i]
    }
    fn bounded(&self) -> impl Iterator<Item = LocId> + '_ {
        (0..self.0.d.num_locations() as LocId).filter(|&l| l != ELSE)
    }
}

impl StateEnc for LocationEnc<'_> {
    fn at(&self, dd: &Dd, o: ObjId, l: LocId) -> Result<Bdd, DdError> {
        let code = u64::from(o) + 1;
        if l != ELSE {
            return self.0.layout.cube(&dd.bm, self.meta(l), Copy::Cur, code);
        }
        let mut f = dd.bm.t();
        for k in self.bounded() {
            f = f.and_not(&self.0.layout.cube(&dd.bm, self.meta(k), Copy::Cur, code)?)?;
        }
        Ok(f)
    }
    fn occupied(&self, dd: &Dd, l: LocId) -> Result<Bdd, DdError> {
        if l != ELSE {
            return self
                .0
                .layout
                .cube(&dd.bm, self.meta(l), Copy::Cur, 0)?
                .not();
        }
        let mut f = dd.bm.f();
        for o in 0..self.0.d.num_objects() as ObjId {
            f = f.or(&self.at(dd, o, ELSE)?)?;
        }
        Ok(f)
    }
    fn human_at(&self, dd: &Dd, p: PosId) -> Result<Bdd, DdError> {
        self.0.human_at(dd, p)
    }
    fn moved(&self, dd: &Dd, o: ObjId, to: LocId) -> Result<Bdd, DdError> {
        let (lay, bm) = (self.0.layout, &dd.bm);
        let code = u64::from(o) + 1;
        let mut f = match self.0.human {
            Some(h) => lay.unchanged(bm, h)?,
            None => bm.t(),
        };
        for l in self.bounded() {
            let m = self.meta(l);
            let part = if l == to {
                lay.cube(bm, m, Copy::Next, code)?
            } else {
                // Where o was, the location becomes empty; elsewhere nothing changes.
                let here = lay.cube(bm, m, Copy::Cur, code)?;
                here.ite(&lay.cube(bm, m, Copy::Next, 0)?, &lay.unchanged(bm, m)?)?
            };
            f = f.and(&part)?;
            // As in [`unchanged_but`].
            dd.step()?;
        }
        Ok(f)
    }
    fn stepped(&self, dd: &Dd, p: PosId) -> Result<Bdd, DdError> {
        self.0.stepped(dd, p)
    }
    fn unchanged(&self, dd: &Dd) -> Result<Bdd, DdError> {
        self.0.unchanged_but(dd, &[])
    }
    fn values(&self, s: &State) -> Vec<u64> {
        let d = self.0.d;
        let mut v: Vec<u64> = self
            .bounded()
            .map(|l| {
                (0..d.num_objects())
                    .find(|&o| s.loc(o as ObjId) == l)
                    .map(|o| o as u64 + 1)
                    .unwrap_or(0)
            })
            .collect();
        if self.0.human.is_some() {
            v.push(u64::from(s.human()));
        }
        v
    }
}

/// The cube of a concrete state over current variables.
pub(crate) fn state_cube(dd: &Dd, layout: &Layout, values: &[u64]) -> Result<Bdd, DdError> {
    let mut f = dd.bm.t();
    for (i, &m) in layout.state.iter().enumerate() {
        f = f.and(&layout.cube(&dd.bm, m, Copy::Cur, values[i])?)?;
    }
    Ok(f)
}

/// The label BDD of an atom.
pub(crate) fn label(dd: &Dd, enc: &dyn StateEnc, a: DomainAtom) -> Result<Bdd, DdError> {
    match a {
        DomainAtom::At(o, l) => enc.at(dd, o, l),
        DomainAtom::Holding(o) => enc.at(dd, o, GRIPPER),
        DomainAtom::Occupied(l) => enc.occupied(dd, l),
        DomainAtom::Empty(l) => enc.occupied(dd, l)?.not(),
        DomainAtom::HumanAt(p) => enc.human_at(dd, p),
        DomainAtom::Const(b) => Ok(if b { dd.bm.t() } else { dd.bm.f() }),
    }
}

/// Where the human reaches `l` from (a BDD over its position).
pub(crate) fn reach(dd: &Dd, d: &Domain, enc: &dyn StateEnc, l: LocId) -> Result<Bdd, DdError> {
    if l == GRIPPER {
        return Ok(dd.bm.f());
    }
    if d.human.positions.is_empty() {
        return Ok(dd.bm.t());
    }
    let mut f = dd.bm.f();
    for (p, pos) in d.human.positions.iter().enumerate() {
        if pos.reach[l as usize] {
            f = f.or(&enc.human_at(dd, p as PosId)?)?;
        }
    }
    Ok(f)
}

/// Builds the `object` or `location` symbolic MDP from the rules.
pub(crate) fn build_rules(
    dd: Dd,
    d: &Domain,
    layout: Layout,
    kind: EncodingKind,
    atoms: &[DomainAtom],
) -> Result<SymbolicMdp, DdError> {
    let common = Common::new(&dd, d, &layout)?;
    let enc: Box<dyn StateEnc + '_> = match kind {
        EncodingKind::Object => Box::new(ObjectEnc(common)),
        _ => Box::new(LocationEnc(common)),
    };
    let bm = &dd.bm;
    let am = &dd.am;
    let nl = d.num_locations() as LocId;
    let no = d.num_objects() as ObjId;
    let occ: Vec<Bdd> = (0..nl)
        .map(|l| enc.occupied(&dd, l))
        .collect::<Result<_, _>>()?;
    let free = |l: LocId| -> Result<Bdd, DdError> {
        let mut f = bm.t();
        if l != ELSE {
            for &a in &d.locations[l as usize].below_of {
                f = f.and_not(&occ[a as usize])?;
            }
        }
        Ok(f)
    };
    let frees: Vec<Bdd> = (0..nl).map(free).collect::<Result<_, _>>()?;
    // The physically valid states (every code a state, capacities and rests_on): rows
    // outside them are never reached, and leaving them out keeps the diagrams small.
    let mut valid = bm.t();
    for &m in &layout.state {
        valid = valid.and(&layout.range(bm, m, Copy::Cur)?)?;
    }
    for l in (0..nl).filter(|&l| l != ELSE) {
        // At most one object here.
        let mut seen = bm.f();
        for o in 0..no {
            let here = enc.at(&dd, o, l)?;
            valid = valid.and(&seen.and(&here)?.not()?)?;
            seen = seen.or(&here)?;
            // A step per conjunction: under a poor order one of them can grow the set
            // by millions of nodes, and `--reorder auto` must be asked before that.
            dd.step()?;
        }
        for &r in &d.locations[l as usize].rests_on {
            valid = valid.and(&occ[l as usize].imp(&occ[r as usize])?)?;
        }
        dd.step()?;
    }
    if kind == EncodingKind::Location {
        // Every object in at most one location variable.
        for o in 0..no {
            dd.step()?;
            let mut seen = bm.f();
            for l in (0..nl).filter(|&l| l != ELSE) {
                let here = enc.at(&dd, o, l)?;
                valid = valid.and(&seen.and(&here)?.not()?)?;
                seen = seen.or(&here)?;
                dd.step()?;
            }
        }
    }
    // Something can be put at `l`: it is empty and its supports are occupied.
    let put_ok = |l: LocId| -> Result<Bdd, DdError> {
        if l == ELSE {
            return Ok(bm.t());
        }
        let mut f = occ[l as usize].not()?;
        for &r in &d.locations[l as usize].rests_on {
            f = f.and(&occ[r as usize])?;
        }
        Ok(f)
    };
    // The valid states where an object can be put at `l`: every guard that puts one there
    // is a conjunction with this, made once per location. The conjunctions with `valid`
    // are the build's costly part (its 74,420 nodes on a 12-block tower, the guards' few
    // hundred): conjoined per location and object, they made 325 copies of it, and
    // a human source whose location is not yet known has 8,359 nodes where the legal
    // states have 191 (tower12 under `object`, one thread: the human's terms 0.86 s
    // against 2.0 s, the whole build 3.8 s against 5.4 s).
    let fit: Vec<Bdd> = (0..nl)
        .map(|l| {
            dd.step()?;
            valid.and(&put_ok(l)?)
        })
        .collect::<Result<_, _>>()?;
    // Object `o` can be taken from where it is (nothing on it; for the human, a location
    // it reaches).
    let takeable = |o: ObjId, human: bool| -> Result<Bdd, DdError> {
        let mut src = bm.f();
        for f in ELSE..nl {
            dd.step()?;
            let mut ok = enc.at(&dd, o, f)?.and(&frees[f as usize])?;
            if human {
                ok = ok.and(&reach(&dd, d, enc.as_ref(), f)?)?;
            }
            src = src.or(&ok)?;
        }
        Ok(src)
    };
    // Human actions.
    let h = &d.human;
    let mut terms = Vec::new();
    let every_from = (ELSE..nl).all(|f| h.w_from[f as usize] > 0.0);
    // One weight for every source (the default): a constant factor, as each object is at
    // exactly one location in the valid states the terms are legal in.
    let same_from = (ELSE..nl).all(|f| h.w_from[f as usize] == h.w_from[ELSE as usize]);
    for o in 0..no {
        let (mut from_w, mut from_pos) = (None, bm.f());
        if !same_from {
            let mut w = am.zero()?;
            for f in ELSE..nl {
                let here = enc.at(&dd, o, f)?;
                w = w.plus(&am.from_bdd(&here)?.scale(h.w_from[f as usize])?)?;
                if h.w_from[f as usize] > 0.0 {
                    from_pos = from_pos.or(&here)?;
                }
            }
            from_w = Some(w);
        }
        let src = takeable(o, true)?;
        for t in ELSE..nl {
            dd.step()?;
            // `o` moves from elsewhere and is none of `t`'s supports.
            let mut here = reach(&dd, d, enc.as_ref(), t)?.and_not(&enc.at(&dd, o, t)?)?;
            if t != ELSE {
                for &r in &d.locations[t as usize].rests_on {
                    here = here.and_not(&enc.at(&dd, o, r)?)?;
                }
            }
            let legal = fit[t as usize].and(&here)?.and(&src)?;
            if legal.is_false() {
                continue;
            }
            let mut w = h.w_object[o as usize] * h.w_to[t as usize];
            if same_from {
                w *= h.w_from[ELSE as usize];
            }
            let positive = match (w > 0.0, every_from) {
                (false, _) => bm.f(),
                (true, true) => legal.clone(),
                (true, false) => legal.and(&from_pos)?,
            };
            terms.push(HumanTerm {
                legal,
                positive,
                effect: enc.moved(&dd, o, t)?,
                factor: from_w.clone(),
                scale: w,
            });
        }
    }
    for p in 0..h.positions.len() as PosId {
        let legal = enc.human_at(&dd, p)?.not()?.and(&valid)?;
        let w = h.w_step[p as usize];
        terms.push(HumanTerm {
            positive: if w > 0.0 { legal.clone() } else { bm.f() },
            legal,
            effect: enc.stepped(&dd, p)?,
            factor: None,
            scale: w,
        });
    }
    // Robot actions.
    let stay_rel = enc.unchanged(&dd)?;
    let mut robot = Vec::new();
    let mut actions = Vec::new();
    for id in 0..d.num_action_ids() {
        dd.step()?;
        let a = d.action_of(id);
        actions.push(SymAction::Robot(a));
        let (enabled, case) = match a {
            RobotAction::Pick(o) => (
                occ[GRIPPER as usize]
                    .not()?
                    .and(&takeable(o, false)?)?
                    .and(&valid)?,
                Case::always(
                    &dd,
                    enc.moved(&dd, o, GRIPPER)?,
                    stay_rel.clone(),
                    d.objects[o as usize].success,
                ),
            ),
            RobotAction::Place(o, l) => {
                let fail = match d.robot.on_failure {
                    OnFailure::Stay => stay_rel.clone(),
                    OnFailure::Drop => enc.moved(&dd, o, ELSE)?,
                };
                (
                    enc.at(&dd, o, GRIPPER)?.and(&fit[l as usize])?,
                    Case::always(
                        &dd,
                        enc.moved(&dd, o, l)?,
                        fail,
                        d.objects[o as usize].success,
                    ),
                )
            }
            RobotAction::Wait => (
                if d.robot.wait || no == 0 {
                    valid.clone()
                } else {
                    bm.f()
                },
                Case::always(&dd, stay_rel.clone(), stay_rel.clone(), 1.0),
            ),
        };
        if enabled.is_false() {
            continue;
        }
        robot.push(RobotRule {
            id,
            enabled,
            cases: vec![case],
        });
    }
    let rules = Rules {
        terms,
        robot,
        noop: d.human.noop,
    };
    let initial = state_cube(&dd, &layout, &enc.values(&d.initial))?;
    let labels = atoms
        .iter()
        .map(|&a| label(&dd, enc.as_ref(), a))
        .collect::<Result<Vec<_>, _>>()?;
    drop(enc);
    SymbolicMdp::from_rules(
        dd,
        layout,
        kind,
        actions,
        rules,
        super::model::Parts {
            initial,
            labels,
            classes: None,
        },
    )
}

/// The values of the state meta-variables of a concrete state under an encoding (not
/// `integer`, whose numbers come from enumeration, nor `occupancy`).
pub(crate) fn encode_state(
    d: &Domain,
    layout: &Layout,
    kind: EncodingKind,
    dd: &Dd,
    s: &State,
) -> Result<Vec<u64>, DdError> {
    let common = Common::new(dd, d, layout)?;
    Ok(match kind {
        EncodingKind::Object => ObjectEnc(common).values(s),
        _ => LocationEnc(common).values(s),
    })
}
