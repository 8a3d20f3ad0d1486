//! The DFA of a formula against the finite-trace semantics (SPEC 4, issue: LTLf).
//!
//! The oracle here is Definition 3 of the paper evaluated literally (quantifiers over
//! positions), bit-parallel over *all* traces of one length at once: bit `t` of a vector
//! is the truth value on trace `t`. It shares no code with the DFA translation (which uses
//! progression) and is itself checked against `ltlf::satisfies` on samples.

use std::collections::HashMap;

use probsynth::dfa::{Dfa, DfaLimits, Translated, Translation};
use probsynth::ltlf::{parse_formula, satisfies, Atom, Formula};
use proptest::prelude::*;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// Truth values over all `L^n` traces of length `n`.
#[derive(Clone, PartialEq, Eq)]
struct Bits(Vec<u64>);

struct Space {
    k: usize, // atoms
    n: usize, // trace length
    traces: usize,
}

impl Space {
    fn words(&self) -> usize {
        self.traces.div_ceil(64)
    }
    fn mask_last(&self, mut v: Vec<u64>) -> Bits {
        let r = self.traces % 64;
        if r != 0 {
            let l = v.len() - 1;
            v[l] &= (1u64 << r) - 1;
        }
        Bits(v)
    }
    fn constant(&self, b: bool) -> Bits {
        self.mask_last(vec![if b { !0 } else { 0 }; self.words()])
    }
    /// Atom `j` at position `i`: bit number `k*(n-1-i)+j` of the trace index.
    fn atom(&self, i: usize, j: usize) -> Bits {
        let b = self.k * (self.n - 1 - i) + j;
        let v: Vec<u64> = (0..self.words())
            .map(|w| {
                if b < 6 {
                    let mut pat = 0u64;
                    for t in 0..64 {
                        if (t >> b) & 1 == 1 {
                            pat |= 1 << t;
                        }
                    }
                    pat
                } else if (w >> (b - 6)) & 1 == 1 {
                    !0
                } else {
                    0
                }
            })
            .collect();
        self.mask_last(v)
    }
}

fn and(a: &Bits, b: &Bits) -> Bits {
    Bits(a.0.iter().zip(&b.0).map(|(x, y)| x & y).collect())
}
fn or(a: &Bits, b: &Bits) -> Bits {
    Bits(a.0.iter().zip(&b.0).map(|(x, y)| x | y).collect())
}
fn not(sp: &Space, a: &Bits) -> Bits {
    sp.mask_last(a.0.iter().map(|x| !x).collect())
}

