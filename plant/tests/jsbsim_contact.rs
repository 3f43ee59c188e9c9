//! `tire_model = "jsbsim"`: FGLGear's contact in the plant, checked against criteria of its
//! own (bounds, moment balance, the linearized plant), not against the law's formulas.

use std::path::{Path, PathBuf};

use glam::DVec3;
use plant::aircraft::{Aircraft, GearRole, Mount, TireLaw};
use plant::controls::Controls;
use plant::dynamics::{Initial, Plant};
use plant::jsbsim::{DampingLaw, magic_formula};
use plant::linear::rollout_model_with_loads;
use plant::linearize::{Trim, linearize};
use plant::surface::{Runway, Surface};

const DT_S: f64 = 0.001;

fn path(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../configs/aircraft")
        .join(name)
}

fn c182() -> Aircraft {
    Aircraft::load(&path("cessna_182_jsbsim.toml")).unwrap_or_else(|e| panic!("{e}"))
}

fn text() -> String {
    std::fs::read_to_string(path("cessna_182_jsbsim.toml")).unwrap()
}

fn err_of(text: &str) -> String {
    Aircraft::from_toml_str(Path::new("bad.toml"), text)
        .expect_err("must be refused")
        .to_string()
}

fn rolling(speed_fps: f64) -> Initial {
    Initial::rolling(speed_fps)
}

#[test]
fn the_jsbsim_file_loads_with_the_law_and_its_linear_equivalents() {
    let ac = c182();
    assert_eq!(ac.tire_model, TireLaw::Jsbsim);
    assert_eq!(ac.gear.len(), 6);
    let nose = &ac.gear[0];
    assert!(matches!(nose.mount, Mount::Steerable { .. }));
    assert!(matches!(ac.gear[1].mount, Mount::Aligned));
    let j = nose.jsbsim.unwrap();
    assert_eq!(j.damping.law, DampingLaw::Linear);
    assert_eq!((nose.n_alpha_ft_per_rad, nose.y_gamma_per_rad), (0.0, 0.0));
    assert_eq!(nose.mu, 0.02);
    for f in std::fs::read_dir(path("")).unwrap() {
        let p = f.unwrap().path();
        let ac = Aircraft::load(&p).unwrap_or_else(|e| panic!("{e}"));
        // The law the file names, read by a plain TOML parse, not the loader.
        let name = p.file_name().unwrap().to_string_lossy().to_string();
        let doc: toml::Table = std::fs::read_to_string(&p).unwrap().parse().unwrap();
        let want = match doc["tire_model"].as_str() {
            Some("jsbsim") => TireLaw::Jsbsim,
            Some("paper") => TireLaw::Paper,
            Some("brush") => TireLaw::Brush,
            other => panic!("{name}: tire_model {other:?}"),
        };
        assert_eq!(ac.tire_model, want, "{name}");
    }
}

