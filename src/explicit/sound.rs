//! Sound value iteration (interval iteration) for maximal reachability: a lower bound
//! iterated up from 0 and an upper bound iterated down from 1, until they are closer than
//! epsilon. Upper bounds do not converge inside end components (a set of states the robot
//! can stay in forever has 1 as a fixpoint), so after each step every maximal end
//! component of the undecided states is *deflated*: its states' upper bounds are capped by
//! the best action leaving it (Kelmendi, Krämer, Křetínský, Weininger 2018; Hartmanns and
//! Kaminski 2020 call the same step for MDPs "deflation").

use super::{ExplicitError, Sparse};
use crate::config::{Limits, SolveConfig, Stopping};
use crate::progress::Progress;

/// A maximal end component: its states and, for each, the actions that stay inside.
#[derive(Clone, Debug, PartialEq)]
pub struct EndComponent {
    /// States, sorted.
    pub states: Vec<u32>,
    /// Actions (choices) that leave the component with positive probability.
    pub exits: Vec<u32>,
}

/// Strongly connected components of the graph on `alive` states whose edges are the
/// choices in `allowed` (iterative Tarjan); each component as a list of states.
fn sccs(m: &Sparse, alive: &[bool], allowed: &[bool]) -> Vec<Vec<u32>> {
    let n = m.num_states();
    let mut index = vec![u32::MAX; n];
    let mut low = vec![0u32; n];
    let mut on = vec![false; n];
    let mut stack: Vec<u32> = Vec::new();
    let mut out = Vec::new();
    let mut counter = 0u32;
    // Successors of a state through allowed choices, as a flat list per call.
    let succs = |s: usize| -> Vec<u32> {
        let mut v = Vec::new();
        for c in m.choices(s) {
            if allowed[c] {
                v.extend(m.entries(c).filter(|&(t, _)| alive[t]).map(|(t, _)| t as u32));
            }
        }
        v
    };
    for root in 0..n {
        if !alive[root] || index[root] != u32::MAX {
            continue;
        }
        let mut call: Vec<(u32, Vec<u32>, usize)> = vec![(root as u32, succs(root), 0)];
        index[root] = counter;
        low[root] = counter;
        counter += 1;
        stack.push(root as u32);
        on[root] = true;
        while let Some((v, ws, i)) = call.last_mut() {
            if *i < ws.len() {
                let w = ws[*i] as usize;
                *i += 1;
                if index[w] == u32::MAX {
                    index[w] = counter;
                    low[w] = counter;
                    counter += 1;
                    stack.push(w as u32);
                    on[w] = true;
                    let sw = succs(w);
                    call.push((w as u32, sw, 0));
                } else if on[w] {
                    let v = *v as usize;
                    low[v] = low[v].min(index[w]);
                }
            } else {
                let v = *v as usize;
                call.pop();
                if let Some((p, _, _)) = call.last() {
                    let p = *p as usize;
                    low[p] = low[p].min(low[v]);
                }
                if low[v] == index[v] {
                    let mut comp = Vec::new();
                    loop {
                        let w = stack.pop().expect("Tarjan stack holds the component");
                        on[w as usize] = false;
                        comp.push(w);
                        if w as usize == v {
                            break;
                        }
                    }
                    out.push(comp);
                }
            }
        }
    }
    out
}

