//! The optional aero tables (`[aero.sideslip]`, `[aero.alpha]`) against criteria of their own:
//! a table sampled from the analytic terms reproduces the table-free loads within the linear
//! interpolation's error bound `|f''| h^2 / 8`; odd and even symmetry in sideslip; continuity
//! at the last breakpoint, broadside and dead astern; tail-first flow reading the mirror; a
//! drag increment against hand-worked numbers; the linearized plant against the linear model;
//! the c172x's crosswind deceleration against the drag impulse worked out from the run's own
//! sideslip; and the loader's checks and round trip.

use std::f64::consts::PI;
use std::path::{Path, PathBuf};

use glam::DVec3;
use plant::aero::{self, AeroLoads};
use plant::aircraft::{Aircraft, AircraftFile, AlphaTable, SideslipTable};
use plant::controls::Controls;
use plant::dynamics::{Initial, Plant};
use plant::linear::{Root, rollout_model_with_loads};
use plant::linearize::{Trim, linearize};
use plant::surface::{Runway, Surface};
use plant::units::RHO_SL_SLUG_PER_FT3;

fn path(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../configs/aircraft")
        .join(name)
}

/// A shipped aircraft without its own aero tables and reference-point offset (the JSBSim
/// imports carry both): the table-free aircraft the tests build their tables on.
fn aircraft(name: &str) -> Aircraft {
    Aircraft::from_toml_str(Path::new(name), &table_free_text(name))
        .unwrap_or_else(|e| panic!("{e}"))
}

/// A shipped aircraft file's text without its `[aero.sideslip]` and `[aero.alpha]` tables and
/// its `ref_yn_ft`.
fn table_free_text(name: &str) -> String {
    let text = std::fs::read_to_string(path(name)).unwrap();
    let mut out = String::new();
    let mut skipping = false;
    for line in text.lines() {
        let t = line.trim_start();
        if t.starts_with('[') {
            skipping = t.starts_with("[aero.sideslip]") || t.starts_with("[aero.alpha]");
        }
        if skipping || t.starts_with("ref_yn_ft") {
            continue;
        }
        out.push_str(line);
        out.push('\n');
    }
    out
}

/// Air velocity at `speed` with wind-axis angles `alpha` and `beta` (rad).
fn air(speed: f64, alpha: f64, beta: f64) -> DVec3 {
    speed
        * DVec3::new(
            alpha.cos() * beta.cos(),
            beta.sin(),
            alpha.sin() * beta.cos(),
        )
}

fn loads(ac: &Aircraft, v_air: DVec3) -> AeroLoads {
    aero::loads(ac, v_air, DVec3::ZERO, &Controls::default())
}

/// `n + 1` breakpoints from `a` to `b`, deg.
fn grid(a: f64, b: f64, n: usize) -> Vec<f64> {
    (0..=n).map(|i| a + (b - a) * i as f64 / n as f64).collect()
}

/// The lifting term `C sin(b) cos(b)` sampled at `deg` (b >= 0).
fn lifting(c: f64, deg: &[f64]) -> Vec<f64> {
    deg.iter()
        .map(|d| c * d.to_radians().sin() * d.to_radians().cos())
        .collect()
}

/// The aircraft with a sideslip table sampled every `h_deg` up to `end_deg` from its own
/// lifting terms (and a zero drag increment), and an alpha table sampled every `h_deg` over
/// +/-20 deg from its own linear lift, polar and pitching moment.
fn sampled(ac: &Aircraft, h_deg: f64, end_deg: f64) -> Aircraft {
    let a = &ac.aero;
    let beta = grid(0.0, end_deg, (end_deg / h_deg).round() as usize);
    let side = SideslipTable::new(
        beta.clone(),
        Some(vec![0.0; beta.len()]),
        Some(lifting(a.cy_beta_per_rad, &beta)),
        Some(lifting(a.cn_beta_per_rad, &beta)),
        Some(lifting(a.croll_beta_per_rad, &beta)),
    );
    let alpha = grid(-20.0, 20.0, (40.0 / h_deg).round() as usize);
    let cl: Vec<f64> = alpha
        .iter()
        .map(|d| a.cl + a.cl_alpha_per_rad * d.to_radians())
        .collect();
    let cd = cl.iter().map(|c| a.cd0 + a.cd_k * c * c).collect();
    let cm = alpha
        .iter()
        .map(|d| a.cm0 + a.cm_alpha_per_rad * d.to_radians())
        .collect();
    let mut out = ac.clone();
    out.aero.set_sideslip(Some(side)).unwrap();
    out.aero
        .set_alpha(Some(AlphaTable::new(alpha, Some(cl), Some(cd), Some(cm))))
        .unwrap();
    out
}

