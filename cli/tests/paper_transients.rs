//! The paper's transient results from the nonlinear 6-DOF plant, run in process.

use std::path::PathBuf;

use runtime::inproc;

fn scenario(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../configs/scenarios")
        .join(format!("{name}.toml"))
}

fn run(name: &str, set: &[&str]) -> inproc::BatchResult {
    let set: Vec<String> = set.iter().map(|s| s.to_string()).collect();
    let (sc, pilot) = inproc::load(&scenario(name), &set).unwrap_or_else(|e| panic!("{e:#}"));
    inproc::run(&sc, &pilot).unwrap_or_else(|e| panic!("{e:#}"))
}

#[test]
fn weick_tricycle_damps_its_launch_yaw_within_2_s_and_rolls_straight() {
    let r = run("weick_tricycle", &[]);
    let first = &r.states[0];
    assert!(
        (first.sideslip_rad.to_degrees() + 10.0).abs() < 0.01,
        "launched 10 deg yawed"
    );
    for s in r.states.iter().filter(|s| s.time_s >= 2.0) {
        assert!(
            s.sideslip_rad.to_degrees().abs() < 0.5,
            "sideslip {} at {}",
            s.sideslip_rad.to_degrees(),
            s.time_s
        );
        assert!(
            s.r_rps.to_degrees().abs() < 2.0,
            "yaw rate {} at {}",
            s.r_rps.to_degrees(),
            s.time_s
        );
    }
    let last = r.states.last().unwrap();
    assert!(last.ground_speed_fps > 1.0, "still rolling");
    assert!(r.summary.peak_heading_deg.abs() < 25.0, "no ground loop");
}

#[test]
fn weick_tailwheel_hits_its_caster_stop_ground_loops_through_180_deg_and_ends_turned_round() {
    let r = run("weick_tailwheel", &[]);
    // The castering tail wheel (gear 0) runs to its negative 30 deg stop.
    let min_caster = r
        .states
        .iter()
        .map(|s| s.wheels[0].steer_rad.to_degrees())
        .fold(0.0, f64::min);
    assert!(
        (min_caster + 30.0).abs() < 0.01,
        "caster reached {min_caster}"
    );
    // It diverges to the right and passes 180 deg of heading within about a second.
    let t180 = r
        .states
        .iter()
        .find(|s| s.heading_rad.to_degrees() >= 180.0)
        .map(|s| s.time_s);
    let t180 = t180.expect("the model never turned through 180 deg");
    // The paper: under 1 s. The dry runway's friction circle (0.8 Fz, below the 1.26 Fz of the
    // paper's 10 deg truncation) and the rolling friction the wheels keep while their side
    // force saturates slow it: 1.22 s (0.90 s with mu_max 1.26, docs/physics.md).
    assert!(t180 < 1.3, "180 deg reached at {t180} s");
    // The paper goes on: "This puts it into the tricycle gear configuration, and it damps to
    // a stable heading, rolling backward." The model moves tail first (body u < 0) before it
    // comes to rest, turned round, and stays there.
    let first_back = r
        .states
        .iter()
        .find(|s| s.u_fps < -0.1)
        .map(|s| s.time_s)
        .expect("never moved tail first");
    assert!(first_back < t180 + 0.1, "tail first at {first_back} s");
    let rest = r.summary.rest_time_s.expect("comes to rest");
    assert!(rest > first_back && rest < 2.0, "at rest from {rest} s");
    let last = r.states.last().unwrap();
    let psi = last.heading_rad.to_degrees();
    assert!(psi > 180.0 && psi < 200.0, "ends at {psi} deg");
    assert!(
        (psi - r.summary.peak_heading_rolling_deg).abs() < 1.0,
        "no yaw at rest: {psi} vs {}",
        r.summary.peak_heading_rolling_deg
    );
}

/// Heading departure after the doublet: (peak |heading|, final |heading|, time |heading| > 90 deg).
fn doublet(xn: f64) -> (f64, f64, Option<f64>) {
    let set = format!("aircraft.gear[0].xn_ft={xn}");
    let r = run("sgs_1_34_doublet", &[&set]);
    let t90 = r
        .states
        .iter()
        .find(|s| s.heading_rad.to_degrees().abs() > 90.0)
        .map(|s| s.time_s);
    (
        r.summary.peak_heading_deg.abs(),
        r.summary.final_heading_deg.abs(),
        t90,
    )
}

