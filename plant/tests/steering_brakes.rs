//! The pilot's ground controls in the 6-DOF plant: nose-wheel steering from the rudder pedals,
//! differential braking and the tail-wheel lock, each checked by what the aircraft does
//! (heading rate, yaw acceleration, the linearized model) rather than by the formula.

use plant::surface::{Runway, Surface};
use std::path::PathBuf;

use plant::aircraft::{Aircraft, GearRole, Mount};
use plant::controls::Controls;
use plant::dynamics::{Initial, Plant};
use plant::linearize::{Trim, linearize};
use proptest::prelude::*;

fn path(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../configs/aircraft")
        .join(name)
}

fn aircraft(name: &str) -> Aircraft {
    Aircraft::load(&path(name)).unwrap_or_else(|e| panic!("{e}"))
}

/// Rolling straight along the centerline, wings level, at `speed_fps`.
fn rolling(ac: &Aircraft, speed_fps: f64) -> Plant {
    Plant::new(
        ac,
        &Initial {
            settle_pitch: false,
            ..Initial::rolling(speed_fps)
        },
        &dry(),
    )
    .unwrap()
}

fn dry() -> Runway {
    Runway::of(Surface::Dry)
}

fn steerable_index(ac: &Aircraft) -> usize {
    ac.gear
        .iter()
        .position(|g| matches!(g.mount, Mount::Steerable { .. }))
        .expect("a steerable wheel")
}

/// The aircraft with a rudder that moves the pedals but has no aerodynamic effect, so that
/// any turn comes from the nose wheel.
fn without_rudder_aero(mut ac: Aircraft) -> Aircraft {
    ac.aero.cn_dr_per_rad = 0.0;
    ac.aero.cy_dr_per_rad = 0.0;
    ac
}

/// Yaw rate after `t_s` of rolling at `speed_fps` with the rudder held at `rudder_rad`.
fn yaw_rate_after(ac: &Aircraft, speed_fps: f64, rudder_rad: f64, t_s: f64) -> (f64, f64) {
    let mut p = rolling(ac, speed_fps);
    p.set_controls(Controls {
        rudder_rad,
        ..Controls::default()
    });
    let dt = 0.001;
    for _ in 0..(t_s / dt).round() as usize {
        p.step(dt);
    }
    (p.state.omega_rps.z, p.heading_rad())
}

#[test]
fn a_right_pedal_turns_a_pedal_steered_aircraft_right_and_a_left_pedal_left() {
    for (file, speed_fps) in [("cessna_182.toml", 40.0), ("boeing_747_100.toml", 60.0)] {
        let ac = without_rudder_aero(aircraft(file));
        let full = ac.limits.rudder_max_rad;
        // Right pedal: negative rudder.
        let (r_right, psi_right) = yaw_rate_after(&ac, speed_fps, -full, 0.5);
        let (r_left, psi_left) = yaw_rate_after(&ac, speed_fps, full, 0.5);
        let (r_none, _) = yaw_rate_after(&ac, speed_fps, 0.0, 0.5);
        assert!(
            r_right > 0.0 && psi_right > 0.0,
            "{file}: {r_right} {psi_right}"
        );
        assert!(
            r_left < 0.0 && psi_left < 0.0,
            "{file}: {r_left} {psi_left}"
        );
        assert!(
            r_none.abs() < 1e-3 * r_right.abs(),
            "{file}: no pedal, no turn ({r_none})"
        );
    }
}

#[test]
fn the_rudder_s_own_yaw_and_the_nose_wheel_s_add_for_a_right_pedal() {
    // With the rudder's aerodynamics restored the pedal turns the aircraft the same way,
    // faster than the rudder alone would (the same aircraft with a tiller-only wheel).
    let ac = aircraft("cessna_182.toml");
    let mut tiller_only = ac.clone();
    let i = steerable_index(&ac);
    if let Mount::Steerable {
        rad_per_rudder_rad, ..
    } = &mut tiller_only.gear[i].mount
    {
        *rad_per_rudder_rad = 0.0;
    }
    let full = ac.limits.rudder_max_rad;
    let (r_both, _) = yaw_rate_after(&ac, 40.0, -full, 0.5);
    let (r_rudder, _) = yaw_rate_after(&tiller_only, 40.0, -full, 0.5);
    assert!(r_rudder > 0.0, "the rudder alone yaws right: {r_rudder}");
    assert!(r_both > r_rudder, "{r_both} vs {r_rudder}");
}

