//! # Figures of a run
//!
//! What a run measures besides its result: wall-clock time per phase. Engines fill these
//! in and return them; reports print them.

use std::time::Instant;

/// Seconds spent in each phase of SPEC 8 (`parse`, `dfa`, `build`, `reach`, `product`,
/// `precompute`, `solve`, `policy`, `total`).
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize)]
pub struct PhaseTimes {
    /// Reading and validating the scenario.
    pub parse: f64,
    /// LTLf to DFA.
    pub dfa: f64,
    /// Building the MDP (explicit: enumeration; symbolic: the transition ADD).
    pub build: f64,
    /// Reachable states (explicit: part of the enumeration, reported as 0).
    pub reach: f64,
    /// The product with the DFA.
    pub product: f64,
    /// Prob0/Prob1.
    pub precompute: f64,
    /// Value iteration.
    pub solve: f64,
    /// Policy extraction (and its evaluation).
    pub policy: f64,
    /// The whole run.
    pub total: f64,
}

/// A stopwatch for consecutive phases.
pub struct Stopwatch(Instant);

impl Stopwatch {
    /// Starts now.
    pub fn start() -> Self {
        Stopwatch(Instant::now())
    }

    /// Seconds since the start or the last lap, and restarts.
    pub fn lap(&mut self) -> f64 {
        let now = Instant::now();
        let s = (now - self.0).as_secs_f64();
        self.0 = now;
        s
    }
}
