//! The gear of the paper's tire law (`tire_model = "paper"`) and of the brush law
//! (`"brush"`), which adds the spinning wheel's keys: a unit as written, its schema (one
//! declaration per key, [`file_table!`]), and the checks of the keys its kind and its law
//! need. A file carries both laws' brake keys when it is to run under either (`--set
//! aircraft.tire_model=...`): each law reads its own and checks the other's ranges only.

use std::path::Path;

use crate::config::{ConfigError, Kind, num};

use super::schema::{
    DAMPING_LBF_S_PER_FT, DEPTH_FT, FRICTION, KIND, NAME, PEDAL_DEG_PER_DEG, ROLE,
    SPRING_LBF_PER_FT, STATION_FT, UnitKeys,
};
use super::table::file_table;
use super::{Caster, Gear, GearKind, GearRole, Mount, TireLaw};
use crate::wheel::{AntiSkid, Brake, Wheel};

file_table! {
    /// One wheel or skid as written in the file (angles in degrees).
    pub struct GearFile;
    /// Schema of one `[[gear]]` entry.
    pub static GEAR_SCHEMA;
    {
        /// A short name for reports (`main`, `nose`, `tail`, ...).
        pub name: String = NAME,
        /// Where the unit sits (main, nose, tail, wingtip).
        pub role: GearRole = ROLE,
        /// How the wheel is held in yaw.
        pub kind: GearKind = KIND,
        /// Contact point ahead of the c.g., ft (paper XN).
        pub xn_ft: f64 = STATION_FT,
        /// Contact point right of the c.g., ft (paper YN).
        pub yn_ft: f64 = STATION_FT,
        /// Contact point below the c.g. with the strut extended, ft (paper ZN).
        pub zn_ft: f64 = DEPTH_FT,
        /// Side-force slope d(Fy/Fz)/d(alpha), per rad (paper y_alpha).
        pub y_alpha_per_rad: f64 = num(0.0, 50.0, "per rad"),
        /// Slip angle at which the side force stops growing, deg (paper: 10).
        pub alpha_max_deg: f64 = num(0.1, 90.0, "deg"),
        /// Rolling (or, for a skid, sliding) friction ratio -Fx/Fz (paper mu).
        pub mu: f64 = FRICTION,
        /// Self-aligning torque slope -d(Mz/Fz)/d(alpha), ft per rad (paper n_alpha).
        pub n_alpha_ft_per_rad: f64 = num(-10.0, 10.0, "ft per rad"),
        /// Camber-thrust slope d(Fy/Fz)/d(gamma), per rad (paper y_gamma).
        pub y_gamma_per_rad: f64 = num(-10.0, 10.0, "per rad"),
        /// Strut spring rate, lbf/ft.
        pub strut_stiffness_lbf_per_ft: f64 = SPRING_LBF_PER_FT,
        /// Strut damping, lbf s/ft.
        pub strut_damping_lbf_s_per_ft: f64 = DAMPING_LBF_S_PER_FT,
        /// Castering natural frequency, rad/s (castering wheels only).
        pub caster_omega_rad_per_s: Option<f64> = num(0.1, 1000.0, "rad/s"),
        /// Castering damping ratio (castering wheels only).
        pub caster_zeta: Option<f64> = num(0.0, 10.0, ""),
        /// Castering stop, +/- deg (castering wheels only).
        pub caster_stop_deg: Option<f64> = num(0.0, 180.0, "deg"),
        /// Steering limit, +/- deg (steerable wheels only): the wheel never turns farther,
        /// whatever the tiller and the pedals ask.
        pub steer_max_deg: Option<f64> = num(0.0, 90.0, "deg"),
        /// Pedal interconnect, deg of wheel per deg of rudder (steerable wheels only): a right
        /// pedal (negative rudder) steers the wheel right (positive steer); 0 for a tiller-only
        /// wheel.
        pub steer_deg_per_rudder_deg: Option<f64> = PEDAL_DEG_PER_DEG,
        /// Whether the pilot can lock the wheel straight (castering wheels only; absent is
        /// false).
        pub lockable: Option<bool> = Kind::Bool,
        /// Extra friction ratio at full brake (braked fixed or steerable wheels only).
        pub brake_mu_max: Option<f64> = FRICTION,
        /// Whether the brake has anti-skid (required with a brake, not allowed without):
        /// without it a brake asking more than the runway gives locks the wheel.
        pub anti_skid: Option<bool> = Kind::Bool,
        /// Rolling radius, ft (brush law, rolling units).
        pub wheel_radius_ft: Option<f64> = num(0.05, 10.0, "ft"),
        /// Polar moment of inertia of wheel, tire and rotating brake parts, slug ft^2 (brush
        /// law, rolling units).
        pub wheel_inertia_slug_ft2: Option<f64> = num(1e-6, 1e4, "slug ft^2"),
        /// Lateral relaxation length, ft (brush law, rolling units).
        pub relaxation_length_ft: Option<f64> = num(0.01, 20.0, "ft"),
        /// Longitudinal relaxation length, ft (brush law, rolling units).
        pub relaxation_length_long_ft: Option<f64> = num(0.01, 20.0, "ft"),
        /// Longitudinal slip stiffness per unit load, d(Fx/Fz)/dS at zero slip (brush law,
        /// rolling units).
        pub slip_stiffness: Option<f64> = num(0.1, 200.0, "per unit slip"),
        /// Brake torque at full pedal, lbf ft (brush law, braked fixed or steerable wheels).
        pub brake_torque_max_lbf_ft: Option<f64> = num(0.01, 1e7, "lbf ft"),
        /// Brake actuator time constant, s (brush law, required with a brake torque).
        pub brake_time_constant_s: Option<f64> = num(0.001, 5.0, "s"),
        /// Largest slip ratio the anti-skid lets a wheel reach (brush law, required with
        /// `anti_skid = true`).
        pub anti_skid_slip_max: Option<f64> = num(0.01, 0.5, ""),
    }
}

