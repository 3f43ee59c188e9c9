//! Episodes of a run, kept one by one (and bounded) for `timing.json`: a peer's outage from
//! the plant noticing it to its recovery, a handover to a new peer process, a stall of the
//! plant's own clock; and each peer process's command accounting. Every episode carries the
//! plant's `CLOCK_MONOTONIC` time, the clock every process of the machine shares, so another
//! program's log (the chaos injector's) can be joined with it.
//!
//! The [`crate::faults::FaultLog`] counts faults by kind; this keeps each occurrence, which
//! the restart events and the chaos soak's report need.

use bridge::messages::NO_TICK;
use serde::{Deserialize, Serialize};

use crate::seq::SeqReport;

/// How many episodes of each list are kept; later ones are only counted in `dropped`.
pub const EPISODES_KEPT: usize = 10_000;

/// A wake of the plant's clock at least this late is a [`Stall`], ns (10 ms: shorter skips,
/// which this VM's host makes by the hundred a minute, are only counted as overruns).
pub const STALL_MIN_NS: u64 = 10_000_000;

/// Which peer an episode is about.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Peer {
    /// The pilot process.
    Pilot,
    /// The gust process.
    Gust,
}

/// A peer's outage: from the tick its answers were found stale to its first fresh answer.
///
/// A peer process is named by `process`: the pilot's pid (each command carries it); the gust's
/// number from 0 in the run (a wind sample carries no pid: a sequence number starting again at
/// 0 is a new gust process).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Outage {
    /// The peer.
    pub peer: Peer,
    /// The newest tick the peer had answered when it was found stale ([`NO_TICK`]: none).
    pub last_answered_tick: u64,
    /// The process whose answers stopped.
    pub process_before: Option<u64>,
    /// Tick at which the answers were found stale (the fallback or the held wind took over).
    pub detected_tick: u64,
    /// The plant's `CLOCK_MONOTONIC` then, ns.
    pub detected_ns: u64,
    /// Tick at which the pilot's node was seen gone, if it was (the pilot watch).
    pub dead_tick: Option<u64>,
    /// The plant's `CLOCK_MONOTONIC` then, ns.
    pub dead_ns: Option<u64>,
    /// Tick of the first fresh answer after it (`None`: not recovered by the end of the run).
    pub recovered_tick: Option<u64>,
    /// The plant's `CLOCK_MONOTONIC` then, ns.
    pub recovered_ns: Option<u64>,
    /// The process whose answer ended it.
    pub process_after: Option<u64>,
}

/// Answers now come from another process of the same peer.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Handover {
    /// The peer.
    pub peer: Peer,
    /// Tick at which the first answer of the new process arrived.
    pub tick: u64,
    /// The plant's `CLOCK_MONOTONIC` then, ns.
    pub ns: u64,
    /// The process before.
    pub from: u64,
    /// The new process.
    pub to: u64,
    /// The newest tick the process before had answered ([`NO_TICK`]: none).
    pub last_answered_by_from: u64,
}

/// A wake of the plant's clock at least [`STALL_MIN_NS`] late: deadlines were skipped (the
/// host, or a SIGSTOP, held the plant).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Stall {
    /// The first tick after the stall.
    pub tick: u64,
    /// The plant's `CLOCK_MONOTONIC` at that wake, ns.
    pub ns: u64,
    /// How late that wake was, us.
    pub late_us: f64,
    /// Deadlines skipped.
    pub skipped_ticks: u64,
    /// Tick of the first fresh command applied that answers a state of the stall's tick or
    /// later.
    pub fresh_command_tick: Option<u64>,
    /// The plant's `CLOCK_MONOTONIC` then, ns.
    pub fresh_command_ns: Option<u64>,
}

/// What the plant received from one peer process (a new process is counted from 0 again).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ProcessAccount {
    /// The peer.
    pub peer: Peer,
    /// Its process (the pilot's pid, the gust's number; see [`Outage`]).
    pub process: u64,
    /// Tick at which its first answer arrived.
    pub first_tick: u64,
    /// Tick at which its last answer arrived.
    pub last_tick: u64,
    /// Its sequence accounting: every number from 0 to `highest` received once is
    /// `received == highest + 1`, `lost == 0`, `duplicates == 0`.
    pub seq: SeqReport,
}

