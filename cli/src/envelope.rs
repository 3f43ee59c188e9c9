//! `rollout envelope`: a grid of in-process runs over one or two (or more) scenario keys,
//! in parallel (rayon), with Monte Carlo turbulence seeds, shards and their merge, the limit
//! of the last key along each row (refined by bisection) and a stays/leaves map.
//!
//! Grid order: the first `--vary` key varies slowest. A shard `I/N` (0-based) runs the cases
//! whose grid index mod N equals I, so the k-th row of shard I is grid case `I + k N`.

use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Instant;

use anyhow::{Context, Result, anyhow, bail};
use clap::{Args, Subcommand};
use plant::aircraft::GearRole;
use plant::config::ConfigError;
use plant::linear::{LoadSplit, divergence_xn};
use plant::wind::TurbulenceModel;
use rayon::prelude::*;
use runtime::inproc;
use serde::{Deserialize, Serialize};

use crate::plot::{self, EnvelopeFigure, MetricFigure};
use crate::range::{Range, RangeError};

/// The most runs (cases times Monte Carlo repetitions) one envelope may ask for.
pub const MAX_RUNS: usize = 1_000_000;

/// The first line of every `envelope.csv` starts with this, followed by the grid as JSON.
pub const HEADER_PREFIX: &str = "# rollout-envelope ";

/// The z value of a two-sided 95 % normal interval.
const Z95: f64 = 1.959_963_984_540_054;

/// `rollout envelope`: run a grid, or (`merge`) join shards of one.
#[derive(Args)]
#[command(args_conflicts_with_subcommands = true, subcommand_negates_reqs = true)]
pub struct EnvelopeArgs {
    /// `merge DIR... --out DIR`: join the shards of one grid.
    #[command(subcommand)]
    pub merge: Option<MergeCommand>,
    /// The grid to run.
    #[command(flatten)]
    pub run: RunArgs,
}

/// The subcommand of `rollout envelope`.
#[derive(Subcommand)]
pub enum MergeCommand {
    /// Join shards (their directories) into one envelope.csv, summary.json and plots.
    Merge {
        /// The shards' output directories.
        #[arg(required = true)]
        parts: Vec<PathBuf>,
        /// Output directory.
        #[arg(long)]
        out: PathBuf,
    },
}

/// The arguments of one envelope run.
#[derive(Args)]
pub struct RunArgs {
    /// Scenario file (configs/scenarios/*.toml).
    #[arg(required = true)]
    pub scenario: Option<PathBuf>,
    /// A varied key: KEY=FROM:TO:STEP (any key `--set` takes); repeat for a grid, first slowest.
    #[arg(
        long = "vary",
        value_name = "KEY=FROM:TO:STEP",
        required = true,
        allow_hyphen_values = true
    )]
    pub vary: Vec<String>,
    /// Override a value in every case: KEY=VALUE.
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub set: Vec<String>,
    /// Output directory.
    #[arg(long, required = true)]
    pub out: Option<PathBuf>,
    /// Worker threads (default: all cores).
    #[arg(long)]
    pub threads: Option<usize>,
    /// Refine each row's limit by bisection to this tolerance (in the last key's unit).
    #[arg(long)]
    pub refine: Option<f64>,
    /// Repeat each cell with this many turbulence seeds.
    #[arg(long)]
    pub monte_carlo: Option<u32>,
    /// The Monte Carlo base seed.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Run only shard I of N (0-based; cases with grid index mod N == I): `I/N`.
    #[arg(long, value_name = "I/N")]
    pub shard: Option<String>,
}

/// One varied key and its grid values.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Vary {
    /// The key, exactly as given.
    pub key: String,
    /// The grid values, in order.
    pub values: Vec<f64>,
}

/// Everything that defines a grid (recorded in each envelope.csv's first line).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Grid {
    /// The scenario file, as given.
    pub scenario: PathBuf,
    /// The `--vary` arguments, as given.
    pub vary_args: Vec<String>,
    /// The varied keys and their values.
    pub vary: Vec<Vary>,
    /// The fixed overrides.
    pub set: Vec<String>,
    /// Turbulence seeds per cell (0: one deterministic run per cell).
    pub monte_carlo: u32,
    /// The Monte Carlo base seed.
    pub seed: u64,
    /// Bisection tolerance of the limits, if any.
    pub refine: Option<f64>,
    /// Number of grid cases.
    pub cases: usize,
}

