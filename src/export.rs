//! # PRISM export
//!
//! Writes a scenario as a PRISM MDP (`.nm`) with the task's DFA as a module and a label
//! `"accept"`, plus a properties file `Pmax=? [ F "accept" ]`, so that PRISM or Storm can
//! check probsynth's numbers. Three encodings, as in the paper:
//! - `integer`: the reachable states enumerated breadth-first, one command per
//!   state-action pair (the paper's generator);
//! - `object`: one variable per object holding its location, guarded commands per action
//!   schema, with the human's state-dependent split of Eq. 1 written as formulas;
//! - `location`: one variable per location (gripper and named) holding its occupant.
//!
//! The DFA module reads the label of the *current* state and moves in lockstep with every
//! robot action, so after `k` steps it holds `delta*(q0, L(s_0) ... L(s_{k-1}))`; the label
//! `"accept"` holds where one more step on `L(s_k)` would accept. This is the product of
//! SPEC 5 shifted by one letter, with the same reachability probability. By default every
//! encoding takes one PRISM step per step of Eq. 1 (the schema encodings write the human's
//! normalising sum as a formula of the state), so the world module's reachable valuations
//! are exactly probsynth's MDP states and PRISM's and Storm's engines can be timed on the
//! same model. [`PrismSteps::Three`] splits each step into three (the robot commits, the
//! human interrupts or not, the action takes effect): more states, the same Pmax, and a
//! model Storm's sparse builder reads much faster. Every model is written as it is made
//! to a writer the caller opens (this module does no I/O of its own), so no file is held in
//! memory whole.

use std::fmt::Write;

use crate::dd::Cube;
use crate::dfa::Dfa;
use crate::domain::{Domain, DomainAtom, LocId, ObjId, OnFailure, RobotAction, ELSE, GRIPPER};
use crate::explicit::ExplicitMdp;
use crate::scenario::Scenario;

/// The encodings PRISM export supports.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum PrismEncoding {
    /// Enumerated states, one command per state-action pair.
    Integer,
    /// One variable per object.
    Object,
    /// One variable per location.
    Location,
}

/// The properties file of [`write_prism`]'s models.
pub const PRISM_PROPERTIES: &str = "Pmax=? [ F \"accept\" ]\n";

/// The properties file of [`write_prism_game`]'s models.
pub const GAME_PROPERTIES: &str = "<<robot>> Pmax=? [ F \"goal\" ]\n";

/// The model text is made with `write!` into a `std::fmt::Write` and goes to the caller's
/// `std::io::Write` as it is made; the first I/O error is kept and returned at the end.
/// (The standard library has no such adapter, and none of the project's crates offers one.)
struct Sink<'a> {
    out: &'a mut dyn std::io::Write,
    error: Option<std::io::Error>,
}

impl Sink<'_> {
    fn finish(self) -> std::io::Result<()> {
        self.error.map_or(Ok(()), Err)
    }
}

impl Write for Sink<'_> {
    fn write_str(&mut self, s: &str) -> std::fmt::Result {
        if self.error.is_some() {
            return Err(std::fmt::Error);
        }
        self.out.write_all(s.as_bytes()).map_err(|e| {
            self.error = Some(e);
            std::fmt::Error
        })
    }
}

/// A PRISM number literal for a probability or weight.
fn num(x: f64) -> String {
    let s = format!("{x:?}");
    if s.contains('e') {
        format!("{x:.17}")
    } else {
        s
    }
}

fn action_label(d: &Domain, a: RobotAction) -> String {
    let id = d.action_id(a);
    match a {
        RobotAction::Pick(o) => format!("a{id}_pick_{}", d.objects[o as usize].name),
        RobotAction::Place(o, l) => format!(
            "a{id}_place_{}_{}",
            d.objects[o as usize].name, d.locations[l as usize].name
        ),
        RobotAction::Wait => format!("a{id}_wait"),
    }
}

/// A disjunction, with constant parts folded away (Storm re-evaluates every formula at
/// every state, so padding costs build time).
fn or_all(parts: Vec<String>) -> String {
    if parts.iter().any(|p| p == "true") {
        return "true".into();
    }
    let parts: Vec<String> = parts.into_iter().filter(|p| p != "false").collect();
    match parts.len() {
        0 => "false".into(),
        1 => parts.into_iter().next().unwrap_or_default(),
        _ => format!("({})", parts.join(" | ")),
    }
}

