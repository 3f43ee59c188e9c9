//! Aircraft data: mass, wing, aerodynamic derivatives and the landing-gear list.
//!
//! Loaded from `configs/aircraft/*.toml` with strict checking (see [`crate::config`]).
//! Units are in the key names; angles are given in degrees in files and held in
//! radians in memory.

use std::path::Path;

use serde::Deserialize;

use crate::config::{self, ConfigError, Field, Kind, Schema, num, opt, req};
use crate::controls::{ControlLimits, Controls};
use crate::jsbsim::{self, BrakeGroup, ContactType, Damping, DampingLaw, JsbsimContact};
use crate::tire::TireSigns;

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
}

impl TireLaw {
    /// The name as written in files.
    pub fn name(self) -> &'static str {
        match self {
            TireLaw::Paper => "paper",
            TireLaw::Jsbsim => "jsbsim",
        }
    }
}

/// One wheel or skid as written in the file (angles in degrees).
#[derive(Debug, Clone, PartialEq, Deserialize, serde::Serialize)]
#[serde(deny_unknown_fields)]
pub struct GearFile {
    /// A short name for reports (`main`, `nose`, `tail`, ...).
    pub name: String,
    /// Where the unit sits (main, nose, tail, wingtip).
    pub role: GearRole,
    /// How the wheel is held in yaw.
    pub kind: GearKind,
    /// Contact point ahead of the c.g., ft (paper XN).
    pub xn_ft: f64,
    /// Contact point right of the c.g., ft (paper YN).
    pub yn_ft: f64,
    /// Contact point below the c.g. with the strut extended, ft (paper ZN).
    pub zn_ft: f64,
    /// Side-force slope d(Fy/Fz)/d(alpha), per rad (paper y_alpha).
    pub y_alpha_per_rad: f64,
    /// Slip angle at which the side force stops growing, deg (paper: 10).
    pub alpha_max_deg: f64,
    /// Rolling (or, for a skid, sliding) friction ratio -Fx/Fz (paper mu).
    pub mu: f64,
    /// Self-aligning torque slope -d(Mz/Fz)/d(alpha), ft per rad (paper n_alpha).
    pub n_alpha_ft_per_rad: f64,
    /// Camber-thrust slope d(Fy/Fz)/d(gamma), per rad (paper y_gamma).
    pub y_gamma_per_rad: f64,
    /// Strut spring rate, lbf/ft.
    pub strut_stiffness_lbf_per_ft: f64,
    /// Strut damping, lbf s/ft.
    pub strut_damping_lbf_s_per_ft: f64,
    /// Castering natural frequency, rad/s (castering wheels only).
    pub caster_omega_rad_per_s: Option<f64>,
    /// Castering damping ratio (castering wheels only).
    pub caster_zeta: Option<f64>,
    /// Castering stop, +/- deg (castering wheels only).
    pub caster_stop_deg: Option<f64>,
    /// Steering limit, +/- deg (steerable wheels only): the wheel never turns farther, whatever
    /// the tiller and the pedals ask.
    pub steer_max_deg: Option<f64>,
    /// Pedal interconnect, deg of wheel per deg of rudder (steerable wheels only): a right pedal
    /// (negative rudder) steers the wheel right (positive steer); 0 for a tiller-only wheel.
    pub steer_deg_per_rudder_deg: Option<f64>,
    /// Whether the pilot can lock the wheel straight (castering wheels only; absent is false).
    pub lockable: Option<bool>,
    /// Extra friction ratio at full brake (braked fixed or steerable wheels only).
    pub brake_mu_max: Option<f64>,
    /// Whether the brake has anti-skid (required with `brake_mu_max`, not allowed without):
    /// without it a brake asking more than the runway gives locks the wheel.
    pub anti_skid: Option<bool>,
}

