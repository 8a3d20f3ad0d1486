//! Temporal operators on minimal DFAs: the automaton of `X f`, `WX f`, `a U f` and
//! `a R f` (`a` propositional) from the minimal DFA of `f`, for the compositional
//! translation (`compose`). Progression of a formula whose temporal operators nest deeply
//! (`p1 U (p2 U (... U pn))`, the competition's Uright family) builds obligation sets far
//! larger than the minimal DFA (n + 1 states); these constructions only ever hold sets of
//! states of the operand's minimal DFA, which is minimised again after every operator.
//!
//! The operand's DFA `D` accepts the non-empty traces satisfying `f` (the empty trace is
//! rejected: state 0 never accepts). On a trace `w` of length `n`:
//!
//! - `X f` holds iff `n >= 2` and `D` accepts `w[1..]`: a new initial state moves to `D`'s
//!   initial state on every letter.
//! - `WX f` holds iff `n = 1` or `D` accepts `w[1..]`: as `X f`, through an accepting copy
//!   of `D`'s initial state.
//! - `a U f` holds iff some `j < n` has `D` accepting `w[j..]` and `a` at every `k < j`.
//!   The automaton runs a copy of `D` from every position `j` at which `a` held so far:
//!   its state is `(open, S)`, `S` the set of states of the running copies and `open`
//!   whether `a` held at every position read. Reading `σ` moves every copy in `S` and,
//!   when `open`, starts one more from `D`'s initial state; `open` stays while `a(σ)`. It
//!   accepts when some copy accepts.
//! - `a R f` holds iff every `j < n` has `D` accepting `w[j..]` or `a` at some `k < j`:
//!   the same copies, started while `a` has not held yet, and it accepts when every copy
//!   accepts (and the trace is not empty).
//!
//! Copies that can no longer matter are dropped: under `U` a copy in `D`'s dead state (from
//! which nothing is accepted), under `R` a copy in `D`'s universal state (from which
//! everything is); a copy in the other of the two decides the whole state (accept
//! everything under `U`, nothing under `R`). A minimal DFA has at most one state of each
//! kind. The initial state is kept apart from every later state because it alone rejects
//! as the empty trace does.

use rustc_hash::FxHashMap as HashMap;

use super::build::{dead_states, successors};
use super::build::{AtomDag, Child, RawDfa};
use super::{DfaError, DfaLimits};

/// The automaton of `X f` (or `WX f` when `weak`) from the minimal DFA of `f`.
pub(crate) fn next(f: &RawDfa, weak: bool) -> RawDfa {
    let shift = if weak { 2 } else { 1 };
    let mut dags = Vec::with_capacity(f.dags.len() + shift as usize);
    let mut accepting = Vec::with_capacity(dags.capacity());
    dags.push(AtomDag {
        nodes: Vec::new(),
        root: Some(Child::Leaf(1)),
    });
    accepting.push(false);
    if weak {
        dags.push(shifted(&f.dags[0], shift));
        accepting.push(true);
    }
    dags.extend(f.dags.iter().map(|d| shifted(d, shift)));
    accepting.extend_from_slice(&f.accepting);
    RawDfa { dags, accepting }
}

/// The minimal DFA of `X f` from the minimal DFA of `f`, without a minimisation: the new
/// initial state (rejecting, every letter to `f`'s initial state) is equivalent to a state
/// of `f` only if that state rejects and moves to `f`'s initial state on every letter
/// (states of a minimal DFA are pairwise inequivalent); then that state is the initial
/// one, else the shifted automaton is minimal (every state reachable, all distinct).
pub(crate) fn next_minimal(f: &RawDfa) -> RawDfa {
    let same = (0..f.dags.len())
        .find(|&s| !f.accepting[s] && successors(&f.dags[s]).iter().all(|&t| t == 0));
    match same {
        None => next(f, false),
        Some(s) => renumbered(f, s),
    }
}

