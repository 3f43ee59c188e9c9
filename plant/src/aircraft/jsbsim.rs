//! JSBSim's contact law (`tire_model = "jsbsim"`, FGLGear's parameters): a unit as written,
//! its schema (one declaration per key, [`file_table!`]), and the checks of the keys that
//! depend on each other (one damping law per direction, friction ordering, steering keys for
//! a steerable unit only).

use std::path::Path;

use crate::config::{ConfigError, num};
use crate::jsbsim::{self, BrakeGroup, ContactType, Damping, DampingLaw, JsbsimContact};

use super::schema::{
    DAMPING_LBF_S_PER_FT, DEPTH_FT, JSBSIM_FRICTION, KIND, NAME, PEDAL_DEG_PER_DEG, ROLE,
    SPRING_LBF_PER_FT, STATION_FT, UnitKeys,
};
use super::table::file_table;
use super::{Gear, GearKind, GearRole, Mount};

/// A strut's square-law damping, lbf s^2/ft^2.
const DAMPING_LBF_S2_PER_FT2: crate::config::Kind = num(0.0, 1e9, "lbf s^2/ft^2");

file_table! {
    /// One JSBSim contact unit as written in a `tire_model = "jsbsim"` file (FGLGear's
    /// parameters; angles in degrees).
    pub struct JsbsimGearFile;
    /// Schema of one `[[gear]]` entry of a `tire_model = "jsbsim"` file
    /// (`docs/physics.md`, "JSBSim's contact"; which damping and steering keys a unit needs is
    /// checked after the schema).
    pub static JSBSIM_GEAR_SCHEMA;
    {
        /// A short name for reports.
        pub name: String = NAME,
        /// Where the unit sits (main, nose, tail, wingtip).
        pub role: GearRole = ROLE,
        /// fixed / steerable / castering (BOGEY by its `<max_steer>`) or skid (STRUCTURE).
        pub kind: GearKind = KIND,
        /// Contact point ahead of the c.g., ft.
        pub xn_ft: f64 = STATION_FT,
        /// Contact point right of the c.g., ft.
        pub yn_ft: f64 = STATION_FT,
        /// Contact point below the c.g. with the strut extended, ft.
        pub zn_ft: f64 = DEPTH_FT,
        /// `<spring_coeff>`, lbf/ft.
        pub strut_stiffness_lbf_per_ft: f64 = SPRING_LBF_PER_FT,
        /// `<damping_coeff>` (linear), lbf s/ft.
        pub strut_damping_lbf_s_per_ft: Option<f64> = DAMPING_LBF_S_PER_FT,
        /// `<damping_coeff type="SQUARE">`, lbf s^2/ft^2.
        pub strut_damping_lbf_s2_per_ft2: Option<f64> = DAMPING_LBF_S2_PER_FT2,
        /// `<damping_coeff_rebound>` (linear), lbf s/ft.
        pub strut_rebound_damping_lbf_s_per_ft: Option<f64> = DAMPING_LBF_S_PER_FT,
        /// `<damping_coeff_rebound type="SQUARE">`, lbf s^2/ft^2.
        pub strut_rebound_damping_lbf_s2_per_ft2: Option<f64> = DAMPING_LBF_S2_PER_FT2,
        /// `<static_friction>`.
        pub static_friction: f64 = JSBSIM_FRICTION,
        /// `<dynamic_friction>`.
        pub dynamic_friction: f64 = JSBSIM_FRICTION,
        /// `<rolling_friction>`.
        pub rolling_friction: f64 = JSBSIM_FRICTION,
        /// `<brake_group>`.
        pub brake_group: BrakeGroup = crate::config::Kind::Str {
            choices: &["left", "right", "center", "none"],
        },
        /// `<max_steer>`, deg (steerable units only).
        pub steer_max_deg: Option<f64> = num(0.0, 360.0, "deg"),
        /// Pedal interconnect, deg of wheel per deg of rudder (steerable units only).
        pub steer_deg_per_rudder_deg: Option<f64> = PEDAL_DEG_PER_DEG,
    }
}

/// Checks one `tire_model = "jsbsim"` unit (the keys that depend on each other: one damping
/// law per direction, steering keys for a steerable unit only, friction ordering) and builds
/// it, with the law's linear equivalents in the paper fields.
pub(super) fn check_jsbsim_gear(
    path: &Path,
    i: usize,
    g: &JsbsimGearFile,
) -> Result<Gear, ConfigError> {
    let at = UnitKeys {
        path,
        index: i,
        kind: g.kind,
        schema: &JSBSIM_GEAR_SCHEMA,
    };
    let damping = one_damping_law(
        &at,
        ("strut_damping_lbf_s_per_ft", g.strut_damping_lbf_s_per_ft),
        (
            "strut_damping_lbf_s2_per_ft2",
            g.strut_damping_lbf_s2_per_ft2,
        ),
    )?;
    let rebound = one_damping_law(
        &at,
        (
            "strut_rebound_damping_lbf_s_per_ft",
            g.strut_rebound_damping_lbf_s_per_ft,
        ),
        (
            "strut_rebound_damping_lbf_s2_per_ft2",
            g.strut_rebound_damping_lbf_s2_per_ft2,
        ),
    )?;
    let mount = check_steering(&at, g)?;
    Ok(gear_of(g, mount, contact_of(g, damping, rebound)))
}