#[test]
fn the_loader_names_file_key_and_range_for_every_misfit() {
    let t = text();
    let cases: Vec<(String, &[&str])> = vec![
        (
            t.replace("\ntire_model = \"jsbsim\"\n", "\n"),
            &["bad.toml", "`tire_model`", "missing", "paper, brush, jsbsim"],
        ),
        (
            t.replace("\ntire_model = \"jsbsim\"", "\ntire_model = \"pacejka\""),
            &["bad.toml", "`tire_model`", "paper, brush, jsbsim", "pacejka"],
        ),
        (
            t.replace(
                "\ntire_model = \"jsbsim\"",
                "\ntire_model = \"jsbsim\"\ntire_signs = \"physical\"",
            ),
            &["bad.toml", "`tire_signs`", "not allowed with tire_model = \"jsbsim\""],
        ),
        (
            t.replacen("brake_group = \"none\"", "brake_group = \"none\"\nmu = 0.02", 1),
            &["bad.toml", "`gear[0].mu`", "not allowed with tire_model = \"jsbsim\""],
        ),
        (
            t.replacen(
                "strut_rebound_damping_lbf_s_per_ft = 600.0",
                "strut_rebound_damping_lbf_s_per_ft = 600.0\nstrut_rebound_damping_lbf_s2_per_ft2 = 5.0",
                1,
            ),
            &["bad.toml", "gear[0].strut_rebound_damping_lbf_s2_per_ft2", "exactly one"],
        ),
        (
            t.replacen("strut_damping_lbf_s_per_ft = 600.0", "", 1),
            &["bad.toml", "gear[0].strut_damping_lbf_s_per_ft", "missing", "[0, 1000000000]"],
        ),
        (
            t.replacen("steer_max_deg = 10.0", "steer_max_deg = 360.0", 1),
            &["bad.toml", "gear[0].steer_max_deg", "(0, 360)", "360"],
        ),
        (
            t.replacen("steer_max_deg = 10.0", "steer_max_deg = 400.0", 1),
            &["bad.toml", "gear[0].steer_max_deg", "[0, 360]", "400"],
        ),
        (
            t.replacen("steer_max_deg = 10.0", "", 1),
            &["bad.toml", "gear[0].steer_max_deg", "missing"],
        ),
        (
            t.replacen(
                "brake_group = \"left\"",
                "brake_group = \"left\"\nsteer_max_deg = 5.0",
                1,
            ),
            &["bad.toml", "gear[1].steer_max_deg", "not allowed for kind = \"castering\""],
        ),
        (
            t.replacen("static_friction = 0.8", "static_friction = 10.5", 1),
            &["bad.toml", "gear[0].static_friction", "[0, 10]"],
        ),
        (
            t.replacen("brake_group = \"left\"", "brake_group = \"nose\"", 1),
            &["bad.toml", "gear[1].brake_group", "left, right, center, none"],
        ),
    ];
    for (bad, wants) in &cases {
        let e = err_of(bad);
        for w in *wants {
            assert!(e.contains(w), "{e:?} lacks {w:?}");
        }
    }
    // FGLGear's frictions in no order (JSBSim's A320 has a dynamic friction above its static,
    // its wrightFlyer1903 skids too): they load, and a rolling friction above the static one
    // is braked toward the static (FGLGear.cpp:590-593).
    let ac = Aircraft::from_toml_str(
        Path::new("order.toml"),
        &t.replacen("rolling_friction = 0.02", "rolling_friction = 0.9", 1)
            .replacen("dynamic_friction = 0.5", "dynamic_friction = 0.95", 1),
    )
    .unwrap_or_else(|e| panic!("{e}"));
    let j = ac.gear[0].jsbsim.expect("a jsbsim unit");
    assert_eq!((j.rolling_friction, j.dynamic_friction), (0.9, 0.95));
    assert!(fglgear_brake_coeff(&j, 1.0) < fglgear_brake_coeff(&j, 0.0));
    // A paper file with a JSBSim key, and a paper file without its tire_model.
    let paper = std::fs::read_to_string(path("sgs_1_34.toml")).unwrap();
    let e = err_of(&paper.replacen("[[gear]]\n", "[[gear]]\nstatic_friction = 0.8\n", 1));
    assert!(
        e.contains("gear[0].static_friction")
            && e.contains("not allowed with tire_model = \"paper\""),
        "{e}"
    );
    let e = err_of(&paper.replace("tire_model = \"paper\"\n", ""));
    assert!(e.contains("`tire_model`") && e.contains("missing"), "{e}");
}

/// The bounds FGLGear's multipliers have (FGLGear.cpp:730-735), for a unit's output `w` at
/// brake `brake` on `runway`: (roll, side at speed, side at rest), lbf.
fn box_of(
    g: &plant::aircraft::Gear,
    fz: f64,
    slip_rad: f64,
    brake: f64,
    rw: &Runway,
) -> (f64, f64, f64) {
    let j = g.jsbsim.unwrap();
    let sff = rw.mu_max / 0.8;
    let b = match j.brake_group {
        plant::jsbsim::BrakeGroup::None => 0.0,
        _ => brake,
    };
    let roll = j.rolling_friction + b * sff * (j.static_friction - j.rolling_friction);
    let side_speed = (magic_formula(slip_rad.to_degrees(), j.static_friction) * sff).abs();
    (roll * fz, side_speed * fz, sff * j.static_friction * fz)
}

