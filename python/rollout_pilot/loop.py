"""The loop of a peer process, as ``ipc/src/answer.rs`` ``answer_states``: sleep in a
``WaitSet`` on the plant's state listener, answer states, notice a silent or dead plant, stop
after the state flagged ``FINISHED`` (answering it too) or on SIGINT/SIGTERM, and write
``timing_<role>.json`` in the Rust peers' format, its latencies in fixed-size histograms.
"""

from __future__ import annotations

import ctypes
import json
import math
import os
import resource
import stat
import sys
import time
from array import array
from pathlib import Path
from typing import Any, Callable, Optional, TypeVar, cast

import iceoryx2 as iox2

from .args import PeerArgs
from .messages import PilotCommand, PlantState, StateFlags, WindSample
from .names import Channel, Role, RunNamespace
from .qos import (
    BACKPRESSURE,
    CHANNEL_QOS,
    EVENT_ID_MAX_VALUE,
    NOTIFIER_DEAD_EVENT_ID,
    NOTIFIER_DROPPED_EVENT_ID,
    PUBLISHER_MAX_LOANED_SAMPLES,
    SAMPLE_EVENT_ID,
)
from .termination import catch_termination, termination_latched, termination_requested

Answer = TypeVar("Answer", PilotCommand, WindSample)

_CHANNEL_OF: dict[type, Channel] = {
    PlantState: Channel.STATE,
    PilotCommand: Channel.COMMAND,
    WindSample: Channel.WIND,
}


class PeerError(RuntimeError):
    """Why a peer stopped with an error (the plant went silent or away, a transport error)."""


def now_ns() -> int:
    """``CLOCK_MONOTONIC`` time, ns (the clock of ``publish_ns``, ``sent_ns``)."""
    return time.clock_gettime_ns(time.CLOCK_MONOTONIC)


def tighten_shared_memory() -> None:
    """Takes group and other permissions off this user's ``/dev/shm/iox2_*`` segments (as the
    Rust ``bridge::tighten_shared_memory``: iceoryx2 makes its node-id segment 0666)."""
    me = os.geteuid()
    try:
        names = os.listdir("/dev/shm")
    except OSError:
        return
    for n in names:
        if not n.startswith("iox2_"):
            continue
        p = os.path.join("/dev/shm", n)
        try:
            st = os.stat(p)
            if st.st_uid == me and st.st_mode & 0o077:
                os.chmod(p, stat.S_IMODE(st.st_mode) & 0o700)
        except OSError:
            pass


def create_node(ns: RunNamespace, role: Role) -> Any:
    """The node ``rollout-<run_id>-<role>``; refuses if a live one of that name exists. Installs
    the stop latch (:func:`rollout_pilot.termination.catch_termination`), as the Rust
    ``bridge::create_node``."""
    name = ns.node_name(role)
    pid = _live_pid(name)
    if pid is not None:
        raise PeerError(f"node {name!r} is already running (pid {pid}); refusing to start a second one")
    node = iox2.NodeBuilder.new().name(iox2.NodeName.new(name)).create(iox2.ServiceType.Ipc)
    catch_termination(node)
    tighten_shared_memory()
    return node


def _live_pid(name: str) -> Optional[int]:
    for state in iox2.Node.list(iox2.ServiceType.Ipc, iox2.config.global_config()):
        view = _alive_view(state)
        if view is None:
            continue
        d = view.details
        if d is not None and d.name.as_str() == name:
            return int(d.process_id)
    return None


def _alive_view(state: Any) -> Any:
    """The ``AliveNodeView`` inside a ``NodeState.Alive``, else ``None``."""
    if not isinstance(state, iox2.NodeState.Alive):
        return None
    return state[0]


def live_node_pid(run_id: str, role: Role) -> Optional[int]:
    """The process id of the live node of ``role`` in run ``run_id``, if any."""
    return _live_pid(RunNamespace(run_id).node_name(role))


