//! Numerical linearization of the nonlinear 6-DOF plant about a steady roll, for the
//! check against the analytic 2-DOF model of [`crate::linear`].
//!
//! The reference condition: wings level (bank held), speed frozen at `U0`, no wind,
//! controls neutral, the c.g. height (and, asked, the pitch) settled so the struts carry
//! weight minus lift. Only `v` and `r` (and each castering wheel's angle and rate) are
//! perturbed; every other state is held at the reference. Two Jacobians are taken by central
//! differences: `(v_dot, r_dot)` over `(v, r)` with castering wheels put at their equilibrium
//! angle for each perturbed state (the assumption behind the paper's Eq. 8), and the full
//! one over `(v, r, psi_i, psi_i_dot)` in which each caster keeps its own dynamics. The
//! settled wheel loads are returned so that the analytic model can be built with the same.
//! A lockable castering wheel held locked ([`Trim::tail_wheel_locked`]) stays straight: it is a fixed
//! wheel, with no caster state.
use glam::DVec3;

use crate::aircraft::{Aircraft, Mount};
use crate::controls::Controls;
use nalgebra::DMatrix;

use crate::dynamics::{Initial, Plant, PlantError};
use crate::linear::{Root, eigenvalues, eigenvalues_n};
use crate::state::State;
use crate::surface::Runway;

/// The linearized lateral model of the nonlinear plant.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Linearized {
    /// Reference speed, ft/s.
    pub speed_fps: f64,
    /// Main-gear XN, ft.
    pub xn_main_ft: f64,
    /// Pitch of the reference, rad (settled or given).
    pub pitch_rad: f64,
    /// Static vertical load of each wheel at the reference, lbf, in gear order.
    pub wheel_loads_lbf: Vec<f64>,
    /// `d(v_dot, r_dot)/d(v, r)` with castering wheels at equilibrium, row-major.
    pub a: [[f64; 2]; 2],
    /// Its eigenvalues, ascending by real part.
    pub roots: [Root; 2],
    /// `d(v_dot, r_dot)/d(rudder)` with castering wheels at equilibrium, (ft/s^2, rad/s^2)
    /// per rad (a steerable wheel follows the pedals through its interconnect).
    pub b_rudder: [f64; 2],
    /// The castering wheels, in state order after `(v, r)` in `a_full`.
    pub casters: Vec<String>,
    /// The full Jacobian over `(v, r, psi_1, psi_1_dot, ...)`, row-major.
    pub a_full: Vec<Vec<f64>>,
    /// Its eigenvalues, ascending by real part, then imaginary part.
    pub roots_full: Vec<Root>,
}

/// The steady roll a linearization is taken about: wings level at `speed_fps`, the other
/// controls neutral.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Trim {
    /// Ground speed, ft/s.
    pub speed_fps: f64,
    /// Pitch held, rad (the start of the settling with `settle_pitch`).
    pub pitch_rad: f64,
    /// Settle the pitch to the static balance instead of holding `pitch_rad`.
    pub settle_pitch: bool,
    /// Hold every lockable castering wheel straight (the pilot's tail-wheel lock).
    pub tail_wheel_locked: bool,
}

impl Trim {
    /// A roll at `speed_fps`, level pitch held, every castering wheel free.
    pub fn rolling(speed_fps: f64) -> Trim {
        Trim {
            speed_fps,
            pitch_rad: 0.0,
            settle_pitch: false,
            tail_wheel_locked: false,
        }
    }
}

