//! Pilot configuration files (`configs/pilots/*.toml`), strictly checked.

use std::path::Path;

use plant::config::{self, ConfigError, Kind, Schema, num, req};
use serde::Deserialize;

/// Elevator loop: holds a pitch attitude.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ElevatorLoop {
    /// Pitch attitude held, deg.
    pub pitch_target_deg: f64,
    /// Elevator per pitch error, rad/rad.
    pub kp_rad_per_rad: f64,
    /// Elevator per pitch rate, rad per rad/s.
    pub kd_rad_per_rps: f64,
    /// Elevator per integrated pitch error, rad per rad s.
    pub ki_rad_per_rad_s: f64,
}

/// Aileron loop: holds a bank angle.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AileronLoop {
    /// Bank held when no swerve correction is active, deg.
    pub bank_target_deg: f64,
    /// Aileron per bank error, rad/rad.
    pub kp_rad_per_rad: f64,
    /// Aileron per roll rate, rad per rad/s.
    pub kd_rad_per_rps: f64,
}

/// Rudder loop.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RudderLoop {
    /// `true`: closed on the centerline; `false`: locked at `locked_deg`.
    pub centerline: bool,
    /// Fixed rudder when locked, deg.
    pub locked_deg: f64,
    /// Rudder per lateral offset, rad/ft.
    pub k_offset_rad_per_ft: f64,
    /// Rudder per heading error, rad/rad.
    pub k_heading_rad_per_rad: f64,
    /// Rudder per yaw rate, rad per rad/s.
    pub k_yaw_rate_rad_per_rps: f64,
}

/// Bank-into-swerve strategy.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SwerveLogic {
    /// Whether the strategy is used.
    pub enabled: bool,
    /// Largest bank allowed by ground clearance, deg.
    pub bank_limit_deg: f64,
    /// Heading error beyond which a swerve has started, deg.
    pub heading_trigger_deg: f64,
    /// Bank command per unit of the centerline error signal, rad/rad.
    pub k_bank_rad_per_rad: f64,
}

/// Gain scheduling of the aileron and elevator loops with dynamic pressure.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Schedule {
    /// Speed at which the gains are as written, ft/s; below it they grow as (U_ref/U)^2.
    pub reference_speed_fps: f64,
    /// Largest factor the schedule may apply.
    pub max_factor: f64,
}

/// A whole pilot file.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PilotConfig {
    /// Name.
    pub name: String,
    /// What the pilot does.
    pub description: String,
    /// Elevator loop.
    pub elevator: ElevatorLoop,
    /// Aileron loop.
    pub aileron: AileronLoop,
    /// Rudder loop.
    pub rudder: RudderLoop,
    /// Bank-into-swerve.
    pub swerve: SwerveLogic,
    /// Gain schedule.
    pub schedule: Schedule,
    /// Brake held throughout, 0..1.
    pub brake: f64,
}

static ELEVATOR: Schema = Schema {
    fields: &[
        req("pitch_target_deg", num(-20.0, 20.0, "deg")),
        req("kp_rad_per_rad", num(0.0, 100.0, "rad/rad")),
        req("kd_rad_per_rps", num(0.0, 100.0, "rad per rad/s")),
        req("ki_rad_per_rad_s", num(0.0, 100.0, "rad per rad s")),
    ],
};
static AILERON: Schema = Schema {
    fields: &[
        req("bank_target_deg", num(-30.0, 30.0, "deg")),
        req("kp_rad_per_rad", num(0.0, 100.0, "rad/rad")),
        req("kd_rad_per_rps", num(0.0, 100.0, "rad per rad/s")),
    ],
};
static RUDDER: Schema = Schema {
    fields: &[
        req("centerline", Kind::Bool),
        req("locked_deg", num(-60.0, 60.0, "deg")),
        req("k_offset_rad_per_ft", num(0.0, 10.0, "rad/ft")),
        req("k_heading_rad_per_rad", num(0.0, 100.0, "rad/rad")),
        req("k_yaw_rate_rad_per_rps", num(0.0, 100.0, "rad per rad/s")),
    ],
};
static SWERVE: Schema = Schema {
    fields: &[
        req("enabled", Kind::Bool),
        req("bank_limit_deg", num(0.0, 45.0, "deg")),
        req("heading_trigger_deg", num(0.0, 90.0, "deg")),
        req("k_bank_rad_per_rad", num(0.0, 100.0, "rad/rad")),
    ],
};
static SCHEDULE: Schema = Schema {
    fields: &[
        req("reference_speed_fps", num(1.0, 1000.0, "ft/s")),
        req("max_factor", num(1.0, 100.0, "")),
    ],
};

/// Schema of a pilot file.
pub static PILOT_SCHEMA: Schema = Schema {
    fields: &[
        req("name", Kind::Str { choices: &[] }),
        req("description", Kind::Str { choices: &[] }),
        req("elevator", Kind::Table(&ELEVATOR)),
        req("aileron", Kind::Table(&AILERON)),
        req("rudder", Kind::Table(&RUDDER)),
        req("swerve", Kind::Table(&SWERVE)),
        req("schedule", Kind::Table(&SCHEDULE)),
        req("brake", num(0.0, 1.0, "")),
    ],
};

impl PilotConfig {
    /// Loads and checks a pilot file with `KEY=VALUE` overrides.
    pub fn load(path: &Path, overrides: &[String]) -> Result<Self, ConfigError> {
        let mut table = config::read_table(path)?;
        for text in overrides {
            let (k, v) = config::split_override(text)?;
            config::apply_override(&mut table, &PILOT_SCHEMA, k, v, &format!("pilot.{text}"))?;
        }
        config::from_table(path, table, &PILOT_SCHEMA)
    }
}
