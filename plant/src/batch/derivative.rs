//! The state derivative of `N` lanes: [`crate::dynamics::Plant`]'s derivative for the paper's
//! tire law, operation for operation (`plant::contact`, `plant::tire`, `plant::aero`).

use super::LANE_UNITS;
use crate::aero::MIN_AIRSPEED_FPS;
use crate::aircraft::Mount;
use crate::contact::{STICK_OFF_FPS, STICK_RELAX_PER_S, plastic_share};
use crate::dynamics::Plant;
use crate::tire::V_REG_FPS;
use crate::units::{G_FPS2, RHO_SL_SLUG_PER_FT3};

use super::fast;
use super::lanes::{B, L};
use super::vec::{M3, Q, V2, V3};
use super::{LaneState, UnitKind};

/// What the lanes' step branches on, the same in every lane of a batch: which units there are
/// and how they are held, whether any tire has camber thrust, the aerodynamics' side parts
/// and reference offset, and whether the runway has a slope or a crown.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct Shape {
    pub(crate) n_gear: usize,
    pub(crate) units: [UnitKind; LANE_UNITS],
    pub(crate) camber: bool,
    pub(crate) crossflow_parts: usize,
    pub(crate) ref_yn: bool,
    pub(crate) slope: bool,
    pub(crate) crown: bool,
}

impl Shape {
    /// The shape of `p`, if it steps in lanes (see [`Plant::steps_in_lanes`]).
    pub(crate) fn of(p: &Plant) -> Option<Shape> {
        let ac = p.aircraft();
        if p.n_gear == 0
            || p.n_gear > LANE_UNITS
            || p.systems
            || p.spinning
            || ac.aero.sideslip().is_some()
            || ac.aero.alpha().is_some()
        {
            return None;
        }
        let mut units = [UnitKind::Fixed; LANE_UNITS];
        for (i, u) in units.iter_mut().enumerate().take(p.n_gear) {
            let g = p.gear[i].as_ref()?;
            if g.jsbsim.is_some() || g.wheel.is_some() {
                return None;
            }
            *u = UnitKind::of(&g.mount)?;
        }
        Some(Shape {
            n_gear: p.n_gear,
            units,
            camber: p.camber,
            crossflow_parts: ac.aero.crossflow().parts().len(),
            ref_yn: ac.aero.ref_yn_ft.is_some(),
            slope: p.runway.slope_pct != 0.0,
            crown: p.runway.cross_slope_pct != 0.0,
        })
    }
}

/// One unit's data and commands over the lanes.
#[derive(Clone, Copy)]
pub(crate) struct GearLanes<const N: usize> {
    pos: V3<N>,
    k: L<N>,
    c: L<N>,
    y_alpha: L<N>,
    alpha_max: L<N>,
    mu: L<N>,
    n_alpha: L<N>,
    y_gamma: L<N>,
    aligning: L<N>,
    camber_sign: L<N>,
    anti_skid: B<N>,
    /// Castering: natural frequency, damping ratio and stop.
    omega: L<N>,
    zeta: L<N>,
    pub(crate) stop: L<N>,
    locked: B<N>,
    steer_rad: L<N>,
    steer_sin: L<N>,
    steer_cos: L<N>,
    brake_mu: L<N>,
}

/// The aerodynamic coefficients over the lanes.
#[derive(Clone, Copy)]
struct AeroLanes<const N: usize> {
    wing_area: L<N>,
    span: L<N>,
    chord: L<N>,
    cd_area: L<N>,
    cy_beta: L<N>,
    croll_beta: L<N>,
    cn_beta: L<N>,
    cy_r: L<N>,
    cy_dr: L<N>,
    croll_p: L<N>,
    croll_r: L<N>,
    croll_da: L<N>,
    cn_r: L<N>,
    cn_p: L<N>,
    cn_da: L<N>,
    cn_dr: L<N>,
    cl: L<N>,
    cl_alpha: L<N>,
    cd0: L<N>,
    cd_k: L<N>,
    cm0: L<N>,
    cm_alpha: L<N>,
    cm_q: L<N>,
    cm_de: L<N>,
    part_cd_area: [L<N>; crate::aircraft::MAX_SIDE_PARTS],
    part_xn: [L<N>; crate::aircraft::MAX_SIDE_PARTS],
    ref_yn: L<N>,
}

