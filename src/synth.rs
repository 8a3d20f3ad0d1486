//! # The pipeline in one call
//!
//! Scenario, task DFA, engine, report and policy: what `synth`, `simulate`, `policy`,
//! `serve` and `compare` do once their arguments are read, and what the Python package
//! calls. The engines live in [`crate::explicit`] and [`crate::symbolic`]; this module only
//! chooses one, times the phases and fills in the report (SPEC 8). No I/O.

use std::time::Instant;

use crate::dfa::{Conjuncts, Dfa, DfaLimits};
use crate::domain::{Domain, State};
use crate::encoding::EncodingKind;
use crate::explicit::game::{GameConfig, Level};
use crate::explicit::ExplicitError;
use crate::limits::Limits;
use crate::metrics::Stopwatch;
use crate::numeric::graph::breadth_first;
use crate::numeric::SolveConfig;
use crate::policy::{concrete_action, PolicyEntry, PolicyTable};
use crate::progress::Progress;
use crate::report::{self, SynthReport};
use crate::scenario::Scenario;
use crate::symbolic::{DfaForm, AUTO_DFA_STATES};
use crate::symbolic::{SymbolicConfig, SymbolicSolution};
use crate::{explicit, Error};

/// Which engine computes the result.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, clap::ValueEnum)]
#[serde(rename_all = "lowercase")]
pub enum Engine {
    /// Decision diagrams end to end (the default).
    Symbolic,
    /// Enumerated states in sparse matrices (the reference).
    Explicit,
}

impl Engine {
    /// The engine's name as the command line and the report spell it.
    pub fn name(self) -> &'static str {
        match self {
            Engine::Symbolic => "symbolic",
            Engine::Explicit => "explicit",
        }
    }
}

/// Everything a synthesis run is configured by.
#[derive(Clone, Debug)]
pub struct Options {
    /// The engine.
    pub engine: Engine,
    /// The symbolic engine's encoding, ordering and relation (unused by the explicit one).
    pub symbolic: SymbolicConfig,
    /// The numerical solution (epsilon, soundness, solver, horizon, ...).
    pub solve: SolveConfig,
    /// Time, state and node limits, and the cancel flag.
    pub limits: Limits,
}

impl Options {
    /// These options for one scenario: under `--encoding auto` (symbolic engine) with the
    /// encoding chosen, and the reason the report gives; otherwise unchanged and `None`.
    pub fn for_scenario(&self, sc: &Scenario) -> (Options, Option<String>) {
        if self.engine != Engine::Symbolic {
            return (self.clone(), None);
        }
        let (symbolic, choice) = self.symbolic.for_scenario(sc);
        let o = Options {
            symbolic,
            ..self.clone()
        };
        (
            o,
            choice.map(|c| format!("auto chose {}: {}", c.kind.name(), c.reason)),
        )
    }
}

/// The most product states a symbolic policy is enumerated into for a policy file.
pub const MAX_POLICY_TABLE: usize = 5_000_000;

/// A solved scenario: its report and, for the unbounded objective, the policy.
pub struct Solved {
    /// The scenario.
    pub scenario: Scenario,
    /// The task's DFA; `None` when it stayed symbolic (`--dfa-form`), never enumerated.
    pub dfa: Option<Dfa>,
    /// The report (SPEC 8).
    pub report: SynthReport,
    /// Explicit engine: every reachable product state (for queries), or `None` under
    /// `--horizon` or when no table was asked for.
    pub table_all: Option<PolicyTable>,
    /// The product states reachable under the policy (the policy file), when asked for.
    pub table: Option<PolicyTable>,
    /// The symbolic solution, for queries of any reachable state.
    pub symbolic: Option<SymbolicSolution>,
}

