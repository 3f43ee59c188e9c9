//! The one tick loop, shared by `rollout simulate` (in-process peers), lockstep and real time
//! (iceoryx2 peers). Per tick `k`:
//!
//! 1. **state**: write the state of tick `k` once, over the message kept from the tick
//!    before ([`Sim::write_state_message`], `Kept`; the wheels
//!    only when a row is due to a recorder that keeps rows, [`Record::keeps_rows`], or the
//!    peers read them, [`Peers::reads_wheels`]); **publish**: hand it to the peers
//!    ([`Peers::publish`]);
//! 2. **receive**: collect the pilot's and the gust's answers ([`Peers::receive`]; in lockstep
//!    and in process those that echo `k`, in real time whatever has arrived, never waiting),
//!    check them and apply the newest fresh ones under the [`FaultPolicy`];
//! 3. **record**: hand the same state to the recorder when a row is due, and the tick (its
//!    answers and the inputs of its step) to the run log ([`Record::log_tick`]);
//! 4. **step**: one RK4 step to `k + 1` ([`Sim::advance`]).
//!
//! In real time a [`Pace::Deadlines`] clock wakes each tick at its absolute deadline.

use bridge::clock::{FixedRateClock, now_ns};
use bridge::messages::PlantState;

pub use crate::arrival::Inbox;
use crate::episodes::STALL_MIN_NS;
use crate::error::RuntimeError;
use crate::faults::{FaultPolicy, PilotEffect, TickTime};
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
    let mut kept = Kept::new();
    start(policy, stats);
    while !sim.done() {
        let Some(UntilStep {
            mut phases,
            bank_rad,
        }) = until_step(sim, peers, recorder, policy, stats, pace, &mut kept)?
        else {
            break;
        };
        sim.advance_with_bank(bank_rad);
        phases.lap(stats, Phase::Step);
        stats.note_tick_cost(phases.total_ns());
    }
    end(stats);
    Ok(())
}

/// What [`run`] does before its first tick: the policy's and the counters' clocks started.
pub(crate) fn start(policy: &mut FaultPolicy, stats: &mut TickStats) {
    policy.start_clock();
    stats.start_clock();
}

/// What [`run`] does after its last tick: the status line ended.
pub(crate) fn end(stats: &mut TickStats) {
    stats.end_status();
}

/// What the tick loop keeps from one tick to the next, so that a tick builds nothing anew:
/// the inbox of the answers and the state message, each tick's written over the last's
/// ([`Sim::write_state_message`]).
pub(crate) struct Kept {
    inbox: Inbox,
    state: PlantState,
}

impl Kept {
    /// An empty inbox and a default state message.
    pub(crate) fn new() -> Self {
        Kept {
            inbox: Inbox::new(),
            state: PlantState::default(),
        }
    }
}

/// A tick run up to the plant's step ([`until_step`]).
pub(crate) struct UntilStep {
    /// The lap times so far.
    pub(crate) phases: PhaseClock,
    /// The tick's bank as its state message carries it, for [`Sim::observe_with_bank`] (the
    /// answers taken change the inputs, not the state).
    pub(crate) bank_rad: f64,
}

/// One tick of [`run`] up to the plant's step: the pace's wait, the state published, the
/// answers taken, the row recorded. `None` when a stop was requested (the tick is not run).
pub(crate) fn until_step<P: Peers, R: Record>(
    sim: &mut Sim,
    peers: &mut P,
    recorder: &mut R,
    policy: &mut FaultPolicy,
    stats: &mut TickStats,
    pace: &mut Pace,
    kept: &mut Kept,
) -> Result<Option<UntilStep>, RuntimeError> {
    if let Pace::Deadlines(clock) = pace {
        let wake = clock.wait_next();
        stats.note_lateness(wake.lateness_ns);
        if wake.skipped > 0 && wake.lateness_ns >= STALL_MIN_NS {
            policy.on_stall(now(sim), wake.lateness_ns, wake.skipped);
        }
    }
    let k = sim.tick();
    if peers.stop_requested(k) {
        tracing::info!("stopped by signal at tick {k}");
        return Ok(None);
    }
    stats.maybe_report_window(pace.missed_and_overruns())?;
    stats.maybe_show_status(sim, pace.missed_and_overruns().0, policy.in_fallback());
    let mut phases = PhaseClock::start(stats.measures_phases());
    let record_due = sim.record_due() && recorder.keeps_rows();
    let Kept { inbox, state } = kept;
    sim.write_state_message(state, record_due || peers.reads_wheels());
    phases.lap(stats, Phase::State);
    peers.publish(state)?;
    stats.note_published(k, state.publish_ns);
    phases.lap(stats, Phase::Publish);
    inbox.clear();
    peers.receive(k, inbox)?;
    take_answers(sim, inbox, peers.pilot_alive(), policy, stats);
    phases.lap(stats, Phase::Receive);
    let row = if record_due {
        let kept = recorder.record(state);
        stats.note_row(kept);
        if kept { Row::Kept } else { Row::Dropped }
    } else {
        Row::NotDue
    };
    if recorder.logs() {
        let inputs = sim.step_inputs();
        stats.note_log(recorder.log_tick(state, row, inbox, &inputs));
    }
    phases.lap(stats, Phase::Record);
    Ok(Some(UntilStep {
        phases,
        bank_rad: state.bank_rad,
    }))
}

