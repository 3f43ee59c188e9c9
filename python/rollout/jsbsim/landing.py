"""``rollout-jsbsim validate NAME --maneuver landing|landing-one-reverser``: the landing from the
first main-wheel contact to a set speed, in JSBSim and in rollout, flown by the same pilot.

Both start at touchdown: the main wheels at first contact (strut extended), sinking at
``--sink-fps``, crabbed ``--crab-deg`` (heading minus track, track along the centerline), at
``--pitch-deg`` and wings level, at ``--speed-kt`` true airspeed in a steady crosswind of ``--size``
kt from the left (air moving toward +y), the engines running at idle. rollout flies the scenario
``[touchdown]`` (and ``[failures] reverser_inop`` for one reverser) through
:func:`rollout.simulate` with the pilot file written here: ``configs/pilots/locked.toml``'s laws
(wings held level, the elevator's pitch loop, the rudder closed on the centerline with that file's
gains from touchdown: de-crab) and a ``[landing]`` table:
spoilers armed, no autobrake, the nose lowered :data:`NOSE_DELAY_S` after the mains at
:data:`NOSE_RATE_DPS`, brakes at ``--brake`` from :data:`BRAKE_DELAY_S` after the nose wheel is
down, full reverse from nose-down, idle reverse below :data:`REVERSE_IDLE_KT`, and idle while
directional control is being lost (heading past :data:`REVERSE_LOSS_DEG` or the rudder at its
stop) until it is regained (within :data:`REVERSE_REGAIN_DEG`, off the stop). JSBSim is flown by :class:`MirrorPilot`,
the same laws in Python on JSBSim's state, and the plant's systems' logic mirrored on JSBSim's
(:class:`MirrorSystems`): the reverser has no travel time in JSBSim, so its angle is driven as
``acos(1 - 2 d)`` with ``d`` the plant's linear travel over the aircraft file's
``reverse_deploy_s`` (the thrust's cosine then moves as the plant's deployed fraction does), and
the power lever reaches JSBSim only once the reverser is at its stop (the plant's interlock);
the ground spoilers' command goes to 1 when both mains carry load with the power levers at idle
or a reverse lever up (the plant's auto-deploy), and JSBSim's own FCS moves them.

Metrics (``metrics.json``): the mean deceleration from touchdown to ``--end-speed-kt`` of ground
speed (each simulator over its own time to that speed), the peak heading and the peak lateral
offset over the same run, each against JSBSim's (targets 5 %, 10 %, 10 % of JSBSim's value).
"""

from __future__ import annotations

import csv
import json
import math
import tomllib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from .common import KT_TO_FPS, SCENARIO_TAIL
from .fcs import trace_fdm
from .fdm import Fdm, Rest

DT_S = 0.001
"""The step of both simulators, s."""

NOSE_DELAY_S = 1.0
"""``[landing] nose_lowering_delay_s``: the nose lowered this long after the mains' contact, s."""
NOSE_RATE_DPS = 2.0
"""``[landing] nose_lowering_rate_deg_per_s``."""
BRAKE_DELAY_S = 1.0
"""``[landing] brake_delay_s``: brakes this long after the nose wheel is down, s."""
REVERSE_IDLE_KT = 60.0
"""``[landing] reverse_idle_speed_fps`` (kt here): idle reverse below this ground speed."""
REVERSE_STOW_KT = 30.0
"""``[landing] reverse_stow_speed_fps`` (kt here): reverse levers down below this ground speed."""
REVERSE_LOSS_DEG = 5.0
"""``[landing] reverse_loss_heading_deg``: idle reverse past this heading (or the rudder at its stop)."""
REVERSE_REGAIN_DEG = 2.0
"""``[landing] reverse_regain_heading_deg``: full reverse again once back within it, off the stop."""
IDLE_LEVER = 0.05
"""plant::engine::IDLE_LEVER: a power lever at or below it counts as idle."""
RUDDER_SATURATION_FRACTION = 0.98
"""plant::controls::RUDDER_SATURATION_FRACTION: the rudder counts as at its stop past this share of it."""

