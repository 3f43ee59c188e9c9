//! In-process peers and the batch run of `rollout simulate`: the pilot and gust tasks linked
//! into the tick loop, no transport. Tick for tick what the plant process does in lockstep.

use std::path::Path;

use bridge::DeliveryMode;
use bridge::messages::PlantState;
use pilot_model::{PilotConfig, PilotContext};

use crate::error::RuntimeError;
use crate::faults::{DEFAULT_STALE_TICKS, Fallback, FaultLog, FaultPolicy};
use crate::record::{DiscardRecorder, MemoryRecorder};
use crate::runlog::{Logged, RunEnd, RunLogWriter, RunMeta};
use crate::scenario::Scenario;
use crate::sim::{Sim, Summary};
use crate::tasks::{GustTask, PilotTask};
use crate::tick::{self, Inbox, Pace, Peers, Record};
use crate::tick_stats::TickStats;

/// Pilot and gust answering in this process, at once.
#[derive(Debug, Clone)]
pub struct InProcessPeers {
    pilot: PilotTask,
    gust: GustTask,
    answers: Option<(bridge::messages::PilotCommand, bridge::messages::WindSample)>,
}

impl InProcessPeers {
    /// The scenario's own pilot (file `pilot_cfg`, told `ctx` about the aircraft) and gust,
    /// signed with this process's id.
    pub fn of(sc: &Scenario, pilot_cfg: &PilotConfig, ctx: PilotContext) -> Self {
        let pilot = PilotTask::with_context(sc, pilot_cfg.clone(), ctx, std::process::id());
        Self::new(pilot, GustTask::new(sc))
    }

    /// The peers of a scenario.
    pub fn new(pilot: PilotTask, gust: GustTask) -> Self {
        InProcessPeers {
            pilot,
            gust,
            answers: None,
        }
    }
}

impl Peers for InProcessPeers {
    fn publish(&mut self, state: &mut PlantState) -> Result<(), RuntimeError> {
        self.answers = Some((self.pilot.answer(state), self.gust.answer(state)));
        Ok(())
    }

    fn receive(&mut self, _k: u64, inbox: &mut Inbox) -> Result<(), RuntimeError> {
        if let Some((c, w)) = self.answers.take() {
            inbox.push_command(c, 0);
            inbox.push_wind(w, 0);
        }
        Ok(())
    }

    /// The linked gust reads no wheels ([`GustTask::answer`]); the linked pilot reads their
    /// loads only with a `[landing]` table ([`PilotTask::reads_wheels`]).
    fn reads_wheels(&self) -> bool {
        self.pilot.reads_wheels()
    }
}

/// What a batch run produced.
#[derive(Debug, Clone)]
pub struct BatchResult {
    /// The time-series CSV text.
    pub csv: String,
    /// The run summary.
    pub summary: Summary,
    /// Every recorded state message, in order.
    pub states: Vec<PlantState>,
    /// What the fault policy noticed (nothing, with well-behaved peers).
    pub faults: FaultLog,
}

/// Loads a scenario (with overrides) and its pilot file.
pub fn load(path: &Path, overrides: &[String]) -> Result<(Scenario, PilotConfig), RuntimeError> {
    let sc = Scenario::load(path, overrides)?;
    let pilot = PilotConfig::load(&sc.pilot_path, &sc.pilot_overrides)?;
    pilot.check_aircraft(&sc.pilot_path, &sc.aircraft)?;
    Ok((sc, pilot))
}

/// Runs a scenario to its end in this process.
pub fn run(sc: &Scenario, pilot_cfg: &PilotConfig) -> Result<BatchResult, RuntimeError> {
    run_with_context(sc, pilot_cfg, PilotContext::of(&sc.aircraft))
}

/// As [`run`], with the pilot told `ctx` about the aircraft instead of the truth (e.g. to
/// show what a pilot who believes the main gear is on the other side of the c.g. does).
pub fn run_with_context(
    sc: &Scenario,
    pilot_cfg: &PilotConfig,
    ctx: PilotContext,
) -> Result<BatchResult, RuntimeError> {
    let r = run_with_peers(sc, InProcessPeers::of(sc, pilot_cfg, ctx))?;
    Ok(BatchResult {
        csv: r.recorder.csv,
        summary: r.sim.summary(),
        states: r.recorder.states,
        faults: r.policy.into_records().0,
    })
}

