//! Timing reports: latency histograms (percentiles), sequence-number loss accounting, process
//! CPU and memory, and the report structs each process writes (`timing_<role>.json`).

use core::time::Duration;

use hdrhistogram::Histogram;
use serde::{Deserialize, Serialize};

use crate::faults::FaultLog;

/// Largest latency [`LatencyStats`] resolves; larger values are recorded as this, ns (60 s).
pub const LATENCY_MAX_NS: u64 = 60_000_000_000;
/// Significant decimal digits kept by [`LatencyStats`] (relative error below 0.1 %).
pub const LATENCY_SIGFIG: u8 = 3;

/// Latency distribution in nanoseconds (HDR histogram, 3 significant digits), with exact
/// count, mean and maximum.
#[derive(Debug, Clone)]
pub struct LatencyStats {
    hist: Histogram<u64>,
    sum_ns: u128,
    max_ns: u64,
}

impl Default for LatencyStats {
    fn default() -> Self {
        Self::new()
    }
}

/// Percentiles of a [`LatencyStats`], µs. All zero when nothing was recorded.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct LatencySummary {
    /// Number of recorded values.
    pub count: u64,
    /// Median, µs.
    pub p50_us: f64,
    /// 99th percentile, µs.
    pub p99_us: f64,
    /// 99.9th percentile, µs.
    pub p999_us: f64,
    /// Exact maximum, µs.
    pub max_us: f64,
    /// Exact mean, µs.
    pub mean_us: f64,
}

impl core::fmt::Display for LatencySummary {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        write!(
            f,
            "p50 {:.1} / p99 {:.1} / p99.9 {:.1} / max {:.1} us",
            self.p50_us, self.p99_us, self.p999_us, self.max_us
        )
    }
}

/// The phases of one tick, in order (see `docs/architecture.md`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Phase {
    /// Build the state message once and hand it to the peers.
    Publish,
    /// Collect the peers' answers (waiting for them in lockstep), check and apply them.
    Receive,
    /// Hand the state to the recorder when a row is due.
    Record,
    /// One RK4 step and the summary's bookkeeping.
    Step,
}

/// Per-phase cost histograms of the tick loop.
#[derive(Debug, Clone, Default)]
pub struct PhaseStats {
    /// [`Phase::Publish`].
    pub publish: LatencyStats,
    /// [`Phase::Receive`].
    pub receive: LatencyStats,
    /// [`Phase::Record`].
    pub record: LatencyStats,
    /// [`Phase::Step`].
    pub step: LatencyStats,
}

impl PhaseStats {
    /// Records `ns` for `phase`.
    pub fn record_ns(&mut self, phase: Phase, ns: u64) {
        match phase {
            Phase::Publish => self.publish.record_ns(ns),
            Phase::Receive => self.receive.record_ns(ns),
            Phase::Record => self.record.record_ns(ns),
            Phase::Step => self.step.record_ns(ns),
        }
    }

    /// The percentiles of every phase.
    pub fn summary(&self) -> PhaseSummary {
        PhaseSummary {
            publish: self.publish.summary(),
            receive: self.receive.summary(),
            record: self.record.summary(),
            step: self.step.summary(),
        }
    }
}

/// Percentiles of each phase of the tick, us.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct PhaseSummary {
    /// Build and publish the state.
    pub publish: LatencySummary,
    /// Collect, check and apply the answers (in lockstep: including the wait for them).
    pub receive: LatencySummary,
    /// Hand a due row to the recorder.
    pub record: LatencySummary,
    /// Step the plant.
    pub step: LatencySummary,
}

impl LatencyStats {
    /// An empty histogram covering 1 ns to [`LATENCY_MAX_NS`].
    pub fn new() -> Self {
        Self {
            hist: Histogram::new_with_bounds(1, LATENCY_MAX_NS, LATENCY_SIGFIG)
                .expect("constant histogram bounds are valid"),
            sum_ns: 0,
            max_ns: 0,
        }
    }

    /// Records one latency in nanoseconds (saturating at [`LATENCY_MAX_NS`]).
    pub fn record_ns(&mut self, ns: u64) {
        let ns = ns.min(LATENCY_MAX_NS);
        self.hist.saturating_record(ns);
        self.sum_ns += u128::from(ns);
        self.max_ns = self.max_ns.max(ns);
    }

    /// Records one latency.
    pub fn record(&mut self, latency: Duration) {
        self.record_ns(u64::try_from(latency.as_nanos()).unwrap_or(u64::MAX));
    }

    /// Adds every value recorded in `other`.
    pub fn merge(&mut self, other: &LatencyStats) {
        self.hist
            .add(&other.hist)
            .expect("histograms with identical bounds always add");
        self.sum_ns += other.sum_ns;
        self.max_ns = self.max_ns.max(other.max_ns);
    }

    /// Number of recorded values.
    pub fn count(&self) -> u64 {
        self.hist.len()
    }