#[test]
fn no_force_leaves_its_box_in_a_steered_braked_rollout_to_rest() {
    for surface in [Surface::Dry, Surface::Wet, Surface::Ice] {
        let ac = c182();
        let rw = Runway::of(surface);
        let mut p = Plant::new(&ac, &rolling(80.0), &rw).unwrap();
        let (mut at_speed, mut worst_side) = (0usize, 0.0f64);
        for tick in 0..60_000 {
            let t = tick as f64 * DT_S;
            // A right pedal pulse, then full brakes (JSBSim's c182 casters its mains, so only the
            // nose corners: a longer pulse ground-loops it).
            let rudder = if (1.0..1.5).contains(&t) { -0.1 } else { 0.0 };
            let brake = if t >= 4.0 { 1.0 } else { 0.0 };
            p.set_controls(Controls {
                rudder_rad: rudder,
                brake_left: brake,
                brake_right: brake,
                ..Controls::default()
            });
            p.step(DT_S);
            let speed = p.ground_velocity_fps().truncate().length();
            let w = p.wheel_outputs();
            for (i, g) in ac.gear.iter().enumerate() {
                let o = w[i];
                if o.fz_lbf <= 0.0 {
                    continue;
                }
                let (roll, side_speed, side_rest) = box_of(g, o.fz_lbf, o.slip_rad, brake, &rw);
                let tol = 1e-9 * o.fz_lbf;
                assert!(
                    o.fx_lbf.abs() <= roll + tol,
                    "{surface:?} t {t}: {} roll {o:?} > {roll}",
                    g.name
                );
                assert!(
                    o.fy_lbf.abs() <= side_rest + tol,
                    "{surface:?} t {t}: {} side {o:?}",
                    g.name
                );
                if speed > 10.0 && g.role != GearRole::Wingtip {
                    at_speed += 1;
                    assert!(
                        o.fy_lbf.abs() <= side_speed + tol,
                        "{surface:?} t {t}: {} side {o:?} > {side_speed}",
                        g.name
                    );
                    worst_side = worst_side.max(o.fy_lbf.abs() / side_rest);
                    // At speed the roll force is its bound, against the motion (while the
                    // wheel rolls: the braked c182 spins out, and a tire sliding sideways has
                    // almost no rolling speed).
                    assert!(
                        o.slip_rad.abs() > 1.0 || (o.fx_lbf + roll).abs() < 1e-3 * o.fz_lbf,
                        "{surface:?} t {t}: {} {o:?}",
                        g.name
                    );
                }
            }
            if p.at_rest() {
                break;
            }
        }
        assert!(at_speed > 1000, "{surface:?}: ran at speed");
        assert!(
            worst_side > 0.05,
            "{surface:?}: the step loaded the nose tire ({worst_side})"
        );
        assert!(
            p.ground_velocity_fps().length() < 1.0,
            "{surface:?}: braked to rest"
        );
    }
}

/// FGLGear's `BrakeFCoeff` at brake position `b` on a dry runway (FGLGear.cpp:590-593):
/// `rolling + b (static - rolling)`.
fn fglgear_brake_coeff(j: &plant::jsbsim::JsbsimContact, b: f64) -> f64 {
    j.rolling_friction + b * (j.static_friction - j.rolling_friction)
}

