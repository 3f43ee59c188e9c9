//! One contact-point model per gear unit, as JSBSim's `FGLGear`: each wheel or skid turns
//! the airframe's motion into its own body-axis force and moment about the c.g., and
//! [`crate::dynamics::Plant::derivative`] sums them, as `FGGroundReactions` does.
//!
//! Axes as in [`crate::dynamics`]: runway frame z down (ground at z = 0), body axes at the
//! c.g.
//!
//! The per-wheel functions are `#[inline]`: this module is its own codegen unit, and
//! without it the calls cost 5-10 % of a plant step against the former inline loop.

use glam::{DMat3, DVec3};

use crate::aircraft::{Caster, Gear, MAX_GEAR, Mount};
use crate::controls::{Controls, steered_wheel_rad};
use crate::dynamics::{State, WheelOutput, wrap_pi};
use crate::fastmath;
use crate::tire::{TireForce, TireModel, TireSigns, V_REG_FPS};

/// One gear unit's fixed data, in body axes.
#[derive(Debug, Clone, Copy)]
pub(crate) struct GearData {
    /// Contact point with the strut extended, body axes from the c.g., ft.
    pub(crate) pos: DVec3,
    /// Tire (or skid friction) parameters.
    pub(crate) tire: TireModel,
    /// How the unit is held in yaw.
    pub(crate) mount: Mount,
    /// Strut spring rate, lbf/ft.
    pub(crate) k: f64,
    /// Strut damping, lbf s/ft.
    pub(crate) c: f64,
    /// Extra friction ratio at full brake.
    pub(crate) brake_mu_max: f64,
}

/// What every gear unit sees at one derivative evaluation: the airframe's motion and the
/// wheel commands.
#[derive(Debug, Clone, Copy)]
pub(crate) struct ContactInputs<'a> {
    /// The airframe state: c.g. height, velocities and each caster's angle and rate.
    pub(crate) x: &'a State,
    /// Body to runway rotation.
    pub(crate) m: DMat3,
    /// Runway to body rotation (the transpose of `m`).
    pub(crate) mt: DMat3,
    /// Bank seen by the tires' camber thrust, rad (0 when no tire has camber thrust).
    pub(crate) bank_rad: f64,
    /// What the applied controls ask of each unit, by slot.
    pub(crate) cmd: &'a [WheelCommand; MAX_GEAR],
    /// The runway surface's friction coefficient: no tire or skid force exceeds `mu_max Fz`.
    pub(crate) mu_max: f64,
}

/// What the applied controls ask of one gear unit (tiller and pedals, brakes, tail-wheel
/// lock), worked out once per [`crate::dynamics::Plant::set_controls`] rather than in each of
/// the step's four derivative evaluations.
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct WheelCommand {
    /// Held straight by the tail-wheel lock ([`Mount::locked_by`]).
    pub(crate) locked: bool,
    /// Castering and turning freely on its pivot ([`Mount::free_caster`]).
    free_caster: bool,
    /// Steering angle of a non-castering unit, rad (0 when it does not steer).
    pub(crate) steer_rad: f64,
    /// `sin` and `cos` of `steer_rad`.
    steer_sin_cos: (f64, f64),
    /// Extra friction ratio from the brakes: the unit's side's brake times `brake_mu_max`.
    brake_mu: f64,
}

/// A castering wheel's integrated angle and rate.
#[derive(Debug, Clone, Copy)]
struct CasterState {
    /// Castering angle relative to the body, rad, positive nose-right.
    angle_rad: f64,
    /// Its rate, rad/s.
    rate_rps: f64,
}

/// Time derivative of a [`CasterState`].
#[derive(Debug, Clone, Copy)]
pub(crate) struct CasterDerivative {
    /// Derivative of the angle, rad/s (zero while held at a stop).
    pub(crate) angle_rps: f64,
    /// Derivative of the rate, rad/s^2.
    pub(crate) rate_rps2: f64,
}

impl CasterDerivative {
    /// A caster held where it is (locked: the state stays at zero).
    const HELD: Self = CasterDerivative {
        angle_rps: 0.0,
        rate_rps2: 0.0,
    };
}

/// Force and moment one gear unit puts on the airframe.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Load {
    /// Force, body axes, lbf.
    pub(crate) force_lbf: DVec3,
    /// Moment about the c.g., body axes, ft lbf.
    pub(crate) moment_ft_lbf: DVec3,
}

/// Everything one gear unit contributes to one derivative evaluation.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Contact {
    /// The load on the airframe; `None` off the ground, so that nothing is added.
    pub(crate) load: Option<Load>,
    /// The caster's derivative; castering wheels only.
    pub(crate) caster: Option<CasterDerivative>,
    /// What the wheel is doing, for reports.
    pub(crate) wheel: WheelOutput,
}

