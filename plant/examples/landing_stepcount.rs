//! The plant's cost with the landing's systems, in one run beside today's SGS 1-34 step: M steps/s
//! for the SGS 1-34 (the `stepcount` case), the 747-100 on its brush-law wheels without engines,
//! spoilers or autobrake, and the same 747 from a touchdown with all of them working (spoilers
//! armed, autobrake 3, full reverse). Each case is `BATCHES` x 1,000 steps from its start,
//! repeated; each figure is the best of 5 rounds (interleaved, so that the VM's drift hits all
//! three alike). `cargo run --release -p plant --example landing_stepcount [BATCHES]`.
use std::path::PathBuf;

use glam::DVec3;
use plant::aircraft::Aircraft;
use plant::controls::Controls;
use plant::dynamics::{Initial, Plant};
use plant::surface::{Runway, Surface};
use plant::touchdown::Touchdown;

fn load(name: &str) -> Aircraft {
    let p = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../configs/aircraft")
        .join(name);
    Aircraft::load(&p).unwrap()
}

fn rate(start: &Plant, c: Controls, batches: u32) -> f64 {
    let t0 = std::time::Instant::now();
    let mut y = 0.0;
    for _ in 0..batches {
        let mut p = start.clone();
        p.set_controls(c);
        for _ in 0..1000 {
            p.step(std::hint::black_box(0.001));
        }
        y += p.state.pos_ft.y;
    }
    std::hint::black_box(y);
    f64::from(batches) * 1e-3 / t0.elapsed().as_secs_f64()
}

fn main() {
    let batches: u32 = std::env::args()
        .nth(1)
        .map(|a| a.parse().expect("landing_stepcount [BATCHES of 1,000 steps]"))
        .unwrap_or(100);
    let dry = Runway::of(Surface::Dry);
    let sgs = load("sgs_1_34.toml");
    let sgs_start = Plant::new(
        &sgs,
        &Initial {
            heading_rad: 0.05,
            settle_pitch: false,
            ..Initial::rolling(70.0)
        },
        &dry,
    )
    .unwrap();
    let b747 = load("boeing_747_100.toml");
    let mut bare = b747.clone();
    bare.engines.clear();
    bare.spoilers = None;
    bare.autobrake = None;
    let bare_start = Plant::new(&bare, &Initial::rolling(200.0), &dry).unwrap();
    let td = Touchdown {
        airspeed_fps: 235.0,
        sink_fps: 3.0,
        crab_rad: 0.0,
        track_rad: 0.0,
        pitch_rad: 6f64.to_radians(),
        bank_rad: 0.0,
        y_ft: 0.0,
        x_ft: 0.0,
    };
    let mut landing_start = Plant::touchdown(&b747, &td, &dry, DVec3::ZERO).unwrap();
    let mut c = Controls {
        spoilers_armed: true,
        autobrake: 3,
        ..Controls::default()
    };
    for i in 0..b747.engines.len() {
        c.reverse[i] = true;
        c.throttle[i] = 1.0;
    }
    // Past the touchdown's first seconds: spoilers out, reversers deployed, autobrake engaged.
    landing_start.set_controls(c);
    for _ in 0..4000 {
        landing_start.step(0.001);
    }
    let mut best = [0.0f64; 3];
    for _ in 0..5 {
        best[0] = best[0].max(rate(&sgs_start, Controls::default(), batches));
        best[1] = best[1].max(rate(&bare_start, Controls::default(), batches));
        best[2] = best[2].max(rate(&landing_start, c, batches));
    }
    println!("SGS 1-34 (paper law)                 {:.3} M steps/s", best[0]);
    println!("747-100, brush law, no systems       {:.3} M steps/s", best[1]);
    println!(
        "747-100, landing: 4 engines in reverse, spoilers, autobrake {:.3} M steps/s ({:.2}x the bare 747's cost)",
        best[2],
        best[1] / best[2]
    );
}