#[test]
fn a_center_group_unit_is_braked_by_the_center_brake_not_the_pedals() {
    // JSBSim's c182 with its nose wheel in the CENTER brake group: FGLGear reads
    // `BrakePos[bgCenter]`, which only FGFCS::SetCBrake (`fcs/center-brake-cmd-norm`) writes.
    let t = text().replacen("brake_group = \"none\"", "brake_group = \"center\"", 1);
    let ac =
        Aircraft::from_toml_str(Path::new("center.toml"), &t).unwrap_or_else(|e| panic!("{e}"));
    let nose = ac.gear[0].jsbsim.unwrap();
    let main = ac.gear[1].jsbsim.unwrap();
    assert_eq!(nose.brake_group, plant::jsbsim::BrakeGroup::Center);
    // Each unit's roll force over its load, 0.2 s into a straight roll at 60 ft/s (fast enough
    // that the roll force is its bound: tanh(60 / 0.5) = 1).
    let roll_coeffs = |c: Controls| -> (f64, f64, f64) {
        let mut p = Plant::new(&ac, &rolling(60.0), &Runway::of(Surface::Dry)).unwrap();
        p.set_controls(c);
        for _ in 0..200 {
            p.step(DT_S);
        }
        let w = p.wheel_outputs();
        assert!(w[..3].iter().all(|o| o.fz_lbf > 100.0), "{w:?}");
        let k = |i: usize| -w[i].fx_lbf / w[i].fz_lbf;
        (k(0), k(1), k(2))
    };
    let tol = 1e-6;
    let close = |got: f64, want: f64, what: &str| {
        assert!((got - want).abs() < tol, "{what}: {got} vs {want}");
    };
    // Full pedals: the mains brake to their static friction, the nose only rolls.
    let (n, l, r) = roll_coeffs(Controls {
        brake_left: 1.0,
        brake_right: 1.0,
        ..Controls::default()
    });
    close(n, fglgear_brake_coeff(&nose, 0.0), "nose, pedals");
    close(l, fglgear_brake_coeff(&main, 1.0), "left main, pedals");
    close(r, fglgear_brake_coeff(&main, 1.0), "right main, pedals");
    // The center brake at 0.6: the nose brakes by FGLGear's coefficient, the mains only roll.
    let (n, l, r) = roll_coeffs(Controls {
        brake_center: 0.6,
        ..Controls::default()
    });
    close(n, fglgear_brake_coeff(&nose, 0.6), "nose, center brake");
    assert!(n > 0.4, "the center brake acts: {n}");
    close(
        l,
        fglgear_brake_coeff(&main, 0.0),
        "left main, center brake",
    );
    close(
        r,
        fglgear_brake_coeff(&main, 0.0),
        "right main, center brake",
    );
    // Past its range it is clamped like the pedals: 3 brakes as 1.
    let (c, clamped) = ac.limits.clamp(&Controls {
        brake_center: 3.0,
        ..Controls::default()
    });
    assert_eq!(
        (c.brake_center, clamped.names().collect::<Vec<_>>()),
        (1.0, vec!["brake_center"])
    );
    let (n, _, _) = roll_coeffs(c);
    close(
        n,
        fglgear_brake_coeff(&nose, 1.0),
        "nose, full center brake",
    );
}

#[test]
fn a_castered_wheel_carries_no_side_force() {
    // Launched yawed 3 deg to its track at 60 ft/s: the fixed-in-yaw nose tire slips 3 deg
    // and pushes, the castered mains align with their motion and do not.
    let ac = c182();
    let ic = Initial {
        heading_rad: 3f64.to_radians(),
        ..rolling(60.0)
    };
    let mut p = Plant::new(&ac, &ic, &Runway::of(Surface::Dry)).unwrap();
    for tick in 0..300 {
        p.step(DT_S);
        let w = p.wheel_outputs();
        assert!(
            w[0].fy_lbf.abs() > 0.2 * w[0].fz_lbf,
            "tick {tick}: nose {:?}",
            w[0]
        );
        for o in &w[1..3] {
            assert!(o.fz_lbf > 0.0);
            // Not exactly zero: as in FGLGear (FGLGear.cpp:474-475 against :463) the wheel
            // aligns with its velocity in the body's x-y plane, the slip is taken in the
            // ground plane, so the body's pitch (0.8 deg) and its bank and roll rate as the
            // nose pushes leave a slip of a few 1e-5 rad: under 1 % of the nose's side force
            // per unit load.
            let nose = w[0].fy_lbf.abs() / w[0].fz_lbf;
            assert!(o.slip_rad.abs() < 1e-4, "tick {tick}: {o:?}");
            assert!(
                o.fy_lbf.abs() < 0.01 * nose * o.fz_lbf,
                "tick {tick}: {o:?}"
            );
            // Turned with its motion: left of the nose, as the track is.
            assert!(
                (o.steer_rad + 3f64.to_radians()).abs() < 1f64.to_radians(),
                "{o:?}"
            );
        }
    }
}

