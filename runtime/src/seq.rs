//! Sequence-number accounting of a message stream: lost, duplicated, reordered, stale.

use serde::{Deserialize, Serialize};

const WINDOW_WORDS: usize = 16;
/// Sequence numbers behind the newest one that [`SeqTracker`] can still classify.
pub const SEQ_WINDOW: u64 = (WINDOW_WORDS * 64) as u64;

/// Loss and duplicate accounting over a stream of sequence numbers.
///
/// A sequence number above the newest seen counts every skipped one as lost. An older one within
/// [`SEQ_WINDOW`] is either a duplicate (already seen) or a reordered late arrival (which is then
/// no longer lost). Older than that, or below the first counted number, it is stale.
#[derive(Debug, Clone)]
pub struct SeqTracker {
    floor: Option<u64>,
    highest: Option<u64>,
    window: [u64; WINDOW_WORDS],
    report: SeqReport,
}

/// Counters of a [`SeqTracker`].
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct SeqReport {
    /// Every sequence number fed, including duplicates and stale ones.
    pub received: u64,
    /// Sequence numbers skipped and not (yet) received.
    pub lost: u64,
    /// Sequence numbers received more than once.
    pub duplicates: u64,
    /// Sequence numbers received after a higher one (they filled a gap).
    pub reordered: u64,
    /// Sequence numbers too old to classify (behind the window or below the first counted).
    pub stale: u64,
    /// Newest sequence number seen.
    pub highest: Option<u64>,
}

impl Default for SeqTracker {
    fn default() -> Self {
        Self::new()
    }
}

impl SeqTracker {
    /// A tracker expecting the stream to start at 0 (a late first number counts earlier ones lost).
    pub fn new() -> Self {
        Self::starting_at(Some(0))
    }

    /// A tracker that starts counting at the first number it sees (for a late joiner).
    pub fn joining() -> Self {
        Self::starting_at(None)
    }

    fn starting_at(floor: Option<u64>) -> Self {
        Self {
            floor,
            highest: None,
            window: [0; WINDOW_WORDS],
            report: SeqReport::default(),
        }
    }

    fn bit(seq: u64) -> (usize, u64) {
        let i = seq % SEQ_WINDOW;
        ((i / 64) as usize, 1u64 << (i % 64))
    }

    fn seen(&self, seq: u64) -> bool {
        let (w, b) = Self::bit(seq);
        self.window[w] & b != 0
    }

    fn mark(&mut self, seq: u64, on: bool) {
        let (w, b) = Self::bit(seq);
        if on {
            self.window[w] |= b;
        } else {
            self.window[w] &= !b;
        }
    }

    /// Accounts for one received sequence number.
    pub fn record(&mut self, seq: u64) {
        self.report.received += 1;
        let floor = *self.floor.get_or_insert(seq);
        if seq < floor {
            self.report.stale += 1;
            return;
        }
        match self.highest {
            None => {
                self.report.lost += seq - floor;
                self.advance(seq);
            }
            Some(h) if seq > h => {
                self.report.lost += seq - h - 1;
                self.advance(seq);
            }
            Some(h) if h - seq >= SEQ_WINDOW => self.report.stale += 1,
            Some(_) if self.seen(seq) => self.report.duplicates += 1,
            Some(_) => {
                self.mark(seq, true);
                self.report.lost -= 1;
                self.report.reordered += 1;
            }
        }
    }

    fn advance(&mut self, seq: u64) {
        match self.highest {
            Some(h) if seq - h < SEQ_WINDOW => (h + 1..seq).for_each(|s| self.mark(s, false)),
            _ => self.window = [0; WINDOW_WORDS],
        }
        self.mark(seq, true);
        self.highest = Some(seq);
        self.report.highest = Some(seq);
    }

    /// The counters so far.
    pub fn report(&self) -> SeqReport {
        self.report
    }
}