/// The header of one envelope.csv: the grid and which shard of it the file holds.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Header {
    /// The grid.
    pub grid: Grid,
    /// This file's shard index (0-based).
    pub shard_index: usize,
    /// The number of shards.
    pub shard_count: usize,
}

/// What one run of one case gave.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Outcome {
    /// The c.g. left the runway.
    pub left_runway: bool,
    /// When it first did, s.
    pub left_runway_time_s: Option<f64>,
    /// Largest |lateral offset|, ft, with its sign.
    pub peak_lateral_offset_ft: f64,
    /// Largest |heading|, deg, with its sign.
    pub peak_heading_deg: f64,
    /// When the rudder first reached its stop, s.
    pub rudder_saturation_time_s: Option<f64>,
    /// |heading| went beyond 90 deg at some time.
    pub ground_loop: bool,
}

/// The Monte Carlo tally of one cell.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tally {
    /// Runs (seeds).
    pub runs: u32,
    /// Runs that left the runway.
    pub left_runway_count: u32,
    /// Runs that ground-looped.
    pub ground_loop_count: u32,
}

/// One row of envelope.csv: a single run or a Monte Carlo tally.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Row {
    /// One deterministic run.
    Single(Outcome),
    /// Several seeds.
    Monte(Tally),
}

impl Row {
    /// Whether the cell counts as leaving the runway (Monte Carlo: in at least half the runs).
    pub fn leaves(&self) -> bool {
        match self {
            Row::Single(o) => o.left_runway,
            Row::Monte(t) => 2 * t.left_runway_count >= t.runs,
        }
    }
    /// Whether the cell ground-looped (Monte Carlo: in at least half the runs).
    pub fn ground_loop(&self) -> bool {
        match self {
            Row::Single(o) => o.ground_loop,
            Row::Monte(t) => 2 * t.ground_loop_count >= t.runs,
        }
    }
}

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

