//! Aerodynamic forces and moments from stability derivatives about the relative wind.

use glam::DVec3;

use crate::aircraft::Aircraft;
use crate::controls::Controls;
use crate::units::RHO_SL_SLUG_PER_FT3;

/// Airspeed below which aerodynamic forces are taken as zero, ft/s.
pub const MIN_AIRSPEED_FPS: f64 = 1.0;

/// Angle-of-attack range of the linear lift model, rad (+/- 20 deg): beyond it the
/// lift coefficient is held, a crude stall that keeps a ground-looping model finite.
pub const ALPHA_LIMIT_RAD: f64 = 0.349_065_850_398_865_9;

/// Aerodynamic force and moment in body axes.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct AeroLoads {
    /// Force, lbf, body axes.
    pub force_lbf: DVec3,
    /// Moment about the c.g., ft lbf, body axes.
    pub moment_ft_lbf: DVec3,
}

/// Aerodynamic loads for air velocity `v_air` (body axes, ft/s: body velocity minus
/// wind) and body rates `omega` (rad/s).
pub fn loads(ac: &Aircraft, v_air: DVec3, omega: DVec3, c: &Controls) -> AeroLoads {
    let speed = v_air.length();
    if speed < MIN_AIRSPEED_FPS || ac.aero.wing_area_ft2 == 0.0 {
        return AeroLoads::default();
    }
    let a = &ac.aero;
    let alpha = v_air
        .z
        .atan2(v_air.x)
        .clamp(-ALPHA_LIMIT_RAD, ALPHA_LIMIT_RAD);
    let beta = (v_air.y / speed).clamp(-1.0, 1.0).asin();
    let qbar = 0.5 * RHO_SL_SLUG_PER_FT3 * speed * speed;
    let (s, b, cbar) = (ac.aero.wing_area_ft2, ac.aero.span_ft, a.chord_ft);
    let (ph, qh, rh) = (
        omega.x * b / (2.0 * speed),
        omega.y * cbar / (2.0 * speed),
        omega.z * b / (2.0 * speed),
    );
    let cl = a.cl + a.cl_alpha_per_rad * alpha;
    let cd = a.cd0 + a.cd_k * cl * cl;
    let cy = a.cy_beta_per_rad * beta + a.cy_r_per_rad * rh + a.cy_dr_per_rad * c.rudder_rad;
    let croll = a.croll_beta_per_rad * beta
        + a.croll_p_per_rad * ph
        + a.croll_r_per_rad * rh
        + a.croll_da_per_rad * c.aileron_rad;
    let cm =
        a.cm0 + a.cm_alpha_per_rad * alpha + a.cm_q_per_rad * qh + a.cm_de_per_rad * c.elevator_rad;
    let cn = a.cn_beta_per_rad * beta
        + a.cn_r_per_rad * rh
        + a.cn_p_per_rad * ph
        + a.cn_da_per_rad * c.aileron_rad
        + a.cn_dr_per_rad * c.rudder_rad;
    let qs = qbar * s;
    // Drag along the relative wind, lift normal to it in the plane of symmetry.
    let v_hat = v_air / speed;
    let lift_dir = DVec3::new(alpha.sin(), 0.0, -alpha.cos());
    let force = -qs * cd * v_hat + qs * cl * lift_dir + DVec3::new(0.0, qs * cy, 0.0);
    AeroLoads {
        force_lbf: force,
        moment_ft_lbf: DVec3::new(qs * b * croll, qs * cbar * cm, qs * b * cn),
    }
}
