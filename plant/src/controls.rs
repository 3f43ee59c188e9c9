//! The controls the plant applies and the one place they are clamped to the aircraft's limits.

/// The most engines an aircraft may have (matches the wire format).
pub const MAX_ENGINES: usize = 4;

/// Control-surface deflections and wheel commands, rad (brakes 0..1).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Controls {
    /// Rudder, rad; positive trailing edge left, yawing the nose left (left pedal forward).
    pub rudder_rad: f64,
    /// Aileron, rad; positive rolls right.
    pub aileron_rad: f64,
    /// Elevator, rad; positive trailing edge down, pitching the nose down.
    pub elevator_rad: f64,
    /// Nose-wheel tiller command, rad; positive steers right. A steerable wheel adds its pedal
    /// interconnect to it (see [`steered_wheel_rad`]).
    pub nose_steer_rad: f64,
    /// Brake of the wheels left of the centerline (`yn_ft < 0`), 0 (off) to 1 (full).
    pub brake_left: f64,
    /// Brake of the wheels right of the centerline (`yn_ft > 0`), 0 (off) to 1 (full).
    pub brake_right: f64,
    /// Center brake, 0 (off) to 1 (full): JSBSim's `fcs/center-brake-cmd-norm`
    /// (`FGFCS::SetCBrake`), read only by the `jsbsim` law's CENTER, NOSE and TAIL brake
    /// groups (see [`crate::jsbsim::BrakeGroup`]); the other laws brake a centerline wheel by
    /// the pedals' mean ([`Controls::brake_at`]). The wire command carries it
    /// (`PilotCommand::v3`); JSBSim's own default is 0.
    pub brake_center: f64,
    /// Whether a lockable castering wheel is locked straight (see [`crate::aircraft::Caster`]).
    pub tail_wheel_locked: bool,
    /// Each engine's power lever, 0 (idle) to 1 (maximum), in the aircraft file's engine order:
    /// forward thrust with its reverse lever down, reverse thrust with it up
    /// ([`crate::engine::Engine::advance`]). Entries past the aircraft's engines are ignored.
    pub throttle: [f64; MAX_ENGINES],
    /// Each engine's reverse lever: up (true) asks its reverser deployed.
    pub reverse: [bool; MAX_ENGINES],
    /// Spoiler (speed-brake) lever, 0 (down) to 1 (up).
    pub spoiler: f64,
    /// Whether the spoiler lever is armed: the ground spoilers deploy at touchdown
    /// ([`crate::spoilers::Spoilers::target`]).
    pub spoilers_armed: bool,
    /// Autobrake selector: 0 off, `n` the aircraft's `n`th level ([`crate::autobrake`]);
    /// above the aircraft's levels it is clamped to its highest.
    pub autobrake: u32,
}

