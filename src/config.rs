//! # Configuration
//!
//! Every knob of a run, in plain structs that the command line fills and passes down.
//! Algorithms read their settings from these values only: no globals, no environment.

use std::time::{Duration, Instant};

/// How value iteration decides it has converged.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Stopping {
    /// Largest change below epsilon.
    Absolute,
    /// Largest change relative to the new value below epsilon.
    Relative,
}

/// Which value-iteration update the explicit engine uses.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, clap::ValueEnum)]
#[serde(rename_all = "kebab-case")]
pub enum ViMethod {
    /// All states updated from the previous vector.
    Jacobi,
    /// States updated in place, in order.
    GaussSeidel,
}

/// Which solver the symbolic engine runs on the undecided states.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, clap::ValueEnum)]
#[serde(rename_all = "kebab-case")]
pub enum Solver {
    /// `sparse` unless its memory estimate exceeds 1 GiB, then `hybrid`.
    Auto,
    /// Value iteration on ADDs (the MTBDD engine; for ordering research).
    Add,
    /// The undecided states numbered by an ODD, the matrix read into sparse rows and
    /// solved by the numeric core (the explicit engine's code).
    Sparse,
    /// The undecided states numbered by an ODD, the matrix converted into hybrid decision
    /// diagrams and walked once per sweep (Jacobi inside a part, Gauss-Seidel between
    /// parts): no rows are stored, only the diagrams and vectors.
    Hybrid,
}

impl Solver {
    /// The name used in reports.
    pub fn name(self) -> &'static str {
        match self {
            Solver::Auto => "auto",
            Solver::Add => "add",
            Solver::Sparse => "sparse",
            Solver::Hybrid => "hybrid",
        }
    }
}

/// How the symbolic engine keeps the qualitative transition relation (reachability, the
/// product, `prob0a`/`prob1e`, end components, policy reachability).
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, clap::ValueEnum)]
#[serde(rename_all = "kebab-case")]
pub enum Relation {
    /// In pieces: the enabled choices, the robot's moves per action, the human's moves
    /// once (without action variables) and the DFA's step, with early quantification.
    Partitioned,
    /// One transition ADD over all actions and one BDD of the product's relation (the
    /// first pipeline; for comparison).
    Monolithic,
    /// In pieces as `partitioned`, but the robot's and the human's moves always applied
    /// one after the other, never as one all-moves piece (the other grouping, for
    /// comparison).
    Split,
}

impl Relation {
    /// The name used in reports.
    pub fn name(self) -> &'static str {
        match self {
            Relation::Partitioned => "partitioned",
            Relation::Monolithic => "monolithic",
            Relation::Split => "split",
        }
    }
}

/// How the symbolic engine represents the task's DFA in the product.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, clap::ValueEnum)]
#[serde(rename_all = "kebab-case")]
pub enum DfaForm {
    /// The minimal DFA, enumerated state by state, in one variable (the first pipeline).
    Enumerated,
    /// Never enumerated: the minimal DFA of each top-level conjunct in its own bits, the
    /// product's step the conjunction of theirs (`dfa::Conjuncts`).
    Symbolic,
    /// Symbolic where the enumerated DFA would be large (the product of the conjuncts'
    /// DFAs has more than `AUTO_DFA_STATES` states) and no policy table is asked for;
    /// enumerated otherwise.
    Auto,
}

/// Above this many product states of the conjuncts' DFAs, `--dfa auto` keeps the DFA
/// symbolic.
pub const AUTO_DFA_STATES: u128 = 4096;

impl DfaForm {
    /// The name used in reports.
    pub fn name(self) -> &'static str {
        match self {
            DfaForm::Enumerated => "enumerated",
            DfaForm::Symbolic => "symbolic",
            DfaForm::Auto => "auto",
        }
    }
}

/// How sound bounds are computed.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, clap::ValueEnum)]
#[serde(rename_all = "kebab-case")]
pub enum SoundMethod {
    /// Interval iteration: a lower bound from 0 and an upper bound from 1, swept together.
    Interval,
    /// Optimistic value iteration: the lower bound first, then a guessed upper bound that
    /// is verified inductive.
    Optimistic,
    /// Optimistic value iteration, switching a block to policy iteration (below) once its
    /// lower phase has taken 64 sweeps: value iteration where it converges fast, exact
    /// evaluation where it does not.
    Auto,
    /// Policy iteration with each policy's chain solved exactly by state elimination,
    /// then bounds around its values proven by one sweep; optimistic value iteration
    /// where elimination fills in too much.
    Policy,
}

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

