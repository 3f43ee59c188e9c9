//! The loop of a peer process (pilot, gust, or any answering client written in Rust): sleep
//! in a `WaitSet` on the plant's state listener (or, with [`PeerOptions::every`], on a period,
//! without a listener), answer the newest state, notice a silent or dead plant, and report its
//! own timing.

use std::path::{Path, PathBuf};
use std::time::Duration;

use bridge::clock::now_ns;
use bridge::iceoryx2::prelude::*;
use bridge::iceoryx2::waitset::WaitSetRunResult;
use bridge::messages::{PlantState, state_flags};
use bridge::{DeliveryMode, Receiver, Role, RunNamespace, Sender, WireMessage};

use runtime::latency::LatencyStats;
use runtime::timing::{PeerTiming, process_usage};

use crate::error::PeerError;

/// How a peer process runs.
#[derive(Debug, Clone)]
pub struct PeerOptions {
    /// The run id (namespace).
    pub run_id: String,
    /// Lockstep (block while the plant's buffer is full) or real-time (never block).
    pub mode: DeliveryMode,
    /// Silence from the plant longer than this is a fault.
    pub timeout: Duration,
    /// Where to write `timing_<role>.json` (none: not written).
    pub out: Option<PathBuf>,
    /// Binary name, for the report.
    pub binary: String,
    /// The real-time setup applied in this process, for the report.
    pub rt: runtime::rt::RtReport,
    /// Wake on this period and answer the newest state, instead of on each state's notify
    /// (`None`). Such a peer holds no listener on the state's event, so the plant's notify
    /// wakes one process fewer a tick; a plant silent for `timeout` is still a fault.
    pub every: Option<Duration>,
}

