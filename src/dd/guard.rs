//! Guards: Boolean functions over the atoms of a task, as self-contained BDDs
//! (biodivine-lib-bdd). A guard is a plain value: no manager, cheap to clone and to
//! evaluate on a letter (a 64-bit set of true atoms).

use rustc_hash::FxHashMap as HashMap;

use biodivine_lib_bdd::{Bdd as BBdd, BddNode, BddPointer, BddVariable, BddVariableSet};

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

    /// The disjunction of `cubes` over `num_atoms` atoms (at most 64), built directly as
    /// a reduced diagram by splitting the cubes on their first tested atom (a cube that
    /// tests no atom from there on makes the rest true). Written here because a chain of
    /// `or`s cost 40 % of translating the competition's automata.
    pub fn from_cubes(num_atoms: usize, cubes: &[Cube]) -> Guard {
        match cubes {
            [] => return Guard::constant(num_atoms, false),
            [c] => return Guard::from_cube(num_atoms, *c),
            _ => {}
        }
        let n = num_atoms.min(64) as u16;
        let mut b = Builder {
            nodes: vec![BddNode::mk_zero(n), BddNode::mk_one(n)],
            unique: HashMap::default(),
        };
        let root = b.split(cubes.to_vec(), 0);
        if root.is_terminal() {
            return Guard::constant(num_atoms, root.is_one());
        }
        let bdd = BBdd::from_nodes(&b.compact(root))
            .expect("children are built before their parents, in variable order");
        Guard { bdd, num_atoms: n }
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

    /// The atoms the guard depends on, as a letter mask.
    pub fn support(&self) -> u64 {
        self.bdd
            .support_set()
            .iter()
            .fold(0, |m, v| m | 1u64 << v.to_index())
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
        // A walk of the diagram's paths (biodivine's path iterator allocates a valuation
        // per path, a third of printing an automaton of millions of transitions).
        let mut out = Vec::new();
        let mut stack = vec![(self.bdd.root_pointer(), Cube::default())];
        while let Some((p, c)) = stack.pop() {
            if p.is_terminal() {
                if p.is_one() {
                    out.push(c);
                }
                continue;
            }
            let bit = 1u64 << self.bdd.var_of(p).to_index();
            stack.push((
                self.bdd.low_link_of(p),
                Cube {
                    neg: c.neg | bit,
                    ..c
                },
            ));
            stack.push((
                self.bdd.high_link_of(p),
                Cube {
                    pos: c.pos | bit,
                    ..c
                },
            ));
        }
        out
    }

    /// A short list of cubes whose union is the guard (they may overlap), for printing:
    /// each path to true is widened to a prime implicant by dropping every literal whose
    /// removal keeps the cube inside the guard, and cubes inside another are dropped.
    /// (Written here because biodivine's `to_optimized_dnf` took 160 us per guard on the
    /// competition's automata, where this greedy cover takes a few; it reads as well on
    /// the guards of tasks.)
    pub fn short_cubes(&self) -> Vec<Cube> {
        let mut memo = vec![None; self.bdd.size()];
        let mut cubes: Vec<Cube> = Vec::new();
        for mut c in self.disjoint_cubes() {
            for j in 0..self.num_atoms {
                let bit = 1u64 << j;
                if (c.pos | c.neg) & bit == 0 {
                    continue;
                }
                let wider = Cube {
                    pos: c.pos & !bit,
                    neg: c.neg & !bit,
                };
                memo.iter_mut().for_each(|m| *m = None);
                if self.covers(self.bdd.root_pointer(), wider, &mut memo) {
                    c = wider;
                }
            }
            cubes.push(c);
        }
        cubes.sort();
        cubes.dedup();
        let inside = |a: &Cube, b: &Cube| a != b && b.pos & !a.pos == 0 && b.neg & !a.neg == 0;
        let keep: Vec<bool> = cubes
            .iter()
            .map(|a| !cubes.iter().any(|b| inside(a, b)))
            .collect();
        cubes
            .into_iter()
            .zip(keep)
            .filter_map(|(c, k)| k.then_some(c))
            .collect()
    }

    /// Whether every letter of `c` reaches true from `p` (memo per node, for this `c`).
    fn covers(&self, p: BddPointer, c: Cube, memo: &mut [Option<bool>]) -> bool {
        if p.is_terminal() {
            return p.is_one();
        }
        if let Some(r) = memo[p.to_index()] {
            return r;
        }
        let bit = 1u64 << self.bdd.var_of(p).to_index();
        let (hi, lo) = (self.bdd.high_link_of(p), self.bdd.low_link_of(p));
        let r = if c.pos & bit != 0 {
            self.covers(hi, c, memo)
        } else if c.neg & bit != 0 {
            self.covers(lo, c, memo)
        } else {
            self.covers(hi, c, memo) && self.covers(lo, c, memo)
        };
        memo[p.to_index()] = Some(r);
        r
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
        // Paths are cheap and exact; widened to prime implicants they read better, which
        // costs a walk per literal of each path, so only for diagrams of up to 24 nodes.
        let mut cubes = self.disjoint_cubes();
        if cubes.len() > 1 && self.bdd.size() <= 24 {
            cubes = self.short_cubes();
        }
        let mut out = String::new();
        for (i, c) in cubes.iter().enumerate() {
            if i > 0 {
                out.push_str(" | ");
            }
            let lits = (c.pos | c.neg).count_ones();
            let wrap = cubes.len() > 1 && lits > 1;
            if wrap {
                out.push('(');
            }
            if lits == 0 {
                out.push_str("true");
            }
            let mut first = true;
            for (j, name) in names.iter().enumerate().take(self.num_atoms as usize) {
                let bit = 1u64 << j;
                if (c.pos | c.neg) & bit == 0 {
                    continue;
                }
                if !first {
                    out.push_str(" & ");
                }
                first = false;
                if c.neg & bit != 0 {
                    out.push('!');
                }
                out.push_str(name);
            }
            if wrap {
                out.push(')');
            }
        }
        out
    }
}

