//! A peer's timing as the plant measures it, whatever language the peer is written in: for
//! every answer (pilot command or wind sample) the plant receives, its **response latency**
//! (`sent_ns - state_publish_ns`: the state's publication to the answer being sent, both
//! stamps carried by the answer) and its **loop latency** (the plant's own publication time of
//! the answered tick to the plant taking the answer, both on the plant's clock, so it holds
//! whatever the peer writes in its stamps).
//!
//! A foreign peer's stamps are not trusted: a zero stamp, an echo that is not the publication
//! time of the tick it answers, a send before the state's publication, or a send after the
//! plant already held the answer is counted by kind and kept out of the response histogram.
//! An answer to a tick the plant has not published (or no longer remembers) is counted and
//! kept out of both.

use serde::{Deserialize, Serialize};

use crate::latency::{LatencyStats, LatencySummary};

/// Publication times the plant remembers, by tick (ticks older than this are "unknown").
pub const PUBLISH_MEMORY_TICKS: usize = 4096;

// A tick's slot is its remainder by the memory's length, a mask when it is a power of two.
const _: () = assert!(PUBLISH_MEMORY_TICKS.is_power_of_two());

/// The publication time of each recent tick, as the plant stamped it: a ring of
/// [`PUBLISH_MEMORY_TICKS`] slots, the slot of tick `t` holding the last tick noted with its
/// remainder. Ticks noted untimed one after another from the first (an in-process run, a
/// replay) are kept as their range alone, which answers as the ring would; the ring is
/// filled from it at the first note that is timed or out of turn.
#[derive(Debug, Clone, Default)]
pub struct PublishTimes {
    /// Every tick noted so far, untimed and consecutive: the first and the last.
    untimed: Option<(u64, u64)>,
    /// The ring, once a note was timed or out of turn (or allocated ahead by
    /// [`PublishTimes::allocated`]).
    slots: Option<Box<Ring>>,
}

/// The slots of [`PublishTimes`]: `(tick, publish_ns)` of the last tick noted in each.
type Ring = [Option<(u64, u64)>; PUBLISH_MEMORY_TICKS];

impl PublishTimes {
    /// Memory whose ring is allocated now, so that noting allocates nothing (the plant
    /// process, whose loop must not allocate).
    pub fn allocated() -> Self {
        PublishTimes {
            untimed: None,
            slots: Some(empty_ring()),
        }
    }

    /// Remembers that tick `tick` was published at `publish_ns` (0: not timed, in process).
    pub fn note(&mut self, tick: u64, publish_ns: u64) {
        if self.slots.is_none() {
            match self.untimed {
                None if publish_ns == 0 => {
                    self.untimed = Some((tick, tick));
                    return;
                }
                Some((first, last)) if publish_ns == 0 && last.checked_add(1) == Some(tick) => {
                    self.untimed = Some((first, tick));
                    return;
                }
                _ => self.fill_ring(),
            }
        }
        if let Some(ring) = self.slots.as_mut() {
            ring[slot(tick)] = Some((tick, publish_ns));
        }
    }

    /// The ring as the untimed ticks noted so far left it.
    fn fill_ring(&mut self) {
        let mut ring = self.slots.take().unwrap_or_else(empty_ring);
        if let Some((first, last)) = self.untimed.take() {
            let from = first.max(last.saturating_sub(PUBLISH_MEMORY_TICKS as u64 - 1));
            for t in from..=last {
                ring[slot(t)] = Some((t, 0));
            }
        }
        self.slots = Some(ring);
    }

    /// The publication time of `tick`, if it is one of the last [`PUBLISH_MEMORY_TICKS`]
    /// published.
    pub fn of(&self, tick: u64) -> Option<u64> {
        match (&self.slots, self.untimed) {
            (Some(ring), _) => ring[slot(tick)]
                .filter(|(t, _)| *t == tick)
                .map(|(_, ns)| ns),
            (None, Some((first, last))) => {
                (first <= tick && tick <= last && last - tick < PUBLISH_MEMORY_TICKS as u64)
                    .then_some(0)
            }
            (None, None) => None,
        }
    }
}

/// A ring of [`PublishTimes`] with nothing in it.
fn empty_ring() -> Box<Ring> {
    vec![None; PUBLISH_MEMORY_TICKS]
        .into_boxed_slice()
        .try_into()
        .expect("a slice of the ring's length")
}

