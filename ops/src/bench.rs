//! `rollout bench-report`: the benchmark tables of `scripts/bench.sh`. For each pass (`plain`:
//! no real-time settings; `rt`: the scenario's `[realtime]` table applied) every figure stands
//! beside its floor measured in the same pass, with the ratio, the target and a verdict.
//!
//! A pass directory holds `floor.json` (the clock probe, unpinned), `floor_cpu0.json` (the
//! probe on CPU 0, with the lockstep chain), `cyclictest.txt` (cyclictest's histogram beside
//! the probe's sleep loop), `lockstep/timing.json` and `realtime/timing.json`. A missing file
//! makes its rows "not measured" instead of failing the report.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};
use runtime::latency::LatencySummary;

use runtime::timing::RunTiming;

use crate::probe::{Floor, rt_summary};
use crate::targets::{
    TARGET_COMPUTE_MARGIN_US, TARGET_COMPUTE_RATIO, TARGET_LATENESS_RATIO, TARGET_LOCKSTEP_RATIO,
    TARGET_LOOP_LATENCY_RATIO, TARGET_PEER_CPU_SHARE, TARGET_PUBLISH_RATIO,
};

/// Plant steps per criterion iteration (`plant/benches/plant_step.rs`).
const STEPS_PER_ITERATION: f64 = 1000.0;

fn read<T: for<'de> serde::Deserialize<'de>>(p: &Path) -> Result<T> {
    let t = std::fs::read_to_string(p).with_context(|| format!("reading {}", p.display()))?;
    serde_json::from_str(&t).with_context(|| format!("parsing {}", p.display()))
}

/// Mean time of one criterion benchmark iteration, ns (from its `estimates.json`).
fn criterion_mean_ns(dir: &Path) -> Result<f64> {
    let v: serde_json::Value = read(&dir.join("new/estimates.json"))?;
    v["mean"]["point_estimate"]
        .as_f64()
        .context("estimates.json has no mean")
}

/// cyclictest's latency histogram (`-h`), summarised as the percentiles of `timing.json`.
#[derive(Debug, Clone, PartialEq)]
pub struct Cyclictest {
    /// The command line, from the `# command:` line `scripts/bench.sh` writes first.
    pub command: Option<String>,
    /// Percentiles, us (1 us buckets; a percentile past the histogram is the maximum).
    pub latency_us: LatencySummary,
    /// Samples beyond the histogram's range.
    pub overflows: u64,
}

/// Parses the output of `cyclictest -q -h N ...`: bucket lines `<us> <count per thread>...`,
/// then `# Total:`, `# Min/Avg/Max Latencies:` and `# Histogram Overflows:` lines (one value
/// per thread). A `# not run: WHY` line (written by `scripts/bench.sh`) is an error naming why.
pub fn parse_cyclictest(text: &str) -> Result<Cyclictest> {
    let mut buckets: Vec<(u64, u64)> = Vec::new();
    let (mut command, mut max, mut avg, mut overflows) = (None, None, None, 0u64);
    let mut totals: Vec<u64> = Vec::new();
    let numbers = |s: &str| -> Vec<u64> {
        s.split_whitespace()
            .filter_map(|w| w.parse::<u64>().ok())
            .collect()
    };
    for line in text.lines().map(str::trim) {
        if let Some(why) = line.strip_prefix("# not run:") {
            bail!("cyclictest did not run: {}", why.trim());
        } else if let Some(c) = line.strip_prefix("# command:") {
            command = Some(c.trim().to_string());
        } else if let Some(v) = line.strip_prefix("# Total:") {
            totals = numbers(v);
        } else if let Some(v) = line.strip_prefix("# Max Latencies:") {
            max = numbers(v).into_iter().max();
        } else if let Some(v) = line.strip_prefix("# Avg Latencies:") {
            avg = Some(numbers(v));
        } else if let Some(v) = line.strip_prefix("# Histogram Overflows:") {
            overflows = numbers(v).iter().sum();
        } else if !line.starts_with('#') {
            let mut f = line.split_whitespace().map(str::parse::<u64>);
            if let (Some(Ok(us)), counts) = (f.next(), f) {
                let n: u64 = counts.map_while(Result::ok).sum();
                buckets.push((us, n));
            }
        }
    }
    let in_hist: u64 = buckets.iter().map(|b| b.1).sum();
    let count = in_hist + overflows;
    if count == 0 {
        bail!("no cyclictest histogram (no samples)");
    }
    buckets.sort_unstable();
    let max_us = max.unwrap_or_else(|| buckets.iter().rev().find(|b| b.1 > 0).map_or(0, |b| b.0));
    let quantile = |q: f64| -> f64 {
        let rank = ((q * count as f64).ceil() as u64).max(1);
        let mut seen = 0u64;
        for &(us, n) in &buckets {
            seen += n;
            if seen >= rank {
                return us as f64;
            }
        }
        max_us as f64
    };
    // The mean: cyclictest's per-thread averages weighted by the threads' totals, else the
    // histogram's own.
    let mean_us = match avg {
        Some(a) if !a.is_empty() && a.len() == totals.len() && totals.iter().sum::<u64>() > 0 => {
            let t: u64 = totals.iter().sum();
            a.iter()
                .zip(&totals)
                .map(|(a, n)| (a * n) as f64)
                .sum::<f64>()
                / t as f64
        }
        Some(a) if a.len() == 1 => a[0] as f64,
        _ => buckets.iter().map(|&(us, n)| (us * n) as f64).sum::<f64>() / in_hist.max(1) as f64,
    };
    Ok(Cyclictest {
        command,
        latency_us: LatencySummary {
            count,
            p50_us: quantile(0.5),
            p99_us: quantile(0.99),
            p999_us: quantile(0.999),
            max_us: max_us as f64,
            mean_us,
        },
        overflows,
    })
}

