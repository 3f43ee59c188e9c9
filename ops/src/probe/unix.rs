//! A Unix datagram ping-pong between two threads at the plant rate with the plant's message
//! sizes: a second transport floor beside iceoryx2's.

use std::os::unix::net::UnixDatagram;
use std::time::{Duration, Instant};

use bridge::clock::{FixedRateClock, now_ns};
use bridge::messages::{PilotCommand, PlantState};
use runtime::latency::LatencyStats;

use crate::error::{OpsError, Result};

/// Size of the plant's state message, bytes (the Unix ping-pong's request).
const STATE_BYTES: usize = size_of::<PlantState>();
/// Size of the pilot's command, bytes (the Unix ping-pong's answer).
const COMMAND_BYTES: usize = size_of::<PilotCommand>();

/// A Unix datagram ping-pong between two threads at `rate_hz`, with the plant's message sizes.
pub(super) fn unix_pingpong(rate_hz: f64, duration: Duration) -> Result<LatencyStats> {
    let io = |e| OpsError::io("the Unix-socket ping-pong", e);
    let (a, b) = UnixDatagram::pair().map_err(io)?;
    let echo = std::thread::spawn(move || -> std::io::Result<()> {
        let mut buf = [0u8; STATE_BYTES];
        loop {
            let n = b.recv(&mut buf)?;
            if n == 1 {
                return Ok(());
            }
            b.send(&buf[..COMMAND_BYTES])?;
        }
    });
    let mut clock = FixedRateClock::new(Duration::from_secs_f64(1.0 / rate_hz))?;
    let mut rtt = LatencyStats::new();
    let msg = [7u8; STATE_BYTES];
    let mut buf = [0u8; STATE_BYTES];
    let t0 = Instant::now();
    while t0.elapsed() < duration {
        clock.wait_next();
        let s = now_ns();
        a.send(&msg).map_err(io)?;
        a.recv(&mut buf).map_err(io)?;
        rtt.record_ns(now_ns() - s);
    }
    a.send(&[0]).map_err(io)?;
    echo.join()
        .map_err(|_| OpsError::Probe("the Unix-socket echo thread panicked".into()))?
        .map_err(io)?;
    Ok(rtt)
}