/// Solves the scenario (the task's DFA, then the chosen engine); `want_table` asks the
/// symbolic engine for the policy as a table (enumerated state by state, so only when a
/// policy file, a simulation or a trace needs it). `parse_s` is the time it took to read
/// the scenario, counted into the report's times.
///
/// # Errors
/// The DFA's or the engine's errors, limits among them.
pub fn synthesize(
    sc: Scenario,
    o: &Options,
    want_table: bool,
    parse_s: f64,
    progress: &dyn Progress,
) -> Result<Solved, Error> {
    let mut clock = Stopwatch::start();
    let t0 = Instant::now();
    let (o, encoding_choice) = o.for_scenario(&sc);
    let o = &o;
    let cfg = &o.solve;
    let limits = &o.limits;
    let horizon = cfg.horizon;
    let parse = parse_s;
    let (dfa, parts) = task_dfa(&sc, o, want_table)?;
    let dfa_time = clock.lap();
    match o.engine {
        Engine::Symbolic => {
            let enumerated;
            let parts = match &parts {
                Some(p) => p,
                None => {
                    let d = dfa.as_ref().expect("an enumerated DFA without parts");
                    enumerated = Conjuncts::single(d.clone());
                    &enumerated
                }
            };
            let mut scfg = o.symbolic.clone();
            if parts.len() > 1 && scfg.ordering.groups_default {
                // The conjuncts' steps are functions of the state's labels: below the state
                // they stay small (subgoals16 under `object`: 64 s against 7.0 s; subgoals12
                // under `location`: 42.9 s against 0.98 s; docs/RESULTS.md).
                use crate::encoding::Group;
                scfg.ordering.groups = [Group::Action, Group::State, Group::Dfa];
                scfg.ordering.source =
                    format!("{} (symbolic DFA: dfa group last)", scfg.ordering.source);
                if scfg.ordering.state.is_empty() && scfg.ordering.dfa.is_empty() {
                    // Each part right below the state variables it reads (subgoals14 under
                    // `location`: 1,238 transition nodes against 312,279, 2.5 s against
                    // 5.9 s; docs/RESULTS.md).
                    let reads = crate::encoding::part_reads(&sc.domain, scfg.encoding, parts);
                    let names = crate::encoding::state_names(&sc.domain, scfg.encoding);
                    let st = crate::encoding::with_parts(&names, &reads);
                    if st.len() > names.len() {
                        scfg.ordering.state = st;
                        scfg.ordering.source = format!(
                            "{} (symbolic DFA: parts near what they read)",
                            scfg.ordering.source
                        );
                    }
                }
            }
            if let Some(max) = limits.max_nodes {
                scfg.node_capacity = scfg.node_capacity.min(max.saturating_mul(2).max(1 << 16));
            }
            let sol = crate::symbolic::solve_conjuncts(&sc, parts, &scfg, cfg, limits, progress)?;
            clock.lap();
            let mut times = sol.times.clone();
            let has_policy = sol.policy.is_some();
            // A table is wanted only with the enumerated DFA (`task_dfa`).
            let table = match (&dfa, has_policy && want_table) {
                (Some(dfa), true) => {
                    Some(sol.policy_table(&sc.name, &sc.domain, dfa, MAX_POLICY_TABLE)?)
                }
                _ => None,
            };
            // A quotient's action (`pick_from(else,o)`) made concrete in the initial state.
            let initial_action = has_policy
                .then(|| {
                    let e = sol.initial_entry(&sc.domain);
                    let a = crate::policy::concrete_action(
                        &sc.domain,
                        sol.classes(),
                        &e,
                        &sc.domain.initial,
                    );
                    a.map(|a| sc.domain.show_action(a)).or(e.action)
                })
                .flatten();
            times.policy += clock.lap();
            times.parse = parse;
            times.dfa = dfa_time;
            times.total = parse + t0.elapsed().as_secs_f64();
            let (tn, rn, peak) = sol.dd_sizes();
            let report = SynthReport {
                scenario: sc.name.clone(),
                engine: "symbolic".into(),
                encoding: scfg.encoding.name().into(),
                encoding_choice: encoding_choice.clone(),
                ordering: Some(scfg.ordering.describe()),
                pmax: sol.pmax(),
                pmax_bounds: sol.bounds().map(|(a, b)| [a, b]),
                method: sol.method.clone(),
                solver: Some(sol.solver.name().into()),
                blocks: sol.blocks,
                horizon,
                dfa_states: u64::try_from(parts.product_size()).unwrap_or(u64::MAX),
                dfa_parts: (parts.len() > 1)
                    .then(|| parts.parts.iter().map(|p| p.num_states() as u64).collect()),
                mdp_states: sol.mdp_states,
                product_states: sol.product_states,
                iterations: sol.iterations,
                residual: sol.residual,
                dd: Some(report::DdSizes {
                    transition: tn as u64,
                    relation: scfg.relation.name().into(),
                    reachable: rn as u64,
                    peak_live: peak as u64,
                    reordering: sol.mdp.reordering().as_ref().map(report::Reordering::of),
                }),
                times_s: times,
                peak_rss_bytes: report::peak_rss_bytes(),
                policy_value: None,
                initial_action,
                realizable: None,
                winning_states: None,
                max_interventions: None,
                saturated_at: horizon_saturation(horizon, sol.iterations),
                solved_with: None,
                classes: (scfg.encoding == EncodingKind::Class).then(|| sc.classes().1),
            };
            Ok(Solved {
                scenario: sc,
                dfa,
                report,
                table_all: None,
                table,
                symbolic: Some(sol),
            })
        }
        Engine::Explicit => {
            let dfa = dfa.expect("the explicit engine enumerates the DFA");
            let sol = explicit::solve(&sc.domain, &sc.task.resolved, &dfa, cfg, limits, progress)?;
            clock.lap();
            let mut times = sol.times.clone();
            let (table, table_all, policy_value, initial_action) = match &sol.policy {
                Some(p) => {
                    let (lo, _) = explicit::policy::evaluate_sound(
                        &sol.product.matrix,
                        &sol.product.target,
                        p,
                        0,
                        cfg,
                        limits,
                    )?;
                    let tables =
                        |all| want_table.then(|| sol.policy_table(&sc.name, &sc.domain, &dfa, all));
                    (
                        tables(false),
                        tables(true),
                        Some(lo),
                        sol.initial_entry(&sc.domain).action,
                    )
                }
                None => (None, None, None, None),
            };
            times.policy += clock.lap();
            times.parse = parse;
            times.dfa = dfa_time;
            times.total = parse + t0.elapsed().as_secs_f64();
            let report = SynthReport {
                scenario: sc.name.clone(),
                engine: "explicit".into(),
                encoding: "explicit".into(),
                encoding_choice: None,
                ordering: None,
                pmax: sol.pmax(),
                pmax_bounds: sol.bounds().map(|(a, b)| [a, b]),
                method: sol.method.clone(),
                solver: None,
                blocks: sol.blocks,
                horizon,
                dfa_states: dfa.num_states() as u64,
                dfa_parts: None,
                mdp_states: sol.mdp.num_states() as u128,
                product_states: sol.product.num_states() as u128,
                iterations: sol.iterations,
                residual: sol.residual,
                dd: None,
                times_s: times,
                peak_rss_bytes: report::peak_rss_bytes(),
                policy_value,
                initial_action,
                realizable: None,
                winning_states: None,
                max_interventions: None,
                saturated_at: horizon_saturation(horizon, sol.iterations),
                solved_with: None,
                classes: None,
            };
            Ok(Solved {
                scenario: sc,
                dfa: Some(dfa),
                report,
                table_all,
                table,
                symbolic: None,
            })
        }
    }
}

