//! Every decision-diagram operation against brute force over all assignments of up to 10
//! variables (issue: symbolic engine, `src/dd`).

use probsynth::dd::{Add, AddManager, Bdd, BddManager, DdError};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

const N: u32 = 10;

struct Env {
    bm: BddManager,
    am: AddManager,
}

fn env() -> Env {
    let bm = BddManager::new(1 << 20, 1 << 16, 1);
    let am = AddManager::new(1 << 20, 1 << 16, 1 << 16);
    bm.add_vars(N);
    am.add_vars(N);
    Env { bm, am }
}

fn bit(x: u32, v: u32) -> bool {
    x >> v & 1 == 1
}

/// An ADD from a table over all 2^N assignments (assignment x: variable v = bit v of x).
fn add_of(e: &Env, table: &[f64]) -> Add {
    let vars: Vec<u32> = (0..N).rev().collect(); // key bit i (msb first) is variable N-1-i
    let mut entries: Vec<(u128, f64)> = table
        .iter()
        .enumerate()
        .filter(|(_, &v)| v != 0.0)
        .map(|(x, &v)| (x as u128, v))
        .collect();
    e.am.from_entries(&vars, &mut entries).unwrap()
}

fn bdd_of(e: &Env, table: &[bool]) -> Bdd {
    add_of(
        e,
        &table
            .iter()
            .map(|&b| if b { 1.0 } else { 0.0 })
            .collect::<Vec<_>>(),
    )
    .to_bdd(&e.bm, |v| v != 0.0)
    .unwrap()
}

fn table_add(f: &Add) -> Vec<f64> {
    (0..1u32 << N).map(|x| f.eval(&|v| bit(x, v))).collect()
}

fn table_bdd(f: &Bdd) -> Vec<bool> {
    (0..1u32 << N)
        .map(|x| f.eval(&(0..N).map(|v| (v, bit(x, v))).collect::<Vec<_>>()))
        .collect()
}

fn random_values(rng: &mut ChaCha8Rng, support: &[u32], zeros: f64) -> Vec<f64> {
    let vals = [0.5, 1.0, 2.0, 0.25, 3.0, -1.5];
    // A function of the variables in `support` only.
    let mut by_key = std::collections::HashMap::new();
    (0..1u32 << N)
        .map(|x| {
            let key: u32 = support.iter().fold(0, |k, &v| (k << 1) | (x >> v & 1));
            *by_key.entry(key).or_insert_with(|| {
                if rng.gen_bool(zeros) {
                    0.0
                } else {
                    vals[rng.gen_range(0..vals.len())]
                }
            })
        })
        .collect()
}

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-9 * (1.0 + a.abs().max(b.abs()))
}

fn assert_table(got: &[f64], want: &[f64], what: &str) {
    for x in 0..got.len() {
        assert!(
            close(got[x], want[x]),
            "{what}: assignment {x:010b}: {} vs {}",
            got[x],
            want[x]
        );
    }
}

