//! Policies: extraction of an optimal memoryless policy that achieves the value, and its
//! evaluation on the induced Markov chain (the certificate check).

use super::{ExplicitError, Sparse};

/// A memoryless deterministic policy on a product: the chosen choice of every state
/// (`None` for targets, which are absorbing).
pub type Choices = Vec<Option<u32>>;

/// The undecided states' equation system, the numbering of the product's states into it,
/// and the lower bounds the numeric core found for it.
#[derive(Clone, Copy)]
pub struct Solved<'a> {
    /// The system of the undecided states.
    pub sys: &'a crate::numeric::System,
    /// Where each product state goes in it.
    pub class: &'a [crate::numeric::Class],
    /// The numeric core's solution of it (lower bounds and, from a sound solve, the
    /// policy).
    pub solution: &'a crate::numeric::Solution,
}

/// An optimal policy that makes progress. Value-1 states follow their almost-sure choice
/// (the `prob1e` attractor's, or [`fastest_almost_sure`]'s); `prob0` states take their
/// first choice; the undecided states (the rows of `sys`, in `class`'s numbering) take the
/// numeric core's policy ([`crate::numeric::policy::optimal`]: a sound solve's own, whose
/// value is at least its lower bounds; else greedy with progress through ties, made
/// optimal by policy iteration), the code the symbolic engine's sparse solver runs too.
pub fn extract(
    m: &Sparse,
    target: &[bool],
    attractor: &[Option<u32>],
    solved: Solved<'_>,
    tol: f64,
    deadline: &crate::limits::Stop,
) -> Choices {
    let Solved {
        sys,
        class,
        solution,
    } = solved;
    use crate::numeric::{policy, Class};
    let local = policy::optimal(sys, solution, tol, deadline);
    (0..m.num_states())
        .map(|s| match class[s] {
            _ if target[s] || m.choices(s).is_empty() => None,
            Class::Maybe(j) => {
                let j = j as usize;
                Some((m.choices(s).start + local[j] - sys.choices(j).start) as u32)
            }
            Class::One => attractor[s],
            Class::Zero => Some(m.choices(s).start as u32),
        })
        .collect()
}

/// The fastest almost-sure choice of every value-1 state: among its choices that stay in the
/// value-1 set (every successor has `Pmax` 1 or is a target), one minimising the expected
/// number of steps to a target. The expected times come from value iteration from 0 on this
/// stochastic shortest-path problem (Jacobi, as the symbolic twin does), to an absolute
/// change below `epsilon`; ties (within `epsilon`) go to the smallest choice. Other states
/// get `None`. Also returns the sweeps used.
///
/// # Errors
/// [`ExplicitError::Limit`] when `max_iterations` sweeps do not converge or the deadline
/// passes.
pub fn fastest_almost_sure(
    m: &Sparse,
    target: &[bool],
    prob1: &[bool],
    epsilon: f64,
    max_iterations: u64,
    deadline: &crate::limits::Stop,
) -> Result<(Choices, u64), ExplicitError> {
    let n = m.num_states();
    let region: Vec<usize> = (0..n).filter(|&s| prob1[s] && !target[s]).collect();
    let safe: Vec<Vec<usize>> = region
        .iter()
        .map(|&s| {
            m.choices(s)
                .filter(|&c| m.entries(c).all(|(t, _)| prob1[t] || target[t]))
                .collect()
        })
        .collect();
    let q = |c: usize, t: &[f64]| 1.0 + m.choice_value(c, t);
    let best = |i: usize, t: &[f64]| {
        safe[i]
            .iter()
            .map(|&c| q(c, t))
            .fold(f64::INFINITY, f64::min)
    };
    let mut t = vec![0.0; n];
    let mut sweeps = 0u64;
    loop {
        if sweeps >= max_iterations {
            return Err(ExplicitError::Limit {
                limit: "--max-iterations",
                phase: "policy",
                detail: format!("expected times not converged after {sweeps} sweeps"),
            });
        }
        if deadline.passed() {
            return Err(ExplicitError::Limit {
                limit: "--timeout",
                phase: "policy",
                detail: format!("{sweeps} sweeps of expected times"),
            });
        }
        let next: Vec<f64> = (0..region.len()).map(|i| best(i, &t)).collect();
        let mut change = 0.0f64;
        for (i, &s) in region.iter().enumerate() {
            change = change.max((next[i] - t[s]).abs());
            t[s] = next[i];
        }
        sweeps += 1;
        if change < epsilon {
            break;
        }
    }
    let mut choice: Choices = vec![None; n];
    for (i, &s) in region.iter().enumerate() {
        let b = best(i, &t);
        choice[s] = safe[i]
            .iter()
            .copied()
            .find(|&c| q(c, &t) <= b + epsilon)
            .map(|c| c as u32);
    }
    Ok((choice, sweeps))
}

/// The probability of reaching a target under a fixed policy, from every state reachable
/// from `from` under it.
#[derive(Clone, Debug)]
pub struct PolicyValue {
    /// Whether each state is reachable from `from` under the policy.
    pub reachable: Vec<bool>,
    /// The reachability probability of each reachable state (0 elsewhere).
    pub values: Vec<f64>,
    /// Gauss-Seidel sweeps used.
    pub iterations: u64,
}