impl Contact {
    /// A unit off the ground: no load, only its steering angle to report.
    #[inline]
    fn airborne(steer_rad: f64, caster: Option<CasterDerivative>) -> Self {
        Contact {
            load: None,
            caster,
            wheel: WheelOutput {
                steer_rad,
                ..WheelOutput::default()
            },
        }
    }
}

/// Horizontal force of the ground on the wheel, runway frame, with its tire-axis parts.
struct GroundForce {
    /// Runway-frame force, lbf (z = 0).
    runway_lbf: DVec3,
    /// The same in the wheel's axes, with slip and aligning moment.
    tire: TireForce,
}

impl GearData {
    /// The unit's data from its checked description, with the aircraft's tire sign convention.
    pub(crate) fn new(g: &Gear, signs: TireSigns) -> Self {
        GearData {
            pos: DVec3::new(g.xn_ft, g.yn_ft, g.zn_ft),
            tire: TireModel {
                y_alpha_per_rad: g.y_alpha_per_rad,
                alpha_max_rad: g.alpha_max_rad,
                mu: g.mu,
                n_alpha_ft_per_rad: g.n_alpha_ft_per_rad,
                y_gamma_per_rad: g.y_gamma_per_rad,
                signs,
            },
            mount: g.mount,
            k: g.strut_stiffness_lbf_per_ft,
            c: g.strut_damping_lbf_s_per_ft,
            brake_mu_max: g.brake_mu_max,
        }
    }

    /// What the controls `c` ask of this unit.
    pub(crate) fn command(&self, c: &Controls) -> WheelCommand {
        let steer_rad = match self.mount {
            Mount::Steerable {
                max_rad,
                rad_per_rudder_rad,
            } => steered_wheel_rad(c, rad_per_rudder_rad, max_rad),
            _ => 0.0,
        };
        WheelCommand {
            locked: self.mount.locked_by(c),
            free_caster: self.mount.free_caster(c),
            steer_rad,
            // sin(+/-0) is +/-0 and cos 1, exactly: no libm call for a unit that does not steer.
            steer_sin_cos: if steer_rad == 0.0 {
                (steer_rad, 1.0)
            } else {
                steer_rad.sin_cos()
            },
            brake_mu: c.brake_at(self.pos.y) * self.brake_mu_max,
        }
    }

    /// The unit's contribution at `inp`; `unit` is its slot in the state's caster arrays
    /// and in `inp.cmd`.
    #[inline]
    pub(crate) fn contact(&self, inp: &ContactInputs, unit: usize) -> Contact {
        let cmd = &inp.cmd[unit];
        let pen = self.penetration(inp);
        let castering = matches!(self.mount, Mount::Castering(_));
        if pen <= 0.0 && !castering {
            // Nothing else to evaluate: only a castering wheel moves while off the ground.
            return Contact::airborne(cmd.steer_rad, None);
        }
        let vp_body = inp.x.vel_fps + inp.x.omega_rps.cross(self.pos);
        let (steer, caster_d) = self.steer(inp, cmd, unit, vp_body);
        if pen <= 0.0 {
            return Contact::airborne(steer, caster_d);
        }
        let vp = inp.m * vp_body;
        let fz = self.strut_load(pen, vp.z);
        let ground = self.ground_force(inp, cmd, steer, fz, vp);
        let load = self.airframe_load(inp, cmd, pen, fz, &ground);
        Contact {
            load: Some(load),
            caster: caster_d,
            wheel: WheelOutput {
                fz_lbf: fz,
                fy_lbf: ground.tire.fy_lbf,
                fx_lbf: ground.tire.fx_lbf,
                slip_rad: ground.tire.slip_rad,
                steer_rad: steer,
            },
        }
    }

    /// How far the extended contact point is below the runway, ft (> 0 in contact).
    #[inline]
    fn penetration(&self, inp: &ContactInputs) -> f64 {
        inp.x.pos_ft.z + inp.m.row(2).dot(self.pos)
    }

    /// The wheel's angle to the body and, castering, that angle's derivative; the caster
    /// state is read only here, so that other units skip the loads.
    #[inline]
    fn steer(
        &self,
        inp: &ContactInputs,
        cmd: &WheelCommand,
        unit: usize,
        vp_body: DVec3,
    ) -> (f64, Option<CasterDerivative>) {
        match self.mount {
            // Locked straight: a fixed wheel, its caster state held (at zero, see
            // `Plant::set_controls`).
            _ if cmd.locked => (0.0, Some(CasterDerivative::HELD)),
            Mount::Castering(cs) => {
                let x = CasterState {
                    angle_rad: inp.x.caster_rad[unit],
                    rate_rps: inp.x.caster_rate_rps[unit],
                };
                (x.angle_rad, Some(caster_derivative(&cs, x, vp_body)))
            }
            _ => (cmd.steer_rad, None),
        }
    }

    /// Vertical load of the strut, spring plus damper, lbf; the ground only pushes.
    #[inline]
    fn strut_load(&self, pen: f64, sink_fps: f64) -> f64 {
        (self.k * pen + self.c * sink_fps).max(0.0)
    }

