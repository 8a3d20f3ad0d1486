//! Value iteration on ADDs: one step is a relabel of the value vector to next-state
//! variables, the fused matrix-vector product with the transition ADD, and the maximum
//! over the action variables.

use super::precompute::Spaces;
use super::product::Matrices;
use super::{Checkpoint, SymbolicError};
use crate::dd::{Add, Bdd};
use crate::encoding::{Copy, Layout};
use crate::numeric::Stopping;

/// What value iteration computed and how it ended.
pub(crate) struct SymbolicVi {
    /// The value of every product state (current variables).
    pub values: Add,
    /// Iterations done.
    pub iterations: u64,
    /// The last largest change.
    pub residual: f64,
}

/// The matrices restricted to `rows` and the per-step pieces.
pub(crate) struct Stepper {
    /// Robot part of the product, rows restricted.
    robot: Add,
    /// Human part of the product (no action variables), rows restricted.
    human: Add,
    /// Enabled `(a, x, q)` as 0/1, rows restricted.
    enabled: Add,
    next_vars: Vec<u32>,
    to_next: Vec<(u32, u32)>,
    /// The action variables.
    pub action_vars: Vec<u32>,
}

impl Stepper {
    pub fn new(
        mx: &Matrices,
        lay: &Layout,
        rows: &Bdd,
        am: &crate::dd::AddManager,
        sp: &Spaces,
    ) -> Result<Self, crate::dd::DdError> {
        let r = am.from_bdd(rows)?;
        let ps = lay.product_state();
        Ok(Stepper {
            robot: mx.robot.times(&r)?,
            human: mx.human.times(&r)?,
            enabled: mx.enabled01.times(&r)?,
            next_vars: lay.vars(&ps, Copy::Next),
            to_next: sp.to_next.clone(),
            action_vars: lay.vars(&[lay.action], Copy::Cur),
        })
    }

    /// `Q(a, x, q) = sum_{x', q'} T(a, x, q, x', q') v(x', q')`, computed as
    /// `robot (x) v + [enabled] (human (x) v)`: the human's part, the same for every
    /// action, is multiplied once.
    pub fn q(&self, v: &Add) -> Result<Add, crate::dd::DdError> {
        let vn = v.relabel(&self.to_next)?;
        let hv = self.human.matvec(&vn, &self.next_vars)?;
        self.robot
            .matvec(&vn, &self.next_vars)?
            .plus(&self.enabled.times(&hv)?)
    }

    /// `max_a Q(a, x, q)`.
    pub fn step(&self, v: &Add) -> Result<Add, crate::dd::DdError> {
        self.q(v)?.max_abstract(&self.action_vars)
    }
}

/// `Pmax` of reaching a target: `prob1` states 1, `prob0` states 0, the rest iterated from
/// 0 until the largest change is below epsilon.
pub(crate) fn value_iteration(
    inp: &super::Inputs<'_>,
    sp: &Spaces,
    ck: &mut Checkpoint,
) -> Result<SymbolicVi, SymbolicError> {
    let (p, lay, am, cfg, progress) = (inp.p, inp.lay, &inp.dd.am, inp.cfg, inp.progress);
    let (prob0, prob1) = (inp.zero, inp.one);
    let e = |x| ck.dd_at("solve", x);
    let maybe = p
        .reach
        .and_not(prob0)
        .and_then(|m| m.and_not(prob1))
        .map_err(e)?;
    let one = am.from_bdd(prob1).map_err(e)?;
    if maybe.is_false() {
        return Ok(SymbolicVi {
            values: one,
            iterations: 0,
            residual: 0.0,
        });
    }
    let st = Stepper::new(inp.mx().map_err(e)?, lay, &maybe, am, sp).map_err(e)?;
    let mut v = one.clone();
    let mut iterations = 0u64;
    let mut residual = f64::INFINITY;
    loop {
        if iterations >= cfg.max_iterations {
            return Err(SymbolicError::Limit {
                limit: "--max-iterations",
                phase: "solve",
                detail: format!("not converged after {iterations} iterations, residual {residual:.3e} > epsilon {:.1e}", cfg.epsilon),
            });
        }
        let nv = st
            .step(&v)
            .and_then(|x| x.plus(&one))
            .map_err(|x| ck.dd_at("solve", x))?;
        residual = nv.sup_norm(&v, cfg.stopping == Stopping::Relative);
        v = nv;
        iterations += 1;
        if iterations.is_multiple_of(8) {
            progress.tick(iterations, Some(residual));
        }
        ck.iteration()?;
        if residual < cfg.epsilon {
            break;
        }
    }
    Ok(SymbolicVi {
        values: v,
        iterations,
        residual,
    })
}

/// The best probability of reaching a target (`inp.one`) within `k` steps.
pub(crate) fn bounded(
    inp: &super::Inputs<'_>,
    sp: &Spaces,
    k: u64,
    ck: &mut Checkpoint,
) -> Result<SymbolicVi, SymbolicError> {
    let (p, lay, am, progress) = (inp.p, inp.lay, &inp.dd.am, inp.progress);
    let e = |x| ck.dd_at("solve", x);
    let rows = p
        .reach
        .and_not(inp.zero)
        .and_then(|m| m.and_not(inp.one))
        .map_err(e)?;
    let one = am.from_bdd(inp.one).map_err(e)?;
    let st = Stepper::new(inp.mx().map_err(e)?, lay, &rows, am, sp).map_err(e)?;
    let mut v = one.clone();
    let mut residual = 0.0;
    let mut done = 0;
    for i in 0..k {
        let nv = st
            .step(&v)
            .and_then(|x| x.plus(&one))
            .map_err(|x| ck.dd_at("solve", x))?;
        // The same diagram: the step changed nothing, nor will any later one (saturated,
        // see `numeric::plain::bounded`).
        let same = nv == v;
        residual = nv.sup_norm(&v, false);
        v = nv;
        progress.tick(i + 1, Some(residual));
        done = i + 1;
        if same {
            break;
        }
        ck.iteration()?;
    }
    Ok(SymbolicVi {
        values: v,
        iterations: done,
        residual,
    })
}
