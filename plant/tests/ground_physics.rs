//! Ground physics of the 6-DOF plant against statics and tire mechanics: the static balance,
//! camber thrust on a banked aircraft, a castering wheel's free pivot.

use std::path::PathBuf;

use glam::DVec3;
use plant::aircraft::{Aircraft, GearKind, GearRole, Mount};
use plant::dynamics::{Initial, Plant};
use plant::surface::{Runway, Surface};
use plant::tire::TireSigns;

fn aircraft(name: &str) -> Aircraft {
    let p = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../configs/aircraft")
        .join(name);
    Aircraft::load(&p).unwrap_or_else(|e| panic!("{e}"))
}

fn at_rest(speed_fps: f64, bank_rad: f64, settle_pitch: bool) -> Initial {
    Initial {
        bank_rad,
        settle_pitch,
        ..Initial::rolling(speed_fps)
    }
}

fn dry() -> Runway {
    Runway::of(Surface::Dry)
}

#[test]
fn the_static_balance_puts_the_eq_10_share_on_the_nose_wheel() {
    for name in ["boeing_747_100.toml", "cessna_182.toml"] {
        let mut ac = aircraft(name);
        // Eq. 10 balances weight on the gear alone: the engines' idle thrust, whose line lies
        // below the c.g., would add its own pitching moment.
        ac.engines.clear();
        let plant = Plant::new(&ac, &at_rest(0.0, 0.0, true), &dry()).unwrap();
        let out = plant.wheel_outputs();
        let total: f64 = out.iter().map(|w| w.fz_lbf).sum();
        let weight = ac.mass.mass_slug * 32.174;
        assert!(
            (total - weight).abs() < 1e-6 * weight,
            "{name}: {total} vs {weight}"
        );
        let share = |role| -> f64 {
            ac.gear
                .iter()
                .zip(&out)
                .filter(|(g, _)| g.role == role)
                .map(|(_, w)| w.fz_lbf)
                .sum::<f64>()
                / total
        };
        let mean_xn = |role| -> f64 {
            let xs: Vec<f64> = ac
                .gear
                .iter()
                .filter(|g| g.role == role)
                .map(|g| g.xn_ft)
                .collect();
            xs.iter().sum::<f64>() / xs.len() as f64
        };
        let (xn, xm) = (mean_xn(GearRole::Nose), mean_xn(GearRole::Main));
        // Eq. 10: Fz_nose XN_nose + Fz_main XN_main = 0.
        let eq10 = -xm / (xn - xm);
        // The struts push along the body's Z axis: at the settled pitch theta their runway-
        // horizontal part, W tan(theta), is held by the tires' static friction a c.g. height h
        // below the c.g., a pitching moment that moves W h tan(theta) / (XN_nose - XN_main) of
        // the weight between the units (0.2 deg on the 747's soft struts: about 1 % of the
        // nose's share).
        let (_, pitch) = plant.bank_pitch_rad();
        let h = ac.gear.iter().map(|g| g.zn_ft).fold(0.0, f64::max);
        let friction_shift = h * pitch.tan().abs() / (xn - xm);
        let nose = share(GearRole::Nose);
        assert!(
            (nose - eq10).abs() < 0.002 * eq10 + 1.5 * friction_shift,
            "{name}: nose carries {:.3} %, Eq. 10 {:.3} %",
            100.0 * nose,
            100.0 * eq10
        );
        // The pitching moment of the gear about the c.g. is nil (statics, any attitude).
        let d = plant.derivative(&plant.state, None);
        assert!(
            d.omega_rps.y.abs() < 1e-9,
            "{name}: q_dot {}",
            d.omega_rps.y
        );
    }
}

#[test]
fn camber_thrust_pushes_a_banked_rolling_aircraft_toward_its_lean() {
    let ac = aircraft("cessna_182.toml");
    for (bank_deg, sign) in [(3.0f64, 1.0), (-3.0, -1.0)] {
        for (signs, expect) in [(TireSigns::Physical, sign), (TireSigns::PaperEq5, -sign)] {
            let mut a = ac.clone();
            a.tire_signs = signs;
            let plant =
                Plant::new(&a, &at_rest(30.0, bank_deg.to_radians(), false), &dry()).unwrap();
            let loaded: Vec<_> = plant
                .wheel_outputs()
                .into_iter()
                .take(a.gear.len())
                .filter(|w| w.fz_lbf > 0.0)
                .collect();
            assert!(!loaded.is_empty());
            for w in loaded {
                assert!(w.slip_rad.abs() < 1e-12, "rolling straight, no slip");
                assert_eq!(
                    w.fy_lbf.signum(),
                    expect,
                    "{signs:?} bank {bank_deg}: fy {}",
                    w.fy_lbf
                );
            }
        }
    }
}

