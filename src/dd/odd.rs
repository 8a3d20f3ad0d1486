//! Offset-labelled decision diagrams (ODDs, as in PRISM's hybrid engine): a numbering of
//! the satisfying assignments of a BDD over a list of variables, in the order of the
//! variable levels, without a hash map and without listing the assignments. Each node
//! keeps how many assignments lie below its else-edge, so the index of an assignment is
//! the sum of those counts along the then-edges of its path.
//!
//! Written here because neither OxiDD nor biodivine-lib-bdd offers state numbering of this
//! kind. With an ODD, an ADD is read into sparse rows ([`Add::for_each_entry`]) and a vector
//! of values is turned back into an ADD ([`AddManager::from_odd`]) by walking both at once.

use oxidd::mtbdd::terminal::F64;
use oxidd::{Function, LevelNo, Manager, ManagerRef};
use oxidd_core::util::{AllocResult, Own};
use oxidd_rules_bdd::simple::BDDTerminal;
use rustc_hash::FxHashMap;

use super::edges::{id, level, mk, view, Guard, View};
use super::{Add, AddManager, Bdd, DdError};

/// Node 0 is the empty set at any position, node 1 the single assignment of no variables.
pub(super) const EMPTY: u32 = 0;
const LEAF: u32 = 1;

#[derive(Clone, Copy, Debug)]
pub(super) struct OddNode {
    pub(super) then: u32,
    pub(super) els: u32,
    /// Assignments below the else-edge.
    pub(super) else_count: u64,
    /// Assignments below this node.
    count: u64,
}

/// The numbering of the satisfying assignments of a BDD over `vars`: index 0 is the
/// assignment that is smallest when read as a binary number with the topmost level as the
/// most significant bit.
#[derive(Clone, Debug)]
pub struct Odd {
    /// The levels of the numbered variables, top first.
    pub(super) levels: Vec<LevelNo>,
    /// The variable at each of those levels.
    vars: Vec<u32>,
    pub(super) nodes: Vec<OddNode>,
    pub(super) root: u32,
}

impl Odd {
    /// The ODD of `set` over `vars`.
    ///
    /// # Errors
    /// [`DdError::Support`] when `set` depends on a variable outside `vars`.
    pub fn new(set: &Bdd, vars: &[u32]) -> Result<Odd, DdError> {
        set.0.with_manager_shared(|m, f| {
            let mut lv: Vec<(LevelNo, u32)> =
                vars.iter().map(|&v| (m.var_to_level(v), v)).collect();
            lv.sort_unstable();
            lv.dedup();
            let levels: Vec<LevelNo> = lv.iter().map(|x| x.0).collect();
            let mut nodes = vec![
                OddNode {
                    then: EMPTY,
                    els: EMPTY,
                    else_count: 0,
                    count: 0,
                },
                OddNode {
                    then: EMPTY,
                    els: EMPTY,
                    else_count: 0,
                    count: 1,
                },
            ];
            let mut memo: FxHashMap<(usize, usize), u32> = FxHashMap::default();
            fn rec<M>(
                m: &M,
                f: oxidd_core::util::Ref<'_, M::Edge>,
                i: usize,
                levels: &[LevelNo],
                nodes: &mut Vec<OddNode>,
                memo: &mut FxHashMap<(usize, usize), u32>,
            ) -> Result<u32, DdError>
            where
                M: Manager<Terminal = BDDTerminal>,
                M::InnerNode: oxidd::HasLevel,
            {
                let top = level(m, f);
                if i == levels.len() {
                    return match view(m, f) {
                        View::Terminal(BDDTerminal::True) => Ok(LEAF),
                        View::Terminal(_) => Ok(EMPTY),
                        View::Inner { .. } => Err(DdError::Support),
                    };
                }
                if let View::Terminal(BDDTerminal::False) = view(m, f) {
                    return Ok(EMPTY);
                }
                if top < levels[i] {
                    return Err(DdError::Support);
                }
                let key = (id(f), i);
                if let Some(&n) = memo.get(&key) {
                    return Ok(n);
                }
                let (t, e) = match view(m, f) {
                    View::Inner { level, then, els } if level == levels[i] => (then, els),
                    _ => (f, f),
                };
                let then = rec(m, t, i + 1, levels, nodes, memo)?;
                let els = rec(m, e, i + 1, levels, nodes, memo)?;
                let else_count = nodes[els as usize].count;
                let count = else_count.saturating_add(nodes[then as usize].count);
                let n = if count == 0 {
                    EMPTY
                } else {
                    nodes.push(OddNode {
                        then,
                        els,
                        else_count,
                        count,
                    });
                    (nodes.len() - 1) as u32
                };
                memo.insert(key, n);
                Ok(n)
            }
            let root = rec(m, f, 0, &levels, &mut nodes, &mut memo)?;
            Ok(Odd {
                levels,
                vars: lv.iter().map(|x| x.1).collect(),
                nodes,
                root,
            })
        })
    }

