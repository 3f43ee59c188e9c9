//! The iceoryx2 ping-pong at the plant rate with the plant's message sizes: this process
//! publishes a `PlantState` and notifies, an answering process answers with a `PilotCommand`
//! from the pilot's own loop.

use std::time::{Duration, Instant};

use bridge::clock::{FixedRateClock, now_ns};
use bridge::messages::{PlantState, state_flags};
use bridge::{CommandReceiver, DeliveryMode, Role, RunNamespace, StateSender};
use runtime::latency::LatencyStats;

use super::AnswerRole;
use super::child::{Answerer, Finished, wait_connected};
use super::request::RtRequest;
use crate::error::Result;

/// One tick of the ping-pong: how late the wake was, and the pong's (loop latency, round
/// trip) in ns, or `None` if no pong came within the period.
pub(super) type PingTick = (u64, Option<(u64, u64)>);

/// The iceoryx2 ping-pong against a child answering process, calling `on_tick` for each tick.
/// Returns how the child finished.
pub(super) fn pingpong_loop(
    rate_hz: f64,
    duration: Duration,
    rt: &RtRequest,
    mut on_tick: impl FnMut(PingTick),
) -> Result<Finished> {
    let id = format!("probe{}", std::process::id());
    let ns = RunNamespace::new(&id)?;
    let node = bridge::create_node(&ns, Role::Plant)?;
    let pings = StateSender::open(&node, &ns, DeliveryMode::RealTime)?;
    let pongs = CommandReceiver::open(&node, &ns)?;
    let mut pong = Answerer::spawn("pong", AnswerRole::Pilot, &id, false, None, rt)?;
    wait_connected(&mut [&mut pong], || {
        pings.subscriber_count() >= 1 && pongs.publisher_count() >= 1
    })?;
    pings.update_connections()?;
    let period = Duration::from_secs_f64(1.0 / rate_hz);
    let mut clock = FixedRateClock::new(period)?;
    let t0 = Instant::now();
    let mut tick = 0u64;
    while t0.elapsed() < duration && !bridge::termination_requested(&node) {
        let late = clock.wait_next().lateness_ns;
        let sent = now_ns();
        pings.send(&PlantState {
            tick,
            publish_ns: sent,
            ..PlantState::default()
        })?;
        // Wait for this ping's pong, at most one period.
        let deadline = Instant::now() + period;
        let mut got = None;
        while got.is_none() && Instant::now() < deadline {
            while let Some(c) = pongs.try_recv()? {
                if c.tick == tick {
                    got = Some((
                        c.sent_ns.saturating_sub(c.state_publish_ns),
                        now_ns() - sent,
                    ));
                }
            }
            if got.is_none() {
                pongs.wait_events(deadline.saturating_duration_since(Instant::now()))?;
            }
        }
        on_tick((late, got));
        tick += 1;
    }
    pings.send(&PlantState {
        tick,
        flags: state_flags::FINISHED,
        publish_ns: now_ns(),
        ..PlantState::default()
    })?;
    Ok(pong.finish())
}

/// What the ping-pong measured.
pub(super) struct PingPong {
    /// Ping published -> pong sent, ns.
    pub(super) loop_latency: LatencyStats,
    /// Ping published -> pong received back, ns.
    pub(super) round_trip: LatencyStats,
    /// Pings without a pong within the period.
    pub(super) lost: u64,
    /// How the answering process finished.
    pub(super) pong: Finished,
}

/// The ping-pong for `duration` at `rate_hz`.
pub(super) fn pingpong(rate_hz: f64, duration: Duration, rt: &RtRequest) -> Result<PingPong> {
    let (mut loop_lat, mut rtt, mut lost) = (LatencyStats::new(), LatencyStats::new(), 0u64);
    let pong = pingpong_loop(rate_hz, duration, rt, |(_, got)| match got {
        Some((l, r)) => {
            loop_lat.record_ns(l);
            rtt.record_ns(r);
        }
        None => lost += 1,
    })?;
    Ok(PingPong {
        loop_latency: loop_lat,
        round_trip: rtt,
        lost,
        pong,
    })
}