/// Linearizes the plant of `ac` on `runway` about the steady roll `trim`.
pub fn linearize(ac: &Aircraft, runway: &Runway, trim: &Trim) -> Result<Linearized, PlantError> {
    let Trim {
        speed_fps,
        pitch_rad,
        settle_pitch,
        tail_wheel_locked,
    } = *trim;
    let mut plant = Plant::new(
        ac,
        &Initial {
            pitch_rad,
            settle_pitch,
            ..Initial::rolling(speed_fps)
        },
        runway,
    )?;
    let controls = Controls {
        tail_wheel_locked,
        ..Controls::default()
    };
    plant.set_controls(controls);
    let base = plant.state;
    let casters: Vec<usize> = ac
        .gear
        .iter()
        .enumerate()
        .filter(|(_, g)| g.mount.free_caster(&controls))
        .map(|(i, _)| i)
        .collect();
    let pos = |i: usize| DVec3::new(ac.gear[i].xn_ft, ac.gear[i].yn_ft, ac.gear[i].zn_ft);
    // Quasi-static casters: each at its equilibrium angle for the perturbed motion.
    let f = |plant: &Plant, v: f64, r: f64| -> (f64, f64) {
        let mut x: State = base;
        x.vel_fps.y = v;
        x.omega_rps = DVec3::new(0.0, 0.0, r);
        for &i in &casters {
            if let Mount::Castering(c) = ac.gear[i].mount {
                let vp = x.vel_fps + x.omega_rps.cross(pos(i));
                x.caster_rad[i] = vp.y.atan2(vp.x).clamp(-c.stop_rad, c.stop_rad);
                x.caster_rate_rps[i] = 0.0;
            }
        }
        // Brush-law treads quasi-steady, as the linear model's tire.
        let d = plant.derivative(&plant.with_steady_treads(&x), None);
        (d.vel_fps.y, d.omega_rps.z)
    };
    let (hv, hr) = (1e-4 * speed_fps.max(1.0), 1e-5);
    let (vp, vm) = (f(&plant, hv, 0.0), f(&plant, -hv, 0.0));
    let (rp, rm) = (f(&plant, 0.0, hr), f(&plant, 0.0, -hr));
    let a = [
        [(vp.0 - vm.0) / (2.0 * hv), (rp.0 - rm.0) / (2.0 * hr)],
        [(vp.1 - vm.1) / (2.0 * hv), (rp.1 - rm.1) / (2.0 * hr)],
    ];
    // Full Jacobian: every caster keeps its own angle and rate as states.
    let n = 2 + 2 * casters.len();
    let set = |x: &mut State, k: usize, h: f64| match k {
        0 => x.vel_fps.y += h,
        1 => x.omega_rps.z += h,
        _ => {
            let i = casters[(k - 2) / 2];
            if k.is_multiple_of(2) {
                x.caster_rad[i] += h;
            } else {
                x.caster_rate_rps[i] += h;
            }
        }
    };
    let out = |d: &State| -> Vec<f64> {
        let mut o = vec![d.vel_fps.y, d.omega_rps.z];
        for &i in &casters {
            o.push(d.caster_rad[i]);
            o.push(d.caster_rate_rps[i]);
        }
        o
    };
    let mut full = DMatrix::<f64>::zeros(n, n);
    for k in 0..n {
        let h = match k {
            0 => hv,
            _ => hr,
        };
        let (mut xp, mut xm) = (base, base);
        set(&mut xp, k, h);
        set(&mut xm, k, -h);
        let (dp, dm) = (
            out(&plant.derivative(&plant.with_steady_treads(&xp), None)),
            out(&plant.derivative(&plant.with_steady_treads(&xm), None)),
        );
        for r in 0..n {
            full[(r, k)] = (dp[r] - dm[r]) / (2.0 * h);
        }
    }
    // Rudder column: the same quasi-static derivative with the pedals moved either way.
    let hd = 1e-5;
    let mut at = |rudder_rad: f64| {
        // A field assignment rather than `Controls { rudder_rad, ..controls }`: rustc 1.95
        // ICEs (broken MIR) on the struct update of a struct with array fields in this closure.
        let mut c = controls;
        c.rudder_rad = rudder_rad;
        plant.set_controls(c);
        f(&plant, 0.0, 0.0)
    };
    let (dp, dm) = (at(hd), at(-hd));
    plant.set_controls(controls);
    let b_rudder = [(dp.0 - dm.0) / (2.0 * hd), (dp.1 - dm.1) / (2.0 * hd)];
    let loads = plant.wheel_outputs();
    let (_, pitch) = plant.bank_pitch_rad();
    Ok(Linearized {
        speed_fps,
        xn_main_ft: ac.main_xn_ft().unwrap_or(f64::NAN),
        pitch_rad: pitch,
        wheel_loads_lbf: loads[..ac.gear.len()].iter().map(|w| w.fz_lbf).collect(),
        roots: eigenvalues(&a),
        a,
        b_rudder,
        casters: casters.iter().map(|&i| ac.gear[i].name.clone()).collect(),
        a_full: (0..n)
            .map(|r| (0..n).map(|c| full[(r, c)]).collect())
            .collect(),
        roots_full: eigenvalues_n(&full),
    })
}
