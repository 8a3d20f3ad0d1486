//! # Symbolic engine
//!
//! The MDP, the DFA, their product, the precomputation, value iteration and the policy,
//! all on BDDs and ADDs (SPEC 1, 5, 6). Models are built from the action rules (see
//! `build` and `occupancy`), never by enumerating states, except by the `integer`
//! encoding, whose definition is to enumerate. Files mirror the explicit engine's:
//! `product` (with reachability), `precompute`, `value_iteration`, `policy`.
//!
//! Resource use is explicit: both managers are created with fixed capacities, garbage is
//! collected by policy (OxiDD's automatic collection ignores the terminal table), every
//! allocation failure becomes [`SymbolicError::Dd`] naming the phase, and `--max-nodes`,
//! `--timeout` and `--max-iterations` end the run with [`SymbolicError::Limit`].

mod build;
mod class;
pub mod game;
mod hybrid;
mod integer;
mod managers;
mod model;
mod policy;
mod precompute;
mod product;
mod relation;
mod rules;
mod settings;
pub mod sgame;
mod sound;
mod sparse;
mod value_iteration;

use std::collections::HashMap;

pub use model::Reordered;
pub use model::{Dd, SymAction, SymbolicMdp};
pub use product::SymbolicProduct;
pub use settings::{
    DfaForm, Relation, Reorder, ReorderMethod, ReorderWhen, Solver, AUTO_DFA_STATES, REORDER_BUDGET,
};

use crate::dd::{Add, AddManager, Bdd, BddManager, DdError};
use crate::dfa::{Conjuncts, Dfa};
use crate::domain::{Domain, LocId, ObjId, State, ELSE};
use crate::encoding::{Copy, EncodingKind, Layout, Ordering, OrderingError};
use crate::explicit::ExplicitError;
use crate::limits::Limits;
use crate::metrics::{PhaseTimes, Stopwatch};
use crate::numeric::SolveConfig;
use crate::policy::{PolicyEntry, PolicyTable};
use crate::progress::Progress;
use crate::scenario::Scenario;