#[test]
fn a_table_sampled_from_the_analytic_terms_gives_the_table_free_loads_within_the_interpolation_bound()
 {
    let h_deg: f64 = 0.5;
    let h = h_deg.to_radians();
    for name in [
        "jsbsim_c172x.toml",
        "cessna_182.toml",
        "boeing_747_100.toml",
        "sgs_1_34.toml",
    ] {
        let ac = aircraft(name);
        let a = &ac.aero;
        // Up to 60 deg the table, beyond it the lifting shape scaled to meet it (exact for a
        // table of the lifting term itself).
        let tab = sampled(&ac, h_deg, 60.0);
        let speed = 80.0;
        let (s, b) = (a.wing_area_ft2, a.span_ft);
        // |f''| of C sin(b) cos(b) = C sin(2b)/2 is at most 2|C|; of the polar on a linear
        // lift, 2 cd_k cl_alpha^2; the lift and the moment are linear (no error).
        let bound = |f2: f64| f2 * h * h / 8.0;
        let (e_cy, e_cn, e_croll) = (
            bound(2.0 * a.cy_beta_per_rad.abs()),
            bound(2.0 * a.cn_beta_per_rad.abs()),
            bound(2.0 * a.croll_beta_per_rad.abs()),
        );
        let e_cd = bound(2.0 * a.cd_k * a.cl_alpha_per_rad.powi(2));
        let mut worst = 0.0f64;
        for i in 0..=211 {
            let beta = (-180.0 + 360.0 * i as f64 / 211.0).to_radians();
            for j in 0..=26 {
                let alpha = (-30.0 + 60.0 * j as f64 / 26.0).to_radians();
                let v = air(speed, alpha, beta);
                let (l0, l1) = (loads(&ac, v), loads(&tab, v));
                let q = 0.5 * RHO_SL_SLUG_PER_FT3 * speed * speed;
                // Rounding on top of the bound: 1e-12 of the loads' scale.
                let round = 1e-12 * q * s * (1.0 + b);
                let df = l1.force_lbf - l0.force_lbf;
                let dm = l1.moment_ft_lbf - l0.moment_ft_lbf;
                let checks = [
                    ("Fx", df.x.abs(), q * s * e_cd),
                    ("Fy", df.y.abs(), q * s * e_cy),
                    ("Fz", df.z.abs(), q * s * e_cd),
                    ("Mx", dm.x.abs(), q * s * b * e_croll),
                    ("My", dm.y.abs(), 1e-12 * q * s * a.chord_ft),
                    ("Mz", dm.z.abs(), q * s * b * e_cn),
                ];
                for (what, got, allowed) in checks {
                    assert!(
                        got <= allowed + round,
                        "{name} beta {:.2} alpha {:.2} deg: {what} differs by {got:e}, bound {allowed:e}",
                        beta.to_degrees(),
                        alpha.to_degrees()
                    );
                    if allowed > 0.0 {
                        worst = worst.max(got / allowed);
                    }
                }
            }
        }
        // The bound is reached, not vacuous: somewhere the error is a sizeable part of it.
        assert!(worst > 0.05, "{name}: worst error {worst} of the bound");
    }
}

