//! The task's DFA as the conjunction of the minimal DFAs of its top-level conjuncts, for
//! a product that never enumerates their product (issue 15, the symbolic DFA).
//!
//! A formula `f1 & ... & fn` (after negation normal form; conjuncts without temporal
//! operators are one conjunct together) is accepted by the synchronous product of the
//! minimal DFAs of the `fi`, accepting where every part accepts. The symbolic engine gives
//! each part its own bits in the product's decision diagrams and conjoins the parts'
//! transition relations, so a task of `n` subgoals costs `n` small automata where the
//! enumerated DFA has `2^n` states. A DFA state is then a *code*: part `i`'s state in the
//! bits `offsets[i] .. offsets[i] + widths[i]`.
//!
//! The product of the parts is not minimised, with one exception: every code in which
//! some part is *dead* (no accepting state reachable in that part) rejects every
//! continuation, so all of them are one state, the *sink*, with a bit of its own above the
//! parts' (the parts' bits zero). Without it, a task that fails for good (a broken safety
//! clause) would keep every combination of subgoals done so far apart. Other equivalent
//! codes stay apart, so the product may have more states than the minimal DFA; it accepts
//! the same language, so the maximal probability is the same.

use super::build::RawDfa;
use super::{compose, Dfa, DfaError, DfaLimits};
use crate::ltlf::{Atom, Formula};

/// The minimal DFAs of a formula's conjuncts, each over all of the formula's atoms.
#[derive(Clone, Debug)]
pub struct Conjuncts {
    /// The alphabet's atoms (bit `j` of a letter for `atoms[j]`), shared by the parts.
    pub atoms: Vec<Atom>,
    /// The parts, each a minimal complete DFA over `atoms`.
    pub parts: Vec<Dfa>,
    /// First bit of each part's state in a code.
    pub offsets: Vec<u32>,
    /// Bits of each part's state (enough for its states, at least one when it has two).
    pub widths: Vec<u32>,
    /// The sink's code (its own bit above the parts'), when there are several parts and
    /// one of them has a dead state.
    pub sink: Option<u64>,
    /// The dead states of each part.
    pub dead: Vec<Vec<bool>>,
    /// The parts as atom diagrams, for their product.
    raws: Vec<RawDfa>,
}

fn bits_for(n: usize) -> u32 {
    if n <= 1 {
        0
    } else {
        usize::BITS - (n - 1).leading_zeros()
    }
}

impl Conjuncts {
    /// One enumerated DFA as the only part (codes are its state numbers).
    pub fn single(dfa: Dfa) -> Conjuncts {
        let w = bits_for(dfa.num_states());
        Conjuncts {
            atoms: dfa.atoms.clone(),
            dead: vec![dfa.dead_states()],
            parts: vec![dfa],
            offsets: vec![0],
            widths: vec![w],
            sink: None,
            raws: Vec::new(),
        }
    }

    /// The minimal DFAs of the top-level conjuncts of `f` (one part when `f` is not a
    /// conjunction of at least two temporal formulas), each by the compositional
    /// translation.
    ///
    /// # Errors
    /// As [`Dfa::from_formula`]; also a code wider than 63 bits (as a state limit).
    pub fn from_formula(f: &Formula, limits: &DfaLimits) -> Result<Conjuncts, DfaError> {
        let (atoms, mut arena, root) = super::nnf_of(f)?;
        let n = atoms.len() as u32;
        let raws = compose::conjuncts(&mut arena, root, n, limits)?;
        let parts: Vec<Dfa> = raws
            .iter()
            .map(|r| Dfa::from_raw(atoms.clone(), r))
            .collect();
        let widths: Vec<u32> = parts.iter().map(|d| bits_for(d.num_states())).collect();
        let mut offsets = Vec::with_capacity(widths.len());
        let mut at = 0u32;
        for w in &widths {
            offsets.push(at);
            at += w;
        }
        let dead: Vec<Vec<bool>> = parts.iter().map(Dfa::dead_states).collect();
        let sink =
            (parts.len() > 1 && dead.iter().any(|d| d.contains(&true))).then_some(1u64 << at);
        if at + u32::from(sink.is_some()) > 63 {
            return Err(DfaError::StateLimit {
                limit: usize::MAX >> 1,
            });
        }
        Ok(Conjuncts {
            atoms,
            parts,
            offsets,
            widths,
            sink,
            dead,
            raws,
        })
    }

    /// Number of parts.
    pub fn len(&self) -> usize {
        self.parts.len()
    }

    /// Whether there are no parts (never: a formula has at least one).
    pub fn is_empty(&self) -> bool {
        self.parts.is_empty()
    }

    /// Total bits of a code (the parts' and the sink's).
    pub fn bits(&self) -> u32 {
        self.widths.iter().sum::<u32>() + u32::from(self.sink.is_some())
    }

    /// The number of values a code's variable ranges over: the part's state count for
    /// one part, else every bit pattern of the parts' bits.
    pub fn domain(&self) -> u64 {
        if self.parts.len() == 1 {
            self.parts[0].num_states() as u64
        } else {
            1u64 << self.bits()
        }
    }

    /// The number of states of the parts' product (the enumerated DFA's states for one
    /// part).
    pub fn product_size(&self) -> u128 {
        self.parts.iter().map(|d| d.num_states() as u128).product()
    }

    /// The state of part `i` in `code`.
    pub fn part_state(&self, code: u64, i: usize) -> usize {
        ((code >> self.offsets[i]) & ((1u64 << self.widths[i]) - 1)) as usize
    }

    /// The code of the parts' states.
    pub fn encode(&self, states: &[usize]) -> u64 {
        states
            .iter()
            .zip(&self.offsets)
            .fold(0u64, |c, (&q, &o)| c | (q as u64) << o)
    }

    /// The initial code (every part in its initial state 0).
    pub fn initial(&self) -> u64 {
        0
    }

    /// The successor of `code` on `letter` (the sink when some part is dead).
    pub fn step(&self, code: u64, letter: u64) -> u64 {
        if Some(code) == self.sink {
            return code;
        }
        let next: Vec<usize> = (0..self.parts.len())
            .map(|i| self.parts[i].step(self.part_state(code, i), letter))
            .collect();
        match self.sink {
            Some(s) if next.iter().enumerate().any(|(i, &q)| self.dead[i][q]) => s,
            _ => self.encode(&next),
        }
    }

    /// Whether every part accepts in `code`.
    pub fn accepting(&self, code: u64) -> bool {
        Some(code) != self.sink
            && (0..self.parts.len()).all(|i| self.parts[i].accepting[self.part_state(code, i)])
    }

    /// The atoms as strings, in letter-bit order.
    pub fn atom_names(&self) -> Vec<String> {
        self.atoms.iter().map(|a| a.to_string()).collect()
    }

    /// The reachable product of the parts as one DFA: minimised (the task's minimal DFA),
    /// or not, but for the sink (the automaton the symbolic product runs, for
    /// cross-checks).
    ///
    /// # Errors
    /// [`DfaError`] on a limit.
    pub fn product(&self, minimise: bool, limits: &DfaLimits) -> Result<Dfa, DfaError> {
        if self.raws.is_empty() {
            return Ok(self.parts[0].clone());
        }
        if minimise {
            let raw = compose::conjoin_all(&self.raws, limits)?;
            return Ok(Dfa::from_raw(self.atoms.clone(), &raw));
        }
        let (raw, block, count) = compose::conjoin_with_sink(&self.raws, limits)?;
        Ok(Dfa::quotient(self.atoms.clone(), &raw, &block, count))
    }
}
