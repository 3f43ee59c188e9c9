//! The law-independent tables of an aircraft file as written (units in the key names, angles
//! in degrees), each struct and its schema declared once by [`file_table!`]; the whole file
//! ([`AircraftFile`]) with the gear list of either law.

use serde::Deserialize;

use crate::config::{Kind, num};
use crate::tire::TireSigns;

use super::TireLaw;
use super::aero_tables::{
    ALPHA_SCHEMA, AeroTableError, AlphaTable, SIDESLIP_SCHEMA, SideslipTable,
};
use super::jsbsim::JsbsimGearFile;
use super::paper::GearFile;
use super::systems::{AutobrakeFile, EngineFile, SpoilersFile};
use super::table::file_table;

/// The gear list of a file, of either law (the schema has already picked which).
#[derive(Debug, Clone, PartialEq, Deserialize, serde::Serialize)]
#[serde(untagged)]
pub enum GearList {
    /// `tire_model = "paper"` units.
    Paper(Vec<GearFile>),
    /// `tire_model = "jsbsim"` units.
    Jsbsim(Vec<JsbsimGearFile>),
}

file_table! {
    /// The wing and the aerodynamic derivatives (Table 1 and the 6-DOF extras), per rad;
    /// rates are made dimensionless by b/2V (roll, yaw) or c/2V (pitch).
    pub struct Aero;
    /// Schema of the `[aero]` table.
    pub(super) static AERO_SCHEMA;
    {
        /// Wing span, ft (b_w).
        pub span_ft: f64 = num(0.0, 1000.0, "ft"),
        /// Wing area, ft^2 (S_w).
        pub wing_area_ft2: f64 = num(0.0, 1e5, "ft^2"),
        /// Lift coefficient in the rollout attitude (C_L).
        pub cl: f64 = num(-2.0, 4.0, ""),
        /// Yawing moment due to sideslip, per rad (C_n_beta).
        pub cn_beta_per_rad: f64 = num(-5.0, 5.0, "per rad"),
        /// Yawing moment due to yaw rate, per rad (C_n_r, rate made dimensionless by b/2U).
        pub cn_r_per_rad: f64 = num(-5.0, 5.0, "per rad"),
        /// Side force due to sideslip, per rad (C_y_beta).
        pub cy_beta_per_rad: f64 = num(-10.0, 10.0, "per rad"),
        /// Side force due to yaw rate, per rad (C_y_r, rate made dimensionless by b/2U).
        pub cy_r_per_rad: f64 = num(-10.0, 10.0, "per rad"),
        /// Mean aerodynamic chord, ft.
        pub chord_ft: f64 = num(0.0, 200.0, "ft"),
        /// Lift-curve slope, per rad of body angle of attack (negative where the attitude is
        /// past the stall, as the p51d's three-point attitude is).
        pub cl_alpha_per_rad: f64 = num(-10.0, 10.0, "per rad"),
        /// Drag coefficient at zero lift.
        pub cd0: f64 = num(0.0, 1.0, ""),
        /// Induced-drag factor k in `CD = cd0 + k CL^2`.
        pub cd_k: f64 = num(0.0, 1.0, ""),
        /// Pitching moment at zero angle of attack and elevator (up to 2 either way: the
        /// Boeing 314's 1.28 on its beaching gear is JSBSim's hull-in-water moments acting on
        /// the runway).
        pub cm0: f64 = num(-2.0, 2.0, ""),
        /// Pitching moment due to angle of attack, per rad.
        pub cm_alpha_per_rad: f64 = num(-10.0, 10.0, "per rad"),
        /// Pitch damping, per rad (pitch rate made dimensionless by c/2V).
        pub cm_q_per_rad: f64 = num(-100.0, 0.0, "per rad"),
        /// Pitching moment due to elevator, per rad (positive elevator is trailing edge down).
        pub cm_de_per_rad: f64 = num(-10.0, 10.0, "per rad"),
        /// Rolling moment due to sideslip, per rad (C_l_beta, dihedral effect).
        pub croll_beta_per_rad: f64 = num(-5.0, 5.0, "per rad"),
        /// Roll damping, per rad (roll rate made dimensionless by b/2V).
        pub croll_p_per_rad: f64 = num(-5.0, 0.0, "per rad"),
        /// Rolling moment due to yaw rate, per rad.
        pub croll_r_per_rad: f64 = num(-5.0, 5.0, "per rad"),
        /// Rolling moment due to aileron, per rad (positive aileron rolls right).
        pub croll_da_per_rad: f64 = num(-5.0, 5.0, "per rad"),
        /// Yawing moment due to roll rate, per rad.
        pub cn_p_per_rad: f64 = num(-5.0, 5.0, "per rad"),
        /// Yawing moment due to aileron (adverse yaw), per rad.
        pub cn_da_per_rad: f64 = num(-5.0, 5.0, "per rad"),
        /// Yawing moment due to rudder, per rad (positive rudder yaws left: trailing edge left).
        pub cn_dr_per_rad: f64 = num(-5.0, 5.0, "per rad"),
        /// Side force due to rudder, per rad.
        pub cy_dr_per_rad: f64 = num(-5.0, 5.0, "per rad"),
        /// Lateral station of the aerodynamic reference point, the point the lift, drag and
        /// side force act at, ft right of the c.g. (absent: on the c.g., the usual case). A
        /// c.g. off the plane of symmetry (JSBSim's c172x: 4.2 in right, from its seats and
        /// tanks) leaves the drag and lift a yawing and rolling moment about it at zero
        /// sideslip, `(y F_z, 0, -y F_x)`, that no derivative holds (`docs/physics.md`,
        /// "The aerodynamic reference point off the c.g.").
        pub ref_yn_ft: Option<f64> = num(-50.0, 50.0, "ft"),
        /// The side view as parts (fuselage sections, fin, nacelles, gear), each with its own
        /// broadside cross-flow drag coefficient (`[[aero.side_parts]]`; absent or empty for a
        /// model with no aerodynamic body). Read through [`Aero::side_parts`]; the loader forms
        /// their sums ([`Aero::crossflow`]) once, so the two cannot disagree.
        #[serde(default)]
        side_parts: Vec<SidePart> = Kind::TableArray {
            schema: &SIDE_PART_SCHEMA,
            min_len: 0,
            max_len: MAX_SIDE_PARTS,
        },
        /// Static coefficients against sideslip (`[aero.sideslip]`; absent: the lifting terms
        /// and no drag rise). Read through [`Aero::sideslip`], set with [`Aero::set_sideslip`].
        #[serde(default, skip_serializing_if = "Option::is_none")]
        sideslip: Option<SideslipTable> = Kind::Table(&SIDESLIP_SCHEMA),
        /// Longitudinal coefficients against body angle of attack (`[aero.alpha]`; absent: the
        /// linear lift and the polar). Read through [`Aero::alpha`], set with [`Aero::set_alpha`].
        #[serde(default, skip_serializing_if = "Option::is_none")]
        alpha: Option<AlphaTable> = Kind::Table(&ALPHA_SCHEMA),
    }
    derived {
        /// The sums of `side_parts` that the aerodynamics reads, formed once at load.
        crossflow: Crossflow,
    }
}