/// Everything but the state a derivative of `N` lanes reads.
#[derive(Clone)]
pub(crate) struct Params<const N: usize> {
    pub(crate) gear: [GearLanes<N>; LANE_UNITS],
    aero: AeroLanes<N>,
    mass_g: L<N>,
    inv_mass: L<N>,
    inertia: M3<N>,
    inertia_inv: M3<N>,
    mu_max: L<N>,
    mu_slide: L<N>,
    cross_slope: L<N>,
    gravity_dir: V3<N>,
    wind: V3<N>,
    rudder: L<N>,
    aileron: L<N>,
    elevator: L<N>,
}

impl<const N: usize> GearLanes<N> {
    const ZERO: GearLanes<N> = GearLanes {
        pos: V3::ZERO,
        k: L::ZERO,
        c: L::ZERO,
        y_alpha: L::ZERO,
        alpha_max: L::ZERO,
        mu: L::ZERO,
        n_alpha: L::ZERO,
        y_gamma: L::ZERO,
        aligning: L::ZERO,
        camber_sign: L::ZERO,
        anti_skid: B([0; N]),
        omega: L::ZERO,
        zeta: L::ZERO,
        stop: L::ZERO,
        locked: B([0; N]),
        steer_rad: L::ZERO,
        steer_sin: L::ZERO,
        steer_cos: L::ZERO,
        brake_mu: L::ZERO,
    };
}

const fn m3_zero<const N: usize>() -> M3<N> {
    M3 {
        x_axis: V3::ZERO,
        y_axis: V3::ZERO,
        z_axis: V3::ZERO,
    }
}

impl<const N: usize> Params<N> {
    /// Every parameter zero: the scratch before its first gather.
    pub(crate) const ZERO: Params<N> = Params {
        gear: [GearLanes::ZERO; LANE_UNITS],
        aero: AeroLanes {
            wing_area: L::ZERO,
            span: L::ZERO,
            chord: L::ZERO,
            cd_area: L::ZERO,
            cy_beta: L::ZERO,
            croll_beta: L::ZERO,
            cn_beta: L::ZERO,
            cy_r: L::ZERO,
            cy_dr: L::ZERO,
            croll_p: L::ZERO,
            croll_r: L::ZERO,
            croll_da: L::ZERO,
            cn_r: L::ZERO,
            cn_p: L::ZERO,
            cn_da: L::ZERO,
            cn_dr: L::ZERO,
            cl: L::ZERO,
            cl_alpha: L::ZERO,
            cd0: L::ZERO,
            cd_k: L::ZERO,
            cm0: L::ZERO,
            cm_alpha: L::ZERO,
            cm_q: L::ZERO,
            cm_de: L::ZERO,
            part_cd_area: [L::ZERO; crate::aircraft::MAX_SIDE_PARTS],
            part_xn: [L::ZERO; crate::aircraft::MAX_SIDE_PARTS],
            ref_yn: L::ZERO,
        },
        mass_g: L::ZERO,
        inv_mass: L::ZERO,
        inertia: m3_zero(),
        inertia_inv: m3_zero(),
        mu_max: L::ZERO,
        mu_slide: L::ZERO,
        cross_slope: L::ZERO,
        gravity_dir: V3::ZERO,
        wind: V3::ZERO,
        rudder: L::ZERO,
        aileron: L::ZERO,
        elevator: L::ZERO,
    };
}

/// Lane `j` of `f(plant j)`.
#[inline(always)]
fn g<const N: usize>(ps: &[&Plant; N], f: impl Fn(&Plant) -> f64) -> L<N> {
    L(std::array::from_fn(|j| f(ps[j])))
}

#[inline(always)]
fn gb<const N: usize>(ps: &[&Plant; N], f: impl Fn(&Plant) -> bool) -> B<N> {
    B::from_fn(|j| f(ps[j]))
}

