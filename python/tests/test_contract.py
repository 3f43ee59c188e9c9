"""rollout_pilot against the wire contract the Rust side exports (``rollout.wire_contract()``,
built from ``bridge::contract``): its copy of the structs field by field with their types, the
type names, constants, flags and the iceoryx2 version; its names (built from the contract and
by ``bridge::RunNamespace``) against docs/wire.md's rule; and the services a Python pilot
creates (with the contract's QoS) against the ones a Rust plant creates, in iceoryx2's record."""

from __future__ import annotations

import ctypes
import importlib.metadata
import re
import struct
import subprocess
import time
from pathlib import Path
from typing import Any, cast

import iceoryx2 as iox2
import pytest

import rollout
from conftest import ROOT, TARGET, run_id
from rollout_pilot import loop, messages, names, qos
from rollout_pilot.messages import WIRE_TYPES

CONTRACT = rollout.wire_contract()
MESSAGES = {m["name"]: m for m in CONTRACT["messages"]}


def wire_type(t: Any) -> str:
    """The contract's name of a ctypes field type (``f64``, ``WheelState[8]``, ...)."""
    scalars = {ctypes.c_double: "f64", ctypes.c_uint64: "u64", ctypes.c_uint32: "u32"}
    if t in scalars:
        return scalars[t]
    if isinstance(t, type) and issubclass(t, ctypes.Array):
        return f"{wire_type(t._type_)}[{t._length_}]"
    if isinstance(t, type) and issubclass(t, ctypes.Structure):
        return t.__name__
    raise AssertionError(f"no wire type for {t!r}")


def python_layout(t: type[ctypes.Structure]) -> dict[str, Any]:
    """``t`` in the shape of a contract message."""
    fields = [{"name": name, "offset": getattr(t, name).offset, "size": getattr(t, name).size,
               "type": wire_type(ft)} for name, ft, *_ in t._fields_]
    type_name: str = cast(Any, t).type_name()
    return {"name": t.__name__, "type_name": type_name, "version": int(type_name.rsplit("::v", 1)[1]),
            "size": ctypes.sizeof(t), "align": ctypes.alignment(t), "fields": fields}


def test_every_message_is_in_both() -> None:
    assert sorted(WIRE_TYPES) == sorted(MESSAGES)


@pytest.mark.parametrize("name", sorted(MESSAGES))
def test_struct_equals_the_rust_layout_field_by_field(name: str) -> None:
    py = python_layout(WIRE_TYPES[name])
    rust = MESSAGES[name]
    for i, (p, r) in enumerate(zip(py["fields"], rust["fields"])):
        assert p == r, f"{name} field {i}"
    assert py == rust


def test_a_wheel_carries_its_spin_slip_ratio_and_brake_torque_after_its_angles() -> None:
    """The three fields of ``WheelState::v2``, at the offsets docs/wire.md gives, in both the
    Rust export and the ctypes struct; and in the bytes of a ``PlantState``, wheel ``i`` at
    ``352 + 64 * i`` for every one of the 20 (a check of the check above, by a peer's own
    arithmetic), and the two counters after the last wheel and the engines at 1760 and 1768."""
    new = {"omega_radps": 40, "slip_ratio": 48, "brake_torque_lbf_ft": 56}
    rust = {f["name"]: (f["offset"], f["type"]) for f in MESSAGES["WheelState"]["fields"]}
    assert {n: rust.get(n) for n in new} == {n: (o, "f64") for n, o in new.items()}
    assert (MESSAGES["WheelState"]["size"], MESSAGES["PlantState"]["size"]) == (64, 1776)
    # The Camel, the largest aircraft JSBSim ships, has 19 contact units.
    assert messages.MAX_WHEELS == 20
    s = messages.PlantState()
    for i in range(messages.MAX_WHEELS):
        for j, name in enumerate(new):
            setattr(s.wheels[i], name, 8.0 * i + j + 0.5)
    s.rejected_commands, s.publish_ns = 0x0102030405060708, 0x1112131415161718
    raw = bytes(s)
    for i in range(messages.MAX_WHEELS):
        for j, (name, off) in enumerate(new.items()):
            (got,) = struct.unpack_from("=d", raw, 352 + 64 * i + off)
            assert got == 8.0 * i + j + 0.5, f"wheel {i} {name}"
    assert struct.unpack_from("=QQ", raw, 1760) == (0x0102030405060708, 0x1112131415161718)