/// A conjunction, with constant parts folded away.
fn and_all(parts: Vec<String>) -> String {
    if parts.iter().any(|p| p == "false") {
        return "false".into();
    }
    let parts: Vec<String> = parts.into_iter().filter(|p| p != "true").collect();
    match parts.len() {
        0 => "true".into(),
        1 => parts.into_iter().next().unwrap_or_default(),
        _ => format!("({})", parts.join(" & ")),
    }
}

/// The guard of a DFA edge over the atom formulas `ap_j`.
fn guard_expr(cubes: &[Cube], n_atoms: usize) -> String {
    or_all(
        cubes
            .iter()
            .map(|c| {
                and_all(
                    (0..n_atoms)
                        .filter_map(|j| {
                            if c.pos >> j & 1 == 1 {
                                Some(format!("ap_{j}"))
                            } else if c.neg >> j & 1 == 1 {
                                Some(format!("!ap_{j}"))
                            } else {
                                None
                            }
                        })
                        .collect(),
                )
            })
            .collect(),
    )
}

/// The DFA module, the atom formulas and the accept label.
fn dfa_part(
    out: &mut dyn Write,
    dfa: &Dfa,
    atom_exprs: &[String],
    labels: &[String],
    decision: &str,
) {
    let n = dfa.atoms.len();
    for (j, (a, e)) in dfa.atoms.iter().zip(atom_exprs).enumerate() {
        let _ = writeln!(out, "// ap_{j} is {a}\nformula ap_{j} = {e};");
    }
    let _ = writeln!(
        out,
        "\nmodule dfa\n  q : [0..{}] init {};",
        dfa.num_states().max(2) - 1,
        dfa.initial
    );
    for l in labels {
        for (q, es) in dfa.edges.iter().enumerate() {
            for e in es {
                let _ = writeln!(
                    out,
                    "  [{l}] q={q} & {} -> (q'={});",
                    guard_expr(&e.guard.short_cubes(), n),
                    e.target
                );
            }
        }
    }
    let _ = writeln!(out, "endmodule\n");
    let acc: Vec<String> = (0..dfa.num_states())
        .filter_map(|q| {
            let cubes: Vec<Cube> = dfa.edges[q]
                .iter()
                .filter(|e| dfa.accepting[e.target])
                .flat_map(|e| e.guard.short_cubes())
                .collect();
            if cubes.is_empty() {
                None
            } else {
                Some(format!("(q={q} & {})", guard_expr(&cubes, n)))
            }
        })
        .collect();
    let _ = writeln!(
        out,
        "label \"accept\" = {};",
        and_all(vec![decision.to_string(), or_all(acc)])
    );
}

/// How many PRISM steps the schema encodings take per step of Eq. 1.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum PrismSteps {
    /// One, like probsynth's MDP (the same reachable states): a like-for-like model for
    /// timing PRISM's and Storm's engines.
    One,
    /// Three (the robot commits, the human interrupts or not, the action takes effect):
    /// more states, but the human's normalising sum is written once, which Storm's sparse
    /// builder reads far faster.
    Three,
}

/// What [`write_prism`] writes: the encoding, the steps of the schema encodings and the
/// explored MDP, which the integer encoding enumerates.
#[derive(Clone, Copy)]
pub enum PrismModel<'a> {
    /// Enumerated states, one command per state-action pair.
    Integer(&'a ExplicitMdp),
    /// Guarded commands per action schema over the object or location variables.
    Schema(PrismEncoding, PrismSteps),
}

/// Writes the PRISM model of a scenario to `out` as it is made (the integer encoding state
/// by state, ticking `progress`); its properties file is [`PRISM_PROPERTIES`].
///
/// # Errors
/// What writing to `out` returns.
pub fn write_prism(
    sc: &Scenario,
    dfa: &Dfa,
    model: PrismModel,
    out: &mut dyn std::io::Write,
    progress: &dyn crate::progress::Progress,
) -> std::io::Result<()> {
    let mut sink = Sink { out, error: None };
    prism(&mut sink, sc, dfa, model, progress);
    sink.finish()
}

