//! Pilot configuration files (`configs/pilots/*.toml`), strictly checked.

use std::path::Path;

use plant::aircraft::Aircraft;
use plant::config::{self, ConfigError, Kind, Schema, num, opt, req};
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

/// Differential braking: brake the side the pilot wants to turn toward once the rudder demand
/// is past the rudder stop (centerline rudder loop only).
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DifferentialBrake {
    /// Brake added on the turning side per rad of rudder demand past the stop, 1/rad.
    pub k_per_rad: f64,
    /// Most brake added on one side, 0..1.
    pub max: f64,
}

/// The human operator wrapped around the loops (McRuer's crossover-model pilot,
/// `Yp = Kp (T_L s + 1) / (T_I s + 1) e^(-tau s) / (T_N s + 1)`, plus remnant). Every key is
/// optional; the defaults (all zero) are the ideal pilot: no delay, no lag, no rate limit, no
/// remnant, an immediate swerve decision.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct HumanConfig {
    /// Effective time delay of every loop (`tau`), s; applied as a delay line of
    /// `round(delay_s / dt_s)` ticks.
    pub delay_s: f64,
    /// Neuromuscular lag of every loop (`T_N`), s; 0: none.
    pub neuromuscular_lag_s: f64,
    /// Rudder (centerline) loop lead `T_L`, s.
    pub rudder_lead_s: f64,
    /// Rudder loop lag `T_I`, s.
    pub rudder_lag_s: f64,
    /// Fastest pedal movement, deg/s; 0: no limit.
    pub rudder_rate_limit_deg_per_s: f64,
    /// Aileron (bank) loop lead `T_L`, s.
    pub aileron_lead_s: f64,
    /// Aileron loop lag `T_I`, s.
    pub aileron_lag_s: f64,
    /// Fastest aileron movement, deg/s; 0: no limit.
    pub aileron_rate_limit_deg_per_s: f64,
    /// Elevator (pitch) loop lead `T_L`, s.
    pub elevator_lead_s: f64,
    /// Elevator loop lag `T_I`, s.
    pub elevator_lag_s: f64,
    /// Fastest elevator movement, deg/s; 0: no limit.
    pub elevator_rate_limit_deg_per_s: f64,
    /// Remnant variance as a fraction of each control's own (remnant-free) variance.
    pub remnant_fraction: f64,
    /// Corner of the remnant's first-order spectrum, rad/s.
    pub remnant_bandwidth_rad_per_s: f64,
    /// Time constant of the running control variance the remnant is scaled to, s.
    pub remnant_window_s: f64,
    /// Seed of the remnant's noise streams (one per loop, drawn from this seed).
    pub remnant_seed: u64,
    /// Reaction time from the swerve trigger (rudder at its stop and heading past the
    /// trigger) to the start of the bank command, s.
    pub swerve_reaction_s: f64,
}

impl Default for HumanConfig {
    fn default() -> Self {
        HumanConfig {
            delay_s: 0.0,
            neuromuscular_lag_s: 0.0,
            rudder_lead_s: 0.0,
            rudder_lag_s: 0.0,
            rudder_rate_limit_deg_per_s: 0.0,
            aileron_lead_s: 0.0,
            aileron_lag_s: 0.0,
            aileron_rate_limit_deg_per_s: 0.0,
            elevator_lead_s: 0.0,
            elevator_lag_s: 0.0,
            elevator_rate_limit_deg_per_s: 0.0,
            remnant_fraction: 0.0,
            remnant_bandwidth_rad_per_s: 10.0,
            remnant_window_s: 2.0,
            remnant_seed: 1,
            swerve_reaction_s: 0.0,
        }
    }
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
    /// Brake held throughout on both sides, 0..1.
    pub brake: f64,
    /// Whether the tail-wheel lock is set throughout (acts only on a lockable castering wheel).
    pub tail_wheel_locked: bool,
    /// Differential braking past the rudder stop.
    pub differential_brake: DifferentialBrake,
    /// The human operator (optional table; absent: the ideal pilot).
    #[serde(default)]
    pub human: HumanConfig,
    /// Releasing the brakes to regain directional control (optional table; absent: the
    /// brakes are held whatever the offset).
    #[serde(default)]
    pub brake_release: Option<BrakeRelease>,
    /// The landing technique from the first main-wheel contact (optional table; absent: the
    /// pilot flies as on a rolling start, power levers at idle, no spoilers, no autobrake).
    #[serde(default)]
    pub landing: Option<Landing>,
}

