//! The rules of Eq. 1 as a builder returns them, and what is made from them: the
//! qualitative relation ([`Rules::relation`]), the probabilities ([`Rules::eq1`]) and the
//! reactive game's relations ([`Rules::game`]). The builders (`build`, `class`,
//! `integer`) make rules; the model (`model`) keeps them and asks for each part when it is
//! first needed.

use super::managers::Dd;
use crate::dd::{Add, Bdd, DdError};
use crate::encoding::{Copy, Layout};

/// One human action as the builder sees it: where it is legal, where its weight is
/// positive, its effect, and its weight `[legal] factor(x) scale` (0 where not legal).
pub(crate) struct HumanTerm {
    pub legal: Bdd,
    /// Where the weight is positive (within `legal`).
    pub positive: Bdd,
    pub effect: Bdd,
    /// A state-dependent factor of the weight (the source's `w_from`, a multiplicity).
    pub factor: Option<Add>,
    pub scale: f64,
}

impl HumanTerm {
    /// The weight, 0 outside `care` (when given).
    fn weight(&self, am: &crate::dd::AddManager, care: Option<&Bdd>) -> Result<Add, DdError> {
        let mut w = match care {
            Some(c) => am.from_bdd(&self.legal.and(c)?)?,
            None => am.from_bdd(&self.legal)?,
        };
        if let Some(f) = &self.factor {
            w = w.times(f)?;
        }
        w.scale(self.scale)
    }
}

/// The human part of Eq. 1: `P_e(noop | x)` and `sum_e P_e(e | x) [x' = T_e(x)]`, with the
/// state-dependent normalisation `W(x) = sum_e w_e [legal_e(x)]`; within `care` when given
/// (outside it the human does nothing), where both equal the whole part's.
pub(crate) fn human_part(
    dd: &Dd,
    noop: f64,
    terms: &[HumanTerm],
    care: Option<&Bdd>,
) -> Result<(Add, Add), DdError> {
    let am = &dd.am;
    if noop >= 1.0 || terms.is_empty() {
        return Ok((am.constant(1.0)?, am.zero()?));
    }
    let weights = terms
        .iter()
        .map(|t| t.weight(am, care))
        .collect::<Result<Vec<_>, _>>()?;
    let w = sum_tree(dd, weights.clone())?;
    let none = w.to_bdd(&dd.bm, |x| x <= 0.0)?;
    let none01 = am.from_bdd(&none)?;
    // W where positive, 1 where no action has weight.
    let safe = w.plus(&none01)?;
    // `sum_e w_e [x' = T_e(x)]` first, in a balanced tree of sums (terms of similar size
    // meet), then one division by `W(x)`: dividing every term by `W`, which depends on the
    // whole state, would make each summand as large as the result.
    let mut parts: Vec<Add> = Vec::with_capacity(terms.len());
    for (t, w) in terms.iter().zip(weights) {
        parts.push(w.times(&am.from_bdd(&t.effect)?)?);
        dd.step()?;
    }
    let share = am.constant(1.0 - noop)?.div(&safe)?;
    let h = sum_tree(dd, parts)?.times(&share)?;
    let pnoop = none01.scale(1.0 - noop)?.plus(&am.constant(noop)?)?;
    Ok((pnoop, h))
}

/// Eq. 1 as ADDs: the robot's part `[enabled_a(x)] P_noop(x) P_s(x' | x, a)` and the
/// human's part `H(x, x')`.
#[derive(Clone)]
pub(crate) struct Eq1 {
    pub robot: Add,
    pub human: Add,
}

/// One outcome case of a robot action: where `cond` holds (within the action's enabled
/// states), success (probability `ps`) leads by the relation `succ` and failure by `fail`.
/// A named object's action has one case (`cond` true); a quotient's has one per class of
/// the object moved.
pub(crate) struct Case {
    pub cond: Bdd,
    pub succ: Bdd,
    pub fail: Bdd,
    pub ps: f64,
}

impl Case {
    /// A case that holds everywhere.
    pub fn always(dd: &Dd, succ: Bdd, fail: Bdd, ps: f64) -> Self {
        Case {
            cond: dd.bm.t(),
            succ,
            fail,
            ps,
        }
    }

