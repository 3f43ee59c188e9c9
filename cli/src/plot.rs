//! Plots: root loci and time histories, as SVG and PNG (plotters).
//!
//! PNG text uses the DejaVu Sans font shipped in `cli/assets`, so no system font is needed.

use std::ops::Range;
use std::path::Path;
use std::sync::Once;

use analysis::figure::{
    CrosswindLimitFigure, EnvelopeFigure, LocusSeries, MetricFigure, Panel, RootLocus, TimeHistory,
};
use anyhow::{Context, Result, anyhow};
use plotters::coord::Shift;
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;

static FONT: Once = Once::new();
const FONT_BYTES: &[u8] = include_bytes!("../assets/DejaVuSans.ttf");

fn register_font() {
    FONT.call_once(|| {
        for style in [FontStyle::Normal, FontStyle::Bold] {
            // The font is compiled in; a failure here is a build defect, reported once.
            if plotters::style::register_font("sans-serif", style, FONT_BYTES).is_err() {
                tracing::error!("the shipped DejaVu Sans font could not be registered");
            }
        }
    });
}

/// Writes a root locus to `stem.svg` and `stem.png`.
pub fn save_root_locus(fig: &RootLocus, stem: &Path) -> Result<()> {
    save_both(stem, |area| draw_root_locus(fig, area))
}

/// Writes a root locus to one file, SVG or PNG by its extension.
pub fn save_root_locus_as(fig: &RootLocus, file: &Path) -> Result<()> {
    save_one(file, |area| draw_root_locus(fig, area))
}

type Drawn<E> = Result<(), DrawingAreaErrorKind<E>>;

/// Renders a figure with both backends: `stem.svg` and `stem.png`.
pub fn save_both<F>(stem: &Path, draw: F) -> Result<()>
where
    F: Fn(&dyn AnyArea) -> Result<()>,
{
    save_one(&stem.with_extension("svg"), &draw)?;
    save_one(&stem.with_extension("png"), &draw)
}

/// Renders a figure to one file; the extension (`svg` or `png`) picks the backend.
pub fn save_one<F>(file: &Path, draw: F) -> Result<()>
where
    F: Fn(&dyn AnyArea) -> Result<()>,
{
    register_font();
    if let Some(dir) = file.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    }
    let size = (1000, 750);
    match file.extension().and_then(|e| e.to_str()) {
        Some("svg") => {
            let area = SVGBackend::new(file, size).into_drawing_area();
            draw(&Area(area))?;
        }
        Some("png") => {
            let area = BitMapBackend::new(file, size).into_drawing_area();
            draw(&Area(area))?;
        }
        _ => {
            return Err(anyhow!(
                "{}: plot files must end in .svg or .png",
                file.display()
            ));
        }
    }
    Ok(())
}

/// A drawing area of either backend, so that one drawing function serves both.
pub trait AnyArea {
    /// Draws a root locus.
    fn root_locus(&self, fig: &RootLocus) -> Result<()>;
    /// Draws stacked time-history panels.
    fn time_history(&self, fig: &TimeHistory) -> Result<()>;
    /// Draws a stays/leaves map.
    fn envelope(&self, fig: &EnvelopeFigure) -> Result<()>;
    /// Draws a metric against one varied key.
    fn metric(&self, fig: &MetricFigure) -> Result<()>;
    /// Draws the crosswind limit against runway friction.
    fn crosswind_limit(&self, fig: &CrosswindLimitFigure) -> Result<()>;
}

/// A backend-specific drawing area.
pub struct Area<DB: DrawingBackend>(DrawingArea<DB, Shift>);