/// The Weick tricycle and the slot of its castering nose wheel.
fn weick_tricycle_and_its_caster() -> (Aircraft, usize) {
    let ac = aircraft("weick_tricycle.toml");
    let nose = ac
        .gear
        .iter()
        .position(|g| matches!(g.mount, Mount::Castering(_)))
        .expect("a castering wheel");
    (ac, nose)
}

#[test]
fn a_castering_wheel_passes_no_aligning_moment_to_the_airframe() {
    // The Weick tricycle's nose wheel casters: turn it 5 deg off its motion so that it slips,
    // then give it a large aligning-torque slope. A free pivot passes only the force, so the
    // airframe's yaw acceleration must not change; the same wheel fixed in yaw must feel it.
    let (ac, nose) = weick_tricycle_and_its_caster();
    let yaw_accel = |n_alpha: f64, kind: GearKind| -> f64 {
        let mut a = ac.clone();
        a.gear[nose].n_alpha_ft_per_rad = n_alpha;
        if kind == GearKind::Fixed {
            a.gear[nose].mount = Mount::Fixed;
        }
        let plant = Plant::new(&a, &at_rest(20.0, 0.0, true), &dry()).unwrap();
        let mut x = plant.state;
        x.vel_fps += DVec3::new(0.0, 1.0, 0.0);
        x.caster_rad[nose] = 5f64.to_radians();
        plant.derivative(&x, None).omega_rps.z
    };
    assert_eq!(
        yaw_accel(0.0, GearKind::Castering),
        yaw_accel(2.0, GearKind::Castering)
    );
    assert!((yaw_accel(0.0, GearKind::Fixed) - yaw_accel(2.0, GearKind::Fixed)).abs() > 1e-3);
}

#[test]
fn a_caster_pinned_on_its_stop_acts_as_a_wheel_fixed_at_the_stop_angle() {
    // The Weick tricycle launched 5 deg off its track, its nose caster's stop at 2 deg: the
    // wheel sits on the stop, slipping about 3 deg. It then loads the airframe exactly as the
    // same wheel steered to -2 deg and held there, aligning moment included; off the stop (a
    // 30 deg stop, the wheel free) the aligning moment does not pass.
    let (ac, nose) = weick_tricycle_and_its_caster();
    let stop_rad = 2f64.to_radians();
    let ic = Initial {
        heading_rad: 5f64.to_radians(),
        ..at_rest(20.0, 0.0, false)
    };
    let loads = |n_alpha: f64, pinned: bool| {
        let mut a = ac.clone();
        a.gear[nose].n_alpha_ft_per_rad = n_alpha;
        let Mount::Castering(mut c) = a.gear[nose].mount else {
            unreachable!()
        };
        c.stop_rad = if pinned { stop_rad } else { 30f64.to_radians() };
        a.gear[nose].mount = Mount::Castering(c);
        let mut p = Plant::new(&a, &ic, &dry()).unwrap();
        let angle = p.state.caster_rad[nose];
        // Free, the wheel is put at the same -2 deg, off its motion but not on a stop.
        p.state.caster_rad[nose] = -stop_rad;
        (p.derivative(&p.state, None), p.wheel_outputs()[nose], angle)
    };
    let steered = |n_alpha: f64| {
        let mut a = ac.clone();
        a.gear[nose].n_alpha_ft_per_rad = n_alpha;
        a.gear[nose].mount = Mount::Steerable {
            max_rad: 1.0,
            rad_per_rudder_rad: 0.0,
        };
        a.limits.nose_steer_max_rad = 1.0;
        let mut p = Plant::new(&a, &ic, &dry()).unwrap();
        p.set_controls(plant::controls::Controls {
            nose_steer_rad: -stop_rad,
            ..Default::default()
        });
        (p.derivative(&p.state, None), p.wheel_outputs()[nose])
    };
    for n_alpha in [0.0, 0.5] {
        let (d, w, angle) = loads(n_alpha, true);
        assert_eq!(angle, -stop_rad, "on its stop");
        assert!(
            w.slip_rad.abs() > 2f64.to_radians(),
            "slipping: {}",
            w.slip_rad
        );
        let (ds, ws) = steered(n_alpha);
        assert!(
            (w.fy_lbf - ws.fy_lbf).abs() < 1e-9 * ws.fy_lbf.abs(),
            "{w:?} {ws:?}"
        );
        let (r, rs) = (d.omega_rps.z, ds.omega_rps.z);
        assert!(
            (r - rs).abs() < 1e-9 * rs.abs(),
            "n_alpha {n_alpha}: {r} vs {rs}"
        );
    }
    // The moment passes on the stop (the yaw acceleration changes with n_alpha) ...
    assert!((loads(0.0, true).0.omega_rps.z - loads(0.5, true).0.omega_rps.z).abs() > 1e-3);
    // ... but not through the free pivot, slipping as much.
    let (free, w, _) = loads(0.0, false);
    assert!(w.slip_rad.abs() > 2f64.to_radians());
    assert_eq!(free.omega_rps.z, loads(0.5, false).0.omega_rps.z);
}