/// A sideslip table unlike any lifting term (JSBSim-like drag rise, a side force that
/// saturates, a moment with a kink), ending at `end` deg.
fn odd_table(end: f64) -> SideslipTable {
    let beta = vec![0.0, 4.0, 9.0, 15.0, end];
    SideslipTable::new(
        beta,
        Some(vec![0.0, 0.011, 0.04, 0.09, 0.13]),
        Some(vec![0.0, -0.03, -0.055, -0.06, -0.05]),
        Some(vec![0.0, 0.006, 0.009, 0.004, 0.006]),
        Some(vec![0.0, -0.002, -0.006, -0.007, -0.0075]),
    )
}

fn with_sideslip(ac: &Aircraft, t: SideslipTable) -> Aircraft {
    let mut out = ac.clone();
    out.aero.set_sideslip(Some(t)).unwrap();
    out
}

#[test]
fn loads_at_minus_beta_mirror_those_at_plus_beta() {
    let ac = with_sideslip(&aircraft("jsbsim_c172x.toml"), odd_table(35.0));
    for i in 1..360 {
        let beta = (0.5 * i as f64).to_radians();
        for alpha_deg in [-12.0, 0.0, 7.0] {
            let alpha = f64::to_radians(alpha_deg);
            let (p, m) = (
                loads(&ac, air(60.0, alpha, beta)),
                loads(&ac, air(60.0, alpha, -beta)),
            );
            let tol = 1e-12 * (1.0 + p.force_lbf.length() + p.moment_ft_lbf.length());
            let (f, n) = (
                p.force_lbf - m.force_lbf * DVec3::new(1.0, -1.0, 1.0),
                p.moment_ft_lbf - m.moment_ft_lbf * DVec3::new(-1.0, 1.0, -1.0),
            );
            assert!(
                f.abs().max_element() <= tol && n.abs().max_element() <= tol,
                "beta {:.1}: side force, roll, yaw odd; drag, lift, pitch even: {p:?} vs {m:?}",
                beta.to_degrees()
            );
        }
    }
}

#[test]
fn the_loads_are_continuous_at_the_last_breakpoint_broadside_and_dead_astern() {
    let ac = with_sideslip(&aircraft("jsbsim_c172x.toml"), odd_table(35.0));
    let eps = 1e-7;
    for (deg, what) in [
        (35.0, "the last breakpoint"),
        (-35.0, "the last breakpoint"),
        (145.0, "its tail-first mirror"),
        (90.0, "broadside"),
        (-90.0, "broadside"),
        (180.0, "dead astern"),
        (4.0, "a breakpoint"),
    ] {
        let b = f64::to_radians(deg);
        let (lo, hi) = (
            loads(&ac, air(60.0, 0.05, b - eps)),
            loads(&ac, air(60.0, 0.05, b + eps)),
        );
        let jump = (lo.force_lbf - hi.force_lbf)
            .abs()
            .max_element()
            .max((lo.moment_ft_lbf - hi.moment_ft_lbf).abs().max_element());
        // Over 2e-7 rad the loads move by their slope times that (a few hundred lbf or ft lbf
        // per rad at most): a jump would be of the table's values, 0.05 q S ~ 40 lbf.
        assert!(jump < 1e-3, "{what} ({deg} deg): jump {jump}");
    }
}

#[test]
fn tail_first_flow_reads_the_table_at_180_minus_beta() {
    // No side parts (their cross-flow is the same at beta and 180 - beta anyway), no angle of
    // attack: at 180 - beta the side force, rolling and yawing moments are those at beta, the
    // drag reversed with the velocity, the lift the same.
    let mut ac = with_sideslip(&aircraft("jsbsim_c172x.toml"), odd_table(35.0));
    ac.aero.set_side_parts(Vec::new()).unwrap();
    for deg in [2.0, 4.0, 12.0, 30.0, 35.0, 50.0, 80.0] {
        let b = f64::to_radians(deg);
        let (f, r) = (
            loads(&ac, air(60.0, 0.0, b)),
            loads(&ac, air(60.0, 0.0, PI - b)),
        );
        let tol = 1e-9 * (1.0 + f.force_lbf.length());
        let want_f = f.force_lbf * DVec3::new(-1.0, 1.0, 1.0);
        assert!(
            (r.force_lbf - want_f).abs().max_element() <= tol
                && (r.moment_ft_lbf - f.moment_ft_lbf).abs().max_element() <= tol,
            "{deg} deg: forward {f:?}, tail first {r:?}"
        );
    }
    // And the table is what is read: at 12 deg ahead the side force coefficient is the
    // interpolation of (9, -0.055) and (15, -0.06) on the lifting terms' place.
    let speed = 60.0;
    let b = 12f64.to_radians();
    let q = 0.5 * RHO_SL_SLUG_PER_FT3 * speed * speed;
    let cy = loads(&ac, air(speed, 0.0, PI - b)).force_lbf.y / (q * ac.aero.wing_area_ft2);
    let want = -0.055 + (12.0 - 9.0) / (15.0 - 9.0) * (-0.06 + 0.055);
    assert!((cy - want).abs() < 1e-12, "tail first CY {cy}, want {want}");
}