    /// The number of assignments numbered.
    pub fn len(&self) -> u64 {
        self.nodes[self.root as usize].count
    }

    /// Whether no assignment is numbered.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The number of ODD nodes (a measure of the numbering's memory).
    pub fn node_count(&self) -> usize {
        self.nodes.len()
    }

    /// The index of an assignment, or `None` when it is not in the set.
    pub fn index(&self, value_of: &dyn Fn(u32) -> bool) -> Option<u64> {
        let mut n = self.root;
        let mut at = 0u64;
        for &v in &self.vars {
            let node = self.nodes[n as usize];
            if value_of(v) {
                at += node.else_count;
                n = node.then;
            } else {
                n = node.els;
            }
            if n == EMPTY {
                return None;
            }
        }
        Some(at)
    }

    /// The indices of the numbered assignments that satisfy `set`, as maximal runs found
    /// by walking `set` and the ODD together: where `set` is true below a node, the node's
    /// whole range of indices is in, without listing them. `f(start, len)` gets the runs
    /// in increasing order (adjacent runs are merged).
    ///
    /// # Errors
    /// [`DdError::Support`] when `set` depends on a variable outside the ODD's.
    pub fn ranges_of(&self, set: &Bdd, f: &mut dyn FnMut(u64, u64)) -> Result<(), DdError> {
        set.0.with_manager_shared(|m, e| {
            struct Walk<'a> {
                odd: &'a Odd,
                run: Option<(u64, u64)>,
                f: &'a mut dyn FnMut(u64, u64),
            }
            impl Walk<'_> {
                fn push(&mut self, start: u64, len: u64) {
                    match &mut self.run {
                        Some((s, l)) if *s + *l == start => *l += len,
                        run => {
                            if let Some((s, l)) = run.replace((start, len)) {
                                (self.f)(s, l);
                            }
                        }
                    }
                }
            }
            fn rec<M>(
                m: &M,
                e: oxidd_core::util::Ref<'_, M::Edge>,
                n: u32,
                i: usize,
                at: u64,
                w: &mut Walk<'_>,
            ) -> Result<(), DdError>
            where
                M: Manager<Terminal = BDDTerminal>,
                M::InnerNode: oxidd::HasLevel,
            {
                if n == EMPTY {
                    return Ok(());
                }
                let top = level(m, e);
                match view(m, e) {
                    View::Terminal(BDDTerminal::False) => return Ok(()),
                    View::Terminal(BDDTerminal::True) => {
                        w.push(at, w.odd.nodes[n as usize].count);
                        return Ok(());
                    }
                    View::Inner { .. } if i == w.odd.levels.len() || top < w.odd.levels[i] => {
                        return Err(DdError::Support)
                    }
                    View::Inner { .. } => {}
                }
                let (t, el) = match view(m, e) {
                    View::Inner { level, then, els } if level == w.odd.levels[i] => (then, els),
                    _ => (e, e),
                };
                let node = w.odd.nodes[n as usize];
                rec(m, el, node.els, i + 1, at, w)?;
                rec(m, t, node.then, i + 1, at + node.else_count, w)
            }
            let mut w = Walk {
                odd: self,
                run: None,
                f,
            };
            rec(m, e, self.root, 0, 0, &mut w)?;
            if let Some((s, l)) = w.run {
                (w.f)(s, l);
            }
            Ok(())
        })
    }

    /// The indices of the numbered assignments that satisfy `set`, increasing: the runs
    /// of [`Odd::ranges_of`] listed.
    ///
    /// # Errors
    /// [`DdError::Support`] when `set` depends on a variable outside the ODD's, or the
    /// ODD numbers more than `u32::MAX` assignments.
    pub fn members(&self, set: &Bdd) -> Result<Vec<u32>, DdError> {
        if self.len() > u64::from(u32::MAX) {
            return Err(DdError::Support);
        }
        let mut out = Vec::new();
        self.ranges_of(set, &mut |start, len| {
            out.extend(start as u32..(start + len) as u32)
        })?;
        Ok(out)
    }

    /// For an ODD over pairs (`self`: a state's variables and others, such as an action's)
    /// whose every member's state is numbered by `states` (over the state's variables
    /// alone), the state of each member, in runs: `f(start, len, state, follows)` says that
    /// members `start .. start + len` belong to `state` (`follows == false`) or to the
    /// states `state .. state + len`, one each (`follows == true`). Found by walking both
    /// ODDs together: below a point where only state variables remain and both count alike,
    /// the two numberings coincide; below one where only the others remain, the state is
    /// fixed.
    ///
    /// # Errors
    /// [`DdError::Support`] when `states`' variables are not among this ODD's, or a
    /// member's state is not numbered by `states`.
    pub fn owners(
        &self,
        states: &Odd,
        f: &mut dyn FnMut(u64, u64, u64, bool),
    ) -> Result<(), DdError> {
        // Whether each of this ODD's levels is one of the state's.
        let mut is_state = Vec::with_capacity(self.levels.len());
        let mut j = 0;
        for &l in &self.levels {
            let here = j < states.levels.len() && states.levels[j] == l;
            j += usize::from(here);
            is_state.push(here);
        }
        if j != states.levels.len() {
            return Err(DdError::Support);
        }
        // State levels at or below each level, to know when only they remain.
        let mut states_below = vec![0usize; self.levels.len() + 1];
        for i in (0..self.levels.len()).rev() {
            states_below[i] = states_below[i + 1] + usize::from(is_state[i]);
        }
        struct Walk<'a> {
            pairs: &'a Odd,
            states: &'a Odd,
            is_state: Vec<bool>,
            states_below: Vec<usize>,
        }
        impl Walk<'_> {
            /// Pair node `n` and state node `m` at level `i`, the first pair below them
            /// numbered `at` and the first state `at_state`.
            fn rec(
                &self,
                (n, m): (u32, u32),
                i: usize,
                (at, at_state): (u64, u64),
                f: &mut dyn FnMut(u64, u64, u64, bool),
            ) -> Result<(), DdError> {
                if n == EMPTY {
                    return Ok(());
                }
                if m == EMPTY {
                    return Err(DdError::Support);
                }
                let (pn, sn) = (self.pairs.nodes[n as usize], self.states.nodes[m as usize]);
                if self.states_below[i] == 0 {
                    f(at, pn.count, at_state, false);
                    return Ok(());
                }
                if self.states_below[i] == self.pairs.levels.len() - i && pn.count == sn.count {
                    f(at, pn.count, at_state, true);
                    return Ok(());
                }
                let (els, then, step) = if self.is_state[i] {
                    ((pn.els, sn.els), (pn.then, sn.then), sn.else_count)
                } else {
                    ((pn.els, m), (pn.then, m), 0)
                };
                self.rec(els, i + 1, (at, at_state), f)?;
                self.rec(then, i + 1, (at + pn.else_count, at_state + step), f)
            }
        }
        let w = Walk {
            pairs: self,
            states,
            is_state,
            states_below,
        };
        w.rec((self.root, states.root), 0, (0, 0), f)
    }

    /// The assignment of index `i` (the inverse of [`Odd::index`]): each numbered variable
    /// with its value, or `None` when `i` is out of range.
    pub fn assignment(&self, mut i: u64) -> Option<Vec<(u32, bool)>> {
        if i >= self.len() {
            return None;
        }
        let mut n = self.root;
        let mut out = Vec::with_capacity(self.vars.len());
        for &v in &self.vars {
            let node = self.nodes[n as usize];
            let value = i >= node.else_count;
            if value {
                i -= node.else_count;
                n = node.then;
            } else {
                n = node.els;
            }
            out.push((v, value));
        }
        Some(out)
    }
}