#[test]
fn add_operations_match_brute_force() {
    let e = env();
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    let all: Vec<u32> = (0..N).collect();
    for round in 0..40 {
        let sf: Vec<u32> = all.iter().copied().filter(|_| rng.gen_bool(0.7)).collect();
        let sg: Vec<u32> = all.iter().copied().filter(|_| rng.gen_bool(0.7)).collect();
        let tf = random_values(&mut rng, &sf, if round % 2 == 0 { 0.6 } else { 0.2 });
        let tg = random_values(&mut rng, &sg, if round % 3 == 0 { 0.7 } else { 0.3 });
        let (f, g) = (add_of(&e, &tf), add_of(&e, &tg));
        assert_table(&table_add(&f), &tf, "from_entries/eval");
        let pw = |op: fn(f64, f64) -> f64| -> Vec<f64> {
            tf.iter().zip(&tg).map(|(a, b)| op(*a, *b)).collect()
        };
        assert_table(&table_add(&f.plus(&g).unwrap()), &pw(|a, b| a + b), "plus");
        assert_table(
            &table_add(&f.times(&g).unwrap()),
            &pw(|a, b| a * b),
            "times",
        );
        assert_table(
            &table_add(&f.minus(&g).unwrap()),
            &pw(|a, b| a - b),
            "minus",
        );
        assert_table(&table_add(&f.max(&g).unwrap()), &pw(f64::max), "max");
        assert_table(&table_add(&f.min(&g).unwrap()), &pw(f64::min), "min");
        let nz = g.plus(&e.am.constant(10.0).unwrap()).unwrap(); // values in [8.5, 13]: no zero
        assert_table(
            &table_add(&f.div(&nz).unwrap()),
            &tf.iter()
                .zip(&tg)
                .map(|(a, b)| a / (b + 10.0))
                .collect::<Vec<_>>(),
            "div",
        );
        assert_table(
            &table_add(&f.scale(-2.5).unwrap()),
            &tf.iter().map(|a| a * -2.5).collect::<Vec<_>>(),
            "scale",
        );
        // Abstractions over a random set of variables (some outside the support).
        let cube: Vec<u32> = all.iter().copied().filter(|_| rng.gen_bool(0.4)).collect();
        let mask: u32 = cube.iter().fold(0, |m, &v| m | 1 << v);
        let (mut sum, mut mx) = (vec![0.0; 1 << N], vec![f64::NEG_INFINITY; 1 << N]);
        let (mut mv, _) = (vec![0.0; 1 << N], ());
        for x in 0..1u32 << N {
            let base = x & !mask;
            sum[base as usize] += tf[x as usize];
            mx[base as usize] = mx[base as usize].max(tf[x as usize]);
            mv[base as usize] += tf[x as usize] * tg[x as usize];
        }
        let spread = |t: &Vec<f64>| -> Vec<f64> {
            (0..1u32 << N).map(|x| t[(x & !mask) as usize]).collect()
        };
        assert_table(
            &table_add(&f.sum_abstract(&cube).unwrap()),
            &spread(&sum),
            "sum_abstract",
        );
        assert_table(
            &table_add(&f.max_abstract(&cube).unwrap()),
            &spread(&mx),
            "max_abstract",
        );
        assert_table(
            &table_add(&f.matvec(&g, &cube).unwrap()),
            &spread(&mv),
            "matvec",
        );
        // Thresholds, the BDD bridge, norms, counts, extremes.
        let b = f.to_bdd(&e.bm, |v| v > 0.6).unwrap();
        assert_eq!(
            table_bdd(&b),
            tf.iter().map(|&v| v > 0.6).collect::<Vec<_>>(),
            "to_bdd"
        );
        let back = e.am.from_bdd(&b).unwrap();
        assert_table(
            &table_add(&back),
            &tf.iter()
                .map(|&v| if v > 0.6 { 1.0 } else { 0.0 })
                .collect::<Vec<_>>(),
            "from_bdd",
        );
        let want_norm = tf
            .iter()
            .zip(&tg)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        assert!(close(f.sup_norm(&g, false), want_norm), "sup_norm");
        let want_rel = tf
            .iter()
            .zip(&tg)
            .map(|(a, b)| {
                if *a != 0.0 {
                    (a - b).abs() / a.abs()
                } else {
                    (a - b).abs()
                }
            })
            .fold(0.0, f64::max);
        assert!(close(f.sup_norm(&g, true), want_rel), "relative sup_norm");
        assert_eq!(
            f.count_nonzero(&all).unwrap(),
            tf.iter().filter(|&&v| v != 0.0).count() as u128,
            "count_nonzero"
        );
        assert_eq!(
            f.count_nonzero_within(&g, &all).unwrap(),
            tf.iter()
                .zip(&tg)
                .filter(|&(&a, &b)| a != 0.0 && b != 0.0)
                .count() as u128,
            "count_nonzero_within"
        );
        // On part of the variables: g's support, every variable below 6 (f restricted
        // to where variable 9 is 0 drops nothing from the count's support).
        let low: Vec<u32> = (0..6).collect();
        if let Ok(c) = g.count_nonzero(&low) {
            assert_eq!(
                g.count_nonzero_within(&g, &low).unwrap(),
                c,
                "within itself"
            );
        }
        assert!(close(
            f.max_value(),
            tf.iter().copied().fold(f64::NEG_INFINITY, f64::max)
        ));
        assert!(close(
            f.min_value(),
            tf.iter().copied().fold(f64::INFINITY, f64::min)
        ));
        assert_eq!(f.is_zero(), tf.iter().all(|&v| v == 0.0));
    }
}

#[test]
fn the_oxidd_sub_defect_is_avoided() {
    // sub(0, g) = g in OxiDD 0.13; `minus` must give -g, also inside the recursion.
    let e = env();
    let zero = e.am.zero().unwrap();
    let g = e.am.var(3).unwrap().scale(2.0).unwrap();
    assert_table(
        &table_add(&zero.minus(&g).unwrap()),
        &table_add(&g).iter().map(|v| -v).collect::<Vec<_>>(),
        "0 - g",
    );
}

