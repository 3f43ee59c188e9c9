//! `rollout replay`: a run stepped again from its run log ([`crate::runlog`]).
//!
//! The scenario is rebuilt from the log's metadata: the scenario, aircraft and pilot files as
//! they were run are written to `DIR/replay-inputs/` and loaded with the recorded `--set`
//! overrides (and any new `aircraft.` or `pilot.` ones). Then either
//!
//! - **open loop** ([`open_loop`]): each tick gets the inputs the run applied
//!   ([`Sim::restore_inputs`]); no pilot, no gust, no fault policy. On the same aircraft the
//!   CSV and summary are the run's to the byte; on a changed one, the same pilot inputs on
//!   another aircraft;
//! - **closed loop** ([`closed_loop`]): a pilot file flies again through the tick loop, in
//!   process, against the wind samples as they arrived in the run (each at its arrival tick).

use std::path::{Path, PathBuf};

use bridge::messages::{PilotCommand, PlantState};
use pilot_model::{PilotConfig, PilotContext};

use crate::error::RuntimeError;
use crate::faults::FaultPolicy;
use crate::record::MemoryRecorder;
use crate::runlog::{LoggedWind, RunLog, RunLogError, fallback_of};
use crate::scenario::Scenario;
use crate::sim::{Sim, Summary};
use crate::tasks::PilotTask;
use crate::tick::{self, Inbox, Pace, Peers, Record};
use crate::tick_stats::TickStats;

/// What a replay produced.
#[derive(Debug, Clone)]
pub struct Replayed {
    /// The time-series CSV text.
    pub csv: String,
    /// The summary.
    pub summary: Summary,
    /// Every recorded state, in order.
    pub states: Vec<PlantState>,
    /// Ticks stepped.
    pub ticks: u64,
}

/// The keys a replay may change: the aircraft's and the pilot's (the wind, the step and the
/// duration are the log's).
pub fn check_overrides(extra: &[String]) -> Result<(), RuntimeError> {
    for o in extra {
        let key = o.split('=').next().unwrap_or("");
        if !(key.starts_with("aircraft.") || key.starts_with("pilot.")) {
            return Err(RunLogError::Incomplete {
                path: PathBuf::from("--set"),
                problem: format!(
                    "`{o}`: a replay takes aircraft.KEY=V and pilot.KEY=V only (the wind, step and duration are the log's)"
                ),
            }
            .into());
        }
    }
    Ok(())
}

/// Writes the recorded files to `dir/replay-inputs/` and loads the scenario from them with
/// the recorded overrides, then `extra` ([`check_overrides`]).
pub fn rebuild(log: &RunLog, dir: &Path, extra: &[String]) -> Result<Scenario, RuntimeError> {
    check_overrides(extra)?;
    let inputs = dir.join("replay-inputs");
    let io = |path: &Path| {
        let path = path.to_path_buf();
        move |source| RuntimeError::Io { path, source }
    };
    std::fs::create_dir_all(&inputs).map_err(io(&inputs))?;
    let m = &log.meta;
    for (name, text) in [
        ("scenario.toml", &m.scenario.1),
        ("aircraft.toml", &m.aircraft.1),
        ("pilot.toml", &m.pilot.1),
    ] {
        let p = inputs.join(name);
        std::fs::write(&p, text).map_err(io(&p))?;
    }
    // The recorded overrides as they were, the files redirected to the copies, then the new.
    let mut overrides = m.overrides.clone();
    overrides.push("aircraft=aircraft.toml".into());
    overrides.push("pilot=pilot.toml".into());
    overrides.extend(extra.iter().cloned());
    Ok(Scenario::load(&inputs.join("scenario.toml"), &overrides)?)
}

/// Steps the scenario with the recorded inputs of every tick the log holds.
pub fn open_loop(sc: &Scenario, log: &RunLog) -> Result<Replayed, RuntimeError> {
    let mut sim = Sim::new(sc).map_err(|e| RuntimeError::plant_setup(sc, e))?;
    let mut rec = MemoryRecorder::new(sc.aircraft.gear.len());
    for i in &log.inputs {
        if sim.done() {
            break;
        }
        if i.tick != sim.tick() {
            return Err(RunLogError::Incomplete {
                path: PathBuf::from("run.mcap"),
                problem: format!(
                    "inputs of tick {} where tick {} was due",
                    i.tick,
                    sim.tick()
                ),
            }
            .into());
        }
        if sim.record_due() {
            rec.record(&sim.state_message_with(true));
        }
        sim.restore_inputs(i);
        sim.advance();
    }
    Ok(Replayed {
        ticks: sim.tick(),
        summary: sim.summary(),
        csv: rec.csv,
        states: rec.states,
    })
}

/// The pilot answering at once, the wind samples as they arrived in the run.
struct ReplayPeers {
    pilot: PilotTask,
    winds: Vec<LoggedWind>,
    next: usize,
    answer: Option<PilotCommand>,
}

impl Peers for ReplayPeers {
    fn publish(&mut self, state: &mut PlantState) -> Result<(), RuntimeError> {
        self.answer = Some(self.pilot.answer(state));
        Ok(())
    }

    fn receive(&mut self, k: u64, inbox: &mut Inbox) -> Result<(), RuntimeError> {
        if let Some(c) = self.answer.take() {
            inbox.push_command(c, 0);
        }
        while let Some(w) = self.winds.get(self.next).filter(|w| w.arrival_tick <= k) {
            if w.arrival_tick == k {
                inbox.push_wind(w.sample, 0);
            }
            self.next += 1;
        }
        Ok(())
    }

    fn reads_wheels(&self) -> bool {
        false
    }
}

/// Flies the pilot file `pilot` (with the scenario's `pilot.` overrides) again in process
/// against the recorded wind, under the run's fault policy.
pub fn closed_loop(sc: &Scenario, log: &RunLog, pilot: &Path) -> Result<Replayed, RuntimeError> {
    let cfg = PilotConfig::load(pilot, &sc.pilot_overrides)?;
    let task = PilotTask::with_context(sc, cfg, PilotContext::of(&sc.aircraft), std::process::id());
    let mut peers = ReplayPeers {
        pilot: task,
        winds: log.winds.clone(),
        next: 0,
        answer: None,
    };
    let fallback = fallback_of(&log.meta.fallback).unwrap_or(crate::faults::Fallback::NeutralBrake);
    let mut policy = FaultPolicy::new(log.meta.stale_ticks, fallback);
    let mut sim = Sim::new(sc).map_err(|e| RuntimeError::plant_setup(sc, e))?;
    let mut rec = MemoryRecorder::new(sc.aircraft.gear.len());
    let mut stats = TickStats::counting();
    tick::run(
        &mut sim,
        &mut peers,
        &mut rec,
        &mut policy,
        &mut stats,
        &mut Pace::Free,
    )?;
    Ok(Replayed {
        ticks: sim.tick(),
        summary: sim.summary(),
        csv: rec.csv,
        states: rec.states,
    })
}
