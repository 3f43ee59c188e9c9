//! The limit of the last varied key along each row of the grid, refined by bisection.

use serde::Serialize;

use super::{Grid, Row, run_one};
use crate::error::{AnalysisError, Result};
use crate::parallel::Parallel;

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

/// The limits of the last key along every row, refined by bisection with `grid.refine`.
pub fn limits(grid: &Grid, rows: &[Row], par: &impl Parallel) -> Result<Vec<Limit>> {
    let last = grid
        .vary
        .last()
        .ok_or(AnalysisError::Usage("no varied key"))?;
    let m = last.values.len();
    par.try_map(grid.cases / m, |r| {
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
        if let (Some(tol), Some(lo), Some(hi)) = (grid.refine, lim.grid_stays, lim.grid_leaves) {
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
}