TARGETS = {"deceleration": 0.05, "heading": 0.10, "lateral_offset": 0.10}
"""Issue 33 item 7's targets, as fractions of JSBSim's value."""


class LandingError(Exception):
    """A landing that cannot be flown as asked (exit status 2)."""


@dataclass
class Setup:
    """What the landing is flown at."""

    speed_kt: float
    crosswind_kt: float
    sink_fps: float
    crab_deg: float
    pitch_deg: float
    brake: float
    end_speed_kt: float
    duration_s: float
    failed_reverser: str | None


@dataclass
class Obs:
    """What the pilot reads each tick (the plant's observation, from either simulator)."""

    pitch_rad: float
    q_rps: float
    r_rps: float
    y_ft: float
    bank_rad: float
    p_rps: float
    heading_rad: float
    airspeed_fps: float
    ground_speed_fps: float
    mains_loaded: list[bool]
    nose_loaded: bool


@dataclass
class Out:
    """The pilot's controls of one tick (plant conventions: radians, positive trailing edge
    down / rolls right)."""

    elevator_rad: float
    aileron_rad: float
    rudder_rad: float
    brake: float
    reverse: list[bool]
    lever: list[float]
    spoilers_armed: bool


@dataclass
class MirrorPilot:
    """pilot_model's laws with a ``[landing]`` table: the rudder's centerline loop (from touchdown
    with de-crab, else from nose-down), no into-wind aileron, no differential
    braking, autobrake off, no operator model (the parts this landing pilot uses), run on
    an :class:`Obs` once per tick of ``dt_s``: the elevator's pitch loop on the nose-lowering
    target (``pilot_model::laws::nose_lowering_target_rad``) with the gain schedule, the aileron's
    wings-level loop, the symmetric brake from ``brake_delay_s`` after the nose is down, and the
    reverse technique's phases (waiting, full, idle, stowed) without the heading modulation."""

    cfg: dict[str, Any]
    elevator_max_rad: float
    aileron_max_rad: float
    rudder_max_rad: float
    engines: int
    reversers: list[bool]
    dt_s: float
    integral: float = 0.0
    tick: int = 0
    td_pitch: float | None = None
    mains_tick: int | None = None
    nose_tick: int | None = None
    phase: str = "waiting"

    def command(self, s: Obs) -> Out:
        """One tick of the laws."""
        c, ld = self.cfg, self.cfg["landing"]
        if self.td_pitch is None:
            self.td_pitch = s.pitch_rad
        if self.mains_tick is None and any(s.mains_loaded):
            self.mains_tick = self.tick
        if self.nose_tick is None and s.nose_loaded:
            self.nose_tick = self.tick
        nose_down = self.nose_tick is not None
        u = max(s.airspeed_fps, 1.0)
        sch = c["schedule"]
        factor = min(max((sch["reference_speed_fps"] / u) ** 2, 1.0), sch["max_factor"])
        # Brakes: the file's symmetric brake from brake_delay_s after the nose is down.
        brake = 0.0
        if self.nose_tick is not None and (self.tick - self.nose_tick) * self.dt_s >= ld["brake_delay_s"]:
            brake = float(c["brake"])
        # Rudder: closed on the centerline when the file says so (e > 0 asks for a yaw to the
        # left), from touchdown with de-crab, else from nose-down (held at locked_deg before).
        r = c["rudder"]
        if (nose_down or ld["decrab"]) and r["centerline"]:
            e = r["k_offset_rad_per_ft"] * s.y_ft + r["k_heading_rad_per_rad"] * s.heading_rad + r["k_yaw_rate_rad_per_rps"] * s.r_rps
        else:
            e = math.radians(r["locked_deg"])
        rudder = min(max(e, -self.rudder_max_rad), self.rudder_max_rad)
        a = c["aileron"]
        wings = -factor * (a["kp_rad_per_rad"] * (s.bank_rad - math.radians(a["bank_target_deg"]))
                           + a["kd_rad_per_rps"] * s.p_rps)
        aileron = min(max(wings, -self.aileron_max_rad), self.aileron_max_rad)
        el = c["elevator"]
        ground = math.radians(el["pitch_target_deg"])
        target = self.td_pitch
        if self.mains_tick is not None:
            t = (self.tick - self.mains_tick) * self.dt_s - ld["nose_lowering_delay_s"]
            if t > 0.0:
                d = ground - self.td_pitch
                moved = math.radians(ld["nose_lowering_rate_deg_per_s"]) * t
                target = ground if moved >= abs(d) else self.td_pitch + math.copysign(moved, d)
        err = s.pitch_rad - target
        unsat = factor * (el["kp_rad_per_rad"] * err + el["kd_rad_per_rps"] * s.q_rps) + el["ki_rad_per_rad_s"] * self.integral
        if abs(unsat) < self.elevator_max_rad:
            self.integral += err * self.dt_s
        elevator = min(max(unsat, -self.elevator_max_rad), self.elevator_max_rad)
        self.tick += 1
        # The reverse technique (pilot_model::laws::ReversePhase::next): full reverse after the
        # nose is down, idle reverse while directional control is being lost (heading past the
        # loss heading, or the rudder at its stop) until regained, idle below the idle speed,
        # levers down below the stow speed.
        v = s.ground_speed_fps
        saturated = self.rudder_max_rad > 0.0 and abs(rudder) >= RUDDER_SATURATION_FRACTION * self.rudder_max_rad
        h = abs(s.heading_rad)
        if ld["reverse"] == "none" or (self.phase == "waiting" and not nose_down):
            self.phase = "waiting"
        elif self.phase == "stowed" or v < ld["reverse_stow_speed_fps"]:
            self.phase = "stowed"
        elif self.phase == "idle" or ld["reverse"] == "idle" or v < ld["reverse_idle_speed_fps"]:
            self.phase = "idle"
        else:
            lost = saturated or h > math.radians(ld["reverse_loss_heading_deg"])
            regained = not saturated and h < math.radians(ld["reverse_regain_heading_deg"])
            if self.phase == "idle_for_control" and not regained:
                pass
            elif self.phase in ("waiting", "full") and lost:
                self.phase = "idle_for_control"
            else:
                self.phase = "full"
        up, lever = {"waiting": (False, 0.0), "full": (True, 1.0), "idle_for_control": (True, 0.0),
                     "idle": (True, 0.0), "stowed": (False, 0.0)}[self.phase]
        rev = [up and r for r in self.reversers]
        return Out(elevator, aileron, rudder, brake, rev, [lever if r else 0.0 for r in rev], bool(ld["spoilers_armed"]))


