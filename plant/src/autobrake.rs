//! The autobrake: a deceleration target held by the brake pedal it sends to every braked
//! wheel, through the wheels' own brake actuators and anti-skid (under the brush law) or their
//! brake friction (the other laws).
//!
//! It arms with a level selected, engages once every main gear is on the ground with the power
//! levers at idle, and disarms for the rest of the run when the pilot presses a pedal past
//! `disarm_pedal` or advances a power lever (Boeing 737 FCOM, "Autobrake System"). The pedal is
//! a proportional-integral law on the deceleration error, normalised by the braking the brakes
//! can give at the aircraft's weight: `pedal = (a* + e / 2) / a_full + (1/T_i) integral(e / a_full)`,
//! `e = a* - a`, with anti-windup at the pedal's stops.

use crate::config::ConfigError;

/// One autobrake level.
#[derive(Debug, Clone, PartialEq)]
pub struct AutobrakeLevel {
    /// The selector's label.
    pub name: String,
    /// Deceleration held, ft/s^2.
    pub decel_fps2: f64,
}

/// A checked autobrake.
#[derive(Debug, Clone, PartialEq)]
pub struct Autobrake {
    /// Integral time of the loop, s.
    pub integral_time_s: f64,
    /// A pilot's pedal above this disarms it.
    pub disarm_pedal: f64,
    /// The levels, selected by number from 1.
    pub levels: Vec<AutobrakeLevel>,
}

/// The autobrake's state.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct AutobrakeState {
    /// Engaged: sending its pedal.
    pub engaged: bool,
    /// Disarmed by the pilot for the rest of the run.
    pub disarmed: bool,
    /// The pedal it sends, 0..1.
    pub pedal: f64,
    /// The integral term, pedal fraction.
    pub integral: f64,
    /// Ground speed at the last step, ft/s (NaN before the first).
    pub last_speed_fps: f64,
    /// Time since it engaged, s.
    pub engaged_s: f64,
}

/// What the autobrake reads each step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AutobrakeInputs {
    /// The selected level, 0 off.
    pub level: u32,
    /// The pilot's largest pedal, 0..1.
    pub pilot_pedal: f64,
    /// Whether every main-gear unit carries load.
    pub mains_on_ground: bool,
    /// Whether every power lever is at idle.
    pub levers_idle: bool,
    /// Ground speed, ft/s.
    pub speed_fps: f64,
    /// Deceleration the brakes give at full pedal, ft/s^2 (the loop's scale).
    pub full_decel_fps2: f64,
}

/// Time over which the autobrake's deceleration target rises from zero to its level once engaged,
/// s: assumed, the gentle onset a transport's autobrake gives (Boeing 737 FCOM, "Autobrake
/// System": the deceleration is applied progressively).
pub const ONSET_S: f64 = 1.5;

/// Ground speed below which the autobrake holds its pedal (the aircraft is nearly stopped and
/// the deceleration is no longer measured well), ft/s.
pub const HOLD_SPEED_FPS: f64 = 3.0;

impl Autobrake {
    /// The checked autobrake of a file table.
    pub fn from_file(
        _path: &std::path::Path,
        f: &crate::aircraft::AutobrakeFile,
    ) -> Result<Self, ConfigError> {
        Ok(Autobrake {
            integral_time_s: f.integral_time_s,
            disarm_pedal: f.disarm_pedal,
            levels: f
                .levels
                .iter()
                .map(|l| AutobrakeLevel {
                    name: l.name.clone(),
                    decel_fps2: l.decel_fps2,
                })
                .collect(),
        })
    }