/// Kinematic steering (Ackermann): at a walking pace the tires barely slip, so a steady
/// turn on the steered nose wheel has its centre on the line of the main axle, at
/// `R_main = wheelbase / tan(steer)` from the middle of the main gear, and the c.g., `a`
/// ahead of that axle, runs on `R_cg = sqrt(R_main^2 + a^2)`: the yaw rate is
/// `V_cg / R_cg`. The wheelbase and `a` come from the gear stations, the steer angle is
/// the one the plant reports, so no tire, gain or pedal ratio enters the expectation; the
/// tolerance (5 %) covers the slip angles of a turn at under 0.1 g. A full right pedal must
/// also turn right (positive yaw rate) and a left one left.
#[test]
fn at_low_speed_a_steered_turn_has_the_radius_of_the_wheelbase_geometry() {
    let ac = without_rudder_aero(aircraft("cessna_182.toml"));
    let nose = &ac.gear[steerable_index(&ac)];
    let mains: Vec<f64> = ac
        .gear
        .iter()
        .filter(|g| g.role == GearRole::Main)
        .map(|g| g.xn_ft)
        .collect();
    assert!(
        mains.len() == 2 && mains[0] == mains[1],
        "one main axle: {mains:?}"
    );
    let x_main = mains[0];
    let (wheelbase, a) = (nose.xn_ft - x_main, -x_main);
    assert!(
        wheelbase > 0.0 && a > 0.0,
        "nose ahead of the c.g., mains behind"
    );
    for pedal in [-1.0, -0.5, 0.5, 1.0] {
        let mut p = rolling(&ac, 8.0);
        // Right pedal is negative rudder.
        p.set_controls(Controls {
            rudder_rad: pedal * ac.limits.rudder_max_rad,
            ..Controls::default()
        });
        for _ in 0..2000 {
            p.step(0.001);
        }
        let steer = p.nose_wheel_steer_rad();
        let r = p.state.omega_rps.z;
        let v = p.ground_velocity_fps().truncate().length();
        assert!(
            steer * pedal < 0.0 && r * pedal < 0.0,
            "pedal {pedal}: steer {steer} rad, yaw rate {r} rad/s"
        );
        let r_main = wheelbase / steer.tan().abs();
        let r_cg = r_main.hypot(a);
        let want = v / r_cg;
        println!(
            "pedal {pedal:+}: steer {:.2} deg, R_cg {r_cg:.1} ft, V {v:.2} ft/s, \
             yaw rate {r:.4} vs {want:.4} rad/s, lateral acceleration {:.3} g",
            steer.to_degrees(),
            v * v / r_cg / 32.174
        );
        assert!(
            (r.abs() - want).abs() < 0.05 * want,
            "pedal {pedal}: yaw rate {r} vs kinematic {want} rad/s"
        );
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 512, ..ProptestConfig::default() })]

    #[test]
    fn the_wheel_never_steers_past_its_limit_for_any_pedal_and_tiller(
        rudder in prop_oneof![-1e6f64..1e6, -2.0f64..2.0],
        tiller in prop_oneof![-1e6f64..1e6, -2.0f64..2.0, Just(0.0)],
        which in 0usize..2,
    ) {
        let file = ["cessna_182.toml", "boeing_747_100.toml"][which];
        let ac = aircraft(file);
        let i = steerable_index(&ac);
        let Mount::Steerable { max_rad, .. } = ac.gear[i].mount else { unreachable!() };
        let mut p = rolling(&ac, 30.0);
        p.set_controls(Controls { rudder_rad: rudder, nose_steer_rad: tiller, ..Controls::default() });
        let steer = p.wheel_outputs()[i].steer_rad;
        prop_assert!(steer.abs() <= max_rad, "{} > {}", steer, max_rad);
        prop_assert_eq!(steer, p.nose_wheel_steer_rad());
        // A right pedal alone never steers left, a left pedal never right.
        if tiller == 0.0 {
            prop_assert!(steer * rudder <= 0.0, "rudder {} steer {}", rudder, steer);
        }
    }
}