/// splitmix64's output function of `x` (Steele, Lea and Flood 2014).
pub fn splitmix64(x: u64) -> u64 {
    let mut z = x.wrapping_add(0x9e37_79b9_7f4a_7c15);
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

/// The turbulence seed of repetition `rep` of grid case `case` under base seed `seed`:
/// splitmix64 chained over the three, top bit cleared (the scenario takes 0..=i64::MAX).
pub fn mc_seed(seed: u64, case: usize, rep: u32) -> u64 {
    let h = splitmix64(splitmix64(splitmix64(seed) ^ case as u64) ^ u64::from(rep));
    h & (i64::MAX as u64)
}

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

/// A bad argument: a [`ConfigError::Override`] (exit code 2) naming the argument as given.
fn bad(text: impl Into<String>, problem: impl Into<String>) -> anyhow::Error {
    ConfigError::Override {
        text: text.into(),
        problem: problem.into(),
    }
    .into()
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
                inproc::load(scenario, &o).with_context(|| format!("--vary {}={x}", v.key))?;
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

    /// Runs grid case `case` (all its seeds under Monte Carlo).
    pub fn run_case(&self, case: usize) -> Result<Row> {
        let o = self.overrides(case);
        if self.monte_carlo == 0 {
            return run_one(&self.scenario, &o).map(Row::Single);
        }
        let mut t = Tally {
            runs: 0,
            left_runway_count: 0,
            ground_loop_count: 0,
        };
        for rep in 0..self.monte_carlo {
            let mut o = o.clone();
            o.push(format!(
                "wind.turbulence_seed={}",
                mc_seed(self.seed, case, rep)
            ));
            let r = run_one(&self.scenario, &o)?;
            t.runs += 1;
            t.left_runway_count += u32::from(r.left_runway);
            t.ground_loop_count += u32::from(r.ground_loop);
        }
        Ok(Row::Monte(t))
    }
}

/// Runs one scenario with overrides in process and takes its outcome; the case ends
/// `end_after_rest_s` after the aircraft came to rest (2 s unless the scenario or an override
/// says otherwise, 0 for the whole duration: [`runtime::scenario::Scenario::for_sweep`]).
pub fn run_one(scenario: &Path, overrides: &[String]) -> Result<Outcome> {
    let (sc, pilot) = inproc::load(scenario, overrides)?;
    let sc = sc.for_sweep();
    let s = &inproc::run_summary(&sc, &pilot).with_context(|| format!("running {overrides:?}"))?;
    Ok(Outcome {
        left_runway: s.left_runway,
        left_runway_time_s: s.left_runway_time_s,
        peak_lateral_offset_ft: s.peak_lateral_offset_ft,
        peak_heading_deg: s.peak_heading_deg,
        rudder_saturation_time_s: s.rudder_saturation_time_s,
        ground_loop: s.peak_heading_deg.abs() > 90.0,
    })
}

/// Runs `cases` on a pool of `threads` (None: all cores), in order, with progress on stderr.
fn run_cases(grid: &Grid, cases: &[usize], threads: Option<usize>) -> Result<Vec<Row>> {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads.unwrap_or(0))
        .build()
        .context("building the thread pool")?;
    let total = cases.len();
    let tty = std::io::stderr().is_terminal();
    let bar = if tty {
        let b = indicatif::ProgressBar::new(total as u64);
        b.set_style(
            indicatif::ProgressStyle::with_template(
                "{bar:40} {pos}/{len} cases, {per_sec}, ETA {eta}",
            )
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
        );
        b
    } else {
        indicatif::ProgressBar::hidden()
    };
    let done = AtomicUsize::new(0);
    let start = Instant::now();
    let step = (total / 10).max(1);
    let rows = pool.install(|| {
        cases
            .par_iter()
            .map(|&c| {
                let r = grid.run_case(c);
                let n = done.fetch_add(1, Ordering::Relaxed) + 1;
                bar.inc(1);
                if !tty && (n.is_multiple_of(step) || n == total) {
                    let t = start.elapsed().as_secs_f64();
                    let eta = t / n as f64 * (total - n) as f64;
                    eprintln!("envelope: {n}/{total} cases, {t:.1} s, ETA {eta:.1} s");
                }
                r
            })
            .collect::<Result<Vec<Row>>>()
    });
    bar.finish_and_clear();
    rows
}

fn opt(v: Option<f64>) -> String {
    v.map_or(String::new(), |x| format!("{x}"))
}

/// The CSV text of rows (header line, column line, one line per row).
pub fn csv_text(header: &Header, cases: &[usize], rows: &[Row]) -> Result<String> {
    let g = &header.grid;
    let mut s = format!("{HEADER_PREFIX}{}\n", serde_json::to_string(header)?);
    let mut cols: Vec<String> = g.vary.iter().map(|v| v.key.clone()).collect();
    if g.monte_carlo == 0 {
        cols.extend(
            [
                "left_runway",
                "left_runway_time_s",
                "peak_lateral_offset_ft",
                "peak_heading_deg",
                "rudder_saturation_time_s",
                "ground_loop",
            ]
            .map(String::from),
        );
    } else {
        cols.extend(
            [
                "runs",
                "left_runway_count",
                "p_left_runway",
                "p_low",
                "p_high",
                "ground_loop_count",
            ]
            .map(String::from),
        );
    }
    s += &cols.join(",");
    s.push('\n');
    for (&c, r) in cases.iter().zip(rows) {
        let mut f: Vec<String> = g.values(c).iter().map(|x| format!("{x}")).collect();
        match r {
            Row::Single(o) => f.extend([
                u8::from(o.left_runway).to_string(),
                opt(o.left_runway_time_s),
                format!("{}", o.peak_lateral_offset_ft),
                format!("{}", o.peak_heading_deg),
                opt(o.rudder_saturation_time_s),
                u8::from(o.ground_loop).to_string(),
            ]),
            Row::Monte(t) => {
                let (lo, hi) = wilson95(t.left_runway_count, t.runs);
                f.extend([
                    t.runs.to_string(),
                    t.left_runway_count.to_string(),
                    format!("{}", f64::from(t.left_runway_count) / f64::from(t.runs)),
                    format!("{lo}"),
                    format!("{hi}"),
                    t.ground_loop_count.to_string(),
                ]);
            }
        }
        s += &f.join(",");
        s.push('\n');
    }
    Ok(s)
}

