//! Symbolic reachability, the DFA encoded in decision-diagram variables, and the product
//! `MDP x DFA` (SPEC 5): `(x, q) --a--> (x', delta(q, L(x')))`, targets absorbing.

use super::model::{Dd, SymbolicMdp};
use super::{Checkpoint, SymbolicError};
use crate::dd::{Add, Bdd, Cube, DdError};
use crate::dfa::Dfa;
use crate::encoding::Copy;
use crate::progress::Progress;

/// The product, restricted to its reachable part.
pub struct SymbolicProduct {
    /// `T(a, x, q, x', q')`, rows only at reachable non-target states.
    pub trans: Add,
    /// Its robot part (rows as `trans`).
    pub robot: Add,
    /// Its human part, without action variables (rows as `trans`).
    pub human: Add,
    /// `(a, x, q)` with the action enabled, as a 0/1 ADD (rows as `trans`).
    pub enabled01: Add,
    /// Where `trans` is positive.
    pub trans01: Bdd,
    /// `(a, x, q)` pairs with some successor (the enabled actions).
    pub enabled: Bdd,
    /// Reachable MDP states.
    pub reach_mdp: Bdd,
    /// Reachable product states.
    pub reach: Bdd,
    /// The initial product state.
    pub initial: Bdd,
    /// Reachable target states.
    pub target: Bdd,
    /// Accepting DFA states (over the current DFA variable).
    pub accepting: Bdd,
}

/// Least fixpoint of `from` under the relation `rel(cur, next)`: the states reachable.
pub(crate) fn reachable(
    dd: &Dd,
    rel: &Bdd,
    from: &Bdd,
    cur_vars: &[u32],
    next_to_cur: &[(u32, u32)],
    ck: &mut Checkpoint,
    progress: &dyn Progress,
) -> Result<Bdd, SymbolicError> {
    let cube = dd.bm.cube(cur_vars).map_err(|e| ck.dd(e))?;
    let mut r = from.clone();
    let mut frontier = from.clone();
    let mut step = 0u64;
    loop {
        let img = frontier
            .and_exists(rel, &cube)
            .and_then(|i| i.relabel(next_to_cur))
            .map_err(|e| ck.dd(e))?;
        let new = img.and_not(&r).map_err(|e| ck.dd(e))?;
        if new.is_false() {
            return Ok(r);
        }
        r = r.or(&new).map_err(|e| ck.dd(e))?;
        frontier = new;
        step += 1;
        progress.tick(step, None);
        ck.check()?;
    }
}

fn guard_bdd(dd: &Dd, cubes: &[Cube], labels: &[Bdd]) -> Result<Bdd, DdError> {
    let mut g = dd.bm.f();
    for c in cubes {
        let mut t = dd.bm.t();
        for (j, l) in labels.iter().enumerate() {
            if c.pos >> j & 1 == 1 {
                t = t.and(l)?;
            } else if c.neg >> j & 1 == 1 {
                t = t.and_not(l)?;
            }
        }
        g = g.or(&t)?;
    }
    Ok(g)
}

/// The DFA as relations: `delta(q, x', q')` (the step on the next state's label, from
/// non-accepting `q` only: targets are absorbing) and `accepting(q)`.
pub(crate) fn dfa_relation(m: &SymbolicMdp, dfa: &Dfa) -> Result<(Bdd, Bdd), DdError> {
    let dd = &m.dd;
    let lay = &m.layout;
    let labels_next: Vec<Bdd> = m
        .labels
        .iter()
        .map(|l| l.relabel(&lay.cur_to_next(&lay.state)))
        .collect::<Result<_, _>>()?;
    let mut delta = dd.bm.f();
    let mut accepting = dd.bm.f();
    for q in 0..dfa.num_states() {
        let here = lay.cube(&dd.bm, lay.dfa, Copy::Cur, q as u64)?;
        if dfa.accepting[q] {
            accepting = accepting.or(&here)?;
            continue;
        }
        for edge in &dfa.edges[q] {
            let g = guard_bdd(dd, &edge.guard.disjoint_cubes(), &labels_next)?;
            let to = lay.cube(&dd.bm, lay.dfa, Copy::Next, edge.target as u64)?;
            delta = delta.or(&here.and(&g)?.and(&to)?)?;
        }
        dd.step()?;
    }
    Ok((delta, accepting))
}