/// What one pass measured; each part is an error text if it is missing.
struct Pass {
    name: String,
    floor: Result<Floor>,
    floor_cpu0: Result<Floor>,
    cyclictest: Result<Cyclictest>,
    lockstep: Result<RunTiming>,
    realtime: Result<RunTiming>,
}

impl Pass {
    fn load(name: &str, dir: &Path) -> Pass {
        let cyclictest = std::fs::read_to_string(dir.join("cyclictest.txt"))
            .with_context(|| format!("reading {}", dir.join("cyclictest.txt").display()))
            .and_then(|t| parse_cyclictest(&t));
        Pass {
            name: name.to_string(),
            floor: read(&dir.join("floor.json")),
            floor_cpu0: read(&dir.join("floor_cpu0.json")),
            cyclictest,
            lockstep: read(&dir.join("lockstep/timing.json")),
            realtime: read(&dir.join("realtime/timing.json")),
        }
    }
}

/// A target a figure is held to.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Target {
    /// The ratio at most this.
    RatioAtMost(f64),
    /// The ratio at least this.
    RatioAtLeast(f64),
    /// The value below this fraction (shown as a percentage).
    ShareBelow(f64),
    /// The value zero.
    Zero,
}

impl Target {
    fn text(self) -> String {
        match self {
            Target::RatioAtMost(x) => format!("<= {x}x"),
            Target::RatioAtLeast(x) => format!(">= {x}x"),
            Target::ShareBelow(x) => format!("< {} %", 100.0 * x),
            Target::Zero => "0".to_string(),
        }
    }

    /// Whether `v` (the ratio, share or count the target is about) meets it.
    fn met(self, v: f64) -> bool {
        match self {
            Target::RatioAtMost(x) => v <= x,
            Target::RatioAtLeast(x) => v >= x,
            Target::ShareBelow(x) => v < x,
            Target::Zero => v == 0.0,
        }
    }
}

/// One row of a pass's table.
struct Row {
    figure: String,
    measured: String,
    floor: String,
    ratio: String,
    target: String,
    verdict: String,
}

impl Row {
    /// A row judged on `value` (a ratio, share or count; `None`: not measured).
    fn judged(
        figure: &str,
        measured: String,
        floor: String,
        ratio: Option<f64>,
        value: Option<f64>,
        target: Target,
    ) -> Row {
        let verdict = match value.filter(|v| v.is_finite()) {
            Some(v) if target.met(v) => "met",
            Some(_) => "missed",
            None => "not measured",
        };
        Row {
            figure: figure.to_string(),
            measured,
            floor,
            ratio: ratio
                .filter(|r| r.is_finite())
                .map_or("-".into(), |r| format!("{r:.2}")),
            target: target.text(),
            verdict: verdict.to_string(),
        }
    }

    /// A row for a figure that could not be read.
    fn missing(figure: &str, why: &anyhow::Error, target: Target) -> Row {
        Row {
            figure: figure.to_string(),
            measured: format!("not measured ({why:#})"),
            floor: "-".into(),
            ratio: "-".into(),
            target: target.text(),
            verdict: "not measured".into(),
        }
    }
}

/// `a / b`, or `None` if `b` is not a positive number.
/// Batches (of [`RK4_BATCH_STEPS`]) in [`rk4_step_in_process_us`]; the median is kept.
const RK4_BATCHES: usize = 21;
/// RK4 steps per batch.
const RK4_BATCH_STEPS: u32 = 5_000;