/// `f` with state `s` as the initial one, states breadth-first from it (all of `f`'s
/// states are reachable from `s` here: `s` moves to `f`'s initial state).
fn renumbered(f: &RawDfa, s: usize) -> RawDfa {
    let n = f.dags.len();
    let mut number = vec![u32::MAX; n];
    let mut order = vec![s];
    number[s] = 0;
    let mut i = 0;
    while i < order.len() {
        for t in successors(&f.dags[order[i]]) {
            if number[t] == u32::MAX {
                number[t] = order.len() as u32;
                order.push(t);
            }
        }
        i += 1;
    }
    let rename = |c: Child| match c {
        Child::Leaf(t) => Child::Leaf(number[t as usize]),
        c => c,
    };
    RawDfa {
        dags: order
            .iter()
            .map(|&q| AtomDag {
                nodes: f.dags[q]
                    .nodes
                    .iter()
                    .map(|&(v, h, l)| (v, rename(h), rename(l)))
                    .collect(),
                root: f.dags[q].root.map(rename),
            })
            .collect(),
        accepting: order.iter().map(|&q| f.accepting[q]).collect(),
    }
}

fn shifted(d: &AtomDag, by: u32) -> AtomDag {
    let s = |c: Child| match c {
        Child::Leaf(t) => Child::Leaf(t + by),
        n => n,
    };
    AtomDag {
        nodes: d.nodes.iter().map(|&(v, h, l)| (v, s(h), s(l))).collect(),
        root: d.root.map(s),
    }
}

/// `U` or `R`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Binary {
    Until,
    Release,
}

/// A state of the construction: the initial one, or `(open, sorted copies)`.
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
enum Key {
    Initial,
    Copies(bool, Vec<u32>),
}

/// Largest number of states of the construction, per state of the operand, before
/// `binary` gives up (plus a constant): sets of copies that do not collapse mean that
/// progression, whose obligations can share what the copies cannot, is the better method
/// (the competition's counters: `G` of a 1,028-state conjunction of one-step lookaheads,
/// 10.7 s as copies against 0.98 s by progression).
const COPIES_PER_STATE: usize = 16;

/// Most nodes of the synchronous walks of the language inclusion of an operand of `n`
/// states and `nodes` diagram nodes before it gives up (then no copy is pruned by
/// inclusion): a walk of two states costs about their diagrams' nodes, so about
/// `2 n nodes` in all where the diagrams are alike (the nested untils, whose diagrams
/// double with every level: 65,518 nodes at 17 states), and far more where they are not
/// (165^2 pairs took 33 s on Nim 4, `G` of a 165-state operand; 0.3 s by progression).
fn inclusion_budget(n: usize, nodes: usize) -> usize {
    (1 << 20) + 4 * n * nodes
}

/// Most nodes of the synchronous walks of one `binary` construction before it gives up:
/// many copies of an operand with large diagrams make the walks expensive long before
/// their states are many. (`p1 U (... U p19)` walks about 2^22 at its top level.)
const COPY_WALK_NODES: usize = 1 << 24;