fn prism(
    out: &mut dyn Write,
    sc: &Scenario,
    dfa: &Dfa,
    model: PrismModel,
    progress: &dyn crate::progress::Progress,
) {
    let (enc, steps) = match model {
        PrismModel::Integer(_) => (PrismEncoding::Integer, PrismSteps::One),
        PrismModel::Schema(enc, steps) => (enc, steps),
    };
    let _ = writeln!(
        out,
        "// probsynth export of scenario {} ({:?} encoding)\n// task: {}\nmdp\n",
        sc.name, enc, sc.task.formula
    );
    let d = &sc.domain;
    let labels: Vec<String> = (0..d.num_action_ids())
        .map(|i| action_label(d, d.action_of(i)))
        .collect();
    let atom_exprs = match model {
        PrismModel::Integer(m) => integer(out, d, m, &sc.task.resolved, progress),
        PrismModel::Schema(..) => schema(out, d, enc, steps, &sc.task.resolved),
    };
    // Under three phases only phase 0 is a decision state.
    let decision = match (enc, steps) {
        (PrismEncoding::Integer, _) | (_, PrismSteps::One) => "true",
        _ => "phase=0",
    };
    dfa_part(out, dfa, &atom_exprs, &labels, decision);
}

/// `s=3 | (s>=5 & s<=9) | ...` for a sorted list of state numbers.
fn ranges(states: &[usize]) -> String {
    let mut parts = Vec::new();
    let mut i = 0;
    while i < states.len() {
        let mut j = i;
        while j + 1 < states.len() && states[j + 1] == states[j] + 1 {
            j += 1;
        }
        parts.push(if i == j {
            format!("s={}", states[i])
        } else {
            format!("(s>={} & s<={})", states[i], states[j])
        });
        i = j + 1;
    }
    or_all(parts)
}

fn integer(
    out: &mut dyn Write,
    d: &Domain,
    m: &ExplicitMdp,
    atoms: &[DomainAtom],
    progress: &dyn crate::progress::Progress,
) -> Vec<String> {
    let _ = writeln!(
        out,
        "module world\n  s : [0..{}] init 0;",
        m.num_states().max(2) - 1
    );
    for s in 0..m.num_states() {
        if s % (1 << 16) == 0 {
            progress.tick(s as u64, None);
        }
        let _ = writeln!(out, "  // {s}: {}", d.show_state(&m.states[s]));
        for c in m.choices(s) {
            let ups: Vec<String> = m
                .transitions(c)
                .map(|(t, p)| format!("{}:(s'={t})", num(p)))
                .collect();
            let _ = writeln!(
                out,
                "  [{}] s={s} -> {};",
                action_label(d, m.choice_action[c]),
                ups.join(" + ")
            );
        }
    }
    let _ = writeln!(out, "endmodule\n");
    atoms
        .iter()
        .map(|a| {
            let states: Vec<usize> = (0..m.num_states())
                .filter(|&s| a.holds(&m.states[s], &d.counts(&m.states[s])))
                .collect();
            ranges(&states)
        })
        .collect()
}

/// Expressions over the variables of the object or location encoding.
struct Vars<'a> {
    d: &'a Domain,
    enc: PrismEncoding,
}

impl Vars<'_> {
    fn obj(&self, o: ObjId) -> &str {
        &self.d.objects[o as usize].name
    }
    fn loc(&self, l: LocId) -> &str {
        &self.d.locations[l as usize].name
    }
    /// Object `o` is at `l`.
    fn at(&self, o: ObjId, l: LocId) -> String {
        match self.enc {
            PrismEncoding::Object => format!("o_{}={l}", self.obj(o)),
            _ if l == ELSE => format!("in_else_{}", self.obj(o)),
            _ => format!("l_{}={}", self.loc(l), o + 1),
        }
    }
    /// Location `l` holds some object.
    fn occ(&self, l: LocId) -> String {
        format!("occ_{}", self.loc(l))
    }
    /// The human reaches `l` from where it stands.
    fn reach(&self, l: LocId) -> String {
        let h = &self.d.human;
        if h.positions.is_empty() {
            return if l == GRIPPER {
                "false".into()
            } else {
                "true".into()
            };
        }
        or_all(
            (0..h.positions.len())
                .filter(|&p| h.positions[p].reach[l as usize])
                .map(|p| format!("human={p}"))
                .collect(),
        )
    }
    /// Nothing rests on `l` (so an object can be taken from it).
    fn free(&self, l: LocId) -> String {
        if l == ELSE {
            return "true".into();
        }
        and_all(
            self.d.locations[l as usize]
                .below_of
                .iter()
                .map(|&a| format!("!{}", self.occ(a)))
                .collect(),
        )
    }
    /// An object can be put at named `l` once `o` (if given) is taken away.
    fn put_ok(&self, l: LocId, without: Option<ObjId>) -> String {
        if l == ELSE {
            return "true".into();
        }
        let mut parts = vec![format!("!{}", self.occ(l))];
        for &r in &self.d.locations[l as usize].rests_on {
            parts.push(match without {
                Some(o) => format!("({} & !({}))", self.occ(r), self.at(o, r)),
                None => self.occ(r),
            });
            // (For a named `r`, capacity 1: it stays occupied once `o` leaves only if `o`
            // is not the one there.)
        }
        and_all(parts)
    }
    /// Update moving object `o` to `to` from wherever it is.
    fn move_to(&self, o: ObjId, to: LocId) -> String {
        match self.enc {
            PrismEncoding::Object => format!("(o_{}'={to})", self.obj(o)),
            _ => {
                let mut parts: Vec<String> = Vec::new();
                for l in (0..self.d.num_locations() as LocId).filter(|&l| l != ELSE) {
                    if l == to {
                        parts.push(format!("(l_{}'={})", self.loc(l), o + 1));
                    } else {
                        parts.push(format!(
                            "(l_{0}'=(l_{0}={1} ? 0 : l_{0}))",
                            self.loc(l),
                            o + 1
                        ));
                    }
                }
                parts.join(" & ")
            }
        }
    }
}

