//! The report of `probsynth synth` (SPEC 8).

use serde::Serialize;

use crate::metrics::PhaseTimes;

/// Node counts of the symbolic engine's decision diagrams.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct DdSizes {
    /// Nodes of the product's transition relation as stored: the transition ADD under
    /// `--relation monolithic`; partitioned, the BDD pieces (robot moves, all moves, human
    /// moves, DFA step, choices).
    pub transition: u64,
    /// The relation's form: `partitioned` or `monolithic` (`by-kind` for the game, whose
    /// robot, failure and human moves are separate relations).
    pub relation: String,
    /// Nodes of the BDD of reachable MDP states.
    pub reachable: u64,
    /// Largest number of live nodes seen in the managers.
    pub peak_live: u64,
    /// The reordering of `--reorder once`, when there was one.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub reordering: Option<Reordering>,
}

/// What `--reorder` did.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct Reordering {
    /// The search (`sift`, `group-sift`, `window2`, `window3`, `converge`, `exact`).
    pub method: String,
    /// How many reorderings ran.
    pub reorderings: u32,
    /// Their time in seconds.
    pub time_s: f64,
    /// Live BDD nodes before the first.
    pub nodes_before: u64,
    /// Live BDD nodes after the last.
    pub nodes_after: u64,
    /// Block moves tried.
    pub moves: u64,
    /// Whether `--reorder-budget` ended a reordering before its search did (keeping the
    /// best order it had found).
    pub budget_cut: bool,
    /// The order the run ended with, variable names from the top level down (an ordering
    /// file's `levels`).
    pub order: Vec<String>,
}

impl Reordering {
    /// The report of one reordering.
    pub fn of(r: &crate::symbolic::Reordered) -> Self {
        Reordering {
            method: r.method.name().into(),
            reorderings: r.runs,
            time_s: r.stats.time_s,
            nodes_before: r.stats.nodes_before as u64,
            nodes_after: r.stats.nodes_after as u64,
            moves: r.stats.moves,
            budget_cut: r.stats.cut,
            order: r.order.clone(),
        }
    }
}

