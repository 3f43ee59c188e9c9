//! `rollout soak-report`: the per-window and overall report of a soak, with the plant's
//! timing as ratios to the floor measured beside it, memory growth and loss checks.

use std::fmt::Write as _;
use std::path::Path;

use runtime::timing::{ProcessSample, WindowReport};
use serde::Serialize;

use runtime::jsonl::lines;
use runtime::timing::RunTiming;

use crate::targets::{
    TARGET_COMPUTE_RATIO, TARGET_LATENESS_RATIO, TARGET_LOOP_LATENCY_RATIO, TARGET_PEER_CPU_SHARE,
};
use analysis::figure::{Panel, TimeHistory};

use crate::error::{OpsError, Result};
use crate::probe::FloorWindow;

/// Allowed resident-memory growth of a process from the first window to the last, KiB.
pub const RSS_GROWTH_LIMIT_KIB: u64 = 2048;

/// `a / b`, or NaN when `b` is not positive.
fn ratio(a: f64, b: f64) -> f64 {
    if b > 0.0 { a / b } else { f64::NAN }
}

/// The median of the finite values, or NaN when there are none.
fn median(v: Vec<f64>) -> f64 {
    crate::stats::median(v).unwrap_or(f64::NAN)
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
    /// The whole run's per-tick compute p50, us.
    pub compute_p50_us: f64,
    /// One in-process RK4 step of the scenario's plant, measured by the report, us.
    pub rk4_step_us: f64,
    /// `compute_p50_us / rk4_step_us` (target <= 20).
    pub compute_ratio: f64,
    /// CPU share of the pilot and the gust over the whole run (target < 0.05 each).
    pub peer_cpu_share: [f64; 2],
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

/// The soak's three inputs, as written in its output directory.
struct SoakRun {
    /// The plant's report windows.
    plant: Vec<WindowReport>,
    /// The floor's report windows, measured beside the plant.
    floor: Vec<FloorWindow>,
    /// The whole run's merged timing; `None` when the run did not finish.
    timing: Option<RunTiming>,
}

/// One plant window beside the floor window of the same index, with their ratios.
struct WindowPair<'a> {
    /// The plant's window.
    plant: &'a WindowReport,
    /// The floor's window.
    floor: &'a FloorWindow,
    /// Plant tick-lateness p99 / floor loop-lateness p99.
    lateness_p99_ratio: f64,
    /// Plant loop-latency p50 / floor ping-pong p50.
    loop_latency_p50_ratio: f64,
}

/// What `rollout soak-report` prints, draws and fails on.
pub struct SoakReport {
    /// The verdict (also in `soak_report.json`).
    pub verdict: SoakVerdict,
    /// The report (also in `soak_report.md`).
    pub markdown: String,
    /// `soak.svg/png`: lateness, loop latency and memory per window.
    pub figure: TimeHistory,
}

/// Builds the report from `out`, writes `soak_report.md` and `soak_report.json`, and returns it
/// with the figure to draw (the soak failed when `verdict.failures` is not empty); `scenario` is
/// the soak's, whose plant the report steps in process for the compute ratio's floor.
pub fn report(out: &Path, scenario: &Path, launch_status: i32) -> Result<SoakReport> {
    let run = read_windows(out)?;
    let pairs = pair_with_floor(&run);
    let mut v = verdict(&run, &pairs, launch_status);
    v.rk4_step_us = crate::bench::rk4_step_in_process_us(scenario)?;
    v.compute_ratio = v.compute_p50_us / v.rk4_step_us;
    v.timing_notes = timing_notes(&v);
    let md = markdown(&run, &pairs, &v);
    write_markdown(out, &md)?;
    write_json(out, &v)?;
    Ok(SoakReport {
        figure: figure(&run, pairs.len()),
        verdict: v,
        markdown: md,
    })
}

/// Reads the plant and floor windows and, if the run finished, its timing.
fn read_windows(out: &Path) -> Result<SoakRun> {
    let plant: Vec<WindowReport> = lines(&out.join("windows_plant.jsonl"))?;
    let floor: Vec<FloorWindow> = lines(&out.join("windows_floor.jsonl"))?;
    let timing: Option<RunTiming> = std::fs::read_to_string(out.join("timing.json"))
        .ok()
        .and_then(|t| serde_json::from_str(&t).ok());
    Ok(SoakRun {
        plant,
        floor,
        timing,
    })
}

