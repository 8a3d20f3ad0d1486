//! # Finite-trace semantics
//!
//! A direct, deliberately naive evaluator of Definition 3 of the paper with the derived
//! operators of SPEC 4. It shares no code with the DFA translation and is the oracle the
//! tests check the translation against.

use super::syntax::{Atom, Formula};

/// A letter of a trace: bit `j` is set when the `j`-th atom of the alphabet holds.
pub type Letter = u64;

/// Whether the non-empty `trace` satisfies `f` at position 0. `alphabet` gives the atom of
/// each bit; an atom missing from it is false everywhere.
///
/// # Panics
/// Never for a non-empty trace; an empty trace satisfies nothing (returns false).
pub fn satisfies(f: &Formula, trace: &[Letter], alphabet: &[Atom]) -> bool {
    !trace.is_empty() && holds_at(f, trace, alphabet, 0)
}

/// Whether position `i` of `trace` (with `i < trace.len()`) is a model of `f`.
pub fn holds_at(f: &Formula, trace: &[Letter], alphabet: &[Atom], i: usize) -> bool {
    let n = trace.len();
    let at = |g: &Formula, j: usize| holds_at(g, trace, alphabet, j);
    match f {
        Formula::True => true,
        Formula::False => false,
        Formula::Last => i + 1 == n,
        Formula::Atom(a) => match alphabet.iter().position(|b| b == a) {
            Some(j) => trace[i] >> j & 1 == 1,
            None => false,
        },
        Formula::Not(g) => !at(g, i),
        Formula::And(a, b) => at(a, i) && at(b, i),
        Formula::Or(a, b) => at(a, i) || at(b, i),
        Formula::Implies(a, b) => !at(a, i) || at(b, i),
        Formula::Iff(a, b) => at(a, i) == at(b, i),
        Formula::Next(g) => i + 1 < n && at(g, i + 1),
        Formula::WeakNext(g) => i + 1 >= n || at(g, i + 1),
        Formula::Eventually(g) => (i..n).any(|j| at(g, j)),
        Formula::Always(g) => (i..n).all(|j| at(g, j)),
        Formula::Until(a, b) => (i..n).any(|j| at(b, j) && (i..j).all(|k| at(a, k))),
        // f R g = !(!f U !g): g holds up to and including the first f, or forever.
        Formula::Release(a, b) => !(i..n).any(|j| !at(b, j) && (i..j).all(|k| !at(a, k))),
        // f W g = (f U g) | G f.
        Formula::WeakUntil(a, b) => {
            (i..n).any(|j| at(b, j) && (i..j).all(|k| at(a, k))) || (i..n).all(|j| at(a, j))
        }
    }
}
