//! The `rollout-plant` program: the scenario's plant at a fixed rate (real time) or in
//! lockstep with its peers, through the one tick loop; the recorder thread writes
//! `timeseries.csv` and another the run log `run.mcap` ([`runtime::runlog`]); at the end
//! `summary.json` and `timing_plant.json`.

use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use bridge::clock::FixedRateClock;
use bridge::{Role, RunNamespace};

use runtime::Mode;
use runtime::error::RuntimeError;
use runtime::faults::{DEFAULT_STALE_TICKS, Fallback, FaultPolicy};
use runtime::record::CsvRecorder;
use runtime::runlog::{Logged, RunEnd, RunLogWriter, RunMeta};
use runtime::scenario::Scenario;
use runtime::sim::Sim;
use runtime::tick::{self, Pace};
use runtime::tick_stats::TickStats;
use runtime::timing::{PlantTiming, process_usage};

use super::RunArgs;
use crate::error::IpcError;
use crate::peers::{IpcPeers, NodeProcesses};

/// The command line of `rollout-plant`.
#[derive(Debug, Clone, clap::Parser)]
#[command(name = "rollout-plant", about = "The fixed-rate plant process")]
pub struct PlantArgs {
    /// Scenario, run id, mode and overrides.
    #[command(flatten)]
    pub run: RunArgs,
    /// Output directory: timeseries.csv, summary.json, timing_plant.json.
    #[arg(long)]
    pub out: PathBuf,
    /// Lockstep: a peer silent for longer than this is a fault, ms.
    #[arg(long, default_value_t = 2000)]
    pub peer_timeout_ms: u64,
    /// A command older than this many ticks is stale and the fallback takes over.
    #[arg(long, default_value_t = DEFAULT_STALE_TICKS)]
    pub stale_ticks: u64,
    /// What flies the aircraft without a fresh command.
    #[arg(long, value_parser = crate::args::fallback(), default_value = "neutral-brake")]
    pub fallback: Fallback,
    /// Also write a timing report every this many seconds of wall time to
    /// OUT/windows_plant.jsonl (0 = only the final report).
    #[arg(long, default_value_t = 0.0)]
    pub report_every_s: f64,
    /// Lockstep only: also sleep to each tick's absolute deadline (run at the scenario rate).
    #[arg(long)]
    pub pace: bool,
    /// How long to wait for the pilot and gust to connect, ms.
    #[arg(long, default_value_t = 20_000)]
    pub start_timeout_ms: u64,
    /// Pins the tick thread to these CPUs (a list such as `0` or `0,2-3`) and the run-log
    /// writer to the others the process may use; the CSV recorder goes with the tick, or with
    /// the writer under a real-time tick. The launcher's `--cpus` (lockstep: CPU 0, shared
    /// with the pilot and gust). The scenario's `realtime.plant_cpus`, where `--rt` applies
    /// it, comes after and wins for the tick.
    #[arg(long, value_name = "LIST")]
    pub tick_cpus: Option<String>,
}

/// Runs the plant process to the end of the scenario (or a stop request).
pub fn run(args: &PlantArgs) -> Result<(), IpcError> {
    let start = Instant::now();
    let (cpu0, _) = process_usage();
    let sc = Scenario::load(&args.run.scenario, &args.run.set)?;
    let tick_cpus = match &args.tick_cpus {
        Some(list) => Some(runtime::rt::parse_cpu_list(list)?),
        None => None,
    };
    let mut sim = Sim::new(&sc).map_err(|e| RuntimeError::plant_setup(&sc, e))?;
    create_dir(&args.out)?;
    let mut peers = connect(args)?;
    tracing::info!(run = %args.run.run_id, mode = args.run.mode.as_str(), ticks = sim.steps(), "peers connected, running");

    // The launcher's CPUs for the tick (lockstep: the one the pilot and gust share). The
    // run-log writer, which compresses, runs on the others; so does the CSV recorder under a
    // real-time tick, which would starve it, and otherwise it shares the tick's CPUs (its
    // wake-up then stays on that CPU). The pilot watch keeps every CPU.
    let (mut recorder_cpus, mut writer_cpus) = (Vec::new(), Vec::new());
    if let Some(cpus) = &tick_cpus {
        let all = runtime::rt::current_cpus().unwrap_or_default();
        writer_cpus = all.into_iter().filter(|c| !cpus.contains(c)).collect();
        recorder_cpus = match args.run.real_time_policy(&sc, Role::Plant) {
            true => writer_cpus.clone(),
            false => cpus.clone(),
        };
    }
    let rows = CsvRecorder::start(
        &args.out.join("timeseries.csv"),
        sim.plant.gear_count(),
        sim.plant.engine_states().len(),
        args.run.mode.delivery(),
        &recorder_cpus,
    )?;
    let log = match sc.run_log {
        true => Some(RunLogWriter::start(
            &args.out.join("run.mcap"),
            &run_meta(args, &sc)?,
            sc.dt_s,
            args.run.mode.delivery(),
            &writer_cpus,
        )?),
        false => None,
    };
    let mut recorder = Logged { rows, log };
    let mut stats = tick_stats(args, peers.namespace())?;
    let mut policy = FaultPolicy::new(args.stale_ticks, args.fallback);
    let mut pace = pace(args, &sc)?;
    // Last, so the recorder, run-log and pilot-watch threads keep the default scheduler (and
    // without --tick-cpus, any core).
    let tick_pin = match &tick_cpus {
        Some(cpus) => {
            let part = crate::rt::set_affinity(cpus);
            if !part.applied {
                return Err(runtime::rt::RtError::Refused {
                    part: part.part,
                    requested: format!("tick thread on {}", part.requested),
                    detail: part.detail,
                }
                .into());
            }
            Some(part)
        }
        None => None,
    };
    let mut rt = args.run.apply_rt(&sc, Role::Plant)?;
    rt.report.parts.splice(0..0, tick_pin);
    let loop_start = Instant::now();
    let result = tick::run(
        &mut sim,
        &mut peers,
        &mut recorder,
        &mut policy,
        &mut stats,
        &mut pace,
    );
    // Tell the peers the run is over, whatever happened.
    let _ = peers.send_finished(sim.state_message());
    let loop_s = loop_start.elapsed().as_secs_f64();
    if let Some(log) = recorder.log.take() {
        let end = RunEnd {
            ticks: sim.tick(),
            time_s: sim.plant.time_s,
            log_dropped_ticks: 0,
            rows_dropped: stats.dropped,
        };
        // The launcher's restarts (written while the plant ran), joined with what it saw.
        let path = args.out.join("restarts.jsonl");
        let lines = runtime::timing::restart_lines(&path).unwrap_or_else(|e| {
            tracing::warn!("{}: {e}; the run log keeps no restarts", path.display());
            Vec::new()
        });
        let restarts = runtime::episodes::restart_events(&lines, policy.episodes());
        log.finish(policy.log(), policy.episodes(), &restarts, end)?;
    }
    recorder.rows.finish()?;
    write_json(&args.out.join("summary.json"), &sim.summary())?;
    let wall_s = start.elapsed().as_secs_f64();
    let (cpu1, rss) = process_usage();
    let (missed_ticks, overruns) = pace.missed_and_overruns();
    let timing = PlantTiming {
        mode: args.run.mode.as_str().to_string(),
        rate_hz: 1.0 / sc.dt_s,
        ticks: sim.tick(),
        missed_ticks,
        overruns,
        loop_s,
        wall_s,
        cpu_share: (cpu1 - cpu0) / wall_s.max(1e-9),
        max_rss_kib: rss,
        rt: rt.report.clone(),
        ..PlantTiming::from_run(&sim, &stats, policy)
    };
    write_json(&args.out.join("timing_plant.json"), &timing)?;
    Ok(result?)
}