#[test]
fn relabelling_is_exact_and_refuses_to_break_the_order() {
    let e = env();
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    // Functions of the odd variables, renamed to the even ones below them (the current /
    // next layout with interleaving) and back.
    for _ in 0..20 {
        let t = random_values(&mut rng, &[1, 3, 5, 7, 9], 0.3);
        let f = add_of(&e, &t);
        let map: Vec<(u32, u32)> = (0..5).map(|i| (2 * i + 1, 2 * i)).collect();
        let g = f.relabel(&map).unwrap();
        for x in 0..1u32 << N {
            // g(x) = f(x with bit 2i+1 := bit 2i)
            let mut y = x;
            for i in 0..5 {
                y = (y & !(1 << (2 * i + 1))) | ((x >> (2 * i) & 1) << (2 * i + 1));
            }
            assert!(close(g.eval(&|v| bit(x, v)), t[y as usize]));
        }
        let back: Vec<(u32, u32)> = map.iter().map(|&(a, b)| (b, a)).collect();
        assert_eq!(g.relabel(&back).unwrap(), f);
        let bf = f.to_bdd(&e.bm, |v| v > 0.0).unwrap();
        let bg = bf.relabel(&map).unwrap();
        assert_eq!(
            e.am.from_bdd(&bg).unwrap(),
            g.to_bdd(&e.bm, |v| v > 0.0)
                .map(|b| e.am.from_bdd(&b).unwrap())
                .unwrap()
        );
    }
    // Swapping two variables of a function depending on both is not monotone.
    let f =
        e.am.var(0)
            .unwrap()
            .plus(&e.am.var(1).unwrap().scale(2.0).unwrap())
            .unwrap();
    assert_eq!(
        f.relabel(&[(0, 1), (1, 0)]).unwrap_err(),
        DdError::NotMonotone
    );
}

#[test]
fn bdd_operations_match_brute_force() {
    let e = env();
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    let all: Vec<u32> = (0..N).collect();
    for _ in 0..40 {
        let ta: Vec<bool> = (0..1 << N).map(|_| rng.gen_bool(0.3)).collect();
        let tb: Vec<bool> = random_values(&mut rng, &[0, 2, 4, 6, 8], 0.5)
            .iter()
            .map(|&v| v != 0.0)
            .collect();
        let (a, b) = (bdd_of(&e, &ta), bdd_of(&e, &tb));
        assert_eq!(table_bdd(&a), ta);
        let pw = |op: fn(bool, bool) -> bool| -> Vec<bool> {
            ta.iter().zip(&tb).map(|(x, y)| op(*x, *y)).collect()
        };
        assert_eq!(table_bdd(&a.and(&b).unwrap()), pw(|x, y| x & y));
        assert_eq!(table_bdd(&a.or(&b).unwrap()), pw(|x, y| x | y));
        assert_eq!(table_bdd(&a.xor(&b).unwrap()), pw(|x, y| x ^ y));
        assert_eq!(table_bdd(&a.iff(&b).unwrap()), pw(|x, y| x == y));
        assert_eq!(table_bdd(&a.imp(&b).unwrap()), pw(|x, y| !x | y));
        assert_eq!(table_bdd(&a.and_not(&b).unwrap()), pw(|x, y| x & !y));
        assert_eq!(
            table_bdd(&a.not().unwrap()),
            ta.iter().map(|x| !x).collect::<Vec<_>>()
        );
        let cube_vars: Vec<u32> = all.iter().copied().filter(|_| rng.gen_bool(0.4)).collect();
        let mask: u32 = cube_vars.iter().fold(0, |m, &v| m | 1 << v);
        let cube = e.bm.cube(&cube_vars).unwrap();
        let (mut ex, mut fa, mut ae) =
            (vec![false; 1 << N], vec![true; 1 << N], vec![false; 1 << N]);
        for x in 0..1u32 << N {
            let base = (x & !mask) as usize;
            ex[base] |= ta[x as usize];
            fa[base] &= ta[x as usize];
            ae[base] |= ta[x as usize] & tb[x as usize];
        }
        let spread = |t: &Vec<bool>| -> Vec<bool> {
            (0..1u32 << N).map(|x| t[(x & !mask) as usize]).collect()
        };
        assert_eq!(table_bdd(&a.exists(&cube).unwrap()), spread(&ex), "exists");
        assert_eq!(table_bdd(&a.forall(&cube).unwrap()), spread(&fa), "forall");
        assert_eq!(
            table_bdd(&a.and_exists(&b, &cube).unwrap()),
            spread(&ae),
            "and_exists"
        );
        assert_eq!(
            a.count(&all).unwrap(),
            ta.iter().filter(|&&x| x).count() as u128,
            "count"
        );
        assert_eq!(
            (a.sat_count(N) as u128),
            ta.iter().filter(|&&x| x).count() as u128,
            "sat_count"
        );
        let mut got: Vec<u32> = a
            .assignments(&all, usize::MAX)
            .iter()
            .map(|bits| {
                bits.iter()
                    .enumerate()
                    .fold(0, |x, (v, &b)| x | (u32::from(b) << v))
            })
            .collect();
        got.sort_unstable();
        let want: Vec<u32> = (0..1u32 << N).filter(|&x| ta[x as usize]).collect();
        assert_eq!(got, want, "assignments");
        if let Some(p) = a.pick_path() {
            assert!(a.eval(&p));
        }
        // Parallel substitution: variable 0 by b, variable 1 by !a.
        let s =
            e.bm.substitution(vec![0, 1], vec![b.clone(), a.not().unwrap()]);
        let sub = a.substitute(&s).unwrap();
        for x in 0..1u32 << N {
            let mut y = x & !3;
            y |= u32::from(tb[x as usize]) | (u32::from(!ta[x as usize]) << 1);
            assert_eq!(table_bdd(&sub)[x as usize], ta[y as usize], "substitute");
        }
    }
}

