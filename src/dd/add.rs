//! ADDs (MTBDDs over f64) on OxiDD, with the operations the symbolic engine needs that
//! OxiDD 0.13 lacks: sum and max abstraction, a fused matrix-vector product that stops at
//! zeros, a multiplication that stops at zeros, monotone variable relabelling (current to
//! next and back), BDD <-> 0/1-ADD bridges, predicates to BDDs (thresholds), a sup-norm of
//! a difference that builds no nodes, minterm counting and evaluation. Each is written
//! here on OxiDD's public edge API because the crate does not offer it (see
//! `../shared/notes/oxidd-0.13-facts.md`); `sub` is avoided (it is wrong when the left
//! cofactor is 0) in favour of `a + (-1) * b`.

use oxidd::bdd::BDDFunction;
use oxidd::mtbdd::terminal::F64;
use oxidd::mtbdd::{MTBDDFunction, MTBDDManagerRef};
use oxidd::{BooleanFunction, Function, LevelNo, Manager, ManagerRef, PseudoBooleanFunction};
use oxidd_core::util::{AllocResult, Own, Ref};
use oxidd_rules_bdd::simple::BDDTerminal;

use super::edges::{cofactors, id, level, mk, skip, view, Guard, Memo, View};
use super::{Bdd, BddManager, DdError};

type AddF = MTBDDFunction<F64>;
type AM<'id> = <AddF as Function>::Manager<'id>;
type AE<'id> = <AM<'id> as Manager>::Edge;
type BM<'id> = <BDDFunction as Function>::Manager<'id>;
type BE<'id> = <BM<'id> as Manager>::Edge;

fn oom<T>(r: AllocResult<T>) -> Result<T, DdError> {
    r.map_err(|_| DdError::OutOfMemory)
}

/// An MTBDD manager over f64 terminals, created with the same variable order as the BDD
/// manager it is paired with.
#[derive(Clone)]
pub struct AddManager {
    pub(super) mref: MTBDDManagerRef<F64>,
    capacity: usize,
}

/// A function from assignments to f64 (an algebraic decision diagram). Equality is
/// equality of functions with bit-exact terminals.
#[derive(Clone, PartialEq, Eq, Hash)]
pub struct Add(pub(super) AddF);

impl std::fmt::Debug for Add {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "Add({} nodes)", self.node_count())
    }
}

impl AddManager {
    /// A manager with room for `capacity` inner nodes, `terminals` distinct values and
    /// `cache` apply-cache entries.
    pub fn new(capacity: usize, terminals: usize, cache: usize) -> Self {
        let terminals = terminals.clamp(1 << 10, 0x1ff_ffff);
        let capacity = capacity.clamp(1 << 10, (1usize << 32) - terminals - 4);
        AddManager {
            mref: oxidd::mtbdd::new_manager::<F64>(capacity, terminals, cache.max(1 << 10), 1),
            capacity,
        }
    }

    /// Adds `n` variables at the bottom of the order.
    pub fn add_vars(&self, n: u32) -> std::ops::Range<u32> {
        self.mref.with_manager_exclusive(|m| m.add_vars(n))
    }

    /// The constant function `v`.
    ///
    /// # Errors
    /// [`DdError::OutOfMemory`].
    pub fn constant(&self, v: f64) -> Result<Add, DdError> {
        self.mref
            .with_manager_shared(|m| oom(AddF::constant(m, F64::from(v))).map(Add))
    }

    /// The constant 0.
    ///
    /// # Errors
    /// [`DdError::OutOfMemory`].
    pub fn zero(&self) -> Result<Add, DdError> {
        self.constant(0.0)
    }

    /// 1 where variable `v` is true, 0 elsewhere.
    ///
    /// # Errors
    /// [`DdError::OutOfMemory`].
    pub fn var(&self, v: u32) -> Result<Add, DdError> {
        self.mref
            .with_manager_shared(|m| oom(<AddF as PseudoBooleanFunction>::var(m, v)).map(Add))
    }

    /// Live inner nodes.
    pub fn num_nodes(&self) -> usize {
        self.mref.with_manager_shared(|m| m.num_inner_nodes())
    }

    /// Distinct terminal values alive or not yet collected.
    pub fn num_terminals(&self) -> usize {
        self.mref.with_manager_shared(|m| m.num_terminals())
    }

