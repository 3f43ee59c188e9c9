"""rollout_pilot's copy of the wire contract against the contract the Rust side exports
(``rollout.wire_contract()``, built from ``bridge::contract``): every struct field by field with
its type, the type names, constants, flags, QoS, event ids, names and the iceoryx2 version."""

from __future__ import annotations

import ctypes
import dataclasses
import importlib.metadata
import json
from typing import Any, cast

import pytest

import rollout
from rollout import _rollout
from rollout_pilot import messages, names, qos
from rollout_pilot.messages import WIRE_TYPES

CONTRACT = rollout.wire_contract()
MESSAGES = {m["name"]: m for m in CONTRACT["messages"]}
CHANNELS = {c["name"]: c for c in CONTRACT["channels"]}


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


def test_constants_and_flags_equal_the_rust_ones() -> None:
    assert CONTRACT["constants"] == {"MAX_WHEELS": messages.MAX_WHEELS, "NO_TICK": messages.NO_TICK}
    py_flags = {k: v for k, v in vars(messages.StateFlags).items() if k.isupper() and k != "ALL"}
    assert py_flags == CONTRACT["state_flags"]
    assert messages.StateFlags.ALL == CONTRACT["state_flags_all"]


@pytest.mark.parametrize("channel", list(names.Channel))
def test_channel_qos_and_names_equal_the_rust_ones(channel: names.Channel) -> None:
    rust = CHANNELS[channel.name.lower()]
    assert channel.value == rust["path"]
    assert dataclasses.asdict(qos.CHANNEL_QOS[channel]) == rust["qos"]
    payload = {names.Channel.STATE: messages.PlantState, names.Channel.COMMAND: messages.PilotCommand,
               names.Channel.WIND: messages.WindSample}[channel]
    assert cast(Any, payload).type_name() == rust["type_name"]
    ns = names.RunNamespace("RUN")
    assert ns.service_name(channel) == rust["service"].replace("<run_id>", "RUN")
    assert ns.event_name(channel) == rust["event"].replace("<run_id>", "RUN")


def test_roles_event_ids_and_publisher_settings_equal_the_rust_ones() -> None:
    assert sorted(r.value for r in names.Role) == sorted(CONTRACT["roles"])
    ns = names.RunNamespace("RUN")
    for r in names.Role:
        assert ns.node_name(r) == CONTRACT["roles"][r.value].replace("<run_id>", "RUN")
    assert CONTRACT["event_ids"] == {
        "sample": qos.SAMPLE_EVENT_ID,
        "notifier_dropped": qos.NOTIFIER_DROPPED_EVENT_ID,
        "notifier_dead": qos.NOTIFIER_DEAD_EVENT_ID,
        "max_value": qos.EVENT_ID_MAX_VALUE,
    }
    pub = CONTRACT["publisher"]
    assert pub["max_loaned_samples"] == qos.PUBLISHER_MAX_LOANED_SAMPLES
    assert pub["lockstep_delivery_timeout_s"] == qos.LOCKSTEP_DELIVERY_TIMEOUT_S
    # The strategies rollout_pilot.loop picks by mode, by their iceoryx2 names.
    assert pub["backpressure"] == {"lockstep": "RetryUntilDelivered", "realtime": "DiscardData"}
    assert CONTRACT["run_id"] == {"project_prefix": names.PROJECT_PREFIX, "max_len": names.RUN_ID_MAX_LEN,
                                  "chars": "[A-Za-z0-9_-]"}


def test_the_installed_iceoryx2_is_the_rust_crates_version() -> None:
    assert importlib.metadata.version("iceoryx2") == CONTRACT["iceoryx2_version"]


RUN_IDS = ["a", "demo-1_X", "x" * 32, "", "x" * 33, "bad id", "a/b", "é", "run.1", "-", "x" * 40 + "!"]


@pytest.mark.parametrize("run_id", RUN_IDS)
def test_run_namespace_accepts_and_refuses_as_the_rust_one(run_id: str) -> None:
    try:
        rust = json.loads(_rollout.run_names(run_id))
    except _rollout.RolloutError as e:
        with pytest.raises(names.RunIdError) as py_err:
            names.RunNamespace(run_id)
        assert str(py_err.value) == str(e)
        return
    ns = names.RunNamespace(run_id)
    assert rust == {
        "services": {c.value: ns.service_name(c) for c in names.Channel},
        "events": {c.value: ns.event_name(c) for c in names.Channel},
        "nodes": {r.value: ns.node_name(r) for r in names.Role},
    }