/// `synth --json`: one object with the SPEC 8 field names.
#[derive(Clone, Debug, Serialize)]
pub struct SynthReport {
    /// Scenario name.
    pub scenario: String,
    /// `symbolic` or `explicit`.
    pub engine: String,
    /// The encoding (`explicit` for the explicit engine, which enumerates states).
    pub encoding: String,
    /// Under `--encoding auto`: the encoding chosen and why (`auto chose class: ...`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub encoding_choice: Option<String>,
    /// The ordering file or description used (`null` for the explicit engine).
    pub ordering: Option<String>,
    /// The maximal probability of satisfying the task from the initial state (for
    /// `--horizon K`, within K steps).
    pub pmax: f64,
    /// The lower and upper bound on Pmax (at most 2 epsilon apart; exact for `--horizon`);
    /// `null` under `--plain`, whose result is no bound.
    pub pmax_bounds: Option<[f64; 2]>,
    /// The method that computed the values (`optimistic value iteration (...)`,
    /// `interval iteration (...)`, `value iteration (..., plain stopping rule: not a
    /// bound)`, `bounded horizon (...)`; reactive synthesis: `attractor`).
    pub method: String,
    /// The symbolic engine's solver that ran (`sparse` or `add`; `null` for the explicit
    /// engine, which is sparse throughout).
    pub solver: Option<String>,
    /// Strongly connected components solved one after the other (1 without topological
    /// order).
    pub blocks: usize,
    /// `--horizon`, if given.
    pub horizon: Option<u64>,
    /// States of the minimal DFA; with the symbolic DFA (`dfa_parts`), of the product of
    /// the conjuncts' minimal DFAs, which may be larger (equivalent states stay apart).
    pub dfa_states: u64,
    /// With the symbolic DFA: the states of each conjunct's minimal DFA.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub dfa_parts: Option<Vec<u64>>,
    /// MDP states reachable from the initial state under any actions.
    pub mdp_states: u128,
    /// Product states reachable from the initial product state (targets absorbing).
    pub product_states: u128,
    /// Value-iteration iterations.
    pub iterations: u64,
    /// Largest change in the last iteration.
    pub residual: f64,
    /// Decision-diagram sizes (symbolic engine only).
    pub dd: Option<DdSizes>,
    /// Seconds per phase.
    pub times_s: PhaseTimes,
    /// Peak resident memory of the process, from the OS.
    pub peak_rss_bytes: u64,
    /// A sound lower bound on the probability the extracted policy achieves, from its own
    /// Markov chain solved by the same numeric core.
    pub policy_value: Option<f64>,
    /// The first action of the policy at the initial state.
    pub initial_action: Option<String>,
    /// `--human adversarial`: whether the robot can guarantee the task.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub realizable: Option<bool>,
    /// `--human adversarial`: reachable game states from which the robot wins.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub winning_states: Option<u128>,
    /// `--human adversarial` and `stochastic-adversarial`: the interventions the human may
    /// make (with `stochastic-adversarial`, `pmax` and `pmax_bounds` are `Pmaxmin_K`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub max_interventions: Option<u32>,
    /// Where the values stopped changing, when they did. `--horizon`: the horizon `t`
    /// whose values step `t + 1` left unchanged to the last bit, so every longer horizon
    /// has them. The games: a K from which on every K has this answer (the layers of the
    /// game's bottom region, whose nodes are at rest, stopped changing there: winning
    /// region, or bounds and strategy, equal to the layer below's; see
    /// `synth::probing`). The answer may have stopped changing at a smaller K already.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub saturated_at: Option<u64>,
    /// The games: the interventions the game was built with, when its values saturated
    /// below `max_interventions` and the answer for `max_interventions` was read off this
    /// smaller game (the state counts are still those of the game with
    /// `max_interventions`, see SPEC 8).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub solved_with: Option<u32>,
    /// The `class` encoding: its classes of interchangeable objects, one sentence each
    /// saying what sets the class apart.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub classes: Option<Vec<String>>,
}

