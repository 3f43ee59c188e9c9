"""rollout_pilot.load_scenario goes through the Rust loader: a ``--set`` key means in a Python
peer what it means in the Rust ones, and a bad file or override is refused with the message the
Rust loader (and so ``rollout simulate``) gives."""

from __future__ import annotations

import math
from pathlib import Path

import pytest

import rollout
from rollout_pilot import ConfigError, load_scenario

ROOT = Path(__file__).resolve().parents[2]
SCENARIOS = ROOT / "configs" / "scenarios"
SWERVE = SCENARIOS / "sgs_1_34_bank_into_swerve.toml"


def test_overrides_reach_the_scenario_the_pilot_file_and_the_aircraft() -> None:
    sc = load_scenario(SWERVE, [
        "dt_s=0.002", "duration_s=3", "processes.pilot=./my_pilot.py",
        "pilot.rudder.k_heading_rad_per_rad=3.5", "pilot=../pilots/centerline.toml",
        "aircraft.controls.rudder_max_deg=20", "aircraft.gear[0].xn_ft=0.25",
    ])
    assert sc.dt_s == 0.002 and sc.duration_s == 3.0
    assert sc.processes["pilot"] == "./my_pilot.py"
    assert sc.pilot_path == SCENARIOS / "../pilots/centerline.toml"
    assert sc.pilot["name"] and sc.pilot["rudder"]["k_heading_rad_per_rad"] == 3.5
    assert sc.context.limits.rudder_max_rad == pytest.approx(math.radians(20.0), rel=1e-15)
    assert sc.context.main_xn_ft == 0.25  # the one main wheel
    assert sc.context.split_brakes is False  # a single centerline brake
    assert sc.realtime["mode"] in ("off", "try", "require")


def test_the_scenarios_aircraft_set_comes_before_the_command_line() -> None:
    base = load_scenario(SWERVE, [])
    assert base.context.main_xn_ft == 0.49  # the scenario's aircraft_set moves the wheel ahead
    assert load_scenario(SWERVE, ["aircraft.gear[0].xn_ft=-0.3"]).context.main_xn_ft == -0.3


@pytest.mark.parametrize(("override", "words"), [
    ("wind.crosswind_fps=900", ["`wind.crosswind_fps`", "[-200, 200] ft/s"]),
    ("wind.crosswnd_fps=3", ["`crosswnd_fps`", "unknown key"]),
    ("aircraft.gear[7].xn_ft=1", ["`gear`", "index 7 is out of range"]),
    ("pilot.rudder.k_heding_rad_per_rad=1", ["k_heding_rad_per_rad"]),
    ("pilot.brake=2", ["`brake`"]),
    ("pilot=../pilots/none.toml", ["none.toml"]),
    ("duration_s", ["KEY=VALUE"]),
])
def test_a_bad_override_raises_the_rust_loaders_message(override: str, words: list[str]) -> None:
    with pytest.raises(ConfigError) as e:
        load_scenario(SWERVE, [override])
    msg = str(e.value)
    for w in words:
        assert w in msg, msg
    # The same message as the Rust run of the same scenario and override.
    with pytest.raises(rollout.RolloutError) as r:
        rollout.simulate(SWERVE, [override])
    assert str(r.value) == msg


def test_a_missing_scenario_names_the_file() -> None:
    with pytest.raises(ConfigError, match="no_such.toml"):
        load_scenario(SCENARIOS / "no_such.toml", [])
