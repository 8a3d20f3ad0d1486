//! BDDs on OxiDD: a manager handle and a function type with the operations the DFA
//! construction and the symbolic engine need.

use oxidd::bdd::{BDDFunction, BDDManagerRef};
use oxidd::{
    BooleanFunction, BooleanFunctionQuant, Function, FunctionSubst, HasLevel, HasWorkers, Manager,
    ManagerRef, Node, WorkerPool,
};

use super::edges::{view, Memo, View};
use super::DdError;

/// A BDD manager: owns the unique table, the apply cache and the variable order. Variables
/// are numbered in creation order; a new variable goes below all existing ones.
#[derive(Clone)]
pub struct BddManager {
    mref: BDDManagerRef,
    capacity: usize,
    threads: u32,
}

/// Live nodes from which [`BddManager::parallel_if_large`] lets operations split over the
/// worker threads. Below it every operation runs on the calling thread: each split that
/// starts outside the pool hands work to a sleeping worker and waits for it, which costs
/// more than small operations do (arch3 under `object`: 34 ms with 2 threads, 11 ms with
/// 1; tower12: 9.1 s with 2, 14.3 s with 1; docs/RESULTS.md).
const PARALLEL_FROM: usize = 1 << 17;

/// A Boolean function in a [`BddManager`]. Equality is equality of functions (the diagram
/// is canonical), and hashing is constant-time.
#[derive(Clone, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct Bdd(pub(super) BDDFunction);

impl std::fmt::Debug for Bdd {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "Bdd({} nodes)", self.node_count())
    }
}

/// A parallel substitution of variables by functions, reusable across calls (its results
/// are cached under its identity).
pub struct Substitution(oxidd::Subst<BDDFunction>);

impl BddManager {
    /// A manager with room for `capacity` inner nodes and `cache` apply-cache entries,
    /// using `threads` worker threads for large operations.
    pub fn new(capacity: usize, cache: usize, threads: u32) -> Self {
        let capacity = capacity.clamp(1 << 10, (1 << 32) - 4);
        let m = BddManager {
            mref: oxidd::bdd::new_manager(capacity, cache.max(1 << 10), threads.max(1)),
            capacity,
            threads: threads.max(1),
        };
        m.parallel_if_large();
        m
    }

    /// Lets operations split over the worker threads while the manager holds at least
    /// [`PARALLEL_FROM`] live nodes, and runs them on the calling thread otherwise (OxiDD's
    /// split depth, its automatic one or 0). Cheap: call it between operations.
    pub fn parallel_if_large(&self) {
        if self.threads > 1 {
            let depth = (self.num_nodes() < PARALLEL_FROM).then_some(0);
            self.mref
                .with_manager_shared(|m| m.workers().set_split_depth(depth));
        }
    }

    fn oom(&self) -> DdError {
        DdError::OutOfMemory
    }

    /// Adds `n` variables at the bottom of the order and returns their numbers.
    pub fn add_vars(&self, n: u32) -> std::ops::Range<u32> {
        self.mref.with_manager_exclusive(|m| m.add_vars(n))
    }

    /// Number of variables.
    pub fn num_vars(&self) -> u32 {
        self.mref.with_manager_shared(|m| m.num_vars())
    }

    /// The constant true function.
    pub fn t(&self) -> Bdd {
        self.mref.with_manager_shared(|m| Bdd(BDDFunction::t(m)))
    }

    /// The constant false function.
    pub fn f(&self) -> Bdd {
        self.mref.with_manager_shared(|m| Bdd(BDDFunction::f(m)))
    }

    /// The function that is true when variable `v` is.
    ///
    /// # Errors
    /// [`DdError::OutOfMemory`].
    pub fn var(&self, v: u32) -> Result<Bdd, DdError> {
        self.mref
            .with_manager_shared(|m| BDDFunction::var(m, v))
            .map(Bdd)
            .map_err(|_| self.oom())
    }

    /// The function that is true when variable `v` is false.
    ///
    /// # Errors
    /// [`DdError::OutOfMemory`].
    pub fn not_var(&self, v: u32) -> Result<Bdd, DdError> {
        self.mref
            .with_manager_shared(|m| BDDFunction::not_var(m, v))
            .map(Bdd)
            .map_err(|_| self.oom())
    }

    /// The conjunction of the positive literals of `vars` (a quantification cube).
    ///
    /// # Errors
    /// [`DdError::OutOfMemory`].
    pub fn cube(&self, vars: &[u32]) -> Result<Bdd, DdError> {
        let mut c = self.t();
        for &v in vars {
            c = c.and(&self.var(v)?)?;
        }
        Ok(c)
    }

    /// A substitution `vars[i] := by[i]`, applied in parallel.
    pub fn substitution(&self, vars: Vec<u32>, by: Vec<Bdd>) -> Substitution {
        Substitution(oxidd::Subst::new(
            vars,
            by.into_iter().map(|b| b.0).collect(),
        ))
    }

    /// Live inner nodes in the manager.
    pub fn num_nodes(&self) -> usize {
        self.mref.with_manager_shared(|m| m.num_inner_nodes())
    }

