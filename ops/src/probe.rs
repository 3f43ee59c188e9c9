//! `rollout clockprobe`: the timing floor of this machine, measured the way the plant runs.
//!
//! - a bare absolute-deadline sleep loop at the plant rate (the plant's clock, nothing else),
//! - a bare iceoryx2 ping-pong at the same rate with the plant's message sizes: this process
//!   publishes a `PlantState` (608 bytes) and notifies, a child process answers with a
//!   `PilotCommand` (88 bytes) from the pilot's own loop,
//! - a Unix-socket ping-pong between two threads, as a second transport floor,
//! - the lockstep chain: one state out, a `PilotCommand` (88 bytes) and a `WindSample`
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

use std::collections::BTreeMap;
use std::os::unix::net::UnixDatagram;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use anyhow::{Context, Result, bail};
use bridge::clock::{FixedRateClock, now_ns};
use bridge::messages::{PilotCommand, PlantState, WindSample, state_flags};
use bridge::{CommandReceiver, DeliveryMode, Role, RunNamespace, StateSender, WindReceiver};
use ipc::rt::RtGuard;
use runtime::Mode;
use runtime::latency::{LatencyStats, LatencySummary};
use runtime::rt::{RtMode, RtReport};
use runtime::scenario::Scenario;
use serde::{Deserialize, Serialize};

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
    /// Print one JSON object.
    pub json: bool,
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
    /// A `PilotCommand` (88 bytes), with the pilot's real-time settings.
    Pilot,
    /// A `WindSample` (56 bytes), with the gust's real-time settings.
    Gust,
}

impl AnswerRole {
    fn role(self) -> Role {
        match self {
            AnswerRole::Pilot => Role::Pilot,
            AnswerRole::Gust => Role::Gust,
        }
    }

    fn as_str(self) -> &'static str {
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

/// The real-time request of the probe's processes: the mode and where the settings come from.
#[derive(Debug, Clone)]
struct RtRequest {
    mode: RtMode,
    scenario: PathBuf,
}

impl RtRequest {
    fn of(args: &ProbeOptions) -> Self {
        RtRequest {
            mode: args.rt,
            scenario: args.scenario.clone(),
        }
    }

    /// The arguments that hand this request to an answering process.
    fn child_args(&self) -> Vec<String> {
        match self.mode {
            RtMode::Off => Vec::new(),
            m => vec![
                "--rt".into(),
                m.as_str().into(),
                "--scenario".into(),
                self.scenario.display().to_string(),
            ],
        }
    }

    /// Applies the scenario's settings for `role` in `mode` to the calling thread (and the
    /// process), on `pin` alone if given. The guard must live as long as the measurement.
    fn apply(
        &self,
        role: Role,
        mode: Mode,
        pin: Option<usize>,
    ) -> Result<(Option<RtGuard>, RtReport)> {
        if self.mode == RtMode::Off {
            if let Some(cpu) = pin {
                runtime::rt::pin_to(&[cpu]).with_context(|| format!("pinning to CPU {cpu}"))?;
            }
            let report = RtReport {
                mode: Some(RtMode::Off),
                parts: Vec::new(),
            };
            return Ok((None, report));
        }
        let sc = Scenario::load(&self.scenario, &[])
            .with_context(|| format!("loading {}", self.scenario.display()))?;
        let mut settings = sc
            .realtime
            .settings(role, mode)
            .with_context(|| format!("the [realtime] settings of the {}", role.as_str()))?;
        if let Some(cpu) = pin {
            settings.cpus = vec![cpu];
        }
        let guard = ipc::rt::apply(&settings, self.mode)
            .with_context(|| format!("real-time setup of the probe's {}", role.as_str()))?;
        let report = guard.report.clone();
        Ok((Some(guard), report))
    }
}

/// One answering process of the probe (`rollout clockprobe --answer ROLE`), killed if dropped
/// before [`Answerer::finish`].
struct Answerer {
    child: Option<Child>,
    name: String,
    report: PathBuf,
}

impl Answerer {
    /// Starts the answering process for `role` in namespace `run_id`; `name` keys its
    /// real-time report.
    fn spawn(
        name: &str,
        role: AnswerRole,
        run_id: &str,
        lockstep: bool,
        pin: Option<usize>,
        rt: &RtRequest,
    ) -> Result<Self> {
        let exe = std::env::current_exe().context("locating this binary")?;
        let report = std::env::temp_dir().join(format!(
            "rollout-clockprobe-{}-{name}-rt.json",
            std::process::id()
        ));
        let _ = std::fs::remove_file(&report);
        let mut cmd = Command::new(exe);
        cmd.args(["clockprobe", "--answer", role.as_str(), "--run-id", run_id])
            .arg("--rt-report")
            .arg(&report)
            .args(rt.child_args())
            .stdout(Stdio::null());
        if lockstep {
            cmd.arg("--lockstep");
        }
        if let Some(cpu) = pin {
            cmd.args(["--pin-cpu", &cpu.to_string()]);
        }
        let child = cmd
            .spawn()
            .with_context(|| format!("starting the probe's {name} process"))?;
        Ok(Answerer {
            child: Some(child),
            name: name.to_string(),
            report,
        })
    }

