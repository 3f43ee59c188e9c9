//! The plant's fault policy and its records: what the plant notices about its peers (silent,
//! dead, replaced, sending what it must refuse), what it does about it (fallback controls, last
//! wind held), and one bounded record per kind of fault for `timing.json`.

use std::time::Instant;

use bridge::clock::now_ns;
use bridge::messages::{NO_TICK, PilotCommand, WindSample};
use plant::controls::{ClampedFields, Controls};
use serde::{Deserialize, Serialize};

use crate::arrival::Arrived;
use crate::episodes::{Episodes, Peer};
use crate::sim::CommandRejection;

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

/// A fallback name that is none of [`Fallback::ALL`]'s.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("unknown fallback `{name}` (allowed: {})", Fallback::ALL.map(Fallback::as_str).join(", "))]
pub struct UnknownFallback {
    /// The name given.
    pub name: String,
}

impl Fallback {
    /// Every fallback.
    pub const ALL: [Fallback; 2] = [Fallback::Hold, Fallback::NeutralBrake];

    /// The fallback's name as the plant's `--fallback` takes it and the run log keeps it
    /// (`hold`, `neutral-brake`).
    pub fn as_str(self) -> &'static str {
        match self {
            Fallback::Hold => "hold",
            Fallback::NeutralBrake => "neutral-brake",
        }
    }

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

impl std::str::FromStr for Fallback {
    type Err = UnknownFallback;

    /// The fallback of a name [`Fallback::as_str`] gave.
    fn from_str(name: &str) -> Result<Self, Self::Err> {
        Fallback::ALL
            .into_iter()
            .find(|f| f.as_str() == name)
            .ok_or_else(|| UnknownFallback { name: name.into() })
    }
}

/// A tick as the fault policy is told of it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TickTime {
    /// Plant tick.
    pub tick: u64,
    /// Simulated time, s.
    pub time_s: f64,
}

/// What the tick must do to the pilot's controls, as the [`FaultPolicy`] decided.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum PilotEffect {
    /// Apply the controls of the command that answered `command_tick` (the newest valid fresh
    /// one of the tick).
    Apply {
        /// The command's controls, clamped to the aircraft's limits.
        controls: Controls,
        /// The tick the command answered.
        command_tick: u64,
        /// Whether the fallback was flying and now hands back to the pilot.
        ends_fallback: bool,
    },
    /// The pilot is stale: the fallback takes over.
    EngageFallback {
        /// The fallback's controls (`None`: keep the current ones, [`Fallback::Hold`]).
        controls: Option<Controls>,
    },
}

/// The plant's policy towards its peers and what it has noticed so far. The tick tells it
/// what it saw (the commands and winds that arrived, the pilot's liveness, the echoed ticks
/// it applies) and does what it returns ([`PilotEffect`]); the policy keeps the fault records
/// and the episodes.
#[derive(Debug, Clone)]
pub struct FaultPolicy {
    /// A command (or wind sample) answering a tick more than this many ticks back is stale.
    stale_ticks: u64,
    /// What replaces a stale pilot.
    fallback: Fallback,
    /// Whether the fallback is flying the aircraft now.
    in_fallback: bool,
    /// Whether the wind is being held after a stale spell.
    wind_stale: bool,
    /// Whether the pilot's node was alive at the last look.
    pilot_alive: bool,
    /// The process id of the pilot whose commands arrive.
    pilot_pid: Option<u32>,
    /// What was noticed.
    log: FaultLog,
    /// Each outage, handover and stall, one by one.
    episodes: Episodes,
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

    /// The staleness limit, ticks.
    pub fn stale_ticks(&self) -> u64 {
        self.stale_ticks
    }

    /// What replaces a stale pilot.
    pub fn fallback(&self) -> Fallback {
        self.fallback
    }

    /// Whether the fallback is flying the aircraft now.
    pub fn in_fallback(&self) -> bool {
        self.in_fallback
    }

    /// The fault records so far.
    pub fn log(&self) -> &FaultLog {
        &self.log
    }

    /// The episodes so far.
    pub fn episodes(&self) -> &Episodes {
        &self.episodes
    }

    /// The fault records and the episodes, for the run's reports.
    pub fn into_records(self) -> (FaultLog, Episodes) {
        (self.log, self.episodes)
    }

    /// Whether an answer to `answered` is still fresh at tick `k`.
    pub fn fresh(&self, answered: u64, k: u64) -> bool {
        answered.saturating_add(self.stale_ticks) >= k
    }