/// Definition 3, literally: `f` at position `i` over all traces.
fn eval(
    sp: &Space,
    f: &Formula,
    atoms: &[Atom],
    i: usize,
    memo: &mut HashMap<(*const Formula, usize), Bits>,
) -> Bits {
    let key = (f as *const Formula, i);
    if let Some(v) = memo.get(&key) {
        return v.clone();
    }
    let n = sp.n;
    let ev = |g: &Formula, j: usize, memo: &mut HashMap<(*const Formula, usize), Bits>| {
        eval(sp, g, atoms, j, memo)
    };
    let v = match f {
        Formula::True => sp.constant(true),
        Formula::False => sp.constant(false),
        Formula::Last => sp.constant(i == n - 1),
        Formula::Atom(a) => sp.atom(i, atoms.iter().position(|b| b == a).unwrap()),
        Formula::Not(g) => not(sp, &ev(g, i, memo)),
        Formula::And(a, b) => and(&ev(a, i, memo), &ev(b, i, memo)),
        Formula::Or(a, b) => or(&ev(a, i, memo), &ev(b, i, memo)),
        Formula::Implies(a, b) => or(&not(sp, &ev(a, i, memo)), &ev(b, i, memo)),
        Formula::Iff(a, b) => {
            let (x, y) = (ev(a, i, memo), ev(b, i, memo));
            or(&and(&x, &y), &and(&not(sp, &x), &not(sp, &y)))
        }
        Formula::Next(g) => {
            if i + 1 < n {
                ev(g, i + 1, memo)
            } else {
                sp.constant(false)
            }
        }
        Formula::WeakNext(g) => {
            if i + 1 < n {
                ev(g, i + 1, memo)
            } else {
                sp.constant(true)
            }
        }
        Formula::Eventually(g) => {
            (i..n).fold(sp.constant(false), |acc, j| or(&acc, &ev(g, j, memo)))
        }
        Formula::Always(g) => (i..n).fold(sp.constant(true), |acc, j| and(&acc, &ev(g, j, memo))),
        // exists j >= i: b at j and a at every k in [i, j)
        Formula::Until(a, b) => until(
            sp,
            i,
            &mut |j, m| ev(a, j, m),
            &mut |j, m| ev(b, j, m),
            memo,
        ),
        // !(!a U !b)
        Formula::Release(a, b) => {
            let u = until(
                sp,
                i,
                &mut |j, m| {
                    let x = ev(a, j, m);
                    not(sp, &x)
                },
                &mut |j, m| {
                    let x = ev(b, j, m);
                    not(sp, &x)
                },
                memo,
            );
            not(sp, &u)
        }
        // (a U b) | G a
        Formula::WeakUntil(a, b) => {
            let u = until(
                sp,
                i,
                &mut |j, m| ev(a, j, m),
                &mut |j, m| ev(b, j, m),
                memo,
            );
            let g = (i..n).fold(sp.constant(true), |acc, j| and(&acc, &ev(a, j, memo)));
            or(&u, &g)
        }
    };
    memo.insert(key, v.clone());
    v
}

type Ev<'a> = dyn FnMut(usize, &mut HashMap<(*const Formula, usize), Bits>) -> Bits + 'a;

fn until(
    sp: &Space,
    i: usize,
    a: &mut Ev,
    b: &mut Ev,
    memo: &mut HashMap<(*const Formula, usize), Bits>,
) -> Bits {
    let mut acc = sp.constant(false);
    for j in i..sp.n {
        let mut term = b(j, memo);
        for k in i..j {
            term = and(&term, &a(k, memo));
        }
        acc = or(&acc, &term);
    }
    acc
}

/// Acceptance of the DFA over all traces of length n, by depth-first search over prefixes.
fn dfa_bits(sp: &Space, dfa: &Dfa) -> Bits {
    let letters = 1usize << sp.k;
    let table: Vec<Vec<usize>> = (0..dfa.num_states())
        .map(|q| (0..letters).map(|l| dfa.step(q, l as u64)).collect())
        .collect();
    let mut v = vec![0u64; sp.words()];
    /// The fixed parts of the search.
    struct Walk<'a> {
        n: usize,
        letters: usize,
        table: &'a [Vec<usize>],
        acc: &'a [bool],
    }
    fn rec(w: &Walk<'_>, depth: usize, q: usize, t: usize, v: &mut [u64]) {
        if depth == w.n {
            if w.acc[q] {
                v[t / 64] |= 1 << (t % 64);
            }
            return;
        }
        for l in 0..w.letters {
            rec(w, depth + 1, w.table[q][l], t * w.letters + l, v);
        }
    }
    let w = Walk {
        n: sp.n,
        letters,
        table: &table,
        acc: &dfa.accepting,
    };
    rec(&w, 0, dfa.initial, 0, &mut v);
    Bits(v)
}

fn letters_of(t: usize, sp: &Space) -> Vec<u64> {
    (0..sp.n)
        .map(|i| ((t >> (sp.k * (sp.n - 1 - i))) & ((1 << sp.k) - 1)) as u64)
        .collect()
}

