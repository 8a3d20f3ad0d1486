//! # Errors
//!
//! The crate-level error: one variant per stage, each wrapping that stage's own error type.
//! `main` renders it and chooses the exit status: 1 for a user error, 2 for a limit that
//! ended the run.

use crate::dfa::DfaError;
use crate::explicit::ExplicitError;
use crate::ltlf::LtlfError;
use crate::scenario::ScenarioError;
use crate::symbolic::SymbolicError;

/// Anything that ends a probsynth run early.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// The scenario file is unreadable or breaks a rule.
    #[error("{0}")]
    Scenario(#[from] ScenarioError),
    /// A formula given on the command line is malformed.
    #[error("{0}")]
    Ltlf(#[from] LtlfError),
    /// The task's DFA could not be built.
    #[error("{0}")]
    Dfa(#[from] DfaError),
    /// The symbolic engine stopped.
    #[error("{0}")]
    Symbolic(#[from] SymbolicError),
    /// The explicit engine stopped.
    #[error("{0}")]
    Explicit(#[from] ExplicitError),
    /// A command-line argument or a file it names is wrong.
    #[error("{0}")]
    Usage(String),
    /// The run was cancelled from outside (the Python package's Ctrl-C).
    #[error("interrupted")]
    Interrupted,
    /// The resident memory passed `--max-memory` (by default 90 % of the physical memory)
    /// and the command-line run's watchdog stopped it.
    #[error(
        "limit reached: --max-memory during {phase} (resident memory {:.1} MiB passed {:.1} MiB)",
        *rss as f64 / 1048576.0,
        *limit as f64 / 1048576.0
    )]
    Memory {
        /// The resident set the watchdog read.
        rss: u64,
        /// The limit in bytes.
        limit: u64,
        /// The phase the run stopped in.
        phase: &'static str,
    },
    /// Writing an output file failed.
    #[error("cannot write {path}: {message}")]
    Output {
        /// The file.
        path: String,
        /// What the OS said.
        message: String,
    },
}

impl Error {
    /// For a limit that ended the run: the limit's name and the phase it ended.
    pub fn limit(&self) -> Option<(&'static str, &'static str)> {
        match self {
            Error::Explicit(ExplicitError::Limit { limit, phase, .. }) => Some((limit, phase)),
            Error::Symbolic(SymbolicError::Limit { limit, phase, .. }) => Some((limit, phase)),
            Error::Symbolic(SymbolicError::Dd { phase, .. }) => {
                Some(("decision-diagram memory", phase))
            }
            Error::Symbolic(SymbolicError::Explicit(ExplicitError::Limit {
                limit, phase, ..
            })) => Some((limit, phase)),
            Error::Dfa(DfaError::StateLimit { .. }) => Some(("DFA states", "dfa")),
            Error::Dfa(DfaError::Dd(_)) => Some(("decision-diagram memory", "dfa")),
            Error::Dfa(DfaError::Timeout) => Some(("--timeout", "dfa")),
            Error::Dfa(DfaError::NodeLimit { .. }) => Some(("--max-nodes", "dfa")),
            Error::Memory { phase, .. } => Some(("--max-memory", phase)),
            _ => None,
        }
    }

    /// This error as the memory limit reports it, when a watcher that read `rss` past
    /// `limit` raised the run's cancel flag and the run stopped at a limit check (the
    /// engines stop there as at the deadline); any other error as it is.
    pub fn past_memory(self, rss: u64, limit: u64) -> Error {
        match self.limit() {
            Some((_, phase)) => Error::Memory { rss, limit, phase },
            None => self,
        }
    }

    /// The process exit status for this error: 2 when a resource limit ended the run, 1 for
    /// every user error.
    pub fn exit_code(&self) -> i32 {
        match self {
            Error::Explicit(e) if e.is_limit() => 2,
            Error::Symbolic(e) if e.is_limit() => 2,
            Error::Dfa(
                DfaError::StateLimit { .. }
                | DfaError::Dd(_)
                | DfaError::Timeout
                | DfaError::NodeLimit { .. },
            ) => 2,
            Error::Memory { .. } => 2,
            Error::Interrupted => 130,
            _ => 1,
        }
    }
}
