//! What stepping several cases per SIMD instruction could buy the plant, measured on the
//! aerodynamics (a quarter of a step, and the same mix as the rest: square roots, a division,
//! an `atan2`, clamps and branches).
//!
//! [`loads4`] is `plant::aero::loads` transcribed for four cases at once, each branch a
//! per-lane select, and checked bit for bit against it on every input below before anything
//! is timed. Both are then timed as a dependent chain (each evaluation's input follows from
//! the last one's output), as in RK4, where a step cannot start before the previous one ends:
//!
//!     cargo run --release -p plant --example lane_ceiling
//!     CARGO_TARGET_DIR=target/v3 RUSTFLAGS="-C target-cpu=x86-64-v3" \
//!       cargo run --release -p plant --example lane_ceiling
//!
//! The first build uses x86-64's baseline SSE2 (two f64 lanes per instruction), the second
//! AVX2 (four). The ratio of the two per-case times is the ceiling of a batched plant.
use glam::DVec3;
use plant::aero::{ALPHA_LIMIT_RAD, MIN_AIRSPEED_FPS, loads};
use plant::aircraft::{Aero, Aircraft};
use plant::controls::Controls;
use plant::fastmath::{self, ATAN_POLY, OCTANT, TAN_PI_8};
use plant::units::RHO_SL_SLUG_PER_FT3;
use std::path::Path;
use std::time::Instant;

/// Four f64 lanes.
#[derive(Clone, Copy, Debug, PartialEq)]
struct F4([f64; 4]);

/// A per-lane condition: all ones or all zeros.
#[derive(Clone, Copy)]
struct M4([u64; 4]);

macro_rules! lanewise {
    ($tr:ident, $f:ident, $op:tt) => {
        impl std::ops::$tr for F4 {
            type Output = F4;
            #[inline(always)]
            fn $f(self, o: F4) -> F4 {
                F4(std::array::from_fn(|i| self.0[i] $op o.0[i]))
            }
        }
    };
}
lanewise!(Add, add, +);
lanewise!(Sub, sub, -);
lanewise!(Mul, mul, *);
lanewise!(Div, div, /);

impl std::ops::Neg for F4 {
    type Output = F4;
    #[inline(always)]
    fn neg(self) -> F4 {
        F4(self.0.map(|x| -x))
    }
}

impl F4 {
    #[inline(always)]
    fn splat(x: f64) -> F4 {
        F4([x; 4])
    }
    #[inline(always)]
    fn map(self, f: impl Fn(f64) -> f64) -> F4 {
        F4(self.0.map(f))
    }
    #[inline(always)]
    fn test(self, o: F4, f: impl Fn(f64, f64) -> bool) -> M4 {
        M4(std::array::from_fn(|i| {
            if f(self.0[i], o.0[i]) { !0 } else { 0 }
        }))
    }
    /// `a` where `m`, else `b`.
    #[inline(always)]
    fn select(m: M4, a: F4, b: F4) -> F4 {
        F4(std::array::from_fn(|i| {
            f64::from_bits((a.0[i].to_bits() & m.0[i]) | (b.0[i].to_bits() & !m.0[i]))
        }))
    }
}

impl M4 {
    #[inline(always)]
    fn not(self) -> M4 {
        M4(self.0.map(|x| !x))
    }
}