/// The automaton of `a U f` or `a R f` from the minimal DFA `a` of the propositional
/// left side (its initial state's diagram says, by the acceptance of the leaf a letter
/// reaches, whether the letter satisfies it) and the minimal DFA of `f`; `None` when `f`
/// is too large for the inclusion pruning (more than `INCLUSION_STATES` states) or the
/// sets of copies grow past `COPIES_PER_STATE` times its states: the caller translates
/// the formula by progression then.
pub(crate) fn binary(
    op: Binary,
    a: &RawDfa,
    f: &RawDfa,
    limits: &DfaLimits,
) -> Result<Option<RawDfa>, DfaError> {
    if f.dags.len() > INCLUSION_STATES {
        return Ok(None);
    }
    let budget = COPIES_PER_STATE * f.dags.len() + 256;
    let mut walked = 0usize;
    let dead = dead_states(f);
    let flipped: Vec<bool> = f.accepting.iter().map(|&x| !x).collect();
    let universal = super::dead_of(&flipped, |s| successors(&f.dags[s]));
    // Under U a dead copy is dropped and a universal one decides; under R the other way.
    let (dropped, deciding) = match op {
        Binary::Until => (dead, universal),
        Binary::Release => (universal, dead),
    };
    let within = inclusion(f);
    // Under U a copy whose language lies inside another copy's adds nothing; under R one
    // whose language contains another's.
    let redundant = |s: u32, t: u32| match (&within, op) {
        (None, _) => false,
        (Some(w), Binary::Until) => w[s as usize][t as usize],
        (Some(w), Binary::Release) => w[t as usize][s as usize],
    };
    let mut keys = vec![Key::Initial];
    let mut index: HashMap<Key, u32> = HashMap::default();
    index.insert(Key::Initial, 0);
    let mut dags = Vec::new();
    let mut accepting = Vec::new();
    let mut next = 0;
    while next < keys.len() {
        if next % 256 == 0 && limits.expired() {
            return Err(DfaError::Timeout);
        }
        let (open, copies) = match &keys[next] {
            Key::Initial => (true, Vec::new()),
            Key::Copies(o, s) => (*o, s.clone()),
        };
        accepting.push(match (&keys[next], op) {
            (Key::Initial, _) => false,
            (_, Binary::Until) => copies.iter().any(|&s| f.accepting[s as usize]),
            (_, Binary::Release) => copies.iter().all(|&s| f.accepting[s as usize]),
        });
        // Participants: when open, `a`'s diagram and a new copy; then the running copies.
        let mut dl: Vec<&AtomDag> = Vec::with_capacity(copies.len() + 2);
        if open {
            dl.push(&a.dags[0]);
            dl.push(&f.dags[0]);
        }
        dl.extend(copies.iter().map(|&s| &f.dags[s as usize]));
        let roots: Vec<Child> = dl.iter().map(|d| root(d)).collect();
        let mut walk = Walk {
            dl: &dl,
            dag: AtomDag::default(),
            memo: HashMap::default(),
            walked: &mut walked,
            most: COPY_WALK_NODES,
            over: Halt::Budget,
            leaf: |ts: &[u32]| -> Result<u32, Halt> {
                let (open, started) = if open {
                    let holds = a.accepting[ts[0] as usize];
                    let stays = match op {
                        Binary::Until => holds,
                        Binary::Release => !holds,
                    };
                    (stays, &ts[1..])
                } else {
                    (false, ts)
                };
                let key = if let Some(&d) = started.iter().find(|&&s| deciding[s as usize]) {
                    Key::Copies(false, vec![d])
                } else {
                    let mut s: Vec<u32> = started
                        .iter()
                        .copied()
                        .filter(|&s| !dropped[s as usize])
                        .collect();
                    s.sort_unstable();
                    s.dedup();
                    let kept: Vec<u32> = s
                        .iter()
                        .copied()
                        .filter(|&x| !s.iter().any(|&y| y != x && redundant(x, y)))
                        .collect();
                    Key::Copies(open, kept)
                };
                if let Some(&i) = index.get(&key) {
                    return Ok(i);
                }
                if keys.len() >= limits.max_states {
                    return Err(Halt::Dfa(DfaError::StateLimit {
                        limit: limits.max_states,
                    }));
                }
                if keys.len() >= budget {
                    return Err(Halt::Budget);
                }
                let i = keys.len() as u32;
                index.insert(key.clone(), i);
                keys.push(key);
                Ok(i)
            },
        };
        let root = match walk.tuple(roots) {
            Ok(r) => r,
            Err(Halt::Budget) => return Ok(None),
            Err(Halt::Dfa(e)) => return Err(e),
        };
        let mut dag = walk.dag;
        dag.root = Some(root);
        dags.push(dag);
        next += 1;
    }
    Ok(Some(RawDfa { dags, accepting }))
}

/// Largest operand for which the language inclusion between its states is computed
/// (pairs of states: 64^2; larger operands go to progression, see `binary`).
const INCLUSION_STATES: usize = 64;

/// `w[s][t]` = every word accepted from state `s` of the minimal DFA `f` is accepted from
/// `t` (the empty word by acceptance itself), or `None` when `f` is too large (more than
/// `INCLUSION_STATES` states, or its pairs' walks pass `inclusion_budget`). Inclusion
/// fails exactly at the pairs from which some word leads `s` to acceptance and `t` not:
/// the least fixpoint from the pairs `(accepting, rejecting)` backwards over the pairs'
/// successors, read off the synchronous walk of the two states' diagrams.
fn inclusion(f: &RawDfa) -> Option<Vec<Vec<bool>>> {
    let n = f.dags.len();
    if n > INCLUSION_STATES {
        return None;
    }
    let budget = inclusion_budget(n, f.dags.iter().map(|d| d.nodes.len()).sum());
    let mut preds: Vec<Vec<u32>> = vec![Vec::new(); n * n];
    let mut seen = rustc_hash::FxHashSet::default();
    let mut walked = 0usize;
    for s in 0..n {
        for t in 0..n {
            let mut out = Vec::new();
            seen.clear();
            leaf_pairs(
                &f.dags[s],
                root(&f.dags[s]),
                &f.dags[t],
                root(&f.dags[t]),
                &mut seen,
                &mut out,
            );
            walked += seen.len();
            if walked > budget {
                return None;
            }
            for (a, b) in out {
                preds[a as usize * n + b as usize].push((s * n + t) as u32);
            }
        }
    }
    let mut fails = vec![false; n * n];
    let mut stack: Vec<usize> = Vec::new();
    for s in 0..n {
        for t in 0..n {
            if f.accepting[s] && !f.accepting[t] {
                fails[s * n + t] = true;
                stack.push(s * n + t);
            }
        }
    }
    while let Some(p) = stack.pop() {
        for &q in &preds[p] {
            if !fails[q as usize] {
                fails[q as usize] = true;
                stack.push(q as usize);
            }
        }
    }
    Some(
        (0..n)
            .map(|s| (0..n).map(|t| !fails[s * n + t]).collect())
            .collect(),
    )
}