impl<const N: usize> Params<N> {
    /// The parameters of plants `ps`, all of shape `shape`, written in place: everything
    /// but the inputs ([`Params::gather_inputs`]), all of it named by the plants'
    /// `params_key`s.
    #[inline(always)]
    pub(crate) fn gather_parameters(&mut self, ps: &[&Plant; N], shape: &Shape) {
        for i in 0..shape.n_gear {
            fn unit_of(p: &Plant, i: usize) -> &crate::contact::GearData {
                p.gear[i].as_ref().expect("a lane's unit")
            }
            let caster =
                |p: &Plant, f: fn(&crate::aircraft::Caster) -> f64| match unit_of(p, i).mount {
                    Mount::Castering(c) => f(&c),
                    _ => 0.0,
                };
            let u = &mut self.gear[i];
            u.pos = V3::gather(|j| unit_of(ps[j], i).pos);
            u.k = g(ps, |p| unit_of(p, i).k);
            u.c = g(ps, |p| unit_of(p, i).c);
            u.y_alpha = g(ps, |p| unit_of(p, i).tire.y_alpha_per_rad);
            u.alpha_max = g(ps, |p| unit_of(p, i).tire.alpha_max_rad);
            u.mu = g(ps, |p| unit_of(p, i).tire.mu);
            u.n_alpha = g(ps, |p| unit_of(p, i).tire.n_alpha_ft_per_rad);
            u.y_gamma = g(ps, |p| unit_of(p, i).tire.y_gamma_per_rad);
            u.aligning = g(ps, |p| unit_of(p, i).tire.signs.aligning());
            u.camber_sign = g(ps, |p| unit_of(p, i).tire.signs.camber());
            u.anti_skid = gb(ps, |p| unit_of(p, i).tire.anti_skid);
            u.omega = g(ps, |p| caster(p, |c| c.omega_rad_per_s));
            u.zeta = g(ps, |p| caster(p, |c| c.zeta));
            u.stop = g(ps, |p| caster(p, |c| c.stop_rad));
        }
        self.gather_aero(ps, shape);
        self.mass_g = g(ps, |p| p.aircraft().mass.mass_slug * G_FPS2);
        self.inv_mass = g(ps, |p| p.inv_mass_per_slug);
        self.inertia = M3::gather(|j| ps[j].inertia);
        self.inertia_inv = M3::gather(|j| ps[j].inertia_inv);
        self.mu_max = g(ps, |p| p.runway.mu_max);
        self.mu_slide = g(ps, |p| p.runway.mu_slide);
        self.cross_slope = g(ps, |p| p.runway.cross_slope_pct);
        self.gravity_dir = V3::gather(|j| ps[j].runway.gravity_dir());
    }

    /// The inputs of plants `ps` (each unit's command, the wind, the control surfaces),
    /// written in place: what changes from step to step.
    #[inline(always)]
    pub(crate) fn gather_inputs(&mut self, ps: &[&Plant; N], shape: &Shape) {
        for i in 0..shape.n_gear {
            let u = &mut self.gear[i];
            u.locked = gb(ps, |p| p.wheel_cmd[i].locked);
            u.steer_rad = g(ps, |p| p.wheel_cmd[i].steer_rad);
            u.steer_sin = g(ps, |p| p.wheel_cmd[i].steer_sin_cos.0);
            u.steer_cos = g(ps, |p| p.wheel_cmd[i].steer_sin_cos.1);
            u.brake_mu = g(ps, |p| p.wheel_cmd[i].brake_mu);
        }
        self.wind = V3::gather(|j| ps[j].wind_fps);
        self.rudder = g(ps, |p| p.controls.rudder_rad);
        self.aileron = g(ps, |p| p.controls.aileron_rad);
        self.elevator = g(ps, |p| p.controls.elevator_rad);
    }

    /// Whether `self` and `o` hold the same bits (the check of a kept gather).
    #[cfg(any(test, debug_assertions))]
    pub(crate) fn same_bits(&self, o: &Params<N>) -> bool {
        let bytes = |p: &Params<N>| {
            // SAFETY: `Params` is made of `f64` and `u64` arrays only (no padding, every byte
            // initialised: each starts as `Params::ZERO`), read as bytes for as long as `p`
            // is borrowed.
            unsafe {
                std::slice::from_raw_parts(
                    (p as *const Params<N>).cast::<u8>(),
                    std::mem::size_of::<Params<N>>(),
                )
            }
        };
        bytes(self) == bytes(o)
    }

