"""Runs with the Python pilot: it flies exactly the Rust pilot's law in lockstep, the plant's
fallback takes over at the plant's rate when it is killed in real time, it answers again after
a SIGSTOP and SIGCONT (as the Rust pilot), and SIGTERM still stops it, even when it comes
while the pilot is stopped."""

from __future__ import annotations

import csv
import json
import os
import signal
import time
from pathlib import Path

import pytest

from conftest import PY_PILOT, finish, launch, read_json, run_id
from rollout_pilot.loop import live_node_pid
from rollout_pilot.messages import StateFlags
from rollout_pilot.names import Role

SCENARIO = "sgs_1_34_centerline"


def rel_close(a: float, b: float, rel: float) -> bool:
    """``a`` and ``b`` equal within ``rel`` of the larger magnitude."""
    return abs(a - b) <= rel * max(abs(a), abs(b), 1e-300)


@pytest.mark.parametrize(("sets", "duration_s"), [
    ([], 10),
    (["pilot.brake=0.4", "aircraft.controls.rudder_max_deg=25"], 5),
], ids=["scenario", "overridden"])
def test_lockstep_python_pilot_equals_the_rust_pilot(built: None, tmp_path: Path, sets: list[str],
                                                     duration_s: int) -> None:
    # With `--set`, the Python pilot's law takes the overridden pilot file and aircraft from
    # the Rust loader as the Rust pilot does: the same record to the bit, and the plant's record
    # of the applied brakes is the overridden value.
    outs = {}
    set_args = [a for kv in sets for a in ("--set", kv)]
    for name, pilot in (("python", str(PY_PILOT)), ("rust", "pilot")):
        out = tmp_path / name
        p = launch(SCENARIO, out, run_id("eq"), "--mode", "lockstep", "--pilot", pilot,
                   "--duration-s", str(duration_s), *set_args)
        finish(p, timeout_s=120)
        outs[name] = read_json(out / "summary.json")
    py, rs = outs["python"], outs["rust"]
    ticks = duration_s * 1000
    assert py["ticks"] == rs["ticks"] == ticks
    for key in ("peak_heading_deg", "peak_lateral_offset_ft"):
        assert rel_close(py[key], rs[key], 1e-6), f"{key}: python {py[key]!r} rust {rs[key]!r}"
    # The law is the Rust one operation for operation: the whole record agrees to the bit.
    record = (tmp_path / "python" / "timeseries.csv").read_text()
    assert record == (tmp_path / "rust" / "timeseries.csv").read_text()
    timing = read_json(tmp_path / "python" / "timing_pilot.json")
    assert timing["binary"] == PY_PILOT.name and timing["answered"] == ticks + 1
    rows = [r for r in csv.DictReader(record.splitlines()) if int(r["command_tick"]) >= 0]  # -1: none yet
    brake = 0.4 if "pilot.brake=0.4" in sets else 0.0
    assert rows and all(float(r["brake_left"]) == float(r["brake_right"]) == brake for r in rows)


def python_pilot_pid(rid: str) -> int:
    """The pid of run ``rid``'s Python pilot, once its node is up (at most 20 s)."""
    deadline = time.monotonic() + 20
    pid = None
    while pid is None and time.monotonic() < deadline:
        pid = live_node_pid(rid, Role.PILOT)
        time.sleep(0.05)
    assert pid is not None, "the Python pilot's node never appeared"
    assert PY_PILOT.name in Path(f"/proc/{pid}/cmdline").read_text()
    return pid


def test_killed_python_pilot_in_realtime_leaves_the_fallback_at_the_plant_rate(built: None, tmp_path: Path) -> None:
    rid = run_id("kill")
    duration_s = 4.0
    p = launch(SCENARIO, tmp_path, rid, "--mode", "realtime", "--pilot", str(PY_PILOT),
               "--duration-s", str(duration_s), "--keep-going")
    pid = python_pilot_pid(rid)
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


