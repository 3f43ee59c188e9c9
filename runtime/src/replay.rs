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
//!
//! A pilot *program* flown again over iceoryx2 is the `ipc` crate's (`ipc::replay`), through
//! the same [`fly`].

use std::path::{Path, PathBuf};

use bridge::messages::{PilotCommand, PlantState};
use pilot_model::{PilotConfig, PilotContext};

use crate::error::RuntimeError;
use crate::faults::FaultPolicy;
use crate::record::MemoryRecorder;
use crate::runlog::{LoggedWind, RunLog, RunLogError};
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
    let overrides = overrides(log, extra);
    for (name, text) in [
        ("scenario.toml", &m.scenario.1),
        ("aircraft.toml", &m.aircraft.1),
        ("pilot.toml", &m.pilot.1),
    ] {
        let p = inputs.join(name);
        std::fs::write(&p, text).map_err(io(&p))?;
    }
    Ok(Scenario::load(&inputs.join("scenario.toml"), &overrides)?)
}

/// The overrides a replay loads `DIR/replay-inputs/scenario.toml` with: the recorded ones as
/// they were, the aircraft and pilot files redirected to the copies beside it, then `extra`.
pub fn overrides(log: &RunLog, extra: &[String]) -> Vec<String> {
    let mut o = log.meta.overrides.clone();
    o.push("aircraft=aircraft.toml".into());
    o.push("pilot=pilot.toml".into());
    o.extend(extra.iter().cloned());
    o
}

/// Steps the scenario with the recorded inputs of every tick the log holds.
pub fn open_loop(sc: &Scenario, log: &RunLog) -> Result<Replayed, RuntimeError> {
    let mut sim = Sim::new(sc).map_err(|e| RuntimeError::plant_setup(sc, e))?;
    let mut rec = MemoryRecorder::new(sc.aircraft.gear.len(), sc.aircraft.engines.len());
    // The rows the run's recorder dropped are dropped again, so its CSV comes back whole.
    let mut dropped = log.dropped_rows.iter().peekable();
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
        if sim.record_due() && dropped.next_if_eq(&&i.tick).is_none() {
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
        self.pilot.reads_wheels()
    }
}

/// Flies the pilot file `pilot` (with the scenario's `pilot.` overrides) again in process
/// against the recorded wind, under the run's fault policy.
pub fn closed_loop(sc: &Scenario, log: &RunLog, pilot: &Path) -> Result<Replayed, RuntimeError> {
    let cfg = PilotConfig::load(pilot, &sc.pilot_overrides)?;
    cfg.check_aircraft(pilot, &sc.aircraft)?;
    let task = PilotTask::with_context(sc, cfg, PilotContext::of(&sc.aircraft), std::process::id());
    let mut peers = ReplayPeers {
        pilot: task,
        winds: log.winds.clone(),
        next: 0,
        answer: None,
    };
    fly(sc, log, &mut peers).0
}

