//! # Command line
//!
//! `clap` argument definitions and the wiring from arguments to library calls. No
//! algorithm lives here: each subcommand reads its inputs, calls the library and hands
//! the result to `report`.

use std::ffi::OsString;
use std::path::PathBuf;
use std::time::{Duration, Instant};

use clap::{Args, Parser, Subcommand};

use crate::config::Limits;
use crate::gen::{Family, GenParams, GridGoal};
use crate::report::{self, ExploreReport, StderrProgress};
use crate::dfa::{Dfa, DfaLimits};
use crate::{explicit, ltlf, scenario, Error};

/// probsynth: probabilistic synthesis for robot manipulation domains.
#[derive(Parser, Debug)]
#[command(name = "probsynth", version, about, long_about = None)]
pub struct Cli {
    /// No progress on stderr.
    #[arg(long, short, global = true)]
    pub quiet: bool,
    /// What to do.
    #[command(subcommand)]
    pub command: Command,
}

/// The subcommands.
#[derive(Subcommand, Debug)]
pub enum Command {
    /// Enumerate the reachable MDP of a scenario (explicit engine) and report its size.
    Explore(ExploreArgs),
    /// Write a scenario file of a scalable family.
    Gen(GenArgs),
    /// Translate a task (of a scenario, or given with --formula) into its minimal DFA.
    Dfa(DfaArgs),
}

/// Limits shared by the commands that build models.
#[derive(Args, Debug, Clone, Default)]
pub struct LimitArgs {
    /// Stop after this many seconds (exit status 2).
    #[arg(long, value_name = "S")]
    pub timeout: Option<f64>,
    /// Explicit engine: stop when more states than this are found (exit status 2).
    #[arg(long, value_name = "N")]
    pub max_states: Option<usize>,
}

impl LimitArgs {
    fn limits(&self) -> Result<Limits, Error> {
        let timeout = match self.timeout {
            Some(t) if !(t.is_finite() && t > 0.0) => {
                return Err(Error::Usage(format!("--timeout {t}: expected a positive number of seconds")))
            }
            Some(t) => Some(Duration::from_secs_f64(t)),
            None => None,
        };
        Ok(Limits { timeout, max_states: self.max_states, ..Limits::default() }.started())
    }
}

/// Arguments of `explore`.
#[derive(Args, Debug)]
pub struct ExploreArgs {
    /// The scenario file.
    pub scenario: PathBuf,
    /// Print the SPEC 8 JSON figures.
    #[arg(long)]
    pub json: bool,
    /// Print the first N states with every action's distribution.
    #[arg(long, value_name = "N")]
    pub dump: Option<usize>,
    #[command(flatten)]
    #[allow(missing_docs)]
    pub limits: LimitArgs,
}

/// Arguments of `dfa`.
#[derive(Args, Debug)]
pub struct DfaArgs {
    /// A scenario file whose task to translate.
    #[arg(conflicts_with = "formula")]
    pub scenario: Option<PathBuf>,
    /// An LTLf formula to translate instead of a scenario's task.
    #[arg(long, short)]
    pub formula: Option<String>,
    /// Write a Graphviz picture of the DFA to this file.
    #[arg(long, value_name = "FILE")]
    pub dot: Option<PathBuf>,
    /// Print the SPEC 8 JSON instead of text.
    #[arg(long)]
    pub json: bool,
}

/// Arguments of `gen`.
#[derive(Args, Debug)]
pub struct GenArgs {
    /// The family.
    #[arg(value_enum)]
    pub family: Family,
    /// Number of blocks.
    #[arg(long, short = 'n')]
    pub blocks: usize,
    /// Grid rows (grid family).
    #[arg(long)]
    pub rows: Option<usize>,
    /// Grid columns (grid family).
    #[arg(long)]
    pub cols: Option<usize>,
    /// Grid goal (grid family).
    #[arg(long, value_enum, default_value = "diagonal")]
    pub goal: GridGoal,
    /// Robot success probability.
    #[arg(long, default_value_t = 0.9)]
    pub success: f64,
    /// Human noop probability.
    #[arg(long, default_value_t = 0.4)]
    pub noop: f64,
    /// Write to this file instead of stdout.
    #[arg(long, short)]
    pub output: Option<PathBuf>,
}

/// Parses the arguments and runs the command.
///
/// # Errors
/// Any [`Error`] of the command; a malformed command line is an [`Error::Usage`] carrying
/// clap's message (help and version requests print and return `Ok`).
pub fn run<I, T>(args: I) -> Result<(), Error>
where
    I: IntoIterator<Item = T>,
    T: Into<OsString> + Clone,
{
    let cli = match Cli::try_parse_from(args) {
        Ok(c) => c,
        Err(e) => {
            use clap::error::ErrorKind;
            if matches!(e.kind(), ErrorKind::DisplayHelp | ErrorKind::DisplayVersion | ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand) {
                return report::print_text(&e.to_string());
            }
            return Err(Error::Usage(e.render().to_string().trim_start_matches("error: ").trim_end().to_string()));
        }
    };
    let progress = StderrProgress::new(!cli.quiet && std::io::IsTerminal::is_terminal(&std::io::stderr()));
    match cli.command {
        Command::Explore(a) => explore(a, &progress),
        Command::Gen(a) => gen(a),
        Command::Dfa(a) => dfa(a),
    }
}

fn explore(a: ExploreArgs, progress: &StderrProgress) -> Result<(), Error> {
    let sc = scenario::load(&a.scenario)?;
    let limits = a.limits.limits()?;
    let t0 = Instant::now();
    let mdp = explicit::explore(&sc.domain, &limits, progress)?;
    let r = ExploreReport {
        scenario: sc.name.clone(),
        mdp_states: mdp.num_states() as u64,
        state_action_pairs: mdp.num_choices() as u64,
        transitions: mdp.num_transitions() as u64,
        time_s: t0.elapsed().as_secs_f64(),
    };
    if a.json {
        report::print_json(&r)?;
    } else {
        report::print_text(&report::explore_text(&r))?;
    }
    if let Some(n) = a.dump {
        report::print_text(&report::dump_states(&sc.domain, &mdp, n))?;
    }
    Ok(())
}

fn gen(a: GenArgs) -> Result<(), Error> {
    let p = GenParams { family: a.family, blocks: a.blocks, rows: a.rows, cols: a.cols, goal: a.goal, success: a.success, noop: a.noop };
    let text = crate::gen::generate(&p).map_err(Error::Usage)?;
    // Check what we write with the same reader users will use.
    scenario::parse_str(&text, "generated scenario", "generated")?;
    match a.output {
        Some(path) => report::write_file(&path, &text),
        None => report::print_text(&text),
    }
}

fn dfa(a: DfaArgs) -> Result<(), Error> {
    let formula = match (&a.scenario, &a.formula) {
        (_, Some(f)) => ltlf::parse_formula(f)?,
        (Some(path), None) => scenario::load(path)?.task.formula,
        (None, None) => return Err(Error::Usage("give a scenario file or --formula".into())),
    };
    let t0 = Instant::now();
    let d = Dfa::from_formula(&formula, &DfaLimits::default())?;
    let secs = t0.elapsed().as_secs_f64();
    let shown = formula.to_string();
    if let Some(path) = &a.dot {
        report::write_file(path, &report::dfa_dot(&d, &shown))?;
    }
    if a.json {
        report::print_json(&report::dfa_json(&d, &shown, secs))
    } else {
        report::print_text(&report::dfa_text(&d, &shown, secs))
    }
}
