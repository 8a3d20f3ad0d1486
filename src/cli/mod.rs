//! # Command line
//!
//! `clap` argument definitions and the wiring from arguments to library calls. No
//! algorithm lives here: each subcommand reads its inputs, calls the library and hands
//! the result to `report`.

use std::ffi::OsString;
use std::path::PathBuf;
use std::time::{Duration, Instant};

pub mod harness;
mod serve;
mod watchdog;

use clap::{Args, Parser, Subcommand};

use crate::dfa::{Dfa, DfaLimits, Translation};
use crate::encoding::{EncodingKind, Ordering};
use crate::gen::{Family, GenParams, GridGoal};
use crate::limits::Limits;
use crate::numeric::{SolveConfig, SoundMethod, Stopping, ViMethod};
use crate::policy::PolicyTable;
use crate::report::SynthReport;
use crate::report::{self, ExploreReport, StderrProgress};
use crate::scenario::Scenario;
use crate::symbolic::SymbolicConfig;
use crate::symbolic::{DfaForm, Relation, ReorderMethod, ReorderWhen, Solver};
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
    ///
    /// Input limits: at most 64 distinct atoms; at most 4,000,000 tokens; nesting at most
    /// 1000 deep, where each operand of a chain of `&` or `|` of up to 256 operands counts
    /// as one level and a longer chain is read as a balanced tree (about log2 of its length
    /// deep). Construction limits: `--timeout`, `--max-nodes` (the construction's decision
    /// diagrams) and `--max-states` (the automaton before minimisation, default 2,000,000);
    /// each ends the run with exit status 2.
    Dfa(DfaArgs),
    /// Compute Pmax and an optimal policy (the main job).
    Synth(SynthArgs),
    /// Run the optimal policy against the human's distribution and estimate its success.
    Simulate(SimulateArgs),
    /// Look up the robot's action in an observed state.
    Policy(PolicyArgs),
    /// Answer observed states from stdin with the policy's actions, one JSON line each (the
    /// run-time loop of a robot stack: solve once, then observe, look up, act).
    Serve(serve::ServeArgs),
    /// Write the scenario in another tool's input language.
    #[command(subcommand)]
    Export(ExportCommand),
    /// Reproduce Table I: every scenario under every encoding and engine, each in a child
    /// process with time and memory limits; Markdown table, JSON, CSV and plots.
    Repro(harness::ReproArgs),
    /// Evaluate many variable orderings of one scenario and keep the best as a file.
    Sweep(harness::SweepArgs),
    /// Solve growing members of a family until the limits; table and plots against size.
    Scale(harness::ScaleArgs),
    /// Probabilistic synthesis, the stochastic game (K = 1..3, or until its values
    /// saturate) and reactive synthesis on one scenario.
    Compare(CompareArgs),
    /// Make the tables, CSV, JSON and plots of a job list's results (`--emit-jobs`), as a
    /// local run of the same command writes them.
    Collect(harness::CollectArgs),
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
    /// Symbolic engine and the DFA construction: stop when the decision diagrams hold more
    /// live nodes than this (exit status 2).
    #[arg(long, value_name = "N")]
    pub max_nodes: Option<usize>,
    /// Stop when the resident memory passes this many bytes (a number with an optional K,
    /// M, G or T suffix, powers of 1024; default: 90 % of the physical memory), with exit
    /// status 2 naming the phase; read every 50 ms. The games (`--human adversarial`,
    /// `stochastic-adversarial`) whose values do not saturate also refuse, before
    /// allocating, a K whose memory estimate passes it (default: the physical memory).
    #[arg(long, value_name = "BYTES", value_parser = parse_bytes)]
    pub max_memory: Option<u64>,
}

/// A size in bytes: digits with an optional K, M, G or T suffix (powers of 1024).
fn parse_bytes(s: &str) -> Result<u64, String> {
    let t = s.trim();
    let (digits, shift) = match t.char_indices().last() {
        Some((i, c)) if c.is_ascii_alphabetic() => {
            let shift = match c.to_ascii_uppercase() {
                'K' => 10,
                'M' => 20,
                'G' => 30,
                'T' => 40,
                _ => return Err(format!("`{s}`: the suffix must be K, M, G or T")),
            };
            (&t[..i], shift)
        }
        _ => (t, 0),
    };
    let n: u64 = digits
        .parse()
        .map_err(|_| format!("`{s}`: expected a number of bytes such as 512M or 4G"))?;
    n.checked_mul(1u64 << shift)
        .filter(|&b| b > 0)
        .ok_or_else(|| format!("`{s}`: expected a positive size below 16 EiB"))
}

impl LimitArgs {
    /// The limits, the deadline counted from now.
    ///
    /// # Errors
    /// [`Error::Usage`] for a timeout that is not a positive number.
    pub fn limits(&self) -> Result<Limits, Error> {
        let timeout = match self.timeout {
            Some(t) if !(t.is_finite() && t > 0.0) => {
                return Err(Error::Usage(format!(
                    "--timeout {t}: expected a positive number of seconds"
                )))
            }
            Some(t) => Some(Duration::from_secs_f64(t)),
            None => None,
        };
        Ok(Limits {
            timeout,
            max_states: self.max_states,
            max_nodes: self.max_nodes,
            max_memory: self.max_memory,
            cancel: watchdog::flag(self.max_memory),
            ..Limits::default()
        }
        .started())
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
    #[arg(long, short, conflicts_with = "formula_file")]
    pub formula: Option<String>,
    /// Read the formula to translate from this file (`-`: standard input), as with
    /// `--formula`.
    #[arg(long, value_name = "FILE", conflicts_with = "scenario")]
    pub formula_file: Option<PathBuf>,
    /// Write a Graphviz picture of the DFA to this file.
    #[arg(long, value_name = "FILE")]
    pub dot: Option<PathBuf>,
    /// Print the SPEC 8 JSON instead of text (`--format json`); errors too are then a JSON
    /// object (`status` `error` or `limit`, `error`, and for limits `limit` and `phase`).
    #[arg(long)]
    pub json: bool,
    /// What to print: `text`, `json` (as `--json`) or `hoa` (the Hanoi Omega-Automata
    /// format that Spot and Owl read: state-based acceptance, the accepting states in set 0,
    /// guards as labels over the atoms' numbers).
    #[arg(long, value_enum, default_value_t = DfaFormat::Text)]
    pub format: DfaFormat,
    /// Sizes only (states, accepting states, transitions), without writing the
    /// transitions out: for DFAs whose guards are too many to print (`F a1 & ... & F a16`
    /// has 3^16).
    #[arg(long)]
    pub no_transitions: bool,
    /// How to translate: progression of the whole formula, or its Boolean structure by
    /// products of minimal DFAs (the same minimal DFA either way).
    #[arg(long, value_enum, default_value_t = Translation::Compositional)]
    pub translation: Translation,
    /// `--timeout`, `--max-nodes` (the construction's decision diagrams) and
    /// `--max-states` (the automaton before minimisation).
    #[command(flatten)]
    pub limits: LimitArgs,
}

pub use crate::synth::Engine;

/// What `dfa` prints.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum DfaFormat {
    /// Readable text: sizes, then each transition with its guard.
    Text,
    /// The SPEC 8 JSON object.
    Json,
    /// HOA v1 (Spot, Owl).
    Hoa,
}

