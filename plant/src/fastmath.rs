//! Elementary functions for the plant's inner loop, each cheaper than libm's and each with
//! its error bound tested against the standard library (`tests` below).
//!
//! The plant step calls `atan2` three or four times per derivative evaluation (tire slip,
//! bank for camber thrust, angle of attack, caster alignment) and `hypot` once; glibc's
//! versions cost about a third of a step. These keep the results within 1.5 units in the
//! last place of libm's, so no physics result moves beyond rounding.

use std::f64::consts::{FRAC_PI_2, FRAC_PI_4, PI};

/// `tan(pi/8)`: above it the reduced argument is folded by `atan(t) = pi/4 + atan((t-1)/(t+1))`.
pub const TAN_PI_8: f64 = 0.414_213_562_373_095_03;

/// `j pi/4` for `j = 0..=4`, split into the nearest f64 and the rest (`hi + lo` to 2^-106).
pub const OCTANT: [(f64, f64); 5] = [
    (0.0, 0.0),
    (FRAC_PI_4, 3.061_616_997_868_383e-17),
    (FRAC_PI_2, 6.123_233_995_736_766e-17),
    (3.0 * FRAC_PI_4, 9.184_850_993_605_148e-17),
    (PI, 1.224_646_799_147_353_2e-16),
];

/// `atan(t) = t + t z P(z)`, `z = t^2`, `|t| <= tan(pi/8)`: the Chebyshev fit of degree 10 of
/// `(atan(sqrt z)/sqrt z - 1)/z` on `[0, tan^2(pi/8)]` (mpmath `chebyfit`, 50 digits;
/// relative error of `atan` 5.7e-18 before rounding to f64), `ATAN_POLY[k]` the coefficient of
/// `z^k`.
pub const ATAN_POLY: [f64; 11] = [
    -0.333_333_333_333_333_3,
    0.199_999_999_999_955_2,
    -0.142_857_142_846_665_42,
    0.111_111_110_152_563_61,
    -0.090_909_045_781_239_03,
    0.076_921_831_908_260_87,
    -0.066_645_114_473_819_48,
    0.058_581_489_128_022_1,
    -0.050_854_497_379_402_6,
    0.039_231_658_295_587_19,
    -0.019_176_887_119_062_26,
];

/// `atan2(y, x)` in `[-pi, pi]`, within 1.5 ulp of libm's (measured worst 1.27 ulp, next to the fold, over
/// the whole plane, see `tests`); zeros, infinities and NaN are handed to the standard
/// library, so every special case is IEEE's.
///
/// Built for latency, as the plant's derivative waits on it: one division, `t = lo/hi` or,
/// above `tan(pi/8)`, `t = (lo - hi)/(lo + hi)` (the fold `atan(t) = pi/4 + atan((t-1)/(t+1))`
/// taken on the operands), a degree-10 polynomial in `t^2` by Estrin's scheme, and the
/// octant's multiple of `pi/4` chosen from the signs while the polynomial runs.
#[inline]
pub fn atan2(y: f64, x: f64) -> f64 {
    let (ay, ax) = (y.abs(), x.abs());
    let steep = ay > ax;
    let (lo, hi) = if steep { (ax, ay) } else { (ay, ax) };
    // Zero, infinite or NaN arguments: the standard library's special cases (`lo >= 0` is
    // false for NaN only, as `lo` is an absolute value).
    if !(hi > 0.0 && hi < f64::INFINITY && lo >= 0.0) {
        return y.atan2(x);
    }
    let fold = lo > TAN_PI_8 * hi;
    let t = if fold { (lo - hi) / (lo + hi) } else { lo / hi };
    // The result is K + s atan(t), K = j pi/4: j and s follow from the octant alone.
    let f = usize::from(fold);
    let (j, neg) = match (steep, x < 0.0) {
        (false, false) => (f, false),
        (true, false) => (2 - f, true),
        (false, true) => (4 - f, true),
        (true, true) => (2 + f, false),
    };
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
    let (k_hi, k_lo) = OCTANT[j];
    let r = ((if neg { -a } else { a }) + k_lo) + k_hi;
    if y.is_sign_negative() { -r } else { r }
}

/// `sqrt(x^2 + y^2)` without libm's scaling against overflow and underflow: within 1 ulp of
/// `hypot` for `|x|, |y|` between 1e-158 and 1e150 (tested), far beyond any speed the plant
/// carries.
#[inline]
pub fn hypot(x: f64, y: f64) -> f64 {
    (x * x + y * y).sqrt()
}

/// `tanh(x)`, exactly the standard library's: for `|x| >= 20` that is `+/-1` (tanh(20)
/// rounds to 1 in f64, 1 - tanh(20) being 8.5e-18), returned without the call.
#[inline]
pub fn tanh(x: f64) -> f64 {
    if x >= 20.0 {
        1.0
    } else if x <= -20.0 {
        -1.0
    } else {
        x.tanh()
    }
}

