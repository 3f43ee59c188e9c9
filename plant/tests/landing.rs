//! The landing's mechanisms, each against an independent criterion: one reverser alone yaws the
//! aircraft toward its own side (the sign of the thrust's arm); reverse thrust along a
//! weathervaned body axis pulls the aircraft downwind; the spoilers put the lift they dump on the
//! wheels (the vertical balance at the new lift); a touchdown's wheels spin up within the
//! closed form's bracket; the autobrake holds its deceleration; a failed brake, a lost
//! nose-wheel steering and an engine failing at touchdown do what they say.
//!
//! `cargo test --release -p plant --test landing -- --nocapture` prints the figures.

use std::path::PathBuf;

use glam::{DMat3, DVec3};
use plant::aero::{self, AeroExtras};
use plant::aircraft::{Aircraft, GearRole};
use plant::controls::Controls;
use plant::dynamics::{Initial, Plant};
use plant::failures::Failures;
use plant::surface::{Runway, Surface};
use plant::touchdown::Touchdown;
use plant::units::G_FPS2;

const DT_S: f64 = 0.001;

fn aircraft(name: &str) -> Aircraft {
    let p = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../configs/aircraft")
        .join(name);
    Aircraft::load(&p).unwrap_or_else(|e| panic!("{e}"))
}

fn b747() -> Aircraft {
    aircraft("boeing_747_100.toml")
}

/// Every engine's reverse lever up at full power.
fn full_reverse(n: usize) -> Controls {
    let mut c = Controls::default();
    for i in 0..n {
        c.reverse[i] = true;
        c.throttle[i] = 1.0;
    }
    c
}

fn run(p: &mut Plant, c: Controls, seconds: f64) {
    p.set_controls(c);
    for _ in 0..(seconds / DT_S).round() as u64 {
        p.step(DT_S);
    }
}

#[test]
fn one_reverser_alone_yaws_the_aircraft_toward_its_own_side() {
    let ac = b747();
    let n = ac.engines.len();
    // Engines 1 and 2 are left of the centerline (yn < 0), 3 and 4 right of it.
    let side = |left: bool| -> f64 {
        let mut p = Plant::new(&ac, &Initial::rolling(200.0), &Runway::of(Surface::Dry)).unwrap();
        let mut f = Failures::default();
        for (i, e) in ac.engines.iter().enumerate() {
            // The other side's reversers stay stowed: their engines hold forward idle.
            f.reverser_inop[i] = (e.pos_ft.y < 0.0) != left;
        }
        p.set_failures(f).unwrap();
        run(&mut p, full_reverse(n), 8.0);
        p.heading_rad()
    };
    let (left, right) = (side(true), side(false));
    eprintln!(
        "heading after 8 s: left reversers {:.3} deg, right reversers {:.3} deg",
        left.to_degrees(),
        right.to_degrees()
    );
    // The left reversers retard the left side: the nose goes left (negative heading).
    assert!(left < -0.1f64.to_radians(), "{}", left.to_degrees());
    assert!(right > 0.1f64.to_radians(), "{}", right.to_degrees());
    // The airframe is symmetric: the two are mirror images.
    assert!(((left + right) / left).abs() < 1e-6, "{left} {right}");
    // Both sides together: no yaw.
    let mut p = Plant::new(&ac, &Initial::rolling(200.0), &Runway::of(Surface::Dry)).unwrap();
    run(&mut p, full_reverse(n), 8.0);
    assert!(p.heading_rad().abs() < 1e-9, "{}", p.heading_rad());
}

/// Lateral offset after `seconds`, the rudder held at zero, from a roll along the centerline of
/// an icy runway weathervaned 5 deg into a 30 ft/s crosswind from the left (the tires cannot
/// hold the side force there); and the heading then.
fn drift(reverse: bool, seconds: f64) -> (f64, f64) {
    let ac = b747();
    let ic = Initial {
        heading_rad: -5f64.to_radians(),
        ..Initial::rolling(180.0)
    };
    let mut p = Plant::new(&ac, &ic, &Runway::of(Surface::Ice)).unwrap();
    p.set_wind(DVec3::new(0.0, 30.0, 0.0));
    let c = if reverse {
        full_reverse(ac.engines.len())
    } else {
        Controls::default()
    };
    run(&mut p, c, seconds);
    (p.state.pos_ft.y, p.heading_rad())
}