/// The episodes of a run.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Episodes {
    /// Peer outages, in the order they were detected.
    pub outages: Vec<Outage>,
    /// Handovers to new peer processes.
    pub handovers: Vec<Handover>,
    /// Stalls of the plant's clock.
    pub stalls: Vec<Stall>,
    /// Episodes not kept because a list was full ([`EPISODES_KEPT`]).
    pub dropped: u64,
    #[serde(skip)]
    pending_dead: Option<(u64, u64)>,
}

fn push<T>(list: &mut Vec<T>, dropped: &mut u64, item: T) {
    if list.len() < EPISODES_KEPT {
        list.push(item);
    } else {
        *dropped += 1;
    }
}

impl Episodes {
    /// The outage of `peer` still open (detected, not yet recovered), if kept.
    fn open(&mut self, peer: Peer) -> Option<&mut Outage> {
        self.outages
            .iter_mut()
            .rev()
            .find(|o| o.peer == peer)
            .filter(|o| o.recovered_tick.is_none())
    }

    /// `peer`'s answers were found stale at `tick`; the newest it had answered is
    /// `last_answered_tick`, from `process`.
    pub fn outage_detected(
        &mut self,
        peer: Peer,
        tick: u64,
        ns: u64,
        last_answered_tick: u64,
        process: Option<u64>,
    ) {
        let (dead_tick, dead_ns) = match (peer, self.pending_dead.take()) {
            (Peer::Pilot, Some((t, n))) => (Some(t), Some(n)),
            _ => (None, None),
        };
        let o = Outage {
            peer,
            last_answered_tick,
            process_before: process,
            detected_tick: tick,
            detected_ns: ns,
            dead_tick,
            dead_ns,
            recovered_tick: None,
            recovered_ns: None,
            process_after: None,
        };
        push(&mut self.outages, &mut self.dropped, o);
    }

    /// The pilot's node was seen gone at `tick`: noted in the open outage, or in the next one
    /// (the watch may see the death before the answers go stale).
    pub fn pilot_dead(&mut self, tick: u64, ns: u64) {
        match self.open(Peer::Pilot) {
            Some(o) if o.dead_tick.is_none() => {
                o.dead_tick = Some(tick);
                o.dead_ns = Some(ns);
            }
            Some(_) => {}
            None => self.pending_dead = Some((tick, ns)),
        }
    }

    /// A fresh answer from `process` ended `peer`'s open outage at `tick`.
    pub fn recovered(&mut self, peer: Peer, tick: u64, ns: u64, process: Option<u64>) {
        if peer == Peer::Pilot {
            self.pending_dead = None;
        }
        if let Some(o) = self.open(peer) {
            o.recovered_tick = Some(tick);
            o.recovered_ns = Some(ns);
            o.process_after = process;
        }
    }

    /// Answers of `peer` now come from `to` instead of `from`.
    pub fn handover(&mut self, peer: Peer, tick: u64, ns: u64, from: u64, to: u64, last: u64) {
        let h = Handover {
            peer,
            tick,
            ns,
            from,
            to,
            last_answered_by_from: last,
        };
        push(&mut self.handovers, &mut self.dropped, h);
    }

    /// The plant's clock woke `late_ns` late at `tick`, skipping `skipped` deadlines.
    pub fn stall(&mut self, tick: u64, ns: u64, late_ns: u64, skipped: u64) {
        let s = Stall {
            tick,
            ns,
            late_us: late_ns as f64 * 1e-3,
            skipped_ticks: skipped,
            fresh_command_tick: None,
            fresh_command_ns: None,
        };
        push(&mut self.stalls, &mut self.dropped, s);
    }

    /// A fresh command answering tick `answered` was applied at `tick`: the first that
    /// answers a state published at or after the last stall completes it (the loop is closed
    /// again).
    pub fn fresh_command(&mut self, tick: u64, answered: u64, ns: impl FnOnce() -> u64) {
        if let Some(s) = self
            .stalls
            .last_mut()
            .filter(|s| s.fresh_command_tick.is_none() && answered >= s.tick)
        {
            s.fresh_command_tick = Some(tick);
            s.fresh_command_ns = Some(ns());
        }
    }
}

