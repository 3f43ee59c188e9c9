//! `rollout chaos-report`: the injection log joined with the run's `timing.json` (the plant's
//! episodes, all on `CLOCK_MONOTONIC`) and `timeseries.csv`, and the verdict: no crash, no
//! loss, every injected fault detected and recovered.

use std::fmt::Write as _;
use std::path::Path;

use analysis::figure::{Panel, TimeHistory};
use runtime::episodes::{Episodes, Outage, Peer, ProcessAccount, Stall};
use runtime::latency::{LatencyStats, LatencySummary};
use runtime::scenario::Scenario;
use runtime::timing::RunTiming;
use serde::Serialize;

use super::{ChaosKind, Injection};
use crate::error::{OpsError, Result};

/// How one injected fault was seen by the plant.
#[derive(Debug, Clone, Serialize)]
pub struct Outcome {
    /// The injection.
    pub injection: Injection,
    /// Whether the plant noticed it.
    pub detected: bool,
    /// Whether the system came back (a fresh answer from the peer, or, for a plant stop, a
    /// fresh command answering a state published after the stall).
    pub recovered: bool,
    /// From the fault (for a plant stop: from its resume, before which the plant cannot run)
    /// to the plant noticing it, ms.
    pub detection_ms: Option<f64>,
    /// From the fault (a plant stop: from its resume) to the first fresh answer, ms.
    pub recovery_ms: Option<f64>,
    /// Ticks flown by the fallback (pilot), on held wind (gust), or skipped (plant).
    pub fault_ticks: u64,
}

/// The counts and times of one kind of fault.
#[derive(Debug, Clone, Serialize)]
pub struct KindSummary {
    /// The kind.
    pub kind: ChaosKind,
    /// Faults injected.
    pub injected: u64,
    /// Of those, noticed by the plant.
    pub detected: u64,
    /// Of those, recovered from.
    pub recovered: u64,
    /// Detection time percentiles (in us, as `timing.json`).
    pub detection_us: LatencySummary,
    /// Recovery time percentiles, us.
    pub recovery_us: LatencySummary,
    /// Ticks on the fallback (pilot), on held wind (gust), or skipped (plant), summed.
    pub fault_ticks: u64,
}

/// The chaos soak's verdict.
#[derive(Debug, Clone, Serialize)]
pub struct ChaosVerdict {
    /// Per kind of fault.
    pub kinds: Vec<KindSummary>,
    /// Every fault.
    pub outcomes: Vec<Outcome>,
    /// Ticks the plant stepped / ticks the scenario asks for.
    pub ticks: [u64; 2],
    /// Rows in `timeseries.csv`, and the rows its tick sequence is missing.
    pub rows: [u64; 2],
    /// Rows the recorder dropped.
    pub rows_dropped: u64,
    /// Pilot and gust processes the plant heard from.
    pub processes: Vec<ProcessAccount>,
    /// Peer restarts by the launcher.
    pub restarts: usize,
    /// Stalls of the plant's clock no injected plant stop explains (the host's), and the
    /// longest of them, us.
    pub host_stalls: (usize, f64),
    /// The launcher's exit status.
    pub launch_status: i32,
    /// What fails the soak.
    pub failures: Vec<String>,
}

/// The first outage of `peer` detected in `[from, to)`.
fn outage_in(e: &Episodes, peer: Peer, from: u64, to: u64) -> Option<&Outage> {
    e.outages.iter().find(|o| {
        let seen = o.dead_ns.map_or(o.detected_ns, |d| d.min(o.detected_ns));
        o.peer == peer && seen >= from && seen < to
    })
}

/// The first stall of the plant's clock in `[from, to)`.
fn stall_in(e: &Episodes, from: u64, to: u64) -> Option<&Stall> {
    e.stalls.iter().find(|s| s.ns >= from && s.ns < to)
}

fn ms(from: u64, to: u64) -> f64 {
    to.saturating_sub(from) as f64 * 1e-6
}