    /// The commands that arrived at tick `at`, told one by one ([`CommandRound::take`]) and
    /// decided on together ([`CommandRound::decide`]); `command_tick` is the tick the applied
    /// command answered so far ([`NO_TICK`]: none yet).
    pub fn commands(&mut self, at: TickTime, command_tick: u64) -> CommandRound<'_> {
        CommandRound {
            policy: self,
            at,
            command_tick,
            newest: None,
        }
    }

    /// The newest of a tick's wind samples (the later of two for the same tick): the one the
    /// tick applies.
    pub fn newest_wind(winds: &[Arrived<WindSample>]) -> Option<&WindSample> {
        let mut newest: Option<&WindSample> = None;
        for a in winds {
            if newest.is_none_or(|n| a.msg.tick >= n.tick) {
                newest = Some(&a.msg);
            }
        }
        newest
    }

    /// Wind samples now come from gust process `to` (the one before it `to - 1`), whose
    /// predecessor's last applied sample answered `wind_tick`.
    pub fn on_gust_handover(&mut self, at: TickTime, to: u64, wind_tick: u64) {
        self.note(FaultKind::GustHandover, at, || {
            format!("gust process {} -> {to} (sequence numbers from 0)", to - 1)
        });
        self.episodes
            .handover(Peer::Gust, at.tick, now_ns(), to - 1, to, wind_tick);
    }

    /// The tick refused its newest wind sample, for tick `answered` (a non-finite component):
    /// the last wind is held.
    pub fn on_wind_refused(&mut self, at: TickTime, answered: u64) {
        self.note(FaultKind::WindRejected, at, || {
            format!("non-finite wind for tick {answered}; last wind held")
        });
    }

    /// The tick applied a wind sample for tick `answered` from gust process `process`: if the
    /// wind was held after a stale spell and this one is fresh, the gust has recovered.
    pub fn on_wind_applied(&mut self, at: TickTime, answered: u64, process: u64) {
        if self.wind_stale && self.fresh(answered, at.tick) {
            self.wind_stale = false;
            self.note(FaultKind::GustRecovered, at, || {
                format!("wind for tick {answered}")
            });
            self.episodes
                .recovered(Peer::Gust, at.tick, now_ns(), Some(process));
        }
    }

    /// Whether the pilot's node is alive (`None`: not watched): its going is a fault, noted
    /// once.
    pub fn on_pilot_liveness(&mut self, at: TickTime, alive: Option<bool>) {
        let Some(alive) = alive else { return };
        if self.pilot_alive && !alive {
            self.note(FaultKind::PilotDead, at, || {
                "the pilot's node is gone".into()
            });
            self.episodes.pilot_dead(at.tick, now_ns());
        }
        self.pilot_alive = alive;
    }

    /// After the tick's commands: with the applied command answering `command_tick`
    /// ([`NO_TICK`]: none yet), past the staleness limit and at least that many ticks into the
    /// run, the fallback takes over (once, until a fresh command ends it).
    pub fn check_pilot(&mut self, at: TickTime, command_tick: u64) -> Option<PilotEffect> {
        let k = at.tick;
        let stale = command_tick == NO_TICK || !self.fresh(command_tick, k);
        if self.in_fallback || k <= self.stale_ticks || !stale {
            return None;
        }
        self.in_fallback = true;
        let pid = self.pilot_pid.map(u64::from);
        self.episodes
            .outage_detected(Peer::Pilot, k, now_ns(), command_tick, pid);
        let (limit, fallback, alive) = (self.stale_ticks, self.fallback, self.pilot_alive);
        self.note(FaultKind::PilotStale, at, || {
            let heard = if command_tick == NO_TICK {
                "none".to_string()
            } else {
                command_tick.to_string()
            };
            let node = if alive { "alive" } else { "gone" };
            format!(
                "no command newer than {limit} ticks (last answered tick {heard}, node {node}); fallback {fallback:?}"
            )
        });
        Some(PilotEffect::EngageFallback {
            controls: fallback.controls(),
        })
    }

    /// After the tick's winds: with the applied wind answering `wind_tick` past the staleness
    /// limit, the last wind is held (once per stale spell; never before a first wind).
    pub fn check_gust(&mut self, at: TickTime, wind_tick: u64, process: u64) {
        let k = at.tick;
        if self.wind_stale || wind_tick == NO_TICK || self.fresh(wind_tick, k) {
            return;
        }
        self.wind_stale = true;
        self.episodes
            .outage_detected(Peer::Gust, k, now_ns(), wind_tick, Some(process));
        let limit = self.stale_ticks;
        self.note(FaultKind::GustStale, at, || {
            format!("no wind newer than {limit} ticks; last wind held")
        });
    }

    /// The clock woke `late_ns` late and skipped `skipped` deadlines before tick `at`.
    pub fn on_stall(&mut self, at: TickTime, late_ns: u64, skipped: u64) {
        self.episodes.stall(at.tick, now_ns(), late_ns, skipped);
        self.note(FaultKind::PlantStall, at, || {
            format!(
                "woke {:.1} ms late, {skipped} deadlines skipped",
                late_ns as f64 * 1e-6
            )
        });
    }

    /// Counts a fault noticed at `at`.
    fn note(&mut self, kind: FaultKind, at: TickTime, detail: impl FnOnce() -> String) {
        let at = Moment {
            tick: at.tick,
            time_s: at.time_s,
            wall_ms: self.started.elapsed().as_secs_f64() * 1e3,
        };
        self.log.note(kind, at, detail);
    }
}

