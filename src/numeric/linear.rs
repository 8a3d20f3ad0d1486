//! The exact solution of a Markov chain's reachability equations `x = A x + b` on a set
//! of states, by Gaussian state elimination (as Storm's `elimination` solver does):
//! eliminating a state folds its self-loop into its row and its row into its
//! predecessors' rows, and back-substitution in reverse order gives every value. The
//! eliminations are recorded, so that a residual can be solved again for iterative
//! refinement: slowly mixing chains (expected times to leave of millions of steps) are
//! ill-conditioned, and one refinement step brings the Bellman residual of the solution
//! back to rounding, which the sound bounds around it need. Used by policy iteration
//! where value iteration converges slowly. Written by hand: none of the project's
//! dependencies solves sparse linear systems, and elimination needs nothing but rows in
//! hash maps. Fill-in is bounded; past the bound the caller falls back to iteration.

use rustc_hash::{FxHashMap, FxHashSet};
use std::cmp::Reverse;
use std::collections::BinaryHeap;

/// Refinement steps after the first solution.
const REFINEMENTS: usize = 2;

/// The eliminated chain: the order, each state's scaling and the predecessors its
/// right-hand side was added to, and the final rows for back-substitution.
struct Eliminated {
    order: Vec<u32>,
    /// Per eliminated state (in order): `1 / (1 - self-loop)` and `(u, weight)`.
    ops: Vec<(f64, Vec<(u32, f64)>)>,
    rows: Vec<FxHashMap<u32, f64>>,
}

impl Eliminated {
    fn solve<const K: usize>(&self, mut b: Vec<[f64; K]>) -> Vec<[f64; K]> {
        for (&s, (f, preds)) in self.order.iter().zip(&self.ops) {
            let s = s as usize;
            for v in &mut b[s] {
                *v *= f;
            }
            let bs = b[s];
            for &(u, w) in preds {
                for (v, x) in b[u as usize].iter_mut().zip(bs) {
                    *v += w * x;
                }
            }
        }
        // Back-substitution: a state's row names only states eliminated after it.
        let mut x = vec![[0.0; K]; b.len()];
        for &s in self.order.iter().rev() {
            let s = s as usize;
            let mut v = b[s];
            for (&t, &p) in &self.rows[s] {
                for (a, y) in v.iter_mut().zip(x[t as usize]) {
                    *a += p * y;
                }
            }
            x[s] = v;
        }
        x
    }
}

/// Solves `x = A x + b` for the `rows` of a chain on local states `0..rows.len()` (`A`
/// substochastic with `I - A` invertible: every state leaves with positive probability
/// eventually), for `K` right-hand sides at once (the columns of `b`'s entries), with
/// iterative refinement. `None` when the rows would grow past `max_entries` entries in
/// all, or the elimination would take more than `8 * max_entries` row updates, or the
/// deadline passes.
pub fn solve_chain<const K: usize>(
    rows: Vec<Vec<(u32, f64)>>,
    b: Vec<[f64; K]>,
    max_entries: usize,
    deadline: &crate::config::Stop,
) -> Option<Vec<[f64; K]>> {
    let el = eliminate(&rows, max_entries, deadline)?;
    let mut x = el.solve(b.clone());
    for _ in 0..REFINEMENTS {
        // r = b + A x - x, then x += (I - A)^-1 r.
        let r: Vec<[f64; K]> = rows
            .iter()
            .enumerate()
            .map(|(s, row)| {
                let mut v = b[s];
                for (a, y) in v.iter_mut().zip(x[s]) {
                    *a -= y;
                }
                for &(t, p) in row {
                    for (a, y) in v.iter_mut().zip(x[t as usize]) {
                        *a += p * y;
                    }
                }
                v
            })
            .collect();
        for (xs, d) in x.iter_mut().zip(el.solve(r)) {
            for (a, y) in xs.iter_mut().zip(d) {
                *a += y;
            }
        }
    }
    Some(x)
}

