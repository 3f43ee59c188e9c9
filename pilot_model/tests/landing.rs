//! The `[landing]` technique closed on the real plant: the 747 touching down in a crab, the
//! nose lowered, the reversers and the into-wind aileron, each against a criterion the pilot's
//! code does not compute (the plant's own pitch, heading, offset, wheel loads, reverser
//! positions and roll response).

use std::path::PathBuf;

use glam::DVec3;
use pilot_model::{Observation, Pilot, PilotConfig, PilotContext};
use plant::aircraft::Aircraft;
use plant::dynamics::{Initial, Plant};
use plant::surface::{Runway, Surface};
use plant::touchdown::Touchdown;

const DT_S: f64 = 0.001;
/// The shipped 747 scenario's runway: 150 ft wide.
const HALF_WIDTH_FT: f64 = 75.0;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..")
}

/// The shipped 747-100 with four engines, ground spoilers and an autobrake added (values
/// assumed for the test: JT9D-class thrust, a fan reverser, 747-class spoilers and autobrake
/// levels), whatever the shipped file has by then.
fn boeing_747() -> Aircraft {
    let path = root().join("configs/aircraft/boeing_747_100.toml");
    let mut text = std::fs::read_to_string(&path).unwrap();
    if !text.contains("[[engines]]") {
        for (name, xn, yn, zn) in [
            ("1", 0.0, -69.3, 5.0),
            ("2", 15.0, -38.7, 7.5),
            ("3", 15.0, 38.7, 7.5),
            ("4", 0.0, 69.3, 5.0),
        ] {
            text.push_str(&format!(
                r#"
[[engines]]
name = "{name}"
kind = "turbofan"
xn_ft = {xn}
yn_ft = {yn}
zn_ft = {zn}
thrust_pitch_deg = 0.0
thrust_yaw_deg = 0.0
thrust_max_lbf = 43500.0
thrust_idle_lbf = 1500.0
thrust_lapse_per_fps = 0.001
power_max_hp = 0.0
propeller_efficiency = 0.0
spool_up_s = 5.0
spool_down_s = 3.0
reverser = true
reverse_efficiency = 0.4
reverse_deploy_s = 2.0
reverse_rudder_loss = 0.1
"#
            ));
        }
    }
    if !text.contains("[spoilers]") {
        text.push_str(
            "\n[spoilers]\ncl_full = -0.6\ncd_full = 0.08\ncm_full = 0.0\ndeploy_s = 1.5\n",
        );
    }
    if !text.contains("[autobrake]") {
        text.push_str("\n[autobrake]\nintegral_time_s = 1.0\ndisarm_pedal = 0.3\n");
        for (name, a) in [
            ("1", 4.0),
            ("2", 5.0),
            ("3", 7.2),
            ("4", 9.0),
            ("max", 11.0),
        ] {
            text.push_str(&format!(
                "\n[[autobrake.levels]]\nname = \"{name}\"\ndecel_fps2 = {a}\n"
            ));
        }
    }
    Aircraft::from_toml_str(&path, &text).unwrap_or_else(|e| panic!("{e}"))
}

fn pilot_file(name: &str) -> PathBuf {
    root().join("configs/pilots").join(name)
}

/// One tick of a closed-loop run.
#[derive(Debug, Clone, Copy)]
struct Sample {
    t_s: f64,
    obs: Observation,
    aileron_rad: f64,
    /// Mean reverser position of the engines, 0..1.
    reverser_pos: f64,
    /// Sum of the engines' net thrust, lbf.
    thrust_lbf: f64,
    autobrake_engaged: bool,
}

/// Flies `plant` with `cfg` for up to `t_max_s` (stopping once slower than 5 ft/s).
fn fly(mut plant: Plant, cfg: PilotConfig, t_max_s: f64) -> Vec<Sample> {
    let ctx = PilotContext::of(plant.aircraft());
    let mut pilot = Pilot::new(cfg, ctx, DT_S);
    let mut out = Vec::new();
    let n = (t_max_s / DT_S) as u64;
    for k in 0..n {
        let obs = Observation::of_plant(&plant);
        let c = pilot.command(&obs);
        let states = plant.engine_states();
        let reverser_pos =
            states.iter().map(|s| s.reverser_pos).sum::<f64>() / states.len().max(1) as f64;
        out.push(Sample {
            t_s: k as f64 * DT_S,
            obs,
            aileron_rad: c.aileron_rad,
            reverser_pos,
            thrust_lbf: plant.engine_thrust_lbf().iter().sum(),
            autobrake_engaged: plant.autobrake_state().engaged,
        });
        if obs.ground_speed_fps < 5.0 && k > 1000 {
            break;
        }
        plant.set_controls(c);
        plant.step(DT_S);
    }
    out
}

