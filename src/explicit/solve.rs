//! The explicit synthesis pipeline: explore, product, precompute, value iteration, policy.

use super::policy::{self, Choices};
use super::{build_product, explore, letters, precompute, ExplicitError, ExplicitMdp, Product};
use crate::dfa::Dfa;
use crate::domain::{Domain, DomainAtom};
use crate::limits::Limits;
use crate::metrics::{PhaseTimes, Stopwatch};
use crate::numeric::SolveConfig;
use crate::numeric::{self, Class, System};
use crate::progress::Progress;

/// Everything the explicit engine computed for a scenario.
#[derive(Clone, Debug)]
pub struct ExplicitSolution {
    /// The explored MDP.
    pub mdp: ExplicitMdp,
    /// The label of each MDP state as a DFA letter.
    pub letters: Vec<u64>,
    /// The product with the DFA; state 0 is initial.
    pub product: Product,
    /// Product states with `Pmax = 0`.
    pub prob0: Vec<bool>,
    /// Product states with `Pmax = 1` (for `--horizon`, only the targets).
    pub prob1: Vec<bool>,
    /// The value of every product state (for `--horizon K`, the K-step value).
    pub values: Vec<f64>,
    /// Value-iteration iterations (or K).
    pub iterations: u64,
    /// Largest change in the last iteration.
    pub residual: f64,
    /// An optimal policy (unbounded objective only).
    pub policy: Option<Choices>,
    /// The upper bound of every product state (`values` holds the lower bound); `None`
    /// under the plain stopping rule.
    pub upper: Option<Vec<f64>>,
    /// The method that computed the values, as reports name it.
    pub method: String,
    /// Strongly connected components solved one after the other.
    pub blocks: usize,
    /// Time per phase (`parse`, `dfa` and `total` are left to the caller).
    pub times: PhaseTimes,
}

impl ExplicitSolution {
    /// `Pmax` from the initial product state (the middle of the bounds, where there are
    /// bounds).
    pub fn pmax(&self) -> f64 {
        match &self.upper {
            Some(u) => (self.values[0] + u[0]) / 2.0,
            None => self.values[0],
        }
    }

    /// The lower and upper bounds on `Pmax` from the initial state (not under the plain
    /// stopping rule).
    pub fn bounds(&self) -> Option<(f64, f64)> {
        self.upper.as_ref().map(|u| (self.values[0], u[0]))
    }
}

/// Runs the explicit engine on a domain and a task DFA (`atoms` resolves the DFA's atoms).
///
/// # Errors
/// [`ExplicitError::Limit`] when a limit of `limits` or `cfg` ends the run.
pub fn solve(
    domain: &Domain,
    atoms: &[DomainAtom],
    dfa: &Dfa,
    cfg: &SolveConfig,
    limits: &Limits,
    progress: &dyn Progress,
) -> Result<ExplicitSolution, ExplicitError> {
    let mut clock = Stopwatch::start();
    let mut times = PhaseTimes::default();
    let mdp = explore(domain, limits, progress)?;
    let letters = letters(domain, &mdp, atoms);
    times.build = clock.lap();
    let product = build_product(&mdp, &letters, dfa, limits, progress)?;
    times.product = clock.lap();
    let m = &product.matrix;
    let expired = |phase: &'static str| -> Result<(), ExplicitError> {
        if limits.expired() {
            return Err(ExplicitError::Limit {
                limit: "--timeout",
                phase,
                detail: "the time limit passed".into(),
            });
        }
        Ok(())
    };
    expired("product")?;
    let pred = m.predecessors();
    let prob0 = precompute::prob0a(&pred, &product.target);
    expired("precompute")?;
    let (prob1, attractor) = match cfg.horizon {
        None => precompute::prob1e(m, &pred, &product.target, &prob0),
        Some(_) => (product.target.clone(), vec![None; product.num_states()]),
    };
    times.precompute = clock.lap();
    expired("precompute")?;
    // The undecided states as an equation system; for the bounded horizon, everything
    // but the targets and the states that can never reach one.
    let class = Class::of_states(product.num_states(), |s| prob1[s], |s| prob0[s]);
    let sys = System::from_rows(m, &class);
    progress.phase("solve");
    let sol = numeric::solve(&sys, cfg, limits, progress)?;
    let full = |x: &[f64]| -> Vec<f64> {
        class
            .iter()
            .map(|c| match c {
                Class::One => 1.0,
                Class::Zero => 0.0,
                Class::Maybe(j) => x[*j as usize],
            })
            .collect()
    };
    let values = full(&sol.lower);
    let upper = sol.upper.as_deref().map(full);
    times.solve = clock.lap();
    let policy = match cfg.horizon {
        None => {
            let almost_sure = if cfg.fastest {
                let (fast, _) = policy::fastest_almost_sure(
                    m,
                    &product.target,
                    &prob1,
                    cfg.epsilon,
                    cfg.max_iterations,
                    &limits.stop(),
                )?;
                fast.iter().zip(&attractor).map(|(f, a)| f.or(*a)).collect()
            } else {
                attractor
            };
            let choices = policy::extract(
                m,
                &product.target,
                &almost_sure,
                policy::Solved {
                    sys: &sys,
                    class: &class,
                    solution: &sol,
                },
                cfg.epsilon.max(1e-12),
                &limits.stop(),
            );
            Some(choices)
        }
        Some(_) => None,
    };
    times.policy = clock.lap();
    expired("policy")?;
    Ok(ExplicitSolution {
        mdp,
        letters,
        product,
        prob0,
        prob1,
        values,
        iterations: sol.iterations,
        residual: sol.residual,
        policy,
        upper,
        method: sol.method,
        blocks: sol.blocks,
        times,
    })
}
