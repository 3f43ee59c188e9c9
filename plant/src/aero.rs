//! Aerodynamic forces and moments: stability derivatives about the relative wind, with the
//! sideslip terms written so that they stay bounded and physical over the full circle.
//!
//! The swerve and ground-loop cases reach 45 to 180 deg of sideslip at low airspeed, where
//! terms linear in `beta = asin(v/V)` (peaking at `pi/2 C_beta` broadside) overstate the side
//! force and the weathervaning. Here each static sideslip term is the sum of
//!
//! - a lifting-surface term `C_beta sin(beta) |cos(beta)|` (fin and dihedralled wing in
//!   attached flow: the normal force of a thin surface opposes the cross-flow whichever edge
//!   leads, and vanishes broadside), whose slope at zero is the linear derivative, and
//! - a viscous cross-flow term `-sum(cd_i A_i) sin(beta) |sin(beta)|` over the side-view
//!   parts, each part's at its own station, so the sum acts at their cd*A-weighted centroid
//!   (Allen and Perkins, NACA Report 1048, 1951; the same potential-plus-`sin^2` form as
//!   Jorgensen, NASA TR R-474, 1977, and Polhamus, NASA TN D-3767, 1966), which is the whole
//!   side force broadside and has zero slope at zero.
//!
//! That is the static form. In the loads each part sees its own cross-flow, the side
//! velocity of its station `v_i = v + r x_i`, and carries `-rho cd_i A_i |v_i| v_i / 2` there,
//! so a yaw rate is damped by the parts ahead of and behind the c.g. (quadratic in `r`, zero
//! slope at zero, so the linear derivatives are unchanged). The parts have no height, so the
//! roll rate does not enter and they give no rolling moment.
//!
//! Both are odd in `beta`, continuous through +/-90 and +/-180 deg, and depend on `beta`
//! only through `sin(beta) = v/V`, so a tail-first airframe sees the mirror image of the
//! forward one: with the side area behind the c.g. the yawing moment turns the nose into the
//! wind everywhere except at exactly 180 deg, which is an unstable equilibrium.
//!
//! Lift, drag and pitching moment use the dynamic pressure of the velocity in the plane of
//! symmetry, `rho (u^2 + w^2) / 2`, and drag acts along that velocity, so a wing in pure
//! cross-flow lifts nothing and the side force is not counted twice (once as the side
//! component of drag, once as cross-flow). The rate and control terms keep the full dynamic
//! pressure, as before. `docs/physics.md, "Aerodynamics"` gives every equation and its source.
//!
//! An aircraft may carry tables (`[aero.sideslip]`, `[aero.alpha]`,
//! [`crate::aircraft::SideslipTable`], [`crate::aircraft::AlphaTable`]): the sideslip table's
//! columns replace the lifting terms and add a drag increment, read in the mirror of `|beta|`
//! into [0, 90] deg; the alpha table's replace the linear lift, the polar and the static
//! pitching moment ([`wing_coefficients`], which everything that needs the plant's lift reads).
//! Without tables the loads are computed by an instance of the same body with no table code.

use glam::DVec3;

use crate::aircraft::{Aero, Aircraft, AlphaCurves, SideslipCurves};
use crate::controls::Controls;
use crate::fastmath;
use crate::spoilers::Spoilers;
use crate::units::RHO_SL_SLUG_PER_FT3;

/// Airspeed below which aerodynamic forces are taken as zero, ft/s.
pub const MIN_AIRSPEED_FPS: f64 = 1.0;

/// Angle-of-attack range of the linear lift model, rad (+/- 20 deg): beyond it the
/// lift coefficient is held, a crude stall that keeps a ground-looping model finite.
pub const ALPHA_LIMIT_RAD: f64 = 0.349_065_850_398_865_9;

/// `sin(ALPHA_LIMIT_RAD)`, sin 20 deg.
pub(crate) const SIN_ALPHA_LIMIT: f64 = 0.342_020_143_325_668_7;