/// The task's DFA for [`synthesize`]: enumerated (the explicit engine always; the
/// symbolic one under `--dfa-form enumerated`, or `auto` when the DFA is small or a policy
/// table is wanted), else left as the conjuncts' DFAs (`None` and the parts).
///
/// # Errors
/// The DFA's errors; [`Error::Usage`] for `--dfa-form symbolic` with the explicit engine
/// or with a policy table (whose DFA states are the enumerated DFA's).
/// Where the bounded horizon's values saturated: the solvers stop at a step that changes
/// nothing, so fewer steps than the horizon means the values after one step fewer are those
/// of every longer horizon ([`crate::numeric::plain::bounded`]).
fn horizon_saturation(horizon: Option<u64>, steps: u64) -> Option<u64> {
    horizon
        .filter(|&k| steps < k)
        .map(|_| steps.saturating_sub(1))
}

fn task_dfa(
    sc: &Scenario,
    o: &Options,
    want_table: bool,
) -> Result<(Option<Dfa>, Option<Conjuncts>), Error> {
    let limits = DfaLimits::of(&o.limits);
    let form = o.symbolic.dfa;
    if form == DfaForm::Symbolic && o.engine == Engine::Explicit {
        return Err(Error::Usage(
            "--dfa-form symbolic: the explicit engine enumerates the DFA (it is the cross-check); use the symbolic engine".into(),
        ));
    }
    if form == DfaForm::Symbolic && want_table {
        return Err(Error::Usage(
            "--dfa-form symbolic: policy files, serve, simulate and policy queries number the enumerated DFA's states; use --dfa-form enumerated (or auto) for them".into(),
        ));
    }
    if o.engine == Engine::Explicit || (form == DfaForm::Auto && want_table) {
        return Ok((Some(Dfa::from_formula(&sc.task.formula, &limits)?), None));
    }
    match symbolic_parts(sc, form, &limits)? {
        Some(parts) => Ok((None, Some(parts))),
        // Translated once more whole, so that its states are numbered as always.
        None => Ok((Some(Dfa::from_formula(&sc.task.formula, &limits)?), None)),
    }
}

/// The task's conjuncts when the symbolic engine keeps its DFA symbolic under `form` (and
/// no policy table is wanted), or `None` when it enumerates the DFA.
///
/// # Errors
/// The translation's errors, limits among them.
pub fn symbolic_parts(
    sc: &Scenario,
    form: DfaForm,
    limits: &DfaLimits,
) -> Result<Option<Conjuncts>, Error> {
    if form == DfaForm::Enumerated {
        return Ok(None);
    }
    let parts = Conjuncts::from_formula(&sc.task.formula, limits)?;
    if form == DfaForm::Auto && (parts.len() == 1 || parts.product_size() <= AUTO_DFA_STATES) {
        return Ok(None);
    }
    Ok(Some(parts))
}

