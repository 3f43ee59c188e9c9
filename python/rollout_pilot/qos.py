"""Quality of service of every channel, from the exported contract (``bridge/src/qos.rs``
through :mod:`rollout_pilot.contract`).

Every value the Rust peers set is set here too: a service is created by whichever process
arrives first, and a peer that opens it with other settings (or leaves iceoryx2's defaults)
is refused by iceoryx2 or by the Rust peers.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

from .args import MODES
from .contract import CONTRACT, check_same
from .names import Channel

_PUBLISHER = CONTRACT["publisher"]
_EVENT_IDS = CONTRACT["event_ids"]

PUBLISHER_MAX_LOANED_SAMPLES: int = _PUBLISHER["max_loaned_samples"]
"""Samples a publisher may hold loaned (unsent) at once."""
LOCKSTEP_DELIVERY_TIMEOUT_S: float = _PUBLISHER["lockstep_delivery_timeout_s"]
"""How long a Rust lockstep send waits for a full subscriber buffer (the Python binding has
no backpressure handler, so a Python lockstep sender retries without this limit)."""
BACKPRESSURE: dict[str, str] = dict(_PUBLISHER["backpressure"])
"""The iceoryx2 backpressure strategy of each ``--mode``, by its name in
``iceoryx2.BackpressureStrategy``."""
EVENT_ID_MAX_VALUE: int = _EVENT_IDS["max_value"]
"""Largest event id accepted by the paired event services."""
SAMPLE_EVENT_ID: int = _EVENT_IDS["sample"]
"""Event id a sender emits after each sample ("new data")."""
NOTIFIER_DROPPED_EVENT_ID: int = _EVENT_IDS["notifier_dropped"]
"""Event id iceoryx2 emits when a peer's notifier is dropped (clean shutdown)."""
NOTIFIER_DEAD_EVENT_ID: int = _EVENT_IDS["notifier_dead"]
"""Event id iceoryx2 emits when a peer's notifier is found dead during dead-node cleanup."""

EVENT_PREFIX = "event_"
"""The prefix of a :class:`ChannelQos` field of the event service: the rest of its name is the
event service builder's setting (``event_max_listeners``: ``max_listeners``); the other fields
are the publish-subscribe service builder's settings by their own names."""


@dataclass(frozen=True)
class ChannelQos:
    """QoS of one channel: its publish-subscribe service and its paired event service."""

    max_publishers: int
    max_subscribers: int
    max_nodes: int
    subscriber_max_buffer_size: int
    subscriber_max_borrowed_samples: int
    history_size: int
    enable_safe_overflow: bool
    event_max_listeners: int
    event_max_notifiers: int
    event_max_nodes: int

    def pubsub_settings(self) -> dict[str, int | bool]:
        """The publish-subscribe service builder's settings, by builder method."""
        return {f.name: getattr(self, f.name) for f in dataclasses.fields(self)
                if not f.name.startswith(EVENT_PREFIX)}

    def event_settings(self) -> dict[str, int]:
        """The event service builder's settings, by builder method."""
        return {f.name[len(EVENT_PREFIX):]: getattr(self, f.name) for f in dataclasses.fields(self)
                if f.name.startswith(EVENT_PREFIX)}


def _channel_qos(channel: Channel) -> ChannelQos:
    """The contract's QoS of ``channel``."""
    (entry,) = [c for c in CONTRACT["channels"] if c["path"] == channel.value]
    q = entry["qos"]
    check_same(f"QoS keys of {channel.value}", set(q), {f.name for f in dataclasses.fields(ChannelQos)})
    return ChannelQos(**q)


CHANNEL_QOS: dict[Channel, ChannelQos] = {ch: _channel_qos(ch) for ch in Channel}
"""Each channel's QoS."""
STATE_QOS: ChannelQos = CHANNEL_QOS[Channel.STATE]
"""QoS of ``plant/state``."""
COMMAND_QOS: ChannelQos = CHANNEL_QOS[Channel.COMMAND]
"""QoS of ``pilot/command``."""
WIND_QOS: ChannelQos = CHANNEL_QOS[Channel.WIND]
"""QoS of ``gust/wind``."""

check_same("backpressure modes", set(BACKPRESSURE), set(MODES))
