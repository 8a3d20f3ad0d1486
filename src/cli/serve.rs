//! `probsynth serve`: the run-time loop of a robot stack. The scenario is solved (or a policy
//! file read) once; then every line on stdin is an observed state, and every answer on stdout
//! is one JSON line with the action to take. The DFA state is tracked across the lines, as
//! `policy --trace` replays it from a file, so the caller sends only what it observes.
//! `reset` starts a new run; with a game's policy file (which holds a state at several
//! counts of interventions left), `interventions N` says how many the human has left and
//! `intervened` that it spent one (the count a run starts with, until told otherwise).

use std::io::{BufRead, Read};
use std::path::PathBuf;

use clap::Args;
use serde::Serialize;

use super::{load_table, solve_scenario, SolveArgs};
use crate::dfa::{Dfa, DfaLimits};
use crate::report::{self, StderrProgress};
use crate::scenario::{self, Scenario};
use crate::synth::{unreachable_message, PolicySource};
use crate::Error;

/// Arguments of `serve`.
#[derive(Args, Debug)]
pub struct ServeArgs {
    /// The scenario file.
    pub scenario: PathBuf,
    /// Answer from this policy file instead of computing the optimal policy.
    #[arg(long, value_name = "FILE")]
    pub policy: Option<PathBuf>,
    #[command(flatten)]
    #[allow(missing_docs)]
    pub solve: SolveArgs,
}

/// The first line: the policy is ready.
#[derive(Serialize)]
struct Ready<'a> {
    ready: bool,
    scenario: &'a str,
    pmax: f64,
    dfa: usize,
}

/// The answer to one observed state.
#[derive(Serialize)]
struct Answer {
    /// The 1-based input line.
    line: usize,
    state: String,
    /// The DFA state after this observation.
    dfa: usize,
    /// The concrete robot action, `null` when the task is satisfied.
    action: Option<String>,
    /// The action as the policy holds it, when that differs (occupancy's `pick_from(l)`).
    #[serde(skip_serializing_if = "Option::is_none")]
    policy_action: Option<String>,
    value: f64,
    target: bool,
}

/// A line that could not be answered; the session goes on.
#[derive(Serialize)]
struct LineError {
    line: usize,
    error: String,
    /// The DFA state after the line (unchanged when the line is not a state).
    dfa: usize,
}

/// The policy to answer from: read from `policy_file`, or computed once. The explicit engine
/// answers from its table of every reachable state, the symbolic one from its decision
/// diagrams (any reachable state too).
pub(super) fn policy_source(
    scenario: &std::path::Path,
    policy_file: Option<&std::path::Path>,
    solve: &SolveArgs,
    progress: &StderrProgress,
) -> Result<(Scenario, Dfa, PolicySource, f64), Error> {
    match policy_file {
        Some(path) => {
            let sc = scenario::load(scenario)?;
            let dfa = Dfa::from_formula(&sc.task.formula, &DfaLimits::default())?;
            let t = load_table(path, &sc, &dfa)?;
            let p = t.pmax;
            Ok((sc, dfa, PolicySource::Table(t), p))
        }
        None => {
            let want_table = solve.engine == super::Engine::Explicit;
            PolicySource::of(solve_scenario(scenario, solve, None, want_table, progress)?)
        }
    }
}

/// The longest line `serve` reads (bytes, without its end); a longer one is answered with
/// an error and skipped without being held in memory.
pub const MAX_LINE: usize = 64 * 1024;

/// A line of `serve`'s input.
enum Line {
    /// UTF-8 text, without its line end.
    Text(String),
    /// Bytes that are not UTF-8.
    NotUtf8,
    /// Past [`MAX_LINE`] bytes.
    TooLong,
}

/// The next line of `r` (`None` at the end), read as bytes so that no line, however
/// long or malformed, ends the session.
fn next_line(r: &mut impl BufRead) -> std::io::Result<Option<Line>> {
    let mut buf = Vec::new();
    if (&mut *r)
        .take(MAX_LINE as u64 + 1)
        .read_until(b'\n', &mut buf)?
        == 0
    {
        return Ok(None);
    }
    if buf.last() == Some(&b'\n') {
        buf.pop();
        if buf.last() == Some(&b'\r') {
            buf.pop();
        }
    } else if buf.len() > MAX_LINE {
        // Skip the rest of the line.
        loop {
            let avail = r.fill_buf()?;
            if avail.is_empty() {
                break;
            }
            if let Some(i) = avail.iter().position(|&b| b == b'\n') {
                r.consume(i + 1);
                break;
            }
            let k = avail.len();
            r.consume(k);
        }
        return Ok(Some(Line::TooLong));
    }
    Ok(Some(match String::from_utf8(buf) {
        Ok(t) => Line::Text(t),
        Err(_) => Line::NotUtf8,
    }))
}

