//! The wheel of a rolling unit under the brush law: its spin, its tread, its brake and the
//! brake's anti-skid.
//!
//! - **Spin**: `I dw/dt = -R Fx - T`, `w` rolling forward positive, `Fx` the ground's force
//!   along the wheel, `T` the friction torque on the axle: the applied brake torque plus the
//!   rolling resistance `mu Fz R`, against the spin. A wheel whose spin reaches zero while `T`
//!   can hold what the ground asks, `|R Fx| <= T`, locks; it stays locked until the ground asks
//!   more than `T` ([`WheelBrake::locked`]). The latch is decided between steps, so a locked
//!   wheel has no spin to integrate and the force on it comes from its tread alone.
//! - **Tread**: the deflection of the contact patch `z` (along and across the wheel, ft),
//!   `dz/dt = V_s - |u| z / sigma` (Pacejka's transient slip with relaxation lengths `sigma`
//!   that are the tire's), whose slips `z / sigma` feed [`crate::brush`]; at rest it is a spring
//!   of fixed stiffness `C / sigma` per unit load, which holds a parked aircraft.
//! - **Brake**: a torque capacity; the pedal (and the anti-skid) command a torque through a
//!   first-order actuator.
//! - **Anti-skid**: a wheel-deceleration controller with pressure-bias modulation ([`AntiSkid`]).

/// The wheel of a rolling unit (fixed, steerable or castering) under the brush law.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Wheel {
    /// Rolling radius, ft: the ground speed of a freely rolling wheel over its spin.
    pub radius_ft: f64,
    /// Polar moment of inertia of wheel, tire and the brake's rotating parts, slug ft^2.
    pub inertia_slug_ft2: f64,
    /// Lateral relaxation length, ft: how far the tire rolls to build up a side force.
    pub relaxation_length_ft: f64,
    /// Longitudinal relaxation length, ft.
    pub relaxation_length_long_ft: f64,
    /// Longitudinal slip stiffness per unit load, `d(Fx/Fz)/dS` at zero slip.
    pub slip_stiffness: f64,
    /// The brake, on a braked unit.
    pub brake: Option<Brake>,
}

/// A wheel brake.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Brake {
    /// Torque at full pedal, lbf ft.
    pub torque_max_lbf_ft: f64,
    /// Time constant of the actuator from commanded to applied torque, s.
    pub time_constant_s: f64,
    /// The anti-skid, when the brake has one.
    pub anti_skid: Option<AntiSkid>,
}

/// A wheel-deceleration anti-skid with pressure-bias modulation and a slip-ratio backstop, as
/// transport systems are built (Hydro-Aire Mark II/III class): it measures each wheel's slip
/// ratio against the ground speed (an inertial reference, as on current transports) and
/// limits the brake torque the pedal asks. A wheel whose slip grows faster than
/// [`ANTI_SKID_RATE_PER_S`] is decelerating away from the aircraft, which happens only past
/// the peak of the friction-slip curve; so the anti-skid releases then, or when the slip passes
/// `slip_max`. Releasing, it lowers the limit at the dump rate for as long as the slip still
/// grows and holds it once the wheel spins back up; when the slip has fallen to half of what
/// it was at the release, it re-applies, raising the limit at the re-apply rate (scaled by the
/// torque at the last release, its pressure bias). So it cycles about the peak whatever the
/// runway's friction; below [`ANTI_SKID_MIN_FPS`] it passes the pedal, as real ones do at taxi
/// speed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AntiSkid {
    /// The largest slip ratio it lets a wheel reach before it releases.
    pub slip_max: f64,
}

/// Growth of the slip ratio, per second, past which the anti-skid releases. Assumed: a wheel
/// losing half of its synchronous speed per second relative to the aircraft (a deceleration
/// detector's threshold of that order); braking on the stable side of the curve, the torque
/// ramping as the anti-skid re-applies, grows the slip by well under 0.1 per second.
pub const ANTI_SKID_RATE_PER_S: f64 = 0.5;

/// Slip-ratio rate, per second, slower than which a recovering wheel counts as settled: the end
/// of a release whose slip has stopped falling short of half its onset's (a tenth of
/// [`ANTI_SKID_RATE_PER_S`], assumed).
pub const ANTI_SKID_SETTLED_PER_S: f64 = 0.05;

/// Slip ratio below which the anti-skid does not release for a growing slip (the wheel's own
/// vibration on its tread). Assumed.
pub const ANTI_SKID_SLIP_MIN: f64 = 0.005;

/// Time the anti-skid takes to dump the torque of the last release, s. Assumed: a skid
/// detector dumps brake pressure within a few hundredths of a second.
pub const ANTI_SKID_DUMP_S: f64 = 0.1;

/// Time the anti-skid takes to re-apply the torque of the last release, s. Assumed:
/// re-application ramps slower than the dump, as in pressure-bias modulation.
pub const ANTI_SKID_APPLY_S: f64 = 1.0;

/// How far above the applied torque the re-applying limit may run, as a share of the torque at
/// the last release: a pedal pressed anew starts from there, not from the capacity. Assumed.
pub const ANTI_SKID_HEADROOM: f64 = 0.5;

