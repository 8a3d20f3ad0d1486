//! # Numeric core
//!
//! The one sparse Bellman code of the project, used by the explicit engine on its own
//! state numbering and by the symbolic engine's sparse solver on the numbering of an ODD.
//! It owns the equation system of maximal reachability on the undecided ("maybe") states
//! ([`System`]: the part of a row shared by every choice of a state, Eq. 1's human part,
//! stored and multiplied once, and each choice's own part), strongly connected components
//! and maximal end components ([`graph`]), sound interval and optimistic value iteration in topological order
//! with Gauss-Seidel sweeps ([`sound`]), and the plain stopping rule and the bounded
//! horizon ([`plain`]).
//!
//! It knows nothing of domains, DFAs or decision diagrams: callers build a [`System`] and
//! read back a vector per state. Settings come in [`SolveConfig`] and
//! [`crate::limits::Limits`]; progress goes to a [`crate::progress::Progress`].

pub mod ddouble;
pub mod float;
pub mod game;
pub mod graph;
pub mod layered;
pub mod linear;
pub mod plain;
pub mod policy;
pub mod qdouble;
mod settings;
pub mod sound;
mod sparse;
pub mod stream;
mod system;

pub use settings::{SolveConfig, SoundMethod, Stopping, ViMethod};
pub use sparse::{Predecessors, Sparse};
pub use system::{Class, System, SystemBuilder};

/// Why a numeric solution stopped.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum NumericError {
    /// A resource limit was reached.
    #[error("limit reached: {limit} during {phase} ({detail})")]
    Limit {
        /// The limit (`--max-iterations`, `--timeout`).
        limit: &'static str,
        /// The phase it ended.
        phase: &'static str,
        /// How far the solution got.
        detail: String,
    },
}

/// Lower and upper bounds on the value of every state of a [`System`], and how they were
/// found.
#[derive(Clone, Debug, PartialEq)]
pub struct Solution {
    /// A lower bound per state (for the plain rule and the bounded horizon: the values).
    pub lower: Vec<f64>,
    /// An upper bound per state (`None` for the plain stopping rule, whose result is no
    /// bound).
    pub upper: Option<Vec<f64>>,
    /// Sweeps over states, summed over the blocks (for the bounded horizon, the steps).
    pub iterations: u64,
    /// The largest gap `upper - lower` at the end (plain rule: the last change).
    pub residual: f64,
    /// Strongly connected components solved (1 when no topological order is used).
    pub blocks: usize,
    /// Maximal end components deflated.
    pub end_components: usize,
    /// The method, as reports name it.
    pub method: String,
    /// The sound methods' policy, a choice of every state read off what the solve holds
    /// ([`sound::solve`]): its value is at least `lower` everywhere. `None` for the plain
    /// rule, the bounded horizon and the streamed solver, whose policy
    /// [`policy::optimal`] finds afterwards.
    pub choice: Option<Vec<usize>>,
}

/// Solves `sys` as `cfg` says: the bounded horizon, sound bounds ([`sound::solve`]), or
/// the plain rule.
///
/// # Errors
/// [`NumericError::Limit`] on the iteration bound or the deadline.
pub fn solve(
    sys: &System,
    cfg: &crate::numeric::SolveConfig,
    limits: &crate::limits::Limits,
    progress: &dyn crate::progress::Progress,
) -> Result<Solution, NumericError> {
    match cfg.horizon {
        Some(k) => plain::bounded(sys, k, limits, progress),
        None if cfg.sound => sound::solve(sys, cfg, limits, progress),
        None => plain::value_iteration(sys, cfg, limits, progress),
    }
}
