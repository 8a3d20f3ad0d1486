//! Reports of a DFA: readable text, the SPEC 8 JSON and a Graphviz DOT picture.

use serde::Serialize;

use crate::dfa::{Dfa, Translated};

/// One transition in the JSON form.
#[derive(Serialize, Debug, Clone)]
pub struct JsonTransition {
    /// Source state.
    pub from: usize,
    /// Target state.
    pub to: usize,
    /// The guard as a formula over the atoms with `!`, `&`, `|`, `true`, `false`.
    pub guard: String,
}

/// The SPEC 8 `dfa --json` object.
#[derive(Serialize, Debug, Clone)]
pub struct DfaJson {
    /// The formula (macros expanded) as printed by probsynth.
    pub formula: String,
    /// Atom strings as written, in letter-bit order.
    pub atoms: Vec<String>,
    /// Number of states.
    pub states: u128,
    /// The initial state.
    pub initial: usize,
    /// Accepting states (not with `--no-transitions`, which numbers no state).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub accepting: Option<Vec<usize>>,
    /// Number of accepting states.
    pub accepting_count: u128,
    /// Number of transitions (edges with distinct targets).
    pub transition_count: u128,
    /// Every transition (not with `--no-transitions`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub transitions: Option<Vec<JsonTransition>>,
    /// Seconds the translation and minimisation took, the transition function held as
    /// decision diagrams.
    pub time_s: f64,
    /// Seconds writing the transitions out as guarded edges took (0 with
    /// `--no-transitions`).
    pub output_s: f64,
}

/// The JSON object of a DFA, its transitions written out.
pub fn dfa_json(dfa: &Dfa, formula: &str, time_s: f64, output_s: f64) -> DfaJson {
    let names = dfa.atom_names();
    let accepting: Vec<usize> = (0..dfa.num_states())
        .filter(|&q| dfa.accepting[q])
        .collect();
    DfaJson {
        formula: formula.to_string(),
        atoms: names.clone(),
        states: dfa.num_states() as u128,
        initial: dfa.initial,
        accepting_count: accepting.len() as u128,
        accepting: Some(accepting),
        transition_count: dfa.num_edges() as u128,
        transitions: Some(
            dfa.edges
                .iter()
                .enumerate()
                .flat_map(|(q, es)| es.iter().map(move |e| (q, e)))
                .map(|(q, e)| JsonTransition {
                    from: q,
                    to: e.target,
                    guard: e.guard.to_formula(&names),
                })
                .collect(),
        ),
        time_s,
        output_s,
    }
}

/// The JSON object of a DFA's sizes (`--no-transitions`).
pub fn dfa_sizes_json(t: &Translated, formula: &str, time_s: f64) -> DfaJson {
    DfaJson {
        formula: formula.to_string(),
        atoms: t.atom_names(),
        states: t.num_states(),
        initial: 0,
        accepting: None,
        accepting_count: t.num_accepting(),
        transition_count: t.num_edges(),
        transitions: None,
        time_s,
        output_s: 0.0,
    }
}

/// A DFA's sizes for people (`--no-transitions`).
pub fn dfa_sizes_text(t: &Translated, formula: &str, time_s: f64) -> String {
    let names = t.atom_names();
    format!(
        "formula: {formula}\natoms: {}\nstates: {} (initial 0, {} accepting), transitions: {}, built in {:.3} s{}\n",
        if names.is_empty() { "(none)".to_string() } else { names.join(", ") },
        t.num_states(),
        t.num_accepting(),
        t.num_edges(),
        time_s,
        if t.is_product() {
            " (held as the product of its conjuncts, minimal as it stands)"
        } else {
            ""
        }
    )
}

/// The DFA in the Hanoi Omega-Automata format (HOA v1) that Spot and Owl read: one state
/// per DFA state, state-based acceptance with the accepting states in set 0 (`Inf(0)`,
/// named `Buchi`; on finite words the set marks the final states), the atoms as atomic
/// propositions in letter-bit order, and each transition's guard as an HOA label over
/// their numbers.
pub fn dfa_hoa(dfa: &Dfa, formula: &str) -> String {
    let names = dfa.atom_names();
    let quote = |s: &str| format!("\"{}\"", s.replace('\\', "\\\\").replace('"', "\\\""));
    let numbers: Vec<String> = (0..names.len()).map(|i| i.to_string()).collect();
    let mut s = format!(
        "HOA: v1\nname: {}\nStates: {}\nStart: {}\nAP: {}{}\nacc-name: Buchi\nAcceptance: 1 Inf(0)\nproperties: trans-labels explicit-labels state-acc deterministic complete\ntool: \"probsynth\"\n--BODY--\n",
        quote(formula),
        dfa.num_states(),
        dfa.initial,
        names.len(),
        names.iter().map(|n| format!(" {}", quote(n))).collect::<String>()
    );
    for (q, es) in dfa.edges.iter().enumerate() {
        s.push_str(&format!(
            "State: {q}{}\n",
            if dfa.accepting[q] { " {0}" } else { "" }
        ));
        for e in es {
            let label = e
                .guard
                .to_formula(&numbers)
                .replace("true", "t")
                .replace("false", "f");
            s.push_str(&format!("  [{label}] {}\n", e.target));
        }
    }
    s.push_str("--END--\n");
    s
}

/// The DFA for people: size, initial and accepting states, each transition with its guard.
pub fn dfa_text(dfa: &Dfa, formula: &str, time_s: f64, output_s: f64) -> String {
    let names = dfa.atom_names();
    let mut s = format!(
        "formula: {formula}\natoms: {}\nstates: {} (initial {}, accepting {:?}), transitions: {}, built in {:.3} s, written out in {:.3} s\n",
        if names.is_empty() { "(none)".to_string() } else { names.join(", ") },
        dfa.num_states(),
        dfa.initial,
        (0..dfa.num_states()).filter(|&q| dfa.accepting[q]).collect::<Vec<_>>(),
        dfa.num_edges(),
        time_s,
        output_s
    );
    for (q, es) in dfa.edges.iter().enumerate() {
        for e in es {
            s.push_str(&format!(
                "  {q} -> {}: {}\n",
                e.target,
                e.guard.to_formula(&names)
            ));
        }
    }
    s
}

/// A Graphviz picture: accepting states drawn double, an arrow into the initial state.
pub fn dfa_dot(dfa: &Dfa, formula: &str) -> String {
    let names = dfa.atom_names();
    let esc = |s: &str| s.replace('\\', "\\\\").replace('"', "\\\"");
    let mut s = format!(
        "digraph dfa {{\n  label=\"{}\";\n  rankdir=LR;\n  init [shape=point];\n",
        esc(formula)
    );
    for q in 0..dfa.num_states() {
        let shape = if dfa.accepting[q] {
            "doublecircle"
        } else {
            "circle"
        };
        s.push_str(&format!("  q{q} [shape={shape}, label=\"{q}\"];\n"));
    }
    s.push_str(&format!("  init -> q{};\n", dfa.initial));
    for (q, es) in dfa.edges.iter().enumerate() {
        for e in es {
            s.push_str(&format!(
                "  q{q} -> q{} [label=\"{}\"];\n",
                e.target,
                esc(&e.guard.to_formula(&names))
            ));
        }
    }
    s.push_str("}\n");
    s
}