impl Aero {
    /// The side-view parts the cross-flow drag acts on.
    pub fn side_parts(&self) -> &[SidePart] {
        &self.side_parts
    }

    /// Replaces the side-view parts and forms their sums and per-part table again. Not
    /// range-checked: the schema checks the parts of a file ([`SIDE_PART_SCHEMA`]). More than
    /// [`MAX_SIDE_PARTS`] parts are refused and leave the aircraft as it was.
    pub fn set_side_parts(&mut self, parts: Vec<SidePart>) -> Result<(), TooManySideParts> {
        self.crossflow = Crossflow::of(&parts)?;
        self.side_parts = parts;
        Ok(())
    }

    /// The cross-flow sums and per-part table of the side-view parts.
    #[inline]
    pub fn crossflow(&self) -> &Crossflow {
        &self.crossflow
    }

    /// Forms the sums of the parts as read (the loader's step after deserializing, after the
    /// schema has held the list to [`MAX_SIDE_PARTS`]).
    pub(super) fn form_crossflow(&mut self) {
        self.crossflow = Crossflow::of(&self.side_parts)
            .expect("the schema holds aero.side_parts to MAX_SIDE_PARTS entries");
    }

    /// The sideslip table, if any.
    #[inline]
    pub fn sideslip(&self) -> Option<&SideslipTable> {
        self.sideslip.as_ref()
    }

    /// The angle-of-attack table, if any.
    #[inline]
    pub fn alpha(&self) -> Option<&AlphaTable> {
        self.alpha.as_ref()
    }