    #[inline(always)]
    fn gather_aero(&mut self, ps: &[&Plant; N], shape: &Shape) {
        let a = |f: fn(&crate::aircraft::Aero) -> f64| g(ps, |p| f(&p.aircraft().aero));
        let parts = shape.crossflow_parts;
        let part = |k: usize, f: fn(&crate::aircraft::CrossflowPart) -> f64| {
            g(ps, |p| f(&p.aircraft().aero.crossflow().parts()[k]))
        };
        // Field by field: the crossflow parts' arrays are written only as far as they are used.
        let ae = &mut self.aero;
        ae.wing_area = a(|a| a.wing_area_ft2);
        ae.span = a(|a| a.span_ft);
        ae.chord = a(|a| a.chord_ft);
        ae.cd_area = a(|a| a.crossflow().cd_area_ft2);
        ae.cy_beta = a(|a| a.cy_beta_per_rad);
        ae.croll_beta = a(|a| a.croll_beta_per_rad);
        ae.cn_beta = a(|a| a.cn_beta_per_rad);
        ae.cy_r = a(|a| a.cy_r_per_rad);
        ae.cy_dr = a(|a| a.cy_dr_per_rad);
        ae.croll_p = a(|a| a.croll_p_per_rad);
        ae.croll_r = a(|a| a.croll_r_per_rad);
        ae.croll_da = a(|a| a.croll_da_per_rad);
        ae.cn_r = a(|a| a.cn_r_per_rad);
        ae.cn_p = a(|a| a.cn_p_per_rad);
        ae.cn_da = a(|a| a.cn_da_per_rad);
        ae.cn_dr = a(|a| a.cn_dr_per_rad);
        ae.cl = a(|a| a.cl);
        ae.cl_alpha = a(|a| a.cl_alpha_per_rad);
        ae.cd0 = a(|a| a.cd0);
        ae.cd_k = a(|a| a.cd_k);
        ae.cm0 = a(|a| a.cm0);
        ae.cm_alpha = a(|a| a.cm_alpha_per_rad);
        ae.cm_q = a(|a| a.cm_q_per_rad);
        ae.cm_de = a(|a| a.cm_de_per_rad);
        ae.ref_yn = a(|a| a.ref_yn_ft.unwrap_or(0.0));
        for k in 0..parts {
            ae.part_cd_area[k] = part(k, |p| p.cd_area_ft2);
            ae.part_xn[k] = part(k, |p| p.xn_ft);
        }
    }
}

/// What one unit adds to a derivative.
struct UnitOut<const N: usize> {
    /// Lanes where the unit carries load (force and moment count only there).
    on: B<N>,
    force: V3<N>,
    moment: V3<N>,
    stick_fps: V2<N>,
    caster_rps: L<N>,
    caster_rate_rps2: L<N>,
}

/// The frame and the bank every unit reads.
struct Frame<const N: usize> {
    m: M3<N>,
    mt: M3<N>,
    bank: L<N>,
}

/// `Runway::crown_ft` over lanes: depth and cross slope at `y`, on a runway with a cross
/// slope in every lane (the shape's `crown`).
#[inline(always)]
fn crown<const N: usize>(cross_slope: L<N>, y: L<N>) -> (L<N>, L<N>) {
    use crate::surface::CROWN_ROUNDING_FT as R;
    let c = 0.01 * cross_slope;
    let h = (y * y + R * R).sqrt();
    (c * (h - R), c * y / h)
}

/// `Ground::sink_rate` on a crowned runway (without a crown it is `vp.z`).
#[inline(always)]
fn sink_rate<const N: usize>(tilt: L<N>, vp: V3<N>) -> L<N> {
    let level = tilt.eq_s(0.0);
    level.select(vp.z, (vp.z - tilt * vp.y) / (1.0 + tilt * tilt).sqrt())
}

/// `Ground::normal_force` on a crowned runway (without a crown it is `(0, 0, -fz)`).
#[inline(always)]
fn normal_force<const N: usize>(tilt: L<N>, fz: L<N>) -> V3<N> {
    let level = tilt.eq_s(0.0);
    let k = fz / (1.0 + tilt * tilt).sqrt();
    V3::new(
        L::ZERO,
        level.select(L::ZERO, tilt * k),
        level.select(-fz, -k),
    )
}

/// `tire::trail_fraction` over lanes.
#[inline(always)]
fn trail<const N: usize>(x: L<N>) -> L<N> {
    let slid = x.ge_s(1.0);
    let x = x.max_s(0.0);
    let r = 1.0 - x;
    slid.select(L::ZERO, r * r * r / (r + x * x / 3.0))
}

