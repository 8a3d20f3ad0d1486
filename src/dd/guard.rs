//! Guards: Boolean functions over the atoms of a task, as self-contained BDDs
//! (biodivine-lib-bdd). A guard is a plain value: no manager, cheap to clone and to
//! evaluate on a letter (a 64-bit set of true atoms).

use biodivine_lib_bdd::{
    Bdd as BBdd, BddNode, BddPartialValuation, BddPointer, BddVariable, BddVariableSet,
};

/// A conjunction of literals over atom bits: atoms in `pos` must be true, atoms in `neg`
/// false, the others are free.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Default)]
pub struct Cube {
    /// Atoms required true.
    pub pos: u64,
    /// Atoms required false.
    pub neg: u64,
}

impl Cube {
    /// Whether the letter satisfies the cube.
    pub fn contains(&self, letter: u64) -> bool {
        letter & self.pos == self.pos && letter & self.neg == 0
    }
}

/// A Boolean function over `num_atoms` atoms.
#[derive(Clone, Debug)]
pub struct Guard {
    bdd: BBdd,
    num_atoms: u16,
}

impl PartialEq for Guard {
    fn eq(&self, other: &Self) -> bool {
        self.num_atoms == other.num_atoms && self.bdd.iff(&other.bdd).is_true()
    }
}

fn vars(n: u16) -> BddVariableSet {
    BddVariableSet::new_anonymous(n)
}

impl Guard {
    /// The conjunction of the literals of one cube, built directly as a chain of nodes.
    pub fn from_cube(num_atoms: usize, c: Cube) -> Guard {
        let n = num_atoms.min(64) as u16;
        let mut nodes = vec![BddNode::mk_zero(n), BddNode::mk_one(n)];
        let mut below = BddPointer::one();
        for j in (0..n).rev() {
            let bit = 1u64 << j;
            let var = BddVariable::from_index(j as usize);
            let node = if c.pos & bit != 0 {
                BddNode::mk_node(var, BddPointer::zero(), below)
            } else if c.neg & bit != 0 {
                BddNode::mk_node(var, below, BddPointer::zero())
            } else {
                continue;
            };
            nodes.push(node);
            below = BddPointer::from_index(nodes.len() - 1);
        }
        let bdd =
            BBdd::from_nodes(&nodes).expect("a chain of literals in variable order is a valid BDD");
        Guard { bdd, num_atoms: n }
    }

    /// The disjunction of `cubes` over `num_atoms` atoms (at most 64).
    pub fn from_cubes(num_atoms: usize, cubes: &[Cube]) -> Guard {
        match cubes {
            [] => return Guard::constant(num_atoms, false),
            [c] => return Guard::from_cube(num_atoms, *c),
            _ if cubes.len() <= 8 => {
                let mut g = Guard::from_cube(num_atoms, cubes[0]);
                for c in &cubes[1..] {
                    g = g.or(&Guard::from_cube(num_atoms, *c));
                }
                return g;
            }
            _ => {}
        }
        let n = num_atoms.min(64) as u16;
        let vs = vars(n);
        let clauses: Vec<BddPartialValuation> = cubes
            .iter()
            .map(|c| {
                let mut pv = BddPartialValuation::empty();
                for j in 0..n {
                    let bit = 1u64 << j;
                    if c.pos & bit != 0 {
                        pv.set_value(BddVariable::from_index(j as usize), true);
                    } else if c.neg & bit != 0 {
                        pv.set_value(BddVariable::from_index(j as usize), false);
                    }
                }
                pv
            })
            .collect();
        Guard {
            bdd: vs.mk_dnf(&clauses),
            num_atoms: n,
        }
    }

    /// The constant guard.
    pub fn constant(num_atoms: usize, value: bool) -> Guard {
        let n = num_atoms.min(64) as u16;
        let vs = vars(n);
        Guard {
            bdd: if value { vs.mk_true() } else { vs.mk_false() },
            num_atoms: n,
        }
    }

    /// The guard that is true when atom `j` is.
    pub fn atom(num_atoms: usize, j: usize) -> Guard {
        let n = num_atoms.min(64) as u16;
        Guard {
            bdd: vars(n).mk_var(BddVariable::from_index(j)),
            num_atoms: n,
        }
    }

    /// Number of atoms the guard ranges over.
    pub fn num_atoms(&self) -> usize {
        self.num_atoms as usize
    }

    /// Conjunction.
    pub fn and(&self, o: &Guard) -> Guard {
        Guard {
            bdd: self.bdd.and(&o.bdd),
            num_atoms: self.num_atoms,
        }
    }

    /// Disjunction.
    pub fn or(&self, o: &Guard) -> Guard {
        Guard {
            bdd: self.bdd.or(&o.bdd),
            num_atoms: self.num_atoms,
        }
    }

    /// Negation.
    pub fn not(&self) -> Guard {
        Guard {
            bdd: self.bdd.not(),
            num_atoms: self.num_atoms,
        }
    }

