//! One scenario's plant and what the run keeps besides the physics: the ticks of the inputs
//! being applied, the refused and clamped command counts, the fallback flag and the summary.
//! [`Sim::state_message`] builds the state of a tick, once; the tick loop ([`crate::tick`])
//! applies the inputs and calls [`Sim::advance`].

use bridge::messages::{
    MAX_WHEELS, NO_TICK, PilotCommand, PlantState, WheelState, WindSample, state_flags,
};
use glam::DVec3;
use plant::controls::{ClampedFields, ControlLimits, Controls};
use plant::dynamics::{Plant, PlantError};
use plant::state::WheelOutput;
use serde::Serialize;
use thiserror::Error;

use crate::scenario::Scenario;

/// What a finished (or running) scenario did.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Summary {
    /// Scenario name.
    pub scenario: String,
    /// The runway surface (`dry`, `wet`, `snow`, `ice` or `custom`).
    pub runway_surface: String,
    /// The friction coefficient that bounded every tire and skid force.
    pub runway_mu_max: f64,
    /// The sliding friction coefficient of a locked wheel or a skid.
    pub runway_mu_slide: f64,
    /// Simulated time, s.
    pub duration_s: f64,
    /// Ticks run.
    pub ticks: u64,
    /// Largest |heading| seen, deg, with its sign.
    pub peak_heading_deg: f64,
    /// Heading at the end, deg (unwrapped).
    pub final_heading_deg: f64,
    /// Largest |lateral offset| of the c.g., ft, with its sign.
    pub peak_lateral_offset_ft: f64,
    /// Lateral offset at the end, ft.
    pub final_lateral_offset_ft: f64,
    /// Ground speed at the end, ft/s.
    pub final_speed_fps: f64,
    /// Whether the c.g. went farther than half the runway width from the centerline.
    pub left_runway: bool,
    /// When it first did, s.
    pub left_runway_time_s: Option<f64>,
    /// When the rudder first reached its stop, s.
    pub rudder_saturation_time_s: Option<f64>,
    /// Total time the rudder spent at its stop, s.
    pub rudder_saturated_s: f64,
    /// Largest |bank|, deg, with its sign.
    pub peak_bank_deg: f64,
    /// When the aircraft came to rest for good ([`plant::dynamics::Plant::at_rest`] from then
    /// to the end), s; `None` if it was moving at the end.
    pub rest_time_s: Option<f64>,
    /// Largest |heading| while rolling (not at rest), deg, with its sign.
    pub peak_heading_rolling_deg: f64,
    /// Largest |lateral offset| while rolling (not at rest), ft, with its sign.
    pub peak_lateral_offset_rolling_ft: f64,
    /// Whether the run ended early, `end_after_rest_s` after the aircraft came to rest.
    pub ended_at_rest: bool,
    /// Commands refused for a non-finite control or a lock field neither 0 nor 1.
    pub rejected_commands: u64,
    /// Commands with a value clamped to its limit.
    pub clamped_commands: u64,
}

/// Why a pilot command was refused.
#[derive(Debug, Clone, Copy, PartialEq, Error)]
pub enum CommandRejection {
    /// A control field is NaN or infinite.
    #[error("pilot command field `{field}` is not finite ({value})")]
    NonFinite {
        /// Name of the offending field.
        field: &'static str,
        /// The offending value.
        value: f64,
    },
    /// The tail-wheel lock field is neither 0 (free) nor 1 (locked).
    #[error("pilot command field `tail_wheel_locked` is {value}; must be 0 (free) or 1 (locked)")]
    BadLock {
        /// The offending value.
        value: u32,
    },
}