/// Evaluates `policy` on the Markov chain it induces: graph analysis for the states that
/// reach a target with probability 0 or 1, then Gauss-Seidel on the rest (swept outwards
/// from the targets) to an absolute change below `1e-14`.
///
/// # Errors
/// [`ExplicitError::Limit`] when `max_iterations` sweeps do not reach that precision.
pub fn evaluate(
    m: &Sparse,
    target: &[bool],
    policy: &Choices,
    from: usize,
    max_iterations: u64,
) -> Result<PolicyValue, ExplicitError> {
    evaluate_until(
        m,
        target,
        policy,
        from,
        max_iterations,
        &crate::limits::Stop::default(),
    )
}

/// [`evaluate`] that also stops at a deadline.
///
/// # Errors
/// [`ExplicitError::Limit`] on the sweep bound or the deadline.
pub fn evaluate_until(
    m: &Sparse,
    target: &[bool],
    policy: &Choices,
    from: usize,
    max_iterations: u64,
    deadline: &crate::limits::Stop,
) -> Result<PolicyValue, ExplicitError> {
    let n = m.num_states();
    let mut reachable = vec![false; n];
    let mut stack = vec![from];
    reachable[from] = true;
    let mut order = Vec::new();
    while let Some(s) = stack.pop() {
        order.push(s);
        if let Some(c) = policy[s] {
            for (t, _) in m.entries(c as usize) {
                if !reachable[t] {
                    reachable[t] = true;
                    stack.push(t);
                }
            }
        }
    }
    // Backward reachability of the targets inside the chain.
    let mut pred: Vec<Vec<u32>> = vec![Vec::new(); n];
    for &s in &order {
        if let Some(c) = policy[s] {
            for (t, _) in m.entries(c as usize) {
                pred[t].push(s as u32);
            }
        }
    }
    // `can`: reaches a target; the sweep order is breadth-first backwards from the
    // targets, which lets Gauss-Seidel carry values outwards in one pass.
    let mut can = vec![false; n];
    let mut bfs: std::collections::VecDeque<usize> =
        order.iter().copied().filter(|&s| target[s]).collect();
    for &s in &bfs {
        can[s] = true;
    }
    let mut sweep = Vec::new();
    while let Some(t) = bfs.pop_front() {
        for &s in &pred[t] {
            if !can[s as usize] {
                can[s as usize] = true;
                sweep.push(s as usize);
                bfs.push_back(s as usize);
            }
        }
    }
    // `one`: cannot reach a state that cannot reach a target, so reaches one surely.
    let mut bad = vec![false; n];
    let mut st: Vec<usize> = order.iter().copied().filter(|&s| !can[s]).collect();
    for &s in &st {
        bad[s] = true;
    }
    while let Some(t) = st.pop() {
        for &s in &pred[t] {
            if !bad[s as usize] {
                bad[s as usize] = true;
                st.push(s as usize);
            }
        }
    }
    let mut x: Vec<f64> = (0..n)
        .map(|s| {
            if target[s] || (reachable[s] && can[s] && !bad[s]) {
                1.0
            } else {
                0.0
            }
        })
        .collect();
    let maybe: Vec<usize> = sweep.into_iter().filter(|&s| bad[s]).collect();
    let mut iterations = 0;
    loop {
        let mut residual: f64 = 0.0;
        for &s in &maybe {
            let v = policy[s]
                .map(|c| m.choice_value(c as usize, &x))
                .unwrap_or(0.0);
            residual = residual.max((v - x[s]).abs());
            x[s] = v;
        }
        iterations += 1;
        if residual < 1e-14 || maybe.is_empty() {
            break;
        }
        if iterations % 64 == 0 && deadline.passed() {
            return Err(ExplicitError::Limit {
                limit: "--timeout",
                phase: "policy evaluation",
                detail: format!("{iterations} sweeps"),
            });
        }
        if iterations >= max_iterations {
            return Err(ExplicitError::Limit {
                limit: "--max-iterations",
                phase: "policy evaluation",
                detail: format!("residual {residual:.3e} after {iterations} sweeps"),
            });
        }
    }
    for s in 0..n {
        if !reachable[s] {
            x[s] = 0.0;
        }
    }
    Ok(PolicyValue {
        reachable,
        values: x,
        iterations,
    })
}

/// Sound bounds on the probability that `policy` reaches a target from state `from`
/// ([`crate::numeric::policy::evaluate_chain`], the code that computed `Pmax`).
///
/// # Errors
/// [`ExplicitError::Limit`] on the iteration bound or the deadline.
pub fn evaluate_sound(
    m: &Sparse,
    target: &[bool],
    policy: &Choices,
    from: usize,
    cfg: &crate::numeric::SolveConfig,
    limits: &crate::limits::Limits,
) -> Result<(f64, f64), ExplicitError> {
    Ok(crate::numeric::policy::evaluate_chain(
        m, target, policy, from, cfg, limits,
    )?)
}
