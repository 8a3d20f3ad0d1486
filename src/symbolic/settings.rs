//! Settings only the symbolic engine reads: its solver, the relation's form, the DFA's
//! form in the product and when it reorders its variables.

pub use crate::dd::ReorderMethod;

/// Which solver the symbolic engine runs on the undecided states.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, clap::ValueEnum)]
#[serde(rename_all = "kebab-case")]
pub enum Solver {
    /// `sparse` unless its memory estimate exceeds 1 GiB, then `hybrid`.
    Auto,
    /// Value iteration on ADDs (the MTBDD engine; for ordering research).
    Add,
    /// The undecided states numbered by an ODD, the matrix read into sparse rows and
    /// solved by the numeric core (the explicit engine's code).
    Sparse,
    /// The undecided states numbered by an ODD, the matrix converted into hybrid decision
    /// diagrams and walked once per sweep (Jacobi inside a part, Gauss-Seidel between
    /// parts): no rows are stored, only the diagrams and vectors.
    Hybrid,
}

impl Solver {
    /// The name used in reports.
    pub fn name(self) -> &'static str {
        match self {
            Solver::Auto => "auto",
            Solver::Add => "add",
            Solver::Sparse => "sparse",
            Solver::Hybrid => "hybrid",
        }
    }
}

/// How the symbolic engine keeps the qualitative transition relation (reachability, the
/// product, `prob0a`/`prob1e`, end components, policy reachability).
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, clap::ValueEnum)]
#[serde(rename_all = "kebab-case")]
pub enum Relation {
    /// In pieces: the enabled choices, the robot's moves per action, the human's moves
    /// once (without action variables) and the DFA's step, with early quantification.
    Partitioned,
    /// One transition ADD over all actions and one BDD of the product's relation (the
    /// first pipeline; for comparison).
    Monolithic,
    /// In pieces as `partitioned`, but the robot's and the human's moves always applied
    /// one after the other, never as one all-moves piece (the other grouping, for
    /// comparison).
    Split,
}

impl Relation {
    /// The name used in reports.
    pub fn name(self) -> &'static str {
        match self {
            Relation::Partitioned => "partitioned",
            Relation::Monolithic => "monolithic",
            Relation::Split => "split",
        }
    }
}

/// How the symbolic engine represents the task's DFA in the product.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, clap::ValueEnum)]
#[serde(rename_all = "kebab-case")]
pub enum DfaForm {
    /// The minimal DFA, enumerated state by state, in one variable (the first pipeline).
    Enumerated,
    /// Never enumerated: the minimal DFA of each top-level conjunct in its own bits, the
    /// product's step the conjunction of theirs (`dfa::Conjuncts`).
    Symbolic,
    /// Symbolic where the enumerated DFA would be large (the product of the conjuncts'
    /// DFAs has more than `AUTO_DFA_STATES` states) and no policy table is asked for;
    /// enumerated otherwise.
    Auto,
}

/// Above this many product states of the conjuncts' DFAs, `--dfa auto` keeps the DFA
/// symbolic.
pub const AUTO_DFA_STATES: u128 = 4096;

impl DfaForm {
    /// The name used in reports.
    pub fn name(self) -> &'static str {
        match self {
            DfaForm::Enumerated => "enumerated",
            DfaForm::Symbolic => "symbolic",
            DfaForm::Auto => "auto",
        }
    }
}

/// When the symbolic engine reorders its variables (`--reorder`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, clap::ValueEnum)]
#[serde(rename_all = "kebab-case")]
pub enum ReorderWhen {
    /// Never: the ordering's levels throughout.
    None,
    /// Once, after the transition relation is built (before the product).
    Once,
    /// CUDD's rule: whenever the live BDD nodes pass a threshold (first 4004, then twice
    /// what the last reordering left), checked between the build's steps and the
    /// product's and the precomputation's fixpoint steps.
    Auto,
}

/// Dynamic reordering: when, by which search, and the growth that ends a sift direction.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Reorder {
    /// When.
    pub when: ReorderWhen,
    /// Which search ([`crate::dd::reorder`]).
    pub method: ReorderMethod,
    /// A sift direction ends once the nodes pass this factor of the best count (CUDD's
    /// `maxGrowth`).
    pub max_growth: f64,
    /// `auto`: the share of the run's time outside reordering that the reorderings may
    /// take together (`None`: no bound, CUDD's rule alone and the same order on any
    /// machine).
    pub budget: Option<f64>,
}

impl Reorder {
    /// One reordering over `blocks` by this method and growth, with no time limit, on
    /// every block, collecting garbage first.
    pub fn job<'a>(&self, blocks: &'a [Vec<u32>]) -> crate::dd::ReorderJob<'a> {
        crate::dd::ReorderJob {
            blocks,
            method: self.method,
            max_growth: self.max_growth,
            time_limit: None,
            max_blocks: None,
            collected: false,
        }
    }
}

/// The default of [`Reorder::budget`].
pub const REORDER_BUDGET: f64 = 0.1;

impl Default for Reorder {
    fn default() -> Self {
        Reorder {
            when: ReorderWhen::None,
            method: ReorderMethod::Sift,
            max_growth: 1.2,
            budget: Some(REORDER_BUDGET),
        }
    }
}
