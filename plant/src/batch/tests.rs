//! The batched plant against the scalar one: every lane of `plant::batch::step_all`, at every
//! lane width this processor runs, holds the state [`Plant::step`] gives the same case, to the
//! bit, on every shipped aircraft (each tire law, each mount), at every step of a run that
//! brakes, steers, locks the tail wheel, gusts and crosses a crowned or sloped runway; a lane
//! leaving early or joining late does not move its neighbours by a bit.

use std::path::PathBuf;

use crate::aircraft::Aircraft;
use crate::batch::{self, LaneWidth};
use crate::controls::Controls;
use crate::dynamics::{Initial, Plant};
use crate::state::State;
use crate::surface::{Runway, Surface};
use glam::DVec3;

fn aircraft(name: &str) -> Aircraft {
    let p = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../configs/aircraft")
        .join(name);
    Aircraft::load(&p).unwrap_or_else(|e| panic!("{e}"))
}

fn shipped() -> Vec<String> {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../configs/aircraft");
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".toml"))
        .collect();
    v.sort();
    v
}

/// Every bit of a state.
fn bits(s: &State) -> Vec<u64> {
    let mut v = vec![];
    for x in [s.pos_ft, s.vel_fps, s.omega_rps] {
        v.extend([x.x, x.y, x.z].map(f64::to_bits));
    }
    v.extend([s.att.x, s.att.y, s.att.z, s.att.w].map(f64::to_bits));
    for i in 0..crate::aircraft::MAX_GEAR {
        v.extend(
            [
                s.caster_rad[i],
                s.caster_rate_rps[i],
                s.stick_ft[i].x,
                s.stick_ft[i].y,
                s.wheel_omega_radps[i],
            ]
            .map(f64::to_bits),
        );
    }
    v
}

/// Every bit of what a state message reports of a plant's state: bank, pitch, ground
/// velocity and sideslip over the ground.
fn reported_bits(p: &Plant) -> Vec<u64> {
    let (bank, pitch) = p.bank_pitch_rad();
    let v = p.ground_velocity_fps();
    // The state message's one look-up gives the same bits as the three functions.
    let r = p.state_report();
    assert_eq!(
        [r.bank_rad, r.pitch_rad, r.ground_sideslip_rad].map(f64::to_bits),
        [bank, pitch, p.ground_sideslip_rad()].map(f64::to_bits)
    );
    assert_eq!(
        r.ground_velocity_fps.to_array().map(f64::to_bits),
        v.to_array().map(f64::to_bits)
    );
    [
        bank,
        pitch,
        p.bank_rad(),
        v.x,
        v.y,
        v.z,
        p.ground_sideslip_rad(),
    ]
    .map(f64::to_bits)
    .to_vec()
}

/// A small deterministic generator (no shared state between cases).
struct Lcg(u64);

impl Lcg {
    fn unit(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
    fn sym(&mut self, a: f64) -> f64 {
        a * (2.0 * self.unit() - 1.0)
    }
}

/// One case: a plant and what it is asked at each step.
struct Case {
    plant: Plant,
    rng: Lcg,
}

impl Case {
    fn new(ac: &Aircraft, seed: u64) -> Option<Case> {
        let mut rng = Lcg(seed.wrapping_mul(0x9e37_79b9_7f4a_7c15) | 1);
        let surface =
            [Surface::Dry, Surface::Wet, Surface::Snow, Surface::Ice][(seed % 4) as usize];
        let runway = match seed % 3 {
            0 => Runway::of(surface),
            1 => Runway::of(surface).with_slopes(0.0, 1.5),
            _ => Runway::of(surface).with_slopes(-1.0, 0.0),
        };
        let ic = Initial {
            heading_rad: rng.sym(0.15),
            y_ft: rng.sym(5.0),
            ..Initial::rolling(20.0 + 100.0 * rng.unit())
        };
        let plant = Plant::new(ac, &ic, &runway)
            .or_else(|_| {
                Plant::new(
                    ac,
                    &Initial {
                        settle_pitch: false,
                        ..ic
                    },
                    &runway,
                )
            })
            .map_err(|e| eprintln!("{e}"))
            .ok()?;
        Some(Case { plant, rng })
    }