/// A parsed row: the varied keys' values and the outcome.
pub type KeyedRow = (Vec<f64>, Row);

/// Parses one envelope.csv back into its header and rows.
/// The varied keys' values are returned with each row.
pub fn parse_csv(text: &str, what: &str) -> Result<(Header, Vec<KeyedRow>)> {
    let mut lines = text.lines();
    let first = lines.next().unwrap_or("");
    let json = first
        .strip_prefix(HEADER_PREFIX)
        .ok_or_else(|| anyhow!("{what}: not an envelope.csv (no `{HEADER_PREFIX}` line)"))?;
    let header: Header = serde_json::from_str(json).with_context(|| format!("{what}: header"))?;
    let nk = header.grid.vary.len();
    lines.next();
    let mut rows = Vec::new();
    for (n, line) in lines.enumerate() {
        let f: Vec<&str> = line.split(',').collect();
        if f.len() != nk + 6 {
            bail!(
                "{what}: row {} has {} fields, expected {}",
                n + 1,
                f.len(),
                nk + 6
            );
        }
        let bad = |col: &str| anyhow!("{what}: row {}: bad {col}", n + 1);
        let num = |s: &str, col: &str| s.parse::<f64>().map_err(|_| bad(col));
        let int = |s: &str, col: &str| s.parse::<u32>().map_err(|_| bad(col));
        let optn = |s: &str, col: &str| -> Result<Option<f64>> {
            if s.is_empty() {
                Ok(None)
            } else {
                num(s, col).map(Some)
            }
        };
        let keys = f[..nk]
            .iter()
            .map(|s| num(s, "key value"))
            .collect::<Result<Vec<f64>>>()?;
        let f = &f[nk..];
        rows.push((
            keys,
            if header.grid.monte_carlo == 0 {
                Row::Single(Outcome {
                    left_runway: f[0] == "1",
                    left_runway_time_s: optn(f[1], "left_runway_time_s")?,
                    peak_lateral_offset_ft: num(f[2], "peak_lateral_offset_ft")?,
                    peak_heading_deg: num(f[3], "peak_heading_deg")?,
                    rudder_saturation_time_s: optn(f[4], "rudder_saturation_time_s")?,
                    ground_loop: f[5] == "1",
                })
            } else {
                Row::Monte(Tally {
                    runs: int(f[0], "runs")?,
                    left_runway_count: int(f[1], "left_runway_count")?,
                    ground_loop_count: int(f[5], "ground_loop_count")?,
                })
            },
        ));
    }
    Ok((header, rows))
}

/// The limit of the last varied key along one row (the others fixed).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Limit {
    /// The values of the other keys (empty for one varied key).
    pub at: Vec<f64>,
    /// The last grid value that stays before the first that leaves (None: the first leaves).
    pub grid_stays: Option<f64>,
    /// The first grid value that leaves (None: the whole row stays).
    pub grid_leaves: Option<f64>,
    /// The bisection's last staying value (with `--refine`).
    pub refined_stays: Option<f64>,
    /// The bisection's first leaving value (with `--refine`).
    pub refined_leaves: Option<f64>,
    /// Extra runs the bisection took.
    pub refine_runs: u32,
    /// Whether nothing along the row stays after the first value that leaves.
    pub monotone: bool,
}

/// The envelope's summary.json.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct EnvelopeSummary {
    /// The scenario file.
    pub scenario: PathBuf,
    /// The key whose limit is tabulated (the last varied key).
    pub limit_key: String,
    /// The other keys, in order, that `Limit::at` holds.
    pub row_keys: Vec<String>,
    /// What counts as leaving: `left_runway` (Monte Carlo: in at least half the runs).
    pub criterion: String,
    /// Grid cases.
    pub cases: usize,
    /// Cases that left the runway.
    pub cases_left_runway: usize,
    /// Cases that ground-looped.
    pub cases_ground_loop: usize,
    /// Bisection tolerance, if any.
    pub refine_tolerance: Option<f64>,
    /// The limit along each row.
    pub limits: Vec<Limit>,
}

