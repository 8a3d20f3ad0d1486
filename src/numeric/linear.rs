//! The exact solution of a Markov chain's reachability equations `x = A x + b` on a set
//! of states, by Gaussian state elimination (as Storm's `elimination` solver does):
//! eliminating a state folds its self-loop into its row and its row into its
//! predecessors' rows, and back-substitution in reverse order gives every value.
//!
//! Pivots without cancellation (Grassmann, Taksar and Heyman's variant): a state's pivot
//! `1 - A(s, s)` is never formed by a subtraction but summed from the mass its row sends
//! elsewhere, its other entries plus its exit mass (to value 1, to value 0, out of the
//! chain), which elimination carries along like the entries. Every quantity of the
//! elimination is then a sum, product or quotient of positive numbers, so it keeps its
//! relative accuracy however slowly the chain mixes: a pivot of 1e-14 (a state that
//! leaves after 1e14 steps) is as accurate as one of 1/2, where `1 - A(s, s)` would keep
//! two digits of it. The chain is the one whose self-loops are what the other entries and
//! the exit leave, which is the model when its rows sum to 1.
//!
//! The eliminations are recorded ([`Chain`]), so that a residual can be solved again for
//! iterative refinement, with the residual in double-double or quad-double arithmetic
//! ([`super::float`]) and in difference form (`b - e x + sum A(s,t) (x_t - x_s)`, which
//! never reads a self-loop): the values of a slowly mixing chain come out correct to
//! nearly 32 (or 64) digits, which the certificates of [`super::sound`] need. Used by policy
//! iteration where value iteration converges slowly. Written by hand: none of the
//! project's dependencies solves sparse linear systems, and elimination needs nothing but
//! rows in flat vectors. Fill-in is bounded; past the bound the caller falls back to
//! iteration.

use super::ddouble::DDouble;
use super::float::Float;
use std::cmp::Reverse;
use std::collections::BinaryHeap;

/// Refinement steps after the first solution, at most (they stop once the residual is
/// at the target, or when two steps in a row did not halve it). Each costs one forward
/// and back substitution, far less than the elimination; a chain that leaves after 1e15
/// expected steps gains one to two digits a step.
const REFINEMENTS: usize = 40;

/// The eliminated chain: the order, each state's scaling and the predecessors its
/// right-hand side was added to, and the final rows for back-substitution; with the
/// rows and exit masses it was made from, for residuals.
pub struct Chain<'a, T> {
    order: Vec<u32>,
    /// Per eliminated state (in order): `1 / pivot` and the end of its `(u, weight)` in
    /// `added` (the predecessors its right-hand side goes to).
    ops: Vec<(T, usize)>,
    added: Vec<(u32, T)>,
    rows: Vec<Vec<(u32, T)>>,
    /// The chain as given (entries to other states; self-loops are ignored).
    input: &'a [Vec<(u32, f64)>],
    /// The exit mass of each row as given.
    exit: &'a [f64],
}