def test_the_landings_controls_and_engines_sit_at_the_documented_bytes() -> None:
    """``PilotCommand::v3``'s new fields and ``PlantState::v4``'s (at ``PlantState::v5``'s offsets), set through the ctypes
    structs and read back from their bytes at docs/wire.md's offsets (a peer's arithmetic),
    each its own value; the Rust export has the same offsets and types."""
    command = {"brake_center": (64, "=d", [0.375]), "throttle": (72, "=4d", [0.7, 0.6, 0.5, 0.4]),
               "spoiler": (104, "=d", [0.875]), "reverse": (112, "=4I", [1, 0, 1, 0]),
               "tail_wheel_locked": (128, "=I", [1]), "spoilers_armed": (132, "=I", [1]),
               "autobrake": (136, "=I", [3]), "pilot_pid": (140, "=I", [4242])}
    c = messages.PilotCommand()
    for name, (_, _, v) in command.items():
        field = getattr(c, name)
        if isinstance(field, ctypes.Array):
            for i, x in enumerate(v):
                field[i] = x
        else:
            setattr(c, name, v[0])
    raw = bytes(c)
    rust = {f["name"]: f["offset"] for f in MESSAGES["PilotCommand"]["fields"]}
    for name, (off, fmt, v) in command.items():
        assert rust[name] == off, name
        assert list(struct.unpack_from(fmt, raw, off)) == v, name
    state = {"brake_center": (224, "=d", [0.125]), "throttle": (232, "=4d", [0.7, 0.0, 0.25, 0.5]),
             "spoiler": (264, "=d", [0.75]), "spoiler_pos": (272, "=d", [0.625]),
             "autobrake_pedal": (280, "=d", [0.3125]), "reverse_bits": (336, "=I", [0b101]),
             "spoilers_armed": (340, "=I", [1]), "autobrake": (344, "=I", [2]),
             "engine_count": (348, "=I", [2])}
    s = messages.PlantState()
    for name, (_, _, v) in state.items():
        field = getattr(s, name)
        if isinstance(field, ctypes.Array):
            for i, x in enumerate(v):
                field[i] = x
        else:
            setattr(s, name, v[0])
    for i in range(messages.MAX_ENGINES):
        e = s.engines[i]
        e.thrust_lbf, e.spool, e.reverser_pos, e.failed, e.reverser_inop = -1000.0 * i - 0.5, 0.1 * i, 0.2 * i, i, 10 + i
    raw = bytes(s)
    rust = {f["name"]: f["offset"] for f in MESSAGES["PlantState"]["fields"]}
    for name, (off, fmt, v) in state.items():
        assert rust[name] == off, name
        assert list(struct.unpack_from(fmt, raw, off)) == v, name
    assert rust["engines"] == 1632 and MESSAGES["EngineState"]["size"] == 32
    for i in range(messages.MAX_ENGINES):
        got = struct.unpack_from("=dddII", raw, 1632 + 32 * i)
        assert got == (-1000.0 * i - 0.5, 0.1 * i, 0.2 * i, i, 10 + i), f"engine {i}"
    assert [s.reverse_lever_up(i) for i in range(messages.MAX_ENGINES + 1)] == [True, False, True, False, False]


def test_constants_and_flags_equal_the_rust_ones() -> None:
    assert CONTRACT["constants"] == {"MAX_WHEELS": messages.MAX_WHEELS, "MAX_ENGINES": messages.MAX_ENGINES,
                                     "NO_TICK": messages.NO_TICK}
    py_flags = {k: v for k, v in vars(messages.StateFlags).items() if k.isupper() and k != "ALL"}
    assert py_flags == CONTRACT["state_flags"]
    assert messages.StateFlags.ALL == CONTRACT["state_flags_all"]