/// `cos(ALPHA_LIMIT_RAD)`, cos 20 deg.
pub(crate) const COS_ALPHA_LIMIT: f64 = 0.939_692_620_785_908_4;

/// Aerodynamic force and moment in body axes.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct AeroLoads {
    /// Force, lbf, body axes.
    pub force_lbf: DVec3,
    /// Moment about the c.g., ft lbf, body axes.
    pub moment_ft_lbf: DVec3,
}

/// Sideslip of the air velocity `v_air` (body axes, ft/s) over the full circle, rad, in
/// `(-pi, pi]`: positive with the air coming from the right, +/-pi with it from dead astern.
///
/// `sin(beta) = v/V` exactly, as for the usual `asin(v/V)`, and `cos(beta)` has the sign of
/// `u`: `beta = atan2(v, sign(u) sqrt(u^2 + w^2))`. With `w = 0` this is `atan2(v, u)`; for
/// `u > 0` it is `asin(v/V)`. Zero for zero velocity. Worked out with the plant's
/// [`fastmath::hypot`] and [`fastmath::atan2`] (each within 1.5 ulp of libm's).
pub fn sideslip_rad(v_air: DVec3) -> f64 {
    let along = fastmath::hypot(v_air.x, v_air.z);
    fastmath::atan2(v_air.y, if v_air.x < 0.0 { -along } else { along })
}

/// Angle of attack in the plane of symmetry, rad, in `[-pi/2, pi/2]`: `atan2(w, |u|)`,
/// measured from the body X axis when the air comes from ahead and from the reversed axis
/// when it comes from behind, so that it is continuous through tail-first flow (where
/// `atan2(w, u)` would jump between +pi and -pi). Positive with the air coming from below.
#[inline]
pub fn angle_of_attack_rad(v_air: DVec3) -> f64 {
    fastmath::atan2(v_air.z, v_air.x.abs())
}

/// What the landing's systems add to the aerodynamics: the ground spoilers' deployment and
/// the rudder's effectiveness left by the reversers' efflux.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AeroExtras {
    /// Spoiler deployment, 0..1.
    pub spoiler: f64,
    /// The spoilers' increments (none: no change).
    pub spoilers: Option<Spoilers>,
    /// Factor on the rudder's side force and yawing moment, 0..1.
    pub rudder_factor: f64,
}

impl AeroExtras {
    /// No spoilers out, the rudder fully effective.
    pub const NONE: AeroExtras = AeroExtras {
        spoiler: 0.0,
        spoilers: None,
        rudder_factor: 1.0,
    };
}

/// Aerodynamic loads for air velocity `v_air` (body axes, ft/s: body velocity minus
/// wind) and body rates `omega` (rad/s).
#[inline]
pub fn loads(ac: &Aircraft, v_air: DVec3, omega: DVec3, c: &Controls) -> AeroLoads {
    loads_with(ac, v_air, omega, c, &AeroExtras::NONE)
}

/// [`loads`] with the spoilers' lift, drag and pitching-moment increments, each times their
/// deployment, and the rudder's terms times `rudder_factor`. With [`AeroExtras::NONE`] it is
/// [`loads`], bit for bit.
#[inline]
pub fn loads_with(
    ac: &Aircraft,
    v_air: DVec3,
    omega: DVec3,
    c: &Controls,
    x: &AeroExtras,
) -> AeroLoads {
    // Two instances of one body: without tables the compiler sees no table code at all, so
    // that path costs what it did before the tables.
    if ac.aero.sideslip().is_none() && ac.aero.alpha().is_none() {
        loads_plain(ac, v_air, omega, c, x)
    } else {
        loads_tabled(ac, v_air, omega, c, x)
    }
}

/// [`loads_with`] for an aircraft without tables, out of line.
#[inline(never)]
fn loads_plain(
    ac: &Aircraft,
    v_air: DVec3,
    omega: DVec3,
    c: &Controls,
    x: &AeroExtras,
) -> AeroLoads {
    loads_of::<false>(ac, v_air, omega, c, x)
}

