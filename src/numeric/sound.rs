//! Sound interval iteration in topological order.
//!
//! The states are split into strongly connected components and solved sinks first, each
//! block once its successors are final: a block of one state without a self-loop is one
//! exact Bellman update of both bounds; a larger block is swept Gauss-Seidel style by
//! interval iteration (a lower bound rising from 0 and an upper bound falling from 1
//! together) or by optimistic value iteration (the lower bound first, then a guessed upper
//! bound proven inductive). Upper bounds do not converge inside end components (staying
//! forever has 1 as a fixpoint), so the maximal end components are collapsed first
//! ([`System::quotient`]; Haddad and Monmege 2018, Hartmanns and Kaminski 2020).
//!
//! Precision: a block's gap cannot end below the largest gap it inherits from its
//! successors, and adds at most its own tolerance to it. Each block that needs sweeps
//! stops at its inherited gap plus `2 epsilon / L`, where `L` is the longest chain of such
//! blocks, so every state ends with `upper - lower <= 2 epsilon`; a final check over all
//! states enforces the configured stopping rule (absolute or relative) with further
//! sweeps if it is not met.

use super::graph::{maximal_end_components, sccs};
use super::{NumericError, Solution, System};
use crate::config::{Limits, SolveConfig, SoundMethod, Stopping};
use crate::progress::Progress;

/// The blocks of a system in the order they are solved, each with its end components.
pub struct Blocks {
    /// States of each block, in the order they are swept.
    pub blocks: Vec<Vec<u32>>,
    /// Whether a block needs sweeps (more than one state, or a self-loop).
    pub cyclic: Vec<bool>,
    /// The block of each state.
    pub block_of: Vec<u32>,
    /// The longest chain of cyclic blocks.
    pub chain: usize,
}

impl Blocks {
    /// The strongly connected components of `sys` (sinks first), or one block of every
    /// state when `topological` is off. `sys` should have no end components (see
    /// [`System::quotient`]).
    pub fn new(sys: &System, topological: bool) -> Blocks {
        let n = sys.num_states();
        let blocks: Vec<Vec<u32>> = if topological {
            sccs(n, &|_| true, &|s, out| sys.successors(s, out))
        } else if n == 0 {
            Vec::new()
        } else {
            vec![(0..n as u32).collect()]
        };
        let mut block_of = vec![0u32; n];
        for (i, b) in blocks.iter().enumerate() {
            for &s in b {
                block_of[s as usize] = i as u32;
            }
        }
        let mut buf = Vec::new();
        let cyclic: Vec<bool> = blocks
            .iter()
            .map(|b| {
                b.len() > 1 || {
                    buf.clear();
                    sys.successors(b[0] as usize, &mut buf);
                    buf.contains(&b[0])
                }
            })
            .collect();
        // Inside a cyclic block, sweep the states closest to its exits first (breadth-first
        // backwards from the states with mass leaving the block), so that one Gauss-Seidel
        // sweep carries values along a whole chain instead of one step of it.
        let mut blocks = blocks;
        let mut pred_start = vec![0usize; n + 1];
        let mut edges: Vec<(u32, u32)> = Vec::new();
        for s in 0..n {
            buf.clear();
            sys.successors(s, &mut buf);
            edges.extend(
                buf.iter()
                    .filter(|&&t| block_of[t as usize] == block_of[s])
                    .map(|&t| (t, s as u32)),
            );
        }
        edges.sort_unstable();
        edges.dedup();
        for &(t, _) in &edges {
            pred_start[t as usize + 1] += 1;
        }
        for i in 0..n {
            pred_start[i + 1] += pred_start[i];
        }
        let mut seen = vec![false; n];
        for (i, b) in blocks.iter_mut().enumerate() {
            if !cyclic[i] {
                continue;
            }
            let mut order: Vec<u32> = b
                .iter()
                .copied()
                .filter(|&s| {
                    let s = s as usize;
                    buf.clear();
                    sys.successors(s, &mut buf);
                    sys.sh_const[s] > 0.0
                        || sys.sh_exit[s]
                        || sys
                            .choices(s)
                            .any(|c| sys.own_const[c] > 0.0 || sys.own_exit[c])
                        || buf.iter().any(|&t| block_of[t as usize] as usize != i)
                })
                .collect();
            for &s in &order {
                seen[s as usize] = true;
            }
            let mut k = 0;
            while k < order.len() {
                let t = order[k] as usize;
                k += 1;
                for &(_, s) in &edges[pred_start[t]..pred_start[t + 1]] {
                    if !seen[s as usize] {
                        seen[s as usize] = true;
                        order.push(s);
                    }
                }
            }
            // States that reach no exit inside the block (none in a maybe region) go last.
            order.extend(b.iter().copied().filter(|&s| !seen[s as usize]));
            *b = order;
        }
        // Longest chain of cyclic blocks: successors' blocks come first.
        let mut chain = vec![0usize; blocks.len()];
        for (i, b) in blocks.iter().enumerate() {
            let mut best = 0;
            for &s in b {
                buf.clear();
                sys.successors(s as usize, &mut buf);
                for &t in &buf {
                    let j = block_of[t as usize] as usize;
                    if j != i {
                        best = best.max(chain[j]);
                    }
                }
            }
            chain[i] = best + usize::from(cyclic[i]);
        }
        Blocks {
            chain: chain.into_iter().max().unwrap_or(0).max(1),
            blocks,
            cyclic,
            block_of,
        }
    }
}

