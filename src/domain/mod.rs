//! # Manipulation domain (SPEC 3)
//!
//! The validated domain of a scenario: locations (the gripper, the `else` region and the
//! named table locations with their `rests_on` constraints), objects, the robot's and the
//! human's action rules, and the combined distribution of Eq. 1 of the paper. Both engines
//! read it: the explicit one through the per-state API ([`Domain::robot_actions`],
//! [`Domain::transition`], [`Domain::label`]), the symbolic one through the public rule
//! data (locations, weights, reach sets), so that it can build the same model from the
//! rules without enumerating states.
//!
//! Invariants kept by construction (the scenario reader checks them): location 0 is the
//! gripper, 1 is `else`, names are unique, `rests_on` is acyclic and names only named
//! locations, every probability lies in [0, 1], weights are finite and non-negative, and
//! the initial state is physically valid.

mod actions;
mod atoms;
mod classes;
mod state;

pub use actions::{merge_outcomes, HumanAction, HumanDistribution, RobotAction};
pub use atoms::DomainAtom;
pub use classes::Classes;
pub use state::State;

/// Index of a location: 0 is the gripper, 1 is `else`, 2.. are the named locations.
pub type LocId = u16;
/// Index of an object, in scenario file order.
pub type ObjId = u16;
/// Index of a human position, in scenario file order (0 when there are no positions).
pub type PosId = u16;

/// The robot's end effector: capacity 1, only the robot reaches it.
pub const GRIPPER: LocId = 0;
/// Everywhere not named: unbounded capacity, never blocked.
pub const ELSE: LocId = 1;

/// A place an object can be.
#[derive(Clone, Debug, PartialEq)]
pub struct Location {
    /// Name as written (`gripper`, `else`, or the scenario's name).
    pub name: String,
    /// Locations that must be occupied before an object can be put here.
    pub rests_on: Vec<LocId>,
    /// Locations that rest on this one: while any is occupied, nothing can be taken from
    /// here.
    pub below_of: Vec<LocId>,
}

impl Location {
    /// Whether this location holds at most one object (all but `else`).
    pub fn is_bounded(id: LocId) -> bool {
        id != ELSE
    }
}

/// A movable object.
#[derive(Clone, Debug, PartialEq)]
pub struct Object {
    /// Name as written.
    pub name: String,
    /// Probability that a robot pick or place of this object has its effect.
    pub success: f64,
}

/// A place the human can stand, with the locations within reach from there.
#[derive(Clone, Debug, PartialEq)]
pub struct Position {
    /// Name as written.
    pub name: String,
    /// `reach[l]` is true when the human can take from and put at location `l` from here.
    pub reach: Vec<bool>,
}

/// What a failed robot action does.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum OnFailure {
    /// The state is unchanged.
    Stay,
    /// A failed place leaves the object in `else`; a failed pick changes nothing.
    Drop,
}

/// The robot's side of the model.
#[derive(Clone, Debug, PartialEq)]
pub struct RobotModel {
    /// The default success probability `P_s` (objects may override it).
    pub success: f64,
    /// Effect of a failed action.
    pub on_failure: OnFailure,
    /// Whether the robot has an explicit `wait` action.
    pub wait: bool,
}

/// The human's side of the model: when and how it interrupts.
#[derive(Clone, Debug, PartialEq)]
pub struct HumanModel {
    /// `P_e(noop | s)` whenever some other human action is legal (and has weight).
    pub noop: f64,
    /// Weight factor of moving each object.
    pub w_object: Vec<f64>,
    /// Weight factor of taking from each location.
    pub w_from: Vec<f64>,
    /// Weight factor of putting at each location.
    pub w_to: Vec<f64>,
    /// Weight of walking to each position.
    pub w_step: Vec<f64>,
    /// The positions; empty when the human does not move.
    pub positions: Vec<Position>,
}

/// A validated manipulation domain with its initial state.
#[derive(Clone, Debug, PartialEq)]
pub struct Domain {
    /// All locations, gripper and `else` first.
    pub locations: Vec<Location>,
    /// All objects.
    pub objects: Vec<Object>,
    /// The robot model.
    pub robot: RobotModel,
    /// The human model.
    pub human: HumanModel,
    /// The initial state `s0`.
    pub initial: State,
}