/// `fastmath::atan2` in four lanes (special operands handed to the scalar one).
#[inline(always)]
fn atan2_4(y: F4, x: F4) -> F4 {
    let (ay, ax) = (y.map(f64::abs), x.map(f64::abs));
    let steep = ay.test(ax, |a, b| a > b);
    let lo = F4::select(steep, ax, ay);
    let hi = F4::select(steep, ay, ax);
    let fold = lo.test(F4::splat(TAN_PI_8) * hi, |a, b| a > b);
    let t = F4::select(fold, lo - hi, lo) / F4::select(fold, lo + hi, hi);
    let z = t * t;
    let (z2, tz) = (z * z, t * z);
    let z4 = z2 * z2;
    let z8 = z4 * z4;
    let c = |k: usize| F4::splat(ATAN_POLY[k]);
    let r0 = (c(0) + c(1) * z) + (c(2) + c(3) * z) * z2;
    let r1 = (c(4) + c(5) * z) + (c(6) + c(7) * z) * z2;
    let r2 = (c(8) + c(9) * z) + c(10) * z2;
    let a = t + tz * ((r0 + r1 * z4) + r2 * z8);
    F4(std::array::from_fn(|i| {
        let (st, xn, f) = (steep.0[i] != 0, x.0[i] < 0.0, usize::from(fold.0[i] != 0));
        let (j, neg) = match (st, xn) {
            (false, false) => (f, false),
            (true, false) => (2 - f, true),
            (false, true) => (4 - f, true),
            (true, true) => (2 + f, false),
        };
        let (k_hi, k_lo) = OCTANT[j];
        let r = ((if neg { -a.0[i] } else { a.0[i] }) + k_lo) + k_hi;
        let (l, h) = (lo.0[i], hi.0[i]);
        if !(h > 0.0 && h < f64::INFINITY && l >= 0.0) {
            fastmath::atan2(y.0[i], x.0[i])
        } else if y.0[i].is_sign_negative() {
            -r
        } else {
            r
        }
    }))
}

/// The aerodynamic coefficients of four cases (one aircraft here, but each lane its own).
struct Aero4 {
    cy_beta: F4,
    cy_r: F4,
    cy_dr: F4,
    croll_beta: F4,
    croll_p: F4,
    croll_r: F4,
    croll_da: F4,
    cn_beta: F4,
    cn_r: F4,
    cn_p: F4,
    cn_da: F4,
    cn_dr: F4,
    /// Each side-view part's broadside drag area and station.
    parts: Vec<(F4, F4)>,
    cl: F4,
    cl_alpha: F4,
    cd0: F4,
    cd_k: F4,
    cm0: F4,
    cm_alpha: F4,
    cm_q: F4,
    cm_de: F4,
    s: F4,
    b: F4,
    cbar: F4,
}

impl Aero4 {
    fn of(a: &Aero) -> Self {
        let s = F4::splat;
        Aero4 {
            cy_beta: s(a.cy_beta_per_rad),
            cy_r: s(a.cy_r_per_rad),
            cy_dr: s(a.cy_dr_per_rad),
            croll_beta: s(a.croll_beta_per_rad),
            croll_p: s(a.croll_p_per_rad),
            croll_r: s(a.croll_r_per_rad),
            croll_da: s(a.croll_da_per_rad),
            cn_beta: s(a.cn_beta_per_rad),
            cn_r: s(a.cn_r_per_rad),
            cn_p: s(a.cn_p_per_rad),
            cn_da: s(a.cn_da_per_rad),
            cn_dr: s(a.cn_dr_per_rad),
            parts: a
                .crossflow()
                .parts()
                .iter()
                .map(|p| (s(p.cd_area_ft2), s(p.xn_ft)))
                .collect(),
            cl: s(a.cl),
            cl_alpha: s(a.cl_alpha_per_rad),
            cd0: s(a.cd0),
            cd_k: s(a.cd_k),
            cm0: s(a.cm0),
            cm_alpha: s(a.cm_alpha_per_rad),
            cm_q: s(a.cm_q_per_rad),
            cm_de: s(a.cm_de_per_rad),
            s: s(a.wing_area_ft2),
            b: s(a.span_ft),
            cbar: s(a.chord_ft),
        }
    }
}

/// Inputs of one evaluation: air velocity, body rates, rudder, aileron, elevator.
type In4 = ([F4; 3], [F4; 3], [F4; 3]);