#[test]
fn a_drag_increment_moves_the_body_x_force_by_q_sym_s_dcd_u_over_v_sym() {
    // The c172x with JSBSim's drag rise (CD 0.0375, 0.0524, 0.0672 at beta 0, 5, 10 deg).
    let base = aircraft("jsbsim_c172x.toml");
    let ac = with_sideslip(
        &base,
        SideslipTable::new(
            vec![0.0, 5.0, 10.0],
            Some(vec![0.0, 0.0149, 0.0297]),
            None,
            None,
            None,
        ),
    );
    // By hand, for (u, v, w) = (50, 3, 2) ft/s: the speed in the plane of symmetry
    // sqrt(50^2 + 2^2) = 50.039984 ft/s; |beta| = atan2(3, 50.039984) = 3.4308933 deg;
    // dCD = 0.0149 x 3.4308933 / 5 = 0.010224062; q_sym = 0.0023769 x 50.039984^2 / 2 =
    // 2.9758788 lbf/ft^2; with S = 174 ft^2 the increment is -q_sym S dCD (u, 0, w)/50.039984
    // = (-5.2898189, 0, -0.2115928) lbf, and no moment.
    let v = DVec3::new(50.0, 3.0, 2.0);
    let (l0, l1) = (loads(&base, v), loads(&ac, v));
    let df = l1.force_lbf - l0.force_lbf;
    let dm = l1.moment_ft_lbf - l0.moment_ft_lbf;
    assert!((df.x + 5.289_818_9).abs() < 1e-6, "{df:?}");
    assert!(df.y.abs() < 1e-12, "{df:?}");
    assert!((df.z + 0.211_592_8).abs() < 1e-6, "{df:?}");
    assert!(dm.abs().max_element() < 1e-12, "{dm:?}");
    // Beyond the last breakpoint the increment holds: 0.0297 at 20 and at 70 deg.
    for deg in [20.0f64, 70.0] {
        let v = air(50.0, 0.0, deg.to_radians());
        let q_sym = 0.5 * RHO_SL_SLUG_PER_FT3 * v.x * v.x;
        let dx = loads(&ac, v).force_lbf.x - loads(&base, v).force_lbf.x;
        let want = -q_sym * 174.0 * 0.0297;
        assert!(
            (dx - want).abs() < 1e-9 * want.abs(),
            "{deg} deg: {dx} vs {want}"
        );
    }
}

/// The largest relative distance between paired roots.
fn worst(plant: &[Root], model: &[Root]) -> f64 {
    plant
        .iter()
        .zip(model)
        .map(|(n, a)| (n.re - a.re).hypot(n.im - a.im) / a.re.hypot(a.im))
        .fold(0.0, f64::max)
}

