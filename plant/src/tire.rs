//! Tire stability and control derivatives of the paper (Eqs. 6, 8 and 9).
//!
//! Each derivative is the contribution of one wheel, carrying vertical load `fz_lbf`,
//! to the dimensional lateral-directional derivatives of the 2-DOF rollout model
//! (state `v`, `r`). Conventions as in the paper: `Yv = (dY/dbeta)/(U0 m)` in 1/s,
//! `Yr = (dY/dr)/m` in ft/s, `Nv = (dN/dbeta)/(U0 Iz)` in 1/(ft s), `Nr = (dN/dr)/Iz`
//! in 1/s.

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

/// Noncastering, nonsteering wheel (paper Eq. 6):
/// `dYv = -y_a Fz/(m U0)`, `dYr = -y_a Fz XN/(m U0)`,
/// `dNv = -(y_a XN + n_a) Fz/(U0 Iz)`, `dNr = -(y_a XN + n_a) Fz XN/(U0 Iz)`.
pub fn noncastering(
    c: &WheelCondition,
    y_alpha_per_rad: f64,
    n_alpha_ft_per_rad: f64,
) -> TireDerivatives {
    let WheelCondition {
        fz_lbf: fz,
        xn_ft: xn,
        speed_fps: u0,
        mass_slug: m,
        izz_slug_ft2: iz,
    } = *c;
    let arm = y_alpha_per_rad * xn + n_alpha_ft_per_rad;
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
    noncastering(c, mu, 0.0)
}

/// Steering control derivatives of one wheel (paper Eq. 9).
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize)]
pub struct SteeringDerivatives {
    /// Side force per steering angle, `(dY/dPS)/m = -(mu - y_a) Fz/m`, ft/s^2 per rad.
    pub dy_delta: f64,
    /// Yawing moment per steering angle,
    /// `(dN/dPS)/Iz = -(mu - y_a) Fz XN/Iz + n_a Fz/Iz`, 1/s^2 per rad.
    pub dn_delta: f64,
}

/// Steering control derivatives of a wheel (paper Eq. 9).
pub fn steering(
    c: &WheelCondition,
    y_alpha_per_rad: f64,
    mu: f64,
    n_alpha_ft_per_rad: f64,
) -> SteeringDerivatives {
    let k = mu - y_alpha_per_rad;
    SteeringDerivatives {
        dy_delta: -k * c.fz_lbf / c.mass_slug,
        dn_delta: -k * c.fz_lbf * c.xn_ft / c.izz_slug_ft2
            + n_alpha_ft_per_rad * c.fz_lbf / c.izz_slug_ft2,
    }
}

/// Speed below which slip and friction are regularized, ft/s: below it the slip angle is
/// `v / V_REG` and the friction direction blends smoothly through zero, so that a slow or
/// stopped wheel behaves like a stiff viscous contact instead of chattering.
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
}

