//! The explicit MDP of Eq. 1, enumerated from the initial state.

use rustc_hash::FxHashMap;

use super::ExplicitError;
use crate::config::Limits;
use crate::domain::{Domain, RobotAction, State};
use crate::progress::Progress;

/// The reachable part of MDP_manip in compressed sparse rows: state `s` has choices
/// `row_start[s]..row_start[s+1]`; choice `c` has transitions `col_start[c]..col_start[c+1]`
/// into `succ` and `prob`. State 0 is the initial state; states are numbered in
/// breadth-first order; choices follow [`Domain::robot_actions`] order.
#[derive(Clone, Debug, Default)]
pub struct ExplicitMdp {
    /// The states, in breadth-first order.
    pub states: Vec<State>,
    /// State to number.
    pub index: FxHashMap<State, u32>,
    /// Start of each state's choices (one more entry than states).
    pub row_start: Vec<usize>,
    /// The robot action of each choice.
    pub choice_action: Vec<RobotAction>,
    /// Start of each choice's transitions (one more entry than choices).
    pub col_start: Vec<usize>,
    /// Target state of each transition.
    pub succ: Vec<u32>,
    /// Probability of each transition.
    pub prob: Vec<f64>,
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
        self.succ.len()
    }

    /// The choices of state `s`.
    pub fn choices(&self, s: usize) -> std::ops::Range<usize> {
        self.row_start[s]..self.row_start[s + 1]
    }

    /// The transitions of choice `c`, as (target, probability).
    pub fn transitions(&self, c: usize) -> impl Iterator<Item = (usize, f64)> + '_ {
        let r = self.col_start[c]..self.col_start[c + 1];
        self.succ[r.clone()].iter().map(|&t| t as usize).zip(self.prob[r].iter().copied())
    }
}

/// Enumerates the states reachable from the initial state under any robot actions, with
/// every choice's distribution (Eq. 1).
///
/// # Errors
/// [`ExplicitError::Limit`] when `limits.max_states` or the deadline is passed.
pub fn explore(domain: &Domain, limits: &Limits, progress: &dyn Progress) -> Result<ExplicitMdp, ExplicitError> {
    progress.phase("explore");
    let mut m = ExplicitMdp::default();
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
    m.row_start.push(0);
    m.col_start.push(0);
    let mut next = 0usize;
    while next < m.states.len() {
        if next % 4096 == 0 {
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
        let human = domain.human_distribution(&s);
        for a in domain.robot_actions(&s) {
            for (t, p) in domain.combine(&human, &s, a) {
                let j = intern(&mut m, t)?;
                m.succ.push(j);
                m.prob.push(p);
            }
            m.choice_action.push(a);
            m.col_start.push(m.succ.len());
        }
        m.row_start.push(m.choice_action.len());
        next += 1;
    }
    progress.finish();
    Ok(m)
}