impl Controls {
    /// The continuous controls as `(field name, value)` pairs, in struct order (the flags and
    /// the autobrake selector are not among them).
    pub fn fields(&self) -> [(&'static str, f64); 12] {
        [
            ("rudder_rad", self.rudder_rad),
            ("aileron_rad", self.aileron_rad),
            ("elevator_rad", self.elevator_rad),
            ("nose_steer_rad", self.nose_steer_rad),
            ("brake_left", self.brake_left),
            ("brake_right", self.brake_right),
            ("brake_center", self.brake_center),
            ("throttle[0]", self.throttle[0]),
            ("throttle[1]", self.throttle[1]),
            ("throttle[2]", self.throttle[2]),
            ("throttle[3]", self.throttle[3]),
            ("spoiler", self.spoiler),
        ]
    }

    /// Whether every forward thrust lever of the first `engines` engines is at idle (at or
    /// below [`crate::engine::IDLE_LEVER`]): an engine whose reverse lever is up counts as idle
    /// (its forward lever is, on a transport's interlocked quadrant), so reverse thrust neither
    /// disarms the autobrake nor keeps the spoilers down.
    pub fn levers_idle(&self, engines: usize) -> bool {
        let n = engines.min(MAX_ENGINES);
        self.throttle[..n]
            .iter()
            .zip(&self.reverse[..n])
            .all(|(&t, &r)| r || t <= crate::engine::IDLE_LEVER)
    }

    /// The first non-finite field, if any, as `(name, value)`.
    pub fn first_non_finite(&self) -> Option<(&'static str, f64)> {
        self.fields().into_iter().find(|(_, v)| !v.is_finite())
    }

    /// The brake acting on a wheel `yn_ft` right of the centerline, 0..1: the left brake for a
    /// wheel left of it, the right brake for one right of it, and their mean for a wheel on
    /// it (a single centerline wheel braked by either pedal, as from a hand lever).
    pub fn brake_at(&self, yn_ft: f64) -> f64 {
        if yn_ft < 0.0 {
            self.brake_left
        } else if yn_ft > 0.0 {
            self.brake_right
        } else {
            0.5 * (self.brake_left + self.brake_right)
        }
    }
}

/// The angle of a steerable wheel to the body, rad, positive right: the tiller plus the rudder
/// pedals through the interconnect, `nose_steer_rad - rad_per_rudder_rad * rudder_rad` (a right
/// pedal is negative rudder and steers right), held within `+/- max_rad`.
pub fn steered_wheel_rad(c: &Controls, rad_per_rudder_rad: f64, max_rad: f64) -> f64 {
    let m = max_rad.abs();
    (c.nose_steer_rad - rad_per_rudder_rad * c.rudder_rad).clamp(-m, m)
}

/// Fraction of the rudder limit at which the rudder counts as saturated (at its stop).
pub const RUDDER_SATURATION_FRACTION: f64 = 0.98;

/// Symmetric limits of an aircraft's controls, rad (the brakes are always 0..=1).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ControlLimits {
    /// Rudder, +/- rad.
    pub rudder_max_rad: f64,
    /// Aileron, +/- rad.
    pub aileron_max_rad: f64,
    /// Elevator, +/- rad.
    pub elevator_max_rad: f64,
    /// Tiller command of the steerable wheel, +/- rad (0 when no wheel steers).
    pub nose_steer_max_rad: f64,
    /// The highest autobrake level (0 without an autobrake).
    pub autobrake_levels: u32,
}

/// Bit set naming the fields [`ControlLimits::clamp`] changed.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct ClampedFields(u32);

impl ClampedFields {
    /// `rudder_rad` was clamped.
    pub const RUDDER: Self = Self(1 << 0);
    /// `aileron_rad` was clamped.
    pub const AILERON: Self = Self(1 << 1);
    /// `elevator_rad` was clamped.
    pub const ELEVATOR: Self = Self(1 << 2);
    /// `nose_steer_rad` was clamped.
    pub const NOSE_STEER: Self = Self(1 << 3);
    /// `brake_left` was clamped.
    pub const BRAKE_LEFT: Self = Self(1 << 4);
    /// `brake_right` was clamped.
    pub const BRAKE_RIGHT: Self = Self(1 << 5);
    /// `brake_center` was clamped.
    pub const BRAKE_CENTER: Self = Self(1 << 6);
    /// `throttle[0]` was clamped (`THROTTLE_0 << i` for engine `i`).
    pub const THROTTLE_0: Self = Self(1 << 7);
    /// `spoiler` was clamped.
    pub const SPOILER: Self = Self(1 << 11);
    /// `autobrake` was clamped to the aircraft's highest level.
    pub const AUTOBRAKE: Self = Self(1 << 12);

    /// In the order of [`Controls::fields`].
    const ORDER: [Self; 12] = [
        Self::RUDDER,
        Self::AILERON,
        Self::ELEVATOR,
        Self::NOSE_STEER,
        Self::BRAKE_LEFT,
        Self::BRAKE_RIGHT,
        Self::BRAKE_CENTER,
        Self(1 << 7),
        Self(1 << 8),
        Self(1 << 9),
        Self(1 << 10),
        Self::SPOILER,
    ];

