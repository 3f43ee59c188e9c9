//! The batched plant: several cases stepped at once, one per SIMD lane, each bit for bit what
//! [`Plant::step`] gives it.
//!
//! The lanes hold the state and every parameter of each case as structure of arrays
//! (`lanes::L`), and the step's arithmetic is the scalar step's, operation for operation in
//! the same order (`vec` is glam's over lanes, `fast` the plant's `atan2`), so each lane
//! rounds as the scalar plant does. A branch of the scalar step becomes a per-lane select:
//! both sides computed where the lanes disagree, one side where they agree. What has no lane
//! form (a libm `tanh`, `sin_cos` or `cos`) is called lane by lane, as the scalar step calls it.
//!
//! A group's parameters stay gathered in lanes from one step to the next, under its plants'
//! `params_key`s (a plant takes a new one whenever its parameters change); each step gathers
//! only the inputs (wheel commands, wind, control surfaces) and the state.
//!
//! A case steps in lanes when its aircraft has the paper's tire law on every unit, no aero
//! table and none of the landing's systems (engines, spoilers, autobrake, failures): see
//! [`Plant::steps_in_lanes`]. The others step through [`Plant::step`] one by one in
//! [`step_all`], so any set of plants can be stepped by it.
//!
//! The lane width is chosen at run time for the processor ([`lane_width`]): 8 with AVX-512F,
//! 4 with AVX2; without either each plant steps alone.

mod derivative;
mod fast;
mod lanes;
#[cfg(test)]
mod tests;
mod vec;

use glam::DVec2;

use crate::aircraft::Mount;
use crate::dynamics::{Plant, Reported, reported_key};
use crate::state::State;
use lanes::L;
use vec::{M3, Q, V2, V3};

pub(crate) use derivative::Shape;

/// How a unit is held in yaw, as the lanes' step branches on it (every lane alike).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub(crate) enum UnitKind {
    /// Fixed in yaw.
    Fixed,
    /// Castering with its own dynamics.
    Castering,
    /// Steered by the controls.
    Steerable,
    /// A skid.
    Skid,
}

impl UnitKind {
    fn of(m: &Mount) -> Option<UnitKind> {
        match m {
            Mount::Fixed => Some(UnitKind::Fixed),
            Mount::Castering(_) => Some(UnitKind::Castering),
            Mount::Steerable { .. } => Some(UnitKind::Steerable),
            Mount::Skid => Some(UnitKind::Skid),
            Mount::Aligned => None,
        }
    }
}

/// The lane widths the batched step is built for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LaneWidth {
    /// One lane: a processor without AVX2 steps each plant alone ([`Plant::step`]; SSE2's two
    /// lanes were measured slower than the scalar step, `docs/bench.md`).
    One,
    /// Four lanes (AVX2).
    Four,
    /// Eight lanes (AVX-512F).
    Eight,
}

impl LaneWidth {
    /// Lanes per instruction.
    pub const fn lanes(self) -> usize {
        match self {
            LaneWidth::One => 1,
            LaneWidth::Four => 4,
            LaneWidth::Eight => 8,
        }
    }

    /// The instruction set the width is built for.
    pub fn isa(self) -> &'static str {
        match self {
            LaneWidth::One => "none",
            LaneWidth::Four => "avx2",
            LaneWidth::Eight => "avx512f",
        }
    }

    /// The width of `lanes` lanes, if the step is built for it and this processor runs it.
    pub fn of(lanes: usize) -> Option<LaneWidth> {
        let w = match lanes {
            1 => LaneWidth::One,
            4 => LaneWidth::Four,
            8 => LaneWidth::Eight,
            _ => return None,
        };
        (w.lanes() <= LaneWidth::best().lanes()).then_some(w)
    }

    /// The widest this processor runs.
    pub fn best() -> LaneWidth {
        #[cfg(target_arch = "x86_64")]
        {
            if std::arch::is_x86_feature_detected!("avx512f") {
                return LaneWidth::Eight;
            }
            if std::arch::is_x86_feature_detected!("avx2") {
                return LaneWidth::Four;
            }
        }
        LaneWidth::One
    }
}

/// The lane width [`step_all`] uses on this processor: `ROLLOUT_LANES` (1, 4 or 8) when set
/// and run by it, else [`LaneWidth::best`].
pub fn lane_width() -> LaneWidth {
    static W: std::sync::OnceLock<LaneWidth> = std::sync::OnceLock::new();
    *W.get_or_init(|| {
        std::env::var("ROLLOUT_LANES")
            .ok()
            .and_then(|s| s.trim().parse().ok())
            .and_then(LaneWidth::of)
            .unwrap_or_else(LaneWidth::best)
    })
}