impl<'a, T: Float> Chain<'a, T> {
    /// Eliminates the chain on local states `0..rows.len()`: `rows[s]` its entries inside
    /// (a self-loop among them is ignored: it is whatever the others and the exit leave),
    /// `exit[s]` the mass leaving it (every state must leave with positive probability
    /// eventually). `None` when the rows would grow past `max_entries` entries in all,
    /// the elimination would take more than `8 * max_entries` row updates, a state could
    /// never leave, or the deadline passes.
    pub fn new(
        rows: &'a [Vec<(u32, f64)>],
        exit: &'a [f64],
        max_entries: usize,
        deadline: &crate::limits::Stop,
    ) -> Option<Chain<'a, T>> {
        eliminate(rows, exit, max_entries, deadline)
    }

    /// `x = A x + b` for `K` right-hand sides at once (for a non-negative `b`, accurate
    /// to a few units of `T`'s rounding relative to each value).
    pub fn solve<const K: usize>(&self, mut b: Vec<[T; K]>) -> Vec<[T; K]> {
        let mut from = 0;
        for (&s, &(f, end)) in self.order.iter().zip(&self.ops) {
            let s = s as usize;
            for v in &mut b[s] {
                *v = *v * f;
            }
            let bs = b[s];
            for &(u, w) in &self.added[from..end] {
                for (v, x) in b[u as usize].iter_mut().zip(bs) {
                    *v = *v + w * x;
                }
            }
            from = end;
        }
        // Back-substitution: a state's row names only states eliminated after it.
        let mut x = vec![[T::default(); K]; b.len()];
        for &s in self.order.iter().rev() {
            let s = s as usize;
            let mut v = b[s];
            for &(t, p) in &self.rows[s] {
                for (a, y) in v.iter_mut().zip(x[t as usize]) {
                    *a = *a + p * y;
                }
            }
            x[s] = v;
        }
        x
    }

    /// The residual `b - e x + sum A(s, t) (x_t - x_s)` of each state, in `W`.
    pub fn residual<W: Float>(&self, b: &[W], x: &[W]) -> Vec<W> {
        self.input
            .iter()
            .enumerate()
            .map(|(s, row)| {
                let xs = x[s];
                let mut r = b[s] - xs * self.exit[s];
                for &(t, p) in row {
                    if t as usize != s {
                        r = r.add_mul(p, x[t as usize] - xs);
                    }
                }
                r
            })
            .collect()
    }

    /// The solution of `x = A x + b` in double-double: solved in `T`, then refined with
    /// residuals in double-double (their positive and negative parts solved apart, each
    /// as accurate as a non-negative right-hand side is) until the largest residual is
    /// at most `target` (`None`: double-double rounding of the largest value) or the
    /// refinement steps run out; the iterate of least residual is kept (a refinement
    /// whose corrections are less accurate than the residual stops improving it).
    pub fn solve_refined<W: Float>(&self, b: &[W], target: Option<f64>) -> Vec<W> {
        self.refine(b, target).0
    }

    /// [`Chain::solve_refined`], and whether the residual reached the target.
    fn refine<W: Float>(&self, b: &[W], target: Option<f64>) -> (Vec<W>, bool) {
        let split = |v: W| -> [T; 2] {
            if v.lead() >= 0.0 {
                [v.to::<T>(), T::default()]
            } else {
                [T::default(), (-v).to::<T>()]
            }
        };
        let first = self.solve(b.iter().map(|&v| [split(v)[0]]).collect());
        let mut x: Vec<W> = first.iter().map(|v| v[0].to::<W>()).collect();
        let target = target.unwrap_or_else(|| {
            64.0 * W::REL * x.iter().map(|v| v.lead().abs()).fold(1e-300, f64::max)
        });
        let (mut best, mut best_r) = (x.clone(), f64::INFINITY);
        let mut slow = 0;
        for _ in 0..=REFINEMENTS {
            let r = self.residual(b, &x);
            let worst = r.iter().map(|v| v.lead().abs()).fold(0.0, f64::max);
            slow = if worst > best_r / 2.0 { slow + 1 } else { 0 };
            if worst < best_r {
                best.clone_from(&x);
                best_r = worst;
            }
            if worst <= target || slow == 2 {
                break;
            }
            let d = self.solve(r.into_iter().map(split).collect());
            for (xs, d) in x.iter_mut().zip(d) {
                *xs = *xs + d[0].to::<W>() - d[1].to::<W>();
            }
        }
        (best, best_r <= target)
    }
}

/// The solution of `x = A x + b` for the `rows` and `exit` masses of a chain (see
/// [`Chain::new`]) in `W` (double-double or quad-double), refined to `target` as
/// [`Chain::solve_refined`], and with `steps` also the expected steps before leaving
/// (`b = 1`, residual within 0.05: all the offsets of a certificate need): eliminated in
/// `f64` first, and again in `W` only when the refinement on the `f64` elimination stops
/// short of a target (a chain leaving after more expected steps than `f64` has digits:
/// its corrections are then less accurate than its residual). `None` as [`Chain::new`].
pub fn solve_accurate<W: Float>(
    rows: Vec<Vec<(u32, f64)>>,
    exit: Vec<f64>,
    b: &[W],
    target: Option<f64>,
    steps: bool,
    max_entries: usize,
    deadline: &crate::limits::Stop,
) -> Option<(Vec<W>, Vec<W>)> {
    let fast = Chain::<f64>::new(&rows, &exit, max_entries, deadline)?;
    let (x, y, reached) = fast.values_and_steps(b, target, steps);
    if reached {
        return Some((x, y));
    }
    drop(fast);
    let exact = Chain::<W>::new(&rows, &exit, max_entries, deadline)?;
    let (x, y, _) = exact.values_and_steps(b, target, steps);
    Some((x, y))
}

impl<T: Float> Chain<'_, T> {
    /// The values for `b` refined to `target`, with `steps` the expected steps (residual
    /// within 0.05) too, and whether both reached their targets.
    fn values_and_steps<W: Float>(
        &self,
        b: &[W],
        target: Option<f64>,
        steps: bool,
    ) -> (Vec<W>, Vec<W>, bool) {
        let (x, a) = self.refine(b, target);
        if !steps {
            return (x, Vec::new(), a);
        }
        let (y, c) = self.refine(&vec![W::of(1.0); b.len()], Some(0.05));
        (x, y, a && c)
    }
}