fn schema(
    out: &mut dyn Write,
    d: &Domain,
    enc: PrismEncoding,
    steps: PrismSteps,
    atoms: &[DomainAtom],
) -> Vec<String> {
    let v = Vars { d, enc };
    let nl = d.num_locations() as LocId;
    let no = d.num_objects() as ObjId;
    let h = &d.human;
    // Variables.
    let _ = writeln!(out, "module world");
    match enc {
        PrismEncoding::Object => {
            for o in 0..no {
                let _ = writeln!(
                    out,
                    "  o_{} : [0..{}] init {};",
                    v.obj(o),
                    nl - 1,
                    d.initial.loc(o)
                );
            }
        }
        _ => {
            for l in (0..nl).filter(|&l| l != ELSE) {
                let init = (0..no)
                    .find(|&o| d.initial.loc(o) == l)
                    .map(|o| o + 1)
                    .unwrap_or(0);
                let _ = writeln!(out, "  l_{} : [0..{}] init {init};", v.loc(l), no.max(1));
            }
        }
    }
    if !h.positions.is_empty() {
        let _ = writeln!(
            out,
            "  human : [0..{}] init 0;",
            h.positions.len().max(2) - 1
        );
    }
    // Human moves: (update, legality, weight expression).
    let mut moves: Vec<(String, String, String)> = Vec::new();
    for o in 0..no {
        let from_w: Vec<(LocId, f64)> = (1..nl)
            .filter(|&l| h.w_from[l as usize] != 1.0)
            .map(|l| (l, h.w_from[l as usize]))
            .collect();
        let wf = from_w.iter().rev().fold("1".to_string(), |acc, (l, w)| {
            format!("({} ? {} : {acc})", v.at(o, *l), num(*w))
        });
        for t in ELSE..nl {
            let source = or_all(
                (ELSE..nl)
                    .filter(|&f| f != t)
                    .map(|f| and_all(vec![v.at(o, f), v.reach(f), v.free(f)]))
                    .collect(),
            );
            let legal = and_all(vec![source, v.reach(t), v.put_ok(t, Some(o))]);
            let w = format!(
                "{}*{wf}*{}",
                num(h.w_object[o as usize]),
                num(h.w_to[t as usize])
            );
            moves.push((v.move_to(o, t), legal, w));
        }
    }
    for p in 0..h.positions.len() {
        moves.push((
            format!("(human'={p})"),
            format!("human!={p}"),
            num(h.w_step[p]),
        ));
    }
    // Robot actions: (action, guard, success update, failure update or None).
    let mut acts: Vec<(RobotAction, String, String, Option<String>)> = Vec::new();
    let empty_gripper = format!("!{}", v.occ(GRIPPER));
    for o in 0..no {
        let src = or_all(
            (ELSE..nl)
                .map(|f| and_all(vec![v.at(o, f), v.free(f)]))
                .collect(),
        );
        acts.push((
            RobotAction::Pick(o),
            and_all(vec![empty_gripper.clone(), src]),
            v.move_to(o, GRIPPER),
            Some("true".into()),
        ));
        for l in ELSE..nl {
            let fail = match d.robot.on_failure {
                OnFailure::Stay => "true".to_string(),
                OnFailure::Drop => v.move_to(o, ELSE),
            };
            acts.push((
                RobotAction::Place(o, l),
                and_all(vec![v.at(o, GRIPPER), v.put_ok(l, None)]),
                v.move_to(o, l),
                Some(fail),
            ));
        }
    }
    if d.robot.wait || no == 0 {
        acts.push((RobotAction::Wait, "true".into(), "true".into(), None));
    }
    let rest = num(1.0 - h.noop);
    let human_ups = |extra: &str| -> Vec<String> {
        if h.noop >= 1.0 {
            return Vec::new();
        }
        moves
            .iter()
            .enumerate()
            .map(|(k, (u, _, _))| {
                format!("(legal_{k} ? {rest}*w_{k}/(hw>0 ? hw : 1) : 0):{u}{extra}")
            })
            .collect()
    };
    let success = |a: &RobotAction| match a {
        RobotAction::Pick(o) | RobotAction::Place(o, _) => d.objects[*o as usize].success,
        RobotAction::Wait => 1.0,
    };
    match steps {
        PrismSteps::One => {
            // One PRISM step per step of Eq. 1, as probsynth's MDP has it: each robot
            // command carries the robot's outcomes scaled by `pnoop` and every human move
            // scaled by its share of the human's normalising sum `hw` (a formula of the
            // state, which PRISM and Storm inline into every command: the price of a
            // like-for-like state space). An illegal move has probability 0 there.
            for (a, guard, succ, fail) in &acts {
                let ps = success(a);
                let mut ups = vec![format!("pnoop*{}:{succ}", num(ps))];
                if let Some(f) = fail {
                    if ps < 1.0 {
                        ups.push(format!("pnoop*{}:{f}", num(1.0 - ps)));
                    }
                }
                ups.extend(human_ups(""));
                let _ = writeln!(
                    out,
                    "  [{}] {guard} -> {};",
                    action_label(d, *a),
                    ups.join(" + ")
                );
            }
        }
        PrismSteps::Three => {
            // Three phases per step of Eq. 1, so that `hw` appears in one command instead
            // of in every robot command: phase 0 the robot commits to an action (the DFA
            // steps on this label, reading the unchanged state's label), phase 1 the human
            // interrupts or lets the action through, phase 2 the action takes effect.
            let _ = writeln!(
                out,
                "  phase : [0..2] init 0;\n  act : [0..{}] init 0;",
                acts.len().max(2) - 1
            );
            for (k, (a, guard, _, _)) in acts.iter().enumerate() {
                let _ = writeln!(
                    out,
                    "  [{}] phase=0 & {guard} -> (phase'=1) & (act'={k});",
                    action_label(d, *a)
                );
            }
            let mut ups = vec!["pnoop:(phase'=2)".to_string()];
            ups.extend(human_ups(" & (phase'=0) & (act'=0)"));
            let _ = writeln!(out, "  [] phase=1 -> {};", ups.join(" + "));
            for (k, (a, _, succ, fail)) in acts.iter().enumerate() {
                let ps = success(a);
                let with_phase = |u: &str| {
                    if u == "true" {
                        "(phase'=0) & (act'=0)".to_string()
                    } else {
                        format!("{u} & (phase'=0) & (act'=0)")
                    }
                };
                let mut ups = vec![format!("{}:{}", num(ps), with_phase(succ))];
                if let Some(f) = fail {
                    if ps < 1.0 {
                        ups.push(format!("{}:{}", num(1.0 - ps), with_phase(f)));
                    }
                }
                let _ = writeln!(out, "  [] phase=2 & act={k} -> {};", ups.join(" + "));
            }
        }
    }
    let _ = writeln!(out, "endmodule\n");
    // Formulas used above.
    for l in (0..nl).filter(|&l| l != ELSE) {
        let e = match enc {
            PrismEncoding::Object => or_all((0..no).map(|o| v.at(o, l)).collect()),
            _ => format!("l_{}!=0", v.loc(l)),
        };
        let _ = writeln!(out, "formula {} = {e};", v.occ(l));
    }
    if enc == PrismEncoding::Location {
        for o in 0..no {
            let e = and_all(
                (0..nl)
                    .filter(|&l| l != ELSE)
                    .map(|l| format!("l_{}!={}", v.loc(l), o + 1))
                    .collect(),
            );
            let _ = writeln!(out, "formula in_else_{} = {e};", v.obj(o));
        }
    }
    let _ = writeln!(
        out,
        "formula {} = {};",
        v.occ(ELSE),
        or_all((0..no).map(|o| v.at(o, ELSE)).collect())
    );
    for (k, (_, legal, w)) in moves.iter().enumerate() {
        let _ = writeln!(out, "formula legal_{k} = {legal};\nformula w_{k} = {w};");
    }
    let hw: Vec<String> = (0..moves.len())
        .map(|k| format!("(legal_{k} ? w_{k} : 0)"))
        .collect();
    let _ = writeln!(
        out,
        "formula hw = {};",
        if hw.is_empty() {
            "0".into()
        } else {
            hw.join(" + ")
        }
    );
    let _ = writeln!(out, "formula pnoop = (hw>0 ? {} : 1);\n", num(h.noop));
    atoms
        .iter()
        .map(|a| match *a {
            DomainAtom::At(o, l) => v.at(o, l),
            DomainAtom::Occupied(l) => v.occ(l),
            DomainAtom::Empty(l) => format!("!{}", v.occ(l)),
            DomainAtom::Holding(o) => v.at(o, GRIPPER),
            DomainAtom::HumanAt(p) => format!("human={p}"),
            DomainAtom::Const(b) => b.to_string(),
        })
        .collect()
}

