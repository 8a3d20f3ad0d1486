//! Value iteration for maximal reachability probabilities, Jacobi or Gauss-Seidel, with the
//! absolute or relative stopping rule, and the step-bounded version.

use super::{ExplicitError, Sparse};
use crate::config::{Limits, SolveConfig, Stopping, ViMethod};
use crate::progress::Progress;

/// What value iteration computed and how it ended.
#[derive(Clone, Debug, PartialEq)]
pub struct ViOutcome {
    /// The value of every state.
    pub values: Vec<f64>,
    /// Iterations performed.
    pub iterations: u64,
    /// The largest change in the last iteration (absolute or relative, as configured).
    pub residual: f64,
}

fn change(old: f64, new: f64, stopping: Stopping) -> f64 {
    let d = (new - old).abs();
    match stopping {
        Stopping::Absolute => d,
        Stopping::Relative => if new > 0.0 { d / new } else { d },
    }
}

/// `Pmax` of reaching a target: targets and `prob1` states are 1, `prob0` states are 0,
/// the rest start at 0 and are iterated until the largest change is below epsilon.
///
/// # Errors
/// [`ExplicitError::Limit`] when the iteration bound or the deadline is reached first.
pub fn value_iteration(
    m: &Sparse,
    prob0: &[bool],
    prob1: &[bool],
    cfg: &SolveConfig,
    limits: &Limits,
    progress: &dyn Progress,
) -> Result<ViOutcome, ExplicitError> {
    progress.phase("solve");
    let n = m.num_states();
    let mut x: Vec<f64> = (0..n).map(|s| if prob1[s] { 1.0 } else { 0.0 }).collect();
    let maybe: Vec<usize> = (0..n).filter(|&s| !prob0[s] && !prob1[s]).collect();
    let mut iterations = 0;
    let mut residual = 0.0;
    if maybe.is_empty() {
        progress.finish();
        return Ok(ViOutcome { values: x, iterations, residual });
    }
    let mut old = x.clone();
    loop {
        if iterations >= cfg.max_iterations {
            return Err(ExplicitError::Limit {
                limit: "--max-iterations",
                phase: "solve",
                detail: format!("not converged after {iterations} iterations, residual {residual:.3e} > epsilon {:.1e}", cfg.epsilon),
            });
        }
        if iterations % 64 == 0 && limits.expired() {
            return Err(ExplicitError::Limit { limit: "--timeout", phase: "solve", detail: format!("{iterations} iterations, residual {residual:.3e}") });
        }
        iterations += 1;
        residual = 0.0;
        match cfg.method {
            ViMethod::Jacobi => {
                old.copy_from_slice(&x);
                for &s in &maybe {
                    let v = m.choices(s).map(|c| m.choice_value(c, &old)).fold(0.0, f64::max);
                    residual = f64::max(residual, change(old[s], v, cfg.stopping));
                    x[s] = v;
                }
            }
            ViMethod::GaussSeidel => {
                for &s in &maybe {
                    let v = m.choices(s).map(|c| m.choice_value(c, &x)).fold(0.0, f64::max);
                    residual = f64::max(residual, change(x[s], v, cfg.stopping));
                    x[s] = v;
                }
            }
        }
        if iterations % 16 == 0 {
            progress.tick(iterations, Some(residual));
        }
        if residual < cfg.epsilon {
            break;
        }
    }
    progress.finish();
    Ok(ViOutcome { values: x, iterations, residual })
}

/// The best probability of reaching a target within `k` steps: `k` Jacobi steps from the
/// target indicator (`prob0` states stay 0 for every bound).
pub fn bounded(m: &Sparse, target: &[bool], prob0: &[bool], k: u64, limits: &Limits, progress: &dyn Progress) -> Result<ViOutcome, ExplicitError> {
    progress.phase("solve");
    let n = m.num_states();
    let mut x: Vec<f64> = (0..n).map(|s| if target[s] { 1.0 } else { 0.0 }).collect();
    let maybe: Vec<usize> = (0..n).filter(|&s| !prob0[s] && !target[s]).collect();
    let mut old = x.clone();
    let mut residual = 0.0;
    for i in 0..k {
        if i % 64 == 0 && limits.expired() {
            return Err(ExplicitError::Limit { limit: "--timeout", phase: "solve", detail: format!("{i} of {k} steps") });
        }
        old.copy_from_slice(&x);
        residual = 0.0;
        for &s in &maybe {
            let v = m.choices(s).map(|c| m.choice_value(c, &old)).fold(0.0, f64::max);
            residual = f64::max(residual, (v - old[s]).abs());
            x[s] = v;
        }
        progress.tick(i + 1, Some(residual));
    }
    progress.finish();
    Ok(ViOutcome { values: x, iterations: k, residual })
}