#[test]
fn reverse_along_a_weathervaned_body_axis_adds_downwind_drift() {
    // The body axis points 5 deg left of the track (into the wind): reverse thrust along it has
    // a component sin(5 deg) of its size toward the downwind side (+y).
    // 12 s: the reversers deploy in 2 s and the engines spool up in about 5 more.
    let (plain, h0) = drift(false, 12.0);
    let (rev, h1) = drift(true, 12.0);
    eprintln!(
        "rudder at zero, weathervaned into 30 ft/s: offset after 12 s {plain:.2} ft without \
         reverse (heading {:.2} deg), {rev:.2} ft with full reverse ({:.2} deg)",
        h0.to_degrees(),
        h1.to_degrees()
    );
    // Still weathervaned into the wind at the end of both runs.
    assert!(h0 < 0.0 && h1 < 0.0, "{h0} {h1}");
    // The offset with reverse lies farther downwind (+y) than without.
    assert!(
        rev > plain + 0.5,
        "reverse adds downwind drift: {rev} ft vs {plain} ft"
    );
}

#[test]
fn the_spoilers_put_the_lift_they_dump_on_the_wheels() {
    let ac = b747();
    let sp = ac.spoilers.expect("the 747 has ground spoilers");
    for lever in [0.0, 1.0] {
        let mut p = Plant::new(&ac, &Initial::rolling(230.0), &Runway::of(Surface::Dry)).unwrap();
        let c = Controls {
            spoiler: lever,
            ..Controls::default()
        };
        // Deployed in 1.5 s; the struts settle well within 4 s.
        run(&mut p, c, 4.0);
        assert_eq!(p.spoiler_position(), lever);
        let wheels: f64 = p.wheel_outputs().iter().map(|w| w.fz_lbf).sum();
        // The vertical balance: the gear carries the weight less the aerodynamic lift at this
        // state, the lift worked out by the aerodynamics alone (no gear) in runway axes.
        let m = DMat3::from_quat(p.state.att);
        let extras = AeroExtras {
            spoiler: p.spoiler_position(),
            spoilers: Some(sp),
            rudder_factor: 1.0,
        };
        let air = aero::loads_with(
            &ac,
            p.air_velocity_body_fps(),
            p.state.omega_rps,
            &p.controls(),
            &extras,
        );
        let lift = -(m * air.force_lbf).z;
        let weight = ac.mass.mass_slug * G_FPS2;
        eprintln!(
            "spoilers {lever}: wheels carry {wheels:.0} lbf, weight less lift {:.0} lbf (lift {lift:.0})",
            weight - lift
        );
        assert!(
            (wheels - (weight - lift)).abs() < 0.005 * weight,
            "{wheels} vs {}",
            weight - lift
        );
        if lever == 1.0 {
            // At 136 kt the dumped lift moves more than a quarter of the weight onto the wheels.
            assert!(
                weight - lift > 0.75 * weight,
                "{}",
                (weight - lift) / weight
            );
        } else {
            assert!(
                weight - lift < 0.55 * weight,
                "{}",
                (weight - lift) / weight
            );
        }
    }
}

fn touchdown_747(sink_fps: f64) -> Touchdown {
    Touchdown {
        airspeed_fps: 235.0,
        sink_fps,
        crab_rad: 0.0,
        track_rad: 0.0,
        pitch_rad: 6f64.to_radians(),
        bank_rad: 0.0,
        y_ft: 0.0,
        x_ft: 0.0,
    }
}

