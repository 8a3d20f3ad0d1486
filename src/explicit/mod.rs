//! # Explicit engine
//!
//! The reference engine: states enumerated by breadth-first search, the MDP and its
//! product with the DFA in compressed sparse rows, Prob0/Prob1 by graph search, value
//! iteration, policies and their evaluation. It imports only `domain`, `ltlf`, `dfa`,
//! `config`, `metrics` and `progress`, never the symbolic stack, so that the oracle shares
//! no code with what it checks. Its files mirror the symbolic engine's (`mdp`, `product`,
//! `precompute`, `value_iteration`, `policy`).

pub mod game;
mod mdp;
pub mod policy;
pub mod precompute;
pub mod sound;
mod product;
mod solve;
mod sparse;
mod table;
pub mod value_iteration;

pub use mdp::{explore, ExplicitMdp};
pub use product::{build_product, letters, Product};
pub use solve::{solve, ExplicitSolution};
pub use sparse::Sparse;

/// Why the explicit engine stopped.
#[derive(Debug, Clone, thiserror::Error, PartialEq)]
pub enum ExplicitError {
    /// A resource limit was reached.
    #[error("limit reached: {limit} during {phase} ({detail})")]
    Limit {
        /// The limit (`--max-states`, `--timeout`, `--max-iterations`).
        limit: &'static str,
        /// The phase it ended.
        phase: &'static str,
        /// Numbers that say how far the run got.
        detail: String,
    },
}

impl ExplicitError {
    /// Whether this error is a resource limit (exit status 2) rather than a user error.
    pub fn is_limit(&self) -> bool {
        matches!(self, ExplicitError::Limit { .. })
    }
}