/// One RK4 step of the scenario's plant in this process, us: the median of
/// [`RK4_BATCHES`] batches, each from the initial condition (the floor of the per-tick compute).
pub fn rk4_step_in_process_us(scenario: &Path) -> Result<f64> {
    let sc = runtime::scenario::Scenario::load(scenario, &[])?;
    let mut per_step: Vec<f64> = (0..RK4_BATCHES)
        .map(|_| -> Result<f64> {
            let mut plant = plant::dynamics::Plant::new(&sc.aircraft, &sc.initial, &sc.runway)
                .with_context(|| format!("setting up {}", sc.name))?;
            let t0 = std::time::Instant::now();
            for _ in 0..RK4_BATCH_STEPS {
                plant.step(sc.dt_s);
            }
            Ok(t0.elapsed().as_secs_f64() * 1e6 / f64::from(RK4_BATCH_STEPS))
        })
        .collect::<Result<_>>()?;
    per_step.sort_by(f64::total_cmp);
    Ok(per_step[per_step.len() / 2])
}

fn ratio(a: f64, b: f64) -> Option<f64> {
    (b > 0.0 && a.is_finite()).then(|| a / b)
}

/// A figure in us: thousands grouped from 100 up, one decimal below.
fn us(x: f64) -> String {
    if x.abs() >= 100.0 {
        grouped(x.round() as i64)
    } else {
        format!("{x:.1}")
    }
}

/// An integer with thousands separators.
fn grouped(n: i64) -> String {
    let digits = n.unsigned_abs().to_string();
    let mut out = String::new();
    for (i, c) in digits.chars().enumerate() {
        if i > 0 && (digits.len() - i).is_multiple_of(3) {
            out.push(',');
        }
        out.push(c);
    }
    if n < 0 { format!("-{out}") } else { out }
}

/// The in-process RK4 step of the sailplane, us (criterion's mean per step).
fn rk4_step_us(criterion: &Path) -> Result<f64> {
    let ns = criterion_mean_ns(&criterion.join("plant_rk4_steps/sgs_1_34"))?;
    Ok(ns / STEPS_PER_ITERATION / 1e3)
}

/// The judged rows of one pass, in the report's order.
fn pass_rows(p: &Pass, rk4_us: &Result<f64>) -> Vec<Row> {
    let mut rows = vec![
        lateness_row(p),
        loop_latency_row(p),
        publish_row(p),
        compute_row(p, rk4_us),
        compute_floor_row(p),
    ];
    rows.extend(peer_cpu_rows(p));
    rows.push(lost_samples_row(p));
    rows.push(lockstep_row(p));
    rows
}

/// Tick lateness against the bare deadline loop (cyclictest beside it as a reference).
fn lateness_row(p: &Pass) -> Row {
    let fig = "realtime 1 kHz tick lateness p99 (us)";
    let t = Target::RatioAtMost(TARGET_LATENESS_RATIO);
    match (&p.realtime, &p.floor) {
        (Ok(r), Ok(f)) => {
            let (l, s) = (&r.plant.tick_lateness_us, &f.sleep_lateness_us);
            let cyc = match &p.cyclictest {
                Ok(c) => format!(
                    "; cyclictest p50 {} / p99 {}",
                    us(c.latency_us.p50_us),
                    us(c.latency_us.p99_us)
                ),
                Err(_) => "; cyclictest not run".to_string(),
            };
            let q = ratio(l.p99_us, s.p99_us);
            Row::judged(
                fig,
                format!("p50 {} / p99 {}", us(l.p50_us), us(l.p99_us)),
                format!(
                    "bare deadline loop p50 {} / p99 {}{cyc}",
                    us(s.p50_us),
                    us(s.p99_us)
                ),
                q,
                q,
                t,
            )
        }
        (Err(e), _) | (_, Err(e)) => Row::missing(fig, e, t),
    }
}

/// Loop latency against the bare iceoryx2 ping-pong (a Unix socket beside it).
fn loop_latency_row(p: &Pass) -> Row {
    let fig = "realtime 1 kHz loop latency p50 (us)";
    let t = Target::RatioAtMost(TARGET_LOOP_LATENCY_RATIO);
    match (&p.realtime, &p.floor) {
        (Ok(r), Ok(f)) => {
            let (l, pp, ux) = (
                &r.plant.loop_latency_us,
                &f.pingpong_loop_latency_us,
                &f.unix_round_trip_us,
            );
            let q = ratio(l.p50_us, pp.p50_us);
            Row::judged(
                fig,
                format!("p50 {} / p99 {}", us(l.p50_us), us(l.p99_us)),
                format!(
                    "iceoryx2 ping-pong p50 {} / p99 {}; Unix socket round trip p50 {} / p99 {}",
                    us(pp.p50_us),
                    us(pp.p99_us),
                    us(ux.p50_us),
                    us(ux.p99_us)
                ),
                q,
                q,
                t,
            )
        }
        (Err(e), _) | (_, Err(e)) => Row::missing(fig, e, t),
    }
}

