//! # Configuration
//!
//! Every knob of a run, gathered in one place for the command line, the Python package and
//! the tests. Each settings type lives in the module that reads it (the limits in
//! [`crate::limits`], the numerics in [`crate::numeric`], the symbolic engine's settings in
//! [`crate::symbolic`], the engine choice in [`crate::synth`]); this module only re-exports
//! them, and no module of the pipeline imports it. Algorithms read their settings from
//! these values only: no globals, no environment.

pub use crate::limits::{Cancel, Limits, Stop};
pub use crate::numeric::{SolveConfig, SoundMethod, Stopping, ViMethod};
pub use crate::symbolic::{
    DfaForm, Relation, Reorder, ReorderMethod, ReorderWhen, Solver, SymbolicConfig, AUTO_DFA_STATES,
};
pub use crate::synth::{Engine, Options};
