"""Runs with the Python pilot: it flies exactly the Rust pilot's law in lockstep, and the
plant's fallback takes over at the plant's rate when it is killed in real time."""

from __future__ import annotations

import csv
import os
import signal
import time
from pathlib import Path

from conftest import PY_PILOT, finish, launch, read_json, run_id
from rollout_pilot.loop import live_node_pid
from rollout_pilot.messages import StateFlags
from rollout_pilot.names import Role

SCENARIO = "sgs_1_34_centerline"


def rel_close(a: float, b: float, rel: float) -> bool:
    """``a`` and ``b`` equal within ``rel`` of the larger magnitude."""
    return abs(a - b) <= rel * max(abs(a), abs(b), 1e-300)


def test_lockstep_python_pilot_equals_the_rust_pilot(built: None, tmp_path: Path) -> None:
    outs = {}
    for name, pilot in (("python", str(PY_PILOT)), ("rust", "pilot")):
        out = tmp_path / name
        p = launch(SCENARIO, out, run_id("eq"), "--mode", "lockstep", "--pilot", pilot, "--duration-s", "10")
        finish(p, timeout_s=120)
        outs[name] = read_json(out / "summary.json")
    py, rs = outs["python"], outs["rust"]
    assert py["ticks"] == rs["ticks"] == 10000
    for key in ("peak_heading_deg", "peak_lateral_offset_ft"):
        assert rel_close(py[key], rs[key], 1e-6), f"{key}: python {py[key]!r} rust {rs[key]!r}"
    # The law is the Rust one operation for operation: the whole record agrees to the bit.
    assert (tmp_path / "python" / "timeseries.csv").read_text() == (tmp_path / "rust" / "timeseries.csv").read_text()
    timing = read_json(tmp_path / "python" / "timing_pilot.json")
    assert timing["binary"] == PY_PILOT.name and timing["answered"] == 10001


def test_killed_python_pilot_in_realtime_leaves_the_fallback_at_the_plant_rate(built: None, tmp_path: Path) -> None:
    rid = run_id("kill")
    duration_s = 4.0
    p = launch(SCENARIO, tmp_path, rid, "--mode", "realtime", "--pilot", str(PY_PILOT),
               "--duration-s", str(duration_s), "--keep-going")
    deadline = time.monotonic() + 20
    pid = None
    while pid is None and time.monotonic() < deadline:
        pid = live_node_pid(rid, Role.PILOT)
        time.sleep(0.05)
    assert pid is not None, "the Python pilot's node never appeared"
    assert PY_PILOT.name in Path(f"/proc/{pid}/cmdline").read_text()
    time.sleep(1.2)
    os.kill(pid, signal.SIGKILL)
    out = finish(p, timeout_s=60)
    assert "exited with code" in out and "--keep-going" in out, out[-2000:]

    timing = read_json(tmp_path / "timing_plant.json")
    rate_hz = timing["rate_hz"]
    # Every tick was stepped, the ones after the kill on the fallback's controls: the plant did
    # not wait for the dead pilot (a wall-clock bound on loop_s would test the host's load, not
    # the fault policy; the soaks report the timing).
    assert timing["ticks"] == round(duration_s * rate_hz), "the plant kept stepping to the end"
    kinds = {f["kind"]: f for f in timing["faults"]}
    # The fallback takes over when the pilot's commands go stale; the node watcher may see the
    # pilot dead before that (or not, by scheduling), which changes nothing of the controls.
    assert "pilot_stale" in kinds, kinds
    first_fault = min(f["first_tick"] for k, f in kinds.items() if k in ("pilot_stale", "pilot_dead"))
    fallback_from = kinds["pilot_stale"]["first_tick"]
    assert timing["fallback_ticks"] > 0

    with open(tmp_path / "timeseries.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    before = [r for r in rows if 200 < int(r["tick"]) < first_fault - 300]
    after = [r for r in rows if int(r["tick"]) > fallback_from]
    assert before and after
    assert all(int(r["flags"]) & StateFlags.FALLBACK_ACTIVE == 0 for r in before), "the pilot flew before the kill"
    assert all(int(r["flags"]) & StateFlags.FALLBACK_ACTIVE for r in after), "every state after it is the fallback's"
    assert int(rows[-1]["tick"]) >= timing["ticks"] - 10


def test_the_minimal_python_pilot_of_wire_md_flies_and_matches_its_copy(built: None, tmp_path: Path) -> None:
    root = Path(__file__).resolve().parents[2]
    example = root / "examples" / "python" / "minimal_pilot.py"
    wire = (root / "docs" / "wire.md").read_text()
    section = wire.split("### Write a pilot in 10 minutes: Python", 1)[1]
    block = section.split("```python\n", 1)[1].split("```", 1)[0]
    assert block == example.read_text(), "docs/wire.md's copy of minimal_pilot.py is out of date"
    p = launch("sgs_1_34_doublet", tmp_path, run_id("min"), "--mode", "lockstep", "--pilot", str(example),
               "--duration-s", "5")
    finish(p, timeout_s=120)
    summary = read_json(tmp_path / "summary.json")
    assert summary["ticks"] == 5000
    with open(tmp_path / "timeseries.csv") as f:
        rows = [r for r in csv.DictReader(f) if int(r["command_tick"]) != 2**64 - 1]
    assert max(abs(float(r["heading_deg"])) for r in rows) > 0.5, "the doublet turned the heading"
    # The rudder answers the heading: a right heading gets positive (nose-left) rudder.
    assert sum(float(r["rudder_deg"]) * float(r["heading_deg"]) for r in rows) > 0.0
