//! Aircraft data: mass, wing, aerodynamic derivatives and the landing-gear list.
//!
//! Loaded from `configs/aircraft/*.toml` with strict checking (see [`crate::config`]).
//! Units are in the key names; angles are given in degrees in files and held in
//! radians in memory.
//!
//! - `file`: the law-independent tables as written ([`AircraftFile`], [`Mass`], [`Aero`],
//!   [`SidePart`], [`ControlsFile`]);
//! - `paper` and `jsbsim`: each tire law's gear unit as written ([`GearFile`],
//!   [`JsbsimGearFile`]) and the checks of the keys its kind needs;
//! - `schema`: the schema of a whole file per law ([`schema_of`] picks it);
//! - `table`: `file_table!`, which declares each key once, giving the serde field and the
//!   schema entry (range, unit, required or optional) together;
//! - `aero_tables`: the optional `[aero.sideslip]` and `[aero.alpha]` tables, as written and
//!   checked ([`SideslipTable`], [`AlphaTable`]);
//! - here: the checked [`Aircraft`] and [`Gear`] (radians inside).

mod aero_tables;
mod file;
mod jsbsim;
mod paper;
mod schema;
mod systems;
mod table;

use std::path::Path;

use serde::Deserialize;

use crate::autobrake::Autobrake;
use crate::config::{self, ConfigError};
use crate::controls::{ControlLimits, Controls};
use crate::engine::Engine;
use crate::jsbsim::JsbsimContact;
use crate::spoilers::Spoilers;
use crate::tire::TireSigns;

pub use aero_tables::{
    ALPHA_SCHEMA, AeroTableError, AlphaCurves, AlphaTable, Breakpoints, MAX_TABLE_POINTS, Place,
    SIDESLIP_SCHEMA, SideslipCoefficients, SideslipCurves, SideslipTable, interpolate,
};
pub use file::{
    Aero, AircraftFile, ControlsFile, Crossflow, CrossflowPart, GearList, MAX_SIDE_PARTS, Mass,
    SIDE_PART_SCHEMA, SidePart, TooManySideParts,
};
pub use jsbsim::{JSBSIM_GEAR_SCHEMA, JsbsimGearFile};
pub use paper::{GEAR_SCHEMA, GearFile};
pub use schema::{AIRCRAFT_SCHEMA, JSBSIM_AIRCRAFT_SCHEMA, schema_of};
pub use systems::{
    AUTOBRAKE_LEVEL_SCHEMA, AUTOBRAKE_SCHEMA, AutobrakeFile, AutobrakeLevelFile, ENGINE_SCHEMA,
    EngineFile, MAX_AUTOBRAKE_LEVELS, MAX_ENGINES, SPOILERS_SCHEMA, SpoilersFile,
};

/// The most wheels and skids an aircraft may have (matches the wire format).
pub const MAX_GEAR: usize = 8;

/// Where a gear unit sits on the airframe, used by the load-split rules.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum GearRole {
    /// A main-gear wheel (the one the paper varies).
    Main,
    /// A nose wheel or nose skid.
    Nose,
    /// A tail wheel or tail skid.
    Tail,
    /// A wingtip skid or outrigger.
    Wingtip,
}

/// How a wheel is held in yaw.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum GearKind {
    /// Fixed in yaw (noncastering, nonsteering): paper Eq. 6.
    Fixed,
    /// Free to caster about a vertical pivot, with its own dynamics and stops: Eq. 8. With
    /// `lockable = true` the pilot can lock it straight, and it then acts as a fixed wheel.
    Castering,
    /// Steered by the tiller and, through the interconnect, the rudder pedals, within a limit;
    /// at zero steer it acts as a fixed wheel.
    Steerable,
    /// A skid: sliding friction only.
    Skid,
}

impl GearKind {
    /// The name as written in files.
    pub const fn name(self) -> &'static str {
        match self {
            GearKind::Fixed => "fixed",
            GearKind::Castering => "castering",
            GearKind::Steerable => "steerable",
            GearKind::Skid => "skid",
        }
    }
}

/// Which contact law the aircraft's tires and skids follow (`tire_model` in the file).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum TireLaw {
    /// The paper's tire: linear side force truncated at `alpha_max`, aligning moment, camber
    /// thrust, friction circle ([`crate::tire::TireModel`]).
    Paper,
    /// JSBSim's `FGLGear` contact ([`crate::jsbsim`]): magic-formula side force, rolling and
    /// brake coefficients bounded independently (a box), strut with rebound damping.
    Jsbsim,
    /// The brush tire with combined slip on wheels that spin ([`crate::brush`],
    /// [`crate::wheel`]): slip ratio, brake torque, anti-skid, transient slip.
    Brush,
}