/// Steps every plant one RK4 step of `dt_s`, each exactly as [`Plant::step`] would: the
/// plants that step in lanes ([`Plant::steps_in_lanes`]) in groups of one shape, as many per
/// instruction as [`lane_width`] gives (a group short of a full batch steps at the narrowest
/// width that holds it, [`group_width`], and fills its spare lanes with its last plant's data,
/// whose results there are dropped); the others one by one.
pub fn step_all(plants: &mut [&mut Plant], dt_s: f64) {
    step_all_with(plants, dt_s, lane_width());
}

/// [`step_all`] at lane width `w`.
pub fn step_all_with(plants: &mut [&mut Plant], dt_s: f64, w: LaneWidth) {
    let mut order: Vec<(Shape, usize)> = Vec::with_capacity(plants.len());
    for (i, p) in plants.iter_mut().enumerate() {
        match p.lane_shape() {
            Some(s) => order.push((s, i)),
            None => p.step(dt_s),
        }
    }
    order.sort();
    for same in order.chunk_by(|a, b| a.0 == b.0) {
        for group in same.chunks(w.lanes()) {
            let mut idx = [0; LaneWidth::Eight.lanes()];
            for (slot, o) in idx.iter_mut().zip(group) {
                *slot = o.1;
            }
            let gw = group_width(group.len(), w);
            step_group(plants, &idx[..group.len()], &group[0].0, dt_s, gw);
        }
    }
}

/// The width a group of `n` plants of one shape steps at, `w` at most: a step costs every
/// lane of its width whatever the lanes hold, so a short group takes a narrower one. One plant
/// steps alone (its scalar step costs less than four lanes'); two to four take four lanes
/// where `w` is wider and the processor has them; more take `w`. Every width gives each plant
/// the scalar step's bits, so the choice moves no result.
pub fn group_width(n: usize, w: LaneWidth) -> LaneWidth {
    match n {
        0 | 1 => LaneWidth::One,
        2..=4 if w == LaneWidth::Eight => LaneWidth::of(4).unwrap_or(w),
        _ => w,
    }
}

/// The working states and parameters of one lane width, kept between steps (a step writes
/// every part it reads, so nothing is zeroed or copied whole).
pub(crate) struct Scratch<const N: usize> {
    params: ParamsCache<N>,
    x0: LaneState<N>,
    k: [LaneState<N>; 4],
    x: LaneState<N>,
}

impl<const N: usize> Scratch<N> {
    fn new() -> Box<Scratch<N>> {
        Box::new(Scratch {
            params: ParamsCache::default(),
            x0: LaneState::ZERO,
            k: [LaneState::ZERO; 4],
            x: LaneState::ZERO,
        })
    }
}

/// Groups whose parameters [`ParamsCache`] keeps gathered: a sweep's runs in flight fill
/// about four groups of each shape.
const KEPT_GROUPS: usize = 8;

/// The parameters of the last groups stepped, gathered into lanes, each under its plants'
/// `params_key`s in lane order and its shape: a group stepped again finds them there and
/// gathers only its inputs.
#[derive(Default)]
struct ParamsCache<const N: usize> {
    kept: Vec<Kept<N>>,
    steps: u64,
}

/// One group's parameters in [`ParamsCache`].
struct Kept<const N: usize> {
    shape: Shape,
    /// The plants' `params_key`s, in lane order.
    keys: [u64; N],
    /// The cache's step count when the group was last stepped.
    used: u64,
    params: Box<derivative::Params<N>>,
}

impl<const N: usize> ParamsCache<N> {
    /// The parameters and inputs of `ps` (of shape `shape`), in lanes.
    #[inline(always)]
    fn of(&mut self, ps: &[&Plant; N], shape: &Shape) -> &derivative::Params<N> {
        self.steps += 1;
        let keys: [u64; N] = std::array::from_fn(|j| ps[j].params_key);
        let i = match self
            .kept
            .iter()
            .position(|e| e.keys == keys && e.shape == *shape)
        {
            Some(i) => {
                // A debug build and the plant's own tests check every kept gather.
                #[cfg(any(test, debug_assertions))]
                {
                    let mut fresh = (*self.kept[i].params).clone();
                    fresh.gather_parameters(ps, shape);
                    assert!(
                        fresh.same_bits(&self.kept[i].params),
                        "a plant's parameters changed under its params_key"
                    );
                }
                i
            }
            None => {
                let i = if self.kept.len() < KEPT_GROUPS {
                    self.kept.push(Kept {
                        shape: *shape,
                        keys,
                        used: 0,
                        params: Box::new(derivative::Params::ZERO),
                    });
                    self.kept.len() - 1
                } else {
                    let oldest = self.kept.iter().enumerate().min_by_key(|(_, e)| e.used);
                    oldest.map_or(0, |(i, _)| i)
                };
                let e = &mut self.kept[i];
                e.shape = *shape;
                e.keys = keys;
                e.params.gather_parameters(ps, shape);
                i
            }
        };
        let e = &mut self.kept[i];
        e.used = self.steps;
        e.params.gather_inputs(ps, shape);
        &e.params
    }
}

