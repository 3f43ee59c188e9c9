//! Plant steps per second in one process (RK4, 1 ms step), for the sailplane and the
//! Weick model. Criterion reports the time per batch of 1000 steps.

use std::hint::black_box;
use std::path::PathBuf;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use plant::aircraft::Aircraft;
use plant::dynamics::{Initial, Plant};

fn plant_of(name: &str, speed_fps: f64) -> Plant {
    let p =
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join(format!("../configs/aircraft/{name}.toml"));
    let ac = Aircraft::load(&p).expect("shipped aircraft file loads");
    Plant::new(
        &ac,
        &Initial {
            heading_rad: 0.05,
            settle_pitch: false,
            ..Initial::rolling(speed_fps)
        },
        &plant::surface::Runway::of(plant::surface::Surface::Dry),
    )
    .expect("plant")
}

fn bench(c: &mut Criterion) {
    let mut g = c.benchmark_group("plant_rk4_steps");
    g.throughput(Throughput::Elements(1000));
    for (name, speed) in [("sgs_1_34", 70.0), ("weick_tricycle", 20.0)] {
        let start = plant_of(name, speed);
        g.bench_function(name, |b| {
            b.iter_batched_ref(
                || start.clone(),
                |p| {
                    for _ in 0..1000 {
                        p.step(black_box(0.001));
                    }
                },
                criterion::BatchSize::SmallInput,
            )
        });
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