/// Pairs each plant window with the floor window beside it and takes their ratios.
fn pair_with_floor(run: &SoakRun) -> Vec<WindowPair<'_>> {
    run.plant
        .iter()
        .zip(&run.floor)
        .map(|(p, f)| WindowPair {
            plant: p,
            floor: f,
            lateness_p99_ratio: ratio(p.tick_lateness_us.p99_us, f.sleep_lateness_us.p99_us),
            loop_latency_p50_ratio: ratio(
                p.loop_latency_us.p50_us,
                f.pingpong_loop_latency_us.p50_us,
            ),
        })
        .collect()
}

/// The process of role `r` ("plant", "pilot", "gust") in a window's samples.
fn role<'a>(w: &'a WindowReport, r: &str) -> Option<&'a ProcessSample> {
    w.processes
        .iter()
        .find(|p| p.name.ends_with(&format!("-{r}")))
}

/// The largest resident-memory growth of any process, first window to last, KiB.
fn max_rss_growth(plant: &[WindowReport]) -> i64 {
    let mut growth = 0i64;
    if let (Some(first), Some(last)) = (plant.first(), plant.last()) {
        for p in &last.processes {
            if let Some(q) = first.processes.iter().find(|q| q.name == p.name) {
                growth = growth.max(p.rss_kib as i64 - q.rss_kib as i64);
            }
        }
    }
    growth
}

/// Commands and wind samples lost plus rows dropped over the whole run.
fn lost_samples(timing: Option<&RunTiming>) -> u64 {
    timing.map_or(0, |t| {
        t.plant.commands.lost + t.plant.winds.lost + t.plant.rows_dropped
    })
}

/// The verdict: median ratios, loss and memory growth, failures and timing notes.
fn verdict(run: &SoakRun, pairs: &[WindowPair], launch_status: i32) -> SoakVerdict {
    let n = pairs.len();
    let mut v = SoakVerdict {
        windows: n,
        lateness_p99_ratio: median(pairs.iter().map(|w| w.lateness_p99_ratio).collect()),
        loop_latency_p50_ratio: median(pairs.iter().map(|w| w.loop_latency_p50_ratio).collect()),
        compute_p50_us: run
            .timing
            .as_ref()
            .map_or(f64::NAN, |t| t.plant.step_compute_us.p50_us),
        rk4_step_us: f64::NAN,
        compute_ratio: f64::NAN,
        peer_cpu_share: run.timing.as_ref().map_or([f64::NAN; 2], |t| {
            [&t.pilot, &t.gust].map(|p| p.as_ref().map_or(f64::NAN, |p| p.cpu_share))
        }),
        lost_samples: lost_samples(run.timing.as_ref()),
        max_rss_growth_kib: max_rss_growth(&run.plant),
        launch_status,
        failures: Vec::new(),
        timing_notes: Vec::new(),
    };
    v.failures = failures(&v, run.timing.is_some());
    v.timing_notes = timing_notes(&v);
    v
}

/// What fails the soak: a failed or unfinished run, loss, too few windows, memory growth.
fn failures(v: &SoakVerdict, finished: bool) -> Vec<String> {
    let &SoakVerdict {
        windows: n,
        lost_samples: lost,
        max_rss_growth_kib: growth,
        launch_status,
        ..
    } = v;
    let mut failures = Vec::new();
    if launch_status != 0 {
        failures.push(format!("the run failed (launcher exit {launch_status})"));
    }
    if !finished {
        failures.push("no timing.json: the run did not finish".into());
    }
    if lost > 0 {
        failures.push(format!("{lost} samples lost or dropped"));
    }
    if n < 2 {
        failures.push(format!("only {n} report windows"));
    }
    if growth > RSS_GROWTH_LIMIT_KIB as i64 {
        failures.push(format!("resident memory grew {growth} KiB after the first window (limit {RSS_GROWTH_LIMIT_KIB})"));
    }
    failures
}