    /// Frees dead nodes and terminals now (OxiDD's automatic collection ignores the
    /// terminal table, which value iteration fills quickly).
    pub fn gc(&self) -> usize {
        self.mref.with_manager_shared(|m| m.gc())
    }

    /// Collects garbage if more than half the node capacity is in use.
    pub fn maybe_gc(&self) {
        if self.num_nodes() > self.capacity / 2 {
            self.gc();
        }
    }

    /// The 0/1 ADD of a BDD (same variable order).
    ///
    /// # Errors
    /// [`DdError::OutOfMemory`].
    pub fn from_bdd(&self, b: &Bdd) -> Result<Add, DdError> {
        b.0.with_manager_shared(|bm, be| {
            self.mref.with_manager_shared(|am| {
                let one = oom(am.get_terminal(F64::from(1.0)))?;
                let one = Guard::new(am, one);
                let zero = Guard::new(am, oom(am.get_terminal(F64::from(0.0)))?);
                let mut memo = Memo::new(am);
                let e = oom(bdd_to_add(bm, be, am, one.edge(), zero.edge(), &mut memo))?;
                Ok(Add(AddF::from_edge(am, e)))
            })
        })
    }

    /// The ADD with `value` at each key and 0 elsewhere: key bit `i` (counting from the
    /// most significant of `key_vars.len()` bits) is variable `key_vars[i]`. Equal keys
    /// add up. Used by the `integer` encoding, whose definition is to enumerate.
    ///
    /// # Errors
    /// [`DdError::OutOfMemory`].
    pub fn from_entries(
        &self,
        key_vars: &[u32],
        entries: &mut [(u128, f64)],
    ) -> Result<Add, DdError> {
        self.mref.with_manager_shared(|am| {
            let mut bits: Vec<(LevelNo, usize)> = key_vars
                .iter()
                .enumerate()
                .map(|(i, &v)| (am.var_to_level(v), key_vars.len() - 1 - i))
                .collect();
            bits.sort_unstable();
            let bit_of: Vec<(LevelNo, usize)> = bits;
            // Sort entries by their bits in level order.
            let rank = |k: u128| -> u128 {
                let mut r = 0u128;
                for &(_, b) in &bit_of {
                    r = (r << 1) | ((k >> b) & 1);
                }
                r
            };
            entries.sort_unstable_by_key(|&(k, _)| rank(k));
            let e = oom(entries_rec(am, &bit_of, 0, entries))?;
            Ok(Add(AddF::from_edge(am, e)))
        })
    }
}

fn bdd_to_add<'b, 'a>(
    bm: &BM<'b>,
    be: Ref<'_, BE<'b>>,
    am: &AM<'a>,
    one: Ref<'_, AE<'a>>,
    zero: Ref<'_, AE<'a>>,
    memo: &mut Memo<'_, AM<'a>, usize>,
) -> AllocResult<Own<AE<'a>>> {
    match view(bm, be) {
        View::Terminal(t) => Ok(am.clone_edge(if t == BDDTerminal::True { one } else { zero })),
        View::Inner { level, then, els } => {
            if let Some(e) = memo.get(&id(be)) {
                return Ok(e);
            }
            let t = Guard::new(am, bdd_to_add(bm, then, am, one, zero, memo)?);
            let e = bdd_to_add(bm, els, am, one, zero, memo)?;
            let r = mk(am, level, t.take(), e)?;
            Ok(memo.put(id(be), r))
        }
    }
}

fn entries_rec<'a>(
    am: &AM<'a>,
    bits: &[(LevelNo, usize)],
    depth: usize,
    entries: &[(u128, f64)],
) -> AllocResult<Own<AE<'a>>> {
    if entries.is_empty() {
        return am.get_terminal(F64::from(0.0));
    }
    if depth == bits.len() {
        let sum: f64 = entries.iter().map(|e| e.1).sum();
        return am.get_terminal(F64::from(sum));
    }
    let (lvl, b) = bits[depth];
    let split = entries.partition_point(|&(k, _)| (k >> b) & 1 == 0);
    let e = Guard::new(am, entries_rec(am, bits, depth + 1, &entries[..split])?);
    let t = entries_rec(am, bits, depth + 1, &entries[split..])?;
    mk(am, lvl, t, e.take())
}