#[test]
fn running_out_of_nodes_is_an_error_not_an_abort() {
    let bm = BddManager::new(1 << 10, 1 << 10, 1);
    bm.add_vars(40);
    // x0 x1 <-> x20 x21 ... builds more than 1024 nodes.
    let mut f = bm.t();
    let mut failed = false;
    for i in 0..20 {
        match bm
            .var(i)
            .and_then(|a| bm.var(i + 20).and_then(|b| a.xor(&b)))
            .and_then(|x| f.and(&x))
        {
            Ok(g) => f = g,
            Err(e) => {
                assert_eq!(e, DdError::OutOfMemory);
                failed = true;
                break;
            }
        }
    }
    // The interleaving-free order x0..x19, x20..x39 of this function needs 2^20 nodes.
    let mut g = bm.t();
    for i in 0..20 {
        let r = bm
            .var(i)
            .and_then(|a| bm.var(39 - i).and_then(|b| a.iff(&b)))
            .and_then(|x| g.and(&x));
        match r {
            Ok(h) => g = h,
            Err(e) => {
                assert_eq!(e, DdError::OutOfMemory);
                failed = true;
                break;
            }
        }
    }
    assert!(failed, "a 1024-node manager built a 2^20-node function");
}

#[test]
fn hybrid_decision_diagrams_hold_the_numbered_entries() {
    use probsynth::dd::{Dim, Odd, IN_NEITHER, IN_OTHER};
    // Rows on the even variables, columns on the odd ones (interleaved, as current and
    // next copies are), random functions and random numbered sets, some with skipped
    // variables.
    let e = env();
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    let rows: Vec<u32> = (0..N).step_by(2).collect();
    let cols: Vec<u32> = (1..N).step_by(2).collect();
    // The index of an assignment among the members of `set` (over `vars`), smallest first
    // when read with the lowest-numbered (topmost) variable most significant.
    let rank = |set: &[bool], vars: &[u32], x: u32| -> Option<u64> {
        let key = |y: u32| vars.iter().fold(0u32, |k, &v| (k << 1) | (y >> v & 1));
        if !set[x as usize] {
            return None;
        }
        let mine = key(x);
        let mut members: Vec<u32> = (0..1u32 << N)
            .filter(|&y| set[y as usize])
            .map(key)
            .collect();
        members.sort_unstable();
        members.dedup();
        Some(members.binary_search(&mine).unwrap() as u64)
    };
    for round in 0..40 {
        let zeros = [0.2, 0.5, 0.8][round % 3];
        let f = add_of(
            &e,
            &random_values(&mut rng, &(0..N).collect::<Vec<_>>(), zeros),
        );
        // Sets depending on their own variables only (a few skip some).
        let sub = |rng: &mut ChaCha8Rng, vars: &[u32]| -> Vec<bool> {
            let support: Vec<u32> = vars.iter().copied().filter(|_| rng.gen_bool(0.7)).collect();
            random_values(rng, &support, 0.3)
                .iter()
                .map(|&v| v != 0.0)
                .collect()
        };
        let (rs, cs) = (sub(&mut rng, &rows), sub(&mut rng, &cols));
        let (ro, co) = (
            Odd::new(&bdd_of(&e, &rs), &rows).unwrap(),
            Odd::new(&bdd_of(&e, &cs), &cols).unwrap(),
        );
        // Unranking: the assignment of each member's rank is the member's (on the rows).
        for x in 0..1u32 << N {
            if let Some(r) = rank(&rs, &rows, x) {
                let a = ro.assignment(r).expect("a rank in range");
                let want: Vec<(u32, bool)> = rows.iter().map(|&v| (v, bit(x, v))).collect();
                let mut got = a.clone();
                got.sort_unstable();
                let mut want = want;
                want.sort_unstable();
                assert_eq!(got, want, "round {round}: assignment of rank {r}");
            }
        }
        assert_eq!(ro.assignment(ro.len()), None);
        let mut want = Vec::new();
        for x in 0..1u32 << N {
            let v = f.eval(&|var| bit(x, var));
            if let (Some(r), Some(c)) = (rank(&rs, &rows, x), rank(&cs, &cols, x)) {
                if v != 0.0 {
                    want.push((r, c, v.to_bits()));
                }
            }
        }
        want.sort_unstable();
        let mut got = Vec::new();
        let h = f.to_hdd(&ro, &co).unwrap();
        h.for_each(&mut |r, c, v| got.push((u64::from(r), u64::from(c), v.to_bits())));
        assert_eq!(h.num_entries(), want.len() as u64, "round {round}: entries");
        got.sort_unstable();
        assert_eq!(got, want, "round {round}: the HDD's entries");
        let mut walked = Vec::new();
        f.for_each_entry(&[Dim::Numbered(&ro), Dim::Numbered(&co)], &mut |k, v| {
            walked.push((k[0], k[1], v.to_bits()))
        })
        .unwrap();
        walked.sort_unstable();
        assert_eq!(walked, want, "round {round}: the ADD's numbered entries");

        // A split column: numbered in `cs`, else in a disjoint `other` set, else neither;
        // the last two come entry by entry.
        let os: Vec<bool> = sub(&mut rng, &cols)
            .iter()
            .zip(&cs)
            .map(|(&o, &c)| o && !c)
            .collect();
        let oo = Odd::new(&bdd_of(&e, &os), &cols).unwrap();
        let mut want = Vec::new();
        for x in 0..1u32 << N {
            let v = f.eval(&|var| bit(x, var));
            if let (Some(r), true) = (rank(&rs, &rows, x), v != 0.0) {
                let key = match rank(&cs, &cols, x) {
                    Some(c) => c,
                    None if os[x as usize] => IN_OTHER,
                    None => IN_NEITHER,
                };
                want.push((r, key, v.to_bits()));
            }
        }
        want.sort_unstable();
        let mut walked = Vec::new();
        let split = Dim::Split {
            numbered: &co,
            other: &oo,
        };
        f.for_each_entry(&[Dim::Numbered(&ro), split], &mut |k, v| {
            walked.push((k[0], k[1], v.to_bits()))
        })
        .unwrap();
        walked.sort_unstable();
        assert_eq!(walked, want, "round {round}: the split walk's entries");
    }
}

