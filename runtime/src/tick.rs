//! The one tick loop, shared by `rollout simulate` (in-process peers), lockstep and real time
//! (iceoryx2 peers). Per tick `k`:
//!
//! 1. **state**: build the state of tick `k` once ([`Sim::state_message_with`]; the wheels
//!    only when a row is due or the peers read them, [`Peers::reads_wheels`]); **publish**:
//!    hand it to the peers ([`Peers::publish`]);
//! 2. **receive**: collect the pilot's and the gust's answers ([`Peers::receive`]; in lockstep
//!    and in process those that echo `k`, in real time whatever has arrived, never waiting),
//!    check them and apply the newest fresh ones under the [`FaultPolicy`];
//! 3. **record**: hand the same state to the recorder when a row is due, and the tick (its
//!    answers and the inputs of its step) to the run log ([`Record::log_tick`]);
//! 4. **step**: one RK4 step to `k + 1` ([`Sim::advance`]).
//!
//! In real time a [`Pace::Deadlines`] clock wakes each tick at its absolute deadline.

use bridge::clock::{FixedRateClock, now_ns};
use bridge::messages::{NO_TICK, PilotCommand, PlantState, WindSample};

use crate::arrival::Arrived;
pub use crate::arrival::Inbox;
use crate::episodes::{Peer, STALL_MIN_NS};
use crate::error::RuntimeError;
use crate::faults::{FaultKind, FaultPolicy};
use crate::latency::Phase;
use crate::sim::Sim;
pub use crate::sink::{Record, Row};
use crate::tick_stats::TickStats;

/// The pilot and the gust, as the plant sees them: linked into this process, or other
/// processes behind iceoryx2.
pub trait Peers {
    /// Hands the state of a tick to the peers (a transport stamps its publication time).
    fn publish(&mut self, state: &mut PlantState) -> Result<(), RuntimeError>;
    /// Adds the peers' answers for tick `k` to `inbox`.
    fn receive(&mut self, k: u64, inbox: &mut Inbox) -> Result<(), RuntimeError>;
    /// Whether a stop was requested (SIGINT or SIGTERM) before tick `k`.
    fn stop_requested(&mut self, _k: u64) -> bool {
        false
    }
    /// Whether the pilot's process is alive, where that is watched.
    fn pilot_alive(&self) -> Option<bool> {
        None
    }
    /// Whether the peers read the wheels in the state they are handed (a transport cannot
    /// know what the processes behind it read, so yes by default). Where they do not, a tick
    /// with no row due skips working the wheels out.
    fn reads_wheels(&self) -> bool {
        true
    }
}

/// How ticks are paced.
#[derive(Debug)]
pub enum Pace {
    /// As fast as the peers answer.
    Free,
    /// Each tick at its absolute deadline (real time, or paced lockstep).
    Deadlines(FixedRateClock),
}

impl Pace {
    /// Missed ticks and overruns of the clock (zero when unpaced).
    pub fn missed_and_overruns(&self) -> (u64, u64) {
        match self {
            Pace::Free => (0, 0),
            Pace::Deadlines(c) => (c.missed_ticks(), c.overruns()),
        }
    }
}