@dataclass
class MirrorSystems:
    """The plant's reverser travel and interlock and its spoilers' auto-deploy, on JSBSim."""

    deploy_s: list[float]
    inop: list[bool]
    pos: list[float] = field(default_factory=list)
    spoilers_deployed: bool = False

    def step(self, f: Fdm, o: Out, mains_on_ground: bool, dt_s: float) -> None:
        """Moves each reverser toward its lever (an inoperative one stays stowed), gives JSBSim
        the reverser angle and, with the reverser at its stop matching the lever, the power
        lever (idle otherwise); latches the spoilers' deployment."""
        if not self.pos:
            self.pos = [0.0] * len(self.deploy_s)
        for i, ds in enumerate(self.deploy_s):
            want = 1.0 if (o.reverse[i] and not self.inop[i]) else 0.0
            step = dt_s / ds
            self.pos[i] = min(self.pos[i] + step, 1.0) if want == 1.0 else max(self.pos[i] - step, 0.0)
            matched = self.pos[i] == want and (o.reverse[i] == (want == 1.0))
            f[f"propulsion/engine[{i}]/reverser-angle-rad"] = math.acos(1.0 - 2.0 * self.pos[i])
            f[f"fcs/throttle-cmd-norm[{i}]"] = o.lever[i] if matched else 0.0
        idle = all(x <= IDLE_LEVER for x in o.lever)
        if mains_on_ground and ((o.spoilers_armed and idle) or any(o.reverse)):
            self.spoilers_deployed = True
        f["fcs/spoiler-cmd-norm"] = 1.0 if self.spoilers_deployed else 0.0