/// Why the symbolic engine stopped.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SymbolicError {
    /// A decision-diagram operation failed (the manager is full).
    #[error("limit reached: decision-diagram memory during {phase}: {source} (raise --max-nodes or choose another encoding or ordering)")]
    Dd {
        /// The phase.
        phase: &'static str,
        /// What happened.
        source: DdError,
    },
    /// A resource limit was reached.
    #[error("limit reached: {limit} during {phase} ({detail})")]
    Limit {
        /// The limit.
        limit: &'static str,
        /// The phase it ended.
        phase: &'static str,
        /// How far the run got.
        detail: String,
    },
    /// The ordering does not fit the scenario.
    #[error("{0}")]
    Ordering(#[from] OrderingError),
    /// The encoding does not apply to the scenario.
    #[error("{0}")]
    Unsupported(String),
    /// The enumeration of the `integer` encoding stopped.
    #[error("{0}")]
    Explicit(#[from] ExplicitError),
}

impl From<crate::numeric::NumericError> for SymbolicError {
    fn from(x: crate::numeric::NumericError) -> Self {
        match x {
            crate::numeric::NumericError::Limit {
                limit,
                phase,
                detail,
            } => SymbolicError::Limit {
                limit,
                phase,
                detail,
            },
        }
    }
}

impl SymbolicError {
    /// The error of a decision-diagram failure in a phase (a passed deadline is the
    /// `--timeout` limit).
    pub fn from_dd(phase: &'static str, e: DdError) -> Self {
        match e {
            DdError::Interrupted => SymbolicError::Limit {
                limit: "--timeout",
                phase,
                detail: "the time limit passed".into(),
            },
            e => SymbolicError::Dd { phase, source: e },
        }
    }

    /// Whether the error is a resource limit (exit status 2).
    pub fn is_limit(&self) -> bool {
        match self {
            SymbolicError::Dd { .. } | SymbolicError::Limit { .. } => true,
            SymbolicError::Explicit(e) => e.is_limit(),
            _ => false,
        }
    }
}

/// Settings of the symbolic engine.
#[derive(Clone, Debug)]
pub struct SymbolicConfig {
    /// The encoding.
    pub encoding: EncodingKind,
    /// The variable ordering.
    pub ordering: Ordering,
    /// Inner-node capacity of each manager.
    pub node_capacity: usize,
    /// Terminal capacity of the ADD manager under `--solver add` and `hybrid` (the
    /// others size it by the state bits: `terminal_entries`).
    pub terminal_capacity: usize,
    /// Apply-cache entries of the ADD manager (the BDD manager's: [`bdd_cache_entries`]).
    pub cache_capacity: usize,
    /// Worker threads of the BDD manager's parallel apply (`--threads`).
    pub threads: u32,
    /// The solver of the undecided states.
    pub solver: Solver,
    /// Dynamic reordering (`--reorder`).
    pub reorder: Reorder,
    /// The transition relation's form.
    pub relation: Relation,
    /// How the DFA enters the product (`--dfa`).
    pub dfa: DfaForm,
    /// `--encoding auto`: `encoding` is a placeholder until [`SymbolicConfig::for_scenario`]
    /// chooses it.
    pub auto: bool,
}

impl SymbolicConfig {
    /// The defaults for an encoding: its default ordering, room for 2^26 nodes per
    /// manager (reserved virtually; memory is used as nodes are made, so small runs pay
    /// nothing for it: tower13 under `object` peaks at 28 M live nodes, and 2^24 made it
    /// collect garbage until it ran out).
    pub fn new(encoding: EncodingKind) -> Self {
        SymbolicConfig {
            encoding,
            ordering: Ordering::default_for(encoding),
            node_capacity: 1 << 26,
            terminal_capacity: 1 << 21,
            cache_capacity: 1 << 18,
            threads: default_threads(),
            solver: Solver::Auto,
            reorder: Reorder::default(),
            relation: Relation::Partitioned,
            dfa: DfaForm::Auto,
            auto: false,
        }
    }

    /// The settings for one scenario: under `--encoding auto` the encoding
    /// [`crate::encoding::choose`] picks (with its default ordering, keeping any explicit
    /// group, state and DFA order, interleaving and bit order) and the choice; otherwise
    /// these settings and `None`.
    pub fn for_scenario(&self, sc: &Scenario) -> (SymbolicConfig, Option<crate::encoding::Choice>) {
        if !self.auto {
            return (self.clone(), None);
        }
        let choice = crate::encoding::choose(&sc.domain, &sc.task.resolved, &self.ordering.state);
        let mut c = self.clone();
        c.auto = false;
        c.encoding = choice.kind;
        c.ordering.encoding = choice.kind;
        (c, Some(choice))
    }
}

/// The default number of the BDD manager's worker threads: the machine's cores, at most 8.
/// On this 2-core machine two threads solve tower12 under `object` in 0.65 times the time
/// of one (docs/RESULTS.md); on the smallest scenarios they cost a few milliseconds.
pub fn default_threads() -> u32 {
    std::thread::available_parallelism().map_or(1, |n| n.get().min(8) as u32)
}

/// The BDD manager's apply-cache entries for a layout of `vars` variables: 2^(vars/4),
/// between 2^18 and 2^22. OxiDD's cache is a fixed direct-mapped table allocated at once
/// (2^22 entries: about 80 MB and 0.1 s before the first node), so small models keep the
/// small one; from 88 variables (tower10 under `object`) the larger one spares
/// recomputation: tower11 in 0.8 times the time of the 2^18 cache (docs/RESULTS.md). A
/// smaller one for small layouts was tried and rejected: the product's work follows the
/// DFA, not the variables (`subgoals` 12, 4,097 DFA states: 13.0 s against 4.4 s with
/// 2^14 entries).
pub fn bdd_cache_entries(vars: u32) -> usize {
    1 << (vars / 4).clamp(18, 22)
}

/// The ADD manager's apply-cache entries: 2^14 below 48 variables, else
/// [`SymbolicConfig::cache_capacity`]. Outside `--solver add` the ADDs are the
/// probabilities and the matrices read once, and allocating and clearing 2^18 entries took
/// about 3 ms of arch3's whole run of 15 ms.
fn add_cache_entries(cfg: &SymbolicConfig, vars: u32) -> usize {
    if vars < 48 && cfg.solver != Solver::Add {
        cfg.cache_capacity.min(1 << 14)
    } else {
        cfg.cache_capacity
    }
}

/// The ADD manager's terminal slots. OxiDD writes every slot when it makes the manager
/// (2^21 of them: about 35 ms, half of arch3's whole run, and a fifth of compound5's
/// under `location`), and the table never grows. Value iteration on ADDs (`--solver add`)
/// makes a terminal per distinct value of each iterate, and the hybrid solver's policy a
/// Q-value per state and action: they keep `cfg.terminal_capacity`. The sparse solver's
/// ADDs hold probabilities and, at the end, one value per product state: it gets four
/// times a bound on the product states, at least 2^14. The bound is 2^b for `b` state
/// bits, or the domain's count ([`product_state_bound`]) where the sparse solver surely
/// fits its memory budget (`--solver auto` hands a model to the hybrid solver only when
/// the table is whole, so a table cut by the domain's count never keeps the hybrid solver
/// from a model that needs it).
fn terminal_entries(cfg: &SymbolicConfig, layout: &Layout, domain_bound: Option<u128>) -> usize {
    if matches!(cfg.solver, Solver::Add | Solver::Hybrid) {
        return cfg.terminal_capacity;
    }
    let bits = layout.vars(&layout.product_state(), Copy::Cur).len() as u32;
    let by_bits = 1usize << (bits + 2).clamp(14, 40);
    let by_domain = domain_bound.map_or(usize::MAX, |b| {
        usize::try_from(b.saturating_mul(4))
            .unwrap_or(usize::MAX)
            .max(1 << 14)
    });
    cfg.terminal_capacity.min(by_bits).min(by_domain)
}

/// At most how many product states (times counter values) a scenario can have, when the
/// sparse solver's matrices could not pass its memory budget even with every state
/// reachable: every object in the gripper, `else` or a named location, the human at any
/// position, the DFA (`dfa_states`) and the counter (`counter` values) in any state; each
/// state's rows at most every human move once (an object to another place, a step) and
/// two entries per robot choice (picks and `wait`, or places and `wait`). `None` when the
/// count or the entries pass the budget.
fn product_state_bound(d: &crate::domain::Domain, dfa_states: u128, counter: u64) -> Option<u128> {
    let places = d.locations.len() as u128;
    let positions = d.human.positions.len().max(1) as u128;
    let mut states = dfa_states
        .checked_mul(u128::from(counter.max(1)))?
        .checked_mul(positions)?;
    for _ in 0..d.objects.len() {
        states = states.checked_mul(places)?;
    }
    let objects = d.objects.len() as u128;
    let choices = objects.max(places - 1) + 1;
    let human = objects * places + positions;
    let entries = states.checked_mul(human + 2 * choices)?;
    (sparse::memory_estimate((entries, 0)) <= SPARSE_BUDGET_BYTES).then_some(states)
}

/// The memory the sparse solver may plan for before `--solver auto` hands the model to
/// the hybrid solver. The estimate counts the entries (28 bytes each while the rows are
/// sorted); the solve phase's measured peak is about 2.5 times it (temporal4 under
/// `location`: estimate 98.5 MB, 230 MB more than the hybrid run), so 1 GiB keeps the
/// sparse solver below about 3 GB. The 5-spot temporal task under `location` estimates
/// 4.7 GB: the sparse solver peaks at 10.5 GB and 261 s there, the hybrid at 1.7 GB and
/// 50 s (docs/RESULTS.md).
const SPARSE_BUDGET_BYTES: u64 = 1 << 30;

/// What every solver of the symbolic engine reads: the product, the sets decided by the
/// precomputation, the settings.
pub(crate) struct Inputs<'a> {
    pub p: &'a product::SymbolicProduct,
    /// The MDP the product was made from (its Eq. 1 for the matrices).
    pub mdp: &'a SymbolicMdp,
    pub lay: &'a Layout,
    pub dd: &'a model::Dd,
    /// States of value 0.
    pub zero: &'a Bdd,
    /// States of value 1.
    pub one: &'a Bdd,
    /// The initial product state.
    pub initial: &'a Bdd,
    pub cfg: &'a SolveConfig,
    pub limits: &'a Limits,
    pub progress: &'a dyn Progress,
    /// The non-zero entries of the human's and the robot's matrices in the rows of the
    /// undecided states given, when `--solver auto` counted them to choose the solver (the
    /// sparse solver needs them again: under `object` on temporal4 they took 0.17 s).
    pub counted: Option<(Bdd, (u128, u128))>,
}

