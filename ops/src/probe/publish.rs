//! The bare publish of a real-time plant: the state loaned, written, sent to two subscribers
//! and notified to the one with a listener, nothing else.

use std::time::{Duration, Instant};

use bridge::clock::{FixedRateClock, now_ns};
use bridge::messages::{PlantState, state_flags};
use bridge::{CommandReceiver, DeliveryMode, Role, RunNamespace, StateSender};
use runtime::latency::LatencyStats;

use super::AnswerRole;
use super::child::{Answerer, Finished, wait_connected};
use super::request::RtRequest;
use crate::error::Result;

/// The bare publish of a real-time plant at `rate_hz`, to the subscribers the plant has: an
/// answering process (the pilot's settings) waiting on the state's listener, and a subscriber
/// that only polls (as the real-time gust does, on its own period; held here). Each tick times
/// only the state's send and notify, then takes what has arrived without waiting (the plant's
/// receivers have no listener in real time). Returns the times and how the answerer finished.
pub(super) fn publish_floor(
    rate_hz: f64,
    duration: Duration,
    rt: &RtRequest,
) -> Result<(LatencyStats, Finished)> {
    let id = format!("pub{}", std::process::id());
    let ns = RunNamespace::new(&id)?;
    let node = bridge::create_node(&ns, Role::Plant)?;
    let states = StateSender::open(&node, &ns, DeliveryMode::RealTime)?;
    let commands = CommandReceiver::open_with(&node, &ns, bridge::Wake::Poll)?;
    let polled = bridge::StateReceiver::open_with(&node, &ns, bridge::Wake::Poll)?;
    let mut pilot = Answerer::spawn("publish_pilot", AnswerRole::Pilot, &id, false, None, rt)?;
    wait_connected(&mut [&mut pilot], || {
        states.subscriber_count() >= 2 && commands.publisher_count() >= 1
    })?;
    states.update_connections()?;
    let mut clock = FixedRateClock::new(Duration::from_secs_f64(1.0 / rate_hz))?;
    let mut publish = LatencyStats::new();
    let t0 = Instant::now();
    let mut tick = 0u64;
    while t0.elapsed() < duration && !bridge::termination_requested(&node) {
        clock.wait_next();
        let sent = now_ns();
        states.send(&PlantState {
            tick,
            publish_ns: sent,
            ..PlantState::default()
        })?;
        publish.record_ns(now_ns().saturating_sub(sent));
        while commands.try_recv()?.is_some() {}
        while polled.try_recv()?.is_some() {}
        tick += 1;
    }
    states.send(&PlantState {
        tick,
        flags: state_flags::FINISHED,
        publish_ns: now_ns(),
        ..PlantState::default()
    })?;
    Ok((publish, pilot.finish()))
}