/// Runs `sim` to its end (or to a stop request) against `peers`.
pub fn run<P: Peers, R: Record>(
    sim: &mut Sim,
    peers: &mut P,
    recorder: &mut R,
    policy: &mut FaultPolicy,
    stats: &mut TickStats,
    pace: &mut Pace,
) -> Result<(), RuntimeError> {
    let mut inbox = Inbox::new();
    policy.start_clock();
    stats.start_clock();
    while !sim.done() {
        if let Pace::Deadlines(clock) = pace {
            let wake = clock.wait_next();
            stats.note_lateness(wake.lateness_ns);
            if wake.skipped > 0 && wake.lateness_ns >= STALL_MIN_NS {
                note_stall(sim, policy, wake.lateness_ns, wake.skipped);
            }
        }
        let k = sim.tick();
        if peers.stop_requested(k) {
            tracing::info!("stopped by signal at tick {k}");
            break;
        }
        stats.maybe_report_window(pace.missed_and_overruns())?;
        stats.maybe_show_status(sim, pace.missed_and_overruns().0, policy.in_fallback);
        let mut phases = PhaseClock::start(stats.measures_phases());
        let record_due = sim.record_due();
        let mut state = sim.state_message_with(record_due || peers.reads_wheels());
        phases.lap(stats, Phase::State);
        peers.publish(&mut state)?;
        stats.note_published(k, state.publish_ns);
        phases.lap(stats, Phase::Publish);
        inbox.clear();
        peers.receive(k, &mut inbox)?;
        apply_inputs(sim, &inbox, peers.pilot_alive(), policy, stats);
        phases.lap(stats, Phase::Receive);
        let row = match record_due {
            false => Row::NotDue,
            true => {
                let kept = recorder.record(&state);
                stats.note_row(kept);
                if kept { Row::Kept } else { Row::Dropped }
            }
        };
        if recorder.logs() {
            let inputs = sim.step_inputs();
            stats.note_log(recorder.log_tick(&state, row, &inbox, &inputs));
        }
        phases.lap(stats, Phase::Record);
        sim.advance();
        phases.lap(stats, Phase::Step);
        stats.note_tick_cost(phases.total_ns());
    }
    stats.end_status();
    Ok(())
}

/// Lap times of one tick's phases (nothing read when phases are not measured).
struct PhaseClock {
    on: bool,
    start_ns: u64,
    last_ns: u64,
}

impl PhaseClock {
    fn start(on: bool) -> Self {
        let t = if on { now_ns() } else { 0 };
        PhaseClock {
            on,
            start_ns: t,
            last_ns: t,
        }
    }

    fn lap(&mut self, stats: &mut TickStats, phase: Phase) {
        if self.on {
            let t = now_ns();
            stats.note_phase(phase, t - self.last_ns);
            self.last_ns = t;
        }
    }

    fn total_ns(&self) -> u64 {
        self.last_ns - self.start_ns
    }
}

/// Checks every answer, applies the newest fresh ones, and runs the fault policy.
fn apply_inputs(
    sim: &mut Sim,
    inbox: &Inbox,
    pilot_alive: Option<bool>,
    policy: &mut FaultPolicy,
    stats: &mut TickStats,
) {
    let k = sim.tick();
    apply_commands(sim, &inbox.commands, policy, stats);
    apply_winds(sim, &inbox.winds, policy, stats);
    if let Some(alive) = pilot_alive {
        note_pilot_liveness(sim, alive, policy);
    }
    check_pilot_staleness(sim, policy);
    check_gust_staleness(sim, policy, stats.gust_process);
    if policy.in_fallback {
        stats.fallback_ticks += 1;
    }
    stats.note_freshness(k, sim.command_tick());
}

/// Every command is accounted for and checked; the newest valid one is applied if fresh.
fn apply_commands(
    sim: &mut Sim,
    commands: &[Arrived<PilotCommand>],
    policy: &mut FaultPolicy,
    stats: &mut TickStats,
) {
    let (k, t) = (sim.tick(), sim.plant.time_s);
    let mut newest = None;
    for a in commands {
        let c = &a.msg;
        if let Some(from) = policy.pilot_pid.filter(|p| *p != c.pilot_pid) {
            policy.note(FaultKind::PilotHandover, k, t, || {
                format!("pilot pid {from} -> {}", c.pilot_pid)
            });
            let last = sim.command_tick();
            let (from, to) = (u64::from(from), u64::from(c.pilot_pid));
            policy
                .episodes
                .handover(Peer::Pilot, k, now_ns(), from, to, last);
        }
        policy.pilot_pid = Some(c.pilot_pid);
        stats.note_command(k, a, !policy.fresh(c.tick, k));
        match sim.check_command(c) {
            Ok((controls, clamped)) => {
                if !clamped.is_empty() {
                    policy.note(FaultKind::CommandClamped, k, t, || {
                        let names: Vec<_> = clamped.names().collect();
                        format!("{} clamped to the aircraft's limits", names.join(", "))
                    });
                }
                if newest.is_none_or(|(_, tick, _)| c.tick >= tick) {
                    newest = Some((controls, c.tick, c.pilot_pid));
                }
            }
            Err(e) => {
                stats.pilot_seen.note_rejected();
                policy.note(FaultKind::CommandRejected, k, t, || {
                    format!("{e} (command for tick {}); previous controls held", c.tick)
                })
            }
        }
    }
    if let Some((controls, tick, pid)) = newest.filter(|n| policy.fresh(n.1, k)) {
        sim.apply_controls(controls, tick);
        policy.episodes.fresh_command(k, tick, now_ns);
        if policy.in_fallback {
            policy.in_fallback = false;
            sim.set_fallback(false);
            policy.note(FaultKind::PilotRecovered, k, t, || {
                format!("fresh command from pid {pid}")
            });
            let ns = now_ns();
            policy
                .episodes
                .recovered(Peer::Pilot, k, ns, Some(u64::from(pid)));
        }
    }
}