/// Solves `x = A x + b` for the `rows` and `exit` masses of a chain (see [`Chain::new`])
/// for `K` right-hand sides at once in `f64`, refined until the residual is within `f64`
/// rounding of the values. `None` as [`Chain::new`].
pub fn solve_chain<const K: usize>(
    rows: Vec<Vec<(u32, f64)>>,
    exit: Vec<f64>,
    b: Vec<[f64; K]>,
    max_entries: usize,
    deadline: &crate::limits::Stop,
) -> Option<Vec<[f64; K]>> {
    let chain = Chain::<f64>::new(&rows, &exit, max_entries, deadline)?;
    let mut x = vec![[0.0; K]; b.len()];
    for k in 0..K {
        let col: Vec<DDouble> = b.iter().map(|v| DDouble::from(v[k])).collect();
        let scale = b.iter().map(|v| v[k].abs()).fold(1e-300, f64::max);
        let target = 4.0 * f64::EPSILON * scale;
        for (xs, v) in x.iter_mut().zip(chain.solve_refined(&col, Some(target))) {
            xs[k] = v.to_f64();
        }
    }
    Some(x)
}

/// Gaussian elimination in Markowitz order. Rows are small vectors of `(successor,
/// probability)`; `pred[t]` lists the rows that hold an entry to `t` (a row is listed
/// when it gains the entry, so never twice while alive; eliminated ones are skipped), and
/// `live[t]` counts the rows among them not yet eliminated. A row update scatters the
/// updated row's positions into `slot` (stamped by `mark`), so adding a row costs its two
/// lengths, with no hashing.
fn eliminate<'a, T: Float>(
    input: &'a [Vec<(u32, f64)>],
    exit: &'a [f64],
    max_entries: usize,
    deadline: &crate::limits::Stop,
) -> Option<Chain<'a, T>> {
    let n = input.len();
    let mut out: Vec<Vec<(u32, T)>> = Vec::with_capacity(n);
    let mut links = Links {
        pred: vec![Vec::new(); n],
        live: vec![0u32; n],
        slot: vec![0u32; n],
        mark: vec![u32::MAX; n],
    };
    let mut entries = 0usize;
    for (s, r) in input.iter().enumerate() {
        let mut row: Vec<(u32, T)> = Vec::with_capacity(r.len());
        for &(t, p) in r {
            if t as usize != s {
                links.add(s, &mut row, t, T::of(p));
            }
        }
        links.close(&row);
        entries += row.len();
        out.push(row);
    }
    let mut out_exit: Vec<T> = exit.iter().map(|&e| T::of(e)).collect();
    // Fewest fill-in first: Markowitz's count (live predecessors times successors),
    // kept current as elimination changes it (a queue with stale entries skipped).
    let cost = |s: usize, out: &[Vec<(u32, T)>], live: &[u32]| live[s] as usize * out[s].len();
    let mut queue = CostQueue::new();
    for s in (0..n).rev() {
        queue.push(cost(s, &out, &links.live), s as u32);
    }
    let mut order: Vec<u32> = Vec::with_capacity(n);
    let mut ops = Vec::with_capacity(n);
    let mut added: Vec<(u32, T)> = Vec::new();
    let mut gone = vec![false; n];
    let mut work = 0usize;
    let mut preds: Vec<u32> = Vec::new();
    while let Some((c, s)) = queue.pop() {
        let s = s as usize;
        if gone[s] || c != cost(s, &out, &links.live) {
            continue;
        }
        if order.len().is_multiple_of(1024) && deadline.passed() {
            return None;
        }
        // The cheapest pivot left costs `c` row updates, and so (about) does every other
        // one: where even a dense block's `left^3 / 3` at this rate would pass the work
        // bound, stop now instead of at the bound.
        let left = (n - order.len()) as u64;
        if (c as u64).saturating_mul(left) / 3 > (8 * max_entries).saturating_sub(work) as u64 {
            return None;
        }
        order.push(s as u32);
        gone[s] = true;
        // The pivot: what the row sends elsewhere (no self-loop is stored).
        let pivot = out[s].iter().fold(out_exit[s], |a, &(_, p)| a + p);
        if !(pivot.to_f64() > 0.0 && pivot.to_f64().is_finite()) {
            return None;
        }
        let f = pivot.recip();
        for e in &mut out[s] {
            e.1 = e.1 * f;
        }
        let leave = out_exit[s] * f;
        let row = std::mem::take(&mut out[s]);
        preds.clear();
        preds.extend(
            std::mem::take(&mut links.pred[s])
                .into_iter()
                .filter(|&u| !gone[u as usize]),
        );
        for &(t, _) in &row {
            links.live[t as usize] -= 1;
        }
        for &u in &preds {
            let u = u as usize;
            let ur = &mut out[u];
            let Some(k) = ur.iter().position(|&(t, _)| t as usize == s) else {
                continue;
            };
            let w = ur.swap_remove(k).1;
            work += row.len();
            if entries > max_entries || work > 8 * max_entries {
                return None;
            }
            out_exit[u] = out_exit[u] + w * leave;
            links.open(u, ur);
            for &(t, p) in &row {
                // `u`'s self-loop is what its row leaves: never stored.
                if t as usize != u && links.add(u, ur, t, w * p) {
                    entries += 1;
                }
            }
            links.close(ur);
            added.push((u as u32, w));
        }
        ops.push((f, added.len()));
        out[s] = row;
        for &u in preds.iter().chain(out[s].iter().map(|(t, _)| t)) {
            let u = u as usize;
            if !gone[u] {
                queue.push(cost(u, &out, &links.live), u as u32);
            }
        }
    }
    Some(Chain {
        order,
        ops,
        added,
        rows: out,
        input,
        exit,
    })
}

