//! LTLf-to-DFA translation (issue: LTLf): the 12-eventuality conjunction (4096 states,
//! 3^12 transitions), the compound5 task, and nested response patterns, by progression of
//! the whole formula and compositionally (the default); and (issue 15) the translation to
//! the symbolic DFA's conjuncts (`dfa::Conjuncts`, never enumerated) of `F a1 & ... & F aN`
//! for N = 12 and 16; and (issue 29) the minimal DFA of those conjunctions held as its
//! parts (`dfa::Translated`, what `dfa` reports as `time_s`), whose transitions are
//! only written out when printed.

use std::path::Path;

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use probsynth::dfa::{Conjuncts, Dfa, DfaLimits, Translated, Translation};
use probsynth::ltlf::{parse_formula, Formula};

fn inputs() -> Vec<(String, Formula)> {
    let conj: Vec<String> = (1..=12).map(|i| format!("F a{i}")).collect();
    let compound5 = probsynth::scenario::load(
        &Path::new(env!("CARGO_MANIFEST_DIR")).join("specs/compound5.toml"),
    )
    .unwrap();
    let temporal3 = probsynth::scenario::load(
        &Path::new(env!("CARGO_MANIFEST_DIR")).join("specs/temporal3.toml"),
    )
    .unwrap();
    let resp: Vec<String> = (1..=4)
        .map(|i| format!("G (r{i} -> X (b{i} U c{i}))"))
        .collect();
    vec![
        (
            "F-conj-12".into(),
            parse_formula(&conj.join(" & ")).unwrap(),
        ),
        ("compound5".into(), compound5.task.formula),
        ("temporal3".into(), temporal3.task.formula),
        (
            "G(a->X(b U c))".into(),
            parse_formula("G (a -> X (b U c))").unwrap(),
        ),
        (
            "response-x4".into(),
            parse_formula(&resp.join(" & ")).unwrap(),
        ),
        // The competition's Uright pattern: `p1 U (p2 U (... U p11))`, 12 minimal states.
        (
            "U-nested-11".into(),
            parse_formula(
                &((1..11).map(|i| format!("p{i} U (")).collect::<String>()
                    + "p11"
                    + &")".repeat(10)),
            )
            .unwrap(),
        ),
    ]
}

fn bench(c: &mut Criterion) {
    let mut g = c.benchmark_group("dfa");
    g.sample_size(10);
    for (name, f) in inputs() {
        for method in [Translation::Compositional, Translation::Progression] {
            let limits = DfaLimits {
                method,
                ..DfaLimits::default()
            };
            let id = match method {
                Translation::Compositional => name.clone(),
                Translation::Progression => format!("{name}/progression"),
            };
            g.bench_with_input(BenchmarkId::from_parameter(&id), &f, |b, f| {
                b.iter(|| Dfa::from_formula(f, &limits).unwrap().num_states())
            });
        }
    }
    for n in [12, 16] {
        let conj: Vec<String> = (1..=n).map(|i| format!("F a{i}")).collect();
        let f = parse_formula(&conj.join(" & ")).unwrap();
        g.bench_with_input(
            BenchmarkId::from_parameter(format!("F-conj-{n}/held")),
            &f,
            |b, f| {
                b.iter(|| {
                    Translated::new(f, &DfaLimits::default())
                        .unwrap()
                        .num_states()
                })
            },
        );
        g.bench_with_input(
            BenchmarkId::from_parameter(format!("F-conj-{n}/conjuncts")),
            &f,
            |b, f| {
                b.iter(|| {
                    Conjuncts::from_formula(f, &DfaLimits::default())
                        .unwrap()
                        .len()
                })
            },
        );
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