thread_local! {
    static SCRATCH_4: std::cell::RefCell<Box<Scratch<4>>> = std::cell::RefCell::new(Scratch::new());
    static SCRATCH_8: std::cell::RefCell<Box<Scratch<8>>> = std::cell::RefCell::new(Scratch::new());
}

/// Steps the plants `idx` (at most `w` lanes, one shape) together.
fn step_group(plants: &mut [&mut Plant], idx: &[usize], shape: &Shape, dt_s: f64, w: LaneWidth) {
    match w {
        #[cfg(target_arch = "x86_64")]
        LaneWidth::Four => SCRATCH_4.with_borrow_mut(|s| {
            // SAFETY: `LaneWidth::of` and `best` hand out `Four` only where the processor
            // has AVX2.
            unsafe { lanes_4(s, plants, idx, shape, dt_s) }
        }),
        #[cfg(target_arch = "x86_64")]
        LaneWidth::Eight => SCRATCH_8.with_borrow_mut(|s| {
            // SAFETY: `LaneWidth::of` and `best` hand out `Eight` only where the processor
            // has AVX-512F.
            unsafe { lanes_8(s, plants, idx, shape, dt_s) }
        }),
        _ => {
            for &i in idx {
                plants[i].step(dt_s);
            }
        }
    }
}

/// The step and the derivative of one lane width, each compiled for its instruction set (the
/// derivative out of line: the step calls it four times).
macro_rules! width {
    ($lanes:ident, $deriv:ident, $n:literal, $feature:literal) => {
        /// The step of this width.
        ///
        /// # Safety
        /// The processor must have the width's instruction set.
        #[cfg(target_arch = "x86_64")]
        #[target_feature(enable = $feature)]
        unsafe fn $lanes(
            s: &mut Scratch<$n>,
            plants: &mut [&mut Plant],
            idx: &[usize],
            shape: &Shape,
            dt_s: f64,
        ) {
            step_lanes::<$n>(s, plants, idx, shape, dt_s, $deriv);
        }

        /// The derivative of this width.
        ///
        /// # Safety
        /// The processor must have the width's instruction set.
        #[cfg(target_arch = "x86_64")]
        #[target_feature(enable = $feature)]
        #[inline(never)]
        unsafe fn $deriv(
            p: &derivative::Params<$n>,
            shape: &Shape,
            x: &LaneState<$n>,
            d: &mut LaneState<$n>,
        ) {
            derivative::derivative::<$n>(p, shape, x, d);
        }
    };
}

width!(lanes_4, derivative_4, 4, "avx2");
width!(lanes_8, derivative_8, 8, "avx512f");

/// A derivative of `N` lanes compiled for its instruction set.
type Derivative<const N: usize> =
    unsafe fn(&derivative::Params<N>, &Shape, &LaneState<N>, &mut LaneState<N>);

/// Most units a plant stepping in lanes has (the shipped aircraft have up to 6).
pub(crate) const LANE_UNITS: usize = 8;

/// The integrated state of `N` lanes (the first `n` units of each per-unit array used).
#[derive(Clone, Copy)]
pub(crate) struct LaneState<const N: usize> {
    pub(crate) pos: V3<N>,
    pub(crate) att: Q<N>,
    pub(crate) vel: V3<N>,
    pub(crate) omega: V3<N>,
    pub(crate) caster: [L<N>; LANE_UNITS],
    pub(crate) caster_rate: [L<N>; LANE_UNITS],
    pub(crate) stick: [V2<N>; LANE_UNITS],
    pub(crate) wheel_omega: [L<N>; LANE_UNITS],
}