/// Every wind sample is accounted for; the newest is applied.
fn apply_winds(
    sim: &mut Sim,
    winds: &[Arrived<WindSample>],
    policy: &mut FaultPolicy,
    stats: &mut TickStats,
) {
    let (k, t) = (sim.tick(), sim.plant.time_s);
    let mut newest: Option<&WindSample> = None;
    for a in winds {
        let w = &a.msg;
        let last = sim.wind_tick();
        if stats.note_wind(k, a, !policy.fresh(w.tick, k)) {
            let to = stats.gust_process;
            policy.note(FaultKind::GustHandover, k, t, || {
                format!("gust process {} -> {to} (sequence numbers from 0)", to - 1)
            });
            policy
                .episodes
                .handover(Peer::Gust, k, now_ns(), to - 1, to, last);
        }
        if newest.is_none_or(|n| w.tick >= n.tick) {
            newest = Some(w);
        }
    }
    let Some(w) = newest else { return };
    let process = stats.gust_process;
    if !sim.apply_wind(w) {
        policy.note(FaultKind::WindRejected, k, t, || {
            format!("non-finite wind for tick {}; last wind held", w.tick)
        });
    } else if policy.wind_stale && policy.fresh(w.tick, k) {
        policy.wind_stale = false;
        policy.note(FaultKind::GustRecovered, k, t, || {
            format!("wind for tick {}", w.tick)
        });
        policy
            .episodes
            .recovered(Peer::Gust, k, now_ns(), Some(process));
    }
}

fn note_pilot_liveness(sim: &Sim, alive: bool, policy: &mut FaultPolicy) {
    if policy.pilot_alive && !alive {
        policy.note(FaultKind::PilotDead, sim.tick(), sim.plant.time_s, || {
            "the pilot's node is gone".into()
        });
        policy.episodes.pilot_dead(sim.tick(), now_ns());
    }
    policy.pilot_alive = alive;
}

/// No command newer than the staleness limit: the fallback takes over.
fn check_pilot_staleness(sim: &mut Sim, policy: &mut FaultPolicy) {
    let (k, cmd_tick) = (sim.tick(), sim.command_tick());
    let stale = cmd_tick == NO_TICK || !policy.fresh(cmd_tick, k);
    if policy.in_fallback || k <= policy.stale_ticks || !stale {
        return;
    }
    policy.in_fallback = true;
    sim.set_fallback(true);
    let pid = policy.pilot_pid.map(u64::from);
    policy
        .episodes
        .outage_detected(Peer::Pilot, k, now_ns(), cmd_tick, pid);
    let (limit, fallback, alive) = (policy.stale_ticks, policy.fallback, policy.pilot_alive);
    policy.note(FaultKind::PilotStale, k, sim.plant.time_s, || {
        let heard = if cmd_tick == NO_TICK {
            "none".to_string()
        } else {
            cmd_tick.to_string()
        };
        let node = if alive { "alive" } else { "gone" };
        format!(
            "no command newer than {limit} ticks (last answered tick {heard}, node {node}); fallback {fallback:?}"
        )
    });
    if let Some(c) = fallback.controls() {
        sim.apply_fallback_controls(c);
    }
}

/// The clock woke `late_ns` late and skipped `skipped` deadlines before tick `k`.
fn note_stall(sim: &Sim, policy: &mut FaultPolicy, late_ns: u64, skipped: u64) {
    let k = sim.tick();
    policy.episodes.stall(k, now_ns(), late_ns, skipped);
    policy.note(FaultKind::PlantStall, k, sim.plant.time_s, || {
        format!(
            "woke {:.1} ms late, {skipped} deadlines skipped",
            late_ns as f64 * 1e-6
        )
    });
}