/// Exactly one of a linear and a square-law damping key (`(key, value)` each).
fn one_damping_law(
    at: &UnitKeys,
    linear: (&str, Option<f64>),
    square: (&str, Option<f64>),
) -> Result<Damping, ConfigError> {
    match (linear.1, square.1) {
        (Some(coeff), None) => Ok(Damping {
            law: DampingLaw::Linear,
            coeff,
        }),
        (None, Some(coeff)) => Ok(Damping {
            law: DampingLaw::Square,
            coeff,
        }),
        (Some(_), Some(_)) => Err(at.error(
            square.0,
            format!(
                "not allowed together with {}: give exactly one damping law",
                linear.0
            ),
        )),
        (None, None) => Err(at.error(
            linear.0,
            format!(
                "missing; exactly one of {} (linear, lbf s/ft) or {} (square law, lbf s^2/ft^2) is required, each a finite number in {}",
                linear.0,
                square.0,
                at.range(linear.0)
            ),
        )),
    }
}

/// The steering keys: both required for a steerable unit, with a limit in (0, 360) deg (0 is
/// a fixed wheel, 360 a castering one), and refused for any other kind. A castering unit is always aligned with its motion (FGLGear casters it).
fn check_steering(at: &UnitKeys, g: &JsbsimGearFile) -> Result<Mount, ConfigError> {
    const MAX: &str = "steer_max_deg";
    const PER_RUDDER: &str = "steer_deg_per_rudder_deg";
    if g.kind != GearKind::Steerable {
        for (k, present) in [
            (MAX, g.steer_max_deg.is_some()),
            (PER_RUDDER, g.steer_deg_per_rudder_deg.is_some()),
        ] {
            if present {
                return Err(at.error(
                    k,
                    format!(
                        "not allowed for kind = \"{}\" with tire_model = \"jsbsim\"",
                        g.kind.name()
                    ),
                ));
            }
        }
        return Ok(match g.kind {
            GearKind::Fixed => Mount::Fixed,
            GearKind::Castering => Mount::Aligned,
            _ => Mount::Skid,
        });
    }
    let max_deg = g.steer_max_deg.ok_or_else(|| {
        at.error(
            MAX,
            "missing; required for kind = \"steerable\", must be a finite number in (0, 360) deg (exclusive)",
        )
    })?;
    if max_deg <= 0.0 || max_deg >= 360.0 {
        return Err(at.error(
            MAX,
            format!(
                "must be a finite number in (0, 360) deg (exclusive: 0 is kind = \"fixed\", 360 kind = \"castering\"), got {max_deg}"
            ),
        ));
    }
    Ok(Mount::Steerable {
        max_rad: max_deg.to_radians(),
        rad_per_rudder_rad: at.need(PER_RUDDER, g.steer_deg_per_rudder_deg)?,
    })
}

/// FGLGear's contact parameters of the unit: a skid is a STRUCTURE contact, with no brake.
fn contact_of(g: &JsbsimGearFile, damping: Damping, rebound: Damping) -> JsbsimContact {
    let contact_type = if g.kind == GearKind::Skid {
        ContactType::Structure
    } else {
        ContactType::Bogey
    };
    JsbsimContact {
        contact_type,
        static_friction: g.static_friction,
        dynamic_friction: g.dynamic_friction,
        rolling_friction: g.rolling_friction,
        brake_group: if contact_type == ContactType::Bogey {
            g.brake_group
        } else {
            BrakeGroup::None
        },
        spring_lbf_per_ft: g.strut_stiffness_lbf_per_ft,
        damping,
        rebound,
    }
}

/// The checked unit: the law's linear equivalents in the paper's fields (for the linear
/// model), the contact itself in [`Gear::jsbsim`].
fn gear_of(g: &JsbsimGearFile, mount: Mount, contact: JsbsimContact) -> Gear {
    let braked = contact.brake_group != BrakeGroup::None;
    Gear {
        name: g.name.clone(),
        role: g.role,
        mount,
        xn_ft: g.xn_ft,
        yn_ft: g.yn_ft,
        zn_ft: g.zn_ft,
        y_alpha_per_rad: jsbsim::magic_slope_per_rad(g.static_friction),
        // The magic formula has no truncation: its slip range, for reports.
        alpha_max_rad: std::f64::consts::FRAC_PI_2,
        // A skid slides with its dynamic friction; a tire rolls with its rolling friction.
        mu: if contact.contact_type == ContactType::Structure {
            g.dynamic_friction
        } else {
            g.rolling_friction
        },
        n_alpha_ft_per_rad: 0.0,
        y_gamma_per_rad: 0.0,
        strut_stiffness_lbf_per_ft: g.strut_stiffness_lbf_per_ft,
        strut_damping_lbf_s_per_ft: match contact.damping.law {
            DampingLaw::Linear => contact.damping.coeff,
            DampingLaw::Square => 0.0,
        },
        // Full brake adds static - rolling (FGLGear.cpp:593), with anti-skid (:582).
        brake_mu_max: if braked {
            g.static_friction - g.rolling_friction
        } else {
            0.0
        },
        anti_skid: braked,
        wheel: None,
        jsbsim: Some(contact),
    }
}