/// One JSBSim contact unit as written in a `tire_model = "jsbsim"` file (FGLGear's
/// parameters; angles in degrees).
#[derive(Debug, Clone, PartialEq, Deserialize, serde::Serialize)]
#[serde(deny_unknown_fields)]
pub struct JsbsimGearFile {
    /// A short name for reports.
    pub name: String,
    /// Where the unit sits (main, nose, tail, wingtip).
    pub role: GearRole,
    /// fixed / steerable / castering (BOGEY by its `<max_steer>`) or skid (STRUCTURE).
    pub kind: GearKind,
    /// Contact point ahead of the c.g., ft.
    pub xn_ft: f64,
    /// Contact point right of the c.g., ft.
    pub yn_ft: f64,
    /// Contact point below the c.g. with the strut extended, ft.
    pub zn_ft: f64,
    /// `<spring_coeff>`, lbf/ft.
    pub strut_stiffness_lbf_per_ft: f64,
    /// `<damping_coeff>` (linear), lbf s/ft.
    pub strut_damping_lbf_s_per_ft: Option<f64>,
    /// `<damping_coeff type="SQUARE">`, lbf s^2/ft^2.
    pub strut_damping_lbf_s2_per_ft2: Option<f64>,
    /// `<damping_coeff_rebound>` (linear), lbf s/ft.
    pub strut_rebound_damping_lbf_s_per_ft: Option<f64>,
    /// `<damping_coeff_rebound type="SQUARE">`, lbf s^2/ft^2.
    pub strut_rebound_damping_lbf_s2_per_ft2: Option<f64>,
    /// `<static_friction>`.
    pub static_friction: f64,
    /// `<dynamic_friction>`.
    pub dynamic_friction: f64,
    /// `<rolling_friction>`.
    pub rolling_friction: f64,
    /// `<brake_group>`.
    pub brake_group: BrakeGroup,
    /// `<max_steer>`, deg (steerable units only).
    pub steer_max_deg: Option<f64>,
    /// Pedal interconnect, deg of wheel per deg of rudder (steerable units only).
    pub steer_deg_per_rudder_deg: Option<f64>,
}

/// The gear list of a file, of either law (the schema has already picked which).
#[derive(Debug, Clone, PartialEq, Deserialize, serde::Serialize)]
#[serde(untagged)]
pub enum GearList {
    /// `tire_model = "paper"` units.
    Paper(Vec<GearFile>),
    /// `tire_model = "jsbsim"` units.
    Jsbsim(Vec<JsbsimGearFile>),
}

/// The wing and the aerodynamic derivatives (Table 1 and the 6-DOF extras), per rad;
/// rates are made dimensionless by b/2V (roll, yaw) or c/2V (pitch).
#[derive(Debug, Clone, PartialEq, Deserialize, serde::Serialize)]
#[serde(deny_unknown_fields)]
pub struct Aero {
    /// Wing span, ft (b_w).
    pub span_ft: f64,
    /// Wing area, ft^2 (S_w).
    pub wing_area_ft2: f64,
    /// Lift coefficient in the rollout attitude (C_L).
    pub cl: f64,
    /// Yawing moment due to sideslip, per rad (C_n_beta).
    pub cn_beta_per_rad: f64,
    /// Yawing moment due to yaw rate, per rad (C_n_r, rate made dimensionless by b/2U).
    pub cn_r_per_rad: f64,
    /// Side force due to sideslip, per rad (C_y_beta).
    pub cy_beta_per_rad: f64,
    /// Side force due to yaw rate, per rad (C_y_r, rate made dimensionless by b/2U).
    pub cy_r_per_rad: f64,
    /// Mean aerodynamic chord, ft.
    pub chord_ft: f64,
    /// Lift-curve slope, per rad of body angle of attack.
    pub cl_alpha_per_rad: f64,
    /// Drag coefficient at zero lift.
    pub cd0: f64,
    /// Induced-drag factor k in `CD = cd0 + k CL^2`.
    pub cd_k: f64,
    /// Pitching moment at zero angle of attack and elevator.
    pub cm0: f64,
    /// Pitching moment due to angle of attack, per rad.
    pub cm_alpha_per_rad: f64,
    /// Pitch damping, per rad (pitch rate made dimensionless by c/2V).
    pub cm_q_per_rad: f64,
    /// Pitching moment due to elevator, per rad (positive elevator is trailing edge down).
    pub cm_de_per_rad: f64,
    /// Rolling moment due to sideslip, per rad (C_l_beta, dihedral effect).
    pub croll_beta_per_rad: f64,
    /// Roll damping, per rad (roll rate made dimensionless by b/2V).
    pub croll_p_per_rad: f64,
    /// Rolling moment due to yaw rate, per rad.
    pub croll_r_per_rad: f64,
    /// Rolling moment due to aileron, per rad (positive aileron rolls right).
    pub croll_da_per_rad: f64,
    /// Yawing moment due to roll rate, per rad.
    pub cn_p_per_rad: f64,
    /// Yawing moment due to aileron (adverse yaw), per rad.
    pub cn_da_per_rad: f64,
    /// Yawing moment due to rudder, per rad (positive rudder yaws left: trailing edge left).
    pub cn_dr_per_rad: f64,
    /// Side force due to rudder, per rad.
    pub cy_dr_per_rad: f64,
    /// The side view as parts (fuselage sections, fin, nacelles, gear), each with its own
    /// broadside cross-flow drag coefficient (`[[aero.side_parts]]`; absent or empty for a
    /// model with no aerodynamic body). Read through [`Aero::side_parts`]; the loader forms
    /// their sums ([`Aero::crossflow`]) once, so the two cannot disagree.
    #[serde(default)]
    side_parts: Vec<SidePart>,
    /// The sums of `side_parts` that the aerodynamics reads, formed once at load.
    #[serde(skip)]
    crossflow: Crossflow,
}

