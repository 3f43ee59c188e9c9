//! The nonlinear plant of a scenario linearized about a steady roll, beside the analytic models
//! (`rollout linearize`), and the centerline loop of its pilot closed on it (`rollout pilot-loop`).

use std::path::Path;

use pilot_model::config::PilotConfig;
use pilot_model::margin::{CenterlineLoop, Margins};
use plant::linear::{self, CasterModel, RolloutModel};
use plant::linearize::{Linearized, Trim};
use runtime::scenario::Scenario;

use crate::error::{AnalysisError, Result};

/// The linearization of one scenario at one speed and the analytic models beside it.
pub struct Linearization {
    /// The scenario (its aircraft, and whether the pitch was settled).
    pub scenario: Scenario,
    /// The speed, ft/s.
    pub speed_fps: f64,
    /// The nonlinear plant's linearization.
    pub plant: Linearized,
    /// The analytic 2-DOF model built with the plant's own static wheel loads.
    pub analytic: RolloutModel,
    /// The 2-DOF model extended by each caster's angle and rate.
    pub caster_model: CasterModel,
    /// |plant root - analytic root| / |analytic root|, per root.
    pub relative_difference: Vec<f64>,
    /// The same of the full Jacobian's roots against the caster model's.
    pub relative_difference_full: Vec<f64>,
}

/// The scenario's roll at `speed_fps`: its initial pitch, settled as `initial.settle_pitch` says.
fn trim(sc: &Scenario, speed_fps: f64, tail_wheel_locked: bool) -> Trim {
    Trim {
        speed_fps,
        pitch_rad: sc.initial.pitch_rad,
        settle_pitch: sc.initial.settle_pitch,
        tail_wheel_locked,
    }
}

/// The relative difference of each plant root from the model's, matched by sort order.
fn root_rows(plant: &[linear::Root], model: &[linear::Root]) -> Vec<f64> {
    plant
        .iter()
        .zip(model)
        .map(|(n, a)| (n.re - a.re).hypot(n.im - a.im) / a.re.hypot(a.im))
        .collect()
}

/// Linearizes the plant of `scenario` (with `overrides`) about a steady roll at `speed_fps`,
/// settled as the scenario's `initial.settle_pitch` says.
pub fn linearize(scenario: &Path, overrides: &[String], speed_fps: f64) -> Result<Linearization> {
    let sc = Scenario::load(scenario, overrides)?;
    let ac = &sc.aircraft;
    let lin = plant::linearize::linearize(ac, &sc.runway, &trim(&sc, speed_fps, false))?;
    let analytic = linear::rollout_model_with_loads(ac, speed_fps, &lin.wheel_loads_lbf)?;
    let caster_model = linear::caster_model(ac, speed_fps, &lin.wheel_loads_lbf)?;
    let relative_difference = root_rows(&lin.roots, &analytic.roots);
    let relative_difference_full = root_rows(&lin.roots_full, &caster_model.roots);
    Ok(Linearization {
        scenario: sc,
        speed_fps,
        plant: lin,
        analytic,
        caster_model,
        relative_difference,
        relative_difference_full,
    })
}

/// The centerline loop of a scenario's pilot closed on the plant's linearization.
pub struct PilotLoop {
    /// The scenario.
    pub scenario: Scenario,
    /// Its pilot file.
    pub pilot: PilotConfig,
    /// The speed, ft/s.
    pub speed_fps: f64,
    /// The plant's linearization (with the pilot's tail-wheel lock).
    pub plant: Linearized,
    /// The loop's crossovers and delay margin.
    pub margins: Margins,
}

/// Closes the centerline loop of the pilot of `scenario` (with `overrides`) on the plant's
/// linearization at `speed_fps`; an error when the pilot's rudder is locked.
pub fn pilot_loop(scenario: &Path, overrides: &[String], speed_fps: f64) -> Result<PilotLoop> {
    let (sc, cfg) = runtime::inproc::load(scenario, overrides)?;
    if !cfg.rudder.centerline {
        return Err(AnalysisError::RudderLocked {
            pilot: sc.pilot_path.clone(),
        });
    }
    let lin = plant::linearize::linearize(
        &sc.aircraft,
        &sc.runway,
        &trim(&sc, speed_fps, cfg.tail_wheel_locked),
    )?;
    let lp = CenterlineLoop::new(
        lin.a,
        lin.b_rudder,
        speed_fps,
        &cfg.rudder,
        &cfg.human,
        sc.dt_s,
    );
    let m = lp.margins()?;
    Ok(PilotLoop {
        scenario: sc,
        pilot: cfg,
        speed_fps,
        plant: lin,
        margins: m,
    })
}