/// The controls a wire command carries: a non-finite control is refused first (by name), then
/// a lock field neither 0 nor 1.
pub fn command_controls(c: &PilotCommand) -> Result<Controls, CommandRejection> {
    let mut controls = Controls {
        rudder_rad: c.rudder_rad,
        aileron_rad: c.aileron_rad,
        elevator_rad: c.elevator_rad,
        nose_steer_rad: c.nose_steer_rad,
        brake_left: c.brake_left,
        brake_right: c.brake_right,
        // PilotCommand does not carry JSBSim's center brake: 0, JSBSim's own default.
        brake_center: 0.0,
        tail_wheel_locked: false,
        ..Controls::default()
    };
    if let Some((field, value)) = controls.first_non_finite() {
        return Err(CommandRejection::NonFinite { field, value });
    }
    controls.tail_wheel_locked = match c.tail_wheel_locked {
        0 => false,
        1 => true,
        value => return Err(CommandRejection::BadLock { value }),
    };
    Ok(controls)
}

/// Refuses a command with a non-finite control or a lock field neither 0 nor 1 (a non-finite
/// control is named first); otherwise its controls clamped to `limits` and which fields the
/// clamp moved.
pub fn check_command(
    c: &PilotCommand,
    limits: &ControlLimits,
) -> Result<(Controls, ClampedFields), CommandRejection> {
    Ok(limits.clamp(&command_controls(c)?))
}

/// The inputs that acted on one step, as the run log keeps them ([`Sim::step_inputs`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepInputs {
    /// The tick the step starts from.
    pub tick: u64,
    /// Whether the controls were set at this tick (a fresh command or the fallback taking over).
    pub controls_set: bool,
    /// The controls acting on the step (clamped to the aircraft's limits).
    pub controls: Controls,
    /// The runway-frame wind acting on the step, ft/s (z down).
    pub wind_fps: [f64; 3],
    /// The tick echoed by the command being applied ([`NO_TICK`] before the first).
    pub command_tick: u64,
    /// The tick echoed by the wind sample being applied ([`NO_TICK`] before the first).
    pub wind_tick: u64,
    /// Whether the fallback flies the aircraft.
    pub fallback: bool,
    /// Commands refused so far.
    pub rejected_commands: u64,
    /// Commands clamped so far.
    pub clamped_commands: u64,
}

/// A scenario being run.
#[derive(Debug, Clone)]
pub struct Sim {
    /// The plant.
    pub plant: Plant,
    name: String,
    dt_s: f64,
    steps: u64,
    every: u64,
    half_width_ft: f64,
    limits: ControlLimits,
    command_tick: u64,
    wind_tick: u64,
    fallback: bool,
    rejected: u64,
    clamped: u64,
    /// The tick the controls were last set at (a command or the fallback), [`NO_TICK`] before.
    controls_set_tick: u64,
    /// Ticks at rest after which the run ends, if it does.
    end_after_rest_ticks: Option<u64>,
    /// The tick the current spell at rest began, if the aircraft is at rest.
    rest_since_tick: Option<u64>,
    summary: Summary,
}

/// The wire's view of one wheel: every field of the plant's output, under the same name.
fn wheel_state(o: &WheelOutput) -> WheelState {
    WheelState {
        fz_lbf: o.fz_lbf,
        fy_lbf: o.fy_lbf,
        fx_lbf: o.fx_lbf,
        slip_rad: o.slip_rad,
        steer_rad: o.steer_rad,
        omega_radps: o.omega_radps,
        slip_ratio: o.slip_ratio,
        brake_torque_lbf_ft: o.brake_torque_lbf_ft,
    }
}

