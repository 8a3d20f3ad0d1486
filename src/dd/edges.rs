//! The edge-level toolkit the hand-written operations are built on: reading a node,
//! making a reduced node, and a memo that hands its edges back to the manager. Both of
//! OxiDD's managers used here (BDD and MTBDD) keep nodes without complement edges, so
//! one reduction rule (`then == else` gives the child) serves both.

use oxidd::{HasLevel, InnerNode, LevelNo, Manager, Node, NodeID};
use oxidd_core::util::{AllocResult, Own, Ref};
use oxidd_core::LevelView;
use rustc_hash::FxHashMap;

/// A node seen from its edge: an inner node with its level and children, or a terminal.
pub(crate) enum View<'a, E: Copy, T> {
    Inner {
        level: LevelNo,
        then: Ref<'a, E>,
        els: Ref<'a, E>,
    },
    Terminal(T),
}

/// Reads the node an edge points to; terminals are returned by value.
pub(crate) fn view<'a, M>(m: &'a M, e: Ref<'a, M::Edge>) -> View<'a, M::Edge, M::Terminal>
where
    M: Manager,
    M::InnerNode: HasLevel,
    M::Terminal: Clone,
{
    match m.get_node(e) {
        Node::Inner(n) => View::Inner {
            level: n.level(),
            then: n.child(0),
            els: n.child(1),
        },
        Node::Terminal(t) => View::Terminal(std::borrow::Borrow::<M::Terminal>::borrow(&t).clone()),
    }
}

/// The level of the node an edge points to (`LevelNo::MAX` for terminals).
pub(crate) fn level<M>(m: &M, e: Ref<'_, M::Edge>) -> LevelNo
where
    M: Manager,
    M::InnerNode: HasLevel,
{
    match m.get_node(e) {
        Node::Inner(n) => n.level(),
        Node::Terminal(_) => LevelNo::MAX,
    }
}

/// The cofactors of `e` with respect to `level`: its children when its node is at that
/// level, else `e` twice.
pub(crate) fn cofactors<'a, M>(
    m: &'a M,
    e: Ref<'a, M::Edge>,
    at: LevelNo,
) -> (Ref<'a, M::Edge>, Ref<'a, M::Edge>)
where
    M: Manager,
    M::InnerNode: HasLevel,
{
    match m.get_node(e) {
        Node::Inner(n) if n.level() == at => (n.child(0), n.child(1)),
        _ => (e, e),
    }
}

/// The reduced node `(level, then, else)`.
pub(crate) fn mk<M: Manager>(
    m: &M,
    level: LevelNo,
    t: Own<M::Edge>,
    e: Own<M::Edge>,
) -> AllocResult<Own<M::Edge>> {
    if t == e {
        m.drop_edge(e);
        return Ok(t);
    }
    m.level(level)
        .get_or_insert(M::InnerNode::new(level, [t, e]))
}

/// A memo from keys to owned edges that returns every edge to the manager when dropped,
/// so that early returns on `OutOfMemory` leak nothing. (Memos are per call: OxiDD's apply
/// cache is keyed by a closed set of operators, so user operations cannot use it.)
pub(crate) struct Memo<'a, M: Manager, K> {
    m: &'a M,
    map: FxHashMap<K, Own<M::Edge>>,
}

impl<'a, M: Manager, K: std::hash::Hash + Eq> Memo<'a, M, K> {
    pub(crate) fn new(m: &'a M) -> Self {
        Memo {
            m,
            map: FxHashMap::default(),
        }
    }

    pub(crate) fn with_capacity(m: &'a M, n: usize) -> Self {
        Memo {
            m,
            map: FxHashMap::with_capacity_and_hasher(n, Default::default()),
        }
    }

    /// A new reference to the memoised edge, if any.
    pub(crate) fn get(&self, k: &K) -> Option<Own<M::Edge>> {
        self.map.get(k).map(|e| self.m.clone_edge(e.borrowed()))
    }

    /// Stores a copy of `e` and gives `e` back.
    pub(crate) fn put(&mut self, k: K, e: Own<M::Edge>) -> Own<M::Edge> {
        let copy = self.m.clone_edge(e.borrowed());
        if let Some(old) = self.map.insert(k, copy) {
            self.m.drop_edge(old);
        }
        e
    }
}

impl<M: Manager, K> Drop for Memo<'_, M, K> {
    fn drop(&mut self) {
        for (_, e) in self.map.drain() {
            self.m.drop_edge(e);
        }
    }
}

/// An owned edge that is handed back to the manager unless taken.
pub(crate) struct Guard<'a, M: Manager> {
    m: &'a M,
    e: Option<Own<M::Edge>>,
}

impl<'a, M: Manager> Guard<'a, M> {
    pub(crate) fn new(m: &'a M, e: Own<M::Edge>) -> Self {
        Guard { m, e: Some(e) }
    }
    pub(crate) fn edge(&self) -> Ref<'_, M::Edge> {
        self.e
            .as_ref()
            .expect("guard holds an edge until taken")
            .borrowed()
    }
    pub(crate) fn take(mut self) -> Own<M::Edge> {
        self.e.take().expect("guard holds an edge until taken")
    }
}

