//! One contact-point model per gear unit, as JSBSim's `FGLGear`: each wheel or skid turns
//! the airframe's motion into its own body-axis force and moment about the c.g., and
//! [`crate::dynamics::Plant::derivative`] sums them, as `FGGroundReactions` does.
//!
//! Axes as in [`crate::dynamics`]: runway frame z down (ground at z = 0), body axes at the
//! c.g.
//!
//! The per-wheel functions are `#[inline]`: this module is its own codegen unit, and
//! without it the calls cost 5-10 % of a plant step against the former inline loop.

mod brush;

use glam::{DMat3, DVec2, DVec3};

use crate::aircraft::{Caster, Gear, MAX_GEAR, Mount};
use crate::controls::{Controls, steered_wheel_rad};
use crate::fastmath;
use crate::jsbsim::{ContactType, JsbsimContact, SurfaceFactors};
use crate::state::{State, WheelOutput, wrap_pi};
use crate::surface::Runway;
use crate::tire::{TireForce, TireModel, TireSigns, V_REG_FPS};
use crate::units::G_FPS2;
use crate::wheel::WheelBrake;

pub(crate) use brush::WheelData;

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
    /// JSBSim's contact law, which replaces the tire, strut and brake above when present.
    pub(crate) jsbsim: Option<JsbsimContact>,
    /// The spinning wheel of the brush law, which replaces the tire's friction circle and the
    /// brake above when present.
    pub(crate) wheel: Option<WheelData>,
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
    /// The runway's peak (static) and sliding friction: no tire or skid force exceeds
    /// `mu_max Fz`; a locked wheel or a sliding skid gets `mu_slide Fz`.
    pub(crate) runway: Runway,
    /// Each brush-law wheel's brake torque, lock and spin sign over the step, by slot.
    pub(crate) brakes: &'a [WheelBrake; MAX_GEAR],
}

/// What the applied controls ask of one gear unit (tiller and pedals, brakes, tail-wheel
/// lock), worked out once per [`crate::dynamics::Plant::set_controls`] rather than in each of
/// the step's four derivative evaluations.
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct WheelCommand {
    /// Held straight by the tail-wheel lock ([`Mount::locked_by`]).
    pub(crate) locked: bool,
    /// Steering angle of a non-castering unit, rad (0 when it does not steer).
    pub(crate) steer_rad: f64,
    /// `sin` and `cos` of `steer_rad`.
    pub(crate) steer_sin_cos: (f64, f64),
    /// Extra friction ratio from the brakes: the unit's side's brake times `brake_mu_max`.
    pub(crate) brake_mu: f64,
    /// Brake position of the unit's brake group, 0..=1 (`tire_model = "jsbsim"` units).
    brake_pos: f64,
    /// Pedal of the unit's side, 0..=1 (`tire_model = "brush"` units).
    pub(crate) pedal: f64,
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
    /// Whether the wheel is held against a stop (or locked): it then acts as a wheel fixed
    /// at that angle, and its aligning moment reaches the airframe through the stop.
    pub(crate) pinned: bool,
}

impl CasterDerivative {
    /// A caster held where it is (locked: the state stays at zero).
    const HELD: Self = CasterDerivative {
        angle_rps: 0.0,
        rate_rps2: 0.0,
        pinned: true,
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
    /// Derivative of the contact's static-friction deflection ([`State::stick_ft`]), ft/s.
    pub(crate) stick_fps: DVec2,
    /// What the wheel is doing, for reports.
    pub(crate) wheel: WheelOutput,
    /// Derivative of the wheel's spin, rad/s^2 (brush-law rolling units).
    pub(crate) spin_radps2: f64,
}

impl Contact {
    /// A unit off the ground: no load, only its steering angle to report.
    /// Its static-friction deflection relaxes (the tire unloads).
    #[inline]
    pub(crate) fn airborne(
        steer_rad: f64,
        caster: Option<CasterDerivative>,
        stick_ft: DVec2,
    ) -> Self {
        Contact {
            load: None,
            caster,
            stick_fps: -STICK_RELAX_PER_S * stick_ft,
            wheel: WheelOutput {
                steer_rad,
                ..WheelOutput::default()
            },
            spin_radps2: 0.0,
        }
    }
}

/// Horizontal force of the ground on the wheel, runway frame, with its tire-axis parts.
pub(crate) struct GroundForce {
    /// Runway-frame force, lbf (z = 0).
    pub(crate) runway_lbf: DVec3,
    /// The same in the wheel's axes, with slip and aligning moment.
    pub(crate) tire: TireForce,
    /// Derivative of the static-friction deflection, ft/s.
    pub(crate) stick_fps: DVec2,
}

/// The ground under one unit at one evaluation.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Ground {
    /// How far the extended contact point is below the ground, along its normal, ft (> 0 in
    /// contact).
    pub(crate) pen_ft: f64,
    /// The ground's cross slope `dz/dy` there (0 without a crown).
    pub(crate) tilt: f64,
}

