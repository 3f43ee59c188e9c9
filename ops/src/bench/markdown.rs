//! The Markdown of bench.md: the in-process and JSBSim tables, each pass's table of rows and
//! the notes under it.

use std::fmt::Write as _;
use std::path::Path;

use super::STEPS_PER_ITERATION;
use super::parse::{Jsbsim, SweepRun, criterion_mean_ns, plant_steps_per_s};
use super::rows::{Pass, Row, ratio};
use crate::error::{Result, chain};
use crate::probe::rt_summary;

/// A figure in us: thousands grouped from 100 up, one decimal below.
pub(crate) fn us(x: f64) -> String {
    if x.abs() >= 100.0 {
        grouped(x.round() as i64)
    } else {
        format!("{x:.1}")
    }
}

/// An integer with thousands separators.
pub(crate) fn grouped(n: i64) -> String {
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

/// A pass's table of rows.
pub fn table(rows: &[Row]) -> String {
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
pub fn pass_notes(p: &Pass) -> String {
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
            let _ = writeln!(md, "- cyclictest: {}", chain(e));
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
pub fn inprocess_table(criterion: &Path) -> String {
    let mut md = String::from("| benchmark | measured | floor | ratio |\n|---|---|---|---|\n");
    for (name, dir) in [
        ("sgs_1_34", "plant_rk4_steps/sgs_1_34"),
        ("weick_tricycle", "plant_rk4_steps/weick_tricycle"),
        ("sgs_1_34, batched", "plant_rk4_steps/sgs_1_34_batched"),
        (
            "weick_tricycle, batched",
            "plant_rk4_steps/weick_tricycle_batched",
        ),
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
                    "| in-process plant, {name}, RK4 steps/s | not measured ({}) | - | - |",
                    chain(&e)
                );
            }
        }
    }
    md
}