/// No wind newer than the staleness limit: the last wind is held.
fn check_gust_staleness(sim: &Sim, policy: &mut FaultPolicy, process: u64) {
    let (k, wind_tick) = (sim.tick(), sim.wind_tick());
    if policy.wind_stale || wind_tick == NO_TICK || policy.fresh(wind_tick, k) {
        return;
    }
    policy.wind_stale = true;
    policy
        .episodes
        .outage_detected(Peer::Gust, k, now_ns(), wind_tick, Some(process));
    let limit = policy.stale_ticks;
    policy.note(FaultKind::GustStale, k, sim.plant.time_s, || {
        format!("no wind newer than {limit} ticks; last wind held")
    });
}

#[cfg(test)]
mod tests {
    use std::path::PathBuf;

    use bridge::messages::state_flags;

    use super::*;
    use crate::inproc;
    use crate::tasks::{GustTask, PilotTask};

    fn scenario() -> (crate::scenario::Scenario, pilot_model::PilotConfig) {
        let path = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
            .join("../configs/scenarios/sgs_1_34_bank_into_swerve.toml");
        inproc::load(
            &path,
            &["duration_s=1".into(), "output_every_steps=1".into()],
        )
        .unwrap()
    }

    /// The scenario's pilot and gust, but the pilot is silent for the ticks in `silent` and
    /// signs its commands with `pid_after` from tick `switch_at` on.
    struct Scripted {
        pilot: PilotTask,
        second: PilotTask,
        gust_task: GustTask,
        silent: std::ops::Range<u64>,
        switch_at: u64,
        inbox: Vec<Arrived<PilotCommand>>,
        winds: Vec<Arrived<WindSample>>,
        gust: GustScript,
    }

    /// The gust is silent for `silent`; its answers to `late` (within `silent`) are held and
    /// arrive together at tick `release_at`.
    #[derive(Default)]
    struct GustScript {
        silent: std::ops::Range<u64>,
        late: std::ops::Range<u64>,
        release_at: u64,
        held: Vec<Arrived<WindSample>>,
    }

    impl Peers for Scripted {
        fn publish(&mut self, s: &mut PlantState) -> Result<(), RuntimeError> {
            if !self.silent.contains(&s.tick) {
                let p = if s.tick < self.switch_at {
                    &mut self.pilot
                } else {
                    &mut self.second
                };
                self.inbox.push(Arrived {
                    msg: p.answer(s),
                    received_ns: 0,
                });
            }
            let g = &mut self.gust;
            if s.tick == g.release_at {
                self.winds.append(&mut g.held);
            }
            if !g.silent.contains(&s.tick) || g.late.contains(&s.tick) {
                let a = Arrived {
                    msg: self.gust_task.answer(s),
                    received_ns: 0,
                };
                if g.late.contains(&s.tick) {
                    g.held.push(a);
                } else {
                    self.winds.push(a);
                }
            }
            Ok(())
        }
        fn receive(&mut self, _k: u64, inbox: &mut Inbox) -> Result<(), RuntimeError> {
            inbox.commands.append(&mut self.inbox);
            inbox.winds.append(&mut self.winds);
            Ok(())
        }
    }

    fn run_scripted(silent: std::ops::Range<u64>, switch_at: u64) -> inproc::InProcessRun {
        run_scripted_gust(silent, switch_at, GustScript::default())
    }

    fn run_scripted_gust(
        silent: std::ops::Range<u64>,
        switch_at: u64,
        gust: GustScript,
    ) -> inproc::InProcessRun {
        let (sc, cfg) = scenario();
        let peers = Scripted {
            pilot: PilotTask::new(&sc, cfg.clone(), 1),
            second: PilotTask::new(&sc, cfg, 2),
            gust_task: GustTask::new(&sc),
            silent,
            switch_at,
            inbox: Vec::new(),
            winds: Vec::new(),
            gust,
        };
        inproc::run_with_peers(&sc, peers).unwrap()
    }