/// One tick's commands before the policy decides on them ([`FaultPolicy::commands`]).
#[derive(Debug)]
pub struct CommandRound<'a> {
    policy: &'a mut FaultPolicy,
    at: TickTime,
    command_tick: u64,
    /// The newest valid command so far: its controls, the tick it answered, its pilot.
    newest: Option<(Controls, u64, u32)>,
}

impl CommandRound<'_> {
    /// Whether a command answering `answered` is stale on arrival.
    pub fn stale(&self, answered: u64) -> bool {
        !self.policy.fresh(answered, self.at.tick)
    }

    /// Takes one command, in arrival order, with the tick's check of it (its clamped controls,
    /// or why it was refused): a new pilot process is a handover, a clamp and a refusal are
    /// faults, and a valid command is a candidate for [`CommandRound::decide`].
    pub fn take(
        &mut self,
        c: &PilotCommand,
        checked: Result<(Controls, ClampedFields), CommandRejection>,
    ) {
        let (p, at) = (&mut *self.policy, self.at);
        if let Some(from) = p.pilot_pid.filter(|p| *p != c.pilot_pid) {
            p.note(FaultKind::PilotHandover, at, || {
                format!("pilot pid {from} -> {}", c.pilot_pid)
            });
            let (from, to) = (u64::from(from), u64::from(c.pilot_pid));
            p.episodes
                .handover(Peer::Pilot, at.tick, now_ns(), from, to, self.command_tick);
        }
        p.pilot_pid = Some(c.pilot_pid);
        match checked {
            Ok((controls, clamped)) => {
                if !clamped.is_empty() {
                    p.note(FaultKind::CommandClamped, at, || {
                        let names: Vec<_> = clamped.names().collect();
                        format!("{} clamped to the aircraft's limits", names.join(", "))
                    });
                }
                if self.newest.is_none_or(|(_, tick, _)| c.tick >= tick) {
                    self.newest = Some((controls, c.tick, c.pilot_pid));
                }
            }
            Err(e) => p.note(FaultKind::CommandRejected, at, || {
                format!("{e} (command for tick {}); previous controls held", c.tick)
            }),
        }
    }

    /// The newest valid command, if it is fresh, is applied; if the fallback was flying, the
    /// pilot has recovered. `None`: the controls stay as they are.
    pub fn decide(self) -> Option<PilotEffect> {
        let (p, at) = (self.policy, self.at);
        let (controls, tick, pid) = self.newest.filter(|n| p.fresh(n.1, at.tick))?;
        p.episodes.fresh_command(at.tick, tick, now_ns);
        let ends_fallback = p.in_fallback;
        if ends_fallback {
            p.in_fallback = false;
            p.note(FaultKind::PilotRecovered, at, || {
                format!("fresh command from pid {pid}")
            });
            p.episodes
                .recovered(Peer::Pilot, at.tick, now_ns(), Some(u64::from(pid)));
        }
        Some(PilotEffect::Apply {
            controls,
            command_tick: tick,
            ends_fallback,
        })
    }
}

#[cfg(test)]
mod tests {
    use std::collections::BTreeMap;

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

    /// The scenario numbers of the policy tests: a 1 kHz plant (dt 1 ms) whose staleness
    /// limit is 50 ms, i.e. 50 ticks.
    const DT_S: f64 = 1e-3;
    const LIMIT_S: f64 = 0.050;