/// The slot of `tick` in [`PublishTimes`]: `tick % PUBLISH_MEMORY_TICKS`.
fn slot(tick: u64) -> usize {
    (tick % PUBLISH_MEMORY_TICKS as u64) as usize
}

/// An answer's stamps as received: which tick it answers, its echo of that state's
/// publication time and its own send time.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct AnswerStamps {
    /// The tick the answer echoes.
    pub tick: u64,
    /// The echoed `publish_ns` of that state, ns.
    pub state_publish_ns: u64,
    /// The peer's `CLOCK_MONOTONIC` at sending, ns.
    pub sent_ns: u64,
    /// The plant's `CLOCK_MONOTONIC` when it took the answer, ns (0: not timed).
    pub received_ns: u64,
}

/// Answers whose stamps could not be believed, by reason (each answer counted once, under
/// the first reason that applies, in this order).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct BadStamps {
    /// `state_publish_ns` or `sent_ns` is 0.
    pub zero: u64,
    /// `state_publish_ns` is not the publication time of the tick the answer echoes.
    pub echo_mismatch: u64,
    /// `sent_ns` is before `state_publish_ns` (sent before the state existed).
    pub before_state: u64,
    /// `sent_ns` is after the plant took the answer (sent in the future).
    pub in_future: u64,
}

impl BadStamps {
    /// All bad answers.
    pub fn total(&self) -> u64 {
        self.zero + self.echo_mismatch + self.before_state + self.in_future
    }
}

/// What the plant saw of one peer (`pilot_as_seen_by_plant`, `gust_as_seen_by_plant` in
/// `timing_plant.json`).
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct PeerSeenReport {
    /// Answers received.
    pub received: u64,
    /// Answers older than the staleness limit when they arrived (never applied).
    pub stale: u64,
    /// Answers refused (a pilot command with a non-finite control or a bad lock value; a
    /// non-finite wind sample).
    pub rejected: u64,
    /// Answers echoing a tick the plant has not published or no longer remembers (no latency).
    pub unknown_tick: u64,
    /// Answers with unbelievable stamps (kept out of `response_latency_us`).
    pub bad_stamps: BadStamps,
    /// State published -> answer sent (`sent_ns - state_publish_ns`), us; good stamps only.
    pub response_latency_us: LatencySummary,
    /// State published -> answer taken by the plant, both on the plant's clock, us. In lockstep
    /// the plant takes an answer as it arrives; in real time at the next tick's receive phase.
    pub loop_latency_us: LatencySummary,
}

/// Records [`PeerSeenReport`] for one peer.
#[derive(Debug, Clone, Default)]
pub struct PeerSeen {
    /// Counts so far (the summaries are filled in by [`PeerSeen::report`]).
    counts: PeerSeenReport,
    response: LatencyStats,
    loop_latency: LatencyStats,
}

impl PeerSeen {
    /// Its histograms allocated now (a real-time loop allocates nothing on its first tick);
    /// [`PeerSeen::default`] allocates each when first recorded into.
    pub fn new() -> Self {
        PeerSeen {
            response: LatencyStats::new(),
            loop_latency: LatencyStats::new(),
            ..PeerSeen::default()
        }
    }

    /// Accounts for one received answer; returns its response latency, ns, when its stamps
    /// are believable. `published` is the plant's memory of its publication times.
    #[inline]
    pub fn note(&mut self, a: &AnswerStamps, published: &PublishTimes) -> Option<u64> {
        self.counts.received += 1;
        let Some(plant_publish_ns) = published.of(a.tick) else {
            self.counts.unknown_tick += 1;
            return None;
        };
        if plant_publish_ns == 0 || a.received_ns == 0 {
            // In process: nothing is timed.
            return None;
        }
        self.note_timed(a, plant_publish_ns)
    }

    /// [`PeerSeen::note`] of an answer the plant timed, published at `plant_publish_ns`.
    #[inline(never)]
    fn note_timed(&mut self, a: &AnswerStamps, plant_publish_ns: u64) -> Option<u64> {
        self.loop_latency
            .record_ns(a.received_ns.saturating_sub(plant_publish_ns));
        let bad = &mut self.counts.bad_stamps;
        if a.state_publish_ns == 0 || a.sent_ns == 0 {
            bad.zero += 1;
        } else if a.state_publish_ns != plant_publish_ns {
            bad.echo_mismatch += 1;
        } else if a.sent_ns < a.state_publish_ns {
            bad.before_state += 1;
        } else if a.sent_ns > a.received_ns {
            bad.in_future += 1;
        } else {
            let ns = a.sent_ns - a.state_publish_ns;
            self.response.record_ns(ns);
            return Some(ns);
        }
        None
    }

