"""The run log read by the ``mcap`` package from PyPI (not our code): a message per tick on
``/inputs`` and on each peer's channel, a state and a pose per CSV row, and the files as run."""

from __future__ import annotations

import csv
import json
import subprocess
from pathlib import Path

from conftest import ROOT, TARGET, finish, launch, read_json, run_id
from mcap.reader import make_reader

from rollout.runlog import read_run, segments


def _counts(path: Path) -> dict[str, int]:
    """Messages per topic over every file of the log whose first file is ``path``."""
    counts: dict[str, int] = {}
    for p in segments(path):
        with open(p, "rb") as f:
            for _s, channel, _m in make_reader(f).iter_messages():
                counts[channel.topic] = counts.get(channel.topic, 0) + 1
    return counts


def _rows(out: Path) -> int:
    with open(out / "timeseries.csv") as f:
        return sum(1 for _ in csv.reader(f)) - 1


def test_an_in_process_log_holds_one_message_per_tick_and_one_state_per_row(built: None, tmp_path: Path) -> None:
    scenario = ROOT / "configs" / "scenarios" / "weick_tricycle.toml"
    subprocess.run([str(TARGET / "release" / "rollout"), "simulate", str(scenario), "--out", str(tmp_path)],
                   check=True, capture_output=True)
    ticks = read_json(tmp_path / "summary.json")["ticks"]
    counts = _counts(tmp_path / "run.mcap")
    assert counts["/inputs"] == ticks
    assert counts["/pilot/command"] == ticks and counts["/gust/wind"] == ticks
    assert counts["/plant/state"] == counts["/plant/pose"] == _rows(tmp_path)
    run = read_run(tmp_path)
    assert len(run["/inputs"]) == ticks
    assert list(run["/inputs"]["tick"]) == list(range(ticks))
    assert run["metadata"]["scenario"]["text"] == scenario.read_text()
    assert run["metadata"]["rollout"]["mode"] == "in-process"
    # The state rows carry the CSV's values: the first row's lateral offset, to the bit.
    with open(tmp_path / "timeseries.csv") as f:
        first = next(csv.DictReader(f))
    assert float(first["y_ft"]) == run["/plant/state"]["y_ft"].iloc[0]


def test_a_lockstep_log_in_files_of_one_second_counts_every_tick(built: None, tmp_path: Path) -> None:
    out = tmp_path / "run"
    finish(launch("sgs_1_34_centerline", out, run_id("ml"), "--mode", "lockstep", "--duration-s", "3",
                  "--set", "run_log_segment_s=1"),
           timeout_s=120)
    ticks = read_json(out / "summary.json")["ticks"]
    assert [p.name for p in segments(out)] == ["run.mcap", "run-1.mcap", "run-2.mcap"]
    # Each file holds the inputs of its second, and each opens alone.
    for n, p in enumerate(segments(out)):
        with open(p, "rb") as f:
            ticks_here = [json.loads(m.data)["tick"] for _s, c, m in make_reader(f).iter_messages()
                          if c.topic == "/inputs"]
        assert ticks_here == list(range(1000 * n, 1000 * (n + 1)))
    assert list(read_run(out)["/inputs"]["tick"]) == list(range(ticks))
    counts = _counts(out / "run.mcap")
    assert counts["/inputs"] == ticks == 3000
    assert counts["/pilot/command"] == ticks and counts["/gust/wind"] == ticks
    assert counts["/run/end"] == 1