/// `plant::aero::loads` for four cases: (force, moment), each a body-axis `[x, y, z]`.
#[inline(always)]
fn loads4(a: &Aero4, (v_air, omega, ctl): In4) -> ([F4; 3], [F4; 3]) {
    let [u, v, w] = v_air;
    let sp = F4::splat;
    let speed = ((u * u + v * v) + w * w).map(f64::sqrt);
    let live = speed.test(sp(MIN_AIRSPEED_FPS), |a, b| a >= b);
    let half_rho = sp(0.5 * RHO_SL_SLUG_PER_FT3);
    let qbar = half_rho * speed * speed;
    let sym = (u * u + w * w).map(f64::sqrt);
    let qbar_sym = half_rho * sym * sym;
    let inv_speed = sp(1.0) / speed;
    let half_inv = sp(0.5) * inv_speed;
    let ph = omega[0] * a.b * half_inv;
    let qh = omega[1] * a.cbar * half_inv;
    let rh = omega[2] * a.b * half_inv;
    let sin_beta = v * inv_speed;
    let lifting = sin_beta * (sym * inv_speed);
    let cy = a.cy_beta * lifting + a.cy_r * rh + a.cy_dr * ctl[0];
    let croll = a.croll_beta * lifting + a.croll_p * ph + a.croll_r * rh + a.croll_da * ctl[1];
    let cn = a.cn_beta * lifting + a.cn_r * rh + a.cn_p * ph + a.cn_da * ctl[1] + a.cn_dr * ctl[0];
    let (mut cross_sum, mut cross_moment) = (sp(0.0), sp(0.0));
    for &(cd_area, xn) in &a.parts {
        let v_i = v + omega[2] * xn;
        let drag = cd_area * v_i * v_i.map(f64::abs);
        cross_sum = cross_sum + drag;
        cross_moment = cross_moment + drag * xn;
    }
    let cross_lbf = -half_rho * cross_sum;
    let cross_ft_lbf = -half_rho * cross_moment;
    let alpha_air = atan2_4(w, u.map(f64::abs));
    let alpha = alpha_air.map(|x| x.clamp(-ALPHA_LIMIT_RAD, ALPHA_LIMIT_RAD));
    let held = alpha.test(alpha_air, |a, b| a != b);
    let has_sym = sym.test(sp(0.0), |a, b| a > b);
    let inv_sym = sp(1.0) / sym;
    let sin_alpha = F4::select(
        held,
        alpha.map(f64::signum) * sp(ALPHA_LIMIT_RAD.sin()),
        F4::select(has_sym, w * inv_sym, sp(0.0)),
    );
    let cos_alpha = F4::select(
        held,
        sp(ALPHA_LIMIT_RAD.cos()),
        F4::select(has_sym, u.map(f64::abs) * inv_sym, sp(1.0)),
    );
    let cl = a.cl + a.cl_alpha * alpha;
    let cd = a.cd0 + a.cd_k * cl * cl;
    let cm = a.cm0 + a.cm_alpha * alpha + a.cm_q * qh + a.cm_de * ctl[2];
    let qs = qbar * a.s;
    let qs_sym = qbar_sym * a.s;
    let k = -half_rho * a.s * cd * sym;
    let fore = F4::select(u.test(sp(0.0), |a, b| a < b), sp(-1.0), sp(1.0));
    let lift = qs_sym * cl;
    let zero = sp(0.0);
    let force = [
        (k * u + lift * (fore * sin_alpha)) + zero,
        (k * zero + lift * zero) + (qs * cy + cross_lbf),
        (k * w + lift * -cos_alpha) + zero,
    ];
    let moment = [
        qs * a.b * croll,
        qs_sym * a.cbar * cm,
        qs * a.b * cn + cross_ft_lbf,
    ];
    let dead = live.not();
    let f = force.map(|x| F4::select(dead, zero, x));
    let m = moment.map(|x| F4::select(dead, zero, x));
    (f, m)
}

/// Lane `i` of an input, as the scalar function takes it.
fn lane(x: &In4, i: usize) -> (DVec3, DVec3, Controls) {
    let v = |a: &[F4; 3]| DVec3::new(a[0].0[i], a[1].0[i], a[2].0[i]);
    let c = Controls {
        rudder_rad: x.2[0].0[i],
        aileron_rad: x.2[1].0[i],
        elevator_rad: x.2[2].0[i],
        ..Controls::default()
    };
    (v(&x.0), v(&x.1), c)
}

/// The next input of a chain from the last output (a small, bounded feedback).
#[inline(always)]
fn next(base: &In4, f: &[F4; 3], m: &[F4; 3]) -> In4 {
    let e = F4::splat(1e-9);
    let mut x = *base;
    x.0[0] = base.0[0] + f[0] * e;
    x.0[1] = base.0[1] + f[1] * e;
    x.1[2] = base.1[2] + m[2] * e;
    x
}

