//! One scenario's plant and what the run keeps besides the physics: the ticks of the inputs
//! being applied, the refused and clamped command counts, the fallback flag and the summary.
//! [`Sim::state_message`] builds the state of a tick, once; the tick loop ([`crate::tick`])
//! applies the inputs and calls [`Sim::advance`].

use bridge::messages::{
    EngineState, MAX_ENGINES, MAX_WHEELS, NO_TICK, PilotCommand, PlantState, WheelState,
    WindSample, state_flags,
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
    /// The landing's summary, for a run that starts at touchdown (`None` for a rolling start).
    pub landing: Option<crate::landing::LandingSummary>,
    /// Commands refused for a non-finite control or a flag field neither 0 nor 1.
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
    /// A flag field (`reverse[i]`, `tail_wheel_locked`, `spoilers_armed`) is neither 0 nor 1.
    #[error("pilot command field `{field}` is {value}; must be {allowed}")]
    BadFlag {
        /// Name of the offending field (`reverse[2]`, `tail_wheel_locked`, `spoilers_armed`).
        field: &'static str,
        /// The offending value.
        value: u32,
        /// What the two allowed values mean (`0 (free) or 1 (locked)`).
        allowed: &'static str,
    },
}

// The wire carries as many levers and engines as the plant has.
const _: () = assert!(MAX_ENGINES == plant::controls::MAX_ENGINES);
// And a wheel slot for every unit an aircraft file may hold, none that no aircraft could fill.
const _: () = assert!(MAX_WHEELS == plant::aircraft::MAX_GEAR);

/// The names of the reverse levers' fields, by engine.
const REVERSE_FIELDS: [&str; MAX_ENGINES] =
    ["reverse[0]", "reverse[1]", "reverse[2]", "reverse[3]"];

/// A wire flag: 0 false, 1 true, anything else refused naming `field`.
fn flag(field: &'static str, value: u32, allowed: &'static str) -> Result<bool, CommandRejection> {
    match value {
        0 => Ok(false),
        1 => Ok(true),
        value => Err(CommandRejection::BadFlag {
            field,
            value,
            allowed,
        }),
    }
}

/// The controls a wire command carries, every field of them: a non-finite control is refused
/// first (by name), then a flag field neither 0 nor 1, in wire order (`reverse[0..3]`,
/// `tail_wheel_locked`, `spoilers_armed`).
pub fn command_controls(c: &PilotCommand) -> Result<Controls, CommandRejection> {
    let controls = Controls {
        rudder_rad: c.rudder_rad,
        aileron_rad: c.aileron_rad,
        elevator_rad: c.elevator_rad,
        nose_steer_rad: c.nose_steer_rad,
        brake_left: c.brake_left,
        brake_right: c.brake_right,
        brake_center: c.brake_center,
        tail_wheel_locked: false,
        throttle: c.throttle,
        reverse: [false; MAX_ENGINES],
        spoiler: c.spoiler,
        spoilers_armed: false,
        autobrake: c.autobrake,
    };
    if let Some((field, value)) = controls.first_non_finite() {
        return Err(CommandRejection::NonFinite { field, value });
    }
    let mut reverse = [false; MAX_ENGINES];
    for (i, r) in reverse.iter_mut().enumerate() {
        *r = flag(REVERSE_FIELDS[i], c.reverse[i], "0 (down) or 1 (up)")?;
    }
    Ok(Controls {
        reverse,
        tail_wheel_locked: flag(
            "tail_wheel_locked",
            c.tail_wheel_locked,
            "0 (free) or 1 (locked)",
        )?,
        spoilers_armed: flag(
            "spoilers_armed",
            c.spoilers_armed,
            "0 (not armed) or 1 (armed)",
        )?,
        ..controls
    })
}

