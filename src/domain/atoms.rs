//! Atomic propositions of SPEC 4, resolved against a domain, and the labelling function.

use super::{Domain, LocId, ObjId, PosId, State, GRIPPER};
use crate::ltlf::Atom;

/// An atom of SPEC 4 resolved to the domain's indices.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum DomainAtom {
    /// `at(o, l)`: object `o` is at location `l`.
    At(ObjId, LocId),
    /// `occupied(l)`: some object is at `l`.
    Occupied(LocId),
    /// `empty(l)`: no object is at `l`.
    Empty(LocId),
    /// `holding(o)`: object `o` is in the gripper (a different atom from `at(o, gripper)`
    /// for the DFA, the same truth value).
    Holding(ObjId),
    /// `human_at(p)`: the human stands at `p`.
    HumanAt(PosId),
    /// `true` or `false`.
    Const(bool),
}

impl DomainAtom {
    /// The truth value in `s`, given the per-location object counts of `s`.
    pub fn holds(&self, s: &State, counts: &[u16]) -> bool {
        match *self {
            DomainAtom::At(o, l) => s.loc(o) == l,
            DomainAtom::Occupied(l) => counts[l as usize] > 0,
            DomainAtom::Empty(l) => counts[l as usize] == 0,
            DomainAtom::Holding(o) => s.loc(o) == GRIPPER,
            DomainAtom::HumanAt(p) => s.human() == p,
            DomainAtom::Const(b) => b,
        }
    }

    /// Whether the atom names a particular object (then objects are not interchangeable).
    pub fn names_object(&self) -> bool {
        matches!(self, DomainAtom::At(..) | DomainAtom::Holding(_))
    }
}

impl Domain {
    /// Resolves an atom as written against this domain.
    ///
    /// # Errors
    /// A sentence naming the unknown predicate, object, location or position, or the wrong
    /// number of arguments, with the names that would be accepted.
    pub fn resolve_atom(&self, a: &Atom) -> Result<DomainAtom, String> {
        let arity = |n: usize| -> Result<(), String> {
            if a.args.len() == n {
                Ok(())
            } else {
                Err(format!(
                    "`{a}`: `{}` takes {n} argument{}, found {}",
                    a.name,
                    if n == 1 { "" } else { "s" },
                    a.args.len()
                ))
            }
        };
        let obj = |name: &str| -> Result<ObjId, String> {
            self.object_id(name).ok_or_else(|| {
                format!(
                    "`{a}`: unknown object `{name}` (objects: {})",
                    self.object_names().join(", ")
                )
            })
        };
        let loc = |name: &str| -> Result<LocId, String> {
            self.location_id(name).ok_or_else(|| {
                format!(
                    "`{a}`: unknown location `{name}` (locations: {})",
                    self.location_names().join(", ")
                )
            })
        };
        match a.name.as_str() {
            "at" => {
                arity(2)?;
                Ok(DomainAtom::At(obj(&a.args[0])?, loc(&a.args[1])?))
            }
            "occupied" | "empty" => {
                arity(1)?;
                let l = loc(&a.args[0])?;
                Ok(if a.name == "occupied" { DomainAtom::Occupied(l) } else { DomainAtom::Empty(l) })
            }
            "holding" => {
                arity(1)?;
                Ok(DomainAtom::Holding(obj(&a.args[0])?))
            }
            "human_at" => {
                arity(1)?;
                if self.human.positions.is_empty() {
                    return Err(format!("`{a}`: the human has no positions (add human.positions)"));
                }
                self.position_id(&a.args[0]).map(DomainAtom::HumanAt).ok_or_else(|| {
                    format!("`{a}`: unknown position `{}` (positions: {})", a.args[0], self.position_names().join(", "))
                })
            }
            "true" | "false" if a.args.is_empty() => Ok(DomainAtom::Const(a.name == "true")),
            _ => Err(format!(
                "unknown proposition `{a}` (use at(o,l), occupied(l), empty(l), holding(o), human_at(p), or a task.define macro)"
            )),
        }
    }

    /// The label of `s`: the truth value of each atom of `atoms`.
    pub fn label(&self, s: &State, atoms: &[DomainAtom]) -> Vec<bool> {
        let counts = self.counts(s);
        atoms.iter().map(|a| a.holds(s, &counts)).collect()
    }

    /// The label of `s` as a bit set (bit `j` for `atoms[j]`); at most 64 atoms.
    pub fn label_bits(&self, s: &State, atoms: &[DomainAtom]) -> u64 {
        let counts = self.counts(s);
        atoms.iter().enumerate().fold(0u64, |acc, (j, a)| {
            acc | (u64::from(a.holds(s, &counts)) << j)
        })
    }
}
