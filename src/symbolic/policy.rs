//! The symbolic policy: a deterministic BDD `policy(a, x, q)` that achieves the value
//! (SPEC 5): value-1 states follow the `prob1e` attractor (or, with `--fastest`, the
//! choices of fewest expected steps); other positive states choose,
//! among the actions within `tol` of the best, one through which a target is reached
//! (breadth-first from the targets); ties are broken towards the smallest action number.

use super::precompute::{positive_attractor, surely_in, Spaces};
use super::value_iteration::Stepper;
use super::{Checkpoint, Inputs, SymbolicError};
use crate::dd::{Add, Bdd, BddManager, DdError};

/// Keeps, for every state, only the smallest action of `rel(a, x, q)` (the action
/// variable's bits are decided from the most significant down, preferring 0).
pub(crate) fn pick_min(
    bm: &BddManager,
    rel: &Bdd,
    action_bits_msb_first: &[u32],
) -> Result<Bdd, DdError> {
    let mut r = rel.clone();
    for &b in action_bits_msb_first {
        let bv = bm.var(b)?;
        let zero_side = r.and_not(&bv)?;
        let has_zero = zero_side.exists(&bm.cube(&[b])?)?;
        r = zero_side.or(&r.and(&bv)?.and_not(&has_zero)?)?;
    }
    Ok(r)
}

/// The fastest almost-sure choices `(a, x, q)` of the value-1 states, the twin of the
/// explicit engine's `fastest_almost_sure`: expected steps to a target by value iteration
/// from 0 (Jacobi) over the choices whose every successor stays in the value-1 set, to an
/// absolute change below `epsilon`; then the choices within `epsilon` of the fewest. Also
/// returns the iterations used.
pub(crate) fn fastest_almost_sure(
    inp: &Inputs<'_>,
    sp: &Spaces,
    ck: &mut Checkpoint,
) -> Result<(Bdd, u64), SymbolicError> {
    let (bm, am, p, lay, progress) = (&inp.dd.bm, &inp.dd.am, inp.p, inp.lay, inp.progress);
    let (prob1, epsilon, max_iterations) = (inp.one, inp.cfg.epsilon, inp.cfg.max_iterations);
    let e = |x| SymbolicError::Dd {
        phase: "policy",
        source: x,
    };
    let region = p
        .reach
        .and(prob1)
        .and_then(|r| r.and_not(&p.target))
        .map_err(e)?;
    let safe = prob1
        .or(&p.target)
        .and_then(|g| surely_in(p, &g))
        .and_then(|x| x.and(&region))
        .map_err(e)?;
    let st = Stepper::new(inp.mx().map_err(e)?, lay, &region, am, sp).map_err(e)?;
    let one = am.constant(1.0).map_err(e)?;
    let safe01 = am.from_bdd(&safe).map_err(e)?;
    // Choices that are not safe cost more than any expected time, so the minimum never
    // takes them (a finite constant: 0 times it stays 0).
    let penalty = safe
        .not()
        .and_then(|u| am.from_bdd(&u))
        .and_then(|u| u.scale(1e30))
        .map_err(e)?;
    let region01 = am.from_bdd(&region).map_err(e)?;
    let qm =
        |t: &Add| -> Result<Add, DdError> { st.q(t)?.plus(&one)?.times(&safe01)?.plus(&penalty) };
    let min_a = |x: &Add| -> Result<Add, DdError> {
        x.scale(-1.0)?.max_abstract(&st.action_vars)?.scale(-1.0)
    };
    let mut t = am.zero().map_err(e)?;
    let mut iterations = 0u64;
    loop {
        if iterations >= max_iterations {
            return Err(SymbolicError::Limit {
                limit: "--max-iterations",
                phase: "policy",
                detail: format!("expected times not converged after {iterations} iterations"),
            });
        }
        let nt = qm(&t)
            .and_then(|q| min_a(&q))
            .and_then(|m| m.times(&region01))
            .map_err(e)?;
        let residual = nt.sup_norm(&t, false);
        t = nt;
        iterations += 1;
        if iterations.is_multiple_of(8) {
            progress.tick(iterations, Some(residual));
        }
        ck.iteration()?;
        if residual < epsilon {
            break;
        }
    }
    let q = qm(&t).map_err(e)?;
    let best = min_a(&q).map_err(e)?;
    let choice = q
        .minus(&best)
        .and_then(|d| d.to_bdd(bm, |x| x <= epsilon))
        .and_then(|c| c.and(&safe))
        .map_err(e)?;
    Ok((choice, iterations))
}

/// The optimal progressing policy for the lower bounds `values` (undecided states: among
/// the actions within epsilon of the best, one through which a target is reached; value-1
/// states: their choice in `almost_sure`; value-0 states: any enabled action), ties to
/// the smallest action (bits `action_bits_msb_first`).
pub(crate) fn extract(
    inp: &Inputs<'_>,
    st: &Stepper,
    sp: &Spaces,
    almost_sure: &Bdd,
    values: &Add,
    action_bits_msb_first: &[u32],
    ck: &mut Checkpoint,
) -> Result<Bdd, SymbolicError> {
    let (bm, p, progress) = (&inp.dd.bm, inp.p, inp.progress);
    let (prob0, prob1, tol) = (inp.zero, inp.one, inp.cfg.epsilon.max(1e-12));
    let attractor = almost_sure;
    let e = |x| SymbolicError::Dd {
        phase: "policy",
        source: x,
    };
    let maybe = p
        .reach
        .and_not(prob0)
        .and_then(|m| m.and_not(prob1))
        .map_err(e)?;
    let q = st.q(values).map_err(e)?;
    let best = q.max_abstract(&st.action_vars).map_err(e)?;
    let optimal = q
        .minus(&best)
        .and_then(|d| d.to_bdd(bm, |x| x >= -tol))
        .and_then(|o| o.and(&p.enabled))
        .and_then(|o| o.and(&maybe))
        .map_err(e)?;
    let done = p.target.or(prob1).map_err(e)?;
    let (ranked, progressing) = positive_attractor(p, sp, &done, &optimal, "policy", ck, progress)?;
    let mut choice = attractor.or(&progressing).map_err(e)?;
    // Should rounding leave a positive state unranked, it takes an optimal action; prob0
    // states take any enabled action.
    let rest = maybe.and_not(&ranked).map_err(e)?;
    choice = choice.or(&optimal.and(&rest).map_err(e)?).map_err(e)?;
    choice = choice.or(&p.enabled.and(prob0).map_err(e)?).map_err(e)?;
    pick_min(bm, &choice, action_bits_msb_first).map_err(e)
}