    /// New controls and wind every 50 steps: rudder, aileron, elevator, tiller, brakes (hard
    /// enough to lock an unbraked-anti-skid wheel on ice), the tail-wheel lock.
    fn drive(&mut self, k: u64) {
        if !k.is_multiple_of(50) {
            return;
        }
        let r = &mut self.rng;
        let brake = if r.unit() < 0.3 { r.unit() } else { 0.0 };
        let c = Controls {
            rudder_rad: r.sym(0.5),
            aileron_rad: r.sym(0.3),
            elevator_rad: r.sym(0.2),
            nose_steer_rad: r.sym(0.3),
            brake_left: brake,
            brake_right: if r.unit() < 0.5 { brake } else { r.unit() },
            tail_wheel_locked: r.unit() < 0.3,
            ..Controls::default()
        };
        self.plant.set_controls(c);
        self.plant
            .set_wind(DVec3::new(r.sym(15.0), r.sym(25.0), r.sym(3.0)));
    }
}

/// Steps `n` cases of `ac` for `steps` steps, scalar and batched at width `w`, comparing
/// every state; lane `leave` stops at `steps / 3` and the others go on.
fn compare(ac: &Aircraft, name: &str, n: u64, steps: u64, w: LaneWidth) -> usize {
    let dt = 0.002;
    let mut scalar: Vec<Case> = (0..n).filter_map(|s| Case::new(ac, s)).collect();
    let mut batched: Vec<Case> = (0..n).filter_map(|s| Case::new(ac, s)).collect();
    let leave = 1;
    let mut reported_by_lanes = 0;
    for k in 0..steps {
        for c in scalar.iter_mut().chain(batched.iter_mut()) {
            c.drive(k);
        }
        let active = |i: usize| i != leave || k < steps / 3;
        for (i, c) in scalar.iter_mut().enumerate() {
            if active(i) {
                c.plant.step(dt);
            }
        }
        let mut lanes: Vec<&mut Plant> = batched
            .iter_mut()
            .enumerate()
            .filter(|(i, _)| active(*i))
            .map(|(_, c)| &mut c.plant)
            .collect();
        batch::step_all_with(&mut lanes, dt, w);
        for (i, (a, b)) in scalar.iter().zip(&batched).enumerate() {
            assert_eq!(
                bits(&a.plant.state),
                bits(&b.plant.state),
                "{name}, case {i}, step {k}, {} lanes: the batched state differs\n scalar {:?}\nbatched {:?}",
                w.lanes(),
                a.plant.state,
                b.plant.state
            );
            assert_eq!(a.plant.tick, b.plant.tick);
            assert_eq!(a.plant.time_s.to_bits(), b.plant.time_s.to_bits());
            assert_eq!(
                a.plant.heading_rad().to_bits(),
                b.plant.heading_rad().to_bits()
            );
            // What a state message reports: worked out by the scalar plant on asking, by the
            // batched step for every lane at once.
            assert_eq!(
                reported_bits(&a.plant),
                reported_bits(&b.plant),
                "{name}, case {i}, step {k}, {} lanes: the reported angles differ",
                w.lanes()
            );
            reported_by_lanes += usize::from(b.plant.reported_now().is_some());
        }
    }
    // The lanes' reports were read where there were lanes (else the comparison above
    // compared the scalar plant with itself).
    let lanes = w.lanes() > 1 && batched.iter().any(|c| c.plant.steps_in_lanes());
    assert_eq!(reported_by_lanes > 0, lanes, "{name}, {} lanes", w.lanes());
    scalar.len()
}

fn widths() -> Vec<LaneWidth> {
    [1, 4, 8].into_iter().filter_map(LaneWidth::of).collect()
}

#[test]
fn every_lane_is_the_scalar_plant_to_the_bit_on_every_shipped_aircraft() {
    let mut in_lanes = vec![];
    for name in shipped() {
        let ac = aircraft(&name);
        let lanes = Case::new(&ac, 0).is_some_and(|c| c.plant.steps_in_lanes());
        if lanes {
            in_lanes.push(name.clone());
        }
        for w in widths() {
            let cases = compare(&ac, &name, 11, 1500, w);
            assert!(cases >= 8, "{name}: only {cases} cases could start");
        }
    }
    // The paper's aircraft step in lanes (the check above covers the others' fallback).
    for must in [
        "sgs_1_34.toml",
        "weick_tailwheel.toml",
        "weick_tricycle.toml",
    ] {
        assert!(
            in_lanes.iter().any(|n| n == must),
            "{must} does not step in lanes: {in_lanes:?}"
        );
    }
}

#[test]
fn plants_of_several_aircraft_in_one_call_each_step_as_alone() {
    let names = shipped();
    let acs: Vec<Aircraft> = names.iter().map(|n| aircraft(n)).collect();
    let make = || -> Vec<Case> {
        acs.iter()
            .enumerate()
            .flat_map(|(a, ac)| (0..3).filter_map(move |s| Case::new(ac, 100 * a as u64 + s)))
            .collect()
    };
    let (mut scalar, mut batched) = (make(), make());
    for k in 0..600 {
        for c in scalar.iter_mut().chain(batched.iter_mut()) {
            c.drive(k);
        }
        for c in &mut scalar {
            c.plant.step(0.002);
        }
        let mut lanes: Vec<&mut Plant> = batched.iter_mut().map(|c| &mut c.plant).collect();
        batch::step_all(&mut lanes, 0.002);
        for (i, (a, b)) in scalar.iter().zip(&batched).enumerate() {
            assert_eq!(
                bits(&a.plant.state),
                bits(&b.plant.state),
                "case {i}, step {k}"
            );
        }
    }
}

#[test]
fn a_parameter_changed_under_a_new_key_is_gathered_again_and_one_changed_without_is_caught() {
    // The kept gather needs lanes; a processor with no lane width steps each plant alone.
    let Some(w) = LaneWidth::of(8).or_else(|| LaneWidth::of(4)) else {
        return;
    };
    let ac = aircraft("sgs_1_34.toml");
    let make = || -> Vec<Case> {
        (0..w.lanes() as u64)
            .filter_map(|s| Case::new(&ac, s))
            .collect()
    };
    let (mut scalar, mut batched) = (make(), make());
    let dt = 0.002;
    let run = |scalar: &mut Vec<Case>, batched: &mut Vec<Case>, ks: std::ops::Range<u64>| {
        for k in ks {
            for c in scalar.iter_mut().chain(batched.iter_mut()) {
                c.drive(k);
                // Braking throughout, so that the runway's friction shows in every step.
                let mut c2 = c.plant.controls();
                c2.brake_left = 1.0;
                c2.brake_right = 1.0;
                c.plant.set_controls(c2);
            }
            for c in scalar.iter_mut() {
                c.plant.step(dt);
            }
            let mut lanes: Vec<&mut Plant> = batched.iter_mut().map(|c| &mut c.plant).collect();
            batch::step_all_with(&mut lanes, dt, w);
            for (i, (a, b)) in scalar.iter().zip(batched.iter()).enumerate() {
                assert_eq!(
                    bits(&a.plant.state),
                    bits(&b.plant.state),
                    "case {i}, step {k}"
                );
            }
        }
    };
    run(&mut scalar, &mut batched, 0..100);
    // Ice under the first case, on both sides, under a new key: the lanes gather it again and
    // stay the scalar plant's.
    for cases in [&mut scalar, &mut batched] {
        let p = &mut cases[0].plant;
        p.runway.mu_max = 0.05;
        p.runway.mu_slide = 0.04;
        p.params_key = crate::dynamics::next_params_key();
    }
    run(&mut scalar, &mut batched, 100..200);
    // Changed again under the same key: the kept gather would be stale, and the check says so.
    batched[0].plant.runway.mu_max = 0.5;
    let stepped = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
        let mut lanes: Vec<&mut Plant> = batched.iter_mut().map(|c| &mut c.plant).collect();
        batch::step_all_with(&mut lanes, dt, w);
    }));
    let why = stepped.expect_err("a stale kept gather went unnoticed");
    let why = why
        .downcast_ref::<&str>()
        .map(|s| s.to_string())
        .or_else(|| why.downcast_ref::<String>().cloned())
        .unwrap_or_default();
    assert!(why.contains("params_key"), "{why}");
}