/// The castering keys, in the order they are checked.
const CASTER_KEYS: [&str; 3] = ["caster_omega_rad_per_s", "caster_zeta", "caster_stop_deg"];
/// The steering keys, in the order they are checked.
const STEER_KEYS: [&str; 2] = ["steer_max_deg", "steer_deg_per_rudder_deg"];
/// The spinning wheel's keys, required on a rolling unit under the brush law.
const WHEEL_KEYS: [&str; 5] = [
    "wheel_radius_ft",
    "wheel_inertia_slug_ft2",
    "relaxation_length_ft",
    "relaxation_length_long_ft",
    "slip_stiffness",
];
/// The brush law's brake keys.
const BRAKE_KEYS: [&str; 3] = [
    "brake_torque_max_lbf_ft",
    "brake_time_constant_s",
    "anti_skid_slip_max",
];

impl GearFile {
    fn caster_values(&self) -> [Option<f64>; 3] {
        [
            self.caster_omega_rad_per_s,
            self.caster_zeta,
            self.caster_stop_deg,
        ]
    }

    fn steer_values(&self) -> [Option<f64>; 2] {
        [self.steer_max_deg, self.steer_deg_per_rudder_deg]
    }

    fn wheel_values(&self) -> [Option<f64>; 5] {
        [
            self.wheel_radius_ft,
            self.wheel_inertia_slug_ft2,
            self.relaxation_length_ft,
            self.relaxation_length_long_ft,
            self.slip_stiffness,
        ]
    }

    fn brake_values(&self) -> [Option<f64>; 3] {
        [
            self.brake_torque_max_lbf_ft,
            self.brake_time_constant_s,
            self.anti_skid_slip_max,
        ]
    }
}

