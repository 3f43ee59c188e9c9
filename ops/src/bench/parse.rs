//! The files of a bench pass read: JSON reports, criterion's estimates, cyclictest's
//! histogram and JSBSim's steps (`jsbsim.json`).

use std::path::Path;

use runtime::latency::LatencySummary;

use super::STEPS_PER_ITERATION;
use crate::error::{OpsError, Result};

/// The JSON file `p` as a `T`.
pub(crate) fn read<T: for<'de> serde::Deserialize<'de>>(p: &Path) -> Result<T> {
    let t = read_text(p)?;
    serde_json::from_str(&t).map_err(|source| OpsError::Parse {
        path: p.to_path_buf(),
        source,
    })
}

/// The text of the file `p`.
pub(crate) fn read_text(p: &Path) -> Result<String> {
    std::fs::read_to_string(p).map_err(|e| OpsError::io(format!("reading {}", p.display()), e))
}

/// Mean time of one criterion benchmark iteration, ns (from its `estimates.json`).
pub(crate) fn criterion_mean_ns(dir: &Path) -> Result<f64> {
    let v: serde_json::Value = read(&dir.join("new/estimates.json"))?;
    v["mean"]["point_estimate"]
        .as_f64()
        .ok_or_else(|| OpsError::Data("estimates.json has no mean".into()))
}

/// cyclictest's latency histogram (`-h`), summarised as the percentiles of `timing.json`.
#[derive(Debug, Clone, PartialEq)]
pub struct Cyclictest {
    /// The command line, from the `# command:` line `scripts/bench.sh` writes first.
    pub command: Option<String>,
    /// Percentiles, us (1 us buckets; a percentile past the histogram is the maximum).
    pub latency_us: LatencySummary,
    /// Samples beyond the histogram's range.
    pub overflows: u64,
}

/// Parses the output of `cyclictest -q -h N ...`: bucket lines `<us> <count per thread>...`,
/// then `# Total:`, `# Min/Avg/Max Latencies:` and `# Histogram Overflows:` lines (one value
/// per thread). A `# not run: WHY` line (written by `scripts/bench.sh`) is an error naming why.
pub fn parse_cyclictest(text: &str) -> Result<Cyclictest> {
    let mut buckets: Vec<(u64, u64)> = Vec::new();
    let (mut command, mut max, mut avg, mut overflows) = (None, None, None, 0u64);
    let mut totals: Vec<u64> = Vec::new();
    let numbers = |s: &str| -> Vec<u64> {
        s.split_whitespace()
            .filter_map(|w| w.parse::<u64>().ok())
            .collect()
    };
    for line in text.lines().map(str::trim) {
        if let Some(why) = line.strip_prefix("# not run:") {
            return Err(OpsError::Data(format!(
                "cyclictest did not run: {}",
                why.trim()
            )));
        } else if let Some(c) = line.strip_prefix("# command:") {
            command = Some(c.trim().to_string());
        } else if let Some(v) = line.strip_prefix("# Total:") {
            totals = numbers(v);
        } else if let Some(v) = line.strip_prefix("# Max Latencies:") {
            max = numbers(v).into_iter().max();
        } else if let Some(v) = line.strip_prefix("# Avg Latencies:") {
            avg = Some(numbers(v));
        } else if let Some(v) = line.strip_prefix("# Histogram Overflows:") {
            overflows = numbers(v).iter().sum();
        } else if !line.starts_with('#') {
            let mut f = line.split_whitespace().map(str::parse::<u64>);
            if let (Some(Ok(us)), counts) = (f.next(), f) {
                let n: u64 = counts.map_while(Result::ok).sum();
                buckets.push((us, n));
            }
        }
    }
    let in_hist: u64 = buckets.iter().map(|b| b.1).sum();
    let count = in_hist + overflows;
    if count == 0 {
        return Err(OpsError::Data(
            "no cyclictest histogram (no samples)".into(),
        ));
    }
    buckets.sort_unstable();
    let max_us = max.unwrap_or_else(|| buckets.iter().rev().find(|b| b.1 > 0).map_or(0, |b| b.0));
    let quantile = |q: f64| -> f64 {
        let rank = ((q * count as f64).ceil() as u64).max(1);
        let mut seen = 0u64;
        for &(us, n) in &buckets {
            seen += n;
            if seen >= rank {
                return us as f64;
            }
        }
        max_us as f64
    };
    // The mean: cyclictest's per-thread averages weighted by the threads' totals, else the
    // histogram's own.
    let mean_us = match avg {
        Some(a) if !a.is_empty() && a.len() == totals.len() && totals.iter().sum::<u64>() > 0 => {
            let t: u64 = totals.iter().sum();
            a.iter()
                .zip(&totals)
                .map(|(a, n)| (a * n) as f64)
                .sum::<f64>()
                / t as f64
        }
        Some(a) if a.len() == 1 => a[0] as f64,
        _ => buckets.iter().map(|&(us, n)| (us * n) as f64).sum::<f64>() / in_hist.max(1) as f64,
    };
    Ok(Cyclictest {
        command,
        latency_us: LatencySummary {
            count,
            p50_us: quantile(0.5),
            p99_us: quantile(0.99),
            p999_us: quantile(0.999),
            max_us: max_us as f64,
            mean_us,
        },
        overflows,
    })
}

