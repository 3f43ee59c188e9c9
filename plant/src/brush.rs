//! The brush tire with combined slip (`tire_model = "brush"`): the steady-state force of a
//! tire's contact patch for a given longitudinal and lateral slip, friction falling from the
//! peak to the sliding value with the sliding speed.
//!
//! The model (Pacejka, *Tire and Vehicle Dynamics*, 3rd ed., section 3.2: the brush model with
//! a parabolic pressure distribution, combined slip section 3.2.3): with the theoretical slips
//! `sigma_x = V_sx / V_r` and `sigma_y = V_sy / V_r` (sliding velocity over the tread's rolling
//! speed `V_r = |w R|`; for steady braking `sigma_x = S / (1 - S)`, `S` the paper's slip ratio,
//! positive braking, and `sigma_y = tan(alpha) / (1 - S)`), stiffnesses `C_x` (per unit slip) and `C_y` (per rad, the
//! paper's `y_alpha`) per unit load, and the combined slip measured against full sliding,
//! `psi = |(C_x sigma_x, C_y sigma_y)| / (3 mu)`, the force is
//! `F = mu Fz (3 psi - 3 psi^2 + psi^3)` below full sliding (`psi < 1`) and `mu Fz` from it on.
//! Its direction is the combined slip vector `(C_x sigma_x, C_y sigma_y)` in adhesion, turning
//! toward the sliding velocity as the patch slides (the whole force along it when the wheel is
//! locked). At zero slip the slopes are `C_x` and `C_y`: the paper's Eqs. 6 and 9 hold.
//!
//! The friction coefficient is `mu(V_s) = mu_slide + (mu_max - mu_slide) / (1 + V_s / V_c)`,
//! `V_s` the contact patch's sliding speed and [`SLIDE_DECAY_FPS`] the speed at which half of
//! the drop is taken. `docs/physics.md`, "The brush tire", gives the sources and the reasons.

use crate::fastmath;
use crate::tire::trail_fraction;

/// Sliding speed at which the friction has fallen half way from the peak to the sliding
/// value, ft/s. Assumed: chosen so that a locked wheel at rollout speed (over 100 ft/s) skids
/// within 15 % of the drop from the sliding value, and a wheel held by an anti-skid near 10 %
/// slip keeps about 90 % of the peak (NASA TN D-2770 and ESDU 71026 give locked-wheel friction
/// of 0.6-0.8 of the peak at rollout speeds and an anti-skid efficiency near 0.8-0.9).
pub const SLIDE_DECAY_FPS: f64 = 15.0;

/// The friction coefficient at sliding speed `vs_fps` between the runway's peak `mu_max` and
/// sliding `mu_slide` values.
#[inline]
pub fn friction_at(mu_max: f64, mu_slide: f64, vs_fps: f64) -> f64 {
    mu_slide + (mu_max - mu_slide) / (1.0 + vs_fps / SLIDE_DECAY_FPS)
}

/// What the brush law needs to know of one tire at one instant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Slip {
    /// Longitudinal theoretical slip `sigma_x` as the tread carries it (positive braking).
    pub s: f64,
    /// Lateral theoretical slip `sigma_y` as the tread carries it: positive for a contact
    /// moving to the wheel's right, which the force resists (pushes left).
    pub tan_alpha: f64,
    /// Smooth sign of the rolling direction, -1..1 (`tanh(u / V_REG)`).
    pub travel: f64,
    /// The patch's sliding velocity along the wheel, ft/s: forward speed less peripheral speed.
    pub vs_x_fps: f64,
    /// The patch's sliding velocity across the wheel, ft/s (positive to the right).
    pub vs_y_fps: f64,
    /// The tread's rolling speed `|w R|`, ft/s: with the sliding velocity it gives the steady
    /// theoretical slip, which says how deep into sliding the patch is when the tread, capped
    /// at full sliding, no longer can (infinitely deep for a locked wheel).
    pub roll_fps: f64,
}