/// What the pilot does with the reversers ([`Landing::reverse`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum ReverseUse {
    /// The reverse levers stay down.
    None,
    /// Idle reverse from the nose-wheel touchdown (reversers up, power levers at idle).
    Idle,
    /// Full reverse from the nose-wheel touchdown, idle reverse below
    /// [`Landing::reverse_idle_speed_fps`].
    Full,
}

/// The landing technique (`[landing]`): spoilers and autobrake set before touchdown, the nose
/// held and lowered, de-crab, into-wind aileron, reverse thrust as the flight-crew manuals teach
/// it and the brakes. Every key is required when the table is present.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Landing {
    /// Whether the spoiler lever is armed (the ground spoilers deploy at touchdown).
    pub spoilers_armed: bool,
    /// Autobrake selector: 0 off (manual braking with the file's `brake`), `n` the aircraft's
    /// `n`th level (the pedals then stay off).
    pub autobrake: u32,
    /// Manual braking (autobrake 0) starts this long after the nose wheel is down, s.
    pub brake_delay_s: f64,
    /// The nose is held at the touchdown pitch this long after the first main-wheel load, s.
    pub nose_lowering_delay_s: f64,
    /// Rate at which the pitch target then moves to `[elevator] pitch_target_deg`, deg/s.
    pub nose_lowering_rate_deg_per_s: f64,
    /// `true`: the rudder loop (centerline, heading, yaw rate) aligns the heading from the
    /// first tick; `false`: the rudder is held at `[rudder] locked_deg` until the nose wheel is
    /// down.
    pub decrab: bool,
    /// Aileron per rad of aerodynamic sideslip, into the wind, rad/rad (added to the
    /// wings-level loop: with the wind from the left, a roll-left aileron).
    pub aileron_into_wind_rad_per_rad: f64,
    /// Reverse thrust: none, idle or full.
    pub reverse: ReverseUse,
    /// Full reverse comes back to idle reverse below this ground speed (and is never
    /// re-applied below it), ft/s.
    pub reverse_idle_speed_fps: f64,
    /// The reverse levers go down below this ground speed, ft/s.
    pub reverse_stow_speed_fps: f64,
    /// Directional control counts as being lost past this heading from the runway (or with the
    /// rudder at its stop): full reverse goes to idle reverse, deg.
    pub reverse_loss_heading_deg: f64,
    /// Full reverse is re-applied once the heading is back within this, with the rudder off its
    /// stop, deg.
    pub reverse_regain_heading_deg: f64,
}

/// Releasing the brakes when the aircraft drifts off the centerline, as pilots are taught on a
/// slippery runway (braking takes the tires' grip from cornering): the symmetric brake is off
/// while the offset, past `offset_ft`, still grows, and back on as soon as it shrinks (the
/// differential brake past the rudder stop keeps steering).
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BrakeRelease {
    /// Offset from the centerline beyond which a growing offset releases the brakes, ft.
    pub offset_ft: f64,
}

static BRAKE_RELEASE: Schema = Schema {
    fields: &[req("offset_ft", num(0.0, 1000.0, "ft"))],
};

static LANDING: Schema = Schema {
    fields: &[
        req("spoilers_armed", Kind::Bool),
        req(
            "autobrake",
            Kind::Int {
                min: 0,
                max: plant::aircraft::MAX_AUTOBRAKE_LEVELS as i64,
            },
        ),
        req("brake_delay_s", num(0.0, 60.0, "s")),
        req("nose_lowering_delay_s", num(0.0, 30.0, "s")),
        req("nose_lowering_rate_deg_per_s", num(0.1, 20.0, "deg/s")),
        req("decrab", Kind::Bool),
        req("aileron_into_wind_rad_per_rad", num(0.0, 20.0, "rad/rad")),
        req(
            "reverse",
            Kind::Str {
                choices: &["none", "idle", "full"],
            },
        ),
        req("reverse_idle_speed_fps", num(0.0, 500.0, "ft/s")),
        req("reverse_stow_speed_fps", num(0.0, 500.0, "ft/s")),
        req("reverse_loss_heading_deg", num(0.0, 90.0, "deg")),
        req("reverse_regain_heading_deg", num(0.0, 90.0, "deg")),
    ],
};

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