/// The publish phase against a bare publish to the same subscribers and listeners.
fn publish_row(p: &Pass) -> Row {
    let fig = "realtime publish phase p50 (us)";
    let t = Target::RatioAtMost(TARGET_PUBLISH_RATIO);
    match (&p.realtime, &p.floor) {
        (Ok(r), Ok(f)) => {
            let (m, b) = (&r.plant.phases_us.publish, &f.publish_floor_us);
            let q = ratio(m.p50_us, b.p50_us);
            Row::judged(
                fig,
                format!("p50 {} / p99 {}", us(m.p50_us), us(m.p99_us)),
                format!(
                    "bare publish to the same subscribers (one listening) p50 {} / p99 {}",
                    us(b.p50_us),
                    us(b.p99_us)
                ),
                q,
                q,
                t,
            )
        }
        (Err(e), _) | (_, Err(e)) => Row::missing(fig, e, t),
    }
}

/// Per-tick cost against the step phase, the bare publish and a margin for the rest.
fn compute_floor_row(p: &Pass) -> Row {
    let fig = "realtime per-tick compute p50 over step + publish floor + 5 us";
    let t = Target::RatioAtMost(1.0);
    match (&p.realtime, &p.floor) {
        (Ok(r), Ok(f)) => {
            let c = &r.plant.step_compute_us;
            let (step, publish) = (r.plant.phases_us.step.p50_us, f.publish_floor_us.p50_us);
            let floor = step + publish + TARGET_COMPUTE_MARGIN_US;
            let q = ratio(c.p50_us, floor);
            Row::judged(
                fig,
                format!("p50 {}", us(c.p50_us)),
                format!(
                    "step phase p50 {} + bare publish p50 {} + {} = {}",
                    us(step),
                    us(publish),
                    us(TARGET_COMPUTE_MARGIN_US),
                    us(floor)
                ),
                q,
                q,
                t,
            )
        }
        (Err(e), _) | (_, Err(e)) => Row::missing(fig, e, t),
    }
}

/// Per-tick cost against one in-process RK4 step.
fn compute_row(p: &Pass, rk4_us: &Result<f64>) -> Row {
    let fig = "realtime per-tick compute p50 (us)";
    let t = Target::RatioAtMost(TARGET_COMPUTE_RATIO);
    match (&p.realtime, rk4_us) {
        (Ok(r), Ok(step)) => {
            let c = &r.plant.step_compute_us;
            let q = ratio(c.p50_us, *step);
            Row::judged(
                fig,
                format!("p50 {} / p99 {}", us(c.p50_us), us(c.p99_us)),
                format!("in-process RK4 step {step:.2} (criterion mean, sgs_1_34)"),
                q,
                q,
                t,
            )
        }
        (Err(e), _) | (_, Err(e)) => Row::missing(fig, e, t),
    }
}

/// The peers' CPU share, pilot then gust.
fn peer_cpu_rows(p: &Pass) -> Vec<Row> {
    type Peer = fn(&RunTiming) -> Option<runtime::timing::PeerTiming>;
    let peers: [(&str, Peer); 2] = [
        ("realtime pilot CPU share", |r| r.pilot.clone()),
        ("realtime gust CPU share", |r| r.gust.clone()),
    ];
    let t = Target::ShareBelow(TARGET_PEER_CPU_SHARE);
    peers
        .into_iter()
        .map(|(name, get)| match &p.realtime {
            Ok(r) => match get(r) {
                Some(peer) => Row::judged(
                    name,
                    format!("{:.1} %", 100.0 * peer.cpu_share),
                    format!("plant {:.1} %", 100.0 * r.plant.cpu_share),
                    None,
                    Some(peer.cpu_share),
                    t,
                ),
                None => Row::missing(name, &anyhow::anyhow!("no report of the process"), t),
            },
            Err(e) => Row::missing(name, e, t),
        })
        .collect()
}

/// Lost samples: commands and winds lost, rows dropped.
fn lost_samples_row(p: &Pass) -> Row {
    let fig = "realtime lost samples (commands + winds lost, rows dropped)";
    match &p.realtime {
        Ok(r) => {
            let pl = &r.plant;
            let n = pl.commands.lost + pl.winds.lost + pl.rows_dropped;
            Row::judged(
                fig,
                format!(
                    "{n} ({} + {}, {})",
                    pl.commands.lost, pl.winds.lost, pl.rows_dropped
                ),
                "-".into(),
                None,
                Some(n as f64),
                Target::Zero,
            )
        }
        Err(e) => Row::missing(fig, e, Target::Zero),
    }
}