/// As [`run`], writing the run log to `log_path` as well (`overrides`: the `--set` overrides
/// the scenario was loaded with, kept in the log for `rollout replay`).
pub fn run_logged(
    sc: &Scenario,
    pilot_cfg: &PilotConfig,
    overrides: &[String],
    log_path: &Path,
) -> Result<BatchResult, RuntimeError> {
    let meta = RunMeta::of(
        sc,
        overrides,
        "in-process",
        DEFAULT_STALE_TICKS,
        Fallback::NeutralBrake,
        serde_json::json!({"table": serde_json::to_value(&sc.realtime).unwrap_or_default()}),
    )?;
    let log = match sc.run_log {
        true => Some(RunLogWriter::start(
            log_path,
            &meta,
            sc.dt_s,
            DeliveryMode::Lockstep,
            &[],
        )?),
        false => None,
    };
    let peers = InProcessPeers::of(sc, pilot_cfg, PilotContext::of(&sc.aircraft));
    let mut rec = Logged {
        rows: MemoryRecorder::new(sc.aircraft.gear.len(), sc.aircraft.engines.len()),
        log,
    };
    let (sim, policy, stats) = run_into(sc, peers, &mut rec)?;
    let end = RunEnd {
        ticks: sim.tick(),
        time_s: sim.plant.time_s,
        log_dropped_ticks: 0,
        rows_dropped: stats.dropped,
    };
    if let Some(log) = rec.log.take() {
        log.finish(policy.log(), policy.episodes(), &[], end)?;
    }
    Ok(BatchResult {
        csv: rec.rows.csv,
        summary: sim.summary(),
        states: rec.rows.states,
        faults: policy.into_records().0,
    })
}

/// Runs a scenario to its end in this process for its summary alone: no row is kept or
/// formatted (a sweep's case), so that the wheels are worked out only on the ticks a row
/// would have been due. The summary equals [`run`]'s.
pub fn run_summary(sc: &Scenario, pilot_cfg: &PilotConfig) -> Result<Summary, RuntimeError> {
    let peers = InProcessPeers::of(sc, pilot_cfg, PilotContext::of(&sc.aircraft));
    let (sim, ..) = run_into(sc, peers, &mut DiscardRecorder)?;
    Ok(sim.summary())
}

/// Everything an in-process run leaves: the plant at its end, the recording, the fault policy
/// and the counters.
#[derive(Debug)]
pub struct InProcessRun {
    /// The plant and its bookkeeping at the end.
    pub sim: Sim,
    /// Every recorded state and the CSV.
    pub recorder: MemoryRecorder,
    /// The fault policy and what it noticed.
    pub policy: FaultPolicy,
    /// The tick loop's counters.
    pub stats: TickStats,
}

/// Runs a scenario to its end in this process against any peers (the default fault policy,
/// every due row kept in memory).
pub fn run_with_peers<P: Peers>(sc: &Scenario, peers: P) -> Result<InProcessRun, RuntimeError> {
    let mut recorder = MemoryRecorder::new(sc.aircraft.gear.len(), sc.aircraft.engines.len());
    let (sim, policy, stats) = run_into(sc, peers, &mut recorder)?;
    Ok(InProcessRun {
        sim,
        recorder,
        policy,
        stats,
    })
}

/// The scenario's plant run to its end by the tick loop, unpaced, under the default fault
/// policy, rows to `recorder`.
fn run_into<P: Peers, R: Record>(
    sc: &Scenario,
    mut peers: P,
    recorder: &mut R,
) -> Result<(Sim, FaultPolicy, TickStats), RuntimeError> {
    let (mut sim, mut policy, mut stats) = setup(sc)?;
    tick::run(
        &mut sim,
        &mut peers,
        recorder,
        &mut policy,
        &mut stats,
        &mut Pace::Free,
    )?;
    Ok((sim, policy, stats))
}

/// The plant, the fault policy (the default) and the counters of an in-process run of `sc`
/// (a batched sweep's runs are set up by it too, `crate::batched`).
pub(crate) fn setup(sc: &Scenario) -> Result<(Sim, FaultPolicy, TickStats), RuntimeError> {
    let sim = Sim::new(sc).map_err(|e| RuntimeError::plant_setup(sc, e))?;
    let policy = FaultPolicy::new(DEFAULT_STALE_TICKS, Fallback::NeutralBrake);
    Ok((sim, policy, TickStats::counting()))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A summary-only run skips the rows and most ticks' wheels, and must end where a full
    /// run ends: every summary field, for a run with wind, braking and a swerve.
    #[test]
    fn a_summary_only_run_ends_as_the_full_run_does() {
        let path = std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR"))
            .join("../configs/scenarios/sgs_1_34_bank_into_swerve.toml");
        let (sc, pilot) = load(&path, &["duration_s=12".into()]).unwrap();
        let full = run(&sc, &pilot).unwrap();
        assert!(
            full.summary.peak_lateral_offset_ft.abs() > 1.0,
            "{:?}",
            full.summary
        );
        assert_eq!(run_summary(&sc, &pilot).unwrap(), full.summary);
    }
}
