//! `rollout._rollout.Sim`: a scenario's plant stepped from Python, tick by tick, through the one
//! plant wrapper every run uses ([`runtime::sim::Sim`]). The caller is the pilot and the gust:
//! a command or wind sample applied at tick `k` answers the state of tick `k` and acts on the
//! step from `k` to `k + 1`, exactly as the tick loop applies the in-process pilot's and gust's
//! answers (checked and clamped by [`runtime::sim::Sim::check_command`], counted the same way).
//! No physics here: angles are converted between degrees (the Python edge) and radians (the
//! plant) and nothing else.

use std::path::PathBuf;

use bridge::messages::{PilotCommand, PlantState, WindSample};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use runtime::record;
use runtime::scenario::Scenario;

use crate::{RolloutError, py_err};

/// A scenario's plant at its initial condition, stepped by the caller (`rollout.Sim`).
#[pyclass(module = "rollout._rollout")]
pub struct Sim {
    sim: runtime::sim::Sim,
    gear_names: Vec<String>,
}

/// The state-message fields the time-series columns leave out, in the units given by the name.
fn extra_fields(s: &PlantState) -> [(&'static str, f64); 12] {
    let d = f64::to_degrees;
    [
        ("z_ft", s.z_ft),
        ("w_fps", s.w_fps),
        ("roll_rate_dps", d(s.p_rps)),
        ("pitch_rate_dps", d(s.q_rps)),
        ("quat_w", s.quat_w),
        ("quat_x", s.quat_x),
        ("quat_y", s.quat_y),
        ("quat_z", s.quat_z),
        ("wind_x_fps", s.wind_x_fps),
        ("wind_z_fps", s.wind_z_fps),
        ("wheel_count", f64::from(s.wheel_count)),
        ("rejected_commands", s.rejected_commands as f64),
    ]
}

#[pymethods]
impl Sim {
    /// Loads `scenario` with `KEY=VALUE` overrides (as `rollout simulate --set`) and sets its
    /// plant up at the initial condition, tick 0. The scenario's pilot and wind are not run:
    /// the caller applies the controls and the wind.
    #[new]
    fn new(py: Python<'_>, scenario: PathBuf, overrides: Vec<String>) -> PyResult<Self> {
        py.detach(|| -> anyhow::Result<Self> {
            let sc = Scenario::load(&scenario, &overrides)?;
            let sim = runtime::sim::Sim::new(&sc)
                .map_err(|e| runtime::error::RuntimeError::plant_setup(&sc, e))?;
            let gear_names = sc.aircraft.gear.iter().map(|g| g.name.clone()).collect();
            Ok(Sim { sim, gear_names })
        })
        .map_err(py_err)
    }

    /// Applies a pilot command answering the current tick; a control not given keeps its
    /// current value. Angles in degrees (the plant's `*_rad` fields of
    /// `plant::controls::Controls`), brakes 0..1. A non-finite value is refused (RolloutError,
    /// the previous controls held, counted in `rejected_commands`); a value past the aircraft's
    /// limit is clamped and counted. Returns the names of the clamped fields.
    #[pyo3(signature = (*, rudder_deg=None, aileron_deg=None, elevator_deg=None,
                        nose_steer_deg=None, brake_left=None, brake_right=None,
                        tail_wheel_locked=None))]
    #[allow(clippy::too_many_arguments)]
    fn apply_controls(
        &mut self,
        rudder_deg: Option<f64>,
        aileron_deg: Option<f64>,
        elevator_deg: Option<f64>,
        nose_steer_deg: Option<f64>,
        brake_left: Option<f64>,
        brake_right: Option<f64>,
        tail_wheel_locked: Option<bool>,
    ) -> PyResult<Vec<&'static str>> {
        let now = self.sim.plant.controls();
        let rad = |deg: Option<f64>, keep: f64| deg.map_or(keep, f64::to_radians);
        let cmd = PilotCommand {
            tick: self.sim.tick(),
            rudder_rad: rad(rudder_deg, now.rudder_rad),
            aileron_rad: rad(aileron_deg, now.aileron_rad),
            elevator_rad: rad(elevator_deg, now.elevator_rad),
            nose_steer_rad: rad(nose_steer_deg, now.nose_steer_rad),
            brake_left: brake_left.unwrap_or(now.brake_left),
            brake_right: brake_right.unwrap_or(now.brake_right),
            tail_wheel_locked: u32::from(tail_wheel_locked.unwrap_or(now.tail_wheel_locked)),
            // The levers, the spoiler arming, the autobrake and the center brake as they are.
            ..runtime::sim::controls_command(&now)
        };
        let tick = cmd.tick;
        let (controls, clamped) = self
            .sim
            .check_command(&cmd)
            .map_err(|e| RolloutError::new_err(e.to_string()))?;
        self.sim.apply_controls(controls, tick);
        Ok(clamped
            .names()
            .map(|n| match n {
                "rudder_rad" => "rudder_deg",
                "aileron_rad" => "aileron_deg",
                "elevator_rad" => "elevator_deg",
                "nose_steer_rad" => "nose_steer_deg",
                other => other,
            })
            .collect())
    }

    /// Applies a wind sample answering the current tick: the runway-frame wind, ft/s (x along
    /// the runway, y to its right, z down). A non-finite one is refused (RolloutError) and the
    /// last wind held.
    #[pyo3(signature = (*, wind_x_fps=0.0, wind_y_fps=0.0, wind_z_fps=0.0))]
    fn apply_wind(&mut self, wind_x_fps: f64, wind_y_fps: f64, wind_z_fps: f64) -> PyResult<()> {
        let w = WindSample {
            tick: self.sim.tick(),
            wind_x_fps,
            wind_y_fps,
            wind_z_fps,
            ..WindSample::default()
        };
        if self.sim.apply_wind(&w) {
            Ok(())
        } else {
            Err(RolloutError::new_err(format!(
                "wind ({wind_x_fps}, {wind_y_fps}, {wind_z_fps}) ft/s is not finite; last wind held"
            )))
        }
    }

    /// Steps the plant `steps` ticks (one RK4 step each) with the controls and wind held, the
    /// GIL released.
    #[pyo3(signature = (steps=1))]
    fn advance(&mut self, py: Python<'_>, steps: u64) {
        let sim = &mut self.sim;
        py.detach(|| {
            for _ in 0..steps {
                sim.advance();
            }
        });
    }

    /// The state message of the current tick as a dict: the `timeseries.csv` columns of
    /// `rollout simulate` (angles in degrees, `w<k>_*` per wheel, `e<i>_*` per engine) with
    /// the values that run records, then the message's other fields (`z_ft`, `w_fps`,
    /// `roll_rate_dps`, `pitch_rate_dps`, `quat_*`, `wind_x_fps`, `wind_z_fps`, `wheel_count`,
    /// `rejected_commands`).
    fn state<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let s = self.sim.state_message();
        let (v, n) = record::row_values(&s);
        let d = PyDict::new(py);
        let header = record::header(s.wheel_count as usize, s.engine_count as usize);
        for (name, x) in header.trim_end().split(',').zip(&v[..n]) {
            d.set_item(name, *x)?;
        }
        for (name, x) in extra_fields(&s) {
            d.set_item(name, x)?;
        }
        Ok(d)
    }

    /// The run's summary so far, as the JSON `summary.json` holds.
    fn summary(&self) -> PyResult<String> {
        serde_json::to_string(&self.sim.summary()).map_err(|e| RolloutError::new_err(e.to_string()))
    }

    /// The current tick.
    #[getter]
    fn tick(&self) -> u64 {
        self.sim.tick()
    }

    /// The integration step, s.
    #[getter]
    fn dt_s(&self) -> f64 {
        self.sim.dt_s()
    }

    /// Ticks in the scenario's duration.
    #[getter]
    fn steps(&self) -> u64 {
        self.sim.steps()
    }

    /// Whether the scenario's duration has been run (or its `end_after_rest_s` at rest).
    #[getter]
    fn done(&self) -> bool {
        self.sim.done()
    }

    /// The gear units' names, in the order of the `w<k>_*` keys.
    #[getter]
    fn gear_names(&self) -> Vec<String> {
        self.gear_names.clone()
    }
}
