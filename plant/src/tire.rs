//! Tire stability and control derivatives of the paper (Eqs. 6, 8 and 9).
//!
//! Each derivative is the contribution of one wheel, carrying vertical load `fz_lbf`,
//! to the dimensional lateral-directional derivatives of the 2-DOF rollout model
//! (state `v`, `r`). Conventions as in the paper: `Yv = (dY/dbeta)/(U0 m)` in 1/s,
//! `Yr = (dY/dr)/m` in ft/s, `Nv = (dN/dbeta)/(U0 Iz)` in 1/(ft s), `Nr = (dN/dr)/Iz`
//! in 1/s.

use crate::fastmath;
use crate::surface::Runway;

/// The four stability-derivative contributions of one wheel.
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize)]
pub struct TireDerivatives {
    /// Side force due to side velocity, 1/s.
    pub dyv: f64,
    /// Side force due to yaw rate, ft/s.
    pub dyr: f64,
    /// Yawing moment due to side velocity, 1/(ft s).
    pub dnv: f64,
    /// Yawing moment due to yaw rate, 1/s.
    pub dnr: f64,
}

impl std::ops::Add for TireDerivatives {
    type Output = Self;
    fn add(self, o: Self) -> Self {
        TireDerivatives {
            dyv: self.dyv + o.dyv,
            dyr: self.dyr + o.dyr,
            dnv: self.dnv + o.dnv,
            dnr: self.dnr + o.dnr,
        }
    }
}

/// The inputs shared by every derivative formula.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WheelCondition {
    /// Vertical load on the wheel, lbf.
    pub fz_lbf: f64,
    /// Contact point ahead of the c.g., ft.
    pub xn_ft: f64,
    /// Reference ground speed, ft/s (U0).
    pub speed_fps: f64,
    /// Aircraft mass, slug.
    pub mass_slug: f64,
    /// Aircraft yaw inertia, slug ft^2.
    pub izz_slug_ft2: f64,
}

/// Which way a tire's self-aligning torque and camber thrust act.
///
/// The paper's Eq. 5 as printed gives the aligning moment as `-n_alpha Fz alpha` and the camber
/// force as `-y_gamma Fz gamma`. Tire mechanics gives the opposite of both: the pneumatic trail
/// puts the cornering force behind the contact centre, so the moment turns the wheel toward
/// its direction of motion (`+n_alpha Fz alpha` on the airframe, nose-right positive), and a
/// wheel leaning right (right wing down) is pushed right (`+y_gamma Fz gamma`). See
/// `docs/physics.md`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum TireSigns {
    /// Tire mechanics: trail behind the contact point, camber thrust toward the lean. Default.
    Physical,
    /// The paper's Eq. 5 as printed, for replicating its figures.
    PaperEq5,
}

impl TireSigns {
    /// Sign of the aligning moment `s n_alpha Fz alpha` on the airframe: +1 physical, -1 printed.
    pub fn aligning(self) -> f64 {
        match self {
            TireSigns::Physical => 1.0,
            TireSigns::PaperEq5 => -1.0,
        }
    }

    /// Sign of the camber force `s y_gamma Fz gamma`: +1 physical, -1 printed.
    pub fn camber(self) -> f64 {
        self.aligning()
    }
}

/// Noncastering, nonsteering wheel (paper Eq. 6) with the aligning moment of `signs`:
/// `dYv = -y_a Fz/(m U0)`, `dYr = -y_a Fz XN/(m U0)`,
/// `dNv = -(y_a XN - s n_a) Fz/(U0 Iz)`, `dNr = -(y_a XN - s n_a) Fz XN/(U0 Iz)`, with
/// `s = +1` physical (the force acts `n_a/y_a` behind the wheel) and `s = -1` the printed Eq. 6.
pub fn noncastering(
    c: &WheelCondition,
    y_alpha_per_rad: f64,
    n_alpha_ft_per_rad: f64,
    signs: TireSigns,
) -> TireDerivatives {
    let WheelCondition {
        fz_lbf: fz,
        xn_ft: xn,
        speed_fps: u0,
        mass_slug: m,
        izz_slug_ft2: iz,
    } = *c;
    let arm = y_alpha_per_rad * xn - signs.aligning() * n_alpha_ft_per_rad;
    TireDerivatives {
        dyv: -y_alpha_per_rad * fz / (m * u0),
        dyr: -y_alpha_per_rad * fz * xn / (m * u0),
        dnv: -arm * fz / (u0 * iz),
        dnr: -arm * fz * xn / (u0 * iz),
    }
}

