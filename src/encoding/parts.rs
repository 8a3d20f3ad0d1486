//! Where a symbolic DFA's parts go in the order: the state variables each part's
//! transitions read, and a state order with each part right below what it reads. A part's
//! step relation is a function of the next state's labels; next to the variables those
//! labels depend on, its diagram stays a chain of local tests (subgoals10 under
//! `location`: 744 transition nodes against 17,051 with the parts in a group of their own).

use super::EncodingKind;
use crate::dfa::Conjuncts;
use crate::domain::{Domain, DomainAtom, ELSE, GRIPPER};

/// The state-group names of an encoding (its state variables but the integer encoding's
/// one, as the layout names them): objects, or locations but `else`; `human` last when the
/// human has positions.
pub fn state_names(d: &Domain, enc: EncodingKind) -> Vec<String> {
    let mut v: Vec<String> = match enc {
        EncodingKind::Integer => vec!["s".into()],
        EncodingKind::Object => d.objects.iter().map(|o| o.name.clone()).collect(),
        _ => d
            .locations
            .iter()
            .enumerate()
            .filter(|(i, _)| *i != ELSE as usize)
            .map(|(_, l)| l.name.clone())
            .collect(),
    };
    if !d.human.positions.is_empty() {
        v.push("human".into());
    }
    v
}

/// For each part of a symbolic DFA, the state variables of `enc` its transitions read:
/// the object of `at(o, l)` and `holding(o)` under `object`; the location of `at(o, l)`,
/// `occupied(l)` and `empty(l)` (the gripper for `holding`) under the location-based
/// encodings; `human` for `human_at(p)`.
pub fn part_reads(d: &Domain, enc: EncodingKind, parts: &Conjuncts) -> Vec<Vec<String>> {
    let by_object = enc == EncodingKind::Object;
    parts
        .parts
        .iter()
        .map(|p| {
            let mask = p.reads();
            let mut names: Vec<String> = Vec::new();
            for (j, a) in p.atoms.iter().enumerate() {
                if mask >> j & 1 == 0 {
                    continue;
                }
                let name =
                    match d.resolve_atom(a) {
                        Ok(DomainAtom::At(o, _) | DomainAtom::Holding(o)) if by_object => {
                            Some(d.objects[o as usize].name.clone())
                        }
                        Ok(
                            DomainAtom::At(_, l) | DomainAtom::Occupied(l) | DomainAtom::Empty(l),
                        ) if !by_object => Some(d.locations[l as usize].name.clone()),
                        Ok(DomainAtom::Holding(_)) if !by_object => {
                            Some(d.locations[GRIPPER as usize].name.clone())
                        }
                        Ok(DomainAtom::HumanAt(_)) => Some("human".to_string()),
                        _ => None,
                    };
                if let Some(n) = name {
                    if !names.contains(&n) {
                        names.push(n);
                    }
                }
            }
            names
        })
        .collect()
}

/// `st` with each part `q<k>` placed right below the last state variable it reads, not
/// counting the variables every part reads (they give no locality; the human's position in
/// a task whose every subgoal waits for the human to be away). Parts that read nothing
/// else stay in the dfa group.
pub fn with_parts(st: &[String], reads: &[Vec<String>]) -> Vec<String> {
    let common = |n: &String| reads.len() > 1 && reads.iter().all(|r| r.contains(n));
    let mut out = st.to_vec();
    for (k, r) in reads.iter().enumerate() {
        let at = out
            .iter()
            .enumerate()
            .filter(|(_, n)| r.contains(n) && !common(n))
            .map(|(i, _)| i)
            .max();
        if let Some(i) = at {
            out.insert(i + 1, format!("q{k}"));
        }
    }
    out
}
