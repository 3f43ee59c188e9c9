//! What the envelope's plot shows: the metric against one key, or the stays/leaves map over two
//! (the `rollout` command draws it as envelope.svg/png).

use plant::aircraft::GearRole;
use plant::linear::{LoadSplit, divergence_xn};
use runtime::inproc;

use super::{EnvelopeSummary, Grid, Row};
use crate::error::Result;
use crate::figure::{EnvelopeFigure, MetricFigure};

/// The envelope's figure.
pub enum Figure {
    /// One varied key: |peak lateral offset| (Monte Carlo: P(left runway)) against it.
    Metric(MetricFigure),
    /// Two varied keys: the map of cells that stay and leave.
    Envelope(EnvelopeFigure),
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

/// The figure of a complete grid with its summary (None for three keys or more).
pub fn figure(grid: &Grid, rows: &[Row], summary: &EnvelopeSummary) -> Result<Option<Figure>> {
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
            Ok(Some(Figure::Metric(fig)))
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
            Ok(Some(Figure::Envelope(fig)))
        }
        _ => Ok(None),
    }
}
