//! The grid: the `--vary KEY=FROM:TO:STEP` and `--shard I/N` arguments, checked, and the
//! overrides of each case.

use std::path::Path;

use plant::wind::TurbulenceModel;
use runtime::inproc;

use super::{Grid, MAX_RUNS, Vary};
use crate::error::{AnalysisError, Result};
use crate::range::{Range, RangeError};

/// Parses `KEY=FROM:TO:STEP` into the key and its values; the values are rounded to the
/// decimals written in FROM and STEP, so `0.1` steps print as written.
pub fn parse_vary(arg: &str) -> Result<Vary> {
    let (key, range) = arg
        .split_once('=')
        .ok_or_else(|| bad(format!("--vary {arg}"), "expected KEY=FROM:TO:STEP"))?;
    let key = key.trim();
    if key.is_empty() {
        return Err(bad(format!("--vary {arg}"), "the key is empty"));
    }
    let values = Range::parse(range, MAX_RUNS).map_err(|e| {
        let problem = match e {
            RangeError::TooMany { count, .. } => {
                format!("{count} values, more than {MAX_RUNS} runs")
            }
            e => e.to_string(),
        };
        bad(format!("--vary {arg}"), format!("{key}: {problem}"))
    })?;
    let parts: Vec<&str> = range.split(':').collect();
    let decimals = |s: &str| s.trim().split_once('.').map_or(0, |(_, d)| d.len());
    let d = decimals(parts[0]).max(decimals(parts[2])).min(15);
    let values = values
        .points()
        .map(|v| format!("{v:.d$}").parse::<f64>().unwrap_or(v))
        .collect();
    Ok(Vary {
        key: key.to_string(),
        values,
    })
}

/// Parses `I/N` (0-based I).
pub fn parse_shard(s: &str) -> Result<(usize, usize)> {
    let bad = || {
        bad(
            format!("--shard {s}"),
            "expected I/N with 0 <= I < N (0-based)",
        )
    };
    let (i, n) = s.split_once('/').ok_or_else(bad)?;
    let (i, n): (usize, usize) = (
        i.trim().parse().map_err(|_| bad())?,
        n.trim().parse().map_err(|_| bad())?,
    );
    if n == 0 || i >= n {
        return Err(bad());
    }
    Ok((i, n))
}

/// A bad argument: an [`AnalysisError::Argument`] naming it as given.
fn bad(arg: impl Into<String>, problem: impl Into<String>) -> AnalysisError {
    AnalysisError::Argument {
        arg: arg.into(),
        problem: problem.into(),
    }
}

fn key_of(s: &str) -> &str {
    s.split_once('=').map_or(s, |(k, _)| k).trim()
}