/// Reactive synthesis: the report and, when asked, the winning strategy as a table.
///
/// # Errors
/// The DFA's or the game solver's errors, limits among them.
pub fn reactive(
    sc: &Scenario,
    o: &Options,
    gcfg: GameConfig,
    want_table: bool,
    parse_s: f64,
    progress: &dyn Progress,
) -> Result<(SynthReport, Option<PolicyTable>), Error> {
    let t0 = Instant::now();
    let mut clock = Stopwatch::start();
    let (o, encoding_choice) = o.for_scenario(sc);
    let o = &o;
    let limits = &o.limits;
    let parse = parse_s;
    let dfa = Dfa::from_formula(&sc.task.formula, &DfaLimits::of(limits))?;
    let dfa_time = clock.lap();
    let d = &sc.domain;
    let k = gcfg.max_interventions;
    let run_at = |kk: u32| -> Result<ReactiveRun, Error> {
        let mut clock = Stopwatch::start();
        let gcfg = gcfg.with_interventions(kk);
        Ok(match o.engine {
            Engine::Explicit => {
                let g =
                    explicit::game::solve_game(d, &sc.task.resolved, &dfa, gcfg, limits, progress)?;
                let mdp_states = g
                    .nodes
                    .iter()
                    .map(|n| &n.state)
                    .collect::<std::collections::HashSet<_>>()
                    .len() as u128;
                let first = g.strategy[0].map(|a| d.show_action(a));
                let table = if want_table {
                    Some(explicit_strategy_table(sc, &dfa, &g))
                } else {
                    None
                };
                let shape = LevelShape::of(&g.levels(kk));
                ReactiveRun {
                    times: crate::metrics::PhaseTimes {
                        solve: clock.lap(),
                        ..Default::default()
                    },
                    realizable: g.realizable(),
                    winning: g.winning_states() as u128,
                    states: g.nodes.len() as u128,
                    mdp_states,
                    iterations: g.iterations,
                    first,
                    table,
                    dd: None,
                    enc: "explicit".to_string(),
                    ordering: None,
                    shape,
                }
            }
            Engine::Symbolic => {
                let scfg = &o.symbolic;
                let g = crate::symbolic::game::solve_game(sc, &dfa, scfg, gcfg, limits, progress)?;
                let q0 = dfa.step(dfa.initial, d.label_bits(&d.initial, &sc.task.resolved));
                let first = g
                    .lookup(d, &d.initial, q0, gcfg.max_interventions)
                    .and_then(|e| e.action);
                let table = if want_table {
                    Some(g.strategy_table(&sc.name, d, &dfa, 5_000_000)?)
                } else {
                    None
                };
                let lay = &g.mdp.layout;
                let mdp_states = g
                    .reach
                    .exists(
                        &g.mdp
                            .dd
                            .bm
                            .cube(&lay.vars(
                                &[lay.dfa, lay.counter.expect("counter")],
                                crate::encoding::Copy::Cur,
                            ))
                            .map_err(|e| crate::symbolic::SymbolicError::from_dd("game", e))?,
                    )
                    .and_then(|r| r.count(&lay.vars(&lay.state, crate::encoding::Copy::Cur)))
                    .map_err(|e| crate::symbolic::SymbolicError::from_dd("game", e))?;
                let moves = g
                    .mdp
                    .game()
                    .map_err(|e| crate::symbolic::SymbolicError::from_dd("game", e))?;
                let dd = report::DdSizes {
                    transition: moves.succ.node_count() as u64 + moves.human.node_count() as u64,
                    relation: "by-kind".into(),
                    reachable: g.reach.node_count() as u64,
                    peak_live: g.peak_nodes as u64,
                    reordering: g.mdp.reordering().as_ref().map(report::Reordering::of),
                };
                let shape = LevelShape::of(&g.levels(kk)?);
                ReactiveRun {
                    times: g.times.clone(),
                    realizable: g.realizable,
                    winning: g.winning_states,
                    states: g.game_states,
                    mdp_states,
                    iterations: g.iterations,
                    first,
                    table,
                    dd: Some(dd),
                    enc: scfg.encoding.name().to_string(),
                    ordering: Some(scfg.ordering.describe()),
                    shape,
                }
            }
        })
    };
    let (run, with) = probing(k, limits, run_at, |r: &ReactiveRun| {
        (
            r.shape.saturated_at.is_some() && r.shape.at_rest,
            r.states,
            r.shape.bottom,
        )
    })?;
    let ReactiveRun {
        mut times,
        realizable,
        mut winning,
        mut states,
        mdp_states,
        iterations,
        first,
        mut table,
        dd,
        enc,
        ordering,
        shape,
    } = run;
    let extra = k - with;
    if extra > 0 {
        // See `probing`: the game with K has `extra` more bottom layers.
        states += u128::from(extra) * shape.bottom;
        winning += u128::from(extra) * shape.bottom_winning;
        if let Some(t) = &mut table {
            shift_saturated(t, shape.saturated_at, shape.rest_top, extra);
        }
    }
    let saturated_at = answer_from(shape.at_rest, shape.saturated_at, shape.rest_top, with);
    let solved_with = (with < k).then_some(with);
    times.parse = parse;
    times.dfa = dfa_time;
    times.total = parse + t0.elapsed().as_secs_f64();
    let classes = (enc == "class").then(|| sc.classes().1);
    let report = SynthReport {
        scenario: sc.name.clone(),
        engine: o.engine.name().into(),
        encoding: enc,
        encoding_choice,
        ordering,
        pmax: if realizable { 1.0 } else { 0.0 },
        pmax_bounds: Some(if realizable { [1.0, 1.0] } else { [0.0, 0.0] }),
        method: "attractor of the reactive game (exact)".into(),
        solver: None,
        blocks: 1,
        horizon: None,
        dfa_states: dfa.num_states() as u64,
        dfa_parts: None,
        mdp_states,
        product_states: states,
        iterations,
        residual: 0.0,
        dd,
        times_s: times,
        peak_rss_bytes: report::peak_rss_bytes(),
        policy_value: None,
        initial_action: first,
        realizable: Some(realizable),
        winning_states: Some(winning),
        max_interventions: Some(gcfg.max_interventions),
        saturated_at,
        solved_with,
        classes,
    };
    Ok((report, table))
}

/// What a reactive game's levels say about saturation (see [`probing`]).
struct LevelShape {
    /// Whether levels 0 and 1 have the same nodes (see [`LayerShape`]).
    at_rest: bool,
    /// The highest level `m` such that levels 0 to `m` have the same nodes.
    rest_top: usize,
    /// The first level `s >= 1` of that region whose winning region is level `s - 1`'s.
    /// The winning region of a level of the region is a fixed function of the level
    /// below's (its nodes' moves are the same), so every level from `s - 1` to `m` has it;
    /// the strategy of level `s` wins at each of them (between two interventions it is the
    /// attractor strategy of level `s`, and each intervention leads into the same winning
    /// region; the adversary has finitely many).
    saturated_at: Option<usize>,
    /// Nodes of level 0.
    bottom: u128,
    /// Winning nodes of the bottom region's levels from `s - 1` up.
    bottom_winning: u128,
}

impl LevelShape {
    fn of<T: PartialEq>(levels: &[Level<T>]) -> Self {
        let rest_top = rest_top(levels.len(), |k| levels[k].nodes == levels[k - 1].nodes);
        let saturated_at = (1..=rest_top).find(|&k| levels[k].winning == levels[k - 1].winning);
        LevelShape {
            at_rest: rest_top >= 1,
            rest_top,
            saturated_at,
            bottom: levels.first().map_or(0, |l| l.size),
            bottom_winning: saturated_at.map_or(0, |s| levels[s].winning_size),
        }
    }
}

/// A reactive game's run, for either engine.
struct ReactiveRun {
    times: crate::metrics::PhaseTimes,
    realizable: bool,
    winning: u128,
    states: u128,
    mdp_states: u128,
    iterations: u64,
    first: Option<String>,
    table: Option<PolicyTable>,
    dd: Option<report::DdSizes>,
    enc: String,
    ordering: Option<String>,
    shape: LevelShape,
}

