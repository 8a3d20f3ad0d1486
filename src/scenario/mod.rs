//! # Scenario files (SPEC 2)
//!
//! Reads `specs/*.toml` into a validated [`Domain`](crate::domain::Domain) and a parsed,
//! macro-expanded task. Every rule of SPEC 2 is checked here, and each failure is a
//! [`ScenarioError`] naming the file, the key and (where TOML gives a span) the line; LTLf
//! syntax errors add the column with a caret under the spot. Nothing in this module panics
//! on any input. This module and its siblings `report` and `cli` are the only ones that do
//! I/O.

mod raw;

use std::collections::{BTreeMap, HashMap};
use std::fmt;
use std::ops::Range;
use std::path::Path;

use toml::Spanned;

use crate::domain::{
    Domain, DomainAtom, HumanModel, LocId, Location, Object, OnFailure, Position, RobotModel,
    State, ELSE, GRIPPER,
};
use crate::ltlf::{self, Atom, Formula, LtlfError};
use raw::{Name, NameMap, Num, RawScenario, RawTask};

/// Largest number of named locations accepted (grid cells included).
pub const MAX_LOCATIONS: usize = 1000;
/// Largest number of objects accepted.
pub const MAX_OBJECTS: usize = 250;
/// Largest number of distinct atoms a task may use (labels are 64-bit sets).
pub const MAX_ATOMS: usize = 64;

/// Predicates of SPEC 4; a macro may not take one of these names.
pub const PREDICATES: &[&str] = &["at", "occupied", "empty", "holding", "human_at"];

/// What is wrong with a scenario file, and where.
#[derive(Debug, Clone, PartialEq)]
pub struct ScenarioError {
    /// The file as given on the command line (or a label for in-memory text).
    pub file: String,
    /// The TOML key path of the offending value, such as `domain.objects[2].at`.
    pub key: Option<String>,
    /// 1-based line in the file.
    pub line: Option<usize>,
    /// What is wrong.
    pub message: String,
    /// A picture of the spot (the LTLf formula with a caret), when there is one.
    pub detail: Option<String>,
}

impl fmt::Display for ScenarioError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.file)?;
        if let Some(l) = self.line {
            write!(f, ":{l}")?;
        }
        write!(f, ": ")?;
        if let Some(k) = &self.key {
            write!(f, "{k}: ")?;
        }
        write!(f, "{}", self.message)?;
        if let Some(d) = &self.detail {
            write!(f, "\n{d}")?;
        }
        Ok(())
    }
}

impl std::error::Error for ScenarioError {}

/// The task of a scenario: the formula as written, and its expanded, domain-resolved form.
#[derive(Clone, Debug, PartialEq)]
pub struct Task {
    /// `task.ltlf` as written.
    pub text: String,
    /// `task.define`, each macro as written.
    pub defines: BTreeMap<String, String>,
    /// The formula with every macro expanded.
    pub formula: Formula,
    /// The distinct atoms of `formula`, in order of first occurrence.
    pub atoms: Vec<Atom>,
    /// `atoms` resolved against the domain.
    pub resolved: Vec<DomainAtom>,
}

impl Task {
    /// Whether the task names a particular object (then the `occupancy` quotient is not
    /// exact).
    pub fn names_object(&self) -> bool {
        self.resolved.iter().any(DomainAtom::names_object)
    }
}

/// A validated scenario: domain plus task.
#[derive(Clone, Debug, PartialEq)]
pub struct Scenario {
    /// `name`, or the file stem.
    pub name: String,
    /// `description`, or empty.
    pub description: String,
    /// The manipulation domain with its initial state.
    pub domain: Domain,
    /// The LTLf task.
    pub task: Task,
    /// Where it was read from.
    pub source: String,
}

impl Scenario {
    /// The classes of interchangeable objects of the `class` encoding (objects alike for
    /// the robot and the human, those the task names alone), with a sentence per class
    /// saying what sets it apart.
    pub fn classes(&self) -> (crate::domain::Classes, Vec<String>) {
        self.domain.classes(&self.task.resolved)
    }