def _configured(builder: Any, settings: dict[str, Any]) -> Any:
    """``builder`` with each QoS setting applied by the builder method of its name (the
    contract's QoS names are iceoryx2's builder settings, see :class:`rollout_pilot.qos.ChannelQos`)."""
    for method, value in settings.items():
        builder = getattr(builder, method)(value)
    return builder


def open_pubsub(node: Any, ns: RunNamespace, payload: type[ctypes.Structure]) -> Any:
    """Opens or creates ``payload``'s data service with its channel's QoS."""
    ch = _CHANNEL_OF[payload]
    q = CHANNEL_QOS[ch]
    name = ns.service_name(ch)
    try:
        builder = node.service_builder(iox2.ServiceName.new(name)).publish_subscribe(payload)
        builder = _configured(builder, q.pubsub_settings())
        return builder.open_or_create()
    except Exception as e:
        raise PeerError(
            f"cannot open or create service {name!r} for {cast(Any, payload).type_name()} "
            f"({ctypes.sizeof(payload)} bytes): {e!r}; every process must use bridge's types and QoS"
        ) from e


def open_event(node: Any, ns: RunNamespace, ch: Channel) -> Any:
    """Opens or creates the channel's paired event service with its QoS."""
    q = CHANNEL_QOS[ch]
    name = ns.event_name(ch)
    try:
        builder = _configured(node.service_builder(iox2.ServiceName.new(name)).event(), q.event_settings())
        return (
            builder
            .event_id_max_value(EVENT_ID_MAX_VALUE)
            .disable_notifier_created_event()
            .notifier_dropped_event(iox2.EventId.new(NOTIFIER_DROPPED_EVENT_ID))
            .notifier_dead_event(iox2.EventId.new(NOTIFIER_DEAD_EVENT_ID))
            .disable_deadline()
            .open_or_create()
        )
    except Exception as e:
        raise PeerError(f"cannot open or create event service {name!r}: {e!r}") from e


class LatencyHistogram:
    """Latency values, ns, in fixed memory: an HDR-like log-linear histogram.

    Values below ``2**SUB_BITS`` get a bucket each; above, every power of two is cut into
    ``2**(SUB_BITS - 1)`` equal buckets, so a bucket is at most ``1 / 2**(SUB_BITS - 1)``
    (0.098 %) of its values wide: 3 significant digits, as the Rust ``LatencyStats``
    (``runtime/src/latency.rs``). Values above ``LATENCY_MAX_NS`` are recorded as it. Count,
    sum and maximum are exact. Memory is fixed at :data:`BUCKETS` counters whatever the count.
    """

    SUB_BITS = 11
    """Bits resolved exactly: ``2**SUB_BITS`` values per linear range."""
    LATENCY_MAX_NS = 60_000_000_000
    """Largest latency resolved, ns (60 s, as the Rust side)."""
    BUCKETS = (LATENCY_MAX_NS.bit_length() - SUB_BITS + 2) << (SUB_BITS - 1)
    """Number of buckets (at least the index of ``LATENCY_MAX_NS`` plus one)."""

    __slots__ = ("counts", "count", "sum_ns", "max_ns")

    def __init__(self) -> None:
        self.counts = array("Q", bytes(8 * self.BUCKETS))
        self.count = 0
        self.sum_ns = 0
        self.max_ns = 0

    @classmethod
    def index(cls, v: int) -> int:
        """The bucket of value ``v`` (0 <= ``v`` <= ``LATENCY_MAX_NS``)."""
        shift = v.bit_length() - cls.SUB_BITS
        if shift <= 0:
            return v
        return (shift << (cls.SUB_BITS - 1)) + (v >> shift)

    @classmethod
    def highest(cls, i: int) -> int:
        """The largest value of bucket ``i``."""
        half = 1 << (cls.SUB_BITS - 1)
        if i < 2 * half:
            return i
        shift = (i >> (cls.SUB_BITS - 1)) - 1
        sub = i - (shift << (cls.SUB_BITS - 1))
        return ((sub + 1) << shift) - 1

    def record(self, v: int) -> None:
        """Adds one value, ns (negative values count as 0)."""
        if v < 0:
            v = 0
        elif v > self.LATENCY_MAX_NS:
            v = self.LATENCY_MAX_NS
        self.counts[self.index(v)] += 1
        self.count += 1
        self.sum_ns += v
        if v > self.max_ns:
            self.max_ns = v

    def value_at_quantile(self, q: float) -> int:
        """The smallest value, to 3 significant digits (a bucket's highest value, at most the
        exact maximum), with at least ``q`` of the recorded values at or below it; 0 when
        empty. The rank is ``ceil(q * count)`` (at least 1), as hdrhistogram's."""
        if self.count == 0:
            return 0
        rank = max(1, min(self.count, math.ceil(q * self.count)))
        seen = 0
        for i, c in enumerate(self.counts):
            if c:
                seen += c
                if seen >= rank:
                    return min(self.highest(i), self.max_ns)
        return self.max_ns

    def summary(self) -> dict[str, float]:
        """``LatencySummary`` of the Rust reports: count and p50/p99/p99.9/max/mean, us."""
        if self.count == 0:
            return {"count": 0, "p50_us": 0.0, "p99_us": 0.0, "p999_us": 0.0, "max_us": 0.0, "mean_us": 0.0}
        return {"count": self.count,
                "p50_us": self.value_at_quantile(0.5) / 1000.0,
                "p99_us": self.value_at_quantile(0.99) / 1000.0,
                "p999_us": self.value_at_quantile(0.999) / 1000.0,
                "max_us": self.max_ns / 1000.0,
                "mean_us": self.sum_ns / self.count / 1000.0}