/// Joins one injection with what the plant recorded before the next one (`next_ns`).
fn outcome(inj: &Injection, e: &Episodes, next_ns: u64) -> Outcome {
    let mut o = Outcome {
        injection: inj.clone(),
        detected: false,
        recovered: false,
        detection_ms: None,
        recovery_ms: None,
        fault_ticks: 0,
    };
    if !inj.injected {
        return o;
    }
    match inj.kind {
        ChaosKind::PilotKill | ChaosKind::PilotStop | ChaosKind::GustStop => {
            let peer = if inj.kind == ChaosKind::GustStop {
                Peer::Gust
            } else {
                Peer::Pilot
            };
            let Some(out) = outage_in(e, peer, inj.start_ns, next_ns) else {
                return o;
            };
            let seen = out
                .dead_ns
                .map_or(out.detected_ns, |d| d.min(out.detected_ns));
            o.detected = true;
            o.detection_ms = Some(ms(inj.start_ns, seen));
            // A killed pilot recovers only through another process; a stopped one is itself.
            let same = out.process_after == out.process_before;
            let back = out
                .recovered_ns
                .filter(|_| same != (inj.kind == ChaosKind::PilotKill));
            if let (Some(r), Some(rt)) = (back, out.recovered_tick) {
                o.recovered = true;
                o.recovery_ms = Some(ms(inj.start_ns, r));
                o.fault_ticks = rt - out.detected_tick;
            }
        }
        ChaosKind::PlantStop => {
            let Some(s) = stall_in(e, inj.end_ns, next_ns) else {
                return o;
            };
            o.detected = true;
            o.detection_ms = Some(ms(inj.end_ns, s.ns));
            o.fault_ticks = s.skipped_ticks;
            if let Some(f) = s.fresh_command_ns {
                o.recovered = true;
                o.recovery_ms = Some(ms(inj.end_ns, f));
            }
        }
    }
    o
}

fn summary_of(kind: ChaosKind, outcomes: &[Outcome]) -> KindSummary {
    let mine: Vec<&Outcome> = outcomes
        .iter()
        .filter(|o| o.injection.kind == kind && o.injection.injected)
        .collect();
    let stats = |f: &dyn Fn(&Outcome) -> Option<f64>| {
        let mut s = LatencyStats::new();
        mine.iter()
            .filter_map(|o| f(o))
            .for_each(|v| s.record_ns((v * 1e6) as u64));
        s.summary()
    };
    KindSummary {
        kind,
        injected: mine.len() as u64,
        detected: mine.iter().filter(|o| o.detected).count() as u64,
        recovered: mine.iter().filter(|o| o.recovered).count() as u64,
        detection_us: stats(&|o| o.detection_ms),
        recovery_us: stats(&|o| o.recovery_ms),
        fault_ticks: mine.iter().map(|o| o.fault_ticks).sum(),
    }
}

/// The recorded ticks of `timeseries.csv` and how many rows its sequence misses: rows every
/// `every` ticks from 0, none repeated or skipped.
fn row_gaps(csv: &Path, every: u64) -> Result<(u64, u64)> {
    let text = std::fs::read_to_string(csv)
        .map_err(|e| OpsError::io(format!("reading {}", csv.display()), e))?;
    let mut lines = text.lines();
    let head: Vec<&str> = lines.next().unwrap_or_default().split(',').collect();
    let col = head
        .iter()
        .position(|h| *h == "tick")
        .ok_or_else(|| OpsError::Data(format!("{}: no tick column", csv.display())))?;
    let (mut rows, mut missing, mut expect) = (0u64, 0u64, 0u64);
    for l in lines {
        let tick: u64 = l
            .split(',')
            .nth(col)
            .and_then(|t| t.parse().ok())
            .ok_or_else(|| OpsError::Data(format!("{}: bad tick in {l}", csv.display())))?;
        rows += 1;
        if tick != expect {
            // A gap counts the rows it skips; a repeat or a step back counts one.
            missing += if tick > expect {
                (tick - expect) / every
            } else {
                1
            };
        }
        expect = tick + every;
    }
    Ok((rows, missing))
}