impl Domain {
    /// Number of locations, gripper and `else` included.
    pub fn num_locations(&self) -> usize {
        self.locations.len()
    }

    /// Number of objects.
    pub fn num_objects(&self) -> usize {
        self.objects.len()
    }

    /// Number of human positions, at least 1 (a human without positions stands in one place).
    pub fn num_positions(&self) -> usize {
        self.human.positions.len().max(1)
    }

    /// Whether the human can reach location `l` from position `p`.
    pub fn reaches(&self, p: PosId, l: LocId) -> bool {
        if l == GRIPPER {
            return false;
        }
        match self.human.positions.get(p as usize) {
            Some(pos) => pos.reach[l as usize],
            None => true,
        }
    }

    /// The location with this name.
    pub fn location_id(&self, name: &str) -> Option<LocId> {
        self.locations
            .iter()
            .position(|l| l.name == name)
            .map(|i| i as LocId)
    }

    /// The object with this name.
    pub fn object_id(&self, name: &str) -> Option<ObjId> {
        self.objects
            .iter()
            .position(|o| o.name == name)
            .map(|i| i as ObjId)
    }

    /// The position with this name.
    pub fn position_id(&self, name: &str) -> Option<PosId> {
        self.human
            .positions
            .iter()
            .position(|p| p.name == name)
            .map(|i| i as PosId)
    }

    /// How many objects are at each location in `s`.
    pub fn counts(&self, s: &State) -> Vec<u16> {
        let mut c = vec![0u16; self.locations.len()];
        for o in 0..self.objects.len() {
            c[s.loc(o as ObjId) as usize] += 1;
        }
        c
    }

    /// Whether `s` is physically valid: capacities hold (one object at most in the gripper
    /// and in each named location) and every occupied location's `rests_on` are occupied.
    ///
    /// # Errors
    /// A sentence naming the first violated constraint.
    pub fn check_valid(&self, s: &State) -> Result<(), String> {
        if s.num_objects() != self.objects.len() {
            return Err(format!(
                "state has {} objects, domain has {}",
                s.num_objects(),
                self.objects.len()
            ));
        }
        for o in 0..self.objects.len() {
            if s.loc(o as ObjId) as usize >= self.locations.len() {
                return Err(format!(
                    "object {} is at an unknown location",
                    self.objects[o].name
                ));
            }
        }
        if s.human() as usize >= self.num_positions() {
            return Err("the human is at an unknown position".into());
        }
        let c = self.counts(s);
        for (l, loc) in self.locations.iter().enumerate() {
            if Location::is_bounded(l as LocId) && c[l] > 1 {
                let who: Vec<&str> = (0..self.objects.len())
                    .filter(|&o| s.loc(o as ObjId) as usize == l)
                    .map(|o| self.objects[o].name.as_str())
                    .collect();
                return Err(format!(
                    "{} objects at {} (capacity 1): {}",
                    c[l],
                    loc.name,
                    who.join(", ")
                ));
            }
            if c[l] > 0 {
                if let Some(&r) = loc.rests_on.iter().find(|&&r| c[r as usize] == 0) {
                    return Err(format!(
                        "an object is at {} but {} (which it rests on) is empty",
                        loc.name, self.locations[r as usize].name
                    ));
                }
            }
        }
        Ok(())
    }

