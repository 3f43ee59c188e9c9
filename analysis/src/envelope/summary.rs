//! What a complete grid writes: envelope.csv, its envelope.json and summary.json.

use std::path::{Path, PathBuf};

use serde::Serialize;

use super::runner::PlantMode;
use super::{Grid, Header, Limit, Row, limits, write_envelope};
use crate::error::{AnalysisError, Result};
use crate::parallel::Parallel;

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

/// Writes envelope.csv, envelope.json and summary.json of a complete grid (the limits' bisection runs on
/// `plant`, side by side as `par` runs them) and returns the summary.
pub fn finish(
    grid: &Grid,
    rows: &[Row],
    out: &Path,
    plant: PlantMode,
    par: &impl Parallel,
) -> Result<EnvelopeSummary> {
    std::fs::create_dir_all(out).map_err(|e| AnalysisError::create_dir(out, e))?;
    let header = Header {
        grid: grid.clone(),
        shard_index: 0,
        shard_count: 1,
    };
    let cases: Vec<usize> = (0..grid.cases).collect();
    write_envelope(out, &header, &cases, rows)?;
    let limits = limits(grid, rows, plant, par)?;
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
    let path = out.join("summary.json");
    std::fs::write(&path, serde_json::to_string_pretty(&summary)? + "\n")
        .map_err(|e| AnalysisError::write(path, e))?;
    Ok(summary)
}