    /// Counts an answer that was older than the staleness limit when it arrived.
    pub fn note_stale(&mut self) {
        self.counts.stale += 1;
    }

    /// Counts a refused answer.
    pub fn note_rejected(&mut self) {
        self.counts.rejected += 1;
    }

    /// The counts and percentiles so far.
    pub fn report(&self) -> PeerSeenReport {
        PeerSeenReport {
            response_latency_us: self.response.summary(),
            loop_latency_us: self.loop_latency.summary(),
            ..self.counts
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const US: u64 = 1_000;

    /// The ring alone, as the memory was before untimed ticks were kept as a range: the
    /// reference the memory must answer as.
    struct PlainRing(Vec<Option<(u64, u64)>>);

    impl PlainRing {
        fn note(&mut self, tick: u64, ns: u64) {
            let n = self.0.len() as u64;
            self.0[(tick % n) as usize] = Some((tick, ns));
        }
        fn of(&self, tick: u64) -> Option<u64> {
            let n = self.0.len() as u64;
            self.0[(tick % n) as usize]
                .filter(|(t, _)| *t == tick)
                .map(|(_, ns)| ns)
        }
    }

    /// Untimed runs one tick after another (longer than the memory, from tick 0 and from
    /// later), then a timed note, a repeated tick, a jump back or ahead: every tick near
    /// what was noted answers as the plain ring does, before and after each note, on the
    /// memory with its ring allocated ahead too.
    #[test]
    fn untimed_ticks_kept_as_a_range_answer_as_the_ring_does() {
        let n = PUBLISH_MEMORY_TICKS as u64;
        let mut seed = 0x2545_f491_4f6c_dd1d_u64;
        let mut next = |m: u64| {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            seed % m
        };
        let mut filled = 0;
        for case in 0..60 {
            let mut mem = if case % 5 == 4 {
                PublishTimes::allocated()
            } else {
                PublishTimes::default()
            };
            let mut reference = PlainRing(vec![None; PUBLISH_MEMORY_TICKS]);
            let start = [0, 7, n - 3, 3 * n + 11][case % 4];
            let run = [1, 5, n - 1, n, n + 1, 2 * n + 9][(case / 4) % 6];
            let mut notes: Vec<(u64, u64)> = (start..start + run).map(|t| (t, 0)).collect();
            let last = start + run - 1;
            let after = match next(6) {
                0 => vec![(last + 1, 5_000)],
                1 => vec![(last, 0)],
                2 => vec![(last.saturating_sub(next(2 * n)), 0)],
                3 => vec![(last + 2 + next(2 * n), 0)],
                4 => vec![(last + 1, 0), (last + 2, 9_000), (last + 3, 0)],
                _ => vec![],
            };
            notes.extend(after);
            let probes = |last: u64| {
                let lo = last.saturating_sub(n + 3);
                (lo..=last + 3).chain([0, 1, start, start.saturating_sub(1)])
            };
            for (i, &(t, ns)) in notes.iter().enumerate() {
                mem.note(t, ns);
                reference.note(t, ns);
                if i + 3 >= notes.len() || i % 997 == 0 {
                    for p in probes(t) {
                        assert_eq!(
                            mem.of(p),
                            reference.of(p),
                            "case {case}: tick {p} after {i}"
                        );
                    }
                }
            }
            filled += usize::from(mem.slots.is_some() && case % 5 != 4);
        }
        assert!(
            filled > 5,
            "the ring was filled from a range only {filled} times"
        );
    }

    fn published(ticks: std::ops::Range<u64>) -> PublishTimes {
        let mut p = PublishTimes::default();
        for k in ticks {
            p.note(k, 1_000_000 + k * 1_000 * US);
        }
        p
    }

    fn good(k: u64, response_us: u64, loop_us: u64) -> AnswerStamps {
        let publish = 1_000_000 + k * 1_000 * US;
        AnswerStamps {
            tick: k,
            state_publish_ns: publish,
            sent_ns: publish + response_us * US,
            received_ns: publish + loop_us * US,
        }
    }

    #[test]
    fn good_stamps_give_both_latencies_with_their_percentiles() {
        let p = published(0..1000);
        let mut seen = PeerSeen::default();
        for k in 0..1000 {
            // Response 1..=1000 us, loop 10 us more.
            let r = seen.note(&good(k, k + 1, k + 11), &p);
            assert_eq!(r, Some((k + 1) * US));
        }
        let r = seen.report();
        assert_eq!(
            (r.received, r.unknown_tick, r.bad_stamps.total()),
            (1000, 0, 0)
        );
        assert_eq!(r.response_latency_us.count, 1000);
        assert_eq!(r.loop_latency_us.count, 1000);
        let close = |got: f64, want: f64| (got - want).abs() <= want * 1e-3;
        assert!(close(r.response_latency_us.p50_us, 500.0), "{r:?}");
        assert!(close(r.response_latency_us.p99_us, 990.0), "{r:?}");
        assert!(close(r.response_latency_us.p999_us, 999.0), "{r:?}");
        assert_eq!(r.response_latency_us.max_us, 1000.0);
        assert_eq!(r.loop_latency_us.max_us, 1010.0);
    }

    #[test]
    fn garbage_stamps_are_counted_by_kind_and_kept_out_of_the_percentiles() {
        let p = published(0..100);
        let mut seen = PeerSeen::default();
        for k in 0..100 {
            seen.note(&good(k, 50, 60), &p);
        }
        let base = good(10, 50, 60);
        let garbage = [
            // Zero stamps.
            AnswerStamps { sent_ns: 0, ..base },
            AnswerStamps {
                state_publish_ns: 0,
                ..base
            },
            // An echo that is not the state's publication time.
            AnswerStamps {
                state_publish_ns: base.state_publish_ns + 1,
                ..base
            },
            // Sent before the state existed.
            AnswerStamps {
                sent_ns: base.state_publish_ns - 1,
                ..base
            },
            // Sent after the plant held it, far in the future.
            AnswerStamps {
                sent_ns: u64::MAX,
                ..base
            },
        ];
        for g in &garbage {
            assert_eq!(seen.note(g, &p), None, "{g:?}");
        }
        // Ticks the plant never published, or too long ago, or NO_TICK.
        for tick in [100, 5_000, u64::MAX] {
            assert_eq!(seen.note(&AnswerStamps { tick, ..base }, &p), None);
        }
        let r = seen.report();
        assert_eq!(r.received, 108);
        assert_eq!(
            r.bad_stamps,
            BadStamps {
                zero: 2,
                echo_mismatch: 1,
                before_state: 1,
                in_future: 1
            }
        );
        assert_eq!(r.unknown_tick, 3);
        // The percentiles are those of the good answers only.
        assert_eq!(r.response_latency_us.count, 100);
        assert_eq!(r.response_latency_us.max_us, 50.0);
        assert_eq!(r.response_latency_us.p50_us, 50.0);
        // The loop latency is on the plant's clock: garbage stamps do not touch it.
        assert_eq!(r.loop_latency_us.count, 105);
        assert_eq!(r.loop_latency_us.max_us, 60.0);
    }

    #[test]
    fn an_untimed_run_counts_but_measures_nothing() {
        let mut p = PublishTimes::default();
        p.note(0, 0);
        let mut seen = PeerSeen::default();
        let a = AnswerStamps {
            tick: 0,
            state_publish_ns: 0,
            sent_ns: 0,
            received_ns: 0,
        };
        assert_eq!(seen.note(&a, &p), None);
        seen.note_stale();
        seen.note_rejected();
        let r = seen.report();
        assert_eq!((r.received, r.stale, r.rejected), (1, 1, 1));
        assert_eq!(r.bad_stamps.total(), 0, "no clock, no bad stamps");
        assert_eq!(r.response_latency_us.count + r.loop_latency_us.count, 0);
    }

    #[test]
    fn the_publication_memory_forgets_ticks_it_has_overwritten() {
        let mut p = PublishTimes::default();
        p.note(3, 7);
        assert_eq!(p.of(3), Some(7));
        p.note(3 + PUBLISH_MEMORY_TICKS as u64, 9);
        assert_eq!(p.of(3), None);
        assert_eq!(p.of(3 + PUBLISH_MEMORY_TICKS as u64), Some(9));
        assert_eq!(p.of(u64::MAX), None);
    }
}