def test_the_backpressure_strategies_are_iceoryx2_ones() -> None:
    # rollout_pilot.loop picks a publisher's strategy by its contract name.
    for mode in ("lockstep", "realtime"):
        assert isinstance(getattr(iox2.BackpressureStrategy, qos.BACKPRESSURE[mode]), iox2.BackpressureStrategy)


def test_the_installed_iceoryx2_is_the_rust_crates_version() -> None:
    assert importlib.metadata.version("iceoryx2") == CONTRACT["iceoryx2_version"]


RUN_IDS = ["a", "demo-1_X", "x" * 32, "", "x" * 33, "bad id", "a/b", "é", "run.1", "-", "x" * 40 + "!"]


@pytest.mark.parametrize("rid", RUN_IDS)
def test_run_namespace_follows_the_documented_rule_and_templates(rid: str) -> None:
    # docs/wire.md, "Services": 1 to 32 characters from [A-Za-z0-9_-]; the name templates.
    if re.fullmatch(r"[A-Za-z0-9_-]{1,32}", rid) is None:
        with pytest.raises(names.RunIdError, match="run id"):
            names.RunNamespace(rid)
        return
    ns = names.RunNamespace(rid)
    paths = {names.Channel.STATE: "plant/state", names.Channel.COMMAND: "pilot/command",
             names.Channel.WIND: "gust/wind"}
    for ch, path in paths.items():
        assert ns.service_name(ch) == f"rollout/{rid}/{path}"
        assert ns.event_name(ch) == f"rollout/{rid}/{path}/event"
    for role in ("plant", "pilot", "gust", "monitor"):
        assert ns.node_name(names.Role(role)) == f"rollout-{rid}-{role}"


PUBSUB_CONFIG = ("max_publishers", "max_subscribers", "max_nodes", "subscriber_max_buffer_size",
                 "subscriber_max_borrowed_samples", "history_size", "has_safe_overflow")
"""What iceoryx2's StaticConfigPublishSubscribe records of a service's creation."""
EVENT_CONFIG = ("max_listeners", "max_notifiers", "max_nodes", "event_id_max_value")
"""What iceoryx2's StaticConfigEvent records of a service's creation (numbers)."""


def static_configs(ns: names.RunNamespace) -> dict[str, Any]:
    """What iceoryx2 records of run ``ns``'s six services (whoever created them), opened by
    rollout_pilot.loop as a pilot opens them, from a node that leaves this process's signals alone."""
    node = (iox2.NodeBuilder.new().signal_handling_mode(iox2.SignalHandlingMode.Disabled)
            .create(iox2.ServiceType.Ipc))
    out: dict[str, Any] = {}
    for payload in (messages.PlantState, messages.PilotCommand, messages.WindSample):
        cfg = loop.open_pubsub(node, ns, payload).static_config
        # The binding shows the payload's type details (name, size, alignment) only as text.
        out[payload.__name__] = {k: getattr(cfg, k) for k in PUBSUB_CONFIG} | {
            "payload": str(cfg.message_type_details.payload)}
    for ch in names.Channel:
        cfg = loop.open_event(node, ns, ch).static_config
        ev = {k: getattr(cfg, k) for k in EVENT_CONFIG}
        for k in ("notifier_created_event", "notifier_dropped_event", "notifier_dead_event"):
            e = getattr(cfg, k)
            ev[k] = None if e is None else e.as_value
        ev["deadline"] = cfg.deadline is not None
        out[f"{ch.value}/event"] = ev
    return out


