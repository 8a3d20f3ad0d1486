//! # Policies as tables
//!
//! The engine-neutral form of a synthesized policy, as written to a policy file: one entry
//! per product state (domain state, DFA state) with the robot's action and the value.
//! Both engines produce it; `simulate` and `policy` read it. The robot loop of the paper
//! (observe the scene, identify the state, look up the action) is [`PolicyTable::lookup`]
//! after [`PolicyTable::dfa_after`].

use std::collections::HashMap;

use serde::{Deserialize, Serialize};

use crate::dfa::Dfa;
use crate::domain::{Classes, Domain, DomainAtom, ObjId, RobotAction, State, ELSE};

/// One product state of a policy.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PolicyEntry {
    /// The domain state in the `--state` syntax (`red=left,yellow=right,blue=else`).
    pub state: String,
    /// The DFA state after reading this state's label.
    pub dfa: usize,
    /// The robot's action (`pick(blue)`), absent at targets (the task is done there).
    pub action: Option<String>,
    /// `Pmax` from this product state.
    pub value: f64,
    /// Whether the task is satisfied here.
    pub target: bool,
    /// Reactive strategies: the interventions the human has left.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub interventions: Option<u32>,
    /// Stochastic games: the adversary's answer to this entry's action (`pass`, the human
    /// action it spends an intervention on, or `fail`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub adversary: Option<String>,
}

/// A policy file: the scenario it belongs to and its entries, the initial state first.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PolicyTable {
    /// Scenario name.
    pub scenario: String,
    /// Engine that computed it.
    pub engine: String,
    /// `Pmax` from the initial state.
    pub pmax: f64,
    /// The DFA's atoms, in letter-bit order.
    pub atoms: Vec<String>,
    /// The entries; the first is the initial product state.
    pub entries: Vec<PolicyEntry>,
    /// Whether the table comes from a quotient (`class` or `occupancy`): its states are
    /// canonical representatives (the objects of each class in order fill the locations
    /// holding that class, in location order) and its actions are `pick_from(l)`,
    /// `pick_from(else,o)` (an object of `o`'s class from `else`), `place_at(l)` and
    /// `wait`.
    #[serde(default)]
    pub quotient: bool,
    /// The quotient's classes by member names (empty for `occupancy`: one class).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub classes: Vec<Vec<String>>,
    /// A game's table whose values saturated in the interventions left, solved on a
    /// smaller game: `(s, m)` says that the entries with `s` interventions left stand for
    /// every count from `s` to `m` (the game's layers there are alike; see SPEC 8,
    /// `saturated_at`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub saturated_at: Option<(u32, u32)>,
    #[serde(skip)]
    index: HashMap<(String, usize, Option<u32>), usize>,
    /// The most interventions any entry has left (set with the index).
    #[serde(skip)]
    top: Option<u32>,
}

impl PolicyTable {
    /// A table from its entries.
    pub fn new(
        scenario: &str,
        engine: &str,
        pmax: f64,
        atoms: Vec<String>,
        entries: Vec<PolicyEntry>,
    ) -> Self {
        let mut t = PolicyTable {
            scenario: scenario.into(),
            engine: engine.into(),
            pmax,
            atoms,
            entries,
            quotient: false,
            classes: Vec::new(),
            saturated_at: None,
            index: HashMap::new(),
            top: None,
        };
        t.reindex();
        t
    }

    pub(crate) fn reindex(&mut self) {
        self.index = self
            .entries
            .iter()
            .enumerate()
            .map(|(i, e)| ((e.state.clone(), e.dfa, e.interventions), i))
            .collect();
        self.top = self.entries.iter().filter_map(|e| e.interventions).max();
    }

    /// A game's table: the most interventions any entry has left (the count a run starts
    /// with); `None` for a policy of the MDP.
    pub fn interventions(&self) -> Option<u32> {
        self.top
    }

    /// Reads a policy file's JSON text.
    ///
    /// # Errors
    /// A sentence saying what is malformed.
    pub fn from_json(text: &str) -> Result<Self, String> {
        let mut t: PolicyTable =
            serde_json::from_str(text).map_err(|e| format!("not a probsynth policy file: {e}"))?;
        if t.entries.is_empty() {
            return Err("the policy file has no entries".into());
        }
        t.reindex();
        Ok(t)
    }

    /// The entry of a domain state and DFA state.
    pub fn lookup(&self, domain: &Domain, s: &State, q: usize) -> Option<&PolicyEntry> {
        self.lookup_at(domain, s, q, None)
    }