    fn policy(fallback: Fallback) -> FaultPolicy {
        FaultPolicy::new((LIMIT_S / DT_S).round() as u64, fallback)
    }

    fn tick(k: u64) -> TickTime {
        TickTime {
            tick: k,
            time_s: k as f64 * DT_S,
        }
    }

    fn command(answered: u64, pid: u32, rudder_rad: f64) -> PilotCommand {
        PilotCommand {
            tick: answered,
            pilot_pid: pid,
            rudder_rad,
            ..PilotCommand::default()
        }
    }

    /// The plant's side of the pilot rules, as the tick loop does it: the applied command's
    /// tick and controls, whether the fallback flies, and each tick's effects.
    struct Plant {
        policy: FaultPolicy,
        command_tick: u64,
        controls: Controls,
        fallback: bool,
        effects: Vec<(u64, PilotEffect)>,
    }

    impl Plant {
        fn new(fallback: Fallback) -> Self {
            Plant {
                policy: policy(fallback),
                command_tick: NO_TICK,
                controls: Controls::default(),
                fallback: false,
                effects: Vec::new(),
            }
        }

        /// Tick `k` with these commands arriving (checked as the plant checks a wire
        /// command, no clamp).
        fn tick(&mut self, k: u64, commands: &[PilotCommand]) {
            let mut round = self.policy.commands(tick(k), self.command_tick);
            for c in commands {
                let checked =
                    crate::sim::command_controls(c).map(|c| (c, ClampedFields::default()));
                round.take(c, checked);
            }
            let decided = round.decide();
            let checked = self
                .policy
                .check_pilot(tick(k), self.command_tick_after(decided));
            for e in [decided, checked].into_iter().flatten() {
                match e {
                    PilotEffect::Apply {
                        controls,
                        command_tick,
                        ends_fallback,
                    } => {
                        self.controls = controls;
                        self.command_tick = command_tick;
                        if ends_fallback {
                            self.fallback = false;
                        }
                    }
                    PilotEffect::EngageFallback { controls } => {
                        self.fallback = true;
                        if let Some(c) = controls {
                            self.controls = c;
                        }
                    }
                }
                self.effects.push((k, e));
            }
        }

        fn command_tick_after(&self, e: Option<PilotEffect>) -> u64 {
            match e {
                Some(PilotEffect::Apply { command_tick, .. }) => command_tick,
                _ => self.command_tick,
            }
        }

        fn engaged_at(&self) -> Vec<u64> {
            self.effects
                .iter()
                .filter(|(_, e)| matches!(e, PilotEffect::EngageFallback { .. }))
                .map(|(k, _)| *k)
                .collect()
        }
    }

    #[test]
    fn a_pilot_silent_past_its_limit_is_replaced_by_the_fallback_at_the_first_tick_beyond_it() {
        let mut p = Plant::new(Fallback::NeutralBrake);
        // Answers ticks 0..=99 as they come, then nothing.
        for k in 0..400 {
            let c = command(k, 7, 0.1);
            p.tick(
                k,
                if k < 100 {
                    std::slice::from_ref(&c)
                } else {
                    &[]
                },
            );
        }
        // The answer to 99 is 50 ms old at tick 149 (still within the limit) and older at
        // 150: the fallback takes over there, once, with full brake and neutral surfaces.
        assert_eq!(p.engaged_at(), [150]);
        assert!(p.fallback && p.policy.in_fallback());
        assert_eq!(
            (
                p.controls.brake_left,
                p.controls.brake_right,
                p.controls.rudder_rad
            ),
            (1.0, 1.0, 0.0)
        );
        let r = p.policy.log().get(FaultKind::PilotStale).unwrap();
        assert_eq!((r.count, r.first_tick), (1, 150));
        assert!(
            r.details[0].detail.contains("last answered tick 99"),
            "{r:?}"
        );
        assert!((r.details[0].time_s - 0.150).abs() < 1e-12);
        let o = &p.policy.episodes().outages;
        assert_eq!(o.len(), 1);
        assert_eq!((o[0].last_answered_tick, o[0].detected_tick), (99, 150));
        assert_eq!((o[0].process_before, o[0].recovered_tick), (Some(7), None));
    }