/// Checks one `tire_model = "paper"` or `"brush"` unit (the keys its kind and law need or
/// forbid: brake, lock, castering, steering and wheel keys) and builds it (radians inside).
pub(super) fn check_gear(
    path: &Path,
    i: usize,
    g: &GearFile,
    law: TireLaw,
) -> Result<Gear, ConfigError> {
    let at = UnitKeys {
        path,
        index: i,
        kind: g.kind,
        schema: &GEAR_SCHEMA,
    };
    let (anti_skid, wheel) = if law == TireLaw::Brush {
        let wheel = check_wheel(&at, g)?;
        (
            wheel
                .and_then(|w| w.brake)
                .is_some_and(|b| b.anti_skid.is_some()),
            wheel,
        )
    } else {
        (check_brake(&at, g)?, None)
    };
    if g.kind != GearKind::Castering {
        forbid(&at, "lockable", g.lockable.is_some())?;
    }
    let mount = check_mount(&at, g)?;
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
        wheel,
        jsbsim: None,
    })
}

/// The spinning wheel of a brush-law unit: every wheel key on a rolling unit (none on a skid),
/// a positive cornering stiffness, and the brake's keys on a braked unit (none on a castering
/// wheel), its anti-skid's target with `anti_skid = true`.
fn check_wheel(at: &UnitKeys, g: &GearFile) -> Result<Option<Wheel>, ConfigError> {
    if g.kind == GearKind::Skid {
        forbid_all(at, WHEEL_KEYS, g.wheel_values())?;
        forbid_all(at, BRAKE_KEYS, g.brake_values())?;
        forbid(at, "anti_skid", g.anti_skid.is_some())?;
        return Ok(None);
    }
    let need = |k: &str, v: Option<f64>| {
        v.ok_or_else(|| {
            at.error(
                k,
                format!(
                    "missing; required on a rolling unit with tire_model = \"brush\", must be in {}",
                    at.range(k)
                ),
            )
        })
    };
    let [radius, inertia, sigma_y, sigma_x, c_x] = WHEEL_KEYS;
    if g.y_alpha_per_rad <= 0.0 {
        return Err(at.error(
            "y_alpha_per_rad",
            format!(
                "{} is not positive; a rolling unit with tire_model = \"brush\" needs a cornering stiffness in (0, 50]",
                g.y_alpha_per_rad
            ),
        ));
    }
    let [torque, tau, target] = BRAKE_KEYS;
    let brake = match g.brake_torque_max_lbf_ft {
        None => {
            if g.brake_mu_max.is_some() || g.brake_time_constant_s.is_some() {
                return Err(at.error(
                    torque,
                    format!(
                        "missing; a braked unit (it has brake_mu_max or brake_time_constant_s) needs with tire_model = \"brush\" its torque at full pedal in {}",
                        at.range(torque)
                    ),
                ));
            }
            for (k, present) in [
                (target, g.anti_skid_slip_max.is_some()),
                ("anti_skid", g.anti_skid.is_some()),
            ] {
                if present {
                    return Err(at.error(
                        k,
                        "not allowed without brake_torque_max_lbf_ft (an unbraked unit)",
                    ));
                }
            }
            None
        }
        Some(t) => {
            if g.kind == GearKind::Castering {
                return Err(at.error(torque, "not allowed for kind = \"castering\""));
            }
            let anti_skid = g.anti_skid.ok_or_else(|| {
                at.error(
                    "anti_skid",
                    "missing; required with brake_torque_max_lbf_ft, must be true or false (whether the brake has anti-skid)",
                )
            })?;
            let anti_skid = if anti_skid {
                Some(AntiSkid {
                    slip_max: need(target, g.anti_skid_slip_max)?,
                })
            } else {
                forbid(at, target, g.anti_skid_slip_max.is_some())?;
                None
            };
            Some(Brake {
                torque_max_lbf_ft: t,
                time_constant_s: need(tau, g.brake_time_constant_s)?,
                anti_skid,
            })
        }
    };
    Ok(Some(Wheel {
        radius_ft: need(radius, g.wheel_radius_ft)?,
        inertia_slug_ft2: need(inertia, g.wheel_inertia_slug_ft2)?,
        relaxation_length_ft: need(sigma_y, g.relaxation_length_ft)?,
        relaxation_length_long_ft: need(sigma_x, g.relaxation_length_long_ft)?,
        slip_stiffness: need(c_x, g.slip_stiffness)?,
        brake,
    }))
}