fn root(d: &AtomDag) -> Child {
    d.root.expect("a built state has a root")
}

/// The pairs of successors of two states' diagrams, letter by letter. (A walk of its own:
/// the general `Walk` with a two-state tuple made nested untils 1.8 times slower, its keys
/// being vectors.)
fn leaf_pairs(
    da: &AtomDag,
    a: Child,
    db: &AtomDag,
    b: Child,
    seen: &mut rustc_hash::FxHashSet<(Child, Child)>,
    out: &mut Vec<(u32, u32)>,
) {
    if !seen.insert((a, b)) {
        return;
    }
    let var = |d: &AtomDag, c: Child| match c {
        Child::Node(k) => d.nodes[k as usize].0,
        Child::Leaf(_) => u32::MAX,
    };
    let v = var(da, a).min(var(db, b));
    if v == u32::MAX {
        if let (Child::Leaf(x), Child::Leaf(y)) = (a, b) {
            out.push((x, y));
        }
        return;
    }
    let split = |d: &AtomDag, c: Child| match c {
        Child::Node(k) if d.nodes[k as usize].0 == v => {
            let (_, h, l) = d.nodes[k as usize];
            (h, l)
        }
        _ => (c, c),
    };
    let ((ah, al), (bh, bl)) = (split(da, a), split(db, b));
    leaf_pairs(da, ah, db, bh, seen, out);
    leaf_pairs(da, al, db, bl, seen, out);
}

/// Why the construction stopped: past its budget (progression takes over), or a limit.
#[derive(Clone)]
enum Halt {
    Budget,
    Dfa(DfaError),
}

/// The synchronous walk of several states' atom diagrams; `leaf` names the state a tuple
/// of successors makes.
struct Walk<'a, F, E> {
    dl: &'a [&'a AtomDag],
    dag: AtomDag,
    memo: HashMap<Vec<Child>, Child>,
    /// Nodes walked so far (over all states of the construction), at most `most`, past
    /// which the walk stops with `over`.
    walked: &'a mut usize,
    most: usize,
    over: E,
    leaf: F,
}