/// Encoding and ordering of the symbolic engine.
#[derive(Args, Debug, Clone)]
pub struct EncodingArgs {
    /// The state encoding. `auto` (the default without an ordering file): `class` when
    /// some objects are interchangeable (the exact quotient is smaller), else `object`
    /// when the locations form one stack, else `location`; the report says which and why.
    /// With an ordering file, the file's.
    #[arg(long, value_enum)]
    pub encoding: Option<EncodingArg>,
    /// An ordering file (`encodings/*.toml`); its encoding must match `--encoding` when
    /// both are given.
    #[arg(long, value_name = "FILE")]
    pub ordering: Option<PathBuf>,
    /// Group order, top first, such as `action,dfa,state`.
    #[arg(long, value_delimiter = ',')]
    pub groups: Option<Vec<String>>,
    /// Order inside the state group (objects, or locations; `human` for the position; a
    /// symbolic DFA's part `q0`, `q1`, ... to place its bits there).
    #[arg(long, value_delimiter = ',')]
    pub state_order: Option<Vec<String>>,
    /// Order of a symbolic DFA's parts (`q0`, `q1`, ...) inside the dfa group, top first.
    #[arg(long, value_delimiter = ',')]
    pub dfa_order: Option<Vec<String>>,
    /// Each current bit directly above its next bit (`true`) or blocks (`false`).
    #[arg(long)]
    pub interleave: Option<bool>,
    /// Bit order within a variable: `msb` or `lsb` first.
    #[arg(long)]
    pub bits: Option<String>,
    /// The symbolic engine's transition relation: `partitioned` (the enabled choices, the
    /// robot's moves, the human's moves once and the DFA's step as separate BDDs, with
    /// early quantification; Eq. 1's ADDs only when a solver needs them), `split` (the
    /// same pieces, the robot's and the human's moves never joined into one all-moves
    /// piece) or `monolithic` (one transition ADD over all actions, built at once, as the
    /// first pipeline did; for comparison).
    #[arg(long, value_enum, default_value = "partitioned")]
    pub relation: Relation,
    /// Symbolic engine: how the task's DFA enters the product. `enumerated`: the minimal
    /// DFA, state by state; `symbolic`: never enumerated, each top-level conjunct's
    /// minimal DFA in its own bits (tasks with many subgoals); `auto`: symbolic when the
    /// conjuncts' product has more than 4096 states and no policy table is needed.
    #[arg(long, value_enum, default_value = "auto")]
    pub dfa_form: DfaForm,
    /// Reorder the symbolic engine's variables: `none` (the default: the ordering's levels
    /// throughout), `once` (after the transition relation is built, before the product) or
    /// `auto` (CUDD's rule: whenever the live BDD nodes pass a threshold, first 4004, then
    /// twice what the last reordering left; checked between the build's steps and the
    /// product's and precomputation's fixpoint steps, never once states are numbered for
    /// the solve). The ADD manager takes the same order. The report gives the method, the
    /// reorderings, the nodes before and after, the time and the order reached. Default:
    /// the ordering file's `reorder`, else `none`.
    #[arg(long, value_enum)]
    pub reorder: Option<ReorderWhen>,
    /// The search `--reorder` runs: `sift` (Rudell's sifting; each current bit moves with
    /// its next copy), `group-sift` (whole meta-variables move), `window2` or `window3`
    /// (adjacent blocks permuted until a pass saves nothing), `converge` (sifting until a
    /// pass saves nothing), `exact` (the minimum over all orders of whole meta-variables, by
    /// dynamic programming; at most 10 of them). Default: the ordering file's
    /// `reorder_method`, else `sift`.
    #[arg(long, value_enum)]
    pub reorder_method: Option<ReorderMethod>,
    /// A sift direction ends once the live nodes pass this factor of the best count seen
    /// (CUDD's `maxGrowth`). Default: the ordering file's `max_growth`, else 1.2.
    #[arg(long, value_name = "FACTOR")]
    pub max_growth: Option<f64>,
    /// `--reorder auto`: the share of the run's time outside reordering that the
    /// reorderings may take together (a reordering starts only while some is left and
    /// ends, keeping the best order found, once it is used up), or `inf` for no bound
    /// (CUDD's rule alone: the same orders on any machine, at any cost). Default: the
    /// ordering file's `reorder_budget`, else 0.1.
    #[arg(long, value_name = "SHARE", value_parser = parse_budget_arg)]
    pub reorder_budget: Option<Budget>,
    /// Worker threads of the symbolic engine's BDD operations (OxiDD's parallel apply,
    /// used while the manager holds at least 2^17 live nodes; smaller diagrams are
    /// faster on one; default: the machine's cores, at most 8). `1` for single-threaded
    /// timings.
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u32).range(1..=256))]
    pub threads: Option<u32>,
}

/// `--reorder-budget`: a share, or `None` for no bound.
#[derive(Clone, Copy, Debug)]
pub struct Budget(Option<f64>);

fn parse_budget_arg(s: &str) -> Result<Budget, String> {
    let b: f64 = match s {
        "inf" | "none" => f64::INFINITY,
        _ => s
            .parse()
            .map_err(|_| format!("`{s}`: expected a number or inf"))?,
    };
    crate::encoding::parse_budget(b).map(Budget)
}

/// `--encoding`: one of the encodings, or `auto` (chosen per scenario by
/// [`crate::encoding::choose`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum EncodingArg {
    /// Chosen per scenario: `class`, `object` or `location` (see `--help`).
    Auto,
    /// Reachable states numbered breadth-first.
    Integer,
    /// One variable per object holding its location.
    Object,
    /// One variable per location holding its occupant.
    Location,
    /// One bit per location: occupied or not (all objects alike).
    Occupancy,
    /// One variable per location holding its occupant's class: the exact quotient.
    Class,
}

impl EncodingArg {
    /// The encoding named, `None` for `auto`.
    pub fn kind(self) -> Option<EncodingKind> {
        match self {
            EncodingArg::Auto => None,
            EncodingArg::Integer => Some(EncodingKind::Integer),
            EncodingArg::Object => Some(EncodingKind::Object),
            EncodingArg::Location => Some(EncodingKind::Location),
            EncodingArg::Occupancy => Some(EncodingKind::Occupancy),
            EncodingArg::Class => Some(EncodingKind::Class),
        }
    }
}

impl EncodingArgs {
    /// The symbolic engine's settings: the ordering and the relation's form.
    pub fn symbolic_config(&self) -> Result<SymbolicConfig, Error> {
        let ordering = self.ordering()?;
        let mut c = SymbolicConfig::new(ordering.encoding);
        c.auto = self.ordering.is_none() && self.encoding.and_then(EncodingArg::kind).is_none();
        c.ordering = ordering;
        c.relation = self.relation;
        c.dfa = self.dfa_form;
        let max_growth = self.max_growth.or(c.ordering.max_growth).unwrap_or(1.2);
        if !(max_growth.is_finite() && max_growth >= 1.0) {
            return Err(Error::Usage(format!(
                "--max-growth {max_growth}: expected a factor of at least 1"
            )));
        }
        let from_file = c.ordering.reorder.as_deref().map(|r| {
            use clap::ValueEnum as _;
            ReorderWhen::from_str(r, false).unwrap_or(ReorderWhen::None)
        });
        let budget = match self.reorder_budget {
            Some(b) => b.0,
            None => c
                .ordering
                .reorder_budget
                .unwrap_or(Some(crate::symbolic::REORDER_BUDGET)),
        };
        c.reorder = crate::symbolic::Reorder {
            when: self.reorder.or(from_file).unwrap_or(ReorderWhen::None),
            method: self
                .reorder_method
                .or(c.ordering.reorder_method)
                .unwrap_or(ReorderMethod::Sift),
            max_growth,
            budget,
        };
        if let Some(t) = self.threads {
            c.threads = t;
        }
        Ok(c)
    }