/// The limits of the last key along every row, refined by bisection with `grid.refine`.
pub fn limits(grid: &Grid, rows: &[Row], threads: Option<usize>) -> Result<Vec<Limit>> {
    let last = grid.vary.last().ok_or_else(|| anyhow!("no varied key"))?;
    let m = last.values.len();
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads.unwrap_or(0))
        .build()?;
    pool.install(|| {
        (0..grid.cases / m)
            .into_par_iter()
            .map(|r| {
                let row = &rows[r * m..(r + 1) * m];
                let first = row.iter().position(|x| x.leaves());
                let monotone = first.is_none_or(|j| row[j..].iter().all(|x| x.leaves()));
                let mut lim = Limit {
                    at: grid.values(r * m)[..grid.vary.len() - 1].to_vec(),
                    grid_stays: first.and_then(|j| j.checked_sub(1)).map(|j| last.values[j]),
                    grid_leaves: first.map(|j| last.values[j]),
                    refined_stays: None,
                    refined_leaves: None,
                    refine_runs: 0,
                    monotone,
                };
                if first.is_none() {
                    lim.grid_stays = last.values.last().copied();
                }
                if let (Some(tol), Some(lo), Some(hi)) =
                    (grid.refine, lim.grid_stays, lim.grid_leaves)
                {
                    let (mut lo, mut hi) = (lo, hi);
                    let mut base = grid.overrides(r * m);
                    base.pop();
                    while hi - lo > tol {
                        let mid = 0.5 * (lo + hi);
                        let mut o = base.clone();
                        o.push(format!("{}={mid}", last.key));
                        lim.refine_runs += 1;
                        if run_one(&grid.scenario, &o)?.left_runway {
                            hi = mid;
                        } else {
                            lo = mid;
                        }
                    }
                    lim.refined_stays = Some(lo);
                    lim.refined_leaves = Some(hi);
                }
                Ok(lim)
            })
            .collect()
    })
}

/// Writes envelope.csv, summary.json and the plots of a complete grid.
pub fn finish(grid: &Grid, rows: &[Row], out: &Path, threads: Option<usize>) -> Result<()> {
    std::fs::create_dir_all(out).with_context(|| format!("creating {}", out.display()))?;
    let header = Header {
        grid: grid.clone(),
        shard_index: 0,
        shard_count: 1,
    };
    let cases: Vec<usize> = (0..grid.cases).collect();
    std::fs::write(out.join("envelope.csv"), csv_text(&header, &cases, rows)?)?;
    let limits = limits(grid, rows, threads)?;
    let n = grid.vary.len();
    let summary = EnvelopeSummary {
        scenario: grid.scenario.clone(),
        limit_key: grid.vary[n - 1].key.clone(),
        row_keys: grid.vary[..n - 1].iter().map(|v| v.key.clone()).collect(),
        criterion: if grid.monte_carlo == 0 {
            "left_runway".into()
        } else {
            "left_runway in at least half the runs".into()
        },
        cases: grid.cases,
        cases_left_runway: rows.iter().filter(|r| r.leaves()).count(),
        cases_ground_loop: rows.iter().filter(|r| r.ground_loop()).count(),
        refine_tolerance: grid.refine,
        limits,
    };
    std::fs::write(
        out.join("summary.json"),
        serde_json::to_string_pretty(&summary)? + "\n",
    )?;
    plot_grid(grid, rows, &summary, out)
}

/// The scenario's divergence boundaries when `key` is a main gear's XN: (label, XN) at the
/// initial speed and at half of it.
fn divergence_lines(grid: &Grid, key: &str, lo: f64, hi: f64) -> Result<Vec<(String, f64)>> {
    let Some(n) = key
        .strip_prefix("aircraft.gear[")
        .and_then(|k| k.strip_suffix("].xn_ft"))
        .and_then(|k| k.parse::<usize>().ok())
    else {
        return Ok(Vec::new());
    };
    let (sc, _) = inproc::load(&grid.scenario, &grid.set)?;
    if sc
        .aircraft
        .gear
        .get(n)
        .is_none_or(|g| g.role != GearRole::Main)
    {
        return Ok(Vec::new());
    }
    let v0 = sc.initial.speed_fps;
    let pad = (hi - lo).max(1.0);
    Ok([1.0, 0.5]
        .iter()
        .filter_map(|&f| {
            divergence_xn(
                &sc.aircraft,
                f * v0,
                LoadSplit::MainOnly,
                lo - pad,
                hi + pad,
            )
            .map(|x| {
                (
                    format!("linear divergence XN at {} ft/s (main-only load)", f * v0),
                    x,
                )
            })
        })
        .collect())
}

