"""The Python library ``rollout`` against the ``rollout`` command: the same runs give the same
summary and the same time series to the bit, the same linear model, the same refusals with the
same messages; and ``examples/python/dask_envelope.py`` on a two-worker ``LocalCluster`` writes
the ``envelope.csv``, ``envelope.json`` and ``summary.json`` of ``rollout envelope`` byte for byte,
an ``envelope.csv`` a generic CSV reader reads as the grid of its ``envelope.json``."""

from __future__ import annotations

import csv
import itertools
import json
import pickle
import subprocess
import sys
import threading
import time
from pathlib import Path

import numpy as np
import pytest

import rollout
from conftest import ROOT, TARGET, read_json

ROLLOUT = TARGET / "release" / "rollout"
SCENARIOS = ROOT / "configs" / "scenarios"
SGS = ROOT / "configs" / "aircraft" / "sgs_1_34.toml"

# Two scenarios with overrides of the scenario, its aircraft, its pilot and its wind.
RUNS = [
    ("sgs_1_34_doublet", {"duration_s": 6.0, "wind.doublet_fps": 4.5, "aircraft.gear[0].xn_ft": 0.3}),
    ("sgs_1_34_bank_into_swerve", {"duration_s": 12, "wind.crosswind_fps": 18.5, "pilot.brake": 0.3,
                                   "runway.surface": "wet"}),
]


def cli(*args: str, check: bool = True) -> subprocess.CompletedProcess[str]:
    """Runs the ``rollout`` command."""
    return subprocess.run([str(ROLLOUT), *args], cwd=ROOT, capture_output=True, text=True, check=check)


def sets(overrides: dict[str, object]) -> list[str]:
    """``--set KEY=VALUE`` arguments of the same overrides, written out by hand."""
    out = []
    for k, v in overrides.items():
        out += ["--set", f"{k}={v}"]
    return out


@pytest.mark.parametrize(("scenario", "overrides"), RUNS, ids=[r[0] for r in RUNS])
def test_simulate_equals_the_command(built: None, tmp_path: Path, scenario: str, overrides: dict[str, object]) -> None:
    path = SCENARIOS / f"{scenario}.toml"
    cli("simulate", str(path), *sets(overrides), "--out", str(tmp_path))
    run = rollout.simulate(path, overrides)
    assert run.summary == read_json(tmp_path / "summary.json")
    assert run.summary["ticks"] == round(float(overrides["duration_s"]) * 1000)
    with open(tmp_path / "timeseries.csv", newline="") as f:
        rows = list(csv.reader(f))
    header, body = rows[0], rows[1:]
    assert list(run.timeseries) == header
    for k, name in enumerate(header):
        col = run.timeseries[name]
        assert len(col) == len(body)
        want = np.array([float(r[k]) for r in body])
        assert np.array_equal(col, want), f"column {name} differs"
    assert run.timeseries["command_tick"][0] == -1 and run.timeseries["tick"].dtype == np.int64
    frame = run.to_pandas()
    assert list(frame.columns) == header and len(frame) == len(body)


def test_overrides_as_strings_equal_overrides_as_a_dict() -> None:
    path = SCENARIOS / "sgs_1_34_doublet.toml"
    a = rollout.simulate(path, {"duration_s": 2, "wind.crosswind_fps": -3.25})
    b = rollout.simulate(path, ["duration_s=2", "wind.crosswind_fps=-3.25"])
    assert a.summary == b.summary
    assert all(np.array_equal(a.timeseries[k], b.timeseries[k]) for k in a.timeseries)


@pytest.mark.parametrize(("override", "key", "words"), [
    ("wind.crosswind_fps=900", "wind.crosswind_fps", "[-200, 200] ft/s"),
    ("wind.crosswnd_fps=3", "crosswnd_fps", "unknown key"),
    ("aircraft.gear[7].xn_ft=1", "gear", "index 7 is out of range"),
])
def test_a_bad_override_raises_the_commands_message(built: None, tmp_path: Path, override: str, key: str,
                                                    words: str) -> None:
    path = SCENARIOS / "sgs_1_34_doublet.toml"
    with pytest.raises(rollout.RolloutError) as e:
        rollout.simulate(path, [override])
    msg = str(e.value)
    assert isinstance(e.value, ValueError)
    # A worker's exception reaches a Dask client pickled.
    back = pickle.loads(pickle.dumps(e.value))
    assert type(back) is rollout.RolloutError and str(back) == msg
    assert f"`{key}`" in msg and words in msg, msg
    p = cli("simulate", str(path), "--set", override, "--out", str(tmp_path), check=False)
    assert p.returncode == 2
    assert p.stderr.strip() == f"rollout: error: {msg}"