    /// An error if the process has already exited (it cannot answer any more).
    fn check_running(&mut self) -> Result<()> {
        if let Some(child) = self.child.as_mut()
            && let Some(status) = child.try_wait()?
        {
            self.child = None;
            bail!("the probe's {} process exited early ({status})", self.name);
        }
        Ok(())
    }

    /// Waits for the process to exit (after the FINISHED state) and returns its real-time
    /// report, if it wrote one.
    fn finish(mut self) -> Option<RtReport> {
        if let Some(mut child) = self.child.take() {
            match child.wait() {
                Ok(s) if s.success() => {}
                Ok(s) => eprintln!("clockprobe: the {} process exited with {s}", self.name),
                Err(e) => eprintln!("clockprobe: waiting for the {} process: {e}", self.name),
            }
        }
        let text = std::fs::read_to_string(&self.report).ok()?;
        let _ = std::fs::remove_file(&self.report);
        serde_json::from_str(&text).ok()
    }
}

impl Drop for Answerer {
    fn drop(&mut self) {
        if let Some(mut child) = self.child.take() {
            let _ = child.kill();
            let _ = child.wait();
        }
        let _ = std::fs::remove_file(&self.report);
    }
}

/// Waits (sleeping) until `ready()`, failing if an answerer exits or the wait is too long.
fn wait_connected(answerers: &mut [&mut Answerer], ready: impl Fn() -> bool) -> Result<()> {
    let t0 = Instant::now();
    while !ready() {
        for a in answerers.iter_mut() {
            a.check_running()?;
        }
        if t0.elapsed() > CONNECT_TIMEOUT {
            bail!(
                "the probe's answering processes did not connect within {} s",
                CONNECT_TIMEOUT.as_secs()
            );
        }
        std::thread::sleep(Duration::from_millis(5));
    }
    Ok(())
}

/// The bare absolute-deadline loop.
fn sleep_loop(rate_hz: f64, duration: Duration) -> Result<(LatencyStats, u64)> {
    let mut clock = FixedRateClock::new(Duration::from_secs_f64(1.0 / rate_hz))?;
    let mut lat = LatencyStats::new();
    let t0 = Instant::now();
    while t0.elapsed() < duration {
        lat.record_ns(clock.wait_next().lateness_ns);
    }
    Ok((lat, clock.missed_ticks()))
}

/// One tick of the ping-pong: how late the wake was, and the pong's (loop latency, round
/// trip) in ns, or `None` if no pong came within the period.
type PingTick = (u64, Option<(u64, u64)>);

/// The iceoryx2 ping-pong against a child answering process, calling `on_tick` for each tick.
/// Returns the child's real-time report, if it sent one.
fn pingpong_loop(
    rate_hz: f64,
    duration: Duration,
    rt: &RtRequest,
    mut on_tick: impl FnMut(PingTick),
) -> Result<Option<RtReport>> {
    let id = format!("probe{}", std::process::id());
    let ns = RunNamespace::new(&id)?;
    let node = bridge::create_node(&ns, Role::Plant)?;
    let pings = StateSender::open(&node, &ns, DeliveryMode::RealTime)?;
    let pongs = CommandReceiver::open(&node, &ns)?;
    let mut pong = Answerer::spawn("pong", AnswerRole::Pilot, &id, false, None, rt)?;
    wait_connected(&mut [&mut pong], || {
        pings.subscriber_count() >= 1 && pongs.publisher_count() >= 1
    })?;
    pings.update_connections()?;
    let period = Duration::from_secs_f64(1.0 / rate_hz);
    let mut clock = FixedRateClock::new(period)?;
    let t0 = Instant::now();
    let mut tick = 0u64;
    while t0.elapsed() < duration && !bridge::termination_requested(&node) {
        let late = clock.wait_next().lateness_ns;
        let sent = now_ns();
        pings.send(&PlantState {
            tick,
            publish_ns: sent,
            ..PlantState::default()
        })?;
        // Wait for this ping's pong, at most one period.
        let deadline = Instant::now() + period;
        let mut got = None;
        while got.is_none() && Instant::now() < deadline {
            while let Some(c) = pongs.try_recv()? {
                if c.tick == tick {
                    got = Some((
                        c.sent_ns.saturating_sub(c.state_publish_ns),
                        now_ns() - sent,
                    ));
                }
            }
            if got.is_none() {
                pongs.wait_events(deadline.saturating_duration_since(Instant::now()))?;
            }
        }
        on_tick((late, got));
        tick += 1;
    }
    pings.send(&PlantState {
        tick,
        flags: state_flags::FINISHED,
        publish_ns: now_ns(),
        ..PlantState::default()
    })?;
    Ok(pong.finish())
}

fn pingpong(
    rate_hz: f64,
    duration: Duration,
    rt: &RtRequest,
) -> Result<(LatencyStats, LatencyStats, u64, Option<RtReport>)> {
    let (mut loop_lat, mut rtt, mut lost) = (LatencyStats::new(), LatencyStats::new(), 0u64);
    let pong_rt = pingpong_loop(rate_hz, duration, rt, |(_, got)| match got {
        Some((l, r)) => {
            loop_lat.record_ns(l);
            rtt.record_ns(r);
        }
        None => lost += 1,
    })?;
    Ok((loop_lat, rtt, lost, pong_rt))
}

/// What the lockstep chain measured.
struct Chain {
    rounds: u64,
    loop_s: f64,
    round_trip: LatencyStats,
    pilot_rt: Option<RtReport>,
    gust_rt: Option<RtReport>,
}

/// Lockstep: takes answers until both the command and the wind sample for round `k` are in,
/// sleeping on the event of the one still missing (`ipc::peers`'s plant-side wait).
fn wait_for_answers(
    commands: &CommandReceiver,
    winds: &WindReceiver,
    k: u64,
    timeout: Duration,
) -> Result<()> {
    let t0 = Instant::now();
    let (mut cmd, mut wind) = (false, false);
    loop {
        while let Some(c) = commands.try_recv()? {
            cmd |= c.tick == k;
        }
        while let Some(w) = winds.try_recv()? {
            wind |= w.tick == k;
        }
        if cmd && wind {
            return Ok(());
        }
        let left = timeout.saturating_sub(t0.elapsed());
        if left.is_zero() {
            bail!(
                "lockstep chain: no {} answering round {k} within {} ms",
                if cmd { "wind sample" } else { "command" },
                timeout.as_millis()
            );
        }
        if cmd {
            winds.wait_events(left)?;
        } else {
            commands.wait_events(left)?;
        }
    }
}

/// The lockstep chain on `cpu`: this thread and both answering processes pinned there, `rounds`
/// rounds back to back. The thread's affinity is restored afterwards.
fn lockstep_chain(rounds: u64, cpu: usize, rt: &RtRequest) -> Result<Chain> {
    let saved = runtime::rt::current_cpus().context("reading this thread's CPU affinity")?;
    runtime::rt::pin_to(&[cpu])
        .with_context(|| format!("pinning the lockstep chain to CPU {cpu}"))?;
    let chain = chain_rounds(rounds, cpu, rt);
    if let Err(e) = runtime::rt::pin_to(&saved) {
        eprintln!("clockprobe: restoring the CPU affinity: {e}");
    }
    chain
}

/// The bare publish of a real-time plant at `rate_hz`, to the subscribers the plant has: an
/// answering process (the pilot's settings) waiting on the state's listener, and a subscriber
/// that only polls (as the real-time gust does, on its own period; held here). Each tick times
/// only the state's send and notify, then takes what has arrived without waiting (the plant's
/// receivers have no listener in real time). Returns the times and the answerer's real-time
/// report.
fn publish_floor(
    rate_hz: f64,
    duration: Duration,
    rt: &RtRequest,
) -> Result<(LatencyStats, Vec<(String, RtReport)>)> {
    let id = format!("pub{}", std::process::id());
    let ns = RunNamespace::new(&id)?;
    let node = bridge::create_node(&ns, Role::Plant)?;
    let states = StateSender::open(&node, &ns, DeliveryMode::RealTime)?;
    let commands = CommandReceiver::open_with(&node, &ns, bridge::Wake::Poll)?;
    let polled = bridge::StateReceiver::open_with(&node, &ns, bridge::Wake::Poll)?;
    let mut pilot = Answerer::spawn("publish_pilot", AnswerRole::Pilot, &id, false, None, rt)?;
    wait_connected(&mut [&mut pilot], || {
        states.subscriber_count() >= 2 && commands.publisher_count() >= 1
    })?;
    states.update_connections()?;
    let mut clock = FixedRateClock::new(Duration::from_secs_f64(1.0 / rate_hz))?;
    let mut publish = LatencyStats::new();
    let t0 = Instant::now();
    let mut tick = 0u64;
    while t0.elapsed() < duration && !bridge::termination_requested(&node) {
        clock.wait_next();
        let sent = now_ns();
        states.send(&PlantState {
            tick,
            publish_ns: sent,
            ..PlantState::default()
        })?;
        publish.record_ns(now_ns().saturating_sub(sent));
        while commands.try_recv()?.is_some() {}
        while polled.try_recv()?.is_some() {}
        tick += 1;
    }
    states.send(&PlantState {
        tick,
        flags: state_flags::FINISHED,
        publish_ns: now_ns(),
        ..PlantState::default()
    })?;
    let mut reports = Vec::new();
    reports.extend(pilot.finish().map(|r| ("publish_pilot".to_string(), r)));
    Ok((publish, reports))
}

fn chain_rounds(rounds: u64, cpu: usize, rt: &RtRequest) -> Result<Chain> {
    let id = format!("chain{}", std::process::id());
    let ns = RunNamespace::new(&id)?;
    let node = bridge::create_node(&ns, Role::Plant)?;
    let states = StateSender::open(&node, &ns, DeliveryMode::Lockstep)?;
    let commands = CommandReceiver::open(&node, &ns)?;
    let winds = WindReceiver::open(&node, &ns)?;
    let spawn = |name, role| Answerer::spawn(name, role, &id, true, Some(cpu), rt);
    let mut pilot = spawn("chain_pilot", AnswerRole::Pilot)?;
    let mut gust = spawn("chain_gust", AnswerRole::Gust)?;
    wait_connected(&mut [&mut pilot, &mut gust], || {
        states.subscriber_count() >= 2
            && commands.publisher_count() >= 1
            && winds.publisher_count() >= 1
    })?;
    states.update_connections()?;
    let mut round_trip = LatencyStats::new();
    let t0 = Instant::now();
    let mut done = 0u64;
    for k in 0..rounds {
        let sent = now_ns();
        states.send(&PlantState {
            tick: k,
            publish_ns: sent,
            ..PlantState::default()
        })?;
        wait_for_answers(&commands, &winds, k, PEER_TIMEOUT)?;
        round_trip.record_ns(now_ns().saturating_sub(sent));
        done = k + 1;
        if k.is_multiple_of(256) && bridge::termination_requested(&node) {
            break;
        }
    }
    let loop_s = t0.elapsed().as_secs_f64();
    states.send(&PlantState {
        tick: done,
        flags: state_flags::FINISHED,
        publish_ns: now_ns(),
        ..PlantState::default()
    })?;
    Ok(Chain {
        rounds: done,
        loop_s,
        round_trip,
        pilot_rt: pilot.finish(),
        gust_rt: gust.finish(),
    })
}

/// One window of the continuous floor (soak mode), one JSON object per line.
#[derive(Debug, Clone, Default, Serialize, Deserialize)]
pub struct FloorWindow {
    /// Window index from 0.
    pub index: u64,
    /// Bare loop lateness (the ping loop's own wake), us.
    pub sleep_lateness_us: LatencySummary,
    /// Ping published -> pong sent, us.
    pub pingpong_loop_latency_us: LatencySummary,
    /// Pings without a pong.
    pub pingpong_lost: u64,
}

/// Runs the ping loop continuously, writing a [`FloorWindow`] line every `every_s` to `out`.
pub fn continuous(
    rate_hz: f64,
    duration_s: f64,
    every_s: f64,
    out: &std::path::Path,
) -> Result<()> {
    continuous_with(
        rate_hz,
        duration_s,
        every_s,
        out,
        &RtRequest {
            mode: RtMode::Off,
            scenario: PathBuf::from(DEFAULT_SCENARIO),
        },
    )
}

fn continuous_with(
    rate_hz: f64,
    duration_s: f64,
    every_s: f64,
    out: &std::path::Path,
    rt: &RtRequest,
) -> Result<()> {
    let _rt = rt.apply(Role::Plant, Mode::Realtime, None)?;
    let mut file =
        std::fs::File::create(out).with_context(|| format!("creating {}", out.display()))?;
    let every = Duration::from_secs_f64(every_s.max(0.1));
    let (mut late, mut lat, mut lost, mut index) =
        (LatencyStats::new(), LatencyStats::new(), 0u64, 0u64);
    let mut started = Instant::now();
    let mut err = None;
    pingpong_loop(
        rate_hz,
        Duration::from_secs_f64(duration_s),
        rt,
        |(l, got)| {
            late.record_ns(l);
            match got {
                Some((x, _)) => lat.record_ns(x),
                None => lost += 1,
            }
            if started.elapsed() >= every {
                let w = FloorWindow {
                    index,
                    sleep_lateness_us: late.summary(),
                    pingpong_loop_latency_us: lat.summary(),
                    pingpong_lost: lost,
                };
                use std::io::Write as _;
                if let Err(e) = serde_json::to_string(&w).map(|t| writeln!(file, "{t}")) {
                    err = Some(e.to_string());
                }
                (index, lost, started) = (index + 1, 0, Instant::now());
                late.reset();
                lat.reset();
            }
        },
    )?;
    err.map_or(Ok(()), |e| bail!("writing {}: {e}", out.display()))
}

/// An answering process of the probe: applies `role`'s real-time settings (on `pin` alone if
/// given), writes what it got to `rt_report`, and answers states until the FINISHED one.
fn answer(
    run_id: &str,
    role: AnswerRole,
    lockstep: bool,
    pin: Option<usize>,
    rt: &RtRequest,
    rt_report: Option<&Path>,
) -> Result<()> {
    let mode = if lockstep {
        Mode::Lockstep
    } else {
        Mode::Realtime
    };
    let (_guard, report) = rt.apply(role.role(), mode, pin)?;
    if let Some(p) = rt_report {
        std::fs::write(p, serde_json::to_string(&report)?)
            .with_context(|| format!("writing {}", p.display()))?;
    }
    let opts = ipc::answer::PeerOptions {
        run_id: run_id.to_string(),
        mode: mode.delivery(),
        timeout: PEER_TIMEOUT,
        out: None,
        binary: format!("clockprobe --answer {}", role.as_str()),
        rt: report,
        every: None,
    };
    match role {
        AnswerRole::Pilot => {
            ipc::answer::answer_states::<PilotCommand, _>(Role::Pilot, &opts, |s| PilotCommand {
                tick: s.tick,
                seq: s.tick,
                ..PilotCommand::default()
            })?;
        }
        AnswerRole::Gust => {
            ipc::answer::answer_states::<WindSample, _>(Role::Gust, &opts, |s| WindSample {
                tick: s.tick,
                seq: s.tick,
                ..WindSample::default()
            })?;
        }
    }
    Ok(())
}

/// Size of the plant's state message, bytes (the Unix ping-pong's request).
const STATE_BYTES: usize = size_of::<PlantState>();
/// Size of the pilot's command, bytes (the Unix ping-pong's answer).
const COMMAND_BYTES: usize = size_of::<PilotCommand>();

/// A Unix datagram ping-pong between two threads at `rate_hz`, with the plant's message sizes.
fn unix_pingpong(rate_hz: f64, duration: Duration) -> Result<LatencyStats> {
    let (a, b) = UnixDatagram::pair()?;
    let echo = std::thread::spawn(move || -> std::io::Result<()> {
        let mut buf = [0u8; STATE_BYTES];
        loop {
            let n = b.recv(&mut buf)?;
            if n == 1 {
                return Ok(());
            }
            b.send(&buf[..COMMAND_BYTES])?;
        }
    });
    let mut clock = FixedRateClock::new(Duration::from_secs_f64(1.0 / rate_hz))?;
    let mut rtt = LatencyStats::new();
    let msg = [7u8; STATE_BYTES];
    let mut buf = [0u8; STATE_BYTES];
    let t0 = Instant::now();
    while t0.elapsed() < duration {
        clock.wait_next();
        let s = now_ns();
        a.send(&msg)?;
        a.recv(&mut buf)?;
        rtt.record_ns(now_ns() - s);
    }
    a.send(&[0])?;
    echo.join()
        .map_err(|_| anyhow::anyhow!("echo thread panicked"))??;
    Ok(rtt)
}

/// Checks the rate and duration of a measurement.
fn check_args(rate_hz: f64, duration_s: f64) -> Result<()> {
    anyhow::ensure!(
        rate_hz.is_finite() && (1.0..=100_000.0).contains(&rate_hz),
        "--rate-hz must be in [1, 100000], got {rate_hz}"
    );
    anyhow::ensure!(
        duration_s.is_finite() && (0.1..=86_400.0).contains(&duration_s),
        "--duration-s must be in [0.1, 86400], got {duration_s}"
    );
    Ok(())
}

/// Measures the floor: each paced part for `duration_s`, one after the other (no real-time
/// settings, no lockstep chain).
pub fn measure(rate_hz: f64, duration_s: f64) -> Result<Floor> {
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
) -> Result<Floor> {
    check_args(rate_hz, duration_s)?;
    let (_guard, rt_report) = rt.apply(Role::Plant, Mode::Realtime, None)?;
    let cpus = runtime::rt::current_cpus().unwrap_or_default();
    let d = Duration::from_secs_f64(duration_s);
    let (sleep, missed) = sleep_loop(rate_hz, d)?;
    let (loop_lat, rtt, lost, pong_rt) = pingpong(rate_hz, d, rt)?;
    let unix = unix_pingpong(rate_hz, d)?;
    let (publish, publish_rt) = publish_floor(rate_hz, d, rt)?;
    let mut f = Floor {
        rate_hz,
        duration_s,
        sleep_lateness_us: sleep.summary(),
        sleep_missed_ticks: missed,
        pingpong_loop_latency_us: loop_lat.summary(),
        pingpong_round_trip_us: rtt.summary(),
        pingpong_lost: lost,
        unix_round_trip_us: unix.summary(),
        publish_floor_us: publish.summary(),
        rt: rt_report,
        cpus,
        ..Floor::default()
    };
    f.peer_rt.extend(pong_rt.map(|r| ("pong".to_string(), r)));
    f.peer_rt.extend(publish_rt);
    if let Some((rounds, cpu)) = chain.filter(|(rounds, _)| *rounds > 0) {
        let c = lockstep_chain(rounds, cpu, rt)?;
        f.lockstep_chain_cpu = Some(cpu);
        f.lockstep_chain_rounds = c.rounds;
        f.lockstep_chain_rounds_per_s = c.rounds as f64 / c.loop_s.max(1e-9);
        f.lockstep_chain_round_trip_us = c.round_trip.summary();
        f.peer_rt
            .extend(c.pilot_rt.map(|r| ("chain_pilot".to_string(), r)));
        f.peer_rt
            .extend(c.gust_rt.map(|r| ("chain_gust".to_string(), r)));
    }
    Ok(f)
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
/// its answering processes (those two return None).
pub fn run(args: &ProbeOptions) -> Result<Option<Floor>> {
    let rt = RtRequest::of(args);
    if let Some(role) = args.answer {
        let run_id = args.run_id.as_deref().context("--answer needs --run-id")?;
        return answer(
            run_id,
            role,
            args.lockstep,
            args.pin_cpu,
            &rt,
            args.rt_report.as_deref(),
        )
        .map(|()| None);
    }
    if args.continuous {
        let out = args.out.as_deref().context("--continuous needs --out")?;
        return continuous_with(args.rate_hz, args.duration_s, args.report_every_s, out, &rt)
            .map(|()| None);
    }
    let f = measure_with(
        args.rate_hz,
        args.duration_s,
        &rt,
        Some((args.chain_rounds, args.chain_cpu)),
    )?;
    if let Some(p) = args.out.as_deref() {
        let text = serde_json::to_string_pretty(&f)?;
        std::fs::write(p, text + "\n").with_context(|| format!("writing {}", p.display()))?;
    }
    Ok(Some(f))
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