    #[test]
    fn old_wind_samples_arriving_after_a_stale_spell_do_not_end_it() {
        // Silent from tick 100 to 299; its answers to 100..119 arrive late, all at tick 250.
        let gust = GustScript {
            silent: 100..300,
            late: 100..120,
            release_at: 250,
            held: Vec::new(),
        };
        let inproc::InProcessRun { policy, stats, .. } = run_scripted_gust(0..0, u64::MAX, gust);
        let stale = policy.log.get(FaultKind::GustStale).unwrap();
        let back = policy.log.get(FaultKind::GustRecovered).unwrap();
        // Stale once more than 50 ticks behind the last applied (99); fresh again at 300.
        assert_eq!((stale.count, stale.first_tick), (1, 150));
        assert_eq!((back.count, back.first_tick), (1, 300));
        let o = &policy.episodes.outages;
        assert_eq!(o.len(), 1, "{o:?}");
        assert_eq!(
            (o[0].last_answered_tick, o[0].recovered_tick),
            (99, Some(300))
        );
        // Nothing was lost: the late samples are counted, in order.
        let w = stats.wind_report();
        assert_eq!((w.lost, w.duplicates), (0, 0));
        assert_eq!(w.received, 1000 - 200 + 20);
    }

    #[test]
    fn a_pilot_silent_past_the_staleness_limit_is_replaced_by_the_fallback_until_it_answers() {
        // Last answer for tick 99; stale once more than 50 ticks behind (tick 150); back at 300.
        let inproc::InProcessRun {
            recorder: rec,
            policy,
            stats,
            ..
        } = run_scripted(100..300, u64::MAX);
        let stale = policy.log.get(FaultKind::PilotStale).unwrap();
        let back = policy.log.get(FaultKind::PilotRecovered).unwrap();
        assert_eq!((stale.count, stale.first_tick), (1, 150));
        assert_eq!((back.count, back.first_tick), (1, 300));
        assert_eq!(stats.fallback_ticks, 150);
        assert!(stale.details[0].detail.contains("last answered tick 99"));
        // Each state shows the inputs acting on it: the fallback's from tick 151 to 300.
        for s in &rec.states {
            let fallback = (151..=300).contains(&s.tick);
            assert_eq!(
                s.has_flag(state_flags::FALLBACK_ACTIVE),
                fallback,
                "tick {}",
                s.tick
            );
            if fallback {
                assert_eq!(
                    (s.brake_left, s.brake_right, s.rudder_rad, s.command_tick),
                    (1.0, 1.0, 0.0, 99)
                );
            }
        }
        assert_eq!(stats.fresh + stats.late + stats.without, 1000);
        // Fresh means answering this tick or the one before (real time's one-tick delay), so
        // ticks 101..300 held a late command.
        assert_eq!(stats.late, 199);
    }

    #[test]
    fn a_new_pilot_process_takes_over_counted_from_zero_with_nothing_lost() {
        let inproc::InProcessRun {
            sim, policy, stats, ..
        } = run_scripted(0..0, 400);
        let h = policy.log.get(FaultKind::PilotHandover).unwrap();
        assert_eq!((h.count, h.first_tick), (1, 400));
        assert_eq!(h.details[0].detail, "pilot pid 1 -> 2");
        let r = stats.command_report();
        assert_eq!((r.received, r.lost, r.duplicates), (1000, 0, 0));
        // The plant's own account agrees; in process nothing is timed, so nothing is "bad".
        let seen = stats.pilot_seen.report();
        assert_eq!((seen.received, seen.stale, seen.rejected), (1000, 0, 0));
        assert_eq!(seen.bad_stamps.total() + seen.unknown_tick, 0);
        assert_eq!(seen.response_latency_us.count, 0);
        assert_eq!(policy.log.count(FaultKind::PilotStale), 0);
        assert_eq!(sim.command_tick(), 999);
    }

    #[test]
    fn well_behaved_peers_in_process_leave_no_fault_record() {
        let (sc, cfg) = scenario();
        let r = inproc::run(&sc, &cfg).unwrap();
        assert!(r.faults.records().is_empty(), "{:?}", r.faults);
        assert_eq!(r.states.len(), 1000);
        assert_eq!(r.summary.ticks, 1000);
    }
}