impl TireLaw {
    /// The name as written in files.
    pub const fn name(self) -> &'static str {
        match self {
            TireLaw::Paper => "paper",
            TireLaw::Jsbsim => "jsbsim",
            TireLaw::Brush => "brush",
        }
    }
}

/// A castering wheel's own dynamics.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Caster {
    /// Natural frequency, rad/s.
    pub omega_rad_per_s: f64,
    /// Damping ratio.
    pub zeta: f64,
    /// Stop, +/- rad.
    pub stop_rad: f64,
    /// Whether [`Controls::tail_wheel_locked`] locks it straight: it then acts as a fixed wheel
    /// at 0 rad and its castering angle and rate are held at zero. The lock engages at once,
    /// whatever the angle (the pin of a real lock drops in only once the wheel is centered).
    pub lockable: bool,
}

/// How one wheel is held in yaw, with its parameters (radians).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Mount {
    /// Fixed in yaw.
    Fixed,
    /// Castering with second-order dynamics and stops.
    Castering(Caster),
    /// Castering with no dynamics of its own: always aligned with its contact point's
    /// velocity (JSBSim's castered wheel, `ComputeSteeringAngle`); `tire_model = "jsbsim"`.
    Aligned,
    /// Steered by tiller and pedals within +/- `max_rad` (see
    /// [`crate::controls::steered_wheel_rad`]).
    Steerable {
        /// Steering limit, rad.
        max_rad: f64,
        /// Pedal interconnect, rad of wheel per rad of rudder (right pedal steers right).
        rad_per_rudder_rad: f64,
    },
    /// A skid with sliding friction.
    Skid,
}

impl Mount {
    /// Whether this unit is a lockable castering wheel that `c` locks straight.
    pub fn locked_by(&self, c: &Controls) -> bool {
        c.tail_wheel_locked && matches!(self, Mount::Castering(cs) if cs.lockable)
    }

    /// Whether this is a castering wheel turning freely on its pivot under `c`: castering
    /// and not held locked.
    pub fn free_caster(&self, c: &Controls) -> bool {
        matches!(self, Mount::Castering(_)) && !self.locked_by(c)
    }
}

/// One checked wheel or skid (radians inside).
#[derive(Debug, Clone, PartialEq)]
pub struct Gear {
    /// Name for reports.
    pub name: String,
    /// Where the unit sits.
    pub role: GearRole,
    /// How it is held in yaw.
    pub mount: Mount,
    /// Contact point ahead of the c.g., ft.
    pub xn_ft: f64,
    /// Contact point right of the c.g., ft.
    pub yn_ft: f64,
    /// Contact point below the c.g. with the strut extended, ft.
    pub zn_ft: f64,
    /// Side-force slope, per rad.
    pub y_alpha_per_rad: f64,
    /// Side-force truncation slip angle, rad.
    pub alpha_max_rad: f64,
    /// Rolling (or sliding) friction ratio.
    pub mu: f64,
    /// Self-aligning torque slope, ft per rad.
    pub n_alpha_ft_per_rad: f64,
    /// Camber-thrust slope, per rad.
    pub y_gamma_per_rad: f64,
    /// Strut spring rate, lbf/ft.
    pub strut_stiffness_lbf_per_ft: f64,
    /// Strut damping, lbf s/ft.
    pub strut_damping_lbf_s_per_ft: f64,
    /// Extra friction ratio at full brake (0 for an unbraked wheel).
    pub brake_mu_max: f64,
    /// Whether the brake has anti-skid (false for an unbraked wheel).
    pub anti_skid: bool,
    /// The spinning wheel of a rolling unit under `tire_model = "brush"` (`None` for a skid
    /// and under the other laws).
    pub wheel: Option<crate::wheel::Wheel>,
    /// JSBSim's contact parameters (`tire_model = "jsbsim"`), which then replace the tire,
    /// strut and brake data above in the plant; those carry the law's linear equivalents
    /// (the magic formula's slope as `y_alpha_per_rad`, rolling friction as `mu`, no
    /// aligning moment or camber) for the linear model.
    pub jsbsim: Option<JsbsimContact>,
}

