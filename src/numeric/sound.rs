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

use super::ddouble::DDouble;
use super::float::Float;
use super::graph::{maximal_end_components, sccs};
use super::qdouble::QDouble;
use super::{NumericError, Solution, System};
use crate::limits::Limits;
use crate::numeric::{SolveConfig, SoundMethod, Stopping};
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
        // Predecessors inside each block (a repeated edge is listed again, which the
        // search's `seen` absorbs).
        let preds = super::graph::Rows::from_pairs(n, &|push| {
            let mut buf = Vec::new();
            for s in 0..n {
                buf.clear();
                sys.successors(s, &mut buf);
                for &t in &buf {
                    if block_of[t as usize] == block_of[s] {
                        push(t, s as u32);
                    }
                }
            }
        });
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
                    sys.sh_exits(s)
                        || sys.choices(s).any(|c| sys.own_exits(c))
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
                for &s in preds.of(t) {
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

    /// Every state in sweep order: the blocks one after the other, each in its own order.
    pub fn order(&self) -> Vec<u32> {
        self.blocks.iter().flatten().copied().collect()
    }

    /// These blocks for the system renumbered by [`Blocks::order`]
    /// ([`System::renumbered`]): block `i` is the `i`-th range of consecutive numbers.
    pub fn in_sweep_order(&self) -> Blocks {
        let mut next = 0u32;
        let blocks: Vec<Vec<u32>> = self
            .blocks
            .iter()
            .map(|b| {
                next += b.len() as u32;
                (next - b.len() as u32..next).collect()
            })
            .collect();
        let mut block_of = vec![0u32; self.block_of.len()];
        for (i, b) in blocks.iter().enumerate() {
            for &s in b {
                block_of[s as usize] = i as u32;
            }
        }
        Blocks {
            blocks,
            cyclic: self.cyclic.clone(),
            block_of,
            chain: self.chain,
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

pub use super::policy::PI_MAX_STATES;

/// Sweeps of a block after which `auto` tries policy iteration.
const SLOW: u64 = 64;

/// How much fill-in and work state elimination may spend on a block before it gives up
/// ([`super::linear::Chain::new`]'s bound, in entries).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Effort {
    /// The block's own size (its entries and four a state): elimination that stays
    /// sparse (a tree-like or banded chain, where it costs a few sweeps) is the cheapest
    /// exact answer, and one that fills in is left to iteration at once. compound5's
    /// policy check: a block of 1,341 states gave up after 825 k row updates (21 ms) at the
    /// full bound, where value iteration needs 17 sweeps (0.9 ms).
    Sparse,
    /// Eight times the block's entries, at least 2^18: once iteration has crawled.
    Full,
}

/// Sweeps of a block after which interval and optimistic value iteration count as
/// stalled and try policy iteration (a block that leaves after millions of expected steps
/// would need that many sweeps; one that converges does so long before).
const STALLED: u64 = 256;

/// One cyclic block being solved: its states, end components and stopping target.
struct Block<'a> {
    sys: &'a System,
    /// The block's states: consecutive numbers (the system is numbered in sweep order,
    /// [`Blocks::in_sweep_order`]), so a state's local number is a subtraction.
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
    /// Blocks whose bounds policy iteration proved.
    pub(super) policy_blocks: usize,
    /// The sweep count when the current block began.
    pub(super) block_start: u64,
    /// The choices of the policies that policy iteration proved bounds for (state,
    /// choice): their values are at least the proven lower bounds.
    pub(super) proven: Vec<(u32, usize)>,
    pub(super) cfg: &'a SolveConfig,
    pub(super) limits: &'a Limits,
    pub(super) progress: &'a dyn Progress,
}

impl<'a> Budget<'a> {
    /// No sweeps yet.
    pub(super) fn new(
        cfg: &'a SolveConfig,
        limits: &'a Limits,
        progress: &'a dyn Progress,
    ) -> Budget<'a> {
        Budget {
            iterations: 0,
            block_start: 0,
            policy_blocks: 0,
            proven: Vec::new(),
            cfg,
            limits,
            progress,
        }
    }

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

    /// Interval iteration: both bounds swept together (policy iteration once they stall,
    /// see [`Block::unstall`]).
    fn interval(
        &self,
        lo: &mut [f64],
        hi: &mut [f64],
        budget: &mut Budget<'_>,
        mut switch: Option<u64>,
    ) -> Result<(), NumericError> {
        let sys = self.sys;
        loop {
            if self.unstall(lo, hi, budget, &mut switch)? {
                return Ok(());
            }
            for &s in self.states {
                let s = s as usize;
                let (l, u) = sys.bellman_out(s, lo, hi);
                lo[s] = lo[s].max(l);
                hi[s] = hi[s].min(u);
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
    ///
    /// Once the block has taken `switch` sweeps, policy iteration is tried instead
    /// ([`Block::unstall`]).
    fn optimistic(
        &self,
        lo: &mut [f64],
        hi: &mut [f64],
        budget: &mut Budget<'_>,
        switch: Option<u64>,
    ) -> Result<(), NumericError> {
        let sys = self.sys;
        let mut switch = switch;
        let mut threshold = self.tol / 2.0;
        let mut u = vec![0.0; self.states.len()];
        loop {
            // Lower phase.
            let mut sweeps = 0u64;
            loop {
                if self.unstall(lo, hi, budget, &mut switch)? {
                    return Ok(());
                }
                let mut change: f64 = 0.0;
                for &s in self.states {
                    let s = s as usize;
                    let v = lo[s].max(sys.bellman_below(s, lo));
                    change = change.max(gap(lo[s], v, self.stopping));
                    lo[s] = v;
                }
                sweeps += 1;
                budget.sweep(change)?;
                if change < threshold {
                    break;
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
                    let (bl, b) = sys.bellman_out(s, lo, hi);
                    lo[s] = lo[s].max(bl);
                    if b <= hi[s] {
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

/// The advantage `Q(c) - x_s` of the part of a row given by `entries`, `one` and `zero`
/// (its mass to states, to value 1 and to value 0) at the values `at` of the system's
/// states, in difference form: each entry times its successor's gap to `x_s`, never a
/// self-loop, so that a row's self-loop is what its other entries leave. Returns the sum
/// in `W`, the sum of its terms' magnitudes and the number of terms (for the
/// rounding bound). `one_at` is the value of the value-1 states (1 for probabilities, 0
/// for the expected steps before leaving).
fn advantage<W: Float>(
    s: usize,
    entries: impl Iterator<Item = (usize, f64)>,
    (one, zero): (f64, f64),
    (xs, one_at): (W, W),
    at: &dyn Fn(usize) -> W,
) -> (W, f64, usize) {
    let mut r = W::ZERO;
    let (mut mag, mut k) = (0.0, 2usize);
    // A term that is not exactly zero adds the least positive double to the magnitudes,
    // so that a product rounded to zero still counts; terms that are exactly zero are
    // exact (a state at its bound 1 with every successor at 1 has advantage exactly 0).
    let term = |p: f64, d: W| {
        if d.lead() == 0.0 || p == 0.0 {
            0.0
        } else {
            p * d.lead().abs() + f64::MIN_POSITIVE
        }
    };
    for (t, p) in entries {
        if t != s {
            let d = at(t) - xs;
            r = r.add_mul(p, d);
            mag += term(p, d);
            k += 1;
        }
    }
    let up = one_at - xs;
    r = r.add_mul(one, up) - xs * zero;
    (r, mag + term(one, up) + term(zero, xs), k)
}

/// The longest expected steps before leaving a block (at least 1).
fn longest<W: Float>(steps: &[W]) -> f64 {
    steps.iter().map(|y| y.lead()).fold(1.0, f64::max)
}

/// A bound on the rounding error of an [`advantage`] of `k` terms of magnitudes `mag`.
fn rounding<W: Float>(mag: f64, k: usize) -> f64 {
    (2 * k + 8) as f64 * W::REL * mag
}

/// The least improvement policy iteration switches for in double-double: a choice must
/// beat the current one by more than this (double-double rounding of advantages of
/// magnitude at most 1 is below).
const IMPROVEMENT: f64 = 1e-30;

/// [`IMPROVEMENT`] for the width `W` (scaled by its rounding).
fn improvement<W: Float>() -> f64 {
    IMPROVEMENT * (W::REL / <DDouble as Float>::REL)
}

/// `first`, or `then()` when `first` ended at the precision limit of a certificate.
fn or_on_precision(
    first: Result<bool, NumericError>,
    then: impl FnOnce() -> Result<bool, NumericError>,
) -> Result<bool, NumericError> {
    match first {
        Err(NumericError::Limit {
            limit: "precision", ..
        }) => then(),
        other => other,
    }
}

/// Policy iteration on a block's local states (`gain` need only tell the choices of a
/// state apart: what they share may be left out): `solve` evaluates a policy (`None` when it
/// cannot; its values and whatever else it computed), then each state switches to the
/// option of `options` whose `gain` beats its current choice's by more than `threshold`,
/// until none does (at most 64 rounds; `threshold` may depend on the evaluation). Returns
/// the last policy's evaluation.
fn iterate<W: Float, E>(
    policy: &mut [usize],
    options: &[Vec<usize>],
    threshold: impl Fn(&E) -> f64,
    budget: &mut Budget<'_>,
    mut solve: impl FnMut(&[usize]) -> Option<(Vec<W>, E)>,
    gain: impl Fn(usize, usize, &[W]) -> W,
) -> Result<Option<(Vec<W>, E)>, NumericError> {
    for _ in 0..64 {
        let Some((x, extra)) = solve(policy) else {
            return Ok(None);
        };
        budget.sweep(f64::NAN)?;
        let threshold = threshold(&extra);
        let mut changed = false;
        for (i, chosen) in policy.iter_mut().enumerate() {
            // One option (every state of a chain's): nothing to compare.
            if options[i].len() < 2 {
                continue;
            }
            let mut cur = gain(i, *chosen, &x);
            for &c in &options[i] {
                let g = gain(i, c, &x);
                if (g - cur).lead() > threshold {
                    *chosen = c;
                    cur = g;
                    changed = true;
                }
            }
        }
        if !changed {
            return Ok(Some((x, extra)));
        }
    }
    Ok(solve(policy))
}

/// A block's optimal policy as policy iteration found it: its choices and values (local
/// states) and the residual to leave room for.
struct Evaluated<'a, W> {
    policy: &'a [usize],
    w: &'a [W],
    r: f64,
}

impl Block<'_> {
    /// The local number of state `t` in the block (`None` outside it).
    fn local(&self, t: usize) -> Option<usize> {
        let first = *self.states.first()? as usize;
        t.checked_sub(first).filter(|&j| j < self.states.len())
    }

    /// The advantage of choice `c` of `s` at the values `x_s` and `at` (shared part and
    /// own part), with its rounding bound.
    fn choice_advantage<W: Float>(
        &self,
        s: usize,
        c: usize,
        xs: W,
        at: &dyn Fn(usize) -> W,
    ) -> (W, f64) {
        self.advantage_at(s, c, (xs, W::of(1.0)), at)
    }

    /// The shared part of state `s`'s advantage at `xs` and `at` ([`advantage`]).
    fn shared_part<W: Float>(
        &self,
        s: usize,
        xs: (W, W),
        at: &dyn Fn(usize) -> W,
    ) -> (W, f64, usize) {
        let sys = self.sys;
        advantage(s, sys.shared(s), (sys.sh_const[s], sys.sh_zero[s]), xs, at)
    }

    /// The own part of choice `c` of `s`'s advantage at `xs` and `at` ([`advantage`]).
    fn own_part<W: Float>(
        &self,
        s: usize,
        c: usize,
        xs: (W, W),
        at: &dyn Fn(usize) -> W,
    ) -> (W, f64, usize) {
        let sys = self.sys;
        advantage(
            s,
            sys.own.entries(c),
            (sys.own_const[c], sys.own_zero[c]),
            xs,
            at,
        )
    }

    /// The advantage of every choice of `s` at `xs` (value-1 states valued `xs.1`) and
    /// `at`, with its rounding bound, as [`Block::advantage_at`] gives it, the shared part
    /// summed once for all choices: `f(c, advantage, bound)`; stops at the first `false`
    /// and says whether every call returned `true`.
    fn every_advantage<W: Float>(
        &self,
        s: usize,
        xs: (W, W),
        at: &dyn Fn(usize) -> W,
        f: &mut dyn FnMut(usize, W, f64) -> bool,
    ) -> bool {
        let (a, m, k) = self.shared_part(s, xs, at);
        self.sys.choices(s).all(|c| {
            let (b, n, j) = self.own_part(s, c, xs, at);
            f(c, a + b, rounding::<W>(m + n, k + j))
        })
    }

    /// The own part of choice `c`'s advantage (what tells the choices of `s` apart: the
    /// shared part is the same for all), for policy improvement.
    fn own_advantage<W: Float>(
        &self,
        s: usize,
        c: usize,
        xs: (W, W),
        at: &dyn Fn(usize) -> W,
    ) -> W {
        self.own_part(s, c, xs, at).0
    }

    /// [`Block::choice_advantage`] with the value-1 states valued `xs.1`.
    fn advantage_at<W: Float>(
        &self,
        s: usize,
        c: usize,
        xs: (W, W),
        at: &dyn Fn(usize) -> W,
    ) -> (W, f64) {
        let (a, m, k) = self.shared_part(s, xs, at);
        let (b, n, j) = self.own_part(s, c, xs, at);
        (a + b, rounding::<W>(m + n, k + j))
    }

    /// Policy iteration with exact evaluation, certified in double-double, or in
    /// quad-double where double-double cannot reach the tolerance. A policy greedy
    /// for the current lower bounds, its chain solved by elimination without cancellation
    /// ([`super::linear::Chain`]) and refined to the width's precision, improved until no
    /// choice is better by more than [`improvement`]. Then bounds `w - z` and `w + z` (plus the
    /// inherited gap above) around its values `w`, with `z = f r y`: `y` the expected
    /// steps before the chain leaves the block, `r` the largest advantage of any choice
    /// at `w` (rounding included), so `(I - A) z = f r` leaves room for it at every state.
    /// Each bound is proven by checking every state's advantage in that width with its
    /// rounding bound (`B_policy(l) >= l`, and `B(u) <= u` over all choices, which in a
    /// block without end components bound the unique fixpoint), then rounded outward to
    /// `f64`. The certificate needs nothing of `f64` rounding: a block leaving after
    /// 1e14 expected steps is bounded as tightly as one leaving after ten. Returns whether
    /// the bounds were proven; when elimination grows past its fill bound or no offset
    /// fits the block's tolerance, the bounds are left as they were.
    fn policy_iteration(
        &self,
        lo: &mut [f64],
        hi: &mut [f64],
        budget: &mut Budget<'_>,
        effort: Effort,
    ) -> Result<bool, NumericError> {
        // A block leaving after more than about 1e20 expected steps (towers of 25 named
        // blocks with a safety clause under `class`) amplifies double-double's residuals
        // past the tolerance: the same certificate again in quad-double, at several times
        // the cost, only then.
        let first = self.policy_iteration_in::<DDouble>(lo, hi, budget, effort);
        or_on_precision(first, || {
            self.policy_iteration_in::<QDouble>(lo, hi, budget, effort)
        })
    }

    /// [`Block::policy_iteration`] in the width `W`.
    fn policy_iteration_in<W: Float>(
        &self,
        lo: &mut [f64],
        hi: &mut [f64],
        budget: &mut Budget<'_>,
        effort: Effort,
    ) -> Result<bool, NumericError> {
        // Improvements are first taken down to what the optimal chain's own offsets could
        // absorb; where the certificate needs the longest steps of the near-optimal choices
        // instead, they may need finer values: once more down to the width's rounding.
        let first = self.policy_iteration_to::<W>(lo, hi, budget, effort, false);
        or_on_precision(first, || {
            self.policy_iteration_to::<W>(lo, hi, budget, effort, true)
        })
    }

    /// [`Block::policy_iteration`], improving down to [`improvement`] when `finest`.
    fn policy_iteration_to<W: Float>(
        &self,
        lo: &mut [f64],
        hi: &mut [f64],
        budget: &mut Budget<'_>,
        effort: Effort,
        finest: bool,
    ) -> Result<bool, NumericError> {
        let sys = self.sys;
        if self
            .states
            .iter()
            .any(|&s| sys.choices(s as usize).is_empty())
        {
            return Ok(false);
        }
        let idx = |t: usize| self.local(t);
        let inside = |t: usize| idx(t).is_some();
        let m = self.states.len();
        let mut policy: Vec<usize> = self
            .states
            .iter()
            .map(|&s| sys.best_choice(s as usize, lo))
            .collect();
        let size = self
            .states
            .iter()
            .map(|&s| sys.sh_start[s as usize + 1] - sys.sh_start[s as usize] + 4)
            .sum::<usize>();
        let budget_entries = match effort {
            Effort::Sparse => size + (1 << 10),
            Effort::Full => 8 * size + (1 << 18),
        };
        let stop = budget.limits.stop();
        // The chain of a policy: its rows inside the block, exit masses, and the mass to
        // value 1 plus the lower bounds outside (the right-hand side of its values), or 1
        // everywhere for the expected steps (`ones`); solved to `target`, with the expected
        // steps as well when `steps`.
        let solve_for = |policy: &[usize], ones: bool, target: Option<f64>, steps: bool| {
            let mut rows = Vec::with_capacity(m);
            let mut exit = Vec::with_capacity(m);
            let mut b = Vec::with_capacity(m);
            for (i, &s) in self.states.iter().enumerate() {
                let (s, c) = (s as usize, policy[i]);
                let mut row = Vec::new();
                let mut k = W::of(sys.sh_const[s]) + W::of(sys.own_const[c]);
                for (t, p) in sys.shared(s).chain(sys.own.entries(c)) {
                    match idx(t) {
                        Some(j) => row.push((j as u32, p)),
                        None => k = k.add_mul(p, W::of(lo[t])),
                    }
                }
                rows.push(row);
                exit.push(sys.exit_mass(s, c, &inside));
                b.push(if ones { W::of(1.0) } else { k });
            }
            super::linear::solve_accurate(rows, exit, &b, target, steps, budget_entries, &stop)
        };
        let all: Vec<Vec<usize>> = self
            .states
            .iter()
            .map(|&s| sys.choices(s as usize).collect())
            .collect();
        // A switch must gain more than the certificate could absorb: the offsets leave room
        // for residuals up to `room / (4 longest)`, so gains below a sixteenth of that are
        // not worth another elimination (and below the width's rounding none is real).
        let room = 0.45 * self.tol;
        let worth = |steps: &Vec<W>| {
            if finest {
                improvement::<W>()
            } else {
                (room / (64.0 * longest(steps))).clamp(improvement::<W>(), 1e-12)
            }
        };
        let Some((w, own_steps)) = iterate(
            &mut policy,
            &all,
            worth,
            budget,
            |policy| solve_for(policy, false, None, true),
            |i, c, w| {
                let at = |t: usize| idx(t).map_or(W::of(lo[t]), |j| w[j]);
                self.own_advantage(self.states[i] as usize, c, (w[i], W::of(1.0)), &at)
            },
        )?
        else {
            return Ok(false);
        };
        // The residual to leave room for: the policy's advantage below 0 (lower bound)
        // and any choice's above 0 (upper bound), with their rounding.
        let at_lo = |t: usize| idx(t).map_or(W::of(lo[t]), |j| w[j]);
        let mut r: f64 = W::REL;
        for (i, &s) in self.states.iter().enumerate() {
            let s = s as usize;
            self.every_advantage(s, (w[i], W::of(1.0)), &at_lo, &mut |c, a, e| {
                if c == policy[i] {
                    r = r.max(e - a.lead());
                }
                r = r.max(a.lead() + e);
                true
            });
        }
        let precision = |longest: f64| NumericError::Limit {
            limit: "precision",
            phase: "solve (sound)",
            detail: format!(
                "a block of {m} states leaves after up to {longest:.1e} expected steps, so \
                 bounds within the tolerance {:.1e} need residuals below {:.1e}, and \
                 {} reaches {r:.1e}; raise --epsilon, or solve it exactly with \
                 another tool",
                self.tol,
                room / (4.0 * longest),
                W::NAME
            ),
        };
        // The offsets follow the expected steps before leaving the block of the optimal
        // policy's chain; when they cannot prove the upper bound (a choice tied with the
        // optimal one leads where leaving takes longer), the longest expected steps over
        // the choices near optimal (a policy iteration maximising them, from the optimal
        // policy): then `(I - A_c) y >= 1/2` for each of them, and the other choices are
        // worse by more than any offset can make up.
        let own_longest = longest(&own_steps);
        if 4.0 * r * own_longest > room {
            // No offset fits: value iteration would need about that many sweeps.
            return Err(precision(own_longest));
        }
        let ev = Evaluated {
            policy: &policy,
            w: &w,
            r,
        };
        let mut proven = self.prove((lo, hi), budget, &ev, &own_steps, room)?;
        if proven.is_none() {
            let near_gap = room.min(1e6 * r * own_longest);
            let near: Vec<Vec<usize>> = self
                .states
                .iter()
                .enumerate()
                .map(|(i, &s)| {
                    let s = s as usize;
                    sys.choices(s)
                        .filter(|&c| self.choice_advantage(s, c, w[i], &at_lo).0.lead() > -near_gap)
                        .collect()
                })
                .collect();
            let mut slow = policy.clone();
            let Some((steps, ())) = iterate(
                &mut slow,
                &near,
                |_: &()| 0.25,
                budget,
                |policy| solve_for(policy, true, Some(0.05), false).map(|(y, _)| (y, ())),
                |i, c, y| {
                    let at = |t: usize| idx(t).map_or(W::ZERO, |j| y[j]);
                    let s = self.states[i] as usize;
                    self.own_advantage(s, c, (y[i], W::ZERO), &at)
                },
            )?
            else {
                return Ok(false);
            };
            // The offsets must stay below the gap that keeps the other choices out.
            let room = room.min(near_gap / 2.0);
            if 4.0 * r * longest(&steps) > room {
                return Err(precision(longest(&steps)));
            }
            proven = self.prove((lo, hi), budget, &ev, &steps, room)?;
        }
        let Some(bounds) = proven else {
            return Ok(false);
        };
        for (&s, (l, u)) in self.states.iter().zip(bounds) {
            (lo[s as usize], hi[s as usize]) = (l, u);
        }
        budget.policy_blocks += 1;
        budget
            .proven
            .extend(self.states.iter().copied().zip(policy.iter().copied()));
        Ok(true)
    }

    /// Tries bounds `w - z` and `w + z` (plus the inherited gap above) around the values
    /// of `ev` with `z = f r y` for a few factors `f` (the largest with `2 z` within
    /// `room`), each checked at every state in `W`. Returns the proven bounds
    /// of the block's states, rounded outward.
    fn prove<W: Float>(
        &self,
        (lo, hi): (&[f64], &[f64]),
        budget: &mut Budget<'_>,
        ev: &Evaluated<'_, W>,
        steps: &[W],
        room: f64,
    ) -> Result<Option<Vec<(f64, f64)>>, NumericError> {
        let (policy, w, r) = (ev.policy, ev.w, ev.r);
        let m = self.states.len();
        let idx = |t: usize| self.local(t);
        let longest = longest(steps);
        let mut factors: Vec<f64> = [4.0, 16.0, 256.0]
            .into_iter()
            .filter(|f| f * r * longest <= room)
            .collect();
        if factors.last().is_none_or(|&f| f < 256.0) && 4.0 * r * longest <= room {
            factors.push(room / (r * longest));
        }
        let saved: Vec<(f64, f64)> = self
            .states
            .iter()
            .map(|&s| (lo[s as usize], hi[s as usize]))
            .collect();
        let inherited = W::of(self.inherited);
        for f in factors {
            let z: Vec<W> = steps.iter().map(|y| *y * (f * r)).collect();
            let l: Vec<W> = (0..m)
                .map(|i| (w[i] - z[i]).max(W::of(saved[i].0)))
                .collect();
            let u: Vec<W> = (0..m)
                .map(|i| (w[i] + inherited + z[i]).min(W::of(saved[i].1)))
                .collect();
            let at_l = |t: usize| idx(t).map_or(W::of(lo[t]), |j| l[j]);
            let at_u = |t: usize| idx(t).map_or(W::of(hi[t]), |j| u[j]);
            let proven = self.states.iter().enumerate().all(|(i, &s)| {
                let s = s as usize;
                let (a, e) = self.choice_advantage(s, policy[i], l[i], &at_l);
                a.lead() >= e
                    && self.every_advantage(s, (u[i], W::of(1.0)), &at_u, &mut |_, a, e| {
                        a.lead() <= -e
                    })
            });
            budget.sweep(f64::NAN)?;
            if proven {
                return Ok(Some(
                    (0..m)
                        .map(|i| {
                            let l = l[i].round_down().max(saved[i].0);
                            (l, u[i].round_up().min(saved[i].1).max(l))
                        })
                        .collect(),
                ));
            }
        }
        Ok(None)
    }

    /// Policy iteration in place of sweeps that stall: once the block has taken `after`
    /// sweeps (and is small enough for elimination, and was not tried yet). Returns
    /// whether the block is done.
    /// [`Block::policy_iteration`], and whether the bounds it proved are done. When they
    /// are not, value iteration goes on from them and the block's policy is read off the
    /// final lower bounds instead: its proven choices are dropped.
    fn policy_iteration_done(
        &self,
        lo: &mut [f64],
        hi: &mut [f64],
        budget: &mut Budget<'_>,
        effort: Effort,
    ) -> Result<bool, NumericError> {
        let mark = budget.proven.len();
        let done = self.policy_iteration(lo, hi, budget, effort)? && self.done(lo, hi);
        if !done {
            budget.proven.truncate(mark);
        }
        Ok(done)
    }

    fn unstall(
        &self,
        lo: &mut [f64],
        hi: &mut [f64],
        budget: &mut Budget<'_>,
        after: &mut Option<u64>,
    ) -> Result<bool, NumericError> {
        match *after {
            Some(k)
                if budget.iterations - budget.block_start >= k
                    && self.states.len() <= PI_MAX_STATES =>
            {
                *after = None;
                self.policy_iteration_done(lo, hi, budget, Effort::Full)
            }
            _ => Ok(false),
        }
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
    let collapsed = full.collapse(&ecs);
    let quotient = &*collapsed.sys;
    // The sweeps run on the quotient renumbered in sweep order (each block's rows one
    // range of the flat arrays, read front to back); its results go back at the end.
    let sweep_order = Blocks::new(quotient, cfg.topological);
    let order = sweep_order.order();
    let blocks = sweep_order.in_sweep_order();
    drop(sweep_order);
    let renumbered = quotient.renumbered(&order);
    let sys = &renumbered;
    let n = sys.num_states();
    let mut lo = vec![0.0; n];
    let mut hi = vec![1.0; n];
    let tol = 2.0 * cfg.epsilon / blocks.chain as f64;
    let mut budget = Budget::new(cfg, limits, progress);
    let mut buf = Vec::new();
    for (i, states) in blocks.blocks.iter().enumerate() {
        if !blocks.cyclic[i] {
            let s = states[0] as usize;
            let (l, u) = sys.bellman_out(s, &lo, &hi);
            (lo[s], hi[s]) = (l, u.min(1.0));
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
            SoundMethod::Interval => {
                block.interval(&mut lo, &mut hi, &mut budget, Some(STALLED))?
            }
            SoundMethod::Optimistic => {
                block.optimistic(&mut lo, &mut hi, &mut budget, Some(STALLED))?
            }
            SoundMethod::Auto => block.optimistic(&mut lo, &mut hi, &mut budget, Some(SLOW))?,
            SoundMethod::Policy => {
                if !block.policy_iteration_done(&mut lo, &mut hi, &mut budget, Effort::Sparse)? {
                    block.optimistic(&mut lo, &mut hi, &mut budget, Some(SLOW))?
                }
            }
        }
    }
    // The configured rule over all states; interval sweeps over everything until it holds.
    let all: Vec<u32> = (0..n as u32).collect();
    let everything = Block {
        sys,
        states: &all,
        stopping: cfg.stopping,
        inherited: 0.0,
        tol: 2.0 * cfg.epsilon,
    };
    if !everything.done(&lo, &hi) {
        budget.block_start = budget.iterations;
        everything.interval(&mut lo, &mut hi, &mut budget, None)?;
        budget.proven.clear();
    }
    // The policy, read off what the solve holds. Every lower bound came from `max(lo,
    // Bellman(lo))` updates starting below the values, or from policy iteration's
    // certificate; so at the end `lo <= Bellman_c(lo)` for the choice `c` maximising
    // `Bellman_c(lo)`, and since the quotient has no end components, a policy of such
    // choices leaves every set of states and its value is at least `lo` (iterating its
    // operator from `lo` only rises towards its value); `keeping` picks among them the
    // ones that reach value 1 in the fewest hops. Blocks whose bounds policy iteration proved
    // keep its policy, whose value is at least the wide bound before rounding
    // down (in slowly mixing blocks the arg-max of rounded bounds need not be). The
    // choices then return to the states of each end component (`lift_choices`), where
    // every state with an exit that keeps the bound takes it.
    // Back to the quotient's numbering.
    let (lo, hi) = {
        let mut qlo = vec![0.0; n];
        let mut qhi = vec![0.0; n];
        for (j, &q) in order.iter().enumerate() {
            qlo[q as usize] = lo[j];
            qhi[q as usize] = hi[j];
        }
        (qlo, qhi)
    };
    let sys = quotient;
    let mut floor = super::policy::keeping_floor(sys, &lo);
    let mut qchoice = super::policy::keeping(sys, &lo, &floor);
    for &(s, c) in &budget.proven {
        let q = order[s as usize] as usize;
        qchoice[q] = sys.choices(q).start + (c - renumbered.choices(s as usize).start);
        floor[q] = f64::INFINITY;
    }
    let choice = full.lift_choices(&ecs, &collapsed, &qchoice, &|c, q| {
        sys.own_value(c, &lo) >= floor[q]
    });
    progress.finish();
    let stalled = match budget.policy_blocks {
        0 => String::new(),
        1 => ", policy iteration on 1 stalled block".to_string(),
        k => format!(", policy iteration on {k} stalled blocks"),
    };
    let name = match cfg.sound_method {
        SoundMethod::Interval => format!("interval iteration{stalled}"),
        SoundMethod::Optimistic => format!("optimistic value iteration{stalled}"),
        SoundMethod::Auto => {
            "optimistic value iteration with policy iteration on slow blocks".to_string()
        }
        SoundMethod::Policy => {
            "policy iteration with exact evaluation (state elimination)".to_string()
        }
    };
    let back = |x: &[f64]| -> Vec<f64> { collapsed.map.iter().map(|&q| x[q as usize]).collect() };
    Ok(Solution {
        residual: (0..n).map(|s| (hi[s] - lo[s]).max(0.0)).fold(0.0, f64::max),
        lower: back(&lo),
        upper: Some(back(&hi)),
        iterations: budget.iterations,
        blocks: blocks.blocks.len(),
        end_components: ecs.len(),
        choice: Some(choice),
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
