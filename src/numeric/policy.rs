//! Policy improvement on a [`System`]: a policy's chain solved exactly (state
//! elimination), then every state switched to a strictly better choice, until none is.
//! Switching only on strict improvement never lowers a policy's value (an end component
//! of the new policy would need a state strictly below the average of its successors'
//! values at its own maximum), and the result is optimal when the evaluation is exact.
//! This turns an epsilon-greedy policy, which can lose far more than epsilon where value
//! iteration converges slowly, into an optimal one.

use super::graph::Rows;
use super::linear::solve_chain;
use super::{Class, NumericError, Sparse, System};

/// The largest block `auto` hands to policy iteration: elimination's fill-in grows with
/// the block, and past this size it rarely pays (measured in docs/RESULTS.md).
pub const PI_MAX_STATES: usize = 500_000;

/// The value of the policy `choice` (a choice of every state) on its chain, or `None`
/// when elimination fills in past its bound or the deadline passes. States whose chain never leaves the system
/// towards value 1 get 0.
pub fn evaluate(
    sys: &System,
    choice: &[usize],
    max_entries: usize,
    deadline: &crate::limits::Stop,
) -> Option<Vec<f64>> {
    let n = sys.num_states();
    // States that reach positive one-step mass through the chain.
    let pred = Rows::from_pairs(n, &|push| {
        for (s, &c) in choice.iter().enumerate() {
            for (t, _) in sys.shared(s).chain(sys.own.entries(c)) {
                push(t as u32, s as u32);
            }
        }
    });
    let mut good = vec![false; n];
    let mut stack = Vec::new();
    for (s, &c) in choice.iter().enumerate() {
        if sys.sh_const[s] + sys.own_const[c] > 0.0 {
            good[s] = true;
            stack.push(s);
        }
    }
    while let Some(t) = stack.pop() {
        for &s in pred.of(t) {
            if !good[s as usize] {
                good[s as usize] = true;
                stack.push(s as usize);
            }
        }
    }
    drop(pred);
    let mut local = vec![u32::MAX; n];
    let mut states = Vec::new();
    for s in 0..n {
        if good[s] {
            local[s] = states.len() as u32;
            states.push(s);
        }
    }
    let mut rows = Vec::with_capacity(states.len());
    let mut b = Vec::with_capacity(states.len());
    let mut exit = Vec::with_capacity(states.len());
    for &s in &states {
        let c = choice[s];
        b.push([sys.sh_const[s] + sys.own_const[c]]);
        exit.push(sys.exit_mass(s, c, &|t| good[t]));
        rows.push(
            sys.shared(s)
                .chain(sys.own.entries(c))
                .filter(|&(t, _)| good[t])
                .map(|(t, p)| (local[t], p))
                .collect(),
        );
    }
    let x = solve_chain(rows, exit, b, max_entries, deadline)?;
    let mut v = vec![0.0; n];
    for (i, &s) in states.iter().enumerate() {
        v[s] = x[i][0];
    }
    Some(v)
}

/// A policy greedy for the values `x` that makes progress: every state takes, among its
/// choices within `tol` of its best, one through which mass reaches a value-1 state
/// (breadth-first from the states that reach one in a step, over such choices), so that
/// ties cannot trap it in a loop; a state left unranked by rounding takes its best choice.
/// The twin of the explicit engine's extraction, on a system's numbering; the start of
/// [`improve`].
pub fn greedy(sys: &System, x: &[f64], tol: f64) -> Vec<usize> {
    let best = best_own(sys, x);
    greedy_among(sys, x, &|c, s| sys.own_value(c, x) >= best[s] - tol)
}

/// Each state's largest own-part value `own_value(c, x)` over its choices.
fn best_own(sys: &System, x: &[f64]) -> Vec<f64> {
    (0..sys.num_states())
        .map(|s| {
            sys.choices(s)
                .map(|c| sys.own_value(c, x))
                .fold(f64::NEG_INFINITY, f64::max)
        })
        .collect()
}

/// A policy that keeps the lower bounds `lo`: every state takes a choice `c` with
/// `Bellman_c(lo) >= lo` (the best one always counts, against rounding), preferring, as
/// [`greedy`] does, one through which mass reaches value 1 in the fewest hops. Where the
/// system has no end components, such a policy's value is at least `lo` (its operator,
/// iterated from `lo`, only rises towards its value), and the fewest hops keep it from
/// waiting where acting is just as good. `floor` is [`keeping_floor`]'s for `lo`.
pub fn keeping(sys: &System, lo: &[f64], floor: &[f64]) -> Vec<usize> {
    greedy_among(sys, lo, &|c, s| sys.own_value(c, lo) >= floor[s])
}

