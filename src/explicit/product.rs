//! The product of the explored MDP with the task's DFA (SPEC 5), in sparse rows.

use rustc_hash::FxHashMap;

use super::{ExplicitError, ExplicitMdp, Sparse};
use crate::dfa::Dfa;
use crate::domain::{Domain, DomainAtom};
use crate::limits::Limits;
use crate::progress::Progress;

/// `MDP x DFA`: states `(s, q)` reachable from `(s0, delta(q0, L(s0)))`, with
/// `(s, q) --a--> (s', delta(q, L(s')))`. Targets (`q` accepting) are absorbing and have no
/// choices; their successors are not explored. State 0 is the initial state.
#[derive(Clone, Debug, Default)]
pub struct Product {
    /// (MDP state, DFA state) of each product state.
    pub states: Vec<(u32, u32)>,
    /// Whether each state is a target.
    pub target: Vec<bool>,
    /// The transition structure (targets have no choices).
    pub matrix: Sparse,
    /// For each choice, the MDP choice it comes from (which names the robot action).
    pub choice_mdp: Vec<u32>,
}

impl Product {
    /// Number of states.
    pub fn num_states(&self) -> usize {
        self.states.len()
    }
}

/// The label of every MDP state as a letter of the DFA's alphabet.
pub fn letters(domain: &Domain, mdp: &ExplicitMdp, atoms: &[DomainAtom]) -> Vec<u64> {
    mdp.states
        .iter()
        .map(|s| domain.label_bits(s, atoms))
        .collect()
}

/// The product's states without its rows: what a writer needs to stream the rows one state
/// at a time ([`ProductStates::row`]) with memory proportional to the states, not to the
/// transitions (the 5-spot temporal task: 6.4 M states, 1.2 G transitions).
#[derive(Clone, Debug, Default)]
pub struct ProductStates {
    /// (MDP state, DFA state) of each product state, numbered as [`build_product`] numbers
    /// them.
    pub states: Vec<(u32, u32)>,
    /// Whether each state is a target.
    pub target: Vec<bool>,
    /// The product states of each MDP state in a list (an MDP state meets a few DFA
    /// states): `first[s]` the first (`u32::MAX`: none), `next[i]` the one after `i`.
    /// A lookup compares a few DFA states where a map of pairs would hash each entry.
    first: Vec<u32>,
    next: Vec<u32>,
    /// `delta(q, l)` for every DFA state and letter the exploration met.
    steps: FxHashMap<(u32, u64), u32>,
}

impl ProductStates {
    /// Number of states.
    pub fn num_states(&self) -> usize {
        self.states.len()
    }

    /// The number of product state `(s, q)`, if it was found.
    fn find(&self, s: u32, q: u32) -> Option<u32> {
        let mut i = *self.first.get(s as usize)?;
        while i != u32::MAX {
            if self.states[i as usize].1 == q {
                return Some(i);
            }
            i = self.next[i as usize];
        }
        None
    }

    /// Calls `entry(choice, successor, probability)` for each entry of product state `i`'s
    /// row, choice by choice (`choice` the MDP choice), in the order of [`build_product`]'s
    /// matrix; a target has no row.
    pub fn row(
        &self,
        mdp: &ExplicitMdp,
        letters: &[u64],
        i: usize,
        entry: &mut dyn FnMut(usize, u32, f64),
    ) {
        if self.target[i] {
            return;
        }
        let (s, q) = self.states[i];
        for c in mdp.choices(s as usize) {
            for (t, p) in mdp.transitions(c) {
                let q2 = self.steps[&(q, letters[t])];
                let j = self.find(t as u32, q2);
                entry(
                    c,
                    j.expect("a successor of an explored state is explored"),
                    p,
                );
            }
        }
    }
}

/// What the breadth-first exploration of the product tells its caller as it goes.
trait Rows {
    fn entry(&mut self, successor: u32, probability: f64);
    fn end_choice(&mut self, mdp_choice: usize);
    fn end_state(&mut self);
}

/// The matrix of [`build_product`].
struct Stored<'a>(&'a mut Sparse, &'a mut Vec<u32>);

