//! Steps the SGS 1-34 plant 200,000 times (or `BATCHES` x 1,000), the criterion benchmark's work (`benches/plant_step.rs`:
//! 1,000 steps from the 70 ft/s start, repeated), for instruction counts under callgrind.
//! Further arguments are `KEY=VALUE` overrides of the aircraft file (`tire_model=brush` steps
//! it on spinning wheels).
use plant::aircraft::Aircraft;
use plant::dynamics::{Initial, Plant};
use std::path::PathBuf;
fn main() {
    let p = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../configs/aircraft/sgs_1_34.toml");
    let set: Vec<String> = std::env::args().skip(2).collect();
    let ac = Aircraft::load_with(&p, &set).unwrap();
    let ic = Initial {
        heading_rad: 0.05,
        settle_pitch: false,
        ..Initial::rolling(70.0)
    };
    let start = Plant::new(
        &ac,
        &ic,
        &plant::surface::Runway::of(plant::surface::Surface::Dry),
    )
    .unwrap();
    let batches: u32 = std::env::args()
        .nth(1)
        .map(|a| a.parse().expect("stepcount [BATCHES of 1,000 steps]"))
        .unwrap_or(200);
    let t0 = std::time::Instant::now();
    let mut y_ft = 0.0;
    for _ in 0..batches {
        let mut plant = start.clone();
        for _ in 0..1000 {
            plant.step(std::hint::black_box(0.001));
        }
        y_ft += plant.state.pos_ft.y;
    }
    let s = t0.elapsed().as_secs_f64();
    // Wall time on stderr, for A/B runs; callgrind's count is the repeatable figure.
    eprintln!("{:.3} M steps/s", f64::from(batches) * 1e-3 / s);
    println!("{y_ft}");
}
