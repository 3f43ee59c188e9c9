//! Wheels that spin (`tire_model = "brush"`): lock-up, stops, parking, slopes, spin-up and
//! energy, each against a closed form or an invariant rather than a value the code chose.

use std::path::PathBuf;

use glam::{DMat3, DVec3};
use plant::aircraft::Aircraft;
use plant::controls::Controls;
use plant::dynamics::{Initial, Plant};
use plant::surface::{Runway, Surface};
use plant::units::G_FPS2;

const DT_S: f64 = 0.001;

fn path(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../configs/aircraft")
        .join(name)
}

/// The aircraft on its wheels alone: its engines, whose idle thrust would push it, taken off
/// (these are the wheels' claims; `landing.rs` has the engines').
fn aircraft(name: &str, set: &[&str]) -> Aircraft {
    let set: Vec<String> = set.iter().map(|s| s.to_string()).collect();
    let mut ac = Aircraft::load_with(&path(name), &set).unwrap_or_else(|e| panic!("{e}"));
    ac.engines.clear();
    ac
}

fn brakes(pedal: f64) -> Controls {
    Controls {
        brake_left: pedal,
        brake_right: pedal,
        ..Controls::default()
    }
}

/// Kinetic, gravitational and stored (strut springs, treads in their linear range, wheel
/// spin) energy of the plant, ft lbf, gravity's potential measured from the runway frame's
/// origin along the runway's gravity.
fn energy(p: &Plant) -> f64 {
    let ac = p.aircraft();
    let x = &p.state;
    let m = ac.mass.mass_slug;
    let w = x.omega_rps;
    let rot = 0.5
        * (ac.mass.ixx_slug_ft2 * w.x * w.x
            + ac.mass.iyy_slug_ft2 * w.y * w.y
            + ac.mass.izz_slug_ft2 * w.z * w.z
            - 2.0 * ac.mass.ixz_slug_ft2 * w.x * w.z);
    let ke = 0.5 * m * x.vel_fps.length_squared() + rot;
    let pe = -m * G_FPS2 * p.runway().gravity_dir().dot(x.pos_ft);
    let rm = DMat3::from_quat(x.att);
    let out = p.wheel_outputs();
    let mut stored = 0.0;
    for (i, g) in ac.gear.iter().enumerate() {
        let pos = DVec3::new(g.xn_ft, g.yn_ft, g.zn_ft);
        let pen = x.pos_ft.z + rm.row(2).dot(pos);
        if pen > 0.0 {
            stored += 0.5 * g.strut_stiffness_lbf_per_ft * pen * pen;
        }
        if let Some(wh) = &g.wheel {
            let z = x.stick_ft[i];
            let (kx, ky) = (
                wh.slip_stiffness / wh.relaxation_length_long_ft,
                g.y_alpha_per_rad / wh.relaxation_length_ft,
            );
            stored += 0.5 * out[i].fz_lbf * (kx * z.x * z.x + ky * z.y * z.y);
            stored += 0.5 * wh.inertia_slug_ft2 * x.wheel_omega_radps[i].powi(2);
        }
    }
    ke + pe + stored
}

/// The largest one-tick change of any loaded wheel's horizontal force, as a share of its load,
/// and when.
struct Steps {
    last: Option<[plant::state::WheelOutput; plant::aircraft::MAX_GEAR]>,
    worst: f64,
    at_s: f64,
}

impl Steps {
    fn new() -> Self {
        Steps {
            last: None,
            worst: 0.0,
            at_s: 0.0,
        }
    }

    fn see(&mut self, p: &Plant) {
        let w = p.wheel_outputs();
        if let Some(l) = self.last {
            for i in 0..p.gear_count() {
                let fz = w[i].fz_lbf.max(l[i].fz_lbf);
                if fz > 1.0 {
                    let d = (w[i].fx_lbf - l[i].fx_lbf).hypot(w[i].fy_lbf - l[i].fy_lbf) / fz;
                    if d > self.worst {
                        self.worst = d;
                        self.at_s = p.time_s;
                    }
                }
            }
        }
        self.last = Some(w);
    }
}