impl<DB: DrawingBackend> AnyArea for Area<DB>
where
    DB::ErrorType: 'static,
{
    fn root_locus(&self, fig: &RootLocus) -> Result<()> {
        render_locus(&self.0, fig).map_err(|e| anyhow!("drawing: {e:?}"))?;
        self.0.present().map_err(|e| anyhow!("writing plot: {e:?}"))
    }
    fn time_history(&self, fig: &TimeHistory) -> Result<()> {
        render_history(&self.0, fig).map_err(|e| anyhow!("drawing: {e:?}"))?;
        self.0.present().map_err(|e| anyhow!("writing plot: {e:?}"))
    }
    fn envelope(&self, fig: &EnvelopeFigure) -> Result<()> {
        render_envelope(&self.0, fig).map_err(|e| anyhow!("drawing: {e:?}"))?;
        self.0.present().map_err(|e| anyhow!("writing plot: {e:?}"))
    }
    fn metric(&self, fig: &MetricFigure) -> Result<()> {
        render_metric(&self.0, fig).map_err(|e| anyhow!("drawing: {e:?}"))?;
        self.0.present().map_err(|e| anyhow!("writing plot: {e:?}"))
    }
    fn crosswind_limit(&self, fig: &CrosswindLimitFigure) -> Result<()> {
        render_crosswind_limit(&self.0, fig).map_err(|e| anyhow!("drawing: {e:?}"))?;
        self.0.present().map_err(|e| anyhow!("writing plot: {e:?}"))
    }
}

fn draw_root_locus(fig: &RootLocus, area: &dyn AnyArea) -> Result<()> {
    area.root_locus(fig)
}

fn padded(lo: f64, hi: f64) -> (f64, f64) {
    let span = (hi - lo).max(1e-3);
    (lo - 0.08 * span, hi + 0.08 * span)
}

/// The chart of a locus panel: both axes in f64.
type Chart<'a, DB> = ChartContext<'a, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

/// The root-locus panel's axis ranges: real part `x0..x1`, imaginary part `y0..y1`.
#[derive(Clone, Copy)]
struct Plane {
    x0: f64,
    x1: f64,
    y0: f64,
    y1: f64,
}

/// Draws a root locus: the complex plane above, the real parts against the parameter below.
fn render_locus<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    fig: &RootLocus,
) -> Drawn<DB::ErrorType> {
    area.fill(&WHITE)?;
    let area = area.titled(&fig.title, ("sans-serif", 22))?;
    let (top, bottom) = area.split_vertically(area.dim_in_pixel().1 * 64 / 100);
    let plane = locus_plane(fig);
    draw_locus_panel(&top, fig, plane)?;
    // Below: the real part of each root against the swept parameter.
    draw_real_parts_panel(&bottom, fig, plane)
}

/// Fits the complex plane to every root, padded, with room for the imaginary axis.
fn locus_plane(fig: &RootLocus) -> Plane {
    let all = fig
        .series
        .iter()
        .flat_map(|s| s.points.iter().flat_map(|(_, r)| r.iter()));
    let (mut x0, mut x1, mut y1) = (0.0f64, 0.0f64, 0.0f64);
    for r in all {
        x0 = x0.min(r.re);
        x1 = x1.max(r.re);
        y1 = y1.max(r.im.abs());
    }
    let (x0, x1) = padded(x0, x1.max(0.05 * (x1 - x0).abs()));
    let ymax = y1.max(0.12 * (x1 - x0));
    let (y0, y1) = (-1.15 * ymax, 1.15 * ymax);
    Plane { x0, x1, y0, y1 }
}

/// Builds a panel's chart with the locus figure's margins and label areas.
fn locus_chart<'a, DB: DrawingBackend>(
    area: &'a DrawingArea<DB, Shift>,
    x: Range<f64>,
    y: Range<f64>,
) -> Result<Chart<'a, DB>, DrawingAreaErrorKind<DB::ErrorType>> {
    ChartBuilder::on(area)
        .margin(12)
        .x_label_area_size(44)
        .y_label_area_size(70)
        .build_cartesian_2d(x, y)
}

/// Draws a locus panel's grid, tick labels and axis descriptions.
fn draw_mesh<DB: DrawingBackend>(
    chart: &mut Chart<'_, DB>,
    x_desc: impl Into<String>,
    y_desc: &str,
) -> Drawn<DB::ErrorType> {
    chart
        .configure_mesh()
        .x_desc(x_desc)
        .y_desc(y_desc)
        .label_style(("sans-serif", 15))
        .axis_desc_style(("sans-serif", 17))
        .light_line_style(RGBColor(235, 235, 235))
        .draw()
}