/// The predecessor lists of an elimination and the scatter index of the row being
/// built or updated: `pred[t]` the rows that gained an entry to `t`, `live[t]` how many of
/// them are not eliminated, and `slot[t]` the position of `t` in the row `mark[t]` names.
struct Links {
    pred: Vec<Vec<u32>>,
    live: Vec<u32>,
    slot: Vec<u32>,
    mark: Vec<u32>,
}

impl Links {
    /// Scatters the positions of `row`, state `u`'s, before entries are added to it.
    fn open<T>(&mut self, u: usize, row: &[(u32, T)]) {
        for (i, &(t, _)) in row.iter().enumerate() {
            self.mark[t as usize] = u as u32;
            self.slot[t as usize] = i as u32;
        }
    }

    /// Adds `v` to the entry to `t` of `row`, state `u`'s (open); a new entry makes `u` a
    /// predecessor of `t`. Whether the entry is new.
    fn add<T: Float>(&mut self, u: usize, row: &mut Vec<(u32, T)>, t: u32, v: T) -> bool {
        let k = t as usize;
        if self.mark[k] == u as u32 {
            let e = &mut row[self.slot[k] as usize].1;
            *e = *e + v;
            return false;
        }
        self.mark[k] = u as u32;
        self.slot[k] = row.len() as u32;
        row.push((t, v));
        self.pred[k].push(u as u32);
        self.live[k] += 1;
        true
    }

    /// Clears the scatter index of `row` after its update.
    fn close<T>(&mut self, row: &[(u32, T)]) {
        for &(t, _) in row {
            self.mark[t as usize] = u32::MAX;
        }
    }
}

/// Markowitz counts below this go to buckets, larger ones to a heap.
const BUCKETS: usize = 4096;

/// A priority queue of states by Markowitz count: a bucket per small count (most are
/// small: a pop is a step of the cursor, where a binary heap of a million entries spent
/// a fifth of guarded-tower8's run in `pop`), a heap for the rest. Within a count, the
/// state pushed last comes first.
struct CostQueue {
    buckets: Vec<Vec<u32>>,
    /// No bucket below it holds an entry.
    cursor: usize,
    large: BinaryHeap<Reverse<(usize, u32)>>,
}

impl CostQueue {
    fn new() -> CostQueue {
        CostQueue {
            buckets: vec![Vec::new(); BUCKETS],
            cursor: 0,
            large: BinaryHeap::new(),
        }
    }

    fn push(&mut self, cost: usize, s: u32) {
        if cost < BUCKETS {
            self.buckets[cost].push(s);
            self.cursor = self.cursor.min(cost);
        } else {
            self.large.push(Reverse((cost, s)));
        }
    }

