//! `rollout soak-report`: the per-window and overall report of a soak, with the plant's
//! timing as ratios to the floor measured beside it, memory growth and loss checks.

use std::fmt::Write as _;
use std::path::Path;

use anyhow::{Context, Result, bail};
use runtime::timing::WindowReport;
use serde::Serialize;

use crate::ops::RunTiming;
use crate::plot::{self, Panel, TimeHistory};
use crate::probe::FloorWindow;

/// Allowed resident-memory growth of a process from the first window to the last, KiB.
pub const RSS_GROWTH_LIMIT_KIB: u64 = 2048;

fn lines<T: for<'de> serde::Deserialize<'de>>(path: &Path) -> Result<Vec<T>> {
    let text =
        std::fs::read_to_string(path).with_context(|| format!("reading {}", path.display()))?;
    text.lines()
        .filter(|l| !l.trim().is_empty())
        .map(|l| serde_json::from_str(l).with_context(|| format!("parsing {}", path.display())))
        .collect()
}

fn ratio(a: f64, b: f64) -> f64 {
    if b > 0.0 { a / b } else { f64::NAN }
}

fn median(mut v: Vec<f64>) -> f64 {
    v.retain(|x| x.is_finite());
    if v.is_empty() {
        return f64::NAN;
    }
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

/// The soak's verdicts.
#[derive(Debug, Serialize)]
pub struct SoakVerdict {
    /// Windows compared.
    pub windows: usize,
    /// Median over windows of plant tick-lateness p99 / floor loop-lateness p99 (target <= 1.2).
    pub lateness_p99_ratio: f64,
    /// Median over windows of plant loop-latency p50 / floor ping-pong p50 (target <= 1.5).
    pub loop_latency_p50_ratio: f64,
    /// Commands and wind samples lost, rows dropped.
    pub lost_samples: u64,
    /// Largest resident-memory growth of any process from the first window to the last, KiB.
    pub max_rss_growth_kib: i64,
    /// The launcher's exit status.
    pub launch_status: i32,
    /// Failures that fail the soak (crash, loss, memory growth).
    pub failures: Vec<String>,
    /// Timing targets missed (reported, not failed: the VM's stalls are outside the program).
    pub timing_notes: Vec<String>,
}

/// Builds the report from `out` and returns an error if the soak failed.
pub fn report(out: &Path, launch_status: i32) -> Result<()> {
    let plant: Vec<WindowReport> = lines(&out.join("windows_plant.jsonl"))?;
    let floor: Vec<FloorWindow> = lines(&out.join("windows_floor.jsonl"))?;
    let timing: Option<RunTiming> = std::fs::read_to_string(out.join("timing.json"))
        .ok()
        .and_then(|t| serde_json::from_str(&t).ok());
    let n = plant.len().min(floor.len());
    let mut md = String::new();
    let _ = writeln!(md, "# Soak report: {} windows\n", n);
    let _ = writeln!(
        md,
        "| window | plant lateness p50 / p99 / max (us) | floor lateness p50 / p99 (us) | p99 ratio | loop latency p50 / p99 (us) | floor ping-pong p50 (us) | p50 ratio | missed | overruns | late cmds | lost | RSS plant / pilot / gust (KiB) | CPU plant / pilot / gust |"
    );
    let _ = writeln!(md, "|---|---|---|---|---|---|---|---|---|---|---|---|---|");
    let (mut r99, mut r50) = (Vec::new(), Vec::new());
    let role = |w: &WindowReport, r: &str| {
        w.processes
            .iter()
            .find(|p| p.name.ends_with(&format!("-{r}")))
            .cloned()
    };
    for (p, f) in plant.iter().zip(&floor).take(n) {
        let a = ratio(p.tick_lateness_us.p99_us, f.sleep_lateness_us.p99_us);
        let b = ratio(p.loop_latency_us.p50_us, f.pingpong_loop_latency_us.p50_us);
        r99.push(a);
        r50.push(b);
        let rss = |r: &str| role(p, r).map_or("-".into(), |x| x.rss_kib.to_string());
        let cpu =
            |r: &str| role(p, r).map_or("-".into(), |x| format!("{:.1} %", 100.0 * x.cpu_share));
        let _ = writeln!(
            md,
            "| {} | {:.0} / {:.0} / {:.0} | {:.0} / {:.0} | {:.2} | {:.1} / {:.0} | {:.1} | {:.2} | {} | {} | {} | {} | {} / {} / {} | {} / {} / {} |",
            p.index,
            p.tick_lateness_us.p50_us,
            p.tick_lateness_us.p99_us,
            p.tick_lateness_us.max_us,
            f.sleep_lateness_us.p50_us,
            f.sleep_lateness_us.p99_us,
            a,
            p.loop_latency_us.p50_us,
            p.loop_latency_us.p99_us,
            f.pingpong_loop_latency_us.p50_us,
            b,
            p.missed_ticks,
            p.overruns,
            p.late_commands,
            p.lost_commands + p.lost_winds,
            rss("plant"),
            rss("pilot"),
            rss("gust"),
            cpu("plant"),
            cpu("pilot"),
            cpu("gust"),
        );
    }
    // Memory: first window against the last, per process.
    let mut growth = 0i64;
    if let (Some(first), Some(last)) = (plant.first(), plant.last()) {
        for p in &last.processes {
            if let Some(q) = first.processes.iter().find(|q| q.name == p.name) {
                growth = growth.max(p.rss_kib as i64 - q.rss_kib as i64);
            }
        }
    }
    let lost = timing.as_ref().map_or(0, |t| {
        t.plant.commands.lost + t.plant.winds.lost + t.plant.rows_dropped
    });
    let mut v = SoakVerdict {
        windows: n,
        lateness_p99_ratio: median(r99),
        loop_latency_p50_ratio: median(r50),
        lost_samples: lost,
        max_rss_growth_kib: growth,
        launch_status,
        failures: Vec::new(),
        timing_notes: Vec::new(),
    };
    if launch_status != 0 {
        v.failures
            .push(format!("the run failed (launcher exit {launch_status})"));
    }
    if timing.is_none() {
        v.failures
            .push("no timing.json: the run did not finish".into());
    }
    if lost > 0 {
        v.failures.push(format!("{lost} samples lost or dropped"));
    }
    if n < 2 {
        v.failures.push(format!("only {n} report windows"));
    }
    if growth > RSS_GROWTH_LIMIT_KIB as i64 {
        v.failures.push(format!("resident memory grew {growth} KiB after the first window (limit {RSS_GROWTH_LIMIT_KIB})"));
    }
    if v.lateness_p99_ratio.is_nan() || v.lateness_p99_ratio > 1.2 {
        v.timing_notes.push(format!(
            "tick lateness p99 is {:.2}x the floor's (target 1.2x)",
            v.lateness_p99_ratio
        ));
    }
    if v.loop_latency_p50_ratio.is_nan() || v.loop_latency_p50_ratio > 1.5 {
        v.timing_notes.push(format!(
            "loop latency p50 is {:.2}x the floor's (target 1.5x)",
            v.loop_latency_p50_ratio
        ));
    }
    let _ = writeln!(
        md,
        "\nOverall (median of the per-window ratios): tick lateness p99 {:.2}x the bare loop's (target <= 1.2), loop latency p50 {:.2}x the bare ping-pong's (target <= 1.5); lost or dropped samples {}; largest RSS growth after the first window {} KiB (limit {}).",
        v.lateness_p99_ratio, v.loop_latency_p50_ratio, lost, growth, RSS_GROWTH_LIMIT_KIB
    );
    if let Some(t) = &timing {
        let p = &t.plant;
        let _ = writeln!(
            md,
            "\nWhole run: {} ticks, tick lateness p50 {:.0} / p99 {:.0} / p99.9 {:.0} / max {:.0} us, loop latency p50 {:.1} / p99 {:.0} / p99.9 {:.0} / max {:.0} us, step compute p50 {:.1} / p99 {:.0} us, {} missed ticks in {} overruns, {} late-command ticks.",
            p.ticks,
            p.tick_lateness_us.p50_us,
            p.tick_lateness_us.p99_us,
            p.tick_lateness_us.p999_us,
            p.tick_lateness_us.max_us,
            p.loop_latency_us.p50_us,
            p.loop_latency_us.p99_us,
            p.loop_latency_us.p999_us,
            p.loop_latency_us.max_us,
            p.step_compute_us.p50_us,
            p.step_compute_us.p99_us,
            p.missed_ticks,
            p.overruns,
            p.ticks_late_command
        );
    }
    let _ = writeln!(
        md,
        "\nVerdict: {}",
        if v.failures.is_empty() {
            "PASS".to_string()
        } else {
            format!("FAIL: {}", v.failures.join("; "))
        }
    );
    for note in &v.timing_notes {
        let _ = writeln!(md, "Timing note: {note}");
    }
    std::fs::write(out.join("soak_report.md"), &md)?;
    std::fs::write(
        out.join("soak_report.json"),
        serde_json::to_string_pretty(&v)? + "\n",
    )?;
    print!("{md}");

    let x = |i: u64| i as f64 + 1.0;
    let series = |f: &dyn Fn(&WindowReport) -> f64| {
        plant.iter().map(|w| (x(w.index), f(w))).collect::<Vec<_>>()
    };
    let fseries = |f: &dyn Fn(&FloorWindow) -> f64| {
        floor.iter().map(|w| (x(w.index), f(w))).collect::<Vec<_>>()
    };
    let mut rss_lines = Vec::new();
    for r in ["plant", "pilot", "gust"] {
        rss_lines.push((
            format!("{r} RSS"),
            plant
                .iter()
                .filter_map(|w| role(w, r).map(|p| (x(w.index), p.rss_kib as f64 / 1024.0)))
                .collect(),
        ));
    }
    plot::save_time_history(
        &TimeHistory {
            title: format!("Soak: {n} report windows (x axis: window number)"),
            panels: vec![
                Panel {
                    y_label: "Tick lateness p99, us".into(),
                    lines: vec![
                        ("plant".into(), series(&|w| w.tick_lateness_us.p99_us)),
                        (
                            "floor (bare loop)".into(),
                            fseries(&|w| w.sleep_lateness_us.p99_us),
                        ),
                    ],
                },
                Panel {
                    y_label: "Loop latency p50, us".into(),
                    lines: vec![
                        (
                            "plant -> pilot".into(),
                            series(&|w| w.loop_latency_us.p50_us),
                        ),
                        (
                            "floor (ping-pong)".into(),
                            fseries(&|w| w.pingpong_loop_latency_us.p50_us),
                        ),
                    ],
                },
                Panel {
                    y_label: "Resident memory, MiB".into(),
                    lines: rss_lines,
                },
            ],
        },
        &out.join("soak"),
    )?;
    if !v.failures.is_empty() {
        bail!("soak failed: {}", v.failures.join("; "));
    }
    Ok(())
}