impl Inputs<'_> {
    /// The product's matrices (made on the first call).
    pub(crate) fn mx(&self) -> Result<&product::Matrices, DdError> {
        self.p.matrices(self.mdp)
    }
}

/// The phases in which `--reorder auto` may reorder: before anything is numbered by the
/// variable order (ODDs, the solvers' rows, policy tables).
const AUTO_PHASES: [&str; 4] = ["build", "reach", "product", "precompute"];

/// Limits, peak tracking and garbage collection between steps.
pub(crate) struct Checkpoint {
    phase: &'static str,
    bm: BddManager,
    am: AddManager,
    /// `--reorder auto`, asked in [`AUTO_PHASES`].
    auto: Option<std::sync::Arc<managers::AutoReorder>>,
    limits: Limits,
    terminal_capacity: usize,
    node_capacity: usize,
    peak: usize,
    iterations: u64,
    /// ADD nodes left by the last collection.
    after_gc: usize,
}

impl Checkpoint {
    /// A checkpoint of its own for a side computation on the managers `dd` (a table, the
    /// end components of a streamed layer): `limits` enforced, no capacities to collect
    /// against.
    fn side(phase: &'static str, dd: &model::Dd, limits: Limits) -> Self {
        Checkpoint {
            phase,
            bm: dd.bm.clone(),
            am: dd.am.clone(),
            auto: None,
            limits,
            terminal_capacity: usize::MAX,
            node_capacity: usize::MAX,
            peak: 0,
            iterations: 0,
            after_gc: 0,
        }
    }

    fn phase(&mut self, name: &'static str, progress: &dyn Progress) {
        if let Some(a) = &self.auto {
            for note in a.take_notes() {
                progress.phase(&note);
            }
            if !AUTO_PHASES.contains(&name) {
                a.turn_off();
            }
        }
        progress.phase(name);
        self.phase = name;
    }

    fn dd(&self, e: DdError) -> SymbolicError {
        SymbolicError::from_dd(self.phase, e)
    }

    fn dd_at(&self, phase: &'static str, e: DdError) -> SymbolicError {
        SymbolicError::from_dd(phase, e)
    }

    fn live(&self) -> usize {
        self.bm.num_nodes() + self.am.num_nodes()
    }

    /// Records the peak and enforces `--max-nodes` and `--timeout`.
    fn check(&mut self) -> Result<(), SymbolicError> {
        let live = self.live();
        self.peak = self.peak.max(live);
        self.bm.parallel_if_large();
        if let Some(max) = self.limits.max_nodes {
            if live > max {
                // Collect first: the count includes garbage.
                self.bm.gc();
                self.am.gc();
                let live = self.live();
                if live > max {
                    return Err(SymbolicError::Limit {
                        limit: "--max-nodes",
                        phase: self.phase,
                        detail: format!("{live} live nodes > {max}"),
                    });
                }
            }
        }
        if self.limits.expired() {
            return Err(SymbolicError::Limit {
                limit: "--timeout",
                phase: self.phase,
                detail: format!("{} live nodes", self.live()),
            });
        }
        if let Some(a) = self
            .auto
            .as_ref()
            .filter(|_| AUTO_PHASES.contains(&self.phase))
        {
            a.maybe(&self.bm, &self.am, &self.limits.stop())
                .map_err(|e| SymbolicError::from_dd(self.phase, e))?;
        }
        Ok(())
    }

    /// After an iteration: collect the ADD manager's garbage once it has doubled since the
    /// last collection (or its terminal table fills), then check limits. The BDD manager is
    /// left alone: value iteration makes no BDDs.
    fn iteration(&mut self) -> Result<(), SymbolicError> {
        self.iterations += 1;
        let nodes = self.am.num_nodes();
        if self.am.num_terminals() > self.terminal_capacity / 4
            || nodes > 2 * self.after_gc + (1 << 17)
            || nodes > self.node_capacity / 2
        {
            self.peak = self.peak.max(self.live());
            self.am.gc();
            self.after_gc = self.am.num_nodes();
        }
        self.check()
    }
}

/// Everything the symbolic engine computed for a scenario.
pub struct SymbolicSolution {
    /// The symbolic MDP.
    pub mdp: SymbolicMdp,
    /// The product.
    pub product: SymbolicProduct,
    /// Product states with Pmax 0.
    pub prob0: Bdd,
    /// Product states with Pmax 1 (for `--horizon`, the targets).
    pub prob1: Bdd,
    /// The value of every product state (with `--sound`, the lower bound).
    pub values: Add,
    /// The ADD solver's upper bound of every product state (not under the plain rule).
    pub upper: Option<Add>,
    /// The sparse solver's bounds at the initial state (not under the plain rule).
    pub initial_bounds: Option<(f64, f64)>,
    /// The solver that ran.
    pub solver: Solver,
    /// The method that computed the values, as reports name it.
    pub method: String,
    /// Strongly connected components solved one after the other.
    pub blocks: usize,
    /// Value-iteration iterations.
    pub iterations: u64,
    /// The last largest change.
    pub residual: f64,
    /// The policy `(a, x, q)` (unbounded objective only).
    pub policy: Option<Bdd>,
    /// Reachable MDP states.
    pub mdp_states: u128,
    /// Reachable product states.
    pub product_states: u128,
    /// Largest number of live nodes seen.
    pub peak_nodes: usize,
    /// Time per phase (`parse`, `dfa`, `total` left to the caller).
    pub times: PhaseTimes,
    /// The assignment of the initial product state.
    initial: Vec<(u32, bool)>,
    /// `integer` encoding: state to number.
    integer_index: HashMap<State, u64>,
}

