//! # Decision diagrams
//!
//! The only door to the decision-diagram crates. [`BddManager`] and [`Bdd`] wrap OxiDD's
//! BDDs (shared, hash-consed nodes, used wherever functions must be compared, combined or
//! quantified quickly); [`Guard`] wraps a self-contained biodivine-lib-bdd BDD over the
//! atoms of a task (a plain value: a DFA built once can be sent, cloned and evaluated
//! without any manager). Everything above this module talks in variable numbers and
//! these types, never in crate types, so the backend can change by editing this folder.
//!
//! Every operation that allocates returns `Result<_, DdError>`: running out of the
//! manager's node capacity is an error, never an abort.

mod bdd;
mod guard;

pub use bdd::{Bdd, BddManager, Substitution};
pub use guard::{Cube, Guard};

/// What can go wrong inside the decision-diagram layer.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum DdError {
    /// The manager's node store (or terminal table) is full.
    #[error("the decision-diagram manager ran out of memory (its node capacity is reached)")]
    OutOfMemory,
}