PILOT_LANDING = """
# Written by rollout-jsbsim validate --maneuver landing: configs/pilots/locked.toml's laws
# (wings level, the pitch loop; the rudder closed on the centerline with locked.toml's gains from
# touchdown: de-crab) with the landing technique below; JSBSim is flown by the same laws
# (python/rollout/jsbsim/landing.py, MirrorPilot).
[landing]
spoilers_armed = true
autobrake = 0
brake_delay_s = {brake_delay}
nose_lowering_delay_s = {nose_delay}
nose_lowering_rate_deg_per_s = {nose_rate}
decrab = true
aileron_into_wind_rad_per_rad = 0.0
reverse = "full"
reverse_idle_speed_fps = {idle_fps!r}
reverse_stow_speed_fps = {stow_fps!r}
reverse_loss_heading_deg = {loss}
reverse_regain_heading_deg = {regain}
"""


def pilot_file(root: Path, out: Path, brake: float, ground_pitch_deg: float) -> Path:
    """The landing pilot: locked.toml with ``brake``, the pitch target at the ground attitude,
    the rudder closed on the centerline (from touchdown: de-crab) and the ``[landing]`` table."""
    text = (root / "configs" / "pilots" / "locked.toml").read_text()
    text = text.replace('name = "locked"', 'name = "locked_landing"', 1)
    lines = []
    for ln in text.splitlines():
        if ln.startswith("brake = "):
            ln = f"brake = {brake!r}"
        elif ln.startswith("centerline = "):
            ln = "centerline = true"
        elif ln.startswith("pitch_target_deg = "):
            ln = f"pitch_target_deg = {round(ground_pitch_deg, 4)!r}"
        lines.append(ln)
    text = "\n".join(lines) + "\n" + PILOT_LANDING.format(
        brake_delay=BRAKE_DELAY_S, nose_delay=NOSE_DELAY_S, nose_rate=NOSE_RATE_DPS,
        idle_fps=REVERSE_IDLE_KT * KT_TO_FPS, stow_fps=REVERSE_STOW_KT * KT_TO_FPS, loss=REVERSE_LOSS_DEG,
        regain=REVERSE_REGAIN_DEG)
    p = out / "pilot_landing.toml"
    p.write_text(text)
    return p


SCENARIO = """\
name = "validate_{name}_{maneuver}"
description = "rollout-jsbsim validate: {name}, {maneuver} at {speed_kt:g} kt in {xw:g} kt of crosswind (written by rollout-jsbsim)."
aircraft = {aircraft}
aircraft_set = []
pilot = {pilot}
dt_s = {dt}
duration_s = {duration}
output_every_steps = 1

[touchdown]
airspeed_fps = {airspeed_fps!r}
sink_fps = {sink_fps!r}
crab_deg = {crab_deg!r}
track_deg = 0.0
pitch_deg = {pitch_deg!r}
bank_deg = 0.0
y_ft = 0.0
x_ft = 0.0
{failures}
""" + SCENARIO_TAIL


def _mains_height_ft(gear: list[dict[str, Any]], pitch_rad: float) -> float:
    """The c.g.'s height that puts the lowest main-gear contact (strut extended) on the runway,
    wings level: the largest depth below the c.g. of a main unit, ``-sin(theta) xn + cos(theta) zn``."""
    return max(-math.sin(pitch_rad) * float(g["xn_ft"]) + math.cos(pitch_rad) * float(g["zn_ft"])
               for g in gear if g.get("role") == "main")


def _jsbsim_loads(f: Fdm) -> list[float]:
    """Each contact unit's normal load, lbf (the validation's :func:`rollout.jsbsim.validate._loads`)."""
    from .validate import _loads
    return _loads(f)