#[test]
fn touchdown_wheels_spin_up_within_the_closed_form_bracket() {
    // A wheel at rest meeting the runway at ground speed V slides until its friction torque
    // R mu Fz has given it the spin V / R: t = I V / (R^2 mu Fz). The brush law's friction
    // falls from mu_max toward mu_slide with the sliding speed, so the spin-up time lies between
    // the closed form at mu_max and at mu_slide, at the mean load over the spin-up.
    let ac = b747();
    let runway = Runway::of(Surface::Dry);
    let mut p = Plant::touchdown(&ac, &touchdown_747(3.0), &runway, DVec3::ZERO).unwrap();
    let mains: Vec<usize> = ac.main_gear().collect();
    let v = p.ground_velocity_fps().truncate().length();
    let mut load_sum = vec![0.0; ac.gear.len()];
    let mut steps = vec![0u64; ac.gear.len()];
    let mut done = vec![None; ac.gear.len()];
    let mut peak_ratio = 0.0f64;
    for k in 0..3000u64 {
        let out = p.wheel_outputs();
        for &i in &mains {
            let w = ac.gear[i].wheel.unwrap();
            if done[i].is_none() && out[i].fz_lbf > 0.0 {
                load_sum[i] += out[i].fz_lbf;
                steps[i] += 1;
                if out[i].omega_radps * w.radius_ft >= 0.98 * v {
                    done[i] = Some(k);
                }
                peak_ratio = peak_ratio.max(out[i].fx_lbf.abs() / out[i].fz_lbf);
            }
        }
        p.step(DT_S);
    }
    for &i in &mains {
        let w = ac.gear[i].wheel.unwrap();
        let t = steps[i] as f64 * DT_S;
        assert!(done[i].is_some(), "{} did not spin up", ac.gear[i].name);
        let fz = load_sum[i] / steps[i] as f64;
        let at = |mu: f64| w.inertia_slug_ft2 * v * 0.98 / (w.radius_ft * w.radius_ft * mu * fz);
        let (fast, slow) = (at(runway.mu_max), at(runway.mu_slide));
        eprintln!(
            "{}: spun up in {t:.4} s at a mean load of {fz:.0} lbf; closed form {fast:.4} to {slow:.4} s",
            ac.gear[i].name
        );
        assert!(
            t >= 0.9 * fast && t <= 1.1 * slow,
            "{t} outside [{fast}, {slow}]"
        );
    }
    // The friction limit holds through the spin-up.
    assert!(peak_ratio <= runway.mu_max * (1.0 + 1e-9), "{peak_ratio}");
}

#[test]
fn the_autobrake_holds_its_deceleration_where_the_runway_allows_it() {
    let ac = b747();
    let levels = &ac.autobrake.as_ref().unwrap().levels;
    let level = 2; // 5 ft/s^2
    let want = levels[level - 1].decel_fps2;
    let mut p = Plant::touchdown(
        &ac,
        &touchdown_747(3.0),
        &Runway::of(Surface::Dry),
        DVec3::ZERO,
    )
    .unwrap();
    let c = Controls {
        spoilers_armed: true,
        autobrake: level as u32,
        // Hold the nose off with the elevator trailing edge up (the pilot's law is not here).
        elevator_rad: 0.0,
        ..Controls::default()
    };
    run(&mut p, c, 6.0);
    let v0 = p.ground_velocity_fps().length();
    run(&mut p, c, 10.0);
    let v1 = p.ground_velocity_fps().length();
    let decel = (v0 - v1) / 10.0;
    eprintln!(
        "autobrake {level}: {decel:.2} ft/s^2 held from 6 to 16 s, asked {want} ft/s^2 (pedal {:.2})",
        p.autobrake_state().pedal
    );
    assert!(p.autobrake_state().engaged);
    assert!((decel / want - 1.0).abs() < 0.03, "{decel} vs {want}");
    // On ice the level asks more than the runway gives: the wheels' braking stays within the
    // friction limit and the pedal at its stop, the anti-skid keeping the wheels turning.
    let mut p = Plant::touchdown(
        &ac,
        &touchdown_747(3.0),
        &Runway::of(Surface::Ice),
        DVec3::ZERO,
    )
    .unwrap();
    let max = Controls {
        autobrake: levels.len() as u32,
        ..c
    };
    run(&mut p, max, 6.0);
    let v0 = p.ground_velocity_fps().length();
    run(&mut p, max, 10.0);
    let decel = (v0 - p.ground_velocity_fps().length()) / 10.0;
    let out = p.wheel_outputs();
    let (fx, fz): (f64, f64) = out
        .iter()
        .fold((0.0, 0.0), |(x, z), w| (x + w.fx_lbf.abs(), z + w.fz_lbf));
    eprintln!(
        "ice, autobrake max: {decel:.2} ft/s^2 (aerodynamic drag included), wheels' drag {:.3} of their load, pedal {:.2}",
        fx / fz,
        p.autobrake_state().pedal
    );
    assert!(fx <= Surface::Ice.mu_max() * fz, "{fx} vs {fz}");
    assert!(p.autobrake_state().pedal > 0.99);
    let mains: Vec<usize> = ac.main_gear().collect();
    assert!(mains.iter().all(|&i| out[i].slip_ratio < 0.5), "{out:?}");
}