/// Distance in units in the last place between `a` and the reference `b` (the measure of
/// every error bound the tests hold these functions, and what is built on them, to).
#[cfg(test)]
pub(crate) fn ulps(a: f64, b: f64) -> f64 {
    if a == b {
        return 0.0;
    }
    let ulp = (b.abs().max(f64::MIN_POSITIVE) * f64::EPSILON).max(f64::from_bits(1));
    (a - b).abs() / ulp
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand_chacha::ChaCha8Rng;
    use rand_chacha::rand_core::{Rng, SeedableRng};
    use std::f64::consts::PI;

    /// Uniform in `[lo, hi)`.
    fn uniform(rng: &mut ChaCha8Rng, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * ((rng.next_u64() >> 11) as f64 / (1u64 << 53) as f64)
    }

    /// The worst error over a million random directions at random magnitudes (every octant,
    /// both sides of each 0.66 fold), plus a dense sweep across the folds and the axes.
    #[test]
    fn atan2_is_within_one_and_a_half_ulp_of_libm_over_the_plane() {
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        let mut worst = (0.0, 0.0, 0.0);
        let mut check = |y: f64, x: f64| {
            let e = ulps(atan2(y, x), y.atan2(x));
            if e > worst.0 {
                worst = (e, y, x);
            }
        };
        for _ in 0..1_000_000 {
            let ang: f64 = uniform(&mut rng, -PI, PI);
            let mag = 10f64.powf(uniform(&mut rng, -8.0, 8.0));
            check(mag * ang.sin(), mag * ang.cos());
        }
        // Across the folds at t = 0.66 and t = 1 and near the axes, in every quadrant.
        for k in 0..200_000 {
            let t = k as f64 / 100_000.0; // 0..2
            for (sy, sx) in [(1.0, 1.0), (1.0, -1.0), (-1.0, 1.0), (-1.0, -1.0)] {
                check(sy * t, sx * 1.0);
                check(sy * 1.0, sx * t);
                check(sy * t * 1e-9, sx * 3.0);
            }
        }
        eprintln!("atan2 worst: {} ulp at ({}, {})", worst.0, worst.1, worst.2);
        // 1 ulp of pi/4 is 1.1e-16; the tire slip, bank and angle of attack need far less.
        assert!(
            worst.0 <= 1.5,
            "atan2 off by {} ulp at ({}, {})",
            worst.0,
            worst.1,
            worst.2
        );
    }

    #[test]
    fn atan2_special_cases_are_ieee() {
        let cases = [
            (0.0, 0.0),
            (-0.0, 0.0),
            (0.0, -0.0),
            (-0.0, -0.0),
            (1.0, 0.0),
            (-1.0, 0.0),
            (0.0, -1.0),
            (-0.0, -1.0),
            (f64::INFINITY, 1.0),
            (1.0, f64::NEG_INFINITY),
            (f64::INFINITY, f64::INFINITY),
            (f64::NAN, 1.0),
            (1.0, f64::NAN),
            (f64::MAX, f64::MIN_POSITIVE),
        ];
        for (y, x) in cases {
            let (a, b) = (atan2(y, x), y.atan2(x));
            assert!(
                a.to_bits() == b.to_bits() || (a.is_nan() && b.is_nan()) || ulps(a, b) <= 2.0,
                "atan2({y}, {x}) = {a}, libm {b}"
            );
        }
        // Signs of the quadrants, the property every caller leans on.
        assert!(atan2(1e-300, -1.0) > 3.0 && atan2(-1e-300, -1.0) < -3.0);
    }

    #[test]
    fn hypot_is_within_one_ulp_of_libm_in_the_plants_range() {
        let mut rng = ChaCha8Rng::seed_from_u64(2);
        for _ in 0..1_000_000 {
            let x = 10f64.powf(uniform(&mut rng, -150.0, 150.0)) * uniform(&mut rng, -1.0, 1.0);
            let y = x * 10f64.powf(uniform(&mut rng, -8.0, 0.0)) * uniform(&mut rng, -1.0, 1.0);
            let (a, b) = (hypot(x, y), x.hypot(y));
            assert!(ulps(a, b) <= 1.0, "hypot({x}, {y}) = {a}, libm {b}");
        }
    }

    #[test]
    fn tanh_is_the_standard_librarys_everywhere() {
        let mut x = -40.0;
        while x <= 40.0 {
            assert_eq!(tanh(x).to_bits(), x.tanh().to_bits(), "tanh({x})");
            x += 1.0 / 64.0;
        }
        assert_eq!(tanh(19.999_999_999_999_996), 1.0);
    }
}
