//! The schema of a whole aircraft file for each tire law, the key kinds both laws' gear share,
//! and the messages of a gear unit's cross-checks (which keys its kind needs or forbids).

use std::path::Path;

use crate::config::{ConfigError, Kind, Schema, num, opt, req};

use super::file::{AERO_SCHEMA, CONTROLS_SCHEMA, MASS_SCHEMA};
use super::jsbsim::JSBSIM_GEAR_SCHEMA;
use super::paper::GEAR_SCHEMA;
use super::systems::{AUTOBRAKE_SCHEMA, ENGINE_SCHEMA, MAX_ENGINES, SPOILERS_SCHEMA};
use super::{GearKind, MAX_GEAR, TireLaw};

/// A unit's name for reports: any string.
pub(super) const NAME: Kind = Kind::Str { choices: &[] };
/// Where a unit sits ([`super::GearRole`]).
pub(super) const ROLE: Kind = Kind::Str {
    choices: &["main", "nose", "tail", "wingtip"],
};
/// How a unit is held in yaw ([`GearKind`]).
pub(super) const KIND: Kind = Kind::Str {
    choices: &[
        GearKind::Fixed.name(),
        GearKind::Castering.name(),
        GearKind::Steerable.name(),
        GearKind::Skid.name(),
    ],
};
/// A contact point's station ahead of or right of the c.g., ft.
pub(super) const STATION_FT: Kind = num(-500.0, 500.0, "ft");
/// A contact point's height below the c.g., ft.
pub(super) const DEPTH_FT: Kind = num(-50.0, 50.0, "ft");
/// A strut's spring rate, lbf/ft.
pub(super) const SPRING_LBF_PER_FT: Kind = num(1e-3, 1e9, "lbf/ft");
/// A strut's linear damping, lbf s/ft.
pub(super) const DAMPING_LBF_S_PER_FT: Kind = num(0.0, 1e9, "lbf s/ft");
/// A friction ratio.
pub(super) const FRICTION: Kind = num(0.0, 2.0, "");
/// An FGLGear friction coefficient: in no order among themselves (FGLGear reads the dynamic
/// one only for a sliding STRUCTURE point, and a rolling one above the static is braked
/// toward the static), up to 10 (the Camel's tail skid has a static friction of 5).
pub(super) const JSBSIM_FRICTION: Kind = num(0.0, 10.0, "");
/// A pedal interconnect, deg of wheel per deg of rudder.
pub(super) const PEDAL_DEG_PER_DEG: Kind = num(0.0, 10.0, "deg per deg");

const TIRE_MODELS: &[&str] = &[
    TireLaw::Paper.name(),
    TireLaw::Brush.name(),
    TireLaw::Jsbsim.name(),
];

/// Schema of a whole `tire_model = "paper"` or `"brush"` aircraft file.
pub static AIRCRAFT_SCHEMA: Schema = Schema {
    fields: &[
        req("name", Kind::Str { choices: &[] }),
        req("source", Kind::Str { choices: &[] }),
        req(
            "tire_model",
            Kind::Str {
                choices: TIRE_MODELS,
            },
        ),
        req(
            "tire_signs",
            Kind::Str {
                choices: &["physical", "paper_eq5"],
            },
        ),
        req("mass", Kind::Table(&MASS_SCHEMA)),
        req("aero", Kind::Table(&AERO_SCHEMA)),
        req("controls", Kind::Table(&CONTROLS_SCHEMA)),
        req(
            "gear",
            Kind::TableArray {
                schema: &GEAR_SCHEMA,
                min_len: 1,
                max_len: MAX_GEAR,
            },
        ),
        ENGINES,
        opt("spoilers", Kind::Table(&SPOILERS_SCHEMA)),
        opt("autobrake", Kind::Table(&AUTOBRAKE_SCHEMA)),
    ],
};

/// Schema of a whole `tire_model = "jsbsim"` aircraft file: no `tire_signs`, JSBSim gear.
pub static JSBSIM_AIRCRAFT_SCHEMA: Schema = Schema {
    fields: &[
        req("name", Kind::Str { choices: &[] }),
        req("source", Kind::Str { choices: &[] }),
        req(
            "tire_model",
            Kind::Str {
                choices: TIRE_MODELS,
            },
        ),
        req("mass", Kind::Table(&MASS_SCHEMA)),
        req("aero", Kind::Table(&AERO_SCHEMA)),
        req("controls", Kind::Table(&CONTROLS_SCHEMA)),
        req(
            "gear",
            Kind::TableArray {
                schema: &JSBSIM_GEAR_SCHEMA,
                min_len: 1,
                max_len: MAX_GEAR,
            },
        ),
        ENGINES,
        opt("spoilers", Kind::Table(&SPOILERS_SCHEMA)),
        opt("autobrake", Kind::Table(&AUTOBRAKE_SCHEMA)),
    ],
};