def fly_jsbsim(f: Fdm, rest: Rest, ac: dict[str, Any], units: list[tuple[int, int]], st: Setup,
               pilot_cfg: dict[str, Any]) -> list[dict[str, float]]:
    """The landing in JSBSim: the touchdown initial condition, then the mirror pilot and systems
    each step of :data:`DT_S` until the ground speed is below the end speed (or the duration)."""
    gear = ac["gear"]
    engines = ac.get("engines", [])
    if len(engines) != 2:
        raise LandingError(f"the rollout aircraft has {len(engines)} [[engines]]: the landing needs the two "
                           "imported from JSBSim (rollout-jsbsim import NAME --landing)")
    names = [str(e["name"]) for e in engines]
    inop = [st.failed_reverser == n for n in names]
    f.fdm.set_dt(DT_S)
    # The engines started and run down to idle at rest first: JSBSim starts a running engine
    # near full N2 (propulsion/set-running), and run_ic keeps a running engine at its throttle.
    for i in range(2):
        f[f"fcs/throttle-cmd-norm[{i}]"] = 0.0
        f[f"fcs/mixture-cmd-norm[{i}]"] = 1.0
        f[f"propulsion/engine[{i}]/reverser-angle-rad"] = 0.0
    f["propulsion/set-running"] = -1
    for b in ("left", "right", "center"):
        f[f"fcs/{b}-brake-cmd-norm"] = 1.0
    for _ in range(int(round(20.0 / DT_S))):
        f.run()
    th = math.radians(st.pitch_deg)
    psi = math.radians(st.crab_deg)
    wind = st.crosswind_kt * KT_TO_FPS
    v_air = st.speed_kt * KT_TO_FPS
    along = v_air ** 2 - wind ** 2 - st.sink_fps ** 2
    if along <= 0.0:
        raise LandingError(f"--speed-kt {st.speed_kt:g} cannot be flown along the runway in {st.crosswind_kt:g} kt of crosswind")
    vn = math.sqrt(along)
    f["ic/h-agl-ft"] = _mains_height_ft(gear, th)
    f["ic/theta-deg"] = st.pitch_deg
    f["ic/phi-deg"] = 0.0
    f["ic/psi-true-deg"] = st.crab_deg
    f["ic/vn-fps"], f["ic/ve-fps"], f["ic/vd-fps"] = vn, 0.0, st.sink_fps
    f["ic/p-rad_sec"] = f["ic/q-rad_sec"] = f["ic/r-rad_sec"] = 0.0
    # The commands the aerodynamics' surfaces trace to (rollout.jsbsim.fcs), and their angles.
    traced = trace_fdm(f)
    ch_el, ch_ai, ch_ru = traced.get("elevator"), traced.get("aileron"), traced.get("rudder")
    for k in dict.fromkeys(("fcs/rudder-cmd-norm", "fcs/steer-cmd-norm", "fcs/aileron-cmd-norm", "fcs/elevator-cmd-norm",
                            "fcs/left-brake-cmd-norm", "fcs/right-brake-cmd-norm", "fcs/center-brake-cmd-norm",
                            "fcs/spoiler-cmd-norm") + tuple(traced.commands())):
        f[k] = 0.0
    for i in range(2):
        f[f"fcs/throttle-cmd-norm[{i}]"] = 0.0
        f[f"fcs/mixture-cmd-norm[{i}]"] = 1.0
        f[f"propulsion/engine[{i}]/reverser-angle-rad"] = 0.0
    f.run_ic()
    # run_ic sets the atmosphere's wind from the IC's (none): the crosswind is set after it,
    # and the air-relative velocity follows from the first step on.
    f["atmosphere/wind-north-fps"] = 0.0
    f["atmosphere/wind-east-fps"] = wind
    f["atmosphere/wind-down-fps"] = 0.0
    if abs(f["velocities/vg-fps"] - math.hypot(vn, st.sink_fps)) > 0.5:
        raise LandingError(f"JSBSim's initial ground speed {f['velocities/vg-fps']:.2f} ft/s is not the "
                           f"{math.hypot(vn, st.sink_fps):.2f} asked")
    ctl = ac["controls"]
    pilot = MirrorPilot(pilot_cfg, math.radians(float(ctl["elevator_max_deg"])), math.radians(float(ctl["aileron_max_deg"])),
                        math.radians(float(ctl["rudder_max_deg"])), 2, [bool(e.get("reverser", False)) for e in engines], DT_S)
    systems = MirrorSystems([float(e["reverse_deploy_s"]) for e in engines], inop)
    main_j = [j for j, k in units if gear[k].get("role") == "main"]
    nose_j = [j for j, k in units if gear[k].get("role") == "nose"]
    el_range = math.radians(float(ctl["elevator_max_deg"]))
    ai_range = math.radians(float(ctl["aileron_max_deg"]))
    ru_range = math.radians(float(ctl["rudder_max_deg"]))
    # JSBSim's 737 FCS adds its yaw damper (fcs/yaw-damper-final, above Mach 0.1) to the pedals;
    # rollout's rudder is the pilot's alone: the pedal command takes the damper's last output
    # away, so JSBSim's rudder is the pilot's too (one step of lag, recorded as rudder_error_deg).
    damper = "fcs/yaw-damper-final" if f.has("fcs/yaw-damper-final") else None
    e0, n0 = f["position/from-start-neu-e-ft"], f["position/from-start-neu-n-ft"]
    rows: list[dict[str, float]] = []
    end_fps = st.end_speed_kt * KT_TO_FPS
    for tick in range(int(round(st.duration_s / DT_S)) + 1):
        loads = _jsbsim_loads(f)
        mains = [loads[j] > 0.0 for j in main_j]
        y = f["position/from-start-neu-e-ft"] - e0
        s = Obs(math.radians(f["attitude/theta-deg"]), f["velocities/q-rad_sec"], f["velocities/r-rad_sec"], y,
                math.radians(f["attitude/phi-deg"]),
                f["velocities/p-rad_sec"], math.radians(_wrap(f["attitude/psi-deg"])), f["velocities/vt-fps"],
                f["velocities/vg-fps"], mains, any(loads[j] > 0.0 for j in nose_j))
        rudder_deg = math.degrees(ch_ru.angle_rad(f)) if ch_ru is not None else 0.0
        if rows:
            rows[-1]["rudder_error_deg"] = rudder_deg - rows[-1]["rudder_cmd_deg"]
        rows.append({"time_s": tick * DT_S, "heading_deg": math.degrees(s.heading_rad),
                     "lateral_offset_ft": y, "rudder_deg": rudder_deg,
                     "x_ft": f["position/from-start-neu-n-ft"] - n0, "ground_speed_fps": s.ground_speed_fps,
                     "pitch_deg": math.degrees(s.pitch_rad), "spoiler": f["fcs/spoiler-pos-norm"],
                     "thrust_left_lbf": f["propulsion/engine[0]/thrust-lbs"], "thrust_right_lbf": f["propulsion/engine[1]/thrust-lbs"],
                     "brake": f["fcs/left-brake-cmd-norm"], "nose_fz_lbf": sum(loads[j] for j in nose_j),
                     "mains_fz_lbf": sum(loads[j] for j in main_j)})
        if s.ground_speed_fps < end_fps:
            break
        o = pilot.command(s)
        # A channel the aerodynamics does not read, or JSBSim's FCS never moves, has a range of 0
        # (the plant holds it at 0): its command stays 0.
        for ch, cmd_rad, rng in ((ch_el, o.elevator_rad, el_range), (ch_ai, o.aileron_rad, ai_range)):
            if ch is not None:
                f[ch.command] = cmd_rad / rng if rng > 0.0 else 0.0
        if ch_ru is not None:
            f[ch_ru.command] = (o.rudder_rad / ru_range if ru_range > 0.0 else 0.0) - (f[damper] if damper else 0.0)
        rows[-1]["rudder_cmd_deg"] = math.degrees(o.rudder_rad)
        f["fcs/left-brake-cmd-norm"] = f["fcs/right-brake-cmd-norm"] = o.brake
        systems.step(f, o, all(mains), DT_S)
        f.run()
    return rows


