//! A rolling unit under the brush law: the strut as for the paper's law, the spinning wheel
//! and its tread ([`crate::wheel`]) feeding the brush tire ([`crate::brush`]).

use glam::DVec2;

use super::{Contact, ContactInputs, GearData, GroundForce, plastic_of_ratio, stick_weight};
use crate::aircraft::Gear;
use crate::brush::{BrushTire, Slip, travel_sign};
use crate::state::WheelOutput;
use crate::tire::{TireForce, TireSigns, V_REG_FPS};
use crate::units::G_FPS2;
use crate::wheel::{Brake, TREAD_DAMPING_FPS, TREAD_DAMPING_RATIO, Wheel};

/// A brush-law wheel's data, with the quotients the step uses worked out once.
#[derive(Debug, Clone, Copy)]
pub(crate) struct WheelData {
    /// Rolling radius, ft.
    pub(crate) radius_ft: f64,
    /// `1 / I`, 1/(slug ft^2).
    pub(crate) inv_inertia: f64,
    /// Polar inertia, slug ft^2.
    pub(crate) inertia_slug_ft2: f64,
    /// Lateral and longitudinal relaxation lengths, ft.
    sigma_y_ft: f64,
    sigma_x_ft: f64,
    /// Tread stiffness per unit load along and across the wheel, `C / sigma`, 1/ft.
    k_x_per_ft: f64,
    k_y_per_ft: f64,
    /// The brush tire.
    pub(crate) tire: BrushTire,
    /// Rolling resistance, the paper's `mu`: a torque `mu Fz R` on the axle.
    pub(crate) mu_roll: f64,
    /// Camber slope times its sign convention, per rad.
    camber_per_rad: f64,
    /// The brake.
    pub(crate) brake: Option<Brake>,
}

impl WheelData {
    /// The data of `w` on unit `g` with the aircraft's sign convention.
    pub(crate) fn new(w: &Wheel, g: &Gear, signs: TireSigns) -> Self {
        WheelData {
            radius_ft: w.radius_ft,
            inv_inertia: 1.0 / w.inertia_slug_ft2,
            inertia_slug_ft2: w.inertia_slug_ft2,
            sigma_y_ft: w.relaxation_length_ft,
            sigma_x_ft: w.relaxation_length_long_ft,
            k_x_per_ft: w.slip_stiffness / w.relaxation_length_long_ft,
            k_y_per_ft: g.y_alpha_per_rad / w.relaxation_length_ft,
            tire: BrushTire {
                c_x: w.slip_stiffness,
                c_y: g.y_alpha_per_rad,
                trail_ft: signs.aligning() * g.n_alpha_ft_per_rad / g.y_alpha_per_rad,
            },
            mu_roll: g.mu,
            camber_per_rad: signs.camber() * g.y_gamma_per_rad,
            brake: w.brake,
        }
    }

    /// The tread deflection of a wheel rolling steadily at `u_fps` along and `v_fps` across
    /// its heading, banked `bank_rad`, ft: the free-rolling theoretical slip that balances the
    /// rolling resistance (linear brush, `C_x sigma_x = mu`), and across the wheel the slip of
    /// the motion over the rolling speed less the camber's slip equivalent.
    pub(crate) fn steady_tread(&self, u_fps: f64, v_fps: f64, bank_rad: f64) -> DVec2 {
        let au = u_fps.abs();
        if au < V_REG_FPS {
            return DVec2::ZERO;
        }
        let sigma = self.mu_roll / self.tire.c_x;
        let vr = au / (1.0 + sigma);
        DVec2::new(
            u_fps.signum() * self.sigma_x_ft * sigma,
            self.sigma_y_ft * (v_fps / vr - self.camber_per_rad * bank_rad / self.tire.c_y),
        )
    }

    /// The spin of a wheel rolling freely at `u_fps`, rad/s.
    pub(crate) fn steady_spin(&self, u_fps: f64) -> f64 {
        let sigma = self.mu_roll / self.tire.c_x;
        u_fps / (1.0 + sigma) / self.radius_ft
    }
}

