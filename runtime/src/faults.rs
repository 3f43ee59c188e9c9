//! The plant's fault policy and its records: what the plant notices about its peers (silent,
//! dead, replaced, sending what it must refuse), what it does about it (fallback controls, last
//! wind held), and one bounded record per kind of fault for `timing.json`.

use std::time::Instant;

use plant::controls::Controls;

use crate::episodes::Episodes;
use serde::{Deserialize, Serialize};

/// A kind of fault (or of recovery from one) the plant notices.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum FaultKind {
    /// No command newer than the staleness limit: the fallback took over.
    PilotStale,
    /// The pilot's node is gone (the process died).
    PilotDead,
    /// A fresh command ended the fallback.
    PilotRecovered,
    /// Commands now come from another pilot process.
    PilotHandover,
    /// No wind sample newer than the staleness limit: the last wind is held.
    GustStale,
    /// A fresh wind sample arrived after a stale spell.
    GustRecovered,
    /// A command with a non-finite control was refused; the previous controls held.
    CommandRejected,
    /// A command with a control beyond its limit was clamped.
    CommandClamped,
    /// A wind sample with a non-finite component was refused; the last wind held.
    WindRejected,
    /// Wind samples now come from another gust process.
    GustHandover,
    /// The plant's clock woke at least 10 ms late and skipped deadlines (the host, or a stop
    /// signal, held the plant).
    PlantStall,
}

/// How many details (the first ones) a [`FaultRecord`] keeps; later faults are only counted.
pub const DETAILS_KEPT: usize = 5;

/// One noticed fault, as kept in a [`FaultRecord`].
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct FaultDetail {
    /// Plant tick at which it was noticed.
    pub tick: u64,
    /// Simulated time, s.
    pub time_s: f64,
    /// Wall time since the tick loop started, ms.
    pub wall_ms: f64,
    /// What was seen and done (process id, last tick heard, action taken).
    pub detail: String,
}

/// Everything kept about one kind of fault: bounded whatever the run's length.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FaultRecord {
    /// The kind.
    pub kind: FaultKind,
    /// How often it was noticed.
    pub count: u64,
    /// Tick of the first.
    pub first_tick: u64,
    /// Tick of the last.
    pub last_tick: u64,
    /// The first [`DETAILS_KEPT`] of them.
    pub details: Vec<FaultDetail>,
}

/// The fault records of a run, one per kind seen, in the order the kinds first appeared.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(transparent)]
pub struct FaultLog {
    records: Vec<FaultRecord>,
}

impl FaultLog {
    /// Counts a fault at `tick`; `detail` is built (and logged) only while details are kept.
    pub fn note(
        &mut self,
        kind: FaultKind,
        at: Moment,
        detail: impl FnOnce() -> String,
    ) -> &FaultRecord {
        let i = match self.records.iter().position(|r| r.kind == kind) {
            Some(i) => i,
            None => {
                self.records.push(FaultRecord {
                    kind,
                    count: 0,
                    first_tick: at.tick,
                    last_tick: at.tick,
                    details: Vec::with_capacity(DETAILS_KEPT),
                });
                self.records.len() - 1
            }
        };
        let r = &mut self.records[i];
        r.count += 1;
        r.last_tick = at.tick;
        if r.details.len() < DETAILS_KEPT {
            let detail = detail();
            tracing::warn!(tick = at.tick, "{kind:?}: {detail}");
            r.details.push(FaultDetail {
                tick: at.tick,
                time_s: at.time_s,
                wall_ms: at.wall_ms,
                detail,
            });
        }
        r
    }

    /// The record of `kind`, if it was seen.
    pub fn get(&self, kind: FaultKind) -> Option<&FaultRecord> {
        self.records.iter().find(|r| r.kind == kind)
    }

    /// How often `kind` was seen.
    pub fn count(&self, kind: FaultKind) -> u64 {
        self.get(kind).map_or(0, |r| r.count)
    }

    /// Every record.
    pub fn records(&self) -> &[FaultRecord] {
        &self.records
    }
}

/// When a fault was noticed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Moment {
    /// Plant tick.
    pub tick: u64,
    /// Simulated time, s.
    pub time_s: f64,
    /// Wall time since the tick loop started, ms.
    pub wall_ms: f64,
}

/// The default staleness limit, ticks (50 ms at 1 kHz). The same policy runs in process, where
/// every answer is fresh and it never acts.
pub const DEFAULT_STALE_TICKS: u64 = 50;

