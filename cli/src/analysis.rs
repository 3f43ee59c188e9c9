//! `rollout roots`, `rollout sweep`, `rollout figures`, `rollout linearize` and
//! `rollout pilot-loop`: the small-perturbation analysis of `analysis`, printed and plotted.

use std::path::{Path, PathBuf};

use analysis::conditions::{
    SWEEP_COLUMNS, condition, report, sweep_models, sweep_range, sweep_row,
};
use analysis::figure::{LocusSeries, RootLocus};
use analysis::figures::paper_figures;
use analysis::linearization::{self, Linearization, PilotLoop};
use anyhow::{Context, Result};
use plant::linear::{self, LoadSplit, SweepVar};

use crate::plot;

/// Prints one condition.
pub fn roots(
    aircraft: &Path,
    speed_fps: f64,
    xn: Option<f64>,
    load: LoadSplit,
    json: bool,
) -> Result<()> {
    let (ac, m) = condition(aircraft, speed_fps, xn, load)?;
    if json {
        println!("{}", serde_json::to_string(&m)?);
    } else {
        print!("{}", report(&ac, &m));
    }
    Ok(())
}

/// Output format of a sweep.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SweepFormat {
    /// A line of text per point.
    Text,
    /// One JSON object per line.
    Json,
    /// CSV with a header.
    Csv,
}

/// What `rollout sweep` varies, as typed on the command line.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Var {
    /// Main-gear XN, ft.
    Xn,
    /// Ground speed, ft/s.
    Speed,
}

/// The options of `rollout sweep`.
#[derive(Debug, clap::Args)]
pub struct SweepArgs {
    /// What to vary.
    pub var: Var,
    /// Aircraft file.
    #[arg(long)]
    pub aircraft: PathBuf,
    /// Ground speed for an XN sweep, ft/s.
    #[arg(long)]
    pub speed_fps: Option<f64>,
    /// Main-gear XN for a speed sweep, ft.
    #[arg(long, allow_negative_numbers = true)]
    pub xn_main_ft: Option<f64>,
    /// Load split: main-only, balanced or nose-fraction=F.
    #[arg(long, default_value = "main-only")]
    pub load: LoadSplit,
    /// First value (ft or ft/s).
    #[arg(long, allow_negative_numbers = true)]
    pub from: f64,
    /// Last value (ft or ft/s): the sweep stops at the last step that does not pass it.
    #[arg(long, allow_negative_numbers = true)]
    pub to: f64,
    /// Step (ft or ft/s), > 0.
    #[arg(long, allow_negative_numbers = true)]
    pub step: f64,
    /// One JSON object per line.
    #[arg(long, conflicts_with = "csv")]
    pub json: bool,
    /// CSV with a header.
    #[arg(long)]
    pub csv: bool,
    /// Also draw the root locus to this .svg or .png file.
    #[arg(long)]
    pub plot: Option<PathBuf>,
}

impl SweepArgs {
    fn sweep_var(&self) -> SweepVar {
        match self.var {
            Var::Xn => SweepVar::Xn,
            Var::Speed => SweepVar::Speed,
        }
    }

    fn format(&self) -> SweepFormat {
        if self.json {
            SweepFormat::Json
        } else if self.csv {
            SweepFormat::Csv
        } else {
            SweepFormat::Text
        }
    }
}

/// Runs a sweep, printing each point and optionally plotting the locus.
pub fn sweep(args: &SweepArgs) -> Result<()> {
    let (var, format) = (args.sweep_var(), args.format());
    let values = sweep_range(args.from, args.to, args.step)?.values();
    let (ac, speed, results) = sweep_models(
        &args.aircraft,
        var,
        &values,
        args.speed_fps,
        args.xn_main_ft,
        args.load,
    )?;
    if format == SweepFormat::Csv {
        println!("{},stable", SWEEP_COLUMNS.join(","));
    }
    let mut points = Vec::new();
    for (x, r) in values.iter().zip(results) {
        match r {
            Ok(m) => {
                match format {
                    SweepFormat::Json => println!("{}", serde_json::to_string(&m)?),
                    SweepFormat::Csv => {
                        let v: Vec<String> = sweep_row(&m).iter().map(f64::to_string).collect();
                        println!("{},{}", v.join(","), m.stable)
                    }
                    SweepFormat::Text => println!(
                        "U {:8.3} ft/s  XN {:+8.3} ft  roots {:+.5}{:+.5}i  {:+.5}{:+.5}i  {}",
                        m.speed_fps,
                        m.xn_main_ft,
                        m.roots[0].re,
                        m.roots[0].im,
                        m.roots[1].re,
                        m.roots[1].im,
                        if m.stable { "stable" } else { "UNSTABLE" }
                    ),
                }
                points.push((*x, m.roots));
            }
            Err(e) => eprintln!("skipped {x}: {e}"),
        }
    }
    if let Some(file) = &args.plot {
        let (param, title) = match var {
            SweepVar::Xn => (
                ("XN", " ft"),
                format!(
                    "{}: main gear XN swept at {} ft/s ({})",
                    ac.name, speed, args.load
                ),
            ),
            SweepVar::Speed => (
                ("U", " fps"),
                format!("{}: speed swept ({})", ac.name, args.load),
            ),
        };
        let label_at = nice_labels(&values);
        let fig = RootLocus {
            title,
            series: vec![LocusSeries {
                name: title_of(var, speed, args.load),
                param,
                points,
                label_at,
            }],
        };
        plot::save_root_locus_as(&fig, file)?;
    }
    Ok(())
}