/// Lap times of one tick's phases (nothing read when phases are not measured).
pub(crate) struct PhaseClock {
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

/// The tick as the fault policy is told of it.
fn now(sim: &Sim) -> TickTime {
    TickTime {
        tick: sim.tick(),
        time_s: sim.plant.time_s,
    }
}

/// Accounts for and checks every answer, tells the fault policy what arrived and does what it
/// decides: the newest valid fresh command applied, the newest wind applied, the fallback
/// engaged or ended.
fn take_answers(
    sim: &mut Sim,
    inbox: &Inbox,
    pilot_alive: Option<bool>,
    policy: &mut FaultPolicy,
    stats: &mut TickStats,
) {
    let at = now(sim);
    let k = at.tick;
    let mut commands = policy.commands(at, sim.command_tick());
    for a in &inbox.commands {
        stats.note_command(k, a, commands.stale(a.msg.tick));
        let checked = sim.check_command(&a.msg);
        if checked.is_err() {
            stats.pilot_seen.note_rejected();
        }
        commands.take(&a.msg, checked);
    }
    if let Some(effect) = commands.decide() {
        apply(sim, effect);
    }
    let wind_tick = sim.wind_tick();
    for a in &inbox.winds {
        if stats.note_wind(k, a, !policy.fresh(a.msg.tick, k)) {
            policy.on_gust_handover(at, stats.gust_process, wind_tick);
        }
    }
    if let Some(w) = FaultPolicy::newest_wind(&inbox.winds) {
        if sim.apply_wind(w) {
            policy.on_wind_applied(at, w.tick, stats.gust_process);
        } else {
            policy.on_wind_refused(at, w.tick);
        }
    }
    policy.on_pilot_liveness(at, pilot_alive);
    if let Some(effect) = policy.check_pilot(at, sim.command_tick()) {
        apply(sim, effect);
    }
    policy.check_gust(at, sim.wind_tick(), stats.gust_process);
    if policy.in_fallback() {
        stats.fallback_ticks += 1;
    }
    stats.note_freshness(k, sim.command_tick());
}

/// Does to the plant's inputs what the fault policy decided.
fn apply(sim: &mut Sim, effect: PilotEffect) {
    match effect {
        PilotEffect::Apply {
            controls,
            command_tick,
            ends_fallback,
        } => {
            sim.apply_checked_controls(controls, command_tick);
            if ends_fallback {
                sim.set_fallback(false);
            }
        }
        PilotEffect::EngageFallback { controls } => {
            sim.set_fallback(true);
            if let Some(c) = controls {
                sim.apply_fallback_controls(c);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use std::path::PathBuf;

    use bridge::messages::{PilotCommand, WindSample, state_flags};

    use super::*;
    use crate::arrival::Arrived;
    use crate::faults::FaultKind;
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
        let stale = policy.log().get(FaultKind::GustStale).unwrap();
        let back = policy.log().get(FaultKind::GustRecovered).unwrap();
        // Stale once more than 50 ticks behind the last applied (99); fresh again at 300.
        assert_eq!((stale.count, stale.first_tick), (1, 150));
        assert_eq!((back.count, back.first_tick), (1, 300));
        let o = &policy.episodes().outages;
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
        let stale = policy.log().get(FaultKind::PilotStale).unwrap();
        let back = policy.log().get(FaultKind::PilotRecovered).unwrap();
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
        let h = policy.log().get(FaultKind::PilotHandover).unwrap();
        assert_eq!((h.count, h.first_tick), (1, 400));
        assert_eq!(h.details[0].detail, "pilot pid 1 -> 2");
        let r = stats.command_report();
        assert_eq!((r.received, r.lost, r.duplicates), (1000, 0, 0));
        // The plant's own account agrees; in process nothing is timed, so nothing is "bad".
        let seen = stats.pilot_seen.report();
        assert_eq!((seen.received, seen.stale, seen.rejected), (1000, 0, 0));
        assert_eq!(seen.bad_stamps.total() + seen.unknown_tick, 0);
        assert_eq!(seen.response_latency_us.count, 0);
        assert_eq!(policy.log().count(FaultKind::PilotStale), 0);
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