/// Checks the DFA of `f` against the oracle on every trace of length 1..=max_len.
/// Asserts that two complete DFAs over the same atoms are isomorphic (the same states up
/// to renumbering, with equal guards and acceptance): for minimal DFAs, that they accept
/// the same language.
fn assert_isomorphic(a: &Dfa, b: &Dfa, what: &str) {
    assert_eq!(a.num_states(), b.num_states(), "{what}: state counts");
    let mut map = vec![usize::MAX; a.num_states()];
    map[a.initial] = b.initial;
    let mut stack = vec![a.initial];
    while let Some(q) = stack.pop() {
        let p = map[q];
        assert_eq!(a.accepting[q], b.accepting[p], "{what}: acceptance of {q}");
        assert_eq!(a.edges[q].len(), b.edges[p].len(), "{what}: edges of {q}");
        for e in &a.edges[q] {
            let f = b.edges[p]
                .iter()
                .find(|f| f.guard == e.guard)
                .unwrap_or_else(|| panic!("{what}: no edge of {p} with the guard of {q}'s"));
            if map[e.target] == usize::MAX {
                map[e.target] = f.target;
                stack.push(e.target);
            }
            assert_eq!(map[e.target], f.target, "{what}: successor of {q}");
        }
    }
}

/// The DFA of `f` by the given translation.
fn translate(f: &Formula, method: Translation) -> Dfa {
    let limits = DfaLimits {
        method,
        ..DfaLimits::default()
    };
    Dfa::from_formula(f, &limits).unwrap_or_else(|e| panic!("{f} ({method:?}): {e}"))
}

fn check(f: &Formula, max_len: usize) {
    let atoms = f.atoms();
    let dfa = translate(f, Translation::Compositional);
    // Progression of the whole formula gives the same minimal DFA.
    assert_isomorphic(
        &dfa,
        &translate(f, Translation::Progression),
        &f.to_string(),
    );
    assert_eq!(dfa.atoms, atoms);
    assert!(
        !dfa.accepting[dfa.initial],
        "{f}: the empty trace must be rejected"
    );
    let k = atoms.len();
    for n in 1..=max_len {
        let sp = Space {
            k,
            n,
            traces: 1usize << (k * n),
        };
        let mut memo = HashMap::new();
        let want = eval(&sp, f, &atoms, 0, &mut memo);
        let got = dfa_bits(&sp, &dfa);
        if want != got {
            let t = (0..sp.traces)
                .find(|&t| (want.0[t / 64] ^ got.0[t / 64]) >> (t % 64) & 1 == 1)
                .unwrap();
            let w = letters_of(t, &sp);
            panic!(
                "{f}: trace {w:?} (atoms {atoms:?}): semantics {}, DFA {}",
                satisfies(f, &w, &atoms),
                dfa.accepts(&w)
            );
        }
    }
}