/// The maximal end components inside `region` (de Alfaro's refinement: keep only the
/// choices that stay in the current candidate set, split it into strongly connected
/// components, repeat until nothing changes).
pub fn maximal_end_components(m: &Sparse, region: &[bool]) -> Vec<EndComponent> {
    let n = m.num_states();
    let mut comp = vec![u32::MAX; n]; // candidate set id of each state
    let mut alive = region.to_vec();
    for s in 0..n {
        if alive[s] {
            comp[s] = 0;
        }
    }
    let mut allowed = vec![false; m.num_choices()];
    loop {
        // Choices staying inside their state's candidate set.
        let mut changed = false;
        for s in 0..n {
            if !alive[s] {
                continue;
            }
            let mut any = false;
            for c in m.choices(s) {
                let stay = m.entries(c).all(|(t, _)| alive[t] && comp[t] == comp[s]);
                allowed[c] = stay;
                any |= stay;
            }
            if !any {
                alive[s] = false;
                changed = true;
            }
        }
        let parts = sccs(m, &alive, &allowed);
        // Renumber candidate sets by component; a set that splits changes things.
        let mut next = vec![u32::MAX; n];
        for (i, p) in parts.iter().enumerate() {
            for &s in p {
                next[s as usize] = i as u32;
            }
        }
        let same_partition = {
            // Two states share a set before iff they share one after.
            let mut map: rustc_hash::FxHashMap<u32, u32> = rustc_hash::FxHashMap::default();
            (0..n).filter(|&s| alive[s]).all(|s| *map.entry(comp[s]).or_insert(next[s]) == next[s])
                && {
                    let mut back: rustc_hash::FxHashMap<u32, u32> = rustc_hash::FxHashMap::default();
                    (0..n).filter(|&s| alive[s]).all(|s| *back.entry(next[s]).or_insert(comp[s]) == comp[s])
                }
        };
        for s in 0..n {
            if alive[s] {
                comp[s] = next[s];
            }
        }
        if !changed && same_partition {
            break;
        }
    }
    // Components of the final partition; a single state is an end component only with a
    // choice that stays on it.
    let mut by: rustc_hash::FxHashMap<u32, Vec<u32>> = rustc_hash::FxHashMap::default();
    for s in 0..n {
        if alive[s] {
            by.entry(comp[s]).or_default().push(s as u32);
        }
    }
    let mut out: Vec<EndComponent> = by
        .into_values()
        .filter(|states| states.iter().any(|&s| m.choices(s as usize).any(|c| allowed[c])))
        .map(|mut states| {
            states.sort_unstable();
            let exits = states.iter().flat_map(|&s| m.choices(s as usize).filter(|&c| !allowed[c]).map(|c| c as u32)).collect();
            EndComponent { states, exits }
        })
        .collect();
    out.sort_by_key(|e| e.states[0]);
    out
}

/// Lower and upper bounds on `Pmax` from interval iteration.
#[derive(Clone, Debug, PartialEq)]
pub struct Bounds {
    /// Lower bound of each state.
    pub lower: Vec<f64>,
    /// Upper bound of each state.
    pub upper: Vec<f64>,
    /// Iterations.
    pub iterations: u64,
    /// Number of maximal end components deflated.
    pub end_components: usize,
}

/// Interval iteration with deflation of maximal end components.
///
/// # Errors
/// [`ExplicitError::Limit`] on the iteration bound or the deadline.
pub fn interval_iteration(m: &Sparse, prob0: &[bool], prob1: &[bool], cfg: &SolveConfig, limits: &Limits, progress: &dyn Progress) -> Result<Bounds, ExplicitError> {
    progress.phase("solve");
    let n = m.num_states();
    let maybe: Vec<bool> = (0..n).map(|s| !prob0[s] && !prob1[s]).collect();
    let mecs = maximal_end_components(m, &maybe);
    let mut lo: Vec<f64> = (0..n).map(|s| if prob1[s] { 1.0 } else { 0.0 }).collect();
    let mut hi: Vec<f64> = (0..n).map(|s| if prob0[s] { 0.0 } else { 1.0 }).collect();
    let states: Vec<usize> = (0..n).filter(|&s| maybe[s]).collect();
    let mut iterations = 0;
    loop {
        let gap = states.iter().map(|&s| {
            let d = hi[s] - lo[s];
            match cfg.stopping {
                Stopping::Absolute => d,
                Stopping::Relative => if hi[s] > 0.0 { d / hi[s] } else { d },
            }
        }).fold(0.0, f64::max);
        if gap < cfg.epsilon {
            break;
        }
        if iterations >= cfg.max_iterations {
            return Err(ExplicitError::Limit { limit: "--max-iterations", phase: "solve (sound)", detail: format!("bounds {gap:.3e} apart after {iterations} iterations") });
        }
        if iterations % 64 == 0 && limits.expired() {
            return Err(ExplicitError::Limit { limit: "--timeout", phase: "solve (sound)", detail: format!("{iterations} iterations, bounds {gap:.3e} apart") });
        }
        for &s in &states {
            lo[s] = m.choices(s).map(|c| m.choice_value(c, &lo)).fold(0.0, f64::max);
            hi[s] = m.choices(s).map(|c| m.choice_value(c, &hi)).fold(0.0, f64::max).min(hi[s]);
        }
        for ec in &mecs {
            let exit = ec.exits.iter().map(|&c| m.choice_value(c as usize, &hi)).fold(0.0, f64::max);
            for &s in &ec.states {
                hi[s as usize] = hi[s as usize].min(exit);
            }
        }
        iterations += 1;
        if iterations % 16 == 0 {
            progress.tick(iterations, Some(gap));
        }
    }
    progress.finish();
    Ok(Bounds { lower: lo, upper: hi, iterations, end_components: mecs.len() })
}