impl Ground {
    /// The rate at which the contact point sinks into the ground, ft/s, from its runway-frame
    /// velocity `vp`: along the ground's normal on a crowned runway.
    #[inline]
    pub(crate) fn sink_rate(&self, vp: DVec3) -> f64 {
        if self.tilt == 0.0 {
            vp.z
        } else {
            (vp.z - self.tilt * vp.y) / (1.0 + self.tilt * self.tilt).sqrt()
        }
    }

    /// The ground's push `fz` on the contact, runway frame: along the ground's normal
    /// (straight up without a crown).
    #[inline]
    pub(crate) fn normal_force(&self, fz: f64) -> DVec3 {
        if self.tilt == 0.0 {
            DVec3::new(0.0, 0.0, -fz)
        } else {
            let k = fz / (1.0 + self.tilt * self.tilt).sqrt();
            DVec3::new(0.0, self.tilt * k, -k)
        }
    }
}

/// Deflection of a contact's static friction at breakaway, ft: the tread moves this far
/// under a push of the whole friction limit before it slides (about 9 mm, the order of an
/// aircraft tire's lateral deflection before its footprint slips).
pub const STICK_BREAKAWAY_FT: f64 = 0.03;

/// Contact-patch speed below which static friction alone acts, ft/s.
pub const STICK_FULL_FPS: f64 = 0.5;

/// Contact-patch speed from which the tire law alone acts, ft/s: between
/// [`STICK_FULL_FPS`] and this the two blend smoothly; above it nothing of static friction
/// is left.
pub const STICK_OFF_FPS: f64 = 1.5;

/// Rolling speed below which the tread's side deflection does not relax, ft/s: a wheel that
/// only trembles back and forth at a standstill (about 0.005 ft/s under turbulence) rolls
/// nowhere, and relaxing with it would let the aircraft drift.
pub const STICK_ROLL_FROM_FPS: f64 = 0.05;

/// Rate at which a contact's static-friction deflection relaxes off the ground or above
/// [`STICK_OFF_FPS`], 1/s.
pub const STICK_RELAX_PER_S: f64 = 50.0;

/// Weight of static friction at contact-patch speed `s_fps`: 1 below [`STICK_FULL_FPS`], 0
/// from [`STICK_OFF_FPS`], a smoothstep between.
#[inline]
pub fn stick_weight(s_fps: f64) -> f64 {
    if s_fps <= STICK_FULL_FPS {
        1.0
    } else if s_fps >= STICK_OFF_FPS {
        0.0
    } else {
        let t = (STICK_OFF_FPS - s_fps) / (STICK_OFF_FPS - STICK_FULL_FPS);
        t * t * (3.0 - 2.0 * t)
    }
}

impl GearData {
    /// The unit's data from its checked description, with the aircraft's tire sign convention.
    pub(crate) fn new(g: &Gear, signs: TireSigns) -> Self {
        let wheel = g.wheel.map(|w| WheelData::new(&w, g, signs));
        GearData {
            pos: DVec3::new(g.xn_ft, g.yn_ft, g.zn_ft),
            tire: TireModel {
                y_alpha_per_rad: g.y_alpha_per_rad,
                alpha_max_rad: g.alpha_max_rad,
                mu: g.mu,
                n_alpha_ft_per_rad: g.n_alpha_ft_per_rad,
                y_gamma_per_rad: g.y_gamma_per_rad,
                signs,
                anti_skid: g.anti_skid,
            },
            mount: g.mount,
            k: g.strut_stiffness_lbf_per_ft,
            c: g.strut_damping_lbf_s_per_ft,
            brake_mu_max: g.brake_mu_max,
            jsbsim: g.jsbsim,
            wheel,
        }
    }