    /// Whether the `occupancy` encoding is an exact quotient of this scenario: objects are
    /// interchangeable (same success, same weight) and the task names no object.
    ///
    /// # Errors
    /// A sentence saying which object is named or singled out.
    pub fn occupancy_allowed(&self) -> Result<(), String> {
        if let Some(a) = self
            .task
            .atoms
            .iter()
            .zip(&self.task.resolved)
            .find(|(_, r)| r.names_object())
        {
            return Err(format!("the task names an object (`{}`)", a.0));
        }
        self.domain.objects_interchangeable()
    }
}

/// Reads and validates a scenario file.
///
/// # Errors
/// A [`ScenarioError`] for an unreadable file or any broken rule of SPEC 2.
pub fn load(path: &Path) -> Result<Scenario, ScenarioError> {
    let file = path.display().to_string();
    let text = std::fs::read_to_string(path).map_err(|e| ScenarioError {
        file: file.clone(),
        key: None,
        line: None,
        message: format!("cannot read the scenario file: {e}"),
        detail: None,
    })?;
    let stem = path
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default();
    parse_str(&text, &file, &stem)
}

/// Validates scenario text; `file` labels errors and `default_name` is used when the file
/// has no `name`.
///
/// # Errors
/// A [`ScenarioError`] for any broken rule of SPEC 2.
pub fn parse_str(text: &str, file: &str, default_name: &str) -> Result<Scenario, ScenarioError> {
    let cx = Cx { src: text, file };
    let raw: RawScenario = toml::from_str(text).map_err(|e| {
        let span = e.span();
        ScenarioError {
            file: file.to_string(),
            key: None,
            line: span.as_ref().map(|s| cx.line(s.start)),
            message: format!("invalid TOML: {}", e.message().trim()),
            detail: span.and_then(|s| cx.snippet(s)),
        }
    })?;
    cx.validate(raw, default_name)
}

struct Cx<'a> {
    src: &'a str,
    file: &'a str,
}

fn is_identifier(s: &str) -> bool {
    let mut c = s.chars();
    matches!(c.next(), Some(ch) if ch.is_ascii_alphabetic() || ch == '_')
        && c.all(|ch| ch.is_ascii_alphanumeric() || ch == '_')
}

