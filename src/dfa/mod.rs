//! # DFA of an LTLf task
//!
//! Translates a formula into the minimal, complete DFA over the alphabet of valuations of
//! its atoms (SPEC 4, fine point 8), with transitions guarded by Boolean functions over
//! the atoms. The construction is formula progression over a symbolic alphabet
//! (see `build`), followed by Moore partition refinement (see `minimize`). The result is a
//! plain value shared by both engines: states are numbers, state 0 is initial, and each
//! state's guards are pairwise disjoint and cover every letter.
//!
//! A *letter* is a 64-bit set: bit `j` is the truth value of `atoms[j]`.

mod build;
mod compose;
mod conjuncts;
mod disjoint;
mod minimize;
mod nnf;
mod operators;

use std::collections::{BTreeMap, VecDeque};

pub use conjuncts::Conjuncts;

use crate::dd::{Cube, DdError, Guard};
use crate::ltlf::{Atom, Formula};

/// Largest number of distinct atoms a formula may have (letters are 64-bit sets).
pub const MAX_ATOMS: usize = 64;

/// Why a DFA could not be built.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum DfaError {
    /// More atoms than letters can hold.
    #[error("the formula has {0} distinct atoms; at most {MAX_ATOMS} are supported")]
    TooManyAtoms(usize),
    /// The unminimised automaton grew past the limit.
    #[error("limit reached: the DFA construction passed {limit} states (before minimisation)")]
    StateLimit {
        /// The limit.
        limit: usize,
    },
    /// The run's time limit passed during the construction.
    #[error("limit reached: --timeout during the DFA construction")]
    Timeout,
    /// The construction's decision diagrams passed `--max-nodes` live nodes.
    #[error(
        "limit reached: --max-nodes during the DFA construction ({nodes} live nodes > {limit})"
    )]
    NodeLimit {
        /// The limit.
        limit: usize,
        /// Live nodes after garbage collection.
        nodes: usize,
    },
    /// The BDD manager of the construction is full.
    #[error("DFA construction: {0}")]
    Dd(#[from] DdError),
}

/// One transition: from its state to `target` on every letter satisfying `guard`.
#[derive(Clone, Debug, PartialEq)]
pub struct Edge {
    /// The letters of this transition.
    pub guard: Guard,
    /// The successor state.
    pub target: usize,
}

/// A minimal complete DFA over the valuations of `atoms`.
#[derive(Clone, Debug)]
pub struct Dfa {
    /// The alphabet's atoms, bit `j` of a letter for `atoms[j]`.
    pub atoms: Vec<Atom>,
    /// The initial state (always 0).
    pub initial: usize,
    /// Whether each state is accepting.
    pub accepting: Vec<bool>,
    /// The transitions of each state, sorted by target; guards disjoint and covering.
    pub edges: Vec<Vec<Edge>>,
}

/// Settings of the translation.
#[derive(Clone, Debug)]
pub struct DfaLimits {
    /// Largest unminimised automaton built before giving up.
    pub max_states: usize,
    /// When the construction must stop.
    pub deadline: Option<std::time::Instant>,
    /// Raised from outside to stop the construction (as the deadline does).
    pub cancel: Option<crate::limits::Cancel>,
    /// Most live decision-diagram nodes (`--max-nodes`); without it the manager grows
    /// until its node store (2^26 nodes, reserved virtually) or the memory is exhausted.
    pub max_nodes: Option<usize>,
    /// How the formula is translated.
    pub method: Translation,
}

/// How a formula is translated into its minimal DFA (every method gives the same DFA).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, clap::ValueEnum, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Translation {
    /// Progression of the whole formula (one obligation automaton, minimised at the end).
    Progression,
    /// Progression of the temporal leaves, products of their minimal DFAs for the Boolean
    /// structure, minimised after every product (`compose`); a junction with fewer than
    /// two temporal parts goes to progression whole.
    #[default]
    Compositional,
}

impl DfaLimits {
    /// The limits of a run's DFA construction: its deadline, cancel flag and `--max-nodes`.
    pub fn of(limits: &crate::limits::Limits) -> DfaLimits {
        DfaLimits {
            deadline: limits.deadline,
            cancel: limits.cancel.clone(),
            max_nodes: limits.max_nodes,
            ..DfaLimits::default()
        }
    }

    /// Whether the deadline has passed or the run was cancelled.
    pub(crate) fn expired(&self) -> bool {
        self.deadline
            .is_some_and(|d| std::time::Instant::now() >= d)
            || self
                .cancel
                .as_ref()
                .is_some_and(|c| c.load(std::sync::atomic::Ordering::Relaxed))
    }
}

impl Default for DfaLimits {
    fn default() -> Self {
        DfaLimits {
            max_states: 2_000_000,
            deadline: None,
            cancel: None,
            max_nodes: None,
            method: Translation::default(),
        }
    }
}

