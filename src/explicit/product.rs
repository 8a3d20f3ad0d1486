//! The product of the explored MDP with the task's DFA (SPEC 5), in sparse rows.

use rustc_hash::FxHashMap;

use super::{ExplicitError, ExplicitMdp, Sparse};
use crate::config::Limits;
use crate::dfa::Dfa;
use crate::domain::{Domain, DomainAtom};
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
    progress.phase("product");
    let mut p = Product {
        matrix: Sparse::new(),
        ..Product::default()
    };
    let mut index: FxHashMap<(u32, u32), u32> = FxHashMap::default();
    let mut step_cache: FxHashMap<(u32, u64), u32> = FxHashMap::default();
    let mut step = |q: u32, l: u64| -> u32 {
        *step_cache
            .entry((q, l))
            .or_insert_with(|| dfa.step(q as usize, l) as u32)
    };
    let mut intern = |p: &mut Product, key: (u32, u32)| -> Result<u32, ExplicitError> {
        if let Some(&i) = index.get(&key) {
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
        index.insert(key, i);
        Ok(i)
    };
    let q0 = step(dfa.initial as u32, letters[0]);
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
                    let q2 = step(q, letters[t]);
                    let j = intern(&mut p, (t as u32, q2))?;
                    p.matrix.push_entry(j, pr);
                }
                p.matrix.end_choice();
                p.choice_mdp.push(c as u32);
            }
        }
        p.matrix.end_state();
        next += 1;
    }
    progress.finish();
    Ok(p)
}
