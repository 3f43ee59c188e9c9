"""docs/wire.md against the contract the Rust side exports (``rollout.wire_contract()``): the
layout tables (offset, size, type, field), the type names, sizes and alignments, the flag table,
the QoS tables and the event ids. (``test_contract.py`` checks rollout_pilot against the same
export, and ``cargo test -p bridge`` the layout and flag tables.)"""

from __future__ import annotations

import re
from pathlib import Path
from typing import Any

import pytest

import rollout

WIRE_MD = Path(__file__).resolve().parents[2] / "docs" / "wire.md"
DOC = WIRE_MD.read_text()
CONTRACT = rollout.wire_contract()
MESSAGES = {m["name"]: m for m in CONTRACT["messages"]}
CHANNELS = {c["name"]: c for c in CONTRACT["channels"]}


def section(title: str) -> str:
    """The text under the heading ``<title>`` up to the next heading of its level or above."""
    m = re.search(rf"^(#+) {re.escape(title)}$", DOC, re.MULTILINE)
    assert m, f"docs/wire.md has no section {title}"
    level = len(m.group(1))
    end = re.compile(rf"^#{{1,{level}}} ", re.MULTILINE).search(DOC, m.end())
    return DOC[m.end():end.start() if end else len(DOC)]


def cells(line: str) -> list[str]:
    """The cells of a table row (without the empty ones outside the first and last ``|``)."""
    return [c.strip() for c in line.strip().strip("|").split("|")]


def table_after(text: str, marker: str) -> list[list[str]]:
    """The body rows of the first table after ``marker`` in ``text``."""
    at = text.find(marker)
    assert at >= 0, f"docs/wire.md lacks {marker!r}"
    rows: list[list[str]] = []
    for line in text[at:].splitlines():
        if line.startswith("|"):
            rows.append(cells(line))
        elif rows:
            break
    assert len(rows) > 2, f"no table after {marker!r}"
    return rows[2:]  # after the header and the --- row


def layout_rows(title: str) -> list[dict[str, Any]]:
    """The rows ``| offset | size | type | field | ...`` of a message section."""
    out = []
    for line in section(title).splitlines():
        c = cells(line)
        if len(c) >= 4 and re.fullmatch(r"\d+", c[0]) and re.fullmatch(r"\d+", c[1]):
            out.append({"name": c[3].strip("`"), "offset": int(c[0]), "size": int(c[1]), "type": c[2]})
    return out


@pytest.mark.parametrize("title", sorted(MESSAGES))
def test_layout_table_equals_the_rust_layout(title: str) -> None:
    m = MESSAGES[title]
    assert layout_rows(title) == m["fields"]
    header = f"`{m['type_name']}`, {m['size']} bytes, alignment {m['align']}"
    assert header in section(title), f"### {title} lacks {header!r}"


def test_flag_table_equals_the_rust_flags() -> None:
    rows = table_after(section("PlantState"), "#### Flag bits")
    documented = {r[2].strip("`"): (int(r[0]), int(r[1].strip("`"), 16)) for r in rows}
    assert documented == {k: (v.bit_length() - 1, v) for k, v in CONTRACT["state_flags"].items()}


def test_constants_and_version_are_the_rust_ones() -> None:
    c = CONTRACT["constants"]
    assert f"`MAX_WHEELS` = {c['MAX_WHEELS']}" in DOC
    assert c["NO_TICK"] == 2**64 - 1 and "`NO_TICK` = `u64::MAX`" in DOC
    assert f"iceoryx2 **{CONTRACT['iceoryx2_version'].rsplit('.', 1)[0]}**" in DOC


def by_channel(rows: list[list[str]], setting: str) -> dict[str, str]:
    """The state/command/wind cells of the row whose builder call is ``setting``."""
    for r in rows:
        if r[1].strip("`") == setting:
            return dict(zip(("state", "command", "wind"), r[2:5]))
    raise AssertionError(f"no row `{setting}`")


def test_qos_tables_equal_the_rust_qos() -> None:
    qos_text = section("QoS")
    pubsub = table_after(qos_text, "Publish-subscribe service")
    for key in ("max_publishers", "max_subscribers", "max_nodes", "subscriber_max_buffer_size",
                "subscriber_max_borrowed_samples", "history_size", "enable_safe_overflow"):
        documented = by_channel(pubsub, key)
        for ch, value in documented.items():
            rust = CHANNELS[ch]["qos"][key]
            assert value == (str(rust).lower() if isinstance(rust, bool) else str(rust)), f"{key} {ch}"
    event = table_after(qos_text, "Event service")
    for doc_key, key in (("max_listeners", "event_max_listeners"), ("max_notifiers", "event_max_notifiers"),
                         ("max_nodes", "event_max_nodes")):
        for ch, value in by_channel(event, doc_key).items():
            assert value == str(CHANNELS[ch]["qos"][key]), f"{doc_key} {ch}"
    ids = CONTRACT["event_ids"]
    for doc_key, want in (("event_id_max_value", ids["max_value"]), ("notifier_dropped_event", ids["notifier_dropped"]),
                          ("notifier_dead_event", ids["notifier_dead"])):
        assert set(by_channel(event, doc_key).values()) == {str(want)}, doc_key
    ports = {(r[0], r[1].strip("`")): r[2] for r in table_after(qos_text, "Ports:")}
    assert ports[("publisher", "max_loaned_samples")] == str(CONTRACT["publisher"]["max_loaned_samples"])
    assert ports[("notifier", "default_event_id")] == str(ids["sample"])
    assert ports[("subscriber", "buffer_size")].startswith(str(CHANNELS["state"]["qos"]["subscriber_max_buffer_size"]))
    assert (f"**{ids['sample']}** = new sample" in qos_text and f"**{ids['notifier_dropped']}** = a notifier was"
            in qos_text and f"**{ids['notifier_dead']}** = a notifier was found dead" in qos_text)


def test_services_table_equals_the_rust_names() -> None:
    rows = table_after(section("Services"), "| data service |")
    documented = {r[1].strip("`"): (r[0].strip("`"), r[2].strip("`")) for r in rows}
    assert documented == {c["type_name"]: (c["service"], c["event"]) for c in CONTRACT["channels"]}
    nodes = sorted(CONTRACT["roles"])
    assert f"Node names are `{CONTRACT['roles']['plant'].replace('plant', '<role>')}`" in DOC
    assert all(f"`{r}`" in section("Services") for r in nodes)