/// Shades the unstable region (positive real part) between two corners.
fn shade_unstable_half_plane<DB: DrawingBackend>(
    chart: &mut Chart<'_, DB>,
    corners: [(f64, f64); 2],
) -> Drawn<DB::ErrorType> {
    chart.draw_series(std::iter::once(Rectangle::new(
        corners,
        RGBColor(255, 225, 225).filled(),
    )))?;
    Ok(())
}

/// Draws the stability boundary (zero real part) from one end to the other.
fn draw_stability_boundary<DB: DrawingBackend>(
    chart: &mut Chart<'_, DB>,
    ends: [(f64, f64); 2],
) -> Drawn<DB::ErrorType> {
    chart.draw_series(LineSeries::new(ends, BLACK.stroke_width(2)))?;
    Ok(())
}

/// Draws the complex plane: unstable half shaded, each series' branches, labelled points, legend.
fn draw_locus_panel<DB: DrawingBackend>(
    top: &DrawingArea<DB, Shift>,
    fig: &RootLocus,
    plane: Plane,
) -> Drawn<DB::ErrorType> {
    let Plane { x0, x1, y0, y1 } = plane;
    let mut chart = locus_chart(top, x0..x1, y0..y1)?;
    // The unstable half plane, shaded, with the stability boundary.
    shade_unstable_half_plane(&mut chart, [(0.0, y0), (x1, y1)])?;
    draw_mesh(&mut chart, "Real part, 1/s", "Imaginary part, rad/s")?;
    draw_stability_boundary(&mut chart, [(0.0, y0), (0.0, y1)])?;
    label_half_planes(&mut chart, plane)?;
    let mut label_slot = 0usize;
    for (k, s) in fig.series.iter().enumerate() {
        let color = Palette99::pick(k).to_rgba();
        draw_branches(&mut chart, s, color)?;
        label_points(&mut chart, s, color, plane, &mut label_slot)?;
    }
    draw_legend(&mut chart, SeriesLabelPosition::LowerLeft, 15)
}

/// Writes "unstable" and "stable" in the top corners of their halves.
fn label_half_planes<DB: DrawingBackend>(
    chart: &mut Chart<'_, DB>,
    plane: Plane,
) -> Drawn<DB::ErrorType> {
    let Plane { x0, x1, y0, y1 } = plane;
    let corner = |x: f64, text: &'static str, color: RGBColor| {
        Text::new(
            text,
            (x, y1 - 0.07 * (y1 - y0)),
            ("sans-serif", 17).into_font().color(&color),
        )
    };
    chart.draw_series([
        corner(0.02 * (x1 - x0), "unstable", RED),
        corner(x0 + 0.02 * (x1 - x0), "stable", BLUE),
    ])?;
    Ok(())
}

/// Draws a series' two root branches as lines with dots, the first one in the legend.
fn draw_branches<DB: DrawingBackend>(
    chart: &mut Chart<'_, DB>,
    s: &LocusSeries,
    color: RGBAColor,
) -> Drawn<DB::ErrorType> {
    for branch in 0..2 {
        let pts: Vec<(f64, f64)> = s
            .points
            .iter()
            .map(|(_, r)| (r[branch].re, r[branch].im))
            .collect();
        let line = chart.draw_series(LineSeries::new(pts.clone(), color.stroke_width(2)))?;
        if branch == 0 {
            line.label(s.name.clone())
                .legend(legend_line(color.stroke_width(3)));
        }
        chart.draw_series(pts.iter().map(|&p| Circle::new(p, 2, color.filled())))?;
    }
    Ok(())
}