impl Odd {
    /// The numbering the assignments would have if the levels followed the variable
    /// numbers (the order before any reordering): `rank[i]` is the place of the ODD's
    /// `i`-th assignment when the assignments are sorted as binary numbers with the lowest
    /// variable number as the most significant bit. `None` when the levels already follow
    /// the variable numbers, so the ODD's numbering is that one.
    ///
    /// A numbering that does not depend on the level order makes everything computed
    /// over it (a solver's sweeps, its sums, its ties) independent of reordering.
    pub fn canonical_ranks(&self) -> Option<Vec<u32>> {
        if self.vars.is_sorted() {
            return None;
        }
        let mut sorted = self.vars.clone();
        sorted.sort_unstable();
        // The key's bit of each level: its variable's place among the sorted variables,
        // most significant first, in words of 64 bits.
        let words = self.vars.len().div_ceil(64).max(1);
        let place: Vec<usize> = self
            .vars
            .iter()
            .map(|v| sorted.binary_search(v).unwrap_or(0))
            .collect();
        let n = self.len() as usize;
        let mut keys: Vec<u64> = Vec::with_capacity(n * words);
        let mut key = vec![0u64; words];
        // Depth-first in index order: the else-branch (bit 0) before the then-branch.
        fn walk(
            odd: &Odd,
            node: u32,
            depth: usize,
            place: &[usize],
            key: &mut [u64],
            keys: &mut Vec<u64>,
        ) {
            if node == EMPTY {
                return;
            }
            if depth == place.len() {
                keys.extend_from_slice(key);
                return;
            }
            let nd = odd.nodes[node as usize];
            walk(odd, nd.els, depth + 1, place, key, keys);
            let (w, b) = (place[depth] / 64, 63 - place[depth] % 64);
            key[w] |= 1 << b;
            walk(odd, nd.then, depth + 1, place, key, keys);
            key[w] &= !(1 << b);
        }
        walk(self, self.root, 0, &place, &mut key, &mut keys);
        let mut idx: Vec<u32> = (0..n as u32).collect();
        idx.sort_unstable_by(|&a, &b| {
            let (a, b) = (a as usize * words, b as usize * words);
            keys[a..a + words].cmp(&keys[b..b + words])
        });
        let mut rank = vec![0u32; n];
        for (r, &i) in idx.iter().enumerate() {
            rank[i as usize] = r as u32;
        }
        Some(rank)
    }
}