/// Where the two main wheels' contact points are over the runway, ft.
fn mains(p: &Plant) -> [DVec3; 2] {
    let m = DMat3::from_quat(p.state.att);
    [0, 1].map(|i| {
        let g = &p.aircraft().gear[i];
        let at = p.state.pos_ft + m * DVec3::new(g.xn_ft, g.yn_ft, g.zn_ft);
        DVec3::new(at.x, at.y, 0.0)
    })
}

#[test]
fn a_cessna_without_anti_skid_on_wet_locks_its_mains_and_they_stay_locked_to_the_stop() {
    let ac = aircraft("cessna_182.toml", &[]);
    let mut p = Plant::new(&ac, &Initial::rolling(85.0), &Runway::of(Surface::Wet)).unwrap();
    let mut steps = Steps::new();
    let mut locked_at = None;
    let mut k = 0u64;
    while !p.at_rest() {
        // Full pedal, pressed over a quarter of a second as a foot does.
        let t = k as f64 * DT_S;
        p.set_controls(brakes((t / 0.25).min(1.0)));
        p.step(DT_S);
        steps.see(&p);
        let b = p.wheel_brakes();
        if locked_at.is_none() && b[0].locked && b[1].locked {
            locked_at = Some(p.ground_velocity_fps().x);
        }
        if let Some(v) = locked_at {
            assert!(
                b[0].locked && b[1].locked,
                "a main unlocked at {} ft/s after locking at {v}",
                p.ground_velocity_fps().x
            );
        }
        k += 1;
        assert!(k < 60_000, "no stop in 60 s");
    }
    let v_lock = locked_at.expect("the mains never locked");
    eprintln!(
        "locked at {v_lock:.1} ft/s, stopped at {:.2} s after {:.1} ft; worst one-tick step {:.4} Fz at {:.3} s",
        p.time_s, p.state.pos_ft.x, steps.worst, steps.at_s
    );
    assert!(v_lock > 70.0, "locked only at {v_lock} ft/s");
    // Lock-up and the stop included, no wheel's force jumps by a hundredth of its load.
    assert!(
        steps.worst < 0.01,
        "a {} Fz step in one tick at {} s",
        steps.worst,
        steps.at_s
    );
    // Stopped, it stays stopped: once the treads have sprung back from the last of the skid
    // (their deflection at full sliding, about 0.03 ft), its main wheels move less than a
    // thousandth of a foot over the ground in 10 s.
    for _ in 0..2_000 {
        p.step(DT_S);
        steps.see(&p);
    }
    let x0 = mains(&p);
    for _ in 0..10_000 {
        p.step(DT_S);
        steps.see(&p);
    }
    for (a, b) in x0.iter().zip(mains(&p)) {
        assert!((b - *a).length() < 1e-3, "a main moved {:?}", b - *a);
    }
    assert!(
        steps.worst < 0.01,
        "after the stop, a {} Fz step at {} s",
        steps.worst,
        steps.at_s
    );
}

#[test]
fn lift_locks_a_lightly_loaded_wheel_that_the_same_pedal_does_not_lock_at_lower_speed() {
    // Pedal 0.63: 240 lbf ft of brake on each main, on wet. At 40 ft/s a main carries about
    // 840 lbf while braking (the braking moves load to the nose) and returns more than that:
    // it rolls. At 85 ft/s the wing's lift has taken another tenth of its load: the same
    // brake holds more than the ground gives back, and it locks at speed.
    let ac = aircraft("cessna_182.toml", &[]);
    let run = |speed: f64| {
        let mut p = Plant::new(&ac, &Initial::rolling(speed), &Runway::of(Surface::Wet)).unwrap();
        let lift_free = p.wheel_outputs()[0].fz_lbf;
        p.set_controls(brakes(0.63));
        while p.ground_velocity_fps().x > 10.0 {
            p.step(DT_S);
            if p.wheel_brakes()[0].locked {
                return (true, lift_free);
            }
        }
        (false, lift_free)
    };
    let (fast, fz_fast) = run(85.0);
    let (slow, fz_slow) = run(40.0);
    assert!(
        fz_fast < 0.9 * fz_slow,
        "lift unloads: {fz_fast} vs {fz_slow}"
    );
    assert!(fast, "locks at speed from 85 ft/s");
    assert!(!slow, "rolls down to 10 ft/s from 40 ft/s");
}