impl Gear {
    /// Whether the unit has a brake under its aircraft's law: a friction ratio (`paper`,
    /// `jsbsim`) or a torque on its spinning wheel (`brush`).
    pub fn braked(&self) -> bool {
        match &self.wheel {
            Some(w) => w.brake.is_some(),
            None => self.brake_mu_max > 0.0,
        }
    }
}

/// A checked aircraft (radians inside).
#[derive(Debug, Clone, PartialEq)]
pub struct Aircraft {
    /// The aircraft's name.
    pub name: String,
    /// The contact law of every unit.
    pub tire_model: TireLaw,
    /// Sign convention of the tires' aligning moment and camber thrust (`Physical` with
    /// `tire_model = "jsbsim"`, where it has nothing to act on).
    pub tire_signs: TireSigns,
    /// Mass properties.
    pub mass: Mass,
    /// Wing and aerodynamic derivatives.
    pub aero: Aero,
    /// Control limits (surfaces and the steerable wheel).
    pub limits: ControlLimits,
    /// Wheels and skids.
    pub gear: Vec<Gear>,
    /// Engines, in the file's order (the order of the command's power levers).
    pub engines: Vec<Engine>,
    /// Ground spoilers, if any.
    pub spoilers: Option<Spoilers>,
    /// Autobrake, if any.
    pub autobrake: Option<Autobrake>,
}

impl Aircraft {
    /// Loads and checks an aircraft file.
    pub fn load(path: &Path) -> Result<Self, ConfigError> {
        Self::from_table(path, config::read_table(path)?)
    }

    /// Loads an aircraft file with `KEY=VALUE` overrides applied before checking.
    pub fn load_with(path: &Path, overrides: &[String]) -> Result<Self, ConfigError> {
        let mut table = config::read_table(path)?;
        for text in overrides {
            let (k, v) = config::split_override(text)?;
            let schema = schema_of(path, &table)?;
            config::apply_override(&mut table, schema, k, v, text)?;
        }
        Self::from_table(path, table)
    }

    /// Parses TOML text (attributed to `path` in messages).
    pub fn from_toml_str(path: &Path, text: &str) -> Result<Self, ConfigError> {
        Self::from_table(path, config::parse_table(path, text)?)
    }

    /// Checks a raw table and builds the aircraft.
    pub fn from_table(path: &Path, table: toml::Table) -> Result<Self, ConfigError> {
        let schema = schema_of(path, &table)?;
        let file: AircraftFile = config::from_table(path, table, schema)?;
        Self::from_file(path, file)
    }

    /// Cross-checks a deserialized file (fields that depend on each other) and converts units.
    pub fn from_file(path: &Path, f: AircraftFile) -> Result<Self, ConfigError> {
        let gear = match (&f.gear, f.tire_model, f.tire_signs) {
            (GearList::Paper(units), law @ (TireLaw::Paper | TireLaw::Brush), Some(_)) => units
                .iter()
                .enumerate()
                .map(|(i, g)| paper::check_gear(path, i, g, law))
                .collect::<Result<Vec<_>, _>>()?,
            (GearList::Jsbsim(units), TireLaw::Jsbsim, None) => units
                .iter()
                .enumerate()
                .map(|(i, g)| jsbsim::check_jsbsim_gear(path, i, g))
                .collect::<Result<Vec<_>, _>>()?,
            (_, law @ (TireLaw::Paper | TireLaw::Brush), None) => {
                return Err(ConfigError::key(
                    path,
                    "tire_signs",
                    format!(
                        "missing; required with tire_model = \"{}\", must be one of physical, paper_eq5",
                        law.name()
                    ),
                ));
            }
            (_, TireLaw::Jsbsim, Some(_)) => {
                return Err(ConfigError::key(
                    path,
                    "tire_signs",
                    "not allowed with tire_model = \"jsbsim\" (JSBSim's tire has no aligning moment and no camber thrust)",
                ));
            }
            (_, law, _) => {
                return Err(ConfigError::key(
                    path,
                    "gear",
                    format!("units do not match tire_model = \"{}\"", law.name()),
                ));
            }
        };
        let mut aero = f.aero;
        aero.form_crossflow();
        aero.form_tables()
            .map_err(|e| ConfigError::key(path, format!("aero.{}", e.key), e.problem))?;
        let engines = f
            .engines
            .iter()
            .enumerate()
            .map(|(i, e)| Engine::from_file(path, i, e))
            .collect::<Result<Vec<_>, _>>()?;
        check_engine_stations(path, &engines, &gear, &aero)?;
        let spoilers = f
            .spoilers
            .as_ref()
            .map(|s| Spoilers::from_file(path, s))
            .transpose()?;
        let autobrake = f
            .autobrake
            .as_ref()
            .map(|a| Autobrake::from_file(path, a))
            .transpose()?;
        if autobrake.is_some() && !gear.iter().any(|g| g.braked()) {
            return Err(ConfigError::key(
                path,
                "autobrake",
                "an autobrake needs a braked wheel; no [[gear]] unit has a brake",
            ));
        }
        Ok(Aircraft {
            name: f.name,
            tire_model: f.tire_model,
            tire_signs: f.tire_signs.unwrap_or(TireSigns::Physical),
            mass: f.mass,
            aero,
            limits: ControlLimits {
                rudder_max_rad: f.controls.rudder_max_deg.to_radians(),
                aileron_max_rad: f.controls.aileron_max_deg.to_radians(),
                elevator_max_rad: f.controls.elevator_max_deg.to_radians(),
                nose_steer_max_rad: nose_steer_max_rad(&gear),
                autobrake_levels: autobrake.as_ref().map_or(0, |a| a.levels.len() as u32),
            },
            gear,
            engines,
            spoilers,
            autobrake,
        })
    }

