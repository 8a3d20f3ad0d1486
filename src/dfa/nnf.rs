//! Negation normal form with hash-consing: every distinct subformula is stored once and
//! named by a number, so that equal obligations are recognised by comparing numbers. The
//! smart constructors apply cheap, sound simplifications (constant folding, flattening,
//! duplicate and complementary literals, `F F f = F f`, `G G f = G f`, `f U (f U g) = f U g`).

use std::collections::HashMap;

use crate::ltlf::{Atom, Formula};

/// Index of a node in the [`Arena`].
pub(crate) type NodeId = u32;

/// A formula in negation normal form over atom indices.
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub(crate) enum Node {
    True,
    False,
    /// Atom index and polarity (true = positive literal).
    Lit(u32, bool),
    /// Conjunction of at least two children, sorted and without duplicates.
    And(Vec<NodeId>),
    /// Disjunction of at least two children, sorted and without duplicates.
    Or(Vec<NodeId>),
    /// Strong next.
    Next(NodeId),
    /// Weak next.
    WeakNext(NodeId),
    Until(NodeId, NodeId),
    Release(NodeId, NodeId),
}

pub(crate) const TRUE: NodeId = 0;
pub(crate) const FALSE: NodeId = 1;

/// The hash-consed store of NNF nodes.
pub(crate) struct Arena {
    nodes: Vec<Node>,
    index: HashMap<Node, NodeId>,
}

impl Arena {
    pub(crate) fn new() -> Self {
        let mut a = Arena {
            nodes: Vec::new(),
            index: HashMap::new(),
        };
        a.mk(Node::True);
        a.mk(Node::False);
        a
    }

    pub(crate) fn get(&self, id: NodeId) -> &Node {
        &self.nodes[id as usize]
    }

    fn mk(&mut self, n: Node) -> NodeId {
        if let Some(&id) = self.index.get(&n) {
            return id;
        }
        let id = self.nodes.len() as NodeId;
        self.nodes.push(n.clone());
        self.index.insert(n, id);
        id
    }

    pub(crate) fn lit(&mut self, atom: u32, positive: bool) -> NodeId {
        self.mk(Node::Lit(atom, positive))
    }

    fn junction(&mut self, conj: bool, parts: Vec<NodeId>) -> NodeId {
        let (unit, zero) = if conj { (TRUE, FALSE) } else { (FALSE, TRUE) };
        let mut flat = Vec::with_capacity(parts.len());
        for p in parts {
            match self.get(p) {
                Node::And(cs) if conj => flat.extend(cs.iter().copied()),
                Node::Or(cs) if !conj => flat.extend(cs.iter().copied()),
                _ if p == unit => {}
                _ if p == zero => return zero,
                _ => flat.push(p),
            }
        }
        flat.sort_unstable();
        flat.dedup();
        // A literal and its complement.
        for (i, &a) in flat.iter().enumerate() {
            if let Node::Lit(x, pol) = *self.get(a) {
                if flat[i + 1..]
                    .iter()
                    .any(|&b| *self.get(b) == Node::Lit(x, !pol))
                {
                    return zero;
                }
            }
        }
        match flat.len() {
            0 => unit,
            1 => flat[0],
            _ => self.mk(if conj {
                Node::And(flat)
            } else {
                Node::Or(flat)
            }),
        }
    }

    pub(crate) fn and(&mut self, parts: Vec<NodeId>) -> NodeId {
        self.junction(true, parts)
    }

    pub(crate) fn or(&mut self, parts: Vec<NodeId>) -> NodeId {
        self.junction(false, parts)
    }

    pub(crate) fn next(&mut self, x: NodeId) -> NodeId {
        if x == FALSE {
            FALSE
        } else {
            self.mk(Node::Next(x))
        }
    }

    pub(crate) fn weak_next(&mut self, x: NodeId) -> NodeId {
        if x == TRUE {
            TRUE
        } else {
            self.mk(Node::WeakNext(x))
        }
    }

