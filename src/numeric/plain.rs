//! Value iteration with the plain stopping rule (the change between two sweeps below
//! epsilon, as PRISM and Storm do by default; not an error bound), and the bounded
//! horizon, which is exact by construction.

use super::{NumericError, Solution, System};
use crate::limits::Limits;
use crate::numeric::{SolveConfig, Stopping, ViMethod};
use crate::progress::Progress;

pub(super) fn change(old: f64, new: f64, stopping: Stopping) -> f64 {
    let d = (new - old).abs();
    match stopping {
        Stopping::Absolute => d,
        Stopping::Relative => {
            if new > 0.0 {
                d / new
            } else {
                d
            }
        }
    }
}

/// Value iteration from 0 until the largest change of a sweep is below epsilon (Jacobi or
/// Gauss-Seidel as configured).
///
/// # Errors
/// [`NumericError::Limit`] when the iteration bound or the deadline comes first.
pub fn value_iteration(
    sys: &System,
    cfg: &SolveConfig,
    limits: &Limits,
    progress: &dyn Progress,
) -> Result<Solution, NumericError> {
    let n = sys.num_states();
    let mut x = vec![0.0; n];
    let mut old = x.clone();
    let mut residual = 0.0;
    let mut budget = super::sound::Budget::new(cfg, limits, progress);
    loop {
        if n == 0 {
            break;
        }
        // One sweep more, within the iteration bound and the deadline.
        budget.plain(residual)?;
        residual = 0.0;
        match cfg.method {
            ViMethod::Jacobi => {
                old.copy_from_slice(&x);
                for s in 0..n {
                    let v = sys.bellman(s, &old);
                    residual = f64::max(residual, change(old[s], v, cfg.stopping));
                    x[s] = v;
                }
            }
            ViMethod::GaussSeidel => {
                for s in 0..n {
                    let v = sys.bellman(s, &x);
                    residual = f64::max(residual, change(x[s], v, cfg.stopping));
                    x[s] = v;
                }
            }
        }
        if residual < cfg.epsilon {
            break;
        }
    }
    let iterations = budget.iterations;
    progress.finish();
    let method = format!(
        "value iteration ({}, plain stopping rule: not a bound)",
        match cfg.method {
            ViMethod::Jacobi => "Jacobi",
            ViMethod::GaussSeidel => "Gauss-Seidel",
        }
    );
    Ok(Solution {
        choice: None,
        lower: x,
        upper: None,
        iterations,
        residual,
        blocks: 1,
        end_components: 0,
        method,
    })
}

/// The best probability of reaching a value-1 state within `k` steps: `k` Jacobi steps
/// from 0 (the system's constants are the one-step probabilities of reaching a target).
///
/// A step that leaves every value unchanged to the last bit ends the iteration: the step
/// is a fixed function of the vector, so every later step would leave it unchanged too,
/// and the values are those of every horizon from there on. `iterations` then counts the
/// steps taken, the last one the step that changed nothing (fewer than `k`). In floating
/// point the vector rises monotonically (the step is monotone, and so is rounding), so it
/// always comes to rest; how soon is what the chain's mixing says.
///
/// # Errors
/// [`NumericError::Limit`] on the deadline.
pub fn bounded(
    sys: &System,
    k: u64,
    limits: &Limits,
    progress: &dyn Progress,
) -> Result<Solution, NumericError> {
    let n = sys.num_states();
    let mut x = vec![0.0; n];
    let mut old = x.clone();
    let mut residual = 0.0;
    let mut done = 0;
    for i in 0..k {
        if i % 64 == 0 && limits.expired() {
            return Err(NumericError::Limit {
                limit: "--timeout",
                phase: "solve",
                detail: format!("{i} of {k} steps"),
            });
        }
        old.copy_from_slice(&x);
        residual = 0.0;
        for s in 0..n {
            let v = sys.bellman(s, &old);
            residual = f64::max(residual, (v - old[s]).abs());
            x[s] = v;
        }
        progress.tick(i + 1, Some(residual));
        done = i + 1;
        if residual == 0.0 {
            break;
        }
    }
    progress.finish();
    Ok(Solution {
        choice: None,
        lower: x.clone(),
        upper: Some(x),
        iterations: done,
        residual,
        blocks: 1,
        end_components: 0,
        method: format!("bounded horizon ({k} steps, exact)"),
    })
}
