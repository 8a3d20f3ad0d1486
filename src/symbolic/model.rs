//! The symbolic MDP: a plain bundle of decision diagrams and the variable layout.

use crate::dd::{Add, AddManager, Bdd, BddManager};
use crate::domain::{Classes, Domain, LocId, RobotAction, State, ELSE};
use crate::encoding::{EncodingKind, Layout};

/// A BDD manager and an ADD manager created with the same variable order, and the run's
/// deadline, which long loops over the domain's rules check.
#[derive(Clone)]
pub struct Dd {
    /// Qualitative sets and relations.
    pub bm: BddManager,
    /// Probabilities and values.
    pub am: AddManager,
    /// When the run must stop.
    pub deadline: Option<std::time::Instant>,
}

impl Dd {
    /// Between steps of a long build: collects garbage when a manager is half full, and
    /// stops at the deadline.
    ///
    /// # Errors
    /// [`DdError::Interrupted`] once the deadline has passed.
    pub fn step(&self) -> Result<(), crate::dd::DdError> {
        self.bm.maybe_gc();
        self.am.maybe_gc();
        if self
            .deadline
            .is_some_and(|d| std::time::Instant::now() >= d)
        {
            return Err(crate::dd::DdError::Interrupted);
        }
        Ok(())
    }
}

/// What a value of the action variable means.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SymAction {
    /// A robot action of the domain (`integer`, `object`, `location`).
    Robot(RobotAction),
    /// Quotients (`class`, `occupancy`): pick the object at a named location.
    PickFrom(LocId),
    /// Quotients: pick an object of this class from `else`.
    PickClass(u16),
    /// Quotients: put the held object at a location.
    PlaceAt(LocId),
    /// Quotients: wait.
    Wait,
}

impl SymAction {
    /// The action's name in reports and policy files: the domain's name of a robot
    /// action, `pick_from(l)`, `place_at(l)`, `wait`, and for a pick from `else`
    /// `pick_from(else)` when there is one class, else `pick_from(else,o)` with `o` the
    /// first object of the class.
    pub fn name(&self, d: &Domain, classes: Option<&Classes>) -> String {
        let loc = |l: LocId| d.locations[l as usize].name.as_str();
        match *self {
            SymAction::Robot(r) => d.show_action(r),
            SymAction::PickFrom(l) => format!("pick_from({})", loc(l)),
            SymAction::PickClass(c) => match classes {
                Some(cl) if cl.len() > 1 => format!(
                    "pick_from({},{})",
                    loc(ELSE),
                    d.objects[cl.members[c as usize][0] as usize].name
                ),
                _ => format!("pick_from({})", loc(ELSE)),
            },
            SymAction::PlaceAt(l) => format!("place_at({})", loc(l)),
            SymAction::Wait => "wait".into(),
        }
    }
}

/// The symbolic MDP of a scenario under one encoding.
pub struct SymbolicMdp {
    /// The managers.
    pub dd: Dd,
    /// The meta-variables and their order.
    pub layout: Layout,
    /// The encoding.
    pub encoding: EncodingKind,
    /// The meaning of each value of the action variable.
    pub actions: Vec<SymAction>,
    /// `T(action, x, x')`: Eq. 1, 0 where the action is not enabled; it equals
    /// `robot + [enabled] * human`.
    pub trans: Add,
    /// The robot's part of Eq. 1, `[enabled_a(x)] P_noop(x) P_s(x' | x, a)` (at most two
    /// successors per row).
    pub robot: Add,
    /// The human's part of Eq. 1, `sum_e P_e(e | x) [x' = T_e(x)]`, the same for every
    /// action.
    pub human: Add,
    /// `(action, x)` where the action is enabled.
    pub enabled: Bdd,
    /// The initial state (current variables).
    pub initial: Bdd,
    /// Each atom of the task as a BDD over current variables.
    pub labels: Vec<Bdd>,
    /// The `integer` encoding's state numbers (empty otherwise).
    pub integer_states: Vec<State>,
    /// The moves of the reactive game, as relations.
    pub game: GameRelations,
    /// The classes of the quotient (`class` and `occupancy`; `None` otherwise).
    pub classes: Option<Classes>,
}

/// The moves of the reactive game as BDD relations over `(action,) x, x'`.
#[derive(Clone)]
pub struct GameRelations {
    /// `(a, x, x')`: action `a` is enabled in `x` and succeeding leads to `x'`.
    pub succ: Bdd,
    /// `(a, x, x')`: action `a` is enabled in `x`, can fail, and failing leads to `x'`.
    pub fail: Bdd,
    /// `(x, x')`: some legal human action leads from `x` to `x'`.
    pub human: Bdd,
}

impl SymbolicMdp {
    /// The current variables of the state meta-variables.
    pub fn state_vars(&self) -> Vec<u32> {
        self.layout
            .vars(&self.layout.state, crate::encoding::Copy::Cur)
    }
}

impl SymbolicMdp {
    /// Marks a policy table made from this MDP's states as a quotient table (`class`,
    /// `occupancy`) and records its classes (`occupancy`'s one class goes unrecorded, as
    /// policy files always had it).
    pub(crate) fn mark_quotient(&self, d: &Domain, t: &mut crate::policy::PolicyTable) {
        if let Some(c) = &self.classes {
            t.quotient = true;
            if self.encoding == EncodingKind::Class {
                t.classes = c.names(d);
            }
        }
    }
}