/// Builds the reachable product of `m` with `dfa`; `q_init` is `delta(q0, L(s0))`.
pub(crate) fn build(
    m: &SymbolicMdp,
    dfa: &Dfa,
    q_init: usize,
    ck: &mut Checkpoint,
    progress: &dyn Progress,
) -> Result<SymbolicProduct, SymbolicError> {
    let dd = &m.dd;
    let lay = &m.layout;
    let st = lay.state.clone();
    let ps = lay.product_state();
    let action_cube = dd
        .bm
        .cube(&lay.vars(&[lay.action], Copy::Cur))
        .map_err(|e| ck.dd(e))?;
    // MDP reachability.
    ck.phase("reach", progress);
    let pos = m.trans.to_bdd(&dd.bm, |x| x > 0.0).map_err(|e| ck.dd(e))?;
    let rel = pos.exists(&action_cube).map_err(|e| ck.dd(e))?;
    let reach_mdp = reachable(
        dd,
        &rel,
        &m.initial,
        &lay.vars(&st, Copy::Cur),
        &lay.next_to_cur(&st),
        ck,
        progress,
    )?;
    drop(rel);
    drop(pos);
    // The DFA, reading the label of the next state.
    ck.phase("product", progress);
    let e = |r: Result<Bdd, DdError>, ck: &Checkpoint| r.map_err(|e| ck.dd(e));
    let (delta, accepting) = dfa_relation(m, dfa).map_err(|x| ck.dd(x))?;
    let restrict = e(reach_mdp.and(&delta), ck)?;
    let restrict01 = dd.am.from_bdd(&restrict).map_err(|x| ck.dd(x))?;
    let trans = m.trans.times(&restrict01).map_err(|x| ck.dd(x))?;
    ck.check()?;
    let initial = e(
        m.initial
            .and(&e(lay.cube(&dd.bm, lay.dfa, Copy::Cur, q_init as u64), ck)?),
        ck,
    )?;
    let pos = trans.to_bdd(&dd.bm, |x| x > 0.0).map_err(|x| ck.dd(x))?;
    let rel = e(pos.exists(&action_cube), ck)?;
    let reach = reachable(
        dd,
        &rel,
        &initial,
        &lay.vars(&ps, Copy::Cur),
        &lay.next_to_cur(&ps),
        ck,
        progress,
    )?;
    let reach01 = dd.am.from_bdd(&reach).map_err(|x| ck.dd(x))?;
    let trans = trans.times(&reach01).map_err(|x| ck.dd(x))?;
    let trans01 = e(pos.and(&reach), ck)?;
    let next_cube = e(dd.bm.cube(&lay.vars(&ps, Copy::Next)), ck)?;
    let enabled = e(trans01.exists(&next_cube), ck)?;
    let target = e(reach.and(&accepting), ck)?;
    let rows = restrict01.times(&reach01).map_err(|x| ck.dd(x))?;
    let robot = m.robot.times(&rows).map_err(|x| ck.dd(x))?;
    let human = m.human.times(&rows).map_err(|x| ck.dd(x))?;
    let enabled01 = dd
        .am
        .from_bdd(&e(
            m.enabled.and(&reach).and_then(|x| x.and_not(&accepting)),
            ck,
        )?)
        .map_err(|x| ck.dd(x))?;
    ck.check()?;
    Ok(SymbolicProduct {
        trans,
        robot,
        human,
        enabled01,
        trans01,
        enabled,
        reach_mdp,
        reach,
        initial,
        target,
        accepting,
    })
}