/// The explicit game's winning strategy as a table (the nodes reachable under it).
fn explicit_strategy_table(
    sc: &Scenario,
    dfa: &Dfa,
    g: &explicit::game::GameSolution,
) -> PolicyTable {
    let d = &sc.domain;
    let mut entries = Vec::new();
    if g.realizable() {
        let order = breadth_first(g.nodes.len(), 0, &mut |v, out| {
            if let Some(a) = g.strategy[v] {
                if let Some((_, res)) = g.moves[v].iter().find(|(b, _)| *b == a) {
                    out.extend(res.iter().map(|&t| t as usize));
                }
            }
        });
        for v in order {
            let n = &g.nodes[v];
            entries.push(crate::policy::PolicyEntry {
                state: d.state_assignment(&n.state),
                dfa: n.q as usize,
                action: g.strategy[v].map(|a| d.show_action(a)),
                value: if g.winning[v] { 1.0 } else { 0.0 },
                target: g.target[v],
                interventions: Some(n.left),
                adversary: None,
            });
        }
    }
    PolicyTable::new(
        &sc.name,
        "explicit-game",
        if g.realizable() { 1.0 } else { 0.0 },
        dfa.atom_names(),
        entries,
    )
}

/// Where a policy's answers come from: a table, or the symbolic solution (any reachable
/// state).
pub enum PolicySource {
    /// A policy table (a file, or the explicit engine's every reachable state).
    Table(PolicyTable),
    /// The symbolic engine's solution.
    Symbolic(Box<SymbolicSolution>),
}

impl PolicySource {
    /// The source a solved scenario answers from: the explicit engine's table of every
    /// reachable state, else the symbolic solution.
    ///
    /// # Errors
    /// [`Error::Usage`] for a bounded objective (no stationary policy).
    pub fn of(s: Solved) -> Result<(Scenario, Dfa, PolicySource, f64), Error> {
        let p = s.report.pmax;
        let source = match (s.table_all, s.symbolic) {
            (Some(t), _) => PolicySource::Table(t),
            (None, Some(sym)) => PolicySource::Symbolic(Box::new(sym)),
            (None, None) => {
                return Err(Error::Usage(
                    "no stationary policy for a bounded objective".into(),
                ))
            }
        };
        let dfa = s.dfa.ok_or_else(|| {
            Error::Usage("policy queries need the enumerated DFA (--dfa-form enumerated)".into())
        })?;
        Ok((s.scenario, dfa, source, p))
    }

    /// The entry of product state (`s`, `q`), `None` when it is not reachable; a game's
    /// table reads the entry with `left` interventions left ([`PolicyTable::lookup_at`]).
    pub fn lookup(
        &self,
        d: &Domain,
        s: &State,
        q: usize,
        left: Option<u32>,
    ) -> Option<PolicyEntry> {
        match self {
            PolicySource::Table(t) => t.lookup_at(d, s, q, left).cloned(),
            PolicySource::Symbolic(sym) => sym.lookup(d, s, q),
        }
    }

    /// A game's table: the interventions a run starts with; `None` for a policy of the MDP.
    pub fn interventions(&self) -> Option<u32> {
        match self {
            PolicySource::Table(t) => t.interventions(),
            PolicySource::Symbolic(_) => None,
        }
    }

    /// The concrete robot action of an entry in `s` (quotient actions made concrete).
    pub fn action(&self, d: &Domain, e: &PolicyEntry, s: &State) -> Option<String> {
        let classes = match self {
            PolicySource::Table(t) => t.quotient_classes(d),
            PolicySource::Symbolic(sym) => sym.classes().cloned(),
        };
        concrete_action(d, classes.as_ref(), e, s).map(|x| d.show_action(x))
    }
}

/// Why an observed state has no answer.
pub fn unreachable_message(d: &Domain, s: &State, q: usize, from_file: bool) -> String {
    format!(
        "state {} with DFA state {q} is not reachable from the scenario's initial state{}",
        d.show_state(s),
        if from_file {
            " under this policy (the policy file holds only those)"
        } else {
            ""
        }
    )
}