impl<E: Clone, F: FnMut(&[u32]) -> Result<u32, E>> Walk<'_, F, E> {
    fn tuple(&mut self, cs: Vec<Child>) -> Result<Child, E> {
        if let Some(&c) = self.memo.get(&cs) {
            return Ok(c);
        }
        *self.walked += 1;
        if *self.walked > self.most {
            return Err(self.over.clone());
        }
        let v = cs
            .iter()
            .zip(self.dl)
            .filter_map(|(&c, d)| match c {
                Child::Node(k) => Some(d.nodes[k as usize].0),
                Child::Leaf(_) => None,
            })
            .min();
        let c = match v {
            None => {
                let ts: Vec<u32> = cs
                    .iter()
                    .map(|c| match c {
                        Child::Leaf(t) => *t,
                        Child::Node(_) => unreachable!("every child is a leaf here"),
                    })
                    .collect();
                Child::Leaf((self.leaf)(&ts)?)
            }
            Some(v) => {
                let mut hi = Vec::with_capacity(cs.len());
                let mut lo = Vec::with_capacity(cs.len());
                for (&c, d) in cs.iter().zip(self.dl) {
                    match c {
                        Child::Node(k) if d.nodes[k as usize].0 == v => {
                            let (_, h, l) = d.nodes[k as usize];
                            hi.push(h);
                            lo.push(l);
                        }
                        _ => {
                            hi.push(c);
                            lo.push(c);
                        }
                    }
                }
                let h = self.tuple(hi)?;
                let l = self.tuple(lo)?;
                if h == l {
                    h
                } else {
                    self.dag.nodes.push((v, h, l));
                    Child::Node(self.dag.nodes.len() as u32 - 1)
                }
            }
        };
        self.memo.insert(cs, c);
        Ok(c)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dfa::minimize::minimal;

    /// The state reached from `s` on `letter` (bit `j` for atom `j`).
    fn step(f: &RawDfa, s: usize, letter: u64) -> usize {
        let d = &f.dags[s];
        let mut c = d.root.unwrap();
        loop {
            match c {
                Child::Leaf(t) => return t as usize,
                Child::Node(k) => {
                    let (v, h, l) = d.nodes[k as usize];
                    c = if letter >> v & 1 == 1 { h } else { l };
                }
            }
        }
    }

    fn accepts(f: &RawDfa, word: &[u64]) -> bool {
        !word.is_empty() && f.accepting[word.iter().fold(0, |s, &l| step(f, s, l))]
    }

    fn words(n: usize) -> Vec<Vec<u64>> {
        let mut out = vec![vec![]];
        for len in 1..=n {
            for bits in 0..(1u64 << len) {
                out.push((0..len).map(|i| bits >> i & 1).collect());
            }
        }
        out
    }

    /// One atom `a`: state 0 initial, `a` to the accepting sink 1, `!a` to 2; state 2 moves
    /// to 0 on every letter (so `X f`'s new initial state is state 2 of `f`).
    fn sample() -> RawDfa {
        let test_a = |hi: u32, lo: u32| AtomDag {
            nodes: vec![(0, Child::Leaf(hi), Child::Leaf(lo))],
            root: Some(Child::Node(0)),
        };
        let all = |t: u32| AtomDag {
            nodes: Vec::new(),
            root: Some(Child::Leaf(t)),
        };
        RawDfa {
            dags: vec![test_a(1, 2), all(1), all(0)],
            accepting: vec![false, true, false],
        }
    }

    #[test]
    fn next_of_a_minimal_dfa_is_minimal_and_shifts_the_language() {
        let f = sample();
        assert_eq!(minimal(&f).dags.len(), 3, "the sample is minimal");
        let x = next_minimal(&f);
        assert_eq!(x.dags.len(), minimal(&next(&f, false)).dags.len());
        assert_eq!(x.dags.len(), 3, "the new initial state is f's state 2");
        for w in words(6) {
            let want = w.len() >= 2 && accepts(&f, &w[1..]);
            assert_eq!(accepts(&x, &w), want, "X f on {w:?}");
            let weak = w.len() == 1 || (w.len() >= 2 && accepts(&f, &w[1..]));
            assert_eq!(accepts(&next(&f, true), &w), weak, "WX f on {w:?}");
        }
    }

    #[test]
    fn until_and_release_run_copies_of_the_operand() {
        let f = sample();
        // `a` is atom 0 itself: the minimal DFA of the letter test.
        let a = RawDfa {
            dags: vec![
                AtomDag {
                    nodes: vec![(0, Child::Leaf(1), Child::Leaf(2))],
                    root: Some(Child::Node(0)),
                },
                AtomDag {
                    nodes: Vec::new(),
                    root: Some(Child::Leaf(1)),
                },
                AtomDag {
                    nodes: Vec::new(),
                    root: Some(Child::Leaf(2)),
                },
            ],
            accepting: vec![false, true, false],
        };
        let holds = |l: u64| l & 1 == 1;
        let lim = DfaLimits::default();
        let u = binary(Binary::Until, &a, &f, &lim).unwrap().unwrap();
        let r = binary(Binary::Release, &a, &f, &lim).unwrap().unwrap();
        for w in words(7) {
            let n = w.len();
            let at = |j: usize| accepts(&f, &w[j..]);
            let until = (0..n).any(|j| at(j) && (0..j).all(|k| holds(w[k])));
            let release = n > 0 && (0..n).all(|j| at(j) || (0..j).any(|k| holds(w[k])));
            assert_eq!(accepts(&u, &w), until, "a U f on {w:?}");
            assert_eq!(accepts(&r, &w), release, "a R f on {w:?}");
        }
    }
}