    /// Reads a state from `red=top,yellow=left,blue=else[,human=near]`: every object must be
    /// named once; the human's position defaults to the first one.
    ///
    /// # Errors
    /// A sentence naming the unknown or missing name, or the broken physical constraint.
    pub fn parse_state(&self, text: &str) -> Result<State, String> {
        let mut locs: Vec<Option<LocId>> = vec![None; self.objects.len()];
        let mut pos: Option<PosId> = None;
        for part in text.split(',').map(str::trim).filter(|p| !p.is_empty()) {
            let (k, v) = part
                .split_once('=')
                .or_else(|| part.split_once('@'))
                .ok_or_else(|| format!("`{part}`: expected object=location"))?;
            let (k, v) = (k.trim(), v.trim());
            if k == "human" {
                let p = self.position_id(v).ok_or_else(|| {
                    format!(
                        "unknown human position `{v}` (positions: {})",
                        self.position_names().join(", ")
                    )
                })?;
                pos = Some(p);
                continue;
            }
            let o = self.object_id(k).ok_or_else(|| {
                format!(
                    "unknown object `{k}` (objects: {})",
                    self.object_names().join(", ")
                )
            })?;
            let l = self.location_id(v).ok_or_else(|| {
                format!(
                    "unknown location `{v}` for {k} (locations: {})",
                    self.location_names().join(", ")
                )
            })?;
            if locs[o as usize].replace(l).is_some() {
                return Err(format!("object `{k}` is given twice"));
            }
        }
        let missing: Vec<&str> = (0..self.objects.len())
            .filter(|&o| locs[o].is_none())
            .map(|o| self.objects[o].name.as_str())
            .collect();
        if !missing.is_empty() {
            return Err(format!("no location given for {}", missing.join(", ")));
        }
        let locs: Vec<LocId> = locs.into_iter().flatten().collect();
        let s = State::new(&locs, pos.unwrap_or(0));
        self.check_valid(&s)
            .map_err(|e| format!("not a physically valid state: {e}"))?;
        Ok(s)
    }

    /// Names of all locations, in index order.
    pub fn location_names(&self) -> Vec<&str> {
        self.locations.iter().map(|l| l.name.as_str()).collect()
    }

    /// Names of all objects, in index order.
    pub fn object_names(&self) -> Vec<&str> {
        self.objects.iter().map(|o| o.name.as_str()).collect()
    }

    /// Names of all human positions, in index order.
    pub fn position_names(&self) -> Vec<&str> {
        self.human
            .positions
            .iter()
            .map(|p| p.name.as_str())
            .collect()
    }

    /// A state written for people: `red@left yellow@right blue@else`, then `human@near`
    /// when the human has positions.
    pub fn show_state(&self, s: &State) -> String {
        let mut parts: Vec<String> = (0..self.objects.len())
            .map(|o| {
                format!(
                    "{}@{}",
                    self.objects[o].name,
                    self.locations[s.loc(o as ObjId) as usize].name
                )
            })
            .collect();
        if !self.human.positions.is_empty() {
            parts.push(format!(
                "human@{}",
                self.human.positions[s.human() as usize].name
            ));
        }
        parts.join(" ")
    }

    /// The state in the `policy --state` syntax: `red=left,yellow=right,blue=else`.
    pub fn state_assignment(&self, s: &State) -> String {
        let mut parts: Vec<String> = (0..self.objects.len())
            .map(|o| {
                format!(
                    "{}={}",
                    self.objects[o].name,
                    self.locations[s.loc(o as ObjId) as usize].name
                )
            })
            .collect();
        if !self.human.positions.is_empty() {
            parts.push(format!(
                "human={}",
                self.human.positions[s.human() as usize].name
            ));
        }
        parts.join(",")
    }

    /// The canonical representative of a state's occupancy class: objects, in order, fill
    /// the occupied bounded locations in location order (the gripper first), the rest are
    /// in `else`; the human's position is kept.
    pub fn canonical(&self, s: &State) -> State {
        self.canonical_in(s, &Classes::one(self.objects.len()))
    }

    /// Whether objects are interchangeable for the robot and the human: every object has the
    /// same success probability and the same weight. (A task that names no object is the
    /// other half of the condition for the `occupancy` quotient.)
    pub fn objects_interchangeable(&self) -> Result<(), String> {
        if let Some(o) = self
            .objects
            .iter()
            .find(|o| o.success != self.objects[0].success)
        {
            return Err(format!(
                "object {} has success {} but {} has {}",
                o.name, o.success, self.objects[0].name, self.objects[0].success
            ));
        }
        if let Some(i) =
            (0..self.objects.len()).find(|&i| self.human.w_object[i] != self.human.w_object[0])
        {
            return Err(format!(
                "human.weights.object gives {} its own weight",
                self.objects[i].name
            ));
        }
        Ok(())
    }
}