/// Solves the stochastic game of `--human stochastic-adversarial` (see
/// [`explicit::sgame`] and [`crate::symbolic::sgame`]) and reports `Pmaxmin_K` as sound
/// bounds; `policy_value` is the lower bound of the chain with both strategies fixed. With
/// `want_table`, the robot's strategy on every node reachable under it against any
/// adversary, each entry with the adversary's answer.
///
/// # Errors
/// [`Error`] for limits and for `--horizon` (the game has no bounded objective yet).
pub fn stochastic(
    sc: &Scenario,
    o: &Options,
    gcfg: GameConfig,
    want_table: bool,
    parse_s: f64,
    progress: &dyn Progress,
) -> Result<(SynthReport, Option<PolicyTable>), Error> {
    if o.solve.horizon.is_some() {
        return Err(Error::Usage(
            "--horizon with --human stochastic-adversarial: the stochastic game is solved for the unbounded objective only; drop --horizon".into(),
        ));
    }
    let t0 = Instant::now();
    let mut clock = Stopwatch::start();
    let (o, encoding_choice) = o.for_scenario(sc);
    let o = &o;
    let limits = &o.limits;
    let dfa = Dfa::from_formula(&sc.task.formula, &DfaLimits::of(limits))?;
    let dfa_time = clock.lap();
    let d = &sc.domain;
    let atoms = &sc.task.resolved;
    let k = gcfg.max_interventions;
    let run_at = |kk: u32| -> Result<StochasticRun, Error> {
        let mut clock = Stopwatch::start();
        let gcfg = gcfg.with_interventions(kk);
        Ok(match o.engine {
            Engine::Explicit => {
                let g = explicit::sgame::solve_stochastic_game(
                    d, atoms, &dfa, gcfg, &o.solve, limits, progress,
                )?;
                let solve = clock.lap();
                let (elo, _) = explicit::sgame::evaluate_strategies(&g, &o.solve, limits)?;
                let ar = &g.arena;
                let table = want_table.then(|| {
                    layered_table(
                        sc,
                        &dfa,
                        "explicit-stochastic-game",
                        (&g.layers, &g.layered),
                        (g.layers.len() - 1, 0),
                        &|k, v| {
                            let a = g.members[k][v] as usize;
                            (ar.state(a).clone(), ar.q(a) as usize)
                        },
                        &|k, v, c| d.show_action(ar.actions[g.arena_choice(k, v, c)]),
                        &|k, v, c| g.answer[g.arena_choice(k, v, c)].show(d),
                    )
                });
                StochasticRun {
                    bounds: g.bounds(),
                    chain: elo,
                    first: g.action(0).map(|a| d.show_action(a)),
                    table,
                    mdp_states: ar
                        .states
                        .iter()
                        .map(|(s, _)| s)
                        .collect::<std::collections::HashSet<_>>()
                        .len() as u128,
                    nodes: ar.nodes.len() as u128,
                    layered: g.layered.clone(),
                    times: crate::metrics::PhaseTimes {
                        solve,
                        policy: clock.lap(),
                        ..Default::default()
                    },
                    solver: None,
                    dd: None,
                    encoding: "explicit".into(),
                    ordering: None,
                    shape: LayerShape::of(&g.layers),
                }
            }
            Engine::Symbolic => {
                let scfg = &o.symbolic;
                let g = crate::symbolic::sgame::solve_stochastic_game(
                    sc, &dfa, scfg, gcfg, &o.solve, limits, progress,
                )?;
                let mut times = g.times.clone();
                clock.lap();
                let (elo, _) = crate::numeric::layered::evaluate(
                    &g.layers,
                    &g.layered,
                    g.start(),
                    &o.solve,
                    limits,
                )
                .map_err(crate::symbolic::SymbolicError::from)?;
                let (top, v0) = g.start();
                let first =
                    g.layered.layers[top].choice[v0].map(|c| g.action_name(d, top, c as usize));
                let table = want_table.then(|| {
                    let mut t = layered_table(
                        sc,
                        &dfa,
                        "symbolic-stochastic-game",
                        (&g.layers, &g.layered),
                        g.start(),
                        &|k, v| g.node(d, k, v),
                        &|k, _, c| g.action_name(d, k, c),
                        &|k, v, c| g.answer_name(d, &dfa, atoms, k, v, c),
                    );
                    g.mdp.mark_quotient(d, &mut t);
                    t
                });
                times.policy = clock.lap();
                StochasticRun {
                    bounds: g.bounds(),
                    chain: elo,
                    first,
                    table,
                    mdp_states: g.mdp_states,
                    nodes: g.nodes,
                    layered: g.layered.clone(),
                    solver: Some(g.solver.name().into()),
                    dd: Some(report::DdSizes {
                        transition: g.product.relation_nodes() as u64,
                        relation: scfg.relation.name().into(),
                        reachable: g.arena.node_count() as u64,
                        peak_live: g.peak_nodes as u64,
                        reordering: g.mdp.reordering().as_ref().map(report::Reordering::of),
                    }),
                    times,
                    encoding: scfg.encoding.name().to_string(),
                    ordering: Some(scfg.ordering.describe()),
                    shape: LayerShape::of(&g.layers),
                }
            }
        })
    };
    let (mut run, with) = probing(k, limits, run_at, |r: &StochasticRun| {
        (
            r.layered.saturated_at.is_some() && r.shape.at_rest,
            r.nodes,
            r.shape.bottom,
        )
    })?;
    let extra = u128::from(k - with);
    if extra > 0 {
        // The game with K: the probe's top layers, shifted up, over as many more copies of
        // its bottom layer's nodes as K has more layers (see `probing`).
        run.nodes += extra * run.shape.bottom;
        if let Some(t) = &mut run.table {
            shift_saturated(t, run.layered.saturated_at, run.shape.rest_top, k - with);
        }
    }
    let saturated_at = answer_from(
        run.shape.at_rest,
        run.layered.saturated_at,
        run.shape.rest_top,
        with,
    );
    let solved_with = (with < k).then_some(with);
    let (lo, hi) = run.bounds;
    let mut times = run.times;
    times.parse = parse_s;
    times.dfa = dfa_time;
    times.total = parse_s + t0.elapsed().as_secs_f64();
    let classes = (run.encoding == "class").then(|| sc.classes().1);
    let report = SynthReport {
        scenario: sc.name.clone(),
        engine: o.engine.name().into(),
        encoding: run.encoding,
        encoding_choice,
        ordering: run.ordering,
        pmax: (lo + hi) / 2.0,
        pmax_bounds: Some([lo, hi]),
        method: format!(
            "stochastic game against at most {} adversarial intervention(s){}: layered bounded value iteration (k = 0 by the MDP's sound solver, k >= 1 max-min with end components deflated){}",
            gcfg.max_interventions,
            if gcfg.adversarial_failures { " and failures" } else { "" },
            match run.solver.as_deref() {
                Some("hybrid") => "; arena and attractors on BDDs, layers numbered by ODDs and streamed from HDDs",
                Some(_) => "; arena and attractors on BDDs, layers numbered by ODDs",
                None => "",
            }
        ),
        solver: run.solver,
        blocks: run.layered.layers.len() + extra as usize,
        horizon: None,
        dfa_states: dfa.num_states() as u64,
        dfa_parts: None,
        mdp_states: run.mdp_states,
        product_states: run.nodes,
        iterations: run.layered.iterations,
        residual: run.layered.residual,
        dd: run.dd,
        times_s: times,
        peak_rss_bytes: report::peak_rss_bytes(),
        policy_value: Some(run.chain),
        initial_action: run.first,
        realizable: None,
        winning_states: None,
        max_interventions: Some(gcfg.max_interventions),
        saturated_at,
        solved_with,
        classes,
    };
    Ok((report, run.table))
}