/// The sweeps on the scalar and the batched plant side by side: runs per second per core, the
/// ratio against the 2x target, the scaling to every core and the peak RSS with the memory of
/// each run in flight.
pub(crate) fn sweep_table(sweeps: &Result<Vec<SweepRun>>) -> String {
    let runs = match sweeps {
        Ok(r) => r,
        Err(e) => return format!("not measured ({})\n", chain(e)),
    };
    let rate = |r: &SweepRun| r.runs as f64 / r.seconds.max(1e-9);
    let of = |job: &str, plant: &str, threads: u32| -> Vec<&SweepRun> {
        runs.iter()
            .filter(|r| r.job == job && r.plant == plant && r.threads == threads)
            .collect()
    };
    // The median rate over the rounds.
    let median_rate = |job: &str, plant: &str, threads: u32| {
        crate::stats::median(of(job, plant, threads).into_iter().map(rate).collect())
    };
    // Each round's batched rate over its scalar one (the two ran one after the other).
    let pair_ratios = |job: &str, threads: u32| -> Vec<f64> {
        of(job, "batched", threads)
            .into_iter()
            .filter_map(|b| {
                let s = of(job, "scalar", threads)
                    .into_iter()
                    .find(|s| s.round == b.round)?;
                Some(rate(b) / rate(s))
            })
            .collect()
    };
    let peak = |job: &str, plant: &str, threads: u32| {
        of(job, plant, threads).iter().map(|r| r.peak_rss_kib).max()
    };
    let mut md = String::from(
        "Each sweep ran in pairs, the scalar plant then the batched one: the rates are medians over the pairs, the ratio the median of the pairs' ratios (their min-max of the number of pairs).\n\n| sweep | threads | scalar runs/s | batched runs/s (lanes) | batched/scalar | target | peak RSS scalar / batched |\n|---|---|---|---|---|---|---|\n",
    );
    let all = runs.iter().map(|r| r.threads).max().unwrap_or(1);
    for job in ["grid", "monte_carlo"] {
        let name = match job {
            "grid" => "README grid (81 runs)",
            _ => "Monte Carlo (1,000 runs)",
        };
        let threads: &[u32] = if all == 1 { &[1] } else { &[1, all] };
        for &t in threads {
            let ratios = pair_ratios(job, t);
            let (Some(s), Some(b), Some(q)) = (
                median_rate(job, "scalar", t),
                median_rate(job, "batched", t),
                crate::stats::median(ratios.clone()),
            ) else {
                let _ = writeln!(
                    md,
                    "| {name} | {t} | not measured | not measured | - | - | - |"
                );
                continue;
            };
            let lo = ratios.iter().copied().fold(f64::INFINITY, f64::min);
            let hi = ratios.iter().copied().fold(0.0, f64::max);
            let target = if t == 1 {
                format!("2x: {}", if q >= 2.0 { "met" } else { "missed" })
            } else {
                "-".into()
            };
            let lanes = of(job, "batched", t).first().map_or(1, |r| r.lanes);
            let _ = writeln!(
                md,
                "| {name} | {t} | {s:.1} | {b:.1} ({lanes}) | {q:.2}x ({lo:.2}-{hi:.2} of {}) | {target} | {} / {} KiB |",
                ratios.len(),
                grouped(peak(job, "scalar", t).unwrap_or(0) as i64),
                grouped(peak(job, "batched", t).unwrap_or(0) as i64)
            );
        }
    }
    let scaling = |plant: &str| -> String {
        ["grid", "monte_carlo"]
            .iter()
            .filter_map(|job| {
                let one = median_rate(job, plant, 1)?;
                let many = median_rate(job, plant, all)?;
                Some(format!("{job} {:.2}x", many / one))
            })
            .collect::<Vec<_>>()
            .join(", ")
    };
    let _ = writeln!(
        md,
        "\nScaling from 1 thread to {all}: scalar {}; batched {}.",
        scaling("scalar"),
        scaling("batched")
    );
    if let (Some(s), Some(b), Some(lanes)) = (
        peak("monte_carlo", "scalar", 1),
        peak("monte_carlo", "batched", 1),
        of("monte_carlo", "batched", 1).first().map(|r| r.lanes),
    ) {
        let in_flight = (runtime::batched::IN_FLIGHT_PER_LANE * lanes.max(1) as usize) as i64;
        let _ = writeln!(
            md,
            "Memory per run in flight (one thread, Monte Carlo: the batched sweep keeps {in_flight} runs in flight, {} per lane, the scalar one 1): {} KiB.",
            runtime::batched::IN_FLIGHT_PER_LANE,
            grouped((b as i64 - s as i64) / (in_flight - 1).max(1))
        );
    }
    md
}

/// JSBSim's aircraft beside the plant's two, with the ratio plant/JSBSim.
pub(crate) fn jsbsim_table(criterion: &Path, jsbsim: &Result<Jsbsim>) -> String {
    let plants = [
        "sgs_1_34",
        "weick_tricycle",
        "sgs_1_34_batched",
        "weick_tricycle_batched",
    ];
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
    md += "\n|---|---|---|";
    md += &"---|---|".repeat(plants.len());
    md.push('\n');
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
                (Err(e), _) => format!(" not measured ({}) | not measured |", chain(e)),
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
                "| c172x, J3Cub, 737 | not measured ({}) | - |{}",
                chain(e),
                plant_cells(None)
            );
        }
    }
    md
}