/// The brush force of one tire, on the airframe, in the wheel's axes.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct BrushForce {
    /// Along the wheel, lbf (negative retards a forward-rolling wheel).
    pub fx_lbf: f64,
    /// Across the wheel, lbf, positive to the right.
    pub fy_lbf: f64,
    /// Aligning moment on the airframe about the vertical, ft lbf, positive nose right.
    pub mz_ft_lbf: f64,
    /// Combined slip against full sliding (`psi`; at least 1 when the patch slides whole).
    pub psi: f64,
    /// The friction coefficient in use, `mu(V_s)`.
    pub mu: f64,
}

/// The stiffnesses and trail of one brush tire.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BrushTire {
    /// Longitudinal slip stiffness per unit load, `d(Fx/Fz)/dS` at zero slip.
    pub c_x: f64,
    /// Cornering stiffness per unit load, `d(Fy/Fz)/d(alpha)` at zero slip (paper `y_alpha`).
    pub c_y: f64,
    /// Aligning-moment sign times the pneumatic trail at zero slip, ft: `s n_alpha / y_alpha`.
    pub trail_ft: f64,
}

impl BrushTire {
    /// The force at load `fz_lbf` and slip `sl` on a runway of peak and sliding friction
    /// `mu_max`, `mu_slide`.
    #[inline]
    pub fn force(&self, fz_lbf: f64, sl: &Slip, mu_max: f64, mu_slide: f64) -> BrushForce {
        let vs2 = sl.vs_x_fps * sl.vs_x_fps + sl.vs_y_fps * sl.vs_y_fps;
        let vs = vs2.sqrt();
        let mu = friction_at(mu_max, mu_slide, vs);
        let a = self.c_x * sl.s;
        let b = self.c_y * sl.tan_alpha;
        let n2 = a * a + b * b;
        if n2 == 0.0 || fz_lbf <= 0.0 || mu <= 0.0 {
            return BrushForce {
                mu,
                ..BrushForce::default()
            };
        }
        let n = n2.sqrt();
        let full = 3.0 * mu;
        let (f, dir_x, dir_y, psi) = if n >= full {
            // Whole patch sliding: mu Fz, turning from the slip vector at psi = 1 to the
            // sliding velocity as psi grows.
            let psi = n / full;
            // How deep into sliding the steady slip is (the tread stops deflecting at psi = 1).
            let (pa, pb) = (self.c_x * sl.vs_x_fps, self.c_y * sl.vs_y_fps);
            let demand = (pa * pa + pb * pb).sqrt();
            let psi_steady = if demand < full * sl.roll_fps * f64::MAX.sqrt() {
                demand / (full * sl.roll_fps)
            } else {
                f64::INFINITY
            };
            let w = 1.0 / psi.max(psi_steady);
            let (mut dx, mut dy) = (w * a / n, w * b / n);
            if vs > 0.0 {
                dx += (1.0 - w) * sl.vs_x_fps / vs;
                dy += (1.0 - w) * sl.vs_y_fps / vs;
            }
            let len = (dx * dx + dy * dy).sqrt();
            let (dx, dy) = if len > 0.0 {
                (dx / len, dy / len)
            } else {
                (a / n, b / n)
            };
            (mu * fz_lbf, dx, dy, psi)
        } else {
            let psi = n / full;
            let g = psi * (3.0 - psi * (3.0 - psi));
            (mu * fz_lbf * g, a / n, b / n, psi)
        };
        // Share of the linear demand the tire gives (1 at small slip): the aligning moment is
        // the slip part of the side force acting the trail behind the contact centre.
        let k = f / (n * fz_lbf);
        let mz = self.trail_ft * trail_fraction(psi) * b * fz_lbf * k * sl.travel;
        BrushForce {
            fx_lbf: -f * dir_x,
            fy_lbf: -f * dir_y,
            mz_ft_lbf: mz,
            psi,
            mu,
        }
    }
}