/// Hand-written formulas: every operator, their nestings, the derived forms, and the
/// shapes used in manipulation tasks.
const HAND: &[&str] = &[
    "true",
    "false",
    "last",
    "!last",
    "a",
    "!a",
    "a & b",
    "a | b",
    "a -> b",
    "a <-> b",
    "!(a <-> b)",
    "X a",
    "WX a",
    "N a",
    "X X a",
    "WX WX a",
    "X WX a",
    "WX X a",
    "X true",
    "WX false",
    "X !a",
    "!X a",
    "!WX a",
    "F a",
    "G a",
    "F G a",
    "G F a",
    "F F a",
    "G G a",
    "F !a",
    "G !a",
    "!F a",
    "!G a",
    "F last",
    "G last",
    "F (a & last)",
    "a U b",
    "a R b",
    "a W b",
    "!(a U b)",
    "!(a R b)",
    "!(a W b)",
    "a U b U c",
    "(a U b) U c",
    "a R b R c",
    "(a R b) R c",
    "a W b W c",
    "(a W b) W c",
    "a U (b R c)",
    "a R (b U c)",
    "a W (b U c)",
    "(a U b) W c",
    "a U X b",
    "X (a U b)",
    "a U WX b",
    "WX (a R b)",
    "true U a",
    "false R a",
    "a U false",
    "a R true",
    "false U a",
    "true R a",
    "a W false",
    "false W a",
    "a U a",
    "a R a",
    "a W a",
    "a U !a",
    "a R !a",
    "G (a -> X b)",
    "G (a -> N b)",
    "G (a -> WX b)",
    "G (a -> X (b U c))",
    "G (a -> F b)",
    "G (a -> (b U c))",
    "G (a -> X F b)",
    "F (a & X b)",
    "F (a & N b)",
    "F (a & F (b & F c))",
    "F (a & X (b U c))",
    "G (a | b) & F c",
    "F a & F b & F c",
    "F a & G !b",
    "G a | G b",
    "F a | F b",
    "(F a) U b",
    "G (a <-> X b)",
    "G (a -> !X a)",
    "X (a & X (b & X c))",
    "WX (a | WX (b | WX c))",
    "G (a -> X X b)",
    "F (a & WX false)",
    "F (a & last)",
    "a & X (b & last)",
    "G (X true -> a)",
    "G (last -> a)",
    "F (last & a) & G b",
    "!(F a & G b)",
    "(a -> b) U (c & d)",
    "G (a -> (b W c))",
    "F G (a | b)",
    "G F a & G F b",
    "(a U b) & (c R d)",
    "(a <-> b) U (c <-> d)",
    "X a <-> WX a",
    "F (a & b & c & d)",
    "G (a & b -> X (c | d))",
    "F a & F b & F c & F d",
    "G (a -> F (b & F (c & F d)))",
    "(a | X b) U (c & WX d)",
    "F (a & X (b & X (c & X d)))",
    "G (a -> X (b U (c & X d)))",
    "F occupied(top) & G (occupied(top) -> occupied(left) & occupied(right))",
    "F (at(red, top) & holding(blue))",
    "G (holding(x) -> F at(x, top))",
    // Temporal operators over temporal operands, translated from the operand's minimal DFA
    // (dfa::operators): nested untils and releases, next and weak next of temporal
    // formulas, `G`/`F` of junctions with one temporal part.
    "a U (b U (c U d))",
    "a R (b R (c R d))",
    "a U (b R (c U d))",
    "!a R (b U X c)",
    "X X F a",
    "WX (a U X b)",
    "WX WX G a",
    "X (a R WX b)",
    "F (a & X (b U c))",
    "G (a | X (b R c))",
    "(a & b) U G (c | F d)",
    "last U X (a U b)",
];

#[test]
fn hand_written_formulas_agree_with_the_semantics() {
    for s in HAND {
        let f = parse_formula(s).unwrap_or_else(|e| panic!("{s}: {e}"));
        let k = f.atoms().len();
        // 4 atoms: 16^6 traces of length 6; all lengths up to 6 for every formula.
        check(&f, if k <= 4 { 6 } else { 4 });
    }
    assert!(HAND.len() >= 100);
}

/// A random formula over the first `k` of a, b, c, d with at most `depth` operator levels.
fn random_formula(rng: &mut ChaCha8Rng, k: usize, depth: u32) -> Formula {
    let names = ["a", "b", "c", "d"];
    let leaf = |rng: &mut ChaCha8Rng| match rng.gen_range(0..10) {
        0 => Formula::True,
        1 => Formula::False,
        2 => Formula::Last,
        _ => Formula::Atom(Atom::prop(names[rng.gen_range(0..k)])),
    };
    if depth == 0 || rng.gen_range(0..5) == 0 {
        return leaf(rng);
    }
    let sub = |rng: &mut ChaCha8Rng| Box::new(random_formula(rng, k, depth - 1));
    match rng.gen_range(0..15) {
        0 => Formula::Not(sub(rng)),
        1 => Formula::Next(sub(rng)),
        2 => Formula::WeakNext(sub(rng)),
        3 => Formula::Eventually(sub(rng)),
        4 => Formula::Always(sub(rng)),
        5 => Formula::Until(sub(rng), sub(rng)),
        6 => Formula::Release(sub(rng), sub(rng)),
        7 => Formula::WeakUntil(sub(rng), sub(rng)),
        8 | 9 => Formula::And(sub(rng), sub(rng)),
        10 | 11 => Formula::Or(sub(rng), sub(rng)),
        12 => Formula::Implies(sub(rng), sub(rng)),
        13 => Formula::Iff(sub(rng), sub(rng)),
        _ => leaf(rng),
    }
}

