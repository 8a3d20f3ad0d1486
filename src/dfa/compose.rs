//! Compositional translation: the Boolean structure of a formula is translated by
//! product of the minimal DFAs of its parts, minimising after every product.
//!
//! A formula in negation normal form is a Boolean combination (`And`, `Or`) of *temporal
//! leaves*. Each leaf goes to progression (`build`) and is minimised; the DFAs of the
//! children of an `And` or `Or` are combined two at a time, always the two smallest first
//! (as Lydia does), and every product is minimised before it is combined again. The
//! result is the same minimal DFA as progression of the whole formula (the minimal
//! complete DFA of a language is unique up to numbering), but the intermediate automata
//! stay minimal: progression of a conjunction builds obligation sets whose number can be
//! far larger than the minimal DFA (random conjunctions of the synthesis competition's
//! finite-trace track: 2 or 3 minimal states, progression out of memory).
//!
//! Children without temporal operators are one leaf together (progression of a
//! propositional formula costs nothing, a product of their 3-state DFAs would), and a
//! junction with at most one temporal child goes to progression whole: composition pays
//! only where at least two temporal parts are combined.
//!
//! All leaves share one progression `Translator` (one manager, the obligations found so
//! far), so the setup is paid once and equal obligations are progressed once.
//!
//! The product works on the automata's atom diagrams (`AtomDag`), so it needs no decision
//! diagram manager: the diagram of a product state is the synchronous walk of the two
//! diagrams, atoms in their common order, with pairs of successors as leaves.

use std::collections::BinaryHeap;

use rustc_hash::FxHashMap as HashMap;

use super::build::{dead_states, AtomDag, Child, RawDfa, Translator};
use super::minimize::minimal;
use super::nnf::{Arena, Node, NodeId};
use super::operators::{self, Binary};
use super::{DfaError, DfaLimits};

/// How a junction's acceptance combines its parts'.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Junction {
    And,
    Or,
}

/// Whether the subformula `id` has a temporal operator.
fn temporal(arena: &Arena, id: NodeId, memo: &mut HashMap<NodeId, bool>) -> bool {
    if let Some(&t) = memo.get(&id) {
        return t;
    }
    let t = match arena.get(id) {
        Node::True | Node::False | Node::Lit(..) => false,
        Node::And(cs) | Node::Or(cs) => {
            let cs = cs.clone();
            cs.iter().any(|&c| temporal(arena, c, memo))
        }
        Node::Next(_) | Node::WeakNext(_) | Node::Until(..) | Node::Release(..) => true,
    };
    memo.insert(id, t);
    t
}

/// The temporal parts of the junction `id` (its children, the propositional ones joined
/// into one), or `None` when `id` is a leaf or has fewer than `at_least` temporal parts.
fn parts(
    arena: &mut Arena,
    id: NodeId,
    memo: &mut HashMap<NodeId, bool>,
    at_least: usize,
) -> Option<(Junction, Vec<NodeId>)> {
    let (j, cs) = match arena.get(id) {
        Node::And(cs) => (Junction::And, cs.clone()),
        Node::Or(cs) => (Junction::Or, cs.clone()),
        _ => return None,
    };
    let (temp, prop): (Vec<NodeId>, Vec<NodeId>) =
        cs.into_iter().partition(|&c| temporal(arena, c, memo));
    if temp.len() < at_least {
        return None;
    }
    let mut out = temp;
    if !prop.is_empty() {
        out.push(match j {
            Junction::And => arena.and(prop),
            Junction::Or => arena.or(prop),
        });
    }
    Some((j, out))
}

