//! The decision-diagram managers of one symbolic run.

use crate::dd::{AddManager, BddManager};

/// A BDD manager and an ADD manager created with the same variable order, and the run's
/// deadline, which long loops over the domain's rules check.
#[derive(Clone)]
pub struct Dd {
    /// Qualitative sets and relations.
    pub bm: BddManager,
    /// Probabilities and values.
    pub am: AddManager,
    /// When the run must stop (its deadline or cancel flag).
    pub stop: crate::limits::Stop,
}

impl Dd {
    /// Between steps of a long build: collects garbage when a manager is half full, and
    /// stops at the deadline.
    ///
    /// # Errors
    /// [`DdError::Interrupted`] once the deadline has passed.
    pub fn step(&self) -> Result<(), crate::dd::DdError> {
        self.bm.maybe_gc();
        self.am.maybe_gc();
        if self.stop.passed() {
            return Err(crate::dd::DdError::Interrupted);
        }
        Ok(())
    }
}