/// `tanh(u / V_REG)`: the smooth sign of rolling the law uses.
#[inline]
pub fn travel_sign(u_fps: f64) -> f64 {
    fastmath::tanh(u_fps / crate::tire::V_REG_FPS)
}

#[cfg(test)]
mod tests {
    use super::*;

    const T: BrushTire = BrushTire {
        c_x: 16.0,
        c_y: 7.2,
        trail_ft: 0.01,
    };

    /// A tire rolling steadily at `u` with slip ratio `s` and slip angle `atan(tan_alpha)`:
    /// theoretical slips `s / (1 - s)` and `tan_alpha / (1 - s)`.
    fn slip(s: f64, tan_alpha: f64, u: f64) -> Slip {
        let vr = u * (1.0 - s);
        Slip {
            s: s / (1.0 - s),
            tan_alpha: tan_alpha / (1.0 - s),
            travel: 1.0,
            vs_x_fps: s * u,
            vs_y_fps: tan_alpha * u,
            roll_fps: vr,
        }
    }

    /// The one-dimensional brush curve, written from the textbook independently of the code:
    /// `F/(mu Fz) = 1 - (1 - theta sigma)^3` below sliding, `theta = C / (3 mu)`.
    fn textbook(c: f64, sigma: f64, mu: f64) -> f64 {
        let ts = (c * sigma / (3.0 * mu)).min(1.0);
        mu * (1.0 - (1.0 - ts).powi(3))
    }

    #[test]
    fn at_zero_slip_the_slopes_are_the_stiffnesses() {
        let h = 1e-7;
        let fx = T.force(1000.0, &slip(h, 0.0, 0.0), 0.8, 0.6);
        let fy = T.force(1000.0, &slip(0.0, h, 0.0), 0.8, 0.6);
        assert!((-fx.fx_lbf / (1000.0 * h) - 16.0).abs() < 1e-4, "{fx:?}");
        assert!((-fy.fy_lbf / (1000.0 * h) - 7.2).abs() < 1e-4, "{fy:?}");
        // The aligning moment's slope is the trail times the cornering slope (Eq. 6's n_alpha).
        assert!((fy.mz_ft_lbf / (1000.0 * h) - 0.072).abs() < 1e-6, "{fy:?}");
    }

    #[test]
    fn pure_slip_follows_the_textbook_brush_curve() {
        // No sliding speed: mu stays at the peak.
        for i in 1..60 {
            let s = 0.005 * i as f64;
            let f = T.force(1000.0, &slip(s, 0.0, 0.0), 0.8, 0.6);
            let want = textbook(16.0, s / (1.0 - s), 0.8) * 1000.0;
            assert!(
                (-f.fx_lbf - want).abs() < 1e-9 * want,
                "S {s}: {f:?} vs {want}"
            );
            let ta = 0.01 * i as f64;
            let f = T.force(1000.0, &slip(0.0, ta, 0.0), 0.8, 0.6);
            let want = textbook(7.2, ta, 0.8) * 1000.0;
            assert!((-f.fy_lbf - want).abs() < 1e-9 * want, "tan a {ta}: {f:?}");
        }
    }

    #[test]
    fn the_side_force_saturates_and_the_trail_vanishes_at_the_brush_sliding_angle() {
        // Full sliding at tan(alpha) = 3 mu / C_y: 18.4 deg on dry (0.8, 7.2).
        let sliding = (3.0 * 0.8 / 7.2f64).atan().to_degrees();
        assert!((sliding - 18.43).abs() < 0.01);
        let at = |deg: f64| T.force(1000.0, &slip(0.0, deg.to_radians().tan(), 0.0), 0.8, 0.8);
        assert!(at(18.3).mz_ft_lbf > 0.0);
        assert_eq!(at(18.5).mz_ft_lbf, 0.0);
        assert!((-at(18.5).fy_lbf - 800.0).abs() < 1e-9);
        // Mz peaks near 4.8 deg (the brush model's value on dry that the review cites).
        let peak = (1..400)
            .map(|i| 0.05 * i as f64)
            .max_by(|a, b| at(*a).mz_ft_lbf.total_cmp(&at(*b).mz_ft_lbf))
            .unwrap();
        assert!((peak - 4.8).abs() < 0.3, "Mz peaks at {peak} deg");
    }