#[test]
fn a_wheel_meeting_the_runway_at_rest_spins_up_as_the_constant_load_closed_form_says() {
    // A main wheel at rest under a moving aircraft slides at mu Fz until it turns at the
    // ground's speed: I dw/dt = R (mu - mu_roll) Fz, so with the load held it reaches
    // w = u (1 - S) / R after t = I u (1 - S) / (R^2 (mu - mu_roll) Fz). The pitch inertia is
    // made huge so the load stays what it was, and friction independent of sliding speed
    // (mu_slide = mu_max) so that mu is one number.
    let ac = aircraft(
        "cessna_182.toml",
        &["mass.iyy_slug_ft2=1e9", "mass.ixx_slug_ft2=1e9"],
    );
    let mu = 0.6;
    let runway = Runway {
        mu_max: mu,
        mu_slide: mu,
        ..Runway::of(Surface::Dry)
    };
    let u = 85.0;
    let mut p = Plant::new(&ac, &Initial::rolling(u), &runway).unwrap();
    p.stop_wheels();
    let g = &ac.gear[0];
    let w = g.wheel.unwrap();
    let fz = p.wheel_outputs()[0].fz_lbf;
    // Until the slip ratio falls to twice where the brush stops sliding whole (3 mu / C_x in
    // theoretical slip): the whole patch slides until then.
    let sigma = 2.0 * 3.0 * mu / w.slip_stiffness;
    let s_end = sigma / (1.0 + sigma);
    let (mut t_end, mut drag_sum, mut n) = (None, 0.0, 0);
    for _ in 0..200 {
        p.step(DT_S);
        let o = p.wheel_outputs()[0];
        if o.slip_ratio <= s_end {
            t_end = Some(p.time_s);
            break;
        }
        drag_sum += -o.fx_lbf / o.fz_lbf;
        n += 1;
    }
    let t = t_end.expect("never spun up");
    eprintln!("spin-up {t:.4} s to S = {s_end:.3}, load {fz:.0} lbf");
    let u_end = p.ground_velocity_fps().x;
    let closed = w.inertia_slug_ft2 * 0.5 * (u + u_end) * (1.0 - s_end)
        / (w.radius_ft * w.radius_ft * (mu - g.mu) * fz);
    let drag = drag_sum / n as f64;
    eprintln!("closed form {closed:.4} s; mean drag {drag:.4} Fz against {mu}");
    assert!(
        (t - closed).abs() < 0.05 * closed,
        "spin-up {t} s, closed form {closed} s"
    );
    assert!(
        (drag - mu).abs() < 0.05 * mu,
        "spin-up drag {drag} Fz, closed form {mu}"
    );
    // And it keeps rolling with the ground afterwards, no longer sliding.
    for _ in 0..500 {
        p.step(DT_S);
    }
    assert!(p.wheel_outputs()[0].slip_ratio.abs() < 0.01);
}

/// The Cessna parked, brakes as `pedal`, on a runway sloping `slope_pct` uphill along x.
fn parked(slope_pct: f64, pedal: f64) -> Plant {
    let ac = aircraft("cessna_182.toml", &[]);
    let runway = Runway::of(Surface::Dry).with_slopes(slope_pct, 0.0);
    let mut p = Plant::new(&ac, &Initial::rolling(0.0), &runway).unwrap();
    p.set_controls(brakes(pedal));
    for _ in 0..5_000 {
        p.step(DT_S);
    }
    p
}

#[test]
fn parked_on_a_one_percent_slope_it_is_held_and_setting_or_releasing_the_brakes_does_no_work() {
    let mut p = parked(1.0, 0.0);
    let (x0, e0) = (p.state.pos_ft, energy(&p));
    p.set_controls(brakes(1.0));
    for _ in 0..5_000 {
        p.step(DT_S);
    }
    let (x1, e1) = (p.state.pos_ft, energy(&p));
    p.set_controls(brakes(0.0));
    for _ in 0..5_000 {
        p.step(DT_S);
    }
    let (x2, e2) = (p.state.pos_ft, energy(&p));
    eprintln!(
        "setting moved {:.2e} ft, releasing {:.2e} ft; energy {:.2e} and {:.2e} ft lbf",
        (x1 - x0).length(),
        (x2 - x1).length(),
        e1 - e0,
        e2 - e1
    );
    assert!((x1 - x0).length() < 1e-3, "setting moved {:?}", x1 - x0);
    assert!((x2 - x1).length() < 1e-3, "releasing moved {:?}", x2 - x1);
    assert!(
        (e1 - e0).abs() < 1e-3 && (e2 - e1).abs() < 1e-3,
        "{e0} {e1} {e2}"
    );
    // Held with the brakes set for a minute.
    p.set_controls(brakes(1.0));
    let x3 = p.state.pos_ft;
    for _ in 0..60_000 {
        p.step(DT_S);
    }
    assert!((p.state.pos_ft - x3).length() < 1e-3);
}