/// Checks that the encoding and the ordering apply, lays the variables out (with an
/// interventions counter of `counter` values for games), starts the managers and builds
/// the MDP under the encoding, with the checkpoint that watches the limits from then on.
pub(crate) fn build_model(
    sc: &Scenario,
    dfa: &Conjuncts,
    cfg: &SymbolicConfig,
    counter: Option<u64>,
    limits: &Limits,
    progress: &dyn Progress,
) -> Result<(SymbolicMdp, Checkpoint), SymbolicError> {
    let d = &sc.domain;
    let atoms = &sc.task.resolved;
    let classes = match cfg.encoding {
        EncodingKind::Occupancy => {
            sc.occupancy_allowed().map_err(|why| SymbolicError::Unsupported(format!("the occupancy encoding is an exact quotient only when objects are interchangeable, but {why}; use the class, object or location encoding")))?;
            Some(crate::domain::Classes::one(d.num_objects()))
        }
        EncodingKind::Class => Some(sc.classes().0),
        _ => None,
    };
    if cfg.ordering.encoding != cfg.encoding {
        return Err(SymbolicError::Ordering(OrderingError {
            origin: cfg.ordering.source.clone(),
            message: format!(
                "the ordering is for the {} encoding, not {}",
                cfg.ordering.encoding.name(),
                cfg.encoding.name()
            ),
        }));
    }
    progress.phase("build");
    let explored = match cfg.encoding {
        EncodingKind::Integer => Some(crate::explicit::explore(d, limits, progress)?),
        _ => None,
    };
    let n_actions = match &classes {
        Some(c) => class::class_actions(d, c).len(),
        None => d.num_action_ids(),
    };
    let metas = build::state_metas(
        d,
        cfg.encoding,
        explored.as_ref().map_or(0, |m| m.num_states()),
        classes.as_ref().map_or(0, |c| c.len()),
    );
    let layout = Layout::with_counter(
        &metas,
        &crate::encoding::DfaBits::of(dfa),
        n_actions as u64,
        counter,
        &cfg.ordering,
    )?;
    let bm = BddManager::new(
        cfg.node_capacity,
        bdd_cache_entries(layout.num_vars),
        cfg.threads,
    );
    let dfa_states = dfa.product_size() + u128::from(dfa.sink.is_some());
    let terminals = terminal_entries(
        cfg,
        &layout,
        product_state_bound(d, dfa_states, counter.unwrap_or(1)),
    );
    let am = AddManager::new(
        cfg.node_capacity,
        terminals,
        add_cache_entries(cfg, layout.num_vars),
    );
    bm.add_vars(layout.num_vars);
    am.add_vars(layout.num_vars);
    if !cfg.ordering.levels.is_empty() {
        // The levels listed: set on the empty managers, so nothing moves.
        let order = layout
            .order_of_names(&cfg.ordering.levels)
            .map_err(|message| {
                SymbolicError::Ordering(OrderingError {
                    origin: cfg.ordering.source.clone(),
                    message,
                })
            })?;
        bm.set_order(&order);
        am.set_order(&order);
    }
    if cfg.reorder.when != ReorderWhen::None && cfg.reorder.method == ReorderMethod::Exact {
        let groups = layout.reorder_blocks(true, &bm.order()).len();
        if groups > crate::dd::EXACT_MAX_BLOCKS {
            return Err(SymbolicError::Ordering(OrderingError {
                origin: "--reorder-method exact".into(),
                message: format!(
                    "the exact search takes at most {} meta-variables; this model has {groups} (use sift, group-sift, window2, window3 or converge)",
                    crate::dd::EXACT_MAX_BLOCKS
                ),
            }));
        }
    }
    let auto = (cfg.reorder.when == ReorderWhen::Auto).then(|| {
        std::sync::Arc::new(managers::AutoReorder::new(
            layout.reorder_blocks(cfg.reorder.method.groups(), &bm.order()),
            &cfg.reorder,
        ))
    });
    let dd = Dd {
        bm: bm.clone(),
        am: am.clone(),
        stop: limits.stop(),
        auto: auto.clone(),
    };
    let mut ck = Checkpoint {
        phase: "build",
        bm,
        am,
        auto,
        limits: limits.clone(),
        terminal_capacity: terminals,
        node_capacity: cfg.node_capacity,
        peak: 0,
        iterations: 0,
        after_gc: 0,
    };
    let built = match cfg.encoding {
        EncodingKind::Integer => integer::build_integer(
            dd,
            d,
            layout,
            explored.as_ref().expect("explored above"),
            atoms,
        ),
        kind => match &classes {
            Some(c) => class::build_class(dd, d, layout, atoms, c, kind),
            None => build::build_rules(dd, d, layout, kind, atoms),
        },
    };
    let mut mdp = built.map_err(|e| ck.dd(e))?;
    mdp.relation = cfg.relation;
    if cfg.relation == Relation::Monolithic {
        // `T = robot + [enabled] * human`: the human's part copied under every action.
        let t = mdp
            .eq1()
            .and_then(|q| {
                let en = mdp.dd.am.from_bdd(&mdp.enabled)?;
                q.robot.plus(&en.times(&q.human)?)
            })
            .map_err(|e| ck.dd(e))?;
        mdp.trans = Some(t);
    }
    ck.bm.gc();
    ck.am.gc();
    ck.check()?;
    if cfg.reorder.when == ReorderWhen::Once {
        mdp.reordered = Some(reorder_now(&mdp, &cfg.reorder, &ck, progress)?);
        ck.check()?;
    }
    Ok((mdp, ck))
}