/// The real-time run without and with the viewer attached (`--view`: Foxglove server, FlightGear
/// packets), run one after the other in the pass: the plant's tick lateness and compute side by
/// side with their ratio, its missed deadlines and lost answers, and the viewer's own counts.
pub fn view_table(p: &Pass) -> String {
    let (Ok(plain), Ok(viewed)) = (&p.realtime, &p.realtime_view) else {
        let why = match (&p.realtime, &p.realtime_view) {
            (Err(e), _) | (_, Err(e)) => chain(e),
            _ => String::new(),
        };
        return format!("not measured: {why}\n");
    };
    let mut md = String::from(
        "| plant, real time | without the viewer | with the viewer | ratio | target | verdict |\n|---|---|---|---|---|---|\n",
    );
    let (a, b) = (&plain.plant, &viewed.plant);
    let lat = |name: &str, x: f64, y: f64, target: Option<f64>| {
        let r = ratio(y, x);
        let (t, v) = match (target, r) {
            (Some(t), Some(r)) => (format!("<= {t}x"), if r <= t { "met" } else { "missed" }),
            (Some(t), None) => (format!("<= {t}x"), "not measured"),
            _ => ("-".to_string(), "-"),
        };
        let r = r.map_or("-".to_string(), |r| format!("{r:.2}x"));
        format!(
            "| {name} | {} us | {} us | {r} | {t} | {v} |\n",
            us(x),
            us(y)
        )
    };
    for (name, x, y, target) in [
        (
            "tick lateness p50",
            a.tick_lateness_us.p50_us,
            b.tick_lateness_us.p50_us,
            None,
        ),
        (
            "tick lateness p99",
            a.tick_lateness_us.p99_us,
            b.tick_lateness_us.p99_us,
            Some(1.2),
        ),
        (
            "tick lateness p99.9",
            a.tick_lateness_us.p999_us,
            b.tick_lateness_us.p999_us,
            None,
        ),
        (
            "tick lateness max",
            a.tick_lateness_us.max_us,
            b.tick_lateness_us.max_us,
            None,
        ),
        (
            "per-tick compute p50",
            a.step_compute_us.p50_us,
            b.step_compute_us.p50_us,
            None,
        ),
        (
            "per-tick compute p99",
            a.step_compute_us.p99_us,
            b.step_compute_us.p99_us,
            Some(1.2),
        ),
        (
            "publish p50",
            a.phases_us.publish.p50_us,
            b.phases_us.publish.p50_us,
            Some(1.2),
        ),
    ] {
        md += &lat(name, x, y, target);
    }
    // Missed ticks and overruns are shown, not judged: one stall of this VM's host misses
    // dozens of ticks in either run. Lost answers are judged: none, with the viewer too.
    let count = |name: &str, x: u64, y: u64, judged: bool| {
        let (t, v) = if judged {
            ("0", if y == 0 { "met" } else { "missed" })
        } else {
            ("-", "-")
        };
        format!(
            "| {name} | {} | {} | - | {t} | {v} |\n",
            grouped(x as i64),
            grouped(y as i64)
        )
    };
    for (name, x, y, judged) in [
        (
            "missed deadlines (missed ticks)",
            a.missed_ticks,
            b.missed_ticks,
            false,
        ),
        ("overruns", a.overruns, b.overruns, false),
        ("lost commands", a.commands.lost, b.commands.lost, true),
        ("lost wind samples", a.winds.lost, b.winds.lost, true),
    ] {
        md += &count(name, x, y, judged);
    }
    match &p.view {
        Ok(v) => {
            let n = |k: &str| v[k].as_u64().map_or("-".to_string(), |x| grouped(x as i64));
            let _ = writeln!(
                md,
                "\nThe viewer (`OUT/realtime_view/view.json`): {} states received of {} ticks, {} lost (its buffer full), {} sent to Foxglove, {} FlightGear packets sent, {} refused.",
                n("states_received"),
                grouped(b.ticks as i64),
                n("states_lost"),
                n("foxglove_states_sent"),
                n("flightgear_packets_sent"),
                n("flightgear_send_errors"),
            );
        }
        Err(e) => {
            let _ = writeln!(md, "\nThe viewer's view.json: not read: {}", chain(e));
        }
    }
    match &p.view_client {
        Ok(v) => {
            let topic = |t: &str| {
                let n = v[t]["messages"].as_u64().unwrap_or(0);
                let kib = v[t]["bytes"].as_u64().unwrap_or(0) as f64 / 1024.0;
                format!("{} {t} ({kib:.0} KiB)", grouped(n as i64))
            };
            let _ = writeln!(
                md,
                "A Foxglove client subscribed to every channel throughout (`view/examples/foxglove_sink.rs`) received {}, {}, {} and {}.",
                topic("/plant/state"),
                topic("/scene"),
                topic("/tf"),
                topic("/pilot/command"),
            );
        }
        Err(e) => {
            let _ = writeln!(md, "The Foxglove client's counts: not read: {}", chain(e));
        }
    }
    md
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::bench::parse::read_jsbsim;

    #[test]
    fn numbers_are_grouped_and_rounded() {
        assert_eq!(grouped(1_234_567), "1,234,567");
        assert_eq!(grouped(-999), "-999");
        assert_eq!(us(1858.4), "1,858");
        assert_eq!(us(21.84), "21.8");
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
        assert!(chain(&e).contains("pip install"));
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
    fn the_sweep_table_sets_the_plants_side_by_side_and_judges_the_ratio() {
        let run = |job: &str, plant: &str, threads: u32, seconds: f64, rss: u64| SweepRun {
            job: job.into(),
            plant: plant.into(),
            threads,
            runs: 100,
            seconds,
            lanes: if plant == "batched" { 8 } else { 1 },
            peak_rss_kib: rss,
            round: 0,
        };
        let round = |r: u32, run: SweepRun| SweepRun { round: r, ..run };
        let runs = vec![
            run("grid", "scalar", 1, 10.0, 9_000),
            run("grid", "batched", 1, 4.0, 12_100),
            run("grid", "scalar", 2, 5.0, 9_000),
            run("grid", "batched", 2, 2.5, 15_000),
            run("monte_carlo", "scalar", 1, 10.0, 9_000),
            run("monte_carlo", "batched", 1, 8.0, 12_100),
            // Two more rounds of the grid on one thread, on a slower then a faster host:
            // the pair ratios are 2.5, 2.0 and 3.0, their median 2.5; the rates' medians
            // are 10 and 25 runs/s.
            round(1, run("grid", "scalar", 1, 20.0, 9_100)),
            round(1, run("grid", "batched", 1, 10.0, 12_000)),
            round(2, run("grid", "scalar", 1, 5.0, 9_000)),
            round(2, run("grid", "batched", 1, 5.0 / 3.0, 12_000)),
        ];
        let md = sweep_table(&Ok(runs));
        assert!(md.starts_with("Each sweep ran in pairs"), "{md}");
        assert!(
            md.contains(
                "| README grid (81 runs) | 1 | 10.0 | 25.0 (8) | 2.50x (2.00-3.00 of 3) | 2x: met | 9,100 / 12,100 KiB |"
            ),
            "{md}"
        );
        assert!(
            md.contains(
                "| Monte Carlo (1,000 runs) | 1 | 10.0 | 12.5 (8) | 1.25x (1.25-1.25 of 1) | 2x: missed |"
            ),
            "{md}"
        );
        assert!(
            md.contains("| Monte Carlo (1,000 runs) | 2 | not measured |"),
            "{md}"
        );
        assert!(md.contains("scalar grid 2.00x; batched grid 1.60x"), "{md}");
        // (12,100 - 9,000) / (32 - 1) KiB
        assert!(md.contains("one thread, Monte Carlo"), "{md}");
        assert!(md.contains(": 100 KiB."), "{md}");
        let missing = sweep_table(&Err(crate::error::OpsError::Data("no sweep.json".into())));
        assert!(
            missing.starts_with("not measured (no sweep.json)"),
            "{missing}"
        );
    }

    #[test]
    fn the_viewer_s_table_is_not_measured_without_its_run() {
        let dir = std::env::temp_dir().join(format!("rollout-bench-view-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let p = Pass::load("rt", &dir);
        let t = view_table(&p);
        assert!(t.starts_with("not measured: "), "{t}");
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
