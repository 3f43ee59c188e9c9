//! Static friction: a stopped aircraft pushed by less than its static friction stays where it
//! is, one pushed by more slides, and nothing of it acts above the speed where it fades out.

use std::path::PathBuf;

use glam::{DVec2, DVec3};
use plant::aircraft::Aircraft;
use plant::contact::{STICK_OFF_FPS, stick_weight};
use plant::controls::Controls;
use plant::dynamics::{Initial, Plant};
use plant::surface::{Runway, Surface};

const DT_S: f64 = 0.001;

fn aircraft(name: &str) -> Aircraft {
    let p = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../configs/aircraft")
        .join(name);
    Aircraft::load(&p).unwrap_or_else(|e| panic!("{e}"))
}

fn standing() -> Initial {
    Initial::rolling(0.0)
}

fn braked() -> Controls {
    Controls {
        brake_left: 1.0,
        brake_right: 1.0,
        ..Controls::default()
    }
}

/// Horizontal position (runway x, y) and heading of a plant.
fn pose(p: &Plant) -> (f64, f64, f64) {
    (p.state.pos_ft.x, p.state.pos_ft.y, p.heading_rad())
}

/// A wind from the left rising over `ramp_s` and then wavering by `waver` of itself at 0.7 Hz,
/// as turbulence would, after `t_s`.
fn gusty_crosswind(w_fps: f64, waver: f64, t_s: f64) -> DVec3 {
    let ramp = (t_s / 2.0).min(1.0);
    let w = w_fps * ramp * (1.0 + waver * (std::f64::consts::TAU * 0.7 * t_s).sin());
    DVec3::new(0.0, w, 0.0)
}

#[test]
fn a_braked_aircraft_in_a_wavering_crosswind_stays_where_it_stopped() {
    // The review's case: the Cessna braked in a 20 ft/s crosswind, the push on it wavering by
    // 30 %, for 120 s. The tanh/atan regularization alone let it yaw 16.7 deg in 300 s.
    let ac = aircraft("cessna_182.toml");
    let mut p = Plant::new(&ac, &standing(), &Runway::of(Surface::Dry)).unwrap();
    p.set_controls(braked());
    let weight = ac.mass.mass_slug * 32.174;
    // Poses 80 periods of the waver apart (same push), and the farthest the elastic tread lets
    // the aircraft sway meanwhile.
    let (first, last) = (5_000, 5_000 + 114_286);
    let mut settled = None;
    let mut sway = 0.0f64;
    let mut worst_push = 0.0f64;
    for k in 0..=last {
        p.set_wind(gusty_crosswind(20.0, 0.3, k as f64 * DT_S));
        p.step(DT_S);
        if k == first {
            settled = Some(pose(&p));
        }
        if let Some((x0, y0, _)) = settled {
            sway = sway.max((p.state.pos_ft.x - x0).hypot(p.state.pos_ft.y - y0));
        }
        // The push the tires hold: the sum of their horizontal forces (the aero load at rest).
        let f: DVec2 = p
            .wheel_outputs()
            .iter()
            .map(|w| DVec2::new(w.fx_lbf, w.fy_lbf))
            .sum();
        worst_push = worst_push.max(f.length());
    }
    // The push stays well below what static friction holds (0.8 W laterally).
    assert!(
        worst_push > 0.005 * weight && worst_push < 0.1 * weight,
        "push {worst_push}"
    );
    let (x0, y0, psi0) = settled.unwrap();
    let (x1, y1, psi1) = pose(&p);
    // No drift: back where it was under the same push (the tire law alone, without the
    // static-friction bristles, drifted 0.8 ft and 6.5 deg in this test).
    let (moved, yawed) = ((x1 - x0).hypot(y1 - y0), (psi1 - psi0).to_degrees());
    eprintln!("moved {moved:e} ft, yawed {yawed:e} deg, swayed {sway:e} ft");
    assert!(moved < 1e-4, "moved {moved} ft");
    assert!(yawed.abs() < 1e-4, "yawed {yawed} deg");
    // The sway is the tread's elastic give, within its breakaway deflection.
    assert!(
        sway < plant::contact::STICK_BREAKAWAY_FT,
        "swayed {sway} ft"
    );
    assert!(p.at_rest());
}