impl Cx<'_> {
    fn line(&self, byte: usize) -> usize {
        self.src.as_bytes()[..byte.min(self.src.len())]
            .iter()
            .filter(|&&b| b == b'\n')
            .count()
            + 1
    }

    fn snippet(&self, span: Range<usize>) -> Option<String> {
        let start = span.start.min(self.src.len());
        let line_start = self.src[..start].rfind('\n').map(|i| i + 1).unwrap_or(0);
        let line_end = self.src[start..]
            .find('\n')
            .map(|i| start + i)
            .unwrap_or(self.src.len());
        let line = &self.src[line_start..line_end];
        let col = self.src[line_start..start].chars().count();
        let width = self
            .src
            .get(start..span.end.min(line_end))
            .map(|s| s.chars().count())
            .unwrap_or(1)
            .max(1);
        Some(format!(
            "  {line}\n  {}{}",
            " ".repeat(col),
            "^".repeat(width)
        ))
    }

    fn err(
        &self,
        key: impl Into<String>,
        span: Option<Range<usize>>,
        message: impl Into<String>,
    ) -> ScenarioError {
        ScenarioError {
            file: self.file.to_string(),
            key: Some(key.into()),
            line: span.map(|s| self.line(s.start)),
            message: message.into(),
            detail: None,
        }
    }

    fn prob(&self, key: &str, v: &Spanned<Num>) -> Result<f64, ScenarioError> {
        let x = v.get_ref().0;
        if !(0.0..=1.0).contains(&x) {
            return Err(self.err(
                key,
                Some(v.span()),
                format!("probability {x} is outside [0, 1]"),
            ));
        }
        Ok(x)
    }

    fn weight(&self, key: &str, v: &Spanned<Num>) -> Result<f64, ScenarioError> {
        let x = v.get_ref().0;
        if !x.is_finite() || x < 0.0 {
            return Err(self.err(
                key,
                Some(v.span()),
                format!("weight {x} must be a finite number >= 0"),
            ));
        }
        Ok(x)
    }

    fn name(&self, key: &str, n: &Name, what: &str) -> Result<String, ScenarioError> {
        let s = n.get_ref();
        if !is_identifier(s) {
            return Err(self.err(
                key,
                Some(n.span()),
                format!("{what} name `{s}` must be an identifier (letters, digits, `_`, not starting with a digit)"),
            ));
        }
        if ltlf::RESERVED.contains(&s.as_str()) {
            return Err(self.err(
                key,
                Some(n.span()),
                format!("{what} name `{s}` is a reserved LTLf word"),
            ));
        }
        Ok(s.clone())
    }

    fn validate(&self, raw: RawScenario, default_name: &str) -> Result<Scenario, ScenarioError> {
        let name = raw
            .name
            .map(|n| n.into_inner())
            .unwrap_or_else(|| default_name.to_string());
        let rdomain = raw
            .domain
            .ok_or_else(|| self.err("domain", None, "missing table [domain]"))?;
        let rrobot = raw.robot.ok_or_else(|| {
            self.err(
                "robot",
                None,
                "missing table [robot] (robot.success is required)",
            )
        })?;
        let rhuman = raw.human.ok_or_else(|| {
            self.err(
                "human",
                None,
                "missing table [human] (human.noop is required)",
            )
        })?;
        let rtask = raw.task.ok_or_else(|| {
            self.err("task", None, "missing table [task] (task.ltlf is required)")
        })?;
        let dspan = rdomain.span();
        let rdomain = rdomain.into_inner();

        // Locations: gripper, else, named ones, then grid cells.
        let mut locations = vec![
            Location {
                name: "gripper".into(),
                rests_on: vec![],
                below_of: vec![],
            },
            Location {
                name: "else".into(),
                rests_on: vec![],
                below_of: vec![],
            },
        ];
        let mut taken: HashMap<String, String> = HashMap::new();
        let claim = |cx: &Self,
                     taken: &mut HashMap<String, String>,
                     key: &str,
                     n: &Name,
                     what: &str|
         -> Result<String, ScenarioError> {
            let s = cx.name(key, n, what)?;
            if let Some(prev) = taken.get(&s) {
                return Err(cx.err(
                    key,
                    Some(n.span()),
                    format!("duplicate name `{s}` (already used by a {prev})"),
                ));
            }
            taken.insert(s.clone(), what.to_string());
            Ok(s)
        };
        for n in ["gripper", "else"] {
            taken.insert(n.into(), "built-in location".into());
        }
        for (i, n) in rdomain.locations.iter().flatten().enumerate() {
            let s = claim(
                self,
                &mut taken,
                &format!("domain.locations[{i}]"),
                n,
                "location",
            )?;
            locations.push(Location {
                name: s,
                rests_on: vec![],
                below_of: vec![],
            });
        }
        if let Some(g) = &rdomain.grid {
            let g2 = g.get_ref();
            let (r, c) = (*g2.rows.get_ref(), *g2.cols.get_ref());
            if r < 1 || c < 1 {
                return Err(self.err(
                    "domain.grid",
                    Some(g.span()),
                    format!("grid needs rows >= 1 and cols >= 1 (found {r} x {c})"),
                ));
            }
            if r.saturating_mul(c) as usize > MAX_LOCATIONS {
                return Err(self.err(
                    "domain.grid",
                    Some(g.span()),
                    format!("grid of {r} x {c} cells exceeds {MAX_LOCATIONS} locations"),
                ));
            }
            for i in 0..r {
                for j in 0..c {
                    let cell = format!("r{i}c{j}");
                    let fake = Spanned::new(g.span(), cell.clone());
                    claim(self, &mut taken, "domain.grid", &fake, "grid cell")?;
                    locations.push(Location {
                        name: cell,
                        rests_on: vec![],
                        below_of: vec![],
                    });
                }
            }
        }
        if locations.len() - 2 > MAX_LOCATIONS {
            return Err(self.err(
                "domain.locations",
                Some(dspan),
                format!("more than {MAX_LOCATIONS} locations"),
            ));
        }
        let loc_index: HashMap<String, LocId> = locations
            .iter()
            .enumerate()
            .map(|(i, l)| (l.name.clone(), i as LocId))
            .collect();
        let known_list = locations
            .iter()
            .map(|l| l.name.as_str())
            .collect::<Vec<_>>()
            .join(", ");
        let known_locs = || known_list.clone();
        let find_loc = |key: &str, n: &Name| -> Result<LocId, ScenarioError> {
            loc_index.get(n.get_ref()).copied().ok_or_else(|| {
                self.err(
                    key,
                    Some(n.span()),
                    format!(
                        "unknown location `{}` (locations: {})",
                        n.get_ref(),
                        known_locs()
                    ),
                )
            })
        };

        // rests_on.
        let mut rests: Vec<Vec<LocId>> = vec![Vec::new(); locations.len()];
        let mut rest_span: Vec<Option<Range<usize>>> = vec![None; locations.len()];
        for (k, vs) in rdomain.rests_on.iter().flatten() {
            let key = format!("domain.rests_on.{}", k.get_ref());
            let l = find_loc(&key, k)?;
            if l == GRIPPER || l == ELSE {
                return Err(self.err(
                    &key,
                    Some(k.span()),
                    format!("`{}` cannot rest on anything", k.get_ref()),
                ));
            }
            for v in vs.get_ref() {
                let r = find_loc(&key, v)?;
                if r == GRIPPER || r == ELSE {
                    return Err(self.err(
                        &key,
                        Some(v.span()),
                        format!(
                            "a location can rest only on named locations, not on `{}`",
                            v.get_ref()
                        ),
                    ));
                }
                if r == l {
                    return Err(self.err(
                        &key,
                        Some(v.span()),
                        format!("`{}` cannot rest on itself", k.get_ref()),
                    ));
                }
                if !rests[l as usize].contains(&r) {
                    rests[l as usize].push(r);
                }
            }
            rest_span[l as usize] = Some(k.span());
        }
        if let Some(cycle) = find_cycle(&rests) {
            let names: Vec<&str> = cycle
                .iter()
                .map(|&l| locations[l as usize].name.as_str())
                .collect();
            let first = cycle[0] as usize;
            return Err(self.err(
                format!("domain.rests_on.{}", names[0]),
                rest_span[first].clone(),
                format!("rests_on has a cycle: {}", names.join(" -> ")),
            ));
        }
        for (l, rs) in rests.iter().enumerate() {
            for &r in rs {
                locations[r as usize].below_of.push(l as LocId);
            }
            locations[l].rests_on = rs.clone();
        }

        // Robot.
        let rspan = rrobot.span();
        let rrobot = rrobot.into_inner();
        let success = match &rrobot.success {
            Some(v) => self.prob("robot.success", v)?,
            None => {
                return Err(self.err(
                    "robot.success",
                    Some(rspan),
                    "missing required key robot.success (P_s, a probability)",
                ))
            }
        };
        let on_failure = match &rrobot.on_failure {
            None => OnFailure::Stay,
            Some(v) => match v.get_ref().as_str() {
                "stay" => OnFailure::Stay,
                "drop" => OnFailure::Drop,
                other => {
                    return Err(self.err(
                        "robot.on_failure",
                        Some(v.span()),
                        format!("unknown value `{other}` (use \"stay\" or \"drop\")"),
                    ))
                }
            },
        };
        let robot = RobotModel {
            success,
            on_failure,
            wait: rrobot.wait.unwrap_or(false),
        };

        // Objects.
        let mut objects = Vec::new();
        let mut at = Vec::new();
        let mut at_span = Vec::new();
        let robjects = rdomain.objects.map(|o| o.into_inner()).unwrap_or_default();
        if robjects.len() > MAX_OBJECTS {
            return Err(self.err(
                "domain.objects",
                Some(dspan),
                format!("more than {MAX_OBJECTS} objects"),
            ));
        }
        for (i, ro) in robjects.iter().enumerate() {
            let ro_span = ro.span();
            let ro = ro.get_ref();
            let name = claim(
                self,
                &mut taken,
                &format!("domain.objects[{i}].name"),
                &ro.name,
                "object",
            )?;
            let key = format!("domain.objects[{i}].at");
            let l = match &ro.at {
                Some(n) => find_loc(&key, n)?,
                None => ELSE,
            };
            at_span.push(ro.at.as_ref().map(|n| n.span()).unwrap_or(ro_span));
            let s = match &ro.success {
                Some(v) => self.prob(&format!("domain.objects[{i}].success"), v)?,
                None => robot.success,
            };
            objects.push(Object { name, success: s });
            at.push(l);
        }
        // Capacities and rests_on in the initial state, each reported at the object.
        for i in 0..at.len() {
            let l = at[i];
            if Location::is_bounded(l) {
                if let Some(j) = (0..i).find(|&j| at[j] == l) {
                    return Err(self.err(
                        format!("domain.objects[{i}].at"),
                        Some(at_span[i].clone()),
                        format!(
                            "objects `{}` and `{}` both start at `{}`, which holds one object",
                            objects[j].name, objects[i].name, locations[l as usize].name
                        ),
                    ));
                }
            }
        }
        for i in 0..at.len() {
            let l = at[i] as usize;
            if let Some(&r) = locations[l].rests_on.iter().find(|&&r| !at.contains(&r)) {
                return Err(self.err(
                    format!("domain.objects[{i}].at"),
                    Some(at_span[i].clone()),
                    format!(
                        "`{}` starts at `{}`, which rests on `{}`, but nothing is at `{}`: the initial state breaks rests_on",
                        objects[i].name, locations[l].name, locations[r as usize].name, locations[r as usize].name
                    ),
                ));
            }
        }

        // Human.
        let hspan = rhuman.span();
        let rhuman = rhuman.into_inner();
        let noop = match &rhuman.noop {
            Some(v) => self.prob("human.noop", v)?,
            None => {
                return Err(self.err(
                    "human.noop",
                    Some(hspan),
                    "missing required key human.noop (P_e(noop), a probability)",
                ))
            }
        };
        let mut positions = Vec::new();
        for (i, rp) in rhuman.positions.iter().flatten().enumerate() {
            let rp = rp.get_ref();
            let pname = claim(
                self,
                &mut taken,
                &format!("human.positions[{i}].name"),
                &rp.name,
                "position",
            )?;
            let mut reach = vec![false; locations.len()];
            match &rp.reach {
                None => reach.iter_mut().skip(1).for_each(|r| *r = true),
                Some(list) => {
                    for n in list {
                        let key = format!("human.positions[{i}].reach");
                        let l = find_loc(&key, n)?;
                        if l == GRIPPER {
                            return Err(self.err(
                                key,
                                Some(n.span()),
                                "the gripper cannot be in a human's reach",
                            ));
                        }
                        reach[l as usize] = true;
                    }
                }
            }
            positions.push(Position { name: pname, reach });
        }
        let pos_index: HashMap<&str, usize> = positions
            .iter()
            .enumerate()
            .map(|(i, p)| (p.name.as_str(), i))
            .collect();
        let obj_index: HashMap<&str, usize> = objects
            .iter()
            .enumerate()
            .map(|(i, o)| (o.name.as_str(), i))
            .collect();
        let mut w_object = vec![1.0; objects.len()];
        let mut w_from = vec![1.0; locations.len()];
        let mut w_to = vec![1.0; locations.len()];
        let mut w_step = vec![1.0; positions.len()];
        let weights = rhuman.weights.map(|w| w.into_inner()).unwrap_or_default();
        let loc_weight = |table: &NameMap<Spanned<Num>>,
                          which: &str,
                          out: &mut Vec<f64>,
                          steps: Option<&mut Vec<f64>>|
         -> Result<(), ScenarioError> {
            let mut steps = steps;
            for (k, v) in table {
                let key = format!("human.weights.{which}.{}", k.get_ref());
                let w = self.weight(&key, v)?;
                if let Some(&l) = loc_index.get(k.get_ref()) {
                    if l == GRIPPER {
                        return Err(self.err(
                            key,
                            Some(k.span()),
                            "the human never moves objects to or from the gripper",
                        ));
                    }
                    out[l as usize] = w;
                } else if let (Some(&p), Some(st)) =
                    (pos_index.get(k.get_ref().as_str()), steps.as_deref_mut())
                {
                    st[p] = w;
                } else {
                    let extra = if steps.is_some() { " or position" } else { "" };
                    return Err(self.err(
                        key,
                        Some(k.span()),
                        format!(
                            "unknown location{extra} `{}` (locations: {})",
                            k.get_ref(),
                            known_locs()
                        ),
                    ));
                }
            }
            Ok(())
        };
        loc_weight(&weights.to, "to", &mut w_to, Some(&mut w_step))?;
        loc_weight(&weights.from, "from", &mut w_from, None)?;
        for (k, v) in &weights.object {
            let key = format!("human.weights.object.{}", k.get_ref());
            let w = self.weight(&key, v)?;
            let o = obj_index.get(k.get_ref().as_str()).ok_or_else(|| {
                self.err(
                    &key,
                    Some(k.span()),
                    format!(
                        "unknown object `{}` (objects: {})",
                        k.get_ref(),
                        objects
                            .iter()
                            .map(|o| o.name.as_str())
                            .collect::<Vec<_>>()
                            .join(", ")
                    ),
                )
            })?;
            w_object[*o] = w;
        }
        let human = HumanModel {
            noop,
            w_object,
            w_from,
            w_to,
            w_step,
            positions,
        };
        let initial = State::new(&at, 0);
        let domain = Domain {
            locations,
            objects,
            robot,
            human,
            initial,
        };
        // The checks above cover every rule; this is the same predicate the engines use.
        domain
            .check_valid(&domain.initial)
            .map_err(|e| self.err("domain.objects", Some(dspan.clone()), e))?;

        let task = self.task(rtask, &domain)?;
        Ok(Scenario {
            name,
            description: raw.description.unwrap_or_default(),
            domain,
            task,
            source: self.file.to_string(),
        })
    }

    fn ltlf_err(&self, key: &str, value: &Name, e: LtlfError) -> ScenarioError {
        let mut err = self.err(key, Some(value.span()), String::new());
        match e {
            LtlfError::Syntax {
                message,
                column,
                snippet,
                ..
            } => {
                err.message =
                    format!("LTLf syntax error at column {column} of the formula: {message}");
                err.detail = Some(snippet);
            }
            other => err.message = other.to_string(),
        }
        err
    }

    fn task(&self, rtask: Spanned<RawTask>, domain: &Domain) -> Result<Task, ScenarioError> {
        let tspan = rtask.span();
        let rtask = rtask.into_inner();
        let ltlf_text = rtask
            .ltlf
            .as_ref()
            .ok_or_else(|| self.err("task.ltlf", Some(tspan), "missing required key task.ltlf"))?;
        let main = ltlf::parse(ltlf_text.get_ref())
            .map_err(|e| self.ltlf_err("task.ltlf", ltlf_text, e))?;
        let mut defs = BTreeMap::new();
        let mut parsed_defs = Vec::new();
        for (k, v) in &rtask.define {
            let key = format!("task.define.{}", k.get_ref());
            let n = self.name(&key, k, "macro")?;
            if PREDICATES.contains(&n.as_str()) {
                return Err(self.err(
                    &key,
                    Some(k.span()),
                    format!("macro name `{n}` is an atom predicate"),
                ));
            }
            let p = ltlf::parse(v.get_ref()).map_err(|e| self.ltlf_err(&key, v, e))?;
            defs.insert(n, p.formula.clone());
            parsed_defs.push((key, v, p));
        }
        let formula = ltlf::expand_macros(&main.formula, &defs).map_err(|e| match &e {
            LtlfError::MacroCycle { name, .. } => {
                let entry = rtask.define.iter().find(|(k, _)| k.get_ref() == name);
                self.err(
                    format!("task.define.{name}"),
                    entry.map(|(k, _)| k.span()),
                    e.to_string(),
                )
            }
            _ => self.err("task.define", None, e.to_string()),
        })?;
        let atoms = formula.atoms();
        let mut resolved = Vec::with_capacity(atoms.len());
        for a in &atoms {
            match domain.resolve_atom(a) {
                Ok(r) => resolved.push(r),
                Err(msg) => {
                    // Point at the first place the atom is written: the task, then the macros.
                    let sources: Vec<(String, &Name, &ltlf::Parsed)> =
                        std::iter::once(("task.ltlf".to_string(), ltlf_text, &main))
                            .chain(parsed_defs.iter().map(|(k, v, p)| (k.clone(), *v, p)))
                            .collect();
                    for (key, value, parsed) in sources {
                        if let Some((_, span)) = parsed.atom_spans.iter().find(|(b, _)| b == a) {
                            let e = LtlfError::syntax(value.get_ref(), span.clone(), msg.clone());
                            let mut err = self.ltlf_err(&key, value, e);
                            if let LtlfError::Syntax { column, .. } =
                                LtlfError::syntax(value.get_ref(), span.clone(), "")
                            {
                                err.message = format!("at column {column} of the formula: {msg}");
                            }
                            return Err(err);
                        }
                    }
                    return Err(self.err("task.ltlf", Some(ltlf_text.span()), msg));
                }
            }
        }
        if atoms.len() > MAX_ATOMS {
            return Err(self.err(
                "task.ltlf",
                Some(ltlf_text.span()),
                format!(
                    "the task uses {} distinct atoms; at most {MAX_ATOMS} are supported",
                    atoms.len()
                ),
            ));
        }
        Ok(Task {
            text: ltlf_text.get_ref().clone(),
            defines: rtask
                .define
                .iter()
                .map(|(k, v)| (k.get_ref().clone(), v.get_ref().clone()))
                .collect(),
            formula,
            atoms,
            resolved,
        })
    }
}