/// The `--set` overrides for a figure's title (empty without any).
fn set_note(grid: &Grid) -> String {
    if grid.set.is_empty() {
        String::new()
    } else {
        format!(" ({})", grid.set.join(", "))
    }
}

fn plot_grid(grid: &Grid, rows: &[Row], summary: &EnvelopeSummary, out: &Path) -> Result<()> {
    let stem = out.join("envelope");
    match grid.vary.len() {
        1 => {
            let (sc, _) = inproc::load(&grid.scenario, &grid.overrides(0))?;
            let v = &grid.vary[0];
            let pts: Vec<(f64, f64)> = v
                .values
                .iter()
                .zip(rows)
                .map(|(&x, r)| {
                    let y = match r {
                        Row::Single(o) => o.peak_lateral_offset_ft.abs(),
                        Row::Monte(t) => f64::from(t.left_runway_count) / f64::from(t.runs),
                    };
                    (x, y)
                })
                .collect();
            let mc = grid.monte_carlo > 0;
            let fig = MetricFigure {
                title: format!("{}{}: envelope over {}", sc.name, set_note(grid), v.key),
                x_label: v.key.clone(),
                y_label: if mc {
                    "P(left runway)".into()
                } else {
                    "|peak lateral offset|, ft".into()
                },
                points: pts,
                limit: (!mc).then_some(("runway half width".to_string(), 0.5 * sc.runway_width_ft)),
                vlines: divergence_lines(
                    grid,
                    &v.key,
                    v.values[0],
                    *v.values.last().unwrap_or(&v.values[0]),
                )?,
            };
            plot::save_metric(&fig, &stem)
        }
        2 => {
            let (sc, _) = inproc::load(&grid.scenario, &grid.overrides(0))?;
            let (a, b) = (&grid.vary[0], &grid.vary[1]);
            let cells = (0..grid.cases)
                .map(|c| {
                    let v = grid.values(c);
                    (v[0], v[1], rows[c].leaves(), rows[c].ground_loop())
                })
                .collect();
            let mut vlines = Vec::new();
            let mut hlines = Vec::new();
            vlines.extend(divergence_lines(
                grid,
                &a.key,
                a.values[0],
                *a.values.last().unwrap_or(&0.0),
            )?);
            hlines.extend(divergence_lines(
                grid,
                &b.key,
                b.values[0],
                *b.values.last().unwrap_or(&0.0),
            )?);
            let limit = summary
                .limits
                .iter()
                .filter_map(|l| l.refined_stays.or(l.grid_stays).map(|y| (l.at[0], y)))
                .collect();
            let fig = EnvelopeFigure {
                title: format!(
                    "{}{}: stays on the runway or leaves it",
                    sc.name,
                    set_note(grid)
                ),
                x_label: a.key.clone(),
                y_label: b.key.clone(),
                xs: a.values.clone(),
                ys: b.values.clone(),
                cells,
                limit,
                vlines,
                hlines,
            };
            plot::save_envelope(&fig, &stem)
        }
        _ => Ok(()),
    }
}

