//! The symbolic MDP: a plain bundle of decision diagrams and the variable layout.

pub use super::managers::Dd;
pub use super::rules::GameRelations;
use super::rules::{Eq1, Rules};
use crate::dd::{Add, Bdd, DdError};
use crate::domain::{Classes, Domain, LocId, RobotAction, State, ELSE};
use crate::encoding::{EncodingKind, Layout};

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

/// What a reordering did, for the report: the search, its counts and time, and the order it
/// left (variable names from the top level down, as an ordering file's `levels`).
#[derive(Clone, Debug)]
pub struct Reordered {
    /// The search.
    pub method: super::settings::ReorderMethod,
    /// How many reorderings ran (`once`: 1).
    pub runs: u32,
    /// Nodes before the first and after the last, moves and time of all.
    pub stats: crate::dd::ReorderStats,
    /// The variables from the top level down.
    pub order: Vec<String>,
}

/// The symbolic MDP of a scenario under one encoding.
pub struct SymbolicMdp {
    /// The reordering done after the relation was built (`--reorder once`).
    pub reordered: Option<Reordered>,
    /// The managers.
    pub dd: Dd,
    /// The meta-variables and their order.
    pub layout: Layout,
    /// The encoding.
    pub encoding: EncodingKind,
    /// The meaning of each value of the action variable.
    pub actions: Vec<SymAction>,
    /// `T(action, x, x')`: Eq. 1, 0 where the action is not enabled; it equals
    /// `robot + [enabled] * human`. Built only for `--relation monolithic`.
    pub trans: Option<Add>,
    /// `(a, x, x')` where the robot's part of Eq. 1 is positive.
    pub robot01: Bdd,
    /// `(x, x')` where the human's part of Eq. 1 is positive.
    pub human01: Bdd,
    /// `(action, x)` where the action is enabled.
    pub enabled: Bdd,
    /// The initial state (current variables).
    pub initial: Bdd,
    /// Each atom of the task as a BDD over current variables.
    pub labels: Vec<Bdd>,
    /// The `integer` encoding's state numbers (empty otherwise).
    pub integer_states: Vec<State>,
    /// The moves of the reactive game, as relations (made from the rules on first use).
    game: std::sync::OnceLock<GameRelations>,
    /// The classes of the quotient (`class` and `occupancy`; `None` otherwise).
    pub classes: Option<Classes>,
    /// The transition relation's form (set by [`super::build_model`]).
    pub(crate) relation: super::settings::Relation,
    /// The rules Eq. 1 is assembled from (`None` when it was given whole).
    rules: Option<Rules>,
    /// Eq. 1's ADDs, made from the rules on first use.
    eq1: std::sync::OnceLock<Eq1>,
}

/// What a builder gives besides the rules of Eq. 1: the initial state, the labels, the
/// classes.
pub(crate) struct Parts {
    pub initial: Bdd,
    pub labels: Vec<Bdd>,
    pub classes: Option<Classes>,
}

impl SymbolicMdp {
    /// What reordering did: `--reorder once`'s, or `--reorder auto`'s so far (every
    /// reordering of the run, with the order now).
    pub fn reordering(&self) -> Option<Reordered> {
        if let Some(r) = &self.reordered {
            return Some(r.clone());
        }
        let (method, runs, stats) = self.dd.auto.as_ref()?.summary()?;
        Some(Reordered {
            method,
            runs,
            stats,
            order: self.level_names(),
        })
    }

    /// The variables' names from the top level down: the order the managers are in now
    /// (after any reordering), as an ordering file's `levels` lists them.
    pub fn level_names(&self) -> Vec<String> {
        self.dd
            .bm
            .order()
            .iter()
            .map(|&v| self.layout.var_names[v as usize].clone())
            .collect()
    }