    /// What the controls `c` ask of this unit.
    #[inline]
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
            steer_rad,
            // sin(+/-0) is +/-0 and cos 1, exactly: no libm call for a unit that does not steer.
            steer_sin_cos: if steer_rad == 0.0 {
                (steer_rad, 1.0)
            } else {
                steer_rad.sin_cos()
            },
            brake_mu: c.brake_at(self.pos.y) * self.brake_mu_max,
            brake_pos: self.jsbsim.map_or(0.0, |j| j.brake_group.position(c)),
            pedal: c.brake_at(self.pos.y),
        }
    }

    /// `cmd` with the autobrake's pedal `autobrake` (the larger of it and the pilot's acts) and,
    /// for a failed brake (`inop`), no braking at all, under every law.
    #[inline]
    pub(crate) fn with_brake_systems(
        &self,
        mut cmd: WheelCommand,
        autobrake: f64,
        inop: bool,
    ) -> WheelCommand {
        if inop {
            cmd.brake_mu = 0.0;
            cmd.brake_pos = 0.0;
            cmd.pedal = 0.0;
        } else if autobrake > cmd.pedal {
            cmd.pedal = autobrake;
            cmd.brake_mu = autobrake * self.brake_mu_max;
            if self
                .jsbsim
                .is_some_and(|j| j.brake_group != crate::jsbsim::BrakeGroup::None)
            {
                cmd.brake_pos = cmd.brake_pos.max(autobrake);
            }
        }
        cmd
    }

    /// The unit's contribution at `inp`; `unit` is its slot in the state's caster and
    /// static-friction arrays and in `inp.cmd`.
    #[inline]
    pub(crate) fn contact(&self, inp: &ContactInputs, unit: usize) -> Contact {
        if let Some(j) = &self.jsbsim {
            return self.contact_jsbsim(inp, unit, j);
        }
        if let Some(w) = &self.wheel {
            return self.contact_brush(inp, unit, w);
        }
        let cmd = &inp.cmd[unit];
        let stick = inp.x.stick_ft[unit];
        let under = self.ground(inp);
        let castering = matches!(self.mount, Mount::Castering(_));
        if under.pen_ft <= 0.0 && !castering {
            // Nothing else to evaluate: only a castering wheel moves while off the ground.
            return Contact::airborne(cmd.steer_rad, None, stick);
        }
        let vp_body = inp.x.vel_fps + inp.x.omega_rps.cross(self.pos);
        let (steer, caster_d) = self.steer(inp, cmd, unit, vp_body);
        if under.pen_ft <= 0.0 {
            return Contact::airborne(steer, caster_d, stick);
        }
        let vp = inp.m * vp_body;
        let fz = self.strut_load(under.pen_ft, under.sink_rate(vp));
        let ground = self.ground_force(inp, cmd, steer, fz, vp, stick);
        let pinned = caster_d.is_none_or(|c| c.pinned);
        let load = self.airframe_load(inp, pinned, &under, fz, &ground);
        Contact {
            load: Some(load),
            caster: caster_d,
            stick_fps: ground.stick_fps,
            wheel: WheelOutput {
                fz_lbf: fz,
                fy_lbf: ground.tire.fy_lbf,
                fx_lbf: ground.tire.fx_lbf,
                slip_rad: ground.tire.slip_rad,
                steer_rad: steer,
                ..WheelOutput::default()
            },
            spin_radps2: 0.0,
        }
    }

    /// The ground under the unit: how far the extended contact point is below it and the
    /// ground's cross slope there, worked out once per evaluation.
    #[inline]
    pub(crate) fn ground(&self, inp: &ContactInputs) -> Ground {
        let z = inp.x.pos_ft.z + inp.m.row(2).dot(self.pos);
        if inp.runway.cross_slope_pct == 0.0 {
            return Ground {
                pen_ft: z,
                tilt: 0.0,
            };
        }
        let (depth, tilt) = inp
            .runway
            .crown_ft(inp.x.pos_ft.y + inp.m.row(1).dot(self.pos));
        Ground {
            pen_ft: (z - depth) / (1.0 + tilt * tilt).sqrt(),
            tilt,
        }
    }

    /// The wheel's rolling direction and its right, horizontal unit vectors of the runway
    /// frame, for a wheel at `steer` to the body (a caster's angle is state, a steered wheel's
    /// the command's); `None` when the heading is (nearly) vertical.
    #[inline]
    pub(crate) fn ground_axes(
        &self,
        m: &DMat3,
        cmd: &WheelCommand,
        steer: f64,
    ) -> Option<(DVec3, DVec3)> {
        // The body X axis when unsteered.
        let heading = if steer == 0.0 {
            m.x_axis
        } else {
            let (sn, cs) = if matches!(self.mount, Mount::Castering(_)) {
                steer.sin_cos()
            } else {
                cmd.steer_sin_cos
            };
            *m * DVec3::new(cs, sn, 0.0)
        };
        let fwd_len = heading.truncate().length();
        if fwd_len < 1e-6 {
            return None;
        }
        let inv_len = 1.0 / fwd_len;
        let fwd = DVec3::new(heading.x * inv_len, heading.y * inv_len, 0.0);
        Some((fwd, DVec3::new(-fwd.y, fwd.x, 0.0)))
    }

    /// The wheel's angle to the body and, castering, that angle's derivative; the caster
    /// state is read only here, so that other units skip the loads.
    #[inline]
    pub(crate) fn steer(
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
    pub(crate) fn strut_load(&self, pen: f64, sink_fps: f64) -> f64 {
        (self.k * pen + self.c * sink_fps).max(0.0)
    }

    /// The ground's horizontal force: the tire model for a rolling wheel, Coulomb friction
    /// for a skid, each blended at low speed with the contact's static friction; plain
    /// Coulomb friction for a wheel whose heading is (nearly) vertical.
    #[inline]
    fn ground_force(
        &self,
        inp: &ContactInputs,
        cmd: &WheelCommand,
        steer: f64,
        fz: f64,
        vp: DVec3,
        stick: DVec2,
    ) -> GroundForce {
        let Some((fwd, right)) = self.ground_axes(&inp.m, cmd, steer) else {
            return self.coulomb_force(inp, fz, vp, stick);
        };
        let (u, v) = (vp.dot(fwd), vp.dot(right));
        let rolling = !matches!(self.mount, Mount::Skid);
        // No libm `hypot` in the step: the speeds here are far from overflow.
        let speed2 = u * u + v * v;
        let mut tf = if rolling {
            self.tire
                .forces(fz, u, v, inp.bank_rad, cmd.brake_mu, &inp.runway)
        } else {
            let k = -self.tire.mu.min(inp.runway.mu_slide) * fz / speed2.sqrt().max(V_REG_FPS);
            TireForce {
                fx_lbf: k * u,
                fy_lbf: k * v,
                ..TireForce::default()
            }
        };
        // Most of a run is above the fade-out speed: no square root there.
        let w = if speed2 >= STICK_OFF_FPS * STICK_OFF_FPS {
            0.0
        } else {
            stick_weight(speed2.sqrt())
        };
        let stick_fps = if w > 0.0 {
            let (f, dz) = self.static_friction(inp, cmd, rolling, fz, u, v, stick);
            tf.fx_lbf = w * f.x + (1.0 - w) * tf.fx_lbf;
            tf.fy_lbf = w * f.y + (1.0 - w) * tf.fy_lbf;
            tf.mz_ft_lbf *= 1.0 - w;
            dz
        } else {
            -STICK_RELAX_PER_S * stick
        };
        GroundForce {
            runway_lbf: fwd * tf.fx_lbf + right * tf.fy_lbf,
            tire: tf,
            stick_fps,
        }
    }

    /// Static friction of the contact at rest and creeping, in the wheel's axes: an
    /// elasto-plastic bristle per axis (Dupont, Hayward, Armstrong and Altpeter, IEEE TAC
    /// 47(5), 2002: LuGre without its drift), `dz/dt = v - a(z, v) |v| z / z_b` with the plastic
    /// share `a` ([`plastic_share`]), force `-Fz (k z + c dz/dt)` with `k = limit / z_b` per unit load
    /// ([`STICK_BREAKAWAY_FT`]) and critical damping `c = 2 sqrt(k / g)`, so that a push below
    /// the limit is held with no drift and a larger one slides at the limit. Along a rolling
    /// wheel the limit is what the brake (and rolling friction) holds, at most the surface's
    /// peak; across it the peak, with the tread relaxing as the wheel rolls (faster than
    /// [`STICK_ROLL_FROM_FPS`]) over a length `y_alpha z_b / limit`, so that a slowly rolling
    /// wheel corners as the tire law does.
    /// A skid holds `min(mu, mu_max)` both ways. Returns the force (x along, y across the
    /// wheel, lbf, within the friction circle) and `dz/dt`.
    #[allow(clippy::too_many_arguments)]
    #[inline]
    fn static_friction(
        &self,
        inp: &ContactInputs,
        cmd: &WheelCommand,
        rolling: bool,
        fz: f64,
        u: f64,
        v: f64,
        z: DVec2,
    ) -> (DVec2, DVec2) {
        let (lim_x, lim_y) = if rolling {
            (
                (self.tire.mu + cmd.brake_mu).min(inp.runway.mu_max),
                inp.runway.mu_max,
            )
        } else {
            let mu = self.tire.mu.min(inp.runway.mu_max);
            (mu, mu)
        };
        let relax = if rolling {
            self.tire.y_alpha_per_rad
        } else {
            0.0
        };
        let (mut f, dz) = bristle(fz, u, v, z, lim_x, lim_y, relax);
        let limit = inp.runway.mu_max * fz;
        let len2 = f.length_squared();
        if len2 > limit * limit {
            f *= limit / len2.sqrt();
        }
        (f, dz)
    }

    /// Coulomb friction opposing the horizontal motion, regularized near standstill, for a
    /// contact with no usable heading; the coefficient is capped by the surface's sliding one.
    #[inline]
    pub(crate) fn coulomb_force(
        &self,
        inp: &ContactInputs,
        fz: f64,
        vp: DVec3,
        stick: DVec2,
    ) -> GroundForce {
        let vh = DVec3::new(vp.x, vp.y, 0.0);
        let len = vh.length();
        let scale = self.tire.mu.min(inp.runway.mu_slide) * fz / len.max(V_REG_FPS);
        GroundForce {
            runway_lbf: -scale * vh,
            tire: TireForce {
                fx_lbf: scale * len,
                ..TireForce::default()
            },
            stick_fps: -STICK_RELAX_PER_S * stick,
        }
    }

    /// The ground force and strut load in body axes, acting at the compressed contact point.
    /// The tire's aligning moment reaches the airframe through a wheel held in yaw: fixed,
    /// steered, or a castering wheel locked or pinned against its stop (`pinned`); a free
    /// castering wheel turns on a pivot, which passes no moment about its axis, only the force.
    #[inline]
    pub(crate) fn airframe_load(
        &self,
        inp: &ContactInputs,
        pinned: bool,
        under: &Ground,
        fz: f64,
        g: &GroundForce,
    ) -> Load {
        let force = inp.mt * (g.runway_lbf + under.normal_force(fz));
        // Runway-frame vertical expressed in body axes.
        let down = inp.mt.z_axis;
        let point = self.pos - under.pen_ft * down;
        let aligning = if pinned { g.tire.mz_ft_lbf } else { 0.0 };
        Load {
            force_lbf: force,
            moment_ft_lbf: point.cross(force) + aligning * down,
        }
    }
}