/// `contact::stick_weight` over lanes.
#[inline(always)]
fn stick_w<const N: usize>(s: L<N>) -> L<N> {
    use crate::contact::STICK_FULL_FPS;
    let t = (STICK_OFF_FPS - s) / (STICK_OFF_FPS - STICK_FULL_FPS);
    let blend = t * t * (3.0 - 2.0 * t);
    s.le_s(STICK_FULL_FPS)
        .select(L::splat(1.0), s.ge_s(STICK_OFF_FPS).select(L::ZERO, blend))
}

/// `TireModel::forces` over lanes: `(fx, fy, mz)`.
#[inline(always)]
fn tire_forces<const N: usize>(
    t: &GearLanes<N>,
    p: &Params<N>,
    fz: L<N>,
    u: L<N>,
    v: L<N>,
    gamma: L<N>,
) -> (L<N>, L<N>, L<N>) {
    let (mu_max, mu_slide) = (p.mu_max, p.mu_slide);
    let brake_mu = t.brake_mu;
    let slip = fast::atan2(v, u.abs().max_s(V_REG_FPS));
    let alpha = slip.clamp(-t.alpha_max, t.alpha_max);
    let travel = fast::tanh(u / V_REG_FPS);
    let grip = t.mu + brake_mu;
    let fx = -grip * fz * travel;
    let fy_slip = -fz * t.y_alpha * alpha;
    let fy = fy_slip + t.camber_sign * fz * t.y_gamma * gamma;
    let limit = mu_max * fz;
    let limit2 = limit * limit;
    let mz_full = t.aligning * t.n_alpha * fz * alpha * travel;
    let inside = (fx * fx + fy * fy).le(limit2);
    let cap = (t.y_alpha * t.alpha_max * fz).min((limit2 - fx * fx).sqrt());
    let x = cap.gt_s(0.0).select(fy_slip.abs() / cap, L::splat(1.0));
    let mz_in = mz_full * trail(x);
    if inside.all() {
        return (fx, fy, mz_in);
    }
    let braked = brake_mu.gt_s(0.0);
    let locks = braked.and(!t.anti_skid).and(grip.gt(mu_max));
    let held = braked.and(t.anti_skid);
    // Locked: sliding along the contact-patch velocity.
    let speed = (u * u + v * v).sqrt().max_s(V_REG_FPS);
    let k = -mu_slide * fz / speed;
    let (fx_lock, fy_lock) = (k * u, k * v);
    // Anti-skid: the side force first.
    let fy_held = fy.clamp(-limit, limit);
    let room_held = (limit2 - fy_held * fy_held).max_s(0.0).sqrt();
    let fx_held = fx.clamp(-room_held, room_held);
    // Rolling: the force along the wheel first.
    let fx_roll = fx.clamp(-limit, limit);
    let room_roll = (limit2 - fx_roll * fx_roll).max_s(0.0).sqrt();
    let fy_roll = fy.clamp(-room_roll, room_roll);
    let fx_out = locks.select(fx_lock, held.select(fx_held, fx_roll));
    let fy_out = locks.select(fy_lock, held.select(fy_held, fy_roll));
    (
        inside.select(fx, fx_out),
        inside.select(fy, fy_out),
        inside.select(mz_in, L::ZERO),
    )
}

/// `bristle` and `GearData::static_friction` over lanes: the force (x along, y across the
/// wheel) and `dz/dt`.
#[inline(always)]
fn static_friction<const N: usize>(
    t: &GearLanes<N>,
    p: &Params<N>,
    rolling: bool,
    fz: L<N>,
    u: L<N>,
    v: L<N>,
    z: V2<N>,
) -> (V2<N>, V2<N>) {
    use crate::contact::{STICK_BREAKAWAY_FT as ZB, STICK_ROLL_FROM_FPS};
    let (lim_x, lim_y) = if rolling {
        ((t.mu + t.brake_mu).min(p.mu_max), p.mu_max)
    } else {
        let mu = t.mu.min(p.mu_max);
        (mu, mu)
    };
    let relax = if rolling { t.y_alpha } else { L::ZERO };
    let mut dz = V2::new(
        u - z.x.zip(u, plastic_share) * u.abs() * z.x / ZB,
        v - z.y.zip(v, plastic_share) * v.abs() * z.y / ZB,
    );
    let relaxes = relax.gt_s(0.0);
    if relaxes.any() {
        let rolled_fps = (u.abs() - STICK_ROLL_FROM_FPS).max_s(0.0);
        let y = dz.y - rolled_fps * z.y * lim_y / (relax * ZB);
        dz.y = relaxes.select(y, dz.y);
    }
    let (kx, ky) = (lim_x / ZB, lim_y / ZB);
    let f = -fz
        * V2::new(
            kx * z.x + 2.0 * (kx / G_FPS2).sqrt() * dz.x,
            ky * z.y + 2.0 * (ky / G_FPS2).sqrt() * dz.y,
        );
    let limit = p.mu_max * fz;
    let len2 = f.length_squared();
    let over = len2.gt(limit * limit);
    let scale = limit / len2.sqrt();
    let f = V2::new(over.select(f.x * scale, f.x), over.select(f.y * scale, f.y));
    (f, dz)
}

