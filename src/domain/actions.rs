//! Robot and human actions, their preconditions and effects, and Eq. 1.

use super::{Domain, LocId, ObjId, OnFailure, PosId, State, ELSE, GRIPPER};

/// A robot action (the strategic choice).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum RobotAction {
    /// Pick an object up into the gripper.
    Pick(ObjId),
    /// Put the held object at a location (`else` or a named one).
    Place(ObjId, LocId),
    /// Do nothing and let the human act.
    Wait,
}

/// A human action (chosen by the human's distribution, never strategic).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum HumanAction {
    /// The human does nothing; the robot's action takes effect.
    Noop,
    /// The human moves an object between two locations it reaches.
    Move {
        /// The object.
        obj: ObjId,
        /// Where it was.
        from: LocId,
        /// Where it goes.
        to: LocId,
    },
    /// The human walks to another position.
    Step(PosId),
}

/// The human's distribution in one state, `P_e(. | s)`.
#[derive(Clone, Debug, PartialEq)]
pub struct HumanDistribution {
    /// Probability that the human does nothing.
    pub noop: f64,
    /// Every other legal action with positive probability, its result and its probability.
    pub moves: Vec<(HumanAction, State, f64)>,
}

impl Domain {
    /// Whether an object can be taken from `l` in a state with these `counts`: the `else`
    /// region never blocks; a named location blocks while something rests on it.
    pub fn can_take_from(&self, l: LocId, counts: &[u16]) -> bool {
        l == ELSE
            || self.locations[l as usize]
                .below_of
                .iter()
                .all(|&a| counts[a as usize] == 0)
    }

    /// Whether an object can be put at `l` (`else` or named) in a state with these `counts`
    /// (the moving object already removed): `else` always; a named location when it is empty
    /// and everything it rests on is occupied.
    pub fn can_put_at(&self, l: LocId, counts: &[u16]) -> bool {
        l == ELSE
            || (l != GRIPPER
                && counts[l as usize] == 0
                && self.locations[l as usize]
                    .rests_on
                    .iter()
                    .all(|&r| counts[r as usize] > 0))
    }

    /// The robot actions enabled in `s`, in a fixed order (picks by object, places by
    /// location, then `wait`). Never empty: a state without any enabled action gets `wait`.
    pub fn robot_actions(&self, s: &State) -> Vec<RobotAction> {
        let counts = self.counts(s);
        let mut out = Vec::new();
        match s.held() {
            None => {
                for o in 0..self.objects.len() as ObjId {
                    if self.can_take_from(s.loc(o), &counts) {
                        out.push(RobotAction::Pick(o));
                    }
                }
            }
            Some(o) => {
                for l in ELSE..self.locations.len() as LocId {
                    if self.can_put_at(l, &counts) {
                        out.push(RobotAction::Place(o, l));
                    }
                }
            }
        }
        if self.robot.wait || out.is_empty() {
            out.push(RobotAction::Wait);
        }
        out
    }

    /// `P_s(. | s, a)`: the outcomes of robot action `a` when the human does not interrupt,
    /// zero-probability outcomes dropped, equal outcomes merged.
    pub fn robot_outcomes(&self, s: &State, a: RobotAction) -> Vec<(State, f64)> {
        let (o, target) = match a {
            RobotAction::Wait => return vec![(s.clone(), 1.0)],
            RobotAction::Pick(o) => (o, GRIPPER),
            RobotAction::Place(o, l) => (o, l),
        };
        let p = self.objects[o as usize].success;
        let fail = match (a, self.robot.on_failure) {
            (RobotAction::Place(..), OnFailure::Drop) => s.with_loc(o, ELSE),
            _ => s.clone(),
        };
        let mut out = Vec::with_capacity(2);
        push_merged(&mut out, s.with_loc(o, target), p);
        push_merged(&mut out, fail, 1.0 - p);
        out
    }

