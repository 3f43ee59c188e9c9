"""``rollout.Sim`` and ``rollout-jsbsim validate`` (issue 23, item 3).

* ``rollout.Sim`` driven with a scenario's own inputs (the controls and wind ``simulate``
  recorded) reproduces ``simulate`` bit for bit: an independent path through the same plant.
* ``validate`` writes compare.csv (the named columns), compare.svg/png and a metrics.json whose
  static gear loads sum to the weight within 1 % in both simulators (a physical invariant).
* c172x, brake step, with ``tire_model = "jsbsim"``: the issue's targets that it meets are held
  here (docs/validation.md has every figure, met or missed, and why)."""

from __future__ import annotations

import csv
import json
import shutil
import subprocess
import sys
from pathlib import Path
from typing import Any

import pytest

import rollout

ROOT = Path(__file__).resolve().parents[2]
SCENARIO = ROOT / "configs" / "scenarios" / "sgs_1_34_centerline.toml"
TOOL = shutil.which("rollout-jsbsim") or str(Path(sys.executable).parent / "rollout-jsbsim")

# The scenario's pilot held open loop (every gain 0, a constant brake): its commands are 0 or a
# brake fraction, exactly representable in the degrees the Python edge takes; the wind doublet
# (ft/s) and the brakes are the inputs.
OPEN_LOOP = {
    "pilot.rudder.centerline": False, "pilot.elevator.kp_rad_per_rad": 0.0,
    "pilot.elevator.kd_rad_per_rps": 0.0, "pilot.elevator.ki_rad_per_rad_s": 0.0,
    "pilot.aileron.kp_rad_per_rad": 0.0, "pilot.aileron.kd_rad_per_rps": 0.0, "pilot.brake": 0.25,
}
FINISHED = 8
"""bridge::messages::state_flags::FINISHED."""


def replay(overrides: dict[str, Any], duration_s: float) -> tuple[rollout.Run, rollout.Run, rollout.Sim, list[dict[str, float]]]:
    """``simulate`` for ``duration_s`` (the reference) and one tick longer (the recorded inputs
    of every step of the reference), and a Sim driven with those inputs; the Sim's states."""
    ov = {**overrides, "output_every_steps": 1}
    ref = rollout.simulate(SCENARIO, {**ov, "duration_s": duration_s})
    longer = rollout.simulate(SCENARIO, {**ov, "duration_s": duration_s + 0.001})
    ts = longer.timeseries
    sim = rollout.Sim(SCENARIO, {**ov, "duration_s": duration_s})
    states = []
    n = len(ts["tick"])
    for k in range(n):
        states.append(sim.state())
        if k + 1 < n:
            # The state of tick k+1 carries the controls and wind of the step k -> k+1.
            sim.apply_controls(rudder_deg=float(ts["rudder_deg"][k + 1]), aileron_deg=float(ts["aileron_deg"][k + 1]),
                               elevator_deg=float(ts["elevator_deg"][k + 1]),
                               nose_steer_deg=float(ts["nose_steer_deg"][k + 1]),
                               brake_left=float(ts["brake_left"][k + 1]), brake_right=float(ts["brake_right"][k + 1]))
            sim.apply_wind(wind_y_fps=float(ts["wind_y_fps"][k + 1]))
            sim.advance()
    return ref, longer, sim, states


def test_sim_driven_with_the_scenarios_inputs_equals_simulate_bit_for_bit() -> None:
    ref, longer, sim, states = replay(OPEN_LOOP, 3.0)
    ts = longer.timeseries
    assert sim.tick == 3000 and sim.done and len(states) == 3001
    for k, st in enumerate(states):
        for c in ts:
            want = float(ts[c][k])
            got = st[c]
            if c == "flags" and k == len(states) - 1:
                # The Sim's run is over at its last tick (FINISHED); the longer run's is not.
                got = float(int(got) & ~FINISHED)
            assert got == want, f"tick {k} column {c}: Sim {got!r}, simulate {want!r}"
    assert sim.summary() == ref.summary
    assert ref.summary["peak_lateral_offset_ft"] != 0.0, "the doublet moves the aircraft"


def test_sim_driven_by_the_closed_loop_pilot_equals_simulate_to_rounding() -> None:
    """The closed-loop pilot's commands are arbitrary radians; through the recorded degrees they
    come back within an ulp or two, so agreement is to 1e-9 rather than bit for bit."""
    ref, longer, sim, states = replay({}, 2.0)
    ts = longer.timeseries
    for k, st in enumerate(states):
        for c in ("y_ft", "heading_deg", "yaw_rate_dps", "ground_speed_fps", "w0_fz_lbf"):
            assert abs(st[c] - float(ts[c][k])) <= 1e-9 * max(1.0, abs(float(ts[c][k]))), (k, c)
    assert sim.summary()["ticks"] == ref.summary["ticks"]


