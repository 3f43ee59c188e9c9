//! `rollout clockprobe`: the timing floor of this machine, measured the way the plant runs.
//!
//! - a bare absolute-deadline sleep loop at the plant rate (the plant's clock, nothing else),
//! - a bare iceoryx2 ping-pong at the same rate with the plant's message sizes: this process
//!   publishes a `PlantState` (1776 bytes) and notifies, a child process answers with a
//!   `PilotCommand` (160 bytes) from the pilot's own loop,
//! - a Unix-socket ping-pong between two threads, as a second transport floor,
//! - the lockstep chain: one state out, a `PilotCommand` (160 bytes) and a `WindSample`
//!   (56 bytes) back from two answering processes, back to back with no sleep, all three on one
//!   CPU, with the plant's lockstep wait (take what arrived, else sleep on the missing one's
//!   event): the floor of a lockstep run.
//!
//! With `--rt try|require` the probe applies the scenario's `[realtime]` settings to its own
//! processes: the measuring side gets the plant's, the answering processes the pilot's and the
//! gust's (the chain's all moved to the chain's CPU), and the report records what each got.
//!
//! The same percentiles as `timing.json`, so every timing verdict is a ratio to the floor
//! measured in the same run.
//!
//! One measurement per file: [`sleep_loop`], [`pingpong`] (iceoryx2), [`unix`] (the Unix
//! socket), [`publish`] (the bare publish) and [`chain`] (the lockstep chain); [`continuous`]
//! runs the ping loop beside a soak; [`child`] is the answering processes' protocol (started,
//! connected, finished; the answering side itself) and [`request`] the real-time request they
//! are handed. Here: the options, the floor, and [`run`], which takes them in turn.

use std::collections::BTreeMap;
use std::path::PathBuf;
use std::time::Duration;

use bridge::Role;
use runtime::Mode;
use runtime::latency::LatencySummary;
use runtime::rt::{RtMode, RtReport};
use serde::{Deserialize, Serialize};

use crate::error::{OpsError, Result};

mod chain;
mod child;
mod continuous;
mod pingpong;
mod publish;
mod request;
mod sleep_loop;
mod unix;

pub use continuous::{FloorWindow, continuous};
use request::RtRequest;

/// The scenario whose `[realtime]` table `--rt` applies unless `--scenario` names another.
pub const DEFAULT_SCENARIO: &str = "configs/scenarios/sgs_1_34_bank_into_swerve.toml";

/// Rounds of the lockstep chain by default: as many as the ticks of the default scenario.
pub const DEFAULT_CHAIN_ROUNDS: u64 = 45_000;

/// How long an answering process may stay silent before the probe gives up.
const PEER_TIMEOUT: Duration = Duration::from_secs(5);

/// How long the answering processes may take to connect.
const CONNECT_TIMEOUT: Duration = Duration::from_secs(10);

/// What `rollout clockprobe` does (its command line, parsed by the binary).
#[derive(Debug, Clone)]
pub struct ProbeOptions {
    /// Loop rate, Hz.
    pub rate_hz: f64,
    /// Length of each of the paced measurements (sleep loop, iceoryx2 and Unix ping-pong), s.
    pub duration_s: f64,
    /// Also write the JSON report to this file (with --continuous: the window lines).
    pub out: Option<PathBuf>,
    /// Run the ping loop (deadline wake + iceoryx2 ping-pong) for the whole duration,
    /// writing a report every --report-every-s: the floor beside a soak.
    pub continuous: bool,
    /// Window length with --continuous, s.
    pub report_every_s: f64,
    /// Apply the scenario's [realtime] settings to the probe's processes: off, try (a refusal
    /// is a warning) or require (a refusal is an error).
    pub rt: RtMode,
    /// The scenario whose [realtime] table --rt applies (read only with --rt try|require).
    pub scenario: PathBuf,
    /// Rounds of the lockstep chain (0: skip it).
    pub chain_rounds: u64,
    /// The CPU the lockstep chain's three processes run on.
    pub chain_cpu: usize,
    /// Internal: run as the probe's answering process for this role.
    pub answer: Option<AnswerRole>,
    /// Internal: the probe's namespace (with --answer).
    pub run_id: Option<String>,
    /// Internal: answer in lockstep delivery (with --answer).
    pub lockstep: bool,
    /// Internal: run on this CPU only (with --answer).
    pub pin_cpu: Option<usize>,
    /// Internal: write the real-time report of the answering process to this file.
    pub rt_report: Option<PathBuf>,
}

