//! Qualitative precomputation by graph search (the names follow PRISM and Storm: the
//! suffix says whether the property holds for all policies (`a`) or for some (`e`)).
//!
//! SPEC 5 calls the set of states whose `Pmax` is 0 "Prob0E"; in PRISM's and Storm's
//! vocabulary that set is `prob0a` (probability 0 under *all* policies), which is the name
//! used here. `prob1e` is the set whose `Pmax` is 1 (probability 1 under *some* policy).

use super::Sparse;

/// States from which no policy reaches a target: the complement of backward reachability
/// from the targets through any choice.
pub fn prob0a(m: &Sparse, target: &[bool]) -> Vec<bool> {
    let n = m.num_states();
    let pred = m.predecessor_choices();
    let owner = m.choice_owner();
    let mut reach = target.to_vec();
    let mut stack: Vec<usize> = (0..n).filter(|&s| target[s]).collect();
    while let Some(t) = stack.pop() {
        for &c in &pred[t] {
            let s = owner[c as usize] as usize;
            if !reach[s] {
                reach[s] = true;
                stack.push(s);
            }
        }
    }
    reach.into_iter().map(|r| !r).collect()
}

/// The states whose `Pmax` is 1, with an attractor choice for each non-target one: the
/// greatest fixpoint `X` of "some choice stays in X with probability 1 and moves closer to
/// a target". The choice returned for a state is the one through which it entered the
/// final attractor, so following these choices reaches a target with probability 1.
pub fn prob1e(m: &Sparse, target: &[bool]) -> (Vec<bool>, Vec<Option<u32>>) {
    let n = m.num_states();
    let pred = m.predecessor_choices();
    let owner = m.choice_owner();
    let mut x: Vec<bool> = prob0a(m, target).into_iter().map(|z| !z).collect();
    loop {
        let valid: Vec<bool> = (0..m.num_choices())
            .map(|c| m.entries(c).all(|(t, _)| x[t]))
            .collect();
        let mut y = target.to_vec();
        let mut choice: Vec<Option<u32>> = vec![None; n];
        let mut queue: std::collections::VecDeque<usize> = (0..n).filter(|&s| target[s]).collect();
        while let Some(t) = queue.pop_front() {
            for &c in &pred[t] {
                let s = owner[c as usize] as usize;
                if !y[s] && valid[c as usize] {
                    y[s] = true;
                    choice[s] = Some(c);
                    queue.push_back(s);
                }
            }
        }
        if y == x {
            return (y, choice);
        }
        x = y;
    }
}