    #[test]
    fn a_pilot_never_heard_is_replaced_once_the_run_is_past_the_limit() {
        let mut p = Plant::new(Fallback::Hold);
        for k in 0..200 {
            p.tick(k, &[]);
        }
        // Ticks 0..=50 are the first 50 ms, given to a pilot to start; 51 is past them.
        assert_eq!(p.engaged_at(), [51]);
        // Hold keeps the controls there were.
        assert_eq!(p.controls, Controls::default());
        let r = p.policy.log().get(FaultKind::PilotStale).unwrap();
        assert!(
            r.details[0].detail.contains("last answered tick none"),
            "{r:?}"
        );
    }

    #[test]
    fn a_late_command_is_applied_up_to_the_limit_and_not_beyond() {
        // A command answering tick 10 arrives at tick 60 (50 ticks late), one more at 61.
        let mut p = Plant::new(Fallback::NeutralBrake);
        p.tick(60, &[command(10, 1, 0.2)]);
        assert_eq!(p.command_tick, 10);
        let mut q = Plant::new(Fallback::NeutralBrake);
        q.tick(61, &[command(10, 1, 0.2)]);
        assert_eq!(q.command_tick, NO_TICK);
        // And at 61 nothing was ever applied, so the fallback flies.
        assert_eq!(q.engaged_at(), [61]);
    }

    #[test]
    fn of_a_tick_s_commands_the_newest_answer_is_applied_whatever_their_order() {
        let mut p = Plant::new(Fallback::NeutralBrake);
        p.tick(
            20,
            &[
                command(19, 1, 0.3),
                command(20, 1, 0.1),
                command(18, 1, 0.2),
            ],
        );
        assert_eq!((p.command_tick, p.controls.rudder_rad), (20, 0.1));
    }

    #[test]
    fn a_returning_pilot_ends_the_fallback_and_a_new_process_is_a_handover() {
        let mut p = Plant::new(Fallback::NeutralBrake);
        for k in 0..500 {
            let c = match k {
                0..100 => vec![command(k, 1, 0.1)],
                300.. => vec![command(k, 2, 0.05)],
                _ => vec![],
            };
            p.tick(k, &c);
        }
        assert_eq!(p.engaged_at(), [150]);
        // The first command of pid 2 (tick 300) is fresh: it flies again from there.
        let back: Vec<_> = p
            .effects
            .iter()
            .filter(|(_, e)| {
                matches!(
                    e,
                    PilotEffect::Apply {
                        ends_fallback: true,
                        ..
                    }
                )
            })
            .collect();
        assert_eq!(back.len(), 1);
        assert_eq!(back[0].0, 300);
        assert!(!p.fallback && !p.policy.in_fallback());
        assert_eq!((p.command_tick, p.controls.rudder_rad), (499, 0.05));
        let log = p.policy.log();
        let h = log.get(FaultKind::PilotHandover).unwrap();
        assert_eq!((h.count, h.first_tick), (1, 300));
        assert_eq!(h.details[0].detail, "pilot pid 1 -> 2");
        let r = log.get(FaultKind::PilotRecovered).unwrap();
        assert_eq!((r.count, r.first_tick), (1, 300));
        let e = p.policy.episodes();
        assert_eq!(e.handovers.len(), 1);
        let h = &e.handovers[0];
        assert_eq!(
            (h.tick, h.from, h.to, h.last_answered_by_from),
            (300, 1, 2, 99)
        );
        assert_eq!(e.outages.len(), 1);
        assert_eq!(
            (e.outages[0].recovered_tick, e.outages[0].process_after),
            (Some(300), Some(2))
        );
    }

    #[test]
    fn a_nan_command_is_refused_and_counts_as_no_answer() {
        let mut p = Plant::new(Fallback::NeutralBrake);
        for k in 0..300 {
            let rudder = if k < 100 { 0.1 } else { f64::NAN };
            p.tick(k, &[command(k, 1, rudder)]);
        }
        // Every command from tick 100 on is refused, the last good controls held, and the
        // pilot is as stale as a silent one: fallback at 150.
        assert_eq!(p.engaged_at(), [150]);
        let r = p.policy.log().get(FaultKind::CommandRejected).unwrap();
        assert_eq!((r.count, r.first_tick, r.last_tick), (200, 100, 299));
        assert!(r.details[0].detail.contains("rudder_rad"), "{r:?}");
        assert!(
            p.effects
                .iter()
                .all(|(k, e)| *k < 100 || matches!(e, PilotEffect::EngageFallback { .. }))
        );
    }