    pub(crate) fn until(&mut self, a: NodeId, b: NodeId) -> NodeId {
        if b == TRUE || b == FALSE || a == FALSE {
            return b;
        }
        if let Node::Until(a2, _) = *self.get(b) {
            if a2 == a {
                return b; // a U (a U c) = a U c (covers F F c)
            }
        }
        self.mk(Node::Until(a, b))
    }

    pub(crate) fn release(&mut self, a: NodeId, b: NodeId) -> NodeId {
        if b == TRUE || b == FALSE || a == TRUE {
            return b;
        }
        if let Node::Release(a2, _) = *self.get(b) {
            if a2 == a {
                return b; // a R (a R c) = a R c (covers G G c)
            }
        }
        self.mk(Node::Release(a, b))
    }

    /// The NNF of `f` (negated when `neg`), atoms numbered by their place in `atoms`.
    pub(crate) fn intern(&mut self, f: &Formula, atoms: &[Atom], neg: bool) -> NodeId {
        let go = |a: &Formula, n: bool, s: &mut Self| s.intern(a, atoms, n);
        match f {
            Formula::True => {
                if neg {
                    FALSE
                } else {
                    TRUE
                }
            }
            Formula::False => {
                if neg {
                    TRUE
                } else {
                    FALSE
                }
            }
            // last = WX false; !last = X true.
            Formula::Last => {
                if neg {
                    self.next(TRUE)
                } else {
                    self.weak_next(FALSE)
                }
            }
            Formula::Atom(a) => {
                let j = atoms.iter().position(|b| b == a).unwrap_or(0) as u32;
                self.lit(j, !neg)
            }
            Formula::Not(g) => go(g, !neg, self),
            Formula::And(a, b) | Formula::Or(a, b) => {
                let x = go(a, neg, self);
                let y = go(b, neg, self);
                let conj = matches!(f, Formula::And(..)) != neg;
                if conj {
                    self.and(vec![x, y])
                } else {
                    self.or(vec![x, y])
                }
            }
            Formula::Implies(a, b) => {
                let x = go(a, !neg, self);
                let y = go(b, neg, self);
                if neg {
                    self.and(vec![x, y])
                } else {
                    self.or(vec![x, y])
                }
            }
            Formula::Iff(a, b) => {
                let (pa, na) = (go(a, false, self), go(a, true, self));
                let (pb, nb) = (go(b, false, self), go(b, true, self));
                let (l, r) = if neg {
                    (self.and(vec![pa, nb]), self.and(vec![na, pb]))
                } else {
                    (self.and(vec![pa, pb]), self.and(vec![na, nb]))
                };
                self.or(vec![l, r])
            }
            Formula::Next(g) => {
                let x = go(g, neg, self);
                if neg {
                    self.weak_next(x)
                } else {
                    self.next(x)
                }
            }
            Formula::WeakNext(g) => {
                let x = go(g, neg, self);
                if neg {
                    self.next(x)
                } else {
                    self.weak_next(x)
                }
            }
            Formula::Eventually(g) => {
                let x = go(g, neg, self);
                if neg {
                    self.release(FALSE, x)
                } else {
                    self.until(TRUE, x)
                }
            }
            Formula::Always(g) => {
                let x = go(g, neg, self);
                if neg {
                    self.until(TRUE, x)
                } else {
                    self.release(FALSE, x)
                }
            }
            Formula::Until(a, b) | Formula::Release(a, b) => {
                let x = go(a, neg, self);
                let y = go(b, neg, self);
                if matches!(f, Formula::Until(..)) != neg {
                    self.until(x, y)
                } else {
                    self.release(x, y)
                }
            }
            // a W b = b R (a | b); !(a W b) = !b U (!a & !b).
            Formula::WeakUntil(a, b) => {
                let x = go(a, neg, self);
                let y = go(b, neg, self);
                if neg {
                    let both = self.and(vec![x, y]);
                    self.until(y, both)
                } else {
                    let either = self.or(vec![x, y]);
                    self.release(y, either)
                }
            }
        }
    }
}