/// How one group of an ADD's variables is read by [`Add::for_each_entry`].
#[derive(Clone, Copy, Debug)]
pub enum Dim<'a> {
    /// The index of the assignment in an ODD (assignments outside its set are skipped).
    Numbered(&'a Odd),
    /// The assignment itself: bit `i` of the number is the value of variable `i` of the
    /// list.
    Bits(&'a [u32]),
    /// Every assignment visited, none keyed (its key stays 0): entries that differ only
    /// here come one by one, not summed.
    Free(&'a [u32]),
    /// Every assignment visited, keyed by its index in `numbered` when it is in that
    /// ODD's set, else [`IN_OTHER`] when it is in `other`'s, else [`IN_NEITHER`]. The two
    /// ODDs number disjoint sets over the same variables. One walk reads a row's entries
    /// into numbered states and its mass into two other sets, which would otherwise take
    /// a product of diagrams and a walk each.
    Split {
        /// The numbered set.
        numbered: &'a Odd,
        /// The other set.
        other: &'a Odd,
    },
}

/// The key of a [`Dim::Split`] assignment in the other set.
pub const IN_OTHER: u64 = u64::MAX - 1;
/// The key of a [`Dim::Split`] assignment in neither set.
pub const IN_NEITHER: u64 = u64::MAX;
/// At most this many [`Dim::Split`] dimensions in one walk ([`DdError::Support`] else).
const MAX_SPLITS: usize = 4;

impl Add {
    /// Calls `f(keys, value)` for every assignment of the variables of `dims` on which this
    /// function is non-zero (and, for numbered dimensions, inside the ODD's set); `keys[d]`
    /// is the index (or bit pattern) of dimension `d`. The function must not depend on
    /// other variables. Entries come in the order of the variable levels.
    ///
    /// # Errors
    /// [`DdError::Support`] when the function depends on a variable outside `dims`, or
    /// the ODDs of a [`Dim::Split`] differ in their variables.
    pub fn for_each_entry(
        &self,
        dims: &[Dim<'_>],
        f: &mut dyn FnMut(&[u64], f64),
    ) -> Result<(), DdError> {
        self.0.with_manager_shared(|am, e| {
            // Every variable of every dimension, by level: (level, dim, position in dim).
            let mut order: Vec<(LevelNo, usize, usize)> = Vec::new();
            for (d, dim) in dims.iter().enumerate() {
                match dim {
                    Dim::Numbered(o) => {
                        order.extend(o.levels.iter().enumerate().map(|(i, &l)| (l, d, i)))
                    }
                    Dim::Split { numbered, other } => {
                        if numbered.levels != other.levels {
                            return Err(DdError::Support);
                        }
                        order.extend(numbered.levels.iter().enumerate().map(|(i, &l)| (l, d, i)))
                    }
                    Dim::Bits(vs) | Dim::Free(vs) => order.extend(
                        vs.iter()
                            .enumerate()
                            .map(|(i, &v)| (am.var_to_level(v), d, i)),
                    ),
                }
            }
            order.sort_unstable();
            struct Walk<'w, 'd> {
                order: &'w [(LevelNo, usize, usize)],
                dims: &'w [Dim<'d>],
                node: Vec<u32>,
                /// The other ODD's node of each [`Dim::Split`].
                other: Vec<u32>,
                /// The dimensions that are [`Dim::Split`].
                splits: Vec<usize>,
                key: Vec<u64>,
                f: &'w mut dyn FnMut(&[u64], f64),
            }
            // The walk carries each node's view down the levels it skips, so a node is
            // read once per path, not once per level.
            type V<'a, M> = View<'a, <M as Manager>::Edge, F64>;
            fn rec<'a, M>(
                am: &'a M,
                v: &V<'a, M>,
                k: usize,
                w: &mut Walk<'_, '_>,
            ) -> Result<(), DdError>
            where
                M: Manager<Terminal = F64>,
                M::InnerNode: oxidd::HasLevel,
            {
                if let View::Terminal(t) = v {
                    if f64::from(*t) == 0.0 {
                        return Ok(());
                    }
                }
                if k == w.order.len() {
                    return match v {
                        View::Terminal(t) => {
                            // A split key outside the numbered set is its class for the
                            // call, and restored after it (the levels above read it).
                            let mut saved = [0u64; MAX_SPLITS];
                            for (j, &d) in w.splits.iter().enumerate() {
                                saved[j] = w.key[d];
                                if w.node[d] == EMPTY {
                                    w.key[d] = if w.other[d] == EMPTY {
                                        IN_NEITHER
                                    } else {
                                        IN_OTHER
                                    };
                                }
                            }
                            (w.f)(&w.key, f64::from(*t));
                            for (j, &d) in w.splits.iter().enumerate() {
                                w.key[d] = saved[j];
                            }
                            Ok(())
                        }
                        View::Inner { .. } => Err(DdError::Support),
                    };
                }
                let (lvl, d, i) = w.order[k];
                // The children's views at this level, or this node's for both (it does
                // not test the level's variable).
                let (t, el) = match v {
                    View::Inner { level, .. } if *level < lvl => return Err(DdError::Support),
                    View::Inner { level, then, els } if *level == lvl => (Some(*then), Some(*els)),
                    _ => (None, None),
                };
                let child = |c: Option<oxidd_core::util::Ref<'a, M::Edge>>| match c {
                    Some(e) => view(am, e),
                    None => match v {
                        View::Inner { level, then, els } => View::Inner {
                            level: *level,
                            then: *then,
                            els: *els,
                        },
                        View::Terminal(x) => View::Terminal(*x),
                    },
                };
                match w.dims[d] {
                    Dim::Numbered(o) => {
                        let saved = w.node[d];
                        let n = o.nodes[saved as usize];
                        let at = w.key[d];
                        if n.els != EMPTY {
                            w.node[d] = n.els;
                            rec(am, &child(el), k + 1, w)?;
                        }
                        if n.then != EMPTY {
                            w.node[d] = n.then;
                            w.key[d] = at + n.else_count;
                            rec(am, &child(t), k + 1, w)?;
                        }
                        // Restore this dimension for the caller's other branch.
                        w.node[d] = saved;
                        w.key[d] = at;
                        Ok(())
                    }
                    Dim::Bits(_) => {
                        rec(am, &child(el), k + 1, w)?;
                        w.key[d] |= 1 << i;
                        rec(am, &child(t), k + 1, w)?;
                        w.key[d] &= !(1 << i);
                        Ok(())
                    }
                    Dim::Free(_) => {
                        rec(am, &child(el), k + 1, w)?;
                        rec(am, &child(t), k + 1, w)
                    }
                    Dim::Split { numbered, other } => {
                        // Node EMPTY has EMPTY children: a path that left a set stays out.
                        let (saved, saved_other, at) = (w.node[d], w.other[d], w.key[d]);
                        let (n, m) = (
                            numbered.nodes[saved as usize],
                            other.nodes[saved_other as usize],
                        );
                        w.node[d] = n.els;
                        w.other[d] = m.els;
                        rec(am, &child(el), k + 1, w)?;
                        w.node[d] = n.then;
                        w.other[d] = m.then;
                        w.key[d] = at + n.else_count;
                        rec(am, &child(t), k + 1, w)?;
                        w.node[d] = saved;
                        w.other[d] = saved_other;
                        w.key[d] = at;
                        Ok(())
                    }
                }
            }
            let node: Vec<u32> = dims
                .iter()
                .map(|d| match d {
                    Dim::Numbered(o) | Dim::Split { numbered: o, .. } => o.root,
                    _ => 0,
                })
                .collect();
            let other: Vec<u32> = dims
                .iter()
                .map(|d| {
                    if let Dim::Split { other, .. } = d {
                        other.root
                    } else {
                        0
                    }
                })
                .collect();
            let splits: Vec<usize> = (0..dims.len())
                .filter(|&d| matches!(dims[d], Dim::Split { .. }))
                .collect();
            if splits.len() > MAX_SPLITS {
                return Err(DdError::Support);
            }
            if dims
                .iter()
                .any(|d| matches!(d, Dim::Numbered(o) if o.is_empty()))
            {
                return Ok(());
            }
            let mut w = Walk {
                order: &order,
                dims,
                node,
                other,
                splits,
                key: vec![0; dims.len()],
                f,
            };
            rec(am, &view(am, e), 0, &mut w)
        })
    }
}