/// [`loads_with`] for an aircraft with a table, out of line.
#[inline(never)]
fn loads_tabled(
    ac: &Aircraft,
    v_air: DVec3,
    omega: DVec3,
    c: &Controls,
    x: &AeroExtras,
) -> AeroLoads {
    loads_of::<true>(ac, v_air, omega, c, x)
}

/// [`loads_with`], reading the tables only when `TABLES`.
#[inline(always)]
fn loads_of<const TABLES: bool>(
    ac: &Aircraft,
    v_air: DVec3,
    omega: DVec3,
    c: &Controls,
    x: &AeroExtras,
) -> AeroLoads {
    let a = &ac.aero;
    let rudder_rad = c.rudder_rad * x.rudder_factor;
    let speed = v_air.length();
    let cf = a.crossflow();
    if speed < MIN_AIRSPEED_FPS || (a.wing_area_ft2 == 0.0 && cf.cd_area_ft2 == 0.0) {
        return AeroLoads::default();
    }
    let (u, v, w) = (v_air.x, v_air.y, v_air.z);
    let half_rho = 0.5 * RHO_SL_SLUG_PER_FT3;
    let qbar = half_rho * speed * speed;
    // Speed in the plane of symmetry, and its dynamic pressure.
    let sym_fps = fastmath::hypot(u, w);
    let qbar_sym = half_rho * sym_fps * sym_fps;
    let (s, b, cbar) = (a.wing_area_ft2, a.span_ft, a.chord_ft);
    let inv_speed = 1.0 / speed;
    let half_inv = 0.5 * inv_speed;
    let (ph, qh, rh) = (
        omega.x * b * half_inv,
        omega.y * cbar * half_inv,
        omega.z * b * half_inv,
    );

    // Sideslip shapes of the full-circle beta (see `sideslip_rad`): sin(beta) = v/V and
    // |cos(beta)| = sqrt(u^2 + w^2)/V, so neither needs the angle itself.
    let sin_beta = v * inv_speed;
    let lifting = sin_beta * (sym_fps * inv_speed); // sin(beta) |cos(beta)|, slope 1 at zero
    // The static sideslip terms: the lifting terms, or the table's (read at the mirror of
    // |beta| into [0, 90] deg, atan2(|v|, sqrt(u^2 + w^2)), so tail-first flow reads
    // 180 - |beta|) with its drag increment.
    let (cy_beta, croll_beta, cn_beta, cd_beta) = match a.sideslip().filter(|_| TABLES) {
        None => (
            a.cy_beta_per_rad * lifting,
            a.croll_beta_per_rad * lifting,
            a.cn_beta_per_rad * lifting,
            None,
        ),
        Some(t) => {
            let (cy, croll, cn, cd) = sideslip_terms(a, t.curves(), v, sym_fps, sin_beta, lifting);
            (cy, croll, cn, Some(cd))
        }
    };
    let cy = cy_beta + a.cy_r_per_rad * rh + a.cy_dr_per_rad * rudder_rad;
    let croll = croll_beta
        + a.croll_p_per_rad * ph
        + a.croll_r_per_rad * rh
        + a.croll_da_per_rad * c.aileron_rad;
    let cn = cn_beta
        + a.cn_r_per_rad * rh
        + a.cn_p_per_rad * ph
        + a.cn_da_per_rad * c.aileron_rad
        + a.cn_dr_per_rad * rudder_rad;
    // Viscous cross-flow drag of the side-view parts, each part at its own station seeing the
    // side velocity there: (p, q, r) x (x_i, 0, 0) = (0, r x_i, -q x_i), so v_i = v + r x_i
    // (the cross-flow is taken in Y only). With r = 0 this is -q sum(cd_i A_i) sin|sin| at
    // the cd*A-weighted centroid.
    let (mut cross_sum, mut cross_moment) = (0.0, 0.0);
    for part in cf.parts() {
        let v_i = v + omega.z * part.xn_ft;
        let drag = part.cd_area_ft2 * v_i * v_i.abs();
        cross_sum += drag;
        cross_moment += drag * part.xn_ft;
    }
    let cross_lbf = -half_rho * cross_sum;
    let cross_ft_lbf = -half_rho * cross_moment;

    // Longitudinal terms, in the plane of symmetry.
    let alpha_air = angle_of_attack_rad(v_air);
    // sin and cos of alpha_air are w and |u| over the speed in the plane of symmetry
    // (alpha = atan2(w, |u|)).
    let wing = wing_at::<TABLES>(a, alpha_air, || {
        if sym_fps > 0.0 {
            let inv_sym = 1.0 / sym_fps;
            (w * inv_sym, u.abs() * inv_sym)
        } else {
            (0.0, 1.0)
        }
    });
    let (sin_alpha, cos_alpha) = (wing.sin_alpha, wing.cos_alpha);
    let mut cl = wing.cl;
    let mut cd = wing.cd;
    if let Some(d) = cd_beta {
        cd += d;
    }
    let mut cm = wing.cm + a.cm_q_per_rad * qh + a.cm_de_per_rad * c.elevator_rad;
    if let Some(sp) = x.spoilers
        && x.spoiler != 0.0
    {
        // The increments at full deployment, proportional to it; the induced drag follows the
        // wing's own lift (the spoilers' drag increment is measured with it).
        cl += sp.cl_full * x.spoiler;
        cd += sp.cd_full * x.spoiler;
        cm += sp.cm_full * x.spoiler;
    }
    let qs = qbar * s;
    let qs_sym = qbar_sym * s;
    // Drag against the velocity in the plane of symmetry: q_sym S cd (u, 0, w)/|(u, 0, w)|,
    // written without the division so that pure cross-flow gives exactly zero.
    let drag = -half_rho * s * cd * sym_fps * DVec3::new(u, 0.0, w);
    // Lift normal to that velocity, upward for positive CL whichever way the air comes.
    let fore = if u < 0.0 { -1.0 } else { 1.0 };
    let lift_dir = DVec3::new(fore * sin_alpha, 0.0, -cos_alpha);
    let force = drag + qs_sym * cl * lift_dir + DVec3::new(0.0, qs * cy + cross_lbf, 0.0);
    let mut moment = DVec3::new(
        qs * b * croll,
        qs_sym * cbar * cm,
        qs * b * cn + cross_ft_lbf,
    );
    if let Some(y) = a.ref_yn_ft {
        // The force acts at (0, y, 0) from the c.g.: (0, y, 0) x F = (y F_z, 0, -y F_x).
        moment.x += y * force.z;
        moment.z -= y * force.x;
    }
    AeroLoads {
        force_lbf: force,
        moment_ft_lbf: moment,
    }
}