/// The files of the product MDP in explicit form: PRISM's (`.tra`, `.sta`, `.lab`) and
/// Storm's (the same transitions with an `mdp` first line, labels with a `#DECLARATION`
/// block), so that PRISM and Storm solve exactly the product probsynth solves.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ExplicitFile {
    /// PRISM `.tra`: `states choices transitions`, then `state choice successor
    /// probability action` lines.
    Tra,
    /// PRISM `.sta`: the variables, then `index:(values)` per state.
    Sta,
    /// PRISM `.lab`: `0="init" 1="accept"`, then `index: labels` lines.
    Lab,
    /// Storm's transitions file.
    StormTra,
    /// Storm's labelling file.
    StormLab,
    /// The property, `Pmax=? [ F "accept" ]`.
    Properties,
}

impl ExplicitFile {
    /// Every file, in the order they are written.
    pub const ALL: [ExplicitFile; 6] = [
        ExplicitFile::Tra,
        ExplicitFile::Sta,
        ExplicitFile::Lab,
        ExplicitFile::StormTra,
        ExplicitFile::StormLab,
        ExplicitFile::Properties,
    ];

    /// The file's name for a scenario called `name`.
    pub fn name(self, name: &str) -> String {
        match self {
            ExplicitFile::Tra => format!("{name}.tra"),
            ExplicitFile::Sta => format!("{name}.sta"),
            ExplicitFile::Lab => format!("{name}.lab"),
            ExplicitFile::StormTra => format!("{name}.storm.tra"),
            ExplicitFile::StormLab => format!("{name}.storm.lab"),
            ExplicitFile::Properties => format!("{name}-explicit.props"),
        }
    }
}