impl Aero {
    /// The side-view parts the cross-flow drag acts on.
    pub fn side_parts(&self) -> &[SidePart] {
        &self.side_parts
    }

    /// Replaces the side-view parts and forms their sums again. Not range-checked: the
    /// schema checks the parts of a file ([`SIDE_PART_SCHEMA`]).
    pub fn set_side_parts(&mut self, parts: Vec<SidePart>) {
        self.crossflow = Crossflow::of(&parts);
        self.side_parts = parts;
    }

    /// The cross-flow sums of the side-view parts.
    #[inline]
    pub fn crossflow(&self) -> &Crossflow {
        &self.crossflow
    }
}

/// One part of the side view as written in the file (`[[aero.side_parts]]`).
#[derive(Debug, Clone, PartialEq, Deserialize, serde::Serialize)]
#[serde(deny_unknown_fields)]
pub struct SidePart {
    /// A short name for reports (`pod`, `fin`, ...).
    pub name: String,
    /// Projected side-view area, ft^2.
    pub area_ft2: f64,
    /// Centroid of the part's side area ahead of the c.g., ft (negative behind it): where
    /// its cross-flow drag acts.
    pub xn_ft: f64,
    /// Cross-flow drag coefficient of the part with the air broadside (beta = 90 deg), on its
    /// own area: about 1.2 for a cylinder below the critical Reynolds number (Hoerner,
    /// Fluid-Dynamic Drag) times the finite-length factor of the body, about 1.2 for a
    /// low-aspect-ratio flat plate such as a fin.
    pub cd: f64,
}

/// The side-view parts summed for the cross-flow drag (formed by [`Crossflow::of`]).
///
/// Broadside, part `i` carries the drag `q cd_i A_i` at its own station `x_i`. The resultant
/// is `q sum(cd_i A_i)`, and its moment about the c.g. `q sum(cd_i A_i x_i)`, so it acts at the
/// cd*A-weighted centroid, not at the centroid of the area.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Crossflow {
    /// Total side-view area `sum(A_i)`, ft^2.
    pub side_area_ft2: f64,
    /// Broadside drag area `sum(cd_i A_i)`, ft^2: the side force is `-qbar` times this with
    /// the air broadside.
    pub cd_area_ft2: f64,
    /// Reference coefficient on the total side area, `sum(cd_i A_i) / sum(A_i)` (0 without
    /// parts).
    pub cd: f64,
    /// Line of action of the cross-flow drag ahead of the c.g., ft:
    /// `sum(cd_i A_i x_i) / sum(cd_i A_i)` (0 when no part has drag).
    pub xn_ft: f64,
}

impl Crossflow {
    /// The sums of `parts`.
    pub fn of(parts: &[SidePart]) -> Self {
        let area: f64 = parts.iter().map(|p| p.area_ft2).sum();
        let cd_area: f64 = parts.iter().map(|p| p.cd * p.area_ft2).sum();
        let moment: f64 = parts.iter().map(|p| p.cd * p.area_ft2 * p.xn_ft).sum();
        Crossflow {
            side_area_ft2: area,
            cd_area_ft2: cd_area,
            cd: if area > 0.0 { cd_area / area } else { 0.0 },
            xn_ft: if cd_area > 0.0 { moment / cd_area } else { 0.0 },
        }
    }
}

/// Control-surface limits as written in the file.
#[derive(Debug, Clone, PartialEq, Deserialize, serde::Serialize)]
#[serde(deny_unknown_fields)]
pub struct ControlsFile {
    /// Rudder limit, +/- deg.
    pub rudder_max_deg: f64,
    /// Aileron limit, +/- deg.
    pub aileron_max_deg: f64,
    /// Elevator limit, +/- deg.
    pub elevator_max_deg: f64,
}