/// The wing's static longitudinal coefficients at one angle of attack, and the direction of
/// its lift (see [`wing_coefficients`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WingCoefficients {
    /// Lift coefficient.
    pub cl: f64,
    /// Drag coefficient (the polar or the table's; no sideslip increment, no spoilers).
    pub cd: f64,
    /// Static pitching moment coefficient (no pitch-rate or elevator term).
    pub cm: f64,
    /// Sine of the angle of attack the lift is normal to.
    pub sin_alpha: f64,
    /// Its cosine.
    pub cos_alpha: f64,
}

/// The wing's static lift, drag and pitching-moment coefficients at body angle of attack
/// `alpha_rad` (the plant's `atan2(w, |u|)`), no spoilers, no sideslip: the one function the
/// loads and everything else that needs the plant's lift read.
///
/// Without `[aero.alpha]`: `CL = cl + cl_alpha alpha`, `CD = cd0 + cd_k CL^2`,
/// `Cm = cm0 + cm_alpha alpha`, alpha held at +/- [`ALPHA_LIMIT_RAD`] (and the lift's direction
/// with it). With it, each column the table has replaces its term, interpolated linearly and
/// held at the ends (the lift's direction too, beyond the table's ends); `cd` absent, the
/// polar is on the table's `CL`.
pub fn wing_coefficients(a: &Aero, alpha_rad: f64) -> WingCoefficients {
    wing_at::<true>(a, alpha_rad, || alpha_rad.sin_cos())
}