/// The elasto-plastic bristle of [`GearData::static_friction`] with limits `lim_x`, `lim_y`
/// (per unit load) and, for a rolling tire of side-force slope `relax_y_alpha > 0`, the
/// tread's relaxation across the wheel as it rolls. Returns the force before any limit
/// (x along, y across the wheel, lbf) and `dz/dt`.
#[inline]
fn bristle(
    fz: f64,
    u: f64,
    v: f64,
    z: DVec2,
    lim_x: f64,
    lim_y: f64,
    relax_y_alpha: f64,
) -> (DVec2, DVec2) {
    let zb = STICK_BREAKAWAY_FT;
    let mut dz = DVec2::new(
        u - plastic_share(z.x, u) * u.abs() * z.x / zb,
        v - plastic_share(z.y, v) * v.abs() * z.y / zb,
    );
    if relax_y_alpha > 0.0 {
        let rolled_fps = (u.abs() - STICK_ROLL_FROM_FPS).max(0.0);
        dz.y -= rolled_fps * z.y * lim_y / (relax_y_alpha * zb);
    }
    let (kx, ky) = (lim_x / zb, lim_y / zb);
    let f = -fz
        * DVec2::new(
            kx * z.x + 2.0 * (kx / G_FPS2).sqrt() * dz.x,
            ky * z.y + 2.0 * (ky / G_FPS2).sqrt() * dz.y,
        );
    (f, dz)
}