#[test]
fn the_linearized_plant_with_tables_sloped_as_its_derivatives_matches_the_linear_model() {
    // The Cessna 182 (castering nose wheel free, pitch settled) with tables whose first
    // segment has exactly the derivative keys' slope and which are far from linear beyond it,
    // and a lift table equal to the linear lift within +/-4 deg and not beyond.
    let base = aircraft("cessna_182.toml");
    let a = &base.aero;
    let beta = vec![0.0, 2.0, 6.0, 12.0, 25.0];
    let col = |k: f64, tail: [f64; 3]| {
        let mut v = vec![0.0, k * 2f64.to_radians()];
        v.extend(tail.iter().map(|t| k * t));
        v
    };
    let side = SideslipTable::new(
        beta,
        Some(vec![0.0, 0.002, 0.015, 0.05, 0.12]),
        Some(col(a.cy_beta_per_rad, [0.05, 0.08, 0.1])),
        Some(col(a.cn_beta_per_rad, [0.12, 0.15, 0.1])),
        Some(col(a.croll_beta_per_rad, [0.09, 0.2, 0.3])),
    );
    let alpha = vec![-20.0, -4.0, 0.0, 4.0, 10.0, 20.0];
    let lin = |d: f64| a.cl + a.cl_alpha_per_rad * d.to_radians();
    let cl = vec![0.0, lin(-4.0), lin(0.0), lin(4.0), 0.5 * lin(10.0), 0.1];
    let mut ac = with_sideslip(&base, side);
    ac.aero
        .set_alpha(Some(AlphaTable::new(alpha, Some(cl), None, None)))
        .unwrap();
    let runway = Runway::of(Surface::Dry);
    for u in [20.0, 40.0, 60.0] {
        let trim = Trim {
            settle_pitch: true,
            ..Trim::rolling(u)
        };
        let lin_t = linearize(&ac, &runway, &trim).unwrap();
        let ana = rollout_model_with_loads(&ac, u, &lin_t.wheel_loads_lbf).unwrap();
        let rel = worst(&lin_t.roots, &ana.roots);
        assert!(
            rel < 0.02,
            "{u} ft/s: plant {:?} vs 2-DOF {:?} ({:.3} %)",
            lin_t.roots,
            ana.roots,
            100.0 * rel
        );
        // And the tables change nothing the linear model sees: the table-free plant's roots.
        let lin_0 = linearize(&base, &runway, &trim).unwrap();
        let rel0 = worst(&lin_t.roots, &lin_0.roots);
        assert!(
            rel0 < 1e-3,
            "{u} ft/s: with tables {:?}, without {:?}",
            lin_t.roots,
            lin_0.roots
        );
    }
}

/// Horizontal ground speed, ft/s.
fn ground_speed(p: &Plant) -> f64 {
    (p.state.att * p.state.vel_fps).truncate().length()
}