/// Controls applied while no fresh command arrives.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Fallback {
    /// Keep the last applied controls.
    Hold,
    /// Neutral surfaces and full brake on both sides (the tail-wheel lock released).
    NeutralBrake,
}

impl Fallback {
    /// The controls to apply when the fallback takes over (`None`: keep the current ones).
    pub fn controls(self) -> Option<Controls> {
        match self {
            Fallback::Hold => None,
            Fallback::NeutralBrake => Some(Controls {
                brake_left: 1.0,
                brake_right: 1.0,
                ..Controls::default()
            }),
        }
    }
}

/// The plant's policy towards its peers and what it has noticed so far.
#[derive(Debug, Clone)]
pub struct FaultPolicy {
    /// A command (or wind sample) answering a tick more than this many ticks back is stale.
    pub stale_ticks: u64,
    /// What replaces a stale pilot.
    pub fallback: Fallback,
    /// Whether the fallback is flying the aircraft now.
    pub in_fallback: bool,
    /// Whether the wind is being held after a stale spell.
    pub wind_stale: bool,
    /// Whether the pilot's node was alive at the last look.
    pub pilot_alive: bool,
    /// The process id of the pilot whose commands arrive.
    pub pilot_pid: Option<u32>,
    /// What was noticed.
    pub log: FaultLog,
    /// Each outage, handover and stall, one by one.
    pub episodes: Episodes,
    started: Instant,
}

impl FaultPolicy {
    /// A policy with a staleness limit and a fallback; the wall clock of its records starts now.
    pub fn new(stale_ticks: u64, fallback: Fallback) -> Self {
        FaultPolicy {
            stale_ticks,
            fallback,
            in_fallback: false,
            wind_stale: false,
            pilot_alive: true,
            pilot_pid: None,
            log: FaultLog::default(),
            episodes: Episodes::default(),
            started: Instant::now(),
        }
    }

    /// Restarts the wall clock of the records (when the tick loop starts).
    pub fn start_clock(&mut self) {
        self.started = Instant::now();
    }

    /// Whether an answer to `answered` is still fresh at tick `k`.
    pub fn fresh(&self, answered: u64, k: u64) -> bool {
        answered.saturating_add(self.stale_ticks) >= k
    }

    /// Counts a fault noticed at `tick` (simulated time `time_s`).
    pub fn note(
        &mut self,
        kind: FaultKind,
        tick: u64,
        time_s: f64,
        detail: impl FnOnce() -> String,
    ) {
        let at = Moment {
            tick,
            time_s,
            wall_ms: self.started.elapsed().as_secs_f64() * 1e3,
        };
        self.log.note(kind, at, detail);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn at(tick: u64) -> Moment {
        Moment {
            tick,
            time_s: tick as f64 * 1e-3,
            wall_ms: 0.0,
        }
    }

    #[test]
    fn a_million_faults_of_one_kind_keep_one_record_with_five_details() {
        let mut log = FaultLog::default();
        let mut built = 0;
        for k in 0..1_000_000 {
            log.note(FaultKind::CommandRejected, at(k), || {
                built += 1;
                format!("tick {k}")
            });
        }
        let r = log.get(FaultKind::CommandRejected).unwrap();
        assert_eq!(
            (r.count, r.first_tick, r.last_tick),
            (1_000_000, 0, 999_999)
        );
        assert_eq!(r.details.len(), DETAILS_KEPT);
        assert_eq!(
            built, DETAILS_KEPT,
            "details past the first few are never built"
        );
        assert_eq!(r.details[4].detail, "tick 4");
        assert!(serde_json::to_string(&log).unwrap().len() < 1_000);
    }

    #[test]
    fn kinds_are_kept_apart_in_order_of_first_appearance() {
        let mut log = FaultLog::default();
        log.note(FaultKind::PilotStale, at(60), String::new);
        log.note(FaultKind::PilotDead, at(250), String::new);
        log.note(FaultKind::PilotStale, at(900), String::new);
        let kinds: Vec<_> = log.records().iter().map(|r| r.kind).collect();
        assert_eq!(kinds, [FaultKind::PilotStale, FaultKind::PilotDead]);
        assert_eq!(log.count(FaultKind::PilotStale), 2);
        assert_eq!(log.count(FaultKind::GustStale), 0);
        let json = serde_json::to_value(&log).unwrap();
        assert_eq!(json[0]["kind"], "pilot_stale");
        assert_eq!(json[0]["last_tick"], 900);
    }
}
