//! `rollout-plant`: the fixed-rate plant process. Steps the scenario's plant
//! (`plant::run::Runner`, the same code as `rollout simulate`), publishes its state every tick
//! and applies the pilot's commands and the gust's wind.
//!
//! Modes: `realtime` sleeps to absolute deadlines at 1/dt and never blocks on a peer (newest
//! command held, missed deadlines skipped and counted); `lockstep` waits for the command and
//! the wind sample that answer tick k before stepping, as fast as possible. A peer silent
//! past `--peer-timeout-ms` is a fault: the plant stops and exits non-zero naming it.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::{Duration, Instant};

use anyhow::{Context, Result, anyhow, bail};
use bridge::clock::{FixedRateClock, now_ns};
use bridge::iceoryx2::prelude::{Node, ipc};
use bridge::messages::{NO_TICK, PilotCommand, PlantState, WindSample};
use bridge::services::{
    self, CommandReceiver, DeliveryMode, Role, RunNamespace, StateSender, WindReceiver,
};
use bridge::stats::{LatencyStats, PlantTiming, SeqTracker, process_usage};
use clap::{Parser, ValueEnum};
use plant::record;
use plant::run::Runner;
use plant::scenario::Scenario;

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
enum Mode {
    Realtime,
    Lockstep,
}

/// Controls applied while no fresh command arrives (real-time mode).
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
enum Fallback {
    /// Keep the last applied controls.
    Hold,
    /// Neutral surfaces and full brake.
    NeutralBrake,
}

#[derive(Debug, Parser)]
#[command(name = "rollout-plant", about = "The fixed-rate plant process")]
struct Cli {
    /// Scenario file.
    #[arg(long)]
    scenario: PathBuf,
    /// Run id: the iceoryx2 namespace of this run.
    #[arg(long)]
    run_id: String,
    /// realtime (fixed rate, never blocks) or lockstep (waits for every answer).
    #[arg(long, value_enum, default_value = "realtime")]
    mode: Mode,
    /// Output directory: timeseries.csv, summary.json, timing_plant.json.
    #[arg(long)]
    out: PathBuf,
    /// Scenario overrides, KEY=VALUE.
    #[arg(long = "set", value_name = "KEY=VALUE")]
    set: Vec<String>,
    /// A peer silent for longer than this is a fault, ms.
    #[arg(long, default_value_t = 2000)]
    peer_timeout_ms: u64,
    /// Real time: a command older than this many ticks is stale and the fallback takes over.
    #[arg(long, default_value_t = 50)]
    stale_ticks: u64,
    /// Real time: what to do without a fresh command.
    #[arg(long, value_enum, default_value = "neutral-brake")]
    fallback: Fallback,
    /// Real time: also write a timing report every this many seconds of wall time to
    /// OUT/windows_plant.jsonl (0 = only the final report).
    #[arg(long, default_value_t = 0.0)]
    report_every_s: f64,
    /// Lockstep only: also sleep to each tick's absolute deadline (run at the scenario rate).
    #[arg(long)]
    pace: bool,
    /// How long to wait for the pilot and gust to connect, ms.
    #[arg(long, default_value_t = 20_000)]
    start_timeout_ms: u64,
}

/// Channel capacity of the recorder thread, rows.
const RECORDER_QUEUE: usize = 1 << 16;

struct Io {
    states: StateSender,
    commands: CommandReceiver,
    winds: WindReceiver,
}

/// Everything a tick loop talks to.
struct Link<'a> {
    io: &'a Io,
    rec: &'a Recorder,
    ns: &'a RunNamespace,
    node: &'a Node<ipc::Service>,
    /// A peer silent for longer is a fault.
    timeout: Duration,
}

#[derive(Default)]
struct Books {
    lateness: LatencyStats,
    compute: LatencyStats,
    loop_latency: LatencyStats,
    wind_latency: LatencyStats,
    commands: SeqTracker,
    winds: SeqTracker,
    fresh: u64,
    late: u64,
    without: u64,
    rows: u64,
    dropped: u64,
    fallback_ticks: u64,
    events: Vec<bridge::stats::FaultEvent>,
    past_pilots: bridge::stats::SeqReport,
    window: Option<Window>,
    pilot_pid: Option<u32>,
    started: Option<Instant>,
}