/// What the run log keeps of this run: the files, the overrides, the mode, the fault policy
/// and the real-time settings.
fn run_meta(args: &PlantArgs, sc: &Scenario) -> Result<RunMeta, IpcError> {
    let realtime = serde_json::json!({
        "table": serde_json::to_value(&sc.realtime)?,
        "rt": args.run.rt.map(|m| format!("{m:?}").to_lowercase()),
        "peer_timeout_ms": args.peer_timeout_ms,
        "pace": args.pace,
        "report_every_s": args.report_every_s,
        "run_id": args.run.run_id,
    });
    Ok(RunMeta::of(
        sc,
        &args.run.set,
        args.run.mode.as_str(),
        args.stale_ticks,
        args.fallback,
        realtime,
    )?)
}

/// Removes what dead nodes left behind, creates the plant's node and waits for the peers.
fn connect(args: &PlantArgs) -> Result<IpcPeers, IpcError> {
    let ns = RunNamespace::new(&args.run.run_id)?;
    let cleaned = bridge::cleanup_dead_nodes()?;
    if !cleaned.removed.is_empty() {
        tracing::info!(
            "removed stale resources of dead nodes: {:?}",
            cleaned.removed
        );
    }
    let node = bridge::create_node(&ns, Role::Plant)?;
    let mut peers = IpcPeers::open(
        node,
        ns,
        args.run.mode,
        Duration::from_millis(args.peer_timeout_ms),
    )?;
    peers.wait_for_peers(Duration::from_millis(args.start_timeout_ms))?;
    Ok(peers)
}

/// Phase timing always; soak windows when asked for.
fn tick_stats(args: &PlantArgs, ns: &RunNamespace) -> Result<TickStats, RuntimeError> {
    let stats = TickStats::measuring().with_status_line();
    if args.report_every_s > 0.0 {
        stats.with_windows(
            Duration::from_secs_f64(args.report_every_s),
            args.out.join("windows_plant.jsonl"),
            Box::new(NodeProcesses(ns.clone())),
        )
    } else {
        Ok(stats)
    }
}

/// Absolute deadlines in real time and in paced lockstep; otherwise as fast as the peers.
fn pace(args: &PlantArgs, sc: &Scenario) -> Result<Pace, RuntimeError> {
    if args.run.mode == Mode::Realtime || args.pace {
        Ok(Pace::Deadlines(FixedRateClock::new(
            Duration::from_secs_f64(sc.dt_s),
        )?))
    } else {
        Ok(Pace::Free)
    }
}

fn create_dir(dir: &Path) -> Result<(), RuntimeError> {
    std::fs::create_dir_all(dir).map_err(|source| RuntimeError::Io {
        path: dir.to_path_buf(),
        source,
    })
}

/// Writes `value` as pretty JSON with a final newline.
pub fn write_json<T: serde::Serialize>(path: &Path, value: &T) -> Result<(), RuntimeError> {
    let text = serde_json::to_string_pretty(value)? + "\n";
    std::fs::write(path, text).map_err(|source| RuntimeError::Io {
        path: path.to_path_buf(),
        source,
    })
}