    /// The ordering these arguments describe: the file (or the encoding's default), then
    /// each override.
    fn ordering(&self) -> Result<Ordering, Error> {
        let mut o = match &self.ordering {
            Some(path) => {
                let text = read_input(path, "ordering file")?;
                let o = Ordering::from_toml(&text, &path.display().to_string())
                    .map_err(|e| Error::Usage(e.to_string()))?;
                if let Some(enc) = self.encoding.and_then(EncodingArg::kind) {
                    if o.encoding != enc {
                        return Err(Error::Usage(format!(
                            "{}: the ordering file is for the {} encoding but --encoding is {}",
                            path.display(),
                            o.encoding.name(),
                            enc.name()
                        )));
                    }
                }
                o
            }
            // Under `auto` a placeholder, replaced once the scenario is known.
            None => Ordering::default_for(
                self.encoding
                    .and_then(EncodingArg::kind)
                    .unwrap_or(EncodingKind::Object),
            ),
        };
        if let Some(g) = &self.groups {
            o.groups =
                Ordering::parse_groups(g, "--groups").map_err(|e| Error::Usage(e.to_string()))?;
            o.groups_default = false;
            o.source = format!("{} + --groups", o.source);
        }
        if let Some(st) = &self.state_order {
            o.state = st.clone();
            o.source = format!("{} + --state-order", o.source);
        }
        if let Some(q) = &self.dfa_order {
            o.dfa = q.clone();
            o.source = format!("{} + --dfa-order", o.source);
        }
        if let Some(i) = self.interleave {
            o.interleave = i;
        }
        match self.bits.as_deref() {
            None => {}
            Some("msb") => o.msb_first = true,
            Some("lsb") => o.msb_first = false,
            Some(other) => return Err(Error::Usage(format!("--bits {other}: use msb or lsb"))),
        }
        Ok(o)
    }
}

/// Settings of the numerical solution shared by `synth`, `simulate` and `policy`.
#[derive(Args, Debug, Clone)]
pub struct SolveArgs {
    /// The engine.
    #[arg(long, value_enum, default_value = "symbolic")]
    pub engine: Engine,
    #[command(flatten)]
    #[allow(missing_docs)]
    pub enc: EncodingArgs,
    /// Convergence threshold of value iteration.
    #[arg(long, default_value_t = 1e-6)]
    pub epsilon: f64,
    /// Stop on the relative instead of the absolute change.
    #[arg(long)]
    pub relative: bool,
    /// Iteration bound of value iteration: sweeps of each strongly connected block in a
    /// topological solve (reaching it is an error, exit status 2).
    #[arg(long, default_value_t = 1_000_000)]
    pub max_iterations: u64,
    /// The sweep of `--plain` value iteration (interval iteration always sweeps
    /// Gauss-Seidel style).
    #[arg(long, value_enum, default_value = "gauss-seidel")]
    pub method: ViMethod,
    /// Sound answers (the default): interval iteration, a lower and an upper bound on
    /// Pmax at most 2 epsilon apart that contain the exact value.
    #[arg(long, conflicts_with = "plain")]
    pub sound: bool,
    /// The plain stopping rule instead (the change between sweeps below epsilon, as PRISM
    /// and Storm do by default): no error bound, for comparisons only.
    #[arg(long)]
    pub plain: bool,
    /// How sound bounds are computed: `auto` (optimistic value iteration, policy
    /// iteration on blocks where it converges slowly), `optimistic` (the lower bound first,
    /// then a guessed upper bound proven inductive), `interval` (both bounds swept
    /// together) or `policy` (policy iteration, each policy's chain solved exactly).
    #[arg(long, value_enum, default_value = "auto")]
    pub sound_method: SoundMethod,
    /// Solve the whole undecided region at once instead of its strongly connected
    /// components in topological order.
    #[arg(long)]
    pub no_topological: bool,
    /// The symbolic engine's solver: `sparse` (states numbered, matrix in sparse rows,
    /// the explicit engine's numeric core), `hybrid` (states numbered, the matrix kept as
    /// hybrid decision diagrams and walked once per Jacobi sweep: least memory), `add`
    /// (value iteration on ADDs), or `auto` (`sparse` unless its memory estimate exceeds
    /// 1 GiB, then `hybrid`).
    #[arg(long, value_enum, default_value = "auto")]
    pub solver: Solver,
    /// Where the task is certain (Pmax = 1), choose the action that reaches it in the
    /// fewest expected steps (one more value iteration), not just one that makes progress.
    #[arg(long)]
    pub fastest: bool,
    #[command(flatten)]
    #[allow(missing_docs)]
    pub limits: LimitArgs,
}

impl SolveArgs {
    /// The whole run's settings: engine, encoding, numerics and limits (started now).
    ///
    /// # Errors
    /// [`Error::Usage`] for a malformed value or an unreadable ordering file.
    pub fn options(&self, horizon: Option<u64>) -> Result<crate::synth::Options, Error> {
        Ok(crate::synth::Options {
            engine: self.engine,
            symbolic: {
                let mut c = self.enc.symbolic_config()?;
                c.solver = self.solver;
                c
            },
            solve: self.config(horizon)?,
            limits: self.limits.limits()?,
        })
    }

    /// The numerical settings these arguments describe.
    ///
    /// # Errors
    /// [`Error::Usage`] for an epsilon outside (0, 1).
    pub fn config(&self, horizon: Option<u64>) -> Result<SolveConfig, Error> {
        if !(self.epsilon.is_finite() && self.epsilon > 0.0 && self.epsilon < 1.0) {
            return Err(Error::Usage(format!(
                "--epsilon {}: expected a number in (0, 1)",
                self.epsilon
            )));
        }
        Ok(SolveConfig {
            epsilon: self.epsilon,
            stopping: if self.relative {
                Stopping::Relative
            } else {
                Stopping::Absolute
            },
            max_iterations: self.max_iterations,
            horizon,
            method: self.method,
            sound: !self.plain,
            sound_method: self.sound_method,
            topological: !self.no_topological,
            fastest: self.fastest,
        })
    }
}

/// How the human is modelled.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum Human {
    /// The human acts by its distribution (Eq. 1): probabilistic synthesis.
    Probabilistic,
    /// The human is an adversary with a bounded number of interventions: reactive
    /// synthesis.
    Adversarial,
    /// The human acts by its distribution but may turn adversarial up to
    /// `--max-interventions` times: a stochastic game, `Pmaxmin_K` (either engine).
    StochasticAdversarial,
}