impl Sim {
    /// Sets up the plant of a scenario at its initial condition.
    pub fn new(sc: &Scenario) -> Result<Self, PlantError> {
        let plant = sc.plant()?;
        Ok(Sim {
            plant,
            name: sc.name.clone(),
            dt_s: sc.dt_s,
            steps: sc.steps(),
            every: sc.output_every_steps,
            half_width_ft: 0.5 * sc.runway_width_ft,
            limits: sc.aircraft.limits,
            command_tick: NO_TICK,
            wind_tick: NO_TICK,
            fallback: false,
            rejected: 0,
            clamped: 0,
            controls_set_tick: NO_TICK,
            end_after_rest_ticks: sc.end_after_rest_ticks(),
            rest_since_tick: None,
            summary: Summary {
                scenario: sc.name.clone(),
                runway_surface: sc.runway_surface.clone(),
                runway_mu_max: sc.runway.mu_max,
                runway_mu_slide: sc.runway.mu_slide,
                duration_s: 0.0,
                ticks: 0,
                peak_heading_deg: 0.0,
                final_heading_deg: 0.0,
                peak_lateral_offset_ft: 0.0,
                final_lateral_offset_ft: 0.0,
                final_speed_fps: 0.0,
                left_runway: false,
                left_runway_time_s: None,
                rudder_saturation_time_s: None,
                rudder_saturated_s: 0.0,
                peak_bank_deg: 0.0,
                rest_time_s: None,
                peak_heading_rolling_deg: 0.0,
                peak_lateral_offset_rolling_ft: 0.0,
                ended_at_rest: false,
                rejected_commands: 0,
                clamped_commands: 0,
            },
        })
    }

    /// The current tick.
    pub fn tick(&self) -> u64 {
        self.plant.tick
    }

    /// Whether the scenario's duration has been run, or the aircraft has been at rest for the
    /// scenario's `end_after_rest_s`.
    pub fn done(&self) -> bool {
        self.plant.tick >= self.steps || self.rested_enough()
    }

    /// Whether the aircraft has been at rest for `end_after_rest_s` (never without it).
    fn rested_enough(&self) -> bool {
        match (self.end_after_rest_ticks, self.rest_since_tick) {
            (Some(n), Some(k)) => self.plant.tick - k >= n,
            _ => false,
        }
    }

    /// Ticks in the whole run.
    pub fn steps(&self) -> u64 {
        self.steps
    }

    /// The integration step, s.
    pub fn dt_s(&self) -> f64 {
        self.dt_s
    }

    /// The tick echoed by the command being applied ([`NO_TICK`] before the first). Once
    /// the tick loop has applied the inputs of tick `k`, this is the command of the step from
    /// `k` to `k + 1`, which the state of tick `k + 1` reports as its `command_tick`.
    pub fn command_tick(&self) -> u64 {
        self.command_tick
    }

    /// The tick echoed by the wind sample being applied ([`NO_TICK`] before the first).
    pub fn wind_tick(&self) -> u64 {
        self.wind_tick
    }

    /// Whether a CSV row is due at the current tick.
    pub fn record_due(&self) -> bool {
        self.plant.tick.is_multiple_of(self.every)
    }

    /// Marks whether the controls now come from a fallback rather than the pilot.
    pub fn set_fallback(&mut self, active: bool) {
        self.fallback = active;
    }

    /// Checks a pilot command ([`check_command`]) and counts a refusal or a clamp.
    pub fn check_command(
        &mut self,
        c: &PilotCommand,
    ) -> Result<(Controls, ClampedFields), CommandRejection> {
        let r = check_command(c, &self.limits);
        match &r {
            Ok((_, clamped)) if !clamped.is_empty() => self.clamped += 1,
            Ok(_) => {}
            Err(_) => self.rejected += 1,
        }
        r
    }

    /// Applies checked controls from the command that answered `tick`.
    pub fn apply_controls(&mut self, c: Controls, tick: u64) {
        self.plant.set_controls(c);
        self.controls_set_tick = self.plant.tick;
        self.command_tick = tick;
    }

    /// Applies fallback controls (no pilot command behind them).
    pub fn apply_fallback_controls(&mut self, c: Controls) {
        self.plant.set_controls(c);
        self.controls_set_tick = self.plant.tick;
    }

    /// The inputs that act on the step from the current tick to the next, once the tick loop
    /// has applied this tick's answers: what [`Sim::restore_inputs`] needs to take the same
    /// step again.
    pub fn step_inputs(&self) -> StepInputs {
        let w = self.plant.wind();
        StepInputs {
            tick: self.plant.tick,
            controls_set: self.controls_set_tick == self.plant.tick,
            controls: self.plant.controls(),
            wind_fps: [w.x, w.y, w.z],
            command_tick: self.command_tick,
            wind_tick: self.wind_tick,
            fallback: self.fallback,
            rejected_commands: self.rejected,
            clamped_commands: self.clamped,
        }
    }

