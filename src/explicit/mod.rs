//! # Explicit engine
//!
//! The reference engine: states enumerated by breadth-first search, the MDP and its
//! product with the DFA in compressed sparse rows, Prob0/Prob1 by graph search, value
//! iteration, policies and their evaluation. It imports only `domain`, `ltlf`, `dfa`,
//! `numeric`, `config`, `metrics` and `progress`, never the symbolic stack, so that the
//! oracle shares no code with what it checks. Its files mirror the symbolic engine's
//! (`mdp`, `product`, `precompute`, `policy`, `game`); the numbers are solved by the
//! sparse core in `numeric`, which the symbolic engine's sparse solver uses too.

pub mod game;
mod mdp;
pub mod policy;
pub mod precompute;
mod product;
pub mod sgame;
mod solve;
mod table;

pub use crate::numeric::Sparse;
pub use mdp::{explore, ExplicitMdp};
pub use product::{build_product, letters, product_states, Product, ProductStates};
pub use solve::{solve, ExplicitSolution};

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

impl From<crate::numeric::NumericError> for ExplicitError {
    fn from(e: crate::numeric::NumericError) -> Self {
        match e {
            crate::numeric::NumericError::Limit {
                limit,
                phase,
                detail,
            } => ExplicitError::Limit {
                limit,
                phase,
                detail,
            },
        }
    }
}