/// The reactive game's settings.
#[derive(Args, Debug, Clone)]
pub struct GameArgs {
    /// The interventions the adversarial human may make.
    #[arg(long, value_name = "K", default_value_t = 1)]
    pub max_interventions: u32,
    /// A robot action's failure outcome is the adversary's choice too.
    #[arg(long)]
    pub adversarial_failures: bool,
}

impl GameArgs {
    /// The game's settings.
    pub fn config(&self) -> crate::explicit::game::GameConfig {
        crate::explicit::game::GameConfig {
            max_interventions: self.max_interventions,
            adversarial_failures: self.adversarial_failures,
        }
    }
}

/// Arguments of `compare`.
#[derive(Args, Debug)]
pub struct CompareArgs {
    /// The scenario file.
    pub scenario: PathBuf,
    /// Print JSON.
    #[arg(long)]
    pub json: bool,
    #[command(flatten)]
    #[allow(missing_docs)]
    pub game: GameArgs,
    /// List `Pmaxmin_K` of the stochastic game for K = 0, 1, 2, ... until the game's values
    /// saturate (every larger K has the same answer, see `saturated_at` in the report), at
    /// most up to MAX (default 64), instead of K = 1..3.
    #[arg(long, value_name = "MAX", num_args = 0..=1, default_missing_value = "64")]
    pub until_saturated: Option<u32>,
    /// With `--until-saturated`: plot the bounds on `Pmaxmin_K` against K to this SVG file.
    #[arg(long, value_name = "FILE", requires = "until_saturated")]
    pub svg: Option<PathBuf>,
    #[command(flatten)]
    #[allow(missing_docs)]
    pub solve: SolveArgs,
}

/// Arguments of `synth`.
#[derive(Args, Debug)]
pub struct SynthArgs {
    /// How the human is modelled.
    #[arg(long, value_enum, default_value = "probabilistic")]
    pub human: Human,
    #[command(flatten)]
    #[allow(missing_docs)]
    pub game: GameArgs,
    /// The scenario file.
    pub scenario: PathBuf,
    /// The bounded objective: the best probability of satisfying the task within K steps.
    #[arg(long, value_name = "K")]
    pub horizon: Option<u64>,
    /// Write the policy (every product state reachable under it) to this JSON file.
    #[arg(long, value_name = "FILE")]
    pub policy: Option<PathBuf>,
    /// Print the SPEC 8 JSON report.
    #[arg(long)]
    pub json: bool,
    /// Write the variable order the run ended with (after any `--reorder`) as an ordering
    /// file whose `levels` replay it exactly (symbolic engine, `--human probabilistic`).
    #[arg(long, value_name = "FILE")]
    pub save_ordering: Option<PathBuf>,
    #[command(flatten)]
    #[allow(missing_docs)]
    pub solve: SolveArgs,
}

/// Arguments of `simulate`.
#[derive(Args, Debug)]
pub struct SimulateArgs {
    /// The scenario file.
    pub scenario: PathBuf,
    /// Number of runs.
    #[arg(long, default_value_t = 1000)]
    pub runs: u64,
    /// Seed of the random generator.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Steps after which a run counts as a failure.
    #[arg(long, default_value_t = 100_000)]
    pub max_steps: u64,
    /// Use this policy file instead of computing the optimal policy.
    #[arg(long, value_name = "FILE")]
    pub policy: Option<PathBuf>,
    /// Also draw the first run (the one this seed starts with) as a storyboard: an SVG
    /// with a panel per step (blocks, human, DFA state, action).
    #[arg(long, value_name = "FILE")]
    pub svg: Option<PathBuf>,
    /// Print JSON.
    #[arg(long)]
    pub json: bool,
    #[command(flatten)]
    #[allow(missing_docs)]
    pub solve: SolveArgs,
}

/// Arguments of `policy`.
#[derive(Args, Debug)]
pub struct PolicyArgs {
    /// The scenario file.
    pub scenario: PathBuf,
    /// The observed state: `red=top,yellow=left,blue=else[,human=near]`.
    #[arg(long)]
    pub state: String,
    /// The DFA state after the observed state's label (default: the observed state is the
    /// first of the run).
    #[arg(long, value_name = "Q", conflicts_with = "trace")]
    pub dfa: Option<usize>,
    /// A game's policy file (`--human adversarial` or `stochastic-adversarial`): the
    /// interventions the human has left (default: as many as the run starts with).
    #[arg(long, value_name = "K")]
    pub interventions: Option<u32>,
    /// A file of the states seen so far, one per line (`#` comments), the last one being
    /// the current state; its labels give the DFA state.
    #[arg(long, value_name = "FILE")]
    pub trace: Option<PathBuf>,
    /// With `--trace`: draw the trace as a storyboard (an SVG with a panel per state, the
    /// DFA state after it and the policy's action there).
    #[arg(long, value_name = "FILE", requires = "trace")]
    pub svg: Option<PathBuf>,
    /// Use this policy file instead of computing the optimal policy.
    #[arg(long, value_name = "FILE")]
    pub policy: Option<PathBuf>,
    /// Print JSON.
    #[arg(long)]
    pub json: bool,
    #[command(flatten)]
    #[allow(missing_docs)]
    pub solve: SolveArgs,
}

/// The export targets.
#[derive(Subcommand, Debug)]
pub enum ExportCommand {
    /// A PRISM model (DFA as a module, label "accept") and a properties file
    /// (`Pmax=? [ F "accept" ]`) that PRISM and Storm accept.
    Prism(ExportPrismArgs),
    /// The product MDP probsynth solves, in PRISM's explicit format (`NAME.tra`, `.sta`,
    /// `.lab`) and Storm's (`NAME.storm.tra`, `NAME.storm.lab`), with `NAME-explicit.props`.
    Explicit(ExportExplicitArgs),
}

/// Arguments of `export explicit`.
#[derive(Args, Debug)]
pub struct ExportExplicitArgs {
    /// The scenario file.
    pub scenario: PathBuf,
    /// The folder to write the files into.
    #[arg(long, short)]
    pub output: PathBuf,
    #[command(flatten)]
    #[allow(missing_docs)]
    pub limits: LimitArgs,
}

/// Arguments of `export prism`.
#[derive(Args, Debug)]
pub struct ExportPrismArgs {
    /// The scenario file.
    pub scenario: PathBuf,
    /// The encoding of the model.
    #[arg(long, value_enum, default_value = "object")]
    pub encoding: crate::export::PrismEncoding,
    /// PRISM steps per MDP step of the `object` and `location` encodings: `one` (the
    /// same states as probsynth's MDP, for timing PRISM and Storm like for like) or
    /// `three` (more states, but the human's normalising sum written once: Storm's sparse
    /// builder reads it much faster).
    #[arg(long, value_enum, default_value = "one")]
    pub steps: crate::export::PrismSteps,
    /// The folder to write `NAME-ENCODING.nm` and `NAME.props` into (with `--game`:
    /// `NAME-game.prism` and `NAME-game.props`).
    #[arg(long, short)]
    pub output: PathBuf,
    /// Write the stochastic game of `--human stochastic-adversarial` instead (PRISM-games'
    /// `smg` language, the arena enumerated; `--encoding` and `--steps` do not apply).
    #[arg(long)]
    pub game: bool,
    #[command(flatten)]
    #[allow(missing_docs)]
    pub game_args: GameArgs,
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
    let args: Vec<OsString> = args.into_iter().map(Into::into).collect();
    let command: Vec<String> = args
        .iter()
        .skip(1)
        .map(|a| a.to_string_lossy().into_owned())
        .collect();
    let cli = match Cli::try_parse_from(&args) {
        Ok(c) => c,
        Err(e) => {
            use clap::error::ErrorKind;
            if matches!(
                e.kind(),
                ErrorKind::DisplayHelp
                    | ErrorKind::DisplayVersion
                    | ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand
            ) {
                return report::print_text(&e.to_string());
            }
            return Err(Error::Usage(
                e.render()
                    .to_string()
                    .trim_start_matches("error: ")
                    .trim_end()
                    .to_string(),
            ));
        }
    };
    let progress =
        StderrProgress::new(!cli.quiet && std::io::IsTerminal::is_terminal(&std::io::stderr()));
    watchdog::enable();
    dispatch(cli, command, &progress).map_err(memory_limit)
}