fn tval<'id>(am: &AM<'id>, e: Ref<'_, AE<'id>>) -> Option<f64> {
    match view(am, e) {
        View::Terminal(t) => Some(f64::from(t)),
        View::Inner { .. } => None,
    }
}

/// One read of a node: its level, its value if terminal, and its children.
struct Look<'r, 'id: 'r> {
    level: LevelNo,
    value: Option<f64>,
    kids: Option<(Ref<'r, AE<'id>>, Ref<'r, AE<'id>>)>,
}

impl<'r, 'id: 'r> Look<'r, 'id> {
    /// The cofactors with respect to level `at`.
    fn split(&self, me: Ref<'r, AE<'id>>, at: LevelNo) -> (Ref<'r, AE<'id>>, Ref<'r, AE<'id>>) {
        match self.kids {
            Some(k) if self.level == at => k,
            _ => (me, me),
        }
    }
}

fn look<'r, 'id: 'r>(am: &'r AM<'id>, e: Ref<'r, AE<'id>>) -> Look<'r, 'id> {
    match view(am, e) {
        View::Terminal(t) => Look {
            level: LevelNo::MAX,
            value: Some(f64::from(t)),
            kids: None,
        },
        View::Inner { level, then, els } => Look {
            level,
            value: None,
            kids: Some((then, els)),
        },
    }
}

/// Terminal cases of a binary operation: `Some` when decided without recursion.
type Leaf<'id> =
    fn(&AM<'id>, Ref<'_, AE<'id>>, Ref<'_, AE<'id>>) -> Option<AllocResult<Own<AE<'id>>>>;

/// Binary combination with a local memo: `leaf` decides terminal cases (or returns
/// `None` to recurse), then cofactors are combined with `mk`.
fn apply2<'id>(
    am: &AM<'id>,
    f: Ref<'_, AE<'id>>,
    g: Ref<'_, AE<'id>>,
    leaf: Leaf<'id>,
    memo: &mut Memo<'_, AM<'id>, (usize, usize)>,
) -> AllocResult<Own<AE<'id>>> {
    if let Some(r) = leaf(am, f, g) {
        return r;
    }
    let key = (id(f), id(g));
    if let Some(e) = memo.get(&key) {
        return Ok(e);
    }
    let top = level(am, f).min(level(am, g));
    let (f1, f0) = cofactors(am, f, top);
    let (g1, g0) = cofactors(am, g, top);
    let t = Guard::new(am, apply2(am, f1, g1, leaf, memo)?);
    let e = apply2(am, f0, g0, leaf, memo)?;
    let r = mk(am, top, t.take(), e)?;
    Ok(memo.put(key, r))
}

/// Terminal cases of the zero-stopping product.
fn times_leaf<'id>(
    am: &AM<'id>,
    f: Ref<'_, AE<'id>>,
    g: Ref<'_, AE<'id>>,
) -> Option<AllocResult<Own<AE<'id>>>> {
    match (tval(am, f), tval(am, g)) {
        (Some(0.0), _) => Some(Ok(am.clone_edge(f))),
        (_, Some(0.0)) => Some(Ok(am.clone_edge(g))),
        (Some(1.0), _) => Some(Ok(am.clone_edge(g))),
        (_, Some(1.0)) => Some(Ok(am.clone_edge(f))),
        (Some(x), Some(y)) => Some(am.get_terminal(F64::from(x * y))),
        _ => None,
    }
}

fn eval_rec<'id>(am: &AM<'id>, f: Ref<'_, AE<'id>>, value_of: &dyn Fn(u32) -> bool) -> f64 {
    match view(am, f) {
        View::Terminal(t) => f64::from(t),
        View::Inner { level, then, els } => {
            let next = if value_of(am.level_to_var(level)) {
                then
            } else {
                els
            };
            eval_rec(am, next, value_of)
        }
    }
}

/// `e * factor` (consumes `e`).
fn scaled<'id>(am: &AM<'id>, e: Own<AE<'id>>, factor: f64) -> AllocResult<Own<AE<'id>>> {
    if factor == 1.0 {
        return Ok(e);
    }
    let e = Guard::new(am, e);
    let c = Guard::new(am, am.get_terminal(F64::from(factor))?);
    AddF::mul_edge(am, e.edge(), c.edge())
}