    /// True if no field was clamped.
    pub fn is_empty(self) -> bool {
        self.0 == 0
    }

    /// True if every field in `other` was clamped.
    pub fn contains(self, other: Self) -> bool {
        self.0 & other.0 == other.0
    }

    /// Names of the clamped fields, in struct order.
    pub fn names(self) -> impl Iterator<Item = &'static str> {
        Self::ORDER
            .into_iter()
            .zip(Controls::default().fields())
            .filter(move |(f, _)| self.contains(*f))
            .map(|(_, (n, _))| n)
            .chain(self.contains(Self::AUTOBRAKE).then_some("autobrake"))
    }
}

impl ControlLimits {
    /// `c` with every field inside its limit, and which fields had to be moved; the flags
    /// (tail-wheel lock, reverse levers, spoiler arming) pass unchanged. NaN stays NaN: refuse non-finite controls before (see
    /// [`Controls::first_non_finite`]).
    pub fn clamp(&self, c: &Controls) -> (Controls, ClampedFields) {
        let mut clamped = ClampedFields::default();
        // Straight-line, field by field (called twice a tick): `v` moved into `[lo, hi]`,
        // its flag set when it had to move.
        let mut fit = |v: f64, lo: f64, hi: f64, flag: ClampedFields| {
            let out = v.clamp(lo, hi);
            if out != v {
                clamped.0 |= flag.0;
            }
            out
        };
        let sym = |m: f64| (-m.abs(), m.abs());
        let (r, a, e, n) = (
            sym(self.rudder_max_rad),
            sym(self.aileron_max_rad),
            sym(self.elevator_max_rad),
            sym(self.nose_steer_max_rad),
        );
        let applied = Controls {
            rudder_rad: fit(c.rudder_rad, r.0, r.1, ClampedFields::RUDDER),
            aileron_rad: fit(c.aileron_rad, a.0, a.1, ClampedFields::AILERON),
            elevator_rad: fit(c.elevator_rad, e.0, e.1, ClampedFields::ELEVATOR),
            nose_steer_rad: fit(c.nose_steer_rad, n.0, n.1, ClampedFields::NOSE_STEER),
            brake_left: fit(c.brake_left, 0.0, 1.0, ClampedFields::BRAKE_LEFT),
            brake_right: fit(c.brake_right, 0.0, 1.0, ClampedFields::BRAKE_RIGHT),
            brake_center: fit(c.brake_center, 0.0, 1.0, ClampedFields::BRAKE_CENTER),
            tail_wheel_locked: c.tail_wheel_locked,
            throttle: [0, 1, 2, 3].map(|i| {
                fit(
                    c.throttle[i],
                    0.0,
                    1.0,
                    ClampedFields(ClampedFields::THROTTLE_0.0 << i),
                )
            }),
            reverse: c.reverse,
            spoiler: fit(c.spoiler, 0.0, 1.0, ClampedFields::SPOILER),
            spoilers_armed: c.spoilers_armed,
            autobrake: c.autobrake.min(self.autobrake_levels),
        };
        if applied.autobrake != c.autobrake {
            clamped.0 |= ClampedFields::AUTOBRAKE.0;
        }
        (applied, clamped)
    }