def _cpu_s() -> float:
    r = resource.getrusage(resource.RUSAGE_SELF)
    return r.ru_utime + r.ru_stime


def answer_states(
    role: Role,
    args: PeerArgs,
    answer: Callable[[PlantState], Answer],
    answer_type: type[Answer],
    binary: str,
) -> dict[str, Any]:
    """Answers plant states with ``answer(state)`` until the plant finishes.

    In lockstep every received state is answered in order; in realtime the buffer is drained
    and only the newest answered (the others count as skipped). The answer's
    ``state_publish_ns`` (the state's ``publish_ns``) and ``sent_ns`` (``CLOCK_MONOTONIC`` now)
    are stamped here; ``tick``, ``seq`` and ``pilot_pid`` are the answer function's (see
    :class:`rollout_pilot.pilot.PilotProgram`). Stops after answering the state flagged
    ``FINISHED``, or on SIGINT/SIGTERM (latched: a wait interrupted by another signal, a
    SIGCONT after SIGSTOP for one, goes on); raises :class:`PeerError` if the plant is silent for
    ``args.timeout_ms`` or its node dies. Returns the timing report (also written to
    ``args.out/timing_<role>.json``) with ``outcome`` added: ``finished`` (the plant's last
    state was answered) or ``signal`` (SIGINT/SIGTERM).
    """
    start_ns = now_ns()
    cpu0 = _cpu_s()
    iox2.set_log_level_from_env_or(iox2.LogLevel.Error)
    ns = RunNamespace(args.run_id)
    node = create_node(ns, role)
    state_svc = open_pubsub(node, ns, PlantState)
    state_ev = open_event(node, ns, Channel.STATE)
    out_ch = _CHANNEL_OF[answer_type]
    out_svc = open_pubsub(node, ns, answer_type)
    out_ev = open_event(node, ns, out_ch)
    subscriber = state_svc.subscriber_builder().buffer_size(
        CHANNEL_QOS[Channel.STATE].subscriber_max_buffer_size).create()
    listener = state_ev.listener_builder().create()
    strategy = getattr(iox2.BackpressureStrategy, BACKPRESSURE[args.mode])
    publisher = (out_svc.publisher_builder().max_loaned_samples(PUBLISHER_MAX_LOANED_SAMPLES)
                 .backpressure_strategy(strategy).create())
    notifier = out_ev.notifier_builder().default_event_id(iox2.EventId.new(SAMPLE_EVENT_ID)).create()
    waitset = iox2.WaitSetBuilder.new().create(iox2.ServiceType.Ipc)
    guard = waitset.attach_deadline(listener, iox2.Duration.from_millis(args.timeout_ms))

    compute, wake = LatencyHistogram(), LatencyHistogram()
    answered = skipped = 0
    last_tick: Optional[int] = None
    finished = False
    signalled = False
    error: Optional[PeerError] = None
    lockstep = args.mode == "lockstep"

    def send(s: PlantState, t0: int) -> None:
        nonlocal answered, last_tick
        msg = answer(s)
        msg.state_publish_ns = s.publish_ns
        msg.sent_ns = now_ns()
        compute.record(now_ns() - t0)
        sample = publisher.loan_uninit()
        sample.write_payload(msg).send()
        notifier.notify()
        answered += 1
        last_tick = s.tick

    try:
        while not finished and error is None:
            # A stop that came while answering (the WaitSet looks for iceoryx2's own record of
            # one before it waits; the latch is what a later SIGCONT cannot overwrite).
            if termination_latched():
                signalled = True
                break
            ids, result = waitset.wait_and_process()
            # An interrupted wait is a stop request only if SIGINT/SIGTERM arrived (SIGCONT
            # after SIGSTOP, for one, also interrupts it), as ipc/src/answer.rs.
            if result == iox2.WaitSetRunResult.TerminationRequest or (
                    result == iox2.WaitSetRunResult.Interrupt and termination_requested(node)):
                signalled = True
                break
            for aid in ids:
                if aid.has_event_from(guard):
                    dead = 0
                    for act in listener.try_wait():
                        if act.id.as_value == NOTIFIER_DEAD_EVENT_ID:
                            dead += act.count
                    if dead > 0:
                        error = PeerError(f"the plant process of run `{args.run_id}` is gone")
                        break
                    states: list[PlantState] = []
                    while True:
                        smp = subscriber.receive()
                        if smp is None:
                            break
                        states.append(PlantState.from_buffer_copy(smp.payload().contents))
                        smp.delete()
                    if not states:
                        continue
                    if not lockstep:
                        skipped += len(states) - 1
                        states = states[-1:]
                    for s in states:
                        t0 = now_ns()
                        if s.publish_ns > 0:
                            wake.record(t0 - s.publish_ns)
                        send(s, t0)
                        if s.flags & StateFlags.FINISHED:
                            finished = True
                            break
                elif aid.has_missed_deadline(guard):
                    error = PeerError(
                        f"no plant state for {args.timeout_ms} ms after tick {last_tick}: "
                        "the plant is dead or stalled")
    except iox2.WaitSetRunError as e:
        error = PeerError(f"waitset: {e!r}")
    if signalled:
        print(f"{binary}: stopped by signal", file=sys.stderr)
    wall_s = (now_ns() - start_ns) * 1e-9
    report: dict[str, Any] = {
        "role": role.value,
        "binary": binary,
        "answered": answered,
        "skipped_states": skipped,
        "compute_us": compute.summary(),
        "wake_latency_us": wake.summary(),
        "wall_s": wall_s,
        "cpu_share": (_cpu_s() - cpu0) / max(wall_s, 1e-9),
        "max_rss_kib": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss,
    }
    if args.out is not None:
        path = Path(args.out) / f"timing_{role.value}.json"
        path.write_text(json.dumps(report, indent=2) + "\n")
    if error is not None:
        raise error
    # Not part of timing_<role>.json (the Rust PeerTiming format): how the loop ended.
    report["outcome"] = "finished" if finished else "signal" if signalled else "stopped"
    return report
