//! The explicit MDP of Eq. 1, enumerated from the initial state.

use rustc_hash::FxHashMap;

use super::{ExplicitError, Sparse};
use crate::domain::{Domain, RobotAction, State};
use crate::limits::Limits;
use crate::progress::Progress;

/// The reachable part of MDP_manip: states numbered in breadth-first order from the
/// initial state (number 0), with one choice per enabled robot action in
/// [`Domain::robot_actions`] order.
#[derive(Clone, Debug, Default)]
pub struct ExplicitMdp {
    /// The states, in breadth-first order.
    pub states: Vec<State>,
    /// State to number.
    pub index: FxHashMap<State, u32>,
    /// The transition structure.
    pub matrix: Sparse,
    /// The robot action of each choice.
    pub choice_action: Vec<RobotAction>,
}

impl ExplicitMdp {
    /// Number of states.
    pub fn num_states(&self) -> usize {
        self.states.len()
    }

    /// Number of state-action pairs.
    pub fn num_choices(&self) -> usize {
        self.choice_action.len()
    }

    /// Number of non-zero transition entries.
    pub fn num_transitions(&self) -> usize {
        self.matrix.num_entries()
    }

    /// The choices of state `s`.
    pub fn choices(&self, s: usize) -> std::ops::Range<usize> {
        self.matrix.choices(s)
    }

    /// The transitions of choice `c`, as (target, probability).
    pub fn transitions(&self, c: usize) -> impl Iterator<Item = (usize, f64)> + '_ {
        self.matrix.entries(c)
    }
}

/// Enumerates the states reachable from the initial state under any robot actions, with
/// every choice's distribution (Eq. 1).
///
/// # Errors
/// [`ExplicitError::Limit`] when `limits.max_states` or the deadline is passed.
pub fn explore(
    domain: &Domain,
    limits: &Limits,
    progress: &dyn Progress,
) -> Result<ExplicitMdp, ExplicitError> {
    progress.phase("explore");
    let mut m = ExplicitMdp {
        matrix: Sparse::new(),
        ..ExplicitMdp::default()
    };
    let intern = |m: &mut ExplicitMdp, s: State| -> Result<u32, ExplicitError> {
        if let Some(&i) = m.index.get(&s) {
            return Ok(i);
        }
        let i = m.states.len() as u32;
        if let Some(max) = limits.max_states {
            if m.states.len() >= max {
                return Err(ExplicitError::Limit {
                    limit: "--max-states",
                    phase: "explore",
                    detail: format!("more than {max} MDP states"),
                });
            }
        }
        m.states.push(s.clone());
        m.index.insert(s, i);
        Ok(i)
    };
    intern(&mut m, domain.initial.clone())?;
    let mut next = 0usize;
    while next < m.states.len() {
        if next.is_multiple_of(4096) {
            progress.tick(next as u64, None);
            if limits.expired() {
                return Err(ExplicitError::Limit {
                    limit: "--timeout",
                    phase: "explore",
                    detail: format!("{} states found, {} expanded", m.states.len(), next),
                });
            }
        }
        let s = m.states[next].clone();
        let mut human = domain.human_distribution(&s);
        // Eq. 1 as `Domain::combine` assembles it, on state numbers: the human's results
        // are the same for every action, so each is numbered once (after the first
        // action's robot outcomes, where `combine`'s order first meets them: the
        // numbering stays breadth-first in the same order), and merging equal outcomes
        // compares numbers.
        let mut human_ids: Option<Vec<(u32, f64)>> = None;
        for a in domain.robot_actions(&s) {
            // `robot_outcomes` merges equal outcomes and drops those of probability 0.
            let mut robot = Vec::with_capacity(2);
            if human.noop > 0.0 {
                for (t, p) in domain.robot_outcomes(&s, a) {
                    let p = human.noop * p;
                    if p > 0.0 {
                        robot.push((intern(&mut m, t)?, p));
                    }
                }
            }
            if human_ids.is_none() {
                let mut ids = Vec::with_capacity(human.moves.len());
                for (_, t, p) in std::mem::take(&mut human.moves) {
                    ids.push((intern(&mut m, t)?, p));
                }
                human_ids = Some(ids);
            }
            let row = crate::domain::merge_outcomes(robot, human_ids.iter().flatten().copied());
            for &(j, p) in &row {
                m.matrix.push_entry(j, p);
            }
            m.choice_action.push(a);
            m.matrix.end_choice();
        }
        m.matrix.end_state();
        next += 1;
    }
    progress.finish();
    Ok(m)
}
