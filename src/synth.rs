//! # The pipeline in one call
//!
//! Scenario, task DFA, engine, report and policy: what `synth`, `simulate`, `policy`,
//! `serve` and `compare` do once their arguments are read, and what the Python package
//! calls. The engines live in [`crate::explicit`] and [`crate::symbolic`]; this module only
//! chooses one, times the phases and fills in the report (SPEC 8). No I/O.

use std::time::Instant;

use crate::config::{DfaForm, AUTO_DFA_STATES};
use crate::config::{Engine, Limits, SolveConfig};
use crate::dfa::{Conjuncts, Dfa, DfaLimits};
use crate::domain::{Domain, State};
use crate::encoding::EncodingKind;
use crate::explicit::game::GameConfig;
use crate::metrics::Stopwatch;
use crate::numeric::graph::breadth_first;
use crate::policy::{concrete_action, PolicyEntry, PolicyTable};
use crate::progress::Progress;
use crate::report::{self, SynthReport};
use crate::scenario::Scenario;
use crate::symbolic::{SymbolicConfig, SymbolicSolution};
use crate::{explicit, Error};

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
                }),
                times_s: times,
                peak_rss_bytes: report::peak_rss_bytes(),
                policy_value: None,
                initial_action,
                realizable: None,
                winning_states: None,
                max_interventions: None,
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
fn task_dfa(
    sc: &Scenario,
    o: &Options,
    want_table: bool,
) -> Result<(Option<Dfa>, Option<Conjuncts>), Error> {
    let limits = o.limits.dfa();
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
    let dfa = Dfa::from_formula(&sc.task.formula, &limits.dfa())?;
    let dfa_time = clock.lap();
    let d = &sc.domain;
    let (
        mut times,
        realizable,
        winning,
        states,
        mdp_states,
        iterations,
        first,
        table,
        dd,
        enc,
        ordering,
    ) = match o.engine {
        Engine::Explicit => {
            let g = explicit::game::solve_game(d, &sc.task.resolved, &dfa, gcfg, limits, progress)?;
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
            let times = crate::metrics::PhaseTimes {
                solve: clock.lap(),
                ..Default::default()
            };
            (
                times,
                g.realizable(),
                g.winning_states() as u128,
                g.nodes.len() as u128,
                mdp_states,
                g.iterations,
                first,
                table,
                None,
                "explicit".to_string(),
                None,
            )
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
            };
            (
                g.times.clone(),
                g.realizable,
                g.winning_states,
                g.game_states,
                mdp_states,
                g.iterations,
                first,
                table,
                Some(dd),
                scfg.encoding.name().to_string(),
                Some(scfg.ordering.describe()),
            )
        }
    };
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
        classes,
    };
    Ok((report, table))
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

    /// The entry of product state (`s`, `q`), `None` when it is not reachable.
    pub fn lookup(&self, d: &Domain, s: &State, q: usize) -> Option<PolicyEntry> {
        match self {
            PolicySource::Table(t) => t.lookup(d, s, q).cloned(),
            PolicySource::Symbolic(sym) => sym.lookup(d, s, q),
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
    let dfa = Dfa::from_formula(&sc.task.formula, &limits.dfa())?;
    let dfa_time = clock.lap();
    let d = &sc.domain;
    let atoms = &sc.task.resolved;
    let run = match o.engine {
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
            let first = g.layered.layers[top].choice[v0].map(|c| g.action_name(d, top, c as usize));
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
                }),
                times,
                encoding: scfg.encoding.name().to_string(),
                ordering: Some(scfg.ordering.describe()),
            }
        }
    };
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
        blocks: run.layered.layers.len(),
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