#[test]
fn a_failed_brake_yaws_the_aircraft_toward_the_braked_side() {
    let ac = b747();
    let left_wing = ac.gear.iter().position(|g| g.name == "wing_left").unwrap();
    let mut p = Plant::new(&ac, &Initial::rolling(150.0), &Runway::of(Surface::Dry)).unwrap();
    let mut f = Failures::default();
    f.brake_inop[left_wing] = true;
    p.set_failures(f).unwrap();
    let c = Controls {
        brake_left: 1.0,
        brake_right: 1.0,
        ..Controls::default()
    };
    run(&mut p, c, 3.0);
    assert_eq!(p.wheel_outputs()[left_wing].brake_torque_lbf_ft, 0.0);
    eprintln!(
        "left wing brake failed, full pedals: heading {:.2} deg after 3 s",
        p.heading_rad().to_degrees()
    );
    // More drag on the right: the nose goes right.
    assert!(p.heading_rad() > 0.1f64.to_radians());
}

#[test]
fn without_nose_wheel_steering_the_pedals_no_longer_steer_the_nose_wheel() {
    let ac = b747();
    let nose = ac
        .gear
        .iter()
        .position(|g| g.role == GearRole::Nose)
        .unwrap();
    let pedals = Controls {
        rudder_rad: -0.1, // right pedal
        ..Controls::default()
    };
    let mut steered = Plant::new(&ac, &Initial::rolling(60.0), &Runway::of(Surface::Dry)).unwrap();
    steered.set_controls(pedals);
    let mut free = Plant::new(&ac, &Initial::rolling(60.0), &Runway::of(Surface::Dry)).unwrap();
    free.set_failures(Failures {
        nose_steering_inop: true,
        ..Failures::default()
    })
    .unwrap();
    free.set_controls(pedals);
    // The steered wheel takes the interconnect's angle at once.
    assert!(steered.nose_wheel_steer_rad() > 0.0);
    assert_eq!(free.nose_wheel_steer_rad(), 0.0);
    run(&mut steered, pedals, 2.0);
    run(&mut free, pedals, 2.0);
    // The free wheel casters: its angle follows its own motion, with next to no side force.
    let out = free.wheel_outputs();
    eprintln!(
        "free nose wheel: angle {:.3} deg, side force {:.0} lbf on {:.0} lbf; heading {:.3} deg (steered {:.3} deg)",
        out[nose].steer_rad.to_degrees(),
        out[nose].fy_lbf,
        out[nose].fz_lbf,
        free.heading_rad().to_degrees(),
        steered.heading_rad().to_degrees()
    );
    assert!(out[nose].fy_lbf.abs() < 0.02 * out[nose].fz_lbf);
    assert!(steered.heading_rad() > 5.0 * free.heading_rad().abs());
}

#[test]
fn an_engine_failing_at_touchdown_stops_its_thrust_at_the_first_contact() {
    let ac = b747();
    let mut p = Plant::touchdown(
        &ac,
        &touchdown_747(3.0),
        &Runway::of(Surface::Dry),
        DVec3::ZERO,
    )
    .unwrap();
    let mut f = Failures::default();
    f.engine_fails_at_touchdown[0] = true;
    p.set_failures(f).unwrap();
    assert!(p.engine_thrust_lbf()[0] > 0.0, "idle thrust before contact");
    assert_eq!(p.touchdown_tick(), None);
    run(&mut p, Controls::default(), 0.5);
    assert!(p.touchdown_tick().is_some());
    assert_eq!(p.engine_thrust_lbf()[0], 0.0);
    assert!(p.engine_thrust_lbf()[3] > 0.0);
}

#[test]
fn an_engine_outside_the_airframe_and_a_bad_reverser_are_refused_by_key() {
    let path =
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../configs/aircraft/boeing_747_100.toml");
    let e = Aircraft::load_with(&path, &["engines[0].xn_ft=300".to_string()]);
    let msg = e.map(|_| ()).unwrap_err().to_string();
    assert!(
        msg.contains("engines[0].xn_ft") && msg.contains("outside the airframe"),
        "{msg}"
    );
    let e = Aircraft::load_with(&path, &["engines[1].reverse_efficiency=1.5".to_string()]);
    let msg = e.map(|_| ()).unwrap_err().to_string();
    assert!(
        msg.contains("engines[1].reverse_efficiency") && msg.contains("[0, 1]"),
        "{msg}"
    );
}