#[test]
fn the_c172x_drag_rise_in_a_crosswind_adds_the_drag_impulse_of_its_sideslip() {
    // 30 kt along the runway, 10 kt of wind from the right, 3 s free (JSBSim's CD: 0.0375,
    // 0.0524, 0.0672 at beta 0, 5, 10 deg, as increments over beta 0). The two runs part as
    // the one with the drag rise slows: its polar drag, on a smaller dynamic pressure, falls
    // short of the other's by an amount that grows with the square of the time (-0.4 % of the
    // increment's impulse at 1 s, -2.2 % at 3 s, -5.1 % at 6 s), so the check is over 3 s.
    let base = aircraft("jsbsim_c172x.toml");
    let (bd, cd) = ([0.0, 5.0, 10.0], [0.0, 0.0149, 0.0297]);
    let ac = with_sideslip(
        &base,
        SideslipTable::new(bd.to_vec(), Some(cd.to_vec()), None, None, None),
    );
    let kt = 1.687_809_857_1;
    let wind = DVec3::new(0.0, -10.0 * kt, 0.0);
    let runway = Runway::of(Surface::Dry);
    let start = |a: &Aircraft| {
        let mut p = Plant::new(a, &Initial::rolling(30.0 * kt), &runway).unwrap();
        p.set_wind(wind);
        p
    };
    let (mut p0, mut p1) = (start(&base), start(&ac));
    let (dt, n) = (0.001, 3000);
    let m = base.mass.mass_slug;
    // The extra drag's rate of change of ground speed, from the run's own state: the test's
    // interpolation of JSBSim's numbers at |beta| = asin(|v|/V), on q_sym S along the velocity
    // in the plane of symmetry, projected on the ground velocity.
    let dcd = |deg: f64| {
        if deg >= bd[2] {
            cd[2]
        } else if deg >= bd[1] {
            cd[1] + (deg - bd[1]) / (bd[2] - bd[1]) * (cd[2] - cd[1])
        } else {
            deg / bd[1] * cd[1]
        }
    };
    let (mut expected_dv, mut beta_sum) = (0.0, 0.0);
    let v_start = ground_speed(&p1);
    for _ in 0..n {
        let x = p1.state;
        let v_air = x.vel_fps - x.att.inverse() * wind;
        let speed = v_air.length();
        let beta_deg = (v_air.y.abs() / speed).asin().to_degrees();
        let sym = v_air.x.hypot(v_air.z);
        let q_sym = 0.5 * RHO_SL_SLUG_PER_FT3 * sym * sym;
        let f_body = -q_sym * ac.aero.wing_area_ft2 * dcd(beta_deg) / sym
            * DVec3::new(v_air.x, 0.0, v_air.z);
        let vg = (x.att * x.vel_fps).truncate();
        expected_dv += (x.att * f_body).truncate().dot(vg / vg.length()) / m * dt;
        beta_sum += beta_deg;
        p0.step(dt);
        p1.step(dt);
    }
    let (dv0, dv1) = (v_start - ground_speed(&p0), v_start - ground_speed(&p1));
    let extra = dv1 - dv0;
    let rel = (extra + expected_dv) / expected_dv.abs();
    eprintln!(
        "mean |beta| {:.2} deg; speed lost {dv0:.4} / {dv1:.4} ft/s; extra {extra:.4}, expected {:.4} ({:+.2} %)",
        beta_sum / n as f64,
        -expected_dv,
        100.0 * rel
    );
    assert!(extra > 0.0, "the drag rise slows the aircraft");
    assert!(
        rel.abs() < 0.03,
        "extra speed lost {extra}, expected {}",
        -expected_dv
    );
}

fn with_lines(name: &str, extra: &str) -> Result<Aircraft, String> {
    let text = table_free_text(name) + extra;
    Aircraft::from_toml_str(Path::new(name), &text).map_err(|e| e.to_string())
}

#[test]
fn the_tables_load_from_the_file_and_round_trip_through_its_serialized_form() {
    let extra = "\n[aero.sideslip]\nbeta_deg = [0.0, 5.0, 10.0, 20.0]\ncd = [0.0, 0.0149, 0.0297, 0.05]\n\
                 cy = [0.0, -0.03, -0.06, -0.08]\n\n[aero.alpha]\nalpha_deg = [-10, 0, 10, 16]\n\
                 cl = [-0.5, 0.3, 1.2, 1.4]\ncm = [0.1, 0.0, -0.1, -0.2]\n";
    let ac = with_lines("jsbsim_c172x.toml", extra).unwrap();
    let t = ac.aero.sideslip().expect("the sideslip table");
    assert_eq!(t.beta_deg, vec![0.0, 5.0, 10.0, 20.0]);
    assert_eq!(t.cn, None);
    let al = ac.aero.alpha().expect("the alpha table");
    assert_eq!(al.alpha_deg, vec![-10.0, 0.0, 10.0, 16.0]);
    assert_eq!(al.cd, None);
    // The file's serialized form loads back to the same aircraft.
    let text = table_free_text("jsbsim_c172x.toml") + extra;
    let table = plant::config::parse_table(Path::new("c172x"), &text).unwrap();
    let schema = plant::aircraft::schema_of(Path::new("c172x"), &table).unwrap();
    let file: AircraftFile = plant::config::from_table(Path::new("c172x"), table, schema).unwrap();
    let written = toml::to_string(&file).unwrap();
    assert!(
        written.contains("[aero.sideslip]") && !written.contains("cn ="),
        "{written}"
    );
    let again = Aircraft::from_toml_str(Path::new("c172x"), &written).unwrap();
    assert_eq!(again, ac);
    // And without tables the form has none.
    let plain = toml::to_string(
        &plant::config::from_table::<AircraftFile>(
            Path::new("c172x"),
            plant::config::parse_table(Path::new("c172x"), &table_free_text("jsbsim_c172x.toml"))
                .unwrap(),
            &plant::aircraft::JSBSIM_AIRCRAFT_SCHEMA,
        )
        .unwrap(),
    )
    .unwrap();
    assert!(!plain.contains("sideslip") && !plain.contains("alpha_deg"));
}