/// Reorders the managers of `mdp` by `r` over the layout's blocks (each current bit with its
/// next copy; a meta-variable's bits together for group sifting), showing the method, the
/// nodes before and after and the time on `progress`.
fn reorder_now(
    mdp: &SymbolicMdp,
    r: &Reorder,
    ck: &Checkpoint,
    progress: &dyn Progress,
) -> Result<Reordered, SymbolicError> {
    progress.phase(&format!("reorder ({})", r.method.name()));
    let blocks = mdp
        .layout
        .reorder_blocks(r.method.groups(), &mdp.dd.bm.order());
    let stop = ck.limits.stop();
    let stats = crate::dd::reorder(&mdp.dd.bm, &mdp.dd.am, &r.job(&blocks), &|| stop.passed())
        .map_err(|e| ck.dd_at("reorder", e))?;
    progress.phase(&format!(
        "reordered ({}): {} -> {} BDD nodes in {:.2} s, {} moves",
        r.method.name(),
        stats.nodes_before,
        stats.nodes_after,
        stats.time_s,
        stats.moves
    ));
    Ok(Reordered {
        method: r.method,
        runs: 1,
        order: mdp.level_names(),
        stats,
    })
}

/// The report of a solver on numbered states (sparse or hybrid): its lower-bound ADD, the
/// numeric core's sweeps, method and blocks.
fn numbered(
    values: Add,
    s: &crate::numeric::Solution,
) -> (value_iteration::SymbolicVi, String, usize) {
    let vi = value_iteration::SymbolicVi {
        values,
        iterations: s.iterations,
        residual: s.residual,
    };
    (vi, s.method.clone(), s.blocks)
}

/// Runs the symbolic engine on a scenario.
///
/// # Errors
/// [`SymbolicError`]: an encoding that does not apply, an ordering that does not fit, or
/// a limit.
pub fn solve(
    sc: &Scenario,
    dfa: &Dfa,
    cfg: &SymbolicConfig,
    scfg: &SolveConfig,
    limits: &Limits,
    progress: &dyn Progress,
) -> Result<SymbolicSolution, SymbolicError> {
    solve_conjuncts(
        sc,
        &Conjuncts::single(dfa.clone()),
        cfg,
        scfg,
        limits,
        progress,
    )
}