/// The explicit engine's product as the exporter reads it: the explored MDP, its letters
/// and the product's states ([`crate::explicit::product_states`]); each state's row is made
/// again from the MDP as it is written, so the export holds vectors over states and the MDP,
/// never the product's transitions nor a whole file.
pub struct ExplicitModel<'a> {
    /// The domain (names of actions and objects).
    pub domain: &'a Domain,
    /// The explored MDP.
    pub mdp: &'a ExplicitMdp,
    /// The label of every MDP state as a DFA letter ([`crate::explicit::letters`]).
    pub letters: &'a [u64],
    /// The product's states.
    pub product: &'a crate::explicit::ProductStates,
}

impl ExplicitModel<'_> {
    /// Writes one file of the product to `out`, line by line. State 0 is initial; each
    /// target gets one self-loop `done` so that no state deadlocks, which leaves every
    /// reachability probability as it is. State variables: each object's location index,
    /// the human's position, the DFA state. The caller opens and buffers `out` (this module
    /// does no I/O of its own); the transitions files tick `progress` with the states
    /// written.
    ///
    /// # Errors
    /// What writing to `out` returns.
    pub fn write(
        &self,
        file: ExplicitFile,
        out: &mut dyn std::io::Write,
        progress: &dyn crate::progress::Progress,
    ) -> std::io::Result<()> {
        let (d, mdp, product) = (self.domain, self.mdp, self.product);
        let n = product.num_states();
        match file {
            ExplicitFile::Tra | ExplicitFile::StormTra => {
                let prism = file == ExplicitFile::Tra;
                if prism {
                    let (mut choices, mut transitions) = (0usize, 0usize);
                    for (&(s, _), &target) in product.states.iter().zip(&product.target) {
                        if target {
                            choices += 1;
                            transitions += 1;
                        } else {
                            let cs = mdp.choices(s as usize);
                            choices += cs.len();
                            transitions += cs.map(|c| mdp.transitions(c).count()).sum::<usize>();
                        }
                    }
                    writeln!(out, "{n} {choices} {transitions}")?;
                } else {
                    writeln!(out, "mdp")?;
                }
                // A state's lines are made in one buffer (integers by `itoa`, each distinct
                // probability formatted once) and written at once: the 5-spot task's two
                // transitions files have 1.6 G lines.
                let labels: Vec<String> = (0..d.num_action_ids())
                    .map(|i| format!(" {}", action_label(d, d.action_of(i))))
                    .collect();
                let mut probabilities: rustc_hash::FxHashMap<u64, String> = Default::default();
                let mut ints = itoa::Buffer::new();
                let mut line: Vec<u8> = Vec::new();
                for s in 0..n {
                    if s % (1 << 16) == 0 {
                        progress.tick(s as u64, None);
                    }
                    line.clear();
                    let from = ints.format(s).as_bytes().to_vec();
                    if product.target[s] {
                        line.extend_from_slice(&from);
                        line.extend_from_slice(b" 0 ");
                        line.extend_from_slice(&from);
                        line.extend_from_slice(if prism { b" 1 done\n" } else { b" 1\n" });
                        out.write_all(&line)?;
                        continue;
                    }
                    // `k` numbers the state's choices from 0.
                    let (mut choice, mut k) = (None, 0usize);
                    product.row(mdp, self.letters, s, &mut |c, t, p| {
                        if choice.is_some_and(|before| before != c) {
                            k += 1;
                        }
                        choice = Some(c);
                        line.extend_from_slice(&from);
                        line.push(b' ');
                        line.extend_from_slice(ints.format(k).as_bytes());
                        line.push(b' ');
                        line.extend_from_slice(ints.format(t).as_bytes());
                        line.push(b' ');
                        let p = probabilities.entry(p.to_bits()).or_insert_with(|| num(p));
                        line.extend_from_slice(p.as_bytes());
                        if prism {
                            let a = &labels[d.action_id(mdp.choice_action[c])];
                            line.extend_from_slice(a.as_bytes());
                        }
                        line.push(b'\n');
                    });
                    out.write_all(&line)?;
                }
            }
            ExplicitFile::Sta => {
                let mut vars: Vec<String> = d.objects.iter().map(|o| o.name.clone()).collect();
                vars.push("human".into());
                vars.push("q".into());
                writeln!(out, "({})", vars.join(","))?;
                for (i, &(s, q)) in product.states.iter().enumerate() {
                    let st = &mdp.states[s as usize];
                    let mut vals: Vec<String> = (0..d.num_objects())
                        .map(|o| st.loc(o as ObjId).to_string())
                        .collect();
                    vals.push(st.human().to_string());
                    vals.push(q.to_string());
                    writeln!(out, "{i}:({})", vals.join(","))?;
                }
            }
            ExplicitFile::Lab | ExplicitFile::StormLab => {
                let prism = file == ExplicitFile::Lab;
                if prism {
                    writeln!(out, "0=\"init\" 1=\"accept\"")?;
                } else {
                    write!(out, "#DECLARATION\ninit accept\n#END\n")?;
                }
                for s in 0..n {
                    let acc = product.target[s];
                    let labels = match (s == 0, acc, prism) {
                        (true, true, true) => "0 1",
                        (true, false, true) => "0",
                        (false, true, true) => "1",
                        (true, true, false) => "init accept",
                        (true, false, false) => "init",
                        (false, true, false) => "accept",
                        (false, false, _) => continue,
                    };
                    if prism {
                        writeln!(out, "{s}: {labels}")?;
                    } else {
                        writeln!(out, "{s} {labels}")?;
                    }
                }
            }
            ExplicitFile::Properties => writeln!(out, "Pmax=? [ F \"accept\" ]")?,
        }
        Ok(())
    }
}