/// The failures: crash, loss of a row or a command, an injection that failed, a fault
/// undetected or not recovered from.
fn failures(v: &ChaosVerdict, t: Option<&RunTiming>) -> Vec<String> {
    let mut f = Vec::new();
    if v.launch_status != 0 {
        f.push(format!("the launcher exited with {}", v.launch_status));
    }
    let Some(t) = t else {
        f.push("no timing.json: the run did not finish".into());
        return f;
    };
    if v.ticks[0] != v.ticks[1] {
        f.push(format!(
            "the plant stepped {} of {} ticks",
            v.ticks[0], v.ticks[1]
        ));
    }
    if v.rows[1] > 0 || v.rows_dropped > 0 {
        f.push(format!(
            "timeseries.csv misses {} rows ({} dropped by the recorder)",
            v.rows[1], v.rows_dropped
        ));
    }
    if t.plant.episodes.dropped > 0 {
        f.push(format!(
            "{} episodes not kept (list full)",
            t.plant.episodes.dropped
        ));
    }
    for a in &v.processes {
        let s = &a.seq;
        if s.lost + s.duplicates + s.stale > 0 || s.highest.map(|h| h + 1) != Some(s.received) {
            f.push(format!(
                "{:?} process {}: received {} with highest sequence number {:?}, lost {}, duplicated {}",
                a.peer, a.process, s.received, s.highest, s.lost, s.duplicates
            ));
        }
    }
    // The peers that ran to the end count what they sent; the plant cannot have taken the
    // answers to its last tick and to the FINISHED state (it stopped reading), nothing else.
    for (peer, report) in [(Peer::Pilot, &t.pilot), (Peer::Gust, &t.gust)] {
        let Some(r) = report else { continue };
        let account = v
            .processes
            .iter()
            .rfind(|a| a.peer == peer && (peer == Peer::Gust || a.process == u64::from(r.pid)));
        match account {
            Some(a) if (0..=2).contains(&(r.answered as i64 - a.seq.received as i64)) => {}
            Some(a) => f.push(format!(
                "{peer:?} pid {} sent {} answers, the plant received {}",
                r.pid, r.answered, a.seq.received
            )),
            None => f.push(format!(
                "{peer:?} pid {} wrote a report but the plant has no account of it",
                r.pid
            )),
        }
    }
    for o in &v.outcomes {
        let i = &o.injection;
        let what = format!("fault {} ({}, at {:.1} s)", i.index, i.kind.as_str(), i.t_s);
        if !i.injected {
            f.push(format!(
                "{what} could not be injected: {}",
                i.error.as_deref().unwrap_or("?")
            ));
        } else if !o.detected {
            f.push(format!("{what} was not detected"));
        } else if !o.recovered {
            f.push(format!("{what} was not recovered from"));
        }
    }
    if v.outcomes.is_empty() {
        f.push("no fault was injected".into());
    }
    f
}

/// What `rollout chaos-report` prints, draws and fails on.
pub struct ChaosReport {
    /// The verdict (also in `chaos_report.json`).
    pub verdict: ChaosVerdict,
    /// The report (also in `chaos_report.md`).
    pub markdown: String,
    /// `chaos.svg/png`: detection and recovery time of each fault against the time it was
    /// injected, one line per kind.
    pub figure: TimeHistory,
}

