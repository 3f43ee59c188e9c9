//! Braking on a slippery runway in a crosswind (issue 32): the 747-100 on ice, full brake with
//! anti-skid, calm and in a 30 ft/s crosswind. Braking takes the tires' grip from cornering,
//! so the braked aircraft drifts further downwind than one rolling free, stops about as soon
//! as in calm air, and a pilot who lets go of the brakes while the drift grows gets the
//! cornering back and holds it less far out.

use std::path::PathBuf;

use runtime::inproc;

/// The 747 crosswind scenario on ice, without turbulence, at full brake, with `set` on top.
fn run(set: &[&str]) -> inproc::BatchResult {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../configs/scenarios/boeing_747_crosswind.toml");
    let mut all: Vec<String> = [
        "duration_s=150",
        "runway.surface=ice",
        "wind.turbulence_model=none",
        "wind.dryden_w20_fps=0",
        "wind.dryden_height_ft=0",
        "wind.turbulence_seed=0",
        "pilot.brake=1.0",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect();
    all.extend(set.iter().map(|s| s.to_string()));
    let (sc, pilot) = inproc::load(&path, &all).unwrap_or_else(|e| panic!("{e:#}"));
    inproc::run(&sc, &pilot).unwrap_or_else(|e| panic!("{e:#}"))
}

/// Where the run came to rest, ft along the runway.
fn stop_ft(r: &inproc::BatchResult) -> f64 {
    assert!(r.summary.rest_time_s.is_some(), "no stop: {:?}", r.summary);
    r.states.last().unwrap().x_ft
}

/// The farthest the c.g. got downwind (to the right, where a wind from the left blows), ft.
fn downwind_ft(r: &inproc::BatchResult) -> f64 {
    r.states.iter().map(|s| s.y_ft).fold(f64::MIN, f64::max)
}

/// Mean braking and side force of the four main bogies over their load, above 100 ft/s.
fn grip_shares(r: &inproc::BatchResult) -> (f64, f64) {
    let (mut fx, mut fy, mut n) = (0.0, 0.0, 0.0);
    for s in r.states.iter().filter(|s| s.ground_speed_fps > 100.0) {
        for w in s.wheels[1..5].iter().filter(|w| w.fz_lbf > 0.0) {
            fx += -w.fx_lbf / w.fz_lbf;
            fy += w.fy_lbf.abs() / w.fz_lbf;
            n += 1.0;
        }
    }
    (fx / n, fy / n)
}

#[test]
fn on_ice_in_a_crosswind_braking_costs_cornering_and_letting_go_of_the_brakes_holds_the_drift() {
    let calm = run(&["wind.crosswind_fps=0"]);
    let braked = run(&[]);
    let free = run(&["pilot.brake=0"]);
    let release = run(&["pilot.brake_release.offset_ft=20"]);
    let (calm_x, braked_x) = (stop_ft(&calm), stop_ft(&braked));
    let (fx_calm, _) = grip_shares(&calm);
    let (fx_xw, fy_xw) = grip_shares(&braked);
    let cycles = anti_skid_cycles(&braked);
    eprintln!(
        "stop: calm {calm_x:.0} ft, crosswind {braked_x:.0} ft; mains above 100 ft/s: braking {fx_calm:.4} Fz calm, {fx_xw:.4} Fz with {fy_xw:.4} Fz of side force in the crosswind"
    );
    eprintln!(
        "downwind: braked {:.1} ft, free {:.1} ft, released past 20 ft {:.1} ft (ends at {:.1} ft); anti-skid {cycles} cycles",
        downwind_ft(&braked),
        downwind_ft(&free),
        downwind_ft(&release),
        release.states.last().unwrap().y_ft
    );
    // The stop within 20 % of the calm one: the anti-skid keeps braking with the larger share
    // of the grip (the side force gets the rest, far less than it would rolling free).
    assert!(
        (braked_x - calm_x).abs() < 0.2 * calm_x,
        "crosswind stop {braked_x} ft against {calm_x} calm"
    );
    assert!(
        fx_xw > 0.6 * fx_calm && fx_xw > fy_xw,
        "{fx_xw} {fy_xw} {fx_calm}"
    );
    // Braking takes the grip the side force needs: braked, the aircraft drifts further
    // downwind than with the brakes off.
    assert!(
        downwind_ft(&braked) > 1.3 * downwind_ft(&free),
        "braked {} free {}",
        downwind_ft(&braked),
        downwind_ft(&free)
    );
    // Letting go of the brakes while the drift grows holds it nearer the centerline, and the
    // aircraft still stops. (Whether it stays on the runway is the pilot's: this pilot brakes
    // again as soon as the drift stops growing, heading back across the centerline, and since
    // the anti-skid re-applies once the wheel has recovered it overshoots upwind past the edge;
    // docs/physics.md, the anti-skid's table.)
    assert!(downwind_ft(&release) < downwind_ft(&braked));
    assert!(release.summary.rest_time_s.is_some());
    eprintln!(
        "release run: left the runway {}, peak offset {:.1} ft",
        release.summary.left_runway, release.summary.peak_lateral_offset_ft
    );
    assert!(cycles >= 10, "{cycles} anti-skid cycles");
    // In that run, the cornering comes back while the brakes are off: the mains' side force
    // over their load, above 60 ft/s, with the brakes released against with them on.
    let (off, on) = (side_share(&release, false), side_share(&release, true));
    eprintln!("mains' side force / load in the release run: brakes off {off:.4}, on {on:.4}");
    assert!(off > 1.3 * on, "brakes off {off}, on {on}");
}

/// The four main bogies' mean side force over their load above 60 ft/s, over the ticks with
/// the pedals down (`braked`) or up.
fn side_share(r: &inproc::BatchResult, braked: bool) -> f64 {
    let (mut sum, mut n) = (0.0, 0.0);
    for s in r
        .states
        .iter()
        .filter(|s| s.ground_speed_fps > 60.0 && (s.brake_left > 0.5) == braked)
    {
        for w in s.wheels[1..5].iter().filter(|w| w.fz_lbf > 0.0) {
            sum += w.fy_lbf.abs() / w.fz_lbf;
            n += 1.0;
        }
    }
    assert!(
        n > 0.0,
        "no tick with the brakes {}",
        if braked { "on" } else { "off" }
    );
    sum / n
}

/// How many times the first main bogie's anti-skid let its wheel spin back up from a skid
/// (slip past 0.1, then under 0.02) while the aircraft rolled faster than 20 ft/s.
fn anti_skid_cycles(r: &inproc::BatchResult) -> usize {
    let (mut n, mut skid) = (0, false);
    for s in r.states.iter().filter(|s| s.ground_speed_fps > 20.0) {
        let slip = s.wheels[1].slip_ratio;
        if !skid && slip > 0.1 {
            skid = true;
        } else if skid && slip < 0.02 {
            skid = false;
            n += 1;
        }
    }
    n
}
