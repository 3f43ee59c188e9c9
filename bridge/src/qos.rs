//! Quality of service of every channel, the event ids of its event service, and how a sender
//! behaves when a subscriber's buffer is full.

use core::time::Duration;

#[cfg(feature = "ipc")]
use iceoryx2::prelude::BackpressureStrategy;

use crate::names::Channel;

/// Samples a publisher may hold loaned (unsent) at once.
pub const PUBLISHER_MAX_LOANED_SAMPLES: usize = 2;
/// How long a [`DeliveryMode::Lockstep`] send waits for a full subscriber buffer to drain.
pub const LOCKSTEP_DELIVERY_TIMEOUT: Duration = Duration::from_secs(10);
/// Largest event id accepted by the paired event services.
pub const EVENT_ID_MAX_VALUE: usize = 15;
/// Event id a sender emits after each sample ("new data").
pub const SAMPLE_EVENT_ID: usize = 1;
/// Event id iceoryx2 emits when a peer's notifier is dropped (clean shutdown).
pub const NOTIFIER_DROPPED_EVENT_ID: usize = 2;
/// Event id iceoryx2 emits when a peer's notifier is found dead during dead-node cleanup.
pub const NOTIFIER_DEAD_EVENT_ID: usize = 3;

/// QoS of one channel: its publish-subscribe service and its paired event service.
///
/// All QoS lives in these consts ([`STATE_QOS`], [`COMMAND_QOS`], [`WIND_QOS`]), applied by every
/// helper on create and required (as minimums) on open, so the first process to arrive fixes
/// them and a peer with different settings is refused.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ChannelQos {
    /// Maximum publishers on the data service.
    pub max_publishers: usize,
    /// Maximum subscribers on the data service.
    pub max_subscribers: usize,
    /// Maximum nodes that may open the data service.
    pub max_nodes: usize,
    /// Samples each subscriber buffers before the publisher's [`DeliveryMode`] applies.
    pub subscriber_max_buffer_size: usize,
    /// Samples a subscriber may hold (received, not yet dropped) at once.
    pub subscriber_max_borrowed_samples: usize,
    /// Last samples a newly connected subscriber receives on connection.
    pub history_size: usize,
    /// iceoryx2 safe overflow (always `false`, see [`DeliveryMode`]).
    pub enable_safe_overflow: bool,
    /// Maximum listeners on the event service.
    pub event_max_listeners: usize,
    /// Maximum notifiers on the event service.
    pub event_max_notifiers: usize,
    /// Maximum nodes that may open the event service.
    pub event_max_nodes: usize,
}

/// QoS of `plant/state`: one plant; pilot, gust and monitors read. History 1 lets a late
/// reader get the current state.
pub const STATE_QOS: ChannelQos = ChannelQos {
    max_publishers: 1,
    max_subscribers: 8,
    max_nodes: 16,
    subscriber_max_buffer_size: 512,
    subscriber_max_borrowed_samples: 2,
    history_size: 1,
    enable_safe_overflow: false,
    event_max_listeners: 8,
    event_max_notifiers: 1,
    event_max_nodes: 16,
};

/// QoS of `pilot/command`: up to two command sources; the plant and monitors read. No
/// history: a stale command is never replayed.
pub const COMMAND_QOS: ChannelQos = ChannelQos {
    max_publishers: 2,
    max_subscribers: 4,
    max_nodes: 16,
    subscriber_max_buffer_size: 512,
    subscriber_max_borrowed_samples: 2,
    history_size: 0,
    enable_safe_overflow: false,
    event_max_listeners: 4,
    event_max_notifiers: 2,
    event_max_nodes: 16,
};