#[test]
fn a_left_brake_yaws_the_nose_left_and_full_symmetric_brake_does_not_yaw() {
    // The paper's law, whose brake is a friction ratio acting at once (under the brush law it
    // is a torque on a spinning wheel: `plant/tests/wheels.rs`).
    let ac = Aircraft::load_with(&path("cessna_182.toml"), &["tire_model=paper".to_string()])
        .unwrap_or_else(|e| panic!("{e}"));
    let left = ac.gear.iter().position(|g| g.yn_ft < 0.0).unwrap();
    let mut p = rolling(&ac, 40.0);
    let r_dot = |p: &mut Plant, brake_left: f64, brake_right: f64| {
        p.set_controls(Controls {
            brake_left,
            brake_right,
            ..Controls::default()
        });
        p.derivative(&p.state, None).omega_rps.z
    };
    let none = r_dot(&mut p, 0.0, 0.0);
    let l = r_dot(&mut p, 1.0, 0.0);
    let r = r_dot(&mut p, 0.0, 1.0);
    let both = r_dot(&mut p, 1.0, 1.0);
    assert!(l < 0.0, "left brake: nose-left yaw acceleration, got {l}");
    assert!(r > 0.0, "right brake: nose-right, got {r}");
    assert!((l + r).abs() < 1e-9 * l.abs(), "mirror images: {l} {r}");
    assert!(both.abs() < 1e-9 * l.abs(), "symmetric brake yaws: {both}");
    assert!(none.abs() < 1e-9 * l.abs(), "rolling straight: {none}");
    // Size: the extra retarding force mu_b Fz at the left wheel's arm, over Iz (I_xz = 0).
    let w = ac.gear[left].clone();
    let fz = p.wheel_outputs()[left].fz_lbf;
    let expected = -w.brake_mu_max * fz * w.yn_ft.abs() / ac.mass.izz_slug_ft2;
    assert!(
        ((l - none) - expected).abs() < 0.05 * expected.abs(),
        "{l} vs {expected} rad/s^2"
    );
}

/// The runway can push back on the tires with at most its peak coefficient times their load,
/// so full brakes on both sides slow the aircraft by at most `mu_max g` of the runway
/// (whatever the brakes' own coefficient), the air taken away so that drag adds nothing.
/// On every surface, and averaged over each 10 ms; the brakes must also slow it faster than
/// rolling alone does.
#[test]
fn full_brakes_decelerate_no_more_than_the_runway_friction_allows() {
    let mut ac = aircraft("cessna_182.toml");
    ac.aero.wing_area_ft2 = 0.0;
    ac.aero
        .set_side_parts(Vec::new())
        .expect("no parts is within the limit");
    let g = 32.174;
    for surface in Surface::ALL {
        let runway = Runway::of(surface);
        let run = |brake: f64| {
            let ic = Initial {
                settle_pitch: false,
                ..Initial::rolling(40.0)
            };
            let mut p = Plant::new(&ac, &ic, &runway).unwrap();
            p.set_controls(Controls {
                brake_left: brake,
                brake_right: brake,
                ..Controls::default()
            });
            let mut decel = Vec::new();
            for _ in 0..100 {
                let v0 = p.ground_velocity_fps().length();
                for _ in 0..10 {
                    p.step(0.001);
                }
                decel.push((v0 - p.ground_velocity_fps().length()) / 0.01);
            }
            decel
        };
        let braked = run(1.0);
        let rolling = run(0.0);
        let max = braked.iter().copied().fold(f64::MIN, f64::max);
        let bound = runway.mu_max * g;
        println!(
            "{}: full brakes up to {:.2} ft/s^2 ({:.3} g), bound mu_max g {bound:.2}",
            surface.name(),
            max,
            max / g
        );
        assert!(max <= bound, "{}: {max} > {bound} ft/s^2", surface.name());
        let mean = |d: &[f64]| d.iter().sum::<f64>() / d.len() as f64;
        assert!(
            mean(&braked) > mean(&rolling),
            "{}: brakes {} vs rolling {} ft/s^2",
            surface.name(),
            mean(&braked),
            mean(&rolling)
        );
    }
}

