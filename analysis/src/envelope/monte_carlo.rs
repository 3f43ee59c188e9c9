//! Monte Carlo: the turbulence seed of each repetition and the 95 % interval of a proportion.

use crate::seed::splitmix64;

/// The z value of a two-sided 95 % normal interval.
const Z95: f64 = 1.959_963_984_540_054;

/// The 95 % Wilson score interval of a proportion of `k` successes in `n` trials:
/// with p = k/n and z = 1.959964,
/// `(p + z²/2n ± z √(p(1-p)/n + z²/4n²)) / (1 + z²/n)`, clamped to [0, 1] (exactly 0 at
/// k = 0 and 1 at k = n). `n = 0` gives (0, 1).
pub fn wilson95(k: u32, n: u32) -> (f64, f64) {
    if n == 0 {
        return (0.0, 1.0);
    }
    let (k, n) = (f64::from(k), f64::from(n));
    let p = k / n;
    let z2 = Z95 * Z95;
    let denom = 1.0 + z2 / n;
    let center = (p + z2 / (2.0 * n)) / denom;
    let half = Z95 * (p * (1.0 - p) / n + z2 / (4.0 * n * n)).sqrt() / denom;
    // At k = 0 and k = n the bound is exactly 0 (1); rounding would leave ~1e-17.
    let low = if k == 0.0 {
        0.0
    } else {
        (center - half).max(0.0)
    };
    let high = if k == n {
        1.0
    } else {
        (center + half).min(1.0)
    };
    (low, high)
}

/// The turbulence seed of repetition `rep` of grid case `case` under base seed `seed`:
/// splitmix64 chained over the three, top bit cleared (the scenario takes 0..=i64::MAX).
pub fn mc_seed(seed: u64, case: usize, rep: u32) -> u64 {
    let h = splitmix64(splitmix64(splitmix64(seed) ^ case as u64) ^ u64::from(rep));
    h & (i64::MAX as u64)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wilson_matches_hand_computed_intervals() {
        // z = 1.96: 0/10 -> (0, 0.2775); 5/10 -> 0.5 -/+ 0.2634; 10/10 -> (0.7225, 1).
        let close = |a: f64, b: f64| (a - b).abs() < 5e-5;
        let (l, h) = wilson95(0, 10);
        assert!(l == 0.0 && close(h, 0.2775), "{l} {h}");
        let (l, h) = wilson95(5, 10);
        assert!(close(l, 0.2366) && close(h, 0.7634), "{l} {h}");
        let (l, h) = wilson95(10, 10);
        assert!(close(l, 0.7225) && h == 1.0, "{l} {h}");
    }

    #[test]
    fn every_repetition_of_every_case_gets_its_own_valid_seed_and_base_seeds_do_not_overlap() {
        // A grid of 300 cases x 100 repetitions under two base seeds: no two samples share a
        // turbulence seed (each repetition is another draw), none of one base seed's appears
        // under the other (another base seed is another experiment), and each is one the
        // scenario takes (0..=i64::MAX).
        let mut all = std::collections::HashMap::new();
        for base in [1u64, 2] {
            for case in 0..300usize {
                for rep in 0..100u32 {
                    let s = mc_seed(base, case, rep);
                    assert!(s <= i64::MAX as u64, "{s}");
                    if let Some(other) = all.insert(s, (base, case, rep)) {
                        panic!("seed {s} of {:?} is also {other:?}", (base, case, rep));
                    }
                }
            }
        }
        assert_eq!(all.len(), 2 * 300 * 100);
        // The top bit is cleared, the others are used: about half of the seeds have bit 62 set.
        let high = all.keys().filter(|s| *s >> 62 & 1 == 1).count();
        assert!(
            (27_000..33_000).contains(&high),
            "{high} of 60000 with bit 62"
        );
    }
}
