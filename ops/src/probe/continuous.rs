//! The continuous floor beside a soak: the ping loop (deadline wake and iceoryx2 ping-pong)
//! for the whole run, one [`FloorWindow`] line per window.

use std::io::Write as _;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use bridge::Role;
use runtime::Mode;
use runtime::latency::{LatencyStats, LatencySummary};
use runtime::rt::RtMode;
use serde::{Deserialize, Serialize};

use super::DEFAULT_SCENARIO;
use super::pingpong::pingpong_loop;
use super::request::RtRequest;
use crate::error::{OpsError, Result};

/// One window of the continuous floor (soak mode), one JSON object per line.
#[derive(Debug, Clone, Default, Serialize, Deserialize)]
pub struct FloorWindow {
    /// Window index from 0.
    pub index: u64,
    /// Bare loop lateness (the ping loop's own wake), us.
    pub sleep_lateness_us: LatencySummary,
    /// Ping published -> pong sent, us.
    pub pingpong_loop_latency_us: LatencySummary,
    /// Pings without a pong.
    pub pingpong_lost: u64,
}

/// Runs the ping loop continuously, writing a [`FloorWindow`] line every `every_s` to `out`;
/// returns what went wrong without failing it (see [`super::ProbeRun`]).
pub fn continuous(rate_hz: f64, duration_s: f64, every_s: f64, out: &Path) -> Result<Vec<String>> {
    continuous_with(
        rate_hz,
        duration_s,
        every_s,
        out,
        &RtRequest {
            mode: RtMode::Off,
            scenario: PathBuf::from(DEFAULT_SCENARIO),
        },
    )
}

/// [`continuous`] with the real-time request `rt` applied to the probe's processes.
pub(super) fn continuous_with(
    rate_hz: f64,
    duration_s: f64,
    every_s: f64,
    out: &Path,
    rt: &RtRequest,
) -> Result<Vec<String>> {
    let _rt = rt.apply(Role::Plant, Mode::Realtime, None)?;
    let mut file = std::fs::File::create(out)
        .map_err(|e| OpsError::io(format!("creating {}", out.display()), e))?;
    let every = Duration::from_secs_f64(every_s.max(0.1));
    let (mut late, mut lat, mut lost, mut index) =
        (LatencyStats::new(), LatencyStats::new(), 0u64, 0u64);
    let mut started = Instant::now();
    let mut err: Option<std::io::Error> = None;
    let pong = pingpong_loop(
        rate_hz,
        Duration::from_secs_f64(duration_s),
        rt,
        |(l, got)| {
            late.record_ns(l);
            match got {
                Some((x, _)) => lat.record_ns(x),
                None => lost += 1,
            }
            if started.elapsed() >= every {
                let w = FloorWindow {
                    index,
                    sleep_lateness_us: late.summary(),
                    pingpong_loop_latency_us: lat.summary(),
                    pingpong_lost: lost,
                };
                let written = serde_json::to_string(&w)
                    .map_err(std::io::Error::other)
                    .and_then(|t| writeln!(file, "{t}"));
                if let Err(e) = written {
                    err.get_or_insert(e);
                }
                (index, lost, started) = (index + 1, 0, Instant::now());
                late.reset();
                lat.reset();
            }
        },
    )?;
    match err {
        Some(e) => Err(OpsError::io(format!("writing {}", out.display()), e)),
        None => Ok(pong.warning.into_iter().collect()),
    }
}
