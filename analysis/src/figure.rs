//! The data of every figure: what the `rollout` command draws (its `plot` module renders these
//! as SVG and PNG), built here so that the library never links a plotting crate.

use plant::linear::Root;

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

/// A map of grid cells over two keys, coloured by outcome.
pub struct EnvelopeFigure {
    /// Title text.
    pub title: String,
    /// The first key (x axis).
    pub x_label: String,
    /// The second key (y axis).
    pub y_label: String,
    /// The first key's grid values.
    pub xs: Vec<f64>,
    /// The second key's grid values.
    pub ys: Vec<f64>,
    /// (x, y, leaves the runway, ground loop) per cell.
    pub cells: Vec<(f64, f64, bool, bool)>,
    /// The limit of y for each x (the last staying value, refined when asked).
    pub limit: Vec<(f64, f64)>,
    /// Vertical lines (legend text, x).
    pub vlines: Vec<(String, f64)>,
    /// Horizontal lines (legend text, y).
    pub hlines: Vec<(String, f64)>,
}

/// A metric against one varied key.
pub struct MetricFigure {
    /// Title text.
    pub title: String,
    /// The key.
    pub x_label: String,
    /// The metric and its unit.
    pub y_label: String,
    /// (key value, metric) in grid order.
    pub points: Vec<(f64, f64)>,
    /// A horizontal reference line (legend text, value), e.g. the runway half width.
    pub limit: Option<(String, f64)>,
    /// Vertical lines (legend text, x).
    pub vlines: Vec<(String, f64)>,
}

/// The crosswind limit against runway friction beside a reference's step curves.
pub struct CrosswindLimitFigure {
    /// Title text.
    pub title: String,
    /// The friction axis, with how a reported coefficient maps onto it.
    pub x_label: String,
    /// The crosswind axis with its unit.
    pub y_label: String,
    /// The model's limits: (legend text, (mu, kt) in increasing mu).
    pub series: Vec<(String, Vec<(f64, f64)>)>,
    /// Step curves (legend text, corner points): the reference's table on the same axis.
    pub steps: Vec<(String, Vec<(f64, f64)>)>,
    /// The largest crosswind the search tried, kt (a limit here means "at least").
    pub top_kt: f64,
}