    /// The entry of product state (`s`, `q`) with `left` interventions left, for a game's
    /// table (a game holds a state at several counts). Without `left`, the count a run
    /// starts with ([`PolicyTable::interventions`]); a count inside a saturated range
    /// ([`PolicyTable::saturated_at`]) reads the range's first layer. A policy of the MDP
    /// ignores `left`.
    pub fn lookup_at(
        &self,
        domain: &Domain,
        s: &State,
        q: usize,
        left: Option<u32>,
    ) -> Option<&PolicyEntry> {
        let key = match self.quotient_classes(domain) {
            Some(c) => domain.canonical_in(s, &c),
            None => s.clone(),
        };
        let count = self.interventions().map(|top| {
            let k = left.unwrap_or(top);
            match self.saturated_at {
                Some((from, to)) if k >= from && k <= to => from,
                _ => k,
            }
        });
        self.index
            .get(&(domain.state_assignment(&key), q, count))
            .map(|&i| &self.entries[i])
    }

    /// The robot action of an entry in the concrete state `s` (for a quotient table, the
    /// abstract action made concrete: `pick_from(l)` picks the object at `l`, the first one
    /// for `else`; `place_at(l)` places the held object).
    pub fn action(&self, domain: &Domain, e: &PolicyEntry, s: &State) -> Option<RobotAction> {
        concrete_action(domain, self.quotient_classes(domain).as_ref(), e, s)
    }

    /// The classes of a quotient table (one class when the file names none), or `None`.
    pub fn quotient_classes(&self, domain: &Domain) -> Option<Classes> {
        if !self.quotient {
            return None;
        }
        if self.classes.is_empty() {
            return Some(Classes::one(domain.num_objects()));
        }
        Classes::from_names(domain, &self.classes).ok()
    }

    /// Checks that the table belongs to this scenario's task.
    ///
    /// # Errors
    /// A sentence naming the mismatch.
    pub fn check_matches(&self, domain: &Domain, dfa: &Dfa) -> Result<(), String> {
        if self.atoms != dfa.atom_names() {
            return Err(format!(
                "the policy file was made for a task over atoms {:?}, this task has {:?}",
                self.atoms,
                dfa.atom_names()
            ));
        }
        for e in &self.entries {
            domain
                .parse_state(&e.state)
                .map_err(|m| format!("policy entry `{}`: {m}", e.state))?;
            if e.dfa >= dfa.num_states() {
                return Err(format!(
                    "policy entry `{}` names DFA state {} but the DFA has {}",
                    e.state,
                    e.dfa,
                    dfa.num_states()
                ));
            }
            if e.action.is_some() {
                let s = domain
                    .parse_state(&e.state)
                    .map_err(|m| format!("policy entry `{}`: {m}", e.state))?;
                if self.action(domain, e, &s).is_none() {
                    return Err(format!(
                        "policy entry `{}` has unknown action `{}`",
                        e.state,
                        e.action.as_deref().unwrap_or("")
                    ));
                }
            }
        }
        Ok(())
    }
}

/// The DFA state after reading the labels of `trace` (non-empty) from the initial state:
/// the product's DFA component at the trace's last state.
pub fn dfa_after(domain: &Domain, dfa: &Dfa, atoms: &[DomainAtom], trace: &[State]) -> usize {
    trace
        .iter()
        .fold(dfa.initial, |q, s| dfa.step(q, domain.label_bits(s, atoms)))
}

/// The robot action of a policy entry in the concrete state `s`: the entry's action, or for
/// a quotient entry the abstract action made concrete (`pick_from(l)` picks the object at
/// `l`, the first one for `else`; `pick_from(else,o)` the first object in `else` of `o`'s
/// class among `classes`; `place_at(l)` places the held object).
pub fn concrete_action(
    domain: &Domain,
    classes: Option<&Classes>,
    e: &PolicyEntry,
    s: &State,
) -> Option<RobotAction> {
    let name = e.action.as_deref()?;
    if let Some(a) = domain.parse_action(name) {
        return Some(a);
    }
    let in_else = |o: usize| s.loc(o as ObjId) == ELSE;
    if let Some((l, rep)) = name
        .strip_prefix("pick_from(")
        .and_then(|r| r.strip_suffix(')'))
        .and_then(|r| r.split_once(','))
    {
        let rep = domain.objects.iter().position(|x| x.name == rep.trim())?;
        let classes = classes?;
        if domain.location_id(l.trim()) != Some(ELSE) {
            return None;
        }
        let c = classes.of[rep];
        return (0..domain.num_objects())
            .find(|&o| in_else(o) && classes.of[o] == c)
            .map(|o| RobotAction::Pick(o as ObjId));
    }
    let arg = |p: &str| {
        name.strip_prefix(p)
            .and_then(|r| r.strip_suffix(')'))
            .and_then(|l| domain.location_id(l))
    };
    if let Some(l) = arg("pick_from(") {
        return (0..domain.num_objects() as u16)
            .find(|&o| s.loc(o) == l)
            .map(RobotAction::Pick);
    }
    if let Some(l) = arg("place_at(") {
        return s.held().map(|o| RobotAction::Place(o, l));
    }
    None
}