/// Which answer one of the probe's answering processes sends.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum AnswerRole {
    /// A `PilotCommand` (160 bytes), with the pilot's real-time settings.
    Pilot,
    /// A `WindSample` (56 bytes), with the gust's real-time settings.
    Gust,
}

impl AnswerRole {
    pub(crate) fn role(self) -> Role {
        match self {
            AnswerRole::Pilot => Role::Pilot,
            AnswerRole::Gust => Role::Gust,
        }
    }

    pub(crate) fn as_str(self) -> &'static str {
        match self {
            AnswerRole::Pilot => "pilot",
            AnswerRole::Gust => "gust",
        }
    }
}

/// What the probe measured.
#[derive(Debug, Clone, Default, Serialize, Deserialize)]
#[serde(default)]
pub struct Floor {
    /// Loop rate, Hz.
    pub rate_hz: f64,
    /// Length of each measurement, s.
    pub duration_s: f64,
    /// Bare sleep loop: lateness of each wake against its deadline, us.
    pub sleep_lateness_us: LatencySummary,
    /// Bare sleep loop: deadlines skipped after stalls.
    pub sleep_missed_ticks: u64,
    /// iceoryx2 ping-pong: ping published -> pong sent (the plant's loop latency), us.
    pub pingpong_loop_latency_us: LatencySummary,
    /// iceoryx2 ping-pong: ping published -> pong received back, us.
    pub pingpong_round_trip_us: LatencySummary,
    /// Pings without a pong within the period.
    pub pingpong_lost: u64,
    /// Unix datagram ping-pong between two threads, round trip, us.
    pub unix_round_trip_us: LatencySummary,
    /// A bare publish as the real-time plant's: the state loaned, written, sent to two
    /// subscribers and notified to the one with a listener (an answering process, as the
    /// pilot; the other polls, as the real-time gust), nothing else; the floor of the plant's
    /// publish phase, us.
    pub publish_floor_us: LatencySummary,
    /// The real-time settings the measuring process asked for (the scenario's plant settings)
    /// and what the OS granted; `mode` is `off` when none were asked for.
    pub rt: RtReport,
    /// The same for each answering process: `pong` (the ping-pong's, the pilot's settings),
    /// `chain_pilot` and `chain_gust` (the lockstep chain's, moved to the chain's CPU).
    pub peer_rt: BTreeMap<String, RtReport>,
    /// The CPUs the measuring process ran the paced measurements on.
    pub cpus: Vec<usize>,
    /// Lockstep chain: the CPU all three processes ran on (`None`: not measured).
    pub lockstep_chain_cpu: Option<usize>,
    /// Lockstep chain: rounds run (state out, command and wind sample back).
    pub lockstep_chain_rounds: u64,
    /// Lockstep chain: rounds per second, back to back (the floor of lockstep steps/s).
    pub lockstep_chain_rounds_per_s: f64,
    /// Lockstep chain: state published -> both answers received, us.
    pub lockstep_chain_round_trip_us: LatencySummary,
}

/// Checks the rate and duration of a measurement.
fn check_args(rate_hz: f64, duration_s: f64) -> Result<()> {
    if !(rate_hz.is_finite() && (1.0..=100_000.0).contains(&rate_hz)) {
        return Err(OpsError::Usage(format!(
            "--rate-hz must be in [1, 100000], got {rate_hz}"
        )));
    }
    if !(duration_s.is_finite() && (0.1..=86_400.0).contains(&duration_s)) {
        return Err(OpsError::Usage(format!(
            "--duration-s must be in [0.1, 86400], got {duration_s}"
        )));
    }
    Ok(())
}