/// Rings the upper roots at a series' labelled parameter values and writes the value beside them.
fn label_points<DB: DrawingBackend>(
    chart: &mut Chart<'_, DB>,
    s: &LocusSeries,
    color: RGBAColor,
    plane: Plane,
    label_slot: &mut usize,
) -> Drawn<DB::ErrorType> {
    let Plane { y0, y1, .. } = plane;
    for (v, r) in &s.points {
        if !s.label_at.iter().any(|l| (l - v).abs() < 1e-9) {
            continue;
        }
        for root in r.iter().filter(|root| root.im >= 0.0) {
            // Real roots crowd the axis: stagger their labels above it with a leader line.
            let at = if root.im == 0.0 {
                *label_slot += 1;
                let h = (0.12 + 0.11 * (*label_slot % 6) as f64) * (y1 - y0) / 2.0;
                chart.draw_series(LineSeries::new(
                    [(root.re, 0.0), (root.re, h)],
                    color.mix(0.5),
                ))?;
                (root.re, h)
            } else {
                (root.re, root.im)
            };
            chart.draw_series([
                Circle::new((root.re, root.im), 5, color.stroke_width(2)).into_dyn(),
                Text::new(
                    format!("{}={}{}", s.param.0, trim(*v), s.param.1),
                    at,
                    ("sans-serif", 13).into_font().color(&color),
                )
                .into_dyn(),
            ])?;
        }
    }
    Ok(())
}

/// Draws the series legend at `position`, its text `font_px` high.
fn draw_legend<'a, DB: DrawingBackend + 'a>(
    chart: &mut Chart<'a, DB>,
    position: SeriesLabelPosition,
    font_px: u32,
) -> Drawn<DB::ErrorType> {
    chart
        .configure_series_labels()
        .label_font(("sans-serif", font_px))
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .position(position)
        .draw()
}

/// The legend mark of a line series: a 20-pixel stroke in `style`.
fn legend_line(style: ShapeStyle) -> impl Fn((i32, i32)) -> PathElement<(i32, i32)> {
    move |(x, y)| PathElement::new([(x, y), (x + 20, y)], style)
}

/// Draws each root's real part against the swept parameter, unstable half shaded.
fn draw_real_parts_panel<DB: DrawingBackend>(
    bottom: &DrawingArea<DB, Shift>,
    fig: &RootLocus,
    plane: Plane,
) -> Drawn<DB::ErrorType> {
    let Plane { x0, x1, .. } = plane;
    let (p0, p1) = param_range(fig);
    let mut lower = locus_chart(bottom, p0..p1, x0..x1)?;
    draw_mesh(&mut lower, param_axis_label(fig), "Real part, 1/s")?;
    shade_unstable_half_plane(&mut lower, [(p0, 0.0), (p1, x1)])?;
    draw_stability_boundary(&mut lower, [(p0, 0.0), (p1, 0.0)])?;
    for (k, s) in fig.series.iter().enumerate() {
        let color = Palette99::pick(k).to_rgba();
        for branch in 0..2 {
            lower.draw_series(LineSeries::new(
                s.points.iter().map(|(p, r)| (*p, r[branch].re)),
                color.stroke_width(2),
            ))?;
        }
    }
    Ok(())
}

/// The swept parameter's range over every series, or `0..1` when there are no points.
fn param_range(fig: &RootLocus) -> (f64, f64) {
    let params = fig.series.iter().flat_map(|s| s.points.iter().map(|p| p.0));
    let (p0, p1) = params.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), p| {
        (a.min(p), b.max(p))
    });
    if p0.is_finite() {
        (p0, p1.max(p0 + 1e-9))
    } else {
        (0.0, 1.0)
    }
}

/// The parameter axis' description: the first series' parameter name and unit.
fn param_axis_label(fig: &RootLocus) -> String {
    let param = fig
        .series
        .first()
        .map(|s| s.param)
        .unwrap_or(("parameter", ""));
    format!(
        "{}{}",
        param.0,
        if param.1.is_empty() {
            String::new()
        } else {
            format!(",{}", param.1)
        }
    )
}