/// The wire command carrying controls `c`, every field of them (the inverse of
/// [`command_controls`]); `tick`, `seq`, `pilot_pid` and the stamps are 0 for the caller to
/// set.
pub fn controls_command(c: &Controls) -> PilotCommand {
    PilotCommand {
        rudder_rad: c.rudder_rad,
        aileron_rad: c.aileron_rad,
        elevator_rad: c.elevator_rad,
        nose_steer_rad: c.nose_steer_rad,
        brake_left: c.brake_left,
        brake_right: c.brake_right,
        brake_center: c.brake_center,
        throttle: c.throttle,
        spoiler: c.spoiler,
        reverse: c.reverse.map(u32::from),
        tail_wheel_locked: u32::from(c.tail_wheel_locked),
        spoilers_armed: u32::from(c.spoilers_armed),
        autobrake: c.autobrake,
        ..PilotCommand::default()
    }
}

/// Refuses a command with a non-finite control or a flag field neither 0 nor 1 (a non-finite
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
    /// The landing's tracker, for a run that starts at touchdown.
    landing: Option<crate::landing::LandingTracker>,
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
                landing: None,
            },
            landing: sc
                .touchdown
                .is_some()
                .then(|| crate::landing::LandingTracker::new(&plant, sc.runway_width_ft)),
            plant,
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

    /// [`Sim::apply_controls`] of controls [`Sim::check_command`] gave (already clamped to the
    /// aircraft's limits, so not clamped again).
    pub fn apply_checked_controls(&mut self, c: Controls, tick: u64) {
        self.plant.set_clamped_controls(c);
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
        let mut s = PlantState::default();
        self.write_state_message(&mut s, with_wheels);
        s
    }

    /// [`Sim::state_message_with`] written over `out`, a state message built before (by any
    /// sim, or a default one), without building a message anew: the tick loop keeps one and
    /// writes each tick's over it. The wheels past `out`'s own `wheel_count` are taken to be
    /// zero, as every state message leaves them.
    pub fn write_state_message(&self, out: &mut PlantState, with_wheels: bool) {
        let p = &self.plant;
        let s = &p.state;
        let report = p.state_report();
        let (bank, pitch, vg) = (
            report.bank_rad,
            report.pitch_rad,
            report.ground_velocity_fps,
        );
        let c = p.controls();
        let w = p.wind();
        let n = p.gear_count().min(MAX_WHEELS);
        let before = (out.wheel_count as usize).clamp(n, MAX_WHEELS);
        debug_assert!(
            out.wheels[before..]
                .iter()
                .all(|w| *w == WheelState::default()),
            "wheels past a state message's count"
        );
        if with_wheels {
            let outs = p.wheel_outputs();
            for (dst, o) in out.wheels.iter_mut().zip(outs.iter()).take(n) {
                *dst = wheel_state(o);
            }
            out.wheels[n..before].fill(WheelState::default());
        } else {
            out.wheels[..before].fill(WheelState::default());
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
        let ab = p.autobrake_state();
        if ab.engaged {
            flags |= state_flags::AUTOBRAKE_ENGAGED;
        }
        if ab.disarmed {
            flags |= state_flags::AUTOBRAKE_DISARMED;
        }
        if p.mains_on_ground() {
            flags |= state_flags::MAINS_ON_GROUND;
        }
        if p.touchdown_tick().is_some() {
            flags |= state_flags::TOUCHED_DOWN;
        }
        let mut engines = [EngineState::default(); MAX_ENGINES];
        let thrust = p.engine_thrust_lbf();
        for (i, (dst, e)) in engines.iter_mut().zip(p.engine_states()).enumerate() {
            *dst = EngineState {
                thrust_lbf: thrust[i],
                spool: e.spool,
                reverser_pos: e.reverser_pos,
                failed: u32::from(e.failed),
                reverser_inop: u32::from(e.reverser_inop),
            };
        }
        out.tick = p.tick;
        out.time_s = p.time_s;
        out.x_ft = s.pos_ft.x;
        out.y_ft = s.pos_ft.y;
        out.z_ft = s.pos_ft.z;
        out.u_fps = s.vel_fps.x;
        out.v_fps = s.vel_fps.y;
        out.w_fps = s.vel_fps.z;
        out.p_rps = s.omega_rps.x;
        out.q_rps = s.omega_rps.y;
        out.r_rps = s.omega_rps.z;
        out.quat_w = s.att.w;
        out.quat_x = s.att.x;
        out.quat_y = s.att.y;
        out.quat_z = s.att.z;
        out.bank_rad = bank;
        out.pitch_rad = pitch;
        out.heading_rad = p.heading_rad();
        out.ground_speed_fps = vg.truncate().length();
        out.airspeed_fps = p.air_velocity_body_fps().length();
        out.sideslip_rad = report.ground_sideslip_rad;
        out.rudder_rad = c.rudder_rad;
        out.aileron_rad = c.aileron_rad;
        out.elevator_rad = c.elevator_rad;
        out.nose_steer_rad = c.nose_steer_rad;
        out.nose_wheel_steer_rad = p.nose_wheel_steer_rad();
        out.brake_left = c.brake_left;
        out.brake_right = c.brake_right;
        out.brake_center = c.brake_center;
        out.throttle = c.throttle;
        out.spoiler = c.spoiler;
        out.spoiler_pos = p.spoiler_position();
        out.autobrake_pedal = ab.pedal;
        out.wind_x_fps = w.x;
        out.wind_y_fps = w.y;
        out.wind_z_fps = w.z;
        out.command_tick = self.command_tick;
        out.wind_tick = self.wind_tick;
        out.flags = flags;
        out.wheel_count = p.gear_count() as u32;
        out.reverse_bits = (0..MAX_ENGINES)
            .filter(|&i| c.reverse[i])
            .map(|i| 1 << i)
            .sum();
        out.spoilers_armed = u32::from(c.spoilers_armed);
        out.autobrake = c.autobrake;
        out.engine_count = p.engine_states().len().min(MAX_ENGINES) as u32;
        out.engines = engines;
        out.rejected_commands = self.rejected;
        out.publish_ns = 0;
    }

    /// Steps the plant to the next tick and updates the summary.
    pub fn advance(&mut self) {
        self.advance_with_bank(self.plant.bank_rad());
    }

    /// [`Sim::advance`] with the tick's bank known ([`Sim::observe_with_bank`]).
    pub fn advance_with_bank(&mut self, bank_rad: f64) {
        self.observe_with_bank(bank_rad);
        self.plant.step(self.dt_s);
    }

    /// [`Sim::advance`] but the plant's step: the summary and the landing's record of the
    /// state before it (a batched run steps the plants of several runs together next), the
    /// bank of the current state already worked out (the tick's state message carries it:
    /// `bank` is [`plant::dynamics::Plant::bank_rad`]).
    pub fn observe_with_bank(&mut self, bank: f64) {
        debug_assert_eq!(bank.to_bits(), self.plant.bank_rad().to_bits());
        let t = self.plant.time_s;
        let y = self.plant.state.pos_ft.y;
        let psi = self.plant.heading_rad().to_degrees();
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
        if let Some(l) = self.landing.as_mut() {
            l.observe(&self.plant, t);
        }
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
        s.landing = self
            .landing
            .as_ref()
            .map(|l| l.summary(&self.plant, s.rest_time_s.is_some()));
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
    fn a_flag_other_than_0_or_1_is_refused_naming_the_field_and_the_allowed_values() {
        let lock = |value| PilotCommand {
            tail_wheel_locked: value,
            ..Default::default()
        };
        let lever = |i: usize, value| {
            let mut c = PilotCommand::default();
            c.reverse[i] = value;
            c
        };
        let armed = |value| PilotCommand {
            spoilers_armed: value,
            ..Default::default()
        };
        for value in [2, 7, u32::MAX] {
            let mut cases = vec![
                (lock(value), "tail_wheel_locked", "0 (free) or 1 (locked)"),
                (armed(value), "spoilers_armed", "0 (not armed) or 1 (armed)"),
            ];
            for (i, name) in ["reverse[0]", "reverse[1]", "reverse[2]", "reverse[3]"]
                .into_iter()
                .enumerate()
            {
                cases.push((lever(i, value), name, "0 (down) or 1 (up)"));
            }
            for (cmd, field, allowed) in cases {
                let err = check_command(&cmd, &LIMITS).unwrap_err();
                assert_eq!(
                    err,
                    CommandRejection::BadFlag {
                        field,
                        value,
                        allowed
                    }
                );
                let text = err.to_string();
                assert!(
                    text.contains(&format!("`{field}`"))
                        && text.contains(&value.to_string())
                        && text.contains(allowed),
                    "{text}"
                );
            }
        }
        // Two bad flags: the first in wire order is named (reverse before the lock before
        // the arming); a bad flag beside a non-finite control names the control.
        let both = PilotCommand {
            tail_wheel_locked: 3,
            spoilers_armed: 4,
            ..lever(2, 5)
        };
        let err = check_command(&both, &LIMITS).unwrap_err();
        assert!(
            matches!(
                err,
                CommandRejection::BadFlag {
                    field: "reverse[2]",
                    value: 5,
                    ..
                }
            ),
            "{err}"
        );
        let lock_and_arm = PilotCommand {
            spoilers_armed: 4,
            ..lock(3)
        };
        let err = check_command(&lock_and_arm, &LIMITS).unwrap_err();
        assert!(
            matches!(
                err,
                CommandRejection::BadFlag {
                    field: "tail_wheel_locked",
                    ..
                }
            ),
            "{err}"
        );
        let nan_throttle = PilotCommand {
            throttle: [0.0, 0.0, f64::NAN, 0.0],
            ..lever(0, 9)
        };
        let err = check_command(&nan_throttle, &LIMITS).unwrap_err();
        assert!(
            matches!(
                err,
                CommandRejection::NonFinite {
                    field: "throttle[2]",
                    ..
                }
            ),
            "{err}"
        );
    }

    /// A command whose every control field holds its own value (powers of two and flags
    /// alternating, so a field crossed with another, dropped or left at its default shows).
    fn distinct_command() -> PilotCommand {
        PilotCommand {
            tick: 41,
            seq: 42,
            rudder_rad: 1.0 / 2.0,
            aileron_rad: 1.0 / 4.0,
            elevator_rad: 1.0 / 8.0,
            nose_steer_rad: 1.0 / 16.0,
            brake_left: 1.0 / 32.0,
            brake_right: 1.0 / 64.0,
            brake_center: 1.0 / 128.0,
            throttle: [0.7, 1.0 / 256.0, 1.0 / 512.0, 1.0 / 1024.0],
            spoiler: 1.0 / 2048.0,
            reverse: [1, 0, 1, 0],
            tail_wheel_locked: 1,
            spoilers_armed: 1,
            autobrake: 3,
            pilot_pid: 43,
            state_publish_ns: 44,
            sent_ns: 45,
        }
    }

    #[test]
    fn every_control_field_of_a_command_reaches_the_controls_under_its_own_name() {
        let cmd = distinct_command();
        let c = command_controls(&cmd).unwrap();
        assert_eq!(
            c,
            Controls {
                rudder_rad: 0.5,
                aileron_rad: 0.25,
                elevator_rad: 0.125,
                nose_steer_rad: 0.0625,
                brake_left: 0.03125,
                brake_right: 0.015625,
                brake_center: 0.0078125,
                tail_wheel_locked: true,
                throttle: [0.7, 0.00390625, 0.001953125, 0.0009765625],
                reverse: [true, false, true, false],
                spoiler: 0.00048828125,
                spoilers_armed: true,
                autobrake: 3,
            }
        );
        // The other way: the command built from those controls carries every one back (the
        // stamps and numbers are the caller's).
        assert_eq!(
            PilotCommand {
                tick: 41,
                seq: 42,
                pilot_pid: 43,
                state_publish_ns: 44,
                sent_ns: 45,
                ..controls_command(&c)
            },
            cmd
        );
        // Each flag by itself: the other levers stay down.
        for i in 0..MAX_ENGINES {
            let mut one = PilotCommand::default();
            one.reverse[i] = 1;
            let c = command_controls(&one).unwrap();
            let want: Vec<bool> = (0..MAX_ENGINES).map(|j| j == i).collect();
            assert_eq!(c.reverse.to_vec(), want);
            assert!(!c.spoilers_armed && !c.tail_wheel_locked);
        }
        // Clamped like the surfaces: levers and the spoiler to 0..1, the selector to the
        // aircraft's highest level (0 here: no autobrake).
        let (c, clamped) = check_command(
            &PilotCommand {
                throttle: [1.5, -0.5, 0.5, 0.5],
                spoiler: 2.0,
                ..cmd
            },
            &LIMITS,
        )
        .unwrap();
        assert_eq!(
            (c.throttle, c.spoiler, c.autobrake),
            ([1.0, 0.0, 0.5, 0.5], 1.0, 0)
        );
        assert_eq!(
            clamped.names().collect::<Vec<_>>(),
            ["throttle[0]", "throttle[1]", "spoiler", "autobrake"]
        );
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
            Err(CommandRejection::BadFlag {
                field: "tail_wheel_locked",
                value: 2,
                ..
            })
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

    #[test]
    fn the_state_reports_the_applied_levers_and_what_the_engine_spoilers_and_autobrake_do() {
        let d = crate::test_aircraft::dir("sim-state");
        let (sc, _) = crate::test_aircraft::scenario(&d, &["initial.speed_fps=60"]);
        let run = |cmd: &PilotCommand, seconds: f64| {
            let mut sim = Sim::new(&sc).unwrap();
            let (c, _) = sim.check_command(cmd).unwrap();
            sim.apply_controls(c, 0);
            for _ in 0..(seconds / sim.dt_s()).round() as u64 {
                sim.advance();
            }
            sim.state_message()
        };
        // Power: after 3 s (7.5 spool time constants of 0.4 s) the spool is at the lever to
        // within e^-7.5 of its travel, the thrust between the idle and the maximum, and the
        // aircraft faster than at idle.
        let forward = PilotCommand {
            throttle: [0.7, 0.9, 0.9, 0.9],
            ..Default::default()
        };
        let idle = run(&PilotCommand::default(), 3.0);
        let s = run(&forward, 3.0);
        assert_eq!(
            s.throttle,
            [0.7, 0.9, 0.9, 0.9],
            "every lever echoed as applied"
        );
        assert_eq!((s.engine_count, s.active_engines().len()), (1, 1));
        let e = s.engines[0];
        assert!(
            (e.spool - 0.7).abs() < 0.7 * (-7.5f64).exp() + 1e-9,
            "{e:?}"
        );
        assert!(60.0 < e.thrust_lbf && e.thrust_lbf < 900.0, "{e:?}");
        assert!(idle.engines[0].thrust_lbf < e.thrust_lbf);
        assert!(s.ground_speed_fps > idle.ground_speed_fps + 1.0);
        assert_eq!((e.failed, e.reverser_inop), (0, 0));
        assert!(s.engines[1..].iter().all(|e| *e == EngineState::default()));
        // Reverse: the lever up at idle deploys the sleeves in their 0.3 s; the thrust turns
        // aft. The lever's bit is engine 0's alone.
        let reverse = PilotCommand {
            reverse: [1, 0, 0, 0],
            ..Default::default()
        };
        let s = run(&reverse, 1.0);
        assert_eq!(s.reverse_bits, 0b1);
        assert!(s.reverse_lever_up(0) && !s.reverse_lever_up(1));
        assert_eq!(s.engines[0].reverser_pos, 1.0);
        assert!(s.engines[0].thrust_lbf < 0.0, "{:?}", s.engines[0]);
        // Spoilers: the lever and the arming echoed, the panels out; the autobrake selector
        // beyond the aircraft's two levels applied as its highest, engaged on the ground with
        // the levers at idle, sending a pedal; the run started on its wheels.
        let spoilers = PilotCommand {
            spoiler: 1.0,
            spoilers_armed: 1,
            autobrake: 5,
            brake_center: 0.25,
            ..Default::default()
        };
        let s = run(&spoilers, 2.0);
        assert_eq!((s.spoiler, s.spoilers_armed, s.autobrake), (1.0, 1, 2));
        assert_eq!(s.brake_center, 0.25, "the center brake is carried");
        assert!(s.spoiler_pos > 0.99, "{}", s.spoiler_pos);
        assert!(s.has_flag(state_flags::AUTOBRAKE_ENGAGED), "{:#x}", s.flags);
        assert!(!s.has_flag(state_flags::AUTOBRAKE_DISARMED));
        assert!(s.autobrake_pedal > 0.0 && s.autobrake_pedal <= 1.0);
        assert!(s.has_flag(state_flags::MAINS_ON_GROUND | state_flags::TOUCHED_DOWN));
        // Without the lever nothing is out, no autobrake.
        assert_eq!((idle.spoiler_pos, idle.autobrake_pedal), (0.0, 0.0));
        assert!(!idle.has_flag(state_flags::AUTOBRAKE_ENGAGED));
        let _ = std::fs::remove_dir_all(&d);
    }

    #[test]
    fn an_aircraft_without_engines_reports_none() {
        let sim = sim_of("sgs_1_34_centerline.toml", &[]);
        let s = sim.state_message();
        assert_eq!(s.engine_count, 0);
        assert!(s.engines.iter().all(|e| *e == EngineState::default()));
        assert!(
            s.has_flag(state_flags::TOUCHED_DOWN),
            "a start on the wheels"
        );
    }

    /// A state message written over one kept from before is the message built anew, every
    /// byte of it (compared as their `Debug` forms, which print every `f64` exactly): over the
    /// message of an aircraft with more units, wheels and all, over the aircraft's own with
    /// wheels when it writes none and the other way round, over a default message and over
    /// one whose every byte is 0x55 (so that a field left unwritten shows).
    #[test]
    fn a_state_message_written_over_a_kept_one_is_the_message_built_anew() {
        let mut big = sim_of("jsbsim_c172x_crosswind.toml", &[]);
        let mut plane = sim_of("weick_tricycle.toml", &[]);
        for _ in 0..300 {
            big.advance();
            plane.advance();
        }
        let old = big.state_message_with(true);
        assert!(old.wheel_count as usize > plane.plant.gear_count());
        assert!(old.wheels.iter().filter(|w| w.fz_lbf > 0.0).count() >= 3);
        let fresh = |w: bool| format!("{:?}", plane.state_message_with(w));
        let mut plane_old = plane.state_message_with(true);
        plane_old.wheels[plane.plant.gear_count() - 1].fz_lbf = 1.0;
        let mut poisoned = PlantState::default();
        // SAFETY: `PlantState` is `repr(C)` of integers and floats only (the wire contract's
        // `ZeroCopySend`), for which every bit pattern is a value.
        unsafe { std::ptr::write_bytes(&mut poisoned as *mut PlantState, 0x55, 1) };
        for (mut kept, with_wheels) in [
            (poisoned, true),
            (poisoned, false),
            (old, true),
            (old, false),
            (plane_old, false),
            (plane.state_message_with(false), true),
            (PlantState::default(), false),
        ] {
            plane.write_state_message(&mut kept, with_wheels);
            assert_eq!(
                format!("{kept:?}"),
                fresh(with_wheels),
                "wheels {with_wheels}"
            );
        }
    }
}
