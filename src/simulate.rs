//! # Simulation
//!
//! Runs a policy against the human's distribution (Eq. 1) from the initial state and
//! estimates the probability of success with a Wilson 95 % interval. A run succeeds when
//! the DFA accepts; it fails when the DFA can no longer accept, when the policy's value is
//! 0 (no policy can succeed from there), or when it passes the step bound.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::dfa::Dfa;
use crate::domain::{Domain, DomainAtom};
use crate::policy::PolicyTable;
use crate::progress::Progress;

/// How many runs, from which seed, each cut off after how many steps.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Runs {
    /// Number of runs.
    pub runs: u64,
    /// Seed of the random generator.
    pub seed: u64,
    /// Steps after which a run counts as unfinished (a failure).
    pub max_steps: u64,
}

/// What the runs gave.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct SimulationOutcome {
    /// Runs made.
    pub runs: u64,
    /// Runs that satisfied the task.
    pub successes: u64,
    /// Runs stopped by the step bound (counted as failures).
    pub unfinished: u64,
    /// `successes / runs`.
    pub rate: f64,
    /// Lower end of the Wilson 95 % interval.
    pub ci_low: f64,
    /// Upper end of the Wilson 95 % interval.
    pub ci_high: f64,
    /// Mean number of steps of the successful runs.
    pub mean_steps_success: f64,
    /// The seed.
    pub seed: u64,
}

/// The Wilson score interval for `k` successes in `n` trials at 95 %.
pub fn wilson(k: u64, n: u64) -> (f64, f64) {
    if n == 0 {
        return (0.0, 1.0);
    }
    let z = 1.959_963_984_540_054_f64;
    let (n, p) = (n as f64, k as f64 / n as f64);
    let denom = 1.0 + z * z / n;
    let center = (p + z * z / (2.0 * n)) / denom;
    let half = z * (p * (1.0 - p) / n + z * z / (4.0 * n * n)).sqrt() / denom;
    let lo = if k == 0 {
        0.0
    } else {
        (center - half).max(0.0)
    };
    let hi = if k as f64 == n {
        1.0
    } else {
        (center + half).min(1.0)
    };
    (lo, hi)
}

/// How a run ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum End {
    /// The DFA accepted.
    Success,
    /// The DFA can no longer accept, or the policy's value is 0 (nothing can succeed).
    Failure,
    /// The step bound was reached first.
    Unfinished,
}

/// One step of a recorded run: the state seen, the DFA state after it, and what the policy
/// did there.
#[derive(Clone, Debug, PartialEq)]
pub struct Step {
    /// The domain state.
    pub state: crate::domain::State,
    /// The DFA state after reading its label.
    pub dfa: usize,
    /// The robot action taken (shown), `None` at the end of the run.
    pub action: Option<String>,
    /// The policy's value here.
    pub value: Option<f64>,
}

/// A recorded run.
#[derive(Clone, Debug, PartialEq)]
pub struct Trace {
    /// Every state of the run, the first one initial.
    pub steps: Vec<Step>,
    /// How it ended.
    pub end: End,
}

/// What every run of a simulation shares.
struct Sim<'a> {
    domain: &'a Domain,
    atoms: &'a [DomainAtom],
    dfa: &'a Dfa,
    dead: Vec<bool>,
    table: &'a PolicyTable,
    max_steps: u64,
}

impl<'a> Sim<'a> {
    fn new(
        domain: &'a Domain,
        atoms: &'a [DomainAtom],
        dfa: &'a Dfa,
        table: &'a PolicyTable,
        max_steps: u64,
    ) -> Self {
        Sim {
            domain,
            atoms,
            dfa,
            dead: dfa.dead_states(),
            table,
            max_steps,
        }
    }