    /// Whether no letter satisfies the guard.
    pub fn is_false(&self) -> bool {
        self.bdd.is_false()
    }

    /// Whether every letter satisfies the guard.
    pub fn is_true(&self) -> bool {
        self.bdd.is_true()
    }

    /// The value on a letter (bit `j` = atom `j`), by one walk down the diagram.
    pub fn eval(&self, letter: u64) -> bool {
        let mut p: BddPointer = self.bdd.root_pointer();
        while !p.is_terminal() {
            let v = self.bdd.var_of(p).to_index();
            p = if letter >> v & 1 == 1 {
                self.bdd.high_link_of(p)
            } else {
                self.bdd.low_link_of(p)
            };
        }
        p.is_one()
    }

    /// Pairwise disjoint cubes whose union is the guard (one per path to true).
    pub fn disjoint_cubes(&self) -> Vec<Cube> {
        self.bdd
            .sat_clauses()
            .map(|pv| to_cube(&pv, self.num_atoms))
            .collect()
    }

    /// A short list of cubes whose union is the guard (they may overlap), for printing.
    pub fn short_cubes(&self) -> Vec<Cube> {
        self.bdd
            .to_optimized_dnf()
            .iter()
            .map(|pv| to_cube(pv, self.num_atoms))
            .collect()
    }

    /// The guard as a formula over `names` with `!`, `&`, `|`, `true` and `false` only
    /// (SPEC 8): a disjunction of conjunctions of literals.
    pub fn to_formula(&self, names: &[String]) -> String {
        if self.bdd.is_false() {
            return "false".into();
        }
        if self.bdd.is_true() {
            return "true".into();
        }
        // Paths are cheap and exact; a minimised DNF reads better but costs far more, so
        // it is used only for small diagrams with several paths.
        let mut cubes = self.disjoint_cubes();
        if cubes.len() > 1 && self.bdd.size() <= 24 {
            cubes = self.short_cubes();
        }
        let terms: Vec<String> = cubes
            .iter()
            .map(|c| {
                let lits: Vec<String> = (0..self.num_atoms as usize)
                    .filter_map(|j| {
                        let bit = 1u64 << j;
                        if c.pos & bit != 0 {
                            Some(names[j].clone())
                        } else if c.neg & bit != 0 {
                            Some(format!("!{}", names[j]))
                        } else {
                            None
                        }
                    })
                    .collect();
                if lits.is_empty() {
                    "true".to_string()
                } else {
                    lits.join(" & ")
                }
            })
            .collect();
        if terms.len() == 1 {
            terms[0].clone()
        } else {
            terms
                .iter()
                .map(|t| {
                    if t.contains('&') {
                        format!("({t})")
                    } else {
                        t.clone()
                    }
                })
                .collect::<Vec<_>>()
                .join(" | ")
        }
    }
}

fn to_cube(pv: &BddPartialValuation, n: u16) -> Cube {
    let mut c = Cube::default();
    for j in 0..n {
        match pv.get_value(BddVariable::from_index(j as usize)) {
            Some(true) => c.pos |= 1 << j,
            Some(false) => c.neg |= 1 << j,
            None => {}
        }
    }
    c
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn single_cubes_are_built_directly() {
        for pos in 0..16u64 {
            for neg in 0..16u64 {
                if pos & neg != 0 {
                    continue;
                }
                let c = Cube { pos, neg };
                let g = Guard::from_cube(4, c);
                for letter in 0..16u64 {
                    assert_eq!(g.eval(letter), c.contains(letter));
                }
                assert!(g == Guard::from_cubes(4, &[c, c, c, c, c, c, c, c, c, c]));
            }
        }
    }

    #[test]
    fn guards_agree_with_truth_tables() {
        let n = 4;
        let cubes = [
            Cube {
                pos: 0b0001,
                neg: 0b0010,
            },
            Cube {
                pos: 0b1000,
                neg: 0,
            },
        ];
        let g = Guard::from_cubes(n, &cubes);
        for letter in 0..16u64 {
            let want = cubes.iter().any(|c| c.contains(letter));
            assert_eq!(g.eval(letter), want, "letter {letter:04b}");
            assert_eq!(g.not().eval(letter), !want);
            let d = g.disjoint_cubes();
            assert_eq!(
                d.iter().filter(|c| c.contains(letter)).count(),
                usize::from(want)
            );
            assert_eq!(g.short_cubes().iter().any(|c| c.contains(letter)), want);
        }
        let names: Vec<String> = ["a", "b", "c", "d"].iter().map(|s| s.to_string()).collect();
        let f = g.to_formula(&names);
        assert!(f.contains("a & !b") && f.contains('d'), "{f}");
        assert_eq!(Guard::constant(n, true).to_formula(&names), "true");
        assert!(g.and(&g.not()).is_false());
        assert!(g.or(&g.not()).is_true());
        assert_eq!(Guard::atom(n, 2).to_formula(&names), "c");
    }
}