/// QoS of `gust/wind`: one gust process; the plant and monitors read. No history.
pub const WIND_QOS: ChannelQos = ChannelQos {
    max_publishers: 1,
    max_subscribers: 4,
    max_nodes: 16,
    subscriber_max_buffer_size: 512,
    subscriber_max_borrowed_samples: 2,
    history_size: 0,
    enable_safe_overflow: false,
    event_max_listeners: 4,
    event_max_notifiers: 1,
    event_max_nodes: 16,
};

impl Channel {
    /// The channel's QoS.
    pub const fn qos(self) -> &'static ChannelQos {
        match self {
            Channel::State => &STATE_QOS,
            Channel::Command => &COMMAND_QOS,
            Channel::Wind => &WIND_QOS,
        }
    }
}

/// How a sender behaves when a subscriber's buffer is full.
///
/// Safe overflow is **disabled** on every service. In iceoryx2 0.10 the per-publisher
/// [`BackpressureStrategy`] only takes effect when the service does not overflow; with safe
/// overflow on, a full subscriber buffer always silently drops its oldest sample, and the
/// choice would be service-wide. With it off, each sending process picks a [`DeliveryMode`]:
/// * [`DeliveryMode::RealTime`] — `DiscardData`: a sample for a subscriber whose buffer is full is
///   dropped for that subscriber only; the sender never blocks (the plant's real-time loop).
/// * [`DeliveryMode::Lockstep`] — `RetryUntilDelivered`: the sender waits until the reader frees
///   a slot, for at most [`LOCKSTEP_DELIVERY_TIMEOUT`], then fails with
///   [`SenderError::DeliveryTimeout`](crate::SenderError::DeliveryTimeout) instead of hanging on
///   a stuck peer.
///
/// A full buffer therefore keeps the *oldest* unread samples; readers should drain their buffer
/// every cycle (see [`Receiver::recv_latest`](crate::Receiver::recv_latest)). Buffers hold 512
/// samples, i.e. 512 ms at 1 kHz (measured in `bridge/tests/roundtrip.rs`: a subscriber that
/// reads nothing keeps exactly the oldest buffer-full, and a real-time sender never waits).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DeliveryMode {
    /// Wait until the subscriber frees a slot (up to [`LOCKSTEP_DELIVERY_TIMEOUT`]).
    Lockstep,
    /// Drop the sample for that subscriber; never block.
    RealTime,
}

impl DeliveryMode {
    /// The name of the iceoryx2 strategy implementing this mode (`RetryUntilDelivered`,
    /// `DiscardData`), as the contract states it.
    pub const fn backpressure_name(self) -> &'static str {
        match self {
            DeliveryMode::Lockstep => "RetryUntilDelivered",
            DeliveryMode::RealTime => "DiscardData",
        }
    }

    /// The iceoryx2 strategy implementing this mode.
    #[cfg(feature = "ipc")]
    pub const fn backpressure_strategy(self) -> BackpressureStrategy {
        match self {
            DeliveryMode::Lockstep => BackpressureStrategy::RetryUntilDelivered,
            DeliveryMode::RealTime => BackpressureStrategy::DiscardData,
        }
    }
}

/// How a `Receiver` (feature `ipc`) learns that samples arrived.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Wake {
    /// A listener on the channel's event service: the receiver can wait, and every notify of
    /// a sender is a datagram to it (a system call on each side).
    Listen,
    /// No listener: the receiver only polls (a real-time plant takes what has arrived at each
    /// tick and never waits), so a sender's notify finds no one to send to and costs nothing.
    Poll,
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The contract's names of the strategies are iceoryx2's own (the `Debug` of each).
    #[test]
    #[cfg(feature = "ipc")]
    fn backpressure_names_are_the_strategies_of_iceoryx2() {
        assert_eq!(
            DeliveryMode::RealTime.backpressure_strategy(),
            BackpressureStrategy::DiscardData
        );
        for m in [DeliveryMode::Lockstep, DeliveryMode::RealTime] {
            assert_eq!(
                m.backpressure_name(),
                format!("{:?}", m.backpressure_strategy())
            );
        }
    }
}