    /// Puts back the inputs a run recorded for the current tick ([`Sim::step_inputs`]): the
    /// controls (set again only where the run set them, as setting them resets a locked
    /// caster), the wind, the echoed ticks, the fallback flag and the refusal counts.
    pub fn restore_inputs(&mut self, i: &StepInputs) {
        if i.controls_set {
            self.plant.set_controls(i.controls);
            self.controls_set_tick = self.plant.tick;
        }
        self.plant
            .set_wind(DVec3::new(i.wind_fps[0], i.wind_fps[1], i.wind_fps[2]));
        self.command_tick = i.command_tick;
        self.wind_tick = i.wind_tick;
        self.fallback = i.fallback;
        self.rejected = i.rejected_commands;
        self.clamped = i.clamped_commands;
    }

    /// Applies a wind sample; a non-finite one is refused (returns false) and the last wind held.
    pub fn apply_wind(&mut self, w: &WindSample) -> bool {
        let v = DVec3::new(w.wind_x_fps, w.wind_y_fps, w.wind_z_fps);
        if v.is_finite() {
            self.plant.set_wind(v);
            self.wind_tick = w.tick;
        }
        v.is_finite()
    }

    fn rudder_saturated(&self) -> bool {
        self.limits
            .rudder_saturated(self.plant.controls().rudder_rad)
    }

    /// The state message of the current tick: the state at the tick with the inputs acting
    /// on it (those applied for the step that led here). One derivative evaluation (the wheel
    /// forces); the tick loop builds it once per tick.
    pub fn state_message(&self) -> PlantState {
        self.state_message_with(true)
    }

    /// [`Sim::state_message`], with the wheels worked out only when `with_wheels` (they
    /// cost a derivative evaluation, a quarter of a step); without them every entry of
    /// `wheels` is zero, and `wheel_count` still counts the units.
    pub fn state_message_with(&self, with_wheels: bool) -> PlantState {
        let p = &self.plant;
        let s = &p.state;
        let (bank, pitch) = p.bank_pitch_rad();
        let c = p.controls();
        let w = p.wind();
        let vg = p.ground_velocity_fps();
        let mut wheels = [WheelState::default(); MAX_WHEELS];
        if with_wheels {
            let outs = p.wheel_outputs();
            for (dst, o) in wheels.iter_mut().zip(outs.iter()).take(p.gear_count()) {
                *dst = wheel_state(o);
            }
        }
        let mut flags = 0;
        if s.pos_ft.y.abs() > self.half_width_ft {
            flags |= state_flags::OFF_RUNWAY;
        }
        if self.fallback {
            flags |= state_flags::FALLBACK_ACTIVE;
        }
        if self.rudder_saturated() {
            flags |= state_flags::RUDDER_SATURATED;
        }
        if self.done() {
            flags |= state_flags::FINISHED;
        }
        if p.tail_wheel_locked() {
            flags |= state_flags::TAIL_WHEEL_LOCKED;
        }
        PlantState {
            tick: p.tick,
            time_s: p.time_s,
            x_ft: s.pos_ft.x,
            y_ft: s.pos_ft.y,
            z_ft: s.pos_ft.z,
            u_fps: s.vel_fps.x,
            v_fps: s.vel_fps.y,
            w_fps: s.vel_fps.z,
            p_rps: s.omega_rps.x,
            q_rps: s.omega_rps.y,
            r_rps: s.omega_rps.z,
            quat_w: s.att.w,
            quat_x: s.att.x,
            quat_y: s.att.y,
            quat_z: s.att.z,
            bank_rad: bank,
            pitch_rad: pitch,
            heading_rad: p.heading_rad(),
            ground_speed_fps: vg.truncate().length(),
            airspeed_fps: p.air_velocity_body_fps().length(),
            sideslip_rad: p.ground_sideslip_rad(),
            rudder_rad: c.rudder_rad,
            aileron_rad: c.aileron_rad,
            elevator_rad: c.elevator_rad,
            nose_steer_rad: c.nose_steer_rad,
            nose_wheel_steer_rad: p.nose_wheel_steer_rad(),
            brake_left: c.brake_left,
            brake_right: c.brake_right,
            wind_x_fps: w.x,
            wind_y_fps: w.y,
            wind_z_fps: w.z,
            command_tick: self.command_tick,
            wind_tick: self.wind_tick,
            flags,
            wheel_count: p.gear_count() as u32,
            wheels,
            rejected_commands: self.rejected,
            publish_ns: 0,
        }
    }