#[test]
fn seeded_random_formulas_agree_with_the_semantics() {
    let mut rng = ChaCha8Rng::seed_from_u64(20261213);
    let mut checked = 0;
    let mut sizes = 0;
    while checked < 220 {
        // Mostly 2 or 3 atoms; one in six formulas uses all 4.
        let k = if checked % 6 == 5 { 4 } else { 2 + checked % 2 };
        let f = random_formula(&mut rng, k, 4);
        if f.atoms().is_empty() && checked % 10 != 0 {
            continue;
        }
        sizes += f.size();
        check(&f, 6);
        checked += 1;
    }
    assert!(
        sizes > 220 * 4,
        "random formulas too small to mean anything"
    );
}

#[test]
fn the_oracle_agrees_with_the_library_evaluator() {
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    for _ in 0..200 {
        let f = random_formula(&mut rng, 3, 4);
        let atoms = f.atoms();
        let k = atoms.len();
        let n = rng.gen_range(1..=5);
        let sp = Space {
            k,
            n,
            traces: 1usize << (k * n),
        };
        let mut memo = HashMap::new();
        let bits = eval(&sp, &f, &atoms, 0, &mut memo);
        for _ in 0..20 {
            let t = rng.gen_range(0..sp.traces);
            let w = letters_of(t, &sp);
            assert_eq!(
                bits.0[t / 64] >> (t % 64) & 1 == 1,
                satisfies(&f, &w, &atoms),
                "{f} on {w:?}"
            );
        }
    }
}

/// States reachable, guards a partition of the alphabet, no two states equivalent (checked
/// by the classic table-filling algorithm over the explicit alphabet).
fn assert_complete_and_minimal(dfa: &Dfa, what: &str) {
    let n = dfa.num_states();
    let letters = 1u64 << dfa.atoms.len();
    for q in 0..n {
        for l in 0..letters {
            let hits = dfa.edges[q].iter().filter(|e| e.guard.eval(l)).count();
            assert_eq!(
                hits, 1,
                "{what}: state {q}, letter {l:b}: {hits} transitions"
            );
        }
        let mut ts: Vec<usize> = dfa.edges[q].iter().map(|e| e.target).collect();
        ts.dedup();
        assert_eq!(
            ts.len(),
            dfa.edges[q].len(),
            "{what}: two edges of {q} share a target"
        );
    }
    let mut seen = vec![false; n];
    let mut stack = vec![dfa.initial];
    seen[dfa.initial] = true;
    while let Some(q) = stack.pop() {
        for e in &dfa.edges[q] {
            if !seen[e.target] {
                seen[e.target] = true;
                stack.push(e.target);
            }
        }
    }
    assert!(seen.iter().all(|&s| s), "{what}: unreachable state");
    let acc = &dfa.accepting;
    let mut dist: Vec<Vec<bool>> = (0..n)
        .map(|p| (0..n).map(|q| acc[p] != acc[q]).collect())
        .collect();
    let mut changed = true;
    while changed {
        changed = false;
        for p in 0..n {
            for q in 0..n {
                if !dist[p][q] && (0..letters).any(|l| dist[dfa.step(p, l)][dfa.step(q, l)]) {
                    dist[p][q] = true;
                    changed = true;
                }
            }
        }
    }
    for (p, row) in dist.iter().enumerate() {
        for (q, &d) in row.iter().enumerate().skip(p + 1) {
            assert!(d, "{what}: states {p} and {q} accept the same language");
        }
    }
}