/// Runs the tick loop as fast as `peers` answer, under the run's fault policy; what it
/// produced, and the last state (to tell the peers the run is over).
pub fn fly<P: Peers>(
    sc: &Scenario,
    log: &RunLog,
    peers: &mut P,
) -> (Result<Replayed, RuntimeError>, Option<PlantState>) {
    let mut policy = FaultPolicy::new(log.meta.stale_ticks, log.meta.fallback);
    let mut sim = match Sim::new(sc) {
        Ok(sim) => sim,
        Err(e) => return (Err(RuntimeError::plant_setup(sc, e)), None),
    };
    let mut rec = MemoryRecorder::new(sc.aircraft.gear.len(), sc.aircraft.engines.len());
    let mut stats = TickStats::counting();
    let run = tick::run(
        &mut sim,
        peers,
        &mut rec,
        &mut policy,
        &mut stats,
        &mut Pace::Free,
    );
    let last = Some(sim.state_message());
    let replayed = run.map(|()| Replayed {
        ticks: sim.tick(),
        summary: sim.summary(),
        csv: rec.csv,
        states: rec.states,
    });
    (replayed, last)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::faults::Fallback;
    use crate::inproc::{InProcessPeers, load};
    use crate::runlog::{Logged, RunEnd, RunLogWriter, RunMeta, segment_path};

    /// A recorder that drops every `every`-th row, as a real-time recorder that cannot keep
    /// up does.
    struct Dropping {
        rows: MemoryRecorder,
        every: u64,
        seen: u64,
    }

    impl Record for Dropping {
        fn record(&mut self, state: &PlantState) -> bool {
            self.seen += 1;
            if self.seen.is_multiple_of(self.every) {
                return false;
            }
            self.rows.record(state)
        }
    }

    fn scenario(overrides: &[&str]) -> (Scenario, PilotConfig, Vec<String>) {
        let path = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
            .join("../configs/scenarios/sgs_1_34_bank_into_swerve.toml");
        let o: Vec<String> = overrides.iter().map(|s| s.to_string()).collect();
        let (sc, pilot) = load(&path, &o).unwrap();
        (sc, pilot, o)
    }

    fn dir(name: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("rollout-replay-{}-{name}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).unwrap();
        d
    }

    /// Runs in process with the log at `dir/run.mcap` and a recorder dropping every
    /// `drop_every`-th row; the CSV the run kept.
    fn logged_run(dir: &Path, overrides: &[&str], drop_every: u64) -> (Scenario, String) {
        let (sc, pilot, o) = scenario(overrides);
        let meta = RunMeta::of(
            &sc,
            &o,
            "in-process",
            50,
            Fallback::NeutralBrake,
            Value::Null,
        )
        .unwrap();
        let log = RunLogWriter::start(
            &dir.join("run.mcap"),
            &meta,
            sc.dt_s,
            bridge::DeliveryMode::Lockstep,
            &[],
        )
        .unwrap();
        let mut rec = Logged {
            rows: Dropping {
                rows: MemoryRecorder::new(sc.aircraft.gear.len(), sc.aircraft.engines.len()),
                every: drop_every,
                seen: 0,
            },
            log: Some(log),
        };
        let mut peers = InProcessPeers::of(&sc, &pilot, PilotContext::of(&sc.aircraft));
        let mut sim = Sim::new(&sc).unwrap();
        let mut policy = FaultPolicy::new(50, Fallback::NeutralBrake);
        let mut stats = TickStats::counting();
        tick::run(
            &mut sim,
            &mut peers,
            &mut rec,
            &mut policy,
            &mut stats,
            &mut Pace::Free,
        )
        .unwrap();
        let end = RunEnd {
            ticks: sim.tick(),
            time_s: sim.plant.time_s,
            log_dropped_ticks: 0,
            rows_dropped: stats.dropped,
        };
        let log = rec.log.take().unwrap();
        log.finish(policy.log(), policy.episodes(), &[], end)
            .unwrap();
        (sc, rec.rows.rows.csv)
    }

    use serde_json::Value;

    #[test]
    fn rows_the_recorder_dropped_are_dropped_again_and_segments_read_as_one_log() {
        let d = dir("drops");
        let (sc, csv) = logged_run(&d, &["duration_s=4.5", "run_log_segment_s=1"], 7);
        let log = RunLog::read(&d.join("run.mcap")).unwrap();
        // 4.5 s in files of 1 s: five files, every tick's inputs once, in order.
        assert_eq!(log.files.len(), 5, "{:?}", log.files);
        assert_eq!(log.inputs.len() as u64, sc.steps());
        assert!(log.cut_short.is_none(), "{:?}", log.cut_short);
        let rows = sc.steps().div_ceil(sc.output_every_steps);
        assert_eq!(log.dropped_rows.len() as u64, rows / 7);
        let r = open_loop(&sc, &log).unwrap();
        assert_eq!(r.csv, csv);
        // The whole run has the rows the recorder dropped: the replay did drop them.
        let full = crate::inproc::run(&sc, &scenario(&["duration_s=4.5"]).1).unwrap();
        assert!(full.csv.len() > csv.len());
    }

    #[test]
    fn a_segment_of_another_run_or_a_missing_one_is_refused() {
        let (a, b) = (dir("seg-a"), dir("seg-b"));
        logged_run(&a, &["duration_s=3.5", "run_log_segment_s=1"], u64::MAX);
        logged_run(&b, &["duration_s=3.5", "run_log_segment_s=1"], u64::MAX);
        let base = a.join("run.mcap");
        assert_eq!(RunLog::read(&base).unwrap().files.len(), 4);
        // A later file is found by its number; one of another run is refused.
        std::fs::copy(segment_path(&b.join("run.mcap"), 2), segment_path(&base, 2)).unwrap();
        let e = RunLog::read(&base).unwrap_err().to_string();
        assert!(e.contains("another run"), "{e}");
        std::fs::remove_file(segment_path(&base, 2)).unwrap();
        let e = RunLog::read(&base).unwrap_err().to_string();
        assert!(e.contains("segment 2 of the run log is missing"), "{e}");
        // A later segment read first is refused, naming the first file.
        let e = RunLog::read(&segment_path(&base, 1))
            .unwrap_err()
            .to_string();
        assert!(e.contains("segment 1 of a run log"), "{e}");
        // A new run in the same place removes the old run's later files.
        logged_run(&a, &["duration_s=1.5"], u64::MAX);
        assert_eq!(RunLog::read(&base).unwrap().files.len(), 1);
        assert!(!segment_path(&base, 3).exists());
        let _ = std::fs::remove_dir_all(&a);
        let _ = std::fs::remove_dir_all(&b);
    }

    /// The scenario's pilot and gust, with the landing's levers moved by the tick: forward
    /// power with the spoilers armed, then reverse at idle with the spoiler lever half up,
    /// then reverse power, then the levers down and the autobrake on with the center brake.
    struct Levers(InProcessPeers);

    impl Peers for Levers {
        fn publish(&mut self, state: &mut PlantState) -> Result<(), RuntimeError> {
            self.0.publish(state)
        }

        fn receive(&mut self, k: u64, inbox: &mut Inbox) -> Result<(), RuntimeError> {
            self.0.receive(k, inbox)?;
            for a in &mut inbox.commands {
                let c = &mut a.msg;
                match k {
                    0..1000 => {
                        c.throttle = [0.7, 0.0, 0.0, 0.0];
                        c.spoilers_armed = 1;
                    }
                    1000..2000 => {
                        c.reverse = [1, 0, 0, 0];
                        c.spoiler = 0.5;
                    }
                    2000..3000 => {
                        c.reverse = [1, 0, 0, 0];
                        c.throttle = [0.6, 0.0, 0.0, 0.0];
                        c.spoiler = 1.0;
                    }
                    _ => {
                        c.autobrake = 2;
                        c.brake_center = 0.3;
                    }
                }
            }
            Ok(())
        }

        fn reads_wheels(&self) -> bool {
            false
        }
    }

    #[test]
    fn a_run_moving_the_landings_levers_replays_open_loop_to_the_byte() {
        let d = dir("levers");
        let (sc, o) =
            crate::test_aircraft::scenario(&d, &["duration_s=4.5", "initial.speed_fps=60"]);
        let pilot = PilotConfig::load(&sc.pilot_path, &sc.pilot_overrides).unwrap();
        let meta = RunMeta::of(
            &sc,
            &o,
            "in-process",
            50,
            Fallback::NeutralBrake,
            Value::Null,
        )
        .unwrap();
        let log = RunLogWriter::start(
            &d.join("run.mcap"),
            &meta,
            sc.dt_s,
            bridge::DeliveryMode::Lockstep,
            &[],
        )
        .unwrap();
        let mut rec = Logged {
            rows: MemoryRecorder::new(sc.aircraft.gear.len(), sc.aircraft.engines.len()),
            log: Some(log),
        };
        let mut peers = Levers(InProcessPeers::of(
            &sc,
            &pilot,
            PilotContext::of(&sc.aircraft),
        ));
        let mut sim = Sim::new(&sc).unwrap();
        let mut policy = FaultPolicy::new(50, Fallback::NeutralBrake);
        let mut stats = TickStats::counting();
        tick::run(
            &mut sim,
            &mut peers,
            &mut rec,
            &mut policy,
            &mut stats,
            &mut Pace::Free,
        )
        .unwrap();
        let end = RunEnd {
            ticks: sim.tick(),
            time_s: sim.plant.time_s,
            log_dropped_ticks: 0,
            rows_dropped: 0,
        };
        rec.log
            .take()
            .unwrap()
            .finish(policy.log(), policy.episodes(), &[], end)
            .unwrap();
        let states = &rec.rows.states;
        // Every lever moved in the run: forward and reverse thrust, the spoilers out, the
        // autobrake engaged (the replay has something to get right).
        assert!(
            states
                .iter()
                .any(|s| s.throttle[0] == 0.7 && s.engines[0].thrust_lbf > 100.0)
        );
        assert!(
            states
                .iter()
                .any(|s| s.reverse_lever_up(0) && s.engines[0].thrust_lbf < -50.0)
        );
        assert!(
            states
                .iter()
                .any(|s| s.spoiler == 1.0 && s.spoiler_pos > 0.9)
        );
        assert!(
            states
                .iter()
                .any(|s| s.autobrake == 2 && s.autobrake_pedal > 0.0)
        );
        assert!(states.iter().any(|s| s.brake_center == 0.3));

        let log = RunLog::read(&d.join("run.mcap")).unwrap();
        assert!(
            log.inputs
                .iter()
                .any(|i| i.controls.throttle[0] == 0.6 && i.controls.reverse[0])
        );
        let r = open_loop(&sc, &log).unwrap();
        assert_eq!(
            r.csv, rec.rows.csv,
            "the replay's CSV is the run's to the byte"
        );
        assert_eq!(r.states, rec.rows.states);
        // Without the levers it is another run: they are what the replay reproduced.
        let plain = crate::inproc::run(&sc, &pilot).unwrap();
        assert_ne!(plain.csv, r.csv);
        let _ = std::fs::remove_dir_all(&d);
    }
}
