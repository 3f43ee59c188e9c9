//! Plant steps per second in one process (RK4, 1 ms step), for the sailplane and the
//! Weick model, on the scalar plant and on the batched one ([`plant::batch::step_all`] at this
//! processor's lane width, `NAME_batched`). Criterion reports the time per 1000 steps (the
//! batched: 1000 steps of its cases together: one full batch of cases, each stepped `1000 / cases`
//! times).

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
    let lanes = plant::batch::lane_width().lanes();
    // One full batch (1, 4 or 8 cases: each divides 1000).
    let cases = lanes;
    for (name, speed) in [("sgs_1_34", 70.0), ("weick_tricycle", 20.0)] {
        let start: Vec<Plant> = (0..cases)
            .map(|k| {
                let mut p = plant_of(name, speed + k as f64);
                p.set_wind(glam::DVec3::new(0.0, k as f64, 0.0));
                p
            })
            .collect();
        let steps = 1000 / cases;
        g.throughput(Throughput::Elements((steps * cases) as u64));
        g.bench_function(format!("{name}_batched"), |b| {
            b.iter_batched_ref(
                || start.clone(),
                |ps| {
                    for _ in 0..steps {
                        let mut r: Vec<&mut Plant> = ps.iter_mut().collect();
                        plant::batch::step_all(&mut r, black_box(0.001));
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