    /// Collects garbage if more than half the node capacity is in use.
    pub fn maybe_gc(&self) {
        if self.num_nodes() > self.capacity / 2 {
            self.gc();
        }
    }

    /// Frees dead nodes now; returns how many were freed.
    pub fn gc(&self) -> usize {
        self.mref.with_manager_shared(|m| m.gc())
    }

    /// Runs `f` with the raw manager handle (for the ADD bridges in this module).
    pub(super) fn with_raw<T>(&self, f: impl FnOnce(&BDDManagerRef) -> T) -> T {
        f(&self.mref)
    }

    /// The node capacity the manager was created with.
    pub fn capacity(&self) -> usize {
        self.capacity
    }
}

impl Bdd {
    fn wrap(&self, r: oxidd::util::AllocResult<BDDFunction>) -> Result<Bdd, DdError> {
        r.map(Bdd).map_err(|_| DdError::OutOfMemory)
    }

    /// `self & rhs`.
    ///
    /// # Errors
    /// [`DdError::OutOfMemory`].
    pub fn and(&self, rhs: &Bdd) -> Result<Bdd, DdError> {
        self.wrap(self.0.and(&rhs.0))
    }

    /// `self | rhs`.
    ///
    /// # Errors
    /// [`DdError::OutOfMemory`].
    pub fn or(&self, rhs: &Bdd) -> Result<Bdd, DdError> {
        self.wrap(self.0.or(&rhs.0))
    }

    /// `!self`.
    ///
    /// # Errors
    /// [`DdError::OutOfMemory`].
    pub fn not(&self) -> Result<Bdd, DdError> {
        self.wrap(self.0.not())
    }

    /// `self & !rhs`.
    ///
    /// # Errors
    /// [`DdError::OutOfMemory`].
    pub fn and_not(&self, rhs: &Bdd) -> Result<Bdd, DdError> {
        // `a.imp_strict(b)` is `!a & b`.
        self.wrap(rhs.0.imp_strict(&self.0))
    }

    /// `self <-> rhs`.
    ///
    /// # Errors
    /// [`DdError::OutOfMemory`].
    pub fn iff(&self, rhs: &Bdd) -> Result<Bdd, DdError> {
        self.wrap(self.0.equiv(&rhs.0))
    }

    /// `self ^ rhs`.
    ///
    /// # Errors
    /// [`DdError::OutOfMemory`].
    pub fn xor(&self, rhs: &Bdd) -> Result<Bdd, DdError> {
        self.wrap(self.0.xor(&rhs.0))
    }

    /// `self -> rhs`.
    ///
    /// # Errors
    /// [`DdError::OutOfMemory`].
    pub fn imp(&self, rhs: &Bdd) -> Result<Bdd, DdError> {
        self.wrap(self.0.imp(&rhs.0))
    }

    /// `if self then t else e`.
    ///
    /// # Errors
    /// [`DdError::OutOfMemory`].
    pub fn ite(&self, t: &Bdd, e: &Bdd) -> Result<Bdd, DdError> {
        self.wrap(self.0.ite(&t.0, &e.0))
    }

    /// Existential quantification over the variables of the positive cube `vars`.
    ///
    /// # Errors
    /// [`DdError::OutOfMemory`].
    pub fn exists(&self, vars: &Bdd) -> Result<Bdd, DdError> {
        self.wrap(self.0.exists(&vars.0))
    }

    /// Universal quantification over the variables of the positive cube `vars`.
    ///
    /// # Errors
    /// [`DdError::OutOfMemory`].
    pub fn forall(&self, vars: &Bdd) -> Result<Bdd, DdError> {
        self.wrap(self.0.forall(&vars.0))
    }

    /// The relational product `exists vars. self & rhs`, computed in one pass.
    ///
    /// # Errors
    /// [`DdError::OutOfMemory`].
    pub fn and_exists(&self, rhs: &Bdd, vars: &Bdd) -> Result<Bdd, DdError> {
        self.wrap(
            self.0
                .apply_exists(oxidd::BooleanOperator::And, &rhs.0, &vars.0),
        )
    }

    /// The function with the substitution's variables replaced, in parallel.
    ///
    /// # Errors
    /// [`DdError::OutOfMemory`].
    pub fn substitute(&self, s: &Substitution) -> Result<Bdd, DdError> {
        self.wrap(self.0.substitute(&s.0))
    }

    /// Whether this is the constant true.
    pub fn is_true(&self) -> bool {
        self.0.valid()
    }

    /// Whether this is the constant false.
    pub fn is_false(&self) -> bool {
        !self.0.satisfiable()
    }

    /// The variable at the root, or `None` for a constant.
    pub fn top_var(&self) -> Option<u32> {
        self.0.with_manager_shared(|m, e| match m.get_node(e) {
            Node::Inner(n) => Some(m.level_to_var(n.level())),
            Node::Terminal(_) => None,
        })
    }

    /// The cofactors `(self[top := true], self[top := false])` of a non-constant function.
    pub fn cofactors(&self) -> Option<(Bdd, Bdd)> {
        self.0.cofactors().map(|(t, e)| (Bdd(t), Bdd(e)))
    }