/// One restart as the launcher logs it (a line of `OUT/restarts.jsonl`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RestartLine {
    /// `pilot` or `gust`.
    pub peer: Peer,
    /// 1 for the first restart of this peer in the run.
    pub attempt: u64,
    /// The exit status of the process that ended (128 + N: killed by signal N).
    pub exit_code: i32,
    /// The signal that killed it, if one did.
    pub signal: Option<i32>,
    /// Its pid.
    pub old_pid: u32,
    /// The pid of the process started in its place.
    pub new_pid: u32,
    /// The back-off waited before the restart, s.
    pub backoff_s: f64,
    /// When the new process was started, Unix time, s.
    pub restarted_unix_s: f64,
}

/// A restart joined with what the plant saw: the event `timing.json` lists under `restarts`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RestartEvent {
    /// The launcher's line.
    #[serde(flatten)]
    pub restart: RestartLine,
    /// The newest tick the process that ended had answered.
    pub last_answered_tick: Option<u64>,
    /// Tick at which the plant found its answers stale (`None`: the new process answered
    /// before the staleness limit).
    pub detected_tick: Option<u64>,
    /// Tick at which the first answer of the new process arrived.
    pub handover_tick: Option<u64>,
    /// Tick of the new process's first fresh answer applied (`None`: it never answered).
    pub recovered_tick: Option<u64>,
    /// `recovered_tick - last_answered_tick`: ticks from the death to the first fresh answer.
    pub ticks_to_recover: Option<u64>,
    /// Ticks flown by the fallback (pilot) or on held wind (gust) in this outage.
    pub outage_ticks: Option<u64>,
}

/// Joins the launcher's restarts with the plant's episodes: a pilot by the new pid (each
/// command carries it), a gust by its process number (restart `n` of the run starts gust
/// process `n`).
pub fn restart_events(lines: &[RestartLine], e: &Episodes) -> Vec<RestartEvent> {
    lines
        .iter()
        .map(|l| {
            let new = match l.peer {
                Peer::Pilot => u64::from(l.new_pid),
                Peer::Gust => l.attempt,
            };
            let h = e.handovers.iter().find(|h| h.peer == l.peer && h.to == new);
            let o = e
                .outages
                .iter()
                .find(|o| o.peer == l.peer && o.process_after == Some(new));
            let last = o
                .map(|o| o.last_answered_tick)
                .or(h.map(|h| h.last_answered_by_from))
                .filter(|t| *t != NO_TICK);
            let recovered = o.and_then(|o| o.recovered_tick).or(h.map(|h| h.tick));
            RestartEvent {
                restart: l.clone(),
                last_answered_tick: last,
                detected_tick: o.map(|o| o.detected_tick),
                handover_tick: h.map(|h| h.tick),
                recovered_tick: recovered,
                ticks_to_recover: last.and_then(|t| ticks_between(t, recovered)),
                outage_ticks: o.and_then(|o| ticks_between(o.detected_tick, o.recovered_tick)),
            }
        })
        .collect()
}

