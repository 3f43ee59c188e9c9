//! The small types the plant's dynamics and its contact model share: the integrated state,
//! one wheel's output, and the angle wrap.

use glam::{DQuat, DVec2, DVec3};

use crate::aircraft::MAX_GEAR;

/// The integrated state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct State {
    /// C.g. position in the runway frame, ft (z down; negative is above the runway).
    pub pos_ft: DVec3,
    /// Attitude, body to runway.
    pub att: DQuat,
    /// Body-axis velocity (u, v, w), ft/s.
    pub vel_fps: DVec3,
    /// Body rates (p, q, r), rad/s.
    pub omega_rps: DVec3,
    /// Castering angle of each wheel (0 for others), rad, positive nose-right.
    pub caster_rad: [f64; MAX_GEAR],
    /// Castering angle rate of each wheel, rad/s.
    pub caster_rate_rps: [f64; MAX_GEAR],
    /// Deflection of each contact's static friction in its wheel's axes (x along, y across
    /// the wheel), ft: the tread's displacement from where it stuck ([`crate::contact`]); under
    /// the brush law, a rolling unit's tread deflection ([`crate::wheel`]).
    pub stick_ft: [DVec2; MAX_GEAR],
    /// Spin of each brush-law wheel, rad/s, positive rolling forward (0 for other units).
    pub wheel_omega_radps: [f64; MAX_GEAR],
}

impl State {
    /// `self + k d`, over the first `n` caster slots (the others stay as they are: zero).
    pub(crate) fn axpy(&self, k: f64, d: &State, n: usize) -> State {
        let mut s = *self;
        s.pos_ft += k * d.pos_ft;
        s.att = self.att + d.att * k;
        s.vel_fps += k * d.vel_fps;
        s.omega_rps += k * d.omega_rps;
        for i in 0..n {
            s.caster_rad[i] += k * d.caster_rad[i];
            s.caster_rate_rps[i] += k * d.caster_rate_rps[i];
            s.stick_ft[i] += k * d.stick_ft[i];
            s.wheel_omega_radps[i] += k * d.wheel_omega_radps[i];
        }
        s
    }
}

/// What one wheel or skid is doing.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct WheelOutput {
    /// Vertical load, lbf (>= 0).
    pub fz_lbf: f64,
    /// Side force on the airframe across the wheel, lbf, positive to the wheel's right.
    pub fy_lbf: f64,
    /// Force on the airframe along the wheel, lbf (friction and brakes; negative retards).
    pub fx_lbf: f64,
    /// Slip angle, rad.
    pub slip_rad: f64,
    /// Steering or castering angle relative to the body, rad.
    pub steer_rad: f64,
    /// Wheel angular speed, rad/s, positive rolling forward (0 for a skid, and for a wheel of a
    /// law without a spin state: `paper`, `jsbsim`).
    pub omega_radps: f64,
    /// Longitudinal slip ratio, the paper's S: forward speed less the tire's peripheral speed,
    /// over the forward speed; positive braking, 1 locked (0 without a spin state).
    pub slip_ratio: f64,
    /// Brake torque applied to the wheel, lbf ft (0 unbraked or without a spin state).
    pub brake_torque_lbf_ft: f64,
}

/// `a` wrapped into [-pi, pi), rad.
#[inline]
pub(crate) fn wrap_pi(a: f64) -> f64 {
    use std::f64::consts::{PI, TAU};
    // Already in range (every call in a step): `a - TAU * 0.0` is `a`, without the floor.
    if (-PI..PI).contains(&a) {
        return a;
    }
    a - TAU * ((a + PI) / TAU).floor()
}