    /// `P_s(x' | x, a)` of this case: `[cond] (ps [succ] + (1 - ps) [fail])`.
    fn outcome(&self, am: &crate::dd::AddManager) -> Result<Add, DdError> {
        let o = am
            .from_bdd(&self.succ)?
            .scale(self.ps)?
            .plus(&am.from_bdd(&self.fail)?.scale(1.0 - self.ps)?)?;
        if self.cond.is_true() {
            Ok(o)
        } else {
            am.from_bdd(&self.cond)?.times(&o)
        }
    }

    /// Where the outcome is positive: `cond and (succ if ps > 0, or fail if ps < 1)`.
    fn positive(&self, dd: &Dd) -> Result<Bdd, DdError> {
        let mut f = dd.bm.f();
        if self.ps > 0.0 {
            f = self.succ.clone();
        }
        if self.ps < 1.0 {
            f = f.or(&self.fail)?;
        }
        f.and(&self.cond)
    }
}

/// A robot action's rule: its value of the action variable, the states where it is
/// enabled and its outcome cases.
pub(crate) struct RobotRule {
    pub id: usize,
    pub enabled: Bdd,
    pub cases: Vec<Case>,
}

impl RobotRule {
    /// `[action = id] and enabled`.
    fn select(&self, dd: &Dd, layout: &Layout) -> Result<Bdd, DdError> {
        layout
            .cube(&dd.bm, layout.action, Copy::Cur, self.id as u64)?
            .and(&self.enabled)
    }

    /// `P_s(x' | x, a)`: the cases' outcomes summed (they hold in disjoint states).
    fn outcome(&self, am: &crate::dd::AddManager) -> Result<Add, DdError> {
        let mut o = am.zero()?;
        for c in &self.cases {
            o = o.plus(&c.outcome(am)?)?;
        }
        Ok(o)
    }
}

/// The rules of Eq. 1 before they are assembled: the human's terms and each robot
/// action's enabled states and outcome cases. The qualitative relation is made from them
/// at once with BDDs ([`Rules::relation`]); the probabilities ([`Rules::eq1`], the
/// normalisation `W(x)` and the sums over all actions) only when a solver needs them, and
/// the reactive game's relations ([`Rules::game`]) only when a game is played: a task the
/// precomputation decides never builds either.
pub(crate) struct Rules {
    pub terms: Vec<HumanTerm>,
    pub robot: Vec<RobotRule>,
    pub noop: f64,
}

/// Where Eq. 1 is positive, as BDDs: the robot's moves `(a, x, x')`, the human's moves
/// `(x, x')`, and the enabled pairs `(a, x)`.
pub(crate) struct Moves {
    pub robot: Bdd,
    pub human: Bdd,
    pub enabled: Bdd,
}

impl Rules {
    fn human_moves(&self) -> bool {
        self.noop < 1.0 && !self.terms.is_empty()
    }

    /// Where each part of Eq. 1 is positive: a human term where its weight is, a robot
    /// outcome where it is and `P_noop(x) > 0` (always when `noop > 0`, else where the
    /// human has no move), under its action's guard.
    pub fn relation(&self, dd: &Dd, layout: &Layout) -> Result<Moves, DdError> {
        let bm = &dd.bm;
        let moves = self.human_moves();
        let mut human = bm.f();
        if moves {
            for t in &self.terms {
                human = human.or(&t.positive.and(&t.effect)?)?;
                dd.step()?;
            }
        }
        let noop_pos = if !moves || self.noop > 0.0 {
            bm.t()
        } else {
            let next = bm.cube(&layout.vars(&layout.state, Copy::Next))?;
            human.exists(&next)?.not()?
        };
        let (mut robot, mut enabled) = (bm.f(), bm.f());
        for r in &self.robot {
            let sel = r.select(dd, layout)?;
            enabled = enabled.or(&sel)?;
            let mut pos = bm.f();
            for c in &r.cases {
                pos = pos.or(&c.positive(dd)?)?;
            }
            robot = robot.or(&sel.and(&pos)?)?;
            dd.step()?;
        }
        Ok(Moves {
            robot: robot.and(&noop_pos)?,
            human,
            enabled,
        })
    }

