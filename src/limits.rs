//! # Limits
//!
//! The resource limits of a run (time, states, nodes, memory) and the cancel flag, which
//! every stage checks; each limit ends the run with an error naming it and the phase.

use std::time::{Duration, Instant};

/// Resource limits; each one ends the run with an error naming it.
#[derive(Clone, Debug, Default)]
pub struct Limits {
    /// Stop when the run has taken this long.
    pub timeout: Option<Duration>,
    /// Explicit engine: stop when more states than this are found.
    pub max_states: Option<usize>,
    /// Symbolic engine: stop when the decision-diagram manager holds more nodes than this.
    pub max_nodes: Option<usize>,
    /// The games with many interventions: refuse, before building it, a game whose memory
    /// estimate passes this many bytes (`None`: the machine's physical memory).
    pub max_memory: Option<u64>,
    /// Set when the run starts, from `timeout`.
    pub deadline: Option<Instant>,
    /// Set from outside (the Python package's Ctrl-C) to end the run at the next check; the
    /// run then ends as if the deadline had passed, and the caller that set the flag says
    /// why.
    pub cancel: Option<Cancel>,
}

/// A flag another thread raises to end a run at its next limit check.
pub type Cancel = std::sync::Arc<std::sync::atomic::AtomicBool>;

/// When a long loop must stop: the run's deadline and its cancel flag (what loops that see
/// no other limit check).
#[derive(Clone, Debug, Default)]
pub struct Stop {
    /// The deadline.
    pub at: Option<Instant>,
    /// The cancel flag.
    pub cancel: Option<Cancel>,
}

impl Stop {
    /// Whether the deadline has passed or the run was cancelled.
    pub fn passed(&self) -> bool {
        self.at.is_some_and(|d| Instant::now() >= d)
            || self
                .cancel
                .as_ref()
                .is_some_and(|c| c.load(std::sync::atomic::Ordering::Relaxed))
    }
}

impl Limits {
    /// The limits with the deadline counted from now.
    pub fn started(mut self) -> Self {
        self.deadline = self.timeout.map(|t| Instant::now() + t);
        self
    }

    /// Whether the deadline has passed or the run was cancelled.
    pub fn expired(&self) -> bool {
        self.deadline.is_some_and(|d| Instant::now() >= d) || self.cancelled()
    }

    /// The deadline and the cancel flag, for loops that check nothing else.
    pub fn stop(&self) -> Stop {
        Stop {
            at: self.deadline,
            cancel: self.cancel.clone(),
        }
    }

    /// Whether the run was cancelled.
    pub fn cancelled(&self) -> bool {
        self.cancel
            .as_ref()
            .is_some_and(|c| c.load(std::sync::atomic::Ordering::Relaxed))
    }
}