/// Answers plant states until the plant marks the run finished: each wake drains the
/// state buffer, answers the newest state with `answer(state)`, stamps the echo and send
/// times, and publishes it. Returns the timing report (also written to `out`).
pub fn answer_states<T, F>(
    role: Role,
    opts: &PeerOptions,
    mut answer: F,
) -> Result<PeerTiming, PeerError>
where
    T: WireMessage + Stamped,
    F: FnMut(&PlantState) -> T,
{
    let start_ns = now_ns();
    let (cpu0, _) = process_usage();
    let ns = RunNamespace::new(&opts.run_id)?;
    let node = bridge::create_node(&ns, role)?;
    let wake = match opts.every {
        None => bridge::Wake::Listen,
        Some(_) => bridge::Wake::Poll,
    };
    let states: Receiver<PlantState> = Receiver::open_with(&node, &ns, wake)?;
    let sender: Sender<T> = Sender::open(&node, &ns, opts.mode)?;
    let waitset = WaitSetBuilder::new()
        .create::<ipc::Service>()
        .map_err(|e| PeerError::WaitSet(format!("{e:?}")))?;
    let ws = |e| PeerError::WaitSet(format!("{e:?}"));
    // One of the two: the state's listener with a deadline, or a period.
    let deadline = match opts.every {
        None => Some(
            waitset
                .attach_deadline(states.listener()?, opts.timeout)
                .map_err(ws)?,
        ),
        Some(_) => None,
    };
    let interval = match opts.every {
        Some(period) => Some(waitset.attach_interval(period).map_err(ws)?),
        None => None,
    };
    // On a period, silence is timed here (the deadline of a listener does it otherwise).
    let mut last_state_ns = now_ns();
    let (mut compute, mut wake) = (LatencyStats::new(), LatencyStats::new());
    let (mut answered, mut skipped) = (0u64, 0u64);
    let mut last_tick = None;
    let mut outcome: Option<Result<(), PeerError>> = None;
    while outcome.is_none() {
        let r = waitset.wait_and_process_once(|id| {
            let woken = deadline.as_ref().is_some_and(|g| id.has_event_from(g))
                || interval.as_ref().is_some_and(|g| id.has_event_from(g));
            if woken {
                let mut step = || -> Result<bool, PeerError> {
                    let ev = states.drain_events()?;
                    if ev.peers_dead > 0 {
                        return Err(PeerError::PlantGone(opts.run_id.clone()));
                    }
                    let Some(latest) = states.recv_latest()? else {
                        let silent_ns = now_ns().saturating_sub(last_state_ns);
                        if opts.every.is_some() && silent_ns > opts.timeout.as_nanos() as u64 {
                            return Err(PeerError::PlantSilent {
                                timeout_ms: opts.timeout.as_millis() as u64,
                                last_tick,
                            });
                        }
                        return Ok(false);
                    };
                    last_state_ns = now_ns();
                    let s = latest.sample;
                    let t0 = now_ns();
                    if s.publish_ns > 0 {
                        wake.record_ns(t0.saturating_sub(s.publish_ns));
                    }
                    skipped += latest.drained as u64 - 1;
                    let mut msg = answer(&s);
                    msg.stamp(s.publish_ns, now_ns());
                    compute.record_ns(now_ns().saturating_sub(t0));
                    sender.send(&msg)?;
                    answered += 1;
                    last_tick = Some(s.tick);
                    Ok(s.flags & state_flags::FINISHED != 0)
                };
                match step() {
                    Ok(true) => outcome = Some(Ok(())),
                    Ok(false) => {}
                    Err(e) => outcome = Some(Err(e)),
                }
            } else if deadline.as_ref().is_some_and(|g| id.has_missed_deadline(g)) {
                outcome = Some(Err(PeerError::PlantSilent {
                    timeout_ms: opts.timeout.as_millis() as u64,
                    last_tick,
                }));
            }
            CallbackProgression::Continue
        });
        match r {
            // An interrupted wait is a stop request only if SIGINT/SIGTERM arrived (SIGCONT
            // after SIGSTOP, for one, also interrupts it).
            Ok(WaitSetRunResult::TerminationRequest) => {
                tracing::info!("{}: stopped by signal", opts.binary);
                outcome = Some(Ok(()));
            }
            Ok(WaitSetRunResult::Interrupt) if bridge::termination_requested(&node) => {
                tracing::info!("{}: stopped by signal", opts.binary);
                outcome = Some(Ok(()));
            }
            Ok(_) => {}
            Err(e) => outcome = Some(Err(PeerError::WaitSet(format!("{e:?}")))),
        }
    }
    let wall_s = (now_ns() - start_ns) as f64 * 1e-9;
    let (cpu1, rss) = process_usage();
    let report = PeerTiming {
        role: role.as_str().to_string(),
        binary: opts.binary.clone(),
        pid: std::process::id(),
        answered,
        skipped_states: skipped,
        compute_us: compute.summary(),
        wake_latency_us: wake.summary(),
        wall_s,
        cpu_share: (cpu1 - cpu0) / wall_s.max(1e-9),
        max_rss_kib: rss,
        rt: opts.rt.clone(),
    };
    // A peer that answered nothing (a restart that came as the run ended) leaves the report
    // of the process before it in place.
    if let Some(dir) = opts.out.as_ref().filter(|_| answered > 0) {
        write_report(dir, &report)?;
    }
    outcome.unwrap_or(Ok(())).map(|()| report)
}

fn write_report(dir: &Path, r: &PeerTiming) -> Result<(), PeerError> {
    let path = dir.join(format!("timing_{}.json", r.role));
    let text = serde_json::to_string_pretty(r).unwrap_or_default();
    std::fs::write(&path, text + "\n").map_err(|source| PeerError::Report { path, source })
}

/// An answer message that echoes the state's publication time and carries its send time.
pub trait Stamped {
    /// Sets the echo and send times, ns.
    fn stamp(&mut self, state_publish_ns: u64, sent_ns: u64);
}

impl Stamped for bridge::messages::PilotCommand {
    fn stamp(&mut self, state_publish_ns: u64, sent_ns: u64) {
        self.state_publish_ns = state_publish_ns;
        self.sent_ns = sent_ns;
    }
}

impl Stamped for bridge::messages::WindSample {
    fn stamp(&mut self, state_publish_ns: u64, sent_ns: u64) {
        self.state_publish_ns = state_publish_ns;
        self.sent_ns = sent_ns;
    }
}