fn trim(v: f64) -> String {
    let s = format!("{v:.2}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s == "-0" { "0".into() } else { s.into() }
}

/// Writes a time history to `stem.svg` and `stem.png`.
pub fn save_time_history(fig: &TimeHistory, stem: &Path) -> Result<()> {
    save_both(stem, |area| area.time_history(fig))
}

/// Draws a time history: the panels stacked, sharing one time axis.
fn render_history<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    fig: &TimeHistory,
) -> Drawn<DB::ErrorType> {
    area.fill(&WHITE)?;
    let area = area.titled(&fig.title, ("sans-serif", 24))?;
    let n = fig.panels.len().max(1);
    let panels = area.split_evenly((n, 1));
    let t_end = history_end(fig);
    for (panel, sub) in fig.panels.iter().zip(panels.iter()) {
        draw_history_panel(sub, panel, t_end)?;
    }
    Ok(())
}

/// The time axis' end: the latest last sample of any line.
fn history_end(fig: &TimeHistory) -> f64 {
    fig.panels
        .iter()
        .flat_map(|p| p.lines.iter().flat_map(|(_, l)| l.last().map(|p| p.0)))
        .fold(0.0f64, f64::max)
        .max(1e-3)
}

/// A panel's value range over all its lines, padded; `-1..1` padded when it has no points.
fn panel_range(panel: &Panel) -> (f64, f64) {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for (_, l) in &panel.lines {
        for &(_, y) in l {
            lo = lo.min(y);
            hi = hi.max(y);
        }
    }
    if !lo.is_finite() {
        (lo, hi) = (-1.0, 1.0);
    }
    padded(lo, hi)
}

/// Draws one time-history panel: axes, its lines and, when they are named, a legend.
fn draw_history_panel<DB: DrawingBackend>(
    sub: &DrawingArea<DB, Shift>,
    panel: &Panel,
    t_end: f64,
) -> Drawn<DB::ErrorType> {
    let (lo, hi) = panel_range(panel);
    let mut chart = ChartBuilder::on(sub)
        .margin(8)
        .x_label_area_size(36)
        .y_label_area_size(70)
        .build_cartesian_2d(0.0..t_end, lo..hi)?;
    chart
        .configure_mesh()
        .x_desc("Time, s")
        .y_desc(&panel.y_label)
        .label_style(("sans-serif", 14))
        .axis_desc_style(("sans-serif", 15))
        .light_line_style(RGBColor(235, 235, 235))
        .draw()?;
    for (k, (name, line)) in panel.lines.iter().enumerate() {
        let color = Palette99::pick(k).to_rgba();
        chart
            .draw_series(LineSeries::new(line.iter().copied(), color.stroke_width(2)))?
            .label(name.clone())
            .legend(legend_line(color.stroke_width(3)));
    }
    if panel.lines.len() > 1 || !panel.lines.iter().all(|(n, _)| n.is_empty()) {
        draw_legend(&mut chart, SeriesLabelPosition::UpperLeft, 13)?;
    }
    Ok(())
}

/// Writes an envelope map to `stem.svg` and `stem.png`.
pub fn save_envelope(fig: &EnvelopeFigure, stem: &Path) -> Result<()> {
    save_both(stem, |area| area.envelope(fig))
}

/// Writes a metric plot to `stem.svg` and `stem.png`.
pub fn save_metric(fig: &MetricFigure, stem: &Path) -> Result<()> {
    save_both(stem, |area| area.metric(fig))
}

/// Half the spacing of sorted grid values (1 for a single value).
fn half_step(v: &[f64]) -> f64 {
    if v.len() < 2 {
        0.5
    } else {
        0.5 * (v[v.len() - 1] - v[0]) / (v.len() - 1) as f64
    }
}