impl GearData {
    /// A brush-law rolling unit's contribution: strut, heading and caster as for the paper's
    /// law; the wheel's spin and tread give the brush force; `docs/physics.md`, "Wheels that
    /// spin".
    #[inline]
    pub(crate) fn contact_brush(&self, inp: &ContactInputs, unit: usize, w: &WheelData) -> Contact {
        let cmd = &inp.cmd[unit];
        let z = inp.x.stick_ft[unit];
        let omega = inp.x.wheel_omega_radps[unit];
        let wb = &inp.brakes[unit];
        let under = self.ground(inp);
        let vp_body = inp.x.vel_fps + inp.x.omega_rps.cross(self.pos);
        let (steer, caster_d) = self.steer(inp, cmd, unit, vp_body);
        // Off the ground only the brake turns the wheel.
        let spin_free = |hold: f64| {
            if wb.locked {
                0.0
            } else {
                -wb.spin_sign * hold * w.inv_inertia
            }
        };
        if under.pen_ft <= 0.0 {
            let mut c = Contact::airborne(steer, caster_d, z);
            c.spin_radps2 = spin_free(wb.torque_lbf_ft);
            c.wheel.omega_radps = omega;
            c.wheel.brake_torque_lbf_ft = wb.torque_lbf_ft;
            return c;
        }
        let vp = inp.m * vp_body;
        let fz = self.strut_load(under.pen_ft, under.sink_rate(vp));
        let Some((fwd, right)) = self.ground_axes(&inp.m, cmd, steer) else {
            let g = self.coulomb_force(inp, fz, vp, z);
            let pinned = caster_d.is_none_or(|c| c.pinned);
            return Contact {
                load: Some(self.airframe_load(inp, pinned, &under, fz, &g)),
                caster: caster_d,
                stick_fps: g.stick_fps,
                wheel: WheelOutput {
                    fz_lbf: fz,
                    steer_rad: steer,
                    omega_radps: omega,
                    brake_torque_lbf_ft: wb.torque_lbf_ft,
                    ..WheelOutput::default()
                },
                spin_radps2: spin_free(wb.torque_lbf_ft + w.mu_roll * fz * w.radius_ft),
            };
        };
        let (u, v) = (vp.dot(fwd), vp.dot(right));
        let au = u.abs();
        let r = w.radius_ft;
        let vs_x = u - omega * r;
        // The tread relaxes as it rolls through the patch: at the wheel's peripheral speed, so
        // that a locked or parked wheel keeps what it holds.
        let vr = (omega * r).abs();
        let travel = travel_sign(u);
        let (mu_max, mu_slide) = (inp.runway.mu_max, inp.runway.mu_slide);
        let slip = Slip {
            s: z.x / w.sigma_x_ft,
            tan_alpha: z.y / w.sigma_y_ft,
            travel,
            vs_x_fps: vs_x,
            vs_y_fps: v,
            roll_fps: vr,
        };
        let bf = w.tire.force(fz, &slip, mu_max, mu_slide);
        // The tread: slip velocity in, relaxation as the wheel rolls out. Camber deflects the
        // tread as it rolls through the patch, toward the lean, by the slip equivalent of its
        // thrust, `s y_gamma gamma / y_alpha`: it builds up over the relaxation length, and a
        // tire that does not roll has none.
        let camber_slip = w.camber_per_rad * inp.bank_rad / w.tire.c_y;
        let mut dz = DVec2::new(vs_x - vr * slip.s, v - vr * (slip.tan_alpha + camber_slip));
        // Beyond full sliding the tread slides with the ground instead of deflecting further:
        // the outward part of its rate, in the force's metric, goes.
        let (dx, dy) = (w.tire.c_x * slip.s, w.tire.c_y * slip.tan_alpha);
        let share = plastic_of_ratio(bf.psi);
        if share > 0.0 {
            let n = (dx * dx + dy * dy).sqrt();
            let radial = (dx * w.k_x_per_ft * dz.x + dy * w.k_y_per_ft * dz.y) / n;
            if radial > 0.0 {
                dz.x -= share * radial * dx / (n * w.k_x_per_ft);
                dz.y -= share * radial * dy / (n * w.k_y_per_ft);
            }
        }
        // A free caster passes no more side force at rest than it takes to roll it sideways,
        // its rolling friction (the paper's Eq. 8): the pivot turns instead.
        let free_caster = caster_d.is_some_and(|c| !c.pinned);
        let speed2 = u * u + v * v;
        let side_cap = if free_caster && speed2 < super::STICK_OFF_FPS * super::STICK_OFF_FPS {
            let k = stick_weight(speed2.sqrt());
            let cap = bf.mu + k * (w.mu_roll - bf.mu);
            let ratio = (w.k_y_per_ft * z.y).abs() / cap;
            if z.y * dz.y > 0.0 {
                dz.y -= plastic_of_ratio(ratio) * dz.y;
            }
            cap
        } else {
            f64::INFINITY
        };
        let (mut fx, mut fy) = (bf.fx_lbf, bf.fy_lbf);
        // Low-speed damping of the tread: TREAD_DAMPING_RATIO for the airframe on a locked
        // wheel's tread (taken up over LOCK_DAMPING_RAMP_S after the lock) and across the wheel,
        // half critical for the wheel's spin on its tread along it.
        let fade = 1.0 - au / TREAD_DAMPING_FPS;
        if fade > 0.0 {
            let c_y = 2.0 * TREAD_DAMPING_RATIO * (w.k_y_per_ft / G_FPS2).sqrt();
            let c_wheel = (w.k_x_per_ft * w.inertia_slug_ft2 / (r * r * fz.max(1e-9))).sqrt();
            let c_x = if wb.locked {
                let c_air = 2.0 * TREAD_DAMPING_RATIO * (w.k_x_per_ft / G_FPS2).sqrt();
                c_wheel + wb.lock_ramp * (c_air - c_wheel)
            } else {
                c_wheel
            };
            fx -= fade * fz * c_x * dz.x;
            fy -= fade * fz * c_y * dz.y;
            let lim = bf.mu * fz;
            let len2 = fx * fx + fy * fy;
            if len2 > lim * lim {
                let k = lim / len2.sqrt();
                fx *= k;
                fy *= k;
            }
        }
        if side_cap.is_finite() {
            fy = fy.clamp(-side_cap * fz, side_cap * fz);
        }
        let hold = wb.torque_lbf_ft + w.mu_roll * fz * r;
        let spin = if wb.locked {
            0.0
        } else {
            (-r * fx - wb.spin_sign * hold) * w.inv_inertia
        };
        let g = GroundForce {
            runway_lbf: fwd * fx + right * fy,
            tire: TireForce {
                fx_lbf: fx,
                fy_lbf: fy,
                mz_ft_lbf: bf.mz_ft_lbf,
                slip_rad: crate::fastmath::atan2(v, au.max(V_REG_FPS)),
                locked: wb.locked,
            },
            stick_fps: dz,
        };
        let pinned = caster_d.is_none_or(|c| c.pinned);
        let load = self.airframe_load(inp, pinned, &under, fz, &g);
        Contact {
            load: Some(load),
            caster: caster_d,
            stick_fps: dz,
            wheel: WheelOutput {
                fz_lbf: fz,
                fy_lbf: fy,
                fx_lbf: fx,
                slip_rad: g.tire.slip_rad,
                steer_rad: steer,
                omega_radps: omega,
                slip_ratio: vs_x * u / (u * u + V_REG_FPS * V_REG_FPS),
                brake_torque_lbf_ft: wb.torque_lbf_ft,
            },
            spin_radps2: spin,
        }
    }
}
