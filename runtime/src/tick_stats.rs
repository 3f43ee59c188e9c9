//! What the tick loop measures and counts: lateness, per-tick cost by phase, loop latency,
//! sequence accounting of the answers, command freshness, recorded rows; and, for soaks, a
//! report line per window of wall time.

use std::collections::HashMap;
use std::io::Write as _;
use std::path::PathBuf;
use std::time::{Duration, Instant};

use bridge::messages::{NO_TICK, PilotCommand, WindSample};

use crate::arrival::Arrived;
use crate::episodes::{EPISODES_KEPT, Peer, ProcessAccount};
use crate::error::RuntimeError;
use crate::latency::{LatencyStats, Phase, PhaseStats};
use crate::seen::{AnswerStamps, PeerSeen, PublishTimes};
use crate::seq::{SeqReport, SeqTracker};
use crate::sim::Sim;
use crate::timing::{ProcessSample, WindowReport, proc_usage};

/// The tick loop's measurements and counters over the whole run.
#[derive(Debug, Default)]
pub struct TickStats {
    /// How late each tick woke against its absolute deadline.
    pub lateness: LatencyStats,
    /// Per-tick cost, all phases.
    pub compute: LatencyStats,
    /// Per-tick cost by phase.
    pub phases: PhaseStats,
    /// State published -> the pilot's answer sent (believable stamps only).
    pub loop_latency: LatencyStats,
    /// State published -> the gust's answer sent (believable stamps only).
    pub wind_latency: LatencyStats,
    /// The pilot's timing and counts as the plant measures them.
    pub pilot_seen: PeerSeen,
    /// The gust's timing and counts as the plant measures them.
    pub gust_seen: PeerSeen,
    published: PublishTimes,
    commands: SeqTracker,
    past_pilots: SeqReport,
    pilot_pid: Option<u32>,
    /// Sequence accounting of the wind samples.
    pub winds: SeqTracker,
    past_gusts: SeqReport,
    /// The gust process now answering, numbered from 0 (a sequence number starting again at
    /// 0 is a new process).
    pub gust_process: u64,
    pilot_span: (u64, u64),
    gust_span: (u64, u64),
    accounts: Vec<ProcessAccount>,
    /// Ticks stepped with a command answering the previous (or this) tick.
    pub fresh: u64,
    /// Ticks stepped holding an older command.
    pub late: u64,
    /// Ticks stepped before any command arrived.
    pub without: u64,
    /// Rows the recorder took.
    pub rows: u64,
    /// Rows the recorder could not take in time.
    pub dropped: u64,
    /// Ticks the run log could not take whole in time.
    pub log_dropped: u64,
    /// Ticks flown by the fallback.
    pub fallback_ticks: u64,
    measure_phases: bool,
    window: Option<Window>,
    status: Option<StatusLine>,
    started: Option<Instant>,
}

impl TickStats {
    /// Counters only: the phase clocks are not read and no histogram is allocated until a
    /// value is recorded into it (in-process runs).
    pub fn counting() -> Self {
        TickStats::default()
    }

    /// Counters and the per-phase cost of every tick, every histogram allocated now (the
    /// plant process).
    pub fn measuring() -> Self {
        TickStats {
            measure_phases: true,
            lateness: LatencyStats::new(),
            compute: LatencyStats::new(),
            phases: PhaseStats::new(),
            loop_latency: LatencyStats::new(),
            wind_latency: LatencyStats::new(),
            pilot_seen: PeerSeen::new(),
            gust_seen: PeerSeen::new(),
            published: PublishTimes::allocated(),
            ..TickStats::default()
        }
    }

    /// Also write a [`WindowReport`] line to `file` every `every` of wall time, with the CPU
    /// and memory of the live processes of the run (`processes`).
    pub fn with_windows(
        mut self,
        every: Duration,
        path: PathBuf,
        processes: Box<dyn RunProcesses>,
    ) -> Result<Self, RuntimeError> {
        let file = std::fs::File::create(&path).map_err(|source| RuntimeError::Io {
            path: path.clone(),
            source,
        })?;
        self.window = Some(Window {
            every,
            file,
            path,
            processes,
            started: Instant::now(),
            index: 0,
            lateness: LatencyStats::new(),
            compute: LatencyStats::new(),
            loop_latency: LatencyStats::new(),
            ticks: 0,
            late_at_start: 0,
            missed_at_start: 0,
            overruns_at_start: 0,
            cpu_at_start: HashMap::new(),
        });
        Ok(self)
    }