/// Ticks from `last_answered` (the newest tick a dead process answered) to `recovered` (the
/// first fresh answer after it); `None` when either is missing.
pub fn ticks_between(last_answered: u64, recovered: Option<u64>) -> Option<u64> {
    recovered
        .filter(|_| last_answered != NO_TICK)
        .map(|r| r.saturating_sub(last_answered))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_death_seen_before_the_silence_goes_to_the_outage_it_opens() {
        let mut e = Episodes::default();
        e.pilot_dead(120, 5);
        e.outage_detected(Peer::Pilot, 150, 7, 99, Some(11));
        e.recovered(Peer::Pilot, 400, 9, Some(12));
        let o = &e.outages[0];
        assert_eq!((o.dead_tick, o.detected_tick), (Some(120), 150));
        assert_eq!((o.recovered_tick, o.process_after), (Some(400), Some(12)));
        assert_eq!(
            ticks_between(o.last_answered_tick, o.recovered_tick),
            Some(301)
        );
        // A second spell of silence with no death has no dead tick.
        e.outage_detected(Peer::Pilot, 900, 10, 849, Some(12));
        assert_eq!(e.outages[1].dead_tick, None);
        assert_eq!(e.outages[1].recovered_tick, None);
    }

    #[test]
    fn the_pilots_and_the_gusts_outages_are_kept_apart() {
        let mut e = Episodes::default();
        e.outage_detected(Peer::Pilot, 100, 1, 49, Some(3));
        e.outage_detected(Peer::Gust, 110, 2, 59, Some(0));
        e.recovered(Peer::Gust, 200, 3, Some(1));
        e.pilot_dead(210, 4);
        assert_eq!(e.outages[0].recovered_tick, None);
        assert_eq!(e.outages[0].dead_tick, Some(210));
        assert_eq!(e.outages[1].dead_tick, None);
        assert_eq!(e.outages[1].process_after, Some(1));
    }

    #[test]
    fn a_stall_is_completed_by_the_first_fresh_command_answering_a_state_after_it() {
        let mut e = Episodes::default();
        e.fresh_command(5, 4, || 1);
        e.stall(10, 100, 300_000, 299);
        // The command waiting since before the stall answers tick 9: not yet.
        e.fresh_command(10, 9, || 150);
        e.fresh_command(11, 10, || 200);
        e.fresh_command(12, 11, || 300);
        let s = &e.stalls[0];
        assert_eq!(
            (s.fresh_command_tick, s.fresh_command_ns),
            (Some(11), Some(200))
        );
        assert_eq!((s.late_us, s.skipped_ticks), (300.0, 299));
    }

    fn line(peer: Peer, attempt: u64, old_pid: u32, new_pid: u32) -> RestartLine {
        RestartLine {
            peer,
            attempt,
            exit_code: 137,
            signal: Some(9),
            old_pid,
            new_pid,
            backoff_s: 0.1,
            restarted_unix_s: 0.0,
        }
    }

    #[test]
    fn restarts_are_joined_by_pid_for_the_pilot_and_by_process_number_for_the_gust() {
        let mut e = Episodes::default();
        // Pilot 10 dies after answering tick 499; stale at 550; pilot 11 answers at 900.
        e.outage_detected(Peer::Pilot, 550, 0, 499, Some(10));
        e.handover(Peer::Pilot, 900, 0, 10, 11, 499);
        e.recovered(Peer::Pilot, 900, 0, Some(11));
        // Pilot 11 dies after 1999 and pilot 12 answers at 2030, inside the staleness limit.
        e.handover(Peer::Pilot, 2030, 0, 11, 12, 1999);
        // Gust process 0 stops answering at 2999; process 1 answers at 3400.
        e.outage_detected(Peer::Gust, 3050, 0, 2999, Some(0));
        e.handover(Peer::Gust, 3400, 0, 0, 1, 2999);
        e.recovered(Peer::Gust, 3400, 0, Some(1));
        let lines = [
            line(Peer::Pilot, 1, 10, 11),
            line(Peer::Pilot, 2, 11, 12),
            line(Peer::Gust, 1, 20, 21),
            line(Peer::Pilot, 3, 12, 13),
        ];
        let ev = restart_events(&lines, &e);
        let got: Vec<_> = ev
            .iter()
            .map(|r| {
                (
                    r.detected_tick,
                    r.recovered_tick,
                    r.ticks_to_recover,
                    r.outage_ticks,
                )
            })
            .collect();
        assert_eq!(
            got,
            [
                (Some(550), Some(900), Some(401), Some(350)),
                (None, Some(2030), Some(31), None),
                (Some(3050), Some(3400), Some(401), Some(350)),
                // A restart the plant never heard from.
                (None, None, None, None),
            ]
        );
        let json = serde_json::to_value(&ev[0]).unwrap();
        assert_eq!(json["peer"], "pilot");
        assert_eq!(json["new_pid"], 11);
        assert_eq!(json["ticks_to_recover"], 401);
    }

    #[test]
    fn the_lists_are_bounded() {
        let mut e = Episodes::default();
        for k in 0..(EPISODES_KEPT as u64 + 7) {
            e.stall(k, k, 2_000_000, 1);
        }
        assert_eq!((e.stalls.len(), e.dropped), (EPISODES_KEPT, 7));
    }
}