    /// Steps the plant to the next tick and updates the summary.
    pub fn advance(&mut self) {
        let t = self.plant.time_s;
        let y = self.plant.state.pos_ft.y;
        let psi = self.plant.heading_rad().to_degrees();
        let bank = self.plant.bank_rad();
        let at_rest = self.plant.at_rest();
        match (at_rest, self.rest_since_tick) {
            (true, None) => self.rest_since_tick = Some(self.plant.tick),
            (false, Some(_)) => self.rest_since_tick = None,
            _ => {}
        }
        let sm = &mut self.summary;
        if !at_rest {
            if psi.abs() > sm.peak_heading_rolling_deg.abs() {
                sm.peak_heading_rolling_deg = psi;
            }
            if y.abs() > sm.peak_lateral_offset_rolling_ft.abs() {
                sm.peak_lateral_offset_rolling_ft = y;
            }
        }
        if psi.abs() > sm.peak_heading_deg.abs() {
            sm.peak_heading_deg = psi;
        }
        if y.abs() > sm.peak_lateral_offset_ft.abs() {
            sm.peak_lateral_offset_ft = y;
        }
        if bank.to_degrees().abs() > sm.peak_bank_deg.abs() {
            sm.peak_bank_deg = bank.to_degrees();
        }
        if y.abs() > self.half_width_ft && !sm.left_runway {
            sm.left_runway = true;
            sm.left_runway_time_s = Some(t);
        }
        let sat = self.rudder_saturated();
        let sm = &mut self.summary;
        if sat {
            sm.rudder_saturation_time_s.get_or_insert(t);
            sm.rudder_saturated_s += self.dt_s;
        }
        self.plant.step(self.dt_s);
    }