#[test]
fn hand_written_dfas_are_complete_and_minimal() {
    for s in HAND {
        let f = parse_formula(s).unwrap();
        if f.atoms().len() <= 4 {
            assert_complete_and_minimal(&Dfa::from_formula(&f, &DfaLimits::default()).unwrap(), s);
        }
    }
}

fn arb_formula() -> impl Strategy<Value = Formula> {
    arb_formula_over(vec!["a", "b", "c"])
}

/// Random formulas over the atoms `names`.
fn arb_formula_over(names: Vec<&'static str>) -> impl Strategy<Value = Formula> {
    let leaf = prop_oneof![
        Just(Formula::True),
        Just(Formula::False),
        Just(Formula::Last),
        prop::sample::select(names).prop_map(|n| Formula::Atom(Atom::prop(n))),
    ];
    leaf.prop_recursive(5, 40, 2, |inner| {
        let b = |x: Formula| Box::new(x);
        prop_oneof![
            inner.clone().prop_map(move |f| Formula::Not(b(f))),
            inner.clone().prop_map(move |f| Formula::Next(b(f))),
            inner.clone().prop_map(move |f| Formula::WeakNext(b(f))),
            inner.clone().prop_map(move |f| Formula::Eventually(b(f))),
            inner.clone().prop_map(move |f| Formula::Always(b(f))),
            (inner.clone(), inner.clone()).prop_map(move |(f, g)| Formula::Until(b(f), b(g))),
            (inner.clone(), inner.clone()).prop_map(move |(f, g)| Formula::Release(b(f), b(g))),
            (inner.clone(), inner.clone()).prop_map(move |(f, g)| Formula::WeakUntil(b(f), b(g))),
            (inner.clone(), inner.clone()).prop_map(move |(f, g)| Formula::And(b(f), b(g))),
            (inner.clone(), inner.clone()).prop_map(move |(f, g)| Formula::Or(b(f), b(g))),
            (inner.clone(), inner.clone()).prop_map(move |(f, g)| Formula::Implies(b(f), b(g))),
            (inner.clone(), inner).prop_map(move |(f, g)| Formula::Iff(b(f), b(g))),
        ]
    })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    #[test]
    fn random_dfas_are_complete_minimal_and_correct(f in arb_formula()) {
        let dfa = Dfa::from_formula(&f, &DfaLimits::default()).unwrap();
        assert_complete_and_minimal(&dfa, &f.to_string());
        check(&f, 4);
    }

    /// Junctions of several temporal parts, where the compositional translation takes
    /// products: against progression, the semantics, and minimality.
    #[test]
    fn products_with_minimisation_agree(
        fs in prop::collection::vec(arb_formula(), 2..5),
        ors in prop::collection::vec(any::<bool>(), 4),
    ) {
        let mut f = fs[0].clone();
        for (k, g) in fs[1..].iter().enumerate() {
            f = if ors[k] {
                Formula::or(f, Formula::Eventually(Box::new(g.clone())))
            } else {
                Formula::and(f, Formula::Always(Box::new(g.clone())))
            };
        }
        let dfa = translate(&f, Translation::Compositional);
        assert_complete_and_minimal(&dfa, &f.to_string());
        check(&f, 4);
    }

    /// Conjunctions of parts over disjoint atoms, which the translation may hold as the
    /// product of their minimal DFAs (`dfa::disjoint`, where its claim's conditions hold):
    /// the written-out DFA is complete, minimal, progression's and the semantics', and the
    /// sizes reported before writing it out are its sizes.
    #[test]
    fn conjunctions_over_disjoint_atoms_agree(
        f in arb_formula_over(vec!["a", "b"]),
        g in arb_formula_over(vec!["c"]),
        h in arb_formula_over(vec!["d"]),
        eventually in any::<bool>(),
    ) {
        let e = |x: Formula| if eventually { Formula::Eventually(Box::new(x)) } else { x };
        let conj = Formula::and(Formula::and(e(f), e(g)), e(h));
        let t = Translated::new(&conj, &DfaLimits::default()).unwrap();
        let (states, accepting, edges) = (t.num_states(), t.num_accepting(), t.num_edges());
        let dfa = t.into_dfa(&DfaLimits::default()).unwrap();
        prop_assert_eq!(states, dfa.num_states() as u128);
        prop_assert_eq!(accepting, dfa.accepting.iter().filter(|&&a| a).count() as u128);
        prop_assert_eq!(edges, dfa.num_edges() as u128);
        assert_complete_and_minimal(&dfa, &conj.to_string());
        check(&conj, 3);
    }

    #[test]
    fn printing_then_parsing_gives_the_same_formula(f in arb_formula()) {
        let printed = f.to_string();
        let back = parse_formula(&printed).unwrap();
        prop_assert_eq!(back, f);
    }
}

