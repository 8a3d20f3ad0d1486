//! Qualitative precomputation as BDD fixpoints, named as in PRISM and Storm (see the
//! explicit twin): `prob0a` (Pmax = 0) and `prob1e` (Pmax = 1, with attractor choices).

use super::product::SymbolicProduct;
use super::{Checkpoint, SymbolicError};
use crate::dd::Bdd;
use crate::encoding::{Copy, Layout};
use crate::progress::Progress;

/// The cubes and renamings the fixpoints use.
pub(crate) struct Spaces {
    /// Action and next product-state variables.
    pub act_next: Bdd,
    /// Next product-state variables.
    pub next: Bdd,
    /// Current to next product-state variables.
    pub to_next: Vec<(u32, u32)>,
    /// Action variables.
    pub action: Bdd,
}

impl Spaces {
    pub fn new(bm: &crate::dd::BddManager, lay: &Layout) -> Result<Self, crate::dd::DdError> {
        let ps = lay.product_state();
        let mut an = lay.vars(&[lay.action], Copy::Cur);
        an.extend(lay.vars(&ps, Copy::Next));
        Ok(Spaces {
            act_next: bm.cube(&an)?,
            next: bm.cube(&lay.vars(&ps, Copy::Next))?,
            to_next: lay.cur_to_next(&ps),
            action: bm.cube(&lay.vars(&[lay.action], Copy::Cur))?,
        })
    }
}

/// `(a, x, q)` with some successor in `y`.
pub(crate) fn some_in(p: &SymbolicProduct, sp: &Spaces, y: &Bdd) -> Result<Bdd, crate::dd::DdError> {
    p.trans01.and_exists(&y.relabel(&sp.to_next)?, &sp.next)
}

/// Reachable states from which no policy reaches a target.
pub(crate) fn prob0a(p: &SymbolicProduct, sp: &Spaces, ck: &mut Checkpoint, progress: &dyn Progress) -> Result<Bdd, SymbolicError> {
    let mut r = p.target.clone();
    let mut i = 0;
    loop {
        let pre = p.trans01.and_exists(&r.relabel(&sp.to_next).map_err(|e| ck.dd(e))?, &sp.act_next).map_err(|e| ck.dd(e))?;
        let new = pre.or(&r).map_err(|e| ck.dd(e))?;
        if new == r {
            return p.reach.and_not(&r).map_err(|e| ck.dd(e));
        }
        r = new;
        i += 1;
        progress.tick(i, None);
        ck.check()?;
    }
}

/// Reachable states with Pmax 1, and for each non-target one the actions through which it
/// entered the final attractor (`(a, x, q)`; several per state, all making progress).
pub(crate) fn prob1e(p: &SymbolicProduct, sp: &Spaces, prob0: &Bdd, ck: &mut Checkpoint, progress: &dyn Progress) -> Result<(Bdd, Bdd), SymbolicError> {
    let dd = |e| ck_err(e);
    let mut x = p.reach.and_not(prob0).map_err(dd)?;
    let mut i = 0;
    loop {
        // Actions that stay in X surely.
        let leave = p.trans01.and_exists(&x.not().map_err(dd)?.relabel(&sp.to_next).map_err(dd)?, &sp.next).map_err(dd)?;
        let valid = p.enabled.and_not(&leave).map_err(dd)?;
        let mut y = p.target.clone();
        let mut choice = valid.and(&valid.not().map_err(dd)?).map_err(dd)?; // false
        loop {
            let some = some_in(p, sp, &y).map_err(dd)?;
            let cand = valid.and(&some).map_err(dd)?.and_not(&y).map_err(dd)?;
            let new = cand.exists(&sp.action).map_err(dd)?;
            if new.is_false() {
                break;
            }
            choice = choice.or(&cand).map_err(dd)?;
            y = y.or(&new).map_err(dd)?;
            i += 1;
            progress.tick(i, None);
            ck.check()?;
        }
        if y == x {
            return Ok((y, choice));
        }
        x = y;
    }
}

fn ck_err(e: crate::dd::DdError) -> SymbolicError {
    SymbolicError::Dd { phase: "precompute", source: e }
}