impl SeqReport {
    /// Adds another tracker's counts (a run with several pilots, one after the other).
    pub fn absorb(&mut self, o: &SeqReport) {
        self.received += o.received;
        self.lost += o.lost;
        self.duplicates += o.duplicates;
        self.reordered += o.reordered;
        self.stale += o.stale;
        self.highest = match (self.highest, o.highest) {
            (Some(a), Some(b)) => Some(a.max(b)),
            (a, b) => a.or(b),
        };
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn feed(t: &mut SeqTracker, seqs: &[u64]) -> SeqReport {
        seqs.iter().for_each(|s| t.record(*s));
        t.report()
    }

    #[test]
    fn in_order_stream_has_no_loss() {
        let r = feed(&mut SeqTracker::new(), &(0..2000).collect::<Vec<_>>());
        assert_eq!(
            r,
            SeqReport {
                received: 2000,
                highest: Some(1999),
                ..Default::default()
            }
        );
    }

    #[test]
    fn gaps_count_as_lost() {
        let r = feed(&mut SeqTracker::new(), &[0, 1, 4, 5, 9]);
        assert_eq!((r.received, r.lost, r.highest), (5, 2 + 3, Some(9)));
        // A stream expected from 0 that starts at 3 lost 0, 1, 2.
        let r = feed(&mut SeqTracker::new(), &[3, 4]);
        assert_eq!(r.lost, 3);
        // A joiner does not count what came before it.
        let r = feed(&mut SeqTracker::joining(), &[3, 4, 6]);
        assert_eq!((r.lost, r.stale), (1, 0));
    }

    #[test]
    fn duplicates_are_counted_not_lost() {
        let r = feed(&mut SeqTracker::new(), &[0, 1, 1, 2, 0, 2, 3]);
        assert_eq!(
            (r.received, r.duplicates, r.lost, r.reordered),
            (7, 3, 0, 0)
        );
    }

    #[test]
    fn reordered_arrivals_fill_gaps() {
        let r = feed(&mut SeqTracker::new(), &[0, 2, 1, 5, 3, 4, 4]);
        assert_eq!(
            r,
            SeqReport {
                received: 7,
                lost: 0,
                duplicates: 1,
                reordered: 3,
                stale: 0,
                highest: Some(5),
            }
        );
        // Joiner: numbers below the first seen are stale.
        let r = feed(&mut SeqTracker::joining(), &[10, 9, 11]);
        assert_eq!((r.stale, r.lost, r.reordered), (1, 0, 0));
    }

    #[test]
    fn window_limits_classification() {
        let mut t = SeqTracker::new();
        t.record(0);
        t.record(SEQ_WINDOW + 10); // big jump clears the window
        assert_eq!(t.report().lost, SEQ_WINDOW + 9);
        t.record(5); // older than the window
        assert_eq!(t.report().stale, 1);
        t.record(SEQ_WINDOW + 9); // inside: a reordered late arrival
        t.record(SEQ_WINDOW + 9); // and then a duplicate
        let r = t.report();
        assert_eq!((r.reordered, r.duplicates, r.lost), (1, 1, SEQ_WINDOW + 8));
        // Window bits are recycled: seq s and s + SEQ_WINDOW share a slot.
        let mut t = SeqTracker::new();
        feed(
            &mut t,
            &(0..=SEQ_WINDOW + 3)
                .filter(|s| *s != SEQ_WINDOW + 1)
                .collect::<Vec<_>>(),
        );
        t.record(SEQ_WINDOW + 1);
        assert_eq!(
            (t.report().lost, t.report().reordered, t.report().duplicates),
            (0, 1, 0)
        );
    }

    #[test]
    fn report_serializes() {
        let r = feed(&mut SeqTracker::new(), &[0, 2]);
        let json = serde_json::to_string(&r).unwrap();
        assert_eq!(serde_json::from_str::<SeqReport>(&json).unwrap(), r);
    }
}
