//! The Cessna 182 and Boeing 747-100 crosswind scenarios: outcomes that follow from the
//! physics of the runway surface, not from a tuned number.

use std::path::PathBuf;

use runtime::inproc;

fn run(name: &str, surface: &str) -> inproc::BatchResult {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../configs/scenarios")
        .join(format!("{name}.toml"));
    let set = vec![format!("runway.surface={surface}")];
    let (sc, pilot) = inproc::load(&path, &set).unwrap_or_else(|e| panic!("{e:#}"));
    inproc::run(&sc, &pilot).unwrap_or_else(|e| panic!("{e:#}"))
}

/// The largest share of the tire's vertical load any wheel asked of the runway.
fn peak_friction_used(r: &inproc::BatchResult) -> f64 {
    force_shares(r, None).into_iter().fold(0.0, f64::max)
}

/// The share of its vertical load each loaded wheel's tire force takes, at every recorded
/// state: of the wheels `only` lists, or of all of them.
fn force_shares(r: &inproc::BatchResult, only: Option<&[usize]>) -> Vec<f64> {
    r.states
        .iter()
        .flat_map(|s| {
            let wheels = s.active_wheels();
            (0..wheels.len())
                .filter(move |i| only.is_none_or(|o| o.contains(i)))
                .map(move |i| wheels[i])
        })
        .filter(|w| w.fz_lbf > 0.0)
        .map(|w| w.fx_lbf.hypot(w.fy_lbf) / w.fz_lbf)
        .collect()
}

#[test]
fn less_runway_friction_leaves_a_larger_offset_and_a_longer_stop() {
    for name in ["cessna_182_crosswind", "boeing_747_crosswind"] {
        let dry = run(name, "dry");
        let wet = run(name, "wet");
        let snow = run(name, "snow");
        let ice = run(name, "ice");
        let off = |r: &inproc::BatchResult| r.summary.peak_lateral_offset_ft.abs();
        // The friction limit changes the forces only where some tire asks for more than it
        // (and, below it, the aligning moment through the trail, which shortens nearer the
        // limit): if no wheel on the dry runway needed 0.50 Fz, the wet runway (mu_max 0.50)
        // keeps the path within 1 %; otherwise the wet run drifts at least as far.
        if peak_friction_used(&dry) < 0.5 {
            assert!(
                (off(&wet) - off(&dry)).abs() < 0.01 * off(&dry),
                "{name}: wet {} dry {}",
                off(&wet),
                off(&dry)
            );
        } else {
            assert!(
                off(&wet) >= off(&dry),
                "{name}: wet {} dry {}",
                off(&wet),
                off(&dry)
            );
        }
        // Snow and ice cannot hold the crosswind's side force as dry concrete does.
        assert!(
            off(&dry) < off(&snow) && off(&dry) < off(&ice),
            "{name}: peak offset dry {} snow {} ice {}",
            off(&dry),
            off(&snow),
            off(&ice)
        );
        // Ice is used to its sliding friction and never past its peak: under the brush law a
        // sliding tire gets the friction of its sliding speed, between the two.
        let ice_mu = plant::surface::Surface::Ice;
        let used = peak_friction_used(&ice);
        assert!(
            used > ice_mu.mu_slide() && used <= ice_mu.mu_max() * (1.0 + 1e-9),
            "{name}: ice used to {used}"
        );
        // Braking is bounded by the same circle: the icy run is still rolling at the end.
        assert!(dry.summary.final_speed_fps < 1.0, "{name}: stops on dry");
        assert!(
            ice.summary.final_speed_fps > 10.0,
            "{name}: still at {} ft/s on ice",
            ice.summary.final_speed_fps
        );
    }
}

#[test]
fn a_brake_without_anti_skid_locks_on_ice_and_one_with_it_cycles_about_the_peak() {
    // The Cessna's pilot asks 0.6 x 800 lbf ft of each main brake, no anti-skid: more than ice
    // gives back (0.08 x 1200 lbf x 0.67 ft, about 64 lbf ft), so its mains lock and slide at
    // the friction of their sliding speed, between mu_slide and mu_max. The 747's anti-skid
    // brakes never lock above 10 kt: they spin down past the peak and back up, over and over.
    let ice = plant::surface::Surface::Ice;
    let cessna = run("cessna_182_crosswind", "ice");
    let mains: Vec<_> = cessna
        .states
        .iter()
        .flat_map(|s| [s.wheels[0], s.wheels[1]])
        .filter(|w| w.fz_lbf > 0.0)
        .collect();
    let locked = mains.iter().filter(|w| w.omega_radps == 0.0).count();
    assert!(
        locked > mains.len() / 2,
        "Cessna mains locked in {locked} of {} samples",
        mains.len()
    );
    for w in mains.iter().filter(|w| w.omega_radps == 0.0) {
        let share = w.fx_lbf.hypot(w.fy_lbf) / w.fz_lbf;
        assert!(
            share > ice.mu_slide() - 1e-9 && share <= ice.mu_max() + 1e-9,
            "a locked main at {share} of its load"
        );
        assert!((w.slip_ratio - 1.0).abs() < 0.05, "locked: {w:?}");
    }
    let jumbo = run("boeing_747_crosswind", "ice");
    let mut cycles = 0;
    let mut skidding = false;
    for s in jumbo.states.iter().filter(|s| s.ground_speed_fps > 20.0) {
        for w in &s.wheels[1..5] {
            assert!(
                w.omega_radps > 0.0,
                "a 747 main locked at {} ft/s",
                s.ground_speed_fps
            );
        }
        let slip = s.wheels[1].slip_ratio;
        if !skidding && slip > 0.1 {
            skidding = true;
            cycles += 1;
        } else if skidding && slip < 0.02 {
            skidding = false;
        }
    }
    assert!(cycles >= 5, "the anti-skid cycled {cycles} times");
}

#[test]
fn the_centerline_pilot_steers_the_nose_wheel_with_the_pedals() {
    for name in ["cessna_182_crosswind", "boeing_747_crosswind"] {
        let r = run(name, "dry");
        let nose = r
            .states
            .iter()
            .map(|s| s.nose_wheel_steer_rad.to_degrees().abs())
            .fold(0.0, f64::max);
        assert!(nose > 0.1, "{name}: nose wheel used ({nose} deg)");
        assert!(!r.summary.left_runway, "{name}: {:?}", r.summary);
    }
}