impl Rows for Stored<'_> {
    fn entry(&mut self, successor: u32, probability: f64) {
        self.0.push_entry(successor, probability);
    }
    fn end_choice(&mut self, mdp_choice: usize) {
        self.0.end_choice();
        self.1.push(mdp_choice as u32);
    }
    fn end_state(&mut self) {
        self.0.end_state();
    }
}

/// No rows: [`product_states`].
struct Dropped;

impl Rows for Dropped {
    fn entry(&mut self, _: u32, _: f64) {}
    fn end_choice(&mut self, _: usize) {}
    fn end_state(&mut self) {}
}

/// Builds the reachable product.
///
/// # Errors
/// [`ExplicitError::Limit`] when `limits.max_states` (counting product states) or the
/// deadline is passed.
pub fn build_product(
    mdp: &ExplicitMdp,
    letters: &[u64],
    dfa: &Dfa,
    limits: &Limits,
    progress: &dyn Progress,
) -> Result<Product, ExplicitError> {
    let mut matrix = Sparse::new();
    let mut choice_mdp = Vec::new();
    let st = explore_product(
        mdp,
        letters,
        dfa,
        limits,
        progress,
        &mut Stored(&mut matrix, &mut choice_mdp),
    )?;
    Ok(Product {
        states: st.states,
        target: st.target,
        matrix,
        choice_mdp,
    })
}

/// The reachable product's states alone, numbered as [`build_product`] numbers them.
///
/// # Errors
/// As [`build_product`].
pub fn product_states(
    mdp: &ExplicitMdp,
    letters: &[u64],
    dfa: &Dfa,
    limits: &Limits,
    progress: &dyn Progress,
) -> Result<ProductStates, ExplicitError> {
    explore_product(mdp, letters, dfa, limits, progress, &mut Dropped)
}

fn explore_product(
    mdp: &ExplicitMdp,
    letters: &[u64],
    dfa: &Dfa,
    limits: &Limits,
    progress: &dyn Progress,
    rows: &mut dyn Rows,
) -> Result<ProductStates, ExplicitError> {
    progress.phase("product");
    let mut p = ProductStates {
        first: vec![u32::MAX; mdp.num_states()],
        ..ProductStates::default()
    };
    let step = |steps: &mut FxHashMap<(u32, u64), u32>, q: u32, l: u64| -> u32 {
        *steps
            .entry((q, l))
            .or_insert_with(|| dfa.step(q as usize, l) as u32)
    };
    let intern = |p: &mut ProductStates, key: (u32, u32)| -> Result<u32, ExplicitError> {
        if let Some(i) = p.find(key.0, key.1) {
            return Ok(i);
        }
        if let Some(max) = limits.max_states {
            if p.states.len() >= max {
                return Err(ExplicitError::Limit {
                    limit: "--max-states",
                    phase: "product",
                    detail: format!("more than {max} product states"),
                });
            }
        }
        let i = p.states.len() as u32;
        p.states.push(key);
        p.target.push(dfa.accepting[key.1 as usize]);
        p.next.push(p.first[key.0 as usize]);
        p.first[key.0 as usize] = i;
        Ok(i)
    };
    let q0 = step(&mut p.steps, dfa.initial as u32, letters[0]);
    intern(&mut p, (0, q0))?;
    let mut next = 0;
    while next < p.states.len() {
        if next % 4096 == 0 {
            progress.tick(next as u64, None);
            if limits.expired() {
                return Err(ExplicitError::Limit {
                    limit: "--timeout",
                    phase: "product",
                    detail: format!("{} product states found", p.states.len()),
                });
            }
        }
        let (s, q) = p.states[next];
        if !p.target[next] {
            for c in mdp.choices(s as usize) {
                for (t, pr) in mdp.transitions(c) {
                    let q2 = step(&mut p.steps, q, letters[t]);
                    let j = intern(&mut p, (t as u32, q2))?;
                    rows.entry(j, pr);
                }
                rows.end_choice(c);
            }
        }
        rows.end_state();
        next += 1;
    }
    progress.finish();
    Ok(p)
}