impl GearData {
    /// A `tire_model = "jsbsim"` unit's contribution (FGLGear, `docs/physics.md`, "JSBSim's
    /// contact"): FGLGear's strut (compression along the body z axis for a tire, along the
    /// ground normal for a structure, force along the normal), its friction bounds taken as
    /// the forces at speed, and below [`STICK_OFF_FPS`] the contact's static friction with
    /// JSBSim's bounds, each axis held within its own bound (a box, no friction circle).
    #[inline]
    fn contact_jsbsim(&self, inp: &ContactInputs, unit: usize, j: &JsbsimContact) -> Contact {
        let cmd = &inp.cmd[unit];
        let stick = inp.x.stick_ft[unit];
        let under = self.ground(inp);
        let pen = under.pen_ft;
        // The strut's direction (body z) against the runway vertical: FGLGear's LGearProj.
        let proj = inp.m.z_axis.z;
        let bogey = j.contact_type == ContactType::Bogey;
        if pen <= 0.0 || (bogey && proj <= 0.0) {
            return Contact::airborne(cmd.steer_rad, None, stick);
        }
        // FGLGear.cpp:334-347: a tire compresses along its strut, a structure along the normal.
        let down = inp.mt.z_axis;
        let (compress, point) = if bogey {
            let c = pen / proj;
            (c, self.pos - DVec3::new(0.0, 0.0, c))
        } else {
            (pen, self.pos - pen * down)
        };
        let vp_body = inp.x.vel_fps + inp.x.omega_rps.cross(point);
        let vp = inp.m * vp_body;
        // FGLGear.cpp:369-371, 659-662: the speed along the strut, the force along the normal.
        let (speed, scale) = if bogey {
            (vp.z / proj, 1.0 / proj)
        } else {
            (vp.z, 1.0)
        };
        let fz = j.strut_force_lbf(compress, speed) * scale;
        let steer = match self.mount {
            // FGLGear.cpp:472-476: a castered wheel points along its velocity.
            Mount::Aligned => {
                if vp_body.x * vp_body.x + vp_body.y * vp_body.y > 0.1 * 0.1 {
                    vp_body.y.atan2(vp_body.x.abs())
                } else {
                    0.0
                }
            }
            _ => cmd.steer_rad,
        };
        let heading = if steer == 0.0 {
            inp.m.x_axis
        } else {
            let (sn, cs) = steer.sin_cos();
            inp.m * DVec3::new(cs, sn, 0.0)
        };
        let fwd_len = heading.truncate().length();
        let (fwd, right) = if fwd_len < 1e-6 {
            (DVec3::X, DVec3::Y)
        } else {
            let f = DVec3::new(heading.x / fwd_len, heading.y / fwd_len, 0.0);
            (f, DVec3::new(-f.y, f.x, 0.0))
        };
        let (u, v) = (vp.dot(fwd), vp.dot(right));
        let factors = SurfaceFactors {
            static_f_factor: inp.runway.static_f_factor(),
            rolling_f_factor: inp.runway.rolling_f_factor(),
        };
        let speed2 = u * u + v * v;
        let sff = factors.static_f_factor;
        // The bounds of FGLGear.cpp:701-740 and what they leave at speed.
        let (mut fx, mut fy, slip, lim_x, lim_y, relax) = if bogey {
            let (fx, fy, slip) = j.tire_forces(fz, u, v, cmd.brake_pos, factors);
            let lim_y = if self.mount == Mount::Aligned {
                0.0
            } else {
                sff * j.static_friction
            };
            let relax = crate::jsbsim::magic_slope_per_rad(j.static_friction) * sff;
            (
                fx,
                fy,
                slip,
                j.brake_coeff(cmd.brake_pos, factors),
                lim_y,
                relax,
            )
        } else {
            let k = -sff * j.dynamic_friction * fz / speed2.sqrt().max(V_REG_FPS);
            let lim = sff * j.static_friction;
            (k * u, k * v, 0.0, lim, lim, 0.0)
        };
        let w = if speed2 >= STICK_OFF_FPS * STICK_OFF_FPS {
            0.0
        } else {
            stick_weight(speed2.sqrt())
        };
        let stick_fps = if w > 0.0 {
            let (f, dz) = bristle(fz, u, v, stick, lim_x, lim_y, relax);
            let (bx, by) = (lim_x * fz, lim_y * fz);
            fx = w * f.x.clamp(-bx, bx) + (1.0 - w) * fx;
            fy = w * f.y.clamp(-by, by) + (1.0 - w) * fy;
            dz
        } else {
            -STICK_RELAX_PER_S * stick
        };
        let force = inp.mt * (fwd * fx + right * fy + under.normal_force(fz));
        Contact {
            load: Some(Load {
                force_lbf: force,
                moment_ft_lbf: point.cross(force),
            }),
            caster: None,
            stick_fps,
            wheel: WheelOutput {
                fz_lbf: fz,
                fy_lbf: fy,
                fx_lbf: fx,
                slip_rad: slip,
                steer_rad: steer,
                ..WheelOutput::default()
            },
            spin_radps2: 0.0,
        }
    }
}