    /// Nodes of this function, terminals included.
    pub fn node_count(&self) -> usize {
        self.0.node_count()
    }

    /// Number of satisfying assignments over `nvars` variables (as f64).
    pub fn sat_count(&self, nvars: u32) -> f64 {
        let mut cache = oxidd::util::SatCountCache::<
            oxidd::util::num::F64,
            std::hash::BuildHasherDefault<rustc_hash::FxHasher>,
        >::default();
        self.0.sat_count(nvars, &mut cache).0
    }

    /// The value under an assignment (variables not given are read as false).
    pub fn eval(&self, assignment: &[(u32, bool)]) -> bool {
        self.0.eval(assignment.iter().copied())
    }

    fn levels(&self, vars: &[u32]) -> Vec<oxidd::LevelNo> {
        let mut l: Vec<oxidd::LevelNo> = self
            .0
            .with_manager_shared(|m, _| vars.iter().map(|&v| m.var_to_level(v)).collect());
        l.sort_unstable();
        l.dedup();
        l
    }

    /// The function with each variable `from` renamed to `to` (pairs in `map`), in one
    /// pass; the renaming must keep the order of the variables the function depends on.
    ///
    /// # Errors
    /// [`DdError::NotMonotone`] when it does not; [`DdError::OutOfMemory`].
    pub fn relabel(&self, map: &[(u32, u32)]) -> Result<Bdd, DdError> {
        self.0.with_manager_shared(|m, f| {
            let lmap: rustc_hash::FxHashMap<oxidd::LevelNo, oxidd::LevelNo> = map
                .iter()
                .map(|&(a, b)| (m.var_to_level(a), m.var_to_level(b)))
                .collect();
            let mut memo = Memo::new(m);
            let e = super::edges::relabel(m, f, &lmap, &mut memo)?;
            Ok(Bdd(BDDFunction::from_edge(m, e)))
        })
    }

    /// The exact number of satisfying assignments of `vars` (saturating at `u128::MAX`).
    ///
    /// # Errors
    /// [`DdError::Support`] when the function depends on a variable outside `vars`.
    pub fn count(&self, vars: &[u32]) -> Result<u128, DdError> {
        let levels = self.levels(vars);
        self.0.with_manager_shared(|m, f| {
            super::edges::count(m, f, &levels, &|t| {
                *t == oxidd_rules_bdd::simple::BDDTerminal::True
            })
        })
    }

    /// Every satisfying assignment of `vars` (don't-cares expanded), each as the values of
    /// `vars` in the order given, at most `limit` of them.
    pub fn assignments(&self, vars: &[u32], limit: usize) -> Vec<Vec<bool>> {
        self.0.with_manager_shared(|m, f| {
            let mut by_level: Vec<(oxidd::LevelNo, usize)> = vars
                .iter()
                .enumerate()
                .map(|(i, &v)| (m.var_to_level(v), i))
                .collect();
            by_level.sort_unstable();
            let mut out = Vec::new();
            let mut cur = vec![false; vars.len()];
            fn rec<'id>(
                m: &<BDDFunction as Function>::Manager<'id>,
                f: oxidd_core::util::Ref<
                    '_,
                    <<BDDFunction as Function>::Manager<'id> as Manager>::Edge,
                >,
                lv: &[(oxidd::LevelNo, usize)],
                k: usize,
                cur: &mut Vec<bool>,
                out: &mut Vec<Vec<bool>>,
                limit: usize,
            ) {
                if out.len() >= limit {
                    return;
                }
                match view(m, f) {
                    View::Terminal(t) => {
                        if t != oxidd_rules_bdd::simple::BDDTerminal::True {
                            return;
                        }
                        if k == lv.len() {
                            out.push(cur.clone());
                            return;
                        }
                        for b in [false, true] {
                            cur[lv[k].1] = b;
                            rec(m, f, lv, k + 1, cur, out, limit);
                        }
                    }
                    View::Inner { level, then, els } => {
                        if k == lv.len() {
                            return; // depends on a variable outside `vars`: not an assignment of them
                        }
                        if lv[k].0 < level {
                            for b in [false, true] {
                                cur[lv[k].1] = b;
                                rec(m, f, lv, k + 1, cur, out, limit);
                            }
                        } else if lv[k].0 == level {
                            cur[lv[k].1] = false;
                            rec(m, els, lv, k + 1, cur, out, limit);
                            cur[lv[k].1] = true;
                            rec(m, then, lv, k + 1, cur, out, limit);
                        }
                    }
                }
            }
            rec(m, f, &by_level, 0, &mut cur, &mut out, limit);
            out
        })
    }

    /// A satisfying assignment as (variable, value) pairs along one path, if any.
    pub fn pick_path(&self) -> Option<Vec<(u32, bool)>> {
        let mut out = Vec::new();
        let mut f = self.clone();
        if f.is_false() {
            return None;
        }
        while let Some(v) = f.top_var() {
            let (t, e) = f.cofactors()?;
            if t.is_false() {
                out.push((v, false));
                f = e;
            } else {
                out.push((v, true));
                f = t;
            }
        }
        Some(out)
    }
}