def test_a_stopped_and_resumed_python_pilot_answers_again_and_takes_the_controls_back(built: None, tmp_path: Path) -> None:
    # A SIGCONT interrupts the pilot's wait; it is not a stop request (ipc/src/answer.rs).
    rid = run_id("cont")
    duration_s = 5.0
    p = launch(SCENARIO, tmp_path, rid, "--mode", "realtime", "--pilot", str(PY_PILOT),
               "--duration-s", str(duration_s))
    pid = python_pilot_pid(rid)
    time.sleep(1.0)
    os.kill(pid, signal.SIGSTOP)
    try:
        time.sleep(0.5)
    finally:
        os.kill(pid, signal.SIGCONT)
    out = finish(p, timeout_s=60)
    # The pilot answered to the plant's last state and ended with it, not with the SIGCONT.
    assert f"{PY_PILOT.name}: plant finished after" in out, out[-3000:]
    assert "stopped by signal" not in out, out[-3000:]

    timing = read_json(tmp_path / "timing_plant.json")
    ticks = timing["ticks"]
    assert ticks == round(duration_s * timing["rate_hz"])
    # The stop was an outage of that one process: detected, and recovered by the same pid
    # (no other process answered: nothing restarted it).
    outages = [o for o in timing["episodes"]["outages"] if o["peer"] == "pilot"]
    assert len(outages) == 1, outages
    o = outages[0]
    assert o["process_before"] == pid and o["process_after"] == pid, o
    assert o["recovered_tick"] is not None and o["detected_tick"] < o["recovered_tick"] < ticks - 500, o
    assert timing["episodes"]["handovers"] == []
    # After the recovery every state carries a fresh command: the fallback handed back.
    with open(tmp_path / "timeseries.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    after = [r for r in rows if int(r["tick"]) > o["recovered_tick"]]
    assert after and all(int(r["flags"]) & StateFlags.FALLBACK_ACTIVE == 0 for r in after)
    assert int(after[-1]["command_tick"]) >= ticks - 20, after[-1]
    # The pilot's own report covers the run: it was written when the plant finished.
    pilot = read_json(tmp_path / "timing_pilot.json")
    assert pilot["answered"] > ticks - 2000 and pilot["wall_s"] > duration_s - 1.5, pilot


@pytest.mark.parametrize("while_stopped", [False, True], ids=["waiting", "stopped-then-overwritten"])
def test_sigterm_stops_the_python_pilot_at_once_even_while_it_is_stopped(
        built: None, tmp_path: Path, while_stopped: bool) -> None:
    # iceoryx2 keeps only the last signal a process caught. Stopped, the pilot gets SIGTERM and
    # SIGUSR1 handed over with the SIGCONT that resumes it, each handler's frame stacked on the
    # one before in signal-number order, so SIGUSR1's handler runs last: iceoryx2's record then
    # says SIGUSR1, and only the latch (rollout_pilot.termination) still knows of the SIGTERM.
    rid = run_id("term")
    backoff_s = 0.5
    p = launch(SCENARIO, tmp_path, rid, "--mode", "realtime", "--pilot", str(PY_PILOT),
               "--duration-s", "6", "--pilot-restart", "always", "--pilot-restart-max", "1",
               "--pilot-restart-backoff-s", str(backoff_s))
    pid = python_pilot_pid(rid)
    time.sleep(1.0)
    if while_stopped:
        os.kill(pid, signal.SIGSTOP)
        try:
            time.sleep(0.2)
            os.kill(pid, signal.SIGTERM)
            os.kill(pid, signal.SIGUSR1)
            time.sleep(0.1)
        finally:
            os.kill(pid, signal.SIGCONT)
    else:
        os.kill(pid, signal.SIGTERM)
    signalled_s = time.time()
    out = finish(p, timeout_s=60)
    # It stopped as before the latch: the message, exit code 0, within a second; the launcher
    # restarted it ("always") and the new process flew to the end.
    assert f"{PY_PILOT.name}: stopped by signal after" in out, out[-3000:]
    (restart,) = [json.loads(line) for line in (tmp_path / "restarts.jsonl").read_text().splitlines()]
    assert (restart["old_pid"], restart["exit_code"], restart["signal"]) == (pid, 0, None), restart
    assert restart["restarted_unix_s"] - backoff_s - signalled_s < 1.0, restart
    assert f"{PY_PILOT.name}: plant finished after" in out, out[-3000:]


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