fn eliminate(
    rows: &[Vec<(u32, f64)>],
    max_entries: usize,
    deadline: &crate::config::Stop,
) -> Option<Eliminated> {
    let n = rows.len();
    let mut out: Vec<FxHashMap<u32, f64>> = Vec::with_capacity(n);
    let mut pred: Vec<FxHashSet<u32>> = vec![FxHashSet::default(); n];
    let mut entries = 0usize;
    for (s, r) in rows.iter().enumerate() {
        let mut m = FxHashMap::default();
        for &(t, p) in r {
            *m.entry(t).or_insert(0.0) += p;
        }
        for &t in m.keys() {
            if t as usize != s {
                pred[t as usize].insert(s as u32);
            }
        }
        entries += m.len();
        out.push(m);
    }
    // Fewest fill-in first: Markowitz's count (live predecessors times successors),
    // kept current as elimination changes it, so the order depends on the chain's shape
    // and not on how the caller numbered its states (a heap with stale entries skipped).
    let cost = |s: usize, out: &[FxHashMap<u32, f64>], pred: &[FxHashSet<u32>]| {
        pred[s].len() * out[s].len()
    };
    let mut heap: BinaryHeap<Reverse<(usize, u32)>> = (0..n)
        .map(|s| Reverse((cost(s, &out, &pred), s as u32)))
        .collect();
    let mut order: Vec<u32> = Vec::with_capacity(n);
    let mut ops = Vec::with_capacity(n);
    let mut gone = vec![false; n];
    let mut work = 0usize;
    while let Some(Reverse((c, s))) = heap.pop() {
        let s = s as usize;
        if gone[s] || c != cost(s, &out, &pred) {
            continue;
        }
        if order.len().is_multiple_of(1024) && deadline.passed() {
            return None;
        }
        order.push(s as u32);
        gone[s] = true;
        let own = out[s].remove(&(s as u32)).unwrap_or(0.0);
        if own >= 1.0 {
            return None;
        }
        let f = 1.0 / (1.0 - own);
        for p in out[s].values_mut() {
            *p *= f;
        }
        let row: Vec<(u32, f64)> = out[s].iter().map(|(&t, &p)| (t, p)).collect();
        let preds: Vec<u32> = std::mem::take(&mut pred[s])
            .into_iter()
            .filter(|&u| !gone[u as usize])
            .collect();
        for &(t, _) in &row {
            pred[t as usize].remove(&(s as u32));
        }
        let mut added = Vec::with_capacity(preds.len());
        for &u in &preds {
            let u = u as usize;
            let Some(w) = out[u].remove(&(s as u32)) else {
                continue;
            };
            work += row.len();
            if entries > max_entries || work > 8 * max_entries {
                return None;
            }
            for &(t, p) in &row {
                let e = out[u].entry(t).or_insert_with(|| {
                    entries += 1;
                    0.0
                });
                *e += w * p;
                if t as usize != u {
                    pred[t as usize].insert(u as u32);
                }
            }
            added.push((u as u32, w));
        }
        ops.push((f, added));
        for u in preds.into_iter().chain(row.iter().map(|&(t, _)| t)) {
            let u = u as usize;
            if !gone[u] {
                heap.push(Reverse((cost(u, &out, &pred), u as u32)));
            }
        }
    }
    Some(Eliminated {
        order,
        ops,
        rows: out,
    })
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
        let x = solve_chain(rows, b, 1000, &crate::config::Stop::default()).unwrap();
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
            vec![[0.25], [0.0]],
            100,
            &crate::config::Stop::default(),
        )
        .unwrap();
        assert!(
            (x[0][0] - 2.0 / 3.0).abs() < 1e-12 && (x[1][0] - 1.0 / 3.0).abs() < 1e-12,
            "{x:?}"
        );
        assert!(solve_chain(
            vec![vec![(1, 0.5)], vec![(0, 0.5)]],
            vec![[0.5], [0.5]],
            1,
            &crate::config::Stop::default()
        )
        .is_none());
    }
}
