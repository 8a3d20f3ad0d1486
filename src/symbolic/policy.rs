//! The symbolic policy: a deterministic BDD `policy(a, x, q)` that achieves the value
//! (SPEC 5): value-1 states follow the `prob1e` attractor; other positive states choose,
//! among the actions within `tol` of the best, one through which a target is reached
//! (breadth-first from the targets); ties are broken towards the smallest action number.

use super::precompute::{some_in, Spaces};
use super::product::SymbolicProduct;
use super::value_iteration::Stepper;
use super::{Checkpoint, SymbolicError};
use crate::dd::{Add, Bdd, BddManager, DdError};
use crate::progress::Progress;

/// Keeps, for every state, only the smallest action of `rel(a, x, q)` (the action
/// variable's bits are decided from the most significant down, preferring 0).
pub(crate) fn pick_min(bm: &BddManager, rel: &Bdd, action_bits_msb_first: &[u32]) -> Result<Bdd, DdError> {
    let mut r = rel.clone();
    for &b in action_bits_msb_first {
        let bv = bm.var(b)?;
        let zero_side = r.and_not(&bv)?;
        let has_zero = zero_side.exists(&bm.cube(&[b])?)?;
        r = zero_side.or(&r.and(&bv)?.and_not(&has_zero)?)?;
    }
    Ok(r)
}

/// The optimal progressing policy.
#[allow(clippy::too_many_arguments)]
pub(crate) fn extract(
    bm: &BddManager,
    p: &SymbolicProduct,
    st: &Stepper,
    sp: &Spaces,
    prob0: &Bdd,
    prob1: &Bdd,
    attractor: &Bdd,
    values: &Add,
    tol: f64,
    action_bits_msb_first: &[u32],
    ck: &mut Checkpoint,
    progress: &dyn Progress,
) -> Result<Bdd, SymbolicError> {
    let e = |x| SymbolicError::Dd { phase: "policy", source: x };
    let maybe = p.reach.and_not(prob0).and_then(|m| m.and_not(prob1)).map_err(e)?;
    let q = st.q(values).map_err(e)?;
    let best = q.max_abstract(&st.action_vars).map_err(e)?;
    let optimal = q.minus(&best).and_then(|d| d.to_bdd(bm, |x| x >= -tol)).and_then(|o| o.and(&p.enabled)).and_then(|o| o.and(&maybe)).map_err(e)?;
    let mut ranked = p.target.or(prob1).map_err(e)?;
    let mut choice = attractor.clone();
    let mut i = 0;
    loop {
        let cand = some_in(p, sp, &ranked).and_then(|s| s.and(&optimal)).and_then(|c| c.and_not(&ranked)).map_err(e)?;
        let new = cand.exists(&sp.action).map_err(e)?;
        if new.is_false() {
            break;
        }
        choice = choice.or(&cand).map_err(e)?;
        ranked = ranked.or(&new).map_err(e)?;
        i += 1;
        progress.tick(i, None);
        ck.check()?;
    }
    // Should rounding leave a positive state unranked, it takes an optimal action; prob0
    // states take any enabled action.
    let rest = maybe.and_not(&ranked).map_err(e)?;
    choice = choice.or(&optimal.and(&rest).map_err(e)?).map_err(e)?;
    choice = choice.or(&p.enabled.and(prob0).map_err(e)?).map_err(e)?;
    pick_min(bm, &choice, action_bits_msb_first).map_err(e)
}