    #[test]
    fn friction_falls_from_the_peak_to_the_sliding_value_with_sliding_speed() {
        assert_eq!(friction_at(0.8, 0.6, 0.0), 0.8);
        let mut last = 0.8;
        for v in [1.0, 5.0, 15.0, 50.0, 200.0] {
            let mu = friction_at(0.8, 0.6, v);
            assert!(mu < last && mu > 0.6, "{v}: {mu}");
            last = mu;
        }
        assert!((friction_at(0.8, 0.6, SLIDE_DECAY_FPS) - 0.7).abs() < 1e-12);
    }

    #[test]
    fn a_locked_wheel_slides_along_its_patch_velocity_at_the_sliding_friction() {
        // Locked (S = 1) at 150 ft/s with 3.6 deg of slip: the force opposes the patch
        // velocity, whatever the stiffnesses.
        let (u, alpha) = (150.0, 3.6f64.to_radians());
        // The tread, no longer rolling, stops at full sliding (psi = 1) in whatever direction.
        let sl = Slip {
            s: 3.0 * 0.08 / 16.0,
            tan_alpha: 0.0,
            travel: 1.0,
            vs_x_fps: u,
            vs_y_fps: u * alpha.tan(),
            roll_fps: 0.0,
        };
        let f = T.force(1000.0, &sl, 0.08, 0.05);
        let mu = friction_at(0.08, 0.05, u.hypot(u * alpha.tan()));
        assert!((f.fx_lbf.hypot(f.fy_lbf) - mu * 1000.0).abs() < 1e-9);
        assert!((f.fy_lbf / f.fx_lbf - alpha.tan()).abs() < 1e-12, "{f:?}");
        assert_eq!(f.mz_ft_lbf, 0.0);
    }

    #[test]
    fn braking_at_an_anti_skid_slip_takes_most_of_the_grip_from_cornering() {
        // The review's case: ice, 3.6 deg of slip, held at S = 0.12 at 200 ft/s.
        let (u, s, alpha) = (200.0, 0.12, 3.6f64.to_radians());
        let sl = slip(s, alpha.tan(), u);
        let braked = T.force(1000.0, &sl, 0.08, 0.05);
        let free = T.force(1000.0, &slip(0.0, alpha.tan(), u), 0.08, 0.05);
        assert!(-braked.fx_lbf > 2.0 * -braked.fy_lbf, "{braked:?}");
        assert!(
            -braked.fy_lbf < 0.5 * -free.fy_lbf,
            "cornering drops: {braked:?} vs {free:?}"
        );
        // Never beyond the friction in use.
        assert!(braked.fx_lbf.hypot(braked.fy_lbf) <= braked.mu * 1000.0 * (1.0 + 1e-12));
    }

    #[test]
    fn no_slip_leaves_the_friction_circle_and_the_force_is_continuous_in_slip() {
        let mut last: Option<BrushForce> = None;
        for i in 0..=2000 {
            let s = -0.2 + 1.4 * i as f64 / 2000.0;
            for ta in [-0.5, -0.05, 0.0, 0.02, 0.3] {
                let f = T.force(1000.0, &slip(s, ta, 80.0), 0.5, 0.375);
                assert!(f.fx_lbf.hypot(f.fy_lbf) <= f.mu * 1000.0 * (1.0 + 1e-12));
            }
            let f = T.force(1000.0, &slip(s, 0.05, 80.0), 0.5, 0.375);
            if let Some(p) = last {
                let step = (f.fx_lbf - p.fx_lbf).hypot(f.fy_lbf - p.fy_lbf);
                assert!(step < 20.0, "S {s}: step {step} lbf");
            }
            last = Some(f);
        }
    }
}