static DIFFERENTIAL_BRAKE: Schema = Schema {
    fields: &[
        req("k_per_rad", num(0.0, 100.0, "per rad")),
        req("max", num(0.0, 1.0, "")),
    ],
};

static HUMAN: Schema = Schema {
    fields: &[
        opt("delay_s", num(0.0, 2.0, "s")),
        opt("neuromuscular_lag_s", num(0.0, 1.0, "s")),
        opt("rudder_lead_s", num(0.0, 10.0, "s")),
        opt("rudder_lag_s", num(0.0, 30.0, "s")),
        opt("rudder_rate_limit_deg_per_s", num(0.0, 10000.0, "deg/s")),
        opt("aileron_lead_s", num(0.0, 10.0, "s")),
        opt("aileron_lag_s", num(0.0, 30.0, "s")),
        opt("aileron_rate_limit_deg_per_s", num(0.0, 10000.0, "deg/s")),
        opt("elevator_lead_s", num(0.0, 10.0, "s")),
        opt("elevator_lag_s", num(0.0, 30.0, "s")),
        opt("elevator_rate_limit_deg_per_s", num(0.0, 10000.0, "deg/s")),
        opt("remnant_fraction", num(0.0, 1.0, "")),
        opt("remnant_bandwidth_rad_per_s", num(0.1, 1000.0, "rad/s")),
        opt("remnant_window_s", num(0.01, 1000.0, "s")),
        opt(
            "remnant_seed",
            Kind::Int {
                min: 0,
                max: i64::MAX,
            },
        ),
        opt("swerve_reaction_s", num(0.0, 10.0, "s")),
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
        req("tail_wheel_locked", Kind::Bool),
        req("differential_brake", Kind::Table(&DIFFERENTIAL_BRAKE)),
        opt("human", Kind::Table(&HUMAN)),
        opt("brake_release", Kind::Table(&BRAKE_RELEASE)),
        opt("landing", Kind::Table(&LANDING)),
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
        let cfg: PilotConfig = config::from_table(path, table, &PILOT_SCHEMA)?;
        cfg.check(path)?;
        Ok(cfg)
    }

    /// The checks across keys: a `[landing]` table's reverse speeds in order (stow below
    /// idle), its regain heading within its loss heading, and de-crab only with the rudder
    /// loop on the centerline.
    pub fn check(&self, path: &Path) -> Result<(), ConfigError> {
        let Some(l) = &self.landing else {
            return Ok(());
        };
        if l.reverse_stow_speed_fps > l.reverse_idle_speed_fps {
            return Err(ConfigError::key(
                path,
                "landing.reverse_stow_speed_fps",
                format!(
                    "{} ft/s is above landing.reverse_idle_speed_fps ({} ft/s); must be in [0, reverse_idle_speed_fps]",
                    l.reverse_stow_speed_fps, l.reverse_idle_speed_fps
                ),
            ));
        }
        if l.reverse_regain_heading_deg > l.reverse_loss_heading_deg {
            return Err(ConfigError::key(
                path,
                "landing.reverse_regain_heading_deg",
                format!(
                    "{} deg is above landing.reverse_loss_heading_deg ({} deg); must be in [0, reverse_loss_heading_deg]",
                    l.reverse_regain_heading_deg, l.reverse_loss_heading_deg
                ),
            ));
        }
        if l.decrab && !self.rudder.centerline {
            return Err(ConfigError::key(
                path,
                "landing.decrab",
                "true needs rudder.centerline = true (the de-crab is the centerline loop's heading term)",
            ));
        }
        Ok(())
    }

    /// The checks of the pilot file against the aircraft it flies: an autobrake level the
    /// aircraft has (none above 0 on one without an autobrake; above its highest the plant
    /// would clamp it, so it is refused here).
    pub fn check_aircraft(&self, path: &Path, ac: &Aircraft) -> Result<(), ConfigError> {
        let Some(l) = &self.landing else {
            return Ok(());
        };
        let levels = ac.limits.autobrake_levels;
        if l.autobrake > levels {
            return Err(ConfigError::key(
                path,
                "landing.autobrake",
                format!(
                    "{} is past the levels of {} ({levels}); must be in [0, {levels}]",
                    l.autobrake, ac.name
                ),
            ));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use std::path::PathBuf;

    use super::*;

    fn pilots() -> PathBuf {
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../configs/pilots")
    }

    #[test]
    fn shipped_pilot_files_load_with_their_ground_controls() {
        for name in ["locked", "centerline", "swerve"] {
            let c = PilotConfig::load(&pilots().join(format!("{name}.toml")), &[])
                .unwrap_or_else(|e| panic!("{e}"));
            assert!(!c.tail_wheel_locked, "{name}");
            assert!((0.0..=1.0).contains(&c.differential_brake.max), "{name}");
        }
    }

    #[test]
    fn ground_control_keys_are_required_and_checked() {
        let path = pilots().join("centerline.toml");
        let text = std::fs::read_to_string(&path).unwrap();
        let err = |t: String| {
            let table = config::parse_table(Path::new("bad.toml"), &t).unwrap();
            config::from_table::<PilotConfig>(Path::new("bad.toml"), table, &PILOT_SCHEMA)
                .unwrap_err()
                .to_string()
        };
        let line = text
            .lines()
            .find(|l| l.starts_with("tail_wheel_locked"))
            .unwrap();
        let e = err(text.replace(line, ""));
        assert!(
            e.contains("bad.toml") && e.contains("tail_wheel_locked") && e.contains("missing"),
            "{e}"
        );
        let e = err(text.replace(line, "tail_wheel_locked = 1"));
        assert!(
            e.contains("tail_wheel_locked") && e.contains("true or false"),
            "{e}"
        );
        let e = err(text.replace("max = 0.5", "max = 1.5"));
        assert!(
            e.contains("differential_brake.max") && e.contains("[0, 1]"),
            "{e}"
        );
        let e = err(text.replace("k_per_rad = 2.0\n", ""));
        assert!(
            e.contains("differential_brake.k_per_rad") && e.contains("missing"),
            "{e}"
        );
        let on = PilotConfig::load(&path, &["tail_wheel_locked=true".into()]).unwrap();
        assert!(on.tail_wheel_locked);
    }

    #[test]
    fn human_keys_are_optional_overridable_and_range_checked() {
        let path = pilots().join("centerline.toml");
        let ideal = PilotConfig::load(&path, &[]).unwrap();
        assert_eq!(ideal.human, HumanConfig::default());
        let h = PilotConfig::load(&path, &["human.delay_s=0.3".into()]).unwrap();
        assert_eq!(
            h.human,
            HumanConfig {
                delay_s: 0.3,
                ..HumanConfig::default()
            }
        );
        let e = PilotConfig::load(&path, &["human.delay_s=5".into()])
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("centerline.toml") && e.contains("human.delay_s") && e.contains("[0, 2] s"),
            "{e}"
        );
        let e = PilotConfig::load(&path, &["human.remnant_fraction=-0.1".into()])
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("human.remnant_fraction") && e.contains("[0, 1]"),
            "{e}"
        );
        let e = PilotConfig::load(&path, &["human.reaction_s=0.2".into()])
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("reaction_s") && e.contains("swerve_reaction_s"),
            "{e}"
        );
    }

    #[test]
    fn the_landing_pilots_load_with_their_table_and_the_others_without() {
        for name in ["transport_landing", "light_crosswind_landing"] {
            let c = PilotConfig::load(&pilots().join(format!("{name}.toml")), &[])
                .unwrap_or_else(|e| panic!("{e}"));
            let l = c.landing.unwrap_or_else(|| panic!("{name}"));
            assert!(l.decrab && c.rudder.centerline, "{name}");
        }
        let t = PilotConfig::load(&pilots().join("transport_landing.toml"), &[]).unwrap();
        let l = t.landing.unwrap();
        // 60 kt in ft/s (1 kt = 1.68781 ft/s), the manuals' idle-reverse speed.
        assert!((l.reverse_idle_speed_fps - 60.0 * 1.687_81).abs() < 0.05);
        assert_eq!((l.reverse, l.autobrake), (ReverseUse::Full, 3));
        let light = PilotConfig::load(&pilots().join("light_crosswind_landing.toml"), &[]);
        let l = light.unwrap().landing.unwrap();
        assert_eq!(
            (l.reverse, l.autobrake, l.spoilers_armed),
            (ReverseUse::None, 0, false)
        );
        for name in ["locked", "centerline", "swerve", "boeing_747_centerline"] {
            let c = PilotConfig::load(&pilots().join(format!("{name}.toml")), &[]).unwrap();
            assert!(c.landing.is_none(), "{name}");
        }
    }

    #[test]
    fn landing_keys_are_required_ranged_and_checked_against_each_other() {
        let path = pilots().join("transport_landing.toml");
        let text = std::fs::read_to_string(&path).unwrap();
        let err = |t: String| {
            let table = config::parse_table(Path::new("bad.toml"), &t).unwrap();
            let cfg: Result<PilotConfig, _> =
                config::from_table(Path::new("bad.toml"), table, &PILOT_SCHEMA);
            match cfg {
                Err(e) => e.to_string(),
                Ok(c) => c.check(Path::new("bad.toml")).unwrap_err().to_string(),
            }
        };
        let line = |key: &str| {
            text.lines()
                .find(|l| l.starts_with(&format!("{key} ")))
                .unwrap_or_else(|| panic!("{key}"))
                .to_string()
        };
        for key in [
            "spoilers_armed",
            "autobrake",
            "brake_delay_s",
            "nose_lowering_delay_s",
            "nose_lowering_rate_deg_per_s",
            "decrab",
            "aileron_into_wind_rad_per_rad",
            "reverse",
            "reverse_idle_speed_fps",
            "reverse_stow_speed_fps",
            "reverse_loss_heading_deg",
            "reverse_regain_heading_deg",
        ] {
            let e = err(text.replace(&line(key), ""));
            assert!(
                e.contains("bad.toml")
                    && e.contains(&format!("landing.{key}"))
                    && e.contains("missing"),
                "{e}"
            );
        }
        let e = err(text.replace(&line("reverse"), "reverse = \"half\""));
        assert!(
            e.contains("landing.reverse") && e.contains("none") && e.contains("full"),
            "{e}"
        );
        let e = err(text.replace(&line("autobrake"), "autobrake = 9"));
        assert!(
            e.contains("landing.autobrake") && e.contains("[0, 8]"),
            "{e}"
        );
        let e = err(text.replace(
            &line("nose_lowering_rate_deg_per_s"),
            "nose_lowering_rate_deg_per_s = 0",
        ));
        assert!(
            e.contains("landing.nose_lowering_rate_deg_per_s") && e.contains("[0.1, 20] deg/s"),
            "{e}"
        );
        let e = err(text.replace(&line("decrab"), "decrab = \"yes\""));
        assert!(
            e.contains("landing.decrab") && e.contains("true or false"),
            "{e}"
        );
        let e = err(format!("{text}\nextra_s = 1.0\n"));
        assert!(
            e.contains("landing.extra_s") && e.contains("unknown key"),
            "{e}"
        );
        // Across keys.
        let e = err(text.replace(
            &line("reverse_stow_speed_fps"),
            "reverse_stow_speed_fps = 120.0",
        ));
        assert!(
            e.contains("landing.reverse_stow_speed_fps") && e.contains("reverse_idle_speed_fps"),
            "{e}"
        );
        let e = err(text.replace(
            &line("reverse_regain_heading_deg"),
            "reverse_regain_heading_deg = 6.0",
        ));
        assert!(
            e.contains("landing.reverse_regain_heading_deg")
                && e.contains("reverse_loss_heading_deg"),
            "{e}"
        );
        let e = err(text.replace("centerline = true", "centerline = false"));
        assert!(
            e.contains("landing.decrab") && e.contains("rudder.centerline"),
            "{e}"
        );
        // Through `load`, an override is checked the same way.
        let e = PilotConfig::load(&path, &["landing.reverse_regain_heading_deg=6".into()])
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("transport_landing.toml") && e.contains("reverse_regain_heading_deg"),
            "{e}"
        );
    }

    #[test]
    fn an_autobrake_level_the_aircraft_does_not_have_is_refused() {
        let path = pilots().join("transport_landing.toml");
        let c = PilotConfig::load(&path, &[]).unwrap();
        let ac_path = pilots().join("../aircraft/boeing_747_100.toml");
        let mut ac = Aircraft::load(&ac_path).unwrap();
        ac.limits.autobrake_levels = 0;
        let e = c.check_aircraft(&path, &ac).unwrap_err().to_string();
        assert!(
            e.contains("transport_landing.toml")
                && e.contains("landing.autobrake")
                && e.contains("[0, 0]"),
            "{e}"
        );
        ac.limits.autobrake_levels = 3;
        c.check_aircraft(&path, &ac).unwrap();
        let light = PilotConfig::load(&pilots().join("light_crosswind_landing.toml"), &[]).unwrap();
        ac.limits.autobrake_levels = 0;
        light.check_aircraft(&path, &ac).unwrap();
    }
}