/// The running window of a periodic report (soak mode).
struct Window {
    every: Duration,
    file: std::fs::File,
    started: Instant,
    index: u64,
    lateness: LatencyStats,
    compute: LatencyStats,
    loop_latency: LatencyStats,
    ticks: u64,
    late_at_start: u64,
    missed_at_start: u64,
    overruns_at_start: u64,
    cpu_at_start: std::collections::HashMap<i32, f64>,
}

impl Books {
    /// Closes the window if its time is up and writes its line.
    fn maybe_report(&mut self, ns: &RunNamespace, clock: &FixedRateClock) -> Result<()> {
        if self
            .window
            .as_ref()
            .is_none_or(|w| w.started.elapsed() < w.every)
        {
            return Ok(());
        }
        let (lost_commands, lost_winds) = (self.command_report().lost, self.winds.report().lost);
        let Some(w) = self.window.as_mut() else {
            return Ok(());
        };
        let elapsed = w.started.elapsed();
        let wall = elapsed.as_secs_f64();
        let mut processes = Vec::new();
        for n in services::list_nodes(ns)?.into_iter().filter(|n| n.alive) {
            if let Some((cpu, rss)) = bridge::stats::proc_usage(n.pid) {
                let before = w.cpu_at_start.insert(n.pid, cpu).unwrap_or(cpu);
                processes.push(bridge::stats::ProcessSample {
                    name: n.name,
                    pid: n.pid,
                    cpu_share: (cpu - before) / wall,
                    rss_kib: rss,
                });
            }
        }
        let report = bridge::stats::WindowReport {
            index: w.index,
            wall_s: self.started.map_or(0.0, |t| t.elapsed().as_secs_f64()),
            ticks: w.ticks,
            tick_lateness_us: w.lateness.summary(),
            step_compute_us: w.compute.summary(),
            loop_latency_us: w.loop_latency.summary(),
            missed_ticks: clock.missed_ticks() - w.missed_at_start,
            overruns: clock.overruns() - w.overruns_at_start,
            late_commands: self.late - w.late_at_start,
            lost_commands,
            lost_winds,
            rows_dropped: self.dropped,
            processes,
        };
        writeln!(w.file, "{}", serde_json::to_string(&report)?)?;
        w.index += 1;
        w.started = Instant::now();
        w.ticks = 0;
        w.lateness.reset();
        w.compute.reset();
        w.loop_latency.reset();
        w.late_at_start = self.late;
        w.missed_at_start = clock.missed_ticks();
        w.overruns_at_start = clock.overruns();
        Ok(())
    }

    fn event(&mut self, runner: &Runner, kind: &str, detail: String) {
        let wall_ms = self
            .started
            .map_or(0.0, |t| t.elapsed().as_secs_f64() * 1e3);
        tracing::warn!(tick = runner.tick(), "{kind}: {detail}");
        self.events.push(bridge::stats::FaultEvent {
            tick: runner.tick(),
            time_s: runner.plant.time_s,
            wall_ms,
            kind: kind.to_string(),
            detail,
        });
    }

    /// A refused command: the first is an event, the rest are counted (a hostile pilot must
    /// not flood the log or the report).
    fn rejected(&mut self, runner: &Runner, e: &bridge::messages::CommandRejection) {
        if !self.events.iter().any(|ev| ev.kind == "command_rejected") {
            self.event(
                runner,
                "command_rejected",
                format!("{e}; previous controls held, further ones only counted"),
            );
        }
    }

    /// The commands' sequence accounting over every pilot of the run.
    fn command_report(&self) -> bridge::stats::SeqReport {
        let mut r = self.past_pilots;
        r.absorb(&self.commands.report());
        r
    }