    /// Checks and sets the sideslip table (`None` removes it). A table that does not hold
    /// together is refused and leaves the aircraft as it was.
    pub fn set_sideslip(&mut self, table: Option<SideslipTable>) -> Result<(), AeroTableError> {
        self.sideslip = table.map(|mut t| t.form().map(|()| t)).transpose()?;
        Ok(())
    }

    /// Checks and sets the angle-of-attack table (`None` removes it). A table that does not
    /// hold together is refused and leaves the aircraft as it was.
    pub fn set_alpha(&mut self, table: Option<AlphaTable>) -> Result<(), AeroTableError> {
        self.alpha = table.map(|mut t| t.form().map(|()| t)).transpose()?;
        Ok(())
    }

    /// Checks the tables as read and forms their curves (the loader's step after the schema).
    pub(super) fn form_tables(&mut self) -> Result<(), AeroTableError> {
        if let Some(t) = &mut self.sideslip {
            t.form()?;
        }
        if let Some(t) = &mut self.alpha {
            t.form()?;
        }
        Ok(())
    }
}

/// The most side-view parts an aircraft file may list.
pub const MAX_SIDE_PARTS: usize = 64;

file_table! {
    /// One part of the side view as written in the file (`[[aero.side_parts]]`).
    pub struct SidePart;
    /// Schema of one `[[aero.side_parts]]` entry: a part needs some area (zero or negative is
    /// refused); a zero coefficient is allowed (the part then adds to the total area only).
    pub static SIDE_PART_SCHEMA;
    {
        /// A short name for reports (`pod`, `fin`, ...).
        pub name: String = Kind::Str { choices: &[] },
        /// Projected side-view area, ft^2.
        pub area_ft2: f64 = num(1e-3, 1e5, "ft^2"),
        /// Centroid of the part's side area ahead of the c.g., ft (negative behind it): where
        /// its cross-flow drag acts.
        pub xn_ft: f64 = num(-500.0, 500.0, "ft"),
        /// Cross-flow drag coefficient of the part with the air broadside (beta = 90 deg), on
        /// its own area: about 1.2 for a cylinder below the critical Reynolds number (Hoerner,
        /// Fluid-Dynamic Drag) times the finite-length factor of the body, about 1.2 for a
        /// low-aspect-ratio flat plate such as a fin.
        pub cd: f64 = num(0.0, 3.0, ""),
    }
}

/// More side-view parts than [`MAX_SIDE_PARTS`] given to [`Aero::set_side_parts`] or
/// [`Crossflow::of`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
#[error("{count} side-view parts: at most {MAX_SIDE_PARTS} are allowed")]
pub struct TooManySideParts {
    /// How many parts were given.
    pub count: usize,
}

/// One side-view part as the aerodynamics reads it (formed by [`Crossflow::of`]).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct CrossflowPart {
    /// Broadside drag area `cd_i A_i`, ft^2.
    pub cd_area_ft2: f64,
    /// Station of the part's centroid ahead of the c.g., ft (`xn_ft`): where its cross-flow is
    /// taken and its drag acts.
    pub xn_ft: f64,
}

/// The side-view parts as the cross-flow drag reads them (formed by [`Crossflow::of`]): their
/// sums, and each part's drag area and station in a table of fixed size, so the step reads
/// them without following the file's list.
///
/// Part `i` sees its own cross-flow `v_i = v + r x_i` and carries the drag
/// `-rho cd_i A_i |v_i| v_i / 2` at its station (`plant::aero::loads`). With no yaw rate every
/// part sees `v`: the resultant is then `-rho sum(cd_i A_i) |v| v / 2` with the moment
/// `sum(cd_i A_i x_i)` times the same factor, so it acts at the cd*A-weighted centroid
/// [`Crossflow::xn_ft`], not at the centroid of the area.
#[derive(Clone, Copy, PartialEq)]
pub struct Crossflow {
    /// Total side-view area `sum(A_i)`, ft^2.
    pub side_area_ft2: f64,
    /// Broadside drag area `sum(cd_i A_i)`, ft^2: the side force is `-qbar` times this with
    /// the air broadside.
    pub cd_area_ft2: f64,
    /// Reference coefficient on the total side area, `sum(cd_i A_i) / sum(A_i)` (0 without
    /// parts).
    pub cd: f64,
    /// Line of action of the cross-flow drag with no yaw rate, ahead of the c.g., ft:
    /// `sum(cd_i A_i x_i) / sum(cd_i A_i)` (0 when no part has drag).
    pub xn_ft: f64,
    /// The parts, the first `len` used, the rest zero.
    parts: [CrossflowPart; MAX_SIDE_PARTS],
    /// How many of `parts` are used.
    len: usize,
}