fn render_envelope<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    fig: &EnvelopeFigure,
) -> Drawn<DB::ErrorType> {
    area.fill(&WHITE)?;
    let (hx, hy) = (half_step(&fig.xs), half_step(&fig.ys));
    let (x0, x1) = (fig.xs[0] - hx, fig.xs[fig.xs.len() - 1] + hx);
    let (y0, y1) = (fig.ys[0] - hy, fig.ys[fig.ys.len() - 1] + hy);
    let mut chart = ChartBuilder::on(area)
        .caption(&fig.title, ("sans-serif", 22))
        .margin(12)
        .x_label_area_size(50)
        .y_label_area_size(70)
        .build_cartesian_2d(x0..x1, y0..y1)?;
    chart
        .configure_mesh()
        .disable_mesh()
        .x_desc(&fig.x_label)
        .y_desc(&fig.y_label)
        .label_style(("sans-serif", 14))
        .axis_desc_style(("sans-serif", 16))
        .draw()?;
    let stays = RGBColor(120, 200, 120);
    let leaves = RGBColor(230, 110, 100);
    let looped = RGBColor(130, 60, 150);
    let colour = |c: &(f64, f64, bool, bool)| match (c.2, c.3) {
        (_, true) => looped,
        (true, false) => leaves,
        (false, false) => stays,
    };
    chart.draw_series(fig.cells.iter().map(|c| {
        Rectangle::new(
            [(c.0 - hx, c.1 - hy), (c.0 + hx, c.1 + hy)],
            colour(c).filled(),
        )
    }))?;
    chart.draw_series(fig.cells.iter().map(|c| {
        Rectangle::new(
            [(c.0 - hx, c.1 - hy), (c.0 + hx, c.1 + hy)],
            WHITE.stroke_width(1),
        )
    }))?;
    for (name, col) in [
        ("stays on the runway", stays),
        ("leaves the runway", leaves),
        ("ground loop (|heading| > 90 deg)", looped),
    ] {
        chart
            .draw_series(std::iter::empty::<Rectangle<(f64, f64)>>())?
            .label(name)
            .legend(move |(x, y)| Rectangle::new([(x, y - 6), (x + 16, y + 6)], col.filled()));
    }
    if !fig.limit.is_empty() {
        chart
            .draw_series(LineSeries::new(
                fig.limit.iter().copied(),
                BLACK.stroke_width(2),
            ))?
            .label("limit: last value that stays")
            .legend(legend_line(BLACK.stroke_width(2)));
        chart.draw_series(fig.limit.iter().map(|&p| Circle::new(p, 3, BLACK.filled())))?;
    }
    for (k, (name, x)) in fig.vlines.iter().enumerate() {
        let col = if k == 0 { BLUE } else { RGBColor(0, 150, 200) };
        chart
            .draw_series(LineSeries::new([(*x, y0), (*x, y1)], col.stroke_width(3)))?
            .label(name.clone())
            .legend(legend_line(col.stroke_width(3)));
    }
    for (name, y) in &fig.hlines {
        chart
            .draw_series(LineSeries::new([(x0, *y), (x1, *y)], BLUE.stroke_width(3)))?
            .label(name.clone())
            .legend(legend_line(BLUE.stroke_width(3)));
    }
    draw_legend(&mut chart, SeriesLabelPosition::UpperRight, 13)?;
    Ok(())
}

fn render_metric<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    fig: &MetricFigure,
) -> Drawn<DB::ErrorType> {
    area.fill(&WHITE)?;
    let (mut lo, mut hi) = (0.0f64, f64::NEG_INFINITY);
    for &(_, y) in &fig.points {
        lo = lo.min(y);
        hi = hi.max(y);
    }
    if let Some((_, l)) = &fig.limit {
        hi = hi.max(*l);
    }
    if !hi.is_finite() || hi <= lo {
        hi = lo + 1.0;
    }
    let (lo, hi) = padded(lo, hi);
    let xs: Vec<f64> = fig.points.iter().map(|p| p.0).collect();
    let h = half_step(&xs);
    let (x0, x1) = (
        xs.first().copied().unwrap_or(0.0) - h,
        xs.last().copied().unwrap_or(1.0) + h,
    );
    let mut chart = ChartBuilder::on(area)
        .caption(&fig.title, ("sans-serif", 22))
        .margin(12)
        .x_label_area_size(50)
        .y_label_area_size(70)
        .build_cartesian_2d(x0..x1, lo..hi)?;
    chart
        .configure_mesh()
        .x_desc(&fig.x_label)
        .y_desc(&fig.y_label)
        .label_style(("sans-serif", 14))
        .axis_desc_style(("sans-serif", 16))
        .light_line_style(RGBColor(235, 235, 235))
        .draw()?;
    chart
        .draw_series(LineSeries::new(
            fig.points.iter().copied(),
            RED.stroke_width(2),
        ))?
        .label(fig.y_label.clone())
        .legend(legend_line(RED.stroke_width(2)));
    chart.draw_series(fig.points.iter().map(|&p| Circle::new(p, 3, RED.filled())))?;
    if let Some((name, l)) = &fig.limit {
        chart
            .draw_series(LineSeries::new([(x0, *l), (x1, *l)], BLACK.stroke_width(2)))?
            .label(name.clone())
            .legend(legend_line(BLACK.stroke_width(2)));
    }
    for (name, x) in &fig.vlines {
        chart
            .draw_series(LineSeries::new([(*x, lo), (*x, hi)], BLUE.stroke_width(3)))?
            .label(name.clone())
            .legend(legend_line(BLUE.stroke_width(3)));
    }
    draw_legend(&mut chart, SeriesLabelPosition::UpperLeft, 13)?;
    Ok(())
}