    /// Indices of the main-gear wheels.
    pub fn main_gear(&self) -> impl Iterator<Item = usize> + '_ {
        self.gear
            .iter()
            .enumerate()
            .filter(|(_, g)| g.role == GearRole::Main)
            .map(|(i, _)| i)
    }

    /// Sets the XN of every main-gear wheel (the paper's varied parameter).
    pub fn set_main_xn_ft(&mut self, xn_ft: f64) {
        for g in self.gear.iter_mut().filter(|g| g.role == GearRole::Main) {
            g.xn_ft = xn_ft;
        }
    }

    /// The XN of the main gear (mean over main wheels), or `None` without one.
    pub fn main_xn_ft(&self) -> Option<f64> {
        let xs: Vec<f64> = self.main_gear().map(|i| self.gear[i].xn_ft).collect();
        (!xs.is_empty()).then(|| xs.iter().sum::<f64>() / xs.len() as f64)
    }
}

/// The airframe's box, body axes from the c.g., ft: `(min, max)` corners. Fore and aft it
/// spans the gear's and side parts' stations widened by a mean chord each way; across, the
/// wing's span; up, half the span above the c.g.; down, the lowest contact point (an engine
/// below it would strike the runway first).
pub fn airframe_box_ft(gear: &[Gear], aero: &Aero) -> (glam::DVec3, glam::DVec3) {
    let xs = gear
        .iter()
        .map(|g| g.xn_ft)
        .chain(aero.side_parts().iter().map(|p| p.xn_ft));
    let (lo, hi) = xs.fold((0.0f64, 0.0f64), |(lo, hi), x| (lo.min(x), hi.max(x)));
    let half_span = 0.5 * aero.span_ft;
    let depth = gear.iter().map(|g| g.zn_ft).fold(0.0, f64::max);
    (
        glam::DVec3::new(lo - aero.chord_ft, -half_span, -half_span),
        glam::DVec3::new(hi + aero.chord_ft, half_span, depth),
    )
}

/// Refuses an engine whose thrust point lies outside [`airframe_box_ft`].
fn check_engine_stations(
    path: &Path,
    engines: &[Engine],
    gear: &[Gear],
    aero: &Aero,
) -> Result<(), ConfigError> {
    let (lo, hi) = airframe_box_ft(gear, aero);
    for (i, e) in engines.iter().enumerate() {
        for (k, v, a, b) in [
            ("xn_ft", e.pos_ft.x, lo.x, hi.x),
            ("yn_ft", e.pos_ft.y, lo.y, hi.y),
            ("zn_ft", e.pos_ft.z, lo.z, hi.z),
        ] {
            if !(a..=b).contains(&v) {
                return Err(ConfigError::key(
                    path,
                    format!("engines[{i}].{k}"),
                    format!(
                        "{v} ft is outside the airframe's box, which allows [{a:.2}, {b:.2}] ft (the gear and side parts' stations widened by a chord, the span, above the lowest contact point)"
                    ),
                ));
            }
        }
    }
    Ok(())
}

/// The steering limit of the steerable wheel, rad (0 when no wheel steers).
fn nose_steer_max_rad(gear: &[Gear]) -> f64 {
    gear.iter()
        .find_map(|g| match g.mount {
            Mount::Steerable { max_rad, .. } => Some(max_rad),
            _ => None,
        })
        .unwrap_or(0.0)
}
