//! The timing reports each process writes (`timing_<role>.json`, the soak's window lines), the
//! CPU and memory they quote, and their merge into one run's `timing.json` ([`merge_timing`]).

use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::episodes::{Episodes, ProcessAccount, RestartEvent, RestartLine, restart_events};
use crate::faults::FaultLog;
use crate::jsonl::{self, ReportFileError};
use crate::latency::{LatencySummary, PhaseSummary};
use crate::rt::RtReport;
use crate::seen::PeerSeenReport;
use crate::seq::SeqReport;

/// CPU time this process has used so far (user + system), s, and its peak resident set, KiB.
pub fn process_usage() -> (f64, u64) {
    // SAFETY: getrusage writes into the zeroed struct we pass and reads nothing else.
    let mut ru: libc::rusage = unsafe { std::mem::zeroed() };
    // SAFETY: RUSAGE_SELF with a valid pointer.
    let rc = unsafe { libc::getrusage(libc::RUSAGE_SELF, &mut ru) };
    if rc != 0 {
        return (0.0, 0);
    }
    let t = |tv: libc::timeval| tv.tv_sec as f64 + tv.tv_usec as f64 * 1e-6;
    (t(ru.ru_utime) + t(ru.ru_stime), ru.ru_maxrss.max(0) as u64)
}

/// Timing report of a process that answers plant states (pilot or gust), written by it as
/// `timing_<role>.json` and merged into the run's `timing.json`. Optional: a peer that writes
/// none (e.g. a foreign pilot) is still measured by the plant (`PlantTiming::
/// pilot_as_seen_by_plant`).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct PeerTiming {
    /// `pilot` or `gust`.
    pub role: String,
    /// The binary that ran.
    pub binary: String,
    /// Its process id (0 in reports written before it was recorded).
    #[serde(default)]
    pub pid: u32,
    /// States answered.
    pub answered: u64,
    /// States drained without an answer because a newer one was waiting.
    pub skipped_states: u64,
    /// Time to compute an answer, us.
    pub compute_us: LatencySummary,
    /// From the plant's publication of a state to this process holding it, us.
    pub wake_latency_us: LatencySummary,
    /// Wall time from start to exit, s.
    pub wall_s: f64,
    /// CPU time / wall time.
    pub cpu_share: f64,
    /// Peak resident memory, KiB.
    pub max_rss_kib: u64,
    /// The real-time setup applied in this process.
    #[serde(default)]
    pub rt: RtReport,
}

/// Timing report of the plant process, written as `timing_plant.json`.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct PlantTiming {
    /// `realtime` or `lockstep`.
    pub mode: String,
    /// Plant rate, Hz.
    pub rate_hz: f64,
    /// Ticks stepped.
    pub ticks: u64,
    /// How late each tick woke against its absolute deadline, us (real-time mode).
    pub tick_lateness_us: LatencySummary,
    /// Per-tick cost from building the state to the end of the step (all phases), us.
    pub step_compute_us: LatencySummary,
    /// The same cost by phase.
    pub phases_us: PhaseSummary,
    /// State published -> the pilot's answering command sent, us (believable stamps only;
    /// the same as `pilot_as_seen_by_plant.response_latency_us`, kept for the soak and bench
    /// reports).
    pub loop_latency_us: LatencySummary,
    /// State published -> the gust's answering wind sample sent, us (believable stamps only).
    pub wind_latency_us: LatencySummary,
    /// The pilot as the plant measured it, whatever its language: counts (received, stale,
    /// rejected, bad stamps) and response and loop latency.
    #[serde(default)]
    pub pilot_as_seen_by_plant: PeerSeenReport,
    /// The gust as the plant measured it.
    #[serde(default)]
    pub gust_as_seen_by_plant: PeerSeenReport,
    /// Ticks stepped with a command answering the previous (or this) tick.
    pub ticks_fresh_command: u64,
    /// Ticks stepped holding an older command (a late command).
    pub ticks_late_command: u64,
    /// Ticks stepped before any command had arrived.
    pub ticks_without_command: u64,
    /// Deadlines skipped after host stalls (real-time mode).
    pub missed_ticks: u64,
    /// Wakes that had to skip and re-anchor.
    pub overruns: u64,
    /// Sequence accounting of the pilot's commands.
    pub commands: SeqReport,
    /// Sequence accounting of the gust's wind samples.
    pub winds: SeqReport,
    /// Rows written to `timeseries.csv`.
    pub rows_recorded: u64,
    /// Rows the recorder could not take in time (real-time mode never blocks on it).
    pub rows_dropped: u64,
    /// Ticks the run log (`run.mcap`) could not take whole in time (real time never blocks on
    /// its writer either); a replay stops before the first.
    #[serde(default)]
    pub log_dropped_ticks: u64,
    /// Commands refused as non-finite.
    pub rejected_commands: u64,
    /// Commands with a value clamped to its limit.
    pub clamped_commands: u64,
    /// Ticks stepped on fallback controls (no fresh command).
    pub fallback_ticks: u64,
    /// What the plant noticed and did, per kind: counts, first and last tick, first details.
    pub faults: FaultLog,
    /// Each peer process's command or wind accounting (a restarted peer is a new process).
    #[serde(default)]
    pub processes: Vec<ProcessAccount>,
    /// Each outage, handover and clock stall, one by one, with `CLOCK_MONOTONIC` times.
    #[serde(default)]
    pub episodes: Episodes,
    /// Time spent in the tick loop (after the peers connected), s.
    pub loop_s: f64,
    /// Wall time, s.
    pub wall_s: f64,
    /// CPU time / wall time.
    pub cpu_share: f64,
    /// Peak resident memory, KiB.
    pub max_rss_kib: u64,
    /// The real-time setup applied in the plant process.
    #[serde(default)]
    pub rt: RtReport,
}