/// What either engine's stochastic game gives the report.
struct StochasticRun {
    bounds: (f64, f64),
    /// The lower bound of the chain with both strategies fixed.
    chain: f64,
    first: Option<String>,
    table: Option<PolicyTable>,
    mdp_states: u128,
    nodes: u128,
    layered: crate::numeric::layered::Layered,
    times: crate::metrics::PhaseTimes,
    solver: Option<String>,
    dd: Option<report::DdSizes>,
    encoding: String,
    ordering: Option<String>,
    shape: LayerShape,
}

/// Which of a layered game's layers share their nodes (see
/// [`crate::numeric::layered::Layered::saturated_at`]).
struct LayerShape {
    /// Whether layers 0 and 1 have the same nodes. A layer's nodes are what the layer above
    /// reaches by Eq. 1 after one adversarial move, a fixed function of the layer above's
    /// nodes; layer 1's nodes reaching themselves means every lower layer of a game with
    /// more interventions has them too.
    at_rest: bool,
    /// The highest layer `m` such that layers 0 to `m` have the same nodes.
    rest_top: usize,
    /// Nodes of layer 0.
    bottom: u128,
}

impl LayerShape {
    fn of(layers: &[crate::numeric::layered::Layer]) -> Self {
        let rest_top = rest_top(layers.len(), |k| layers[k].same_as_below);
        LayerShape {
            at_rest: rest_top >= 1,
            rest_top,
            bottom: layers.first().map_or(0, |l| l.len() as u128),
        }
    }
}

/// The highest layer `m` of `n` such that layers 0 to `m` have the same nodes, given
/// whether each layer `k >= 1` has the nodes of the layer below.
fn rest_top(n: usize, same_as_below: impl Fn(usize) -> bool) -> usize {
    (1..n).take_while(|&k| same_as_below(k)).count()
}

/// The first K' at which a game with more interventions is solved (see [`probing`]).
const FIRST_PROBE: u32 = 8;

/// Bytes per game node assumed at least when the memory estimate is made.
const MIN_NODE_BYTES: f64 = 64.0;

/// Solves a game with `k` interventions, or with fewer when its values saturate: the
/// games K' = 8, 16, 32, ... (then `k`) are solved in turn until one's answer carries over
/// to `k`. `look` says of a solved game whether it does, its nodes and the nodes of its
/// bottom layer.
///
/// Why a smaller game's answer holds for `k`: write `T_j` for the product states of the
/// layer `j` below the top (a fixed function of `T_{j-1}`, the same in every game). When
/// layers 0 and 1 of the game with K' share their nodes, `T_j` has come to rest by
/// `j = K' - 1`, so the game with `k` has the same top layers (those with `T_j` not yet
/// at rest) over the same bottom region, only with more layers in it. Bottom layers whose
/// bounds (or winning region) equal the layer below's hold for every higher layer of the
/// region, whichever K ([`crate::numeric::layered::Layered::saturated_at`] for the
/// stochastic game; for the reactive game the winning region is a function of the region
/// below and shrinks with `k`), so the top layers see the same layer below in both games
/// and answer alike. Counts of the game with `k` follow: the probe's, plus the bottom
/// layer's nodes once per extra layer.
///
/// Where no probe saturates, the memory of the next one (and of `k`) is estimated from the
/// last: its nodes plus the bottom layer's per extra layer, at the bytes per node the
/// probe's resident memory grew by. A game with `k` past `--max-memory` (default: the
/// physical memory) ends with the memory limit error before it is built.
///
/// # Errors
/// The solver's errors, and [`ExplicitError::Limit`] (`--max-memory`).
fn probing<R>(
    k: u32,
    limits: &Limits,
    mut solve: impl FnMut(u32) -> Result<R, Error>,
    look: impl Fn(&R) -> (bool, u128, u128),
) -> Result<(R, u32), Error> {
    let budget = limits.max_memory.or_else(report::physical_memory_bytes);
    let mut kk = k.min(FIRST_PROBE);
    loop {
        let before = report::rss_bytes();
        let r = solve(kk)?;
        let (carries, nodes, bottom) = look(&r);
        if kk == k || carries {
            return Ok((r, kk));
        }
        let grown = report::peak_rss_bytes().saturating_sub(before) as f64;
        let per_node = (grown / nodes.max(1) as f64).max(MIN_NODE_BYTES);
        let estimate =
            before as f64 + per_node * (nodes as f64 + f64::from(k - kk) * bottom as f64);
        if let Some(b) = budget {
            if estimate > b as f64 {
                return Err(ExplicitError::Limit {
                    limit: "--max-memory",
                    phase: "game",
                    detail: format!(
                        "K = {k}: the values had not saturated by K = {kk}, and the game with K = {k} would need about {:.3e} bytes ({bottom} nodes per further layer at about {per_node:.0} bytes each, measured on K = {kk}) against {b}",
                        estimate
                    ),
                }
                .into());
            }
        }
        kk = kk.saturating_mul(2).min(k);
    }
}

/// The K from which on a game's answer no longer changes, as far as a game built with
/// `with` interventions shows: the bottom region's saturated layer `s` plus the layers
/// above the region (`with - rest_top`, those whose nodes are not yet at rest). A game
/// with K has `K - (with - rest_top) + 1` layers in the region, so from that K on its
/// region reaches the saturated layer and its top layers see what this game's do (see
/// [`probing`]). `None` unless the nodes came to rest and a layer saturated.
fn answer_from(at_rest: bool, s: Option<usize>, rest_top: usize, with: u32) -> Option<u64> {
    s.filter(|_| at_rest)
        .map(|s| (s + with as usize - rest_top) as u64)
}