def test_sim_refuses_non_finite_input_and_reports_clamps() -> None:
    sim = rollout.Sim(SCENARIO)
    with pytest.raises(rollout.RolloutError, match="rudder_rad"):
        sim.apply_controls(rudder_deg=float("nan"))
    assert sim.state()["rejected_commands"] == 1.0
    assert sim.apply_controls(rudder_deg=90.0) == ["rudder_deg"]
    with pytest.raises(rollout.RolloutError, match="not finite"):
        sim.apply_wind(wind_y_fps=float("inf"))


jsbsim = pytest.importorskip("jsbsim")

CSV_COLUMNS = ["time_s"] + [f"{s}_{c}" for c in ("heading_deg", "yaw_rate_dps", "lateral_offset_ft", "ground_speed_fps")
                            for s in ("jsbsim", "rollout")]


@pytest.fixture(scope="module")
def c172x_brake(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, dict[str, Any]]:
    """c172x imported on the fly and braked at 0.5 from 30 kt for 10 s."""
    out = tmp_path_factory.mktemp("c172x_brake")
    p = subprocess.run([TOOL, "validate", "c172x", "--maneuver", "brake", "--speed-kt", "30", "--size", "0.5",
                        "--out", str(out)], capture_output=True, text=True, timeout=600)
    assert p.returncode == 0, p.stderr[-3000:]
    return out, json.loads((out / "metrics.json").read_text())


def test_validate_writes_the_files_with_the_columns_and_the_loads_sum_to_the_weight(
        c172x_brake: tuple[Path, dict[str, Any]]) -> None:
    out, m = c172x_brake
    for name in ("compare.csv", "compare.svg", "compare.png", "metrics.json", "c172x.toml"):
        assert (out / name).stat().st_size > 0, name
    with open(out / "compare.csv") as fh:
        rows = list(csv.DictReader(fh))
    cols = list(rows[0])
    assert cols[:1] + sorted(cols[1:9]) == CSV_COLUMNS[:1] + sorted(CSV_COLUMNS[1:])
    n_gear = len(m["gear_match"])
    for k in range(n_gear):
        assert f"jsbsim_fz_{k}_lbf" in cols and f"rollout_fz_{k}_lbf" in cols
    assert len(rows) == 10001 and float(rows[-1]["time_s"]) == pytest.approx(10.0)
    s = m["static_gear_loads"]
    assert abs(s["jsbsim_sum_rel_to_weight"]) <= 0.01, s
    assert abs(s["rollout_sum_rel_to_weight"]) <= 0.01, s
    assert m["rollout_tire_model"] == "jsbsim"
    assert m["jsbsim_version"] == jsbsim.__version__
    for c in ("heading_deg", "yaw_rate_dps", "lateral_offset_ft", "ground_speed_fps"):
        assert {"peak_difference_rel_to_jsbsim_peak", "sign_agreement_at_peak"} <= set(m["channels"][c])


def test_validate_refuses_bad_input_with_exit_2(tmp_path: Path) -> None:
    for args in (["--maneuver", "brake", "--speed-kt", "30", "--size", "1.5"],
                 ["--maneuver", "brake", "--speed-kt", "-3", "--size", "0.5"],
                 ["--maneuver", "spin", "--speed-kt", "30", "--size", "1"]):
        p = subprocess.run([TOOL, "validate", "c172x", *args, "--out", str(tmp_path)], capture_output=True, text=True,
                           timeout=300)
        assert p.returncode == 2, (args, p.stderr)
        assert "Traceback" not in p.stderr and "rollout-jsbsim" in p.stderr or "usage" in p.stderr


def test_c172x_brake_meets_the_load_and_deceleration_targets(c172x_brake: tuple[Path, dict[str, Any]]) -> None:
    _, m = c172x_brake
    assert m["targets"]["static_gear_loads_within_1pct"], m["static_gear_loads"]
    assert m["targets"]["deceleration_within_3pct"], m["deceleration"]


def test_737_rudder_step_meets_every_target(tmp_path: Path) -> None:
    """737, a 10 deg rudder step at 60 kt, tire_model = "jsbsim": static loads within 1 %,
    deceleration within 3 %, heading and lateral offset within 5 % of JSBSim's peak over 10 s
    (measured 0.27 %, 0.5 %, 0.3 %, 0.2 %: docs/validation.md)."""
    p = subprocess.run([TOOL, "validate", "737", "--maneuver", "rudder-step", "--speed-kt", "60", "--size", "10",
                        "--out", str(tmp_path)], capture_output=True, text=True, timeout=900)
    assert p.returncode == 0, p.stderr[-3000:]
    m = json.loads((tmp_path / "metrics.json").read_text())
    assert m["rollout_tire_model"] == "jsbsim"
    t = m["targets"]
    assert t["static_gear_loads_within_1pct"], m["static_gear_loads"]
    assert t["deceleration_within_3pct"], m["deceleration"]
    assert t["heading_within_5pct_of_jsbsim_peak"], m["channels"]["heading_deg"]
    assert t["lateral_offset_within_5pct_of_jsbsim_peak"], m["channels"]["lateral_offset_ft"]
    assert m["channels"]["heading_deg"]["sign_agreement_at_peak"]