/// CPU time (s) and resident memory (KiB) of a process, from `/proc/<pid>/stat` and `statm`.
pub fn proc_usage(pid: i32) -> Option<(f64, u64)> {
    let stat = std::fs::read_to_string(format!("/proc/{pid}/stat")).ok()?;
    // Fields after the parenthesised command name; utime and stime are fields 14 and 15.
    let rest = &stat[stat.rfind(')')? + 2..];
    let f: Vec<&str> = rest.split_whitespace().collect();
    let ticks = f.get(11)?.parse::<f64>().ok()? + f.get(12)?.parse::<f64>().ok()?;
    // SAFETY: sysconf has no preconditions.
    let hz = unsafe { libc::sysconf(libc::_SC_CLK_TCK) }.max(1) as f64;
    let statm = std::fs::read_to_string(format!("/proc/{pid}/statm")).ok()?;
    let pages: u64 = statm.split_whitespace().nth(1)?.parse().ok()?;
    // SAFETY: sysconf has no preconditions.
    let page = unsafe { libc::sysconf(libc::_SC_PAGESIZE) }.max(1) as u64;
    Some((ticks / hz, pages * page / 1024))
}

/// One process in a [`WindowReport`].
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct ProcessSample {
    /// Node name (`rollout-<run>-<role>`).
    pub name: String,
    /// Process id.
    pub pid: i32,
    /// CPU time / wall time over the window.
    pub cpu_share: f64,
    /// Resident memory at the end of the window, KiB.
    pub rss_kib: u64,
}

/// Timing of one report window of a long run (a soak), written one JSON object per line.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct WindowReport {
    /// Window index from 0.
    pub index: u64,
    /// Wall time at the end of the window since the loop started, s.
    pub wall_s: f64,
    /// Ticks in the window.
    pub ticks: u64,
    /// Tick lateness in the window, us.
    pub tick_lateness_us: LatencySummary,
    /// Step compute time in the window, us.
    pub step_compute_us: LatencySummary,
    /// Loop latency in the window, us.
    pub loop_latency_us: LatencySummary,
    /// Missed ticks in the window.
    pub missed_ticks: u64,
    /// Overruns in the window.
    pub overruns: u64,
    /// Ticks with a late command in the window.
    pub late_commands: u64,
    /// Commands lost so far (by sequence number).
    pub lost_commands: u64,
    /// Wind samples lost so far.
    pub lost_winds: u64,
    /// Rows dropped so far.
    pub rows_dropped: u64,
    /// The run's processes at the end of the window.
    pub processes: Vec<ProcessSample>,
}

/// The merged timing report of one run (`timing.json`).
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct RunTiming {
    /// The plant process.
    pub plant: PlantTiming,
    /// The pilot process.
    pub pilot: Option<PeerTiming>,
    /// The gust process.
    pub gust: Option<PeerTiming>,
    /// Each restart of a peer by the launcher (`OUT/restarts.jsonl`), joined with the
    /// plant's episodes: ticks from the death to the first fresh answer.
    #[serde(default)]
    pub restarts: Vec<RestartEvent>,
}

/// The launcher's restart log, one JSON object per line (none when the file is absent).
pub fn restart_lines(path: &Path) -> Result<Vec<RestartLine>, ReportFileError> {
    if !path.exists() {
        return Ok(Vec::new());
    }
    jsonl::lines(path)
}

/// Merges `timing_plant.json`, `timing_pilot.json` and `timing_gust.json` in `out` into
/// `timing.json` and returns it. Only the plant's file is required: it measures every peer
/// itself (`pilot_as_seen_by_plant`, `gust_as_seen_by_plant`), so a peer that writes no report
/// (a foreign pilot) shows as `null` beside complete plant-side timing.
pub fn merge_timing(out: &Path) -> Result<RunTiming, ReportFileError> {
    let plant: PlantTiming = jsonl::read_json(&out.join("timing_plant.json"))?;
    let peer = |role: &str| -> Option<PeerTiming> {
        jsonl::read_json(&out.join(format!("timing_{role}.json"))).ok()
    };
    let lines = restart_lines(&out.join("restarts.jsonl"))?;
    let t = RunTiming {
        restarts: restart_events(&lines, &plant.episodes),
        plant,
        pilot: peer("pilot"),
        gust: peer("gust"),
    };
    std::fs::write(
        out.join("timing.json"),
        serde_json::to_string_pretty(&t)? + "\n",
    )?;
    Ok(t)
}