impl Add {
    fn mref(&self) -> MTBDDManagerRef<F64> {
        self.0.manager_ref()
    }

    fn levels(&self, vars: &[u32]) -> Vec<LevelNo> {
        let mut l: Vec<LevelNo> = self
            .mref()
            .with_manager_shared(|m| vars.iter().map(|&v| m.var_to_level(v)).collect());
        l.sort_unstable();
        l.dedup();
        l
    }

    /// `self + o`.
    ///
    /// # Errors
    /// [`DdError::OutOfMemory`].
    pub fn plus(&self, o: &Add) -> Result<Add, DdError> {
        oom(self.0.add(&o.0)).map(Add)
    }

    /// `self * o`, returning 0 as soon as either side is 0 (OxiDD's own `mul` walks the
    /// other operand to keep `0 * NaN = NaN`, which never occurs here).
    ///
    /// # Errors
    /// [`DdError::OutOfMemory`].
    pub fn times(&self, o: &Add) -> Result<Add, DdError> {
        self.0.with_manager_shared(|am, f| {
            let g = o.0.as_edge(am);
            let mut memo = Memo::new(am);
            let e = oom(apply2(am, f, g, times_leaf, &mut memo))?;
            Ok(Add(AddF::from_edge(am, e)))
        })
    }

    /// `self - o`, as `self + (-1) * o` (OxiDD 0.13's `sub` is wrong where the left
    /// cofactor is 0).
    ///
    /// # Errors
    /// [`DdError::OutOfMemory`].
    pub fn minus(&self, o: &Add) -> Result<Add, DdError> {
        self.plus(&o.map(|x| -x)?)
    }

    /// The pointwise maximum.
    ///
    /// # Errors
    /// [`DdError::OutOfMemory`].
    pub fn max(&self, o: &Add) -> Result<Add, DdError> {
        oom(PseudoBooleanFunction::max(&self.0, &o.0)).map(Add)
    }

    /// The pointwise minimum.
    ///
    /// # Errors
    /// [`DdError::OutOfMemory`].
    pub fn min(&self, o: &Add) -> Result<Add, DdError> {
        oom(PseudoBooleanFunction::min(&self.0, &o.0)).map(Add)
    }

    /// The pointwise quotient (the caller keeps divisors non-zero).
    ///
    /// # Errors
    /// [`DdError::OutOfMemory`].
    pub fn div(&self, o: &Add) -> Result<Add, DdError> {
        oom(self.0.div(&o.0)).map(Add)
    }