    /// One run from the initial state; `record` receives each step. The one loop of both
    /// [`simulate`] and [`trace`].
    fn run(
        &self,
        rng: &mut ChaCha8Rng,
        record: &mut dyn FnMut(Step),
    ) -> Result<(End, u64), String> {
        let Sim {
            domain,
            atoms,
            dfa,
            ref dead,
            table,
            max_steps,
        } = *self;
        let mut s = domain.initial.clone();
        let mut q = dfa.step(dfa.initial, domain.label_bits(&s, atoms));
        let mut steps = 0u64;
        loop {
            let last = |s: &crate::domain::State, value: f64| Step {
                state: s.clone(),
                dfa: q,
                action: None,
                value: Some(value),
            };
            if dfa.accepting[q] {
                record(last(&s, 1.0));
                return Ok((End::Success, steps));
            }
            if dead[q] {
                record(last(&s, 0.0));
                return Ok((End::Failure, steps));
            }
            let e = table.lookup(domain, &s, q).ok_or_else(|| {
                format!(
                    "the policy has no entry for {} with DFA state {q}",
                    domain.show_state(&s)
                )
            })?;
            if e.value <= 0.0 {
                record(last(&s, e.value));
                return Ok((End::Failure, steps));
            }
            if steps >= max_steps {
                record(last(&s, e.value));
                return Ok((End::Unfinished, steps));
            }
            let a = table
                .action(domain, e, &s)
                .ok_or_else(|| format!("the policy entry for {} has no valid action", e.state))?;
            record(Step {
                state: s.clone(),
                dfa: q,
                action: Some(domain.show_action(a)),
                value: Some(e.value),
            });
            let dist = domain.transition(&s, a);
            let u: f64 = rng.gen();
            let mut acc = 0.0;
            let mut pick = dist.len() - 1;
            for (i, (_, p)) in dist.iter().enumerate() {
                acc += p;
                if u < acc {
                    pick = i;
                    break;
                }
            }
            s = dist[pick].0.clone();
            q = dfa.step(q, domain.label_bits(&s, atoms));
            steps += 1;
        }
    }
}

/// Simulates `plan.runs` runs of `table`'s policy with a seeded random generator.
///
/// # Errors
/// A sentence when a run reaches a state the table has no entry for, or an entry without
/// a valid action.
pub fn simulate(
    domain: &Domain,
    atoms: &[DomainAtom],
    dfa: &Dfa,
    table: &PolicyTable,
    plan: Runs,
    progress: &dyn Progress,
) -> Result<SimulationOutcome, String> {
    let Runs {
        runs,
        seed,
        max_steps,
    } = plan;
    progress.phase("simulate");
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let sim = Sim::new(domain, atoms, dfa, table, max_steps);
    let (mut successes, mut unfinished, mut steps_ok) = (0u64, 0u64, 0u64);
    for r in 0..runs {
        if r % 256 == 0 {
            progress.tick(r, None);
        }
        let (end, steps) = sim.run(&mut rng, &mut |_| {})?;
        match end {
            End::Success => {
                successes += 1;
                steps_ok += steps;
            }
            End::Unfinished => unfinished += 1,
            End::Failure => {}
        }
    }
    progress.finish();
    let (lo, hi) = wilson(successes, runs);
    Ok(SimulationOutcome {
        runs,
        successes,
        unfinished,
        rate: if runs > 0 {
            successes as f64 / runs as f64
        } else {
            0.0
        },
        ci_low: lo,
        ci_high: hi,
        mean_steps_success: if successes > 0 {
            steps_ok as f64 / successes as f64
        } else {
            0.0
        },
        seed,
    })
}

/// The first run [`simulate`] makes with this seed, recorded step by step (for a
/// storyboard).
///
/// # Errors
/// As [`simulate`].
pub fn trace(
    domain: &Domain,
    atoms: &[DomainAtom],
    dfa: &Dfa,
    table: &PolicyTable,
    seed: u64,
    max_steps: u64,
) -> Result<Trace, String> {
    let sim = Sim::new(domain, atoms, dfa, table, max_steps);
    let mut steps = Vec::new();
    let (end, _) = sim.run(&mut ChaCha8Rng::seed_from_u64(seed), &mut |s| steps.push(s))?;
    Ok(Trace { steps, end })
}

#[cfg(test)]
mod tests {
    use super::wilson;

    #[test]
    fn wilson_interval_matches_a_worked_example() {
        // 80 successes in 100 trials: [0.7112, 0.8666] (Wilson 1927, z = 1.96).
        let (lo, hi) = wilson(80, 100);
        assert!(
            (lo - 0.7112).abs() < 1e-3 && (hi - 0.8666).abs() < 1e-3,
            "{lo} {hi}"
        );
        assert_eq!(wilson(0, 0), (0.0, 1.0));
    }
}