/// The states from which no accepting state is reachable, given each state's successors
/// (for both of the automata's representations: guard edges and atom diagrams).
fn dead_of(accepting: &[bool], successors: impl Fn(usize) -> Vec<usize>) -> Vec<bool> {
    let succ: Vec<Vec<usize>> = (0..accepting.len()).map(successors).collect();
    let mut alive = accepting.to_vec();
    let mut changed = true;
    while changed {
        changed = false;
        for q in 0..succ.len() {
            if !alive[q] && succ[q].iter().any(|&t| alive[t]) {
                alive[q] = true;
                changed = true;
            }
        }
    }
    alive.into_iter().map(|a| !a).collect()
}

/// The atoms of `f` and its negation normal form, or an error when it has too many atoms.
fn nnf_of(f: &Formula) -> Result<(Vec<Atom>, nnf::Arena, nnf::NodeId), DfaError> {
    let atoms = f.atoms();
    if atoms.len() > MAX_ATOMS {
        return Err(DfaError::TooManyAtoms(atoms.len()));
    }
    let mut arena = nnf::Arena::new();
    let root = arena.intern(f, &atoms, false);
    Ok((atoms, arena, root))
}

/// A formula's minimal DFA with its transition function held as decision diagrams, not
/// yet written out as guarded edges ([`Translated::into_dfa`]): what `dfa` times as the
/// translation, apart from the output.
#[derive(Clone, Debug)]
pub struct Translated {
    atoms: Vec<Atom>,
    held: compose::Held,
}

impl Translated {
    /// Translates `f` (macros already expanded) into its minimal complete DFA, held as
    /// diagrams: every state's successor diagram, or for a conjunction over disjoint atoms
    /// whose product is provably minimal, its parts ([`disjoint`]).
    ///
    /// # Errors
    /// [`DfaError`] when the formula has too many atoms or a limit is reached.
    pub fn new(f: &Formula, limits: &DfaLimits) -> Result<Translated, DfaError> {
        let (atoms, mut arena, root) = nnf_of(f)?;
        let n = atoms.len() as u32;
        let held = match limits.method {
            Translation::Progression => {
                compose::Held::Raw(minimize::minimal(&build::build(&arena, root, n, limits)?))
            }
            Translation::Compositional => compose::translate_held(&mut arena, root, n, limits)?,
        };
        Ok(Translated { atoms, held })
    }

    /// Number of states.
    pub fn num_states(&self) -> u128 {
        match &self.held {
            compose::Held::Raw(r) => r.dags.len() as u128,
            compose::Held::Product(p) => p.states,
        }
    }

    /// Number of accepting states.
    pub fn num_accepting(&self) -> u128 {
        match &self.held {
            compose::Held::Raw(r) => r.accepting.iter().filter(|&&a| a).count() as u128,
            compose::Held::Product(p) => p.accepting,
        }
    }

    /// Number of transitions (edges with distinct targets).
    pub fn num_edges(&self) -> u128 {
        match &self.held {
            compose::Held::Raw(r) => r
                .dags
                .iter()
                .map(|d| {
                    let mut t = build::successors(d);
                    t.sort_unstable();
                    t.dedup();
                    t.len() as u128
                })
                .sum(),
            compose::Held::Product(p) => p.transitions,
        }
    }

    /// The atoms as strings, in letter-bit order.
    pub fn atom_names(&self) -> Vec<String> {
        self.atoms.iter().map(|a| a.to_string()).collect()
    }

    /// Whether the DFA is held as the parts of a product (its transitions never built).
    pub fn is_product(&self) -> bool {
        matches!(self.held, compose::Held::Product(_))
    }

    /// The DFA with its transitions written out as guarded edges, states numbered
    /// breadth-first from the initial one.
    ///
    /// # Errors
    /// [`DfaError`] when writing out a product passes `limits`.
    pub fn into_dfa(self, limits: &DfaLimits) -> Result<Dfa, DfaError> {
        match self.held {
            compose::Held::Raw(r) => Ok(Dfa::from_raw(self.atoms, &r)),
            compose::Held::Product(p) => {
                // Minimal as it stands: only the dead tuples are merged (the sink).
                let (raw, block, count) = compose::conjoin_with_sink(&p.parts, limits)?;
                Ok(Dfa::quotient(self.atoms, &raw, &block, count))
            }
        }
    }
}

impl Dfa {
    /// Translates `f` (macros already expanded) into its minimal complete DFA.
    ///
    /// # Errors
    /// [`DfaError`] when the formula has too many atoms or a limit is reached.
    pub fn from_formula(f: &Formula, limits: &DfaLimits) -> Result<Dfa, DfaError> {
        Translated::new(f, limits)?.into_dfa(limits)
    }

    /// The DFA of an automaton whose states are all distinct (kept as they are, numbered
    /// breadth-first).
    pub(crate) fn from_raw(atoms: Vec<Atom>, raw: &build::RawDfa) -> Dfa {
        let n = raw.dags.len();
        let block: Vec<u32> = (0..n as u32).collect();
        Self::quotient(atoms, raw, &block, n)
    }

