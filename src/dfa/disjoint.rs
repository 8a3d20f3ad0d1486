//! Conjunctions of parts over disjoint atoms, whose product is already minimal: the
//! minimal DFA held as its parts (issue 29), never enumerated until it is printed.
//!
//! `F a1 & ... & F aN` has the minimal DFA of `2^N` states, each with `2^k` successors
//! where `k` atoms are pending: `3^N` transitions in all, which a translation that builds
//! every state's successor diagram and then minimises pays for in full (0.7 s for N = 12,
//! 90 s for N = 16). When the conjuncts read pairwise disjoint atoms and each minimal part
//! has the two properties below, the product of the parts, with its dead tuples merged
//! into one sink, *is* the minimal DFA, so its size is known from the parts alone and the
//! transitions are only built when they are asked for.
//!
//! **Claim.** Let `D1 .. Dk` be minimal complete DFAs over pairwise disjoint sets of
//! atoms `A1 .. Ak`, and read each over the letters of `A = A1 ∪ .. ∪ Ak` by projection.
//! Suppose every part has
//!
//! - (P) *all lengths*: from every live state (one whose language is not empty), words of
//!   every length `n >= 1` are accepted; and
//! - (Q) *a letter apart*: any two distinct live states have, on some letter, distinct
//!   successors.
//!
//! Then two reachable tuples of live states with distinct components are inequivalent,
//! and a tuple with a dead component is equivalent to the empty language exactly. So the
//! reachable product with its dead tuples merged into one sink is minimal.
//!
//! **Proof.** A word `w` over `A` is accepted from a tuple `t` iff each projection
//! `π_i(w)` (a word over `A_i` of the same length) is accepted by `D_i` from `t_i`; the
//! projections of one word can be any words of one common length, since the atoms are
//! disjoint. A tuple with a dead component accepts nothing. A tuple of live states accepts
//! something: by (P) each part accepts a word of length 1 from its state; combine them.
//! Now let `t`, `t'` be tuples of live states with `t_i != t'_i`. By (Q) there is a letter
//! `σ` with `p = δ_i(t_i, σ) != δ_i(t'_i, σ) = p'`; as `D_i` is minimal, some word `v`
//! is accepted from one of `p`, `p'` and not the other, say from `p`. Then `u = σ v`, of
//! length `n >= 1`, is accepted by `D_i` from `t_i` and not from `t'_i`. By (P) every other
//! part `j` accepts some word `u_j` of length `n` from `t_j`; the word `w` with
//! `π_i(w) = u` and `π_j(w) = u_j` is accepted from `t` and not from `t'`. ∎
//!
//! A tuple is reachable iff some length `n` reaches each of its components in its part
//! (again by disjointness), so the reachable tuples are the union over `n` of the products
//! of the sets `R_i(n)` of states part `i` reaches in exactly `n` steps; the vector of
//! those sets is eventually periodic, and the union is over the vectors until the first
//! repeat.
//!
//! `F a` has the states "waiting" and "done": both live, every length from 1 accepted from
//! each, and on `!a` they stay apart. So (P) and (Q) hold and the claim gives the `2^N`
//! states of `F a1 & ... & F aN` without a product being built. `G a` (waiting, all `a`
//! so far, failed), `a U b` and `X a`'s part `a` do not all satisfy (P) (`X a` accepts no
//! word of length 1), and such conjunctions keep the product with minimisation.

use rustc_hash::FxHashSet as HashSet;

use super::build::RawDfa;
use super::build::{dead_states, successors};
use super::minimize::Reduced;

/// Most states a part may have for the checks here (bit sets of one word per part).
const MAX_PART_STATES: usize = 64;

/// Most tuples the reachable product may have for the count (a bit per tuple).
const MAX_TUPLES: u128 = 1 << 28;

/// Most distinct vectors of reached sets followed before giving up the shortcut.
const MAX_PHASES: usize = 4096;

/// The minimal DFA of a conjunction as its parts, when the claim of this module applies.
#[derive(Clone, Debug)]
pub(crate) struct Product {
    /// The parts, each minimal, over pairwise disjoint atoms.
    pub parts: Vec<RawDfa>,
    /// States of the minimal DFA: the reachable tuples of live states, and the sink.
    pub states: u128,
    /// Accepting states (tuples of accepting states).
    pub accepting: u128,
    /// Transitions (edges with distinct targets).
    pub transitions: u128,
}