#[test]
fn a_slope_steeper_than_the_rolling_resistance_rolls_it_away_unless_the_brakes_hold_it() {
    // 3 % of the weight down the slope against 0.02 of it in rolling resistance: it rolls
    // back down (toward -x) at about (0.03 - 0.02) g, and the brakes hold it.
    let free = parked(3.0, 0.0);
    let v = free.ground_velocity_fps().x;
    let want = -(0.03 / 1.03f64.sqrt().max(1.0) - 0.02) * G_FPS2 * 5.0;
    assert!(
        v < 0.5 * want && v > 1.5 * want,
        "rolls back at {v} ft/s, about {want}"
    );
    let held = parked(3.0, 1.0);
    assert!(held.ground_velocity_fps().length() < 1e-3);
    assert!(held.wheel_brakes()[0].locked && held.wheel_brakes()[1].locked);
}

#[test]
fn with_no_thrust_and_no_wind_the_energy_never_rises() {
    // A braked stop on wet, and the rolling and parking after it.
    let ac = aircraft("cessna_182.toml", &[]);
    let mut p = Plant::new(&ac, &Initial::rolling(40.0), &Runway::of(Surface::Wet)).unwrap();
    let mut last = energy(&p);
    let mut worst_rise = 0.0f64;
    for k in 0..20_000 {
        let t = k as f64 * DT_S;
        p.set_controls(brakes(if t < 2.0 { 0.0 } else { (t - 2.0).min(1.0) }));
        p.step(DT_S);
        let e = energy(&p);
        worst_rise = worst_rise.max(e - last);
        last = e;
    }
    assert!(p.at_rest());
    eprintln!("largest one-tick energy rise {worst_rise:.2e} ft lbf");
    assert!(
        worst_rise < 1e-3,
        "the energy rose by {worst_rise} ft lbf in one tick"
    );
}

#[test]
fn at_zero_slip_the_brush_law_has_the_paper_laws_slopes_so_the_linear_model_holds() {
    // The linearized plant of the Cessna and the 747 under the brush law against the same
    // aircraft under the paper's law, whose slopes are the paper's Eqs. 6 and 9 by
    // construction: the two laws' A matrices agree.
    // At exactly zero slip: no rolling resistance, which under the brush law takes its share
    // of the grip (mu / (3 mu_max) of the cornering slope, 0.8 % on dry) as any longitudinal
    // force does.
    for (file, speed, units) in [
        ("cessna_182.toml", 40.0, 3),
        ("boeing_747_100.toml", 100.0, 5),
    ] {
        let trim = plant::linearize::Trim::rolling(speed);
        let rw = Runway::of(Surface::Dry);
        let free: Vec<String> = (0..units).map(|i| format!("gear[{i}].mu=0")).collect();
        let free: Vec<&str> = free.iter().map(String::as_str).collect();
        let paper_set: Vec<&str> = free.iter().copied().chain(["tire_model=paper"]).collect();
        let brush = plant::linearize::linearize(&aircraft(file, &free), &rw, &trim).unwrap();
        let paper = plant::linearize::linearize(&aircraft(file, &paper_set), &rw, &trim).unwrap();
        for r in 0..2 {
            for c in 0..2 {
                let (a, b) = (brush.a[r][c], paper.a[r][c]);
                // The brush's |sigma| sigma term leaves central differences of step h off by
                // h C / (3 mu) (3e-4 here): the slopes at zero are the same.
                assert!(
                    (a - b).abs() < 1e-3 * b.abs().max(1e-3),
                    "{file} A[{r}][{c}]: brush {a} paper {b}"
                );
            }
        }
    }
}

