//! [`crate::fastmath`] and the plant's angle wrap over lanes, each lane's result the scalar
//! function's to the bit.

use super::lanes::{B, L};
use crate::fastmath::{ATAN_POLY, OCTANT, TAN_PI_8};
use crate::state::wrap_pi;

/// [`crate::fastmath::atan2`] lane by lane: its polynomial on every lane at once, the standard
/// library's special cases (zeros, infinities, NaN) lane by lane where they occur.
#[inline(always)]
pub fn atan2<const N: usize>(y: L<N>, x: L<N>) -> L<N> {
    let (ay, ax) = (y.abs(), x.abs());
    let steep = ay.gt(ax);
    let lo = steep.select(ax, ay);
    let hi = steep.select(ay, ax);
    let special = !hi.gt_s(0.0).and(hi.lt_s(f64::INFINITY)).and(lo.ge_s(0.0));
    let fold = lo.gt(TAN_PI_8 * hi);
    let t = fold.select((lo - hi) / (lo + hi), lo / hi);
    let neg_x = x.lt_s(0.0);
    let z = t * t;
    let (z2, tz) = (z * z, t * z);
    let z4 = z2 * z2;
    let z8 = z4 * z4;
    let q0 = ATAN_POLY[0] + ATAN_POLY[1] * z;
    let q1 = ATAN_POLY[2] + ATAN_POLY[3] * z;
    let q2 = ATAN_POLY[4] + ATAN_POLY[5] * z;
    let q3 = ATAN_POLY[6] + ATAN_POLY[7] * z;
    let q4 = ATAN_POLY[8] + ATAN_POLY[9] * z;
    let r0 = q0 + q1 * z2;
    let r1 = q2 + q3 * z2;
    let r2 = q4 + ATAN_POLY[10] * z2;
    let p = (r0 + r1 * z4) + r2 * z8;
    let a = t + tz * p;
    // K = j pi/4 and the sign of atan(t) from the octant, as the scalar match chooses them:
    // (steep, x < 0) = (no, no): j = f; (yes, no): 2 - f, negated; (no, yes): 4 - f, negated;
    // (yes, yes): 2 + f.
    let o = |j: usize| (L::splat(OCTANT[j].0), L::splat(OCTANT[j].1));
    let pick = |m: B<N>, a: (L<N>, L<N>), b: (L<N>, L<N>)| (m.select(a.0, b.0), m.select(a.1, b.1));
    let right = pick(steep, pick(fold, o(1), o(2)), pick(fold, o(1), o(0)));
    let left = pick(steep, pick(fold, o(3), o(2)), pick(fold, o(3), o(4)));
    let (k_hi, k_lo) = pick(neg_x, left, right);
    let neg = B(std::array::from_fn(|i| steep.0[i] ^ neg_x.0[i]));
    let r = (neg.select(-a, a) + k_lo) + k_hi;
    let mut out = y.sign_negative().select(-r, r);
    if special.any() {
        for i in 0..N {
            if special.lane(i) {
                out.0[i] = y.0[i].atan2(x.0[i]);
            }
        }
    }
    out
}

/// [`crate::fastmath::tanh`] lane by lane: `+/-1` from 20 on without the call, libm's between.
#[inline(always)]
pub fn tanh<const N: usize>(x: L<N>) -> L<N> {
    let high = x.ge_s(20.0);
    let low = x.le_s(-20.0);
    let mut out = high.select(L::splat(1.0), L::splat(-1.0));
    let mid = !high.or(low);
    if mid.any() {
        for i in 0..N {
            if mid.lane(i) {
                out.0[i] = x.0[i].tanh();
            }
        }
    }
    out
}

/// The plant's angle wrap into `[-pi, pi)` lane by lane (every lane of a step is in range:
/// then nothing but the test).
#[inline(always)]
pub fn wrap<const N: usize>(a: L<N>) -> L<N> {
    use std::f64::consts::PI;
    let inside = a.ge_s(-PI).and(a.lt_s(PI));
    if inside.all() { a } else { a.map(wrap_pi) }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fastmath;
    use rand_chacha::ChaCha8Rng;
    use rand_chacha::rand_core::{Rng, SeedableRng};
    use std::array;

    fn unit(rng: &mut ChaCha8Rng) -> f64 {
        (rng.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }

    #[test]
    fn atan2_over_lanes_is_the_scalar_function_to_the_bit_special_cases_included() {
        let mut rng = ChaCha8Rng::seed_from_u64(36);
        let specials = [
            0.0,
            -0.0,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::NAN,
            1e-300,
            -1e300,
        ];
        for k in 0..20_000 {
            let pick = |rng: &mut ChaCha8Rng| -> f64 {
                if rng.next_u64().is_multiple_of(10) {
                    specials[(rng.next_u64() % specials.len() as u64) as usize]
                } else {
                    (2.0 * unit(rng) - 1.0) * 10f64.powf(16.0 * unit(rng) - 8.0)
                }
            };
            let y = L::<4>(array::from_fn(|_| pick(&mut rng)));
            let x = L::<4>(array::from_fn(|_| pick(&mut rng)));
            let got = atan2(y, x);
            for i in 0..4 {
                let want = fastmath::atan2(y.0[i], x.0[i]);
                assert_eq!(
                    got.0[i].to_bits(),
                    want.to_bits(),
                    "case {k} lane {i}: atan2({}, {})",
                    y.0[i],
                    x.0[i]
                );
            }
        }
    }
}