impl<const N: usize> LaneState<N> {
    const ZERO: LaneState<N> = LaneState {
        pos: V3::ZERO,
        att: Q {
            x: L::ZERO,
            y: L::ZERO,
            z: L::ZERO,
            w: L::ZERO,
        },
        vel: V3::ZERO,
        omega: V3::ZERO,
        caster: [L::ZERO; LANE_UNITS],
        caster_rate: [L::ZERO; LANE_UNITS],
        stick: [V2::ZERO; LANE_UNITS],
        wheel_omega: [L::ZERO; LANE_UNITS],
    };

    #[inline(always)]
    fn gather(x: &mut LaneState<N>, s: &[&State; N], n: usize) {
        x.pos = V3::gather(|j| s[j].pos_ft);
        x.att = Q::gather(|j| s[j].att);
        x.vel = V3::gather(|j| s[j].vel_fps);
        x.omega = V3::gather(|j| s[j].omega_rps);
        for i in 0..n {
            x.caster[i] = L(std::array::from_fn(|j| s[j].caster_rad[i]));
            x.caster_rate[i] = L(std::array::from_fn(|j| s[j].caster_rate_rps[i]));
            x.stick[i] = V2::gather(|j| s[j].stick_ft[i]);
            x.wheel_omega[i] = L(std::array::from_fn(|j| s[j].wheel_omega_radps[i]));
        }
    }

    #[inline(always)]
    fn scatter(&self, j: usize, n: usize, s: &mut State) {
        s.pos_ft = self.pos.lane(j);
        s.att = self.att.lane(j);
        s.vel_fps = self.vel.lane(j);
        s.omega_rps = self.omega.lane(j);
        for i in 0..n {
            s.caster_rad[i] = self.caster[i].0[j];
            s.caster_rate_rps[i] = self.caster_rate[i].0[j];
            s.stick_ft[i] = DVec2::new(self.stick[i].x.0[j], self.stick[i].y.0[j]);
            s.wheel_omega_radps[i] = self.wheel_omega[i].0[j];
        }
    }

    /// `State::axpy_into`: `out = self + k d` over the first `n` units.
    #[inline(always)]
    fn axpy_into(&self, k: f64, d: &LaneState<N>, n: usize, out: &mut LaneState<N>) {
        out.pos = self.pos + k * d.pos;
        out.att = self.att.plus(d.att.scale(k));
        out.vel = self.vel + k * d.vel;
        out.omega = self.omega + k * d.omega;
        for i in 0..n {
            out.caster[i] = self.caster[i] + k * d.caster[i];
            out.caster_rate[i] = self.caster_rate[i] + k * d.caster_rate[i];
            out.stick[i] = self.stick[i].axpy(k, d.stick[i]);
            out.wheel_omega[i] = self.wheel_omega[i] + k * d.wheel_omega[i];
        }
    }
}

/// RK4's weighted sum of one component, as [`Plant::step`] writes it:
/// `x + dt/6 (k1 + 2 k2 + 2 k3 + k4)`.
#[inline(always)]
fn rk_sum<const N: usize>(h6: f64, x: L<N>, k: [L<N>; 4]) -> L<N> {
    x + h6 * (k[0] + 2.0 * k[1] + 2.0 * k[2] + k[3])
}

#[inline(always)]
fn rk_sum3<const N: usize>(h6: f64, x: V3<N>, k: [V3<N>; 4]) -> V3<N> {
    x + h6 * (k[0] + 2.0 * k[1] + 2.0 * k[2] + k[3])
}