    /// Also show a status line on stderr: live (rewritten in place) on a terminal, a plain line
    /// every [`PLAIN_STATUS_EVERY`] otherwise.
    pub fn with_status_line(mut self) -> Self {
        // SAFETY: isatty only inspects the descriptor.
        let live = unsafe { libc::isatty(libc::STDERR_FILENO) } == 1;
        self.status = Some(StatusLine {
            live,
            every: if live {
                LIVE_STATUS_EVERY
            } else {
                PLAIN_STATUS_EVERY
            },
            last: Instant::now(),
            shown: false,
        });
        self
    }

    /// Shows the status line if it is due: simulated time of the total, lateness p99 so far,
    /// missed ticks and whether the fallback flies.
    pub(crate) fn maybe_show_status(&mut self, sim: &Sim, missed: u64, in_fallback: bool) {
        let Some(st) = self.status.as_mut() else {
            return;
        };
        if st.last.elapsed() < st.every {
            return;
        }
        st.last = Instant::now();
        let line = format!(
            "t {:.1} / {:.1} s  tick lateness p99 {:.0} us  missed ticks {missed}  fallback {}",
            sim.plant.time_s,
            sim.steps() as f64 * sim.dt_s(),
            self.lateness.quantile_ns(0.99) as f64 * 1e-3,
            if in_fallback { "ON" } else { "off" },
        );
        st.show(&line);
    }

    /// Ends a live status line with a newline, so what follows starts on its own line.
    pub(crate) fn end_status(&mut self) {
        if let Some(st) = self.status.as_mut().filter(|s| s.live && s.shown) {
            eprintln!();
            st.shown = false;
        }
    }

    pub(crate) fn start_clock(&mut self) {
        let now = Instant::now();
        self.started = Some(now);
        if let Some(w) = self.window.as_mut() {
            w.started = now;
        }
    }

    pub(crate) fn measures_phases(&self) -> bool {
        self.measure_phases
    }

    pub(crate) fn note_lateness(&mut self, ns: u64) {
        self.lateness.record_ns(ns);
        if let Some(w) = self.window.as_mut() {
            w.lateness.record_ns(ns);
            w.ticks += 1;
        }
    }

    pub(crate) fn note_phase(&mut self, phase: Phase, ns: u64) {
        self.phases.record_ns(phase, ns);
    }

    pub(crate) fn note_tick_cost(&mut self, ns: u64) {
        if !self.measure_phases {
            return;
        }
        self.compute.record_ns(ns);
        if let Some(w) = self.window.as_mut() {
            w.compute.record_ns(ns);
        }
    }

    pub(crate) fn note_log(&mut self, taken: bool) {
        if !taken {
            self.log_dropped += 1;
        }
    }

    pub(crate) fn note_row(&mut self, taken: bool) {
        if taken {
            self.rows += 1;
        } else {
            self.dropped += 1;
        }
    }

    /// Remembers the publication time of tick `k` (0 in process), to time the answers to it.
    pub(crate) fn note_published(&mut self, k: u64, publish_ns: u64) {
        self.published.note(k, publish_ns);
    }

    /// Accounts for one command arriving at tick `k`: its sequence number (a new pilot
    /// process numbers from 0 again, and gets its own account), its timing as the plant sees
    /// it, and whether it was stale on arrival.
    pub(crate) fn note_command(&mut self, k: u64, a: &Arrived<PilotCommand>, stale: bool) {
        let c = &a.msg;
        if let Some(p) = self.pilot_pid.filter(|p| *p != c.pilot_pid) {
            let r = self.commands.report();
            self.past_pilots.absorb(&r);
            self.close_account(Peer::Pilot, u64::from(p), self.pilot_span, r);
            self.commands = SeqTracker::new();
        }
        if self.pilot_pid != Some(c.pilot_pid) {
            self.pilot_span.0 = k;
        }
        self.pilot_span.1 = k;
        self.pilot_pid = Some(c.pilot_pid);
        self.commands.record(c.seq);
        if stale {
            self.pilot_seen.note_stale();
        }
        let stamps = AnswerStamps {
            tick: c.tick,
            state_publish_ns: c.state_publish_ns,
            sent_ns: c.sent_ns,
            received_ns: a.received_ns,
        };
        if let Some(ns) = self.pilot_seen.note(&stamps, &self.published) {
            self.loop_latency.record_ns(ns);
            if let Some(w) = self.window.as_mut() {
                w.loop_latency.record_ns(ns);
            }
        }
    }