/// Ground speed below which the anti-skid passes the pedal's torque unmodified, ft/s (10 kt,
/// where transport anti-skid systems drop out).
pub const ANTI_SKID_MIN_FPS: f64 = 16.9;

/// How long a wheel that touched down at rest must roll spun up (its slip below the anti-skid's
/// backstop) before the anti-skid lets its brake act, s (touchdown protection): assumed, about
/// the time the struts take to settle after the first contact, as a transport's anti-skid holds
/// the brakes released at touchdown until the wheels have spun up (Boeing 737 FCOM, "Antiskid
/// Protection": touchdown protection).
pub const SPIN_UP_SETTLE_S: f64 = 1.0;

/// Below this rolling speed the tread's low-speed damping acts (fading linearly to zero at
/// it), ft/s: at speed the relaxation damps the tread, at rest nothing else would.
pub const TREAD_DAMPING_FPS: f64 = 3.0;

/// Damping ratio of the airframe on its treads at low speed (across every wheel, and along a
/// locked one), from the tread rubber's hysteresis. Assumed: light enough that a skid ending
/// at the stop lets go of its force at under a hundredth of the load per millisecond
/// (`2 zeta sqrt(K / g)` times the deceleration), heavy enough that the airframe settles in a
/// few swings.
pub const TREAD_DAMPING_RATIO: f64 = 0.4;

/// Time over which a locked wheel's tread takes up the airframe's damping, s: on a free wheel
/// the tread damping is sized for the wheel's spin on it (far lighter, or the explicit step
/// would not hold), and a step between the two at the lock would jolt the force.
pub const LOCK_DAMPING_RAMP_S: f64 = 0.1;

/// The brake, anti-skid and lock state of one wheel, kept between steps.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct WheelBrake {
    /// Whether the wheel is locked: held at zero spin by its brake (or its rolling resistance
    /// at rest) until the ground asks more torque than they hold.
    pub locked: bool,
    /// Sign of the spin the friction torque opposes during the step (+1 rolling forward).
    pub spin_sign: f64,
    /// How far a locked wheel's tread has taken up the airframe's damping, 0..1
    /// ([`LOCK_DAMPING_RAMP_S`]); 0 on a free wheel.
    pub lock_ramp: f64,
    /// Brake torque applied, lbf ft.
    pub torque_lbf_ft: f64,
    /// The anti-skid's torque limit, lbf ft (the capacity when it does not act).
    pub limit_lbf_ft: f64,
    /// Whether the anti-skid is in its release phase.
    pub releasing: bool,
    /// The slip ratio the anti-skid measured at the last step.
    pub slip_prev: f64,
    /// The slip ratio at the last release.
    pub onset_slip: f64,
    /// The applied torque at the last skid's onset, lbf ft (the capacity before the first):
    /// the level the dump and re-apply rates scale with.
    pub onset_lbf_ft: f64,
    /// Touchdown protection: set when the wheel meets the runway at rest
    /// ([`crate::dynamics::Plant::stop_wheels`]); the anti-skid holds the brake off until the
    /// wheel has spun up and rolled for [`SPIN_UP_SETTLE_S`].
    pub touchdown_protected: bool,
    /// How long the protected wheel has rolled with its slip below the anti-skid's backstop, s.
    pub spun_up_s: f64,
}