    fn note_command(&mut self, c: &PilotCommand) {
        // A new pilot process numbers its commands from 0 again.
        if self.pilot_pid.is_some_and(|p| p != c.pilot_pid) {
            self.past_pilots.absorb(&self.commands.report());
            self.commands = SeqTracker::new();
        }
        self.pilot_pid = Some(c.pilot_pid);
        self.commands.record(c.seq);
        if c.state_publish_ns > 0 && c.sent_ns >= c.state_publish_ns {
            self.loop_latency.record_ns(c.sent_ns - c.state_publish_ns);
            if let Some(w) = self.window.as_mut() {
                w.loop_latency.record_ns(c.sent_ns - c.state_publish_ns);
            }
        }
    }
    fn note_wind(&mut self, w: &WindSample) {
        self.winds.record(w.seq);
        if w.state_publish_ns > 0 && w.sent_ns >= w.state_publish_ns {
            self.wind_latency.record_ns(w.sent_ns - w.state_publish_ns);
        }
    }
    fn note_freshness(&mut self, tick: u64, command_tick: u64) {
        if command_tick == NO_TICK {
            self.without += 1;
        } else if command_tick + 1 >= tick {
            self.fresh += 1;
        } else {
            self.late += 1;
        }
    }
}

struct Recorder {
    tx: crossbeam_channel::Sender<PlantState>,
    thread: std::thread::JoinHandle<std::io::Result<()>>,
}

impl Recorder {
    fn start(path: &Path, wheels: usize) -> Result<Self> {
        let file =
            std::fs::File::create(path).with_context(|| format!("creating {}", path.display()))?;
        let (tx, rx) = crossbeam_channel::bounded::<PlantState>(RECORDER_QUEUE);
        let thread = std::thread::Builder::new()
            .name("recorder".into())
            .spawn(move || {
                let mut w = std::io::BufWriter::new(file);
                w.write_all(record::header(wheels).as_bytes())?;
                let mut line = String::new();
                for m in rx {
                    line.clear();
                    record::push_row(&mut line, &m);
                    w.write_all(line.as_bytes())?;
                }
                w.flush()
            })?;
        Ok(Recorder { tx, thread })
    }

    fn finish(self) -> Result<()> {
        drop(self.tx);
        self.thread
            .join()
            .map_err(|_| anyhow!("the recorder thread panicked"))?
            .context("writing timeseries.csv")
    }
}

fn main() -> ExitCode {
    tracing_subscriber::fmt()
        .with_env_filter(
            tracing_subscriber::EnvFilter::try_from_default_env().unwrap_or_else(|_| "info".into()),
        )
        .with_writer(std::io::stderr)
        .init();
    let cli = Cli::parse();
    services::quiet_transport_logs();
    match run(&cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("rollout-plant: error: {e:#}");
            ExitCode::from(plant::config::exit_code(e.chain()))
        }
    }
}