/// Mass properties.
#[derive(Debug, Clone, PartialEq, Deserialize, serde::Serialize)]
#[serde(deny_unknown_fields)]
pub struct Mass {
    /// Aircraft mass, slug.
    pub mass_slug: f64,
    /// Yaw moment of inertia, slug ft^2 (I_z).
    pub izz_slug_ft2: f64,
    /// Roll moment of inertia, slug ft^2.
    pub ixx_slug_ft2: f64,
    /// Pitch moment of inertia, slug ft^2.
    pub iyy_slug_ft2: f64,
    /// Product of inertia I_xz, slug ft^2.
    pub ixz_slug_ft2: f64,
}

/// A whole aircraft file.
#[derive(Debug, Clone, PartialEq, Deserialize, serde::Serialize)]
#[serde(deny_unknown_fields)]
pub struct AircraftFile {
    /// The aircraft's name.
    pub name: String,
    /// Where the data comes from.
    pub source: String,
    /// The contact law of every unit.
    pub tire_model: TireLaw,
    /// Sign convention of the tires' aligning moment and camber thrust (required with
    /// `tire_model = "paper"`, not allowed with `"jsbsim"`).
    pub tire_signs: Option<TireSigns>,
    /// Mass properties.
    pub mass: Mass,
    /// Wing and aerodynamic derivatives.
    pub aero: Aero,
    /// Control-surface limits.
    pub controls: ControlsFile,
    /// The wheels and skids.
    pub gear: GearList,
}

const ROLES: &[&str] = &["main", "nose", "tail", "wingtip"];
const KINDS: &[&str] = &["fixed", "castering", "steerable", "skid"];

/// Schema of one `[[gear]]` entry.
pub static GEAR_SCHEMA: Schema = Schema {
    fields: &[
        req("name", Kind::Str { choices: &[] }),
        req("role", Kind::Str { choices: ROLES }),
        req("kind", Kind::Str { choices: KINDS }),
        req("xn_ft", num(-500.0, 500.0, "ft")),
        req("yn_ft", num(-500.0, 500.0, "ft")),
        req("zn_ft", num(-50.0, 50.0, "ft")),
        req("y_alpha_per_rad", num(0.0, 50.0, "per rad")),
        req("alpha_max_deg", num(0.1, 90.0, "deg")),
        req("mu", num(0.0, 2.0, "")),
        req("n_alpha_ft_per_rad", num(-10.0, 10.0, "ft per rad")),
        req("y_gamma_per_rad", num(-10.0, 10.0, "per rad")),
        req("strut_stiffness_lbf_per_ft", num(1e-3, 1e9, "lbf/ft")),
        req("strut_damping_lbf_s_per_ft", num(0.0, 1e9, "lbf s/ft")),
        opt("caster_omega_rad_per_s", num(0.1, 1000.0, "rad/s")),
        opt("caster_zeta", num(0.0, 10.0, "")),
        opt("caster_stop_deg", num(0.0, 180.0, "deg")),
        opt("steer_max_deg", num(0.0, 90.0, "deg")),
        opt("steer_deg_per_rudder_deg", num(0.0, 10.0, "deg per deg")),
        opt("lockable", Kind::Bool),
        opt("brake_mu_max", num(0.0, 2.0, "")),
        opt("anti_skid", Kind::Bool),
    ],
};

const TIRE_MODELS: &[&str] = &["paper", "jsbsim"];
const BRAKE_GROUPS: &[&str] = &["left", "right", "center", "none"];

/// Schema of one `[[gear]]` entry of a `tire_model = "jsbsim"` file
/// (`docs/physics.md`, "JSBSim's contact"; which damping and steering keys a unit needs is
/// checked after the schema).
pub static JSBSIM_GEAR_SCHEMA: Schema = Schema {
    fields: &[
        req("name", Kind::Str { choices: &[] }),
        req("role", Kind::Str { choices: ROLES }),
        req("kind", Kind::Str { choices: KINDS }),
        req("xn_ft", num(-500.0, 500.0, "ft")),
        req("yn_ft", num(-500.0, 500.0, "ft")),
        req("zn_ft", num(-50.0, 50.0, "ft")),
        req("strut_stiffness_lbf_per_ft", num(1e-3, 1e9, "lbf/ft")),
        opt("strut_damping_lbf_s_per_ft", num(0.0, 1e9, "lbf s/ft")),
        opt(
            "strut_damping_lbf_s2_per_ft2",
            num(0.0, 1e9, "lbf s^2/ft^2"),
        ),
        opt(
            "strut_rebound_damping_lbf_s_per_ft",
            num(0.0, 1e9, "lbf s/ft"),
        ),
        opt(
            "strut_rebound_damping_lbf_s2_per_ft2",
            num(0.0, 1e9, "lbf s^2/ft^2"),
        ),
        req("static_friction", num(0.0, 2.0, "")),
        req("dynamic_friction", num(0.0, 2.0, "")),
        req("rolling_friction", num(0.0, 2.0, "")),
        req(
            "brake_group",
            Kind::Str {
                choices: BRAKE_GROUPS,
            },
        ),
        opt("steer_max_deg", num(0.0, 360.0, "deg")),
        opt("steer_deg_per_rudder_deg", num(0.0, 10.0, "deg per deg")),
    ],
};