    /// The minimal DFA from the partition: one state per block, numbered breadth-first
    /// from the initial block.
    fn quotient(atoms: Vec<Atom>, raw: &build::RawDfa, block: &[u32], count: usize) -> Dfa {
        let mut rep = vec![usize::MAX; count];
        for (s, &b) in block.iter().enumerate() {
            if rep[b as usize] == usize::MAX {
                rep[b as usize] = s;
            }
        }
        let mut table = minimize::Reduced::new();
        // Edges of each block over old block numbers: target -> cubes.
        let mut out: Vec<BTreeMap<u32, Vec<Cube>>> = Vec::with_capacity(count);
        for &r in &rep {
            let root = table.relabel(&raw.dags[r], block);
            let mut paths = Vec::new();
            table.paths(root, 0, 0, &mut paths);
            let mut m: BTreeMap<u32, Vec<Cube>> = BTreeMap::new();
            for (pos, neg, b) in paths {
                m.entry(b).or_default().push(Cube { pos, neg });
            }
            out.push(m);
        }
        // Breadth-first numbering.
        let mut number = vec![usize::MAX; count];
        let mut order = Vec::with_capacity(count);
        let mut queue = VecDeque::new();
        let b0 = block[0] as usize;
        number[b0] = 0;
        order.push(b0);
        queue.push_back(b0);
        while let Some(b) = queue.pop_front() {
            for &t in out[b].keys() {
                if number[t as usize] == usize::MAX {
                    number[t as usize] = order.len();
                    order.push(t as usize);
                    queue.push_back(t as usize);
                }
            }
        }
        let n_atoms = atoms.len();
        let mut edges = Vec::with_capacity(count);
        let mut accepting = Vec::with_capacity(count);
        for &b in &order {
            let mut es: Vec<Edge> = out[b]
                .iter()
                .map(|(&t, cubes)| Edge {
                    guard: Guard::from_cubes(n_atoms, cubes),
                    target: number[t as usize],
                })
                .collect();
            es.sort_by_key(|e| e.target);
            edges.push(es);
            accepting.push(raw.accepting[rep[b]]);
        }
        Dfa {
            atoms,
            initial: 0,
            accepting,
            edges,
        }
    }

    /// Number of states.
    pub fn num_states(&self) -> usize {
        self.accepting.len()
    }

    /// The successor of `q` on `letter`.
    pub fn step(&self, q: usize, letter: u64) -> usize {
        self.edges[q]
            .iter()
            .find(|e| e.guard.eval(letter))
            .map(|e| e.target)
            .unwrap_or(q)
    }

    /// The state reached from the initial state by `word`.
    pub fn run(&self, word: &[u64]) -> usize {
        word.iter().fold(self.initial, |q, &l| self.step(q, l))
    }

    /// Whether the DFA accepts `word` (the empty word is always rejected).
    pub fn accepts(&self, word: &[u64]) -> bool {
        self.accepting[self.run(word)]
    }

    /// The states from which no accepting state can be reached (rejecting sinks and the
    /// states that lead only to them).
    pub fn dead_states(&self) -> Vec<bool> {
        dead_of(&self.accepting, |q| {
            self.edges[q].iter().map(|e| e.target).collect()
        })
    }

    /// The atoms as strings (`at(red,top)`), in letter-bit order.
    pub fn atom_names(&self) -> Vec<String> {
        self.atoms.iter().map(|a| a.to_string()).collect()
    }

    /// The atoms some transition reads (a guard depends on them), as a letter mask.
    pub fn reads(&self) -> u64 {
        self.edges
            .iter()
            .flatten()
            .fold(0, |m, e| m | e.guard.support())
    }

    /// Number of transitions (edges with distinct targets).
    pub fn num_edges(&self) -> usize {
        self.edges.iter().map(Vec::len).sum()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ltlf::parse_formula;

    fn dfa(s: &str) -> Dfa {
        Dfa::from_formula(&parse_formula(s).unwrap(), &DfaLimits::default()).unwrap()
    }

    #[test]
    fn small_automata_have_the_textbook_sizes() {
        // F a: waiting, done. G a: initial (empty trace rejected), all-a-so-far, failed.
        assert_eq!(dfa("F a").num_states(), 2);
        assert_eq!(dfa("G a").num_states(), 3);
        assert_eq!(dfa("true").num_states(), 2);
        assert_eq!(dfa("false").num_states(), 1);
        assert_eq!(dfa("a").num_states(), 3);
        assert_eq!(dfa("last").num_states(), 3);
        let d = dfa("F a");
        assert!(!d.accepts(&[]));
        assert!(d.accepts(&[0, 1]));
        assert!(!d.accepts(&[0, 0]));
        let x = dfa("X a");
        assert!(!x.accepts(&[1]));
        assert!(x.accepts(&[0, 1]));
    }

    #[test]
    fn conjunction_of_eventualities_is_exponential_and_minimal() {
        let f: Vec<String> = (1..=6).map(|i| format!("F a{i}")).collect();
        assert_eq!(dfa(&f.join(" & ")).num_states(), 64);
    }
}