/// The timing targets missed, reported but not failed.
fn timing_notes(v: &SoakVerdict) -> Vec<String> {
    let mut notes = Vec::new();
    if v.lateness_p99_ratio.is_nan() || v.lateness_p99_ratio > TARGET_LATENESS_RATIO {
        notes.push(format!(
            "tick lateness p99 is {:.2}x the floor's (target {TARGET_LATENESS_RATIO}x)",
            v.lateness_p99_ratio
        ));
    }
    if v.loop_latency_p50_ratio.is_nan() || v.loop_latency_p50_ratio > TARGET_LOOP_LATENCY_RATIO {
        notes.push(format!(
            "loop latency p50 is {:.2}x the floor's (target {TARGET_LOOP_LATENCY_RATIO}x)",
            v.loop_latency_p50_ratio
        ));
    }
    if v.compute_ratio.is_nan() || v.compute_ratio > TARGET_COMPUTE_RATIO {
        notes.push(format!(
            "per-tick compute p50 is {:.1}x the in-process RK4 step (target {TARGET_COMPUTE_RATIO}x)",
            v.compute_ratio
        ));
    }
    for (who, share) in ["pilot", "gust"].iter().zip(v.peer_cpu_share) {
        if share.is_nan() || share >= TARGET_PEER_CPU_SHARE {
            notes.push(format!(
                "{who} CPU share is {:.1} % (target < {:.0} %)",
                100.0 * share,
                100.0 * TARGET_PEER_CPU_SHARE
            ));
        }
    }
    notes
}

/// The markdown report: window table, overall line, whole run, verdict and notes.
fn markdown(run: &SoakRun, pairs: &[WindowPair], v: &SoakVerdict) -> String {
    let mut md = String::new();
    window_table(&mut md, pairs);
    overall_line(&mut md, v);
    if let Some(t) = &run.timing {
        whole_run_line(&mut md, t);
    }
    verdict_lines(&mut md, v);
    md
}

/// The heading and the per-window table.
fn window_table(md: &mut String, pairs: &[WindowPair]) {
    let _ = writeln!(md, "# Soak report: {} windows\n", pairs.len());
    let _ = writeln!(
        md,
        "| window | plant lateness p50 / p99 / max (us) | floor lateness p50 / p99 (us) | p99 ratio | loop latency p50 / p99 (us) | floor ping-pong p50 (us) | p50 ratio | missed | overruns | late cmds | lost | RSS plant / pilot / gust (KiB) | CPU plant / pilot / gust |"
    );
    let _ = writeln!(md, "|---|---|---|---|---|---|---|---|---|---|---|---|---|");
    for w in pairs {
        window_row(md, w);
    }
}