/// The 747 touching down at 240 ft/s, 2 ft/s sink, at `pitch_deg` in a crab of `crab_deg`
/// (nose left of the track for a negative crab), flown by the wind across the runway that
/// makes the crab the wind correction (no sideslip).
fn touchdown_747(crab_deg: f64, pitch_deg: f64) -> Plant {
    let ac = boeing_747();
    let airspeed_fps = 240.0;
    let crab = crab_deg.to_radians();
    // Air along the heading: (s, -w) parallel to (cos crab, sin crab) with s^2 + w^2 = V^2
    // (the sink's part neglected): the wind from the left for a crab to the left.
    let wind = DVec3::new(0.0, -airspeed_fps * crab.sin(), 0.0);
    let td = Touchdown {
        airspeed_fps,
        sink_fps: 2.0,
        crab_rad: crab,
        track_rad: 0.0,
        pitch_rad: pitch_deg.to_radians(),
        bank_rad: 0.0,
        y_ft: 0.0,
        x_ft: 0.0,
    };
    Plant::touchdown(&ac, &td, &Runway::of(Surface::Dry), wind).unwrap()
}

/// The first sample at or after which `f` holds.
fn first(run: &[Sample], f: impl Fn(&Sample) -> bool) -> &Sample {
    run.iter().find(|s| f(s)).expect("never reached")
}

fn landing_747() -> (PilotConfig, Vec<Sample>) {
    let cfg = PilotConfig::load(&pilot_file("transport_landing.toml"), &[]).unwrap();
    let run = fly(touchdown_747(-5.0, 5.0), cfg.clone(), 40.0);
    (cfg, run)
}

/// Whether a 747 unit of the plant's output carries load: unit 0 is the nose, 1 to 4 the
/// mains (the file's order).
fn mains_loaded(s: &Sample) -> bool {
    s.obs.wheel_fz_lbf[1..5].iter().any(|&f| f > 0.0)
}
fn nose_loaded(s: &Sample) -> bool {
    s.obs.wheel_fz_lbf[0] > 0.0
}

#[test]
fn a_747_touching_down_in_a_5_deg_crab_decrabs_within_seconds_and_stays_on_the_runway() {
    let (_, run) = landing_747();
    assert!(
        run[0].obs.heading_rad.to_degrees() < -4.9,
        "starts in the crab"
    );
    let aligned = first(&run, |s| s.obs.heading_rad.abs() < 1.0f64.to_radians());
    let peak_ft = run.iter().map(|s| s.obs.y_ft.abs()).fold(0.0, f64::max);
    eprintln!(
        "aligned at {:.2} s; peak offset {peak_ft:.1} ft",
        aligned.t_s
    );
    assert!(
        aligned.t_s < 3.0,
        "heading within 1 deg at {} s",
        aligned.t_s
    );
    assert!(peak_ft < HALF_WIDTH_FT, "peak offset {peak_ft} ft");
}

#[test]
fn the_747_s_nose_comes_down_at_about_the_rate_asked() {
    let (cfg, run) = landing_747();
    let l = cfg.landing.unwrap();
    let rate_dps = l.nose_lowering_rate_deg_per_s;
    // From the plant's own wheel loads and pitch: the lowering starts the delay after the
    // mains' first load and ends when the nose wheel carries load.
    let mains = first(&run, mains_loaded);
    let start = first(&run, |s| s.t_s >= mains.t_s + l.nose_lowering_delay_s);
    let nose = first(&run, nose_loaded);
    let td_deg = run[0].obs.pitch_rad.to_degrees();
    let (p0, p1) = (
        start.obs.pitch_rad.to_degrees(),
        nose.obs.pitch_rad.to_degrees(),
    );
    let mean_dps = (p0 - p1) / (nose.t_s - start.t_s);
    // The pitch rate the plant integrates, over the second half of the lowering.
    let mid = 0.5 * (start.t_s + nose.t_s);
    let window: Vec<f64> = run
        .iter()
        .filter(|s| s.t_s >= mid && s.t_s < nose.t_s)
        .map(|s| -s.obs.q_rps.to_degrees())
        .collect();
    let q_dps = window.iter().sum::<f64>() / window.len() as f64;
    eprintln!(
        "mains {:.3} s, lowering from {:.3} s at {p0:.2} deg (touchdown {td_deg:.2}), nose {:.3} s at {p1:.2} deg: {mean_dps:.2} deg/s, q {q_dps:.2} deg/s",
        mains.t_s, start.t_s, nose.t_s
    );
    // Held meanwhile: within 1.5 deg of the touchdown pitch until the lowering starts.
    assert!(td_deg - p0 < 1.5, "{td_deg} -> {p0}");
    assert!((mean_dps / rate_dps - 1.0).abs() < 0.2, "{mean_dps} deg/s");
    assert!((q_dps / rate_dps - 1.0).abs() < 0.2, "{q_dps} deg/s");
}

