//! # Encodings and variable orderings (SPEC 6)
//!
//! Owns the meta-variables of the symbolic engine (a finite-domain variable with its
//! binary digits, in a current and, for state and DFA variables, a next copy), the
//! [`Ordering`] that lays them out top to bottom, and the reading of ordering files
//! (`encodings/*.toml`). Above this module, code talks in meta-variables and values;
//! only this module turns them into variable numbers. The managers are created with the
//! layout's order (variable number = level) or with an ordering file's `levels`; after
//! `--reorder` the levels move (`dd::reorder`) but the variable numbers stay, so nothing
//! above `dd` sees the difference.

mod auto;
mod layout;
mod ordering;
mod parts;

pub use auto::{choose, Choice};
pub use layout::{Copy, DfaBits, Layout, MetaVar};
pub use ordering::{parse_budget, EncodingKind, Group, Ordering, OrderingError};
pub use parts::{part_reads, state_names, with_parts};
