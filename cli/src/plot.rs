//! Plots: root loci and time histories, as SVG and PNG (plotters).
//!
//! PNG text uses the DejaVu Sans font shipped in `cli/assets`, so no system font is needed.

use std::path::Path;
use std::sync::Once;

use anyhow::{Context, Result, anyhow};
use plant::linear::Root;
use plotters::coord::Shift;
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

/// One parameter sweep drawn on a root locus.
pub struct LocusSeries {
    /// Legend text.
    pub name: String,
    /// The parameter's short name and unit for point labels, e.g. ("XN", "ft").
    pub param: (&'static str, &'static str),
    /// (parameter value, the two roots) in sweep order.
    pub points: Vec<(f64, [Root; 2])>,
    /// Label the parameter value at these values (matched within 1e-9).
    pub label_at: Vec<f64>,
}

/// A root-locus figure.
pub struct RootLocus {
    /// Title text.
    pub title: String,
    /// The series drawn.
    pub series: Vec<LocusSeries>,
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
}

fn draw_root_locus(fig: &RootLocus, area: &dyn AnyArea) -> Result<()> {
    area.root_locus(fig)
}

fn padded(lo: f64, hi: f64) -> (f64, f64) {
    let span = (hi - lo).max(1e-3);
    (lo - 0.08 * span, hi + 0.08 * span)
}

fn render_locus<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    fig: &RootLocus,
) -> Drawn<DB::ErrorType> {
    area.fill(&WHITE)?;
    let area = area.titled(&fig.title, ("sans-serif", 22))?;
    let (top, bottom) = area.split_vertically(area.dim_in_pixel().1 * 64 / 100);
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
    let mut chart = ChartBuilder::on(&top)
        .margin(12)
        .x_label_area_size(44)
        .y_label_area_size(70)
        .build_cartesian_2d(x0..x1, y0..y1)?;
    // The unstable half plane, shaded, with the stability boundary.
    chart.draw_series(std::iter::once(Rectangle::new(
        [(0.0, y0), (x1, y1)],
        RGBColor(255, 225, 225).filled(),
    )))?;
    chart
        .configure_mesh()
        .x_desc("Real part, 1/s")
        .y_desc("Imaginary part, rad/s")
        .label_style(("sans-serif", 15))
        .axis_desc_style(("sans-serif", 17))
        .light_line_style(RGBColor(235, 235, 235))
        .draw()?;
    chart.draw_series(LineSeries::new(
        [(0.0, y0), (0.0, y1)],
        BLACK.stroke_width(2),
    ))?;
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
    let mut label_slot = 0usize;
    for (k, s) in fig.series.iter().enumerate() {
        let color = Palette99::pick(k).to_rgba();
        for branch in 0..2 {
            let pts: Vec<(f64, f64)> = s
                .points
                .iter()
                .map(|(_, r)| (r[branch].re, r[branch].im))
                .collect();
            let line = chart.draw_series(LineSeries::new(pts.clone(), color.stroke_width(2)))?;
            if branch == 0 {
                line.label(s.name.clone()).legend(move |(x, y)| {
                    PathElement::new([(x, y), (x + 20, y)], color.stroke_width(3))
                });
            }
            chart.draw_series(pts.iter().map(|&p| Circle::new(p, 2, color.filled())))?;
        }
        for (v, r) in &s.points {
            if !s.label_at.iter().any(|l| (l - v).abs() < 1e-9) {
                continue;
            }
            for root in r.iter().filter(|root| root.im >= 0.0) {
                // Real roots crowd the axis: stagger their labels above it with a leader line.
                let at = if root.im == 0.0 {
                    label_slot += 1;
                    let h = (0.12 + 0.11 * (label_slot % 6) as f64) * (y1 - y0) / 2.0;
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
    }
    chart
        .configure_series_labels()
        .label_font(("sans-serif", 15))
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .position(SeriesLabelPosition::LowerLeft)
        .draw()?;

    // Below: the real part of each root against the swept parameter.
    let params = fig.series.iter().flat_map(|s| s.points.iter().map(|p| p.0));
    let (p0, p1) = params.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), p| {
        (a.min(p), b.max(p))
    });
    let (p0, p1) = if p0.is_finite() {
        (p0, p1.max(p0 + 1e-9))
    } else {
        (0.0, 1.0)
    };
    let mut lower = ChartBuilder::on(&bottom)
        .margin(12)
        .x_label_area_size(44)
        .y_label_area_size(70)
        .build_cartesian_2d(p0..p1, x0..x1)?;
    let param = fig
        .series
        .first()
        .map(|s| s.param)
        .unwrap_or(("parameter", ""));
    lower
        .configure_mesh()
        .x_desc(format!(
            "{}{}",
            param.0,
            if param.1.is_empty() {
                String::new()
            } else {
                format!(",{}", param.1)
            }
        ))
        .y_desc("Real part, 1/s")
        .label_style(("sans-serif", 15))
        .axis_desc_style(("sans-serif", 17))
        .light_line_style(RGBColor(235, 235, 235))
        .draw()?;
    lower.draw_series(std::iter::once(Rectangle::new(
        [(p0, 0.0), (p1, x1)],
        RGBColor(255, 225, 225).filled(),
    )))?;
    lower.draw_series(LineSeries::new(
        [(p0, 0.0), (p1, 0.0)],
        BLACK.stroke_width(2),
    ))?;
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

fn trim(v: f64) -> String {
    let s = format!("{v:.2}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s == "-0" { "0".into() } else { s.into() }
}

/// One panel of a time-history figure.
pub struct Panel {
    /// Y-axis label with its unit.
    pub y_label: String,
    /// Named lines of (time s, value).
    pub lines: Vec<(String, Vec<(f64, f64)>)>,
}

/// A stacked time-history figure in the style of the paper's Figs. 5, 6, 10, 11.
pub struct TimeHistory {
    /// Title text.
    pub title: String,
    /// The panels, top to bottom, sharing the time axis.
    pub panels: Vec<Panel>,
}

/// Writes a time history to `stem.svg` and `stem.png`.
pub fn save_time_history(fig: &TimeHistory, stem: &Path) -> Result<()> {
    save_both(stem, |area| area.time_history(fig))
}

fn render_history<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    fig: &TimeHistory,
) -> Drawn<DB::ErrorType> {
    area.fill(&WHITE)?;
    let area = area.titled(&fig.title, ("sans-serif", 24))?;
    let n = fig.panels.len().max(1);
    let panels = area.split_evenly((n, 1));
    let t_end = fig
        .panels
        .iter()
        .flat_map(|p| p.lines.iter().flat_map(|(_, l)| l.last().map(|p| p.0)))
        .fold(0.0f64, f64::max)
        .max(1e-3);
    for (panel, sub) in fig.panels.iter().zip(panels.iter()) {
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
        let (lo, hi) = padded(lo, hi);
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
                .legend(move |(x, y)| {
                    PathElement::new([(x, y), (x + 20, y)], color.stroke_width(3))
                });
        }
        if panel.lines.len() > 1 || !panel.lines.iter().all(|(n, _)| n.is_empty()) {
            chart
                .configure_series_labels()
                .label_font(("sans-serif", 13))
                .background_style(WHITE.mix(0.85))
                .border_style(BLACK)
                .position(SeriesLabelPosition::UpperLeft)
                .draw()?;
        }
    }
    Ok(())
}
