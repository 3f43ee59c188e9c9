//! The aerodynamic model over the full circle of sideslip: bounded, exact linear slopes at
//! zero, the cross-flow drag broadside, weathervaning forward and divergence tail first,
//! continuity through +/-90 and +/-180 deg, odd symmetry, and the longitudinal terms on the
//! dynamic pressure of the plane of symmetry, and the cross-flow drag of the side-view parts
//! superposing part by part. Every expected value is worked out here from the aircraft file's
//! numbers (or read from the figures docs/physics.md quotes), not taken from the model.

use std::f64::consts::{FRAC_PI_2, PI};
use std::path::PathBuf;

use glam::DVec3;
use plant::aero::{self, AeroLoads, angle_of_attack_rad, sideslip_rad};
use plant::aircraft::{Aircraft, SidePart};
use plant::controls::Controls;
use plant::units::{RHO_SL_SLUG_PER_FT3, dynamic_pressure_psf};

fn aircraft(name: &str) -> Aircraft {
    let p = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../configs/aircraft")
        .join(name);
    Aircraft::load(&p).unwrap_or_else(|e| panic!("{e}"))
}

/// The three aircraft with wings.
fn winged() -> Vec<Aircraft> {
    ["sgs_1_34.toml", "cessna_182.toml", "boeing_747_100.toml"]
        .into_iter()
        .map(aircraft)
        .collect()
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

fn loads_at(ac: &Aircraft, speed: f64, alpha: f64, beta: f64) -> AeroLoads {
    aero::loads(
        ac,
        air(speed, alpha, beta),
        DVec3::ZERO,
        &Controls::default(),
    )
}

/// `(CY, Cl, Cn)` from sideslip alone, on the wing area and span.
fn lateral(ac: &Aircraft, speed: f64, beta: f64) -> (f64, f64, f64) {
    let l = loads_at(ac, speed, 0.0, beta);
    let qs = dynamic_pressure_psf(speed) * ac.aero.wing_area_ft2;
    let b = ac.aero.span_ft;
    (
        l.force_lbf.y / qs,
        l.moment_ft_lbf.x / (qs * b),
        l.moment_ft_lbf.z / (qs * b),
    )
}

/// Broadside drag area `sum(cd_i A_i)`, ft^2, and its moment `sum(cd_i A_i x_i)`, ft^3, of the
/// file's side-view parts: broadside, part `i` carries `q cd_i A_i` at its own station `x_i`.
fn part_sums(ac: &Aircraft) -> (f64, f64) {
    ac.aero.side_parts().iter().fold((0.0, 0.0), |(f, m), p| {
        (f + p.cd * p.area_ft2, m + p.cd * p.area_ft2 * p.xn_ft)
    })
}

/// The side-force coefficient broadside, on the wing area: `-sum(cd_i A_i) / S`.
fn cy90(ac: &Aircraft) -> f64 {
    -part_sums(ac).0 / ac.aero.wing_area_ft2
}

/// The yawing-moment coefficient broadside: `-sum(cd_i A_i x_i) / (S b)`.
fn cn90(ac: &Aircraft) -> f64 {
    -part_sums(ac).1 / (ac.aero.wing_area_ft2 * ac.aero.span_ft)
}

/// `ac` holding only `parts` as its side view (wing and derivatives unchanged).
fn with_parts(ac: &Aircraft, parts: Vec<SidePart>) -> Aircraft {
    let mut a = ac.clone();
    a.aero
        .set_side_parts(parts)
        .expect("at most MAX_SIDE_PARTS parts");
    a
}

/// Sideslip grid over [-180, 180] deg in `step_deg`.
fn betas(step_deg: f64) -> impl Iterator<Item = f64> {
    let n = (360.0 / step_deg).round() as i64;
    (0..=n).map(move |i| (-180.0 + i as f64 * step_deg).to_radians())
}

#[test]
fn sideslip_covers_the_full_circle_and_is_asin_v_over_v_ahead() {
    for deg in [-179.0, -135.0, -90.0, -30.0, 0.0, 45.0, 90.0, 120.0, 180.0] {
        let b = f64::to_radians(deg);
        let v = air(20.0, 0.0, b);
        // In the plane w = 0 it is atan2(v, u).
        assert!((sideslip_rad(v) - v.y.atan2(v.x)).abs() < 1e-12, "{deg}");
        // At 10 deg angle of attack it is still the wind-axis beta the velocity was built from.
        let v = air(20.0, 10f64.to_radians(), b);
        let got = sideslip_rad(v);
        let err = (got - b).abs().min(((got - b).abs() - 2.0 * PI).abs());
        assert!(err < 1e-12, "{deg}: {}", got.to_degrees());
        if v.x > 0.0 {
            assert!((got - (v.y / v.length()).asin()).abs() < 1e-12);
        }
    }
    // Tail first the angle of attack is measured from the reversed axis: continuous in w.
    assert!((angle_of_attack_rad(DVec3::new(-20.0, 0.0, 1e-9))).abs() < 1e-9);
    assert!((angle_of_attack_rad(DVec3::new(-20.0, 0.0, -1e-9))).abs() < 1e-9);
    assert_eq!(sideslip_rad(DVec3::ZERO), 0.0);
}

#[test]
fn lateral_coefficients_are_bounded_over_the_full_circle() {
    for ac in winged() {
        let a = &ac.aero;
        // |sin b cos b| <= 1/2 and |sin b sin b| <= 1, so the bounds are:
        let cy_max = 0.5 * a.cy_beta_per_rad.abs() + cy90(&ac).abs();
        let cn_max = 0.5 * a.cn_beta_per_rad.abs() + cn90(&ac).abs();
        let cl_max = 0.5 * a.croll_beta_per_rad.abs();
        let (mut big_y, mut big_n, mut big_l) = (0.0f64, 0.0f64, 0.0f64);
        for beta in betas(0.25) {
            let (cy, cl, cn) = lateral(&ac, 15.0, beta);
            assert!(cy.is_finite() && cl.is_finite() && cn.is_finite());
            big_y = big_y.max(cy.abs());
            big_n = big_n.max(cn.abs());
            big_l = big_l.max(cl.abs());
        }
        assert!(big_y <= cy_max * (1.0 + 1e-12), "{}: |CY| {big_y}", ac.name);
        assert!(big_n <= cn_max * (1.0 + 1e-12), "{}: |Cn| {big_n}", ac.name);
        assert!(big_l <= cl_max * (1.0 + 1e-12), "{}: |Cl| {big_l}", ac.name);
    }
}

#[test]
fn slopes_at_zero_sideslip_equal_the_linear_derivatives() {
    let h = 1e-6;
    for ac in winged() {
        let a = &ac.aero;
        let (yp, lp, np) = lateral(&ac, 40.0, h);
        let (ym, lm, nm) = lateral(&ac, 40.0, -h);
        for (name, got, want) in [
            ("CY", (yp - ym) / (2.0 * h), a.cy_beta_per_rad),
            ("Cl", (lp - lm) / (2.0 * h), a.croll_beta_per_rad),
            ("Cn", (np - nm) / (2.0 * h), a.cn_beta_per_rad),
        ] {
            assert!(
                (got - want).abs() < 1e-5,
                "{}: d{name}/dbeta {got} vs {want}",
                ac.name
            );
        }
        // With 5 deg angle of attack the force slope in v is still the linear model's
        // rho V S C_y_beta / 2 (what the analytic rollout model uses).
        let speed = 40.0;
        let base = air(speed, 5f64.to_radians(), 0.0);
        let dv = 1e-6;
        let y = |v: f64| {
            aero::loads(
                &ac,
                base + DVec3::new(0.0, v, 0.0),
                DVec3::ZERO,
                &Controls::default(),
            )
            .force_lbf
            .y
        };
        let slope = (y(dv) - y(-dv)) / (2.0 * dv);
        let want = 0.5 * RHO_SL_SLUG_PER_FT3 * speed * a.wing_area_ft2 * a.cy_beta_per_rad;
        assert!(
            (slope - want).abs() < 1e-6 * want.abs(),
            "{}: dY/dv {slope} vs {want}",
            ac.name
        );
    }
}

/// `(sum(cd_i A_i), sum(cd_i A_i x_i), sum(A_i))` of a shipped file's side-view parts,
/// read with the toml crate alone (not the loader) and summed here.
fn file_part_sums(name: &str) -> (f64, f64, f64) {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../configs/aircraft")
        .join(name);
    let table: toml::Table = std::fs::read_to_string(&path).unwrap().parse().unwrap();
    let parts = table["aero"]["side_parts"].as_array().unwrap();
    parts.iter().fold((0.0, 0.0, 0.0), |(f, m, a), p| {
        let (area, x, cd) = (number(p, "area_ft2"), number(p, "xn_ft"), number(p, "cd"));
        (f + cd * area, m + cd * area * x, a + area)
    })
}

/// Broadside (air straight from the right) the wing meets no chordwise flow, so the side force
/// is the cross-flow drag of the side view, `q sum(cd_i A_i)` against the air, and each part's
/// drag acts at its own station, so the yawing moment over the side force (the arm) is the
/// cd*A-weighted centroid of the parts. Both from the file's parts summed here from the TOML
/// and `q` from the standard sea-level density, not from the loader or the model's constants.
#[test]
fn broadside_the_side_force_is_the_crossflow_drag_of_the_side_parts_at_their_centroid() {
    for name in ["sgs_1_34.toml", "cessna_182.toml", "boeing_747_100.toml"] {
        let (cd_area, moment, area) = file_part_sums(name);
        let ac = aircraft(name);
        let q = 0.5 * 0.002_376_9 * 15.0 * 15.0;
        let l = aero::loads(
            &ac,
            DVec3::new(0.0, 15.0, 0.0),
            DVec3::ZERO,
            &Controls::default(),
        );
        let rel = |got: f64, want: f64| (got - want).abs() <= 1e-6 * want.abs();
        assert!(
            rel(l.force_lbf.y, -q * cd_area),
            "{name}: Y {} vs {}",
            l.force_lbf.y,
            -q * cd_area
        );
        let arm = l.moment_ft_lbf.z / l.force_lbf.y;
        assert!(
            (arm - moment / cd_area).abs() < 1e-9,
            "{name}: arm {arm} vs cd*A centroid {}",
            moment / cd_area
        );
        // The loader's sums are the same ones.
        let cf = ac.aero.crossflow();
        assert!(
            rel(cf.side_area_ft2, area) && rel(cf.cd_area_ft2, cd_area),
            "{name}: {cf:?}"
        );
        // The area centroid differs: the check above tells the two apart.
        let x_area = ac
            .aero
            .side_parts()
            .iter()
            .map(|p| p.area_ft2 * p.xn_ft)
            .sum::<f64>()
            / area;
        assert!((x_area - arm).abs() > 0.1, "{name}: {x_area} vs {arm}");
        // A wing in pure cross-flow lifts nothing and has no drag or pitching moment; the
        // dihedral effect is zero broadside.
        assert_eq!(l.force_lbf.x, 0.0, "{name}");
        assert_eq!(l.force_lbf.z, 0.0, "{name}");
        assert_eq!(l.moment_ft_lbf.y, 0.0, "{name}");
        assert_eq!(l.moment_ft_lbf.x, 0.0, "{name}");
        // The same from the angle: 90 deg built from cos/sin (u about 1e-15).
        let (cy, _, cn) = lateral(&ac, 15.0, FRAC_PI_2);
        assert!((cy - cy90(&ac)).abs() < 1e-12 && (cn - cn90(&ac)).abs() < 1e-12);
    }
}

/// The cross-flow part of the loads: those of `ac` less those of the same aircraft with no
/// side-view parts, at 15 ft/s and `beta`.
fn crossflow_part(ac: &Aircraft, beta: f64) -> (DVec3, DVec3) {
    let bare = with_parts(ac, Vec::new());
    let all = loads_at(ac, 15.0, 0.0, beta);
    let wing = loads_at(&bare, 15.0, 0.0, beta);
    (
        all.force_lbf - wing.force_lbf,
        all.moment_ft_lbf - wing.moment_ft_lbf,
    )
}

#[test]
fn crossflow_loads_of_the_whole_side_view_are_the_sums_of_its_parts_alone() {
    // Superposition: the side view's drag is the sum of its parts' drags, each where the part
    // is. So the whole list's side force and yawing moment must equal the sums over aircraft
    // that each hold one part alone, whatever the parts' coefficients.
    for ac in winged() {
        let parts = ac.aero.side_parts().to_vec();
        assert!(parts.len() >= 3, "{}", ac.name);
        for deg in [90.0, -90.0, 30.0, 150.0] {
            let beta = f64::to_radians(deg);
            let (f_all, m_all) = crossflow_part(&ac, beta);
            let (mut f_sum, mut m_sum) = (DVec3::ZERO, DVec3::ZERO);
            for p in &parts {
                let (f, m) = crossflow_part(&with_parts(&ac, vec![p.clone()]), beta);
                f_sum += f;
                m_sum += m;
            }
            let scale = f_all.y.abs();
            assert!(scale > 0.0, "{} at {deg}", ac.name);
            assert!(
                (f_all - f_sum).length() < 1e-9 * scale,
                "{} at {deg}: Y {} vs {}",
                ac.name,
                f_all.y,
                f_sum.y
            );
            assert!(
                (m_all - m_sum).length() < 1e-9 * m_sum.z.abs(),
                "{} at {deg}: N {} vs {}",
                ac.name,
                m_all.z,
                m_sum.z
            );
        }
        // The check tells the rules apart: the same resultant placed at the centroid of the
        // area (which a single part alone cannot distinguish) misses the sum by 10 % or more
        // on every shipped aircraft, far outside the tolerance above.
        let area: f64 = parts.iter().map(|p| p.area_ft2).sum();
        let x_area = parts.iter().map(|p| p.area_ft2 * p.xn_ft).sum::<f64>() / area;
        let (f90, m90) = crossflow_part(&ac, FRAC_PI_2);
        let at_area_centroid = f90.y * x_area;
        assert!(
            (at_area_centroid - m90.z).abs() > 0.1 * m90.z.abs(),
            "{}: {at_area_centroid} vs {}",
            ac.name,
            m90.z
        );
    }
}

#[test]
fn a_list_of_one_part_is_that_part_at_its_station() {
    // On a model with no wing, a single part is all the air there is.
    let part = |name: &str, area_ft2: f64, xn_ft: f64, cd: f64| SidePart {
        name: name.into(),
        area_ft2,
        xn_ft,
        cd,
    };
    let ac = with_parts(
        &aircraft("weick_tailwheel.toml"),
        vec![part("tube", 0.3, -0.2, 1.2)],
    );
    let cf = ac.aero.crossflow();
    assert_eq!(cf.side_area_ft2, 0.3);
    assert!(
        (cf.cd - 1.2).abs() < 1e-15 && (cf.xn_ft + 0.2).abs() < 1e-15,
        "{cf:?}"
    );
    // The same part cut in two at the same station is the same part.
    let halves = with_parts(
        &ac,
        vec![part("front", 0.1, -0.2, 1.2), part("back", 0.2, -0.2, 1.2)],
    );
    // Broadside the drag is q cd A (the definition of cd), against the air.
    let q = 0.5 * 0.002_376_9 * 20.0 * 20.0;
    let broadside = loads_at(&ac, 20.0, 0.0, FRAC_PI_2).force_lbf.y;
    assert!((broadside + q * 1.2 * 0.3).abs() < 1e-6 * q, "{broadside}");
    for beta in betas(15.0) {
        let l = loads_at(&ac, 20.0, 0.0, beta);
        // The drag opposes the lateral airspeed (air from the right pushes left), vanishes
        // with it, never exceeds its broadside value, and acts at the part's station.
        let v = air(20.0, 0.0, beta).y;
        assert!(l.force_lbf.y * v <= 0.0, "{beta}: {:?}", l.force_lbf);
        assert!(v.abs() > 1e-9 || l.force_lbf.y.abs() < 1e-12, "{beta}");
        assert!(
            l.force_lbf.y.abs() <= broadside.abs() * (1.0 + 1e-12),
            "{beta}"
        );
        assert!((l.moment_ft_lbf.z - -0.2 * l.force_lbf.y).abs() < 1e-13);
        assert!(l.force_lbf.x == 0.0 && l.force_lbf.z == 0.0);
        assert!(l.moment_ft_lbf.x == 0.0 && l.moment_ft_lbf.y == 0.0);
        let h = loads_at(&halves, 20.0, 0.0, beta);
        assert!((h.force_lbf - l.force_lbf).length() < 1e-13, "{beta}");
        assert!(
            (h.moment_ft_lbf - l.moment_ft_lbf).length() < 1e-13,
            "{beta}"
        );
    }
}

/// A number of a TOML table, integer or float.
fn number(t: &toml::Value, key: &str) -> f64 {
    match &t[key] {
        toml::Value::Float(x) => *x,
        toml::Value::Integer(i) => *i as f64,
        other => panic!("{key}: {other}"),
    }
}

#[test]
fn side_area_behind_the_cg_weathervanes_and_flying_tail_first_diverges() {
    // Yaw-moment sign: N > 0 yaws the nose right, which (for a fixed wind) lowers beta.
    // So N > 0 for 0 < beta < 180 deg drives beta toward zero from either side, and the
    // equilibrium at 180 deg, where dCn/dbeta < 0, is divergent.
    for ac in winged() {
        assert!(ac.aero.crossflow().xn_ft < 0.0, "{}", ac.name);
        for beta in betas(0.5) {
            let deg = beta.to_degrees();
            let (_, _, cn) = lateral(&ac, 15.0, beta);
            if deg > 0.2 && deg < 179.8 {
                assert!(cn > 0.0, "{} at {deg}: Cn {cn}", ac.name);
            } else if deg < -0.2 && deg > -179.8 {
                assert!(cn < 0.0, "{} at {deg}: Cn {cn}", ac.name);
            }
        }
        let h = 1e-4;
        let (_, _, ahead) = lateral(&ac, 15.0, PI - h);
        let (_, _, behind) = lateral(&ac, 15.0, -PI + h);
        let slope_180 = (behind - ahead) / (2.0 * h);
        // The lifting-surface term reversed: slope -C_n_beta (the cross-flow term adds
        // nothing to the slope at 180 deg).
        assert!(
            (slope_180 + ac.aero.cn_beta_per_rad).abs() < 1e-3 * ac.aero.cn_beta_per_rad,
            "{}: dCn/dbeta at 180 deg {slope_180}",
            ac.name
        );
        // At zero it restores with slope +C_n_beta.
        let (_, _, p) = lateral(&ac, 15.0, h);
        assert!((p / h - ac.aero.cn_beta_per_rad).abs() < 1e-3 * ac.aero.cn_beta_per_rad);
    }
}

#[test]
fn loads_do_not_jump_across_90_and_180_deg() {
    for ac in winged() {
        let a = &ac.aero;
        // Largest |dC/dbeta| anywhere: |C_beta| + |C_90| (|d(sin b |sin b|)/db| <= 1).
        let dcy = a.cy_beta_per_rad.abs() + cy90(&ac).abs();
        let dcn = a.cn_beta_per_rad.abs() + cn90(&ac).abs();
        let step = 1e-5;
        for centre in [-PI, -FRAC_PI_2, FRAC_PI_2, PI] {
            for k in -20..20 {
                let b0 = centre + k as f64 * step;
                let (y0, l0, n0) = lateral(&ac, 15.0, b0);
                let (y1, l1, n1) = lateral(&ac, 15.0, b0 + step);
                assert!(
                    (y1 - y0).abs() <= 1.01 * dcy * step,
                    "{} CY at {b0}",
                    ac.name
                );
                assert!(
                    (n1 - n0).abs() <= 1.01 * dcn * step,
                    "{} Cn at {b0}",
                    ac.name
                );
                assert!(
                    (l1 - l0).abs() <= 1.01 * a.croll_beta_per_rad.abs() * step,
                    "{} Cl at {b0}",
                    ac.name
                );
                // Lift, drag and pitching moment too (in the plane w = 0).
                let f0 = loads_at(&ac, 15.0, 0.0, b0);
                let f1 = loads_at(&ac, 15.0, 0.0, b0 + step);
                let scale = dynamic_pressure_psf(15.0) * a.wing_area_ft2;
                assert!((f1.force_lbf - f0.force_lbf).length() < 1e-3 * scale);
                assert!(
                    (f1.moment_ft_lbf - f0.moment_ft_lbf).length()
                        < 1e-3 * scale * a.span_ft.max(a.chord_ft)
                );
            }
        }
        // Tail first, the lift does not jump with the sign of w (atan2(w, u) would flip the
        // angle of attack between +180 and -180 deg, i.e. between the +/-20 deg stall values).
        let up = aero::loads(
            &ac,
            DVec3::new(-15.0, 0.0, 1e-6),
            DVec3::ZERO,
            &Controls::default(),
        );
        let down = aero::loads(
            &ac,
            DVec3::new(-15.0, 0.0, -1e-6),
            DVec3::ZERO,
            &Controls::default(),
        );
        // (A jump there would be 2 CL_alpha ALPHA_LIMIT q S, about 4 q S.)
        assert!(
            (up.force_lbf - down.force_lbf).length()
                < 1e-5 * dynamic_pressure_psf(15.0) * a.wing_area_ft2,
            "{}: {:?} vs {:?}",
            ac.name,
            up.force_lbf,
            down.force_lbf
        );
    }
}

#[test]
fn side_force_and_moments_are_odd_in_sideslip() {
    for ac in winged() {
        for beta in betas(1.0) {
            let (yp, lp, np) = lateral(&ac, 15.0, beta);
            let (ym, lm, nm) = lateral(&ac, 15.0, -beta);
            assert!((yp + ym).abs() < 1e-12, "{} CY at {beta}", ac.name);
            assert!((lp + lm).abs() < 1e-12, "{} Cl at {beta}", ac.name);
            assert!((np + nm).abs() < 1e-12, "{} Cn at {beta}", ac.name);
            // And the longitudinal loads are even.
            let p = loads_at(&ac, 15.0, 0.0, beta);
            let m = loads_at(&ac, 15.0, 0.0, -beta);
            assert!((p.force_lbf.x - m.force_lbf.x).abs() < 1e-9);
            assert!((p.force_lbf.z - m.force_lbf.z).abs() < 1e-9);
        }
    }
}

#[test]
fn lift_and_drag_mean_their_coefficients_ahead_and_sideslip_only_takes_lift_away() {
    for ac in winged() {
        let a = &ac.aero;
        let s = a.wing_area_ft2;
        let cd = a.cd0 + a.cd_k * a.cl * a.cl;
        // With no sideslip the coefficients mean what they say: lift q S CL up and drag
        // q S CD aft at the rollout attitude (zero angle of attack).
        let q = dynamic_pressure_psf(40.0);
        let l = aero::loads(
            &ac,
            DVec3::new(40.0, 0.0, 0.0),
            DVec3::ZERO,
            &Controls::default(),
        );
        assert!(
            (l.force_lbf.z + q * s * a.cl).abs() < 1e-9 * q * s,
            "{}",
            ac.name
        );
        assert!(
            (l.force_lbf.x + q * s * cd).abs() < 1e-9 * q * s,
            "{}",
            ac.name
        );
        // Sideslip at a fixed airspeed takes chordwise flow away from the wing: the lift is
        // even in beta, never above its value straight ahead, falls as |beta| grows and is
        // gone broadside. (Bounds and a trend, not the model's cos^2 law.)
        let lift = |beta: f64| -loads_at(&ac, 40.0, 0.0, beta).force_lbf.z;
        let mut last = lift(0.0);
        for k in 1..=90 {
            let beta = f64::from(k).to_radians();
            let (up, down) = (lift(beta), lift(-beta));
            assert!((up - down).abs() < 1e-9 * q * s, "{} at {k} deg", ac.name);
            assert!(
                up <= last + 1e-9 * q * s,
                "{} at {k} deg: {up} after {last}",
                ac.name
            );
            last = up;
        }
        assert!(
            last.abs() < 1e-9 * q * s,
            "{}: lift broadside {last}",
            ac.name
        );
        // Tail first (180 deg) the wing sees the full dynamic pressure again, lift still up,
        // and drag opposes the (reversed) velocity: it pushes the airframe forward.
        let l = loads_at(&ac, 40.0, 0.0, PI);
        assert!((l.force_lbf.z + q * s * a.cl).abs() < 1e-9 * q * s);
        assert!((l.force_lbf.x - q * s * cd).abs() < 1e-9 * q * s);
    }
}

/// The air is passive: with no rotation and no control deflection it can only take energy
/// from the motion through it, never feed it, so the aerodynamic force never has a component
/// along the air velocity, `F . v_air <= 0`, for every sideslip and (within the linear lift
/// range, where lift is normal to the flow) angle of attack. A cross-flow or side-force term
/// of the wrong sign, or drag along the flow, would break it.
#[test]
fn the_air_does_no_positive_work_on_the_airframe() {
    for ac in winged() {
        for alpha_deg in [-15.0, -5.0, 0.0, 5.0, 15.0] {
            for beta in betas(2.5) {
                let v = air(30.0, f64::to_radians(alpha_deg), beta);
                let l = aero::loads(&ac, v, DVec3::ZERO, &Controls::default());
                let power = l.force_lbf.dot(v);
                let scale = l.force_lbf.length() * v.length();
                assert!(
                    power <= 1e-9 * scale,
                    "{} at alpha {alpha_deg}, beta {:.1} deg: F.v = {power} ft lbf/s",
                    ac.name,
                    beta.to_degrees()
                );
            }
        }
    }
}

#[test]
fn frameworks_without_wing_or_body_feel_no_air() {
    for name in ["weick_tailwheel.toml", "weick_tricycle.toml"] {
        let ac = aircraft(name);
        assert!(ac.aero.side_parts().is_empty(), "{name}");
        assert_eq!(*ac.aero.crossflow(), Default::default(), "{name}");
        for beta in betas(15.0) {
            let l = loads_at(&ac, 20.0, 0.0, beta);
            assert_eq!(l, AeroLoads::default(), "{name} at {beta}");
        }
    }
    // A body with no wing gets its cross-flow drag (a_list_of_one_part_is_that_part_at_its_
    // station), but below the minimum airspeed nothing at all.
    let ac = with_parts(
        &aircraft("weick_tailwheel.toml"),
        vec![SidePart {
            name: "tube".into(),
            area_ft2: 0.3,
            xn_ft: -0.2,
            cd: 1.2,
        }],
    );
    assert!(loads_at(&ac, 20.0, 0.0, FRAC_PI_2).force_lbf.y < 0.0);
    let l = aero::loads(
        &ac,
        DVec3::new(0.0, 0.99 * aero::MIN_AIRSPEED_FPS, 0.0),
        DVec3::ZERO,
        &Controls::default(),
    );
    assert_eq!(l, AeroLoads::default());
}

/// The rows of the docs/physics.md table whose header line starts with `header`, as cells.
fn doc_table(doc: &str, header: &str) -> Vec<Vec<String>> {
    let mut lines = doc.lines().skip_while(|l| !l.starts_with(header));
    assert!(
        lines.next().is_some(),
        "no table {header:?} in docs/physics.md"
    );
    lines
        .skip(1) // the |---| line
        .take_while(|l| l.starts_with('|'))
        .map(|l| {
            l.trim_matches('|')
                .split('|')
                .map(|c| c.trim().to_string())
                .collect()
        })
        .collect()
}

/// The numbers of a cell (`"-0.641 / -0.352"`, `"63.3 (+11 %)"`), each with the half-unit of
/// its last printed digit.
fn doc_numbers(cell: &str) -> Vec<(f64, f64)> {
    cell.split(|c: char| !(c.is_ascii_digit() || c == '.' || c == '-' || c == '+'))
        .filter(|t| t.chars().any(|c| c.is_ascii_digit()))
        .map(|t| {
            let decimals = t.split_once('.').map_or(0, |(_, d)| d.len());
            (
                t.parse().unwrap(),
                0.5 * 10f64.powi(-(decimals as i32)) + 1e-9,
            )
        })
        .collect()
}

fn doc_close(what: &str, (printed, half): (f64, f64), got: f64) {
    assert!(
        (got - printed).abs() <= half,
        "docs/physics.md {what}: printed {printed}, model {got}"
    );
}

/// The figures docs/physics.md quotes for the side views and the weathervaning, against the
/// model (and the linear model's columns against their formula), so the doc cannot drift.
#[test]
fn side_view_figures_in_the_doc() {
    let doc = std::fs::read_to_string(
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../docs/physics.md"),
    )
    .unwrap();
    let file = |name: &str| match name {
        "SGS 1-34" => "sgs_1_34.toml",
        "Cessna 182" => "cessna_182.toml",
        "Boeing 747-100" => "boeing_747_100.toml",
        other => panic!("aircraft {other:?}"),
    };
    // "Assumed side areas": what the loader forms.
    let rows = doc_table(&doc, "| aircraft | `sum A_i`, ft^2 |");
    assert_eq!(rows.len(), 3);
    for row in &rows {
        let ac = aircraft(file(&row[0]));
        let cf = ac.aero.crossflow();
        let n = |i: usize| doc_numbers(&row[i])[0];
        let parts = ac.aero.side_parts();
        let area_x = parts.iter().map(|p| p.area_ft2 * p.xn_ft).sum::<f64>() / cf.side_area_ft2;
        let (y90, _, n90) = lateral(&ac, 15.0, FRAC_PI_2);
        let what = |k: &str| format!("{} {k}", row[0]);
        doc_close(&what("sum A"), n(1), cf.side_area_ft2);
        doc_close(&what("sum cd A"), n(2), cf.cd_area_ft2);
        doc_close(&what("cd_ref"), n(3), cf.cd);
        doc_close(&what("x_c"), n(4), cf.xn_ft);
        doc_close(&what("area centroid"), n(5), area_x);
        doc_close(&what("CY90"), n(6), y90);
        doc_close(&what("Cn90"), n(7), n90);
        // The model's broadside moment over the same side force at the area centroid.
        let b = ac.aero.span_ft;
        doc_close(&what("N ratio"), n(8), n90 * b / (y90 * area_x));
    }
    // "What changed against the linear model": the SGS 1-34 at 15 ft/s.
    let ac = aircraft("sgs_1_34.toml");
    let a = &ac.aero;
    let q = dynamic_pressure_psf(15.0);
    let (qs, qsb) = (q * a.wing_area_ft2, q * a.wing_area_ft2 * a.span_ft);
    let cd = a.cd0 + a.cd_k * a.cl * a.cl;
    let rows = doc_table(&doc, "| beta | N linear, ft lbf |");
    let mut seen = 0;
    for row in rows
        .iter()
        .filter(|r| r[0].ends_with(" deg") && !r[0].contains(','))
    {
        let beta = doc_numbers(&row[0])[0].0.to_radians();
        let l = loads_at(&ac, 15.0, 0.0, beta);
        let what = |k: &str| format!("SGS 1-34 at {}: {k}", row[0]);
        doc_close(
            &what("N linear"),
            doc_numbers(&row[1])[0],
            qsb * a.cn_beta_per_rad * beta,
        );
        doc_close(&what("N"), doc_numbers(&row[2])[0], l.moment_ft_lbf.z);
        let y_lin = qs * (a.cy_beta_per_rad * beta - cd * beta.sin());
        doc_close(&what("Y linear"), doc_numbers(&row[3])[0], y_lin);
        doc_close(&what("Y"), doc_numbers(&row[4])[0], l.force_lbf.y);
        seen += 1;
    }
    assert_eq!(seen, 3);
    // Broadside coefficients, linear / model.
    let rows = doc_table(&doc, "| aircraft | CY at 90 deg linear / model |");
    assert_eq!(rows.len(), 3);
    for row in &rows {
        let ac = aircraft(file(&row[0]));
        let a = &ac.aero;
        let cd = a.cd0 + a.cd_k * a.cl * a.cl;
        let (y90, l90, n90) = lateral(&ac, 15.0, FRAC_PI_2);
        let (_, _, n60) = lateral(&ac, 15.0, FRAC_PI_2 * 2.0 / 3.0);
        let cells: Vec<Vec<(f64, f64)>> = row[1..].iter().map(|c| doc_numbers(c)).collect();
        let what = |k: &str| format!("{} {k}", row[0]);
        doc_close(
            &what("CY90 linear"),
            cells[0][0],
            a.cy_beta_per_rad * FRAC_PI_2 - cd,
        );
        doc_close(&what("CY90"), cells[0][1], y90);
        doc_close(
            &what("Cn90 linear"),
            cells[1][0],
            a.cn_beta_per_rad * FRAC_PI_2,
        );
        doc_close(&what("Cn90"), cells[1][1], n90);
        doc_close(
            &what("Cn60 linear"),
            cells[2][0],
            a.cn_beta_per_rad * PI / 3.0,
        );
        doc_close(&what("Cn60"), cells[2][1], n60);
        doc_close(
            &what("Cl90 linear"),
            cells[3][0],
            a.croll_beta_per_rad * FRAC_PI_2,
        );
        doc_close(&what("Cl90"), cells[3][1], l90);
    }
}

/// A shipped file's side-view parts as `(name, area_ft2, xn_ft, cd)`, read with the toml crate
/// alone (not the loader).
fn file_parts(name: &str) -> Vec<(String, f64, f64, f64)> {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../configs/aircraft")
        .join(name);
    let table: toml::Table = std::fs::read_to_string(&path).unwrap().parse().unwrap();
    table["aero"]["side_parts"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| {
            (
                p["name"].as_str().unwrap().to_string(),
                number(p, "area_ft2"),
                number(p, "xn_ft"),
                number(p, "cd"),
            )
        })
        .collect()
}

/// The cross-flow part of the loads at air velocity `v_air` and rates `omega`: those of `ac`
/// less those of the same aircraft with no side-view parts (the wing's linear rate terms, the
/// same in both, cancel).
fn crossflow_loads(ac: &Aircraft, v_air: DVec3, omega: DVec3) -> (DVec3, DVec3) {
    let bare = with_parts(ac, Vec::new());
    let c = Controls::default();
    let all = aero::loads(ac, v_air, omega, &c);
    let wing = aero::loads(&bare, v_air, omega, &c);
    (
        all.force_lbf - wing.force_lbf,
        all.moment_ft_lbf - wing.moment_ft_lbf,
    )
}

/// A yaw rate with the air straight ahead: a part at `x_i` ahead of the c.g. moves sideways at
/// `r x_i`, so the air meets it from the side at that speed, and its drag
/// `-rho cd_i A_i |r x_i| (r x_i) / 2` at `x_i` gives the moment `x_i` times that, which
/// opposes `r` ahead of and behind the c.g. alike. The sum over the file's parts (read here
/// from the TOML), at any forward airspeed; zero slope at `r = 0` (so the linear `C_n_r` and
/// the linearized plant are unchanged). The model before gave no cross-flow load at all here.
#[test]
fn a_yaw_rate_alone_is_damped_by_each_part_in_its_own_cross_flow() {
    let half_rho = 0.5 * 0.002_376_9;
    for name in ["sgs_1_34.toml", "cessna_182.toml", "boeing_747_100.toml"] {
        let ac = aircraft(name);
        let parts = file_parts(name);
        for speed in [15.0, 40.0, 70.0] {
            for r in [-1.0, -0.5, -0.1, 0.1, 0.5, 1.0] {
                let (f, m) =
                    crossflow_loads(&ac, DVec3::new(speed, 0.0, 0.0), DVec3::new(0.0, 0.0, r));
                let (y, n, y_scale) =
                    parts
                        .iter()
                        .fold((0.0, 0.0, 0.0), |(y, n, s), (_, a, x, cd)| {
                            let side = r * x;
                            let d = -half_rho * cd * a * side.abs() * side;
                            (y + d, n + d * x, s + d.abs())
                        });
                assert!(n * r < 0.0, "{name} at r {r}: N {n} does not oppose r");
                assert!(
                    (m.z - n).abs() <= 1e-6 * n.abs(),
                    "{name} at {speed} ft/s, r {r}: N {} vs {n}",
                    m.z
                );
                assert!(
                    (f.y - y).abs() <= 1e-6 * y_scale,
                    "{name} at {speed} ft/s, r {r}: Y {} vs {y}",
                    f.y
                );
                // Cross-flow in Y only, and no part has a height: no other component.
                assert!(f.x == 0.0 && f.z == 0.0 && m.x == 0.0 && m.y == 0.0);
            }
        }
        // Quadratic in r: no slope at zero, where the linear derivatives live. (The central
        // difference of -c r|r| over +/-h is -c h, 2h = 2e-6 of the secant to 0.5 rad/s; a
        // term linear in r would make the two equal.)
        let h = 1e-6;
        let n_at = |r: f64| {
            crossflow_loads(&ac, DVec3::new(40.0, 0.0, 0.0), DVec3::new(0.0, 0.0, r))
                .1
                .z
        };
        let slope = (n_at(h) - n_at(-h)) / (2.0 * h);
        let at_half = n_at(0.5) / 0.5;
        assert!(
            slope.abs() < 1e-5 * at_half.abs(),
            "{name}: dN/dr at 0 {slope} (secant to 0.5 rad/s {at_half})"
        );
    }
}

/// A side velocity alone, no rotation: every part sees the same `v`, so the cross-flow loads
/// are what the resultant gave before, `-rho sum(cd_i A_i) |v| v / 2` at the cd*A-weighted
/// centroid (sums from the TOML), at every sideslip and speed.
#[test]
fn a_side_velocity_alone_gives_the_resultant_at_the_cd_area_centroid() {
    let half_rho = 0.5 * 0.002_376_9;
    for name in ["sgs_1_34.toml", "cessna_182.toml", "boeing_747_100.toml"] {
        let ac = aircraft(name);
        let (cd_area, moment, _) = file_part_sums(name);
        for speed in [5.0, 15.0, 40.0] {
            for beta in betas(7.5) {
                let v_air = air(speed, 0.0, beta);
                let (f, m) = crossflow_loads(&ac, v_air, DVec3::ZERO);
                let k = -half_rho * v_air.y.abs() * v_air.y;
                let scale = half_rho * cd_area * speed * speed;
                assert!(
                    (f.y - k * cd_area).abs() <= 1e-6 * scale,
                    "{name} at {speed} ft/s, {beta}: Y {} vs {}",
                    f.y,
                    k * cd_area
                );
                assert!(
                    (m.z - k * moment).abs() <= 1e-6 * scale * moment.abs() / cd_area,
                    "{name} at {speed} ft/s, {beta}: N {} vs {}",
                    m.z,
                    k * moment
                );
            }
        }
    }
}

/// Kinematics: in a yaw at rate `r` a part at `x_i` moves sideways at `v + r x_i`, so it must
/// carry the load it would carry in pure translation at that side velocity. Each part alone,
/// evaluated without rotation at its own station's side velocity, summed, equals the whole
/// side view evaluated with the rotation, for swerve-like and ground-loop-like motions.
#[test]
fn each_part_under_rotation_carries_its_load_in_translation_at_its_own_velocity() {
    for ac in winged() {
        let parts = ac.aero.side_parts().to_vec();
        for (u, v, r) in [
            (40.0, 15.0, 0.5),
            (40.0, 15.0, -0.5),
            (15.0, -3.0, 1.2),
            (-10.0, 4.0, -0.8),
            (20.0, 0.0, 0.3),
        ] {
            let (f, m) = crossflow_loads(&ac, DVec3::new(u, v, 0.0), DVec3::new(0.0, 0.0, r));
            let (mut f_sum, mut m_sum) = (DVec3::ZERO, DVec3::ZERO);
            for p in &parts {
                let one = with_parts(&ac, vec![p.clone()]);
                let v_i = DVec3::new(u, v + r * p.xn_ft, 0.0);
                let (fi, mi) = crossflow_loads(&one, v_i, DVec3::ZERO);
                f_sum += fi;
                m_sum += mi;
            }
            let scale = f_sum.y.abs().max(1e-3);
            assert!(
                (f - f_sum).length() < 1e-6 * scale,
                "{} at ({u}, {v}, r {r}): Y {} vs {}",
                ac.name,
                f.y,
                f_sum.y
            );
            assert!(
                (m - m_sum).length() < 1e-6 * m_sum.z.abs().max(1e-3),
                "{} at ({u}, {v}, r {r}): N {} vs {}",
                ac.name,
                m.z,
                m_sum.z
            );
        }
    }
}

/// The cross-flow drag is dissipative in any motion: the power it draws, `Y v + N r`, is the
/// sum over parts of `Y_i (v + r x_i) = -rho cd_i A_i |v_i|^3 / 2 <= 0`. A part's drag taken
/// from the c.g.'s cross-flow (the model before) breaks it when the tail's local flow reverses:
/// with the nose swinging into a side velocity faster than `v / |x_fin|`, the fin is pushed
/// along its own motion.
#[test]
fn the_crossflow_drag_never_feeds_energy_into_a_yawing_sideslipping_airframe() {
    for ac in winged() {
        let fin = ac
            .aero
            .side_parts()
            .iter()
            .find(|p| p.name == "fin")
            .map(|p| p.xn_ft)
            .expect("a fin");
        let mut reversed = 0;
        for v in [-15.0, -5.0, -1.0, 0.0, 2.0, 15.0] {
            for r in [-1.5, -0.5, -0.05, 0.0, 0.1, 0.5, 1.5] {
                let (f, m) =
                    crossflow_loads(&ac, DVec3::new(30.0, v, 0.0), DVec3::new(0.0, 0.0, r));
                let power = f.y * v + m.z * r;
                assert!(
                    power <= 1e-9 * (f.y.abs() * 30.0 + m.z.abs() * r.abs()),
                    "{} at v {v}, r {r}: Y v + N r = {power}",
                    ac.name
                );
                if (v + r * fin) * v < 0.0 {
                    reversed += 1;
                }
            }
        }
        // The grid reaches motions where the fin's flow is reversed against the c.g.'s.
        assert!(reversed > 0, "{}", ac.name);
    }
}

/// The yaw-damping figures docs/physics.md quotes for the cross-flow of the parts, against the
/// model, with the closed form of the fin alone and the linear `C_n_r` term beside them.
#[test]
fn crossflow_yaw_damping_figures_in_the_doc() {
    let doc = std::fs::read_to_string(
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../docs/physics.md"),
    )
    .unwrap();
    let rows = doc_table(&doc, "| aircraft | r, rad/s | fin's cross-flow N, ft lbf |");
    assert_eq!(rows.len(), 3);
    let half_rho = 0.5 * 0.002_376_9;
    for row in &rows {
        let name = match row[0].as_str() {
            "SGS 1-34" => "sgs_1_34.toml",
            "Cessna 182" => "cessna_182.toml",
            "Boeing 747-100" => "boeing_747_100.toml",
            other => panic!("aircraft {other:?}"),
        };
        let ac = aircraft(name);
        let n = |i: usize| doc_numbers(&row[i])[0];
        let r = n(1).0;
        let speed = 15.0;
        let what = |k: &str| format!("{} at r {r}: {k}", row[0]);
        let (_, a, x, cd) = file_parts(name)
            .into_iter()
            .find(|p| p.0 == "fin")
            .expect("a fin");
        let fin_closed = -half_rho * cd * a * (r * x).abs() * (r * x) * x;
        let fin_part: Vec<SidePart> = ac
            .aero
            .side_parts()
            .iter()
            .filter(|p| p.name == "fin")
            .cloned()
            .collect();
        let om = DVec3::new(0.0, 0.0, r);
        let ahead = DVec3::new(speed, 0.0, 0.0);
        let fin_model = crossflow_loads(&with_parts(&ac, fin_part), ahead, om).1.z;
        assert!((fin_model - fin_closed).abs() < 1e-9 * fin_closed.abs());
        doc_close(&what("fin N"), n(2), fin_model);
        doc_close(
            &what("all parts N"),
            n(3),
            crossflow_loads(&ac, ahead, om).1.z,
        );
        let ad = &ac.aero;
        let linear = dynamic_pressure_psf(speed)
            * ad.wing_area_ft2
            * ad.span_ft
            * ad.cn_r_per_rad
            * r
            * ad.span_ft
            / (2.0 * speed);
        doc_close(&what("linear C_n_r term"), n(4), linear);
        // A ground loop: 15 ft/s of side velocity (air from the right) with the nose swinging
        // away from the air at the same rate (r < 0), so the fin, behind the c.g., swings into
        // it: its cross-flow is v + r x_fin = 15 ft/s + |r x_fin|.
        let swerve = DVec3::new(40.0, speed, 0.0);
        let om = DVec3::new(0.0, 0.0, -r.abs());
        let fin_only = with_parts(
            &ac,
            ac.aero
                .side_parts()
                .iter()
                .filter(|p| p.name == "fin")
                .cloned()
                .collect(),
        );
        let still = crossflow_loads(&fin_only, swerve, DVec3::ZERO).0.y;
        let turning = crossflow_loads(&fin_only, swerve, om).0.y;
        doc_close(&what("fin side force ratio"), n(5), turning / still);
    }
}