impl AddManager {
    /// The ADD that is `values[i]` on the `i`-th assignment of the ODD and 0 outside its
    /// set (the inverse of reading a vector with [`Add::for_each_entry`]).
    ///
    /// # Errors
    /// [`DdError::OutOfMemory`]; [`DdError::Support`] when `values` is shorter than the
    /// ODD's set.
    pub fn from_odd(&self, odd: &Odd, values: &[f64]) -> Result<Add, DdError> {
        if (values.len() as u64) < odd.len() {
            return Err(DdError::Support);
        }
        self.mref.with_manager_shared(|am| {
            fn rec<M: Manager<Terminal = F64>>(
                am: &M,
                odd: &Odd,
                n: u32,
                i: usize,
                at: u64,
                values: &[f64],
            ) -> AllocResult<Own<M::Edge>> {
                if n == EMPTY {
                    return am.get_terminal(F64::from(0.0));
                }
                if i == odd.levels.len() {
                    return am.get_terminal(F64::from(values[at as usize]));
                }
                let node = odd.nodes[n as usize];
                let e = Guard::new(am, rec(am, odd, node.els, i + 1, at, values)?);
                let t = rec(am, odd, node.then, i + 1, at + node.else_count, values)?;
                mk(am, odd.levels[i], t, e.take())
            }
            let e = rec(am, odd, odd.root, 0, 0, values).map_err(|_| DdError::OutOfMemory)?;
            Ok(Add(oxidd::mtbdd::MTBDDFunction::from_edge(am, e)))
        })
    }
}