/// What `rollout clockprobe` did: the floor it measured (`None` with `--continuous` or
/// `--answer`) and what went wrong without failing the measurement (an answering process that
/// did not end well, an affinity that could not be restored), for the command to print.
#[derive(Debug, Clone)]
pub struct ProbeRun {
    /// The floor, if measured.
    pub floor: Option<Floor>,
    /// One sentence per problem.
    pub warnings: Vec<String>,
}

/// Measures the floor: each paced part for `duration_s`, one after the other (no real-time
/// settings, no lockstep chain).
pub fn measure(rate_hz: f64, duration_s: f64) -> Result<ProbeRun> {
    let rt = RtRequest {
        mode: RtMode::Off,
        scenario: PathBuf::from(DEFAULT_SCENARIO),
    };
    measure_with(rate_hz, duration_s, &rt, None)
}

/// Measures the floor with the real-time request `rt` applied to every process of the probe,
/// then the lockstep chain if `chain` gives its (rounds, CPU).
fn measure_with(
    rate_hz: f64,
    duration_s: f64,
    rt: &RtRequest,
    chain: Option<(u64, usize)>,
) -> Result<ProbeRun> {
    check_args(rate_hz, duration_s)?;
    let (_guard, rt_report) = rt.apply(Role::Plant, Mode::Realtime, None)?;
    let cpus = runtime::rt::current_cpus().unwrap_or_default();
    let d = Duration::from_secs_f64(duration_s);
    let (sleep, missed) = sleep_loop::sleep_loop(rate_hz, d)?;
    let pp = pingpong::pingpong(rate_hz, d, rt)?;
    let unix = unix::unix_pingpong(rate_hz, d)?;
    let (publish, publish_pilot) = publish::publish_floor(rate_hz, d, rt)?;
    let mut f = Floor {
        rate_hz,
        duration_s,
        sleep_lateness_us: sleep.summary(),
        sleep_missed_ticks: missed,
        pingpong_loop_latency_us: pp.loop_latency.summary(),
        pingpong_round_trip_us: pp.round_trip.summary(),
        pingpong_lost: pp.lost,
        unix_round_trip_us: unix.summary(),
        publish_floor_us: publish.summary(),
        rt: rt_report,
        cpus,
        ..Floor::default()
    };
    let mut warnings = Vec::new();
    for (name, peer) in [("pong", pp.pong), ("publish_pilot", publish_pilot)] {
        f.peer_rt.extend(peer.rt.map(|r| (name.to_string(), r)));
        warnings.extend(peer.warning);
    }
    if let Some((rounds, cpu)) = chain.filter(|(rounds, _)| *rounds > 0) {
        let c = chain::lockstep_chain(rounds, cpu, rt)?;
        f.lockstep_chain_cpu = Some(cpu);
        f.lockstep_chain_rounds = c.rounds;
        f.lockstep_chain_rounds_per_s = c.rounds as f64 / c.loop_s.max(1e-9);
        f.lockstep_chain_round_trip_us = c.round_trip.summary();
        for (name, peer) in [("chain_pilot", c.pilot), ("chain_gust", c.gust)] {
            f.peer_rt.extend(peer.rt.map(|r| (name.to_string(), r)));
            warnings.extend(peer.warning);
        }
        warnings.extend(c.warning);
    }
    Ok(ProbeRun {
        floor: Some(f),
        warnings,
    })
}

/// One line on a real-time report: the mode and each part, refused ones marked.
pub fn rt_summary(r: &RtReport) -> String {
    let mode = r.mode.map_or("not applied", RtMode::as_str);
    if r.parts.is_empty() {
        return mode.to_string();
    }
    let parts: Vec<String> = r
        .parts
        .iter()
        .map(|p| {
            if p.applied {
                p.requested.clone()
            } else {
                format!("{} REFUSED", p.requested)
            }
        })
        .collect();
    format!("{mode}: {}", parts.join(", "))
}

