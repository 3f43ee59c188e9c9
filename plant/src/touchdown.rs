//! Touchdown as an initial condition: the main wheels at first contact with a sink rate, a
//! crab, a bank and a pitch attitude at an airspeed, in the wind of the first instant.
//!
//! The aircraft flies along `track` over the runway, sinking at `sink_fps`, with its heading
//! `track + crab`; the ground speed along the track is the one that makes the airspeed
//! `airspeed_fps` in the given wind (`|v_ground - wind| = V_air`, a quadratic). The c.g. height
//! puts the lowest main-gear contact point (strut extended) on the runway; no other unit may
//! be lower. Body rates are zero and the wheels are at rest (they spin up on the runway).

use glam::{DQuat, DVec3, EulerRot};

/// Largest touchdown sink rate, ft/s (certification's limit-load landing is 10 ft/s at the
/// design landing weight, 14 CFR 25.473; 20 ft/s is past any strut's design).
pub const MAX_SINK_FPS: f64 = 20.0;

/// Largest touchdown crab, deg.
pub const MAX_CRAB_DEG: f64 = 30.0;

/// A touchdown (radians inside).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Touchdown {
    /// True airspeed, ft/s.
    pub airspeed_fps: f64,
    /// Sink rate, ft/s (positive down).
    pub sink_fps: f64,
    /// Crab: heading minus track, rad (positive nose right of the track).
    pub crab_rad: f64,
    /// Track over the runway, rad (0 along the centerline).
    pub track_rad: f64,
    /// Pitch attitude, rad.
    pub pitch_rad: f64,
    /// Bank, rad.
    pub bank_rad: f64,
    /// Lateral offset of the c.g. from the centerline, ft.
    pub y_ft: f64,
    /// Distance of the c.g. along the runway at touchdown, ft (from the threshold, say: where
    /// the runway frame's x starts).
    pub x_ft: f64,
}

/// Why a touchdown cannot be set up.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
pub enum TouchdownError {
    /// The airspeed is too low for the wind: no ground speed along the track gives it.
    #[error(
        "an airspeed of {airspeed_fps} ft/s cannot be flown along the track in this wind (the wind across the track and the sink alone make {least_fps:.1} ft/s)"
    )]
    AirspeedTooLow {
        /// The airspeed asked, ft/s.
        airspeed_fps: f64,
        /// The least airspeed possible along the track, ft/s.
        least_fps: f64,
    },
    /// The ground speed along the track would be negative.
    #[error(
        "the wind along the track exceeds the airspeed: the aircraft would touch down moving backward"
    )]
    Backward,
    /// A value is out of range or not finite.
    #[error("touchdown `{0}` is out of range or not finite")]
    OutOfRange(&'static str),
}

impl Touchdown {
    /// The attitude at touchdown, body to runway.
    pub fn attitude(&self) -> DQuat {
        DQuat::from_euler(
            EulerRot::ZYX,
            self.track_rad + self.crab_rad,
            self.pitch_rad,
            self.bank_rad,
        )
    }

    /// The c.g.'s velocity over the runway (runway frame, ft/s, z down) that flies the airspeed
    /// along the track in `wind_fps` (runway frame).
    pub fn ground_velocity_fps(&self, wind_fps: DVec3) -> Result<DVec3, TouchdownError> {
        for (k, v) in [
            ("airspeed_fps", self.airspeed_fps),
            ("sink_fps", self.sink_fps),
            ("crab", self.crab_rad),
            ("track", self.track_rad),
            ("pitch", self.pitch_rad),
            ("bank", self.bank_rad),
            ("y_ft", self.y_ft),
            ("x_ft", self.x_ft),
        ] {
            if !v.is_finite() {
                return Err(TouchdownError::OutOfRange(k));
            }
        }
        if !(0.0..=MAX_SINK_FPS).contains(&self.sink_fps) {
            return Err(TouchdownError::OutOfRange("sink_fps"));
        }
        if self.crab_rad.abs() > MAX_CRAB_DEG.to_radians() {
            return Err(TouchdownError::OutOfRange("crab"));
        }
        let t = DVec3::new(self.track_rad.cos(), self.track_rad.sin(), 0.0);
        // v_ground = s t + (0, 0, sink); air = s t + c with c = (0, 0, sink) - wind.
        let c = DVec3::new(0.0, 0.0, self.sink_fps) - wind_fps;
        let tc = t.dot(c);
        let disc = tc * tc - c.length_squared() + self.airspeed_fps * self.airspeed_fps;
        if disc < 0.0 {
            return Err(TouchdownError::AirspeedTooLow {
                airspeed_fps: self.airspeed_fps,
                least_fps: (c.length_squared() - tc * tc).sqrt(),
            });
        }
        let s = -tc + disc.sqrt();
        if s <= 0.0 {
            return Err(TouchdownError::Backward);
        }
        Ok(t * s + DVec3::new(0.0, 0.0, self.sink_fps))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_ground_velocity_flies_the_airspeed_and_a_wind_corrected_crab_has_no_sideslip() {
        let wind = DVec3::new(-10.0, 25.0, 0.0);
        let va = 200.0;
        let crab = (25.0f64 / va).asin();
        let td = Touchdown {
            airspeed_fps: va,
            sink_fps: 5.0,
            // Flying the crab that cancels the crosswind (the sink is small).
            crab_rad: -crab,
            track_rad: 0.0,
            pitch_rad: 0.05,
            bank_rad: 0.0,
            y_ft: 0.0,
            x_ft: 0.0,
        };
        let vg = td.ground_velocity_fps(wind).unwrap();
        let air = vg - wind;
        assert!((air.length() - va).abs() < 1e-9);
        assert!(vg.y.abs() < 1e-12, "along the track");
        // Air velocity in body axes: with the crab into the wind its side part is the sink's
        // share only (zero for a level attitude).
        let body = td.attitude().inverse() * air;
        assert!(body.y.abs() < 5.0 * 0.05 + 0.2, "{body:?}");
    }

    #[test]
    fn too_little_airspeed_for_the_wind_is_refused() {
        let td = Touchdown {
            airspeed_fps: 20.0,
            sink_fps: 0.0,
            crab_rad: 0.0,
            track_rad: 0.0,
            pitch_rad: 0.0,
            bank_rad: 0.0,
            y_ft: 0.0,
            x_ft: 0.0,
        };
        assert!(matches!(
            td.ground_velocity_fps(DVec3::new(0.0, 30.0, 0.0)),
            Err(TouchdownError::AirspeedTooLow { .. })
        ));
    }
}
