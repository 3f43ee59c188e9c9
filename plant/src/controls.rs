//! The controls the plant applies and the one place they are clamped to the aircraft's limits.

/// Control-surface deflections and wheel commands, rad (brake 0..1).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Controls {
    /// Rudder, rad; positive trailing edge left, yawing the nose left.
    pub rudder_rad: f64,
    /// Aileron, rad; positive rolls right.
    pub aileron_rad: f64,
    /// Elevator, rad; positive trailing edge down, pitching the nose down.
    pub elevator_rad: f64,
    /// Nose-wheel steering command, rad; positive steers right.
    pub nose_steer_rad: f64,
    /// Brake, 0 (off) to 1 (full).
    pub brake: f64,
}

impl Controls {
    /// The controls as `(field name, value)` pairs, in struct order.
    pub fn fields(&self) -> [(&'static str, f64); 5] {
        [
            ("rudder_rad", self.rudder_rad),
            ("aileron_rad", self.aileron_rad),
            ("elevator_rad", self.elevator_rad),
            ("nose_steer_rad", self.nose_steer_rad),
            ("brake", self.brake),
        ]
    }

    /// The first non-finite field, if any, as `(name, value)`.
    pub fn first_non_finite(&self) -> Option<(&'static str, f64)> {
        self.fields().into_iter().find(|(_, v)| !v.is_finite())
    }
}

/// Fraction of the rudder limit at which the rudder counts as saturated (at its stop).
pub const RUDDER_SATURATION_FRACTION: f64 = 0.98;

/// Symmetric limits of an aircraft's controls, rad (the brake is always 0..=1).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ControlLimits {
    /// Rudder, +/- rad.
    pub rudder_max_rad: f64,
    /// Aileron, +/- rad.
    pub aileron_max_rad: f64,
    /// Elevator, +/- rad.
    pub elevator_max_rad: f64,
    /// Steerable wheel, +/- rad (0 when no wheel steers).
    pub nose_steer_max_rad: f64,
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
    /// `brake` was clamped.
    pub const BRAKE: Self = Self(1 << 4);

    /// In the order of [`Controls::fields`].
    const ORDER: [Self; 5] = [
        Self::RUDDER,
        Self::AILERON,
        Self::ELEVATOR,
        Self::NOSE_STEER,
        Self::BRAKE,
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
    }
}

impl ControlLimits {
    /// `c` with every field inside its limit, and which fields had to be moved. NaN stays NaN:
    /// refuse non-finite controls before (see [`Controls::first_non_finite`]).
    pub fn clamp(&self, c: &Controls) -> (Controls, ClampedFields) {
        let sym = |m: f64| (-m.abs(), m.abs());
        let bounds = [
            sym(self.rudder_max_rad),
            sym(self.aileron_max_rad),
            sym(self.elevator_max_rad),
            sym(self.nose_steer_max_rad),
            (0.0, 1.0),
        ];
        let mut out = [0.0; 5];
        let mut clamped = ClampedFields::default();
        for (k, ((_, v), (lo, hi))) in c.fields().into_iter().zip(bounds).enumerate() {
            out[k] = v.clamp(lo, hi);
            if out[k] != v {
                clamped.0 |= ClampedFields::ORDER[k].0;
            }
        }
        let [rudder_rad, aileron_rad, elevator_rad, nose_steer_rad, brake] = out;
        (
            Controls {
                rudder_rad,
                aileron_rad,
                elevator_rad,
                nose_steer_rad,
                brake,
            },
            clamped,
        )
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
    };

    #[test]
    fn values_inside_the_limits_pass_unchanged() {
        let c = Controls {
            rudder_rad: -0.5,
            aileron_rad: 0.1,
            elevator_rad: 0.4,
            nose_steer_rad: 0.0,
            brake: 1.0,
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
            brake: -0.5,
        };
        let (k, f) = LIMITS.clamp(&c);
        assert_eq!(
            (k.rudder_rad, k.aileron_rad, k.nose_steer_rad, k.brake),
            (0.5, -0.3, 0.0, 0.0)
        );
        assert_eq!(
            f.names().collect::<Vec<_>>(),
            ["rudder_rad", "aileron_rad", "nose_steer_rad", "brake"]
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
}