/// A limit error as the run should report it: the memory limit where the watchdog raised
/// the cancel flag (the engines stop at it as at the deadline).
fn memory_limit(e: Error) -> Error {
    match watchdog::tripped() {
        Some((rss, limit)) => e.past_memory(rss, limit),
        None => e,
    }
}

fn dispatch(cli: Cli, command: Vec<String>, progress: &StderrProgress) -> Result<(), Error> {
    match cli.command {
        Command::Explore(a) => explore(a, progress),
        Command::Gen(a) => gen(a),
        Command::Dfa(a) => dfa(a),
        Command::Synth(a) => synth(a, progress),
        Command::Simulate(a) => simulate(a, progress),
        Command::Policy(a) => policy(a, progress),
        Command::Serve(a) => serve::serve(a, progress),
        Command::Export(ExportCommand::Prism(a)) => export_prism(a, progress),
        Command::Export(ExportCommand::Explicit(a)) => export_explicit(a, progress),
        Command::Repro(a) => print_outcome(harness::repro(a, &runner(cli.quiet, command))?),
        Command::Sweep(a) => print_outcome(harness::sweep(a, &runner(cli.quiet, command))?),
        Command::Scale(a) => print_outcome(harness::scale(a, &runner(cli.quiet, command))?),
        Command::Collect(a) => print_outcome(harness::collect(a, &runner(cli.quiet, command))?),
        Command::Compare(a) => compare(a, progress),
    }
}

fn runner(quiet: bool, command: Vec<String>) -> harness::Runner {
    // The command line as the harness keeps it for `collect`: without the global flag.
    let command = command
        .into_iter()
        .filter(|a| a != "--quiet" && a != "-q")
        .collect();
    harness::Runner::this_binary(quiet, command)
}

fn print_outcome(o: harness::Outcome) -> Result<(), Error> {
    report::print_text(&o.text)
}