    /// The ground's horizontal force: the tire model for a rolling wheel, Coulomb friction
    /// for a skid or a wheel whose heading is (nearly) vertical.
    #[inline]
    fn ground_force(
        &self,
        inp: &ContactInputs,
        cmd: &WheelCommand,
        steer: f64,
        fz: f64,
        vp: DVec3,
    ) -> GroundForce {
        // The wheel's rolling direction in the runway frame; the body X axis when unsteered.
        let heading = if steer == 0.0 {
            inp.m.x_axis
        } else {
            // A caster's angle is state; a steered wheel's is the command's.
            let (sn, cs) = if matches!(self.mount, Mount::Castering(_)) {
                steer.sin_cos()
            } else {
                cmd.steer_sin_cos
            };
            inp.m * DVec3::new(cs, sn, 0.0)
        };
        let fwd_len = heading.truncate().length();
        if matches!(self.mount, Mount::Skid) || fwd_len < 1e-6 {
            self.sliding_force(inp, fz, vp)
        } else {
            self.rolling_force(inp, cmd, fz, vp, heading, fwd_len)
        }
    }

    /// Coulomb friction opposing the horizontal motion, regularized near standstill; the
    /// sliding coefficient is capped by the surface's `mu_max`.
    #[inline]
    fn sliding_force(&self, inp: &ContactInputs, fz: f64, vp: DVec3) -> GroundForce {
        let vh = DVec3::new(vp.x, vp.y, 0.0);
        let len = vh.length();
        let scale = self.tire.mu.min(inp.mu_max) * fz / len.max(V_REG_FPS);
        GroundForce {
            runway_lbf: -scale * vh,
            tire: TireForce {
                fx_lbf: scale * len,
                fy_lbf: 0.0,
                mz_ft_lbf: 0.0,
                slip_rad: 0.0,
            },
        }
    }

    /// Tire forces in the wheel's ground-plane axes, turned into the runway frame.
    #[inline]
    fn rolling_force(
        &self,
        inp: &ContactInputs,
        cmd: &WheelCommand,
        fz: f64,
        vp: DVec3,
        heading: DVec3,
        fwd_len: f64,
    ) -> GroundForce {
        let inv_len = 1.0 / fwd_len;
        let fwd = DVec3::new(heading.x * inv_len, heading.y * inv_len, 0.0);
        let right = DVec3::new(-fwd.y, fwd.x, 0.0);
        let tf = self.tire.forces(
            fz,
            vp.dot(fwd),
            vp.dot(right),
            inp.bank_rad,
            cmd.brake_mu,
            inp.mu_max,
        );
        GroundForce {
            runway_lbf: fwd * tf.fx_lbf + right * tf.fy_lbf,
            tire: tf,
        }
    }

    /// The ground force and strut load in body axes, acting at the compressed contact point.
    /// The tire's aligning moment reaches the airframe only through a wheel fixed (or
    /// steered, or a castering wheel held locked) in yaw: a free castering wheel turns on a
    /// pivot, which passes no moment about its axis, only the force.
    #[inline]
    fn airframe_load(
        &self,
        inp: &ContactInputs,
        cmd: &WheelCommand,
        pen: f64,
        fz: f64,
        g: &GroundForce,
    ) -> Load {
        let force = inp.mt * (g.runway_lbf + DVec3::new(0.0, 0.0, -fz));
        // Runway-frame vertical expressed in body axes.
        let down = inp.mt.z_axis;
        let point = self.pos - pen * down;
        let aligning = if cmd.free_caster {
            0.0
        } else {
            g.tire.mz_ft_lbf
        };
        Load {
            force_lbf: force,
            moment_ft_lbf: point.cross(force) + aligning * down,
        }
    }
}

/// Second-order castering toward the wheel's direction of motion, with the spring fading
/// out near standstill, held against a stop it is pushed into.
#[inline]
fn caster_derivative(cs: &Caster, x: CasterState, vp_body: DVec3) -> CasterDerivative {
    let (psi, rate) = (x.angle_rad, x.rate_rps);
    let sp = vp_body.truncate().length();
    let eq = fastmath::atan2(vp_body.y, vp_body.x);
    let s = sp / (sp + V_REG_FPS);
    let mut acc = s * cs.omega_rad_per_s.powi(2) * wrap_pi(eq - psi)
        - 2.0 * cs.zeta * cs.omega_rad_per_s * rate;
    let mut rate_eff = rate;
    if (psi >= cs.stop_rad && acc > 0.0 && rate >= 0.0)
        || (psi <= -cs.stop_rad && acc < 0.0 && rate <= 0.0)
    {
        acc = 0.0;
        rate_eff = 0.0;
    }
    CasterDerivative {
        angle_rps: rate_eff,
        rate_rps2: acc,
    }
}