#[test]
fn a_table_that_does_not_hold_together_is_refused_naming_the_key_and_why() {
    let side = |body: &str| format!("\n[aero.sideslip]\n{body}\n");
    let alpha = |body: &str| format!("\n[aero.alpha]\n{body}\n");
    let cases = [
        (
            side("beta_deg = [0.0, 5.0, 5.0]\ncd = [0.0, 0.01, 0.02]"),
            "aero.sideslip.beta_deg",
            "strictly rising",
        ),
        (
            side("beta_deg = [0.0, 5.0, 10.0]\ncy = [0.0, -0.03]"),
            "aero.sideslip.cy",
            "lengths must be equal",
        ),
        (
            side("beta_deg = [0.0, 5.0]\ncd = [0.0, nan]"),
            "aero.sideslip.cd",
            "got NaN at index 1",
        ),
        (
            side("beta_deg = [0.0, 5.0, 95.0]\ncd = [0.0, 0.01, 0.02]"),
            "aero.sideslip.beta_deg",
            "[0, 90] deg, got 95 at index 2",
        ),
        (
            side("beta_deg = [1.0, 5.0]\ncd = [0.0, 0.01]"),
            "aero.sideslip.beta_deg",
            "must start at exactly 0",
        ),
        (
            side("beta_deg = [0.0, 5.0]\ncn = [0.001, 0.01]"),
            "aero.sideslip.cn",
            "must be 0 at beta_deg = 0 (odd in beta)",
        ),
        (
            side("beta_deg = [0.0, 5.0]\ncd = [0.01, 0.02]"),
            "aero.sideslip.cd",
            "must be 0 at beta_deg = 0",
        ),
        (
            side("beta_deg = [0.0]\ncd = [0.0]"),
            "aero.sideslip.beta_deg",
            "2 to 256",
        ),
        (
            side("beta_deg = [0.0, 5.0]\ncz = [0.0, 0.01]"),
            "aero.sideslip.cz",
            "unknown key",
        ),
        (
            side("beta_deg = [0.0, 5.0]"),
            "aero.sideslip",
            "has no column",
        ),
        (
            alpha("alpha_deg = [-5.0, 10.0, 2.0]\ncl = [0.0, 1.0, 0.5]"),
            "aero.alpha.alpha_deg",
            "element 2 (2) is not above element 1 (10)",
        ),
        (
            alpha("alpha_deg = [-100.0, 10.0]\ncl = [0.0, 1.0]"),
            "aero.alpha.alpha_deg",
            "[-90, 90] deg",
        ),
        (
            alpha("alpha_deg = [-5.0, 10.0]\ncd = [0.05, inf]"),
            "aero.alpha.cd",
            "got inf at index 1",
        ),
        (
            alpha("alpha_deg = [-5.0, 10.0]\ncm = [0.05]"),
            "aero.alpha.cm",
            "2 to 256",
        ),
    ];
    for (extra, key, why) in cases {
        let err = with_lines("jsbsim_c172x.toml", &extra).expect_err(&extra);
        for part in ["jsbsim_c172x.toml", &format!("`{key}`"), why] {
            assert!(err.contains(part), "`{part}` not in {err}");
        }
    }
    // A table built in code goes through the same checks.
    let mut ac = aircraft("jsbsim_c172x.toml");
    let e = ac
        .aero
        .set_sideslip(Some(SideslipTable::new(
            vec![0.0, 3.0, 2.0],
            Some(vec![0.0, 0.01, 0.02]),
            None,
            None,
            None,
        )))
        .unwrap_err();
    assert_eq!(e.key, "sideslip.beta_deg");
    assert!(ac.aero.sideslip().is_none(), "a refused table leaves none");
}