fn run(cli: &Cli) -> Result<()> {
    let start = Instant::now();
    let (cpu0, _) = process_usage();
    let sc = Scenario::load(&cli.scenario, &cli.set)?;
    let mut runner = Runner::new(&sc).with_context(|| format!("setting up {}", sc.name))?;
    std::fs::create_dir_all(&cli.out).with_context(|| format!("creating {}", cli.out.display()))?;

    let ns = RunNamespace::new(&cli.run_id)?;
    let cleaned = services::cleanup_dead_nodes()?;
    if !cleaned.removed.is_empty() {
        tracing::info!(
            "removed stale resources of dead nodes: {:?}",
            cleaned.removed
        );
    }
    let node = services::create_node(&ns, Role::Plant)?;
    let mode = match cli.mode {
        Mode::Realtime => DeliveryMode::RealTime,
        Mode::Lockstep => DeliveryMode::Lockstep,
    };
    let io = Io {
        states: StateSender::open(&node, &ns, mode)?,
        commands: CommandReceiver::open(&node, &ns)?,
        winds: WindReceiver::open(&node, &ns)?,
    };
    wait_for_peers(&io, Duration::from_millis(cli.start_timeout_ms))?;
    tracing::info!(run = %cli.run_id, mode = ?cli.mode, ticks = runner.steps(), "peers connected, running");

    let recorder = Recorder::start(&cli.out.join("timeseries.csv"), runner.plant.gear_count())?;
    let mut books = Books {
        commands: SeqTracker::new(),
        winds: SeqTracker::new(),
        ..Books::default()
    };
    let timeout = Duration::from_millis(cli.peer_timeout_ms);
    let link = Link {
        io: &io,
        rec: &recorder,
        ns: &ns,
        node: &node,
        timeout,
    };
    let loop_start = Instant::now();
    books.started = Some(loop_start);
    if cli.report_every_s > 0.0 {
        let path = cli.out.join("windows_plant.jsonl");
        books.window = Some(Window {
            every: Duration::from_secs_f64(cli.report_every_s),
            file: std::fs::File::create(&path)
                .with_context(|| format!("creating {}", path.display()))?,
            started: loop_start,
            index: 0,
            lateness: LatencyStats::new(),
            compute: LatencyStats::new(),
            loop_latency: LatencyStats::new(),
            ticks: 0,
            late_at_start: 0,
            missed_at_start: 0,
            overruns_at_start: 0,
            cpu_at_start: std::collections::HashMap::new(),
        });
    }
    let result = match cli.mode {
        Mode::Lockstep => lockstep(&mut runner, &link, &mut books, cli.pace),
        Mode::Realtime => realtime(
            &mut runner,
            &link,
            &mut books,
            cli.stale_ticks,
            cli.fallback,
        ),
    };
    // Tell the peers the run is over, whatever happened.
    let mut last = runner.state_message();
    last.flags |= bridge::messages::state_flags::FINISHED;
    last.publish_ns = now_ns();
    let _ = io.states.send(&last);
    let loop_s = loop_start.elapsed().as_secs_f64();
    let (missed, overruns) = result.as_ref().map_or((0, 0), |c| *c);
    recorder.finish()?;

    let summary = runner.summary();
    std::fs::write(
        cli.out.join("summary.json"),
        serde_json::to_string_pretty(&summary)? + "\n",
    )?;
    let wall_s = start.elapsed().as_secs_f64();
    let (cpu1, rss) = process_usage();
    let timing = PlantTiming {
        mode: format!("{:?}", cli.mode).to_lowercase(),
        rate_hz: 1.0 / sc.dt_s,
        ticks: runner.tick(),
        tick_lateness_us: books.lateness.summary(),
        step_compute_us: books.compute.summary(),
        loop_latency_us: books.loop_latency.summary(),
        wind_latency_us: books.wind_latency.summary(),
        ticks_fresh_command: books.fresh,
        ticks_late_command: books.late,
        ticks_without_command: books.without,
        missed_ticks: missed,
        overruns,
        commands: books.command_report(),
        winds: books.winds.report(),
        rows_recorded: books.rows,
        rows_dropped: books.dropped,
        rejected_commands: summary.rejected_commands,
        clamped_commands: summary.clamped_commands,
        fallback_ticks: books.fallback_ticks,
        events: books.events.clone(),
        loop_s,
        wall_s,
        cpu_share: (cpu1 - cpu0) / wall_s.max(1e-9),
        max_rss_kib: rss,
    };
    std::fs::write(
        cli.out.join("timing_plant.json"),
        serde_json::to_string_pretty(&timing)? + "\n",
    )?;
    result.map(|_| ())
}

/// Waits (sleeping, not spinning) until a pilot and a gust process are connected.
fn wait_for_peers(io: &Io, limit: Duration) -> Result<()> {
    let t0 = Instant::now();
    loop {
        let pilot = io.commands.publisher_count() >= 1;
        let gust = io.winds.publisher_count() >= 1;
        if pilot && gust && io.states.subscriber_count() >= 2 {
            io.states.update_connections()?;
            return Ok(());
        }
        if t0.elapsed() > limit {
            let missing: Vec<&str> = [(!pilot).then_some("pilot"), (!gust).then_some("gust")]
                .into_iter()
                .flatten()
                .collect();
            bail!(
                "{} did not connect within {} ms",
                if missing.is_empty() {
                    "a state subscriber".to_string()
                } else {
                    missing.join(" and ")
                },
                limit.as_millis()
            );
        }
        std::thread::sleep(Duration::from_millis(5));
    }
}

