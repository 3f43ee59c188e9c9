//! The paper's transient results from the nonlinear 6-DOF plant, run in process.

use std::path::PathBuf;

use rollout_tests::Guarded;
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

/// The first time the heading reaches 180 deg, and the body velocity then: `(t, u, ground speed)`.
fn turned_round(r: &inproc::BatchResult) -> (f64, f64, f64) {
    let s = r
        .states
        .iter()
        .find(|s| s.heading_rad.to_degrees() >= 180.0)
        .expect("the model never turned through 180 deg");
    (s.time_s, s.u_fps, s.ground_speed_fps)
}

/// How far the model moved tail first (body u < 0), ft, and for how long, s.
fn tail_first(r: &inproc::BatchResult) -> (f64, f64) {
    let (mut dist, mut time) = (0.0, 0.0);
    for w in r.states.windows(2) {
        if w[1].u_fps < 0.0 {
            let dt = w[1].time_s - w[0].time_s;
            dist -= w[1].u_fps * dt;
            time += dt;
        }
    }
    (dist, time)
}

#[test]
fn weick_tailwheel_with_the_papers_grip_passes_180_deg_within_1_s_still_moving_base_first() {
    // The paper's tire: side force linear to its 10 deg truncation, 1.26 Fz, and no friction
    // limit below that. The loop is quicker than on dry concrete (0.8) and passes 180 deg
    // within 1 s, as the paper says, but the grip turns the track round with the heading: at
    // 180 deg the model still moves forward in its own axes (the base of the triangle
    // leading), so it never "rolls backward" in the tricycle configuration.
    let r = run(
        "weick_tailwheel",
        &[
            "runway.surface=custom",
            "runway.mu_max=1.26",
            "runway.mu_slide=1.26",
        ],
    );
    let (t180, u180, _) = turned_round(&r);
    assert!(t180 < 1.0, "180 deg at {t180} s");
    assert!(u180 > 1.0, "moving base first at 180 deg: u = {u180} ft/s");
    let (dist, _) = tail_first(&r);
    assert!(dist < 0.05, "{dist} ft tail first");
    let rest = r.summary.rest_time_s.expect("comes to rest");
    let psi = r.summary.final_heading_deg;
    assert!(
        rest < 2.5 && psi > 190.0 && psi < 210.0,
        "rest {rest} s at {psi} deg"
    );
    // On dry concrete it gets to 180 deg later and with the speed all but gone.
    let dry = run("weick_tailwheel", &[]);
    let (t180_dry, _, v180_dry) = turned_round(&dry);
    assert!(
        t180_dry > t180 + 0.2 && v180_dry < 1.5,
        "dry: {t180_dry} s, {v180_dry} ft/s"
    );
}

#[test]
fn weick_tailwheel_rolls_backward_only_with_low_rolling_friction_then_circles_on_its_stop() {
    // The paper's end state, "it damps to a stable heading, rolling backward", needs speed left
    // after the loop. Its rolling friction mu = 0.10 (five times a pneumatic tire's 0.02)
    // takes 0.1 g all the way round, on top of the tires scrubbing sideways at the friction
    // circle, and leaves the model almost stopped at 180 deg (docs/physics.md).
    let dry = run("weick_tailwheel", &[]);
    let (dist, _) = tail_first(&dry);
    assert!(dist < 0.05, "mu 0.10: {dist} ft tail first");
    let rolling = [
        "aircraft.gear[0].mu=0.02",
        "aircraft.gear[1].mu=0.02",
        "aircraft.gear[2].mu=0.02",
    ];
    let r = run("weick_tailwheel", &rolling);
    let (t180, u180, _) = turned_round(&r);
    assert!(
        t180 < 1.1 && u180 < -3.0,
        "180 deg at {t180} s, u {u180} ft/s"
    );
    let (dist, time) = tail_first(&r);
    assert!(dist > 5.0 && time > 2.5, "{dist} ft tail first in {time} s");
    assert!(r.summary.rest_time_s.is_none(), "still rolling at the end");
    // Rolling backward, the castering wheel leads: it stays on its -30 deg stop, a wheel
    // steered 30 deg, and the model circles instead of settling on a heading.
    for s in r.states.iter().filter(|s| s.time_s >= 1.4) {
        let caster = s.wheels[0].steer_rad.to_degrees();
        let r_dps = s.r_rps.to_degrees();
        assert!(
            (caster + 30.0).abs() < 0.5 && r_dps < -30.0,
            "at {} s: caster {caster} deg, yaw rate {r_dps} deg/s",
            s.time_s
        );
    }
}

