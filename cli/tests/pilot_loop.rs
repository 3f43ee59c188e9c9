//! The delay margin of the linearized centerline loop (`rollout pilot-loop`) against the
//! delay at which the nonlinear simulation's centerline loop loses stability.

use std::path::PathBuf;

use pilot_model::margin::CenterlineLoop;
use runtime::inproc;

/// The Cessna 182 rolling free (no brake, calm), one degree off the runway heading. Its nose
/// wheel, steered through the pedal interconnect, makes a loop whose crossover (about
/// 11 rad/s) and delay margin hardly change as the speed bleeds off (85 to 75 ft/s in these
/// 12 s), so the comparison is well conditioned.
fn overrides(delay_s: f64) -> Vec<String> {
    [
        "wind.crosswind_fps=0",
        "initial.heading_deg=1",
        "pilot.brake=0",
        "duration_s=12",
    ]
    .iter()
    .map(|s| s.to_string())
    .chain([format!("pilot.human.delay_s={delay_s}")])
    .collect()
}

fn scenario() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../configs/scenarios/cessna_182_crosswind.toml")
}

/// Whether the loop flown with `delay_s` oscillates with a growing amplitude: the yaw rate's
/// RMS over the last 4 s above its RMS over the first 2 s (the initial heading's transient).
fn unstable(delay_s: f64) -> bool {
    let (sc, pilot) = inproc::load(&scenario(), &overrides(delay_s)).unwrap();
    let r = inproc::run(&sc, &pilot).unwrap();
    let rms = |from: f64, to: f64| {
        let x: Vec<f64> = r
            .states
            .iter()
            .filter(|s| (from..to).contains(&s.time_s))
            .map(|s| s.r_rps)
            .collect();
        (x.iter().map(|v| v * v).sum::<f64>() / x.len() as f64).sqrt()
    };
    rms(8.0, 12.0) > rms(0.0, 2.0)
}

#[test]
fn the_simulated_loop_loses_stability_at_the_linearized_loop_s_delay_margin() {
    // The margin at the middle of the run's speeds.
    let (sc, pilot) = inproc::load(&scenario(), &overrides(0.0)).unwrap();
    let lin = plant::linearize::linearize(
        &sc.aircraft,
        &sc.runway,
        &plant::linearize::Trim {
            speed_fps: 80.0,
            pitch_rad: sc.initial.pitch_rad,
            settle_pitch: sc.initial.settle_pitch,
            tail_wheel_locked: pilot.tail_wheel_locked,
        },
    )
    .unwrap();
    let m = CenterlineLoop::new(
        lin.a,
        lin.b_rudder,
        80.0,
        &pilot.rudder,
        &pilot.human,
        sc.dt_s,
    )
    .margins()
    .unwrap();
    assert!(m.stable_no_delay, "{m:?}");
    let linear = m.critical_pilot_delay_s.unwrap();
    // Bisection on the nonlinear simulation, to 1 ms.
    let (mut lo, mut hi) = (0.5 * linear, 2.0 * linear);
    assert!(!unstable(lo) && unstable(hi), "no bracket in [{lo}, {hi}]");
    while hi - lo > 0.001 {
        let mid = 0.5 * (lo + hi);
        if unstable(mid) {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    let simulated = 0.5 * (lo + hi);
    eprintln!("critical pilot delay: linearized {linear:.4} s, simulated {simulated:.4} s");
    assert!(
        (simulated / linear - 1.0).abs() < 0.10,
        "linearized {linear} s, simulated {simulated} s"
    );
}
