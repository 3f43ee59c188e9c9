//! JSBSim's contact law (`FGLGear`, src/models/FGLGear.cpp of JSBSim, commit 0b688c80), the
//! aircraft file's `tire_model = "jsbsim"`: the side-force coefficient from Pacejka's magic
//! formula on the wheel slip in degrees, the rolling/brake coefficient, and the strut with
//! separate compression and rebound damping laws. `docs/physics.md`, "JSBSim's contact",
//! gives the equations with the source lines and says where the plant's representation
//! differs from JSBSim's (a force law in the plant's RK4 for JSBSim's projected Gauss-Seidel
//! constraint solve).

use serde::{Deserialize, Serialize};

use crate::controls::Controls;

/// Stiffness factor B of FGLGear's magic formula, per deg of slip (FGLGear.cpp:228).
pub const MAGIC_B_PER_DEG: f64 = 0.06;
/// Shape factor C of FGLGear's magic formula (FGLGear.cpp:229).
pub const MAGIC_C: f64 = 2.8;
/// Curvature factor E of FGLGear's magic formula (FGLGear.cpp:231).
pub const MAGIC_E: f64 = 1.03;

/// FGLGear's side-force coefficient at wheel slip `slip_deg` (deg) with peak factor
/// `peak` (D, the unit's static friction; FGLGear.cpp:230, :611-612):
/// `D sin(C atan(B x - E (B x - atan(B x))))`, before the surface factor.
#[inline]
pub fn magic_formula(slip_deg: f64, peak: f64) -> f64 {
    let bx = MAGIC_B_PER_DEG * slip_deg;
    peak * (MAGIC_C * (bx - MAGIC_E * (bx - bx.atan())).atan()).sin()
}

/// Slope of [`magic_formula`] at zero slip, per rad of slip: `D C B 180/pi`.
pub fn magic_slope_per_rad(peak: f64) -> f64 {
    peak * MAGIC_C * MAGIC_B_PER_DEG * 180.0 / std::f64::consts::PI
}

/// How a strut damper's force grows with the strut's speed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum DampingLaw {
    /// `b |v|` (FGLGear's `dtLinear`), `b` in lbf s/ft.
    Linear,
    /// `b v^2` (FGLGear's `dtSquare`, `<damping_coeff type="SQUARE">`), `b` in lbf s^2/ft^2.
    Square,
}

/// One direction of a strut's damping: its law and coefficient.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Damping {
    /// The law.
    pub law: DampingLaw,
    /// The coefficient: lbf s/ft for [`DampingLaw::Linear`], lbf s^2/ft^2 for
    /// [`DampingLaw::Square`].
    pub coeff: f64,
}

impl Damping {
    /// The damper's force magnitude at strut speed `speed_fps` (either sign), lbf.
    #[inline]
    fn magnitude(self, speed_fps: f64) -> f64 {
        match self.law {
            DampingLaw::Linear => self.coeff * speed_fps.abs(),
            DampingLaw::Square => self.coeff * speed_fps * speed_fps,
        }
    }
}

/// Which brake command acts on a unit (`<brake_group>`, FGLGear.cpp:204-217; NOSE and TAIL
/// are mapped to CENTER there, "not supported by FGFCS").
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum BrakeGroup {
    /// The left brake, `fcs/left-brake-cmd-norm` ([`Controls::brake_left`]).
    Left,
    /// The right brake, `fcs/right-brake-cmd-norm` ([`Controls::brake_right`]).
    Right,
    /// The center brake, `fcs/center-brake-cmd-norm` ([`Controls::brake_center`]); not the
    /// pedals.
    Center,
    /// No brake.
    None,
}

impl BrakeGroup {
    /// The brake position (0..=1) this group takes from `c`: FGLGear's
    /// `in.BrakePos[eBrakeGrp]` (FGLGear.cpp:593), the array FGFCS's `SetLBrake`, `SetRBrake`
    /// and `SetCBrake` write (FGFCS.h:523-531). JSBSim itself has no parking brake: a host
    /// applies one through these commands (FlightGear's interface as a floor on the left and
    /// right brakes, the center brake held at 0; JSBSim's examples/FlightGear.cxx:606-621).
    #[inline]
    pub fn position(self, c: &Controls) -> f64 {
        match self {
            BrakeGroup::Left => c.brake_left,
            BrakeGroup::Right => c.brake_right,
            BrakeGroup::Center => c.brake_center,
            BrakeGroup::None => 0.0,
        }
    }
}

