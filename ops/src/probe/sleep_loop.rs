//! The bare absolute-deadline sleep loop at the plant rate: the plant's clock, nothing else.

use std::time::{Duration, Instant};

use bridge::clock::FixedRateClock;
use runtime::latency::LatencyStats;

use crate::error::Result;

/// The bare absolute-deadline loop: the lateness of each wake, and the deadlines skipped.
pub(super) fn sleep_loop(rate_hz: f64, duration: Duration) -> Result<(LatencyStats, u64)> {
    let mut clock = FixedRateClock::new(Duration::from_secs_f64(1.0 / rate_hz))?;
    let mut lat = LatencyStats::new();
    let t0 = Instant::now();
    while t0.elapsed() < duration {
        lat.record_ns(clock.wait_next().lateness_ns);
    }
    Ok((lat, clock.missed_ticks()))
}
