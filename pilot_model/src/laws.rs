//! The control laws.

use plant::aircraft::Aircraft;
use plant::controls::{ControlLimits, Controls};

use crate::config::PilotConfig;

/// What a pilot knows about the aircraft it flies.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PilotContext {
    /// Main-gear XN, ft (positive ahead of the c.g.).
    pub main_xn_ft: f64,
    /// Control limits, rad.
    pub limits: ControlLimits,
}

impl PilotContext {
    /// The context of an aircraft: its main-gear position and its control limits.
    pub fn of(ac: &Aircraft) -> Self {
        PilotContext {
            main_xn_ft: ac.main_xn_ft().unwrap_or(0.0),
            limits: ac.limits,
        }
    }
}

/// What the pilot sees of the plant at one tick (runway frame, radians).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Observation {
    /// Lateral offset of the c.g. from the centerline, ft (positive right).
    pub y_ft: f64,
    /// Heading from the centerline, rad (positive nose right).
    pub heading_rad: f64,
    /// Yaw rate, rad/s.
    pub r_rps: f64,
    /// Bank, rad (positive right wing down).
    pub bank_rad: f64,
    /// Roll rate, rad/s.
    pub p_rps: f64,
    /// Pitch, rad (positive nose up).
    pub pitch_rad: f64,
    /// Pitch rate, rad/s.
    pub q_rps: f64,
    /// Airspeed, ft/s.
    pub airspeed_fps: f64,
}

/// A pilot: configuration, context and the little state the laws keep.
#[derive(Debug, Clone)]
pub struct Pilot {
    cfg: PilotConfig,
    ctx: PilotContext,
    pitch_integral_rad_s: f64,
    dt_s: f64,
    swerve_active: bool,
}

impl Pilot {
    /// A pilot flying with `cfg` in `ctx`, answering every `dt_s`.
    pub fn new(cfg: PilotConfig, ctx: PilotContext, dt_s: f64) -> Self {
        Pilot {
            cfg,
            ctx,
            pitch_integral_rad_s: 0.0,
            dt_s,
            swerve_active: false,
        }
    }

    /// Whether bank-into-swerve has been triggered.
    pub fn swerve_active(&self) -> bool {
        self.swerve_active
    }

    /// The controls answering one observation.
    pub fn command(&mut self, s: &Observation) -> Controls {
        let c = &self.cfg;
        let l = &self.ctx.limits;
        let u = s.airspeed_fps.max(1.0);
        let factor = (c.schedule.reference_speed_fps / u)
            .powi(2)
            .clamp(1.0, c.schedule.max_factor);

        // Rudder: locked, or closed on the centerline. `e > 0` asks for a yaw to the left.
        let r = &c.rudder;
        let e = r.k_offset_rad_per_ft * s.y_ft
            + r.k_heading_rad_per_rad * s.heading_rad
            + r.k_yaw_rate_rad_per_rps * s.r_rps;
        let rudder = if r.centerline {
            e
        } else {
            r.locked_deg.to_radians()
        };
        // At or past the stop either way: the clamp below cannot change the verdict.
        let saturated = l.rudder_saturated(rudder);

        // Bank into swerve: latched once the rudder is at its stop and a swerve has begun.
        let sw = &c.swerve;
        if sw.enabled && saturated && s.heading_rad.abs() >= sw.heading_trigger_deg.to_radians() {
            self.swerve_active = true;
        }
        let bank_cmd = if self.swerve_active {
            // Banking puts a side force at the c.g.; about a main gear ahead of the c.g. a
            // bank to the right yaws the nose left, about one behind it yaws it right.
            let sign = if self.ctx.main_xn_ft > 0.0 { 1.0 } else { -1.0 };
            let lim = sw.bank_limit_deg.to_radians();
            (sign * sw.k_bank_rad_per_rad * e).clamp(-lim, lim)
        } else {
            c.aileron.bank_target_deg.to_radians()
        };

        let a = &c.aileron;
        let aileron =
            -factor * (a.kp_rad_per_rad * (s.bank_rad - bank_cmd) + a.kd_rad_per_rps * s.p_rps);
        let el = &c.elevator;
        let pitch_err = s.pitch_rad - el.pitch_target_deg.to_radians();
        let unsat = factor * (el.kp_rad_per_rad * pitch_err + el.kd_rad_per_rps * s.q_rps)
            + el.ki_rad_per_rad_s * self.pitch_integral_rad_s;
        // Integrate only while the elevator is inside its limits (no wind-up).
        if unsat.abs() < l.elevator_max_rad {
            self.pitch_integral_rad_s += pitch_err * self.dt_s;
        }
        // The pilot's own stops are the aircraft's: the plant's clamp then changes nothing.
        let (controls, _) = l.clamp(&Controls {
            rudder_rad: rudder,
            aileron_rad: aileron,
            elevator_rad: unsat,
            nose_steer_rad: 0.0,
            brake: c.brake,
        });
        controls
    }
}