/// The report for people.
pub fn synth_text(r: &SynthReport) -> String {
    let mut s = format!(
        "scenario {} ({} engine, encoding {}",
        r.scenario, r.engine, r.encoding
    );
    if let Some(o) = &r.ordering {
        s.push_str(&format!(", ordering {o}"));
    }
    s.push_str(")\n");
    if let Some(c) = &r.encoding_choice {
        s.push_str(&format!("encoding: {c}\n"));
    }
    if let Some(c) = &r.classes {
        s.push_str(&format!("classes: {}\n", c.join("; ")));
    }
    // The stochastic game reports `Pmaxmin_K` in the `pmax` fields.
    let name = match (r.realizable, r.max_interventions) {
        (None, Some(k)) => format!("Pmaxmin_{k}"),
        _ => "Pmax".to_string(),
    };
    match (r.realizable, r.horizon) {
        (Some(real), _) => s.push_str(&format!(
            "reactive synthesis against at most {} interventions: {}; the robot wins from {} of {} game states\n",
            r.max_interventions.unwrap_or(0),
            if real { "realizable" } else { "not realizable" },
            r.winning_states.unwrap_or(0),
            r.product_states
        )),
        (None, Some(k)) => s.push_str(&format!("Pmax within {k} steps = {:.9}\n", r.pmax)),
        (None, None) => s.push_str(&format!("{name} = {:.9}\n", r.pmax)),
    }
    if let Some([lo, hi]) = r.pmax_bounds {
        s.push_str(&format!(
            "sound bounds: {lo:.9} <= {name} <= {hi:.9} (gap {:.2e})\n",
            hi - lo
        ));
    }
    match &r.solver {
        Some(solver) => s.push_str(&format!(
            "method: {} ({solver} solver, {} blocks)\n",
            r.method, r.blocks
        )),
        None => s.push_str(&format!("method: {} ({} blocks)\n", r.method, r.blocks)),
    }
    match (r.saturated_at, r.horizon, r.solved_with) {
        (Some(t), Some(_), _) => s.push_str(&format!(
            "saturated: step {} changed no value, so every horizon from {t} on has these values\n",
            t + 1
        )),
        (Some(k), None, with) => s.push_str(&format!(
            "saturated: every K from {k} on has this answer{}\n",
            with.map(|w| format!(" (read off the game with K = {w})"))
                .unwrap_or_default()
        )),
        _ => {}
    }
    if let Some(a) = &r.initial_action {
        s.push_str(&format!("first action: {a}\n"));
    }
    if let Some(v) = r.policy_value {
        s.push_str(&format!("policy achieves at least {v:.9}\n"));
    }
    s.push_str(&format!(
        "states: {} MDP, {} product, {} DFA; {} iterations (residual {:.2e})\n",
        r.mdp_states, r.product_states, r.dfa_states, r.iterations, r.residual
    ));
    if let Some(d) = &r.dd {
        s.push_str(&format!(
            "nodes: transition {} ({}), reachable {}, peak live {}\n",
            d.transition, d.relation, d.reachable, d.peak_live
        ));
        if let Some(o) = &d.reordering {
            s.push_str(&format!(
                "reordered ({}, {} time{}): {} -> {} BDD nodes in {:.3} s ({} moves{})\n",
                o.method,
                o.reorderings,
                if o.reorderings == 1 { "" } else { "s" },
                o.nodes_before,
                o.nodes_after,
                o.time_s,
                o.moves,
                if o.budget_cut {
                    "; the budget ended one"
                } else {
                    ""
                }
            ));
        }
    }
    let t = &r.times_s;
    s.push_str(&format!(
        "time: total {:.3} s (parse {:.3}, dfa {:.3}, build {:.3}, reach {:.3}, product {:.3}, precompute {:.3}, solve {:.3}, policy {:.3}); peak RSS {:.1} MB\n",
        t.total, t.parse, t.dfa, t.build, t.reach, t.product, t.precompute, t.solve, t.policy, r.peak_rss_bytes as f64 / 1e6
    ));
    s
}

/// Peak resident set size of this process (`VmHWM` on Linux), 0 where unavailable.
pub fn peak_rss_bytes() -> u64 {
    kib_field("/proc/self/status", "VmHWM:").unwrap_or(0)
}

/// Resident set size of this process now (`VmRSS` on Linux), 0 where unavailable.
pub fn rss_bytes() -> u64 {
    kib_field("/proc/self/status", "VmRSS:").unwrap_or(0)
}

/// The machine's physical memory (`MemTotal`), where Linux says.
pub fn physical_memory_bytes() -> Option<u64> {
    kib_field("/proc/meminfo", "MemTotal:")
}

/// The resident memory a run may reach: `max_memory`, else 90 % of the physical memory;
/// `None` where the resident set cannot be read (nothing to watch). The rule of the
/// command line's watchdog and of the Python package's calls.
pub fn resident_limit(max_memory: Option<u64>) -> Option<u64> {
    if rss_bytes() == 0 {
        return None;
    }
    max_memory.or_else(|| physical_memory_bytes().map(|m| m / 10 * 9))
}

/// A `name: <n> kB` line of a `/proc` file, in bytes.
fn kib_field(file: &str, name: &str) -> Option<u64> {
    std::fs::read_to_string(file).ok().and_then(|s| {
        s.lines().find(|l| l.starts_with(name)).and_then(|l| {
            l.split_whitespace()
                .nth(1)
                .and_then(|kb| kb.parse::<u64>().ok())
                .map(|kb| kb * 1024)
        })
    })
}