pub(super) fn gap(lo: f64, hi: f64, stopping: Stopping) -> f64 {
    let d = (hi - lo).max(0.0);
    match stopping {
        Stopping::Absolute => d,
        Stopping::Relative => {
            if hi > 0.0 {
                d / hi
            } else {
                d
            }
        }
    }
}

/// Rounding slack of the inductivity check: a Bellman update may exceed the bound it
/// came from by this much and still count as not rising (doubles carry ~16 digits).
const SLACK: f64 = 1.0 / (1u64 << 50) as f64;

/// The largest block `auto` hands to policy iteration: elimination's fill-in grows with
/// the block, and past this size it rarely pays (measured in docs/RESULTS.md).
pub const PI_MAX_STATES: usize = 500_000;

/// One cyclic block being solved: its states, end components and stopping target.
struct Block<'a> {
    sys: &'a System,
    states: &'a [u32],
    stopping: Stopping,
    /// The gap the block inherits from its successors.
    inherited: f64,
    /// The gap the block may add.
    tol: f64,
}

/// Counts sweeps and enforces the iteration bound and the deadline. The bound
/// (`--max-iterations`) applies to the sweeps since `block_start`: each strongly connected
/// block of a topological solve gets the whole bound (a model of many small blocks, such
/// as the `subgoals` family's 65,535 at N = 16, needs more sweeps in all than any one block).
pub(super) struct Budget<'a> {
    pub(super) iterations: u64,
    /// The sweep count when the current block began.
    pub(super) block_start: u64,
    pub(super) cfg: &'a SolveConfig,
    pub(super) limits: &'a Limits,
    pub(super) progress: &'a dyn Progress,
}

impl Budget<'_> {
    /// Counts a sweep of the plain rule, whose residual `r` is a change, not a bound.
    pub(super) fn plain(&mut self, r: f64) -> Result<(), NumericError> {
        if self.iterations - self.block_start >= self.cfg.max_iterations {
            return Err(NumericError::Limit {
                limit: "--max-iterations",
                phase: "solve",
                detail: format!(
                    "not converged after {} iterations, residual {r:.3e} > epsilon {:.1e}",
                    self.iterations, self.cfg.epsilon
                ),
            });
        }
        if self.iterations.is_multiple_of(64) && self.limits.expired() {
            return Err(NumericError::Limit {
                limit: "--timeout",
                phase: "solve",
                detail: format!("{} iterations, residual {r:.3e}", self.iterations),
            });
        }
        self.iterations += 1;
        if self.iterations.is_multiple_of(16) {
            self.progress.tick(self.iterations, Some(r));
        }
        Ok(())
    }

    pub(super) fn sweep(&mut self, g: f64) -> Result<(), NumericError> {
        self.iterations += 1;
        if self.iterations.is_multiple_of(16) {
            self.progress.tick(self.iterations, Some(g));
        }
        if self.iterations - self.block_start >= self.cfg.max_iterations {
            return Err(NumericError::Limit {
                limit: "--max-iterations",
                phase: "solve (sound)",
                detail: format!(
                    "{} sweeps, the last one's change or bound gap {g:.3e}",
                    self.iterations
                ),
            });
        }
        if self.limits.expired() {
            return Err(NumericError::Limit {
                limit: "--timeout",
                phase: "solve (sound)",
                detail: format!(
                    "{} sweeps, the last one's change or bound gap {g:.3e}",
                    self.iterations
                ),
            });
        }
        Ok(())
    }
}