/// One RK4 step of the plants `idx` in `N` lanes.
#[inline(always)]
fn step_lanes<const N: usize>(
    sc: &mut Scratch<N>,
    plants: &mut [&mut Plant],
    idx: &[usize],
    shape: &Shape,
    dt_s: f64,
    deriv: Derivative<N>,
) {
    debug_assert!(!idx.is_empty() && idx.len() <= N);
    let lane = |j: usize| idx[j.min(idx.len() - 1)];
    let n = shape.n_gear;
    let Scratch {
        params,
        x0,
        k: [k1, k2, k3, k4],
        x,
    } = sc;
    let params = {
        let ps: [&Plant; N] = std::array::from_fn(|j| &*plants[lane(j)]);
        let states: [&State; N] = std::array::from_fn(|j| &ps[j].state);
        LaneState::gather(x0, &states, n);
        params.of(&ps, shape)
    };
    // SAFETY: `deriv` is the derivative of this step's width, whose instruction set the
    // caller checked.
    unsafe { deriv(params, shape, x0, k1) };
    x0.axpy_into(0.5 * dt_s, k1, n, x);
    unsafe { deriv(params, shape, x, k2) };
    x0.axpy_into(0.5 * dt_s, k2, n, x);
    unsafe { deriv(params, shape, x, k3) };
    x0.axpy_into(dt_s, k3, n, x);
    unsafe { deriv(params, shape, x, k4) };
    let h6 = dt_s / 6.0;
    let s = x0;
    s.pos = rk_sum3(h6, s.pos, [k1.pos, k2.pos, k3.pos, k4.pos]);
    // (s.att + (k1 + k2 2 + k3 2 + k4) (dt/6)).normalize()
    let ksum = k1
        .att
        .plus(k2.att.scale(2.0))
        .plus(k3.att.scale(2.0))
        .plus(k4.att);
    s.att = s.att.plus(ksum.scale(h6)).normalize();
    s.vel = rk_sum3(h6, s.vel, [k1.vel, k2.vel, k3.vel, k4.vel]);
    s.omega = rk_sum3(h6, s.omega, [k1.omega, k2.omega, k3.omega, k4.omega]);
    for i in 0..n {
        s.caster[i] = rk_sum(
            h6,
            s.caster[i],
            [k1.caster[i], k2.caster[i], k3.caster[i], k4.caster[i]],
        );
        s.caster_rate[i] = rk_sum(
            h6,
            s.caster_rate[i],
            [
                k1.caster_rate[i],
                k2.caster_rate[i],
                k3.caster_rate[i],
                k4.caster_rate[i],
            ],
        );
        let st = [k1.stick[i], k2.stick[i], k3.stick[i], k4.stick[i]];
        s.stick[i] = V2::new(
            rk_sum(h6, s.stick[i].x, st.map(|v| v.x)),
            rk_sum(h6, s.stick[i].y, st.map(|v| v.y)),
        );
        s.wheel_omega[i] = rk_sum(
            h6,
            s.wheel_omega[i],
            [
                k1.wheel_omega[i],
                k2.wheel_omega[i],
                k3.wheel_omega[i],
                k4.wheel_omega[i],
            ],
        );
        if shape.units[i] == UnitKind::Castering {
            let stop = params.gear[i].stop;
            let over = s.caster[i].gt(stop);
            let under = s.caster[i].lt(-stop);
            s.caster[i] = over.select(stop, under.select(-stop, s.caster[i]));
            s.caster_rate[i] = over.select(
                s.caster_rate[i].min_s(0.0),
                under.select(s.caster_rate[i].max_s(0.0), s.caster_rate[i]),
            );
        }
    }
    // Each lane's yaw as `Plant::end_step` works it out, all lanes at once.
    let q = s.att;
    let yaw = fast::atan2(
        2.0 * (q.w * q.z + q.x * q.y),
        1.0 - 2.0 * (q.y * q.y + q.z * q.z),
    );
    let r = reported(s.att, s.vel);
    for (j, &p) in idx.iter().enumerate() {
        let plant = &mut *plants[p];
        s.scatter(j, n, &mut plant.state);
        plant.end_step_at(dt_s, yaw.0[j]);
        plant.reported = Some(Reported {
            key: reported_key(&plant.state),
            bank_rad: r.bank.0[j],
            pitch_rad: r.pitch.0[j],
            ground_velocity_fps: r.ground_velocity.lane(j),
            track_rad: r.track.0[j],
        });
    }
}

/// What the state messages report of `N` lanes' states, at once.
struct LaneReported<const N: usize> {
    bank: L<N>,
    pitch: L<N>,
    ground_velocity: V3<N>,
    track: L<N>,
}

/// [`Plant::bank_pitch_rad`], [`Plant::ground_velocity_fps`] and the track of
/// [`Plant::ground_sideslip_rad`] of the lanes' attitudes `att` and body velocities `vel`,
/// each lane's the scalar functions' to the bit.
#[inline(always)]
fn reported<const N: usize>(att: Q<N>, vel: V3<N>) -> LaneReported<N> {
    // `Plant::bank_parts`: glam's matrix-to-Euler conversion, the bank 0 at gimbal lock.
    let m = M3::from_quat(att);
    let cos_pitch = (m.z_axis.z * m.z_axis.z + m.y_axis.z * m.y_axis.z).sqrt();
    let level = cos_pitch.gt_s(16.0 * f64::EPSILON);
    let bank = level.select(fast::atan2(m.y_axis.z, m.z_axis.z), L::ZERO);
    let pitch = fast::atan2(-m.x_axis.z, cos_pitch);
    let ground_velocity = att.mul_vec3(vel);
    let track = fast::atan2(ground_velocity.y, ground_velocity.x);
    LaneReported {
        bank,
        pitch,
        ground_velocity,
        track,
    }
}
