//! Steps per second of one core, scalar against batched, for one aircraft:
//!
//!     cargo run --release -p plant --example batch_speed -- configs/aircraft/sgs_1_34.toml
use std::time::Instant;

use plant::aircraft::Aircraft;
use plant::batch::{self, LaneWidth};
use plant::controls::Controls;
use plant::dynamics::{Initial, Plant};
use plant::surface::{Runway, Surface};

fn main() {
    let path = std::env::args().nth(1).expect("an aircraft file");
    let ac = Aircraft::load(std::path::Path::new(&path)).expect("aircraft");
    let make = |k: usize| {
        let ic = Initial {
            heading_rad: 0.01 * k as f64,
            ..Initial::rolling(60.0 + k as f64)
        };
        let mut p = Plant::new(&ac, &ic, &Runway::of(Surface::Dry))
            .or_else(|_| {
                Plant::new(
                    &ac,
                    &Initial {
                        settle_pitch: false,
                        ..ic
                    },
                    &Runway::of(Surface::Dry),
                )
            })
            .expect("plant");
        p.set_controls(Controls {
            rudder_rad: 0.05,
            ..Controls::default()
        });
        p
    };
    let steps = 20_000;
    let n = 16;
    let mut plants: Vec<Plant> = (0..n).map(make).collect();
    let t = Instant::now();
    for _ in 0..steps {
        for p in &mut plants {
            p.step(0.001);
        }
    }
    let scalar = (n * steps) as f64 / t.elapsed().as_secs_f64();
    println!(
        "scalar: {:.0} steps/s (in lanes: {})",
        scalar,
        plants[0].steps_in_lanes()
    );
    for w in [1, 4, 8].into_iter().filter_map(LaneWidth::of) {
        let mut plants: Vec<Plant> = (0..n).map(make).collect();
        let t = Instant::now();
        for _ in 0..steps {
            let mut r: Vec<&mut Plant> = plants.iter_mut().collect();
            batch::step_all_with(&mut r, 0.001, w);
        }
        let b = (n * steps) as f64 / t.elapsed().as_secs_f64();
        println!(
            "{} lanes ({}): {:.0} steps/s, {:.2}x",
            w.lanes(),
            w.isa(),
            b,
            b / scalar
        );
    }
}