/// [`solve`] with the DFA as conjuncts: one part is the enumerated DFA, several stay
/// symbolic in the product (each in its own bits of the DFA variable, see
/// [`crate::dfa::Conjuncts`]).
///
/// # Errors
/// As [`solve`].
pub fn solve_conjuncts(
    sc: &Scenario,
    dfa: &Conjuncts,
    cfg: &SymbolicConfig,
    scfg: &SolveConfig,
    limits: &Limits,
    progress: &dyn Progress,
) -> Result<SymbolicSolution, SymbolicError> {
    let d = &sc.domain;
    let atoms = &sc.task.resolved;
    let mut clock = Stopwatch::start();
    let mut times = PhaseTimes::default();
    let (mdp, mut ck) = build_model(sc, dfa, cfg, None, limits, progress)?;
    times.build = clock.lap();
    // Product.
    let q_init = dfa.step(dfa.initial(), d.label_bits(&d.initial, atoms));
    let product = product::build(&mdp, dfa, q_init, &mut ck, progress)?;
    times.product = clock.lap();
    let lay = &mdp.layout;
    let e = |x: DdError, ph: &'static str| SymbolicError::Dd {
        phase: ph,
        source: x,
    };
    let mdp_states = product
        .reach_mdp
        .count(&lay.vars(&lay.state, Copy::Cur))
        .map_err(|x| e(x, "reach"))?;
    let product_states = product
        .reach
        .count(&lay.vars(&lay.product_state(), Copy::Cur))
        .map_err(|x| e(x, "product"))?;
    // Precomputation.
    ck.phase("precompute", progress);
    let sp = precompute::Spaces::new(&mdp.dd.bm, lay).map_err(|x| e(x, "precompute"))?;
    let prob0 = precompute::prob0a(&product, &mut ck, progress)?;
    let (prob1, attractor) = match scfg.horizon {
        None => precompute::prob1e(&product, &sp, &prob0, &mut ck, progress)?,
        Some(_) => (product.target.clone(), mdp.dd.bm.f()),
    };
    times.precompute = clock.lap();
    ck.phase("solve", progress);
    let mut upper = None;
    let mut initial_bounds = None;
    let zero_one = match scfg.horizon {
        None => (prob0.clone(), prob1.clone()),
        Some(_) => (prob0.clone(), product.target.clone()),
    };
    let maybe = product
        .reach
        .and_not(&zero_one.0)
        .and_then(|m| m.and_not(&zero_one.1))
        .map_err(|x| e(x, "solve"))?;
    let decided_all = maybe.is_false();
    let mut counted = None;
    let solver = match cfg.solver {
        Solver::Auto if decided_all => Solver::Sparse,
        Solver::Auto => {
            let mx = product.matrices(&mdp).map_err(|x| e(x, "solve"))?;
            let counts =
                sparse::entry_counts(mx, lay, &mdp.dd.am, &maybe).map_err(|x| e(x, "solve"))?;
            let bytes = sparse::memory_estimate(counts);
            counted = Some((maybe.clone(), counts));
            if bytes <= SPARSE_BUDGET_BYTES || ck.terminal_capacity < cfg.terminal_capacity {
                Solver::Sparse
            } else {
                Solver::Hybrid
            }
        }
        s => s,
    };
    let inputs = Inputs {
        p: &product,
        mdp: &mdp,
        lay,
        dd: &mdp.dd,
        zero: &zero_one.0,
        one: &zero_one.1,
        initial: &product.initial,
        cfg: scfg,
        limits,
        progress,
        counted,
    };
    let mut sparse_out = None;
    let (vi, method, blocks) = match (solver, scfg.horizon) {
        _ if decided_all => {
            // Nothing to iterate: every reachable state has value 0 or 1 (or is a target).
            let at_one = !product
                .initial
                .and(&zero_one.1)
                .map_err(|x| e(x, "solve"))?
                .is_false();
            let v = if at_one { 1.0 } else { 0.0 };
            initial_bounds = Some((v, v));
            let values = mdp.dd.am.from_bdd(&zero_one.1).map_err(|x| e(x, "solve"))?;
            (
                value_iteration::SymbolicVi {
                    values,
                    iterations: 0,
                    residual: 0.0,
                },
                "none: the precomputation decided every state (exact)".to_string(),
                0,
            )
        }
        (Solver::Sparse, _) => {
            let out = sparse::solve(&inputs, &mut ck)?;
            initial_bounds = out.initial_bounds;
            let r = numbered(out.values.clone(), &out.solution);
            sparse_out = Some(out);
            r
        }
        (Solver::Hybrid, _) => {
            let out = hybrid::solve(&inputs, &mut ck)?;
            initial_bounds = out.initial_bounds;
            numbered(out.values, &out.solution)
        }
        (_, None) if scfg.sound => {
            let b = sound::interval_iteration(&inputs, &sp, &mut ck)?;
            upper = Some(b.upper);
            (
                value_iteration::SymbolicVi {
                    values: b.lower,
                    iterations: b.iterations,
                    residual: b.gap,
                },
                format!(
                    "interval iteration on ADDs (Jacobi, {}end components deflated)",
                    if scfg.topological {
                        "topological order of the DFA's components, "
                    } else {
                        ""
                    }
                ),
                b.stages,
            )
        }
        (_, None) => (
            value_iteration::value_iteration(&inputs, &sp, &mut ck)?,
            "value iteration on ADDs (Jacobi, plain stopping rule: not a bound)".to_string(),
            1,
        ),
        (_, Some(k)) => {
            let v = value_iteration::bounded(&inputs, &sp, k, &mut ck)?;
            (v, format!("bounded horizon on ADDs ({k} steps, exact)"), 1)
        }
    };
    times.solve = clock.lap();
    let policy = match scfg.horizon {
        None => {
            ck.phase("policy", progress);
            let bits: Vec<u32> = lay.metas[lay.action].cur.iter().rev().copied().collect();
            let almost_sure = if scfg.fastest {
                let (fast, _) = policy::fastest_almost_sure(&inputs, &sp, &mut ck)?;
                // A value-1 state without a fastest choice (none should be) keeps its
                // attractor choice.
                let covered = fast.exists(&sp.action).map_err(|x| e(x, "policy"))?;
                fast.or(&attractor.and_not(&covered).map_err(|x| e(x, "policy"))?)
                    .map_err(|x| e(x, "policy"))?
            } else {
                attractor
            };
            // Choices within epsilon can lose far more than epsilon where the chain mixes
            // slowly; the sparse solver finds the undecided states' policy on its system
            // and makes it optimal by policy iteration.
            let decided = || {
                product
                    .enabled
                    .and(&prob0)
                    .and_then(|z| z.or(&almost_sure))
                    .and_then(|d| policy::pick_min(&mdp.dd.bm, &d, &bits))
                    .map_err(|x| e(x, "policy"))
            };
            Some(match &sparse_out {
                _ if decided_all => decided()?,
                Some(out) => out.policy(&mdp.dd, &decided()?, scfg.epsilon.max(1e-12), limits)?,
                None => {
                    // Without a horizon `maybe` is `reach \ (prob0 | prob1)`.
                    let mx = inputs.mx().map_err(|x| e(x, "policy"))?;
                    let st = value_iteration::Stepper::new(mx, lay, &maybe, &mdp.dd.am, &sp)
                        .map_err(|x| e(x, "policy"))?;
                    policy::extract(&inputs, &st, &sp, &almost_sure, &vi.values, &bits, &mut ck)?
                }
            })
        }
        Some(_) => None,
    };
    times.policy = clock.lap();
    ck.check()?;
    progress.finish();
    let mut sol = SymbolicSolution {
        initial: Vec::new(),
        integer_index: mdp
            .integer_states
            .iter()
            .enumerate()
            .map(|(i, s)| (s.clone(), i as u64))
            .collect(),
        mdp,
        product,
        prob0,
        prob1,
        values: vi.values,
        upper,
        initial_bounds,
        solver,
        method,
        blocks,
        iterations: vi.iterations,
        residual: vi.residual,
        policy,
        mdp_states,
        product_states,
        peak_nodes: ck.peak,
        times,
    };
    sol.initial = sol
        .assignment(d, &d.initial, q_init as usize)
        .expect("the initial state has a code");
    Ok(sol)
}

impl SymbolicSolution {
    /// `Pmax` from the initial product state (with `--sound`, the middle of the bounds).
    pub fn pmax(&self) -> f64 {
        match self.bounds() {
            Some((lo, hi)) => (lo + hi) / 2.0,
            None => self.at_initial(&self.values),
        }
    }

    fn at_initial(&self, f: &Add) -> f64 {
        let a = &self.initial;
        f.eval(&|v| a.iter().find(|(x, _)| *x == v).is_some_and(|(_, b)| *b))
    }

    /// The lower and upper bounds on `Pmax` from the initial state (not under the plain
    /// stopping rule).
    pub fn bounds(&self) -> Option<(f64, f64)> {
        self.initial_bounds.or_else(|| {
            self.upper
                .as_ref()
                .map(|u| (self.at_initial(&self.values), self.at_initial(u)))
        })
    }