/// Deflection below which a contact's static friction is purely elastic, as a fraction of
/// [`STICK_BREAKAWAY_FT`]: a push under this share of the limit is held with no drift, however
/// it fluctuates.
pub const STICK_ELASTIC_SHARE: f64 = 0.7;

/// The plastic share of the bristle's motion at deflection `z_ft` moving at `v_fps`: 0
/// while the deflection is within [`STICK_ELASTIC_SHARE`] of breakaway or relaxing (moving
/// back toward zero), rising smoothly (half a cosine) to 1 at breakaway, and 1 beyond it.
#[inline]
pub(crate) fn plastic_share(z_ft: f64, v_fps: f64) -> f64 {
    if z_ft * v_fps <= 0.0 {
        return 0.0;
    }
    plastic_of_ratio(z_ft.abs() / STICK_BREAKAWAY_FT)
}

/// The plastic share at `r`, a deflection over its breakaway value: 0 up to
/// [`STICK_ELASTIC_SHARE`], half a cosine to 1 at 1, 1 beyond.
#[inline]
pub(crate) fn plastic_of_ratio(r: f64) -> f64 {
    if r <= STICK_ELASTIC_SHARE {
        0.0
    } else if r >= 1.0 {
        1.0
    } else {
        let t = (r - STICK_ELASTIC_SHARE) / (1.0 - STICK_ELASTIC_SHARE);
        0.5 - 0.5 * (std::f64::consts::PI * t).cos()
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
    let pinned = (psi >= cs.stop_rad && acc > 0.0 && rate >= 0.0)
        || (psi <= -cs.stop_rad && acc < 0.0 && rate <= 0.0);
    if pinned {
        acc = 0.0;
        rate_eff = 0.0;
    }
    CasterDerivative {
        angle_rps: rate_eff,
        rate_rps2: acc,
        pinned,
    }
}
