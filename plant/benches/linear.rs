//! Benchmarks of the small-perturbation model: one eigen-solve and a 10,000-point sweep.

use std::hint::black_box;
use std::path::PathBuf;

use criterion::{Criterion, criterion_group, criterion_main};
use plant::aircraft::Aircraft;
use plant::linear::{self, LoadSplit, SweepVar};

fn sgs() -> Aircraft {
    let p = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../configs/aircraft/sgs_1_34.toml");
    Aircraft::load(&p).expect("shipped aircraft file loads")
}

fn bench(c: &mut Criterion) {
    let ac = sgs();
    let a = linear::rollout_model(&ac, 40.0, LoadSplit::MainOnly)
        .expect("model")
        .a;
    c.bench_function("eigenvalues_2x2", |b| {
        b.iter(|| linear::eigenvalues(black_box(&a)))
    });
    c.bench_function("rollout_model_one_condition", |b| {
        b.iter(|| linear::rollout_model(black_box(&ac), black_box(40.0), LoadSplit::MainOnly))
    });
    let xs: Vec<f64> = (0..10_000)
        .map(|i| -1.5 + f64::from(i) * (3.0 / 9_999.0))
        .collect();
    c.bench_function("sweep_xn_10000_points", |b| {
        b.iter(|| {
            linear::sweep(
                black_box(&ac),
                SweepVar::Xn,
                black_box(&xs),
                40.0,
                LoadSplit::MainOnly,
            )
        })
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
