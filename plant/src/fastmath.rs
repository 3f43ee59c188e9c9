//! Elementary functions for the plant's inner loop, each cheaper than libm's and each with
//! its error bound tested against the standard library (`tests` below).
//!
//! The plant step calls `atan2` three or four times per derivative evaluation (tire slip,
//! bank for camber thrust, angle of attack, caster alignment) and `hypot` twice; glibc's
//! versions cost about a third of a step. These keep the results within a few units in the
//! last place of the correctly rounded value, so no physics result moves beyond rounding.

use std::f64::consts::{FRAC_PI_2, FRAC_PI_4, PI};

/// `pi/2 - FRAC_PI_2`: the part of pi/2 that does not fit in an f64 (Cephes `MOREBITS`).
const PIO2_LO: f64 = 6.123_233_995_736_766e-17;

/// Cephes `atan.c` numerator, highest power first: `atan(t) = t + t z P(z)/Q(z)`, `z = t^2`,
/// for `|t| <= 0.66`, peak relative error 2.2e-16 (Moshier, *Methods and Programs for
/// Mathematical Functions*, 1989).
const P: [f64; 5] = [
    -8.750_608_600_031_904e-1,
    -1.615_753_718_733_365e1,
    -7.500_855_792_314_705e1,
    -1.228_866_684_490_136e2,
    -6.485_021_904_942_025e1,
];

/// Cephes `atan.c` denominator below its leading `z^5`, highest power first.
const Q: [f64; 5] = [
    2.485_846_490_142_306e1,
    1.650_270_098_316_988e2,
    4.328_810_604_912_903e2,
    4.853_903_996_359_137e2,
    1.945_506_571_482_614e2,
];

/// `atan2(y, x)` in `[-pi, pi]`, within 1.5 ulp of libm's (measured worst 1.04 ulp over
/// the whole plane, see `tests`); zeros, infinities and NaN are handed to the standard
/// library, so every special case is IEEE's.
///
/// One division to reduce the argument to `t = min/max` in `[0, 1]`, folded to
/// `|t| <= 0.66` by `atan(t) = pi/4 + atan((t - 1)/(t + 1))`, then Cephes' rational
/// approximation and the octant's reflection.
#[inline]
pub fn atan2(y: f64, x: f64) -> f64 {
    let (ay, ax) = (y.abs(), x.abs());
    let (lo, hi, steep) = if ay > ax {
        (ax, ay, true)
    } else {
        (ay, ax, false)
    };
    // Zero, infinite or NaN arguments: the standard library's special cases.
    if !(hi > 0.0 && hi < f64::INFINITY) || lo.is_nan() {
        return y.atan2(x);
    }
    let (t, base, base_lo) = if lo > 0.66 * hi {
        ((lo - hi) / (lo + hi), FRAC_PI_4, 0.5 * PIO2_LO)
    } else {
        (lo / hi, 0.0, 0.0)
    };
    let z = t * t;
    let p = (((P[0] * z + P[1]) * z + P[2]) * z + P[3]) * z + P[4];
    let q = ((((z + Q[0]) * z + Q[1]) * z + Q[2]) * z + Q[3]) * z + Q[4];
    // atan(lo/hi) in [0, pi/4].
    let mut r = base + (t + t * (z * p / q) + base_lo);
    if steep {
        r = (FRAC_PI_2 - r) + PIO2_LO;
    }
    if x < 0.0 {
        r = (PI - r) + 2.0 * PIO2_LO;
    }
    if y.is_sign_negative() { -r } else { r }
}

/// `sqrt(x^2 + y^2)` without libm's scaling against overflow and underflow: within 1 ulp of
/// `hypot` for `|x|, |y|` between 1e-150 and 1e150 (tested), far beyond any speed, force
/// or length the plant carries.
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

#[cfg(test)]
mod tests {
    use super::*;
    use rand_chacha::ChaCha8Rng;
    use rand_chacha::rand_core::{Rng, SeedableRng};

    /// Uniform in `[lo, hi)`.
    fn uniform(rng: &mut ChaCha8Rng, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * ((rng.next_u64() >> 11) as f64 / (1u64 << 53) as f64)
    }

    /// Distance in units in the last place between `a` and the reference `b`.
    fn ulps(a: f64, b: f64) -> f64 {
        if a == b {
            return 0.0;
        }
        let ulp = (b.abs().max(f64::MIN_POSITIVE) * f64::EPSILON).max(f64::from_bits(1));
        (a - b).abs() / ulp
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