    /// Advances the loop one step of `dt_s`; returns the pedal it sends (0 when not engaged).
    pub fn step(&self, s: &mut AutobrakeState, i: &AutobrakeInputs, dt_s: f64) -> f64 {
        let measured = if s.last_speed_fps.is_finite() {
            (s.last_speed_fps - i.speed_fps) / dt_s
        } else {
            f64::NAN
        };
        s.last_speed_fps = i.speed_fps;
        // Only an armed autobrake (a level selected) can be disarmed.
        if i.level > 0 && (i.pilot_pedal > self.disarm_pedal || (s.engaged && !i.levers_idle)) {
            s.disarmed = true;
        }
        let level = i.level as usize;
        if s.disarmed || level == 0 || level > self.levels.len() {
            s.engaged = false;
            s.pedal = 0.0;
            s.integral = 0.0;
            return 0.0;
        }
        if !s.engaged {
            if !(i.mains_on_ground && i.levers_idle) {
                return 0.0;
            }
            s.engaged = true;
            s.engaged_s = 0.0;
        }
        s.engaged_s += dt_s;
        let target = self.levels[level - 1].decel_fps2 * (s.engaged_s / ONSET_S).min(1.0);
        let full = i.full_decel_fps2.max(1e-6);
        if measured.is_finite() && i.speed_fps > HOLD_SPEED_FPS {
            let e = (target - measured) / full;
            let unclamped = target / full + 0.5 * e + s.integral + dt_s / self.integral_time_s * e;
            // Anti-windup: the integral grows only while the pedal is inside its stops.
            if (0.0..=1.0).contains(&unclamped) {
                s.integral += dt_s / self.integral_time_s * e;
            }
            s.pedal = (target / full + 0.5 * e + s.integral).clamp(0.0, 1.0);
        }
        s.pedal
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// On a point mass whose brakes give `full * pedal` (after a lag) plus a constant drag,
    /// the loop settles on its target deceleration whatever the drag.
    #[test]
    fn the_loop_holds_its_target_on_a_point_mass_with_unknown_drag() {
        let ab = Autobrake {
            integral_time_s: 0.5,
            disarm_pedal: 0.3,
            levels: vec![AutobrakeLevel {
                name: "3".into(),
                decel_fps2: 7.2,
            }],
        };
        for drag in [0.0, 2.0, 5.0] {
            let mut s = AutobrakeState {
                last_speed_fps: f64::NAN,
                ..AutobrakeState::default()
            };
            let (mut v, mut applied, full, dt) = (200.0, 0.0, 16.0, 0.001);
            let mut last = 0.0;
            for _ in 0..8000 {
                let i = AutobrakeInputs {
                    level: 1,
                    pilot_pedal: 0.0,
                    mains_on_ground: true,
                    levers_idle: true,
                    speed_fps: v,
                    full_decel_fps2: full,
                };
                let p = ab.step(&mut s, &i, dt);
                applied += (p - applied) * dt / 0.1;
                let a = full * applied + drag;
                last = a;
                v -= a * dt;
            }
            assert!((last - 7.2).abs() < 0.05, "drag {drag}: {last}");
        }
    }

    #[test]
    fn a_pressed_pedal_disarms_it_for_good() {
        let ab = Autobrake {
            integral_time_s: 0.5,
            disarm_pedal: 0.3,
            levels: vec![AutobrakeLevel {
                name: "1".into(),
                decel_fps2: 4.0,
            }],
        };
        let mut s = AutobrakeState {
            last_speed_fps: f64::NAN,
            ..AutobrakeState::default()
        };
        let mut i = AutobrakeInputs {
            level: 1,
            pilot_pedal: 0.0,
            mains_on_ground: true,
            levers_idle: true,
            speed_fps: 200.0,
            full_decel_fps2: 16.0,
        };
        ab.step(&mut s, &i, 0.001);
        assert!(s.engaged);
        i.pilot_pedal = 0.5;
        assert_eq!(ab.step(&mut s, &i, 0.001), 0.0);
        i.pilot_pedal = 0.0;
        assert_eq!(ab.step(&mut s, &i, 0.001), 0.0);
        assert!(s.disarmed && !s.engaged);
    }
}
