//! # Progress reporting
//!
//! Long phases report what they are doing through a [`Progress`] handle passed down by the
//! caller. The library never prints: the command line supplies a handle that draws on
//! stderr (or one that stays silent under `--quiet`).

/// Receives progress of long phases. Implementations must be cheap; callers report at most
/// a few times per second of work.
pub trait Progress {
    /// A new phase starts (`explore`, `product`, `solve`, ...).
    fn phase(&self, name: &str);
    /// Work in the current phase: a count (states, iterations) and, for iterative
    /// phases, the current residual.
    fn tick(&self, count: u64, residual: Option<f64>);
    /// The current phase is over.
    fn finish(&self);
}

/// A handle that reports nothing.
pub struct Silent;

impl Progress for Silent {
    fn phase(&self, _: &str) {}
    fn tick(&self, _: u64, _: Option<f64>) {}
    fn finish(&self) {}
}