#[test]
fn the_747_s_reversers_deploy_once_the_nose_wheel_is_down_and_come_to_idle_by_60_kt() {
    let (cfg, run) = landing_747();
    let l = cfg.landing.unwrap();
    let nose = first(&run, nose_loaded);
    // The plant's reversers: stowed until the nose wheel carries load, then deployed.
    assert!(
        run.iter()
            .filter(|s| s.t_s <= nose.t_s)
            .all(|s| s.reverser_pos == 0.0)
    );
    let deployed = first(&run, |s| s.reverser_pos == 1.0);
    assert!(deployed.t_s > nose.t_s);
    let peak_lbf = run.iter().map(|s| -s.thrust_lbf).fold(0.0, f64::max);
    // Below 60 kt the reverse thrust spools down to idle reverse: a small part of the peak
    // within a few spool time constants.
    let slow = first(&run, |s| s.obs.ground_speed_fps < l.reverse_idle_speed_fps);
    let later = first(&run, |s| s.t_s >= slow.t_s + 8.0);
    eprintln!(
        "nose {:.2} s, deployed {:.2} s, peak reverse {peak_lbf:.0} lbf, 60 kt at {:.2} s, thrust {:.0} then {:.0} lbf",
        nose.t_s, deployed.t_s, slow.t_s, slow.thrust_lbf, later.thrust_lbf
    );
    assert!(
        slow.thrust_lbf < -0.8 * peak_lbf,
        "full reverse down to 60 kt"
    );
    assert!(
        later.thrust_lbf.abs() < 0.1 * peak_lbf,
        "{}",
        later.thrust_lbf
    );
    assert!(
        later.reverser_pos == 1.0,
        "idle reverse keeps the reversers deployed"
    );
    // The autobrake selected reached the plant: it engaged on the mains.
    assert!(run.iter().any(|s| s.autobrake_engaged));
}

#[test]
fn with_the_wind_from_the_left_the_into_wind_aileron_rolls_left_and_the_bank_follows() {
    let ac = Aircraft::load(&root().join("configs/aircraft/boeing_747_100.toml")).unwrap();
    let runway = Runway::of(Surface::Dry);
    // The wind blowing toward +y (to the right): from the left.
    let wind = DVec3::new(0.0, 30.0, 0.0);
    let run = |k: f64| {
        let mut plant = Plant::new(&ac, &Initial::rolling(200.0), &runway).unwrap();
        plant.set_wind(wind);
        let set = [format!("landing.aileron_into_wind_rad_per_rad={k}")];
        let cfg = PilotConfig::load(&pilot_file("transport_landing.toml"), &set).unwrap();
        fly(plant, cfg, 4.0)
    };
    let (with, without) = (run(1.0), run(0.0));
    assert!(
        with[0].obs.sideslip_rad < 0.0,
        "air from the left: negative sideslip"
    );
    assert!(with[0].aileron_rad < 0.0, "{}", with[0].aileron_rad);
    assert_eq!(without[0].aileron_rad, 0.0);
    let mean_bank = |r: &[Sample]| {
        let tail = &r[r.len() / 2..];
        tail.iter().map(|s| s.obs.bank_rad).sum::<f64>() / tail.len() as f64
    };
    let (b_with, b_without) = (mean_bank(&with), mean_bank(&without));
    eprintln!(
        "bank {:.3} deg with, {:.3} deg without",
        b_with.to_degrees(),
        b_without.to_degrees()
    );
    // The roll-left aileron banks the aircraft further left (toward the wind) than the
    // wings-level loop alone leaves it.
    assert!(b_with < b_without, "{b_with} vs {b_without}");
}