#[test]
fn twelve_eventualities_give_4096_states() {
    let s: Vec<String> = (1..=12).map(|i| format!("F a{i}")).collect();
    let dfa = Dfa::from_formula(
        &parse_formula(&s.join(" & ")).unwrap(),
        &DfaLimits::default(),
    )
    .unwrap();
    assert_eq!(dfa.num_states(), 4096);
    // Each state with k pending eventualities has 2^k successors: sum C(12,k) 2^k = 3^12.
    assert_eq!(dfa.num_edges(), 531_441);
    assert_complete_and_minimal_sampled(&dfa);
}

#[test]
fn sixteen_eventualities_are_held_as_their_parts() {
    let s: Vec<String> = (1..=16).map(|i| format!("F a{i}")).collect();
    let t = Translated::new(
        &parse_formula(&s.join(" & ")).unwrap(),
        &DfaLimits::default(),
    )
    .unwrap();
    assert!(t.is_product());
    // 2^16 states (every set of pending eventualities), one accepting (none pending), and
    // 3^16 transitions.
    assert_eq!(
        (t.num_states(), t.num_accepting(), t.num_edges()),
        (65_536, 1, 43_046_721)
    );
    // Shared atoms or a part without every length: not held as a product.
    for f in ["F a & F (a & b)", "F a & X b", "F a & G b"] {
        let t = Translated::new(&parse_formula(f).unwrap(), &DfaLimits::default()).unwrap();
        assert!(!t.is_product(), "{f}");
    }
}

/// The 4096-state DFA of twelve eventualities: each state's edges partition the alphabet
/// (on a sample of letters), and states differ (two states with distinct pending sets
/// reach acceptance on different letters).
fn assert_complete_and_minimal_sampled(dfa: &Dfa) {
    let mut rng = ChaCha8Rng::seed_from_u64(29);
    for q in (0..dfa.num_states()).step_by(97) {
        for _ in 0..16 {
            let l: u64 = rng.gen::<u64>() & 0xfff;
            let hits = dfa.edges[q].iter().filter(|e| e.guard.eval(l)).count();
            assert_eq!(hits, 1, "state {q}, letter {l:b}");
        }
    }
    // The pending set of a state: the atoms whose single letter does not accept from it.
    let mut sets = std::collections::HashSet::new();
    for q in 0..dfa.num_states() {
        let all = dfa.step(q, 0xfff);
        assert!(dfa.accepting[all], "state {q}: all atoms at once finish");
        let pending: Vec<bool> = (0..12)
            .map(|j| !dfa.accepting[dfa.step(q, 0xfff & !(1 << j))])
            .collect();
        assert!(sets.insert(pending), "state {q} repeats a pending set");
    }
}