/// `rollout chaos-report`: the verdict of a chaos soak in `out`, written as `chaos_report.md`
/// and `chaos_report.json`, with the figure to draw. The soak failed when
/// `verdict.failures` is not empty.
pub fn report(
    out: &Path,
    scenario: &Path,
    set: &[String],
    launch_status: i32,
) -> Result<ChaosReport> {
    let sc = Scenario::load(scenario, set)?;
    let injections: Vec<Injection> = runtime::jsonl::lines(&out.join("chaos_log.jsonl"))?;
    let timing: Option<RunTiming> = std::fs::read_to_string(out.join("timing.json"))
        .ok()
        .and_then(|t| serde_json::from_str(&t).ok());
    let empty = Episodes::default();
    let e = timing.as_ref().map_or(&empty, |t| &t.plant.episodes);
    let outcomes: Vec<Outcome> = injections
        .iter()
        .enumerate()
        .map(|(i, inj)| {
            let next = injections.get(i + 1).map_or(u64::MAX, |n| n.start_ns);
            outcome(inj, e, next)
        })
        .collect();
    let plant_stops: Vec<(u64, u64)> = outcomes
        .iter()
        .filter(|o| o.injection.kind == ChaosKind::PlantStop)
        .filter_map(|o| {
            let next = injections
                .iter()
                .find(|n| n.start_ns > o.injection.start_ns)
                .map_or(u64::MAX, |n| n.start_ns);
            stall_in(e, o.injection.end_ns, next).map(|s| (s.tick, s.ns))
        })
        .collect();
    let host: Vec<&Stall> = e
        .stalls
        .iter()
        .filter(|s| !plant_stops.contains(&(s.tick, s.ns)))
        .collect();
    let (rows, missing) = if timing.is_some() {
        row_gaps(&out.join("timeseries.csv"), sc.output_every_steps)?
    } else {
        (0, 0)
    };
    let mut v = ChaosVerdict {
        kinds: ChaosKind::ALL
            .iter()
            .map(|k| summary_of(*k, &outcomes))
            .collect(),
        outcomes,
        ticks: [timing.as_ref().map_or(0, |t| t.plant.ticks), sc.steps()],
        rows: [rows, missing],
        rows_dropped: timing.as_ref().map_or(0, |t| t.plant.rows_dropped),
        processes: timing
            .as_ref()
            .map_or(Vec::new(), |t| t.plant.processes.clone()),
        restarts: timing.as_ref().map_or(0, |t| t.restarts.len()),
        host_stalls: (
            host.len(),
            host.iter().map(|s| s.late_us).fold(0.0, f64::max),
        ),
        launch_status,
        failures: Vec::new(),
    };
    v.failures = failures(&v, timing.as_ref());
    let md = markdown(&v, timing.as_ref());
    let write = |name: &str, text: &str| {
        let path = out.join(name);
        std::fs::write(&path, text)
            .map_err(|e| OpsError::io(format!("writing {}", path.display()), e))
    };
    write("chaos_report.md", &md)?;
    write(
        "chaos_report.json",
        &(serde_json::to_string_pretty(&v)? + "\n"),
    )?;
    Ok(ChaosReport {
        figure: figure(&v),
        verdict: v,
        markdown: md,
    })
}

fn ms_cell(s: &LatencySummary) -> String {
    if s.count == 0 {
        return "-".into();
    }
    format!(
        "{:.1} / {:.1} / {:.1} / {:.1}",
        s.p50_us * 1e-3,
        s.p99_us * 1e-3,
        s.p999_us * 1e-3,
        s.max_us * 1e-3
    )
}

