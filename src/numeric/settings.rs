//! Settings of the numerical solution: the stopping rule, the update scheme, the sound
//! method and [`SolveConfig`], which both engines pass down to the numeric core.

/// How value iteration decides it has converged.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Stopping {
    /// Largest change below epsilon.
    Absolute,
    /// Largest change relative to the new value below epsilon.
    Relative,
}

/// Which value-iteration update the explicit engine uses.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, clap::ValueEnum)]
#[serde(rename_all = "kebab-case")]
pub enum ViMethod {
    /// All states updated from the previous vector.
    Jacobi,
    /// States updated in place, in order.
    GaussSeidel,
}

/// How sound bounds are computed.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, clap::ValueEnum)]
#[serde(rename_all = "kebab-case")]
pub enum SoundMethod {
    /// Interval iteration: a lower bound from 0 and an upper bound from 1, swept together.
    Interval,
    /// Optimistic value iteration: the lower bound first, then a guessed upper bound that
    /// is verified inductive.
    Optimistic,
    /// Optimistic value iteration, switching a block to policy iteration (below) once its
    /// lower phase has taken 64 sweeps: value iteration where it converges fast, exact
    /// evaluation where it does not.
    Auto,
    /// Policy iteration with each policy's chain solved exactly by state elimination,
    /// then bounds around its values proven by one sweep. Where elimination would fill a
    /// block's rows past their own size, optimistic value iteration instead, and after 64
    /// sweeps elimination again with room for eight times the size (as `auto`).
    Policy,
}

/// Settings of the numerical solution (SPEC 5).
#[derive(Clone, Debug)]
pub struct SolveConfig {
    /// Convergence threshold.
    pub epsilon: f64,
    /// Absolute or relative stopping rule.
    pub stopping: Stopping,
    /// Iteration bound: reaching it is an error, not a result.
    pub max_iterations: u64,
    /// Bounded version: the best probability within this many steps.
    pub horizon: Option<u64>,
    /// Update scheme of the explicit engine.
    pub method: ViMethod,
    /// Interval iteration: a lower and an upper bound at most `2 epsilon` apart (the
    /// default); off, the plain stopping rule (`--plain`), which is no error bound.
    pub sound: bool,
    /// How sound bounds are computed.
    pub sound_method: SoundMethod,
    /// Solve strongly connected components one at a time, sinks first.
    pub topological: bool,
    /// In value-1 states, choose among the almost-sure choices one that minimises the
    /// expected number of steps to a target (one more value iteration), instead of the
    /// first choice of the `prob1e` attractor.
    pub fastest: bool,
}

impl Default for SolveConfig {
    fn default() -> Self {
        SolveConfig {
            epsilon: 1e-6,
            stopping: Stopping::Absolute,
            max_iterations: 1_000_000,
            horizon: None,
            method: ViMethod::GaussSeidel,
            sound: true,
            sound_method: SoundMethod::Auto,
            topological: true,
            fastest: false,
        }
    }
}
