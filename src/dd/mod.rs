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

mod add;
mod bdd;
mod edges;
mod guard;
mod hdd;
mod odd;
mod reorder;

pub use add::{Add, AddManager};
pub use bdd::{Bdd, BddManager, Substitution};
pub use guard::{Cube, Guard};
pub use hdd::Hdd;
pub use odd::{Dim, Odd, IN_NEITHER, IN_OTHER};
pub use reorder::{reorder, ReorderJob, ReorderMethod, ReorderStats, EXACT_MAX_BLOCKS};

/// What can go wrong inside the decision-diagram layer.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum DdError {
    /// The manager's node store (or terminal table) is full.
    #[error("the decision-diagram manager ran out of memory (its node capacity is reached)")]
    OutOfMemory,
    /// A renaming would break the variable order (only monotone renamings are built).
    #[error("internal: a variable renaming is not monotone on the function's support")]
    NotMonotone,
    /// The run's time limit passed while decision diagrams were being built.
    #[error("the time limit passed")]
    Interrupted,
    /// The exact reordering was asked of more blocks than its dynamic programme takes.
    #[error("the exact reordering takes at most {max} blocks (meta-variables); this model has {blocks} (use a search: sift, group-sift, window2, window3, converge)")]
    ExactTooLarge {
        /// The blocks asked.
        blocks: usize,
        /// [`reorder::EXACT_MAX_BLOCKS`].
        max: usize,
    },
    /// A count over a set of variables met a function depending on others.
    #[error("internal: counting over a variable set the function does not stay within")]
    Support,
}