/// The report: a table per kind, the loss checks, the verdict.
fn markdown(v: &ChaosVerdict, t: Option<&RunTiming>) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "| fault | injected | detected | recovered | detection p50 / p99 / p99.9 / max (ms) | recovery p50 / p99 / p99.9 / max (ms) | fault ticks |"
    );
    let _ = writeln!(s, "|---|---|---|---|---|---|---|");
    for k in &v.kinds {
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} | {} | {} | {} |",
            k.kind.as_str(),
            k.injected,
            k.detected,
            k.recovered,
            ms_cell(&k.detection_us),
            ms_cell(&k.recovery_us),
            k.fault_ticks
        );
    }
    let _ = writeln!(
        s,
        "\nDetection and recovery are timed from the fault (SIGKILL or SIGSTOP); for a plant stop from its SIGCONT, before which the plant cannot run. Fault ticks: on the fallback (pilot faults), on held wind (gust), skipped by the plant's clock (plant stops)."
    );
    let _ = writeln!(
        s,
        "\nTicks stepped {} of {}; timeseries.csv {} rows, {} missing from its tick sequence, {} dropped by the recorder; {} peer restarts; {} clock stalls no injected plant stop explains (the host's), longest {:.1} ms.",
        v.ticks[0],
        v.ticks[1],
        v.rows[0],
        v.rows[1],
        v.rows_dropped,
        v.restarts,
        v.host_stalls.0,
        v.host_stalls.1 * 1e-3
    );
    if let Some(t) = t {
        let e = &t.plant.episodes;
        let count = |p: Peer| e.outages.iter().filter(|o| o.peer == p).count();
        let injected = |k: &[ChaosKind]| {
            v.kinds
                .iter()
                .filter(|s| k.contains(&s.kind))
                .map(|s| s.injected)
                .sum::<u64>()
        };
        let _ = writeln!(
            s,
            "\nThe plant's own count: {} pilot outages for {} pilot faults injected, {} gust outages for {} gust stops, {} clock stalls of 10 ms or more for {} plant stops.",
            count(Peer::Pilot),
            injected(&[ChaosKind::PilotKill, ChaosKind::PilotStop]),
            count(Peer::Gust),
            injected(&[ChaosKind::GustStop]),
            e.stalls.len(),
            injected(&[ChaosKind::PlantStop])
        );
    }
    let _ = writeln!(
        s,
        "\n| process | first tick | last tick | received | highest seq | lost | duplicated |"
    );
    let _ = writeln!(s, "|---|---|---|---|---|---|---|");
    for a in &v.processes {
        let _ = writeln!(
            s,
            "| {:?} {} | {} | {} | {} | {} | {} | {} |",
            a.peer,
            a.process,
            a.first_tick,
            a.last_tick,
            a.seq.received,
            a.seq.highest.map_or("-".into(), |h| h.to_string()),
            a.seq.lost,
            a.seq.duplicates
        );
    }
    if let Some(t) = t {
        for (name, r) in [("pilot", &t.pilot), ("gust", &t.gust)] {
            if let Some(r) = r {
                let _ = writeln!(
                    s,
                    "\nThe last {name} (pid {}) sent {} answers.",
                    r.pid, r.answered
                );
            }
        }
    }
    let lost = v.rows[1] + v.rows_dropped + v.processes.iter().map(|a| a.seq.lost).sum::<u64>();
    let _ = writeln!(
        s,
        "\nData lost: {}",
        if lost == 0 {
            "none".to_string()
        } else {
            format!("{lost} rows or commands")
        }
    );
    if v.failures.is_empty() {
        let _ = writeln!(s, "\nVerdict: PASS");
    } else {
        let _ = writeln!(s, "\nVerdict: FAIL");
        for f in &v.failures {
            let _ = writeln!(s, "- {f}");
        }
    }
    s
}