/// Heading departure after the doublet: (peak |heading|, final |heading|, time |heading| > 90
/// deg, how far the heading moved over the last 5 s), deg and s.
fn doublet(xn: f64) -> (f64, f64, Option<f64>, f64) {
    let set = format!("aircraft.gear[0].xn_ft={xn}");
    let r = run("sgs_1_34_doublet", &[&set]);
    let t90 = r
        .states
        .iter()
        .find(|s| s.heading_rad.to_degrees().abs() > 90.0)
        .map(|s| s.time_s);
    let end = r.states.last().unwrap();
    let before = r
        .states
        .iter()
        .rev()
        .find(|s| s.time_s <= end.time_s - 5.0)
        .unwrap();
    (
        r.summary.peak_heading_deg.abs(),
        r.summary.final_heading_deg.abs(),
        t90,
        (end.heading_rad - before.heading_rad).to_degrees().abs(),
    )
}

#[test]
fn sailplane_doublet_aft_gear_stable_forward_gear_divergent() {
    // Paper Fig. 10: "stable for the two rearmost gear locations, but progressively divergent
    // with more forward gear locations".
    let xns = [-0.49, 0.49, 1.0, 1.5];
    let runs = xns.map(doublet);
    // Stable: the heading comes most of the way back and stops moving (heading itself has no
    // restoring moment in still air, so where it settles depends on the path: with each side
    // part's own cross-flow the +0.49 ft run overshoots to 13 % of its peak and holds there).
    for (xn, &(peak, fin, t90, last5)) in xns.iter().zip(&runs).take(2) {
        assert!(
            fin < 0.2 * peak && last5 < 0.02 * peak,
            "XN {xn}: heading {peak} -> {fin}, moving {last5} deg in the last 5 s: should recover"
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
    let (peak15, _, t90, _) = runs[3];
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
            .output_within(std::time::Duration::from_secs(60));
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{set}: {err}");
        assert!(
            err.contains("sgs_1_34.toml") && err.contains(key) && err.contains(range),
            "{set}: {err}"
        );
    }
}

/// A batch run is a function of its inputs: two separate `rollout simulate` processes (other
/// address-space layouts, other hash seeds, other allocation histories) and this process write
/// the same bytes, with seeded Dryden turbulence too.
#[test]
fn batch_runs_in_separate_processes_write_the_same_bytes() {
    use rollout_tests::Guarded;
    let dryden = [
        "duration_s=3",
        "wind.turbulence_model=dryden",
        "wind.dryden_w20_fps=25.3",
        "wind.dryden_height_ft=3",
        "wind.turbulence_seed=17",
    ];
    for set in [&["duration_s=3"][..], &dryden[..]] {
        let here = run("sgs_1_34_centerline", set);
        let mut csvs = Vec::new();
        for n in 0..2 {
            let out = std::env::temp_dir().join(format!(
                "rollout-determinism-{}-{n}-{}",
                std::process::id(),
                set.len()
            ));
            let _ = std::fs::remove_dir_all(&out);
            let mut c = std::process::Command::new(env!("CARGO_BIN_EXE_rollout"));
            c.args([
                "simulate",
                scenario("sgs_1_34_centerline").to_str().unwrap(),
            ]);
            for s in set {
                c.args(["--set", s]);
            }
            let o = c
                .arg("--out")
                .arg(&out)
                .output_within(std::time::Duration::from_secs(120));
            assert!(o.status.success(), "{o:?}");
            csvs.push(std::fs::read_to_string(out.join("timeseries.csv")).unwrap());
            let _ = std::fs::remove_dir_all(&out);
        }
        assert!(here.csv.lines().count() > 100, "{set:?}");
        assert!(csvs[0] == csvs[1], "two processes differ with {set:?}");
        assert!(
            csvs[0] == here.csv,
            "a process and this one differ with {set:?}"
        );
    }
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
    // The paper's sign rule, with no pilot sign rule in the loop: rudder locked, no wind, the
    // aileron loop holding a 10 deg left bank. Banked, the main wheel's vertical reaction
    // leans with the airframe and pushes it toward the raised wing at the wheel: about a
    // wheel ahead of the c.g. that yaws the nose right, about one behind it the nose left.
    // At 3 s, 0.49 ft ahead: +60.5 ft lbf, the camber thrust taking back -30.0 and the lift's
    // ground-parallel part (the paper's mechanism) adding +11.7 (docs/physics.md, "The
    // paper's mechanisms in the model").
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

/// The yawing moments on the sailplane at one instant, about the c.g. in body axes (what the
/// yaw rate integrates), ft lbf, positive nose right; and the wing lift then.
#[derive(Debug, Clone, Copy)]
struct YawBudget {
    /// Bank, deg.
    bank_deg: f64,
    /// Main wheel vertical load, lbf.
    fz_main_lbf: f64,
    /// Main wheel XN, ft.
    xn_main_ft: f64,
    /// The main wheel's vertical reaction, leaning with the banked airframe: about
    /// `XN Fz sin(bank)`. A body-axis term: about the runway's vertical the reaction has no
    /// moment ([`RunwayYaw::main_vertical`]).
    tilted_reaction: f64,
    /// The main wheel's camber thrust `y_gamma Fz bank`, across the wheel.
    camber_thrust: f64,
    /// The rest of the main wheel's side force: its slip's.
    slip_side_force: f64,
    /// The main wheel's rolling friction and brake, along the wheel.
    along_wheel: f64,
    /// The tail wheel, all its forces.
    tail_wheel: f64,
    /// The nose and wingtip skids, all their forces.
    skids: f64,
    /// The rudder's share of the aerodynamic yawing moment.
    aero_rudder: f64,
    /// The rest of the aerodynamic yawing moment (weathervane and cross-flow, damping, aileron).
    aero_rest: f64,
    /// `(I omega_dot + omega x I omega)_z` from the plant's derivative: what the parts add to.
    total: f64,
    /// Wing lift, lbf, positive along the lift direction (upward for a positive C_L).
    lift_lbf: f64,
    /// The lift's ground-parallel part across the heading, lbf, positive to the right.
    lift_lateral_lbf: f64,
    /// The paper's corrective moment: that ground-parallel part about the main wheel's vertical
    /// axis (the c.g. is `XN` behind the wheel).
    lift_about_main: f64,
    /// The same moments about the runway's vertical through the c.g.
    runway: RunwayYaw,
    /// The parts' moment vector about the c.g. (every unit's `r x F` plus the aerodynamic
    /// moment), body axes, less the plant's `I omega_dot + omega x I omega`: the tires'
    /// aligning moments, in all three components.
    vector_residual: glam::DVec3,
    /// The body's pitch balance about its y axis, ft lbf, positive nose up: the main wheel's
    /// vertical reaction (`XN Fz cos(bank)`, nose up for a wheel ahead of the c.g.) ...
    pitch_reaction: f64,
    /// ... its rolling friction and brake, acting at the wheel's depth below the c.g. ...
    pitch_along: f64,
    /// ... the aerodynamic pitching moment ...
    pitch_aero: f64,
    /// ... and what they add to, `(I omega_dot + omega x I omega)_y`.
    pitch_total: f64,
}

/// The yawing moments about the runway's vertical (z down) through the c.g., ft lbf,
/// positive nose right: the component of the same moment vector along the runway's vertical
/// instead of the body's z axis (what the heading's angular momentum integrates).
#[derive(Debug, Clone, Copy)]
struct RunwayYaw {
    /// The main wheel's vertical reaction: a vertical force has no moment about a vertical
    /// axis.
    main_vertical: f64,
    /// The main wheel's camber thrust, ground-parallel across the wheel.
    main_camber: f64,
    /// The main wheel's slip side force.
    main_slip: f64,
    /// The main wheel's rolling friction and brake.
    main_along: f64,
    /// The tail wheel, all its forces.
    tail_wheel: f64,
    /// The nose and wingtip skids, all their forces.
    skids: f64,
    /// The aerodynamic pitching moment's elevator part (`cm_de de`, the tail load that holds
    /// the wheel-ahead airframe level), tilted by the bank: `M_elev (y_body . z_runway)`.
    pitch_elevator: f64,
    /// The rest of the pitching moment (`cm_alpha alpha`, the lift's moment about the c.g.
    /// through the static margin, and `cm_q` damping), tilted the same way.
    pitch_rest: f64,
    /// The aerodynamic yawing moment's rudder part, along the runway's vertical.
    yaw_rudder: f64,
    /// The rest of the aerodynamic yawing moment, along the runway's vertical.
    yaw_rest: f64,
    /// The aerodynamic rolling moment, tilted by the pitch.
    roll: f64,
    /// `(I omega_dot + omega x I omega)` along the runway's vertical.
    total: f64,
}

impl RunwayYaw {
    /// What the parts leave unexplained: the tires' aligning moments, and rounding.
    fn residual(&self) -> f64 {
        self.total
            - (self.main_vertical
                + self.main_camber
                + self.main_slip
                + self.main_along
                + self.tail_wheel
                + self.skids
                + self.pitch_elevator
                + self.pitch_rest
                + self.yaw_rudder
                + self.yaw_rest
                + self.roll)
    }
}

impl YawBudget {
    /// What the parts leave unexplained: the tires' aligning moments, and rounding.
    fn residual(&self) -> f64 {
        self.total
            - (self.tilted_reaction
                + self.camber_thrust
                + self.slip_side_force
                + self.along_wheel
                + self.tail_wheel
                + self.skids
                + self.aero_rudder
                + self.aero_rest)
    }
}

/// Runs a sailplane scenario (with overrides) to `t_s` and takes the yawing moment about the
/// c.g. apart with the plant's own functions: each unit's forces from
/// `Plant::wheel_outputs`, placed as `plant::contact` places them (ground-plane force along
/// and across the wheel and the vertical load at the compressed contact point), the
/// aerodynamics from `plant::aero::loads`, the total from `Plant::derivative`; and the same
/// about the runway's vertical.
fn yaw_budget(name: &str, set: &[&str], t_s: f64) -> YawBudget {
    use glam::{DMat3, DVec3};
    use plant::aircraft::GearRole;
    let mut set: Vec<String> = set.iter().map(|s| s.to_string()).collect();
    set.push(format!("duration_s={t_s}"));
    let (sc, pilot) = inproc::load(&scenario(name), &set).unwrap();
    let ctx = pilot_model::PilotContext::of(&sc.aircraft);
    let peers = inproc::InProcessPeers::of(&sc, &pilot, ctx);
    let p = inproc::run_with_peers(&sc, peers).unwrap().sim.plant;
    let ac = p.aircraft().clone();
    let x = p.state;
    let m = DMat3::from_quat(x.att);
    let mt = m.transpose();
    let down = mt.z_axis;
    let bank = p.bank_rad();
    let wheels = p.wheel_outputs();
    // Every unit of the SGS 1-34 is fixed or a skid: it rolls or slides along the body X axis.
    let fwd = DVec3::new(m.x_axis.x, m.x_axis.y, 0.0).normalize();
    let right = DVec3::new(-fwd.y, fwd.x, 0.0);
    let mut b = YawBudget {
        bank_deg: bank.to_degrees(),
        fz_main_lbf: wheels[0].fz_lbf,
        xn_main_ft: ac.gear[0].xn_ft,
        tilted_reaction: 0.0,
        camber_thrust: 0.0,
        slip_side_force: 0.0,
        along_wheel: 0.0,
        tail_wheel: 0.0,
        skids: 0.0,
        aero_rudder: 0.0,
        aero_rest: 0.0,
        total: 0.0,
        lift_lbf: 0.0,
        lift_lateral_lbf: 0.0,
        lift_about_main: 0.0,
        runway: RunwayYaw {
            main_vertical: 0.0,
            main_camber: 0.0,
            main_slip: 0.0,
            main_along: 0.0,
            tail_wheel: 0.0,
            skids: 0.0,
            pitch_elevator: 0.0,
            pitch_rest: 0.0,
            yaw_rudder: 0.0,
            yaw_rest: 0.0,
            roll: 0.0,
            total: 0.0,
        },
        vector_residual: DVec3::ZERO,
        pitch_reaction: 0.0,
        pitch_along: 0.0,
        pitch_aero: 0.0,
        pitch_total: 0.0,
    };
    // The parts' moment vector, body axes.
    let mut parts = DVec3::ZERO;
    assert_eq!(ac.gear[0].role, GearRole::Main);
    let mut main_point = DVec3::new(ac.gear[0].xn_ft, 0.0, ac.gear[0].zn_ft);
    for (i, (g, w)) in ac.gear.iter().zip(&wheels).enumerate() {
        let pos = DVec3::new(g.xn_ft, g.yn_ft, g.zn_ft);
        let pen = x.pos_ft.z + m.row(2).dot(pos);
        if pen <= 0.0 {
            continue;
        }
        let point = pos - pen * down;
        let yaw = |f_runway: DVec3| point.cross(mt * f_runway).z;
        // About the runway's vertical: the arm in runway axes, the force as it is.
        let point_rw = m * point;
        let yaw_rw = |f_runway: DVec3| point_rw.cross(f_runway).z;
        let vertical = DVec3::new(0.0, 0.0, -w.fz_lbf);
        let force = vertical + right * w.fy_lbf + fwd * w.fx_lbf;
        parts += point.cross(mt * force);
        let all = yaw(force);
        match g.role {
            GearRole::Main => {
                main_point = point;
                let camber = g.y_gamma_per_rad * w.fz_lbf * bank;
                b.tilted_reaction = yaw(vertical);
                b.camber_thrust = yaw(right * camber);
                b.slip_side_force = yaw(right * (w.fy_lbf - camber));
                b.along_wheel = yaw(fwd * w.fx_lbf);
                b.runway.main_vertical = yaw_rw(vertical);
                b.runway.main_camber = yaw_rw(right * camber);
                b.runway.main_slip = yaw_rw(right * (w.fy_lbf - camber));
                b.runway.main_along = yaw_rw(fwd * w.fx_lbf);
                b.pitch_reaction = point.cross(mt * vertical).y;
                b.pitch_along = point.cross(mt * (fwd * w.fx_lbf)).y;
                assert!(i == 0, "one main wheel");
            }
            GearRole::Tail => {
                b.tail_wheel += all;
                b.runway.tail_wheel += yaw_rw(force);
            }
            _ => {
                b.skids += all;
                b.runway.skids += yaw_rw(force);
            }
        }
    }
    let v_air = p.air_velocity_body_fps();
    let c = p.controls();
    let air = plant::aero::loads(&ac, v_air, x.omega_rps, &c);
    let no_rudder = plant::controls::Controls {
        rudder_rad: 0.0,
        ..c
    };
    let air0 = plant::aero::loads(&ac, v_air, x.omega_rps, &no_rudder);
    b.aero_rudder = air.moment_ft_lbf.z - air0.moment_ft_lbf.z;
    b.aero_rest = air0.moment_ft_lbf.z;
    parts += air.moment_ft_lbf;
    // About the runway's vertical each body component of the aerodynamic moment counts by its
    // axis's share of the vertical, `down` (the runway's z axis in body axes).
    let no_elevator = plant::controls::Controls {
        elevator_rad: 0.0,
        ..c
    };
    let air_e0 = plant::aero::loads(&ac, v_air, x.omega_rps, &no_elevator);
    let (ma, me0) = (air.moment_ft_lbf, air_e0.moment_ft_lbf);
    b.runway.pitch_elevator = (ma.y - me0.y) * down.y;
    b.runway.pitch_rest = me0.y * down.y;
    b.runway.yaw_rudder = b.aero_rudder * down.z;
    b.runway.yaw_rest = b.aero_rest * down.z;
    b.runway.roll = ma.x * down.x;
    b.pitch_aero = ma.y;
    // The lift: what the wing's C_L adds, less its induced drag, which acts along the velocity
    // in the plane of symmetry; that leaves the part normal to it.
    let mut flat = ac.clone();
    flat.aero.cl = 0.0;
    flat.aero.cl_alpha_per_rad = 0.0;
    flat.aero.cd_k = 0.0;
    let d = air.force_lbf - plant::aero::loads(&flat, v_air, x.omega_rps, &c).force_lbf;
    let sym = DVec3::new(v_air.x, 0.0, v_air.z).normalize();
    let lift = d - sym * d.dot(sym);
    let fore = if v_air.x < 0.0 { -1.0 } else { 1.0 };
    b.lift_lbf = lift.dot(DVec3::new(fore * sym.z, 0.0, -sym.x.abs()));
    b.lift_lateral_lbf = (m * lift).dot(right);
    // About the vertical through the main wheel the c.g. sits at `-point`.
    b.lift_about_main = (m * -main_point).cross(right * b.lift_lateral_lbf).z;
    let dx = p.derivative(&x, None);
    let ms = &ac.mass;
    let inertia = DMat3::from_cols(
        DVec3::new(ms.ixx_slug_ft2, 0.0, -ms.ixz_slug_ft2),
        DVec3::new(0.0, ms.iyy_slug_ft2, 0.0),
        DVec3::new(-ms.ixz_slug_ft2, 0.0, ms.izz_slug_ft2),
    );
    let w = x.omega_rps;
    let h_dot = inertia * dx.omega_rps + w.cross(inertia * w);
    b.total = h_dot.z;
    b.runway.total = down.dot(h_dot);
    b.vector_residual = parts - h_dot;
    b.pitch_total = h_dot.y;
    b
}

const NO_LIFT: [&str; 2] = ["aircraft.aero.cl=0", "aircraft.aero.cl_alpha_per_rad=0"];

#[test]
fn bank_into_swerve_keeps_the_sailplane_on_the_runway_with_no_wing_lift_at_all() {
    // The paper: "the lateral component of the tilted lift vector provides the necessary
    // yawing moment". With C_L = C_L_alpha = 0 there is no lift to tilt, and the bank still
    // keeps the sailplane on.
    let with = swerve(&NO_LIFT, None);
    let mut set = NO_LIFT.to_vec();
    set.push("pilot.swerve.enabled=false");
    let without = swerve(&set, None);
    let (a, b) = (&with.summary, &without.summary);
    assert!(a.rudder_saturation_time_s.is_some() && bank_during_swerve(&with) < -3.0);
    assert!(!a.left_runway, "no lift, banked: {a:?}");
    assert!(b.left_runway, "no lift, wings level: {b:?}");
    let (pa, pb) = (
        a.peak_lateral_offset_ft.abs(),
        b.peak_lateral_offset_ft.abs(),
    );
    assert!(pa < 0.6 * pb, "peak offset {pa} ft banked vs {pb} ft level");
}

#[test]
fn in_body_axes_the_banks_corrective_yaw_is_the_main_wheels_tilted_reaction_not_the_wing_lift() {
    for set in [&[][..], &NO_LIFT[..]] {
        let b = yaw_budget("sgs_1_34_bank_into_swerve", set, 20.0);
        // The parts add up to what the plant integrates, within the tires' aligning moments.
        assert!(
            b.residual().abs() < 1.0,
            "{set:?}: {b:?}, residual {}",
            b.residual()
        );
        assert!(b.bank_deg < -9.0, "banked left into the left swerve: {b:?}");
        // The wheel's vertical reaction, leaning with the airframe, acts across it at XN:
        // nose right, against the swerve.
        let expect = b.xn_main_ft * b.fz_main_lbf * (-b.bank_deg).to_radians().sin();
        assert!(
            b.tilted_reaction > 50.0 && (b.tilted_reaction / expect - 1.0).abs() < 0.03,
            "{set:?}: tilted reaction {} ft lbf vs XN Fz sin(bank) {expect}",
            b.tilted_reaction
        );
        // Half of it (y_gamma 0.5) is taken back by the camber thrust toward the low wing.
        let k = -b.camber_thrust / b.tilted_reaction;
        assert!(
            (k - 0.5).abs() < 0.03,
            "{set:?}: camber thrust {k} of the tilt"
        );
        if set.is_empty() {
            // The crosswind strikes the lowered wing's upper surface: negative lift, whose
            // ground-parallel part points downwind, and a moment about the wheel that is
            // small and of the wrong sign.
            assert!(b.lift_lbf < 0.0 && b.lift_lateral_lbf > 0.0, "{b:?}");
            assert!(
                b.lift_about_main < 0.0 && b.lift_about_main.abs() < 0.05 * b.tilted_reaction,
                "{b:?}"
            );
        } else {
            assert!(b.lift_lbf.abs() < 1e-9, "{b:?}");
        }
    }
}

#[test]
fn in_the_runway_frame_the_banks_yaw_is_the_tilted_pitching_couple() {
    // One moment vector, two axes: about the body's z axis (leaning with the bank) the main
    // wheel's vertical reaction has a component; about the runway's vertical it has none, and
    // the bank yaws the airframe through the nose-down moments that hold the wheel-ahead
    // airframe level (the elevator's couple, the brake's drag at the wheel's depth), tilted.
    let level = yaw_budget(
        "sgs_1_34_bank_into_swerve",
        &["pilot.swerve.enabled=false"],
        20.0,
    );
    let level_couple = level.runway.pitch_elevator + level.runway.pitch_rest;
    eprintln!("wings level, 20 s: {level:#?}");
    for (t, set) in [(18.0, &[][..]), (20.0, &[][..]), (20.0, &NO_LIFT[..])] {
        let b = yaw_budget("sgs_1_34_bank_into_swerve", set, t);
        let r = b.runway;
        eprintln!(
            "{t} s {set:?}: {b:#?}\nresiduals: body {} runway {}",
            b.residual(),
            r.residual()
        );
        // Both budgets are of the vector the plant integrates: every component of the parts'
        // sum is the plant's (I omega_dot + omega x I omega) but for the tires' aligning
        // moments, so each frame's sum is that vector's component on its axis.
        assert!(b.vector_residual.length() < 1.0, "{t} s {set:?}: {b:?}");
        assert!(
            b.residual().abs() < 1.0,
            "{t} s {set:?}: body {}",
            b.residual()
        );
        assert!(
            r.residual().abs() < 1.0,
            "{t} s {set:?}: runway {}",
            r.residual()
        );
        assert!(b.bank_deg < -9.0, "banked left into the left swerve: {b:?}");
        // A vertical force has no moment about a vertical axis.
        assert!(r.main_vertical.abs() < 1e-9, "{r:?}");
        // The elevator's couple, tilted by the bank, yaws the nose right, against the swerve;
        // wings level it does next to nothing.
        let couple = r.pitch_elevator + r.pitch_rest;
        assert!(
            r.pitch_elevator > 20.0 && couple > 20.0,
            "{t} s {set:?}: {r:?}"
        );
        assert!(
            level_couple.abs() < 0.2 * couple,
            "level {level_couple} vs {couple}"
        );
        // Where the airframe does not pitch (18 s: (I omega_dot + omega x I omega)_y is a few
        // ft lbf), the nose-down moments balance the wheel's nose-up one, so tilted they give
        // what the body axes book as the tilted reaction.
        if t == 18.0 {
            assert!(b.pitch_total.abs() < 0.02 * b.pitch_reaction, "{b:?}");
            let tilted = couple + r.main_along;
            assert!(
                (tilted / b.tilted_reaction - 1.0).abs() < 0.1,
                "couple {couple} + drag {} vs body axes' tilted reaction {}",
                r.main_along,
                b.tilted_reaction
            );
        }
    }
}

#[test]
fn camber_thrust_works_against_the_bank_so_the_peak_offset_rises_with_y_gamma() {
    let mut peaks = vec![];
    for g in [0.0, 0.5, 1.0] {
        let set = format!("aircraft.gear[0].y_gamma_per_rad={g}");
        let r = swerve(&[&set], None);
        peaks.push(r.summary.peak_lateral_offset_ft.abs());
        // The camber thrust toward the lowered wing takes back y_gamma of the tilted reaction.
        let b = yaw_budget("sgs_1_34_bank_into_swerve", &[&set], 20.0);
        let k = -b.camber_thrust / b.tilted_reaction;
        assert!((k - g).abs() < 0.03, "y_gamma {g}: camber {k} of the tilt");
    }
    assert!(
        peaks.windows(2).all(|w| w[1] > w[0] + 1.0),
        "peak offset for y_gamma 0 / 0.5 / 1.0: {peaks:?}"
    );
}

/// Runs the bank-into-swerve scenario with the main wheel at `xn` and the given overrides.
fn swerve_at(xn: f64, set: &[&str]) -> inproc::BatchResult {
    let xn = format!("aircraft.gear[0].xn_ft={xn}");
    let mut all = vec![xn.as_str()];
    all.extend_from_slice(set);
    swerve(&all, None)
}

/// The first time the tail wheel (gear 1) carries load while the sailplane rolls faster than
/// `fps`.
fn tail_wheel_down(r: &inproc::BatchResult, fps: f64) -> Option<f64> {
    r.states
        .iter()
        .find(|s| s.wheels[1].fz_lbf > 0.0 && s.ground_speed_fps > fps)
        .map(|s| s.time_s)
}

#[test]
fn forward_mains_hold_more_crosswind_by_the_tail_wheel_coming_down_not_an_earlier_bank() {
    // The README envelope: with the bank, the limit rises from 13.1 ft/s at XN +0.25 ft to
    // 17.5 at +1.5. At 15 ft/s +0.25 leaves and +1.5 stays.
    let near = swerve_at(0.25, &[]);
    let far = swerve_at(1.5, &[]);
    assert!(near.summary.left_runway && !far.summary.left_runway);
    // The rudder saturates, and the bank starts, somewhat sooner with the wheel further ahead.
    let sat = |r: &inproc::BatchResult| r.summary.rudder_saturation_time_s.unwrap();
    assert!(sat(&far) < sat(&near), "{} vs {}", sat(&far), sat(&near));
    // What differs in kind: the elevator cannot hold the tail of the +1.5 ft sailplane up,
    // and its fixed tail wheel, 16 ft behind the c.g., carries load from 13 s on, at about
    // 40 ft/s; with the wheel 0.25 ft ahead the tail stays up until the sailplane has nearly stopped.
    assert!(tail_wheel_down(&far, 30.0).is_some_and(|t| t < 15.0));
    // (It touches at 2.6 ft/s, off the runway, nearly stopped: each side part's own
    // cross-flow damps the swerve's yaw, so the sailplane is slower to stop turning.)
    assert!(tail_wheel_down(&near, 5.0).is_none());
    // Take the tail wheel's cornering away (it still carries its load): the bank starts at
    // the same instant, and the sailplane leaves.
    let no_tail = swerve_at(1.5, &["aircraft.gear[1].y_alpha_per_rad=0"]);
    assert_eq!(sat(&no_tail), sat(&far));
    assert!(no_tail.summary.left_runway, "{:?}", no_tail.summary);
}
