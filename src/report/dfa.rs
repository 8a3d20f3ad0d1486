//! Reports of a DFA: readable text, the SPEC 8 JSON and a Graphviz DOT picture.

use serde::Serialize;

use crate::dfa::Dfa;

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
    pub states: usize,
    /// The initial state.
    pub initial: usize,
    /// Accepting states.
    pub accepting: Vec<usize>,
    /// Every transition.
    pub transitions: Vec<JsonTransition>,
    /// Seconds the translation took.
    pub time_s: f64,
}

/// The JSON object of a DFA.
pub fn dfa_json(dfa: &Dfa, formula: &str, time_s: f64) -> DfaJson {
    let names = dfa.atom_names();
    DfaJson {
        formula: formula.to_string(),
        atoms: names.clone(),
        states: dfa.num_states(),
        initial: dfa.initial,
        accepting: (0..dfa.num_states())
            .filter(|&q| dfa.accepting[q])
            .collect(),
        transitions: dfa
            .edges
            .iter()
            .enumerate()
            .flat_map(|(q, es)| es.iter().map(move |e| (q, e)))
            .map(|(q, e)| JsonTransition {
                from: q,
                to: e.target,
                guard: e.guard.to_formula(&names),
            })
            .collect(),
        time_s,
    }
}

/// The DFA for people: size, initial and accepting states, each transition with its guard.
pub fn dfa_text(dfa: &Dfa, formula: &str, time_s: f64) -> String {
    let names = dfa.atom_names();
    let mut s = format!(
        "formula: {formula}\natoms: {}\nstates: {} (initial {}, accepting {:?}), transitions: {}, built in {:.3} s\n",
        if names.is_empty() { "(none)".to_string() } else { names.join(", ") },
        dfa.num_states(),
        dfa.initial,
        (0..dfa.num_states()).filter(|&q| dfa.accepting[q]).collect::<Vec<_>>(),
        dfa.num_edges(),
        time_s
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