/// `chaos.svg/png`: detection and recovery time of each fault against the time it was
/// injected, one line per kind.
fn figure(v: &ChaosVerdict) -> TimeHistory {
    let series = |f: &dyn Fn(&Outcome) -> Option<f64>| -> Vec<(String, Vec<(f64, f64)>)> {
        ChaosKind::ALL
            .iter()
            .map(|k| {
                let pts = v
                    .outcomes
                    .iter()
                    .filter(|o| o.injection.kind == *k)
                    .filter_map(|o| f(o).map(|y| (o.injection.t_s, y)))
                    .collect();
                (k.as_str().to_string(), pts)
            })
            .collect()
    };
    TimeHistory {
        title: format!(
            "Chaos soak: {} faults (x axis: time of the fault)",
            v.outcomes.len()
        ),
        panels: vec![
            Panel {
                y_label: "Detection, ms".into(),
                lines: series(&|o| o.detection_ms),
            },
            Panel {
                y_label: "Recovery, ms".into(),
                lines: series(&|o| o.recovery_ms),
            },
            Panel {
                y_label: "Fault ticks".into(),
                lines: series(&|o| Some(o.fault_ticks as f64)),
            },
        ],
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn injection(kind: ChaosKind, start_ns: u64, end_ns: u64) -> Injection {
        Injection {
            index: 0,
            kind,
            pid: 10,
            t_s: 0.0,
            start_ns,
            end_ns,
            span_ms: 0.0,
            injected: true,
            error: None,
        }
    }

    #[test]
    fn faults_are_joined_with_the_plants_episodes_in_their_own_window() {
        let mut e = Episodes::default();
        const MS: u64 = 1_000_000;
        // A killed pilot: stale 52 ms after the kill, a new pid answers 400 ms after it.
        e.outage_detected(Peer::Pilot, 1050, 1052 * MS, 999, Some(10));
        e.recovered(Peer::Pilot, 1400, 1400 * MS, Some(11));
        // A stopped gust: stale at 3055 ms, the same process again at 3600 ms.
        e.outage_detected(Peer::Gust, 3050, 3055 * MS, 2999, Some(0));
        e.recovered(Peer::Gust, 3600, 3600 * MS, Some(0));
        // A plant stop resumed at 5300 ms: the wake 1 ms later, a fresh command 3 ms later.
        e.stall(4100, 5301 * MS, 300 * MS, 299);
        e.fresh_command(4101, 4100, || 5303 * MS);
        let kill = outcome(
            &injection(ChaosKind::PilotKill, 1000 * MS, 1000 * MS),
            &e,
            3000 * MS,
        );
        assert!(kill.detected && kill.recovered);
        assert_eq!(
            (kill.detection_ms, kill.recovery_ms, kill.fault_ticks),
            (Some(52.0), Some(400.0), 350)
        );
        let gust = outcome(
            &injection(ChaosKind::GustStop, 3000 * MS, 3500 * MS),
            &e,
            5000 * MS,
        );
        assert_eq!(
            (gust.detection_ms, gust.recovery_ms),
            (Some(55.0), Some(600.0))
        );
        let plant = outcome(
            &injection(ChaosKind::PlantStop, 5000 * MS, 5300 * MS),
            &e,
            u64::MAX,
        );
        assert_eq!(
            (plant.detection_ms, plant.recovery_ms, plant.fault_ticks),
            (Some(1.0), Some(3.0), 299)
        );
        // A pilot stop in a window where the plant saw nothing is undetected.
        let missed = outcome(
            &injection(ChaosKind::PilotStop, 6000 * MS, 6500 * MS),
            &e,
            u64::MAX,
        );
        assert!(!missed.detected && !missed.recovered);
        // The kill's outage, seen from a stop, does not count as a stop's recovery: the
        // process changed.
        let wrong = outcome(
            &injection(ChaosKind::PilotStop, 1000 * MS, 1200 * MS),
            &e,
            3000 * MS,
        );
        assert!(wrong.detected && !wrong.recovered);
    }

    #[test]
    fn the_row_check_counts_skipped_and_repeated_ticks() {
        let dir = std::env::temp_dir().join(format!("chaos-rows-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let csv = dir.join("timeseries.csv");
        std::fs::write(&csv, "time_s,tick\n0,0\n0.1,100\n0.2,200\n0.3,300\n").unwrap();
        assert_eq!(row_gaps(&csv, 100).unwrap(), (4, 0));
        std::fs::write(&csv, "time_s,tick\n0,0\n0.1,100\n0.4,400\n0.4,400\n").unwrap();
        assert_eq!(row_gaps(&csv, 100).unwrap(), (4, 3));
        let _ = std::fs::remove_dir_all(&dir);
    }
}