/// The Cessna 182 with its nose wheel a free caster (the review's experiment: omega 20 rad/s,
/// zeta 0.5, 30 deg stops) instead of steered by the pedals.
fn cessna_with_free_caster() -> Aircraft {
    let text = std::fs::read_to_string(path("cessna_182.toml")).unwrap();
    let text = text
        .replace("kind = \"steerable\"", "kind = \"castering\"")
        .replace(
            "steer_max_deg = 11.0               # POH 182T: about 11 deg each side through the pedals",
            "caster_omega_rad_per_s = 20.0\ncaster_zeta = 0.5\ncaster_stop_deg = 30.0",
        )
        .replace(
            "steer_deg_per_rudder_deg = 0.46    # assumed: linear linkage, full pedal (24 deg rudder) gives 11 deg",
            "",
        );
    Aircraft::from_toml_str(&path("cessna_182.toml"), &text).unwrap_or_else(|e| panic!("{e}"))
}

#[test]
fn a_free_caster_at_rest_passes_no_more_side_force_than_its_rolling_friction() {
    // Parked braked in a 30 kt crosswind: a steered nose wheel holds its share of the side
    // load; a free caster turns on its pivot instead and passes at most mu Fz (the paper's
    // Eq. 8: castering wheels contribute mu where fixed ones contribute y_alpha).
    let park = |ac: &Aircraft| {
        let mut p = Plant::new(ac, &Initial::rolling(0.0), &Runway::of(Surface::Dry)).unwrap();
        p.set_controls(brakes(1.0));
        for k in 0..20_000 {
            let ramp = (k as f64 * DT_S / 2.0).min(1.0);
            p.set_wind(DVec3::new(0.0, 50.6 * ramp, 0.0));
            p.step(DT_S);
        }
        let w = p.wheel_outputs()[2];
        (w.fy_lbf.abs() / w.fz_lbf, p)
    };
    let steered = park(&aircraft("cessna_182.toml", &[]));
    let caster = park(&cessna_with_free_caster());
    let mu = caster.1.aircraft().gear[2].mu;
    eprintln!(
        "nose side force: steered {:.4} Fz, free caster {:.4} Fz (its mu {mu})",
        steered.0, caster.0
    );
    assert!(caster.0 <= mu * (1.0 + 1e-6), "caster {} Fz", caster.0);
    assert!(steered.0 > 2.0 * mu, "steered {} Fz", steered.0);
    // Held, not drifting: the mains take what the caster does not.
    assert!(caster.1.at_rest());
}

#[test]
fn camber_thrust_needs_a_rolling_tire() {
    // Banked 3 deg right (held: no settling), no wind: the mains' side force summed over 0.2 s
    // with their camber slope against without it. Rolling, camber pushes right, toward the
    // lean; parked with the brakes set, the two runs are the same to the bit: a tire that does
    // not roll has no camber thrust.
    let side = |speed: f64, y_gamma: &str| {
        // Brakes that bite at once, so that the mains are held from the first tick.
        let set: Vec<String> = (0..2)
            .flat_map(|i| {
                [
                    format!("gear[{i}].y_gamma_per_rad={y_gamma}"),
                    format!("gear[{i}].brake_time_constant_s=0.001"),
                ]
            })
            .collect();
        let set: Vec<&str> = set.iter().map(String::as_str).collect();
        let ac = aircraft("cessna_182.toml", &set);
        let ic = Initial {
            bank_rad: 3f64.to_radians(),
            settle_pitch: false,
            ..Initial::rolling(speed)
        };
        let mut p = Plant::new(&ac, &ic, &Runway::of(Surface::Dry)).unwrap();
        if speed == 0.0 {
            p.set_controls(brakes(1.0));
        }
        let mut sum = 0.0;
        for _ in 0..200 {
            p.step(DT_S);
            let w = p.wheel_outputs();
            sum += w[0].fy_lbf + w[1].fy_lbf;
        }
        sum
    };
    let rolling = side(40.0, "0.5") - side(40.0, "0");
    assert!(rolling > 0.0, "rolling: camber adds {rolling} lbf");
    assert_eq!(
        side(0.0, "0.5").to_bits(),
        side(0.0, "0").to_bits(),
        "camber on the braked mains at rest"
    );
}