/// One window's table row.
fn window_row(md: &mut String, w: &WindowPair) {
    let (p, f) = (w.plant, w.floor);
    let rss = |r: &str| role(p, r).map_or("-".into(), |x| x.rss_kib.to_string());
    let cpu = |r: &str| role(p, r).map_or("-".into(), |x| format!("{:.1} %", 100.0 * x.cpu_share));
    let _ = writeln!(
        md,
        "| {} | {:.0} / {:.0} / {:.0} | {:.0} / {:.0} | {:.2} | {:.1} / {:.0} | {:.1} | {:.2} | {} | {} | {} | {} | {} / {} / {} | {} / {} / {} |",
        p.index,
        p.tick_lateness_us.p50_us,
        p.tick_lateness_us.p99_us,
        p.tick_lateness_us.max_us,
        f.sleep_lateness_us.p50_us,
        f.sleep_lateness_us.p99_us,
        w.lateness_p99_ratio,
        p.loop_latency_us.p50_us,
        p.loop_latency_us.p99_us,
        f.pingpong_loop_latency_us.p50_us,
        w.loop_latency_p50_ratio,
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

/// The overall line: median ratios against their targets, loss and memory growth.
fn overall_line(md: &mut String, v: &SoakVerdict) {
    let _ = writeln!(
        md,
        "\nOverall (median of the per-window ratios): tick lateness p99 {:.2}x the bare loop's (target <= {TARGET_LATENESS_RATIO}), loop latency p50 {:.2}x the bare ping-pong's (target <= {TARGET_LOOP_LATENCY_RATIO}); lost or dropped samples {}; largest RSS growth after the first window {} KiB (limit {}).",
        v.lateness_p99_ratio,
        v.loop_latency_p50_ratio,
        v.lost_samples,
        v.max_rss_growth_kib,
        RSS_GROWTH_LIMIT_KIB
    );
    let _ = writeln!(
        md,
        "Per-tick compute p50 {:.1} us = {:.1}x one in-process RK4 step ({:.2} us, measured after the run; target <= {TARGET_COMPUTE_RATIO}); CPU share pilot {:.1} %, gust {:.1} % (target < {:.0} % each).",
        v.compute_p50_us,
        v.compute_ratio,
        v.rk4_step_us,
        100.0 * v.peer_cpu_share[0],
        100.0 * v.peer_cpu_share[1],
        100.0 * TARGET_PEER_CPU_SHARE
    );
}

/// The whole run's plant timing in one line.
fn whole_run_line(md: &mut String, t: &RunTiming) {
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

/// The verdict line and the timing notes.
fn verdict_lines(md: &mut String, v: &SoakVerdict) {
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
}

/// Writes `soak_report.md`.
fn write_markdown(out: &Path, md: &str) -> Result<()> {
    let path = out.join("soak_report.md");
    std::fs::write(&path, md).map_err(|e| OpsError::io(format!("writing {}", path.display()), e))
}

/// Writes `soak_report.json`.
fn write_json(out: &Path, v: &SoakVerdict) -> Result<()> {
    let path = out.join("soak_report.json");
    std::fs::write(&path, serde_json::to_string_pretty(v)? + "\n")
        .map_err(|e| OpsError::io(format!("writing {}", path.display()), e))
}

/// Lateness, loop latency and memory per window (`soak.svg` and `soak.png`).
fn figure(run: &SoakRun, n: usize) -> TimeHistory {
    TimeHistory {
        title: format!("Soak: {n} report windows (x axis: window number)"),
        panels: vec![
            lateness_panel(run),
            loop_latency_panel(run),
            memory_panel(&run.plant),
        ],
    }
}

/// A window's place on the plot's x axis, numbered from 1.
fn window_x(i: u64) -> f64 {
    i as f64 + 1.0
}

/// One value per plant window, against the window number.
fn plant_series(plant: &[WindowReport], f: &dyn Fn(&WindowReport) -> f64) -> Vec<(f64, f64)> {
    plant.iter().map(|w| (window_x(w.index), f(w))).collect()
}

/// One value per floor window, against the window number.
fn floor_series(floor: &[FloorWindow], f: &dyn Fn(&FloorWindow) -> f64) -> Vec<(f64, f64)> {
    floor.iter().map(|w| (window_x(w.index), f(w))).collect()
}

/// The tick-lateness panel, plant against the bare loop.
fn lateness_panel(run: &SoakRun) -> Panel {
    Panel {
        y_label: "Tick lateness p99, us".into(),
        lines: vec![
            (
                "plant".into(),
                plant_series(&run.plant, &|w| w.tick_lateness_us.p99_us),
            ),
            (
                "floor (bare loop)".into(),
                floor_series(&run.floor, &|w| w.sleep_lateness_us.p99_us),
            ),
        ],
    }
}

/// The loop-latency panel, plant -> pilot against the bare ping-pong.
fn loop_latency_panel(run: &SoakRun) -> Panel {
    Panel {
        y_label: "Loop latency p50, us".into(),
        lines: vec![
            (
                "plant -> pilot".into(),
                plant_series(&run.plant, &|w| w.loop_latency_us.p50_us),
            ),
            (
                "floor (ping-pong)".into(),
                floor_series(&run.floor, &|w| w.pingpong_loop_latency_us.p50_us),
            ),
        ],
    }
}

/// The resident-memory panel, one line per process role.
fn memory_panel(plant: &[WindowReport]) -> Panel {
    let mut rss_lines = Vec::new();
    for r in ["plant", "pilot", "gust"] {
        rss_lines.push((
            format!("{r} RSS"),
            plant
                .iter()
                .filter_map(|w| role(w, r).map(|p| (window_x(w.index), p.rss_kib as f64 / 1024.0)))
                .collect(),
        ));
    }
    Panel {
        y_label: "Resident memory, MiB".into(),
        lines: rss_lines,
    }
}