    /// Whether a rudder deflection is at its stop (within [`RUDDER_SATURATION_FRACTION`]).
    pub fn rudder_saturated(&self, rudder_rad: f64) -> bool {
        self.rudder_max_rad > 0.0
            && rudder_rad.abs() >= RUDDER_SATURATION_FRACTION * self.rudder_max_rad
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const LIMITS: ControlLimits = ControlLimits {
        rudder_max_rad: 0.5,
        aileron_max_rad: 0.3,
        elevator_max_rad: 0.4,
        nose_steer_max_rad: 0.0,
        autobrake_levels: 0,
    };

    #[test]
    fn values_inside_the_limits_pass_unchanged() {
        let c = Controls {
            rudder_rad: -0.5,
            aileron_rad: 0.1,
            elevator_rad: 0.4,
            nose_steer_rad: 0.0,
            brake_left: 1.0,
            brake_right: 0.0,
            brake_center: 0.5,
            tail_wheel_locked: true,
            ..Controls::default()
        };
        assert_eq!(LIMITS.clamp(&c), (c, ClampedFields::default()));
    }

    #[test]
    fn each_field_out_of_range_is_clamped_and_named() {
        let c = Controls {
            rudder_rad: 9.0,
            aileron_rad: -9.0,
            elevator_rad: 0.0,
            nose_steer_rad: 0.2,
            brake_left: -0.5,
            brake_right: 3.0,
            brake_center: 1.5,
            tail_wheel_locked: false,
            ..Controls::default()
        };
        let (k, f) = LIMITS.clamp(&c);
        assert_eq!(
            (
                k.rudder_rad,
                k.aileron_rad,
                k.nose_steer_rad,
                k.brake_left,
                k.brake_right,
                k.brake_center
            ),
            (0.5, -0.3, 0.0, 0.0, 1.0, 1.0)
        );
        assert_eq!(
            f.names().collect::<Vec<_>>(),
            [
                "rudder_rad",
                "aileron_rad",
                "nose_steer_rad",
                "brake_left",
                "brake_right",
                "brake_center"
            ]
        );
    }

    #[test]
    fn a_non_finite_field_is_found_by_name() {
        let c = Controls {
            elevator_rad: f64::NEG_INFINITY,
            ..Controls::default()
        };
        assert_eq!(
            c.first_non_finite(),
            Some(("elevator_rad", f64::NEG_INFINITY))
        );
        assert_eq!(Controls::default().first_non_finite(), None);
        let c = Controls {
            brake_center: f64::NAN,
            ..Controls::default()
        };
        assert_eq!(c.first_non_finite().map(|(n, _)| n), Some("brake_center"));
    }

    #[test]
    fn the_rudder_saturates_near_its_stop_only() {
        assert!(LIMITS.rudder_saturated(-0.495));
        assert!(!LIMITS.rudder_saturated(0.48));
        let none = ControlLimits {
            rudder_max_rad: 0.0,
            ..LIMITS
        };
        assert!(!none.rudder_saturated(0.0));
    }

    #[test]
    fn each_side_brakes_its_own_wheels_and_a_centerline_wheel_takes_the_mean() {
        // JSBSim's center brake is the jsbsim law's alone: the pedals' law ignores it.
        let c = Controls {
            brake_left: 0.8,
            brake_right: 0.2,
            brake_center: 0.9,
            ..Controls::default()
        };
        assert_eq!(c.brake_at(-4.4), 0.8);
        assert_eq!(c.brake_at(4.4), 0.2);
        assert!((c.brake_at(0.0) - 0.5).abs() < 1e-15);
    }

    #[test]
    fn the_pedals_steer_the_way_they_point_and_the_sum_stays_inside_the_limit() {
        let max = 10f64.to_radians();
        let right_pedal = Controls {
            rudder_rad: -0.2,
            ..Controls::default()
        };
        assert!((steered_wheel_rad(&right_pedal, 0.4, max) - 0.08).abs() < 1e-15);
        let both = Controls {
            nose_steer_rad: 0.15,
            ..right_pedal
        };
        assert_eq!(steered_wheel_rad(&both, 0.4, max), max);
        let left = Controls {
            rudder_rad: 5.0,
            nose_steer_rad: -5.0,
            ..Controls::default()
        };
        assert_eq!(steered_wheel_rad(&left, 0.4, max), -max);
        assert_eq!(steered_wheel_rad(&left, 0.4, 0.0), 0.0);
    }
}