/// Keys of a paper `[[gear]]` entry that a `tire_model = "jsbsim"` unit does not have.
const PAPER_ONLY_GEAR_KEYS: &[&str] = &[
    "y_alpha_per_rad",
    "alpha_max_deg",
    "mu",
    "n_alpha_ft_per_rad",
    "y_gamma_per_rad",
    "brake_mu_max",
    "anti_skid",
    "caster_omega_rad_per_s",
    "caster_zeta",
    "caster_stop_deg",
    "lockable",
];

/// Keys of a jsbsim `[[gear]]` entry that a `tire_model = "paper"` unit does not have.
const JSBSIM_ONLY_GEAR_KEYS: &[&str] = &[
    "strut_damping_lbf_s2_per_ft2",
    "strut_rebound_damping_lbf_s_per_ft",
    "strut_rebound_damping_lbf_s2_per_ft2",
    "static_friction",
    "dynamic_friction",
    "rolling_friction",
    "brake_group",
];

/// The most side-view parts an aircraft file may list.
pub const MAX_SIDE_PARTS: usize = 64;

/// Schema of one `[[aero.side_parts]]` entry: a part needs some area (zero or negative is
/// refused); a zero coefficient is allowed (the part then adds to the total area only).
pub static SIDE_PART_SCHEMA: Schema = Schema {
    fields: &[
        req("name", Kind::Str { choices: &[] }),
        req("area_ft2", num(1e-3, 1e5, "ft^2")),
        req("xn_ft", num(-500.0, 500.0, "ft")),
        req("cd", num(0.0, 3.0, "")),
    ],
};

static MASS_SCHEMA: Schema = Schema {
    fields: &[
        req("mass_slug", num(1e-3, 1e7, "slug")),
        req("izz_slug_ft2", num(1e-4, 1e10, "slug ft^2")),
        req("ixx_slug_ft2", num(1e-4, 1e10, "slug ft^2")),
        req("iyy_slug_ft2", num(1e-4, 1e10, "slug ft^2")),
        req("ixz_slug_ft2", num(-1e9, 1e9, "slug ft^2")),
    ],
};

static AERO_SCHEMA: Schema = Schema {
    fields: &[
        req("span_ft", num(0.0, 1000.0, "ft")),
        req("wing_area_ft2", num(0.0, 1e5, "ft^2")),
        req("cl", num(-2.0, 4.0, "")),
        req("cn_beta_per_rad", num(-5.0, 5.0, "per rad")),
        req("cn_r_per_rad", num(-5.0, 5.0, "per rad")),
        req("cy_beta_per_rad", num(-10.0, 10.0, "per rad")),
        req("cy_r_per_rad", num(-10.0, 10.0, "per rad")),
        req("chord_ft", num(0.0, 200.0, "ft")),
        req("cl_alpha_per_rad", num(0.0, 10.0, "per rad")),
        req("cd0", num(0.0, 1.0, "")),
        req("cd_k", num(0.0, 1.0, "")),
        req("cm0", num(-1.0, 1.0, "")),
        req("cm_alpha_per_rad", num(-10.0, 10.0, "per rad")),
        req("cm_q_per_rad", num(-100.0, 0.0, "per rad")),
        req("cm_de_per_rad", num(-10.0, 10.0, "per rad")),
        req("croll_beta_per_rad", num(-5.0, 5.0, "per rad")),
        req("croll_p_per_rad", num(-5.0, 0.0, "per rad")),
        req("croll_r_per_rad", num(-5.0, 5.0, "per rad")),
        req("croll_da_per_rad", num(-5.0, 5.0, "per rad")),
        req("cn_p_per_rad", num(-5.0, 5.0, "per rad")),
        req("cn_da_per_rad", num(-5.0, 5.0, "per rad")),
        req("cn_dr_per_rad", num(-5.0, 5.0, "per rad")),
        req("cy_dr_per_rad", num(-5.0, 5.0, "per rad")),
        opt(
            "side_parts",
            Kind::TableArray {
                schema: &SIDE_PART_SCHEMA,
                min_len: 0,
                max_len: MAX_SIDE_PARTS,
            },
        ),
    ],
};

