#!/usr/bin/env python3
"""The Rust pilot law (``pilot_model/src/laws.rs``) in plain Python floats, flown as a rollout
pilot process: ``scripts/launch.sh SCENARIO --pilot examples/python/centerline_pilot.py``.

The gains come from the scenario's pilot file (with ``--set pilot.KEY=VALUE``); the limits,
main-gear position and brake layout from its aircraft file (with the scenario's
``aircraft_set`` and ``--set aircraft.KEY=VALUE``), both as the Rust loader reads them
(``Scenario.pilot``, ``Scenario.context``). Every expression keeps the Rust order of
operations, so a lockstep run matches the Rust pilot to the bit.
"""

from __future__ import annotations

import math
import sys
from dataclasses import dataclass
from typing import Any

from rollout_pilot import Controls, PeerArgs, PlantState, Scenario, run_pilot
from rollout_pilot.config import ControlLimits, PilotContext, value

RUDDER_SATURATION_FRACTION = 0.98
"""Fraction of the rudder limit at which the rudder counts as at its stop (plant::controls)."""


def clamp(v: float, lo: float, hi: float) -> float:
    """``v.clamp(lo, hi)`` as Rust's ``f64::clamp`` (for finite ``v``)."""
    if v < lo:
        return lo
    if v > hi:
        return hi
    return v


@dataclass(frozen=True)
class Limits:
    """The aircraft's symmetric control limits, rad (``ControlLimits``), with the clamp."""

    rudder_max_rad: float
    aileron_max_rad: float
    elevator_max_rad: float
    nose_steer_max_rad: float

    @classmethod
    def of(cls, limits: ControlLimits) -> "Limits":
        """The limits the Rust loader worked out (``Scenario.context.limits``)."""
        return cls(limits.rudder_max_rad, limits.aileron_max_rad, limits.elevator_max_rad,
                   limits.nose_steer_max_rad)

    def rudder_saturated(self, rudder_rad: float) -> bool:
        """Whether the rudder is at its stop (within the saturation fraction)."""
        return self.rudder_max_rad > 0.0 and abs(rudder_rad) >= RUDDER_SATURATION_FRACTION * self.rudder_max_rad

    def clamp(self, c: Controls) -> Controls:
        """``c`` with every field inside its limit; brakes to 0..1; the lock unchanged."""
        def sym(m: float) -> tuple[float, float]:
            return -abs(m), abs(m)
        return Controls(
            rudder_rad=clamp(c.rudder_rad, *sym(self.rudder_max_rad)),
            aileron_rad=clamp(c.aileron_rad, *sym(self.aileron_max_rad)),
            elevator_rad=clamp(c.elevator_rad, *sym(self.elevator_max_rad)),
            nose_steer_rad=clamp(c.nose_steer_rad, *sym(self.nose_steer_max_rad)),
            brake_left=clamp(c.brake_left, 0.0, 1.0),
            brake_right=clamp(c.brake_right, 0.0, 1.0),
            tail_wheel_locked=c.tail_wheel_locked,
        )