/// One paper-law unit's contribution (`GearData::contact`).
#[inline(always)]
fn contact<const N: usize>(
    t: &GearLanes<N>,
    kind: UnitKind,
    p: &Params<N>,
    fr: &Frame<N>,
    crowned: bool,
    x: &LaneState<N>,
    i: usize,
) -> UnitOut<N> {
    let stick = x.stick[i];
    let relaxed = -STICK_RELAX_PER_S * stick;
    // The ground under the unit.
    let z = x.pos.z + fr.m.row2().dot(t.pos);
    let (pen, tilt) = if crowned {
        let (depth, tilt) = crown(p.cross_slope, x.pos.y + fr.m.row1().dot(t.pos));
        ((z - depth) / (1.0 + tilt * tilt).sqrt(), tilt)
    } else {
        (z, L::ZERO)
    };
    let castering = kind == UnitKind::Castering;
    let down = pen.gt_s(0.0);
    let airborne = UnitOut {
        on: B::splat(false),
        force: V3::ZERO,
        moment: V3::ZERO,
        stick_fps: relaxed,
        caster_rps: L::ZERO,
        caster_rate_rps2: L::ZERO,
    };
    if !down.any() && !castering {
        return airborne;
    }
    let vp_body = x.vel + x.omega.cross(t.pos);
    // The wheel's angle to the body, and a caster's derivative.
    let (steer, caster_rps, caster_rate_rps2, pinned) = if castering {
        let (psi, rate) = (x.caster[i], x.caster_rate[i]);
        let sp = vp_body.truncate().length();
        let eq = fast::atan2(vp_body.y, vp_body.x);
        let s = sp / (sp + V_REG_FPS);
        let acc = s * (t.omega * t.omega) * fast::wrap(eq - psi) - 2.0 * t.zeta * t.omega * rate;
        let pinned = (psi.ge(t.stop).and(acc.gt_s(0.0)).and(rate.ge_s(0.0)))
            .or(psi.le(-t.stop).and(acc.lt_s(0.0)).and(rate.le_s(0.0)));
        let acc = pinned.select(L::ZERO, acc);
        let rate_eff = pinned.select(L::ZERO, rate);
        (
            t.locked.select(L::ZERO, psi),
            t.locked.select(L::ZERO, rate_eff),
            t.locked.select(L::ZERO, acc),
            t.locked.or(pinned),
        )
    } else {
        (t.steer_rad, L::ZERO, L::ZERO, B::splat(true))
    };
    if !down.any() {
        return UnitOut {
            caster_rps,
            caster_rate_rps2,
            ..airborne
        };
    }
    let vp = fr.m.mul_vec3(vp_body);
    let sink = if crowned { sink_rate(tilt, vp) } else { vp.z };
    let fz = (t.k * pen + t.c * sink).max_s(0.0);
    // The wheel's axes on the ground.
    let unsteered = steer.eq_s(0.0);
    let heading = if unsteered.all() {
        fr.m.x_axis
    } else {
        let (sn, cs) = if castering {
            let mut sn = L::ZERO;
            let mut cs = L::ZERO;
            for j in 0..N {
                if !unsteered.lane(j) {
                    (sn.0[j], cs.0[j]) = steer.0[j].sin_cos();
                }
            }
            (sn, cs)
        } else {
            (t.steer_sin, t.steer_cos)
        };
        let turned = fr.m.mul_vec3(V3::new(cs, sn, L::ZERO));
        V3::select(unsteered, fr.m.x_axis, turned)
    };
    let fwd_len = heading.truncate().length();
    let vertical = fwd_len.lt_s(1e-6);
    let inv_len = 1.0 / fwd_len;
    let fwd = V3::new(heading.x * inv_len, heading.y * inv_len, L::ZERO);
    let right = V3::new(-fwd.y, fwd.x, L::ZERO);
    let (u, v) = (vp.dot(fwd), vp.dot(right));
    let rolling = kind != UnitKind::Skid;
    let speed2 = u * u + v * v;
    let (mut fx, mut fy, mut mz) = if rolling {
        tire_forces(t, p, fz, u, v, fr.bank)
    } else {
        let k = -t.mu.min(p.mu_slide) * fz / speed2.sqrt().max_s(V_REG_FPS);
        (k * u, k * v, L::ZERO)
    };
    let moving = speed2.ge_s(STICK_OFF_FPS * STICK_OFF_FPS);
    let w = moving.select(L::ZERO, stick_w(speed2.sqrt()));
    let sticks = w.gt_s(0.0);
    let mut stick_fps = relaxed;
    if sticks.any() {
        let (f, dz) = static_friction(t, p, rolling, fz, u, v, stick);
        fx = sticks.select(w * f.x + (1.0 - w) * fx, fx);
        fy = sticks.select(w * f.y + (1.0 - w) * fy, fy);
        mz = sticks.select(mz * (1.0 - w), mz);
        stick_fps = V2::select(sticks, dz, relaxed);
    }
    let mut runway_lbf = fwd * fx + right * fy;
    if vertical.any() {
        // Coulomb friction against the horizontal motion.
        let vh = V3::new(vp.x, vp.y, L::ZERO);
        let len = vh.length();
        let scale = t.mu.min(p.mu_slide) * fz / len.max_s(V_REG_FPS);
        runway_lbf = V3::select(vertical, -scale * vh, runway_lbf);
        mz = vertical.select(L::ZERO, mz);
        stick_fps = V2::select(vertical, relaxed, stick_fps);
    }
    // The load on the airframe, at the compressed contact point.
    let normal = if crowned {
        normal_force(tilt, fz)
    } else {
        V3::new(L::ZERO, L::ZERO, -fz)
    };
    let force = fr.mt.mul_vec3(runway_lbf + normal);
    let dn = fr.mt.z_axis;
    let point = t.pos - pen * dn;
    let aligning = pinned.select(mz, L::ZERO);
    let moment = point.cross(force) + aligning * dn;
    UnitOut {
        on: down,
        force,
        moment,
        stick_fps: V2::select(down, stick_fps, relaxed),
        caster_rps,
        caster_rate_rps2,
    }
}

