//! The explicit engine's policy as an engine-neutral [`PolicyTable`].

use super::ExplicitSolution;
use crate::dfa::Dfa;
use crate::domain::Domain;
use crate::policy::{PolicyEntry, PolicyTable};

impl ExplicitSolution {
    /// The policy as a table: every product state reachable from the initial one under the
    /// policy (`all = false`, the policy file of SPEC), or every reachable product state
    /// (`all = true`, for queries from any observed state); initial state first.
    ///
    /// # Panics
    /// When called on a bounded (`--horizon`) solution, which has no stationary policy.
    pub fn policy_table(
        &self,
        scenario: &str,
        domain: &Domain,
        dfa: &Dfa,
        all: bool,
    ) -> PolicyTable {
        let policy = self
            .policy
            .as_ref()
            .expect("a stationary policy exists only for the unbounded objective");
        let p = &self.product;
        let n = p.num_states();
        let mut order = Vec::new();
        if all {
            order.extend(0..n);
        } else {
            order = crate::numeric::graph::breadth_first(n, 0, &mut |s, out| {
                if let Some(c) = policy[s] {
                    out.extend(p.matrix.entries(c as usize).map(|(t, _)| t));
                }
            });
        }
        let entries = order.into_iter().map(|s| self.entry(domain, s)).collect();
        PolicyTable::new(scenario, "explicit", self.pmax(), dfa.atom_names(), entries)
    }

    /// The policy's entry of the initial product state, without enumerating any other.
    ///
    /// # Panics
    /// When called on a bounded (`--horizon`) solution, which has no stationary policy.
    pub fn initial_entry(&self, domain: &Domain) -> PolicyEntry {
        self.entry(domain, 0)
    }

    fn entry(&self, domain: &Domain, s: usize) -> PolicyEntry {
        let policy = self
            .policy
            .as_ref()
            .expect("a stationary policy exists only for the unbounded objective");
        let p = &self.product;
        let (m, q) = p.states[s];
        PolicyEntry {
            state: domain.state_assignment(&self.mdp.states[m as usize]),
            dfa: q as usize,
            action: policy[s].map(|c| {
                domain.show_action(self.mdp.choice_action[p.choice_mdp[c as usize] as usize])
            }),
            value: self.values[s],
            target: p.target[s],
            interventions: None,
            adversary: None,
        }
    }
}