def _wrap(deg: float) -> float:
    return (deg + 180.0) % 360.0 - 180.0


def fly_rollout(scenario: Path) -> tuple[list[dict[str, float]], dict[str, Any]]:
    """The landing in rollout: :func:`rollout.simulate` of the scenario; rows of the same channels."""
    import rollout
    run = rollout.simulate(scenario)
    ts = run.timeseries
    cols = set(ts)
    n = len(ts["time_s"])
    rows = []
    for k in range(n):
        r = {"time_s": float(ts["time_s"][k]), "heading_deg": float(ts["heading_deg"][k]),
             "lateral_offset_ft": float(ts["y_ft"][k]), "x_ft": float(ts["x_ft"][k]),
             "ground_speed_fps": float(ts["ground_speed_fps"][k]), "pitch_deg": float(ts["pitch_deg"][k])}
        # The CSV's names: the spoilers' deployment, each engine's net thrust, the left pedal.
        for name, c in (("spoiler", "spoiler_pos"), ("thrust_left_lbf", "e0_thrust_lbf"),
                        ("thrust_right_lbf", "e1_thrust_lbf"), ("brake_left", "brake_left")):
            if c in cols:
                r[name] = float(ts[c][k])
        rows.append(r)
    return rows, dict(run.summary)


def landing_metrics(jr: list[dict[str, float]], rr: list[dict[str, float]], end_fps: float) -> dict[str, Any]:
    """Mean deceleration to the end speed, peak heading and peak lateral offset of each, and
    the differences relative to JSBSim's."""
    def upto(rows: list[dict[str, float]]) -> list[dict[str, float]]:
        k = next((i for i, r in enumerate(rows) if r["ground_speed_fps"] < end_fps), None)
        return rows if k is None else rows[:k + 1]

    out: dict[str, Any] = {}
    for who, rows in (("jsbsim", upto(jr)), ("rollout", upto(rr))):
        reached = rows[-1]["ground_speed_fps"] < end_fps
        t = rows[-1]["time_s"]
        out[who] = {
            "reached_end_speed": reached,
            "time_to_end_speed_s": t if reached else None,
            "distance_to_end_speed_ft": rows[-1]["x_ft"] - rows[0]["x_ft"],
            "mean_deceleration_fps2": (rows[0]["ground_speed_fps"] - rows[-1]["ground_speed_fps"]) / t if t > 0 else None,
            "peak_heading_deg": max((r["heading_deg"] for r in rows), key=abs),
            "peak_heading_time_s": max(rows, key=lambda r: abs(r["heading_deg"]))["time_s"],
            "peak_lateral_offset_time_s": max(rows, key=lambda r: abs(r["lateral_offset_ft"]))["time_s"],
            "peak_lateral_offset_ft": max((r["lateral_offset_ft"] for r in rows), key=abs),
        }
    j, o = out["jsbsim"], out["rollout"]

    def rel(a: float | None, b: float | None) -> float | None:
        return None if a is None or b is None or b == 0.0 else (a - b) / abs(b)

    d = rel(o["mean_deceleration_fps2"], j["mean_deceleration_fps2"])
    h = rel(o["peak_heading_deg"], j["peak_heading_deg"])
    y = rel(o["peak_lateral_offset_ft"], j["peak_lateral_offset_ft"])
    out["difference_rel_to_jsbsim"] = {"mean_deceleration": d, "peak_heading": h, "peak_lateral_offset": y}
    out["targets"] = {
        "deceleration_within_5pct": d is not None and j["reached_end_speed"] and o["reached_end_speed"] and abs(d) <= TARGETS["deceleration"],
        "heading_within_10pct_of_jsbsim_peak": h is not None and abs(h) <= TARGETS["heading"],
        "lateral_offset_within_10pct_of_jsbsim_peak": y is not None and abs(y) <= TARGETS["lateral_offset"],
    }
    if "rudder_error_deg" in jr[1]:
        out["jsbsim"]["rudder_max_error_deg"] = max(abs(r.get("rudder_error_deg", 0.0)) for r in jr)
        out["jsbsim"]["rudder_error_note"] = ("JSBSim's rudder position less the pilot's command: its yaw damper taken "
                                             "away through the pedals except at the stop, where its clipped summer "
                                             "cannot be countered")
    out["how"] = ("mean deceleration: (ground speed at touchdown - end speed reached) / each simulator's own time to "
                  "it; peaks: the signed value of largest magnitude from touchdown to the end speed; differences "
                  "(rollout - JSBSim) / |JSBSim|")
    return out