/// Lockstep against the lockstep chain on the same CPU.
fn lockstep_row(p: &Pass) -> Row {
    let fig = "lockstep, 3 processes on CPU 0, steps/s";
    let t = Target::RatioAtLeast(TARGET_LOCKSTEP_RATIO);
    let chain = p
        .floor_cpu0
        .as_ref()
        .map_err(|e| anyhow::anyhow!("{e:#}"))
        .and_then(|f| {
            if f.lockstep_chain_rounds_per_s > 0.0 {
                Ok(f)
            } else {
                bail!("floor_cpu0.json has no lockstep chain")
            }
        });
    match (&p.lockstep, &chain) {
        (Ok(l), Ok(f)) => {
            let rate = l.plant.ticks as f64 / l.plant.loop_s.max(1e-9);
            let q = ratio(rate, f.lockstep_chain_rounds_per_s);
            Row::judged(
                fig,
                grouped(rate.round() as i64),
                format!(
                    "lockstep chain {} rounds/s on CPU {} (round trip p50 {} / p99 {})",
                    grouped(f.lockstep_chain_rounds_per_s.round() as i64),
                    f.lockstep_chain_cpu.unwrap_or(0),
                    us(f.lockstep_chain_round_trip_us.p50_us),
                    us(f.lockstep_chain_round_trip_us.p99_us)
                ),
                q,
                q,
                t,
            )
        }
        (Err(e), _) | (_, Err(e)) => Row::missing(fig, e, t),
    }
}

fn table(rows: &[Row]) -> String {
    let mut md = String::from(
        "| figure | measured | floor (same pass) | ratio | target | verdict |\n|---|---|---|---|---|---|\n",
    );
    for r in rows {
        let _ = writeln!(
            md,
            "| {} | {} | {} | {} | {} | {} |",
            r.figure, r.measured, r.floor, r.ratio, r.target, r.verdict
        );
    }
    md
}

/// The notes under a pass's table: the run's phases, cyclictest, what real time was applied.
fn pass_notes(p: &Pass) -> String {
    let mut md = String::new();
    if let Ok(r) = &p.realtime {
        let ph = &r.plant.phases_us;
        let _ = writeln!(
            md,
            "- realtime per-tick cost by phase, p50 (state / publish / receive / record / step): {} / {} / {} / {} / {} us",
            us(ph.state.p50_us),
            us(ph.publish.p50_us),
            us(ph.receive.p50_us),
            us(ph.record.p50_us),
            us(ph.step.p50_us)
        );
    }
    match &p.cyclictest {
        Ok(c) => {
            let l = &c.latency_us;
            let _ = writeln!(
                md,
                "- cyclictest (1 kHz, beside the probe's sleep loop): p50 {} / p99 {} / p99.9 {} / max {} us, {} samples ({} past the histogram){}",
                us(l.p50_us),
                us(l.p99_us),
                us(l.p999_us),
                us(l.max_us),
                grouped(l.count as i64),
                c.overflows,
                c.command
                    .as_ref()
                    .map_or(String::new(), |c| format!("; `{c}`"))
            );
        }
        Err(e) => {
            let _ = writeln!(md, "- cyclictest: {e:#}");
        }
    }
    if let Ok(c) = &p.cyclictest
        && c.command
            .as_deref()
            .is_some_and(|c| c.contains("--policy=other"))
    {
        md += "- cyclictest under SCHED_OTHER keeps the default 50 us timer slack (the probe and the \
               plant set 1 ns), so its wakes sit about 50 us later than the bare loop's\n";
    }
    for (run, t) in [("realtime", &p.realtime), ("lockstep", &p.lockstep)] {
        if let Ok(t) = t {
            let peer = |x: &Option<runtime::timing::PeerTiming>| {
                x.as_ref().map_or("-".to_string(), |x| rt_summary(&x.rt))
            };
            let _ = writeln!(
                md,
                "- real time, {run} run: plant {}; pilot {}; gust {}",
                rt_summary(&t.plant.rt),
                peer(&t.pilot),
                peer(&t.gust)
            );
        }
    }
    if let Ok(f) = &p.floor {
        let s = &f.sleep_lateness_us;
        let _ = writeln!(
            md,
            "- bare deadline loop (the probe): p50 {} / p99 {} / p99.9 {} / max {} us, {} missed ticks",
            us(s.p50_us),
            us(s.p99_us),
            us(s.p999_us),
            us(s.max_us),
            f.sleep_missed_ticks
        );
        let _ = writeln!(md, "- real time, probe: {}", rt_summary(&f.rt));
        for (name, r) in &f.peer_rt {
            let _ = writeln!(md, "- real time, probe's {name}: {}", rt_summary(r));
        }
    }
    if let Ok(f) = &p.floor_cpu0 {
        for (name, r) in f.peer_rt.iter().filter(|(n, _)| n.starts_with("chain")) {
            let _ = writeln!(md, "- real time, probe's {name} (CPU 0): {}", rt_summary(r));
        }
    }
    md
}