#[test]
fn a_push_above_the_static_friction_slides_the_aircraft_at_the_sliding_limit() {
    // On a runway holding 0.01 W, a 60 ft/s crosswind (about 0.05 W of side force) slides
    // the braked Cessna downwind, and no tire force ever exceeds the peak.
    let ac = aircraft("cessna_182.toml");
    let runway = Runway {
        mu_max: 0.01,
        mu_slide: 0.008,
        ..Runway::of(Surface::Dry)
    };
    let mut p = Plant::new(&ac, &standing(), &runway).unwrap();
    p.set_controls(braked());
    for k in 0..10_000 {
        p.set_wind(gusty_crosswind(60.0, 0.0, k as f64 * DT_S));
        p.step(DT_S);
        for w in p.wheel_outputs().iter().filter(|w| w.fz_lbf > 0.0) {
            let ratio = w.fx_lbf.hypot(w.fy_lbf) / (runway.mu_max * w.fz_lbf);
            assert!(ratio <= 1.0 + 1e-9, "tire force {ratio} of the peak");
        }
    }
    let (_, y, _) = pose(&p);
    assert!(y > 5.0, "slid downwind only {y} ft");
    assert!(!p.at_rest());
}

#[test]
fn static_friction_contributes_nothing_above_its_fade_out_speed() {
    // Its weight is 0 from STICK_OFF_FPS on, and 1 down at a standstill.
    assert_eq!(stick_weight(STICK_OFF_FPS), 0.0);
    assert_eq!(stick_weight(40.0), 0.0);
    assert_eq!(stick_weight(0.0), 1.0);
    let mut last = 1.0;
    for i in 0..=150 {
        let w = stick_weight(0.01 * i as f64);
        assert!(w <= last && (0.0..=1.0).contains(&w), "not monotone at {i}");
        last = w;
    }
    // A run whose wheels all move faster than that is bit for bit the same whatever the
    // static-friction state holds: the SGS 1-34 rolling at 70 ft/s for 5 s.
    let ac = aircraft("sgs_1_34.toml");
    let ic = Initial {
        speed_fps: 70.0,
        ..standing()
    };
    let mut a = Plant::new(
        &ac,
        &Initial {
            settle_pitch: false,
            ..ic
        },
        &Runway::of(Surface::Dry),
    )
    .unwrap();
    let mut b = a.clone();
    for (i, z) in b.state.stick_ft.iter_mut().enumerate() {
        *z = DVec2::new(0.02, -0.01 * i as f64);
    }
    for _ in 0..5_000 {
        a.step(DT_S);
        b.step(DT_S);
    }
    assert_eq!(a.state.pos_ft, b.state.pos_ft);
    assert_eq!(a.state.vel_fps, b.state.vel_fps);
    assert_eq!(a.state.omega_rps, b.state.omega_rps);
    assert_eq!(a.heading_rad(), b.heading_rad());
}

#[test]
fn an_aircraft_pivoting_on_its_one_loaded_wheel_is_not_at_rest() {
    // The SGS 1-34 standing on its main wheel alone (the tail wheel just clear): at rest;
    // turning about that wheel's contact point, whose patch stays still, it is not, since
    // its other wheels move.
    let ac = aircraft("sgs_1_34.toml");
    let mut p = Plant::new(
        &ac,
        &Initial {
            settle_pitch: false,
            ..standing()
        },
        &Runway::of(Surface::Dry),
    )
    .unwrap();
    assert!(p.at_rest());
    let loaded: Vec<usize> = (0..ac.gear.len())
        .filter(|&i| p.wheel_outputs()[i].fz_lbf > 0.0)
        .collect();
    assert_eq!(
        loaded,
        vec![0],
        "the main wheel alone carries the sailplane"
    );
    let main = &ac.gear[0];
    let arm = DVec3::new(main.xn_ft, main.yn_ft, main.zn_ft);
    let omega = DVec3::new(0.0, 0.0, 0.02);
    p.state.omega_rps = omega;
    p.state.vel_fps = -omega.cross(arm);
    let out = p.wheel_outputs();
    assert!(out[0].fz_lbf > 0.0);
    assert!(!p.at_rest(), "pivoting at 1.1 deg/s about the main wheel");
}