    /// The MDP from the rules: the relation's BDDs now, Eq. 1's ADDs on first use.
    pub(crate) fn from_rules(
        dd: Dd,
        layout: Layout,
        encoding: EncodingKind,
        actions: Vec<SymAction>,
        rules: Rules,
        parts: Parts,
    ) -> Result<Self, DdError> {
        let moves = rules.relation(&dd, &layout)?;
        Ok(SymbolicMdp {
            dd,
            layout,
            encoding,
            actions,
            trans: None,
            robot01: moves.robot,
            human01: moves.human,
            enabled: moves.enabled,
            initial: parts.initial,
            labels: parts.labels,
            integer_states: Vec::new(),
            game: std::sync::OnceLock::new(),
            classes: parts.classes,
            relation: super::settings::Relation::Partitioned,
            reordered: None,
            rules: Some(rules),
            eq1: std::sync::OnceLock::new(),
        })
    }

    /// The MDP from Eq. 1's ADDs given whole (the `integer` encoding's enumeration), with
    /// the game's relations.
    pub(crate) fn from_eq1(
        dd: Dd,
        layout: Layout,
        actions: Vec<SymAction>,
        (eq1, enabled, game): (Eq1, Bdd, GameRelations),
        parts: Parts,
        integer_states: Vec<State>,
    ) -> Result<Self, DdError> {
        let cell = std::sync::OnceLock::new();
        let robot01 = eq1.robot.to_bdd(&dd.bm, |v| v > 0.0)?;
        let human01 = eq1.human.to_bdd(&dd.bm, |v| v > 0.0)?;
        let _ = cell.set(eq1);
        let game_cell = std::sync::OnceLock::new();
        let _ = game_cell.set(game);
        Ok(SymbolicMdp {
            dd,
            layout,
            encoding: EncodingKind::Integer,
            actions,
            trans: None,
            robot01,
            human01,
            enabled,
            initial: parts.initial,
            labels: parts.labels,
            integer_states,
            game: game_cell,
            classes: parts.classes,
            relation: super::settings::Relation::Partitioned,
            reordered: None,
            rules: None,
            eq1: cell,
        })
    }

    /// Eq. 1's ADDs (assembled from the rules on the first call).
    ///
    /// # Errors
    /// [`DdError`] when a manager is full or the deadline passes.
    pub(crate) fn eq1(&self) -> Result<&Eq1, DdError> {
        self.made_once(&self.eq1, |r| r.eq1(&self.dd, &self.layout, None))
    }

    /// Eq. 1's ADDs within the states `care` (over current variables), equal there to
    /// [`SymbolicMdp::eq1`]'s to the last bit: made from the rules (not kept) unless the
    /// whole ADDs exist already. The solvers' matrices need only the reachable rows, and a
    /// quotient's ADDs over every assignment can be far larger.
    ///
    /// # Errors
    /// [`DdError`] when a manager is full or the deadline passes.
    pub(crate) fn eq1_within(&self, care: &Bdd) -> Result<std::borrow::Cow<'_, Eq1>, DdError> {
        match (self.eq1.get(), &self.rules) {
            (None, Some(r)) => Ok(std::borrow::Cow::Owned(r.eq1(
                &self.dd,
                &self.layout,
                Some(care),
            )?)),
            _ => self.eq1().map(std::borrow::Cow::Borrowed),
        }
    }

    /// The reactive game's relations (made from the rules on the first call).
    ///
    /// # Errors
    /// [`DdError`] when a manager is full or the deadline passes.
    pub fn game(&self) -> Result<&GameRelations, DdError> {
        self.made_once(&self.game, |r| {
            r.game(&self.dd, &self.layout, &self.human01)
        })
    }

    /// The value in `cell`, made from the rules on the first call (an MDP built whole, by
    /// [`SymbolicMdp::from_eq1`], has every cell set).
    fn made_once<'a, T>(
        &'a self,
        cell: &'a std::sync::OnceLock<T>,
        make: impl FnOnce(&Rules) -> Result<T, DdError>,
    ) -> Result<&'a T, DdError> {
        if let Some(v) = cell.get() {
            return Ok(v);
        }
        let rules = self
            .rules
            .as_ref()
            .expect("an MDP without its rules has every part given whole");
        let v = make(rules)?;
        Ok(cell.get_or_init(|| v))
    }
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