/// The in-process rows shared by both passes (criterion runs once).
fn inprocess_table(criterion: &Path) -> String {
    let mut md = String::from("| benchmark | measured | floor | ratio |\n|---|---|---|---|\n");
    for (name, dir) in [
        ("sgs_1_34", "plant_rk4_steps/sgs_1_34"),
        ("weick_tricycle", "plant_rk4_steps/weick_tricycle"),
    ] {
        match criterion_mean_ns(&criterion.join(dir)) {
            Ok(ns) => {
                let steps = STEPS_PER_ITERATION / (ns * 1e-9);
                let _ = writeln!(
                    md,
                    "| in-process plant, {name}, RK4 steps/s | {:.2} M ({:.2} us per step) | JSBSim measured in this run: see below | - |",
                    steps / 1e6,
                    ns / STEPS_PER_ITERATION / 1e3
                );
            }
            Err(e) => {
                let _ = writeln!(
                    md,
                    "| in-process plant, {name}, RK4 steps/s | not measured ({e:#}) | - | - |"
                );
            }
        }
    }
    md
}

/// One JSBSim aircraft's ground roll (`scripts/jsbsim_ground_roll.py`).
#[derive(Debug, Clone, PartialEq, serde::Deserialize)]
struct JsbsimAircraft {
    aircraft: String,
    rollout_speed_kts: f64,
    steps_per_s_median: f64,
    steps_per_s_min: f64,
    steps_per_s_max: f64,
    /// The main gear's weight-on-wheels held through the roll.
    on_gear: bool,
    /// What `gear/unit[0]` is (nose or tail wheel).
    #[serde(default)]
    wow_unit0_is: String,
    #[serde(default)]
    wow_unit0_after_each_repeat: Vec<bool>,
}

/// `OUT/jsbsim.json`, written by `scripts/bench.sh` (`{"not_measured": why}` if it failed).
#[derive(Debug, Clone, PartialEq, serde::Deserialize)]
struct Jsbsim {
    jsbsim_version: String,
    aircraft: Vec<JsbsimAircraft>,
}

/// Reads `jsbsim.json`: a missing file, a `not_measured` note or no aircraft is an error
/// naming why (the rows are then "not measured").
fn read_jsbsim(path: &Path) -> Result<Jsbsim> {
    let v: serde_json::Value = read(path)?;
    if let Some(why) = v.get("not_measured") {
        bail!("{}", why.as_str().unwrap_or("JSBSim step failed"));
    }
    let j: Jsbsim =
        serde_json::from_value(v).with_context(|| format!("parsing {}", path.display()))?;
    if j.aircraft.is_empty() {
        bail!("{} lists no aircraft", path.display());
    }
    Ok(j)
}

/// The plant's criterion steps/s (the mean iteration) for `aircraft` (`plant_rk4_steps/NAME`).
fn plant_steps_per_s(criterion: &Path, aircraft: &str) -> Result<f64> {
    let ns = criterion_mean_ns(&criterion.join("plant_rk4_steps").join(aircraft))?;
    Ok(STEPS_PER_ITERATION / (ns * 1e-9))
}

/// JSBSim's aircraft beside the plant's two, with the ratio plant/JSBSim.
fn jsbsim_table(criterion: &Path, jsbsim: &Result<Jsbsim>) -> String {
    let plants = ["sgs_1_34", "weick_tricycle"];
    let rates: Vec<Result<f64>> = plants
        .iter()
        .map(|p| plant_steps_per_s(criterion, p))
        .collect();
    let mut md = String::from(
        "| JSBSim aircraft (ground roll, dt 1 ms) | JSBSim steps/s, median (min-max of 5) | on its gear (WOW) |",
    );
    for p in plants {
        let _ = write!(md, " plant {p} steps/s (criterion) | ratio plant/JSBSim |");
    }
    md += "\n|---|---|---|---|---|---|---|\n";
    let plant_cells = |jsb: Option<f64>| -> String {
        rates
            .iter()
            .map(|r| match (r, jsb) {
                (Ok(p), Some(j)) => format!(
                    " {} | {} |",
                    grouped(p.round() as i64),
                    ratio(*p, j).map_or("-".into(), |q| format!("{q:.1}x"))
                ),
                (Ok(p), None) => format!(" {} | not measured |", grouped(p.round() as i64)),
                (Err(e), _) => format!(" not measured ({e:#}) | not measured |"),
            })
            .collect()
    };
    match jsbsim {
        Ok(j) => {
            for a in &j.aircraft {
                let wow = if a.on_gear {
                    "main gear: true"
                } else {
                    "main gear: FALSE"
                };
                let unit0 = match a.wow_unit0_after_each_repeat.first() {
                    Some(w) if !a.wow_unit0_is.is_empty() => {
                        format!("; unit[0] ({}): {w}", a.wow_unit0_is)
                    }
                    _ => String::new(),
                };
                let _ = writeln!(
                    md,
                    "| {} at {} kt (JSBSim {}) | {} ({}-{}) | {wow}{unit0} |{}",
                    a.aircraft,
                    a.rollout_speed_kts,
                    j.jsbsim_version,
                    grouped(a.steps_per_s_median.round() as i64),
                    grouped(a.steps_per_s_min.round() as i64),
                    grouped(a.steps_per_s_max.round() as i64),
                    plant_cells(Some(a.steps_per_s_median))
                );
            }
        }
        Err(e) => {
            let _ = writeln!(
                md,
                "| c172x, J3Cub, 737 | not measured ({e:#}) | - |{}",
                plant_cells(None)
            );
        }
    }
    md
}