def write_outputs(out: Path, jr: list[dict[str, float]], rr: list[dict[str, float]], title: str) -> None:
    """compare.csv (both on JSBSim's time base, rollout's row of the same tick) and compare.svg/png."""
    cols = sorted({c for r in jr for c in r} - {"time_s"})
    rcols = sorted({c for r in rr for c in r} - {"time_s"})
    n = max(len(jr), len(rr))
    with open(out / "compare.csv", "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["time_s"] + [f"jsbsim_{c}" for c in cols] + [f"rollout_{c}" for c in rcols])
        for k in range(n):
            t = (jr[k] if k < len(jr) else rr[k])["time_s"]
            w.writerow([repr(t)] + [repr(jr[k].get(c, "")) if k < len(jr) else "" for c in cols]
                       + [repr(rr[k].get(c, "")) if k < len(rr) else "" for c in rcols])
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(2, 2, figsize=(12, 8), sharex=True)
    for ax, (c, label) in zip(axes.flat, (("heading_deg", "heading, deg"), ("lateral_offset_ft", "lateral offset, ft"),
                                          ("ground_speed_fps", "ground speed, ft/s"), ("pitch_deg", "pitch, deg"))):
        ax.plot([r["time_s"] for r in jr], [r[c] for r in jr], color="black", label="JSBSim")
        ax.plot([r["time_s"] for r in rr], [r[c] for r in rr], color="tab:red", linestyle="--", label="rollout")
        ax.set_ylabel(label)
        ax.grid(True, alpha=0.3)
        ax.legend(loc="best", fontsize=8)
    for ax in axes[-1]:
        ax.set_xlabel("time from touchdown, s")
    fig.suptitle(title)
    fig.tight_layout()
    fig.savefig(out / "compare.svg")
    fig.savefig(out / "compare.png", dpi=90)
    plt.close(fig)


def repo_root() -> Path:
    """The repository (for configs/pilots/locked.toml): this file's ../../.. in a source tree,
    else the working directory or the nearest of its parents that has the file (an installed
    package lives in a virtual environment, away from the repository)."""
    rel = Path("configs") / "pilots" / "locked.toml"
    here = Path(__file__).resolve().parents[3]
    for d in [here, *([Path.cwd().resolve(), *Path.cwd().resolve().parents])]:
        if (d / rel).is_file():
            return d
    raise FileNotFoundError(
        f"{rel} not found beside {here} nor in {Path.cwd()} or a parent: run rollout-jsbsim from the repository")


def scenario_text(model: str, maneuver: str, aircraft: Path, pilot: Path, st: Setup) -> str:
    """The rollout scenario of the landing."""
    failures = ""
    if st.failed_reverser is not None:
        failures = ("\n[failures]\n" f"reverser_inop = [{json.dumps(st.failed_reverser)}]\n"
                    "engine_fails_at_touchdown = []\nbrake_inop = []\nnose_steering_inop = false\n")
    return SCENARIO.format(name=model, maneuver=maneuver, speed_kt=st.speed_kt, xw=st.crosswind_kt,
                           aircraft=json.dumps(str(aircraft.resolve())), pilot=json.dumps(str(pilot.resolve())),
                           dt=DT_S, duration=st.duration_s, airspeed_fps=st.speed_kt * KT_TO_FPS,
                           sink_fps=st.sink_fps, crab_deg=st.crab_deg, pitch_deg=st.pitch_deg,
                           failures=failures, wind_fps=st.crosswind_kt * KT_TO_FPS)


def load_pilot(p: Path) -> dict[str, Any]:
    """The pilot file as TOML."""
    return tomllib.loads(p.read_text())