/// Resource limits; each one ends the run with an error naming it.
#[derive(Clone, Debug, Default)]
pub struct Limits {
    /// Stop when the run has taken this long.
    pub timeout: Option<Duration>,
    /// Explicit engine: stop when more states than this are found.
    pub max_states: Option<usize>,
    /// Symbolic engine: stop when the decision-diagram manager holds more nodes than this.
    pub max_nodes: Option<usize>,
    /// The games with many interventions: refuse, before building it, a game whose memory
    /// estimate passes this many bytes (`None`: the machine's physical memory).
    pub max_memory: Option<u64>,
    /// Set when the run starts, from `timeout`.
    pub deadline: Option<Instant>,
    /// Set from outside (the Python package's Ctrl-C) to end the run at the next check; the
    /// run then ends as if the deadline had passed, and the caller that set the flag says
    /// why.
    pub cancel: Option<Cancel>,
}

/// A flag another thread raises to end a run at its next limit check.
pub type Cancel = std::sync::Arc<std::sync::atomic::AtomicBool>;

/// When a long loop must stop: the run's deadline and its cancel flag (what loops that see
/// no other limit check).
#[derive(Clone, Debug, Default)]
pub struct Stop {
    /// The deadline.
    pub at: Option<Instant>,
    /// The cancel flag.
    pub cancel: Option<Cancel>,
}

impl Stop {
    /// Whether the deadline has passed or the run was cancelled.
    pub fn passed(&self) -> bool {
        self.at.is_some_and(|d| Instant::now() >= d)
            || self
                .cancel
                .as_ref()
                .is_some_and(|c| c.load(std::sync::atomic::Ordering::Relaxed))
    }
}

impl Limits {
    /// The limits with the deadline counted from now.
    pub fn started(mut self) -> Self {
        self.deadline = self.timeout.map(|t| Instant::now() + t);
        self
    }

    /// Whether the deadline has passed or the run was cancelled.
    pub fn expired(&self) -> bool {
        self.deadline.is_some_and(|d| Instant::now() >= d) || self.cancelled()
    }

    /// The deadline and the cancel flag, for loops that check nothing else.
    pub fn stop(&self) -> Stop {
        Stop {
            at: self.deadline,
            cancel: self.cancel.clone(),
        }
    }

    /// Whether the run was cancelled.
    pub fn cancelled(&self) -> bool {
        self.cancel
            .as_ref()
            .is_some_and(|c| c.load(std::sync::atomic::Ordering::Relaxed))
    }
}

/// Settings of the numerical solution (SPEC 5).
#[derive(Clone, Debug)]
pub struct SolveConfig {
    /// Convergence threshold.
    pub epsilon: f64,
    /// Absolute or relative stopping rule.
    pub stopping: Stopping,
    /// Iteration bound: reaching it is an error, not a result.
    pub max_iterations: u64,
    /// Bounded version: the best probability within this many steps.
    pub horizon: Option<u64>,
    /// Update scheme of the explicit engine.
    pub method: ViMethod,
    /// Interval iteration: a lower and an upper bound at most `2 epsilon` apart (the
    /// default); off, the plain stopping rule (`--plain`), which is no error bound.
    pub sound: bool,
    /// How sound bounds are computed.
    pub sound_method: SoundMethod,
    /// Solve strongly connected components one at a time, sinks first.
    pub topological: bool,
    /// The symbolic engine's solver.
    pub solver: Solver,
    /// In value-1 states, choose among the almost-sure choices one that minimises the
    /// expected number of steps to a target (one more value iteration), instead of the
    /// first choice of the `prob1e` attractor.
    pub fastest: bool,
}

impl Default for SolveConfig {
    fn default() -> Self {
        SolveConfig {
            epsilon: 1e-6,
            stopping: Stopping::Absolute,
            max_iterations: 1_000_000,
            horizon: None,
            method: ViMethod::GaussSeidel,
            sound: true,
            sound_method: SoundMethod::Auto,
            topological: true,
            solver: Solver::Auto,
            fastest: false,
        }
    }
}
