//! The limit of the last varied key along each row of the grid, refined by bisection.

use serde::Serialize;

use super::runner::{PlantMode, run_many};
use super::{Grid, Row};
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

/// The limits of the last key along every row, refined by bisection with `grid.refine` on
/// `plant`: every row's bracket halved once per round, the midpoints of all rows run side by
/// side as `par` runs them (each row's bisection is [`bisect`]'s, step for step).
pub fn limits(
    grid: &Grid,
    rows: &[Row],
    plant: PlantMode,
    par: &impl Parallel,
) -> Result<Vec<Limit>> {
    let last = grid
        .vary
        .last()
        .ok_or(AnalysisError::Usage("no varied key"))?;
    let m = last.values.len();
    let mut lims: Vec<Limit> = (0..grid.cases / m)
        .map(|r| {
            let row: Vec<bool> = rows[r * m..(r + 1) * m].iter().map(Row::leaves).collect();
            let (first, monotone) = first_leaving(&row);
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
            lim
        })
        .collect();
    let Some(tol) = grid.refine else {
        return Ok(lims);
    };
    // (row, the row's overrides but the last key, stays, leaves)
    let mut open: Vec<(usize, Vec<String>, f64, f64)> = lims
        .iter()
        .enumerate()
        .filter_map(|(r, l)| {
            let (lo, hi) = (l.grid_stays?, l.grid_leaves?);
            let mut base = grid.overrides(r * m);
            base.pop();
            Some((r, base, lo, hi))
        })
        .collect();
    for (r, _, lo, hi) in &open {
        lims[*r].refined_stays = Some(*lo);
        lims[*r].refined_leaves = Some(*hi);
    }
    loop {
        open.retain(|(_, _, lo, hi)| hi - lo > tol);
        if open.is_empty() {
            return Ok(lims);
        }
        let mids: Vec<f64> = open.iter().map(|(_, _, lo, hi)| 0.5 * (lo + hi)).collect();
        let runs: Vec<Vec<String>> = open
            .iter()
            .zip(&mids)
            .map(|((_, base, ..), mid)| {
                let mut o = base.clone();
                o.push(format!("{}={mid}", last.key));
                o
            })
            .collect();
        let outcomes = run_many(&grid.scenario, &runs, plant, par, &|| {})?;
        for ((r, _, lo, hi), (mid, o)) in open.iter_mut().zip(mids.iter().zip(&outcomes)) {
            if o.left_runway {
                *hi = *mid;
            } else {
                *lo = *mid;
            }
            let l = &mut lims[*r];
            l.refine_runs += 1;
            l.refined_stays = Some(*lo);
            l.refined_leaves = Some(*hi);
        }
    }
}

/// Where a row of verdicts (in the order of its increasing values; `true`: leaves the runway)
/// first leaves, and whether every later value leaves too (the row is monotone).
pub fn first_leaving(leaves: &[bool]) -> (Option<usize>, bool) {
    let first = leaves.iter().position(|&l| l);
    (first, first.is_none_or(|j| leaves[j..].iter().all(|&l| l)))
}

/// The end of a bisection: the last value that stayed, the first that left, the runs taken.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Bisection {
    /// The largest value found to stay.
    pub stays: f64,
    /// The smallest value found to leave (within the tolerance above `stays`).
    pub leaves: f64,
    /// How many values were tried.
    pub runs: u32,
}

/// Halves the bracket from `stays` (stays) to `leaves` (leaves) until it is no wider than
/// `tol`, trying its midpoint with `leaves_at` (`Ok(true)`: the value leaves).
pub fn bisect(
    stays: f64,
    leaves: f64,
    tol: f64,
    mut leaves_at: impl FnMut(f64) -> Result<bool>,
) -> Result<Bisection> {
    let (mut lo, mut hi, mut runs) = (stays, leaves, 0);
    while hi - lo > tol {
        let mid = 0.5 * (lo + hi);
        runs += 1;
        if leaves_at(mid)? {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    Ok(Bisection {
        stays: lo,
        leaves: hi,
        runs,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_bisection_closes_on_a_known_threshold_within_the_tolerance() {
        let threshold = 13.37;
        let b = bisect(0.0, 40.0, 0.25, |x| Ok(x > threshold)).unwrap();
        assert!(b.stays <= threshold && threshold < b.leaves, "{b:?}");
        assert!(b.leaves - b.stays <= 0.25);
        // 40 / 2^n <= 0.25 first at n = 8.
        assert_eq!(b.runs, 8);
    }

    #[test]
    fn a_row_that_stays_again_after_leaving_is_not_monotone() {
        assert_eq!(first_leaving(&[false, false, true, true]), (Some(2), true));
        assert_eq!(first_leaving(&[false, true, false, true]), (Some(1), false));
        assert_eq!(first_leaving(&[false, false]), (None, true));
        assert_eq!(first_leaving(&[true]), (Some(0), true));
    }
}