static CONTROLS_SCHEMA: Schema = Schema {
    fields: &[
        req("rudder_max_deg", num(0.0, 60.0, "deg")),
        req("aileron_max_deg", num(0.0, 60.0, "deg")),
        req("elevator_max_deg", num(0.0, 60.0, "deg")),
    ],
};

/// Schema of a whole `tire_model = "paper"` aircraft file.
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
    ],
};

/// The schema of a raw aircraft table, picked by its `tire_model`; a missing or unknown
/// `tire_model`, and a key of the other law, are refused with the file and key named.
pub fn schema_of(path: &Path, table: &toml::Table) -> Result<&'static Schema, ConfigError> {
    let law = match table.get("tire_model") {
        None => {
            return Err(ConfigError::key(
                path,
                "tire_model",
                "missing; must be one of paper, jsbsim (the paper's tire law, or JSBSim's FGLGear contact)",
            ));
        }
        Some(toml::Value::String(s)) if s == "paper" => TireLaw::Paper,
        Some(toml::Value::String(s)) if s == "jsbsim" => TireLaw::Jsbsim,
        Some(other) => {
            return Err(ConfigError::key(
                path,
                "tire_model",
                format!("must be one of paper, jsbsim, got {other}"),
            ));
        }
    };
    let (schema, foreign): (&'static Schema, &[&str]) = match law {
        TireLaw::Paper => (&AIRCRAFT_SCHEMA, JSBSIM_ONLY_GEAR_KEYS),
        TireLaw::Jsbsim => {
            if table.contains_key("tire_signs") {
                return Err(ConfigError::key(
                    path,
                    "tire_signs",
                    "not allowed with tire_model = \"jsbsim\" (JSBSim's tire has no aligning moment and no camber thrust)",
                ));
            }
            (&JSBSIM_AIRCRAFT_SCHEMA, PAPER_ONLY_GEAR_KEYS)
        }
    };
    if let Some(toml::Value::Array(units)) = table.get("gear") {
        for (i, unit) in units.iter().enumerate() {
            let Some(unit) = unit.as_table() else {
                continue;
            };
            if let Some(k) = foreign.iter().find(|k| unit.contains_key(**k)) {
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
    /// JSBSim's contact parameters (`tire_model = "jsbsim"`), which then replace the tire,
    /// strut and brake data above in the plant; those carry the law's linear equivalents
    /// (the magic formula's slope as `y_alpha_per_rad`, rolling friction as `mu`, no
    /// aligning moment or camber) for the linear model.
    pub jsbsim: Option<JsbsimContact>,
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
            (GearList::Paper(units), TireLaw::Paper, Some(_)) => units
                .iter()
                .enumerate()
                .map(|(i, g)| check_gear(path, i, g))
                .collect::<Result<Vec<_>, _>>()?,
            (GearList::Jsbsim(units), TireLaw::Jsbsim, None) => units
                .iter()
                .enumerate()
                .map(|(i, g)| check_jsbsim_gear(path, i, g))
                .collect::<Result<Vec<_>, _>>()?,
            (_, TireLaw::Paper, None) => {
                return Err(ConfigError::key(
                    path,
                    "tire_signs",
                    "missing; required with tire_model = \"paper\", must be one of physical, paper_eq5",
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
        aero.crossflow = Crossflow::of(&aero.side_parts);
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
            },
            gear,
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

/// The steering limit of the steerable wheel, rad (0 when no wheel steers).
fn nose_steer_max_rad(gear: &[Gear]) -> f64 {
    gear.iter()
        .find_map(|g| match g.mount {
            Mount::Steerable { max_rad, .. } => Some(max_rad),
            _ => None,
        })
        .unwrap_or(0.0)
}

fn check_gear(path: &Path, i: usize, g: &GearFile) -> Result<Gear, ConfigError> {
    let key = |k: &str| format!("gear[{i}].{k}");
    let field_kind = |k: &str| {
        GEAR_SCHEMA
            .field(k)
            .map(|f: &Field| f.kind.allowed())
            .unwrap_or_default()
    };
    let need = |k: &str, v: Option<f64>| {
        v.ok_or_else(|| {
            ConfigError::key(
                path,
                key(k),
                format!(
                    "missing; required for kind = \"{}\", must be {}",
                    kind_name(g.kind),
                    field_kind(k)
                ),
            )
        })
    };
    let forbid = |k: &str, present: bool| {
        if present {
            Err(ConfigError::key(
                path,
                key(k),
                format!("not allowed for kind = \"{}\"", kind_name(g.kind)),
            ))
        } else {
            Ok(())
        }
    };
    if matches!(g.kind, GearKind::Castering | GearKind::Skid) {
        forbid("brake_mu_max", g.brake_mu_max.is_some())?;
    }
    let anti_skid = match (g.brake_mu_max, g.anti_skid) {
        (Some(_), Some(a)) => a,
        (Some(_), None) => {
            return Err(ConfigError::key(
                path,
                key("anti_skid"),
                "missing; required with brake_mu_max, must be true or false (whether the brake has anti-skid)",
            ));
        }
        (None, Some(_)) => {
            return Err(ConfigError::key(
                path,
                key("anti_skid"),
                "not allowed without brake_mu_max (an unbraked unit)",
            ));
        }
        (None, None) => false,
    };
    if g.kind != GearKind::Castering {
        forbid("lockable", g.lockable.is_some())?;
    }
    let caster_keys = [
        ("caster_omega_rad_per_s", g.caster_omega_rad_per_s),
        ("caster_zeta", g.caster_zeta),
        ("caster_stop_deg", g.caster_stop_deg),
    ];
    let steer_keys = [
        ("steer_max_deg", g.steer_max_deg),
        ("steer_deg_per_rudder_deg", g.steer_deg_per_rudder_deg),
    ];
    let forbid_all = |keys: &[(&str, Option<f64>)]| -> Result<(), ConfigError> {
        keys.iter().try_for_each(|(k, v)| forbid(k, v.is_some()))
    };
    let mount = match g.kind {
        GearKind::Castering => {
            forbid_all(&steer_keys)?;
            Mount::Castering(Caster {
                omega_rad_per_s: need("caster_omega_rad_per_s", g.caster_omega_rad_per_s)?,
                zeta: need("caster_zeta", g.caster_zeta)?,
                stop_rad: need("caster_stop_deg", g.caster_stop_deg)?.to_radians(),
                lockable: g.lockable.unwrap_or(false),
            })
        }
        GearKind::Steerable => {
            forbid_all(&caster_keys)?;
            Mount::Steerable {
                max_rad: need("steer_max_deg", g.steer_max_deg)?.to_radians(),
                // deg per deg is rad per rad.
                rad_per_rudder_rad: need("steer_deg_per_rudder_deg", g.steer_deg_per_rudder_deg)?,
            }
        }
        GearKind::Fixed | GearKind::Skid => {
            forbid_all(&caster_keys)?;
            forbid_all(&steer_keys)?;
            if g.kind == GearKind::Fixed {
                Mount::Fixed
            } else {
                Mount::Skid
            }
        }
    };
    Ok(Gear {
        name: g.name.clone(),
        role: g.role,
        mount,
        xn_ft: g.xn_ft,
        yn_ft: g.yn_ft,
        zn_ft: g.zn_ft,
        y_alpha_per_rad: g.y_alpha_per_rad,
        alpha_max_rad: g.alpha_max_deg.to_radians(),
        mu: g.mu,
        n_alpha_ft_per_rad: g.n_alpha_ft_per_rad,
        y_gamma_per_rad: g.y_gamma_per_rad,
        strut_stiffness_lbf_per_ft: g.strut_stiffness_lbf_per_ft,
        strut_damping_lbf_s_per_ft: g.strut_damping_lbf_s_per_ft,
        brake_mu_max: g.brake_mu_max.unwrap_or(0.0),
        anti_skid,
        jsbsim: None,
    })
}

/// Checks one `tire_model = "jsbsim"` unit (the keys that depend on each other: one damping
/// law per direction, steering keys for a steerable unit only, friction ordering) and builds
/// it, with the law's linear equivalents in the paper fields.
fn check_jsbsim_gear(path: &Path, i: usize, g: &JsbsimGearFile) -> Result<Gear, ConfigError> {
    let key = |k: &str| format!("gear[{i}].{k}");
    let kind = kind_name(g.kind);
    let one_of = |lin: (&str, Option<f64>), sq: (&str, Option<f64>)| match (lin.1, sq.1) {
        (Some(b), None) => Ok(Damping {
            law: DampingLaw::Linear,
            coeff: b,
        }),
        (None, Some(b)) => Ok(Damping {
            law: DampingLaw::Square,
            coeff: b,
        }),
        (Some(_), Some(_)) => Err(ConfigError::key(
            path,
            key(sq.0),
            format!(
                "not allowed together with {}: give exactly one damping law",
                lin.0
            ),
        )),
        (None, None) => Err(ConfigError::key(
            path,
            key(lin.0),
            format!(
                "missing; exactly one of {} (linear, lbf s/ft) or {} (square law, lbf s^2/ft^2) is required, each a finite number in [0, 1000000000]",
                lin.0, sq.0
            ),
        )),
    };
    let damping = one_of(
        ("strut_damping_lbf_s_per_ft", g.strut_damping_lbf_s_per_ft),
        (
            "strut_damping_lbf_s2_per_ft2",
            g.strut_damping_lbf_s2_per_ft2,
        ),
    )?;
    let rebound = one_of(
        (
            "strut_rebound_damping_lbf_s_per_ft",
            g.strut_rebound_damping_lbf_s_per_ft,
        ),
        (
            "strut_rebound_damping_lbf_s2_per_ft2",
            g.strut_rebound_damping_lbf_s2_per_ft2,
        ),
    )?;
    for (k, v) in [
        ("rolling_friction", g.rolling_friction),
        ("dynamic_friction", g.dynamic_friction),
    ] {
        if v > g.static_friction {
            return Err(ConfigError::key(
                path,
                key(k),
                format!(
                    "must be at most static_friction ({}), got {v}",
                    g.static_friction
                ),
            ));
        }
    }
    let mount = if g.kind == GearKind::Steerable {
        let max_deg = g.steer_max_deg.ok_or_else(|| {
            ConfigError::key(
                path,
                key("steer_max_deg"),
                "missing; required for kind = \"steerable\", must be a finite number in (0, 360) deg (exclusive)",
            )
        })?;
        if max_deg <= 0.0 || max_deg >= 360.0 {
            return Err(ConfigError::key(
                path,
                key("steer_max_deg"),
                format!(
                    "must be a finite number in (0, 360) deg (exclusive: 0 is kind = \"fixed\", 360 kind = \"castering\"), got {max_deg}"
                ),
            ));
        }
        let per_rudder = g.steer_deg_per_rudder_deg.ok_or_else(|| {
            ConfigError::key(
                path,
                key("steer_deg_per_rudder_deg"),
                "missing; required for kind = \"steerable\", must be a finite number in [0, 10] deg per deg",
            )
        })?;
        Mount::Steerable {
            max_rad: max_deg.to_radians(),
            rad_per_rudder_rad: per_rudder,
        }
    } else {
        for (k, present) in [
            ("steer_max_deg", g.steer_max_deg.is_some()),
            (
                "steer_deg_per_rudder_deg",
                g.steer_deg_per_rudder_deg.is_some(),
            ),
        ] {
            if present {
                return Err(ConfigError::key(
                    path,
                    key(k),
                    format!("not allowed for kind = \"{kind}\" with tire_model = \"jsbsim\""),
                ));
            }
        }
        match g.kind {
            GearKind::Fixed => Mount::Fixed,
            GearKind::Castering => Mount::Aligned,
            _ => Mount::Skid,
        }
    };
    let contact_type = if g.kind == GearKind::Skid {
        ContactType::Structure
    } else {
        ContactType::Bogey
    };
    let braked = g.brake_group != BrakeGroup::None && contact_type == ContactType::Bogey;
    Ok(Gear {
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
        mu: if contact_type == ContactType::Structure {
            g.dynamic_friction
        } else {
            g.rolling_friction
        },
        n_alpha_ft_per_rad: 0.0,
        y_gamma_per_rad: 0.0,
        strut_stiffness_lbf_per_ft: g.strut_stiffness_lbf_per_ft,
        strut_damping_lbf_s_per_ft: match damping.law {
            DampingLaw::Linear => damping.coeff,
            DampingLaw::Square => 0.0,
        },
        // Full brake adds static - rolling (FGLGear.cpp:593), with anti-skid (:582).
        brake_mu_max: if braked {
            g.static_friction - g.rolling_friction
        } else {
            0.0
        },
        anti_skid: braked,
        jsbsim: Some(JsbsimContact {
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
        }),
    })
}

fn kind_name(k: GearKind) -> &'static str {
    match k {
        GearKind::Fixed => "fixed",
        GearKind::Castering => "castering",
        GearKind::Steerable => "steerable",
        GearKind::Skid => "skid",
    }
}