/// A probe's strategy table as the table of the game with `extra` more interventions:
/// the layers above the bottom region (`rest_top`) move up by `extra`, and the copies of
/// the saturated layer above it are dropped (its entries stand for every count of
/// interventions from `saturated_at` up to the region's top, [`PolicyTable::saturated_at`]).
fn shift_saturated(t: &mut PolicyTable, saturated_at: Option<usize>, rest_top: usize, extra: u32) {
    let Some(sat) = saturated_at else { return };
    let initial = t.entries.first().map(|e| (e.state.clone(), e.dfa));
    t.entries.retain(|e| {
        e.interventions
            .is_none_or(|k| (k as usize) <= sat || (k as usize) > rest_top)
    });
    for e in &mut t.entries {
        if let Some(k) = &mut e.interventions {
            if *k as usize > rest_top {
                *k += extra;
            }
        }
    }
    // The initial node's entry first, as tables have it (when the initial node was a copy,
    // its product state's entry at the saturated layer stands for it).
    if let Some(i) = initial.and_then(|(s, q)| {
        (0..t.entries.len())
            .filter(|&i| t.entries[i].state == s && t.entries[i].dfa == q)
            .max_by_key(|&i| t.entries[i].interventions)
    }) {
        let e = t.entries.remove(i);
        t.entries.insert(0, e);
    }
    t.saturated_at = Some((sat as u32, rest_top as u32 + extra));
    t.reindex();
}

/// The stochastic game's strategies as a table, for either engine: the robot's choice at
/// every node reachable under it from `start` (against any answer of the adversary and any
/// outcome of Eq. 1, [`crate::numeric::layered::visited`]), the adversary's answer beside
/// it where it has interventions left. `node`, `action` and `answer` name a node `(k, v)`,
/// its choice `c` and the adversary's answer to it in the engine's terms.
#[allow(clippy::too_many_arguments)]
fn layered_table(
    sc: &Scenario,
    dfa: &Dfa,
    engine: &str,
    (layers, sol): (
        &[crate::numeric::layered::Layer],
        &crate::numeric::layered::Layered,
    ),
    start: (usize, usize),
    node: &dyn Fn(usize, usize) -> (State, usize),
    action: &dyn Fn(usize, usize, usize) -> String,
    answer: &dyn Fn(usize, usize, usize) -> String,
) -> PolicyTable {
    let d = &sc.domain;
    let entries = crate::numeric::layered::visited(layers, sol, start)
        .into_iter()
        .map(|(k, v)| {
            let (s, q) = node(k, v);
            let c = sol.layers[k].choice[v].map(|c| c as usize);
            PolicyEntry {
                state: d.state_assignment(&s),
                dfa: q,
                action: c.map(|c| action(k, v, c)),
                value: sol.layers[k].lower[v],
                target: layers[k].target[v],
                interventions: Some(k as u32),
                adversary: c.filter(|_| k > 0).map(|c| answer(k, v, c)),
            }
        })
        .collect();
    PolicyTable::new(
        &sc.name,
        engine,
        sol.layers[start.0].lower[start.1],
        dfa.atom_names(),
        entries,
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A probe: whether it carries, its nodes and its bottom layer's.
    type Fake = (bool, u128, u128);

    #[test]
    fn probing_doubles_until_an_answer_carries() {
        let mut seen = Vec::new();
        let (r, with) = probing(
            1000,
            &Limits::default(),
            |kk| {
                seen.push(kk);
                Ok::<Fake, Error>((kk >= 32, 10 * (u128::from(kk) + 1), 10))
            },
            |r| *r,
        )
        .unwrap();
        assert_eq!(seen, [8, 16, 32]);
        assert_eq!((with, r.0), (32, true));
        // Small K are solved directly, once.
        let mut seen = Vec::new();
        let (_, with) = probing(
            5,
            &Limits::default(),
            |kk| {
                seen.push(kk);
                Ok::<Fake, Error>((false, 1, 1))
            },
            |r| *r,
        )
        .unwrap();
        assert_eq!((seen, with), (vec![5], 5));
    }

    #[test]
    fn probing_refuses_a_k_past_the_memory_limit_before_building_it() {
        let limits = Limits {
            max_memory: Some(64 << 20),
            ..Limits::default()
        };
        let mut seen = Vec::new();
        let err = probing(
            99_999_999,
            &limits,
            |kk| {
                seen.push(kk);
                Ok::<Fake, Error>((false, 1000 * (u128::from(kk) + 1), 1000))
            },
            |r| *r,
        )
        .unwrap_err();
        // 10^8 layers of 1000 nodes at 64 bytes or more: far past 64 MiB, refused after
        // the first probe.
        assert_eq!(seen, [8]);
        assert_eq!(err.exit_code(), 2, "{err}");
        let m = err.to_string();
        assert!(
            m.contains("--max-memory") && m.contains("K = 99999999") && m.contains("K = 8"),
            "{m}"
        );
        // Where the estimate fits, the probes go on up to K.
        let mut seen = Vec::new();
        probing(
            20,
            &Limits {
                max_memory: Some(u64::MAX),
                ..Limits::default()
            },
            |kk| {
                seen.push(kk);
                Ok::<Fake, Error>((false, 10, 1))
            },
            |r| *r,
        )
        .unwrap();
        assert_eq!(seen, [8, 16, 20]);
    }
}