impl TireModel {
    /// Forces of a tire with vertical load `fz_lbf` whose contact point moves at
    /// `u_fps` along and `v_fps` across (to the right of) the wheel heading, cambered by
    /// `gamma_rad`, with `brake_mu` extra friction. Signs follow the paper's Eqs. (5):
    /// side force `-Fz (y_alpha alpha + y_gamma gamma)` with alpha truncated at
    /// +/- `alpha_max_rad`, friction `-mu Fz` against the rolling direction, and
    /// self-aligning moment `-n_alpha Fz alpha` on the airframe.
    pub fn forces(
        &self,
        fz_lbf: f64,
        u_fps: f64,
        v_fps: f64,
        gamma_rad: f64,
        brake_mu: f64,
    ) -> TireForce {
        let slip = v_fps.atan2(u_fps.abs().max(V_REG_FPS));
        let alpha = slip.clamp(-self.alpha_max_rad, self.alpha_max_rad);
        TireForce {
            fx_lbf: -(self.mu + brake_mu) * fz_lbf * (u_fps / V_REG_FPS).tanh(),
            fy_lbf: -fz_lbf * (self.y_alpha_per_rad * alpha + self.y_gamma_per_rad * gamma_rad),
            mz_ft_lbf: -self.n_alpha_ft_per_rad * fz_lbf * alpha,
            slip_rad: slip,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cond() -> WheelCondition {
        WheelCondition {
            fz_lbf: 800.0,
            xn_ft: 0.5,
            speed_fps: 40.0,
            mass_slug: 26.0,
            izz_slug_ft2: 2600.0,
        }
    }

    #[test]
    fn noncastering_matches_eq6_by_hand() {
        let d = noncastering(&cond(), 7.2, 0.07);
        // -7.2*800/(26*40) = -5.538461...
        assert!((d.dyv - (-5760.0 / 1040.0)).abs() < 1e-12);
        assert!((d.dyr - (-5760.0 * 0.5 / 1040.0)).abs() < 1e-12);
        // -(7.2*0.5 + 0.07)*800/(40*2600) = -3.67*800/104000
        assert!((d.dnv - (-3.67 * 800.0 / 104_000.0)).abs() < 1e-15);
        assert!((d.dnr - (-3.67 * 800.0 * 0.5 / 104_000.0)).abs() < 1e-15);
    }

    #[test]
    fn castering_is_eq6_with_mu_and_no_torque() {
        let c = cond();
        let d = castering(&c, 0.02);
        assert!((d.dyv - (-0.02 * 800.0 / 1040.0)).abs() < 1e-15);
        assert!((d.dnv - (-0.02 * 800.0 * 0.5 / 104_000.0)).abs() < 1e-15);
        assert!((d.dnr - (-0.02 * 800.0 * 0.25 / 104_000.0)).abs() < 1e-15);
        assert!((d.dyr - (-0.02 * 800.0 * 0.5 / 1040.0)).abs() < 1e-15);
    }

    #[test]
    fn castering_is_two_orders_below_noncastering() {
        let c = cond();
        let fixed = noncastering(&c, 7.2, 0.0);
        let cast = castering(&c, 0.02);
        for (a, b) in [
            (cast.dyv, fixed.dyv),
            (cast.dyr, fixed.dyr),
            (cast.dnv, fixed.dnv),
            (cast.dnr, fixed.dnr),
        ] {
            let ratio = a / b;
            assert!(ratio > 0.0 && ratio < 0.01, "ratio {ratio}");
        }
    }

    #[test]
    fn steering_matches_eq9_by_hand() {
        let s = steering(&cond(), 7.2, 0.02, 0.07);
        assert!((s.dy_delta - (7.18 * 800.0 / 26.0)).abs() < 1e-12);
        assert!((s.dn_delta - (7.18 * 800.0 * 0.5 / 2600.0 + 0.07 * 800.0 / 2600.0)).abs() < 1e-12);
    }

    #[test]
    fn side_force_is_linear_then_truncated_at_alpha_max() {
        let t = TireModel {
            y_alpha_per_rad: 7.2,
            alpha_max_rad: 10f64.to_radians(),
            mu: 0.1,
            n_alpha_ft_per_rad: 0.0,
            y_gamma_per_rad: 0.0,
        };
        let small = t.forces(10.0, 20.0, 20.0 * 0.01f64.tan(), 0.0, 0.0);
        assert!((small.fy_lbf - (-7.2 * 10.0 * 0.01)).abs() < 1e-9);
        assert!(
            (small.fx_lbf + 0.1 * 10.0).abs() < 1e-6,
            "friction opposes rolling"
        );
        let big = t.forces(10.0, 20.0, 20.0 * 0.5f64.tan(), 0.0, 0.0);
        assert!((big.fy_lbf - (-7.2 * 10.0 * 10f64.to_radians())).abs() < 1e-9);
        assert!((big.slip_rad - 0.5).abs() < 1e-12);
        let back = t.forces(10.0, -20.0, 1.0, 0.0, 0.0);
        assert!(
            back.fy_lbf < 0.0 && back.fx_lbf > 0.0,
            "rolling backward still resists"
        );
        let stopped = t.forces(10.0, 0.0, 0.0, 0.0, 0.0);
        assert_eq!((stopped.fx_lbf, stopped.fy_lbf), (0.0, 0.0));
    }

    #[test]
    fn derivatives_scale_linearly_with_load_and_inversely_with_speed() {
        let mut c = cond();
        let a = noncastering(&c, 7.2, 0.07);
        c.fz_lbf *= 2.0;
        c.speed_fps *= 2.0;
        let b = noncastering(&c, 7.2, 0.07);
        assert!((a.dyv - b.dyv).abs() < 1e-15 && (a.dnr - b.dnr).abs() < 1e-15);
    }
}