    /// One Bellman step `max_a sum T v` on the computed values (for benchmarks of the
    /// value-iteration kernel).
    ///
    /// # Errors
    /// [`SymbolicError::Dd`] when the manager is full.
    pub fn bellman_step(&self) -> Result<Add, SymbolicError> {
        let e = |x| SymbolicError::Dd {
            phase: "solve",
            source: x,
        };
        let lay = &self.mdp.layout;
        let sp = precompute::Spaces::new(&self.mdp.dd.bm, lay).map_err(e)?;
        let maybe = self
            .product
            .reach
            .and_not(&self.prob0)
            .and_then(|m| m.and_not(&self.prob1))
            .map_err(e)?;
        let mx = self.product.matrices(&self.mdp).map_err(e)?;
        let st = value_iteration::Stepper::new(mx, lay, &maybe, &self.mdp.dd.am, &sp).map_err(e)?;
        st.step(&self.values).map_err(e)
    }

    /// Node counts: the product's transition relation as stored (the transition ADD
    /// under `--relation monolithic`, else the BDD pieces), the reachable-state BDD, the
    /// peak.
    pub fn dd_sizes(&self) -> (usize, usize, usize) {
        (
            self.product.relation_nodes(),
            self.product.reach_mdp.node_count(),
            self.peak_nodes,
        )
    }

    /// The values of the state meta-variables of a concrete state.
    fn state_values(&self, d: &Domain, s: &State) -> Option<Vec<u64>> {
        self.mdp
            .state_values(d, s, || self.integer_index.get(s).copied())
    }

    /// The assignment of the product state `(s, q)` over current variables.
    fn assignment(&self, d: &Domain, s: &State, q: usize) -> Option<Vec<(u32, bool)>> {
        let lay = &self.mdp.layout;
        let vals = self.state_values(d, s)?;
        let mut a = Vec::new();
        for (i, &m) in lay.state.iter().enumerate() {
            a.extend(lay.assignment(m, Copy::Cur, vals[i]));
        }
        a.extend(lay.assignment(lay.dfa, Copy::Cur, q as u64));
        Some(a)
    }

    fn decode(&self, d: &Domain, value_of: &dyn Fn(u32) -> bool) -> State {
        decode_state(&self.mdp, d, value_of)
    }

    /// The name of an action value (for quotients, the abstract action).
    fn action_name(&self, d: &Domain, a: usize) -> String {
        self.mdp.actions[a].name(d, self.mdp.classes.as_ref())
    }

    /// The policy's entry for an observed product state, if it is reachable.
    pub fn lookup(&self, d: &Domain, s: &State, q: usize) -> Option<PolicyEntry> {
        let asg = self.assignment(d, s, q)?;
        let value_of = |v: u32| asg.iter().find(|(x, _)| *x == v).is_some_and(|(_, b)| *b);
        if !self.product.reach.eval(&asg) {
            return None;
        }
        Some(self.entry(d, &value_of, q))
    }

    fn entry(&self, d: &Domain, value_of: &dyn Fn(u32) -> bool, q: usize) -> PolicyEntry {
        let lay = &self.mdp.layout;
        let full = |v: u32| value_of(v);
        let mut asg: Vec<(u32, bool)> = lay
            .vars(&lay.product_state(), Copy::Cur)
            .into_iter()
            .map(|v| (v, full(v)))
            .collect();
        let target = self.product.target.eval(&asg);
        let action = match (&self.policy, target) {
            (Some(p), false) => (0..self.mdp.actions.len()).find(|&a| {
                let mut with = asg.clone();
                with.extend(lay.assignment(lay.action, Copy::Cur, a as u64));
                p.eval(&with)
            }),
            _ => None,
        };
        asg.extend(lay.assignment(lay.action, Copy::Cur, 0));
        let value = self.values.eval(&|v| value_of(v));
        let state = self.decode(d, value_of);
        PolicyEntry {
            state: d.state_assignment(&state),
            dfa: q,
            action: action.map(|a| self.action_name(d, a)),
            value,
            target,
            interventions: None,
            adversary: None,
        }
    }

    /// The policy as a table: every product state reachable from the initial one under the
    /// policy, initial first (at most `limit` entries).
    ///
    /// # Errors
    /// [`SymbolicError`] when a decision-diagram operation fails or the table would have
    /// more than `limit` entries.
    pub fn policy_table(
        &self,
        scenario: &str,
        d: &Domain,
        dfa: &Dfa,
        limit: usize,
    ) -> Result<PolicyTable, SymbolicError> {
        let policy = self.policy.as_ref().ok_or_else(|| {
            SymbolicError::Unsupported("a bounded objective has no stationary policy".into())
        })?;
        let lay = &self.mdp.layout;
        let dd = &self.mdp.dd;
        let e = |x| SymbolicError::Dd {
            phase: "policy",
            source: x,
        };
        let ps = lay.product_state();
        let rel = self.product.rel.restrict_choices(policy).map_err(e)?;
        let init = self.initial_bdd().map_err(e)?;
        let mut ck = Checkpoint::side("policy", dd, Limits::default());
        let under = product::reachable(&init, &|s| rel.post(s), &mut ck, &crate::progress::Silent)?;
        let vars = lay.vars(&ps, Copy::Cur);
        let n = under.count(&vars).map_err(e)?;
        if n > limit as u128 {
            return Err(SymbolicError::Limit {
                limit: "policy table size",
                phase: "policy",
                detail: format!("{n} states reachable under the policy > {limit}"),
            });
        }
        let mut entries = Vec::with_capacity(n as usize);
        let init_entry = self.initial_entry(d);
        for bits in under.assignments(&vars, limit) {
            let value_of = |v: u32| vars.iter().position(|&x| x == v).is_some_and(|i| bits[i]);
            let q = lay.decode(lay.dfa, Copy::Cur, &value_of) as usize;
            let en = self.entry(d, &value_of, q);
            if en.state == init_entry.state && en.dfa == init_entry.dfa {
                continue;
            }
            entries.push(en);
        }
        entries.insert(0, init_entry);
        let mut t = PolicyTable::new(scenario, "symbolic", self.pmax(), dfa.atom_names(), entries);
        self.mdp.mark_quotient(d, &mut t);
        Ok(t)
    }