    /// The state after robot action `a` succeeds in `s`.
    pub fn robot_effect(&self, s: &State, a: RobotAction) -> State {
        match a {
            RobotAction::Pick(o) => s.with_loc(o, GRIPPER),
            RobotAction::Place(o, l) => s.with_loc(o, l),
            RobotAction::Wait => s.clone(),
        }
    }

    /// The state after robot action `a` fails in `s`, or `None` when it cannot fail
    /// (`wait`, or success probability 1).
    pub fn robot_failure(&self, s: &State, a: RobotAction) -> Option<State> {
        let o = match a {
            RobotAction::Pick(o) | RobotAction::Place(o, _) => o,
            RobotAction::Wait => return None,
        };
        if self.objects[o as usize].success >= 1.0 {
            return None;
        }
        Some(match (a, self.robot.on_failure) {
            (RobotAction::Place(..), OnFailure::Drop) => s.with_loc(o, ELSE),
            _ => s.clone(),
        })
    }

    /// The legal human actions other than `noop` in `s`, with their weights (zero weights
    /// included), in a fixed order (moves by object and target, then steps).
    pub fn human_actions(&self, s: &State) -> Vec<(HumanAction, f64)> {
        let mut counts = self.counts(s);
        let p = s.human();
        let h = &self.human;
        let mut out = Vec::new();
        for o in 0..self.objects.len() as ObjId {
            let from = s.loc(o);
            if from == GRIPPER || !self.reaches(p, from) || !self.can_take_from(from, &counts) {
                continue;
            }
            counts[from as usize] -= 1;
            for to in ELSE..self.locations.len() as LocId {
                if to != from && self.reaches(p, to) && self.can_put_at(to, &counts) {
                    let w = h.w_object[o as usize] * h.w_from[from as usize] * h.w_to[to as usize];
                    out.push((HumanAction::Move { obj: o, from, to }, w));
                }
            }
            counts[from as usize] += 1;
        }
        for q in 0..h.positions.len() as PosId {
            if q != p {
                out.push((HumanAction::Step(q), h.w_step[q as usize]));
            }
        }
        out
    }

    /// The state after human action `e` in `s`.
    pub fn human_effect(&self, s: &State, e: HumanAction) -> State {
        match e {
            HumanAction::Noop => s.clone(),
            HumanAction::Move { obj, to, .. } => s.with_loc(obj, to),
            HumanAction::Step(q) => s.with_human(q),
        }
    }

    /// `P_e(. | s)`: `noop` gets `human.noop` when some other legal action has positive
    /// weight, else 1; the rest is split over the legal actions in proportion to weight.
    pub fn human_distribution(&self, s: &State) -> HumanDistribution {
        let acts = self.human_actions(s);
        let total: f64 = acts.iter().map(|(_, w)| w).sum();
        if total <= 0.0 || self.human.noop >= 1.0 {
            return HumanDistribution {
                noop: 1.0,
                moves: Vec::new(),
            };
        }
        let rest = 1.0 - self.human.noop;
        let moves = acts
            .into_iter()
            .filter(|(_, w)| *w > 0.0)
            .map(|(e, w)| (e, self.human_effect(s, e), rest * w / total))
            .collect();
        HumanDistribution {
            noop: self.human.noop,
            moves,
        }
    }

    /// Eq. 1: `P(s, a, .) = P_e(noop|s) P_s(.|s,a) + sum_e P_e(e|s) [. = T_e(s,e)]`, with
    /// zero-probability outcomes dropped and equal outcomes merged; robot outcomes first.
    pub fn transition(&self, s: &State, a: RobotAction) -> Vec<(State, f64)> {
        self.combine(&self.human_distribution(s), s, a)
    }

    /// Eq. 1 for a human distribution already computed for `s` (it does not depend on `a`).
    pub fn combine(&self, h: &HumanDistribution, s: &State, a: RobotAction) -> Vec<(State, f64)> {
        let mut robot = Vec::with_capacity(2);
        if h.noop > 0.0 {
            for (t, p) in self.robot_outcomes(s, a) {
                push_merged(&mut robot, t, h.noop * p);
            }
        }
        merge_outcomes(robot, h.moves.iter().map(|(_, t, p)| (t.clone(), *p)))
    }