#[test]
fn sailplane_doublet_aft_gear_stable_forward_gear_divergent() {
    // Paper Fig. 10: "stable for the two rearmost gear locations, but progressively divergent
    // with more forward gear locations".
    let xns = [-0.49, 0.49, 1.0, 1.5];
    let runs = xns.map(doublet);
    for (xn, &(peak, fin, t90)) in xns.iter().zip(&runs).take(2) {
        assert!(
            fin < 0.1 * peak,
            "XN {xn}: heading {peak} -> {fin} should recover"
        );
        assert!(t90.is_none());
    }
    // Progressively: the peak heading grows with each step forward, and the ground-looping
    // +1.5 ft leaves far more heading behind than the recovering +0.49 ft.
    let peaks = runs.map(|r| r.0);
    assert!(
        peaks.windows(2).all(|w| w[0] < w[1]),
        "peak heading: {peaks:?}"
    );
    assert!(runs[1].1 < runs[3].1, "heading left at the end: {runs:?}");
    // +1.0 ft sits on the linear boundary at 56-70 ft/s, where the physical aligning torque
    // and the cross-flow weathervaning tip it to a slow recovery (the paper shows it divergent;
    // docs/physics.md, paper claims): whether it ends with more or less heading than +0.49 ft
    // is not asserted either way.
    // +1.5 ft ground-loops.
    let (peak15, _, t90) = runs[3];
    assert!(
        peak15 > 180.0 && t90.is_some_and(|t| t < 12.0),
        "XN 1.5: peak {peak15}, 90 deg at {t90:?}"
    );
}

#[test]
fn centerline_rudder_loop_prevents_divergence_at_every_gear_position() {
    for xn in [-0.49, 0.49, 1.0, 1.5] {
        let set = format!("aircraft.gear[0].xn_ft={xn}");
        let r = run("sgs_1_34_centerline", &[&set]);
        let s = &r.summary;
        assert!(
            s.rudder_saturation_time_s.is_none(),
            "XN {xn}: rudder saturated"
        );
        assert!(!s.left_runway, "XN {xn}: left the runway");
        assert!(
            s.peak_heading_deg.abs() < 10.0 && s.final_heading_deg.abs() < 1.0,
            "XN {xn}: {s:?}"
        );
    }
}

#[test]
fn simulate_refuses_unknown_override_keys() {
    let e = inproc::load(
        &scenario("sgs_1_34_doublet"),
        &["aircraft.gear[0].xn_in=1".into()],
    )
    .err()
    .unwrap();
    assert!(format!("{e:#}").contains("unknown key `xn_in`"), "{e:#}");
    let e = inproc::load(&scenario("sgs_1_34_doublet"), &["duration=3".into()])
        .err()
        .unwrap();
    assert!(format!("{e:#}").contains("unknown key `duration`"), "{e:#}");
    let e = inproc::load(&scenario("sgs_1_34_doublet"), &["dt_s=0".into()])
        .err()
        .unwrap();
    assert!(
        format!("{e:#}").contains("dt_s") && format!("{e:#}").contains("[0.00001, 0.05]"),
        "{e:#}"
    );
}

#[test]
fn simulate_takes_side_part_overrides_and_refuses_bad_ones_with_exit_2() {
    let (sc, _) = inproc::load(
        &scenario("sgs_1_34_doublet"),
        &["aircraft.aero.side_parts[2].cd=1.0".into()],
    )
    .unwrap_or_else(|e| panic!("{e:#}"));
    assert_eq!(sc.aircraft.aero.side_parts()[2].cd, 1.0);
    let out = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("side_parts_bad");
    for (set, key, range) in [
        (
            "aircraft.aero.side_parts[0].area_ft2=-31",
            "aero.side_parts[0].area_ft2",
            "[0.001, 100000] ft^2",
        ),
        (
            "aircraft.aero.side_parts[1].cd=-0.5",
            "aero.side_parts[1].cd",
            "[0, 3]",
        ),
    ] {
        let o = std::process::Command::new(env!("CARGO_BIN_EXE_rollout"))
            .args(["simulate", scenario("sgs_1_34_doublet").to_str().unwrap()])
            .args(["--set", set, "--out", out.to_str().unwrap()])
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{set}: {err}");
        assert!(
            err.contains("sgs_1_34.toml") && err.contains(key) && err.contains(range),
            "{set}: {err}"
        );
    }
}