impl Block<'_> {
    fn gap(&self, lo: &[f64], hi: &[f64]) -> f64 {
        self.states
            .iter()
            .map(|&s| gap(lo[s as usize], hi[s as usize], self.stopping))
            .fold(0.0, f64::max)
    }

    fn done(&self, lo: &[f64], hi: &[f64]) -> bool {
        self.gap(lo, hi) <= self.inherited + self.tol
    }

    /// Interval iteration: both bounds swept together.
    fn interval(
        &self,
        lo: &mut [f64],
        hi: &mut [f64],
        budget: &mut Budget<'_>,
    ) -> Result<(), NumericError> {
        let sys = self.sys;
        loop {
            for &s in self.states {
                let s = s as usize;
                lo[s] = lo[s].max(sys.bellman(s, lo));
                hi[s] = hi[s].min(sys.bellman(s, hi));
            }
            let g = self.gap(lo, hi);
            if g <= self.inherited + self.tol {
                return Ok(());
            }
            budget.sweep(g)?;
        }
    }

    /// Optimistic value iteration (Hartmanns and Kaminski, CAV 2020): sweep the lower
    /// bound until it changes by less than a threshold, guess an upper bound just above
    /// it, and verify the guess: a sweep in which no state's Bellman update rises above
    /// its guess proves the guess inductive (`B(u) <= u`), hence above the least fixpoint,
    /// which is the value. A failed guess halves the threshold and goes on from the
    /// lower bound reached.
    fn optimistic(
        &self,
        lo: &mut [f64],
        hi: &mut [f64],
        budget: &mut Budget<'_>,
        switch: bool,
    ) -> Result<(), NumericError> {
        let sys = self.sys;
        let mut switch = switch;
        let mut threshold = self.tol / 2.0;
        let mut u = vec![0.0; self.states.len()];
        loop {
            // Lower phase.
            let mut sweeps = 0u64;
            loop {
                let mut change: f64 = 0.0;
                for &s in self.states {
                    let s = s as usize;
                    let v = lo[s].max(sys.bellman(s, lo));
                    change = change.max(gap(lo[s], v, self.stopping));
                    lo[s] = v;
                }
                sweeps += 1;
                budget.sweep(change)?;
                if change < threshold {
                    break;
                }
                if switch && sweeps == 64 && self.states.len() <= PI_MAX_STATES {
                    switch = false;
                    if self.policy_iteration(lo, hi, budget)? && self.done(lo, hi) {
                        return Ok(());
                    }
                }
            }
            // The guess, within the known upper bounds.
            for (i, &s) in self.states.iter().enumerate() {
                let s = s as usize;
                let off = self.inherited + self.tol / 2.0;
                let up = match self.stopping {
                    Stopping::Absolute => lo[s] + off,
                    Stopping::Relative => lo[s] * (1.0 + off),
                };
                u[i] = up.min(hi[s]);
            }
            // Verification phase, Gauss-Seidel on the guess (kept in `hi`'s slots).
            let saved: Vec<f64> = self.states.iter().map(|&s| hi[s as usize]).collect();
            for (i, &s) in self.states.iter().enumerate() {
                hi[s as usize] = u[i];
            }
            let mut verified = false;
            for _ in 0..sweeps + 8 {
                let (mut rose, mut crossed) = (false, false);
                for (i, &s) in self.states.iter().enumerate() {
                    let s = s as usize;
                    lo[s] = lo[s].max(sys.bellman(s, lo));
                    let b = sys.bellman(s, hi);
                    if b <= hi[s] + SLACK {
                        hi[s] = hi[s].min(b);
                    } else {
                        rose = true;
                        hi[s] = b.min(saved[i]);
                    }
                    crossed |= hi[s] < lo[s];
                }
                budget.sweep(self.gap(lo, hi))?;
                if !rose {
                    verified = true;
                    break;
                }
                if crossed {
                    break;
                }
            }
            if verified {
                if self.done(lo, hi) {
                    return Ok(());
                }
            } else {
                for (i, &s) in self.states.iter().enumerate() {
                    hi[s as usize] = saved[i];
                }
            }
            threshold /= 2.0;
        }
    }
}