    /// Number of robot action identifiers: one per pick, one per (object, place target),
    /// and `wait`.
    pub fn num_action_ids(&self) -> usize {
        let n = self.objects.len();
        n + n * (self.locations.len() - 1) + 1
    }

    /// The dense identifier of a robot action, stable for a domain (used to encode the
    /// choice and to name actions in reports).
    pub fn action_id(&self, a: RobotAction) -> usize {
        let n = self.objects.len();
        match a {
            RobotAction::Pick(o) => o as usize,
            RobotAction::Place(o, l) => {
                n + o as usize * (self.locations.len() - 1) + (l as usize - 1)
            }
            RobotAction::Wait => n + n * (self.locations.len() - 1),
        }
    }

    /// The robot action with this identifier.
    ///
    /// # Panics
    /// When `id >= num_action_ids()`.
    pub fn action_of(&self, id: usize) -> RobotAction {
        let n = self.objects.len();
        let places = self.locations.len() - 1;
        assert!(id < self.num_action_ids(), "action id {id} out of range");
        if id < n {
            RobotAction::Pick(id as ObjId)
        } else if id < n + n * places {
            let k = id - n;
            RobotAction::Place((k / places) as ObjId, (k % places + 1) as LocId)
        } else {
            RobotAction::Wait
        }
    }

    /// An action written for people: `pick(blue)`, `place(blue,top)`, `wait`.
    pub fn show_action(&self, a: RobotAction) -> String {
        match a {
            RobotAction::Pick(o) => format!("pick({})", self.objects[o as usize].name),
            RobotAction::Place(o, l) => {
                format!(
                    "place({},{})",
                    self.objects[o as usize].name, self.locations[l as usize].name
                )
            }
            RobotAction::Wait => "wait".into(),
        }
    }

    /// The action with this printed name (as [`Domain::show_action`] writes it).
    pub fn parse_action(&self, text: &str) -> Option<RobotAction> {
        let t: String = text.chars().filter(|c| !c.is_whitespace()).collect();
        (0..self.num_action_ids())
            .map(|i| self.action_of(i))
            .find(|&a| self.show_action(a) == t)
    }

    /// A human action written for people.
    pub fn show_human_action(&self, e: HumanAction) -> String {
        match e {
            HumanAction::Noop => "noop".into(),
            HumanAction::Move { obj, from, to } => format!(
                "move({},{},{})",
                self.objects[obj as usize].name,
                self.locations[from as usize].name,
                self.locations[to as usize].name
            ),
            HumanAction::Step(p) => format!("step({})", self.human.positions[p as usize].name),
        }
    }
}

/// Eq. 1's sum of its two parts: the robot's outcomes (already scaled by `P_e(noop | s)`,
/// pairwise different, none of probability 0) and then the human's results, each added to
/// an equal robot outcome or appended. Outcomes are named by `K`: states, or their numbers
/// (the explicit engine's exploration names each human result once for all actions).
/// Human results differ pairwise (each changes one object or the position in its own
/// way), so they only need merging with the at most two robot outcomes.
pub fn merge_outcomes<K: PartialEq>(
    robot: Vec<(K, f64)>,
    human: impl IntoIterator<Item = (K, f64)>,
) -> Vec<(K, f64)> {
    let mut out = robot;
    let r = out.len();
    for (t, p) in human {
        match out[..r].iter_mut().find(|(u, _)| *u == t) {
            Some(e) => e.1 += p,
            None => out.push((t, p)),
        }
    }
    out
}

/// Adds an outcome, merging it with an equal one already present; drops zero probabilities.
fn push_merged(out: &mut Vec<(State, f64)>, s: State, p: f64) {
    if p <= 0.0 {
        return;
    }
    if let Some(e) = out.iter_mut().find(|(t, _)| *t == s) {
        e.1 += p;
    } else {
        out.push((s, p));
    }
}
