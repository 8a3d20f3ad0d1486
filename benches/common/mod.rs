//! Helpers shared by the symbolic benches: a bundled scenario with its DFA, and a solve
//! under an encoding's default ordering.
#![allow(dead_code)]

use std::path::Path;

use probsynth::config::{Limits, SolveConfig};
use probsynth::dfa::{Dfa, DfaLimits};
use probsynth::encoding::EncodingKind;
use probsynth::progress::Silent;
use probsynth::scenario::Scenario;
use probsynth::symbolic::{self, SymbolicConfig};

/// A bundled scenario (`specs/NAME.toml`) and its task's DFA.
pub fn load(name: &str) -> (Scenario, Dfa) {
    let sc = probsynth::scenario::load(
        &Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("specs")
            .join(format!("{name}.toml")),
    )
    .unwrap();
    let dfa = Dfa::from_formula(&sc.task.formula, &DfaLimits::default()).unwrap();
    (sc, dfa)
}

/// The symbolic engine under `enc` (its default ordering), unbounded or within `horizon`.
pub fn run(
    sc: &Scenario,
    dfa: &Dfa,
    enc: EncodingKind,
    horizon: Option<u64>,
) -> symbolic::SymbolicSolution {
    let cfg = SymbolicConfig::new(enc);
    symbolic::solve(
        sc,
        dfa,
        &cfg,
        &SolveConfig {
            horizon,
            ..SolveConfig::default()
        },
        &Limits::default(),
        &Silent,
    )
    .unwrap()
}