/// [`wing_coefficients`] with the sine and cosine of the air's angle of attack from
/// `sin_cos_air` (called only where the lift is normal to the air); the table read only when
/// `TABLES` (the caller has found none otherwise).
#[inline(always)]
fn wing_at<const TABLES: bool>(
    a: &Aero,
    alpha_air: f64,
    sin_cos_air: impl FnOnce() -> (f64, f64),
) -> WingCoefficients {
    match a.alpha().filter(|_| TABLES) {
        None => {
            // The linear lift, alpha held at the limit, and the direction of its lift.
            let alpha = alpha_air.clamp(-ALPHA_LIMIT_RAD, ALPHA_LIMIT_RAD);
            let (sin_alpha, cos_alpha) = if alpha != alpha_air {
                (alpha.signum() * SIN_ALPHA_LIMIT, COS_ALPHA_LIMIT)
            } else {
                sin_cos_air()
            };
            let cl = a.cl + a.cl_alpha_per_rad * alpha;
            WingCoefficients {
                cl,
                cd: a.cd0 + a.cd_k * cl * cl,
                cm: a.cm0 + a.cm_alpha_per_rad * alpha,
                sin_alpha,
                cos_alpha,
            }
        }
        Some(t) => {
            let (s, c) = sin_cos_air();
            wing_tabled(a, t.curves(), alpha_air, s, c)
        }
    }
}

/// The static sideslip terms `(CY, Cl, Cn, dCD)` with a sideslip table, read at the mirror of
/// `|beta|` into `[0, pi/2]`, `atan2(|v|, sqrt(u^2 + w^2))`; a column the table lacks keeps
/// the lifting term. Out of line, so that the path without a table stays as it was.
#[inline(never)]
fn sideslip_terms(
    a: &Aero,
    t: &SideslipCurves,
    v: f64,
    sym_fps: f64,
    sin_beta: f64,
    lifting: f64,
) -> (f64, f64, f64, f64) {
    let k = t.at(fastmath::atan2(v.abs(), sym_fps), sin_beta, lifting);
    (
        k.cy.unwrap_or(a.cy_beta_per_rad * lifting),
        k.croll.unwrap_or(a.croll_beta_per_rad * lifting),
        k.cn.unwrap_or(a.cn_beta_per_rad * lifting),
        k.cd,
    )
}

/// [`wing_coefficients`] with an angle-of-attack table, the air's angle of attack having
/// sine and cosine `(sin_air, cos_air)`. Out of line, as [`sideslip_terms`].
#[inline(never)]
fn wing_tabled(
    a: &Aero,
    t: &AlphaCurves,
    alpha_air: f64,
    sin_air: f64,
    cos_air: f64,
) -> WingCoefficients {
    let p = t.place(alpha_air);
    let alpha_lin = alpha_air.clamp(-ALPHA_LIMIT_RAD, ALPHA_LIMIT_RAD);
    let (cl, (sin_alpha, cos_alpha)) = match t.cl(p) {
        Some(cl) => (cl, t.lift_direction(alpha_air, sin_air, cos_air)),
        None => {
            let dir = if alpha_lin != alpha_air {
                (alpha_lin.signum() * SIN_ALPHA_LIMIT, COS_ALPHA_LIMIT)
            } else {
                (sin_air, cos_air)
            };
            (a.cl + a.cl_alpha_per_rad * alpha_lin, dir)
        }
    };
    WingCoefficients {
        cl,
        cd: t.cd(p).unwrap_or(a.cd0 + a.cd_k * cl * cl),
        cm: t.cm(p).unwrap_or(a.cm0 + a.cm_alpha_per_rad * alpha_lin),
        sin_alpha,
        cos_alpha,
    }
}