/// The own-part value a choice of each state needs to keep `lo` ([`keeping`]):
/// `lo - shared part`, or the best choice's when rounding puts that above it.
pub fn keeping_floor(sys: &System, lo: &[f64]) -> Vec<f64> {
    let best = best_own(sys, lo);
    (0..sys.num_states())
        .map(|s| best[s].min(lo[s] - sys.shared_value(s, lo)))
        .collect()
}

/// [`greedy`] with the admissible choices given: breadth-first from the states with an
/// admissible choice that reaches value 1 in a step, over admissible choices (through the
/// shared part, any choice's best), the rest their best choice for `x`.
fn greedy_among(sys: &System, x: &[f64], optimal: &dyn Fn(usize, usize) -> bool) -> Vec<usize> {
    let n = sys.num_states();
    // The two predecessor lists on two threads: each is a pass over all entries.
    let (sh_pred, own_pred) = std::thread::scope(|sc| {
        let own = sc.spawn(|| sys.own.predecessors());
        let sh = Rows::from_pairs(n, &|push| {
            for s in 0..n {
                for &t in &sys.sh_col[sys.sh_start[s]..sys.sh_start[s + 1]] {
                    push(t, s as u32);
                }
            }
        });
        (
            sh,
            own.join().expect("the predecessors' pass does not panic"),
        )
    });
    let owner = &own_pred.owner;
    let top = |s: usize| sys.best_choice(s, x);
    let mut choice: Vec<Option<usize>> = vec![None; n];
    let mut queue = std::collections::VecDeque::new();
    for (s, slot) in choice.iter_mut().enumerate() {
        let direct = sys
            .choices(s)
            .filter(|&c| optimal(c, s))
            .find(|&c| sys.sh_const[s] + sys.own_const[c] > 0.0);
        if let Some(c) = direct {
            *slot = Some(c);
            queue.push_back(s);
        }
    }
    while let Some(t) = queue.pop_front() {
        for &s in sh_pred.of(t) {
            let s = s as usize;
            if choice[s].is_none() {
                choice[s] = Some(top(s));
                queue.push_back(s);
            }
        }
        for &c in own_pred.of(t) {
            let (c, s) = (c as usize, owner[c as usize] as usize);
            if choice[s].is_none() && optimal(c, s) {
                choice[s] = Some(c);
                queue.push_back(s);
            }
        }
    }
    (0..n)
        .map(|s| choice[s].unwrap_or_else(|| top(s)))
        .collect()
}

/// The policy of a solution of `sys`: the one the sound solve read off its bounds
/// ([`super::Solution::choice`]), else (plain rule, streamed solver) greedy for the lower
/// bounds with progress through ties ([`greedy`]), made optimal by policy iteration where
/// elimination allows ([`improve`]).
pub fn optimal(
    sys: &System,
    sol: &super::Solution,
    tol: f64,
    deadline: &crate::limits::Stop,
) -> Vec<usize> {
    match &sol.choice {
        Some(c) => c.clone(),
        None => {
            let mut local = greedy(sys, &sol.lower, tol);
            let _ = improve(sys, &mut local, deadline);
            local
        }
    }
}

/// Improves `choice` in place by policy iteration (at most 32 evaluations, systems of at
/// most [`PI_MAX_STATES`] states); returns the values of the final policy, or
/// `None` (and `choice` as it was) when the system is larger, an evaluation fills in past
/// twice the system's entries, or the deadline passes.
pub fn improve(
    sys: &System,
    choice: &mut [usize],
    deadline: &crate::limits::Stop,
) -> Option<Vec<f64>> {
    if sys.num_states() > PI_MAX_STATES {
        return None;
    }
    let (rounds, max_entries) = (32, 2 * sys.num_entries() + (1 << 18));
    let start = choice.to_vec();
    let mut v = Vec::new();
    for _ in 0..rounds.max(1) {
        let Some(x) = evaluate(sys, choice, max_entries, deadline) else {
            choice.copy_from_slice(&start);
            return None;
        };
        v = x;
        let mut changed = false;
        for (s, chosen) in choice.iter_mut().enumerate() {
            let mut best = sys.own_value(*chosen, &v);
            for c in sys.choices(s) {
                let q = sys.own_value(c, &v);
                if q > best + 1e-12 {
                    best = q;
                    *chosen = c;
                    changed = true;
                }
            }
        }
        if !changed {
            break;
        }
    }
    Some(v)
}