/// The minimal DFA of `id`, held as its parts where it is a conjunction whose product is
/// minimal as it stands ([`super::disjoint`]), else as a raw automaton (state 0 initial,
/// every state distinct).
pub(crate) fn translate_held(
    arena: &mut Arena,
    id: NodeId,
    n_atoms: u32,
    limits: &DfaLimits,
) -> Result<Held, DfaError> {
    let mut memo = Memo::default();
    let mut t = Translator::new(n_atoms);
    match parts(arena, id, &mut memo.temporal, 2) {
        Some((Junction::And, cs)) => {
            let parts = cs
                .into_iter()
                .map(|c| go(arena, c, &mut t, limits, &mut memo))
                .collect::<Result<Vec<_>, _>>()?;
            match super::disjoint::Product::of(&parts) {
                Some(p) => Ok(Held::Product(p)),
                None => Ok(Held::Raw(combine(parts, Junction::And, limits)?)),
            }
        }
        _ => Ok(Held::Raw(go(arena, id, &mut t, limits, &mut memo)?)),
    }
}

/// A minimal DFA before its transitions are written out.
#[derive(Clone, Debug)]
pub(crate) enum Held {
    /// Every state's successor diagram.
    Raw(RawDfa),
    /// The parts of a conjunction whose product is minimal.
    Product(super::disjoint::Product),
}

/// The minimal DFAs of the top-level conjuncts of `id` (its temporal conjuncts, the
/// propositional ones joined into one), or of `id` itself when it is not a conjunction of
/// at least two temporal parts.
pub(crate) fn conjuncts(
    arena: &mut Arena,
    id: NodeId,
    n_atoms: u32,
    limits: &DfaLimits,
) -> Result<Vec<RawDfa>, DfaError> {
    let mut memo = Memo::default();
    let mut t = Translator::new(n_atoms);
    match parts(arena, id, &mut memo.temporal, 2) {
        Some((Junction::And, cs)) => cs
            .into_iter()
            .map(|c| go(arena, c, &mut t, limits, &mut memo))
            .collect(),
        _ => Ok(vec![go(arena, id, &mut t, limits, &mut memo)?]),
    }
}

/// The minimal DFA of the conjunction of `parts` (at least one).
pub(crate) fn conjoin_all(parts: &[RawDfa], limits: &DfaLimits) -> Result<RawDfa, DfaError> {
    combine(parts.to_vec(), Junction::And, limits)
}

/// The reachable product of `parts` (at least one) with every state in which some part is
/// dead merged into one sink: the automaton of [`super::Conjuncts`]' codes. Returns the
/// product and, for each of its states, its block (the sink's block is shared).
pub(crate) fn conjoin_with_sink(
    parts: &[RawDfa],
    limits: &DfaLimits,
) -> Result<(RawDfa, Vec<u32>, usize), DfaError> {
    let mut acc = parts[0].clone();
    let mut dead = dead_states(&acc);
    for p in &parts[1..] {
        let (prod, pairs) = product(&acc, p, Junction::And, limits)?;
        let dp = dead_states(p);
        dead = pairs
            .iter()
            .map(|&(a, b)| dead[a as usize] || dp[b as usize])
            .collect();
        acc = prod;
    }
    // Live states keep their own block; the dead ones share the first dead state's.
    let mut block = Vec::with_capacity(dead.len());
    let mut sink = None;
    let mut count = 0u32;
    for &d in &dead {
        if d {
            let b = *sink.get_or_insert_with(|| {
                count += 1;
                count - 1
            });
            block.push(b);
        } else {
            block.push(count);
            count += 1;
        }
    }
    Ok((acc, block, count as usize))
}