    /// Every terminal value `x` replaced by `g(x)`.
    ///
    /// # Errors
    /// [`DdError::OutOfMemory`].
    pub fn map(&self, g: impl Fn(f64) -> f64) -> Result<Add, DdError> {
        self.0.with_manager_shared(|am, f| {
            fn rec<'a>(
                am: &AM<'a>,
                f: Ref<'_, AE<'a>>,
                g: &dyn Fn(f64) -> f64,
                memo: &mut Memo<'_, AM<'a>, usize>,
            ) -> AllocResult<Own<AE<'a>>> {
                match view(am, f) {
                    View::Terminal(t) => am.get_terminal(F64::from(g(f64::from(t)))),
                    View::Inner { level, then, els } => {
                        if let Some(e) = memo.get(&id(f)) {
                            return Ok(e);
                        }
                        let t = Guard::new(am, rec(am, then, g, memo)?);
                        let e = rec(am, els, g, memo)?;
                        let r = mk(am, level, t.take(), e)?;
                        Ok(memo.put(id(f), r))
                    }
                }
            }
            let mut memo = Memo::new(am);
            let e = oom(rec(am, f, &g, &mut memo))?;
            Ok(Add(AddF::from_edge(am, e)))
        })
    }

    /// `self * c`.
    ///
    /// # Errors
    /// [`DdError::OutOfMemory`].
    pub fn scale(&self, c: f64) -> Result<Add, DdError> {
        self.map(|x| x * c)
    }

    fn abstract_with(&self, vars: &[u32], sum: bool) -> Result<Add, DdError> {
        let levels = self.levels(vars);
        self.0.with_manager_shared(|am, f| {
            fn rec<'a>(
                am: &AM<'a>,
                f: Ref<'_, AE<'a>>,
                lv: &[LevelNo],
                ci: usize,
                sum: bool,
                memo: &mut Memo<'_, AM<'a>, (usize, usize)>,
            ) -> AllocResult<Own<AE<'a>>> {
                let top = level(am, f);
                let (j, k) = skip(lv, ci, top);
                let factor = if sum { (2f64).powi(k as i32) } else { 1.0 };
                if let Some(v) = tval(am, f) {
                    return am.get_terminal(F64::from(v * factor));
                }
                if j == lv.len() {
                    return scaled(am, am.clone_edge(f), factor);
                }
                let key = (id(f), j);
                let base = match memo.get(&key) {
                    Some(e) => e,
                    None => {
                        let (t, e) = cofactors(am, f, top);
                        let r = if lv[j] == top {
                            let a = Guard::new(am, rec(am, t, lv, j + 1, sum, memo)?);
                            let b = Guard::new(am, rec(am, e, lv, j + 1, sum, memo)?);
                            if sum {
                                AddF::add_edge(am, a.edge(), b.edge())?
                            } else {
                                AddF::max_edge(am, a.edge(), b.edge())?
                            }
                        } else {
                            let a = Guard::new(am, rec(am, t, lv, j, sum, memo)?);
                            let b = rec(am, e, lv, j, sum, memo)?;
                            mk(am, top, a.take(), b)?
                        };
                        memo.put(key, r)
                    }
                };
                scaled(am, base, factor)
            }
            let mut memo = Memo::new(am);
            let e = oom(rec(am, f, &levels, 0, sum, &mut memo))?;
            Ok(Add(AddF::from_edge(am, e)))
        })
    }

    /// `sum over vars` (a variable the function does not depend on doubles the value).
    ///
    /// # Errors
    /// [`DdError::OutOfMemory`].
    pub fn sum_abstract(&self, vars: &[u32]) -> Result<Add, DdError> {
        self.abstract_with(vars, true)
    }

    /// `max over vars`.
    ///
    /// # Errors
    /// [`DdError::OutOfMemory`].
    pub fn max_abstract(&self, vars: &[u32]) -> Result<Add, DdError> {
        self.abstract_with(vars, false)
    }

    /// The matrix-vector product `sum over vars of self * v`, in one pass that stops at
    /// zeros (the value-iteration kernel).
    ///
    /// # Errors
    /// [`DdError::OutOfMemory`].
    pub fn matvec(&self, v: &Add, vars: &[u32]) -> Result<Add, DdError> {
        let levels = self.levels(vars);
        self.0.with_manager_shared(|am, a| {
            let b = v.0.as_edge(am);
            // Below `boundary` every level is summed over: there the product is a plain dot
            // product of two sub-diagrams, computed on numbers without building nodes.
            let boundary = {
                let summed: rustc_hash::FxHashSet<LevelNo> = levels.iter().copied().collect();
                (0..am.num_levels())
                    .filter(|l| !summed.contains(l))
                    .max()
                    .map_or(0, |l| l + 1)
            };
            fn dot<'a>(
                am: &AM<'a>,
                a: Ref<'_, AE<'a>>,
                b: Ref<'_, AE<'a>>,
                lv: &[LevelNo],
                ci: usize,
                memo: &mut rustc_hash::FxHashMap<(usize, usize, usize), f64>,
            ) -> f64 {
                let (na, nb) = (look(am, a), look(am, b));
                if na.value == Some(0.0) || nb.value == Some(0.0) {
                    return 0.0;
                }
                let top = na.level.min(nb.level);
                let (j, k) = skip(lv, ci, top);
                let factor = (2f64).powi(k as i32);
                if let (Some(x), Some(y)) = (na.value, nb.value) {
                    return x * y * factor;
                }
                let key = (id(a), id(b), j);
                if let Some(&r) = memo.get(&key) {
                    return r * factor;
                }
                let (a1, a0) = na.split(a, top);
                let (b1, b0) = nb.split(b, top);
                let r = dot(am, a1, b1, lv, j + 1, memo) + dot(am, a0, b0, lv, j + 1, memo);
                memo.insert(key, r);
                r * factor
            }
            struct Cx<'m, 'a: 'm> {
                memo: Memo<'m, AM<'a>, (usize, usize, usize)>,
                dots: rustc_hash::FxHashMap<(usize, usize, usize), f64>,
                boundary: LevelNo,
            }
            fn rec<'m, 'a: 'm>(
                am: &AM<'a>,
                a: Ref<'_, AE<'a>>,
                b: Ref<'_, AE<'a>>,
                lv: &[LevelNo],
                ci: usize,
                cx: &mut Cx<'m, 'a>,
            ) -> AllocResult<Own<AE<'a>>> {
                let (na, nb) = (look(am, a), look(am, b));
                if na.value == Some(0.0) || nb.value == Some(0.0) {
                    return am.get_terminal(F64::from(0.0));
                }
                let top = na.level.min(nb.level);
                if top >= cx.boundary && top != LevelNo::MAX {
                    return am.get_terminal(F64::from(dot(am, a, b, lv, ci, &mut cx.dots)));
                }
                let (j, k) = skip(lv, ci, top);
                let factor = (2f64).powi(k as i32);
                if let (Some(x), Some(y)) = (na.value, nb.value) {
                    return am.get_terminal(F64::from(x * y * factor));
                }
                let key = (id(a), id(b), j);
                let base = match cx.memo.get(&key) {
                    Some(e) => e,
                    None => {
                        let (a1, a0) = na.split(a, top);
                        let (b1, b0) = nb.split(b, top);
                        let r = if j < lv.len() && lv[j] == top {
                            let x = Guard::new(am, rec(am, a1, b1, lv, j + 1, cx)?);
                            let y = Guard::new(am, rec(am, a0, b0, lv, j + 1, cx)?);
                            AddF::add_edge(am, x.edge(), y.edge())?
                        } else {
                            let x = Guard::new(am, rec(am, a1, b1, lv, j, cx)?);
                            let y = rec(am, a0, b0, lv, j, cx)?;
                            mk(am, top, x.take(), y)?
                        };
                        cx.memo.put(key, r)
                    }
                };
                scaled(am, base, factor)
            }
            let mut cx = Cx {
                memo: Memo::with_capacity(am, 1 << 14),
                dots: rustc_hash::FxHashMap::default(),
                boundary,
            };
            let e = oom(rec(am, a, b, &levels, 0, &mut cx))?;
            Ok(Add(AddF::from_edge(am, e)))
        })
    }

    /// The function with each variable `from` renamed to `to`, for pairs in `map`.
    ///
    /// # Errors
    /// [`DdError::NotMonotone`] when the renaming would break the variable order on this
    /// function's support (the caller's layouts keep current and next copies in the same
    /// relative order, which makes every renaming they use monotone);
    /// [`DdError::OutOfMemory`].
    pub fn relabel(&self, map: &[(u32, u32)]) -> Result<Add, DdError> {
        self.0.with_manager_shared(|am, f| {
            let lmap: rustc_hash::FxHashMap<LevelNo, LevelNo> = map
                .iter()
                .map(|&(a, b)| (am.var_to_level(a), am.var_to_level(b)))
                .collect();
            let mut memo = Memo::new(am);
            let e = super::edges::relabel(am, f, &lmap, &mut memo)?;
            Ok(Add(AddF::from_edge(am, e)))
        })
    }

    /// The BDD of the assignments whose value satisfies `pred` (thresholds, masks,
    /// non-zero tests).
    ///
    /// # Errors
    /// [`DdError::OutOfMemory`].
    pub fn to_bdd(&self, bm: &BddManager, pred: impl Fn(f64) -> bool) -> Result<Bdd, DdError> {
        bm.with_raw(|bmr| {
            bmr.with_manager_shared(|bm| {
                self.0.with_manager_shared(|am, f| {
                    fn rec<'b, 'a>(
                        am: &AM<'a>,
                        f: Ref<'_, AE<'a>>,
                        bm: &BM<'b>,
                        pred: &dyn Fn(f64) -> bool,
                        memo: &mut Memo<'_, BM<'b>, usize>,
                    ) -> AllocResult<Own<BE<'b>>> {
                        match view(am, f) {
                            View::Terminal(t) => Ok(if pred(f64::from(t)) {
                                BDDFunction::t_edge(bm)
                            } else {
                                BDDFunction::f_edge(bm)
                            }),
                            View::Inner { level, then, els } => {
                                if let Some(e) = memo.get(&id(f)) {
                                    return Ok(e);
                                }
                                let t = Guard::new(bm, rec(am, then, bm, pred, memo)?);
                                let e = rec(am, els, bm, pred, memo)?;
                                let r = mk(bm, level, t.take(), e)?;
                                Ok(memo.put(id(f), r))
                            }
                        }
                    }
                    let mut memo = Memo::new(bm);
                    let e = oom(rec(am, f, bm, &pred, &mut memo))?;
                    Ok(Bdd(BDDFunction::from_edge(bm, e)))
                })
            })
        })
    }

    /// The largest `|self - o|` (or `|self - o| / |self|` where `self` is non-zero, when
    /// `relative`), computed without building any node.
    pub fn sup_norm(&self, o: &Add, relative: bool) -> f64 {
        self.0.with_manager_shared(|am, f| {
            let g = o.0.as_edge(am);
            fn rec<'a>(
                am: &AM<'a>,
                f: Ref<'_, AE<'a>>,
                g: Ref<'_, AE<'a>>,
                rel: bool,
                memo: &mut rustc_hash::FxHashMap<(usize, usize), f64>,
            ) -> f64 {
                if f == g {
                    return 0.0;
                }
                if let (Some(x), Some(y)) = (tval(am, f), tval(am, g)) {
                    let d = (x - y).abs();
                    return if rel && x != 0.0 { d / x.abs() } else { d };
                }
                let key = (id(f), id(g));
                if let Some(&v) = memo.get(&key) {
                    return v;
                }
                let top = level(am, f).min(level(am, g));
                let (f1, f0) = cofactors(am, f, top);
                let (g1, g0) = cofactors(am, g, top);
                let v = rec(am, f1, g1, rel, memo).max(rec(am, f0, g0, rel, memo));
                memo.insert(key, v);
                v
            }
            rec(am, f, g, relative, &mut rustc_hash::FxHashMap::default())
        })
    }

    /// The value under an assignment (`value_of(var)` for each variable on the path).
    pub fn eval(&self, value_of: &dyn Fn(u32) -> bool) -> f64 {
        self.0
            .with_manager_shared(|am, f| eval_rec(am, f, value_of))
    }

    /// Nodes of this function, terminals included.
    pub fn node_count(&self) -> usize {
        self.0.node_count()
    }

    /// The number of assignments of `vars` with a non-zero value.
    ///
    /// # Errors
    /// [`DdError::Support`] when the function depends on a variable outside `vars`.
    pub fn count_nonzero(&self, vars: &[u32]) -> Result<u128, DdError> {
        let levels = self.levels(vars);
        self.0.with_manager_shared(|am, f| {
            super::edges::count(am, f, &levels, &|t: &F64| f64::from(*t) != 0.0)
        })
    }

    /// [`Add::count_nonzero`] of `self` times `mask` (both over `vars`), counted on the
    /// pair of diagrams without making the product.
    ///
    /// # Errors
    /// [`DdError::Support`] when either depends on a variable outside `vars`.
    pub fn count_nonzero_within(&self, mask: &Add, vars: &[u32]) -> Result<u128, DdError> {
        let levels = self.levels(vars);
        self.0.with_manager_shared(|am, f| {
            let g = mask.0.as_edge(am);
            super::edges::count_within(am, f, g, &levels, &|t: &F64| f64::from(*t) != 0.0)
        })
    }

    /// The largest value.
    pub fn max_value(&self) -> f64 {
        self.fold(f64::NEG_INFINITY, f64::max)
    }

    /// The smallest value.
    pub fn min_value(&self) -> f64 {
        self.fold(f64::INFINITY, f64::min)
    }

    fn fold(&self, init: f64, g: fn(f64, f64) -> f64) -> f64 {
        self.0.with_manager_shared(|am, f| {
            let mut seen = rustc_hash::FxHashSet::default();
            let mut stack = vec![f];
            let mut acc = init;
            while let Some(e) = stack.pop() {
                if !seen.insert(id(e)) {
                    continue;
                }
                match view(am, e) {
                    View::Terminal(t) => acc = g(acc, f64::from(t)),
                    View::Inner { then, els, .. } => {
                        stack.push(then);
                        stack.push(els);
                    }
                }
            }
            acc
        })
    }

    /// Whether this is the constant 0.
    pub fn is_zero(&self) -> bool {
        self.0.with_manager_shared(|am, f| tval(am, f) == Some(0.0))
    }
}
