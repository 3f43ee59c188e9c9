//! The envelope: a grid of in-process runs over one or two (or more) scenario keys, with Monte
//! Carlo turbulence seeds, shards and their merge, the limit of the last key along each row
//! (refined by bisection) and the data of its stays/leaves map. One job per file: [`grid`]
//! (the `--vary` and `--shard` arguments, the cases), [`runner`] (the runs, on the scalar or the batched plant), [`monte_carlo`]
//! (seeds, the Wilson interval), [`limits`] (each row's limit, its bisection), [`csv`]
//! (envelope.csv and its sidecar envelope.json written and read), [`shards`] (which cases a shard runs, the merge),
//! [`summary`] (summary.json, the written result) and [`figure`] (what the map shows).
//!
//! Grid order: the first `--vary` key varies slowest. A shard `I/N` (0-based) runs the cases
//! whose grid index mod N equals I, so the k-th row of shard I is grid case `I + k N`.

use std::path::PathBuf;

use serde::{Deserialize, Serialize};

pub mod csv;
pub mod figure;
pub mod grid;
pub mod limits;
pub mod monte_carlo;
pub mod runner;
pub mod shards;
pub mod summary;

pub use csv::{
    CSV_FILE, KeyedRow, ReadError, SIDECAR_FILE, columns, csv_text, parse_csv, read_envelope,
    write_envelope,
};
pub use grid::{parse_shard, parse_vary};
pub use limits::{Bisection, Limit, bisect, first_leaving, limits};
pub use monte_carlo::{mc_seed, wilson95};
pub use runner::{PlantMode, run_many, run_one};
pub use summary::{EnvelopeSummary, finish};

/// The most runs (cases times Monte Carlo repetitions) one envelope may ask for.
pub const MAX_RUNS: usize = 1_000_000;

/// One varied key and its grid values.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Vary {
    /// The key, exactly as given.
    pub key: String,
    /// The grid values, in order.
    pub values: Vec<f64>,
}

/// Everything that defines a grid (recorded in the envelope.json beside each envelope.csv).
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

/// The header of one envelope.csv, kept in the envelope.json beside it: the grid and which
/// shard of it the file holds.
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