/// A key the unit's kind does not allow, refused when present.
fn forbid(at: &UnitKeys, k: &str, present: bool) -> Result<(), ConfigError> {
    if present {
        Err(at.error(k, format!("not allowed for kind = \"{}\"", at.kind.name())))
    } else {
        Ok(())
    }
}

/// Every key of `keys` whose value is present, refused.
fn forbid_all<const N: usize>(
    at: &UnitKeys,
    keys: [&str; N],
    values: [Option<f64>; N],
) -> Result<(), ConfigError> {
    keys.iter()
        .zip(values)
        .try_for_each(|(k, v)| forbid(at, k, v.is_some()))
}

/// The brake: none on a castering wheel or a skid, and a braked unit says whether it has
/// anti-skid (an unbraked one may not). Returns whether it has.
fn check_brake(at: &UnitKeys, g: &GearFile) -> Result<bool, ConfigError> {
    if matches!(g.kind, GearKind::Castering | GearKind::Skid) {
        forbid(at, "brake_mu_max", g.brake_mu_max.is_some())?;
    }
    match (g.brake_mu_max, g.anti_skid) {
        (Some(_), Some(a)) => Ok(a),
        (Some(_), None) => Err(at.error(
            "anti_skid",
            "missing; required with brake_mu_max, must be true or false (whether the brake has anti-skid)",
        )),
        (None, Some(_)) => Err(at.error(
            "anti_skid",
            "not allowed without brake_mu_max (an unbraked unit)",
        )),
        (None, None) => Ok(false),
    }
}

/// How the unit is held in yaw: the castering keys for a castering wheel only, the steering
/// keys for a steerable one only.
fn check_mount(at: &UnitKeys, g: &GearFile) -> Result<Mount, ConfigError> {
    match g.kind {
        GearKind::Castering => {
            forbid_all(at, STEER_KEYS, g.steer_values())?;
            let [omega, zeta, stop] = CASTER_KEYS;
            Ok(Mount::Castering(Caster {
                omega_rad_per_s: at.need(omega, g.caster_omega_rad_per_s)?,
                zeta: at.need(zeta, g.caster_zeta)?,
                stop_rad: at.need(stop, g.caster_stop_deg)?.to_radians(),
                lockable: g.lockable.unwrap_or(false),
            }))
        }
        GearKind::Steerable => {
            forbid_all(at, CASTER_KEYS, g.caster_values())?;
            let [max, per_rudder] = STEER_KEYS;
            Ok(Mount::Steerable {
                max_rad: at.need(max, g.steer_max_deg)?.to_radians(),
                // deg per deg is rad per rad.
                rad_per_rudder_rad: at.need(per_rudder, g.steer_deg_per_rudder_deg)?,
            })
        }
        GearKind::Fixed | GearKind::Skid => {
            forbid_all(at, CASTER_KEYS, g.caster_values())?;
            forbid_all(at, STEER_KEYS, g.steer_values())?;
            Ok(if g.kind == GearKind::Fixed {
                Mount::Fixed
            } else {
                Mount::Skid
            })
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_kind_dependent_keys_are_optional_keys_of_the_schema() {
        for k in CASTER_KEYS.iter().chain(&STEER_KEYS) {
            let f = GEAR_SCHEMA
                .field(k)
                .unwrap_or_else(|| panic!("{k} not in the schema"));
            assert!(!f.required, "{k}");
        }
    }
}