#[test]
fn the_static_loads_are_the_moment_balance_of_the_gear_stations() {
    let ac = c182();
    let mut p = Plant::new(&ac, &rolling(0.0), &Runway::of(Surface::Dry)).unwrap();
    for _ in 0..3000 {
        p.step(DT_S);
    }
    let w = p.wheel_outputs();
    let weight = ac.mass.mass_slug * plant::units::G_FPS2;
    // Moment balance about the c.g. of vertical loads at the contact points' horizontal
    // distances ahead of it (along the runway, at the settled pitch):
    // F_nose + F_main = W, F_nose a_nose + F_main a_main = 0.
    let (_, pitch) = p.bank_pitch_rad();
    let arm = |i: usize| {
        let g = &ac.gear[i];
        // The tire's contact point has moved up its strut (body z) by its compression, to
        // z' below the c.g.; nose-up pitch theta swings a point below the c.g. forward, so its
        // distance ahead of the c.g. along the runway is x cos(theta) + z' sin(theta).
        let j = g.jsbsim.unwrap();
        let compress = w[i].fz_lbf * pitch.cos() / j.spring_lbf_per_ft;
        g.xn_ft * pitch.cos() + (g.zn_ft - compress) * pitch.sin()
    };
    let (a_n, a_m) = (arm(0), arm(1));
    let f_nose = weight * (-a_m) / (a_n - a_m);
    let f_main = (weight - f_nose) / 2.0;
    assert!(
        (w[0].fz_lbf - f_nose).abs() < 1e-3 * weight,
        "nose {} vs {f_nose}",
        w[0].fz_lbf
    );
    for i in [1, 2] {
        assert!(
            (w[i].fz_lbf - f_main).abs() < 1e-3 * weight,
            "main {} vs {f_main}",
            w[i].fz_lbf
        );
    }
    // Nothing else touches: the tail and the tips are off the ground.
    assert!(w[3..6].iter().all(|o| o.fz_lbf == 0.0));
    // The pitch matters: the stations alone (xn 3.98 and -1.43 ft) would give the nose 767
    // lbf, 4 % less; the settled nose-down pitch moves the contact points, 4.3 ft below the
    // c.g., aft.
    assert!(pitch < 0.0 && (w[0].fz_lbf - 767.4).abs() > 0.03 * 767.4);
}

/// Drops the aircraft 0.5 ft onto its gear with the struts' compression and rebound damping
/// set to the given fractions of the file's; returns the c.g.'s lowest height on the first
/// stroke down (ft, z down) and its fastest rise after it (ft/s).
fn drop(compression: f64, rebound: f64) -> (f64, f64) {
    let mut ac = c182();
    for g in &mut ac.gear {
        let j = g.jsbsim.as_mut().unwrap();
        j.damping.coeff *= compression;
        j.rebound.coeff *= rebound;
    }
    let mut p = Plant::new(&ac, &rolling(0.0), &Runway::of(Surface::Dry)).unwrap();
    p.state.pos_ft.z -= 0.5;
    let (mut lowest, mut rise, mut bottomed) = (f64::NEG_INFINITY, 0.0f64, false);
    for _ in 0..3000 {
        p.step(DT_S);
        let sink = p.ground_velocity_fps().z;
        if !bottomed {
            lowest = lowest.max(p.state.pos_ft.z);
            bottomed = lowest > -4.4 && sink < 0.0;
        } else {
            rise = rise.max(-sink);
        }
    }
    (lowest, rise)
}

#[test]
fn a_drop_shows_compression_and_rebound_damping_act_on_their_own_stroke() {
    // A tenth of the file's damping, so that the aircraft bounces.
    let base = drop(0.1, 0.1);
    // Four times the rebound damping: the same stroke down, a slower rise.
    let stiff_rebound = drop(0.1, 0.4);
    assert!(
        (stiff_rebound.0 - base.0).abs() < 2e-3,
        "{stiff_rebound:?} vs {base:?}"
    );
    assert!(
        stiff_rebound.1 < 0.7 * base.1,
        "{stiff_rebound:?} vs {base:?}"
    );
    // Four times the compression damping: a shorter stroke down, and from it a rise much
    // like the base's (the rebound damping is the same).
    let stiff_compression = drop(0.4, 0.1);
    assert!(
        stiff_compression.0 < base.0 - 0.02,
        "{stiff_compression:?} vs {base:?}"
    );
}