    /// The policy's entry of the initial product state: its action, value and DFA state,
    /// without enumerating anything else.
    pub fn initial_entry(&self, d: &Domain) -> PolicyEntry {
        self.entry(
            d,
            &|v| {
                self.initial
                    .iter()
                    .find(|(x, _)| *x == v)
                    .is_some_and(|(_, b)| *b)
            },
            self.initial_q(),
        )
    }

    /// The classes when the states are a quotient (`class`, `occupancy`).
    pub fn classes(&self) -> Option<&crate::domain::Classes> {
        self.mdp.classes.as_ref()
    }

    fn initial_q(&self) -> usize {
        let lay = &self.mdp.layout;
        lay.decode(lay.dfa, Copy::Cur, &|v| {
            self.initial
                .iter()
                .find(|(x, _)| *x == v)
                .is_some_and(|(_, b)| *b)
        }) as usize
    }

    fn initial_bdd(&self) -> Result<Bdd, DdError> {
        let bm = &self.mdp.dd.bm;
        let mut f = bm.t();
        for &(v, b) in &self.initial {
            f = f.and(&if b { bm.var(v)? } else { bm.not_var(v)? })?;
        }
        Ok(f)
    }
}

impl SymbolicMdp {
    /// The values of the state meta-variables of a concrete state under this MDP's
    /// encoding (`integer`: the state's number, from `number`), or `None` when the
    /// encoding has no code for it.
    pub(crate) fn state_values(
        &self,
        d: &Domain,
        s: &State,
        number: impl FnOnce() -> Option<u64>,
    ) -> Option<Vec<u64>> {
        match self.encoding {
            EncodingKind::Integer => number().map(|i| vec![i]),
            EncodingKind::Occupancy | EncodingKind::Class => Some(class::class_values(
                d,
                self.classes.as_ref().expect("quotients keep their classes"),
                s,
            )),
            kind => build::encode_state(d, &self.layout, kind, &self.dd, s).ok(),
        }
    }
}

/// The concrete state of an assignment of the state variables (for `occupancy`, the
/// canonical representative: objects in order fill the occupied locations in location
/// order, the rest are in `else`).
pub(crate) fn decode_state(m: &SymbolicMdp, d: &Domain, value_of: &dyn Fn(u32) -> bool) -> State {
    let lay = &m.layout;
    let vals: Vec<u64> = lay
        .state
        .iter()
        .map(|&x| lay.decode(x, Copy::Cur, value_of))
        .collect();
    let human = if d.human.positions.is_empty() {
        0
    } else {
        *vals.last().expect("human value") as u16
    };
    let bounded: Vec<LocId> = (0..d.num_locations() as LocId)
        .filter(|&l| l != ELSE)
        .collect();
    match m.encoding {
        EncodingKind::Integer => m.integer_states[vals[0] as usize].clone(),
        EncodingKind::Object => State::new(
            &vals[..d.num_objects()]
                .iter()
                .map(|&v| v as LocId)
                .collect::<Vec<_>>(),
            human,
        ),
        EncodingKind::Location => {
            let mut locs = vec![ELSE; d.num_objects()];
            for (i, &l) in bounded.iter().enumerate() {
                if vals[i] > 0 && (vals[i] as usize) <= locs.len() {
                    locs[vals[i] as usize - 1] = l;
                }
            }
            State::new(&locs, human)
        }
        EncodingKind::Occupancy | EncodingKind::Class => d.state_of_class_code(
            &vals[..bounded.len()],
            m.classes.as_ref().expect("quotients keep their classes"),
            human,
        ),
    }
}

/// The object a quotient action refers to in a concrete state (`pick_from(else)`: the
/// first object in `else`).
pub fn object_at(d: &Domain, s: &State, l: LocId) -> Option<ObjId> {
    (0..d.num_objects() as ObjId).find(|&o| s.loc(o) == l)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// compound5: five objects, each in the gripper, `else` or one of five named
    /// locations (7 places), no human positions, a DFA of 3 states: at most 7^5 * 3 =
    /// 50,421 product states; their rows hold at most 5 * 7 + 1 human moves and 2 * 7
    /// robot entries (six places and `wait`), 50 * 28 bytes a state, 71 MB in all, within
    /// the sparse budget. The table gets four times the states, below the 2^21 the state
    /// bits allow. Twelve objects would pass the budget: the bits decide then.
    #[test]
    fn the_terminal_table_is_cut_to_the_domains_states_where_the_sparse_solver_fits() {
        let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
        let sc = crate::scenario::load(&root.join("specs/compound5.toml")).unwrap();
        let d = &sc.domain;
        assert_eq!(product_state_bound(d, 3, 1), Some(50_421));
        assert_eq!(product_state_bound(d, 3, 4), Some(4 * 50_421));
        let cfg = SymbolicConfig::new(EncodingKind::Location);
        let layout = Layout::with_counter(
            &build::state_metas(d, EncodingKind::Location, 0, 0),
            &crate::encoding::DfaBits {
                domain: 3,
                parts: Vec::new(),
            },
            d.num_action_ids() as u64,
            None,
            &cfg.ordering,
        )
        .unwrap();
        assert_eq!(terminal_entries(&cfg, &layout, Some(50_421)), 4 * 50_421);
        assert_eq!(terminal_entries(&cfg, &layout, None), 1 << 21);
        let hybrid = SymbolicConfig {
            solver: Solver::Hybrid,
            ..cfg
        };
        assert_eq!(terminal_entries(&hybrid, &layout, Some(50_421)), 1 << 21);
        let mut big = d.clone();
        while big.objects.len() < 12 {
            big.objects.push(big.objects[0].clone());
        }
        assert_eq!(product_state_bound(&big, 3, 1), None);
    }
}