#[test]
fn odd_runs_are_the_numbered_members_of_a_set() {
    use probsynth::dd::Odd;
    // Numbered sets and query sets on the even variables, some skipping variables; the
    // runs must be exactly the ranks of the numbered members the query holds, increasing,
    // with no two runs touching.
    let e = env();
    let mut rng = ChaCha8Rng::seed_from_u64(17);
    let vars: Vec<u32> = (0..N).step_by(2).collect();
    let key = |x: u32| vars.iter().fold(0u32, |k, &v| (k << 1) | (x >> v & 1));
    let sub = |rng: &mut ChaCha8Rng, density: f64| -> Vec<bool> {
        let support: Vec<u32> = vars.iter().copied().filter(|_| rng.gen_bool(0.7)).collect();
        random_values(rng, &support, density)
            .iter()
            .map(|&v| v != 0.0)
            .collect()
    };
    for round in 0..60 {
        let numbered = sub(&mut rng, [0.1, 0.4, 0.7][round % 3]);
        let query = sub(&mut rng, [0.2, 0.5, 0.9][round / 3 % 3]);
        let odd = Odd::new(&bdd_of(&e, &numbered), &vars).unwrap();
        let mut members: Vec<u32> = (0..1u32 << N)
            .filter(|&x| numbered[x as usize])
            .map(key)
            .collect();
        members.sort_unstable();
        members.dedup();
        let mut want: Vec<u64> = (0..1u32 << N)
            .filter(|&x| numbered[x as usize] && query[x as usize])
            .map(|x| members.binary_search(&key(x)).unwrap() as u64)
            .collect();
        want.sort_unstable();
        want.dedup();
        let mut runs = Vec::new();
        odd.ranges_of(&bdd_of(&e, &query), &mut |s, l| runs.push((s, l)))
            .unwrap();
        for w in runs.windows(2) {
            assert!(w[0].0 + w[0].1 < w[1].0, "round {round}: runs {w:?} touch");
        }
        assert!(
            runs.iter().all(|&(_, l)| l > 0),
            "round {round}: an empty run"
        );
        let got: Vec<u64> = runs.iter().flat_map(|&(s, l)| s..s + l).collect();
        assert_eq!(got, want, "round {round}");
    }
    // A set on a variable the ODD does not number is refused.
    let odd = Odd::new(&e.bm.t(), &vars).unwrap();
    let other = e.bm.var(1).unwrap();
    assert!(matches!(
        odd.ranges_of(&other, &mut |_, _| {}),
        Err(DdError::Support)
    ));
}

