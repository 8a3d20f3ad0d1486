//! Tasks with many subgoals (issue 15): the symbolic DFA in the product against the
//! enumerated one and against the explicit engine.
//!
//! - On every bundled scenario and on the `subgoals` family (small sizes), the symbolic
//!   engine with the DFA as conjuncts reports an interval that meets the enumerated DFA's
//!   (the same language, so the same Pmax) and, for the family, contains the exact value
//!   0.375^N argued in its header.
//! - Its reachable product-state count is the explicit engine's on the parts' product
//!   DFA, not minimised (the automaton the symbolic product runs); with one part it is the
//!   enumerated DFA's count.
//! - The parts' product, minimised, is the minimal DFA (isomorphic to the translation of
//!   the whole formula), and stepping the parts agrees with the minimal DFA on words.

mod common;

use probsynth::config::{Limits, SolveConfig};
use probsynth::dfa::{Conjuncts, Dfa, DfaLimits};
use probsynth::encoding::EncodingKind;
use probsynth::explicit;
use probsynth::gen::{generate, Family, GenParams};
use probsynth::progress::Silent;
use probsynth::scenario::{self, Scenario};
use probsynth::symbolic::{self, SymbolicConfig};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

fn family(n: usize) -> Scenario {
    let p = GenParams {
        family: Family::Subgoals,
        blocks: n,
        ..GenParams::default()
    };
    scenario::parse_str(&generate(&p).unwrap(), "generated", "generated").unwrap()
}

fn scenarios() -> Vec<(Scenario, Option<f64>)> {
    let mut v: Vec<(Scenario, Option<f64>)> = common::bundled()
        .iter()
        .map(|p| (scenario::load(p).unwrap(), None))
        .collect();
    for n in 1..=5 {
        v.push((family(n), Some(0.375f64.powi(n as i32))));
    }
    v
}

fn bounds(sc: &Scenario, parts: &Conjuncts, enc: EncodingKind) -> ((f64, f64), u128) {
    let cfg = SymbolicConfig::new(enc);
    let scfg = SolveConfig {
        epsilon: 1e-9,
        ..SolveConfig::default()
    };
    let s = symbolic::solve_conjuncts(sc, parts, &cfg, &scfg, &Limits::default(), &Silent)
        .unwrap_or_else(|e| panic!("{} {enc:?}: {e}", sc.name));
    let b = s.bounds().unwrap_or((s.pmax(), s.pmax()));
    (b, s.product_states)
}

#[test]
fn the_symbolic_dfa_gives_the_enumerated_pmax_and_the_explicit_product() {
    let mut several = 0;
    for (sc, exact) in scenarios() {
        let limits = DfaLimits::default();
        let parts = Conjuncts::from_formula(&sc.task.formula, &limits).unwrap();
        let minimal = Dfa::from_formula(&sc.task.formula, &limits).unwrap();
        let whole = Conjuncts::single(minimal.clone());
        let unminimised = parts.product(false, &limits).unwrap();
        several += usize::from(parts.len() > 1);
        let ex = explicit::solve(
            &sc.domain,
            &sc.task.resolved,
            &unminimised,
            &SolveConfig::default(),
            &Limits::default(),
            &Silent,
        )
        .unwrap();
        for enc in [EncodingKind::Object, EncodingKind::Location] {
            let what = format!("{} {enc:?} ({} parts)", sc.name, parts.len());
            let ((lo, hi), n) = bounds(&sc, &parts, enc);
            let ((elo, ehi), en) = bounds(&sc, &whole, enc);
            assert!(
                lo <= ehi + 1e-12 && elo <= hi + 1e-12,
                "{what}: [{lo}, {hi}] against [{elo}, {ehi}]"
            );
            if let Some(x) = exact {
                assert!(
                    lo <= x + 1e-12 && x <= hi + 1e-12,
                    "{what}: {x} not in [{lo}, {hi}]"
                );
            }
            assert_eq!(n, ex.product.num_states() as u128, "{what}: product states");
            if parts.len() == 1 {
                assert_eq!(n, en, "{what}: one part is the enumerated DFA");
            }
        }
    }
    assert!(
        several >= 8,
        "only {several} scenarios have several conjuncts"
    );
}