def test_roots_and_sweeps_equal_the_command(built: None) -> None:
    for xn, load in ((None, "main-only"), (0.4, "balanced")):
        args = ["roots", "--aircraft", str(SGS), "--speed-fps", "55", "--load", load, "--json"]
        if xn is not None:
            args += ["--xn-main-ft", str(xn)]
        assert rollout.roots(SGS, 55.0, xn_main_ft=xn, load=load) == json.loads(cli(*args).stdout)
    text = cli("sweep", "xn", "--aircraft", str(SGS), "--speed-fps", "60", "--from", "-1", "--to", "1",
               "--step", "0.25", "--csv").stdout
    table = list(csv.DictReader(text.splitlines()))
    s = rollout.sweep_xn(SGS, 60.0, np.arange(-1.0, 1.0001, 0.25))
    assert len(table) == len(s["xn_main_ft"]) == 9
    for name in table[0]:
        want = [r[name] == "true" for r in table] if name == "stable" else [float(r[name]) for r in table]
        assert np.array_equal(s[name], np.array(want)), name
    assert (s["error"] == "").all()
    # A speed sweep through zero: no model at 0 ft/s, NaN and the reason in place.
    v = rollout.sweep_speed(SGS, [0.0, 30.0, 60.0], xn_main_ft=0.2)
    assert np.isnan(v["root1_re"][0]) and v["error"][0] and not v["stable"][0]
    assert v["speed_fps"][2] == 60.0 and v["xn_main_ft"][2] == 0.2
    with pytest.raises(rollout.RolloutError, match="load"):
        rollout.roots(SGS, 55.0, load="sideways")


def test_threads_running_at_once_give_the_runs_of_one_thread() -> None:
    path = SCENARIOS / "sgs_1_34_bank_into_swerve.toml"
    xns = [0.1, 0.3, 0.5, 0.7]
    alone = [rollout.envelope_case(path, {"duration_s": 10, "aircraft.gear[0].xn_ft": x}) for x in xns]
    together: list[dict[str, object] | None] = [None] * len(xns)

    def work(i: int) -> None:
        together[i] = rollout.envelope_case(path, {"duration_s": 10, "aircraft.gear[0].xn_ft": xns[i]})

    threads = [threading.Thread(target=work, args=(i,)) for i in range(len(xns))]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert together == alone
    # The swept XN changes the outcome: the comparison is not of four equal runs.
    assert len({c["peak_lateral_offset_ft"] for c in alone}) == len(xns)


def envelope_args(out: Path, *extra: str) -> list[str]:
    return ["configs/scenarios/sgs_1_34_bank_into_swerve.toml", "--vary", "aircraft.gear[0].xn_ft=0.1:0.9:0.4",
            "--vary", "wind.crosswind_fps=10:40:10", "--set", "duration_s=15", *extra, "--out", str(out)]


def check_csv_against_sidecar(out: Path) -> None:
    """``out/envelope.csv`` read by generic CSV readers (the csv module, pandas) is the grid of
    the ``envelope.json`` beside it: its varied keys first, then the outcome columns, one row per
    case with the case's key values, first key slowest."""
    import pandas as pd

    side = read_json(out / "envelope.json")
    assert (side["shard_index"], side["shard_count"]) == (0, 1)
    grid = side["grid"]
    keys = [v["key"] for v in grid["vary"]]
    with open(out / "envelope.csv", newline="") as f:
        records = list(csv.reader(f))
    columns, body = records[0], records[1:]
    tail = (["runs", "left_runway_count", "p_left_runway", "p_low", "p_high", "ground_loop_count"]
            if grid["monte_carlo"] else
            ["left_runway", "left_runway_time_s", "peak_lateral_offset_ft", "peak_heading_deg",
             "rudder_saturation_time_s", "ground_loop"])
    assert columns == keys + tail
    assert all(len(r) == len(columns) for r in body)
    cases = [list(c) for c in itertools.product(*(v["values"] for v in grid["vary"]))]
    assert len(cases) == grid["cases"] == len(body)
    assert [[float(x) for x in r[:len(keys)]] for r in body] == cases
    frame = pd.read_csv(out / "envelope.csv")
    assert list(frame.columns) == columns and len(frame) == grid["cases"]
    assert frame[keys].to_numpy().tolist() == cases