#[test]
fn pair_numberings_know_each_members_state() {
    use probsynth::dd::Odd;
    // States on the even variables, pairs on all of them (the odd ones as an action's
    // bits), each pair's state numbered; some sets skip variables. Every pair's owner must
    // be the rank of its state, in the pairs' order.
    let e = env();
    let mut rng = ChaCha8Rng::seed_from_u64(29);
    let state_vars: Vec<u32> = (0..N).step_by(2).collect();
    let pair_vars: Vec<u32> = (0..N).collect();
    let key = |vars: &[u32], x: u32| vars.iter().fold(0u32, |k, &v| (k << 1) | (x >> v & 1));
    for round in 0..60 {
        let support: Vec<u32> = state_vars
            .iter()
            .copied()
            .filter(|_| rng.gen_bool(0.7))
            .collect();
        let numbered: Vec<bool> = random_values(&mut rng, &support, [0.1, 0.4, 0.7][round % 3])
            .iter()
            .map(|&v| v != 0.0)
            .collect();
        let support: Vec<u32> = pair_vars
            .iter()
            .copied()
            .filter(|_| rng.gen_bool(0.7))
            .collect();
        let pairs: Vec<bool> = random_values(&mut rng, &support, [0.2, 0.5, 0.9][round / 3 % 3])
            .iter()
            .zip(&numbered)
            .map(|(&v, &s)| v != 0.0 && s)
            .collect();
        let (so, po) = (
            Odd::new(&bdd_of(&e, &numbered), &state_vars).unwrap(),
            Odd::new(&bdd_of(&e, &pairs), &pair_vars).unwrap(),
        );
        let sorted = |set: &[bool], vars: &[u32]| {
            let mut m: Vec<u32> = (0..1u32 << N)
                .filter(|&x| set[x as usize])
                .map(|x| key(vars, x))
                .collect();
            m.sort_unstable();
            m.dedup();
            m
        };
        let (states, members) = (sorted(&numbered, &state_vars), sorted(&pairs, &pair_vars));
        // The assignment of each pair (by its key over all variables), and its state's rank.
        let want: Vec<u64> = members
            .iter()
            .map(|&k| {
                let x = (0..N).fold(0u32, |x, i| x | ((k >> (N - 1 - i) & 1) << i));
                states.binary_search(&key(&state_vars, x)).unwrap() as u64
            })
            .collect();
        let mut got = Vec::new();
        po.owners(&so, &mut |start, len, s, follows| {
            assert_eq!(start, got.len() as u64, "round {round}: runs in order");
            got.extend((0..len).map(|i| if follows { s + i } else { s }));
        })
        .unwrap();
        assert_eq!(got, want, "round {round}");
    }
}