/// Castering wheel in its equilibrium (zero-slip) state (paper Eq. 8): `y_alpha` is
/// replaced by the friction ratio `mu` and the self-aligning term vanishes:
/// `dYv = -mu Fz/(m U0)`, `dYr = -mu Fz XN/(m U0)`, `dNv = -mu Fz XN/(U0 Iz)`,
/// `dNr = -mu Fz XN^2/(U0 Iz)`. Also the linearized contribution of a sliding skid.
pub fn castering(c: &WheelCondition, mu: f64) -> TireDerivatives {
    noncastering(c, mu, 0.0, TireSigns::Physical)
}

/// Steering control derivatives of one wheel (paper Eq. 9).
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize)]
pub struct SteeringDerivatives {
    /// Side force per steering angle, `(dY/dPS)/m = -(mu - y_a) Fz/m`, ft/s^2 per rad.
    pub dy_delta: f64,
    /// Yawing moment per steering angle,
    /// `(dN/dPS)/Iz = -(mu - y_a) Fz XN/Iz - s n_a Fz/Iz`, 1/s^2 per rad (`s` as in
    /// [`noncastering`]; the printed Eq. 9 is `s = -1`).
    pub dn_delta: f64,
}

/// Steering control derivatives of a wheel (paper Eq. 9, aligning sign of `signs`).
pub fn steering(
    c: &WheelCondition,
    y_alpha_per_rad: f64,
    mu: f64,
    n_alpha_ft_per_rad: f64,
    signs: TireSigns,
) -> SteeringDerivatives {
    let k = mu - y_alpha_per_rad;
    SteeringDerivatives {
        dy_delta: -k * c.fz_lbf / c.mass_slug,
        dn_delta: -k * c.fz_lbf * c.xn_ft / c.izz_slug_ft2
            - signs.aligning() * n_alpha_ft_per_rad * c.fz_lbf / c.izz_slug_ft2,
    }
}

/// Speed below which slip and friction are regularized, ft/s: below it the slip angle is
/// `v / V_REG` and the friction direction blends smoothly through zero. At a standstill the
/// contact's static friction ([`crate::contact`]) holds the wheel instead.
pub const V_REG_FPS: f64 = 0.5;

/// The forces of one rolling tire in its own ground-plane axes.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct TireForce {
    /// Force along the wheel heading on the airframe, lbf (rolling friction and brakes).
    pub fx_lbf: f64,
    /// Force across the wheel, positive to the wheel's right, on the airframe, lbf.
    pub fy_lbf: f64,
    /// Yawing moment on the airframe about the vertical, positive nose right, ft lbf.
    pub mz_ft_lbf: f64,
    /// Slip angle, rad (before truncation).
    pub slip_rad: f64,
    /// Whether the brake has locked the wheel: it slides along its contact-patch velocity.
    pub locked: bool,
}

/// Parameters of the nonlinear tire model.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TireModel {
    /// Side-force slope, per rad.
    pub y_alpha_per_rad: f64,
    /// Slip angle where the side force stops growing, rad.
    pub alpha_max_rad: f64,
    /// Rolling friction ratio.
    pub mu: f64,
    /// Self-aligning torque slope, ft per rad.
    pub n_alpha_ft_per_rad: f64,
    /// Camber-thrust slope, per rad.
    pub y_gamma_per_rad: f64,
    /// Which way the aligning moment and camber thrust act.
    pub signs: TireSigns,
    /// Whether the wheel's brake has anti-skid: it never locks, and holds the wheel at the
    /// friction peak instead.
    pub anti_skid: bool,
}

/// The pneumatic trail left at a fraction `x` of full sliding (0 in adhesion at zero slip, 1
/// where the side force saturates), as a fraction of the trail at zero slip: the brush
/// model's `(1 - x)^3 / (1 - x + x^2/3)` (Pacejka, *Tire and Vehicle Dynamics*, 3rd ed.,
/// section 3.2.2, parabolic pressure distribution), 0 from full sliding on.
#[inline]
pub fn trail_fraction(x: f64) -> f64 {
    if x >= 1.0 {
        return 0.0;
    }
    let x = x.max(0.0);
    let r = 1.0 - x;
    r * r * r / (r + x * x / 3.0)
}