impl Grid {
    /// Checks the arguments and builds the grid: every varied key is loaded with its first and
    /// last value (so an unknown key or a value out of range is an error naming it).
    pub fn new(
        scenario: &Path,
        vary_args: &[String],
        set: &[String],
        monte_carlo: Option<u32>,
        seed: u64,
        refine: Option<f64>,
    ) -> Result<Grid> {
        let vary: Vec<Vary> = vary_args
            .iter()
            .map(|a| parse_vary(a))
            .collect::<Result<_>>()?;
        for (i, v) in vary.iter().enumerate() {
            if vary[..i].iter().any(|w| w.key == v.key) {
                return Err(bad(format!("--vary {}", v.key), "the key is varied twice"));
            }
            if set.iter().any(|s| key_of(s) == v.key) {
                return Err(bad(
                    format!("--vary {}", v.key),
                    "the key is also given to --set",
                ));
            }
        }
        let cases = vary
            .iter()
            .try_fold(1usize, |n, v| n.checked_mul(v.values.len()))
            .unwrap_or(usize::MAX);
        let reps = monte_carlo.unwrap_or(1).max(1) as usize;
        if cases.saturating_mul(reps) > MAX_RUNS {
            return Err(bad(
                vary_args.join(" "),
                format!("the grid asks for {cases} cases x {reps} runs, more than {MAX_RUNS} runs"),
            ));
        }
        if let Some(t) = refine {
            if !(t.is_finite() && t > 0.0) {
                return Err(bad(format!("--refine {t}"), "must be a number > 0"));
            }
            if monte_carlo.is_some() {
                return Err(bad(
                    format!("--refine {t}"),
                    "not supported with --monte-carlo (the limits are grid-only)",
                ));
            }
        }
        if monte_carlo == Some(0) {
            return Err(bad("--monte-carlo 0", "must be at least 1"));
        }
        for v in &vary {
            for x in [v.values[0], *v.values.last().unwrap_or(&v.values[0])] {
                let mut o = set.to_vec();
                o.push(format!("{}={x}", v.key));
                inproc::load(scenario, &o).map_err(|source| AnalysisError::Vary {
                    arg: format!("{}={x}", v.key),
                    source,
                })?;
            }
        }
        if monte_carlo.is_some() {
            if set.iter().any(|s| key_of(s) == "wind.turbulence_seed")
                || vary.iter().any(|v| v.key == "wind.turbulence_seed")
            {
                return Err(bad(
                    "wind.turbulence_seed",
                    "--monte-carlo sets wind.turbulence_seed itself; do not --set or --vary it",
                ));
            }
            let (sc, _) = inproc::load(scenario, set)?;
            if !matches!(
                sc.wind.turbulence_model,
                TurbulenceModel::Dryden | TurbulenceModel::GaussMarkov
            ) {
                return Err(bad(
                    "wind.turbulence_model",
                    format!(
                        "--monte-carlo needs wind.turbulence_model = dryden or gauss_markov (the scenario has {:?}); --set it",
                        sc.wind.turbulence_model
                    ),
                ));
            }
        }
        Ok(Grid {
            scenario: scenario.to_path_buf(),
            vary_args: vary_args.to_vec(),
            vary,
            set: set.to_vec(),
            monte_carlo: monte_carlo.unwrap_or(0),
            seed,
            refine,
            cases,
        })
    }

    /// The value index of each key at grid case `case` (first key slowest).
    pub fn indices(&self, mut case: usize) -> Vec<usize> {
        let mut idx = vec![0; self.vary.len()];
        for (k, v) in self.vary.iter().enumerate().rev() {
            idx[k] = case % v.values.len();
            case /= v.values.len();
        }
        idx
    }

    /// The key values of grid case `case`.
    pub fn values(&self, case: usize) -> Vec<f64> {
        self.indices(case)
            .iter()
            .zip(&self.vary)
            .map(|(&i, v)| v.values[i])
            .collect()
    }

    /// The overrides of case `case` (the `--set` list, then each varied key): exactly what
    /// `rollout simulate --set ...` takes for the same run.
    pub fn overrides(&self, case: usize) -> Vec<String> {
        let mut o = self.set.clone();
        for (v, x) in self.vary.iter().zip(self.values(case)) {
            o.push(format!("{}={x}", v.key));
        }
        o
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn vary_values_print_as_written_and_bad_ones_name_the_key() {
        let v = parse_vary("a.b=0:0.3:0.1").unwrap();
        assert_eq!(v.values, vec![0.0, 0.1, 0.2, 0.3]);
        let v = parse_vary("k=-0.5:1.0:0.5").unwrap();
        assert_eq!(v.values, vec![-0.5, 0.0, 0.5, 1.0]);
        for bad in ["k=1:2:0", "k=1:2", "k=a:2:1", "k=2:1:1"] {
            let e = parse_vary(bad).unwrap_err().to_string();
            assert!(e.contains("k"), "{e}");
        }
    }

    #[test]
    fn shards_are_zero_based() {
        assert_eq!(parse_shard("3/16").unwrap(), (3, 16));
        assert!(parse_shard("16/16").is_err());
    }
}
