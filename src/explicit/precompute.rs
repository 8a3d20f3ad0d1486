//! Qualitative precomputation by graph search (the names follow PRISM and Storm: the
//! suffix says whether the property holds for all policies (`a`) or for some (`e`)).
//!
//! SPEC 5 calls the set of states whose `Pmax` is 0 "Prob0E"; in PRISM's and Storm's
//! vocabulary that set is `prob0a` (probability 0 under *all* policies), which is the name
//! used here. `prob1e` is the set whose `Pmax` is 1 (probability 1 under *some* policy).

use super::Sparse;
use crate::numeric::Predecessors;

/// States from which no policy reaches a target: the complement of backward reachability
/// from the targets through any choice (one pass over the predecessor index).
pub fn prob0a(pred: &Predecessors, target: &[bool]) -> Vec<bool> {
    let mut reach = target.to_vec();
    let mut stack: Vec<u32> = (0..target.len() as u32)
        .filter(|&s| target[s as usize])
        .collect();
    while let Some(t) = stack.pop() {
        for &c in pred.of(t as usize) {
            let s = pred.owner[c as usize];
            if !reach[s as usize] {
                reach[s as usize] = true;
                stack.push(s);
            }
        }
    }
    reach.into_iter().map(|r| !r).collect()
}

/// The states whose `Pmax` is 1, with an attractor choice for each non-target one: the
/// greatest fixpoint `X` of "some choice stays in X with probability 1 and moves closer to
/// a target", starting from the complement of `prob0`. The choice returned for a state is
/// the one through which it entered the final attractor, so following these choices
/// reaches a target with probability 1.
///
/// Each round is one breadth-first pass; whether a choice stays in `X` is kept across
/// rounds (a state leaving `X` invalidates its predecessor choices once), so the rounds
/// after the first cost their search alone.
pub fn prob1e(
    m: &Sparse,
    pred: &Predecessors,
    target: &[bool],
    prob0: &[bool],
) -> (Vec<bool>, Vec<Option<u32>>) {
    let n = m.num_states();
    let mut x: Vec<bool> = prob0.iter().map(|&z| !z).collect();
    let mut valid: Vec<bool> = (0..m.num_choices())
        .map(|c| {
            m.succ[m.col_start[c]..m.col_start[c + 1]]
                .iter()
                .all(|&t| x[t as usize])
        })
        .collect();
    let mut queue: Vec<u32> = Vec::with_capacity(n);
    loop {
        let mut y = target.to_vec();
        let mut choice: Vec<Option<u32>> = vec![None; n];
        queue.clear();
        queue.extend((0..n as u32).filter(|&s| target[s as usize]));
        let mut head = 0;
        while head < queue.len() {
            let t = queue[head] as usize;
            head += 1;
            for &c in pred.of(t) {
                let s = pred.owner[c as usize];
                if !y[s as usize] && valid[c as usize] {
                    y[s as usize] = true;
                    choice[s as usize] = Some(c);
                    queue.push(s);
                }
            }
        }
        if y == x {
            return (y, choice);
        }
        for s in 0..n {
            if x[s] && !y[s] {
                for &c in pred.of(s) {
                    valid[c as usize] = false;
                }
            }
        }
        x = y;
    }
}