impl Block<'_> {
    /// Policy iteration with exact evaluation (state elimination, [`super::linear`]): a
    /// policy greedy for the current lower bounds, its chain solved exactly, improved
    /// until no choice is better; then bounds just below and above its values, each
    /// proven by one Gauss-Seidel sweep (`B(l) >= l` and `B(u) <= u`, which in a system
    /// without end components bound the unique fixpoint from below and above). Returns
    /// whether the bounds were proven; when elimination grows past its fill bound or a
    /// check fails, the bounds are left as they were.
    fn policy_iteration(
        &self,
        lo: &mut [f64],
        hi: &mut [f64],
        budget: &mut Budget<'_>,
    ) -> Result<bool, NumericError> {
        let sys = self.sys;
        let local: rustc_hash::FxHashMap<u32, u32> = self
            .states
            .iter()
            .enumerate()
            .map(|(i, &s)| (s, i as u32))
            .collect();
        let mut w = lo.to_vec();
        let best = |w: &[f64], s: usize, keep: Option<usize>| -> usize {
            let mut choice = keep.unwrap_or_else(|| sys.choices(s).start);
            let mut val = sys.own_value(choice, w);
            for c in sys.choices(s) {
                let q = sys.own_value(c, w);
                if q > val + 4.0 * SLACK {
                    choice = c;
                    val = q;
                }
            }
            choice
        };
        let mut policy: Vec<usize> = self
            .states
            .iter()
            .map(|&s| best(&w, s as usize, None))
            .collect();
        let budget_entries = 8 * self
            .states
            .iter()
            .map(|&s| sys.sh_start[s as usize + 1] - sys.sh_start[s as usize] + 4)
            .sum::<usize>()
            + (1 << 18);
        // The second column: the expected steps before the chain leaves the block, which
        // scales the offsets of the bounds below.
        let mut steps = vec![0.0; self.states.len()];
        for _round in 0..64 {
            let mut rows = Vec::with_capacity(self.states.len());
            let mut b = Vec::with_capacity(self.states.len());
            for (i, &s) in self.states.iter().enumerate() {
                let (s, c) = (s as usize, policy[i]);
                let mut row = Vec::new();
                let mut k = sys.sh_const[s] + sys.own_const[c];
                for (t, p) in sys.shared(s).chain(sys.own.entries(c)) {
                    match local.get(&(t as u32)) {
                        Some(&j) => row.push((j, p)),
                        None => k += p * lo[t],
                    }
                }
                rows.push(row);
                b.push([k, 1.0]);
            }
            let Some(v) =
                super::linear::solve_chain(rows, b, budget_entries, &budget.limits.stop())
            else {
                return Ok(false);
            };
            for (i, &s) in self.states.iter().enumerate() {
                w[s as usize] = v[i][0];
                steps[i] = v[i][1];
            }
            budget.sweep(f64::NAN)?;
            let mut changed = false;
            for (i, &s) in self.states.iter().enumerate() {
                let c = best(&w, s as usize, Some(policy[i]));
                changed |= c != policy[i];
                policy[i] = c;
            }
            if !changed {
                break;
            }
        }
        // Candidate bounds `w -/+ z` around the last policy's values, each proven by one
        // Gauss-Seidel sweep (`B(l) >= l`, `B(u) <= u`). A constant offset `z` proves
        // nothing where the chain leaves the block slowly (a state's update gains only the
        // small exit mass times `z`, less than the rounding of `w`), so `z` grows with the
        // expected steps `y` before leaving: `z = r y` with `(I - A) y = 1` gives
        // `(I - A) z = r`, room for a Bellman residual `r` of `w` at every state. `r`
        // starts from the measured residual and grows while `z` stays within the block's
        // tolerance; past it, the constant offset is the last try.
        let saved: Vec<(f64, f64)> = self
            .states
            .iter()
            .map(|&s| (lo[s as usize], hi[s as usize]))
            .collect();
        let residual = self
            .states
            .iter()
            .map(|&s| (sys.bellman(s as usize, &w) - w[s as usize]).abs())
            .fold(0.0, f64::max)
            .max(SLACK);
        let longest = steps.iter().copied().fold(1.0, f64::max);
        let mut offsets: Vec<Vec<f64>> = [2.0, 64.0, 2048.0]
            .iter()
            .map(|f| f * residual)
            .filter(|r| r * longest <= self.tol / 4.0)
            .map(|r| steps.iter().map(|y| r * y.max(1.0)).collect())
            .collect();
        offsets.push(vec![self.tol / 4.0; self.states.len()]);
        for z in offsets {
            for (i, &s) in self.states.iter().enumerate() {
                let s = s as usize;
                lo[s] = saved[i].0.max(w[s] - z[i]).min(saved[i].1);
                hi[s] = saved[i].1.min(w[s] + self.inherited + z[i]).max(lo[s]);
            }
            let mut proven = true;
            for &s in self.states {
                let s = s as usize;
                let l = sys.bellman(s, lo);
                let u = sys.bellman(s, hi);
                proven &= l + SLACK >= lo[s] && u <= hi[s] + SLACK;
                lo[s] = lo[s].max(l);
                hi[s] = hi[s].min(u);
            }
            budget.sweep(self.gap(lo, hi))?;
            if proven {
                return Ok(true);
            }
        }
        for (i, &s) in self.states.iter().enumerate() {
            (lo[s as usize], hi[s as usize]) = saved[i];
        }
        Ok(false)
    }
}