/// Whether a contact is a tire or a piece of structure (FGLGear's `ctBOGEY`/`ctSTRUCTURE`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ContactType {
    /// A tire: roll and side friction bounds, strut along the body z axis.
    Bogey,
    /// A skid or bumper: the same friction in every direction, compression along the
    /// ground normal.
    Structure,
}

/// One unit's FGLGear parameters (dimensionless frictions, strut in lbf and ft).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JsbsimContact {
    /// Tire or structure.
    pub contact_type: ContactType,
    /// `<static_friction>`: the magic formula's peak and the static friction of a structure.
    pub static_friction: f64,
    /// `<dynamic_friction>`: a sliding structure's friction.
    pub dynamic_friction: f64,
    /// `<rolling_friction>`.
    pub rolling_friction: f64,
    /// `<brake_group>`.
    pub brake_group: BrakeGroup,
    /// `<spring_coeff>`, lbf/ft.
    pub spring_lbf_per_ft: f64,
    /// `<damping_coeff>`: damping while the strut compresses.
    pub damping: Damping,
    /// `<damping_coeff_rebound>`: damping while it extends.
    pub rebound: Damping,
}

/// The surface's friction factors (JSBSim's `FGSurface` `staticFFactor`, `rollingFFactor`;
/// both 1 on JSBSim's default ground).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SurfaceFactors {
    /// Scales the static and dynamic frictions, the magic formula and the brake's share.
    pub static_f_factor: f64,
    /// Scales the rolling friction.
    pub rolling_f_factor: f64,
}

impl JsbsimContact {
    /// Strut force along the strut, lbf, at compression `compress_ft` and compression speed
    /// `speed_fps` (positive compressing): spring `k x` plus the compression or rebound
    /// damper, never pulling (FGLGear.cpp:629-648, with FGLGear's sign flipped so that a push
    /// is positive).
    #[inline]
    pub fn strut_force_lbf(&self, compress_ft: f64, speed_fps: f64) -> f64 {
        let damp = if speed_fps >= 0.0 {
            self.damping.magnitude(speed_fps)
        } else {
            -self.rebound.magnitude(speed_fps)
        };
        (self.spring_lbf_per_ft * compress_ft + damp).max(0.0)
    }

    /// FGLGear's `BrakeFCoeff` at brake position `brake` (0..=1) (FGLGear.cpp:590-593):
    /// `rollingFFactor rolling + brake staticFFactor (static - rolling)`.
    #[inline]
    pub fn brake_coeff(&self, brake: f64, f: SurfaceFactors) -> f64 {
        let b = if self.brake_group == BrakeGroup::None {
            0.0
        } else {
            brake
        };
        f.rolling_f_factor * self.rolling_friction
            + b * f.static_f_factor * (self.static_friction - self.rolling_friction)
    }

    /// FGLGear's `FCoeff` at slip `slip_deg` (FGLGear.cpp:611-614): the magic formula times
    /// the surface's static factor.
    #[inline]
    pub fn side_coeff(&self, slip_deg: f64, f: SurfaceFactors) -> f64 {
        magic_formula(slip_deg, self.static_friction) * f.static_f_factor
    }