/// Writes the crosswind limit against friction to `stem.svg` and `stem.png`.
pub fn save_crosswind_limit(fig: &CrosswindLimitFigure, stem: &Path) -> Result<()> {
    save_both(stem, |area| area.crosswind_limit(fig))
}

/// The model's limit lines with dots, the reference's step curves (the first solid, the others
/// dashed), the search's top as a dashed line where it is near them.
fn render_crosswind_limit<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    fig: &CrosswindLimitFigure,
) -> Drawn<DB::ErrorType> {
    area.fill(&WHITE)?;
    let all = fig
        .series
        .iter()
        .chain(&fig.steps)
        .flat_map(|(_, p)| p.iter());
    let (x1, y1) = all.fold((0.1f64, 1.0f64), |(x, y), p| (x.max(p.0), y.max(p.1)));
    // The search's top only where it is near the curves (far above, it would flatten them).
    let show_top = fig.top_kt <= 1.3 * y1;
    let y1 = if show_top { y1.max(fig.top_kt) } else { y1 };
    let mut chart = ChartBuilder::on(area)
        .caption(&fig.title, ("sans-serif", 22))
        .margin(12)
        .x_label_area_size(50)
        .y_label_area_size(70)
        .build_cartesian_2d(0.0..x1 * 1.02, 0.0..y1 * 1.08)?;
    chart
        .configure_mesh()
        .x_desc(&fig.x_label)
        .y_desc(&fig.y_label)
        .label_style(("sans-serif", 14))
        .axis_desc_style(("sans-serif", 16))
        .light_line_style(RGBColor(235, 235, 235))
        .draw()?;
    for (k, (name, pts)) in fig.series.iter().enumerate() {
        let color = Palette99::pick(k).to_rgba();
        chart
            .draw_series(LineSeries::new(pts.iter().copied(), color.stroke_width(2)))?
            .label(name.clone())
            .legend(legend_line(color.stroke_width(3)));
        chart.draw_series(pts.iter().map(|&p| Circle::new(p, 4, color.filled())))?;
    }
    for (k, (name, pts)) in fig.steps.iter().enumerate() {
        let style = if k == 0 {
            BLACK.stroke_width(3)
        } else {
            RGBColor(120, 120, 120).stroke_width(2)
        };
        if k == 0 {
            chart.draw_series(LineSeries::new(pts.iter().copied(), style))?
        } else {
            chart.draw_series(DashedLineSeries::new(pts.iter().copied(), 8, 6, style))?
        }
        .label(name.clone())
        .legend(legend_line(style));
    }
    if show_top {
        let top = RGBColor(0, 120, 200).stroke_width(1);
        chart
            .draw_series(DashedLineSeries::new(
                [(0.0, fig.top_kt), (x1, fig.top_kt)],
                3,
                5,
                top,
            ))?
            .label(format!("top of the search, {:.1} kt", fig.top_kt))
            .legend(legend_line(top));
    }
    draw_legend(&mut chart, SeriesLabelPosition::LowerRight, 13)?;
    Ok(())
}