/// Sound bounds on `sys` by the configured method (interval iteration or optimistic
/// value iteration) in topological order: `upper - lower <= 2 epsilon` everywhere (or
/// relative to the upper bound with `--relative`).
///
/// # Errors
/// [`NumericError::Limit`] on the iteration bound or the deadline.
pub fn solve(
    sys: &System,
    cfg: &SolveConfig,
    limits: &Limits,
    progress: &dyn Progress,
) -> Result<Solution, NumericError> {
    let full = sys;
    let ecs = maximal_end_components(full, &vec![true; full.num_states()]);
    let (quotient, map) = full.quotient(&ecs);
    let sys = &quotient;
    let n = sys.num_states();
    let blocks = Blocks::new(sys, cfg.topological);
    let mut lo = vec![0.0; n];
    let mut hi = vec![1.0; n];
    let tol = 2.0 * cfg.epsilon / blocks.chain as f64;
    let mut budget = Budget {
        iterations: 0,
        block_start: 0,
        cfg,
        limits,
        progress,
    };
    let mut buf = Vec::new();
    for (i, states) in blocks.blocks.iter().enumerate() {
        if !blocks.cyclic[i] {
            let s = states[0] as usize;
            lo[s] = sys.bellman(s, &lo);
            hi[s] = sys.bellman(s, &hi).min(1.0);
            continue;
        }
        // The largest gap the block inherits.
        let mut inherited: f64 = 0.0;
        for &s in states {
            buf.clear();
            sys.successors(s as usize, &mut buf);
            for &t in &buf {
                if blocks.block_of[t as usize] as usize != i {
                    inherited = inherited.max(gap(lo[t as usize], hi[t as usize], cfg.stopping));
                }
            }
        }
        let block = Block {
            sys,
            states,
            stopping: cfg.stopping,
            inherited,
            tol,
        };
        budget.block_start = budget.iterations;
        match cfg.sound_method {
            SoundMethod::Interval => block.interval(&mut lo, &mut hi, &mut budget)?,
            SoundMethod::Optimistic => block.optimistic(&mut lo, &mut hi, &mut budget, false)?,
            SoundMethod::Auto => block.optimistic(&mut lo, &mut hi, &mut budget, true)?,
            SoundMethod::Policy => {
                if !(block.policy_iteration(&mut lo, &mut hi, &mut budget)? && block.done(&lo, &hi))
                {
                    block.optimistic(&mut lo, &mut hi, &mut budget, false)?
                }
            }
        }
    }
    // The configured rule over all states; interval sweeps over everything until it holds.
    let order: Vec<u32> = blocks.blocks.iter().flatten().copied().collect();
    let everything = Block {
        sys,
        states: &order,
        stopping: cfg.stopping,
        inherited: 0.0,
        tol: 2.0 * cfg.epsilon,
    };
    if !everything.done(&lo, &hi) {
        budget.block_start = budget.iterations;
        everything.interval(&mut lo, &mut hi, &mut budget)?;
    }
    progress.finish();
    let name = match cfg.sound_method {
        SoundMethod::Interval => "interval iteration",
        SoundMethod::Optimistic => "optimistic value iteration",
        SoundMethod::Auto => "optimistic value iteration with policy iteration on slow blocks",
        SoundMethod::Policy => "policy iteration with exact evaluation (state elimination)",
    };
    let back = |x: &[f64]| -> Vec<f64> { map.iter().map(|&q| x[q as usize]).collect() };
    Ok(Solution {
        residual: (0..n).map(|s| (hi[s] - lo[s]).max(0.0)).fold(0.0, f64::max),
        lower: back(&lo),
        upper: Some(back(&hi)),
        iterations: budget.iterations,
        blocks: blocks.blocks.len(),
        end_components: ecs.len(),
        method: format!(
            "{name} (Gauss-Seidel{}, end components collapsed)",
            if cfg.topological {
                ", topological order"
            } else {
                ""
            }
        ),
    })
}