/// `aero::loads` without tables or the landing's extras, over lanes: force and moment.
#[inline(always)]
fn aero_loads<const N: usize>(
    p: &Params<N>,
    shape: &Shape,
    v_air: V3<N>,
    omega: V3<N>,
) -> (V3<N>, V3<N>) {
    use crate::aero::{ALPHA_LIMIT_RAD, COS_ALPHA_LIMIT, SIN_ALPHA_LIMIT};
    let a = &p.aero;
    let rudder = p.rudder * 1.0;
    let speed = v_air.length();
    let none = speed
        .lt_s(MIN_AIRSPEED_FPS)
        .or(a.wing_area.eq_s(0.0).and(a.cd_area.eq_s(0.0)));
    let (u, v, w) = (v_air.x, v_air.y, v_air.z);
    let half_rho = 0.5 * RHO_SL_SLUG_PER_FT3;
    let qbar = half_rho * speed * speed;
    let sym = (u * u + w * w).sqrt();
    let qbar_sym = half_rho * sym * sym;
    let (s, b, cbar) = (a.wing_area, a.span, a.chord);
    let inv_speed = 1.0 / speed;
    let half_inv = 0.5 * inv_speed;
    let (ph, qh, rh) = (
        omega.x * b * half_inv,
        omega.y * cbar * half_inv,
        omega.z * b * half_inv,
    );
    let sin_beta = v * inv_speed;
    let lifting = sin_beta * (sym * inv_speed);
    let (cy_beta, croll_beta, cn_beta) = (
        a.cy_beta * lifting,
        a.croll_beta * lifting,
        a.cn_beta * lifting,
    );
    let cy = cy_beta + a.cy_r * rh + a.cy_dr * rudder;
    let croll = croll_beta + a.croll_p * ph + a.croll_r * rh + a.croll_da * p.aileron;
    let cn = cn_beta + a.cn_r * rh + a.cn_p * ph + a.cn_da * p.aileron + a.cn_dr * rudder;
    let (mut cross_sum, mut cross_moment) = (L::ZERO, L::ZERO);
    for k in 0..shape.crossflow_parts {
        let v_i = v + omega.z * a.part_xn[k];
        let drag = a.part_cd_area[k] * v_i * v_i.abs();
        cross_sum += drag;
        cross_moment += drag * a.part_xn[k];
    }
    let cross_lbf = -half_rho * cross_sum;
    let cross_ft_lbf = -half_rho * cross_moment;
    let alpha_air = fast::atan2(w, u.abs());
    let alpha = alpha_air.clamp(L::splat(-ALPHA_LIMIT_RAD), L::splat(ALPHA_LIMIT_RAD));
    let held = !alpha.eq(alpha_air);
    let has_sym = sym.gt_s(0.0);
    let inv_sym = 1.0 / sym;
    let sin_alpha = held.select(
        alpha.signum() * SIN_ALPHA_LIMIT,
        has_sym.select(w * inv_sym, L::ZERO),
    );
    let cos_alpha = held.select(
        L::splat(COS_ALPHA_LIMIT),
        has_sym.select(u.abs() * inv_sym, L::splat(1.0)),
    );
    let cl = a.cl + a.cl_alpha * alpha;
    let cd = a.cd0 + a.cd_k * cl * cl;
    let cm = a.cm0 + a.cm_alpha * alpha;
    let cm = cm + a.cm_q * qh + a.cm_de * p.elevator;
    let qs = qbar * s;
    let qs_sym = qbar_sym * s;
    let kd = -half_rho * s * cd * sym;
    let drag = V3::new(kd * u, kd * 0.0, kd * w);
    let fore = u.lt_s(0.0).select(L::splat(-1.0), L::splat(1.0));
    let lift_dir = V3::new(fore * sin_alpha, L::ZERO, -cos_alpha);
    let force = drag + (qs_sym * cl) * lift_dir + V3::new(L::ZERO, qs * cy + cross_lbf, L::ZERO);
    let mut moment = V3::new(
        qs * b * croll,
        qs_sym * cbar * cm,
        qs * b * cn + cross_ft_lbf,
    );
    if shape.ref_yn {
        moment.x += a.ref_yn * force.z;
        moment.z -= a.ref_yn * force.x;
    }
    (
        V3::select(none, V3::ZERO, force),
        V3::select(none, V3::ZERO, moment),
    )
}

