//! LTLf to DFA by formula progression over a symbolic alphabet.
//!
//! A DFA state is a Boolean combination of *obligations* on the rest of the trace, each
//! `S(f)` ("the rest is non-empty and satisfies f", from `X f` and `U`) or `W(f)` ("the
//! rest is empty or satisfies f", from `WX f` and `R`). Obligations are BDD variables
//! below the atom variables in one OxiDD manager, so a state is a canonical BDD over
//! obligation variables. Reading a letter replaces each obligation by its progression
//! (a BDD over atoms and obligations), all at once with one parallel substitution; the
//! atom part of the result, above the obligation variables, is a decision diagram whose
//! leaves are the successor states. A state accepts the empty rest when it holds with
//! every `S` false and every `W` true. The initial state is `S(formula)`, so the empty
//! trace is rejected.
//!
//! Why this method: progression is exact for LTLf (no determinisation of an NFA is
//! needed, since each state is already a set of obligations), the symbolic alphabet keeps
//! the work proportional to the distinct successors rather than to 2^atoms, and sharing
//! nodes in one manager makes equal states equal BDDs.

use rustc_hash::FxHashMap as HashMap;

use super::nnf::{Arena, Node, NodeId};
use super::DfaError;
use crate::dd::{Bdd, BddManager, DdError};

/// A child in a state's atom diagram: another node of the same diagram, or a successor
/// state.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub(crate) enum Child {
    Node(u32),
    Leaf(u32),
}

/// The transition function of one state as a decision diagram over atoms: `nodes` in
/// post-order (children before parents), each `(atom, then, else)`.
#[derive(Clone, Debug, Default)]
pub(crate) struct AtomDag {
    pub nodes: Vec<(u32, Child, Child)>,
    pub root: Option<Child>,
}

/// The unminimised automaton: one atom diagram and one acceptance flag per state; state
/// 0 is initial.
#[derive(Clone, Debug)]
pub(crate) struct RawDfa {
    pub dags: Vec<AtomDag>,
    pub accepting: Vec<bool>,
}

/// Progression's state across automata: one manager, and the obligations, their
/// progressions and variables found so far, so that the leaves of a compositional
/// translation share them (and the manager's setup is paid once).
pub(crate) struct Translator {
    mgr: BddManager,
    n_atoms: u32,
    /// (strong, formula) of each obligation, in variable order below the atoms.
    obligations: Vec<(bool, NodeId)>,
    ob_var: HashMap<(bool, NodeId), u32>,
    prog_memo: HashMap<NodeId, Bdd>,
    pending: Vec<usize>,
    /// The progression of each obligation, once closed.
    steps: Vec<Option<Bdd>>,
}

impl Translator {
    /// The number of atoms.
    pub(crate) fn n_atoms(&self) -> u32 {
        self.n_atoms
    }

    /// A translator for formulas over `n_atoms` atoms.
    pub(crate) fn new(n_atoms: u32) -> Translator {
        // The node store is reserved virtually, so a small translation pays nothing for it;
        // `--max-nodes` bounds it below that (checked between states). The apply cache is
        // allocated at once: 2^14 entries (2^18 took 3 of arch3's 5 ms of translation; the
        // 1,025-state DFA of `subgoals` 10 takes the same time with either).
        let mgr = BddManager::new(1 << 26, 1 << 14, 1);
        mgr.add_vars(n_atoms);
        Translator {
            mgr,
            n_atoms,
            obligations: Vec::new(),
            ob_var: HashMap::default(),
            prog_memo: HashMap::default(),
            pending: Vec::new(),
            steps: Vec::new(),
        }
    }

    fn obligation(&mut self, strong: bool, f: NodeId) -> Result<Bdd, DdError> {
        if let Some(&v) = self.ob_var.get(&(strong, f)) {
            return self.mgr.var(v);
        }
        let v = self.mgr.add_vars(1).start;
        self.ob_var.insert((strong, f), v);
        self.obligations.push((strong, f));
        self.pending.push(self.obligations.len() - 1);
        self.mgr.var(v)
    }

    /// The progression of `f` through one letter: a BDD over atom variables (the letter)
    /// and obligation variables (what the rest of the trace must satisfy).
    fn prog(&mut self, arena: &Arena, f: NodeId) -> Result<Bdd, DdError> {
        if let Some(b) = self.prog_memo.get(&f) {
            return Ok(b.clone());
        }
        let r = match arena.get(f).clone() {
            Node::True => self.mgr.t(),
            Node::False => self.mgr.f(),
            Node::Lit(a, true) => self.mgr.var(a)?,
            Node::Lit(a, false) => self.mgr.not_var(a)?,
            Node::And(cs) => {
                let mut acc = self.mgr.t();
                for c in cs {
                    acc = acc.and(&self.prog(arena, c)?)?;
                }
                acc
            }
            Node::Or(cs) => {
                let mut acc = self.mgr.f();
                for c in cs {
                    acc = acc.or(&self.prog(arena, c)?)?;
                }
                acc
            }
            Node::Next(g) => self.obligation(true, g)?,
            Node::WeakNext(g) => self.obligation(false, g)?,
            // a U b = b | (a & X(a U b))
            Node::Until(a, b) => {
                let later = self.prog(arena, a)?.and(&self.obligation(true, f)?)?;
                self.prog(arena, b)?.or(&later)?
            }
            // a R b = b & (a | WX(a R b))
            Node::Release(a, b) => {
                let later = self.prog(arena, a)?.or(&self.obligation(false, f)?)?;
                self.prog(arena, b)?.and(&later)?
            }
        };
        self.prog_memo.insert(f, r.clone());
        Ok(r)
    }
}