class CenterlinePilot:
    """``pilot_model::Pilot``: the elevator (with integral and anti-windup), aileron and rudder
    loops, bank into swerve, the (U_ref/U)^2 schedule, symmetric and differential brakes and
    the tail-wheel lock, clamped to the aircraft's limits."""

    def __init__(self, pilot: dict[str, Any], ctx: PilotContext, dt_s: float) -> None:
        # The Rust loader has checked every key and type of the pilot file.
        def f(key: str) -> float:
            return float(value(pilot, key))

        def b(key: str) -> bool:
            return bool(value(pilot, key))

        self.ctx = ctx
        self.limits = Limits.of(ctx.limits)
        self.dt_s = dt_s
        self.pitch_target_deg, self.el_kp, self.el_kd, self.el_ki = (
            f("elevator.pitch_target_deg"), f("elevator.kp_rad_per_rad"),
            f("elevator.kd_rad_per_rps"), f("elevator.ki_rad_per_rad_s"))
        self.bank_target_deg, self.ail_kp, self.ail_kd = (
            f("aileron.bank_target_deg"), f("aileron.kp_rad_per_rad"), f("aileron.kd_rad_per_rps"))
        self.centerline = b("rudder.centerline")
        self.locked_deg = f("rudder.locked_deg")
        self.k_offset, self.k_heading, self.k_yaw_rate = (
            f("rudder.k_offset_rad_per_ft"), f("rudder.k_heading_rad_per_rad"),
            f("rudder.k_yaw_rate_rad_per_rps"))
        self.swerve_enabled = b("swerve.enabled")
        self.bank_limit_deg, self.heading_trigger_deg, self.k_bank = (
            f("swerve.bank_limit_deg"), f("swerve.heading_trigger_deg"), f("swerve.k_bank_rad_per_rad"))
        self.reference_speed_fps, self.max_factor = (
            f("schedule.reference_speed_fps"), f("schedule.max_factor"))
        self.brake = f("brake")
        self.tail_wheel_locked = b("tail_wheel_locked")
        self.diff_k, self.diff_max = f("differential_brake.k_per_rad"), f("differential_brake.max")
        self.pitch_integral_rad_s = 0.0
        self.swerve_active = False
        self.last: PlantState | None = None

    def brakes(self, rudder_demand_rad: float) -> tuple[float, float]:
        """``(left, right)``: the symmetric brake, plus past the rudder stop (centerline loop,
        split brakes) the side the demand yaws toward (positive rudder yaws left)."""
        excess = abs(rudder_demand_rad) - abs(self.limits.rudder_max_rad)
        if not (self.centerline and self.ctx.split_brakes and excess > 0.0):
            return self.brake, self.brake
        extra = min(self.diff_k * excess, self.diff_max)
        if rudder_demand_rad > 0.0:
            return self.brake + extra, self.brake
        return self.brake, self.brake + extra

    def __call__(self, s: PlantState) -> Controls:
        """The controls answering one state. As ``Pilot::command``, the law runs once per
        plant tick: through the ticks skipped since the last answer on that state, held."""
        if self.last is not None:
            for _ in range(self.last.tick + 1, s.tick):
                self.tick_once(self.last)
        self.last = type(s).from_buffer_copy(s)
        return self.tick_once(s)

    def tick_once(self, s: PlantState) -> Controls:
        """One tick of the law on state ``s``."""
        lim = self.limits
        u = max(s.airspeed_fps, 1.0)
        ratio = self.reference_speed_fps / u
        factor = clamp(ratio * ratio, 1.0, self.max_factor)

        e = self.k_offset * s.y_ft + self.k_heading * s.heading_rad + self.k_yaw_rate * s.r_rps
        rudder = e if self.centerline else math.radians(self.locked_deg)
        saturated = lim.rudder_saturated(rudder)
        brake_left, brake_right = self.brakes(rudder)

        if self.swerve_enabled and saturated and abs(s.heading_rad) >= math.radians(self.heading_trigger_deg):
            self.swerve_active = True
        if self.swerve_active:
            sign = 1.0 if self.ctx.main_xn_ft > 0.0 else -1.0
            bl = math.radians(self.bank_limit_deg)
            bank_cmd = clamp(sign * self.k_bank * e, -bl, bl)
        else:
            bank_cmd = math.radians(self.bank_target_deg)

        aileron = -factor * (self.ail_kp * (s.bank_rad - bank_cmd) + self.ail_kd * s.p_rps)
        pitch_err = s.pitch_rad - math.radians(self.pitch_target_deg)
        unsat = factor * (self.el_kp * pitch_err + self.el_kd * s.q_rps) + self.el_ki * self.pitch_integral_rad_s
        if abs(unsat) < lim.elevator_max_rad:
            self.pitch_integral_rad_s += pitch_err * self.dt_s
        return lim.clamp(Controls(
            rudder_rad=rudder,
            aileron_rad=aileron,
            elevator_rad=unsat,
            nose_steer_rad=0.0,
            brake_left=brake_left,
            brake_right=brake_right,
            tail_wheel_locked=self.tail_wheel_locked,
        ))


def make_law(sc: Scenario, args: PeerArgs) -> CenterlinePilot:
    """The pilot of the scenario's pilot file flying its aircraft."""
    return CenterlinePilot(sc.pilot, sc.context, sc.dt_s)


if __name__ == "__main__":
    sys.exit(run_pilot(make_law))