/// The stochastic game of `--human stochastic-adversarial` as a PRISM-games model
/// (`smg`, turn-based): the explicit arena enumerated (one value of `s` per node, the
/// interventions left part of the node), a `turn` variable (0: the robot chooses, 1: the
/// adversary answers) and the robot's pending choice `c`. The robot's commands carry its
/// action labels; the adversary's are `pass` (Eq. 1 takes its course), `intervene` (one
/// command per legal human action, into the layer below) and `fail` (adversarial
/// failures). Targets and nodes without a robot action loop on `done`. The property is
/// rPATL's `<<robot>> Pmax=? [ F "goal" ]`, which is `Pmaxmin_K`.
///
/// Written to `out` as it is made, ticking `progress` with the nodes written; the
/// properties file is [`GAME_PROPERTIES`].
///
/// # Errors
/// What writing to `out` returns.
pub fn write_prism_game(
    sc: &Scenario,
    arena: &crate::explicit::sgame::Arena,
    game: crate::explicit::game::GameConfig,
    out: &mut dyn std::io::Write,
    progress: &dyn crate::progress::Progress,
) -> std::io::Result<()> {
    let mut sink = Sink { out, error: None };
    prism_game(&mut sink, sc, arena, game, progress);
    sink.finish()
}

fn prism_game(
    out: &mut dyn Write,
    sc: &Scenario,
    arena: &crate::explicit::sgame::Arena,
    game: crate::explicit::game::GameConfig,
    progress: &dyn crate::progress::Progress,
) {
    let d = &sc.domain;
    let ar = arena;
    let n = ar.nodes.len();
    let m = ar.actions.len();
    let _ = writeln!(
        out,
        "// probsynth export of scenario {} as a stochastic game: at most {} adversarial intervention(s){}\n// task: {}\n// s numbers the arena's nodes (product state and interventions left), breadth-first\nsmg\n",
        sc.name,
        game.max_interventions,
        if game.adversarial_failures { " and failures" } else { "" },
        sc.task.formula
    );
    // Each player lists the labels it owns (PRISM-games refuses labels no command uses).
    let idle: Vec<usize> = (0..n)
        .filter(|&v| ar.target[v] || ar.eq1.choices(v).is_empty())
        .collect();
    let mut labels: Vec<String> = ar.actions.iter().map(|&a| action_label(d, a)).collect();
    labels.sort();
    labels.dedup();
    if !idle.is_empty() {
        labels.push("done".into());
    }
    let mut adversary = vec!["pass"];
    if (0..n).any(|v| !ar.interventions(v).is_empty()) {
        adversary.push("intervene");
    }
    if ar.failure.iter().any(Option::is_some) {
        adversary.push("fail");
    }
    let owned = |ls: &mut dyn Iterator<Item = &str>| {
        ls.map(|l| format!("[{l}]")).collect::<Vec<_>>().join(", ")
    };
    let _ = writeln!(
        out,
        "player robot\n  {}\nendplayer\nplayer adversary\n  {}\nendplayer\n",
        owned(&mut labels.iter().map(String::as_str)),
        owned(&mut adversary.iter().copied())
    );
    let _ = writeln!(
        out,
        "module game\n  s : [0..{}] init 0;\n  turn : [0..1] init 0;\n  c : [0..{}] init 0;",
        n.saturating_sub(1),
        m.saturating_sub(1)
    );
    for v in 0..n {
        for c in ar.eq1.choices(v) {
            let _ = writeln!(
                out,
                "  [{}] turn=0 & s={v} -> (turn'=1) & (c'={c});",
                action_label(d, ar.actions[c])
            );
        }
    }
    let back = "(turn'=0) & (c'=0)";
    for v in 0..n {
        if v % (1 << 16) == 0 {
            progress.tick(v as u64, None);
        }
        for c in ar.eq1.choices(v) {
            let row: Vec<String> = ar
                .eq1
                .entries(c)
                .map(|(t, p)| format!("{}:(s'={t}) & {back}", num(p)))
                .collect();
            let _ = writeln!(
                out,
                "  [pass] turn=1 & c={c} & s={v} -> {};",
                row.join(" + ")
            );
            for &(_, t) in ar.interventions(v) {
                let _ = writeln!(
                    out,
                    "  [intervene] turn=1 & c={c} & s={v} -> (s'={t}) & {back};"
                );
            }
            if let Some(t) = ar.failure[c] {
                let _ = writeln!(out, "  [fail] turn=1 & c={c} & s={v} -> (s'={t}) & {back};");
            }
        }
    }
    if !idle.is_empty() {
        let _ = writeln!(out, "  [done] turn=0 & ({}) -> true;", ranges(&idle));
    }
    let targets: Vec<usize> = (0..n).filter(|&v| ar.target[v]).collect();
    let _ = writeln!(
        out,
        "endmodule\n\nlabel \"goal\" = turn=0 & ({});",
        if targets.is_empty() {
            "false".to_string()
        } else {
            ranges(&targets)
        }
    );
}
