//! `rollout envelope` and `rollout envelope merge`: the grid of `analysis::envelope` run on a
//! rayon pool with progress on stderr, written, and drawn.

use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Instant;

use analysis::AnalysisError;
use analysis::envelope::figure::{self, Figure};
use analysis::envelope::{Grid, PlantMode, Row, finish, parse_shard, shards};
use analysis::parallel::Parallel;
use anyhow::{Context, Result, anyhow};
use clap::{Args, Subcommand};
use rayon::prelude::*;

use crate::plot;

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
    /// Join shards (their directories, each with envelope.csv and envelope.json) into one
    /// envelope.csv, envelope.json, summary.json and plots.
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
    /// The plant that steps the runs: `batched` (several runs per SIMD instruction) or
    /// `scalar` (one at a time, for comparison); the rows are the same to the bit.
    #[arg(long, value_name = "batched|scalar", default_value = "batched", value_parser = parse_plant)]
    pub plant: PlantMode,
}

/// `--plant`'s value.
fn parse_plant(s: &str) -> Result<PlantMode, String> {
    PlantMode::from_name(s).ok_or_else(|| format!("`{s}`: the plant is `batched` or `scalar`"))
}

/// A rayon pool of `threads` workers (None: all cores) for the library's parallel maps.
pub(crate) struct Pool(rayon::ThreadPool);

impl Pool {
    pub(crate) fn new(threads: Option<usize>) -> Result<Pool> {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads.unwrap_or(0))
            .build()
            .context("building the thread pool")?;
        Ok(Pool(pool))
    }
}

impl Parallel for Pool {
    fn try_map<T, F>(&self, n: usize, f: F) -> Result<Vec<T>, AnalysisError>
    where
        T: Send,
        F: Fn(usize) -> Result<T, AnalysisError> + Sync + Send,
    {
        self.0.install(|| (0..n).into_par_iter().map(f).collect())
    }

    fn threads(&self) -> usize {
        self.0.current_num_threads()
    }
}

/// Runs `cases` on `plant` on a pool of `threads` (None: all cores), in order, with progress
/// in runs on stderr.
fn run_cases(
    grid: &Grid,
    cases: &[usize],
    plant: PlantMode,
    threads: Option<usize>,
) -> Result<Vec<Row>> {
    let pool = Pool::new(threads)?;
    let total = cases.len() * grid.monte_carlo.max(1) as usize;
    let tty = std::io::stderr().is_terminal();
    let bar = if tty {
        let b = indicatif::ProgressBar::new(total as u64);
        b.set_style(
            indicatif::ProgressStyle::with_template(
                "{bar:40} {pos}/{len} runs, {per_sec}, ETA {eta}",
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
    let progress = || {
        let n = done.fetch_add(1, Ordering::Relaxed) + 1;
        bar.inc(1);
        if !tty && (n.is_multiple_of(step) || n == total) {
            let t = start.elapsed().as_secs_f64();
            let eta = t / n as f64 * (total - n) as f64;
            eprintln!("envelope: {n}/{total} runs, {t:.1} s, ETA {eta:.1} s");
        }
    };
    let rows = grid.run_cases(cases, plant, &pool, &progress);
    bar.finish_and_clear();
    Ok(rows?)
}

/// Writes envelope.csv, envelope.json, summary.json and the plot of a complete grid.
fn finish_and_plot(
    grid: &Grid,
    rows: &[Row],
    out: &Path,
    plant: PlantMode,
    threads: Option<usize>,
) -> Result<()> {
    let summary = finish(grid, rows, out, plant, &Pool::new(threads)?)?;
    let stem = out.join("envelope");
    match figure::figure(grid, rows, &summary)? {
        Some(Figure::Metric(fig)) => plot::save_metric(&fig, &stem),
        Some(Figure::Envelope(fig)) => plot::save_envelope(&fig, &stem),
        None => Ok(()),
    }
}

/// `rollout envelope ...` and `rollout envelope merge ...`.
pub fn envelope(args: &EnvelopeArgs) -> Result<()> {
    if let Some(MergeCommand::Merge { parts, out }) = &args.merge {
        let (grid, rows) = shards::join(parts)?;
        return finish_and_plot(&grid, &rows, out, PlantMode::default(), None);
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
    let cases = shards::shard_cases(&grid, si, sn);
    let start = Instant::now();
    let rows = run_cases(&grid, &cases, a.plant, a.threads)?;
    let t = start.elapsed().as_secs_f64();
    // A Monte Carlo cell is `monte_carlo` runs: the rate is of runs, each one plant run.
    let runs = cases.len() * grid.monte_carlo.max(1) as usize;
    let seeds = if grid.monte_carlo > 0 {
        format!(" x {} seeds = {runs} runs", grid.monte_carlo)
    } else {
        String::new()
    };
    eprintln!(
        "envelope: {} cases{seeds} in {t:.2} s ({:.1} runs/s, {} plant{})",
        cases.len(),
        runs as f64 / t.max(1e-9),
        a.plant.name(),
        match a.plant {
            PlantMode::Batched => format!(", {} lanes", plant::batch::lane_width().lanes()),
            PlantMode::Scalar => String::new(),
        }
    );
    if sn == 1 {
        finish_and_plot(&grid, &rows, out, a.plant, a.threads)?;
        eprintln!("envelope: total {:.2} s", start.elapsed().as_secs_f64());
    } else {
        shards::write_shard(grid, si, sn, &cases, &rows, out)?;
    }
    Ok(())
}
