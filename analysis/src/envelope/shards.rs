//! Shards: which cases shard `I/N` runs, its envelope.csv and envelope.json, and the merge of
//! all shards of a grid.

use std::path::{Path, PathBuf};

use super::{CSV_FILE, Grid, Header, Row, read_envelope, write_envelope};
use crate::error::{AnalysisError, Result};

/// A [`AnalysisError::Merge`] with the message given.
macro_rules! merge_error {
    ($($t:tt)*) => {
        return Err(AnalysisError::Merge(format!($($t)*)))
    };
}

/// The grid cases shard `index` of `count` runs: those whose index mod `count` is `index`.
pub fn shard_cases(grid: &Grid, index: usize, count: usize) -> Vec<usize> {
    (0..grid.cases).filter(|c| c % count == index).collect()
}

/// Writes the envelope.csv and envelope.json of shard `index` of `count` (its `cases` and their
/// `rows`) to `out`.
pub fn write_shard(
    grid: Grid,
    index: usize,
    count: usize,
    cases: &[usize],
    rows: &[Row],
    out: &Path,
) -> Result<()> {
    std::fs::create_dir_all(out).map_err(|e| AnalysisError::create_dir(out, e))?;
    let header = Header {
        grid,
        shard_index: index,
        shard_count: count,
    };
    write_envelope(out, &header, cases, rows)
}

/// Joins the shards in the directories `parts` (each with its envelope.csv and envelope.json)
/// into one grid and the rows of all its cases, in case order (an error when they are from
/// different grids, repeat a shard or miss one, or a part has no envelope.json).
pub fn join(parts: &[PathBuf]) -> Result<(Grid, Vec<Row>)> {
    let mut grid: Option<Grid> = None;
    let mut count = None;
    let mut slots: Vec<Option<Row>> = Vec::new();
    let mut seen = Vec::new();
    for dir in parts {
        let what = dir.join(CSV_FILE).display().to_string();
        let (h, rows) = read_envelope(dir)?;
        match &grid {
            None => {
                slots = vec![None; h.grid.cases];
                grid = Some(h.grid.clone());
                count = Some(h.shard_count);
            }
            Some(g) if *g != h.grid => {
                merge_error!("{what}: from a different grid than {}", parts[0].display())
            }
            Some(_) if count != Some(h.shard_count) => {
                merge_error!(
                    "{what}: one of {} shards, the first part is one of {count:?}",
                    h.shard_count
                )
            }
            _ => {}
        }
        if seen.contains(&h.shard_index) {
            merge_error!(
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
            merge_error!(
                "{what}: {} rows, shard {}/{} of this grid has {}",
                rows.len(),
                h.shard_index,
                h.shard_count,
                cases.len()
            );
        }
        for (c, (keys, r)) in cases.into_iter().zip(rows) {
            if keys != h.grid.values(c) {
                merge_error!(
                    "{what}: a row has key values {keys:?}, grid case {c} is {:?}",
                    h.grid.values(c)
                );
            }
            slots[c] = Some(r);
        }
    }
    let Some(grid) = grid else {
        merge_error!("no parts to merge")
    };
    let missing: Vec<usize> = (0..count.unwrap_or(1))
        .filter(|i| !seen.contains(i))
        .collect();
    if !missing.is_empty() {
        merge_error!("shards {missing:?} of {} are missing", count.unwrap_or(1));
    }
    let rows: Vec<Row> = slots
        .into_iter()
        .enumerate()
        .map(|(c, r)| r.ok_or_else(|| AnalysisError::Merge(format!("grid case {c} is missing"))))
        .collect::<Result<_>>()?;
    Ok((grid, rows))
}