impl TireModel {
    /// Forces of a tire with vertical load `fz_lbf` whose contact point moves at
    /// `u_fps` along and `v_fps` across (to the right of) the wheel heading, cambered by
    /// `gamma_rad` (leaning right positive), with `brake_mu` extra friction from the brake,
    /// on a runway of peak friction `mu_max` and sliding friction `mu_slide`.
    ///
    /// Demanded forces: side force `-Fz y_alpha alpha + s Fz y_gamma gamma` with alpha
    /// truncated at +/- `alpha_max_rad`, friction `-(mu + brake_mu) Fz` against the rolling
    /// direction. Within the friction circle `|(Fx, Fy)| <= mu_max Fz` they act as demanded.
    /// Beyond it (`docs/physics.md`, "Combined slip"):
    /// - a rolling wheel (unbraked, or braked without anti-skid with `mu + brake_mu <=
    ///   mu_max`) slips along its combined slip vector until the torque on the wheel balances:
    ///   the force along the wheel is the demanded one and the side force what the circle
    ///   leaves, `sqrt((mu_max Fz)^2 - Fx^2)`;
    /// - a braked wheel without anti-skid whose brake asks more than `mu_max` locks: the
    ///   force is `mu_slide Fz` opposite the contact-patch velocity;
    /// - a braked wheel with anti-skid is held at the friction peak: the side force as
    ///   demanded (up to `mu_max Fz`), the brake what the circle leaves.
    ///
    /// The aligning moment `s n_alpha Fz alpha` on the airframe (`s` from [`TireSigns`])
    /// turns with the direction of travel and shrinks with the pneumatic trail as the tire
    /// slides ([`trail_fraction`]): none while the force is on the circle or past `alpha_max`.
    #[inline]
    pub fn forces(
        &self,
        fz_lbf: f64,
        u_fps: f64,
        v_fps: f64,
        gamma_rad: f64,
        brake_mu: f64,
        runway: &Runway,
    ) -> TireForce {
        let Runway {
            mu_max, mu_slide, ..
        } = *runway;
        let slip = fastmath::atan2(v_fps, u_fps.abs().max(V_REG_FPS));
        let alpha = slip.clamp(-self.alpha_max_rad, self.alpha_max_rad);
        let travel = fastmath::tanh(u_fps / V_REG_FPS);
        let grip = self.mu + brake_mu;
        let fx = -grip * fz_lbf * travel;
        let fy_slip = -fz_lbf * self.y_alpha_per_rad * alpha;
        let fy = fy_slip + self.signs.camber() * fz_lbf * self.y_gamma_per_rad * gamma_rad;
        let limit = mu_max * fz_lbf;
        let limit2 = limit * limit;
        let mz_full = self.signs.aligning() * self.n_alpha_ft_per_rad * fz_lbf * alpha * travel;
        // Inside the circle (the common case) no square root is taken but the trail's.
        if fx * fx + fy * fy <= limit2 {
            let cap =
                (self.y_alpha_per_rad * self.alpha_max_rad * fz_lbf).min((limit2 - fx * fx).sqrt());
            let x = if cap > 0.0 { fy_slip.abs() / cap } else { 1.0 };
            return TireForce {
                fx_lbf: fx,
                fy_lbf: fy,
                mz_ft_lbf: mz_full * trail_fraction(x),
                slip_rad: slip,
                locked: false,
            };
        }
        let braked = brake_mu > 0.0;
        let (fx, fy, locked) = if braked && !self.anti_skid && grip > mu_max {
            let speed = (u_fps * u_fps + v_fps * v_fps).sqrt().max(V_REG_FPS);
            let k = -mu_slide * fz_lbf / speed;
            (k * u_fps, k * v_fps, true)
        } else if braked && self.anti_skid {
            let fy = fy.clamp(-limit, limit);
            let room = (limit2 - fy * fy).max(0.0).sqrt();
            (fx.clamp(-room, room), fy, false)
        } else {
            let fx = fx.clamp(-limit, limit);
            let room = (limit2 - fx * fx).max(0.0).sqrt();
            (fx, fy.clamp(-room, room), false)
        };
        TireForce {
            fx_lbf: fx,
            fy_lbf: fy,
            mz_ft_lbf: 0.0,
            slip_rad: slip,
            locked,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rw(mu_max: f64, mu_slide: f64) -> Runway {
        Runway {
            mu_max,
            mu_slide,
            slope_pct: 0.0,
            cross_slope_pct: 0.0,
        }
    }

    fn cond() -> WheelCondition {
        WheelCondition {
            fz_lbf: 800.0,
            xn_ft: 0.5,
            speed_fps: 40.0,
            mass_slug: 26.0,
            izz_slug_ft2: 2600.0,
        }
    }

    fn tire(signs: TireSigns) -> TireModel {
        TireModel {
            y_alpha_per_rad: 7.2,
            alpha_max_rad: 10f64.to_radians(),
            mu: 0.02,
            n_alpha_ft_per_rad: 0.3,
            y_gamma_per_rad: 0.5,
            signs,
            anti_skid: false,
        }
    }

    /// Side force and yawing moment about the c.g. of a wheel at `xn_ft` steered by `ps_rad`,
    /// for body side velocity `v` and yaw rate `r`, from the nonlinear tire model (the path
    /// Eqs. 2-5 take by hand, here taken numerically).
    fn body_loads(t: &TireModel, c: &WheelCondition, v: f64, r: f64, ps_rad: f64) -> (f64, f64) {
        // Contact point velocity in body axes, then in the wheel's axes.
        let (vx, vy) = (c.speed_fps, v + r * c.xn_ft);
        let (s, co) = ps_rad.sin_cos();
        let (u_w, v_w) = (vx * co + vy * s, -vx * s + vy * co);
        let f = t.forces(c.fz_lbf, u_w, v_w, 0.0, 0.0, &rw(10.0, 10.0));
        let y = f.fy_lbf * co + f.fx_lbf * s;
        (y, c.xn_ft * y + f.mz_ft_lbf)
    }

    #[test]
    fn eq6_derivatives_are_the_slopes_of_the_nonlinear_tire_for_either_sign() {
        let c = cond();
        for signs in [TireSigns::Physical, TireSigns::PaperEq5] {
            let t = tire(signs);
            let d = noncastering(&c, t.y_alpha_per_rad, t.n_alpha_ft_per_rad, signs);
            let (hv, hr) = (1e-6, 1e-8);
            let (yvp, nvp) = body_loads(&t, &c, hv, 0.0, 0.0);
            let (yvm, nvm) = body_loads(&t, &c, -hv, 0.0, 0.0);
            let (yrp, nrp) = body_loads(&t, &c, 0.0, hr, 0.0);
            let (yrm, nrm) = body_loads(&t, &c, 0.0, -hr, 0.0);
            let (m, iz) = (c.mass_slug, c.izz_slug_ft2);
            // dY/dbeta = U0 dY/dv.
            let num = TireDerivatives {
                dyv: (yvp - yvm) / (2.0 * hv) / m,
                dyr: (yrp - yrm) / (2.0 * hr) / m,
                dnv: (nvp - nvm) / (2.0 * hv) / iz,
                dnr: (nrp - nrm) / (2.0 * hr) / iz,
            };
            for (a, b) in [
                (num.dyv, d.dyv),
                (num.dyr, d.dyr),
                (num.dnv, d.dnv),
                (num.dnr, d.dnr),
            ] {
                assert!((a - b).abs() < 1e-6 * b.abs(), "{signs:?}: {a} vs {b}");
            }
        }
    }

    #[test]
    fn eq9_steering_derivatives_are_the_slopes_of_the_nonlinear_tire() {
        let c = cond();
        for signs in [TireSigns::Physical, TireSigns::PaperEq5] {
            let t = tire(signs);
            let s = steering(&c, t.y_alpha_per_rad, t.mu, t.n_alpha_ft_per_rad, signs);
            let h = 1e-8;
            let (yp, np) = body_loads(&t, &c, 0.0, 0.0, h);
            let (ym, nm) = body_loads(&t, &c, 0.0, 0.0, -h);
            let dy = (yp - ym) / (2.0 * h) / c.mass_slug;
            let dn = (np - nm) / (2.0 * h) / c.izz_slug_ft2;
            assert!((dy - s.dy_delta).abs() < 1e-6 * s.dy_delta.abs(), "{dy}");
            assert!((dn - s.dn_delta).abs() < 1e-6 * s.dn_delta.abs(), "{dn}");
        }
    }

    #[test]
    fn the_physical_aligning_torque_turns_the_wheel_toward_its_motion() {
        // Contact point sliding to the wheel's right: the motion is to the right of the
        // heading, so a torque that aligns the wheel with it is nose-right (positive).
        let t = tire(TireSigns::Physical);
        let f = t.forces(500.0, 30.0, 1.0, 0.0, 0.0, &rw(10.0, 10.0));
        assert!(f.mz_ft_lbf > 0.0 && f.fy_lbf < 0.0);
        // Equivalently the cornering force acts behind the contact point: the moment about
        // the contact point of a force `fy` acting at `-t` is `-t fy`, with trail t > 0.
        let trail_ft = -f.mz_ft_lbf / f.fy_lbf;
        assert!(trail_ft > 0.0, "trail {trail_ft}");
        let printed = tire(TireSigns::PaperEq5).forces(500.0, 30.0, 1.0, 0.0, 0.0, &rw(10.0, 10.0));
        assert!(printed.mz_ft_lbf < 0.0, "Eq. 5 as printed turns it away");
    }

    #[test]
    fn camber_thrust_pushes_toward_the_lean() {
        // No slip, wheel leaning right by 5 deg (right wing down): pushed right, or left with
        // the printed signs.
        for (signs, side) in [(TireSigns::Physical, 1.0), (TireSigns::PaperEq5, -1.0)] {
            let gamma = 5f64.to_radians();
            let f = tire(signs).forces(500.0, 30.0, 0.0, gamma, 0.0, &rw(10.0, 10.0));
            assert_eq!(f.fy_lbf.signum(), side, "{signs:?}: {}", f.fy_lbf);
        }
    }

    #[test]
    fn no_regime_leaves_the_friction_circle() {
        let mut worst: f64 = 0.0;
        for anti_skid in [false, true] {
            let t = TireModel {
                anti_skid,
                ..tire(TireSigns::Physical)
            };
            for mu_max in [0.05, 0.3, 0.8] {
                for i in 0..40 {
                    let v = -20.0 + i as f64;
                    for brake in [0.0, 0.3, 1.0] {
                        let f = t.forces(1000.0, 20.0, v, 0.1, brake, &rw(mu_max, 0.75 * mu_max));
                        let ratio = f.fx_lbf.hypot(f.fy_lbf) / (mu_max * 1000.0);
                        assert!(ratio <= 1.0 + 1e-12, "ratio {ratio}");
                        worst = worst.max(ratio);
                    }
                }
            }
        }
        assert!(worst > 0.999, "the limit is reached");
        // Under the limit the surface changes neither force (only how near to sliding the
        // tire is, and so its trail).
        let t = tire(TireSigns::Physical);
        let (a, b) = (
            t.forces(1000.0, 20.0, 0.1, 0.0, 0.0, &rw(10.0, 10.0)),
            t.forces(1000.0, 20.0, 0.1, 0.0, 0.0, &rw(0.8, 0.6)),
        );
        assert_eq!((a.fx_lbf, a.fy_lbf), (b.fx_lbf, b.fy_lbf));
        assert!(
            b.mz_ft_lbf < a.mz_ft_lbf,
            "nearer to sliding, shorter trail"
        );
    }

    /// A tire with no aligning moment or camber, for the closed forms at the limits.
    fn plain(anti_skid: bool) -> TireModel {
        TireModel {
            n_alpha_ft_per_rad: 0.0,
            y_gamma_per_rad: 0.0,
            anti_skid,
            ..tire(TireSigns::Physical)
        }
    }

    #[test]
    fn pure_cornering_saturates_at_the_peak_across_the_wheel() {
        // 8 deg of slip on ice asks 7.2 * 0.14 = 1.0 Fz: the tire gives the peak, 0.08 Fz,
        // across the wheel, less only the rolling friction's share of the circle.
        let (fz, mu_max, mu) = (1000.0, 0.08, 0.02);
        let (u, v) = (40.0, 40.0 * 8f64.to_radians().tan());
        for anti_skid in [false, true] {
            let f = plain(anti_skid).forces(fz, u, v, 0.0, 0.0, &rw(mu_max, 0.05));
            let fx = -mu * fz * (u / V_REG_FPS).tanh();
            assert!((f.fx_lbf - fx).abs() < 1e-9, "{f:?}");
            let fy = -((mu_max * fz).powi(2) - fx * fx).sqrt();
            assert!((f.fy_lbf - fy).abs() < 1e-9, "{f:?} vs {fy}");
            assert!(!f.locked);
        }
    }

    #[test]
    fn pure_braking_is_capped_at_the_peak_with_anti_skid_and_slides_locked_without() {
        // Straight ahead on wet: brake 1.0 asks 1.02 Fz of a 0.5 runway.
        let (fz, u) = (1000.0, 60.0);
        let anti = plain(true).forces(fz, u, 0.0, 0.0, 1.0, &rw(0.5, 0.375));
        assert!((anti.fx_lbf + 0.5 * fz).abs() < 1e-9, "{anti:?}");
        assert_eq!(anti.fy_lbf, 0.0);
        let locked = plain(false).forces(fz, u, 0.0, 0.0, 1.0, &rw(0.5, 0.375));
        assert!(locked.locked);
        assert!((locked.fx_lbf + 0.375 * fz).abs() < 1e-9, "{locked:?}");
        // A brake asking less than the peak does not lock: it gets what it asks.
        let light = plain(false).forces(fz, u, 0.0, 0.0, 0.4, &rw(0.5, 0.375));
        assert!(!light.locked && (light.fx_lbf + 0.42 * fz).abs() < 1e-9);
    }

    #[test]
    fn a_locked_wheel_slides_along_its_contact_patch_velocity() {
        // The review's case: ice, brake 0.6 of 0.5 (0.32 Fz asked of 0.08), 2.76 deg of slip.
        let (fz, u) = (1000.0, 50.0);
        let alpha = 2.76f64.to_radians();
        let v = u * alpha.tan();
        let f = plain(false).forces(fz, u, v, 0.0, 0.3, &rw(0.08, 0.05));
        assert!(f.locked);
        // Opposite the velocity, magnitude mu_slide Fz: side force mu_slide Fz sin(alpha).
        assert!((f.fx_lbf.hypot(f.fy_lbf) - 0.05 * fz).abs() < 1e-9);
        assert!((f.fy_lbf + 0.05 * fz * alpha.sin()).abs() < 1e-9, "{f:?}");
        assert!((f.fx_lbf + 0.05 * fz * alpha.cos()).abs() < 1e-9);
        assert!(
            f.fy_lbf.abs() < 0.003 * fz,
            "15 times below the 0.058 Fz kept before"
        );
        assert_eq!(f.mz_ft_lbf, 0.0, "no trail in full sliding");
        // With anti-skid the same wheel keeps the side force the circle allows: all of it
        // here, since the cornering demand alone (0.35 Fz) exceeds the peak.
        let a = plain(true).forces(fz, u, v, 0.0, 0.3, &rw(0.08, 0.05));
        assert!(!a.locked && (a.fy_lbf + 0.08 * fz).abs() < 1e-9, "{a:?}");
        assert!(a.fx_lbf.abs() < 1e-9);
        // At a smaller slip the anti-skid wheel brakes with what the side force leaves.
        let v = u * 0.2f64.to_radians().tan();
        let a = plain(true).forces(fz, u, v, 0.0, 0.3, &rw(0.08, 0.05));
        let fy = -7.2 * fz * 0.2f64.to_radians();
        assert!((a.fy_lbf - fy).abs() < 1e-9);
        assert!((a.fx_lbf + ((0.08 * fz).powi(2) - fy * fy).sqrt()).abs() < 1e-9);
    }

    #[test]
    fn the_aligning_moment_follows_the_direction_of_travel() {
        let t = tire(TireSigns::Physical);
        // Moving forward or backward with the contact point drifting right: the trail is
        // behind the contact centre along the travel, so the moment changes sign.
        let fwd = t.forces(500.0, 20.0, 0.5, 0.0, 0.0, &rw(10.0, 10.0));
        let back = t.forces(500.0, -20.0, 0.5, 0.0, 0.0, &rw(10.0, 10.0));
        assert!(
            fwd.fy_lbf < 0.0 && back.fy_lbf < 0.0,
            "side force resists either way"
        );
        assert!(
            fwd.mz_ft_lbf > 0.0 && back.mz_ft_lbf < 0.0,
            "{fwd:?} {back:?}"
        );
        assert!((fwd.mz_ft_lbf + back.mz_ft_lbf).abs() < 1e-9 * fwd.mz_ft_lbf.abs());
        // Backward, the force acts ahead of the contact point (trail along the travel).
        let trail_ft = back.mz_ft_lbf / back.fy_lbf;
        assert!(trail_ft > 0.0, "{trail_ft}");
    }

    #[test]
    fn the_pneumatic_trail_vanishes_as_the_tire_slides() {
        let t = tire(TireSigns::Physical);
        let (fz, u) = (500.0, 20.0);
        let trail = |deg: f64, mu_max: f64| {
            let f = t.forces(
                fz,
                u,
                u * deg.to_radians().tan(),
                0.0,
                0.0,
                &rw(mu_max, mu_max),
            );
            -f.mz_ft_lbf / f.fy_lbf
        };
        let t0 = t.n_alpha_ft_per_rad / t.y_alpha_per_rad;
        // The trail at a vanishing slip is n_alpha / y_alpha (the linear model's).
        assert!((trail(1e-6, 10.0) - t0).abs() < 1e-6 * t0);
        // It falls monotonically to zero where the side force saturates (10 deg here, or the
        // friction circle: 0.8 / 7.2 rad = 6.37 deg on dry) and stays zero past it.
        let mut last = t0;
        for i in 1..=63 {
            let tr = trail(0.1 * i as f64, 0.8);
            assert!(
                tr < last && tr >= 0.0,
                "{} deg: {tr} after {last}",
                0.1 * i as f64
            );
            last = tr;
        }
        assert_eq!(trail(6.5, 0.8), 0.0);
        assert_eq!(trail(12.0, 10.0), 0.0);
        // Brush model, half way to sliding: (1/2)^3 / (1/2 + 1/12) = 3/14 of the trail.
        let half = 0.5 * 10f64.to_radians();
        let f = t.forces(fz, u, u * half.tan(), 0.0, 0.0, &rw(10.0, 10.0));
        assert!((-f.mz_ft_lbf / f.fy_lbf - t0 * 3.0 / 14.0).abs() < 1e-9);
    }

    #[test]
    fn side_force_is_linear_then_truncated_at_alpha_max() {
        let t = TireModel {
            y_alpha_per_rad: 7.2,
            alpha_max_rad: 10f64.to_radians(),
            mu: 0.1,
            n_alpha_ft_per_rad: 0.0,
            y_gamma_per_rad: 0.0,
            signs: TireSigns::Physical,
            anti_skid: false,
        };
        let small = t.forces(10.0, 20.0, 20.0 * 0.01f64.tan(), 0.0, 0.0, &rw(10.0, 10.0));
        assert!((small.fy_lbf - (-7.2 * 10.0 * 0.01)).abs() < 1e-9);
        assert!(
            (small.fx_lbf + 0.1 * 10.0).abs() < 1e-6,
            "friction opposes rolling"
        );
        let big = t.forces(10.0, 20.0, 20.0 * 0.5f64.tan(), 0.0, 0.0, &rw(10.0, 10.0));
        assert!((big.fy_lbf - (-7.2 * 10.0 * 10f64.to_radians())).abs() < 1e-9);
        assert!((big.slip_rad - 0.5).abs() < 1e-12);
        let back = t.forces(10.0, -20.0, 1.0, 0.0, 0.0, &rw(10.0, 10.0));
        assert!(
            back.fy_lbf < 0.0 && back.fx_lbf > 0.0,
            "rolling backward still resists"
        );
        let stopped = t.forces(10.0, 0.0, 0.0, 0.0, 0.0, &rw(10.0, 10.0));
        assert_eq!((stopped.fx_lbf, stopped.fy_lbf), (0.0, 0.0));
    }
}