/// Whether `id` is translated by composition: a junction of at least two temporal parts,
/// or of one that composes; `X`/`WX` of a temporal formula; `U`/`R` with a propositional
/// left side and a temporal right side. Everything else goes to progression whole (where
/// the operands are propositional, progression is as small as the minimal DFA).
fn composes(arena: &mut Arena, id: NodeId, memo: &mut Memo) -> bool {
    if let Some(&c) = memo.composes.get(&id) {
        return c;
    }
    let c = match arena.get(id).clone() {
        Node::True | Node::False | Node::Lit(..) => false,
        Node::Next(f) | Node::WeakNext(f) => temporal(arena, f, &mut memo.temporal),
        Node::Until(a, f) | Node::Release(a, f) => {
            !temporal(arena, a, &mut memo.temporal) && temporal(arena, f, &mut memo.temporal)
        }
        Node::And(cs) | Node::Or(cs) => {
            let temp: Vec<NodeId> = cs
                .into_iter()
                .filter(|&c| temporal(arena, c, &mut memo.temporal))
                .collect();
            temp.len() >= 2 || temp.iter().any(|&c| composes(arena, c, memo))
        }
    };
    memo.composes.insert(id, c);
    c
}

/// What `go` remembers per subformula.
#[derive(Default)]
struct Memo {
    temporal: HashMap<NodeId, bool>,
    composes: HashMap<NodeId, bool>,
}

fn go(
    arena: &mut Arena,
    id: NodeId,
    t: &mut Translator,
    limits: &DfaLimits,
    memo: &mut Memo,
) -> Result<RawDfa, DfaError> {
    if !composes(arena, id, memo) {
        let raw = t.build(arena, id, limits)?;
        return Ok(minimal(&raw));
    }
    match arena.get(id).clone() {
        Node::Next(f) => Ok(operators::next_minimal(&go(arena, f, t, limits, memo)?)),
        Node::WeakNext(f) => Ok(minimal(&operators::next(
            &go(arena, f, t, limits, memo)?,
            true,
        ))),
        Node::Until(a, f) | Node::Release(a, f) => {
            let op = match arena.get(id) {
                Node::Until(..) => Binary::Until,
                _ => Binary::Release,
            };
            let left = minimal(&t.build(arena, a, limits)?);
            let right = go(arena, f, t, limits, memo)?;
            match operators::binary(op, &left, &right, limits)? {
                Some(raw) => Ok(minimal(&raw)),
                // Progression with a translator of its own: the obligations the operand's
                // parts left in the shared one slow it down (the competition's counters:
                // 1.63 s against 0.39 s).
                None => Ok(minimal(
                    &Translator::new(t.n_atoms()).build(arena, id, limits)?,
                )),
            }
        }
        Node::And(_) | Node::Or(_) => {
            let (j, cs) = parts(arena, id, &mut memo.temporal, 1)
                .expect("a junction that composes has a temporal part");
            let parts = cs
                .into_iter()
                .map(|c| go(arena, c, t, limits, memo))
                .collect::<Result<Vec<_>, _>>()?;
            combine(parts, j, limits)
        }
        Node::True | Node::False | Node::Lit(..) => unreachable!("literals do not compose"),
    }
}

/// The minimal product of `parts` (at least one) under the junction: the smallest two
/// first, each product minimised; ties by order of appearance, so the result does not
/// depend on the heap's internals.
fn combine(parts: Vec<RawDfa>, j: Junction, limits: &DfaLimits) -> Result<RawDfa, DfaError> {
    let mut heap: BinaryHeap<std::cmp::Reverse<(usize, usize)>> = BinaryHeap::new();
    let mut slots: Vec<Option<RawDfa>> = Vec::with_capacity(2 * parts.len());
    for d in parts {
        heap.push(std::cmp::Reverse((d.dags.len(), slots.len())));
        slots.push(Some(d));
    }
    loop {
        let std::cmp::Reverse((_, a)) = heap.pop().expect("a junction has parts");
        let Some(std::cmp::Reverse((_, b))) = heap.pop() else {
            return Ok(slots[a].take().expect("each part is combined once"));
        };
        let (x, y) = (
            slots[a].take().expect("each part is combined once"),
            slots[b].take().expect("each part is combined once"),
        );
        let p = minimal(&product(&x, &y, j, limits)?.0);
        heap.push(std::cmp::Reverse((p.dags.len(), slots.len())));
        slots.push(Some(p));
    }
}