/// A cycle in the `rests_on` graph, as the list of locations along it (first repeated at
/// the end), if there is one.
fn find_cycle(rests: &[Vec<LocId>]) -> Option<Vec<LocId>> {
    // 0 = unvisited, 1 = on the stack, 2 = done.
    let mut mark = vec![0u8; rests.len()];
    let mut stack: Vec<LocId> = Vec::new();
    fn dfs(
        l: LocId,
        rests: &[Vec<LocId>],
        mark: &mut [u8],
        stack: &mut Vec<LocId>,
    ) -> Option<Vec<LocId>> {
        mark[l as usize] = 1;
        stack.push(l);
        for &r in &rests[l as usize] {
            if mark[r as usize] == 1 {
                let pos = stack.iter().position(|&x| x == r).unwrap_or(0);
                let mut c = stack[pos..].to_vec();
                c.push(r);
                return Some(c);
            }
            if mark[r as usize] == 0 {
                if let Some(c) = dfs(r, rests, mark, stack) {
                    return Some(c);
                }
            }
        }
        stack.pop();
        mark[l as usize] = 2;
        None
    }
    for l in 0..rests.len() {
        if mark[l] == 0 {
            if let Some(c) = dfs(l as LocId, rests, &mut mark, &mut stack) {
                return Some(c);
            }
        }
    }
    None
}