/// The nodes of a guard under construction, children before parents, the root last.
struct Builder {
    nodes: Vec<BddNode>,
    unique: HashMap<(u16, BddPointer, BddPointer), BddPointer>,
}

impl Builder {
    /// The union of `cubes`, from atom `from` on (every atom below is already decided).
    fn split(&mut self, cubes: Vec<Cube>, from: u32) -> BddPointer {
        let above = if from >= 64 { 0 } else { u64::MAX << from };
        let mut tested = 0u64;
        for c in &cubes {
            let t = (c.pos | c.neg) & above;
            if t == 0 {
                return BddPointer::one();
            }
            tested |= t;
        }
        if cubes.is_empty() {
            return BddPointer::zero();
        }
        let v = tested.trailing_zeros();
        let bit = 1u64 << v;
        let (hi, lo): (Vec<Cube>, Vec<Cube>) = (
            cubes.iter().copied().filter(|c| c.neg & bit == 0).collect(),
            cubes.into_iter().filter(|c| c.pos & bit == 0).collect(),
        );
        let h = self.split(hi, v + 1);
        let l = self.split(lo, v + 1);
        if h == l {
            return h;
        }
        let key = (v as u16, h, l);
        if let Some(&p) = self.unique.get(&key) {
            return p;
        }
        self.nodes
            .push(BddNode::mk_node(BddVariable::from_index(v as usize), l, h));
        let p = BddPointer::from_index(self.nodes.len() - 1);
        self.unique.insert(key, p);
        p
    }
}

impl Builder {
    /// The nodes reachable from `root`, children before parents and `root` last (the
    /// layout biodivine reads: its root is the last node, its size the node count).
    fn compact(&self, root: BddPointer) -> Vec<BddNode> {
        let mut out = vec![self.nodes[0], self.nodes[1]];
        let mut new_index = vec![usize::MAX; self.nodes.len()];
        new_index[0] = 0;
        new_index[1] = 1;
        // Post-order without recursion: (node, children pushed).
        let mut stack = vec![(root.to_index(), false)];
        while let Some((k, expanded)) = stack.pop() {
            if new_index[k] != usize::MAX {
                continue;
            }
            let node = self.nodes[k];
            if expanded {
                let mut copy = node;
                copy.low_link = BddPointer::from_index(new_index[node.low_link.to_index()]);
                copy.high_link = BddPointer::from_index(new_index[node.high_link.to_index()]);
                new_index[k] = out.len();
                out.push(copy);
            } else {
                stack.push((k, true));
                stack.push((node.high_link.to_index(), false));
                stack.push((node.low_link.to_index(), false));
            }
        }
        out
    }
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

    /// Unions of pseudo-random cube lists over 5 atoms: the directly built diagram has the
    /// truth table of the union and the node count of the canonical diagram (built by
    /// `or`), so `is_true`, `is_false` and `size` read it right.
    #[test]
    fn unions_of_cubes_are_reduced_diagrams() {
        let mut x = 0x9e37_79b9_7f4a_7c15u64;
        let mut next = || {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            x
        };
        for _ in 0..3000 {
            let k = (next() % 7) as usize;
            let cubes: Vec<Cube> = (0..k)
                .map(|_| {
                    let (a, b) = (next() & 0x1f, next() & 0x1f);
                    Cube {
                        pos: a & !b,
                        neg: b & !a & next(),
                    }
                })
                .collect();
            let g = Guard::from_cubes(5, &cubes);
            let by_or = cubes.iter().fold(Guard::constant(5, false), |g, c| {
                g.or(&Guard::from_cube(5, *c))
            });
            for l in 0..32u64 {
                assert_eq!(g.eval(l), cubes.iter().any(|c| c.contains(l)), "{cubes:?}");
            }
            assert_eq!(g.bdd.size(), by_or.bdd.size(), "{cubes:?}");
            assert_eq!(g.is_true(), by_or.is_true());
            assert_eq!(g.is_false(), cubes.is_empty());
        }
    }

    /// On every function of 4 atoms: the short cubes cover the function exactly, each is a
    /// prime implicant (no literal can go), and none lies inside another.
    #[test]
    fn short_cubes_are_an_irredundant_prime_cover() {
        let n = 4;
        for table in 0..(1u32 << 16) {
            if table % 7 != 0 && table.count_ones() > 3 && table.count_ones() < 13 {
                continue; // every sparse and dense function, a seventh of the rest
            }
            let minterms: Vec<Cube> = (0..16u64)
                .filter(|l| table >> l & 1 == 1)
                .map(|l| Cube {
                    pos: l,
                    neg: !l & 0xf,
                })
                .collect();
            let g = Guard::from_cubes(n, &minterms);
            let f = |l: u64| table >> l & 1 == 1;
            let cubes = g.short_cubes();
            for l in 0..16u64 {
                assert_eq!(cubes.iter().any(|c| c.contains(l)), f(l), "{table:016b}");
            }
            for c in &cubes {
                assert!((0..16u64).all(|l| !c.contains(l) || f(l)));
                for j in 0..4 {
                    let bit = 1u64 << j;
                    if (c.pos | c.neg) & bit != 0 {
                        let w = Cube {
                            pos: c.pos & !bit,
                            neg: c.neg & !bit,
                        };
                        assert!((0..16u64).any(|l| w.contains(l) && !f(l)), "{table:016b}");
                    }
                }
                assert_eq!(cubes.iter().filter(|d| *d == c).count(), 1);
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