fn explore(a: ExploreArgs, progress: &StderrProgress) -> Result<(), Error> {
    let sc = scenario::load(&a.scenario)?;
    let limits = a.limits.limits()?;
    let t0 = Instant::now();
    let mdp = explicit::explore(&sc.domain, &limits, progress)?;
    let r = ExploreReport::of(&sc.name, &mdp, t0.elapsed().as_secs_f64());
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

impl GenArgs {
    /// The family member these arguments describe.
    pub fn params(&self) -> GenParams {
        GenParams {
            family: self.family,
            blocks: self.blocks,
            rows: self.rows,
            cols: self.cols,
            goal: self.goal,
            success: self.success,
            noop: self.noop,
        }
    }
}

fn gen(a: GenArgs) -> Result<(), Error> {
    let text = crate::gen::generate(&a.params()).map_err(Error::Usage)?;
    // Check what we write with the same reader users will use.
    scenario::parse_str(&text, "generated scenario", "generated")?;
    match a.output {
        Some(path) => report::write_file(&path, &text),
        None => report::print_text(&text),
    }
}

fn dfa(a: DfaArgs) -> Result<(), Error> {
    let json = a.json || a.format == DfaFormat::Json;
    match dfa_run(&a, json) {
        Ok(()) => Ok(()),
        Err(e) if json => {
            let e = memory_limit(e);
            // As the solving commands do: a JSON object for the error, then its status.
            let mut v = serde_json::json!({
                "status": if e.limit().is_some() { "limit" } else { "error" },
                "error": e.to_string(),
            });
            if let Some((limit, phase)) = e.limit() {
                v["limit"] = limit.into();
                v["phase"] = phase.into();
            }
            report::print_json(&v)?;
            Err(e)
        }
        Err(e) => Err(e),
    }
}

fn dfa_run(a: &DfaArgs, json: bool) -> Result<(), Error> {
    if a.no_transitions && (a.format == DfaFormat::Hoa || a.dot.is_some()) {
        return Err(Error::Usage(
            "--no-transitions prints sizes only; --format hoa and --dot need the transitions"
                .into(),
        ));
    }
    if json && a.format == DfaFormat::Hoa {
        return Err(Error::Usage("--json and --format hoa: choose one".into()));
    }
    let formula = match (&a.scenario, &a.formula, &a.formula_file) {
        (_, Some(f), _) => ltlf::parse_formula(f)?,
        (_, None, Some(path)) => ltlf::parse_formula(&read_formula_file(path)?)?,
        (Some(path), None, None) => scenario::load(path)?.task.formula,
        (None, None, None) => {
            return Err(Error::Usage(
                "give a scenario file, --formula or --formula-file".into(),
            ))
        }
    };
    let t0 = Instant::now();
    let mut limits = crate::dfa::DfaLimits::of(&a.limits.limits()?);
    if let Some(n) = a.limits.max_states {
        limits.max_states = n;
    }
    limits.method = a.translation;
    let t = crate::dfa::Translated::new(&formula, &limits)?;
    let secs = t0.elapsed().as_secs_f64();
    let shown = formula.to_string();
    if a.no_transitions {
        return if json {
            report::print_json(&report::dfa_sizes_json(&t, &shown, secs))
        } else {
            report::print_text(&report::dfa_sizes_text(&t, &shown, secs))
        };
    }
    let t1 = Instant::now();
    let d = t.into_dfa(&limits)?;
    if let Some(path) = &a.dot {
        report::write_file(path, &report::dfa_dot(&d, &shown))?;
    }
    match (json, a.format) {
        (true, _) => {
            let mut j = report::dfa_json(&d, &shown, secs, 0.0);
            j.output_s = t1.elapsed().as_secs_f64();
            report::print_json(&j)
        }
        (false, DfaFormat::Hoa) => report::print_text(&report::dfa_hoa(&d, &shown)),
        (false, _) => {
            let text = report::dfa_text(&d, &shown, secs, t1.elapsed().as_secs_f64());
            report::print_text(&text)
        }
    }
}

/// A formula file's text (`-`: standard input).
fn read_formula_file(path: &std::path::Path) -> Result<String, Error> {
    if path.as_os_str() == "-" {
        let mut s = String::new();
        std::io::Read::read_to_string(&mut std::io::stdin(), &mut s)
            .map_err(|e| Error::Usage(format!("cannot read the formula from stdin: {e}")))?;
        Ok(s)
    } else {
        read_input(path, "formula file")
    }
}

fn read_input(path: &std::path::Path, what: &str) -> Result<String, Error> {
    std::fs::read_to_string(path)
        .map_err(|e| Error::Usage(format!("cannot read {what} {}: {e}", path.display())))
}

use crate::synth::Solved;

/// Reads the scenario and solves it (see [`crate::synth::synthesize`]).
fn solve_scenario(
    path: &std::path::Path,
    args: &SolveArgs,
    horizon: Option<u64>,
    want_table: bool,
    progress: &StderrProgress,
) -> Result<Solved, Error> {
    let o = args.options(horizon)?;
    let t0 = Instant::now();
    let sc = scenario::load(path)?;
    crate::synth::synthesize(sc, &o, want_table, t0.elapsed().as_secs_f64(), progress)
}

/// A game of the library: [`crate::synth::reactive`] or [`crate::synth::stochastic`].
type GameRun = fn(
    &Scenario,
    &crate::synth::Options,
    crate::explicit::game::GameConfig,
    bool,
    f64,
    &dyn crate::progress::Progress,
) -> Result<(SynthReport, Option<PolicyTable>), Error>;

/// Reads the scenario and plays a game on it: `run` is [`crate::synth::reactive`] or
/// [`crate::synth::stochastic`].
fn game(
    run: GameRun,
    path: &std::path::Path,
    args: &SolveArgs,
    game: &GameArgs,
    want_table: bool,
    progress: &StderrProgress,
) -> Result<(SynthReport, Option<PolicyTable>), Error> {
    let o = args.options(None)?;
    let t0 = Instant::now();
    let sc = scenario::load(path)?;
    let parse = t0.elapsed().as_secs_f64();
    run(&sc, &o, game.config(), want_table, parse, progress)
}

fn synth(a: SynthArgs, progress: &StderrProgress) -> Result<(), Error> {
    if a.save_ordering.is_some()
        && (a.human != Human::Probabilistic || a.solve.engine != Engine::Symbolic)
    {
        return Err(Error::Usage(
            "--save-ordering writes the symbolic engine's variable order of --human probabilistic; drop it or use --engine symbolic".into(),
        ));
    }
    if a.human != Human::Probabilistic {
        if a.horizon.is_some() {
            return Err(Error::Usage(
                "--horizon applies to --human probabilistic only (the games are solved for the unbounded objective); drop --horizon".into(),
            ));
        }
        let run: GameRun = if a.human == Human::Adversarial {
            crate::synth::reactive
        } else {
            crate::synth::stochastic
        };
        let (report, table) = match game(
            run,
            &a.scenario,
            &a.solve,
            &a.game,
            a.policy.is_some(),
            progress,
        ) {
            Ok(x) => x,
            Err(e) => return Err(limit_json(a.json, &a.scenario, &a.solve, e)?),
        };
        if let (Some(path), Some(t)) = (&a.policy, &table) {
            let text = serde_json::to_string_pretty(t).map_err(|e| Error::Output {
                path: path.display().to_string(),
                message: e.to_string(),
            })?;
            report::write_file(path, &(text + "\n"))?;
        }
        return if a.json {
            report::print_json(&report)
        } else {
            report::print_text(&report::synth_text(&report))
        };
    }
    if a.horizon.is_some() && a.policy.is_some() {
        return Err(Error::Usage(
            "--policy with --horizon: the best bounded policy depends on the steps left, so there is no stationary policy to write; drop one of them".into(),
        ));
    }
    let solved = match solve_scenario(
        &a.scenario,
        &a.solve,
        a.horizon,
        a.policy.is_some(),
        progress,
    ) {
        Ok(s) => s,
        Err(e) => return Err(limit_json(a.json, &a.scenario, &a.solve, e)?),
    };
    if let (Some(path), Some(t)) = (&a.policy, &solved.table) {
        let text = serde_json::to_string_pretty(t).map_err(|e| Error::Output {
            path: path.display().to_string(),
            message: e.to_string(),
        })?;
        report::write_file(path, &(text + "\n"))?;
    }
    if let (Some(path), Some(sol)) = (&a.save_ordering, &solved.symbolic) {
        let description = format!(
            "the levels {} ended with on {} ({}{})",
            env!("CARGO_PKG_NAME"),
            solved.report.scenario,
            solved.report.ordering.as_deref().unwrap_or("default"),
            sol.mdp
                .reordering()
                .map(|r| format!(
                    ", then {} reordering{} by {}",
                    r.runs,
                    if r.runs == 1 { "" } else { "s" },
                    r.method.name()
                ))
                .unwrap_or_default()
        );
        let text = crate::encoding::Ordering::levels_file(
            sol.mdp.encoding,
            &sol.mdp.level_names(),
            &description,
        );
        report::write_file(path, &text)?;
    }
    if a.json {
        report::print_json(&solved.report)
    } else {
        report::print_text(&report::synth_text(&solved.report))
    }
}

fn load_table(path: &std::path::Path, sc: &Scenario, dfa: &Dfa) -> Result<PolicyTable, Error> {
    let t = PolicyTable::from_json(&read_input(path, "policy file")?)
        .map_err(|e| Error::Usage(format!("{}: {e}", path.display())))?;
    t.check_matches(&sc.domain, dfa)
        .map_err(|e| Error::Usage(format!("{}: {e}", path.display())))?;
    Ok(t)
}

fn simulate(a: SimulateArgs, progress: &StderrProgress) -> Result<(), Error> {
    if a.runs == 0 {
        return Err(Error::Usage("--runs 0: give at least one run".into()));
    }
    let (sc, dfa, table, pmax) = match &a.policy {
        Some(path) => {
            let sc = scenario::load(&a.scenario)?;
            let dfa = Dfa::from_formula(&sc.task.formula, &DfaLimits::default())?;
            let t = load_table(path, &sc, &dfa)?;
            let p = t.pmax;
            (sc, dfa, t, p)
        }
        None => {
            let s = solve_scenario(&a.scenario, &a.solve, None, true, progress)?;
            let p = s.report.pmax;
            (
                s.scenario,
                s.dfa.ok_or_else(|| {
                    Error::Usage("simulate needs the enumerated DFA (--dfa-form enumerated)".into())
                })?,
                s.table.expect("unbounded objective has a policy"),
                p,
            )
        }
    };
    let out = crate::simulate::simulate(
        &sc.domain,
        &sc.task.resolved,
        &dfa,
        &table,
        crate::simulate::Runs {
            runs: a.runs,
            seed: a.seed,
            max_steps: a.max_steps,
        },
        progress,
    )
    .map_err(Error::Usage)?;
    if let Some(path) = &a.svg {
        let t = crate::simulate::trace(
            &sc.domain,
            &sc.task.resolved,
            &dfa,
            &table,
            a.seed,
            a.max_steps,
        )
        .map_err(Error::Usage)?;
        let ending = match t.end {
            crate::simulate::End::Success => "the task is satisfied".to_string(),
            crate::simulate::End::Failure => "the task can no longer be satisfied".to_string(),
            crate::simulate::End::Unfinished => format!("stopped after {} steps", a.max_steps),
        };
        let panels: Vec<report::storyboard::Panel> = t
            .steps
            .into_iter()
            .map(|s| report::storyboard::Panel {
                state: s.state,
                dfa: s.dfa,
                action: s.action,
                value: s.value,
            })
            .collect();
        let title = format!(
            "{}: the first run of seed {} (Pmax = {pmax:.4})",
            sc.name, a.seed
        );
        write_storyboard(path, &sc, &dfa, &title, &ending, panels)?;
    }
    if a.json {
        report::print_json(&out)
    } else {
        report::print_text(&report::simulation_text(&out, Some(pmax)))
    }
}

/// The most panels a storyboard draws: a longer run shows its first steps and its last.
const MAX_PANELS: usize = 64;

fn write_storyboard(
    path: &std::path::Path,
    sc: &Scenario,
    dfa: &Dfa,
    title: &str,
    ending: &str,
    mut panels: Vec<report::storyboard::Panel>,
) -> Result<(), Error> {
    let mut title = title.to_string();
    if panels.len() > MAX_PANELS {
        let n = panels.len();
        let last = panels.pop().expect("non-empty");
        panels.truncate(MAX_PANELS - 1);
        panels.push(last);
        title = format!("{title}; steps {}..{} not drawn", MAX_PANELS - 1, n - 2);
    }
    let sheet = report::storyboard::Sheet {
        title: &title,
        ending,
        accepting: &dfa.accepting,
    };
    report::write_file(
        path,
        &report::storyboard::storyboard_svg(&sc.domain, &sheet, &panels),
    )
}

fn policy(a: PolicyArgs, progress: &StderrProgress) -> Result<(), Error> {
    let (sc, dfa, source, _) =
        serve::policy_source(&a.scenario, a.policy.as_deref(), &a.solve, progress)?;
    let d = &sc.domain;
    let state = d
        .parse_state(&a.state)
        .map_err(|e| Error::Usage(format!("--state {:?}: {e}", a.state)))?;
    let q = match (&a.dfa, &a.trace) {
        (Some(q), _) => {
            if *q >= dfa.num_states() {
                return Err(Error::Usage(format!(
                    "--dfa {q}: the task's DFA has states 0..{}",
                    dfa.num_states() - 1
                )));
            }
            *q
        }
        (None, Some(path)) => {
            let text = read_input(path, "trace file")?;
            let mut trace = Vec::new();
            for (i, line) in text.lines().enumerate() {
                let l = line.split('#').next().unwrap_or("").trim();
                if l.is_empty() {
                    continue;
                }
                trace.push(
                    d.parse_state(l)
                        .map_err(|e| Error::Usage(format!("{}:{}: {e}", path.display(), i + 1)))?,
                );
            }
            if trace.last() != Some(&state) {
                trace.push(state.clone());
            }
            if let Some(svg) = &a.svg {
                let mut q = dfa.initial;
                let panels: Vec<report::storyboard::Panel> = trace
                    .iter()
                    .map(|s| {
                        q = dfa.step(q, d.label_bits(s, &sc.task.resolved));
                        let e = source.lookup(d, s, q, a.interventions);
                        report::storyboard::Panel {
                            state: s.clone(),
                            dfa: q,
                            action: e.as_ref().map(|e| {
                                source
                                    .action(d, e, s)
                                    .unwrap_or_else(|| "none (the task is satisfied)".into())
                            }),
                            value: e.map(|e| e.value),
                        }
                    })
                    .collect();
                let title = format!("{}: the trace {}", sc.name, path.display());
                write_storyboard(svg, &sc, &dfa, &title, "not reachable", panels)?;
            }
            crate::policy::dfa_after(d, &dfa, &sc.task.resolved, &trace)
        }
        (None, None) => {
            crate::policy::dfa_after(d, &dfa, &sc.task.resolved, std::slice::from_ref(&state))
        }
    };
    if a.interventions.is_some() && source.interventions().is_none() {
        return Err(Error::Usage(
            "--interventions applies to a game's policy file (--human adversarial or stochastic-adversarial); this policy is the MDP's".into(),
        ));
    }
    let e = source
        .lookup(d, &state, q, a.interventions)
        .ok_or_else(|| {
            Error::Usage(crate::synth::unreachable_message(
                d,
                &state,
                q,
                a.policy.is_some(),
            ))
        })?;
    // A quotient table holds abstract actions (`pick_from(l)`): say the concrete one.
    let concrete = source.action(d, &e, &state);
    if a.json {
        let mut v = serde_json::to_value(&e).map_err(|err| Error::Output {
            path: "stdout".into(),
            message: err.to_string(),
        })?;
        if concrete != e.action {
            v["policy_action"] = serde_json::json!(e.action);
            v["action"] = serde_json::json!(concrete);
        }
        report::print_json(&v)
    } else {
        let act = match (&concrete, &e.action) {
            (Some(x), Some(p)) if x != p => format!("{x} (the policy's {p})"),
            (Some(x), _) => x.clone(),
            (None, Some(p)) => format!("{p} (no concrete action in this state)"),
            (None, None) => "none (the task is satisfied)".into(),
        };
        report::print_text(&format!(
            "action: {act}\nvalue: {:.9}\nDFA state: {q}\n",
            e.value
        ))
    }
}

fn export_prism(a: ExportPrismArgs, progress: &StderrProgress) -> Result<(), Error> {
    use crate::export::PrismEncoding;
    use crate::progress::Progress as _;
    let sc = scenario::load(&a.scenario)?;
    let dfa = Dfa::from_formula(&sc.task.formula, &DfaLimits::default())?;
    if a.game {
        let cfg = a.game_args.config();
        let arena = explicit::sgame::build_arena(
            &sc.domain,
            &sc.task.resolved,
            &dfa,
            cfg,
            &Limits::default(),
            progress,
        )?;
        let model = a.output.join(format!("{}-game.prism", sc.name));
        let props = a.output.join(format!("{}-game.props", sc.name));
        progress.phase(&format!("export {}", model.display()));
        report::write_with(&model, &mut |out| {
            crate::export::write_prism_game(&sc, &arena, cfg, out, progress)
        })?;
        progress.finish();
        report::write_file(&props, crate::export::GAME_PROPERTIES)?;
        return report::print_text(&format!(
            "wrote {} ({} nodes) and {}\n",
            model.display(),
            arena.nodes.len(),
            props.display()
        ));
    }
    let mdp = match a.encoding {
        PrismEncoding::Integer => {
            Some(explicit::explore(&sc.domain, &Limits::default(), progress)?)
        }
        _ => None,
    };
    let source = match &mdp {
        Some(m) => crate::export::PrismModel::Integer(m),
        None => crate::export::PrismModel::Schema(a.encoding, a.steps),
    };
    let enc = format!("{:?}", a.encoding).to_lowercase();
    let model = a.output.join(format!("{}-{enc}.nm", sc.name));
    let props = a.output.join(format!("{}.props", sc.name));
    progress.phase(&format!("export {}", model.display()));
    report::write_with(&model, &mut |out| {
        crate::export::write_prism(&sc, &dfa, source, out, progress)
    })?;
    progress.finish();
    report::write_file(&props, crate::export::PRISM_PROPERTIES)?;
    report::print_text(&format!(
        "wrote {} and {}\n",
        model.display(),
        props.display()
    ))
}

fn export_explicit(a: ExportExplicitArgs, progress: &StderrProgress) -> Result<(), Error> {
    use crate::progress::Progress as _;
    let limits = a.limits.limits()?;
    let sc = scenario::load(&a.scenario)?;
    let dfa = Dfa::from_formula(&sc.task.formula, &crate::dfa::DfaLimits::of(&limits))?;
    let mdp = explicit::explore(&sc.domain, &limits, progress)?;
    let letters = explicit::letters(&sc.domain, &mdp, &sc.task.resolved);
    let product = explicit::product_states(&mdp, &letters, &dfa, &limits, progress)?;
    let model = crate::export::ExplicitModel {
        domain: &sc.domain,
        mdp: &mdp,
        letters: &letters,
        product: &product,
    };
    let name = &sc.name;
    for file in crate::export::ExplicitFile::ALL {
        let path = a.output.join(file.name(name));
        progress.phase(&format!("export {}", path.display()));
        report::write_with(&path, &mut |out| model.write(file, out, progress))?;
        progress.finish();
    }
    report::print_text(&format!("wrote {} product states to {}/{name}.{{tra,sta,lab,storm.tra,storm.lab}} and {name}-explicit.props\n", product.num_states(), a.output.display()))
}

/// With `--json`, a limit still gives a report that says which limit ended the run; the
/// error is handed back for the exit status.
fn limit_json(
    json: bool,
    scenario: &std::path::Path,
    solve: &SolveArgs,
    e: Error,
) -> Result<Error, Error> {
    let e = memory_limit(e);
    if let (true, Some((limit, phase))) = (json, e.limit()) {
        let v = serde_json::json!({
            "scenario": scenario.display().to_string(),
            "engine": format!("{:?}", solve.engine).to_lowercase(),
            "status": "limit",
            "limit": limit,
            "phase": phase,
            "message": e.to_string(),
        });
        report::print_json(&v)?;
    }
    Ok(e)
}

fn compare(a: CompareArgs, progress: &StderrProgress) -> Result<(), Error> {
    let prob = solve_scenario(&a.scenario, &a.solve, None, false, progress)?;
    let (react, _) = game(
        crate::synth::reactive,
        &a.scenario,
        &a.solve,
        &a.game,
        false,
        progress,
    )?;
    let p = prob.report.pmax;
    let real = react.realizable.unwrap_or(false);
    let k = a.game.max_interventions;
    let verdict = if !real && p > 0.0 {
        format!("reactive synthesis finds no strategy that guarantees the task against {k} intervention(s), yet the probabilistic policy succeeds with probability {p:.4} against the human model (the paper's Fig. 7 situation: a robot that relies on a cooperative human)")
    } else if real && p < 1.0 - 1e-9 {
        format!("the robot can guarantee the task against {k} adversarial intervention(s), although against the human model it succeeds only with {p:.4}: the model's human may act more than {k} times, and robot actions fail by chance, where the reactive game's succeed unless the adversary fails them")
    } else if real {
        format!("both agree: the task is guaranteed against {k} intervention(s) and has probability {p:.4} against the human model")
    } else {
        "neither finds a way: Pmax is 0 and no strategy wins".to_string()
    };
    // The stochastic game between the two: the model's human, adversarial up to K times
    // (K = 1..3, or K = 0, 1, ... until saturated, on the engine and solver chosen).
    let o = a.solve.options(None)?;
    let sc = scenario::load(&a.scenario)?;
    let mut games: Vec<(u32, [f64; 2], Option<u64>)> = Vec::new();
    let ks: Box<dyn Iterator<Item = u32>> = match a.until_saturated {
        Some(max) => Box::new(0..=max),
        None => Box::new(1..=3),
    };
    for kk in ks {
        let g = GameArgs {
            max_interventions: kk,
            adversarial_failures: a.game.adversarial_failures,
        };
        let (r, _) = crate::synth::stochastic(&sc, &o, g.config(), false, 0.0, progress)?;
        games.push((
            kk,
            r.pmax_bounds.unwrap_or([r.pmax, r.pmax]),
            r.saturated_at,
        ));
        if a.until_saturated.is_some() && r.saturated_at.is_some_and(|s| s <= u64::from(kk)) {
            break;
        }
    }
    // Where the stochastic game's answer stops changing, as the last run saw it.
    let game_saturated = games.last().and_then(|g| g.2);
    if let Some(path) = &a.svg {
        let lower: Vec<(f64, f64)> = games.iter().map(|g| (f64::from(g.0), g.1[0])).collect();
        let upper: Vec<(f64, f64)> = games.iter().map(|g| (f64::from(g.0), g.1[1])).collect();
        report::harness::plot_steps_svg(
            path,
            &format!("{}: Pmaxmin_K against K", sc.name),
            "K (adversarial interventions)",
            "Pmaxmin_K",
            &[("lower bound", lower), ("upper bound", upper)],
        )?;
    }
    let one = games.iter().find(|g| g.0 == 1).map_or([p, p], |g| g.1);
    let game_verdict = if p - one[1] > 1e-6 {
        format!(
            "one adversarial step costs the robot {:.4} (Pmax {p:.4}, Pmaxmin_1 <= {:.4})",
            p - one[1],
            one[1]
        )
    } else {
        format!(
            "one adversarial step costs nothing measurable (Pmaxmin_1 >= {:.4})",
            one[0]
        )
    };
    let saturation = match (game_saturated, a.until_saturated) {
        (Some(s), _) => format!("; Pmaxmin_K is the same for every K >= {s}"),
        (None, Some(max)) => {
            format!("; the stochastic game's values had not saturated by K = {max}")
        }
        (None, None) => String::new(),
    };
    let verdict = format!("{verdict}; {game_verdict}{saturation}");
    if a.json {
        let v = serde_json::json!({
            "scenario": prob.report.scenario,
            "pmax": p,
            "probabilistic_first_action": prob.report.initial_action,
            "max_interventions": k,
            "realizable": real,
            "winning_states": react.winning_states,
            "game_states": react.product_states,
            "reactive_first_action": react.initial_action,
            "reactive_saturated_at": react.saturated_at,
            "pmaxmin": games.iter().map(|(kk, b, s)| serde_json::json!({"k": kk, "bounds": b, "saturated_at": s})).collect::<Vec<_>>(),
            "pmaxmin_saturated_at": game_saturated,
            "verdict": verdict,
        });
        report::print_json(&v)
    } else {
        let rows: String = games
            .iter()
            .map(|(kk, b, s)| {
                format!(
                    "  Pmaxmin_{kk} in [{:.6}, {:.6}]{}\n",
                    b[0],
                    b[1],
                    s.map(|s| format!(" (the same for every K >= {s})"))
                        .unwrap_or_default()
                )
            })
            .collect();
        report::print_text(&format!(
            "probabilistic synthesis: Pmax = {p:.6}, first action {}\nstochastic game (the model's human, adversarial up to K times{}):\n{rows}reactive synthesis (at most {k} interventions): {}, the robot wins from {} of {} game states, first action {}{}\n{verdict}\n",
            prob.report.initial_action.as_deref().unwrap_or("none"),
            if a.game.adversarial_failures { ", failures too" } else { "" },
            if real { "realizable" } else { "not realizable" },
            react.winning_states.unwrap_or(0),
            react.product_states,
            react.initial_action.as_deref().unwrap_or("none"),
            react
                .saturated_at
                .map(|s| format!(" (the same answer for every K >= {s})"))
                .unwrap_or_default(),
        ))
    }
}
