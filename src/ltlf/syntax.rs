//! # LTLf abstract syntax
//!
//! The formula tree exactly as written (after macro expansion), with the derived operators
//! kept as their own nodes so that printing gives back what the user wrote. Atoms are
//! domain-independent: a name with optional arguments, compared as written.

use std::fmt;

/// An atomic proposition as written in a formula: `holding(red)`, `at(red, top)` or a bare
/// name such as `a1`. Two atoms are the same proposition exactly when name and arguments agree.
#[derive(Clone, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct Atom {
    /// The predicate or proposition name.
    pub name: String,
    /// The arguments, empty for a bare proposition.
    pub args: Vec<String>,
}

impl Atom {
    /// A bare proposition without arguments.
    pub fn prop(name: impl Into<String>) -> Self {
        Atom {
            name: name.into(),
            args: Vec::new(),
        }
    }

    /// A predicate applied to arguments.
    pub fn pred(name: impl Into<String>, args: &[&str]) -> Self {
        Atom {
            name: name.into(),
            args: args.iter().map(|a| a.to_string()).collect(),
        }
    }
}

impl fmt::Display for Atom {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.name)?;
        if !self.args.is_empty() {
            write!(f, "({})", self.args.join(","))?;
        }
        Ok(())
    }
}

/// An LTLf formula over finite, non-empty traces (SPEC 4).
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub enum Formula {
    /// Holds everywhere.
    True,
    /// Holds nowhere.
    False,
    /// Holds at the last position of the trace (`!X true`).
    Last,
    /// An atomic proposition, true at a position whose letter contains it.
    Atom(Atom),
    /// Negation.
    Not(Box<Formula>),
    /// Strong next: a next position exists and the operand holds there.
    Next(Box<Formula>),
    /// Weak next (`WX`, also written `N`): if a next position exists, the operand holds there.
    WeakNext(Box<Formula>),
    /// Eventually: the operand holds now or at some later position.
    Eventually(Box<Formula>),
    /// Globally: the operand holds now and at every later position.
    Always(Box<Formula>),
    /// Strong until: the right operand holds eventually, the left one until then.
    Until(Box<Formula>, Box<Formula>),
    /// Release: `f R g = !(!f U !g)`.
    Release(Box<Formula>, Box<Formula>),
    /// Weak until: `f W g = (f U g) | G f`.
    WeakUntil(Box<Formula>, Box<Formula>),
    /// Conjunction.
    And(Box<Formula>, Box<Formula>),
    /// Disjunction.
    Or(Box<Formula>, Box<Formula>),
    /// Implication.
    Implies(Box<Formula>, Box<Formula>),
    /// Equivalence.
    Iff(Box<Formula>, Box<Formula>),
}

impl Formula {
    /// The atom as a formula.
    pub fn atom(a: Atom) -> Self {
        Formula::Atom(a)
    }
    /// `f & g`.
    pub fn and(f: Formula, g: Formula) -> Self {
        Formula::And(Box::new(f), Box::new(g))
    }
    /// `f | g`.
    pub fn or(f: Formula, g: Formula) -> Self {
        Formula::Or(Box::new(f), Box::new(g))
    }

    /// The distinct atoms of the formula, in order of first occurrence from the left.
    pub fn atoms(&self) -> Vec<Atom> {
        let mut out = Vec::new();
        self.visit_atoms(&mut |a| {
            if !out.contains(a) {
                out.push(a.clone());
            }
        });
        out
    }

    /// Calls `f` on every atom occurrence, left to right.
    pub fn visit_atoms(&self, f: &mut dyn FnMut(&Atom)) {
        match self {
            Formula::True | Formula::False | Formula::Last => {}
            Formula::Atom(a) => f(a),
            Formula::Not(x)
            | Formula::Next(x)
            | Formula::WeakNext(x)
            | Formula::Eventually(x)
            | Formula::Always(x) => x.visit_atoms(f),
            Formula::Until(a, b)
            | Formula::Release(a, b)
            | Formula::WeakUntil(a, b)
            | Formula::And(a, b)
            | Formula::Or(a, b)
            | Formula::Implies(a, b)
            | Formula::Iff(a, b) => {
                a.visit_atoms(f);
                b.visit_atoms(f);
            }
        }
    }