/// The passes in `out`: `plain/` and `rt/`, or `out` itself as one plain pass (the layout of
/// earlier versions of `scripts/bench.sh`).
fn passes(out: &Path) -> Vec<(String, PathBuf)> {
    let found: Vec<(String, PathBuf)> = [("plain", "plain"), ("rt", "rt")]
        .into_iter()
        .map(|(n, d)| (n.to_string(), out.join(d)))
        .filter(|(_, d)| d.is_dir())
        .collect();
    if found.is_empty() && out.join("floor.json").is_file() {
        return vec![("plain".to_string(), out.to_path_buf())];
    }
    found
}

fn pass_title(name: &str) -> &'static str {
    match name {
        "rt" => "rt pass: the scenario's [realtime] table applied (`--rt try`)",
        _ => "plain pass: no real-time settings",
    }
}

/// Builds the tables from the files `scripts/bench.sh` wrote into `out` (criterion's from
/// `out/criterion` if bench.sh copied them there, else from `criterion`) and
/// writes `out/bench.md`; returns them (the command prints them).
pub fn report(out: &Path, criterion: &Path) -> Result<String> {
    let copied = out.join("criterion");
    let criterion = if copied.is_dir() { &copied } else { criterion };
    let list = passes(out);
    if list.is_empty() {
        bail!(
            "{} holds no bench pass (plain/ or rt/ with floor.json): run scripts/bench.sh",
            out.display()
        );
    }
    let rk4 = rk4_step_us(criterion);
    let mut md = String::from("# Benchmarks\n\n");
    if let Ok(m) = std::fs::read_to_string(out.join("machine.txt")) {
        let _ = writeln!(md, "{}\n", m.trim());
    }
    md += "## In process (criterion, shared by both passes)\n\n";
    md += &inprocess_table(criterion);
    md += "\n## JSBSim beside the plant (same run)\n\n";
    md += &jsbsim_table(criterion, &read_jsbsim(&out.join("jsbsim.json")));
    md += "\nJSBSim: `scripts/jsbsim_ground_roll.py` (Python bindings; only the `fdm.run()` loop \
           timed, 10,000 steps after a 1,000-step warm-up, 5 repeats; outputs and inputs off). \
           Plant: criterion's mean over 1,000 RK4 steps per iteration.\n";
    for (name, dir) in list {
        let p = Pass::load(&name, &dir);
        let _ = writeln!(md, "\n## {}\n", pass_title(&p.name));
        md += &table(&pass_rows(&p, &rk4));
        md.push('\n');
        md += &pass_notes(&p);
    }
    std::fs::write(out.join("bench.md"), &md)
        .with_context(|| format!("writing {}", out.join("bench.md").display()))?;
    Ok(md)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn histogram(buckets: &[(u64, u64)], overflows: u64, max: u64) -> String {
        let mut t = String::from("# command: cyclictest -q -i 1000\n# Histogram\n");
        for (us, n) in buckets {
            t += &format!("{us:06} {n:06}\n");
        }
        let total: u64 = buckets.iter().map(|b| b.1).sum::<u64>() + overflows;
        t += &format!(
            "# Total: {total:09}\n# Min Latencies: 00001\n# Avg Latencies: 00004\n# Max Latencies: {max:05}\n# Histogram Overflows: {overflows:05}\n# Histogram Overflow at cycle number:\n# Thread 0:\n"
        );
        t
    }

    #[test]
    fn cyclictest_histogram_gives_nearest_rank_percentiles() {
        // 1000 samples: 500 at 3 us, 490 at 5 us, 9 at 40 us, 1 at 900 us.
        let text = histogram(&[(0, 0), (3, 500), (5, 490), (40, 9), (900, 1)], 0, 900);
        let c = parse_cyclictest(&text).unwrap();
        assert_eq!(c.command.as_deref(), Some("cyclictest -q -i 1000"));
        let l = c.latency_us;
        assert_eq!(l.count, 1000);
        assert_eq!(l.p50_us, 3.0);
        assert_eq!(l.p99_us, 5.0);
        assert_eq!(l.p999_us, 40.0);
        assert_eq!(l.max_us, 900.0);
        assert_eq!(l.mean_us, 4.0);
        assert_eq!(c.overflows, 0);
    }

    #[test]
    fn cyclictest_overflows_count_and_fall_back_to_the_maximum() {
        // 100 samples in the histogram, 2 past it (max 25 ms): p99 is past the histogram.
        let text = histogram(&[(10, 98)], 2, 25_000);
        let c = parse_cyclictest(&text).unwrap();
        assert_eq!(c.latency_us.count, 100);
        assert_eq!(c.overflows, 2);
        assert_eq!(c.latency_us.p50_us, 10.0);
        assert_eq!(c.latency_us.p99_us, 25_000.0);
    }

    #[test]
    fn cyclictest_threads_are_summed() {
        let text = "000002 000010 000030\n000004 000010 000000\n# Total: 000000020 000000030\n# Max Latencies: 00004 00002\n";
        let c = parse_cyclictest(text).unwrap();
        assert_eq!(c.latency_us.count, 50);
        assert_eq!(c.latency_us.p50_us, 2.0);
        assert_eq!(c.latency_us.p99_us, 4.0);
        assert_eq!(c.latency_us.max_us, 4.0);
    }

    #[test]
    fn a_skipped_cyclictest_says_why() {
        let e = parse_cyclictest("# not run: rt-tests could not be installed\n").unwrap_err();
        assert!(format!("{e}").contains("could not be installed"));
        assert!(parse_cyclictest("").is_err());
    }

    #[test]
    fn targets_and_numbers() {
        assert!(Target::RatioAtMost(1.2).met(1.2));
        assert!(!Target::RatioAtMost(1.2).met(1.21));
        assert!(Target::RatioAtLeast(0.8).met(0.8));
        assert!(!Target::ShareBelow(0.05).met(0.05));
        assert!(Target::Zero.met(0.0));
        assert_eq!(Target::ShareBelow(0.05).text(), "< 5 %");
        assert_eq!(grouped(1_234_567), "1,234,567");
        assert_eq!(grouped(-999), "-999");
        assert_eq!(us(1858.4), "1,858");
        assert_eq!(us(21.84), "21.8");
        assert_eq!(ratio(1.0, 0.0), None);
    }

    #[test]
    fn jsbsim_json_is_read_and_a_missing_one_is_not_measured() {
        let dir = std::env::temp_dir().join(format!("rollout-bench-jsb-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let crit = dir.join("criterion");
        let sgs = crit.join("plant_rk4_steps/sgs_1_34/new");
        std::fs::create_dir_all(&sgs).unwrap();
        // 1000 steps in 1 ms: 1 M steps/s.
        std::fs::write(
            sgs.join("estimates.json"),
            r#"{"mean":{"point_estimate":1000000.0}}"#,
        )
        .unwrap();
        let path = dir.join("jsbsim.json");
        let missing = read_jsbsim(&path);
        assert!(missing.is_err());
        let t = jsbsim_table(&crit, &missing);
        assert!(t.contains("| c172x, J3Cub, 737 | not measured ("), "{t}");
        assert!(t.contains("1,000,000 | not measured |"), "{t}");
        std::fs::write(
            &path,
            r#"{"not_measured": "pip install jsbsim==1.3.3 failed"}"#,
        )
        .unwrap();
        let e = read_jsbsim(&path).unwrap_err();
        assert!(format!("{e:#}").contains("pip install"));
        std::fs::write(
            &path,
            r#"{"jsbsim_version": "1.3.3", "dt_s": 0.001, "aircraft": [{"aircraft": "c172x",
            "rollout_speed_kts": 50.0, "steps_per_s_median": 40000.0, "steps_per_s_min": 39000.0,
            "steps_per_s_max": 41000.0, "steps_per_s": [40000.0], "on_gear": true,
            "wow_unit0_is": "nose wheel", "wow_unit0_after_each_repeat": [true]}]}"#,
        )
        .unwrap();
        let j = read_jsbsim(&path).unwrap();
        assert_eq!(j.jsbsim_version, "1.3.3");
        assert_eq!(j.aircraft[0].steps_per_s_median, 40000.0);
        assert!(j.aircraft[0].on_gear);
        let t = jsbsim_table(&crit, &Ok(j));
        assert!(t.contains("| c172x at 50 kt (JSBSim 1.3.3) | 40,000 (39,000-41,000) | main gear: true; unit[0] (nose wheel): true | 1,000,000 | 25.0x |"), "{t}");
        // The tricycle's criterion file is missing: its columns are not measured.
        assert!(t.contains("not measured (reading"), "{t}");
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn a_pass_with_nothing_measured_reports_every_row_as_not_measured() {
        let dir = std::env::temp_dir().join(format!("rollout-bench-empty-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let p = Pass::load("plain", &dir);
        let rows = pass_rows(&p, &Err(anyhow::anyhow!("no criterion")));
        assert_eq!(rows.len(), 9);
        assert!(rows.iter().all(|r| r.verdict == "not measured"));
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