fn title_of(var: SweepVar, speed: f64, load: LoadSplit) -> String {
    match var {
        SweepVar::Xn => format!("{speed} ft/s"),
        SweepVar::Speed => format!("{load}"),
    }
}

/// About six evenly spaced values of a sweep to label on a plot.
fn nice_labels(values: &[f64]) -> Vec<f64> {
    let n = values.len();
    if n == 0 {
        return vec![];
    }
    let every = n.div_ceil(6).max(1);
    values
        .iter()
        .copied()
        .step_by(every)
        .chain(values.last().copied())
        .collect()
}

/// Regenerates the paper's Figs. 7, 8 and 9 (root loci) and 10 (the doublet transient)
/// into `out` as SVG, PNG and CSV.
pub fn figures(configs: &Path, out: &Path) -> Result<()> {
    std::fs::create_dir_all(out).with_context(|| format!("creating {}", out.display()))?;
    let figs = paper_figures(configs)?;
    for (stem, fig) in &figs.loci {
        plot::save_root_locus(fig, &out.join(stem))?;
    }
    std::fs::write(out.join("figures.csv"), &figs.csv)?;
    let (stem, fig) = &figs.doublet;
    plot::save_time_history(fig, &out.join(stem))?;
    println!(
        "wrote Figs. 7 to 10 (SVG, PNG) and figures.csv to {}",
        out.display()
    );
    Ok(())
}

/// The roots of a model next to the plant's, each with its relative difference.
fn fmt_roots(r: &[linear::Root]) -> String {
    r.iter()
        .map(|r| format!("{:+.6}{:+.6}i", r.re, r.im))
        .collect::<Vec<_>>()
        .join("  ")
}

/// `rollout linearize`: the nonlinear plant of a scenario linearized about a steady roll
/// at `speed_fps` (settled as the scenario's `initial.settle_pitch` says), beside the analytic
/// 2-DOF model built with the plant's own static wheel loads (and, with castering wheels, the
/// 2-DOF model extended by each caster's angle and rate beside the plant's full Jacobian).
pub fn linearize(scenario: &Path, overrides: &[String], speed_fps: f64, json: bool) -> Result<()> {
    let Linearization {
        scenario: sc,
        plant: lin,
        analytic: ana,
        caster_model: ext,
        relative_difference: rel,
        relative_difference_full: rel_full,
        ..
    } = linearization::linearize(scenario, overrides, speed_fps)?;
    let ac = &sc.aircraft;
    let loads: Vec<serde_json::Value> = ac
        .gear
        .iter()
        .zip(&lin.wheel_loads_lbf)
        .map(|(g, f)| serde_json::json!({"name": g.name, "xn_ft": g.xn_ft, "fz_lbf": f}))
        .collect();
    if json {
        let v = serde_json::json!({
            "speed_fps": lin.speed_fps,
            "xn_main_ft": lin.xn_main_ft,
            "pitch_deg": lin.pitch_rad.to_degrees(),
            "wheel_loads": loads,
            "a": lin.a,
            "roots": lin.roots,
            "analytic_a": ana.a,
            "analytic_roots": ana.roots,
            "relative_difference": rel,
            "casters": lin.casters,
            "a_full": lin.a_full,
            "roots_full": lin.roots_full,
            "caster_model_a": ext.a,
            "caster_model_roots": ext.roots,
            "relative_difference_full": rel_full,
        });
        println!("{v}");
        return Ok(());
    }
    println!(
        "{} at {speed_fps} ft/s, main gear XN {:+.3} ft, pitch {:+.3} deg ({})",
        ac.name,
        lin.xn_main_ft,
        lin.pitch_rad.to_degrees(),
        if sc.initial.settle_pitch {
            "static balance"
        } else {
            "held"
        }
    );
    let total: f64 = lin.wheel_loads_lbf.iter().sum();
    for (g, f) in ac.gear.iter().zip(&lin.wheel_loads_lbf) {
        println!(
            "    {:<12} XN {:+8.3} ft  Fz {:12.3} lbf ({:5.1} %)",
            g.name,
            g.xn_ft,
            f,
            100.0 * f / total.max(f64::MIN_POSITIVE)
        );
    }
    for (name, a, r) in [
        ("nonlinear plant", lin.a, lin.roots),
        ("analytic 2-DOF, same loads", ana.a, ana.roots),
    ] {
        println!(
            "{name}: A = [[{:+.6e}, {:+.6e}], [{:+.6e}, {:+.6e}]]",
            a[0][0], a[0][1], a[1][0], a[1][1]
        );
        println!("    roots {}", fmt_roots(&r));
    }
    println!(
        "relative difference of the roots: {}",
        rel.iter()
            .map(|x| format!("{:.4} %", 100.0 * x))
            .collect::<Vec<_>>()
            .join(", ")
    );
    if !lin.casters.is_empty() {
        println!(
            "with each caster's angle and rate as states ({}):",
            lin.casters.join(", ")
        );
        println!(
            "    nonlinear plant      roots {}",
            fmt_roots(&lin.roots_full)
        );
        println!("    2-DOF + caster model roots {}", fmt_roots(&ext.roots));
        println!(
            "    relative difference: {}",
            rel_full
                .iter()
                .map(|x| format!("{:.4} %", 100.0 * x))
                .collect::<Vec<_>>()
                .join(", ")
        );
    }
    Ok(())
}