    /// Forces of a tire at speed with normal load `fz_lbf` whose contact point moves at
    /// `u_fps` along and `v_fps` across (to the right of) the wheel, brake position `brake`:
    /// the values FGLGear's Lagrange multipliers take on their bounds when the contact point
    /// moves (FGLGear.cpp:723-740): side `-FCoeff(slip) Fz` with `slip = atan2(v, |u|)` in deg
    /// (FGLGear.cpp:463; it opposes the lateral velocity), roll `-BrakeFCoeff Fz` against the
    /// rolling direction (regularized through zero by `tanh(u / V_REG)`). Returns
    /// `(fx, fy, slip_rad)`.
    #[inline]
    pub fn tire_forces(
        &self,
        fz_lbf: f64,
        u_fps: f64,
        v_fps: f64,
        brake: f64,
        f: SurfaceFactors,
    ) -> (f64, f64, f64) {
        let slip = if u_fps == 0.0 && v_fps == 0.0 {
            0.0
        } else {
            v_fps.atan2(u_fps.abs())
        };
        let fy = -self.side_coeff(slip.to_degrees(), f) * fz_lbf;
        let fx = -self.brake_coeff(brake, f)
            * fz_lbf
            * crate::fastmath::tanh(u_fps / crate::tire::V_REG_FPS);
        (fx, fy, slip)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn dry() -> SurfaceFactors {
        SurfaceFactors {
            static_f_factor: 1.0,
            rolling_f_factor: 1.0,
        }
    }

    fn unit() -> JsbsimContact {
        JsbsimContact {
            contact_type: ContactType::Bogey,
            static_friction: 0.8,
            dynamic_friction: 0.5,
            rolling_friction: 0.02,
            brake_group: BrakeGroup::Left,
            spring_lbf_per_ft: 5400.0,
            damping: Damping {
                law: DampingLaw::Linear,
                coeff: 1600.0,
            },
            rebound: Damping {
                law: DampingLaw::Square,
                coeff: 800.0,
            },
        }
    }

    #[test]
    fn the_slope_at_zero_slip_is_d_c_b_per_degree() {
        // Central difference of the formula itself, against the closed form D C B per deg.
        let d = 0.8;
        let h = 1e-5;
        let slope = (magic_formula(h, d) - magic_formula(-h, d)) / (2.0 * h);
        let want = 0.8 * 2.8 * 0.06;
        assert!((slope - want).abs() < 1e-8, "{slope} vs {want}");
        assert!((magic_slope_per_rad(d) - want * 180.0 / std::f64::consts::PI).abs() < 1e-12);
    }

    #[test]
    fn the_peak_is_d_where_the_slope_vanishes() {
        // Bisection on the numerical derivative between 1 and 60 deg.
        let d = 0.8;
        let deriv = |x: f64| (magic_formula(x + 1e-6, d) - magic_formula(x - 1e-6, d)) / 2e-6;
        let (mut lo, mut hi) = (1.0, 60.0);
        assert!(deriv(lo) > 0.0 && deriv(hi) < 0.0);
        for _ in 0..100 {
            let mid = 0.5 * (lo + hi);
            if deriv(mid) > 0.0 {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        let peak = magic_formula(lo, d);
        assert!((peak - d).abs() < 1e-9, "peak {peak} at {lo} deg");
        // Nowhere in +/-90 deg does it exceed D.
        for i in -900..=900 {
            let x = 0.1 * i as f64;
            assert!(magic_formula(x, d).abs() <= d + 1e-12);
        }
    }

    #[test]
    fn odd_in_slip_and_opposing_the_lateral_velocity() {
        let t = unit();
        for i in 1..90 {
            let x = i as f64;
            assert_eq!(magic_formula(-x, 0.8), -magic_formula(x, 0.8));
            let v = 40.0 * x.to_radians().tan();
            let (_, fy_r, _) = t.tire_forces(1000.0, 40.0, v, 0.0, dry());
            let (_, fy_l, _) = t.tire_forces(1000.0, 40.0, -v, 0.0, dry());
            assert!(fy_r < 0.0 && fy_l > 0.0, "{x} deg: {fy_r} {fy_l}");
            // Backward rolling: still against the side velocity.
            let (_, fy_b, _) = t.tire_forces(1000.0, -40.0, v, 0.0, dry());
            assert!(fy_b < 0.0);
        }
    }

    #[test]
    fn rolling_and_full_brake_coefficients() {
        let t = unit();
        let fz = 1000.0;
        let (fx, fy, _) = t.tire_forces(fz, 60.0, 0.0, 0.0, dry());
        assert!((fx + 0.02 * fz).abs() < 1e-9 && fy == 0.0, "{fx}");
        // Full brake: the static friction, rolling + (static - rolling).
        let (fx, _, _) = t.tire_forces(fz, 60.0, 0.0, 1.0, dry());
        assert!((fx + 0.8 * fz).abs() < 1e-9, "{fx}");
        // Half brake on a surface of half the grip: 0.02 + 0.5 * 0.5 * 0.78.
        let half = SurfaceFactors {
            static_f_factor: 0.5,
            rolling_f_factor: 1.0,
        };
        assert!((t.brake_coeff(0.5, half) - (0.02 + 0.25 * 0.78)).abs() < 1e-12);
        // No brake group, no brake.
        let nb = JsbsimContact {
            brake_group: BrakeGroup::None,
            ..t
        };
        assert_eq!(nb.brake_coeff(1.0, dry()), 0.02);
    }

    #[test]
    fn the_strut_damps_compression_and_rebound_by_their_own_laws_and_never_pulls() {
        let t = unit();
        let x = 0.1;
        assert_eq!(t.strut_force_lbf(x, 0.0), 540.0);
        // Compressing at 0.2 ft/s: linear 1600 * 0.2.
        assert!((t.strut_force_lbf(x, 0.2) - (540.0 + 320.0)).abs() < 1e-9);
        // Extending at 0.2 ft/s: square law 800 * 0.04.
        assert!((t.strut_force_lbf(x, -0.2) - (540.0 - 32.0)).abs() < 1e-9);
        // Extending fast: the damper would pull; the strut gives nothing.
        assert_eq!(t.strut_force_lbf(x, -2.0), 0.0);
    }
}