    /// The entry of least count (stale ones included: the caller checks).
    fn pop(&mut self) -> Option<(usize, u32)> {
        while self.cursor < BUCKETS {
            if let Some(s) = self.buckets[self.cursor].pop() {
                return Some((self.cursor, s));
            }
            self.cursor += 1;
        }
        self.large.pop().map(|Reverse(e)| e)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_gamblers_ruin_has_its_closed_form() {
        // Fair walk on 1..=9, absorbing at 0 (value 0) and 10 (value 1): x_i = i / 10.
        let rows: Vec<Vec<(u32, f64)>> = (1..=9u32)
            .map(|i| {
                let mut r = Vec::new();
                if i > 1 {
                    r.push((i - 2, 0.5));
                }
                if i < 9 {
                    r.push((i, 0.5));
                }
                r
            })
            .collect();
        // Second column: expected steps to absorption, i (10 - i).
        let b: Vec<[f64; 2]> = (1..=9)
            .map(|i| [if i == 9 { 0.5 } else { 0.0 }, 1.0])
            .collect();
        let exit = (1..=9)
            .map(|i| if i == 1 || i == 9 { 0.5 } else { 0.0 })
            .collect();
        let x = solve_chain(rows, exit, b, 1000, &crate::limits::Stop::default()).unwrap();
        for (k, v) in x.iter().enumerate() {
            let i = (k + 1) as f64;
            assert!((v[0] - i / 10.0).abs() < 1e-12, "{k}: {v:?}");
            assert!((v[1] - i * (10.0 - i)).abs() < 1e-9, "{k}: {v:?}");
        }
    }

    #[test]
    fn self_loops_and_a_fill_bound() {
        // x0 = 0.5 x0 + 0.25 x1 + 0.25, x1 = 0.5 x0: x0 = 0.25 / (0.5 - 0.125) = 2/3.
        let x = solve_chain(
            vec![vec![(0, 0.5), (1, 0.25)], vec![(0, 0.5)]],
            vec![0.25, 0.5],
            vec![[0.25], [0.0]],
            100,
            &crate::limits::Stop::default(),
        )
        .unwrap();
        assert!(
            (x[0][0] - 2.0 / 3.0).abs() < 1e-12 && (x[1][0] - 1.0 / 3.0).abs() < 1e-12,
            "{x:?}"
        );
        assert!(solve_chain(
            vec![vec![(1, 0.5)], vec![(0, 0.5)]],
            vec![0.5, 0.5],
            vec![[0.5], [0.5]],
            1,
            &crate::limits::Stop::default()
        )
        .is_none());
    }

    #[test]
    fn a_state_that_leaves_once_in_1e15_steps_keeps_its_digits() {
        // s0 stays with 1 - 3e-15 (a double that is 3e-15 off by several percent), moves
        // to s1 with 1e-15 and to value 1 with 2e-15; s1 leaves to value 0 with 4e-15.
        // x1 = 0 and x0 = 2e-15 / 3e-15 = 2/3; expected steps y1 = 1 / 4e-15 = 2.5e14
        // and y0 = (1 + 1e-15 y1) / 3e-15 = (1 + 0.25) / 3e-15.
        let rows = vec![vec![(0, 1.0 - 3e-15), (1, 1e-15)], vec![(1, 1.0 - 4e-15)]];
        let exit = vec![2e-15, 4e-15];
        let x = solve_chain(
            rows,
            exit,
            vec![[2e-15, 1.0], [0.0, 1.0]],
            100,
            &crate::limits::Stop::default(),
        )
        .unwrap();
        assert!((x[0][0] - 2.0 / 3.0).abs() < 1e-14, "{x:?}");
        assert_eq!(x[1][0], 0.0);
        assert!((x[1][1] / 2.5e14 - 1.0).abs() < 1e-14, "{x:?}");
        assert!((x[0][1] / (1.25 / 3e-15) - 1.0).abs() < 1e-14, "{x:?}");
    }

    #[test]
    fn refinement_brings_the_residual_to_double_double_rounding() {
        // A slow ring of 50 states: each moves on with 1e-9, leaves to value 1 with
        // 1e-12 (the last one also to value 0 with 1e-12), stays otherwise.
        let n = 50u32;
        let rows: Vec<Vec<(u32, f64)>> = (0..n).map(|i| vec![((i + 1) % n, 1e-9)]).collect();
        let exit: Vec<f64> = (0..n)
            .map(|i| if i == n - 1 { 2e-12 } else { 1e-12 })
            .collect();
        let chain: Chain<DDouble> =
            Chain::new(&rows, &exit, 10_000, &crate::limits::Stop::default()).unwrap();
        let b: Vec<DDouble> = (0..n).map(|_| DDouble::from(1e-12)).collect();
        let x = chain.solve_refined(&b, None);
        let r = chain.residual(&b, &x);
        let worst = r.iter().map(|v| v.hi.abs()).fold(0.0, f64::max);
        assert!(worst < 1e-28, "residual {worst:e}");
        assert!(x.iter().all(|v| v.hi > 0.9 && v.hi < 1.0), "{:?}", x[0]);
    }
}
