//! Explicit exploration of the bundled scenarios (issue: foundation). The figure that
//! matters is `explore/blocks6`.

use std::path::Path;

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use probsynth::config::Limits;
use probsynth::explicit::explore;
use probsynth::progress::Silent;

fn bench(c: &mut Criterion) {
    let mut g = c.benchmark_group("explore");
    for name in [
        "arch3",
        "blocks5",
        "blocks6",
        "compound5",
        "temporal3",
        "diagonal3",
    ] {
        let sc = probsynth::scenario::load(
            &Path::new(env!("CARGO_MANIFEST_DIR"))
                .join("specs")
                .join(format!("{name}.toml")),
        )
        .unwrap();
        g.bench_with_input(BenchmarkId::from_parameter(name), &sc, |b, sc| {
            b.iter(|| {
                explore(&sc.domain, &Limits::default(), &Silent)
                    .unwrap()
                    .num_states()
            })
        });
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