    /// Accounts for one wind sample arriving at tick `k`: its sequence number, its timing as
    /// the plant sees it, whether it was stale on arrival and whether it is finite. Returns
    /// true when it is the first of a new gust process (sequence number 0 after others).
    pub(crate) fn note_wind(&mut self, k: u64, a: &Arrived<WindSample>, stale: bool) -> bool {
        let w = &a.msg;
        let new_process = w.seq == 0 && self.winds.report().highest.is_some();
        if new_process {
            let r = self.winds.report();
            self.past_gusts.absorb(&r);
            self.close_account(Peer::Gust, self.gust_process, self.gust_span, r);
            self.winds = SeqTracker::new();
            self.gust_process += 1;
        }
        if new_process || self.winds.report().highest.is_none() {
            self.gust_span.0 = k;
        }
        self.gust_span.1 = k;
        self.winds.record(w.seq);
        if stale {
            self.gust_seen.note_stale();
        }
        if ![w.wind_x_fps, w.wind_y_fps, w.wind_z_fps]
            .iter()
            .all(|v| v.is_finite())
        {
            self.gust_seen.note_rejected();
        }
        let stamps = AnswerStamps {
            tick: w.tick,
            state_publish_ns: w.state_publish_ns,
            sent_ns: w.sent_ns,
            received_ns: a.received_ns,
        };
        if let Some(ns) = self.gust_seen.note(&stamps, &self.published) {
            self.wind_latency.record_ns(ns);
        }
        new_process
    }

    fn close_account(&mut self, peer: Peer, process: u64, span: (u64, u64), seq: SeqReport) {
        if self.accounts.len() < EPISODES_KEPT {
            self.accounts.push(ProcessAccount {
                peer,
                process,
                first_tick: span.0,
                last_tick: span.1,
                seq,
            });
        }
    }

    /// Every peer process's account: those replaced, then the pilot and the gust answering at
    /// the end.
    pub fn accounts(&self) -> Vec<ProcessAccount> {
        let mut v = self.accounts.clone();
        if let Some(p) = self.pilot_pid {
            v.push(ProcessAccount {
                peer: Peer::Pilot,
                process: u64::from(p),
                first_tick: self.pilot_span.0,
                last_tick: self.pilot_span.1,
                seq: self.commands.report(),
            });
        }
        if self.winds.report().highest.is_some() {
            v.push(ProcessAccount {
                peer: Peer::Gust,
                process: self.gust_process,
                first_tick: self.gust_span.0,
                last_tick: self.gust_span.1,
                seq: self.winds.report(),
            });
        }
        v
    }

    pub(crate) fn note_freshness(&mut self, tick: u64, command_tick: u64) {
        if command_tick == NO_TICK {
            self.without += 1;
        } else if command_tick + 1 >= tick {
            self.fresh += 1;
        } else {
            self.late += 1;
        }
    }

    /// The commands' sequence accounting over every pilot of the run.
    pub fn command_report(&self) -> SeqReport {
        let mut r = self.past_pilots;
        r.absorb(&self.commands.report());
        r
    }

    /// The wind samples' sequence accounting over every gust process of the run.
    pub fn wind_report(&self) -> SeqReport {
        let mut r = self.past_gusts;
        r.absorb(&self.winds.report());
        r
    }

    /// Closes the soak window if its time is up and writes its line.
    pub(crate) fn maybe_report_window(
        &mut self,
        (missed, overruns): (u64, u64),
    ) -> Result<(), RuntimeError> {
        if self
            .window
            .as_ref()
            .is_none_or(|w| w.started.elapsed() < w.every)
        {
            return Ok(());
        }
        let lost_commands = self.command_report().lost;
        let (lost_winds, late, dropped) = (self.winds.report().lost, self.late, self.dropped);
        let wall_s = self.started.map_or(0.0, |t| t.elapsed().as_secs_f64());
        let Some(w) = self.window.as_mut() else {
            return Ok(());
        };
        let report = WindowReport {
            index: w.index,
            wall_s,
            ticks: w.ticks,
            tick_lateness_us: w.lateness.summary(),
            step_compute_us: w.compute.summary(),
            loop_latency_us: w.loop_latency.summary(),
            missed_ticks: missed - w.missed_at_start,
            overruns: overruns - w.overruns_at_start,
            late_commands: late - w.late_at_start,
            lost_commands,
            lost_winds,
            rows_dropped: dropped,
            processes: w.process_samples()?,
        };
        w.write(&report)?;
        w.restart(late, missed, overruns);
        Ok(())
    }
}