@pytest.mark.parametrize("extra", [[], ["--set", "wind.turbulence_model=gauss_markov", "--set",
                                        "wind.turbulence_sigma_fps=2", "--set", "wind.turbulence_time_constant_s=0.5",
                                        "--monte-carlo", "2", "--seed", "7"]], ids=["grid", "monte-carlo"])
def test_the_dask_example_writes_what_rollout_envelope_writes(built: None, tmp_path: Path, extra: list[str]) -> None:
    cli("envelope", *envelope_args(tmp_path / "cli", *extra))
    p = subprocess.run([sys.executable, str(ROOT / "examples" / "python" / "dask_envelope.py"),
                        *envelope_args(tmp_path / "dask", *extra), "--workers", "2", "--chunk", "2"],
                       cwd=ROOT, capture_output=True, text=True, timeout=300)
    assert p.returncode == 0, p.stderr
    assert "12 cases" in p.stderr and "on 2 workers" in p.stderr, p.stderr
    for name in ("envelope.csv", "envelope.json", "summary.json"):
        assert (tmp_path / "dask" / name).read_bytes() == (tmp_path / "cli" / name).read_bytes(), name
    check_csv_against_sidecar(tmp_path / "cli")
    rows = (tmp_path / "cli" / "envelope.csv").read_text().splitlines()
    assert len(rows) == 1 + 12
    if not extra:
        # Both outcomes occur on this grid, so the comparison covers leaving and staying.
        left = {r.split(",")[2] for r in rows[1:]}
        assert left == {"0", "1"}, rows
        # One row of the grid, as envelope_case gives it.
        case = rollout.envelope_case(ROOT / "configs/scenarios/sgs_1_34_bank_into_swerve.toml",
                                     ["duration_s=15", "aircraft.gear[0].xn_ft=0.1", "wind.crosswind_fps=10"])
        first = rows[1].split(",")
        assert [float(first[0]), float(first[1])] == [0.1, 10.0]
        opt = lambda x: None if x == "" else float(x)  # noqa: E731
        assert (first[2] == "1", opt(first[3]), float(first[4]), float(first[5]), opt(first[6]), first[7] == "1") == (
            case["left_runway"], case["left_runway_time_s"], case["peak_lateral_offset_ft"], case["peak_heading_deg"],
            case["rudder_saturation_time_s"], case["ground_loop"])


def test_a_bad_grid_is_refused_as_the_command_refuses_it(tmp_path: Path) -> None:
    with pytest.raises(rollout.RolloutError, match="varied twice"):
        rollout.Grid(SCENARIOS / "sgs_1_34_doublet.toml", ["duration_s=1:2:1", "duration_s=1:3:1"])
    p = subprocess.run([sys.executable, str(ROOT / "examples" / "python" / "dask_envelope.py"),
                        str(SCENARIOS / "sgs_1_34_doublet.toml"), "--vary", "wind.crosswind_fps=0:900:450",
                        "--out", str(tmp_path), "--workers", "1"], cwd=ROOT, capture_output=True, text=True,
                       timeout=120)
    assert p.returncode == 2 and "wind.crosswind_fps" in p.stderr and "[-200, 200]" in p.stderr, p.stderr


def test_the_gil_is_released_while_a_run_runs() -> None:
    """Another Python thread runs while ``simulate`` runs: with the GIL held through the call, no
    tick of the main thread could fall strictly inside it (every timestamp is taken holding the
    GIL), whatever the machine's load."""
    path = SCENARIOS / "sgs_1_34_bank_into_swerve.toml"
    span: list[float] = []

    def work() -> None:
        span.append(time.perf_counter())
        rollout.simulate(path, {"duration_s": 45})
        span.append(time.perf_counter())

    t = threading.Thread(target=work)
    ticks = []
    t.start()
    while t.is_alive():
        ticks.append(time.perf_counter())
        time.sleep(0.001)
    t.join()
    inside = [x for x in ticks if span[0] < x < span[1]]
    assert len(inside) >= 5, f"{len(inside)} main-thread ticks during a {span[1] - span[0]:.3f} s run"