/// `rollout pilot-loop`: the centerline loop of a scenario's pilot, closed on the plant's
/// linearization at `speed_fps`, with its crossovers and delay margin.
pub fn pilot_loop(scenario: &Path, overrides: &[String], speed_fps: f64, json: bool) -> Result<()> {
    let PilotLoop {
        scenario: sc,
        pilot: cfg,
        plant: lin,
        margins: m,
        ..
    } = linearization::pilot_loop(scenario, overrides, speed_fps)?;
    if json {
        let v = serde_json::json!({
            "speed_fps": speed_fps,
            "a": lin.a,
            "b_rudder": lin.b_rudder,
            "dt_s": sc.dt_s,
            "margins": m,
        });
        println!("{v}");
        return Ok(());
    }
    let h = &cfg.human;
    println!(
        "{} with {} at {speed_fps} ft/s: A = [[{:+.5e}, {:+.5e}], [{:+.5e}, {:+.5e}]], b_rudder = [{:+.5e}, {:+.5e}]",
        sc.aircraft.name,
        cfg.name,
        lin.a[0][0],
        lin.a[0][1],
        lin.a[1][0],
        lin.a[1][1],
        lin.b_rudder[0],
        lin.b_rudder[1]
    );
    println!(
        "pilot: rudder = (k_y y + k_psi psi + k_r r) (T_L s + 1)/(T_I s + 1)/(T_N s + 1) e^(-tau s), k = ({}, {}, {}), T_L {} s, T_I {} s, T_N {} s, tau {:.4} s ({} s on the tick + half a tick of {} s)",
        cfg.rudder.k_offset_rad_per_ft,
        cfg.rudder.k_heading_rad_per_rad,
        cfg.rudder.k_yaw_rate_rad_per_rps,
        h.rudder_lead_s,
        h.rudder_lag_s,
        h.neuromuscular_lag_s,
        m.effective_delay_s,
        m.effective_delay_s - 0.5 * sc.dt_s,
        sc.dt_s
    );
    println!(
        "delay-free closed loop: {} (roots {})",
        if m.stable_no_delay {
            "stable"
        } else {
            "UNSTABLE"
        },
        fmt_roots(&m.roots_no_delay)
    );
    for c in &m.crossovers {
        println!(
            "crossover {:8.4} rad/s: phase margin {:+8.2} deg ({:.2} deg without delay), stability lost at an effective delay of {:.4} s",
            c.frequency_rad_per_s,
            c.phase_margin_deg,
            c.phase_margin_no_delay_deg,
            c.critical_delay_s
        );
    }
    match (m.delay_margin_s, m.critical_pilot_delay_s) {
        (Some(dm), Some(crit)) => println!(
            "delay margin {dm:.4} s: the loop loses stability at pilot.human.delay_s = {crit:.4} s"
        ),
        _ if !m.stable_no_delay => {
            println!("no delay margin: the loop is unstable even without delay")
        }
        _ => println!("no crossover: no delay destabilizes the loop"),
    }
    Ok(())
}