#[test]
fn the_parts_product_is_the_minimal_dfa() {
    let mut rng = ChaCha8Rng::seed_from_u64(15);
    for (sc, _) in scenarios() {
        let limits = DfaLimits::default();
        let parts = Conjuncts::from_formula(&sc.task.formula, &limits).unwrap();
        let minimal = Dfa::from_formula(&sc.task.formula, &limits).unwrap();
        let product = parts.product(true, &limits).unwrap();
        assert_eq!(product.num_states(), minimal.num_states(), "{}", sc.name);
        assert!(
            parts.product_size() >= minimal.num_states() as u128,
            "{}",
            sc.name
        );
        // The same language: stepping the parts and the minimal DFA on random words.
        let k = parts.atoms.len();
        for _ in 0..300 {
            let len = rng.gen_range(1..12);
            let word: Vec<u64> = (0..len)
                .map(|_| rng.gen::<u64>() & ((1u64 << k) - 1))
                .collect();
            let code = word.iter().fold(parts.initial(), |c, &l| parts.step(c, l));
            assert_eq!(
                parts.accepting(code),
                minimal.accepts(&word),
                "{} on {word:?}",
                sc.name
            );
        }
    }
}

#[test]
fn the_family_has_one_part_per_subgoal() {
    let sc = family(12);
    let parts = Conjuncts::from_formula(&sc.task.formula, &DfaLimits::default()).unwrap();
    // Twelve `F visit_i` of two states each and the safety clause of three.
    assert_eq!(parts.len(), 13);
    let mut sizes: Vec<usize> = parts.parts.iter().map(Dfa::num_states).collect();
    sizes.sort_unstable();
    assert_eq!(&sizes[..12], &[2; 12]);
    assert_eq!(sizes[12], 3);
    assert_eq!(parts.product_size(), 3 * 4096);
}

/// Ordering files place the conjuncts' bits (issue 15, point 3): in the dfa group in any
/// order, or among the state variables, interleaved or blocked. The product is the same
/// automaton under every placement: the same reachable product states and intervals that
/// meet, containing the family's exact value.
#[test]
fn the_conjuncts_bits_can_be_placed_apart() {
    use probsynth::encoding::{Group, Ordering};
    for (sc, exact) in [
        (family(4), Some(0.375f64.powi(4))),
        (
            scenario::load(std::path::Path::new("specs/temporal3.toml")).unwrap(),
            None,
        ),
    ] {
        let limits = DfaLimits::default();
        let parts = Conjuncts::from_formula(&sc.task.formula, &limits).unwrap();
        let n = parts.len();
        assert!(n > 1, "{}: {n} parts", sc.name);
        for enc in [EncodingKind::Object, EncodingKind::Location] {
            let base = bounds(&sc, &parts, enc);
            let d = &sc.domain;
            let names: Vec<String> = match enc {
                EncodingKind::Object => d.objects.iter().map(|o| o.name.clone()).collect(),
                _ => d
                    .locations
                    .iter()
                    .enumerate()
                    .filter(|(i, _)| *i != probsynth::domain::ELSE as usize)
                    .map(|(_, l)| l.name.clone())
                    .collect(),
            };
            let mut orders = Vec::new();
            let mut o = Ordering::default_for(enc);
            o.groups = [Group::Action, Group::State, Group::Dfa];
            o.groups_default = false;
            o.dfa = (0..n).map(|k| format!("q{k}")).collect();
            orders.push(o.clone());
            // Each part after a state variable, round robin; interleaved and blocked.
            let mut st = Vec::new();
            for (i, name) in names.iter().enumerate() {
                st.push(name.clone());
                if i < n {
                    st.push(format!("q{i}"));
                }
            }
            o.dfa.clear();
            o.state = st;
            orders.push(o.clone());
            if exact.is_some() {
                // Blocked (every current bit above every next bit): temporal3 under it
                // passes the node store in the build.
                o.interleave = false;
                o.msb_first = false;
                orders.push(o);
            }
            for o in orders {
                let what = format!(
                    "{} {enc:?} {:?} {:?} interleave {}",
                    sc.name, o.state, o.dfa, o.interleave
                );
                let mut cfg = SymbolicConfig::new(enc);
                cfg.ordering = o;
                let scfg = SolveConfig {
                    epsilon: 1e-9,
                    ..SolveConfig::default()
                };
                let s = symbolic::solve_conjuncts(
                    &sc,
                    &parts,
                    &cfg,
                    &scfg,
                    &Limits::default(),
                    &Silent,
                )
                .unwrap_or_else(|e| panic!("{what}: {e}"));
                let (lo, hi) = s.bounds().unwrap_or((s.pmax(), s.pmax()));
                assert_eq!(s.product_states, base.1, "{what}: product states");
                assert!(
                    lo <= base.0 .1 + 1e-12 && base.0 .0 <= hi + 1e-12,
                    "{what}: [{lo}, {hi}] against {:?}",
                    base.0
                );
                if let Some(x) = exact {
                    assert!(
                        lo <= x + 1e-12 && x <= hi + 1e-12,
                        "{what}: {x} not in [{lo}, {hi}]"
                    );
                }
            }
        }
    }
}
