//! Classes of interchangeable objects: the partition behind the `class` encoding (and its
//! special case `occupancy`, one class).
//!
//! Two objects are interchangeable when the robot and the human treat them alike (the
//! same success probability, the same human weight) and the task does not name either.
//! Swapping two interchangeable objects maps the MDP onto itself (every rule of SPEC 3
//! reads an object only through its success probability, its weight and its location),
//! and it keeps every label of the task; so states that differ by such a swap are
//! bisimilar, and the quotient that records per location only the class of its object
//! has the same `Pmax`. [`Domain::canonical_in`] picks the representative of a state's
//! orbit that quotient tables are indexed by.

use super::{Domain, DomainAtom, LocId, ObjId, PosId, State, ELSE};

/// A partition of the objects into classes of interchangeable ones.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Classes {
    /// The class of every object.
    pub of: Vec<u16>,
    /// The members of every class in object order; classes ordered by first member.
    pub members: Vec<Vec<ObjId>>,
}

impl Classes {
    /// All `n` objects in one class (the `occupancy` quotient).
    pub fn one(n: usize) -> Self {
        Classes {
            of: vec![0; n],
            members: if n == 0 {
                Vec::new()
            } else {
                vec![(0..n as ObjId).collect()]
            },
        }
    }

    /// Number of classes.
    pub fn len(&self) -> usize {
        self.members.len()
    }

    /// Whether there are no classes (no objects).
    pub fn is_empty(&self) -> bool {
        self.members.is_empty()
    }

    /// The classes from their members' names (as policy files keep them).
    ///
    /// # Errors
    /// A sentence naming an unknown object, or one listed twice or not at all.
    pub fn from_names(d: &Domain, names: &[Vec<String>]) -> Result<Self, String> {
        let mut of = vec![u16::MAX; d.num_objects()];
        let mut members = Vec::new();
        for (c, class) in names.iter().enumerate() {
            let mut m = Vec::new();
            for n in class {
                let o = d
                    .objects
                    .iter()
                    .position(|x| &x.name == n)
                    .ok_or_else(|| format!("class {c} names unknown object `{n}`"))?;
                if of[o] != u16::MAX {
                    return Err(format!("object `{n}` is in two classes"));
                }
                of[o] = c as u16;
                m.push(o as ObjId);
            }
            m.sort_unstable();
            members.push(m);
        }
        if let Some(o) = of.iter().position(|&c| c == u16::MAX) {
            return Err(format!("object `{}` is in no class", d.objects[o].name));
        }
        Ok(Classes { of, members })
    }

    /// The members' names of every class.
    pub fn names(&self, d: &Domain) -> Vec<Vec<String>> {
        self.members
            .iter()
            .map(|m| {
                m.iter()
                    .map(|&o| d.objects[o as usize].name.clone())
                    .collect()
            })
            .collect()
    }
}

impl Domain {
    /// The classes of interchangeable objects when the task's atoms are `atoms`: objects
    /// with the same success probability and human weight share a class, except that an
    /// object the task names is a class of its own. Also returns one sentence per class
    /// saying what sets it apart.
    pub fn classes(&self, atoms: &[DomainAtom]) -> (Classes, Vec<String>) {
        let named: Vec<bool> = (0..self.num_objects() as ObjId)
            .map(|o| {
                atoms
                    .iter()
                    .any(|a| matches!(*a, DomainAtom::At(x, _) | DomainAtom::Holding(x) if x == o))
            })
            .collect();
        let key = |o: usize| {
            (
                self.objects[o].success.to_bits(),
                self.human.w_object[o].to_bits(),
            )
        };
        let mut of = vec![0u16; self.num_objects()];
        let mut members: Vec<Vec<ObjId>> = Vec::new();
        let mut why = Vec::new();
        for o in 0..self.num_objects() {
            let joins = (!named[o])
                .then(|| {
                    members
                        .iter()
                        .position(|m| !named[m[0] as usize] && key(m[0] as usize) == key(o))
                })
                .flatten();
            match joins {
                Some(c) => {
                    of[o] = c as u16;
                    members[c].push(o as ObjId);
                }
                None => {
                    of[o] = members.len() as u16;
                    members.push(vec![o as ObjId]);
                }
            }
        }
        for m in &members {
            let o = m[0] as usize;
            let list: Vec<&str> = m
                .iter()
                .map(|&x| self.objects[x as usize].name.as_str())
                .collect();
            why.push(if named[o] {
                format!("{{{}}}: named by the task", list.join(", "))
            } else {
                format!(
                    "{{{}}}: success {}, human weight {}",
                    list.join(", "),
                    self.objects[o].success,
                    self.human.w_object[o]
                )
            });
        }
        (Classes { of, members }, why)
    }

    /// The representative of a state's orbit under swaps within classes: the members of
    /// each class, in order, fill the bounded locations that hold that class in location
    /// order (the gripper first); the rest of the class is in `else`. With one class this
    /// is [`Domain::canonical`].
    pub fn canonical_in(&self, s: &State, classes: &Classes) -> State {
        self.state_of_class_code(&self.class_code(s, classes), classes, s.human())
    }

    /// The canonical state of a class code (see [`Domain::class_code`]); codes naming a
    /// class more often than it has members keep the extra locations empty.
    pub fn state_of_class_code(&self, code: &[u64], classes: &Classes, human: PosId) -> State {
        let mut locs = vec![ELSE; self.objects.len()];
        let mut next = vec![0usize; classes.len()];
        let bounded = (0..self.num_locations() as LocId).filter(|&l| l != ELSE);
        for (l, &v) in bounded.zip(code) {
            let c = v as usize;
            if c > 0 && c <= classes.len() && next[c - 1] < classes.members[c - 1].len() {
                locs[classes.members[c - 1][next[c - 1]] as usize] = l;
                next[c - 1] += 1;
            }
        }
        State::new(&locs, human)
    }

    /// The class code of a state: per bounded location in location order (the gripper
    /// first, `else` skipped), 0 when empty or one plus the class of its object.
    pub fn class_code(&self, s: &State, classes: &Classes) -> Vec<u64> {
        let mut v = vec![0u64; self.num_locations()];
        for o in 0..self.objects.len() as ObjId {
            if s.loc(o) != ELSE {
                v[s.loc(o) as usize] = 1 + u64::from(classes.of[o as usize]);
            }
        }
        v.remove(ELSE as usize);
        v
    }
}
