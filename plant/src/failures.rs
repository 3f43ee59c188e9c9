//! The failures behind veer-offs, as a scenario sets them: a reverser that does not deploy, an
//! engine that fails at touchdown, a brake that does not work, no nose-wheel steering.

use crate::aircraft::{Caster, MAX_GEAR, Mount};
use crate::engine::MAX_ENGINES;

/// Natural frequency of a nose wheel castering freely once its steering has failed, rad/s:
/// assumed, a shimmy-damped nose gear's (the steering actuator then acts as the shimmy damper).
pub const FREE_NOSE_OMEGA_RAD_PER_S: f64 = 10.0;

/// Damping ratio of a freely castering nose wheel: assumed, as [`FREE_NOSE_OMEGA_RAD_PER_S`].
pub const FREE_NOSE_ZETA: f64 = 0.7;

/// Which parts have failed, by engine and gear slot.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Failures {
    /// Each engine's reverser stays stowed whatever its lever asks (its engine is then held at
    /// idle by the interlock while the reverse lever is up).
    pub reverser_inop: [bool; MAX_ENGINES],
    /// Each engine fails (no thrust) at the first main-wheel contact.
    pub engine_fails_at_touchdown: [bool; MAX_ENGINES],
    /// Each gear unit's brake gives no torque (pedal and autobrake alike).
    pub brake_inop: [bool; MAX_GEAR],
    /// The steerable wheel's steering is lost: it casters freely within its steering limit
    /// ([`free_nose_mount`]).
    pub nose_steering_inop: bool,
}

impl Failures {
    /// Whether nothing has failed.
    pub fn is_none(&self) -> bool {
        *self == Failures::default()
    }
}

/// The mount of a steerable wheel whose steering has failed: castering with the assumed
/// dynamics above, its stops at the steering limit. Other mounts are unchanged.
pub fn free_nose_mount(m: Mount) -> Mount {
    match m {
        Mount::Steerable { max_rad, .. } => Mount::Castering(Caster {
            omega_rad_per_s: FREE_NOSE_OMEGA_RAD_PER_S,
            zeta: FREE_NOSE_ZETA,
            stop_rad: max_rad,
            lockable: false,
        }),
        other => other,
    }
}