    #[test]
    fn a_clamped_command_is_applied_and_recorded() {
        let mut p = policy(Fallback::NeutralBrake);
        let c = command(5, 1, 0.1);
        let mut round = p.commands(tick(5), NO_TICK);
        round.take(&c, Ok((Controls::default(), ClampedFields::RUDDER)));
        assert!(matches!(
            round.decide(),
            Some(PilotEffect::Apply {
                command_tick: 5,
                ends_fallback: false,
                ..
            })
        ));
        let r = p.log().get(FaultKind::CommandClamped).unwrap();
        assert!(
            r.details[0].detail.starts_with("rudder_rad clamped"),
            "{r:?}"
        );
    }

    #[test]
    fn the_wind_is_held_once_stale_and_only_a_fresh_sample_ends_the_spell() {
        let mut p = policy(Fallback::NeutralBrake);
        let mut wind_tick = NO_TICK;
        let mut samples = BTreeMap::new();
        // Samples for 0..=99 each at its tick; the one for 110 arrives at 250, late; fresh
        // ones again from 300.
        for k in 0..100 {
            samples.insert(k, k);
        }
        samples.insert(250, 110);
        for k in 300..400 {
            samples.insert(k, k);
        }
        for k in 0..400 {
            if let Some(&answered) = samples.get(&k) {
                wind_tick = answered;
                p.on_wind_applied(tick(k), answered, 0);
            }
            p.check_gust(tick(k), wind_tick, 0);
        }
        let log = p.log();
        let stale = log.get(FaultKind::GustStale).unwrap();
        assert_eq!((stale.count, stale.first_tick), (1, 150));
        let back = log.get(FaultKind::GustRecovered).unwrap();
        assert_eq!((back.count, back.first_tick), (1, 300));
        assert_eq!(back.details[0].detail, "wind for tick 300");
        let o = &p.episodes().outages;
        assert_eq!(o.len(), 1);
        assert_eq!((o[0].peer, o[0].last_answered_tick), (Peer::Gust, 99));
        assert_eq!(o[0].recovered_tick, Some(300));
    }

    #[test]
    fn no_wind_yet_is_never_stale() {
        let mut p = policy(Fallback::NeutralBrake);
        for k in 0..1000 {
            p.check_gust(tick(k), NO_TICK, 0);
        }
        assert!(p.log().records().is_empty());
    }

    #[test]
    fn the_newest_wind_sample_is_the_one_for_the_latest_tick_and_of_two_the_later() {
        let arrive = |tick: u64, seq: u64| Arrived {
            msg: WindSample {
                tick,
                seq,
                ..WindSample::default()
            },
            received_ns: 0,
        };
        let winds = [arrive(5, 0), arrive(7, 1), arrive(6, 2), arrive(7, 3)];
        let w = FaultPolicy::newest_wind(&winds).unwrap();
        assert_eq!((w.tick, w.seq), (7, 3));
        assert!(FaultPolicy::newest_wind(&[]).is_none());
    }

    #[test]
    fn a_pilot_node_going_is_noted_once_per_going() {
        let mut p = policy(Fallback::NeutralBrake);
        let seen = [
            Some(true),
            None,
            Some(false),
            Some(false),
            None,
            Some(true),
            Some(false),
        ];
        for (k, alive) in seen.into_iter().enumerate() {
            p.on_pilot_liveness(tick(k as u64), alive);
        }
        let r = p.log().get(FaultKind::PilotDead).unwrap();
        assert_eq!((r.count, r.first_tick, r.last_tick), (2, 2, 6));
    }

    #[test]
    fn a_stall_is_recorded_with_its_lateness() {
        let mut p = policy(Fallback::NeutralBrake);
        p.on_stall(tick(42), 12_300_000, 12);
        let r = p.log().get(FaultKind::PlantStall).unwrap();
        assert_eq!(
            r.details[0].detail,
            "woke 12.3 ms late, 12 deadlines skipped"
        );
        assert_eq!(p.episodes().stalls[0].skipped_ticks, 12);
    }

    #[test]
    fn a_fallback_is_named_as_the_command_line_names_it_and_read_back() {
        for f in Fallback::ALL {
            assert_eq!(f.as_str().parse::<Fallback>(), Ok(f));
        }
        let e = "brake".parse::<Fallback>().unwrap_err().to_string();
        assert_eq!(e, "unknown fallback `brake` (allowed: hold, neutral-brake)");
    }
}
