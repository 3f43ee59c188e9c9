#!/usr/bin/env python3
"""A complete minimal pilot: "Write a pilot in 10 minutes: Python" in docs/wire.md.

Rudder against the heading and the yaw rate (positive rudder yaws the nose left, so positive
gains turn the nose back), everything else neutral. Run it by path:
``scripts/launch.sh configs/scenarios/sgs_1_34_doublet.toml --mode lockstep --pilot
examples/python/minimal_pilot.py`` with the venv that has ``pip install ./python`` first on PATH.
"""

import sys

from rollout_pilot import Controls, Law, PeerArgs, PlantState, Scenario, run_pilot

K_HEADING = 2.0  # rudder rad per rad of heading (nose right)
K_YAW_RATE_S = 0.5  # rudder rad per rad/s of yaw rate


def make_law(scenario: Scenario, args: PeerArgs) -> Law:
    """The law for this run; the scenario's files are in ``scenario`` if the law needs them."""

    def law(s: PlantState) -> Controls:
        return Controls(
            rudder_rad=K_HEADING * s.heading_rad + K_YAW_RATE_S * s.r_rps,
            aileron_rad=0.0,
            elevator_rad=0.0,
            nose_steer_rad=0.0,
            brake_left=0.0,
            brake_right=0.0,
            tail_wheel_locked=False,
        )

    return law


if __name__ == "__main__":
    sys.exit(run_pilot(make_law))