    /// Value at `quantile` (0..=1) in ns, within 0.1 %; 0 when empty.
    pub fn quantile_ns(&self, quantile: f64) -> u64 {
        if self.hist.is_empty() {
            0
        } else {
            self.hist.value_at_quantile(quantile).min(self.max_ns)
        }
    }

    /// Count, percentiles, exact max and exact mean, in µs.
    pub fn summary(&self) -> LatencySummary {
        let count = self.count();
        if count == 0 {
            return LatencySummary::default();
        }
        let us = |ns: u64| ns as f64 / 1_000.0;
        LatencySummary {
            count,
            p50_us: us(self.quantile_ns(0.5)),
            p99_us: us(self.quantile_ns(0.99)),
            p999_us: us(self.quantile_ns(0.999)),
            max_us: us(self.max_ns),
            mean_us: self.sum_ns as f64 / count as f64 / 1_000.0,
        }
    }

    /// Forgets every recorded value.
    pub fn reset(&mut self) {
        self.hist.reset();
        self.sum_ns = 0;
        self.max_ns = 0;
    }
}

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

    /// Nearest-rank quantile of a sorted set: x[ceil(q n) - 1].
    fn nearest_rank(sorted: &[u64], q: f64) -> u64 {
        let rank = ((q * sorted.len() as f64).ceil() as usize).max(1);
        sorted[rank - 1]
    }

    #[test]
    fn latency_percentiles_match_closed_form() {
        // 1..=10_000 µs: p50 = 5000 µs, p99 = 9900 µs, p99.9 = 9990 µs, mean = 5000.5 µs.
        let values: Vec<u64> = (1..=10_000).map(|i| i * 1_000).collect();
        let mut stats = LatencyStats::new();
        values.iter().for_each(|v| stats.record_ns(*v));
        let s = stats.summary();
        let close = |got: f64, want: f64| (got - want).abs() <= want * 1e-3;
        assert_eq!(s.count, 10_000);
        assert!(close(s.p50_us, 5_000.0), "{s:?}");
        assert!(close(s.p99_us, 9_900.0), "{s:?}");
        assert!(close(s.p999_us, 9_990.0), "{s:?}");
        for q in [0.5, 0.99, 0.999] {
            assert!(close(
                stats.quantile_ns(q) as f64,
                nearest_rank(&values, q) as f64
            ));
        }
        assert_eq!(s.max_us, 10_000.0);
        assert_eq!(s.mean_us, 5_000.5);
        let json = serde_json::to_string(&s).unwrap();
        assert_eq!(serde_json::from_str::<LatencySummary>(&json).unwrap(), s);
    }

    #[test]
    fn latency_merge_equals_recording_everything() {
        let (mut a, mut b, mut all) = (
            LatencyStats::new(),
            LatencyStats::new(),
            LatencyStats::new(),
        );
        for v in 1..=500u64 {
            a.record_ns(v * 997);
            all.record_ns(v * 997);
        }
        for v in 1..=300u64 {
            b.record(Duration::from_micros(v * 13));
            all.record_ns(v * 13_000);
        }
        a.merge(&b);
        assert_eq!(a.summary(), all.summary());
        assert_eq!(a.count(), 800);
        a.reset();
        assert_eq!(a.summary(), LatencySummary::default());
        // Saturation instead of panics on absurd values.
        a.record(Duration::from_secs(3_600));
        assert_eq!(a.summary().max_us, LATENCY_MAX_NS as f64 / 1_000.0);
    }
}

/// CPU time this process has used so far (user + system), s, and its peak resident set, KiB.
pub fn process_usage() -> (f64, u64) {
    // SAFETY: getrusage writes into the zeroed struct we pass and reads nothing else.
    let mut ru: libc::rusage = unsafe { std::mem::zeroed() };
    // SAFETY: RUSAGE_SELF with a valid pointer.
    let rc = unsafe { libc::getrusage(libc::RUSAGE_SELF, &mut ru) };
    if rc != 0 {
        return (0.0, 0);
    }
    let t = |tv: libc::timeval| tv.tv_sec as f64 + tv.tv_usec as f64 * 1e-6;
    (t(ru.ru_utime) + t(ru.ru_stime), ru.ru_maxrss.max(0) as u64)
}

/// Timing report of a process that answers plant states (pilot or gust), written by it as
/// `timing_<role>.json` and merged into the run's `timing.json`.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct PeerTiming {
    /// `pilot` or `gust`.
    pub role: String,
    /// The binary that ran.
    pub binary: String,
    /// States answered.
    pub answered: u64,
    /// States drained without an answer because a newer one was waiting.
    pub skipped_states: u64,
    /// Time to compute an answer, us.
    pub compute_us: LatencySummary,
    /// From the plant's publication of a state to this process holding it, us.
    pub wake_latency_us: LatencySummary,
    /// Wall time from start to exit, s.
    pub wall_s: f64,
    /// CPU time / wall time.
    pub cpu_share: f64,
    /// Peak resident memory, KiB.
    pub max_rss_kib: u64,
}