/// Sound bounds on the probability that `policy` reaches a target from state `from`: its
/// Markov chain solved by the numeric core with the settings of `cfg` (sound, whatever
/// `cfg` says about the plain rule), the same code that computed `Pmax`.
///
/// # Errors
/// [`NumericError::Limit`] on the iteration bound or the deadline.
pub fn evaluate_chain(
    m: &Sparse,
    target: &[bool],
    policy: &[Option<u32>],
    from: usize,
    cfg: &crate::numeric::SolveConfig,
    limits: &crate::limits::Limits,
) -> Result<(f64, f64), NumericError> {
    let n = m.num_states();
    // Only the states the policy visits from `from`.
    let mut seen = vec![false; n];
    let mut stack = vec![from];
    seen[from] = true;
    while let Some(s) = stack.pop() {
        if let (false, Some(c)) = (target[s], policy[s]) {
            for (t, _) in m.entries(c as usize) {
                if !seen[t] {
                    seen[t] = true;
                    stack.push(t);
                }
            }
        }
    }
    let mut chain = Sparse::new();
    for s in 0..n {
        if let (true, false, Some(c)) = (seen[s], target[s], policy[s]) {
            for (t, p) in m.entries(c as usize).filter(|&(_, p)| p > 0.0) {
                chain.push_entry(t as u32, p);
            }
            chain.end_choice();
        }
        chain.end_state();
    }
    // The chain's qualitative precomputation (PRISM's for DTMCs, on its graph): value 0
    // where no target is reachable, value 1 where no such state is.
    let pred = chain.predecessors();
    let backwards = |from: Vec<bool>| {
        let mut mark = from;
        let mut stack: Vec<usize> = (0..n).filter(|&s| mark[s]).collect();
        while let Some(t) = stack.pop() {
            for &c in pred.of(t) {
                let u = pred.owner[c as usize] as usize;
                if !mark[u] {
                    mark[u] = true;
                    stack.push(u);
                }
            }
        }
        mark
    };
    let reaches = backwards((0..n).map(|s| seen[s] && target[s]).collect());
    let zero: Vec<bool> = (0..n).map(|s| !seen[s] || !reaches[s]).collect();
    let risky = backwards((0..n).map(|s| seen[s] && zero[s]).collect());
    let class = Class::of_states(
        n,
        |s| target[s] || (seen[s] && !risky[s]),
        |s| policy[s].is_none() || zero[s],
    );
    let sys = System::from_rows(&chain, &class);
    // A chain has one policy: policy iteration is one exact evaluation and its proof,
    // without the sweeps value iteration spends before a slow block switches to it; a
    // block whose elimination would fill in is iterated first (`SoundMethod::Policy`).
    let cfg = crate::numeric::SolveConfig {
        sound: true,
        horizon: None,
        sound_method: crate::numeric::SoundMethod::Policy,
        ..cfg.clone()
    };
    let sol = super::solve(&sys, &cfg, limits, &crate::progress::Silent)?;
    Ok(match class[from] {
        Class::One => (1.0, 1.0),
        Class::Zero => (0.0, 0.0),
        Class::Maybe(j) => (
            sol.lower[j as usize],
            sol.upper
                .as_ref()
                .map_or(sol.lower[j as usize], |u| u[j as usize]),
        ),
    })
}

#[cfg(test)]
mod chain_tests {
    use super::*;

    /// s0 moves to the target s1 or to the trap s2 (a self-loop) with 1/2 each; s3 moves
    /// to the target surely. The chain's precomputation decides s2 (0) and s3 (1); s0 is
    /// iterated to 1/2 (calling it 1 or 0 would be caught).
    #[test]
    fn the_chains_precomputation_decides_exactly_the_sure_states() {
        let mut m = Sparse::new();
        m.push_entry(1, 0.5);
        m.push_entry(2, 0.5);
        m.end_choice();
        m.end_state();
        m.end_state(); // s1: target
        m.push_entry(2, 1.0);
        m.end_choice();
        m.end_state();
        m.push_entry(1, 1.0);
        m.end_choice();
        m.end_state();
        let target = [false, true, false, false];
        let policy = [Some(0), None, Some(1), Some(2)];
        let cfg = crate::numeric::SolveConfig::default();
        let limits = crate::limits::Limits::default();
        let at = |s| evaluate_chain(&m, &target, &policy, s, &cfg, &limits).unwrap();
        let (lo, hi) = at(0);
        assert!(lo <= 0.5 && 0.5 <= hi && hi - lo <= 2e-6, "[{lo}, {hi}]");
        assert_eq!(at(2), (0.0, 0.0));
        assert_eq!(at(3), (1.0, 1.0));
        assert_eq!(at(1), (1.0, 1.0));
    }
}
