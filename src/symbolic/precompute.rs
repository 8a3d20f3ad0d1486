//! Qualitative precomputation as BDD fixpoints, named as in PRISM and Storm (see the
//! explicit twin): `prob0a` (Pmax = 0) and `prob1e` (Pmax = 1, with attractor choices).

use super::product::SymbolicProduct;
use super::{Checkpoint, SymbolicError};
use crate::dd::Bdd;
use crate::encoding::{Copy, Layout};
use crate::progress::Progress;

/// The cubes and renamings the fixpoints use.
pub(crate) struct Spaces {
    /// Current to next product-state variables.
    pub to_next: Vec<(u32, u32)>,
    /// Action variables.
    pub action: Bdd,
}

impl Spaces {
    pub fn new(bm: &crate::dd::BddManager, lay: &Layout) -> Result<Self, crate::dd::DdError> {
        let ps = lay.product_state();
        Ok(Spaces {
            to_next: lay.cur_to_next(&ps),
            action: bm.cube(&lay.vars(&[lay.action], Copy::Cur))?,
        })
    }
}

/// The states `(x, q)` with some successor in `y`, through any action.
pub(crate) fn pre(p: &SymbolicProduct, y: &Bdd) -> Result<Bdd, crate::dd::DdError> {
    p.rel.pre(y)
}

/// Enabled `(a, x, q)` whose every successor is in `x` (the choices that surely stay in it).
pub(crate) fn surely_in(p: &SymbolicProduct, x: &Bdd) -> Result<Bdd, crate::dd::DdError> {
    p.rel.surely_in(x)
}

/// The states that reach `y` with positive probability through `allowed` choices (`y`
/// included), and the allowed choices `(a, x, q)` through which each other state entered
/// (several per state, each making progress towards `y`).
pub(crate) fn positive_attractor(
    p: &SymbolicProduct,
    sp: &Spaces,
    y: &Bdd,
    allowed: &Bdd,
    phase: &'static str,
    ck: &mut Checkpoint,
    progress: &dyn Progress,
) -> Result<(Bdd, Bdd), SymbolicError> {
    let e = |x| SymbolicError::Dd { phase, source: x };
    // Frontier by frontier: a state outside `y` with a choice into the last layer had none
    // into the layers before (it would have entered then), so the choices recorded at its
    // entry are those into all of `y`, as if `some_in` were taken of the whole set.
    let mut y = y.clone();
    let mut front = y.clone();
    let mut choice = ck.bm.f();
    let mut i = 0;
    loop {
        let cand = allowed
            .and_not(&y)
            .and_then(|among| p.rel.some_in_among(&front, &among))
            .map_err(e)?;
        let new = cand.exists(&sp.action).map_err(e)?;
        if new.is_false() {
            return Ok((y, choice));
        }
        choice = choice.or(&cand).map_err(e)?;
        y = y.or(&new).map_err(e)?;
        front = new;
        i += 1;
        progress.tick(i, None);
        ck.check()?;
    }
}

/// Reachable states from which no policy reaches a target.
pub(crate) fn prob0a(
    p: &SymbolicProduct,
    ck: &mut Checkpoint,
    progress: &dyn Progress,
) -> Result<Bdd, SymbolicError> {
    // The pre-image distributes over unions: only the last layer's is new.
    let mut r = p.target.clone();
    let mut front = r.clone();
    let mut i = 0;
    loop {
        let new = pre(p, &front)
            .and_then(|x| x.and_not(&r))
            .map_err(|e| ck.dd(e))?;
        if new.is_false() {
            return p.reach.and_not(&r).map_err(|e| ck.dd(e));
        }
        r = r.or(&new).map_err(|e| ck.dd(e))?;
        front = new;
        i += 1;
        progress.tick(i, None);
        ck.check()?;
    }
}

/// Reachable states with Pmax 1, and for each non-target one the actions through which it
/// entered the final attractor (`(a, x, q)`; several per state, all making progress).
pub(crate) fn prob1e(
    p: &SymbolicProduct,
    sp: &Spaces,
    prob0: &Bdd,
    ck: &mut Checkpoint,
    progress: &dyn Progress,
) -> Result<(Bdd, Bdd), SymbolicError> {
    let mut x = p.reach.and_not(prob0).map_err(ck_err)?;
    loop {
        // The reachable states are closed under the choices: with no state of value 0,
        // every choice surely stays (and the pre-image of the rest is not needed).
        let valid = if x == p.reach {
            p.rel.choices().clone()
        } else {
            surely_in(p, &x).map_err(ck_err)?
        };
        let (y, choice) = positive_attractor(p, sp, &p.target, &valid, "precompute", ck, progress)?;
        if y == x {
            return Ok((y, choice));
        }
        x = y;
    }
}

fn ck_err(e: crate::dd::DdError) -> SymbolicError {
    SymbolicError::Dd {
        phase: "precompute",
        source: e,
    }
}