/// Timing report of the plant process, written as `timing_plant.json`.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct PlantTiming {
    /// `realtime` or `lockstep`.
    pub mode: String,
    /// Plant rate, Hz.
    pub rate_hz: f64,
    /// Ticks stepped.
    pub ticks: u64,
    /// How late each tick woke against its absolute deadline, us (real-time mode).
    pub tick_lateness_us: LatencySummary,
    /// Per-tick cost from building the state to the end of the step (all phases), us.
    pub step_compute_us: LatencySummary,
    /// The same cost by phase.
    pub phases_us: PhaseSummary,
    /// State published -> the pilot's answering command sent, us.
    pub loop_latency_us: LatencySummary,
    /// State published -> the gust's answering wind sample sent, us.
    pub wind_latency_us: LatencySummary,
    /// Ticks stepped with a command answering the previous (or this) tick.
    pub ticks_fresh_command: u64,
    /// Ticks stepped holding an older command (a late command).
    pub ticks_late_command: u64,
    /// Ticks stepped before any command had arrived.
    pub ticks_without_command: u64,
    /// Deadlines skipped after host stalls (real-time mode).
    pub missed_ticks: u64,
    /// Wakes that had to skip and re-anchor.
    pub overruns: u64,
    /// Sequence accounting of the pilot's commands.
    pub commands: SeqReport,
    /// Sequence accounting of the gust's wind samples.
    pub winds: SeqReport,
    /// Rows written to `timeseries.csv`.
    pub rows_recorded: u64,
    /// Rows the recorder could not take in time (real-time mode never blocks on it).
    pub rows_dropped: u64,
    /// Commands refused as non-finite.
    pub rejected_commands: u64,
    /// Commands with a value clamped to its limit.
    pub clamped_commands: u64,
    /// Ticks stepped on fallback controls (no fresh command).
    pub fallback_ticks: u64,
    /// What the plant noticed and did, per kind: counts, first and last tick, first details.
    pub faults: FaultLog,
    /// Time spent in the tick loop (after the peers connected), s.
    pub loop_s: f64,
    /// Wall time, s.
    pub wall_s: f64,
    /// CPU time / wall time.
    pub cpu_share: f64,
    /// Peak resident memory, KiB.
    pub max_rss_kib: u64,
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

/// CPU time (s) and resident memory (KiB) of a process, from `/proc/<pid>/stat` and `statm`.
pub fn proc_usage(pid: i32) -> Option<(f64, u64)> {
    let stat = std::fs::read_to_string(format!("/proc/{pid}/stat")).ok()?;
    // Fields after the parenthesised command name; utime and stime are fields 14 and 15.
    let rest = &stat[stat.rfind(')')? + 2..];
    let f: Vec<&str> = rest.split_whitespace().collect();
    let ticks = f.get(11)?.parse::<f64>().ok()? + f.get(12)?.parse::<f64>().ok()?;
    // SAFETY: sysconf has no preconditions.
    let hz = unsafe { libc::sysconf(libc::_SC_CLK_TCK) }.max(1) as f64;
    let statm = std::fs::read_to_string(format!("/proc/{pid}/statm")).ok()?;
    let pages: u64 = statm.split_whitespace().nth(1)?.parse().ok()?;
    // SAFETY: sysconf has no preconditions.
    let page = unsafe { libc::sysconf(libc::_SC_PAGESIZE) }.max(1) as u64;
    Some((ticks / hz, pages * page / 1024))
}

/// One process in a [`WindowReport`].
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct ProcessSample {
    /// Node name (`rollout-<run>-<role>`).
    pub name: String,
    /// Process id.
    pub pid: i32,
    /// CPU time / wall time over the window.
    pub cpu_share: f64,
    /// Resident memory at the end of the window, KiB.
    pub rss_kib: u64,
}

/// Timing of one report window of a long run (a soak), written one JSON object per line.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct WindowReport {
    /// Window index from 0.
    pub index: u64,
    /// Wall time at the end of the window since the loop started, s.
    pub wall_s: f64,
    /// Ticks in the window.
    pub ticks: u64,
    /// Tick lateness in the window, us.
    pub tick_lateness_us: LatencySummary,
    /// Step compute time in the window, us.
    pub step_compute_us: LatencySummary,
    /// Loop latency in the window, us.
    pub loop_latency_us: LatencySummary,
    /// Missed ticks in the window.
    pub missed_ticks: u64,
    /// Overruns in the window.
    pub overruns: u64,
    /// Ticks with a late command in the window.
    pub late_commands: u64,
    /// Commands lost so far (by sequence number).
    pub lost_commands: u64,
    /// Wind samples lost so far.
    pub lost_winds: u64,
    /// Rows dropped so far.
    pub rows_dropped: u64,
    /// The run's processes at the end of the window.
    pub processes: Vec<ProcessSample>,
}