impl<M: Manager> Drop for Guard<'_, M> {
    fn drop(&mut self) {
        if let Some(e) = self.e.take() {
            self.m.drop_edge(e);
        }
    }
}

/// The identity of a node, for memo keys.
pub(crate) fn id<E: oxidd::Edge>(e: Ref<'_, E>) -> NodeID {
    e.node_id()
}

/// The position in the sorted `levels` of the first level at or below `top`, starting at
/// `ci`, and how many of the levels lie strictly above `top` from `ci` on.
pub(crate) fn skip(levels: &[LevelNo], ci: usize, top: LevelNo) -> (usize, u32) {
    let mut j = ci;
    while j < levels.len() && levels[j] < top {
        j += 1;
    }
    (j, (j - ci) as u32)
}

/// The function with node levels renamed by `map` (levels not in it stay); fails rather
/// than build an unordered diagram when the renaming is not monotone on the support.
pub(crate) fn relabel<'a, M>(
    m: &'a M,
    f: Ref<'_, M::Edge>,
    map: &FxHashMap<LevelNo, LevelNo>,
    memo: &mut Memo<'a, M, usize>,
) -> Result<Own<M::Edge>, super::DdError>
where
    M: Manager,
    M::InnerNode: HasLevel,
    M::Terminal: Clone,
{
    match view(m, f) {
        View::Terminal(_) => Ok(m.clone_edge(f)),
        View::Inner {
            level: l,
            then,
            els,
        } => {
            if let Some(e) = memo.get(&id(f)) {
                return Ok(e);
            }
            let to = map.get(&l).copied().unwrap_or(l);
            let t = Guard::new(m, relabel(m, then, map, memo)?);
            let e = Guard::new(m, relabel(m, els, map, memo)?);
            if level(m, t.edge()) <= to || level(m, e.edge()) <= to {
                return Err(super::DdError::NotMonotone);
            }
            let r = mk(m, to, t.take(), e.take()).map_err(|_| super::DdError::OutOfMemory)?;
            Ok(memo.put(id(f), r))
        }
    }
}

/// `base * 2^k`, saturating at `u128::MAX`: a count with `k` levels skipped above it.
fn times_pow2(base: u128, k: u32) -> u128 {
    if k >= 128 {
        if base == 0 {
            0
        } else {
            u128::MAX
        }
    } else {
        base.saturating_mul(1u128 << k)
    }
}

/// The number of assignments of the (sorted) `levels` on which the function's terminal
/// satisfies `nonzero`, saturating at `u128::MAX`: [`count_within`] of `f` within itself.
pub(crate) fn count<M>(
    m: &M,
    f: Ref<'_, M::Edge>,
    levels: &[LevelNo],
    nonzero: &dyn Fn(&M::Terminal) -> bool,
) -> Result<u128, super::DdError>
where
    M: Manager,
    M::InnerNode: HasLevel,
    M::Terminal: Clone,
{
    count_within(m, f, f, levels, nonzero)
}

/// [`count`] of the assignments where both `f`'s and `g`'s terminals satisfy `nonzero`
/// (the entries of `f` inside the set `g` stands for), walked as a pair without making
/// the product's nodes.
pub(crate) fn count_within<M>(
    m: &M,
    f: Ref<'_, M::Edge>,
    g: Ref<'_, M::Edge>,
    levels: &[LevelNo],
    nonzero: &dyn Fn(&M::Terminal) -> bool,
) -> Result<u128, super::DdError>
where
    M: Manager,
    M::InnerNode: HasLevel,
    M::Terminal: Clone,
{
    type PairMemo = FxHashMap<(NodeID, NodeID, usize), u128>;
    fn rec<M>(
        m: &M,
        f: Ref<'_, M::Edge>,
        g: Ref<'_, M::Edge>,
        lv: &[LevelNo],
        ci: usize,
        nz: &dyn Fn(&M::Terminal) -> bool,
        memo: &mut PairMemo,
    ) -> Result<u128, super::DdError>
    where
        M: Manager,
        M::InnerNode: HasLevel,
        M::Terminal: Clone,
    {
        let zero = |e: Ref<'_, M::Edge>| matches!(view(m, e), View::Terminal(t) if !nz(&t));
        if zero(f) || zero(g) {
            return Ok(0);
        }
        let top = level(m, f).min(level(m, g));
        let (j, k) = skip(lv, ci, top);
        let base = if top == LevelNo::MAX {
            1
        } else {
            if j >= lv.len() || lv[j] != top {
                return Err(super::DdError::Support);
            }
            match memo.get(&(id(f), id(g), j)) {
                Some(&c) => c,
                None => {
                    let (f1, f0) = cofactors(m, f, top);
                    let (g1, g0) = cofactors(m, g, top);
                    let c = rec(m, f1, g1, lv, j + 1, nz, memo)?.saturating_add(rec(
                        m,
                        f0,
                        g0,
                        lv,
                        j + 1,
                        nz,
                        memo,
                    )?);
                    memo.insert((id(f), id(g), j), c);
                    c
                }
            }
        };
        Ok(times_pow2(base, k))
    }
    rec(m, f, g, levels, 0, nonzero, &mut PairMemo::default())
}