/// `rollout clockprobe`: measures the floor (written to `--out` if given) and returns it, or,
/// with `--continuous`, writes the window lines; with the hidden `--answer ROLE`, runs as one of
/// its answering processes (those two return no floor).
pub fn run(args: &ProbeOptions) -> Result<ProbeRun> {
    let rt = RtRequest::of(args);
    if let Some(role) = args.answer {
        let run_id = args
            .run_id
            .as_deref()
            .ok_or_else(|| OpsError::Usage("--answer needs --run-id".into()))?;
        child::answer(
            run_id,
            role,
            args.lockstep,
            args.pin_cpu,
            &rt,
            args.rt_report.as_deref(),
        )?;
        return Ok(ProbeRun {
            floor: None,
            warnings: Vec::new(),
        });
    }
    if args.continuous {
        let out = args
            .out
            .as_deref()
            .ok_or_else(|| OpsError::Usage("--continuous needs --out".into()))?;
        let warnings = continuous::continuous_with(
            args.rate_hz,
            args.duration_s,
            args.report_every_s,
            out,
            &rt,
        )?;
        return Ok(ProbeRun {
            floor: None,
            warnings,
        });
    }
    let run = measure_with(
        args.rate_hz,
        args.duration_s,
        &rt,
        Some((args.chain_rounds, args.chain_cpu)),
    )?;
    if let (Some(p), Some(f)) = (args.out.as_deref(), &run.floor) {
        let text = serde_json::to_string_pretty(f)?;
        std::fs::write(p, text + "\n")
            .map_err(|e| OpsError::io(format!("writing {}", p.display()), e))?;
    }
    Ok(run)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_old_floor_file_still_parses() {
        let old = r#"{"rate_hz":1000.0,"duration_s":5.0,
            "sleep_lateness_us":{"count":1,"p50_us":1.0,"p99_us":2.0,"p999_us":3.0,"max_us":4.0,"mean_us":1.5},
            "sleep_missed_ticks":0,"pingpong_loop_latency_us":{"count":0,"p50_us":0.0,"p99_us":0.0,"p999_us":0.0,"max_us":0.0,"mean_us":0.0},
            "pingpong_round_trip_us":{"count":0,"p50_us":0.0,"p99_us":0.0,"p999_us":0.0,"max_us":0.0,"mean_us":0.0},
            "pingpong_lost":0,"unix_round_trip_us":{"count":0,"p50_us":0.0,"p99_us":0.0,"p999_us":0.0,"max_us":0.0,"mean_us":0.0}}"#;
        let f: Floor = serde_json::from_str(old).unwrap();
        assert_eq!(f.sleep_lateness_us.p99_us, 2.0);
        assert_eq!(f.lockstep_chain_cpu, None);
        assert_eq!(f.rt, RtReport::default());
    }

    #[test]
    fn rt_requests_pass_through_to_the_answering_processes() {
        let off = RtRequest {
            mode: RtMode::Off,
            scenario: PathBuf::from("x.toml"),
        };
        assert!(off.child_args().is_empty());
        let on = RtRequest {
            mode: RtMode::Require,
            scenario: PathBuf::from("x.toml"),
        };
        assert_eq!(on.child_args(), ["--rt", "require", "--scenario", "x.toml"]);
    }

    #[test]
    fn rt_summary_marks_refusals() {
        let r = RtReport {
            mode: Some(RtMode::Try),
            parts: vec![
                runtime::rt::RtPart {
                    part: "affinity".into(),
                    requested: "cpus 0".into(),
                    applied: true,
                    detail: String::new(),
                },
                runtime::rt::RtPart {
                    part: "scheduler".into(),
                    requested: "fifo 80".into(),
                    applied: false,
                    detail: "EPERM".into(),
                },
            ],
        };
        assert_eq!(rt_summary(&r), "try: cpus 0, fifo 80 REFUSED");
        assert_eq!(rt_summary(&RtReport::default()), "not applied");
    }

    #[test]
    fn affinity_round_trips() {
        let saved = runtime::rt::current_cpus().unwrap();
        assert!(!saved.is_empty());
        runtime::rt::pin_to(&saved[..1]).unwrap();
        assert_eq!(runtime::rt::current_cpus().unwrap(), saved[..1]);
        runtime::rt::pin_to(&saved).unwrap();
        assert_eq!(runtime::rt::current_cpus().unwrap(), saved);
    }
}