fn silent(role: &str, ns: &RunNamespace, r: Role, tick: u64, waited: Duration) -> anyhow::Error {
    let alive = services::peer_alive(ns, r).unwrap_or(false);
    anyhow!(
        "the {role} process sent nothing for tick {tick} within {} ms ({})",
        waited.as_millis(),
        if alive {
            "it is alive but silent"
        } else {
            "its node is gone: it died or exited"
        }
    )
}

fn publish(runner: &Runner, io: &Io) -> Result<()> {
    let mut m = runner.state_message();
    m.publish_ns = now_ns();
    io.states.send(&m)?;
    Ok(())
}

fn record(runner: &Runner, rec: &Recorder, books: &mut Books, block: bool) {
    if !runner.record_due() {
        return;
    }
    let m = runner.state_message();
    let sent = if block {
        rec.tx.send(m).is_ok()
    } else {
        rec.tx.try_send(m).is_ok()
    };
    if sent {
        books.rows += 1;
    } else {
        books.dropped += 1;
    }
}

/// Lockstep: tick k waits for the command and wind sample that echo k.
fn lockstep(runner: &mut Runner, link: &Link, books: &mut Books, pace: bool) -> Result<(u64, u64)> {
    let Link {
        io,
        rec,
        ns,
        node,
        timeout,
    } = *link;
    let mut clock = if pace {
        Some(FixedRateClock::new(Duration::from_secs_f64(runner.dt_s()))?)
    } else {
        None
    };
    while !runner.done() {
        if let Some(c) = clock.as_mut() {
            books.lateness.record_ns(c.wait_next().lateness_ns);
        }
        let k = runner.tick();
        if k.is_multiple_of(256) && services::termination_requested(node) {
            tracing::info!("stopped by signal at tick {k}");
            break;
        }
        publish(runner, io)?;
        let t_wait = Instant::now();
        let (mut cmd, mut wind): (Option<PilotCommand>, Option<WindSample>) = (None, None);
        while cmd.is_none() || wind.is_none() {
            while let Some(c) = io.commands.try_recv()? {
                books.note_command(&c);
                if c.tick == k {
                    cmd = Some(c);
                }
            }
            while let Some(w) = io.winds.try_recv()? {
                books.note_wind(&w);
                if w.tick == k {
                    wind = Some(w);
                }
            }
            if cmd.is_some() && wind.is_some() {
                break;
            }
            let left = timeout.saturating_sub(t_wait.elapsed());
            if left.is_zero() {
                return Err(if cmd.is_none() {
                    silent("pilot", ns, Role::Pilot, k, timeout)
                } else {
                    silent("gust", ns, Role::Gust, k, timeout)
                });
            }
            if cmd.is_none() {
                io.commands.wait_events(left)?;
            } else {
                io.winds.wait_events(left)?;
            }
        }
        let t0 = now_ns();
        if let (Some(c), Some(w)) = (cmd, wind) {
            runner.apply_wind(&w);
            if let Err(e) = runner.apply_command(&c) {
                books.rejected(runner, &e);
            }
        }
        books.note_freshness(k, runner.command_tick());
        record(runner, rec, books, true);
        runner.advance();
        books.compute.record_ns(now_ns() - t0);
    }
    Ok(clock.map_or((0, 0), |c| (c.missed_ticks(), c.overruns())))
}