/// Solves once, then answers observed states from stdin until it closes.
pub(super) fn serve(a: ServeArgs, progress: &StderrProgress) -> Result<(), Error> {
    let (sc, dfa, source, pmax) =
        policy_source(&a.scenario, a.policy.as_deref(), &a.solve, progress)?;
    let d = &sc.domain;
    let mut q = dfa.initial;
    // A game's table: the interventions left, as the caller last said (`None`: the count the
    // run starts with).
    let mut left: Option<u32> = None;
    report::print_json_line(&Ready {
        ready: true,
        scenario: &sc.name,
        pmax,
        dfa: q,
    })?;
    let stdin = std::io::stdin();
    let mut input = stdin.lock();
    let mut n = 0;
    while let Some(line) =
        next_line(&mut input).map_err(|e| Error::Usage(format!("cannot read stdin: {e}")))?
    {
        n += 1;
        let line = match line {
            Line::Text(t) => t,
            bad => {
                let error = match bad {
                    Line::TooLong => format!("the line is longer than {MAX_LINE} bytes"),
                    _ => "the line is not UTF-8 text".to_string(),
                };
                report::print_json_line(&LineError {
                    line: n,
                    error,
                    dfa: q,
                })?;
                continue;
            }
        };
        let text = line.split('#').next().unwrap_or("").trim();
        if text.is_empty() {
            continue;
        }
        if text == "reset" {
            q = dfa.initial;
            left = None;
            report::print_json_line(&serde_json::json!({ "line": n, "reset": true, "dfa": q }))?;
            continue;
        }
        if text == "intervened" {
            // The adversary spent one of a game's interventions: one fewer from here on.
            let reply = match source.interventions() {
                Some(top) => {
                    let k = left.unwrap_or(top).saturating_sub(1);
                    left = Some(k);
                    serde_json::json!({ "line": n, "interventions": k, "dfa": q })
                }
                None => serde_json::json!({
                    "line": n,
                    "error": "`intervened` applies to a game's policy file; this policy is the MDP's",
                    "dfa": q,
                }),
            };
            report::print_json_line(&reply)?;
            continue;
        }
        if let Some(k) = text.strip_prefix("interventions ") {
            // A game's table holds a state at several counts: the caller says how many
            // interventions the human has left (until the next `reset`).
            let reply = match (k.trim().parse::<u32>(), source.interventions()) {
                (Ok(k), Some(_)) => {
                    left = Some(k);
                    serde_json::json!({ "line": n, "interventions": k, "dfa": q })
                }
                (Err(_), _) => serde_json::json!({
                    "line": n,
                    "error": format!("`{text}`: expected `interventions N` with a count N"),
                    "dfa": q,
                }),
                (Ok(_), None) => serde_json::json!({
                    "line": n,
                    "error": "`interventions N` applies to a game's policy file; this policy is the MDP's",
                    "dfa": q,
                }),
            };
            report::print_json_line(&reply)?;
            continue;
        }
        let state = match d.parse_state(text) {
            Ok(s) => s,
            Err(e) => {
                report::print_json_line(&LineError {
                    line: n,
                    error: format!("{text:?}: {e}"),
                    dfa: q,
                })?;
                continue;
            }
        };
        // The observation happened whatever the policy knows of it: the DFA reads it.
        q = dfa.step(q, d.label_bits(&state, &sc.task.resolved));
        match source.lookup(d, &state, q, left) {
            Some(e) => {
                let action = source.action(d, &e, &state);
                let policy_action = e.action.clone().filter(|p| Some(p) != action.as_ref());
                report::print_json_line(&Answer {
                    line: n,
                    state: d.show_state(&state),
                    dfa: q,
                    action,
                    policy_action,
                    value: e.value,
                    target: e.target,
                })?;
            }
            None => {
                let why = format!(
                    "{}; send `reset` to start a new run",
                    unreachable_message(d, &state, q, a.policy.is_some())
                );
                report::print_json_line(&LineError {
                    line: n,
                    error: why,
                    dfa: q,
                })?;
            }
        }
    }
    Ok(())
}