impl Brake {
    /// One step of `dt_s` of the anti-skid and the actuator: the pedal `pedal` (0..1) asks
    /// `pedal * torque_max`, the anti-skid limits it from the slip ratio `slip` measured at
    /// ground speed `u_fps`, and the applied torque follows the command with the actuator's lag
    /// (exact for a command held over the step).
    pub fn step(&self, b: &mut WheelBrake, pedal: f64, slip: f64, u_fps: f64, dt_s: f64) {
        let cap = self.torque_max_lbf_ft;
        let asked = pedal.clamp(0.0, 1.0) * cap;
        if let Some(a) = self.anti_skid
            && b.touchdown_protected
        {
            b.spun_up_s = if slip <= a.slip_max {
                b.spun_up_s + dt_s
            } else {
                0.0
            };
            b.slip_prev = slip;
            if b.spun_up_s < SPIN_UP_SETTLE_S {
                let k = 1.0 - (-dt_s / self.time_constant_s).exp();
                b.torque_lbf_ft -= k * b.torque_lbf_ft;
                return;
            }
            b.touchdown_protected = false;
        }
        let command = match self.anti_skid {
            Some(a) if u_fps.abs() >= ANTI_SKID_MIN_FPS => {
                let rate = (slip - b.slip_prev) / dt_s;
                if !b.releasing
                    && (slip > a.slip_max
                        || (slip > ANTI_SKID_SLIP_MIN && rate > ANTI_SKID_RATE_PER_S))
                {
                    b.releasing = true;
                    b.limit_lbf_ft = b.limit_lbf_ft.min(b.torque_lbf_ft);
                    b.onset_lbf_ft = b.torque_lbf_ft.max(1e-6 * cap);
                    b.onset_slip = slip;
                } else if b.releasing
                    && (slip < 0.5 * b.onset_slip.min(a.slip_max)
                        || ((-ANTI_SKID_SETTLED_PER_S..=0.0).contains(&rate)
                            && slip < 0.5 * a.slip_max))
                {
                    // The wheel has recovered: its slip has halved, or it has settled (neither
                    // growing nor falling faster than the settled rate) well inside the backstop. A held torque gives a steady
                    // slip, which may stay above half the onset's: a rate alarm at a pedal's
                    // step trips at a slip of 0.005 and the slip then settles at 0.008.
                    b.releasing = false;
                }
                let level = b.onset_lbf_ft;
                if b.releasing {
                    if rate > 0.0 || slip > a.slip_max {
                        b.limit_lbf_ft =
                            (b.limit_lbf_ft - level * dt_s / ANTI_SKID_DUMP_S).max(0.0);
                    }
                } else {
                    b.limit_lbf_ft = (b.limit_lbf_ft + level * dt_s / ANTI_SKID_APPLY_S)
                        .min(b.torque_lbf_ft + ANTI_SKID_HEADROOM * level)
                        .min(cap);
                }
                b.slip_prev = slip;
                asked.min(b.limit_lbf_ft)
            }
            _ => {
                b.releasing = false;
                b.limit_lbf_ft = cap;
                b.onset_lbf_ft = cap;
                b.slip_prev = slip;
                asked
            }
        };
        let k = 1.0 - (-dt_s / self.time_constant_s).exp();
        b.torque_lbf_ft += k * (command - b.torque_lbf_ft);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn brake(anti_skid: bool) -> Brake {
        Brake {
            torque_max_lbf_ft: 1000.0,
            time_constant_s: 0.05,
            anti_skid: anti_skid.then_some(AntiSkid { slip_max: 0.2 }),
        }
    }

    #[test]
    fn the_actuator_is_a_first_order_lag() {
        let b = brake(false);
        let mut s = WheelBrake::default();
        let dt = 0.001;
        for _ in 0..50 {
            b.step(&mut s, 1.0, 0.0, 100.0, dt);
        }
        // One time constant: 1 - 1/e of the step.
        let want = 1000.0 * (1.0 - (-1.0f64).exp());
        assert!((s.torque_lbf_ft - want).abs() < 1e-9, "{s:?}");
    }

    #[test]
    fn the_anti_skid_dumps_while_the_skid_grows_holds_as_the_wheel_recovers_and_reapplies() {
        let b = brake(true);
        let mut s = WheelBrake {
            limit_lbf_ft: 1000.0,
            onset_lbf_ft: 1000.0,
            slip_prev: 0.05,
            ..WheelBrake::default()
        };
        let dt = 0.001;
        // Pressed from nothing, the limit starts at its headroom above the applied torque.
        b.step(&mut s, 1.0, 0.05, 100.0, dt);
        assert_eq!(s.limit_lbf_ft, ANTI_SKID_HEADROOM * 1000.0);
        for _ in 0..3000 {
            b.step(&mut s, 1.0, 0.05, 100.0, dt);
        }
        let held = s.torque_lbf_ft;
        assert!(held > 990.0 && !s.releasing, "{s:?}");
        // A skid beginning: the slip grows at 2 /s, past the release rate.
        let mut slip = 0.05;
        for _ in 0..40 {
            slip += 2.0 * dt;
            b.step(&mut s, 1.0, slip, 100.0, dt);
        }
        assert!(s.releasing);
        // Dumped from the onset torque over ANTI_SKID_DUMP_S, for as long as the slip grew.
        let onset = s.onset_lbf_ft;
        assert!((onset - held).abs() < 0.1 * held, "{s:?}");
        let want = onset * (1.0 - 40.0 * dt / ANTI_SKID_DUMP_S);
        assert!(
            (s.limit_lbf_ft - want).abs() < 1e-6 * onset,
            "{s:?} vs {want}"
        );
        // The wheel recovers (slip falling): the limit holds until the slip has halved.
        let limit = s.limit_lbf_ft;
        while slip > 0.5 * s.onset_slip + 2.0 * dt {
            slip -= 1.0 * dt;
            b.step(&mut s, 1.0, slip, 100.0, dt);
            assert!(s.releasing && s.limit_lbf_ft == limit, "{s:?}");
        }
        // Then it re-applies at the onset torque per ANTI_SKID_APPLY_S (within its headroom).
        slip -= 3.0 * dt;
        b.step(&mut s, 1.0, slip, 100.0, dt);
        assert!(!s.releasing);
        assert!((s.limit_lbf_ft - (limit + onset * dt / ANTI_SKID_APPLY_S)).abs() < 1e-9);
        // Past slip_max it releases whatever the rate.
        let mut t = s;
        b.step(&mut t, 1.0, 0.25, 100.0, dt);
        assert!(t.releasing);
        // Below 10 kt the pedal passes.
        b.step(&mut s, 1.0, 0.9, 10.0, dt);
        assert_eq!(s.limit_lbf_ft, 1000.0);
    }
}