/// Real time: absolute deadlines at 1/dt; never blocks on a peer.
/// Real time: absolute deadlines at 1/dt; never blocks on a peer. A pilot whose newest
/// command is more than `stale_ticks` old (silent, hung or dead) is replaced by the fallback
/// until a fresh command arrives, from it or from a new pilot process.
fn realtime(
    runner: &mut Runner,
    link: &Link,
    books: &mut Books,
    stale_ticks: u64,
    fallback: Fallback,
) -> Result<(u64, u64)> {
    let Link {
        io, rec, ns, node, ..
    } = *link;
    let mut clock = FixedRateClock::new(Duration::from_secs_f64(runner.dt_s()))?;
    let (mut in_fallback, mut wind_stale, mut pilot_alive) = (false, false, true);
    while !runner.done() {
        let wake = clock.wait_next();
        books.lateness.record_ns(wake.lateness_ns);
        if let Some(w) = books.window.as_mut() {
            w.lateness.record_ns(wake.lateness_ns);
            w.ticks += 1;
        }
        let k = runner.tick();
        if services::termination_requested(node) {
            tracing::info!("stopped by signal at tick {k}");
            break;
        }
        books.maybe_report(ns, &clock)?;
        let t0 = now_ns();
        let fresh = |tick: u64| tick.saturating_add(stale_ticks) >= k;
        let mut newest: Option<PilotCommand> = None;
        while let Some(c) = io.commands.try_recv()? {
            if books.pilot_pid.is_some_and(|p| p != c.pilot_pid) {
                let from = books.pilot_pid.unwrap_or(0);
                books.event(
                    runner,
                    "pilot_handover",
                    format!("pilot pid {from} -> {}", c.pilot_pid),
                );
            }
            books.note_command(&c);
            if newest.is_none_or(|n| c.tick >= n.tick) {
                newest = Some(c);
            }
        }
        if let Some(c) = newest.filter(|c| fresh(c.tick)) {
            match runner.apply_command(&c) {
                Ok(_) => {
                    if in_fallback {
                        in_fallback = false;
                        runner.set_fallback(false);
                        books.event(
                            runner,
                            "pilot_recovered",
                            format!("fresh command from pid {}", c.pilot_pid),
                        );
                    }
                }
                Err(e) => books.event(
                    runner,
                    "command_rejected",
                    format!("{e}; previous controls held"),
                ),
            }
        }
        let mut newest_w: Option<WindSample> = None;
        while let Some(w) = io.winds.try_recv()? {
            books.note_wind(&w);
            if newest_w.is_none_or(|n| w.tick >= n.tick) {
                newest_w = Some(w);
            }
        }
        if let Some(w) = newest_w {
            runner.apply_wind(&w);
            if wind_stale {
                wind_stale = false;
                books.event(
                    runner,
                    "gust_recovered",
                    format!("wind for tick {}", w.tick),
                );
            }
        }
        let _ = io.commands.drain_events()?;
        let _ = io.winds.drain_events()?;
        // Dead-node detection, four times a second: a killed pilot is silent to a publisher.
        if k.is_multiple_of(250) {
            let alive = services::peer_alive(ns, Role::Pilot).unwrap_or(true);
            if pilot_alive && !alive {
                books.event(runner, "pilot_dead", "the pilot's node is gone".into());
            }
            pilot_alive = alive;
        }
        let cmd_tick = runner.command_tick();
        if !in_fallback && k > stale_ticks && (cmd_tick == NO_TICK || !fresh(cmd_tick)) {
            in_fallback = true;
            runner.set_fallback(true);
            let heard = if cmd_tick == NO_TICK {
                "none".to_string()
            } else {
                cmd_tick.to_string()
            };
            books.event(
                runner,
                "pilot_stale",
                format!(
                    "no command newer than {stale_ticks} ticks (last answered tick {heard}, node {}); fallback {fallback:?}",
                    if pilot_alive { "alive" } else { "gone" }
                ),
            );
            if fallback == Fallback::NeutralBrake {
                runner.apply_fallback_controls(plant::aero::Controls {
                    brake: 1.0,
                    ..plant::aero::Controls::default()
                });
            }
        }
        if !wind_stale && runner.wind_tick() != NO_TICK && !fresh(runner.wind_tick()) {
            wind_stale = true;
            books.event(
                runner,
                "gust_stale",
                format!("no wind newer than {stale_ticks} ticks; last wind held"),
            );
        }
        if in_fallback {
            books.fallback_ticks += 1;
        }
        books.note_freshness(k, runner.command_tick());
        publish(runner, io)?;
        record(runner, rec, books, false);
        runner.advance();
        let dt = now_ns() - t0;
        books.compute.record_ns(dt);
        if let Some(w) = books.window.as_mut() {
            w.compute.record_ns(dt);
        }
    }
    Ok((clock.missed_ticks(), clock.overruns()))
}
