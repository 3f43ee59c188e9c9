//! The bare Zenoh ping-pong over a link configured as the bridge's ([`LinkOptions`]): the
//! round trip of a message of the state's size with nothing of the run around it, for the
//! loop-latency table of `docs/remote.md`.

use std::time::{Duration, Instant};

use serde::Serialize;
use zenoh::Wait;
use zenoh::qos::{CongestionControl, Priority};

use crate::RemoteError;
use crate::link::LinkOptions;

const PING: &str = "rollout/ping/ping";
const PONG: &str = "rollout/ping/pong";

/// Round-trip percentiles, µs.
#[derive(Debug, Clone, Serialize)]
pub struct PingReport {
    /// Round trips measured (after the warm-up).
    pub count: u64,
    /// Payload bytes.
    pub size_bytes: usize,
    /// Median round trip, µs.
    pub p50_us: f64,
    /// 99th percentile, µs.
    pub p99_us: f64,
    /// 99.9th percentile, µs.
    pub p999_us: f64,
    /// Largest, µs.
    pub max_us: f64,
    /// Pings without a pong within 1 s.
    pub lost: u64,
}

/// One end of the ping-pong: a session on `link`, an express real-time publisher on `out` and
/// a subscriber on `input`.
fn open_end(
    link: &LinkOptions,
    out: &'static str,
    input: &'static str,
) -> Result<
    (
        zenoh::Session,
        zenoh::pubsub::Publisher<'static>,
        zenoh::pubsub::Subscriber<zenoh::handlers::FifoChannelHandler<zenoh::sample::Sample>>,
    ),
    RemoteError,
> {
    let session = zenoh::open(link.zenoh_config()?)
        .wait()
        .map_err(RemoteError::zenoh)?;
    let publisher = session
        .declare_publisher(out)
        .congestion_control(CongestionControl::Block)
        .priority(Priority::RealTime)
        .express(true)
        .wait()
        .map_err(RemoteError::zenoh)?;
    let sub = session
        .declare_subscriber(input)
        .wait()
        .map_err(RemoteError::zenoh)?;
    Ok((session, publisher, sub))
}

/// The pong side: echoes every ping until an empty one (the end) or `idle` without any.
pub fn pong(link: &LinkOptions, idle: Duration) -> Result<u64, RemoteError> {
    let (session, publisher, sub) = open_end(link, PONG, PING)?;
    let mut n = 0u64;
    loop {
        let Ok(Some(s)) = sub.recv_timeout(idle) else {
            break;
        };
        let b = s.payload().to_bytes().to_vec();
        if b.is_empty() {
            break;
        }
        publisher.put(b).wait().map_err(RemoteError::zenoh)?;
        n += 1;
    }
    let _ = session.close().wait();
    Ok(n)
}

/// The ping side: `warmup` round trips, then `count` measured, one at a time.
pub fn ping(
    link: &LinkOptions,
    count: u64,
    warmup: u64,
    size_bytes: usize,
) -> Result<PingReport, RemoteError> {
    let (session, publisher, sub) = open_end(link, PING, PONG)?;
    let mut h = hdrhistogram::Histogram::<u64>::new_with_bounds(1, 60_000_000_000, 3)
        .expect("valid bounds");
    let mut payload = vec![0u8; size_bytes.max(8)];
    // Until the pong side answers (it may start later).
    let t0 = Instant::now();
    loop {
        publisher
            .put(payload.clone())
            .wait()
            .map_err(RemoteError::zenoh)?;
        if let Ok(Some(_)) = sub.recv_timeout(Duration::from_millis(200)) {
            break;
        }
        if t0.elapsed() > Duration::from_secs(30) {
            return Err(RemoteError::Zenoh(format!(
                "no pong within 30 s at {}",
                link.endpoint
            )));
        }
    }
    while sub.try_recv().ok().flatten().is_some() {}
    let mut lost = 0u64;
    for i in 0..warmup + count {
        payload[..8].copy_from_slice(&i.to_le_bytes());
        let t = Instant::now();
        publisher
            .put(payload.clone())
            .wait()
            .map_err(RemoteError::zenoh)?;
        loop {
            match sub.recv_timeout(Duration::from_secs(1)) {
                Ok(Some(s)) if s.payload().to_bytes()[..8] == i.to_le_bytes() => {
                    if i >= warmup {
                        h.saturating_record(t.elapsed().as_nanos() as u64);
                    }
                    break;
                }
                Ok(Some(_)) => continue,
                _ => {
                    lost += 1;
                    break;
                }
            }
        }
    }
    publisher
        .put(Vec::<u8>::new())
        .wait()
        .map_err(RemoteError::zenoh)?;
    std::thread::sleep(Duration::from_millis(100));
    let _ = session.close().wait();
    let us = |q: f64| h.value_at_quantile(q) as f64 / 1e3;
    Ok(PingReport {
        count: h.len(),
        size_bytes: payload.len(),
        p50_us: us(0.5),
        p99_us: us(0.99),
        p999_us: us(0.999),
        max_us: h.max() as f64 / 1e3,
        lost,
    })
}