/// The in-process RK4 step of the sailplane, us (criterion's mean per step).
pub(crate) fn rk4_step_us(criterion: &Path) -> Result<f64> {
    let ns = criterion_mean_ns(&criterion.join("plant_rk4_steps/sgs_1_34"))?;
    Ok(ns / STEPS_PER_ITERATION / 1e3)
}

/// One JSBSim aircraft's ground roll (`scripts/jsbsim_ground_roll.py`).
#[derive(Debug, Clone, PartialEq, serde::Deserialize)]
pub(crate) struct JsbsimAircraft {
    pub(crate) aircraft: String,
    pub(crate) rollout_speed_kts: f64,
    pub(crate) steps_per_s_median: f64,
    pub(crate) steps_per_s_min: f64,
    pub(crate) steps_per_s_max: f64,
    /// The main gear's weight-on-wheels held through the roll.
    pub(crate) on_gear: bool,
    /// What `gear/unit[0]` is (nose or tail wheel).
    #[serde(default)]
    pub(crate) wow_unit0_is: String,
    #[serde(default)]
    pub(crate) wow_unit0_after_each_repeat: Vec<bool>,
}

/// `OUT/jsbsim.json`, written by `scripts/bench.sh` (`{"not_measured": why}` if it failed).
#[derive(Debug, Clone, PartialEq, serde::Deserialize)]
pub(crate) struct Jsbsim {
    pub(crate) jsbsim_version: String,
    pub(crate) aircraft: Vec<JsbsimAircraft>,
}

/// Reads `jsbsim.json`: a missing file, a `not_measured` note or no aircraft is an error
/// naming why (the rows are then "not measured").
pub(crate) fn read_jsbsim(path: &Path) -> Result<Jsbsim> {
    let v: serde_json::Value = read(path)?;
    if let Some(why) = v.get("not_measured") {
        return Err(OpsError::Data(
            why.as_str().unwrap_or("JSBSim step failed").to_string(),
        ));
    }
    let j: Jsbsim = serde_json::from_value(v).map_err(|source| OpsError::Parse {
        path: path.to_path_buf(),
        source,
    })?;
    if j.aircraft.is_empty() {
        return Err(OpsError::Data(format!(
            "{} lists no aircraft",
            path.display()
        )));
    }
    Ok(j)
}

/// The plant's criterion steps/s (the mean iteration) for `aircraft` (`plant_rk4_steps/NAME`).
pub(crate) fn plant_steps_per_s(criterion: &Path, aircraft: &str) -> Result<f64> {
    let ns = criterion_mean_ns(&criterion.join("plant_rk4_steps").join(aircraft))?;
    Ok(STEPS_PER_ITERATION / (ns * 1e-9))
}