    /// Replaces every bare atom named in `lookup` by its formula (one level; the caller
    /// handles nesting).
    pub fn map_atoms(&self, lookup: &dyn Fn(&Atom) -> Option<Formula>) -> Formula {
        let m = |x: &Formula| Box::new(x.map_atoms(lookup));
        match self {
            Formula::True => Formula::True,
            Formula::False => Formula::False,
            Formula::Last => Formula::Last,
            Formula::Atom(a) => lookup(a).unwrap_or_else(|| Formula::Atom(a.clone())),
            Formula::Not(x) => Formula::Not(m(x)),
            Formula::Next(x) => Formula::Next(m(x)),
            Formula::WeakNext(x) => Formula::WeakNext(m(x)),
            Formula::Eventually(x) => Formula::Eventually(m(x)),
            Formula::Always(x) => Formula::Always(m(x)),
            Formula::Until(a, b) => Formula::Until(m(a), m(b)),
            Formula::Release(a, b) => Formula::Release(m(a), m(b)),
            Formula::WeakUntil(a, b) => Formula::WeakUntil(m(a), m(b)),
            Formula::And(a, b) => Formula::And(m(a), m(b)),
            Formula::Or(a, b) => Formula::Or(m(a), m(b)),
            Formula::Implies(a, b) => Formula::Implies(m(a), m(b)),
            Formula::Iff(a, b) => Formula::Iff(m(a), m(b)),
        }
    }

    /// Number of operator and atom nodes in the tree.
    pub fn size(&self) -> usize {
        match self {
            Formula::True | Formula::False | Formula::Last | Formula::Atom(_) => 1,
            Formula::Not(x)
            | Formula::Next(x)
            | Formula::WeakNext(x)
            | Formula::Eventually(x)
            | Formula::Always(x) => 1 + x.size(),
            Formula::Until(a, b)
            | Formula::Release(a, b)
            | Formula::WeakUntil(a, b)
            | Formula::And(a, b)
            | Formula::Or(a, b)
            | Formula::Implies(a, b)
            | Formula::Iff(a, b) => 1 + a.size() + b.size(),
        }
    }
}

/// Binding strength of each printed form, loosest first; used by the printer and the parser.
#[derive(Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Debug)]
pub(crate) enum Prec {
    Iff = 0,
    Implies = 1,
    Or = 2,
    And = 3,
    Temporal = 4,
    Unary = 5,
}

impl Formula {
    fn prec(&self) -> Prec {
        match self {
            Formula::Iff(..) => Prec::Iff,
            Formula::Implies(..) => Prec::Implies,
            Formula::Or(..) => Prec::Or,
            Formula::And(..) => Prec::And,
            Formula::Until(..) | Formula::Release(..) | Formula::WeakUntil(..) => Prec::Temporal,
            _ => Prec::Unary,
        }
    }

    fn write_operand(&self, f: &mut fmt::Formatter<'_>, min: Prec, strict: bool) -> fmt::Result {
        let p = self.prec();
        if p < min || (strict && p == min) {
            write!(f, "({self})")
        } else {
            write!(f, "{self}")
        }
    }

    /// Binary operator: `left_strict` is true for right-associative operators (their left
    /// operand needs parentheses at equal precedence); left-associative ones (`&`, `|`)
    /// need them on the right.
    fn write_bin(
        f: &mut fmt::Formatter<'_>,
        a: &Formula,
        op: &str,
        b: &Formula,
        p: Prec,
        right_assoc: bool,
    ) -> fmt::Result {
        a.write_operand(f, p, right_assoc)?;
        write!(f, " {op} ")?;
        b.write_operand(f, p, !right_assoc)
    }
}

/// Prints in the SPEC 4 syntax with the fewest parentheses that parse back to the same tree.
/// `!f`.
impl std::ops::Not for Formula {
    type Output = Formula;
    fn not(self) -> Formula {
        Formula::Not(Box::new(self))
    }
}

impl fmt::Display for Formula {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let unary = |f: &mut fmt::Formatter<'_>, op: &str, x: &Formula| -> fmt::Result {
            f.write_str(op)?;
            x.write_operand(f, Prec::Unary, false)
        };
        match self {
            Formula::True => f.write_str("true"),
            Formula::False => f.write_str("false"),
            Formula::Last => f.write_str("last"),
            Formula::Atom(a) => write!(f, "{a}"),
            Formula::Not(x) => unary(f, "!", x),
            Formula::Next(x) => unary(f, "X ", x),
            Formula::WeakNext(x) => unary(f, "WX ", x),
            Formula::Eventually(x) => unary(f, "F ", x),
            Formula::Always(x) => unary(f, "G ", x),
            Formula::Until(a, b) => Formula::write_bin(f, a, "U", b, Prec::Temporal, true),
            Formula::Release(a, b) => Formula::write_bin(f, a, "R", b, Prec::Temporal, true),
            Formula::WeakUntil(a, b) => Formula::write_bin(f, a, "W", b, Prec::Temporal, true),
            Formula::And(a, b) => Formula::write_bin(f, a, "&", b, Prec::And, false),
            Formula::Or(a, b) => Formula::write_bin(f, a, "|", b, Prec::Or, false),
            Formula::Implies(a, b) => Formula::write_bin(f, a, "->", b, Prec::Implies, true),
            Formula::Iff(a, b) => Formula::write_bin(f, a, "<->", b, Prec::Iff, true),
        }
    }
}