    /// The reactive game's relations: each robot action's success and (where it can fail)
    /// failure moves, and the human's legal moves whatever their weight (`human`, the
    /// positive ones, serves when every legal move has weight).
    pub fn game(&self, dd: &Dd, layout: &Layout, human: &Bdd) -> Result<GameRelations, DdError> {
        let bm = &dd.bm;
        let (mut succ, mut fail) = (bm.f(), bm.f());
        for r in &self.robot {
            let sel = r.select(dd, layout)?;
            for c in &r.cases {
                let here = sel.and(&c.cond)?;
                succ = succ.or(&here.and(&c.succ)?)?;
                if c.ps < 1.0 {
                    fail = fail.or(&here.and(&c.fail)?)?;
                }
            }
            dd.step()?;
        }
        let human = if self.human_moves() && self.terms.iter().all(|t| t.positive == t.legal) {
            human.clone()
        } else {
            human_relation(dd, &self.terms)?
        };
        Ok(GameRelations { succ, fail, human })
    }

    /// The probabilities of Eq. 1, everywhere or within the states `care` (over current
    /// variables): there they equal the whole ADDs' to the last bit, and outside they are 0
    /// but for the human's doing nothing. A quotient's weights vary with the state, so its
    /// ADDs over every assignment can be far larger than over the reachable states.
    pub fn eq1(&self, dd: &Dd, layout: &Layout, care: Option<&Bdd>) -> Result<Eq1, DdError> {
        let (pnoop, human) = human_part(dd, self.noop, &self.terms, care)?;
        let robot = assemble(dd, layout, &self.robot, &pnoop, care)?;
        Ok(Eq1 { robot, human })
    }
}

/// The relation of all legal human actions: `(x, x')` when one leads from `x` to `x'`.
pub(crate) fn human_relation(dd: &Dd, terms: &[HumanTerm]) -> Result<Bdd, DdError> {
    let mut r = dd.bm.f();
    for t in terms {
        r = r.or(&t.legal.and(&t.effect)?)?;
        dd.step()?;
    }
    Ok(r)
}

/// The robot's part of `T(a, x, x') = sum_a [action = a] [enabled_a(x)] (P_noop(x)
/// P_s(x'|x,a) + H(x, x'))`: the robot actions summed, scaled by `P_noop`.
pub(crate) fn assemble(
    dd: &Dd,
    layout: &Layout,
    robot: &[RobotRule],
    pnoop: &Add,
    care: Option<&Bdd>,
) -> Result<Add, DdError> {
    let mut parts = Vec::with_capacity(robot.len());
    for r in robot {
        // Restricted to its enabled states first: the outcome alone spans every state.
        let mut sel = r.select(dd, layout)?;
        if let Some(c) = care {
            sel = sel.and(c)?;
        }
        parts.push(dd.am.from_bdd(&sel)?.times(&r.outcome(&dd.am)?)?);
        dd.step()?;
    }
    // `P_noop` once, after the sum: it depends on the whole state.
    sum_tree(dd, parts)?.times(pnoop)
}

/// The sum of `parts` in a balanced tree (terms of similar size meet), 0 when empty.
fn sum_tree(dd: &Dd, mut parts: Vec<Add>) -> Result<Add, DdError> {
    while parts.len() > 1 {
        let mut next = Vec::with_capacity(parts.len().div_ceil(2));
        let mut it = parts.into_iter();
        while let Some(a) = it.next() {
            next.push(match it.next() {
                Some(b) => a.plus(&b)?,
                None => a,
            });
            dd.step()?;
        }
        parts = next;
    }
    match parts.pop() {
        Some(a) => Ok(a),
        None => dd.am.zero(),
    }
}

/// The moves of the reactive game as BDD relations over `(action,) x, x'`.
#[derive(Clone)]
pub struct GameRelations {
    /// `(a, x, x')`: action `a` is enabled in `x` and succeeding leads to `x'`.
    pub succ: Bdd,
    /// `(a, x, x')`: action `a` is enabled in `x`, can fail, and failing leads to `x'`.
    pub fail: Bdd,
    /// `(x, x')`: some legal human action leads from `x` to `x'`.
    pub human: Bdd,
}