/// The optional `[[engines]]` array, under either law.
const ENGINES: crate::config::Field = opt(
    "engines",
    Kind::TableArray {
        schema: &ENGINE_SCHEMA,
        min_len: 0,
        max_len: MAX_ENGINES,
    },
);

/// The schema of a raw aircraft table, picked by its `tire_model`; a missing or unknown
/// `tire_model`, and a key of the other law, are refused with the file and key named.
pub fn schema_of(path: &Path, table: &toml::Table) -> Result<&'static Schema, ConfigError> {
    let law = match table.get("tire_model") {
        None => {
            return Err(ConfigError::key(
                path,
                "tire_model",
                "missing; must be one of paper, brush, jsbsim (the paper's tire law, the brush tire on spinning wheels, or JSBSim's FGLGear contact)",
            ));
        }
        Some(toml::Value::String(s)) if s == TireLaw::Paper.name() => TireLaw::Paper,
        Some(toml::Value::String(s)) if s == TireLaw::Brush.name() => TireLaw::Brush,
        Some(toml::Value::String(s)) if s == TireLaw::Jsbsim.name() => TireLaw::Jsbsim,
        Some(other) => {
            return Err(ConfigError::key(
                path,
                "tire_model",
                format!("must be one of paper, brush, jsbsim, got {other}"),
            ));
        }
    };
    let (schema, own, other): (&'static Schema, &Schema, &Schema) = match law {
        TireLaw::Paper | TireLaw::Brush => (&AIRCRAFT_SCHEMA, &GEAR_SCHEMA, &JSBSIM_GEAR_SCHEMA),
        TireLaw::Jsbsim => {
            if table.contains_key("tire_signs") {
                return Err(ConfigError::key(
                    path,
                    "tire_signs",
                    "not allowed with tire_model = \"jsbsim\" (JSBSim's tire has no aligning moment and no camber thrust)",
                ));
            }
            (&JSBSIM_AIRCRAFT_SCHEMA, &JSBSIM_GEAR_SCHEMA, &GEAR_SCHEMA)
        }
    };
    if let Some(toml::Value::Array(units)) = table.get("gear") {
        for (i, unit) in units.iter().enumerate() {
            let Some(unit) = unit.as_table() else {
                continue;
            };
            // A key only the other law has: named for the law, not as an unknown key.
            let foreign = other
                .fields
                .iter()
                .map(|f| f.key)
                .filter(|k| own.field(k).is_none())
                .find(|k| unit.contains_key(*k));
            if let Some(k) = foreign {
                return Err(ConfigError::key(
                    path,
                    format!("gear[{i}].{k}"),
                    format!("not allowed with tire_model = \"{}\"", law.name()),
                ));
            }
        }
    }
    Ok(schema)
}

/// The keys of one `[[gear]]` unit, for the messages of the checks that depend on its kind:
/// each names the file and `gear[i].key`, and what the law's schema allows there.
pub(super) struct UnitKeys<'a> {
    /// The file, for messages.
    pub path: &'a Path,
    /// The unit's index in `[[gear]]`.
    pub index: usize,
    /// The unit's kind.
    pub kind: GearKind,
    /// The gear schema of the unit's law.
    pub schema: &'static Schema,
}

impl UnitKeys<'_> {
    /// An error at `gear[i].k`.
    pub fn error(&self, k: &str, problem: impl Into<String>) -> ConfigError {
        ConfigError::key(self.path, format!("gear[{}].{k}", self.index), problem)
    }

    /// What the schema allows at `k` (empty for a key it does not have).
    fn allowed(&self, k: &str) -> String {
        self.schema
            .field(k)
            .map(|f| f.kind.allowed())
            .unwrap_or_default()
    }

    /// The range `[min, max]` of the numeric key `k`, as the schema gives it.
    pub fn range(&self, k: &str) -> String {
        match self.schema.field(k).map(|f| f.kind) {
            Some(Kind::Num { min, max, .. }) => format!("[{min}, {max}]"),
            _ => String::new(),
        }
    }

    /// The value of `k`, which the unit's kind requires.
    pub fn need(&self, k: &str, v: Option<f64>) -> Result<f64, ConfigError> {
        v.ok_or_else(|| {
            self.error(
                k,
                format!(
                    "missing; required for kind = \"{}\", must be {}",
                    self.kind.name(),
                    self.allowed(k)
                ),
            )
        })
    }
}