impl Default for Crossflow {
    fn default() -> Self {
        Crossflow {
            side_area_ft2: 0.0,
            cd_area_ft2: 0.0,
            cd: 0.0,
            xn_ft: 0.0,
            parts: [CrossflowPart::default(); MAX_SIDE_PARTS],
            len: 0,
        }
    }
}

/// The used parts only (the unused tail of the table is always zero).
impl std::fmt::Debug for Crossflow {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Crossflow")
            .field("side_area_ft2", &self.side_area_ft2)
            .field("cd_area_ft2", &self.cd_area_ft2)
            .field("cd", &self.cd)
            .field("xn_ft", &self.xn_ft)
            .field("parts", &self.parts())
            .finish()
    }
}

impl Crossflow {
    /// The sums and the per-part table of `parts`; more than [`MAX_SIDE_PARTS`] are refused.
    pub fn of(parts: &[SidePart]) -> Result<Self, TooManySideParts> {
        if parts.len() > MAX_SIDE_PARTS {
            return Err(TooManySideParts { count: parts.len() });
        }
        let area: f64 = parts.iter().map(|p| p.area_ft2).sum();
        let cd_area: f64 = parts.iter().map(|p| p.cd * p.area_ft2).sum();
        let moment: f64 = parts.iter().map(|p| p.cd * p.area_ft2 * p.xn_ft).sum();
        let mut table = [CrossflowPart::default(); MAX_SIDE_PARTS];
        for (slot, p) in table.iter_mut().zip(parts) {
            *slot = CrossflowPart {
                cd_area_ft2: p.cd * p.area_ft2,
                xn_ft: p.xn_ft,
            };
        }
        Ok(Crossflow {
            side_area_ft2: area,
            cd_area_ft2: cd_area,
            cd: if area > 0.0 { cd_area / area } else { 0.0 },
            xn_ft: if cd_area > 0.0 { moment / cd_area } else { 0.0 },
            parts: table,
            len: parts.len(),
        })
    }

    /// Each part's drag area and station, in the file's order.
    #[inline]
    pub fn parts(&self) -> &[CrossflowPart] {
        &self.parts[..self.len]
    }
}

file_table! {
    /// Control-surface limits as written in the file.
    pub struct ControlsFile;
    /// Schema of the `[controls]` table.
    pub(super) static CONTROLS_SCHEMA;
    {
        /// Rudder limit, +/- deg.
        pub rudder_max_deg: f64 = num(0.0, 60.0, "deg"),
        /// Aileron limit, +/- deg.
        pub aileron_max_deg: f64 = num(0.0, 60.0, "deg"),
        /// Elevator limit, +/- deg.
        pub elevator_max_deg: f64 = num(0.0, 60.0, "deg"),
    }
}

file_table! {
    /// Mass properties.
    pub struct Mass;
    /// Schema of the `[mass]` table.
    pub(super) static MASS_SCHEMA;
    {
        /// Aircraft mass, slug.
        pub mass_slug: f64 = num(1e-3, 1e7, "slug"),
        /// Yaw moment of inertia, slug ft^2 (I_z).
        pub izz_slug_ft2: f64 = num(1e-4, 1e10, "slug ft^2"),
        /// Roll moment of inertia, slug ft^2.
        pub ixx_slug_ft2: f64 = num(1e-4, 1e10, "slug ft^2"),
        /// Pitch moment of inertia, slug ft^2.
        pub iyy_slug_ft2: f64 = num(1e-4, 1e10, "slug ft^2"),
        /// Product of inertia I_xz, slug ft^2.
        pub ixz_slug_ft2: f64 = num(-1e9, 1e9, "slug ft^2"),
    }
}

/// A whole aircraft file. Its keys depend on the law (`tire_signs` only with
/// `tire_model = "paper"`, the gear of that law), so it has one schema per law
/// ([`super::AIRCRAFT_SCHEMA`], [`super::JSBSIM_AIRCRAFT_SCHEMA`]).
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
    /// The engines (`[[engines]]`; none when absent).
    #[serde(default)]
    pub engines: Vec<EngineFile>,
    /// The ground spoilers (`[spoilers]`; none when absent).
    pub spoilers: Option<SpoilersFile>,
    /// The autobrake (`[autobrake]`; none when absent).
    pub autobrake: Option<AutobrakeFile>,
}