#[test]
fn the_linear_models_magic_formula_slope_is_the_linearized_plants() {
    // Lateral aerodynamics off, so that the A matrix is the tires' alone.
    let mut ac = c182();
    let a = &mut ac.aero;
    a.cy_beta_per_rad = 0.0;
    a.cy_r_per_rad = 0.0;
    a.cn_beta_per_rad = 0.0;
    a.cn_r_per_rad = 0.0;
    a.set_side_parts(Vec::new())
        .expect("no parts is within the limit");
    for u in [20.0, 40.0, 60.0] {
        let lin = linearize(
            &ac,
            &Runway::of(Surface::Dry),
            &Trim {
                settle_pitch: true,
                ..Trim::rolling(u)
            },
        )
        .unwrap();
        let ana = rollout_model_with_loads(&ac, u, &lin.wheel_loads_lbf).unwrap();
        // Yv and Nv: sums of -y_alpha Fz/(m U) (nose) and -mu Fz/(m U) (castered mains).
        for (r, c) in [(0, 0), (1, 0)] {
            let (n, m) = (lin.a[r][c], ana.a[r][c]);
            assert!(
                (n - m).abs() < 0.01 * m.abs(),
                "U {u}: a[{r}][{c}] plant {n} vs model {m}"
            );
        }
        // The nose's own share, y_alpha = D C B 180/pi per rad, recovered from the plant.
        let nose_fz = lin.wheel_loads_lbf[0];
        let mains: f64 = lin.wheel_loads_lbf[1..3].iter().sum();
        let m_u = ac.mass.mass_slug * u;
        let y_alpha = -(lin.a[0][0] * m_u + 0.02 * mains) / nose_fz;
        let want = 0.8 * 2.8 * 0.06 * 180.0 / std::f64::consts::PI;
        assert!(
            (y_alpha - want).abs() < 0.01 * want,
            "U {u}: {y_alpha} vs {want}"
        );
    }
}

#[test]
fn a_dry_runway_is_jsbsims_default_ground() {
    let dry = Runway::of(Surface::Dry);
    assert_eq!(dry.static_f_factor(), 1.0);
    assert_eq!(dry.rolling_f_factor(), 1.0);
    let wet = Runway::of(Surface::Wet);
    assert!((wet.static_f_factor() - 0.5 / 0.8).abs() < 1e-15);
    let _ = DVec3::ZERO;
}

/// A tricycle with a tail-strike wheel (JSBSim's c182 declares its tail skid as a BOGEY): the
/// balanced split rests the aircraft on the wheel group that holds it up, the c.g. between it
/// and the mains with the other group clear of the ground: the nose wheel, the tail wheel
/// carrying nothing, the loads balancing the weight's pitching moment about the c.g. (sum F XN
/// = 0). With the mains moved ahead of the c.g. it sits back on the tail wheel; with the tail
/// wheel hung below the line through the mains and the nose wheel it can rest on neither.
#[test]
fn with_nose_and_tail_wheels_the_balanced_split_rests_on_the_one_that_holds_it_up() {
    use plant::linear::{LoadSplit, wheel_loads};
    let ac = c182();
    let of = |ac: &Aircraft, role| -> Vec<usize> {
        (0..ac.gear.len())
            .filter(|&i| ac.gear[i].role == role && ac.gear[i].mount != Mount::Skid)
            .collect()
    };
    let (nose, tail) = (of(&ac, GearRole::Nose), of(&ac, GearRole::Tail));
    let mains: Vec<usize> = ac.main_gear().collect();
    assert!(
        !nose.is_empty() && !tail.is_empty(),
        "the test needs both groups"
    );
    let check = |ac: &Aircraft, resting: &[usize], idle: &[usize]| {
        let loads = wheel_loads(ac, 60.0, LoadSplit::Balanced).unwrap_or_else(|e| panic!("{e}"));
        let total: f64 = loads.iter().sum();
        let moment: f64 = loads.iter().zip(&ac.gear).map(|(f, g)| f * g.xn_ft).sum();
        assert!(
            moment.abs() < 1e-9 * total,
            "pitching moment {moment} of {total} lbf"
        );
        assert!(
            resting.iter().all(|&i| loads[i] > 0.01 * total),
            "{loads:?}"
        );
        assert!(idle.iter().all(|&i| loads[i] == 0.0), "{loads:?}");
    };
    check(&ac, &nose, &tail);
    let mut back = ac.clone();
    for &i in &mains {
        back.gear[i].xn_ft = 1.0;
    }
    check(&back, &tail, &nose);
    let mut hung = ac.clone();
    for &i in &tail {
        hung.gear[i].zn_ft += 3.0;
    }
    assert!(wheel_loads(&hung, 60.0, LoadSplit::Balanced).is_err());
}