/// The Weick tail-wheel model with its tail wheel declared lockable (file override).
fn lockable_tail() -> Aircraft {
    let ac = Aircraft::load_with(
        &path("weick_tailwheel.toml"),
        &["gear[0].lockable=true".to_string()],
    )
    .unwrap();
    assert!(matches!(ac.gear[0].mount, Mount::Castering(c) if c.lockable));
    ac
}

/// The same aircraft with `kind = "fixed"` in place of the castering tail wheel.
fn fixed_tail() -> Aircraft {
    let mut ac = lockable_tail();
    ac.gear[0].mount = Mount::Fixed;
    ac
}

#[test]
fn a_locked_tail_wheel_linearizes_as_the_same_wheel_fixed() {
    for speed_fps in [5.0, 20.0] {
        let free = Trim::rolling(speed_fps);
        let held = Trim {
            tail_wheel_locked: true,
            ..free
        };
        let locked = linearize(&lockable_tail(), &dry(), &held).unwrap();
        let fixed = linearize(&fixed_tail(), &dry(), &free).unwrap();
        let free = linearize(&lockable_tail(), &dry(), &free).unwrap();
        for (row_l, row_f) in locked.a.iter().zip(&fixed.a) {
            for (x, y) in row_l.iter().zip(row_f) {
                assert!((x - y).abs() <= 1e-9 * y.abs().max(1e-9), "{x} vs {y}");
            }
        }
        // Not vacuous: free, the castering wheel contributes much less (paper Eq. 8).
        let (dl, df) = (locked.a[1][1], free.a[1][1]);
        assert!((dl - df).abs() > 0.5 * dl.abs(), "{dl} vs free {df}");
    }
}

#[test]
fn a_locked_tail_wheel_rolls_exactly_as_a_fixed_one_and_its_caster_state_stays_zero() {
    let ic = Initial {
        heading_rad: 10f64.to_radians(),
        settle_pitch: false,
        ..Initial::rolling(20.0)
    };
    let mut locked = Plant::new(&lockable_tail(), &ic, &dry()).unwrap();
    let mut fixed = Plant::new(&fixed_tail(), &ic, &dry()).unwrap();
    // The castering wheel starts aligned with its motion, 10 deg off the body; the lock
    // puts it straight at once.
    assert!(locked.state.caster_rad[0].abs() > 0.1);
    let lock = Controls {
        tail_wheel_locked: true,
        ..Controls::default()
    };
    locked.set_controls(lock);
    fixed.set_controls(lock);
    assert!(locked.tail_wheel_locked() && !fixed.tail_wheel_locked());
    for _ in 0..2000 {
        locked.step(0.001);
        fixed.step(0.001);
        assert_eq!(
            (locked.state.caster_rad[0], locked.state.caster_rate_rps[0]),
            (0.0, 0.0)
        );
        assert_eq!(locked.wheel_outputs()[0].steer_rad, 0.0);
    }
    assert_eq!(locked.state, fixed.state);
    // Released, the wheel casters again.
    locked.set_controls(Controls::default());
    assert!(!locked.tail_wheel_locked());
    for _ in 0..200 {
        locked.step(0.001);
    }
    assert!(locked.state.caster_rad[0] != 0.0);
}

#[test]
fn the_lock_does_nothing_to_a_caster_not_declared_lockable() {
    let ac = aircraft("weick_tailwheel.toml");
    let ic = Initial {
        heading_rad: 10f64.to_radians(),
        settle_pitch: false,
        ..Initial::rolling(20.0)
    };
    let mut a = Plant::new(&ac, &ic, &dry()).unwrap();
    let mut b = a.clone();
    a.set_controls(Controls {
        tail_wheel_locked: true,
        ..Controls::default()
    });
    assert!(!a.tail_wheel_locked());
    for _ in 0..500 {
        a.step(0.001);
        b.step(0.001);
    }
    assert_eq!(a.state, b.state);
}
