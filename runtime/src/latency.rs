//! Latency histograms (HDR, 3 significant digits) and their percentiles, and the per-phase
//! cost of a tick.

use core::time::Duration;

use hdrhistogram::Histogram;
use serde::{Deserialize, Serialize};

/// Largest latency [`LatencyStats`] resolves; larger values are recorded as this, ns (60 s).
pub const LATENCY_MAX_NS: u64 = 60_000_000_000;
/// Significant decimal digits kept by [`LatencyStats`] (relative error below 0.1 %).
pub const LATENCY_SIGFIG: u8 = 3;

/// Latency distribution in nanoseconds (HDR histogram, 3 significant digits), with exact
/// count, mean and maximum.
///
/// The histogram (about 200 KiB at these bounds) is allocated by [`LatencyStats::new`], or
/// by the first value recorded into a [`LatencyStats::default`]: a run that measures
/// nothing (an in-process sweep case) allocates nothing.
#[derive(Debug, Clone, Default)]
pub struct LatencyStats {
    hist: Option<Histogram<u64>>,
    sum_ns: u128,
    max_ns: u64,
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
    /// Build the state message (the wheels worked out when read).
    State,
    /// Hand the state message to the peers (the transport's loan, send and notify).
    Publish,
    /// Collect the peers' answers (waiting for them in lockstep), check and apply them.
    Receive,
    /// Hand the state to the recorder when a row is due.
    Record,
    /// One RK4 step and the summary's bookkeeping.
    Step,
}

/// Per-phase cost histograms of the tick loop (allocated when first recorded into, or all at
/// once by [`PhaseStats::new`]).
#[derive(Debug, Clone, Default)]
pub struct PhaseStats {
    /// [`Phase::State`].
    pub state: LatencyStats,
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
    /// Every phase's histogram allocated now.
    pub fn new() -> Self {
        PhaseStats {
            state: LatencyStats::new(),
            publish: LatencyStats::new(),
            receive: LatencyStats::new(),
            record: LatencyStats::new(),
            step: LatencyStats::new(),
        }
    }

    /// Records `ns` for `phase`.
    pub fn record_ns(&mut self, phase: Phase, ns: u64) {
        match phase {
            Phase::State => self.state.record_ns(ns),
            Phase::Publish => self.publish.record_ns(ns),
            Phase::Receive => self.receive.record_ns(ns),
            Phase::Record => self.record.record_ns(ns),
            Phase::Step => self.step.record_ns(ns),
        }
    }

    /// The percentiles of every phase.
    pub fn summary(&self) -> PhaseSummary {
        PhaseSummary {
            state: self.state.summary(),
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
    /// Build the state message (absent from reports written before it was its own phase:
    /// zero, and counted in `publish`).
    #[serde(default)]
    pub state: LatencySummary,
    /// Hand the state to the peers: the transport's loan, send and notify.
    pub publish: LatencySummary,
    /// Collect, check and apply the answers (in lockstep: including the wait for them).
    pub receive: LatencySummary,
    /// Hand a due row to the recorder.
    pub record: LatencySummary,
    /// Step the plant.
    pub step: LatencySummary,
}

impl LatencyStats {
    /// An empty histogram covering 1 ns to [`LATENCY_MAX_NS`], allocated now (a real-time
    /// loop allocates nothing on its first tick).
    pub fn new() -> Self {
        Self {
            hist: Some(Self::empty()),
            sum_ns: 0,
            max_ns: 0,
        }
    }

    fn empty() -> Histogram<u64> {
        Histogram::new_with_bounds(1, LATENCY_MAX_NS, LATENCY_SIGFIG)
            .expect("constant histogram bounds are valid")
    }

    fn hist_mut(&mut self) -> &mut Histogram<u64> {
        self.hist.get_or_insert_with(Self::empty)
    }

    /// Records one latency in nanoseconds (saturating at [`LATENCY_MAX_NS`]).
    pub fn record_ns(&mut self, ns: u64) {
        let ns = ns.min(LATENCY_MAX_NS);
        self.hist_mut().saturating_record(ns);
        self.sum_ns += u128::from(ns);
        self.max_ns = self.max_ns.max(ns);
    }

    /// Records one latency.
    pub fn record(&mut self, latency: Duration) {
        self.record_ns(u64::try_from(latency.as_nanos()).unwrap_or(u64::MAX));
    }

    /// Adds every value recorded in `other`.
    pub fn merge(&mut self, other: &LatencyStats) {
        if let Some(h) = &other.hist {
            self.hist_mut()
                .add(h)
                .expect("histograms with identical bounds always add");
        }
        self.sum_ns += other.sum_ns;
        self.max_ns = self.max_ns.max(other.max_ns);
    }

    /// Number of recorded values.
    pub fn count(&self) -> u64 {
        self.hist.as_ref().map_or(0, Histogram::len)
    }

    /// Value at `quantile` (0..=1) in ns, within 0.1 %; 0 when empty.
    pub fn quantile_ns(&self, quantile: f64) -> u64 {
        match &self.hist {
            Some(h) if !h.is_empty() => h.value_at_quantile(quantile).min(self.max_ns),
            _ => 0,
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
        if let Some(h) = &mut self.hist {
            h.reset();
        }
        self.sum_ns = 0;
        self.max_ns = 0;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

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
