//! # Reports
//!
//! Everything probsynth prints or writes: human-readable summaries, the machine-readable
//! JSON of SPEC 8, state dumps, files, and the progress display on stderr. With `scenario`
//! and `cli`, the only module that does I/O.

mod dfa;
pub mod harness;
mod progress_bar;
pub mod storyboard;
mod synth;

use std::io::Write;
use std::path::Path;

use serde::Serialize;

use crate::domain::Domain;
use crate::explicit::ExplicitMdp;
use crate::Error;

pub use dfa::{dfa_dot, dfa_hoa, dfa_json, dfa_sizes_json, dfa_sizes_text, dfa_text, DfaJson};
pub use progress_bar::StderrProgress;
pub use synth::{
    peak_rss_bytes, physical_memory_bytes, resident_limit, rss_bytes, synth_text, DdSizes,
    Reordering, SynthReport,
};

/// The figures of `probsynth explore`.
#[derive(Clone, Debug, Serialize)]
pub struct ExploreReport {
    /// Scenario name.
    pub scenario: String,
    /// Reachable MDP states.
    pub mdp_states: u64,
    /// State-action pairs.
    pub state_action_pairs: u64,
    /// Non-zero transition entries.
    pub transitions: u64,
    /// Seconds the enumeration took.
    pub time_s: f64,
}

impl ExploreReport {
    /// The figures of an enumerated MDP.
    pub fn of(scenario: &str, mdp: &ExplicitMdp, time_s: f64) -> Self {
        ExploreReport {
            scenario: scenario.to_string(),
            mdp_states: mdp.num_states() as u64,
            state_action_pairs: mdp.num_choices() as u64,
            transitions: mdp.num_transitions() as u64,
            time_s,
        }
    }
}

/// Writes `value` as pretty JSON to stdout.
///
/// # Errors
/// [`Error::Output`] when stdout is closed.
pub fn print_json<T: Serialize>(value: &T) -> Result<(), Error> {
    // Written as it is serialised: a DFA of millions of transitions is never one string.
    let err = |m: String| Error::Output {
        path: "stdout".into(),
        message: m,
    };
    let mut out = std::io::BufWriter::new(std::io::stdout().lock());
    serde_json::to_writer_pretty(&mut out, value).map_err(|e| err(e.to_string()))?;
    out.write_all(b"\n")
        .and_then(|_| out.flush())
        .map_err(|e| err(e.to_string()))
}

/// Writes a value as one line of JSON to stdout and flushes it (for line protocols).
///
/// # Errors
/// [`Error::Output`] when stdout is closed.
pub fn print_json_line<T: Serialize>(value: &T) -> Result<(), Error> {
    let text = serde_json::to_string(value).map_err(|e| Error::Output {
        path: "stdout".into(),
        message: e.to_string(),
    })?;
    print_text(&format!("{text}\n"))
}

/// Writes text to stdout.
///
/// # Errors
/// [`Error::Output`] when stdout is closed.
pub fn print_text(text: &str) -> Result<(), Error> {
    let mut out = std::io::stdout().lock();
    out.write_all(text.as_bytes())
        .and_then(|_| out.flush())
        .map_err(|e| Error::Output {
            path: "stdout".into(),
            message: e.to_string(),
        })
}

/// Writes text to a file (creating its folder).
///
/// # Errors
/// [`Error::Output`] naming the file.
pub fn write_file(path: &Path, text: &str) -> Result<(), Error> {
    let fail = |e: std::io::Error| Error::Output {
        path: path.display().to_string(),
        message: e.to_string(),
    };
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(fail)?;
    }
    std::fs::write(path, text).map_err(fail)
}

/// Writes a file by a function that streams into a buffered writer, so that a large
/// file is never held in memory (the parent folder is made first).
///
/// # Errors
/// [`Error::Output`] naming the file when it cannot be made or written.
pub fn write_with(
    path: &Path,
    write: &mut dyn FnMut(&mut dyn std::io::Write) -> std::io::Result<()>,
) -> Result<(), Error> {
    let fail = |e: std::io::Error| Error::Output {
        path: path.display().to_string(),
        message: e.to_string(),
    };
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(fail)?;
    }
    let mut out =
        std::io::BufWriter::with_capacity(1 << 20, std::fs::File::create(path).map_err(fail)?);
    write(&mut out).map_err(fail)?;
    std::io::Write::flush(&mut out).map_err(fail)
}

/// The text summary of an exploration.
pub fn explore_text(r: &ExploreReport) -> String {
    format!(
        "scenario {}: {} states, {} state-action pairs, {} transitions, explored in {:.3} s\n",
        r.scenario, r.mdp_states, r.state_action_pairs, r.transitions, r.time_s
    )
}

/// The first `n` states of an explored MDP, each with every action's distribution, in a
/// form a person reads: `red@left yellow@right blue@else | pick(blue): 0.36 -> ...`.
pub fn dump_states(domain: &Domain, mdp: &ExplicitMdp, n: usize) -> String {
    let mut s = String::new();
    for i in 0..n.min(mdp.num_states()) {
        s.push_str(&format!("[{i}] {}\n", domain.show_state(&mdp.states[i])));
        for c in mdp.choices(i) {
            let parts: Vec<String> = mdp
                .transitions(c)
                .map(|(t, p)| format!("{} -> {}", fmt_prob(p), domain.show_state(&mdp.states[t])))
                .collect();
            s.push_str(&format!(
                "    | {}: {}\n",
                domain.show_action(mdp.choice_action[c]),
                parts.join("; ")
            ));
        }
    }
    s
}

/// A probability with as few digits as show it exactly enough (up to 6 decimals).
pub fn fmt_prob(p: f64) -> String {
    let t = format!("{p:.6}");
    let t = t.trim_end_matches('0').trim_end_matches('.');
    if t.is_empty() {
        "0".into()
    } else {
        t.to_string()
    }
}

/// The text of a simulation outcome.
pub fn simulation_text(o: &crate::simulate::SimulationOutcome, pmax: Option<f64>) -> String {
    let mut s = format!(
        "{} runs (seed {}): {} successes, rate {:.4}, 95% interval [{:.4}, {:.4}]",
        o.runs, o.seed, o.successes, o.rate, o.ci_low, o.ci_high
    );
    if let Some(p) = pmax {
        let inside = o.ci_low <= p && p <= o.ci_high;
        s.push_str(&format!(
            "; Pmax {p:.4} is {}inside",
            if inside { "" } else { "NOT " }
        ));
    }
    if o.unfinished > 0 {
        s.push_str(&format!("; {} runs hit the step bound", o.unfinished));
    }
    s.push_str(&format!(
        "; mean steps of a success {:.1}\n",
        o.mean_steps_success
    ));
    s
}