#[test]
fn batch_runs_are_deterministic() {
    let a = run("sgs_1_34_centerline", &["duration_s=3"]);
    let b = run("sgs_1_34_centerline", &["duration_s=3"]);
    assert_eq!(a.csv, b.csv);
}

fn swerve(set: &[&str], believed_xn_ft: Option<f64>) -> inproc::BatchResult {
    let set: Vec<String> = set.iter().map(|s| s.to_string()).collect();
    let (sc, pilot) = inproc::load(&scenario("sgs_1_34_bank_into_swerve"), &set).unwrap();
    let mut ctx = pilot_model::PilotContext::of(&sc.aircraft);
    if let Some(x) = believed_xn_ft {
        ctx.main_xn_ft = x;
    }
    inproc::run_with_context(&sc, &pilot, ctx).unwrap()
}

/// The bank commanded while the swerve is left (heading negative) and the rudder saturated.
fn bank_during_swerve(r: &inproc::BatchResult) -> f64 {
    let banks: Vec<f64> = r
        .states
        .iter()
        .filter(|s| {
            s.flags & bridge::messages::state_flags::RUDDER_SATURATED != 0
                && s.heading_rad < 0.0
                && s.ground_speed_fps > 10.0
        })
        .map(|s| s.bank_rad.to_degrees())
        .collect();
    assert!(!banks.is_empty(), "no saturated left swerve");
    banks.iter().sum::<f64>() / banks.len() as f64
}

#[test]
fn bank_into_swerve_keeps_a_forward_gear_sailplane_on_the_runway() {
    let with = swerve(&[], None);
    let s = &with.summary;
    assert!(
        s.rudder_saturation_time_s.is_some(),
        "the rudder must saturate: {s:?}"
    );
    assert!(!s.left_runway, "with the bank it stays on: {s:?}");
    assert!(
        bank_during_swerve(&with) < -3.0,
        "left bank into the left swerve"
    );
    assert!(
        s.peak_bank_deg.abs() <= 10.5,
        "bank limited by ground clearance"
    );
    let without = swerve(&["pilot.swerve.enabled=false"], None);
    assert!(
        without.summary.left_runway,
        "without the bank it leaves: {:?}",
        without.summary
    );
}

#[test]
fn a_held_bank_yaws_the_nose_away_from_the_low_wing_ahead_of_the_gear_and_toward_it_behind() {
    // The paper's mechanism, with no pilot sign rule in the loop: rudder locked, no wind, the
    // aileron loop holding a 10 deg left bank. The lift's horizontal part pushes the c.g. left
    // and the main wheel holds the airframe: about a wheel ahead of the c.g. that swings the
    // tail left (nose right), about one behind it swings the nose left.
    let heading_after = |xn: f64| -> f64 {
        let set = [
            format!("aircraft.gear[0].xn_ft={xn}"),
            "wind.doublet_fps=0".into(),
            "pilot.aileron.bank_target_deg=-10".into(),
            "duration_s=4".into(),
        ];
        let set: Vec<&str> = set.iter().map(String::as_str).collect();
        let r = run("sgs_1_34_doublet", &set);
        let last = r.states.last().unwrap();
        assert!(last.bank_rad.to_degrees() < -8.0, "bank held");
        last.heading_rad.to_degrees()
    };
    let ahead = heading_after(0.49);
    let behind = heading_after(-0.49);
    assert!(ahead > 0.5, "wheel ahead: nose right, heading {ahead}");
    assert!(behind < -0.5, "wheel behind: nose left, heading {behind}");
}

#[test]
fn for_an_aft_main_gear_banking_into_the_swerve_is_worse_than_away() {
    let aft = ["aircraft.gear[0].xn_ft=-0.49"];
    let right = swerve(&aft, None);
    assert!(!right.summary.left_runway, "{:?}", right.summary);
    // A pilot who banks into the swerve as if the wheel were ahead does worse.
    let wrong = swerve(&aft, Some(0.49));
    let dy = |r: &inproc::BatchResult| r.summary.peak_lateral_offset_ft.abs();
    assert!(
        dy(&wrong) > dy(&right),
        "into the swerve {} ft vs away {} ft",
        dy(&wrong),
        dy(&right)
    );
}