/// Builds the reachable, unminimised DFA of the NNF formula `root` over `n_atoms` atoms.
pub(crate) fn build(
    arena: &Arena,
    root: NodeId,
    n_atoms: u32,
    limits: &super::DfaLimits,
) -> Result<RawDfa, DfaError> {
    Translator::new(n_atoms).build(arena, root, limits)
}

impl Translator {
    /// The reachable, unminimised DFA of the NNF formula `root`.
    pub(crate) fn build(
        &mut self,
        arena: &Arena,
        root: NodeId,
        limits: &super::DfaLimits,
    ) -> Result<RawDfa, DfaError> {
        let max_states = limits.max_states;
        let mgr = self.mgr.clone();
        let n_atoms = self.n_atoms;
        let init = self.obligation(true, root)?;
        // Close the obligation set: each obligation's progression may create further ones.
        let mut closed = 0usize;
        while let Some(i) = self.pending.pop() {
            closed += 1;
            if closed.is_multiple_of(64) {
                check(&mgr, limits)?;
            }
            let f = self.obligations[i].1;
            let t = self.prog(arena, f)?;
            if self.steps.len() <= i {
                self.steps.resize(i + 1, None);
            }
            self.steps[i] = Some(t);
        }
        let vars: Vec<u32> = self.obligations.iter().map(|o| self.ob_var[o]).collect();
        let steps: Vec<Bdd> = self
            .steps
            .iter()
            .map(|s| s.clone().expect("every obligation has a progression"))
            .collect();
        let subst = mgr.substitution(vars.clone(), steps);
        // Empty rest: S obligations false, W obligations true.
        let at_end: Vec<(u32, bool)> = self
            .obligations
            .iter()
            .zip(&vars)
            .map(|(&(strong, _), &v)| (v, !strong))
            .collect();
        let mut states: Vec<Bdd> = vec![init.clone()];
        let mut index: HashMap<Bdd, u32> = HashMap::default();
        index.insert(init, 0);
        let mut dags = Vec::new();
        let mut accepting = Vec::new();
        let mut next = 0;
        while next < states.len() {
            if next % 256 == 0 && limits.expired() {
                return Err(DfaError::Timeout);
            }
            if next % 256 == 0 {
                check(&mgr, limits)?;
            }
            let psi = states[next].clone();
            accepting.push(psi.eval(&at_end));
            let succ = psi.substitute(&subst)?;
            let mut dag = AtomDag::default();
            let mut memo: HashMap<Bdd, Child> = HashMap::default();
            let root = walk(
                &succ,
                n_atoms,
                &mut dag,
                &mut memo,
                &mut states,
                &mut index,
                max_states,
            )?;
            dag.root = Some(root);
            dags.push(dag);
            next += 1;
        }
        Ok(RawDfa { dags, accepting })
    }
}

/// Enforces `--max-nodes` on the construction's manager (after collecting its garbage:
/// the count includes dead nodes).
fn check(mgr: &BddManager, limits: &super::DfaLimits) -> Result<(), DfaError> {
    if let Some(limit) = limits.max_nodes {
        if mgr.num_nodes() > limit {
            mgr.gc();
            let nodes = mgr.num_nodes();
            if nodes > limit {
                return Err(DfaError::NodeLimit { limit, nodes });
            }
        }
    }
    Ok(())
}

/// Records the atom part of `f` in `dag`; nodes on obligation variables (or constants)
/// are successor states.
fn walk(
    f: &Bdd,
    n_atoms: u32,
    dag: &mut AtomDag,
    memo: &mut HashMap<Bdd, Child>,
    states: &mut Vec<Bdd>,
    index: &mut HashMap<Bdd, u32>,
    max_states: usize,
) -> Result<Child, DfaError> {
    if let Some(&c) = memo.get(f) {
        return Ok(c);
    }
    let c = match (f.top_var(), f.cofactors()) {
        (Some(v), Some((hi, lo))) if v < n_atoms => {
            let h = walk(&hi, n_atoms, dag, memo, states, index, max_states)?;
            let l = walk(&lo, n_atoms, dag, memo, states, index, max_states)?;
            dag.nodes.push((v, h, l));
            Child::Node(dag.nodes.len() as u32 - 1)
        }
        _ => {
            let id = match index.get(f) {
                Some(&i) => i,
                None => {
                    if states.len() >= max_states {
                        return Err(DfaError::StateLimit { limit: max_states });
                    }
                    let i = states.len() as u32;
                    states.push(f.clone());
                    index.insert(f.clone(), i);
                    i
                }
            };
            Child::Leaf(id)
        }
    };
    memo.insert(f.clone(), c);
    Ok(c)
}

/// The states of `raw` from which no accepting state is reachable.
pub(crate) fn dead_states(raw: &RawDfa) -> Vec<bool> {
    super::dead_of(&raw.accepting, |s| successors(&raw.dags[s]))
}

/// The successor states a diagram names.
pub(crate) fn successors(d: &AtomDag) -> Vec<usize> {
    d.nodes
        .iter()
        .flat_map(|&(_, h, l)| [h, l])
        .chain(d.root)
        .filter_map(|c| match c {
            Child::Leaf(t) => Some(t as usize),
            Child::Node(_) => None,
        })
        .collect()
}