fn main() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../configs/aircraft/sgs_1_34.toml");
    let ac = Aircraft::load(&path).expect("the SGS 1-34 file loads");
    let a4 = Aero4::of(&ac.aero);
    let f = |a: [f64; 4]| F4(a);

    // Every branch of the scalar function in some lane: ahead, tail-first, broadside, beyond
    // the alpha limit both ways, pure cross-flow, below the minimum airspeed.
    let cases: Vec<In4> = vec![
        (
            [
                f([70.0, -40.0, 3.0, 60.0]),
                f([1.0, 5.0, 50.0, -2.0]),
                f([0.5, -2.0, 0.0, 30.0]),
            ],
            [
                f([0.01, -0.2, 0.0, 0.3]),
                f([0.02, 0.1, 0.0, -0.1]),
                f([0.03, 0.5, -0.4, 0.0]),
            ],
            [
                f([0.1, -0.3, 0.0, 0.2]),
                f([0.05, 0.0, -0.1, 0.1]),
                f([0.02, 0.1, 0.0, -0.2]),
            ],
        ),
        (
            [
                f([0.0, 0.3, 20.0, -70.0]),
                f([45.0, 0.2, -20.0, 0.0]),
                f([0.0, 0.1, -30.0, -1.0]),
            ],
            [
                f([0.0, 0.0, 0.2, -0.01]),
                f([0.0, 0.0, 0.1, 0.0]),
                f([0.7, 0.0, -0.2, 0.02]),
            ],
            [
                f([0.4, 0.0, -0.4, 0.0]),
                f([0.0, 0.1, 0.2, 0.0]),
                f([0.0, 0.0, 0.1, 0.3]),
            ],
        ),
    ];
    let mut checked = 0;
    for c in &cases {
        let mut x = *c;
        for _ in 0..1000 {
            let (f4, m4) = loads4(&a4, x);
            for i in 0..4 {
                let (v, om, ctl) = lane(&x, i);
                let s = loads(&ac, v, om, &ctl);
                let got_f = DVec3::new(f4[0].0[i], f4[1].0[i], f4[2].0[i]);
                let got_m = DVec3::new(m4[0].0[i], m4[1].0[i], m4[2].0[i]);
                let bits = |d: DVec3| d.to_array().map(f64::to_bits);
                assert_eq!(
                    bits(got_f),
                    bits(s.force_lbf),
                    "force, lane {i}, {v:?} {om:?}"
                );
                assert_eq!(
                    bits(got_m),
                    bits(s.moment_ft_lbf),
                    "moment, lane {i}, {v:?}"
                );
                checked += 1;
            }
            x = next(c, &f4, &m4);
        }
    }
    println!("four lanes equal plant::aero::loads bit for bit on {checked} evaluations");

    let n: u64 = 20_000_000;
    let base = cases[0];
    let reps = 5;
    let mut best = (f64::INFINITY, f64::INFINITY);
    for _ in 0..reps {
        let (v0, om0, ctl) = lane(&base, 0);
        let t0 = Instant::now();
        let mut v = v0;
        let mut om = om0;
        for _ in 0..n {
            let l = loads(&ac, std::hint::black_box(v), om, &ctl);
            v = DVec3::new(
                v0.x + l.force_lbf.x * 1e-9,
                v0.y + l.force_lbf.y * 1e-9,
                v0.z,
            );
            om.z = om0.z + l.moment_ft_lbf.z * 1e-9;
        }
        let scalar_ns = t0.elapsed().as_secs_f64() / n as f64 * 1e9;
        std::hint::black_box(v);
        let t0 = Instant::now();
        let mut x = base;
        for _ in 0..n / 4 {
            let (f4, m4) = loads4(&a4, std::hint::black_box(x));
            x = next(&base, &f4, &m4);
        }
        let lanes_ns = t0.elapsed().as_secs_f64() / n as f64 * 1e9;
        std::hint::black_box(x);
        best = (best.0.min(scalar_ns), best.1.min(lanes_ns));
    }
    let avx2 = cfg!(target_feature = "avx2");
    println!(
        "aero loads, dependent chain, best of {reps} x {n}: one case {:.1} ns; four lanes ({}) {:.1} ns per case: {:.2}x",
        best.0,
        if avx2 { "AVX2" } else { "SSE2" },
        best.1,
        best.0 / best.1
    );
}
