//! `--encoding auto`, the default: which encoding a scenario is solved under, and why.
//!
//! The rule, in order (each step from a measured study, docs/RESULTS.md "Choosing an
//! encoding"):
//!
//! 1. `--state-order` names an object: `object` (the only encoding with object variables).
//! 2. Some class of interchangeable objects has two members or more: `class`, the exact
//!    quotient, strictly smaller than the concrete model (guarded-tower8: 922 quotient
//!    states against 438,402, 0.16 s against 15.8 s under `location`; temporal3: 1,058
//!    against 6,092).
//! 3. Every object is a class of its own (the task names each, or their success
//!    probabilities or human weights differ) and the named locations form one stack
//!    (each rests on at most one, at most one rests on each, one bottom): `object`
//!    (tower12 of named blocks: 7.0 s against 20.7 s under `location`).
//! 4. Otherwise `location` (arches8: 2.5 s against 5.9 s under `object`; pyramid8: 2.4 s
//!    against 4.9 s; temporal5: 56 s against more than 400 s).

use super::EncodingKind;
use crate::domain::{Domain, DomainAtom, ELSE, GRIPPER};

/// The encoding `--encoding auto` picked, with the sentence the report shows.
#[derive(Clone, Debug, PartialEq)]
pub struct Choice {
    /// The encoding.
    pub kind: EncodingKind,
    /// Why, in one sentence.
    pub reason: String,
}

/// The encoding for a scenario whose task reads `atoms`; `state_order` is the ordering's
/// explicit state order (empty when none is given). See the module's rule.
pub fn choose(d: &Domain, atoms: &[DomainAtom], state_order: &[String]) -> Choice {
    if let Some(o) = state_order
        .iter()
        .find(|n| d.objects.iter().any(|o| &o.name == *n))
    {
        return Choice {
            kind: EncodingKind::Object,
            reason: format!("the state order names the object `{o}`"),
        };
    }
    let (classes, _) = d.classes(atoms);
    let n = d.num_objects();
    if classes.members.len() < n {
        let alike = classes.members.iter().filter(|m| m.len() > 1).count();
        return Choice {
            kind: EncodingKind::Class,
            reason: format!(
                "{n} objects in {} class(es), {alike} with interchangeable members: the exact \
                 quotient is smaller than the concrete model",
                classes.members.len()
            ),
        };
    }
    if one_stack(d) {
        return Choice {
            kind: EncodingKind::Object,
            reason: "every object is a class of its own and the locations form one stack".into(),
        };
    }
    Choice {
        kind: EncodingKind::Location,
        reason: "every object is a class of its own and the locations are not one stack".into(),
    }
}

/// Whether the named locations (all but the gripper and `else`; at least two) form one
/// stack: each rests on at most one other, at most one rests on each, and exactly one
/// rests on none.
fn one_stack(d: &Domain) -> bool {
    let named: Vec<_> = d
        .locations
        .iter()
        .enumerate()
        .filter(|(i, _)| *i != GRIPPER as usize && *i != ELSE as usize)
        .map(|(_, l)| l)
        .collect();
    named.len() >= 2
        && named
            .iter()
            .all(|l| l.rests_on.len() <= 1 && l.below_of.len() <= 1)
        && named.iter().filter(|l| l.rests_on.is_empty()).count() == 1
}

#[cfg(test)]
mod tests {
    use super::*;

    fn domain(toml: &str) -> crate::scenario::Scenario {
        crate::scenario::parse_str(toml, "test.toml", "t").expect("a valid scenario")
    }

    const TOWER: &str = r#"
name = "t"
[domain]
locations = ["t1", "t2", "t3"]
rests_on = { t2 = ["t1"], t3 = ["t2"] }
objects = [{ name = "a", at = "else" }, { name = "b", at = "else" }, { name = "c", at = "else" }]
[robot]
success = 0.9
[human]
noop = 0.4
[task]
ltlf = "F goal"
"#;

    fn with_goal(base: &str, goal: &str) -> crate::scenario::Scenario {
        domain(&format!("{base}define = {{ goal = \"{goal}\" }}\n"))
    }

    #[test]
    fn interchangeable_objects_give_class() {
        let sc = with_goal(TOWER, "occupied(t3)");
        let c = choose(&sc.domain, &sc.task.resolved, &[]);
        assert_eq!(c.kind, EncodingKind::Class, "{}", c.reason);
        // One named object leaves two alike: still a class of two.
        let sc = with_goal(TOWER, "at(a, t1) & occupied(t3)");
        assert_eq!(
            choose(&sc.domain, &sc.task.resolved, &[]).kind,
            EncodingKind::Class
        );
    }

    #[test]
    fn named_objects_follow_the_shape_of_the_locations() {
        let goal = "at(a, t1) & at(b, t2) & at(c, t3)";
        let sc = with_goal(TOWER, goal);
        assert_eq!(
            choose(&sc.domain, &sc.task.resolved, &[]).kind,
            EncodingKind::Object
        );
        let arch = TOWER.replace(
            "rests_on = { t2 = [\"t1\"], t3 = [\"t2\"] }",
            "rests_on = { t3 = [\"t1\", \"t2\"] }",
        );
        let sc = with_goal(&arch, goal);
        assert_eq!(
            choose(&sc.domain, &sc.task.resolved, &[]).kind,
            EncodingKind::Location
        );
        // A state order by objects asks for object variables whatever the rule says.
        let sc = with_goal(&arch, "occupied(t3)");
        let c = choose(&sc.domain, &sc.task.resolved, &["b".into(), "a".into()]);
        assert_eq!(c.kind, EncodingKind::Object);
        assert!(c.reason.contains("`b`"), "{}", c.reason);
    }
}