def test_a_python_pilot_opens_a_rust_plant_s_services_and_creates_them_alike(built: None, tmp_path: Path) -> None:
    """The six services of a run created by the Rust plant, opened from Python as a pilot opens
    them, equal, in iceoryx2's own record, the ones the Python peer creates when it comes first."""
    rid = run_id("qos")
    ns = names.RunNamespace(rid)
    # The plant waits for its peers at most 4 s, then ends by itself (it does not stop on
    # SIGTERM while it waits: the wait looks at no stop request).
    plant = subprocess.Popen(
        [str(TARGET / "release" / "rollout-plant"), "--scenario", str(ROOT / "configs" / "scenarios" / "sgs_1_34_centerline.toml"),
         "--run-id", rid, "--mode", "lockstep", "--out", str(tmp_path / "plant"), "--start-timeout-ms", "4000"],
        stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    try:
        # Every service of the run exists, created by the plant, before this process opens one.
        wanted = [(ns.service_name(ch), iox2.MessagingPattern.PublishSubscribe) for ch in names.Channel] + [
            (ns.event_name(ch), iox2.MessagingPattern.Event) for ch in names.Channel]
        deadline = time.monotonic() + 20
        while not all(iox2.Service.does_exist(iox2.ServiceName.new(n), iox2.config.global_config(), pattern,
                                              iox2.ServiceType.Ipc) for n, pattern in wanted):
            assert plant.poll() is None and time.monotonic() < deadline, "the plant never created its services"
            time.sleep(0.05)
        rust = static_configs(ns)
    finally:
        plant.terminate()
        try:
            plant.communicate(timeout=30)
        except subprocess.TimeoutExpired:
            plant.kill()
            plant.communicate(timeout=10)
    python = static_configs(names.RunNamespace(run_id("qos")))
    assert sorted(python) == sorted(rust)
    for service in rust:
        assert python[service] == rust[service], service
    # The values are the documented ones (docs/wire.md, "QoS"): a few, as a check of the check.
    assert rust["PlantState"]["subscriber_max_buffer_size"] == 512 and not rust["PlantState"]["has_safe_overflow"]
    assert rust["PilotCommand"]["max_publishers"] == 2 and rust["plant/state/event"]["event_id_max_value"] == 15
    assert "rollout::PlantState::v5" in rust["PlantState"]["payload"]
    assert "rollout::PilotCommand::v3" in rust["PilotCommand"]["payload"]


def test_the_python_pilot_sends_idle_levers_unless_told_and_every_lever_it_is_told() -> None:
    """``rollout_pilot.pilot.command``: a law that names only the surfaces sends the power
    levers at idle, the reverse levers down, the spoilers down and unarmed, the autobrake off
    and the center brake released; one that names the levers sends each in its own field."""
    from rollout_pilot.pilot import Controls, command
    plain = command(Controls(0.1, 0.2, 0.3, 0.4, 0.5, 0.6, True), tick=7, seq=8, pid=9)
    assert (plain.tick, plain.seq, plain.pilot_pid, plain.tail_wheel_locked) == (7, 8, 9, 1)
    assert (plain.rudder_rad, plain.brake_right) == (0.1, 0.6)
    assert list(plain.throttle) == [0.0] * 4 and list(plain.reverse) == [0] * 4
    assert (plain.spoiler, plain.spoilers_armed, plain.autobrake, plain.brake_center) == (0.0, 0, 0, 0.0)
    told = command(Controls(0.0, 0.0, 0.0, 0.0, 0.0, 0.0, False, throttle=(0.7, 0.5, 0.25, 0.125),
                            reverse=(True, False, False, True), spoiler=0.75, spoilers_armed=True,
                            autobrake=2, brake_center=0.375), tick=1, seq=2, pid=3)
    assert list(told.throttle) == [0.7, 0.5, 0.25, 0.125] and list(told.reverse) == [1, 0, 0, 1]
    assert (told.spoiler, told.spoilers_armed, told.autobrake, told.brake_center) == (0.75, 1, 2, 0.375)
    assert told.tail_wheel_locked == 0


def test_the_importers_gear_limit_is_the_wires() -> None:
    """``rollout-jsbsim`` keeps at most as many contact units as an aircraft file may hold, and
    that is the wire's wheel slots (``plant::aircraft::MAX_GEAR`` equals ``MAX_WHEELS``, a
    compile-time assertion in ``runtime``)."""
    from rollout.jsbsim import MAX_GEAR

    assert MAX_GEAR == CONTRACT["constants"]["MAX_WHEELS"] == messages.MAX_WHEELS == 20