/// The atoms `raw`'s diagrams read, as a mask.
fn support(raw: &RawDfa) -> u64 {
    raw.dags
        .iter()
        .flat_map(|d| d.nodes.iter().map(|&(v, _, _)| 1u64 << v))
        .fold(0, |m, b| m | b)
}

/// Each state's successors as a bit set.
fn succ_sets(raw: &RawDfa) -> Vec<u64> {
    raw.dags
        .iter()
        .map(|d| successors(d).iter().fold(0u64, |m, &t| m | 1 << t))
        .collect()
}

/// The states reached in one step from the set `s`.
fn image(succ: &[u64], s: u64) -> u64 {
    (0..succ.len())
        .filter(|&q| s >> q & 1 == 1)
        .fold(0, |m, q| m | succ[q])
}

/// (P): from every live state, an accepting state is reached in exactly `n` steps for
/// every `n >= 1` (followed until the reached set repeats).
fn all_lengths(raw: &RawDfa, succ: &[u64], dead: &[bool]) -> bool {
    let acc = raw
        .accepting
        .iter()
        .enumerate()
        .fold(0u64, |m, (q, &a)| if a { m | 1 << q } else { m });
    (0..succ.len()).filter(|&q| !dead[q]).all(|q| {
        let mut seen = HashSet::default();
        let mut s = image(succ, 1 << q);
        while seen.insert(s) {
            if s & acc == 0 || seen.len() > MAX_PHASES {
                return false;
            }
            s = image(succ, s);
        }
        true
    })
}

/// (Q): distinct live states have distinct successor functions (their diagrams, reduced
/// in one table with the states as leaves, have distinct roots).
fn letter_apart(raw: &RawDfa, dead: &[bool]) -> bool {
    let ids: Vec<u32> = (0..raw.dags.len() as u32).collect();
    let mut table = Reduced::new();
    let mut roots = HashSet::default();
    raw.dags
        .iter()
        .zip(dead)
        .filter(|(_, &d)| !d)
        .all(|(dag, _)| roots.insert(table.relabel(dag, &ids)))
}

impl Product {
    /// The product of `parts` (minimal DFAs) when it is the minimal DFA of their
    /// conjunction by this module's claim; `None` otherwise, or when it is too large to
    /// count here.
    pub(crate) fn of(parts: &[RawDfa]) -> Option<Product> {
        if parts.len() < 2 || parts.iter().any(|p| p.dags.len() > MAX_PART_STATES) {
            return None;
        }
        let mut seen_atoms = 0u64;
        for p in parts {
            let s = support(p);
            if s & seen_atoms != 0 {
                return None;
            }
            seen_atoms |= s;
        }
        let succ: Vec<Vec<u64>> = parts.iter().map(succ_sets).collect();
        let dead: Vec<Vec<bool>> = parts.iter().map(dead_states).collect();
        for ((p, s), d) in parts.iter().zip(&succ).zip(&dead) {
            if !all_lengths(p, s, d) || !letter_apart(p, d) {
                return None;
            }
        }
        let sizes: Vec<u128> = parts.iter().map(|p| p.dags.len() as u128).collect();
        if sizes.iter().product::<u128>() > MAX_TUPLES {
            return None;
        }
        // The vectors of sets reached in exactly n steps, n = 0 up to the first repeat.
        let mut phases: Vec<Vec<u64>> = Vec::new();
        let mut seen: HashSet<Vec<u64>> = HashSet::default();
        let mut v: Vec<u64> = vec![1; parts.len()];
        while seen.insert(v.clone()) {
            if phases.len() >= MAX_PHASES {
                return None;
            }
            phases.push(v.clone());
            v = v.iter().zip(&succ).map(|(&s, sc)| image(sc, s)).collect();
        }
        // The reachable tuples of live states, one bit each (mixed radix), and whether
        // some reachable tuple has a dead component.
        let live: Vec<u64> = dead
            .iter()
            .map(|d| {
                d.iter()
                    .enumerate()
                    .fold(0u64, |m, (q, &x)| if x { m } else { m | 1 << q })
            })
            .collect();
        let total = sizes.iter().product::<u128>() as usize;
        let mut reached = vec![0u64; total.div_ceil(64)];
        let mut sink = false;
        for ph in &phases {
            sink |= ph.iter().zip(&live).any(|(&s, &l)| s & !l != 0);
            let sets: Vec<Vec<usize>> = ph
                .iter()
                .zip(&live)
                .map(|(&s, &l)| (0..64).filter(|&q| (s & l) >> q & 1 == 1).collect())
                .collect();
            for_each_tuple(&sets, &mut |t| {
                let i = index(t, &sizes);
                reached[i / 64] |= 1 << (i % 64);
            });
        }
        // Count states, accepting ones and transitions over the reached tuples.
        let mut states = 0u128;
        let mut accepting = 0u128;
        let mut transitions = 0u128;
        let mut t = vec![0usize; parts.len()];
        // Per part and state: live successors, and whether a dead one is among them.
        let fan: Vec<Vec<(u128, bool)>> = succ
            .iter()
            .zip(&live)
            .map(|(sc, &l)| {
                sc.iter()
                    .map(|&s| (u128::from((s & l).count_ones()), s & !l != 0))
                    .collect()
            })
            .collect();
        for i in 0..total {
            if reached[i / 64] >> (i % 64) & 1 == 0 {
                continue;
            }
            unindex(i, &sizes, &mut t);
            states += 1;
            if t.iter().zip(parts).all(|(&q, p)| p.accepting[q]) {
                accepting += 1;
            }
            let live_targets: u128 = t.iter().zip(&fan).map(|(&q, f)| f[q].0).product();
            let to_sink = t.iter().zip(&fan).any(|(&q, f)| f[q].1);
            transitions += live_targets + u128::from(to_sink);
        }
        if sink {
            states += 1;
            transitions += 1;
        }
        Some(Product {
            parts: parts.to_vec(),
            states,
            accepting,
            transitions,
        })
    }
}

