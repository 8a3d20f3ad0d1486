//! The exact solution of a Markov chain's reachability equations `x = A x + b` on a set
//! of states, by Gaussian state elimination (as Storm's `elimination` solver does):
//! eliminating a state folds its self-loop into its row and its row into its
//! predecessors' rows, and back-substitution in reverse order gives every value. Used by
//! policy iteration where value iteration converges slowly. Written by hand: none of the
//! project's dependencies solves sparse linear systems, and elimination needs nothing but
//! rows in hash maps. Fill-in is bounded; past the bound the caller falls back to
//! iteration.

use rustc_hash::{FxHashMap, FxHashSet};
use std::cmp::Reverse;
use std::collections::BinaryHeap;

/// Solves `x = A x + b` for the `rows` of a chain on local states `0..rows.len()` (`A`
/// substochastic with `I - A` invertible: every state leaves with positive probability
/// eventually). `None` when the rows would grow past `max_entries` entries in all, or the
/// elimination would take more than `8 * max_entries` row updates, or the deadline passes.
pub fn solve_chain(
    rows: Vec<Vec<(u32, f64)>>,
    mut b: Vec<f64>,
    max_entries: usize,
    deadline: Option<std::time::Instant>,
) -> Option<Vec<f64>> {
    let n = rows.len();
    let mut out: Vec<FxHashMap<u32, f64>> = Vec::with_capacity(n);
    let mut pred: Vec<FxHashSet<u32>> = vec![FxHashSet::default(); n];
    let mut entries = 0usize;
    for (s, r) in rows.into_iter().enumerate() {
        let mut m = FxHashMap::default();
        for (t, p) in r {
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
    let mut gone = vec![false; n];
    let mut work = 0usize;
    while let Some(Reverse((c, s))) = heap.pop() {
        let s = s as usize;
        if gone[s] || c != cost(s, &out, &pred) {
            continue;
        }
        if order.len() % 1024 == 0 && deadline.is_some_and(|d| std::time::Instant::now() >= d) {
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
        b[s] *= f;
        let row: Vec<(u32, f64)> = out[s].iter().map(|(&t, &p)| (t, p)).collect();
        let preds: Vec<u32> = std::mem::take(&mut pred[s])
            .into_iter()
            .filter(|&u| !gone[u as usize])
            .collect();
        for &(t, _) in &row {
            pred[t as usize].remove(&(s as u32));
        }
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
            b[u] += w * b[s];
        }
        for u in preds.into_iter().chain(row.iter().map(|&(t, _)| t)) {
            let u = u as usize;
            if !gone[u] {
                heap.push(Reverse((cost(u, &out, &pred), u as u32)));
            }
        }
    }
    // Back-substitution: a state's row names only states eliminated after it.
    let mut x = vec![0.0; n];
    for &s in order.iter().rev() {
        let s = s as usize;
        x[s] = b[s] + out[s].iter().map(|(&t, &p)| p * x[t as usize]).sum::<f64>();
    }
    Some(x)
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
        let b: Vec<f64> = (1..=9).map(|i| if i == 9 { 0.5 } else { 0.0 }).collect();
        let x = solve_chain(rows, b, 1000, None).unwrap();
        for (k, v) in x.iter().enumerate() {
            assert!((v - (k + 1) as f64 / 10.0).abs() < 1e-12, "{k}: {v}");
        }
    }

    #[test]
    fn self_loops_and_a_fill_bound() {
        // x0 = 0.5 x0 + 0.25 x1 + 0.25, x1 = 0.5 x0: x0 = 0.25 / (0.5 - 0.125) = 2/3.
        let x = solve_chain(
            vec![vec![(0, 0.5), (1, 0.25)], vec![(0, 0.5)]],
            vec![0.25, 0.0],
            100,
            None,
        )
        .unwrap();
        assert!(
            (x[0] - 2.0 / 3.0).abs() < 1e-12 && (x[1] - 1.0 / 3.0).abs() < 1e-12,
            "{x:?}"
        );
        assert!(solve_chain(
            vec![vec![(1, 0.5)], vec![(0, 0.5)]],
            vec![0.5, 0.5],
            1,
            None
        )
        .is_none());
    }
}
