//! # probsynth
//!
//! Probabilistic synthesis for robot manipulation domains: a robot and a human share a
//! table of blocks, the human acts probabilistically and may interrupt the robot, and the
//! task is an LTLf formula. probsynth computes the maximal probability that the robot
//! satisfies the task and a policy that achieves it (Wells et al., "Finite-Horizon
//! Synthesis for Probabilistic Manipulation Domains").
//!
//! ```text
//! scenario file --> scenario --> domain --(Eq. 1)--> explicit MDP ----------.
//!                        |                                                   v
//!                        '--> ltlf --> dfa ------------------------> product, Prob0/Prob1,
//!                                                                   value iteration, policy --> report
//! ```
//!
//! Modules in pipeline order:
//! - [`scenario`]: reads and validates scenario files (the only input I/O besides `cli`).
//! - [`domain`]: locations, objects, actions, Eq. 1 and labels.
//! - [`ltlf`]: the task language: syntax, parser, printer, finite-trace semantics.
//! - [`numeric`]: the one sparse numeric core (sound bounds in topological order, policy
//!   iteration), used by the explicit engine and the symbolic engine's sparse solver.
//! - [`explicit`]: the explicit-state engine (enumerated states, sparse storage).
//! - [`gen`]: writes scenario files of the scalable families.
//! - [`synth`]: the pipeline in one call (DFA, engine, report, policy source), for the CLI
//!   and the Python package.
//! - [`report`]: everything that is printed or written (with `scenario` and `cli`, the
//!   only modules that do I/O).
//! - [`cli`]: argument parsing and wiring; no algorithms.
//!
//! The folder `encodings/` beside `src/` holds ordering presets (data); the module that
//! reads them is `encoding`.

#![forbid(unsafe_code)]
#![warn(missing_docs)]

pub mod cli;
pub mod config;
pub mod dd;
pub mod dfa;
pub mod domain;
pub mod encoding;
pub mod error;
pub mod explicit;
pub mod export;
pub mod gen;
pub mod limits;
pub mod ltlf;
pub mod metrics;
pub mod numeric;
pub mod policy;
pub mod progress;
pub mod report;
pub mod scenario;
pub mod simulate;
pub mod symbolic;
pub mod synth;

pub use error::Error;