/// The reachable synchronous product of `x` and `y`, accepting as the junction says, and
/// the pair of states of each of its states.
pub(crate) fn product(
    x: &RawDfa,
    y: &RawDfa,
    j: Junction,
    limits: &DfaLimits,
) -> Result<(RawDfa, Vec<(u32, u32)>), DfaError> {
    let mut index: HashMap<(u32, u32), u32> = HashMap::default();
    let mut pairs: Vec<(u32, u32)> = vec![(0, 0)];
    index.insert((0, 0), 0);
    let mut dags = Vec::new();
    let mut accepting = Vec::new();
    let mut next = 0;
    while next < pairs.len() {
        if next % 256 == 0 && limits.expired() {
            return Err(DfaError::Timeout);
        }
        let (a, b) = pairs[next];
        let (da, db) = (&x.dags[a as usize], &y.dags[b as usize]);
        let mut walk = Walk {
            da,
            db,
            dag: AtomDag::default(),
            memo: HashMap::default(),
            index: &mut index,
            pairs: &mut pairs,
            max_states: limits.max_states,
        };
        let root = walk.pair(root_of(da), root_of(db))?;
        let mut dag = walk.dag;
        dag.root = Some(root);
        dags.push(dag);
        let (fa, fb) = (x.accepting[a as usize], y.accepting[b as usize]);
        accepting.push(match j {
            Junction::And => fa && fb,
            Junction::Or => fa || fb,
        });
        next += 1;
    }
    Ok((RawDfa { dags, accepting }, pairs))
}

fn root_of(d: &AtomDag) -> Child {
    d.root.expect("a built state has a root")
}

/// The synchronous walk of two states' atom diagrams.
struct Walk<'a> {
    da: &'a AtomDag,
    db: &'a AtomDag,
    dag: AtomDag,
    memo: HashMap<(Child, Child), Child>,
    index: &'a mut HashMap<(u32, u32), u32>,
    pairs: &'a mut Vec<(u32, u32)>,
    max_states: usize,
}

/// The atom of a diagram node (`u32::MAX` for a leaf, below every atom).
fn var_of(d: &AtomDag, c: Child) -> u32 {
    match c {
        Child::Node(k) => d.nodes[k as usize].0,
        Child::Leaf(_) => u32::MAX,
    }
}

/// The cofactors of `c` on atom `v` (`c` itself twice when it does not test `v`).
fn cofactors(d: &AtomDag, c: Child, v: u32) -> (Child, Child) {
    match c {
        Child::Node(k) if d.nodes[k as usize].0 == v => {
            let (_, h, l) = d.nodes[k as usize];
            (h, l)
        }
        _ => (c, c),
    }
}

impl Walk<'_> {
    fn pair(&mut self, a: Child, b: Child) -> Result<Child, DfaError> {
        if let Some(&c) = self.memo.get(&(a, b)) {
            return Ok(c);
        }
        let c = match (a, b) {
            (Child::Leaf(s), Child::Leaf(t)) => {
                let id = match self.index.get(&(s, t)) {
                    Some(&i) => i,
                    None => {
                        if self.pairs.len() >= self.max_states {
                            return Err(DfaError::StateLimit {
                                limit: self.max_states,
                            });
                        }
                        let i = self.pairs.len() as u32;
                        self.pairs.push((s, t));
                        self.index.insert((s, t), i);
                        i
                    }
                };
                Child::Leaf(id)
            }
            _ => {
                let v = var_of(self.da, a).min(var_of(self.db, b));
                let (ah, al) = cofactors(self.da, a, v);
                let (bh, bl) = cofactors(self.db, b, v);
                let h = self.pair(ah, bh)?;
                let l = self.pair(al, bl)?;
                self.dag.nodes.push((v, h, l));
                Child::Node(self.dag.nodes.len() as u32 - 1)
            }
        };
        self.memo.insert((a, b), c);
        Ok(c)
    }
}