/// How often a live status line (on a terminal) is rewritten.
pub const LIVE_STATUS_EVERY: Duration = Duration::from_millis(250);
/// How often a plain status line (not a terminal) is printed.
pub const PLAIN_STATUS_EVERY: Duration = Duration::from_secs(10);

/// The plant's status line on stderr.
#[derive(Debug)]
struct StatusLine {
    live: bool,
    every: Duration,
    last: Instant,
    shown: bool,
}

impl StatusLine {
    fn show(&mut self, line: &str) {
        if self.live {
            // Carriage return and erase-line: the line is rewritten in place.
            eprint!("\r\x1b[K{line}");
        } else {
            eprintln!("rollout-plant: {line}");
        }
        self.shown = true;
    }
}

/// The live processes of a run, for the CPU and memory of each in a [`WindowReport`]: the
/// transport knows them (the `ipc` crate lists the live nodes of the run's namespace).
pub trait RunProcesses: std::fmt::Debug + Send {
    /// Each live process of the run: its name and process id.
    fn live(&self) -> Result<Vec<(String, i32)>, RuntimeError>;
}

/// The running window of a periodic report (soak mode).
#[derive(Debug)]
struct Window {
    every: Duration,
    file: std::fs::File,
    path: PathBuf,
    processes: Box<dyn RunProcesses>,
    started: Instant,
    index: u64,
    lateness: LatencyStats,
    compute: LatencyStats,
    loop_latency: LatencyStats,
    ticks: u64,
    late_at_start: u64,
    missed_at_start: u64,
    overruns_at_start: u64,
    cpu_at_start: HashMap<i32, f64>,
}

impl Window {
    /// CPU share over the window and resident memory of each live process of the run.
    fn process_samples(&mut self) -> Result<Vec<ProcessSample>, RuntimeError> {
        let wall = self.started.elapsed().as_secs_f64();
        let mut out = Vec::new();
        for (name, pid) in self.processes.live()? {
            if let Some((cpu, rss)) = proc_usage(pid) {
                let before = self.cpu_at_start.insert(pid, cpu).unwrap_or(cpu);
                out.push(ProcessSample {
                    name,
                    pid,
                    cpu_share: (cpu - before) / wall,
                    rss_kib: rss,
                });
            }
        }
        Ok(out)
    }

    fn write(&mut self, report: &WindowReport) -> Result<(), RuntimeError> {
        let line = serde_json::to_string(report)?;
        writeln!(self.file, "{line}").map_err(|source| RuntimeError::Io {
            path: self.path.clone(),
            source,
        })
    }

    fn restart(&mut self, late: u64, missed: u64, overruns: u64) {
        self.index += 1;
        self.started = Instant::now();
        self.ticks = 0;
        self.lateness.reset();
        self.compute.reset();
        self.loop_latency.reset();
        self.late_at_start = late;
        self.missed_at_start = missed;
        self.overruns_at_start = overruns;
    }
}

impl crate::timing::PlantTiming {
    /// The report of a run's counters and percentiles (the process fills in its own wall
    /// time, CPU, memory and clock counts).
    pub fn from_run(
        sim: &crate::sim::Sim,
        stats: &TickStats,
        policy: crate::faults::FaultPolicy,
    ) -> Self {
        let (faults, faults_episodes) = policy.into_records();
        let summary = sim.summary();
        crate::timing::PlantTiming {
            ticks: sim.tick(),
            tick_lateness_us: stats.lateness.summary(),
            step_compute_us: stats.compute.summary(),
            phases_us: stats.phases.summary(),
            loop_latency_us: stats.loop_latency.summary(),
            wind_latency_us: stats.wind_latency.summary(),
            pilot_as_seen_by_plant: stats.pilot_seen.report(),
            gust_as_seen_by_plant: stats.gust_seen.report(),
            ticks_fresh_command: stats.fresh,
            ticks_late_command: stats.late,
            ticks_without_command: stats.without,
            commands: stats.command_report(),
            winds: stats.wind_report(),
            processes: stats.accounts(),
            episodes: faults_episodes,
            rows_recorded: stats.rows,
            rows_dropped: stats.dropped,
            log_dropped_ticks: stats.log_dropped,
            rejected_commands: summary.rejected_commands,
            clamped_commands: summary.clamped_commands,
            fallback_ticks: stats.fallback_ticks,
            faults,
            ..Default::default()
        }
    }
}