/// The mixed-radix number of tuple `t`.
fn index(t: &[usize], sizes: &[u128]) -> usize {
    t.iter()
        .zip(sizes)
        .fold(0usize, |i, (&q, &n)| i * n as usize + q)
}

/// The tuple of mixed-radix number `i`.
fn unindex(mut i: usize, sizes: &[u128], t: &mut [usize]) {
    for (q, &n) in t.iter_mut().zip(sizes).rev() {
        *q = i % n as usize;
        i /= n as usize;
    }
}

/// Calls `f` on every tuple of the product of `sets` (none when one is empty).
fn for_each_tuple(sets: &[Vec<usize>], f: &mut dyn FnMut(&[usize])) {
    if sets.iter().any(Vec::is_empty) {
        return;
    }
    let mut pos = vec![0usize; sets.len()];
    let mut t: Vec<usize> = sets.iter().map(|s| s[0]).collect();
    loop {
        f(&t);
        let mut k = sets.len();
        loop {
            if k == 0 {
                return;
            }
            k -= 1;
            pos[k] += 1;
            if pos[k] < sets[k].len() {
                t[k] = sets[k][pos[k]];
                break;
            }
            pos[k] = 0;
            t[k] = sets[k][0];
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dfa::build::{AtomDag, Child};

    /// The raw minimal DFA of `F a` on atom `v`: state 0 waiting, 1 done.
    fn eventually(v: u32) -> RawDfa {
        let wait = AtomDag {
            nodes: vec![(v, Child::Leaf(1), Child::Leaf(0))],
            root: Some(Child::Node(0)),
        };
        let done = AtomDag {
            nodes: vec![],
            root: Some(Child::Leaf(1)),
        };
        RawDfa {
            dags: vec![wait, done],
            accepting: vec![false, true],
        }
    }

    #[test]
    fn eventualities_over_disjoint_atoms_count_without_a_product() {
        let parts: Vec<RawDfa> = (0..10).map(eventually).collect();
        let p = Product::of(&parts).expect("the claim applies");
        assert_eq!(p.states, 1024);
        assert_eq!(p.accepting, 1);
        // Each state with k pending atoms has 2^k successors: 3^10 in all.
        assert_eq!(p.transitions, 59_049);
        // Shared atoms: no shortcut.
        assert!(Product::of(&[eventually(0), eventually(0)]).is_none());
    }

    #[test]
    fn a_part_without_every_length_is_refused() {
        // `X a`'s shape: 0 -> 1 on anything, 1 -> 2 on a else 3; 2 accepting sink, 3 dead.
        let any = |t| AtomDag {
            nodes: vec![],
            root: Some(Child::Leaf(t)),
        };
        let next = RawDfa {
            dags: vec![
                any(1),
                AtomDag {
                    nodes: vec![(1, Child::Leaf(2), Child::Leaf(3))],
                    root: Some(Child::Node(0)),
                },
                any(2),
                any(3),
            ],
            accepting: vec![false, false, true, false],
        };
        assert!(Product::of(&[eventually(0), next]).is_none());
    }
}