    /// The summary so far.
    pub fn summary(&self) -> Summary {
        let mut s = self.summary.clone();
        s.duration_s = self.plant.time_s;
        s.ticks = self.plant.tick;
        s.final_heading_deg = self.plant.heading_rad().to_degrees();
        s.final_lateral_offset_ft = self.plant.state.pos_ft.y;
        s.final_speed_fps = self.plant.ground_velocity_fps().truncate().length();
        s.rejected_commands = self.rejected;
        s.clamped_commands = self.clamped;
        s.scenario = self.name.clone();
        s.rest_time_s = self.rest_since_tick.map(|k| k as f64 * self.dt_s);
        s.ended_at_rest = self.plant.tick < self.steps && self.rested_enough();
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const LIMITS: ControlLimits = ControlLimits {
        rudder_max_rad: 0.5,
        aileron_max_rad: 0.4,
        elevator_max_rad: 0.3,
        nose_steer_max_rad: 1.2,
        autobrake_levels: 0,
    };

    #[test]
    fn a_command_in_range_passes_unchanged() {
        let cmd = PilotCommand {
            rudder_rad: -0.5,
            aileron_rad: 0.1,
            elevator_rad: 0.3,
            nose_steer_rad: 0.0,
            brake_left: 1.0,
            brake_right: 0.25,
            tail_wheel_locked: 1,
            ..Default::default()
        };
        let (c, clamped) = check_command(&cmd, &LIMITS).unwrap();
        assert_eq!(c, command_controls(&cmd).unwrap());
        assert!(c.tail_wheel_locked);
        assert_eq!((c.brake_left, c.brake_right), (1.0, 0.25));
        assert!(clamped.is_empty());
    }

    #[test]
    fn a_non_finite_command_is_refused_naming_the_field() {
        for (cmd, field) in [
            (
                PilotCommand {
                    rudder_rad: f64::NAN,
                    ..Default::default()
                },
                "rudder_rad",
            ),
            (
                PilotCommand {
                    elevator_rad: f64::INFINITY,
                    ..Default::default()
                },
                "elevator_rad",
            ),
            (
                PilotCommand {
                    brake_left: f64::NEG_INFINITY,
                    ..Default::default()
                },
                "brake_left",
            ),
            (
                PilotCommand {
                    brake_right: f64::NAN,
                    // Both wrong: the non-finite control is named.
                    tail_wheel_locked: 2,
                    ..Default::default()
                },
                "brake_right",
            ),
        ] {
            let err = check_command(&cmd, &LIMITS).unwrap_err();
            let CommandRejection::NonFinite { field: f, .. } = err else {
                panic!("{err}")
            };
            assert_eq!(f, field);
            assert!(err.to_string().contains(field), "{err}");
        }
    }

    #[test]
    fn a_lock_other_than_0_or_1_is_refused_with_the_allowed_values() {
        for value in [2, 7, u32::MAX] {
            let cmd = PilotCommand {
                tail_wheel_locked: value,
                ..Default::default()
            };
            let err = check_command(&cmd, &LIMITS).unwrap_err();
            assert_eq!(err, CommandRejection::BadLock { value });
            let text = err.to_string();
            assert!(
                text.contains("tail_wheel_locked")
                    && text.contains(&value.to_string())
                    && text.contains("0 (free) or 1 (locked)"),
                "{text}"
            );
        }
    }

    #[test]
    fn an_out_of_range_command_is_clamped_and_the_fields_named() {
        let cmd = PilotCommand {
            rudder_rad: 2.0,
            aileron_rad: -1.0,
            elevator_rad: 0.2,
            nose_steer_rad: -1.3,
            brake_left: 1.5,
            brake_right: 0.5,
            ..Default::default()
        };
        let (c, clamped) = check_command(&cmd, &LIMITS).unwrap();
        assert_eq!(
            (
                c.rudder_rad,
                c.aileron_rad,
                c.elevator_rad,
                c.nose_steer_rad,
                c.brake_left,
                c.brake_right
            ),
            (0.5, -0.4, 0.2, -1.2, 1.0, 0.5)
        );
        assert_eq!(
            clamped.names().collect::<Vec<_>>(),
            ["rudder_rad", "aileron_rad", "nose_steer_rad", "brake_left"]
        );
        let negative_brake = PilotCommand {
            brake_right: -0.1,
            ..Default::default()
        };
        let (c, clamped) = check_command(&negative_brake, &LIMITS).unwrap();
        assert_eq!(c.brake_right, 0.0);
        assert_eq!(clamped.names().collect::<Vec<_>>(), ["brake_right"]);
    }

    fn sim_of(scenario: &str, overrides: &[&str]) -> Sim {
        let path = std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR"))
            .join("../configs/scenarios")
            .join(scenario);
        let set: Vec<String> = overrides.iter().map(|s| s.to_string()).collect();
        Sim::new(&Scenario::load(&path, &set).unwrap()).unwrap()
    }

    #[test]
    fn every_field_of_a_wheel_output_reaches_the_wire_under_its_own_name() {
        // Eight distinct values (powers of two, so no sum or mix of two equals a third): a
        // field left out, dropped to zero or crossed with another shows as a wrong value.
        let o = WheelOutput {
            fz_lbf: 1.0,
            fy_lbf: 2.0,
            fx_lbf: 4.0,
            slip_rad: 8.0,
            steer_rad: 16.0,
            omega_radps: 32.0,
            slip_ratio: 64.0,
            brake_torque_lbf_ft: 128.0,
        };
        let w = wheel_state(&o);
        assert_eq!(
            [
                w.fz_lbf,
                w.fy_lbf,
                w.fx_lbf,
                w.slip_rad,
                w.steer_rad,
                w.omega_radps,
                w.slip_ratio,
                w.brake_torque_lbf_ft,
            ],
            [1.0, 2.0, 4.0, 8.0, 16.0, 32.0, 64.0, 128.0]
        );
        // Bytes on the wire: the eight f64 of the element fill it, so none is left at zero.
        assert_eq!(core::mem::size_of::<WheelState>(), 8 * 8);
    }

    #[test]
    fn a_state_without_its_wheels_differs_from_the_full_one_in_the_wheels_alone() {
        let mut sim = sim_of("weick_tricycle.toml", &[]);
        sim.apply_controls(
            Controls {
                rudder_rad: 0.2,
                brake_left: 0.5,
                ..Controls::default()
            },
            0,
        );
        for _ in 0..500 {
            sim.advance();
        }
        let full = sim.state_message();
        let bare = sim.state_message_with(false);
        assert!(full.active_wheels().iter().all(|w| w.fz_lbf > 0.0));
        assert!(bare.wheels.iter().all(|w| *w == WheelState::default()));
        assert_eq!(
            PlantState {
                wheels: full.wheels,
                ..bare
            },
            full
        );
    }

    #[test]
    fn the_state_reports_the_applied_brakes_and_the_nose_wheel_angle_the_pedals_give() {
        let mut sim = sim_of(
            "sgs_1_34_centerline.toml",
            &["aircraft=../aircraft/cessna_182.toml"],
        );
        let full = sim.plant.aircraft().limits.rudder_max_rad;
        let cmd = PilotCommand {
            rudder_rad: -full,
            brake_left: 0.25,
            brake_right: 0.75,
            ..Default::default()
        };
        let (c, _) = sim.check_command(&cmd).unwrap();
        sim.apply_controls(c, 0);
        let s = sim.state_message();
        let nose = s.active_wheels()[2];
        assert!(s.nose_wheel_steer_rad > 0.0, "right pedal steers right");
        assert_eq!(s.nose_wheel_steer_rad, nose.steer_rad);
        assert_eq!((s.brake_left, s.brake_right), (0.25, 0.75));
        assert_eq!(s.nose_steer_rad, 0.0, "no tiller");
        // Asked for, but the Cessna has no lockable wheel: not reported locked.
        let lock = PilotCommand {
            tail_wheel_locked: 1,
            ..cmd
        };
        let (c, _) = sim.check_command(&lock).unwrap();
        sim.apply_controls(c, 1);
        assert!(!sim.state_message().has_flag(state_flags::TAIL_WHEEL_LOCKED));
    }

    #[test]
    fn a_locked_lockable_tail_wheel_is_flagged_and_a_bad_lock_is_counted_and_ignored() {
        let mut sim = sim_of("weick_tailwheel.toml", &["aircraft.gear[0].lockable=true"]);
        let lock = PilotCommand {
            tail_wheel_locked: 1,
            ..Default::default()
        };
        let (c, _) = sim.check_command(&lock).unwrap();
        sim.apply_controls(c, 0);
        let s = sim.state_message();
        assert!(s.has_flag(state_flags::TAIL_WHEEL_LOCKED));
        assert_eq!(s.active_wheels()[0].steer_rad, 0.0);
        let bad = PilotCommand {
            tail_wheel_locked: 2,
            ..Default::default()
        };
        assert!(matches!(
            sim.check_command(&bad),
            Err(CommandRejection::BadLock { value: 2 })
        ));
        let nan = PilotCommand {
            brake_right: f64::NAN,
            ..Default::default()
        };
        assert!(sim.check_command(&nan).is_err());
        let s = sim.state_message();
        assert_eq!(s.rejected_commands, 2);
        assert_eq!(sim.summary().rejected_commands, 2);
        assert!(
            s.has_flag(state_flags::TAIL_WHEEL_LOCKED),
            "the refused commands change nothing"
        );
    }
}