/// The state derivative at `x` of every lane, written into `d` (the first `n` units).
#[inline(always)]
pub(crate) fn derivative<const N: usize>(
    p: &Params<N>,
    shape: &Shape,
    x: &LaneState<N>,
    d: &mut LaneState<N>,
) {
    let m = M3::from_quat(x.att);
    let mt = m.transpose();
    let bank = if shape.camber {
        let q = x.att;
        fast::atan2(
            2.0 * (q.w * q.x + q.y * q.z),
            1.0 - 2.0 * (q.x * q.x + q.y * q.y),
        )
    } else {
        L::ZERO
    };
    let fr = Frame { m, mt, bank };
    let mut force = V3::ZERO;
    let mut moment = V3::ZERO;
    d.pos = m.mul_vec3(x.vel);
    d.att = x
        .att
        .mul_quat(Q {
            x: x.omega.x,
            y: x.omega.y,
            z: x.omega.z,
            w: L::ZERO,
        })
        .scale(0.5);
    for i in 0..shape.n_gear {
        let c = contact(&p.gear[i], shape.units[i], p, &fr, shape.crown, x, i);
        force = V3::select(c.on, force + c.force, force);
        moment = V3::select(c.on, moment + c.moment, moment);
        d.stick[i] = c.stick_fps;
        d.wheel_omega[i] = L::ZERO;
        d.caster[i] = c.caster_rps;
        d.caster_rate[i] = c.caster_rate_rps2;
    }
    let v_air = x.vel - mt.mul_vec3(p.wind);
    let (air_force, air_moment) = aero_loads(p, shape, v_air, x.omega);
    let weight = if shape.slope {
        mt.mul_vec3(p.gravity_dir * p.mass_g)
    } else {
        mt.z_axis * p.mass_g
    };
    force += air_force + weight;
    moment += air_moment;
    d.vel = force * p.inv_mass - x.omega.cross(x.vel);
    d.omega = p
        .inertia_inv
        .mul_vec3(moment - x.omega.cross(p.inertia.mul_vec3(x.omega)));
}