/// `rollout envelope ...` and `rollout envelope merge ...`.
pub fn envelope(args: &EnvelopeArgs) -> Result<()> {
    if let Some(MergeCommand::Merge { parts, out }) = &args.merge {
        return merge(parts, out);
    }
    let a = &args.run;
    let scenario = a
        .scenario
        .as_deref()
        .ok_or_else(|| anyhow!("a scenario is needed"))?;
    let out = a.out.as_deref().ok_or_else(|| anyhow!("--out is needed"))?;
    let grid = Grid::new(scenario, &a.vary, &a.set, a.monte_carlo, a.seed, a.refine)?;
    let (si, sn) = a
        .shard
        .as_deref()
        .map(parse_shard)
        .transpose()?
        .unwrap_or((0, 1));
    let cases: Vec<usize> = (0..grid.cases).filter(|c| c % sn == si).collect();
    let start = Instant::now();
    let rows = run_cases(&grid, &cases, a.threads)?;
    let t = start.elapsed().as_secs_f64();
    eprintln!(
        "envelope: {} cases in {t:.2} s ({:.1} cases/s)",
        cases.len(),
        cases.len() as f64 / t.max(1e-9)
    );
    if sn == 1 {
        finish(&grid, &rows, out, a.threads)?;
        eprintln!("envelope: total {:.2} s", start.elapsed().as_secs_f64());
    } else {
        std::fs::create_dir_all(out).with_context(|| format!("creating {}", out.display()))?;
        let header = Header {
            grid,
            shard_index: si,
            shard_count: sn,
        };
        std::fs::write(out.join("envelope.csv"), csv_text(&header, &cases, &rows)?)?;
    }
    Ok(())
}

/// Joins shards into one grid and writes what one run writes.
pub fn merge(parts: &[PathBuf], out: &Path) -> Result<()> {
    let mut grid: Option<Grid> = None;
    let mut count = None;
    let mut slots: Vec<Option<Row>> = Vec::new();
    let mut seen = Vec::new();
    for dir in parts {
        let path = dir.join("envelope.csv");
        let what = path.display().to_string();
        let text = std::fs::read_to_string(&path).with_context(|| format!("reading {what}"))?;
        let (h, rows) = parse_csv(&text, &what)?;
        match &grid {
            None => {
                slots = vec![None; h.grid.cases];
                grid = Some(h.grid.clone());
                count = Some(h.shard_count);
            }
            Some(g) if *g != h.grid => {
                bail!("{what}: from a different grid than {}", parts[0].display())
            }
            Some(_) if count != Some(h.shard_count) => {
                bail!(
                    "{what}: one of {} shards, the first part is one of {count:?}",
                    h.shard_count
                )
            }
            _ => {}
        }
        if seen.contains(&h.shard_index) {
            bail!(
                "{what}: shard {}/{} given twice",
                h.shard_index,
                h.shard_count
            );
        }
        seen.push(h.shard_index);
        let cases: Vec<usize> = (h.shard_index..h.grid.cases)
            .step_by(h.shard_count)
            .collect();
        if rows.len() != cases.len() {
            bail!(
                "{what}: {} rows, shard {}/{} of this grid has {}",
                rows.len(),
                h.shard_index,
                h.shard_count,
                cases.len()
            );
        }
        for (c, (keys, r)) in cases.into_iter().zip(rows) {
            if keys != h.grid.values(c) {
                bail!(
                    "{what}: a row has key values {keys:?}, grid case {c} is {:?}",
                    h.grid.values(c)
                );
            }
            slots[c] = Some(r);
        }
    }
    let grid = grid.ok_or_else(|| anyhow!("no parts to merge"))?;
    let missing: Vec<usize> = (0..count.unwrap_or(1))
        .filter(|i| !seen.contains(i))
        .collect();
    if !missing.is_empty() {
        bail!("shards {missing:?} of {} are missing", count.unwrap_or(1));
    }
    let rows: Vec<Row> = slots
        .into_iter()
        .enumerate()
        .map(|(c, r)| r.ok_or_else(|| anyhow!("grid case {c} is missing")))
        .collect::<Result<_>>()?;
    finish(&grid, &rows, out, None)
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
    fn grid_indices_run_first_key_slowest_and_seeds_are_fixed() {
        assert_eq!(mc_seed(1, 2, 3), mc_seed(1, 2, 3));
        assert_ne!(mc_seed(1, 2, 3), mc_seed(1, 3, 2));
        assert!(mc_seed(7, 0, 0) <= i64::MAX as u64);
        assert_eq!(parse_shard("3/16").unwrap(), (3, 16));
        assert!(parse_shard("16/16").is_err());
    }
}
