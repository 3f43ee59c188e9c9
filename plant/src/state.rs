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
    /// Every component zero (the attitude quaternion too): the start of a derivative, whose
    /// per-unit entries past the aircraft's units stay zero.
    pub(crate) const ZERO: State = State {
        pos_ft: DVec3::ZERO,
        att: DQuat::from_xyzw(0.0, 0.0, 0.0, 0.0),
        vel_fps: DVec3::ZERO,
        omega_rps: DVec3::ZERO,
        caster_rad: [0.0; MAX_GEAR],
        caster_rate_rps: [0.0; MAX_GEAR],
        stick_ft: [DVec2::ZERO; MAX_GEAR],
        wheel_omega_radps: [0.0; MAX_GEAR],
    };

    /// `out = self + k d`, over the first `n` per-unit slots: the slots past them are left as
    /// they are in `out` (zero in every state the plant builds), so a step touches only the
    /// aircraft's own units of the [`MAX_GEAR`]-long arrays.
    pub(crate) fn axpy_into(&self, k: f64, d: &State, n: usize, out: &mut State) {
        out.pos_ft = self.pos_ft + k * d.pos_ft;
        out.att = self.att + d.att * k;
        out.vel_fps = self.vel_fps + k * d.vel_fps;
        out.omega_rps = self.omega_rps + k * d.omega_rps;
        for i in 0..n {
            out.caster_rad[i] = self.caster_rad[i] + k * d.caster_rad[i];
            out.caster_rate_rps[i] = self.caster_rate_rps[i] + k * d.caster_rate_rps[i];
            out.stick_ft[i] = self.stick_ft[i] + k * d.stick_ft[i];
            out.wheel_omega_radps[i] = self.wheel_omega_radps[i] + k * d.wheel_omega_radps[i];
        }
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