/// One sweep of `OUT/sweep.json` (`scripts/bench.sh`): a `rollout envelope` run.
#[derive(Debug, Clone, PartialEq, serde::Deserialize)]
pub(crate) struct SweepRun {
    /// `grid` (the README's) or `monte_carlo` (1,000 runs).
    pub(crate) job: String,
    /// `scalar` or `batched`.
    pub(crate) plant: String,
    pub(crate) threads: u32,
    pub(crate) runs: u64,
    pub(crate) seconds: f64,
    /// The batched plant's lane width (1 for the scalar plant).
    pub(crate) lanes: u32,
    pub(crate) peak_rss_kib: u64,
    /// The pair it belongs to: a scalar and a batched run of one sweep with the same number
    /// ran one after the other (0 in a file of one round).
    #[serde(default)]
    pub(crate) round: u32,
}

/// `OUT/sweep.json`.
pub(crate) fn read_sweeps(path: &Path) -> Result<Vec<SweepRun>> {
    let v: serde_json::Value = read(path)?;
    let runs: Vec<SweepRun> =
        serde_json::from_value(v["runs"].clone()).map_err(|source| OpsError::Parse {
            path: path.to_path_buf(),
            source,
        })?;
    if runs.is_empty() {
        return Err(OpsError::Data(format!("{} lists no sweep", path.display())));
    }
    Ok(runs)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn histogram(buckets: &[(u64, u64)], overflows: u64, max: u64) -> String {
        let mut t = String::from("# command: cyclictest -q -i 1000\n# Histogram\n");
        for (us, n) in buckets {
            t += &format!("{us:06} {n:06}\n");
        }
        let total: u64 = buckets.iter().map(|b| b.1).sum::<u64>() + overflows;
        t += &format!(
            "# Total: {total:09}\n# Min Latencies: 00001\n# Avg Latencies: 00004\n# Max Latencies: {max:05}\n# Histogram Overflows: {overflows:05}\n# Histogram Overflow at cycle number:\n# Thread 0:\n"
        );
        t
    }

    #[test]
    fn cyclictest_histogram_gives_nearest_rank_percentiles() {
        // 1000 samples: 500 at 3 us, 490 at 5 us, 9 at 40 us, 1 at 900 us.
        let text = histogram(&[(0, 0), (3, 500), (5, 490), (40, 9), (900, 1)], 0, 900);
        let c = parse_cyclictest(&text).unwrap();
        assert_eq!(c.command.as_deref(), Some("cyclictest -q -i 1000"));
        let l = c.latency_us;
        assert_eq!(l.count, 1000);
        assert_eq!(l.p50_us, 3.0);
        assert_eq!(l.p99_us, 5.0);
        assert_eq!(l.p999_us, 40.0);
        assert_eq!(l.max_us, 900.0);
        assert_eq!(l.mean_us, 4.0);
        assert_eq!(c.overflows, 0);
    }

    #[test]
    fn cyclictest_overflows_count_and_fall_back_to_the_maximum() {
        // 100 samples in the histogram, 2 past it (max 25 ms): p99 is past the histogram.
        let text = histogram(&[(10, 98)], 2, 25_000);
        let c = parse_cyclictest(&text).unwrap();
        assert_eq!(c.latency_us.count, 100);
        assert_eq!(c.overflows, 2);
        assert_eq!(c.latency_us.p50_us, 10.0);
        assert_eq!(c.latency_us.p99_us, 25_000.0);
    }

    #[test]
    fn cyclictest_threads_are_summed() {
        let text = "000002 000010 000030\n000004 000010 000000\n# Total: 000000020 000000030\n# Max Latencies: 00004 00002\n";
        let c = parse_cyclictest(text).unwrap();
        assert_eq!(c.latency_us.count, 50);
        assert_eq!(c.latency_us.p50_us, 2.0);
        assert_eq!(c.latency_us.p99_us, 4.0);
        assert_eq!(c.latency_us.max_us, 4.0);
    }

    #[test]
    fn a_skipped_cyclictest_says_why() {
        let e = parse_cyclictest("# not run: rt-tests could not be installed\n").unwrap_err();
        assert!(format!("{e}").contains("could not be installed"));
        assert!(parse_cyclictest("").is_err());
    }
}
