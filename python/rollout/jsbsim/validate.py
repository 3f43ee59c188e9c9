"""``rollout-jsbsim validate``: rollout against JSBSim on the same aircraft.

    rollout-jsbsim validate NAME --maneuver rudder-step|steer-step|brake|crosswind
        --speed-kt U --size X --out DIR [--aircraft FILE] [--duration-s 10]

NAME is a JSBSim aircraft (as ``rollout-jsbsim import`` takes it); the rollout aircraft is
``--aircraft FILE`` or the file imported from NAME into ``DIR/NAME.toml`` (at ``--speed-kt``).
Both simulators start from the same condition: on the runway, settled on the gear (JSBSim's
rest height and pitch, the importer's :func:`rollout.jsbsim.fdm.settle_on_gear`; rollout's
``settle_pitch``), at U along the centerline, heading 0, no lateral offset, controls neutral,
no wind, dt 1 ms in both. At t = 1 s a step of size X is applied: rudder (deg, trailing edge
left), nose-wheel steering (deg at the wheel, right), brakes (fraction, both pedals; the center
brake group stays off in both: the maneuver steps the pedals only) or
crosswind (kt, from the left: air moving toward +y).

JSBSim is driven through the property its FCS reads (probed, and named in metrics.json); rollout
(``rollout.Sim``, the plant wrapper every run uses) is given, each tick, JSBSim's realized
surface and wheel positions of that step (its rudder position, the steered wheel's angle, the
brake commands), so that actuator lags and FCS gains act alike on both. JSBSim's engines are not
started (throttle 0, mixture 0): the propulsion force on the airframe (``forces/fbx-prop-lbs``,
a windmilling propeller's drag) is measured and reported; rollout has no engine and cannot be
given it, so metrics.json says how much of the deceleration difference it explains.

Writes ``compare.csv`` (both time histories on one time base), ``compare.svg`` and
``compare.png`` (overlays) and ``metrics.json``. Bad input: a message and exit status 2.
"""

from __future__ import annotations

import argparse
import csv
import json
import math
import sys
import tomllib
import xml.etree.ElementTree as ET
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from .common import KT_TO_FPS, SCENARIO_TAIL, ImportRefused, refuse
from .fcs import trace_fdm
from .fdm import Fdm, resolve, settle_on_gear, stdout_to_stderr
from . import landing
from .importer import import_aircraft

STEP_MANEUVERS = ("rudder-step", "steer-step", "brake", "crosswind")
"""The step maneuvers, each a step at :data:`STEP_TIME_S`."""

LANDING_MANEUVERS = ("landing", "landing-one-reverser")
"""The landings from touchdown (:mod:`rollout.jsbsim.landing`)."""

MANEUVERS = STEP_MANEUVERS + LANDING_MANEUVERS
"""Every maneuver."""

STEP_TIME_S = 1.0
"""When the step is applied, s."""

DT_S = 0.001
"""The time step of both simulators, s."""

CHANNELS = ("heading_deg", "yaw_rate_dps", "lateral_offset_ft", "ground_speed_fps")
"""The channels compared in both simulators (plus each gear's normal load)."""

SCENARIO = """\
name = "validate_{name}_{maneuver}"
description = "rollout-jsbsim validate: {name}, {maneuver} of {size:g} at {speed_kt:g} kt (written by rollout-jsbsim)."
aircraft = {aircraft}
aircraft_set = []
pilot = "unused-the-caller-drives-rollout.Sim.toml"
dt_s = {dt}
duration_s = {duration}
output_every_steps = 1

[initial]
speed_fps = {speed_fps!r}
track_deg = 0.0
heading_deg = 0.0
y_ft = 0.0
bank_deg = 0.0
pitch_deg = {pitch_deg!r}
settle_pitch = true

""" + SCENARIO_TAIL


class BadInput(Exception):
    """A bad argument or an input the validation cannot run on (exit status 2)."""


@dataclass
class Drive:
    """How the step is given to JSBSim: the property set and its value after the step."""

    prop: str
    value: float
    note: str


@dataclass
class Unit:
    """A JSBSim contact unit matched to a rollout gear unit."""

    jsb_index: int
    rollout_index: int
    name: str
    role: str


def _cmd_gain(f: Fdm, cmd: str, pos: str | Callable[[Fdm], float], rest_h: float, rest_theta: float,
              speed_fps: float) -> float:
    """d(pos)/d(cmd) of JSBSim's FCS, from a command of +/-0.5 held for 0.5 s of roll; ``pos`` a
    property or a reader of the traced surface's angle (deg)."""
    read = (lambda g: g[pos]) if isinstance(pos, str) else pos
    out = []
    for c in (0.5, -0.5):
        _ic(f, rest_h, rest_theta, speed_fps)
        f[cmd] = c
        for _ in range(500):
            f.run()
        out.append(read(f))
    f[cmd] = 0.0
    return (out[0] - out[1]) / 1.0


def _solve_cmd(f: Fdm, cmd: str, read: Callable[[Fdm], float], target: float, rest_h: float, rest_theta: float,
               speed_fps: float) -> tuple[float, float]:
    """The command in -1..1 whose realized ``read`` (after 0.5 s of roll, as :func:`_cmd_gain`) is
    ``target``, by bisection to 0.1 % (the FCS may clip the command before its full travel),
    with the travel at full command of that sign; :class:`BadInput` when ``target`` is beyond it."""
    def at(c: float) -> float:
        _ic(f, rest_h, rest_theta, speed_fps)
        f[cmd] = c
        for _ in range(500):
            f.run()
        v = read(f)
        f[cmd] = 0.0
        return v

    sign = 1.0 if at(1.0) * target > 0.0 else -1.0
    full = at(sign)
    if abs(full) < abs(target) * (1.0 - 1e-3):
        raise BadInput(f"a step of {target:g} deg needs more than {cmd} {sign:+g}: the travel there is {full:.4g} deg")
    lo, hi = 0.0, sign
    for _ in range(40):
        mid = 0.5 * (lo + hi)
        v = at(mid)
        if abs(v - target) <= 1e-3 * abs(target):
            return mid, full
        if abs(v) < abs(target):
            lo = mid
        else:
            hi = mid
    return 0.5 * (lo + hi), full


def _rudder_deg(f: Fdm) -> float:
    """The plant's rudder angle, deg, from the surface JSBSim's aerodynamics reads (:mod:`.fcs`)."""
    return math.degrees(trace_fdm(f).channel("rudder").angle_rad(f))


def _ic(f: Fdm, h: float, theta_deg: float, speed_fps: float) -> None:
    """JSBSim on the runway at rest height and pitch, moving at ``speed_fps`` along heading 0."""
    th = math.radians(theta_deg)
    f["ic/h-agl-ft"] = h
    f["ic/theta-deg"] = theta_deg
    f["ic/phi-deg"] = 0.0
    f["ic/psi-true-deg"] = 0.0
    f["ic/u-fps"], f["ic/v-fps"], f["ic/w-fps"] = speed_fps * math.cos(th), 0.0, speed_fps * math.sin(th)
    f["ic/p-rad_sec"] = f["ic/q-rad_sec"] = f["ic/r-rad_sec"] = 0.0
    for k in ("atmosphere/wind-north-fps", "atmosphere/wind-east-fps", "atmosphere/wind-down-fps"):
        f[k] = 0.0
    for k in dict.fromkeys(("fcs/rudder-cmd-norm", "fcs/steer-cmd-norm", "fcs/aileron-cmd-norm", "fcs/elevator-cmd-norm",
                            "fcs/left-brake-cmd-norm", "fcs/right-brake-cmd-norm", "fcs/center-brake-cmd-norm")
                           + tuple(trace_fdm(f).commands())):
        f[k] = 0.0
    for k in ("fcs/throttle-cmd-norm", "fcs/mixture-cmd-norm"):
        if f.has(k):
            f[k] = 0.0
    f.run_ic()


def _loads(f: Fdm) -> list[float]:
    """Each contact unit's normal load, lbf: its force along the local vertical (up), from
    FGLGear's body forces and the pitch and bank."""
    th, ph = math.radians(f["attitude/theta-deg"]), math.radians(f["attitude/phi-deg"])
    gr = f.fdm.get_ground_reactions()
    out = []
    for i in range(f.units()):
        g = gr.get_gear_unit(i)
        fx, fy, fz = g.get_body_x_force(), g.get_body_y_force(), g.get_body_z_force()
        down = -math.sin(th) * fx + math.cos(th) * math.sin(ph) * fy + math.cos(th) * math.cos(ph) * fz
        out.append(-down)
    return out


def _wrap(deg: float) -> float:
    return (deg + 180.0) % 360.0 - 180.0


def _match_units(f: Fdm, gear: list[dict[str, Any]]) -> list[Unit]:
    """Each rollout gear unit matched to the JSBSim contact nearest it (xn, yn from JSBSim's
    gear positions and c.g.), one to one."""
    cg = (f["inertia/cg-x-in"], f["inertia/cg-y-in"])
    gr = f.fdm.get_ground_reactions()
    pos = {}
    for i in range(f.units()):
        x, y, _ = (float(v) for v in np.asarray(gr.get_gear_unit(i).get_location(), dtype=float).ravel())
        pos[i] = (-(x - cg[0]) / 12.0, (y - cg[1]) / 12.0)
    free = set(pos)
    out = []
    for k, g in enumerate(gear):
        xn, yn = float(g["xn_ft"]), float(g["yn_ft"])
        if not free:
            raise BadInput(f"the rollout aircraft has {len(gear)} gear units, JSBSim's {f.units()}")
        j = min(free, key=lambda i: math.hypot(pos[i][0] - xn, pos[i][1] - yn))
        free.discard(j)
        out.append(Unit(j, k, str(g.get("name", f"w{k}")), str(g.get("role", "?"))))
    return out


def _steer_props(f: Fdm, unit: Unit) -> str:
    return f"fcs/steer-pos-deg[{unit.jsb_index}]"


def _drive(f: Fdm, maneuver: str, size: float, steer_unit: Unit | None, rest_h: float, rest_theta: float,
           speed_fps: float) -> Drive:
    """The JSBSim property that gives the step, probed in JSBSim's own FCS."""
    rudder_or_none = trace_fdm(f).get("rudder")
    pedal = rudder_or_none.command if rudder_or_none is not None else "fcs/rudder-cmd-norm"
    if maneuver == "rudder-step":
        rudder = trace_fdm(f).channel("rudder")
        g = _cmd_gain(f, rudder.command, _rudder_deg, rest_h, rest_theta, speed_fps)
        if abs(g) < 1e-9:
            raise BadInput(f"{rudder.command} does not move the rudder the aerodynamics reads ({rudder.definition()}): "
                           "JSBSim's FCS holds it (the imported file's header names the component); no rudder step")
        try:
            v, full = _solve_cmd(f, rudder.command, _rudder_deg, size, rest_h, rest_theta, speed_fps)
        except BadInput as e:
            raise BadInput(f"rudder step: {e} (the rudder the aerodynamics reads: {rudder.definition()})") from None
        return Drive(rudder.command, v, f"the command that moves the rudder ({rudder.definition()}) by {size:g} deg "
                                        f"after 0.5 s (probed, bisection; {full:.4g} deg at full command, "
                                        f"{abs(g):.4g} deg per unit over +/-0.5)")
    if maneuver == "steer-step":
        if steer_unit is None:
            raise BadInput("the aircraft has no steerable wheel (kind = \"steerable\"): no steer-step")
        pos = _steer_props(f, steer_unit)
        g = _cmd_gain(f, "fcs/steer-cmd-norm", pos, rest_h, rest_theta, speed_fps)
        how = "fcs/steer-cmd-norm"
        note = f"{abs(g):.4g} deg of {pos} per unit fcs/steer-cmd-norm (probed)"
        if abs(g) < 1e-6:
            g = _cmd_gain(f, pedal, pos, rest_h, rest_theta, speed_fps)
            how = pedal
            note = (f"the FCS overwrites fcs/steer-cmd-norm ({pos} does not move with it); the pedal channel "
                    f"steers: {abs(g):.4g} deg of {pos} per unit {pedal} (probed), the rudder "
                    "surface moving with it (in both simulators)")
            if abs(g) < 1e-6:
                raise BadInput(f"neither fcs/steer-cmd-norm nor {pedal} moves {pos}: the aircraft's "
                               "systems write fcs/steer-cmd-norm every step (e.g. an autopilot <switch> with "
                               "<output>fcs/steer-cmd-norm</output>) and its pedals do not steer; no steer-step")
        v = size / g
        if abs(v) > 1.0:
            raise BadInput(f"a wheel step of {size:g} deg needs {how} {v:.3g}: the wheel's travel is {abs(g):.3g} deg")
        return Drive(how, v, note)
    if maneuver == "brake":
        if not 0.0 < size <= 1.0:
            raise BadInput(f"--size {size:g}: a brake step is a fraction in (0, 1]")
        return Drive("fcs/left-brake-cmd-norm, fcs/right-brake-cmd-norm", size,
                     "both pedals; fcs/center-brake-cmd-norm held at 0 (JSBSim's default) in both "
                     "simulators: the maneuver steps the pedals only")
    return Drive("atmosphere/wind-east-fps", size * KT_TO_FPS,
                 "the NED wind's east component (heading 0 is north: east is the runway's right)")


def _set_drive(f: Fdm, d: Drive, on: bool) -> None:
    for p in d.prop.split(", "):
        f[p] = d.value if on else 0.0


def _peak(xs: list[float]) -> float:
    return max(xs, key=abs) if xs else 0.0


def _sign(x: float) -> int:
    return (x > 0) - (x < 0)


def validate(name: str, maneuver: str, speed_kt: float, size: float, out: Path, aircraft: Path | None,
             duration_s: float) -> dict[str, Any]:
    """Runs the maneuver in both simulators and writes the outputs; returns metrics.json."""
    import jsbsim

    import rollout

    if maneuver not in STEP_MANEUVERS:
        raise BadInput(f"--maneuver {maneuver!r}: one of {', '.join(STEP_MANEUVERS)} (the landings: validate_landing)")
    if not (math.isfinite(speed_kt) and 0.0 < speed_kt <= 250.0):
        raise BadInput(f"--speed-kt {speed_kt:g}: must be in (0, 250]")
    if not (math.isfinite(duration_s) and STEP_TIME_S < duration_s <= 120.0):
        raise BadInput(f"--duration-s {duration_s:g}: must be in ({STEP_TIME_S:g}, 120]")
    if not math.isfinite(size) or size == 0.0:
        raise BadInput(f"--size {size:g}: must be a finite, nonzero step")
    out.mkdir(parents=True, exist_ok=True)
    root_dir, xml_path, model = resolve(name)
    if aircraft is None:
        # The step maneuvers fly with JSBSim's engines off: an aircraft without [[engines]].
        text, warnings = import_aircraft(name, speed_kt, systems=False)
        for w in warnings:
            print(f"rollout-jsbsim: warning: {w}", file=sys.stderr)
        aircraft = out / f"{model}.toml"
        aircraft.write_text(text)
        imported = True
    else:
        if not aircraft.is_file():
            raise BadInput(f"--aircraft {aircraft}: no such file")
        imported = False
    try:
        ac = tomllib.loads(aircraft.read_text())
    except tomllib.TOMLDecodeError as e:
        raise BadInput(f"{aircraft}: not TOML: {e}") from None
    gear: list[dict[str, Any]] = list(ac.get("gear", []))
    speed_fps = speed_kt * KT_TO_FPS
    n_steps = int(round(duration_s / DT_S))
    on_tick = int(round(STEP_TIME_S / DT_S))

    with stdout_to_stderr():
        try:
            f = Fdm(root_dir, model)
            f["ic/h-agl-ft"] = 20.0
            f["ic/vc-kts"] = 0.0
            f.run_ic()
            rest = settle_on_gear(f)
        except jsbsim.BaseError as e:
            refuse(f"{model}: JSBSim stops with: {str(e).strip()}")
        jsb_static = _loads(f)
        jsb_weight = f["inertia/weight-lbs"]
        jsb_mass = f["inertia/mass-slugs"]
        units = _match_units(f, gear)
        f.fdm.set_dt(DT_S)
        steer_units = [u for u in units if gear[u.rollout_index].get("kind") == "steerable"]
        steer_unit = steer_units[0] if steer_units else None
        drive = _drive(f, maneuver, size, steer_unit, rest.h_agl_ft, rest.theta_deg, speed_fps)
        _ic(f, rest.h_agl_ft, rest.theta_deg, speed_fps)

    scenario = out / "scenario.toml"
    scenario.write_text(SCENARIO.format(name=model, maneuver=maneuver, size=size, speed_kt=speed_kt,
                                        aircraft=json.dumps(str(aircraft.resolve())), dt=DT_S, duration=duration_s,
                                        speed_fps=speed_fps, pitch_deg=rest.theta_deg, wind_fps=0.0))
    # rollout's static loads: the same scenario at rest, 2 s to settle, the last 0.1 s averaged.
    rest_sim = rollout.Sim(scenario, {"initial.speed_fps": 0.0, "duration_s": 2.0})
    rest_sim.advance(1900)
    acc = [0.0] * len(gear)
    for _ in range(100):
        st = rest_sim.state()
        for k in range(len(gear)):
            acc[k] += st[f"w{k}_fz_lbf"] / 100.0
        rest_sim.advance()
    ro_static = acc
    ro_weight = float(ac["mass"]["mass_slug"]) * 32.174
    sim = rollout.Sim(scenario)

    steer_k = float(gear[steer_unit.rollout_index].get("steer_deg_per_rudder_deg", 0.0)) if steer_unit else 0.0
    rudder_ch = trace_fdm(f).get("rudder")
    rows: list[dict[str, float]] = []
    prop_fx: list[float] = []
    has_prop = f.has("forces/fbx-prop-lbs")
    with stdout_to_stderr():
        e0 = f["position/from-start-neu-e-ft"]
        for k in range(n_steps + 1):
            t = k * DT_S
            st = sim.state()
            jl = _loads(f)
            row = {
                "time_s": t,
                "jsbsim_heading_deg": _wrap(f["attitude/psi-deg"]),
                "rollout_heading_deg": st["heading_deg"],
                "jsbsim_yaw_rate_dps": math.degrees(f["velocities/r-rad_sec"]),
                "rollout_yaw_rate_dps": st["yaw_rate_dps"],
                "jsbsim_lateral_offset_ft": f["position/from-start-neu-e-ft"] - e0,
                "rollout_lateral_offset_ft": st["y_ft"],
                "jsbsim_ground_speed_fps": f["velocities/vg-fps"],
                "rollout_ground_speed_fps": st["ground_speed_fps"],
            }
            for u in units:
                row[f"jsbsim_fz_{u.rollout_index}_lbf"] = jl[u.jsb_index]
                row[f"rollout_fz_{u.rollout_index}_lbf"] = st[f"w{u.rollout_index}_fz_lbf"]
            if k == n_steps:
                rows.append(row)
                break
            on = k >= on_tick
            _set_drive(f, drive, on)
            f.run()
            # An aircraft with no <propulsion> (the Shuttle, the gliders) has no such property.
            prop_fx.append(f["forces/fbx-prop-lbs"] if has_prop else 0.0)
            rudder = math.degrees(rudder_ch.angle_rad(f)) if rudder_ch is not None else 0.0
            wheel = f[_steer_props(f, steer_unit)] if steer_unit else 0.0
            bl, br = f["fcs/left-brake-cmd-norm"], f["fcs/right-brake-cmd-norm"]
            row["input_rudder_deg"] = rudder
            row["input_wheel_deg"] = wheel
            row["input_brake"] = 0.5 * (bl + br)
            row["input_crosswind_fps"] = f["atmosphere/wind-east-fps"]
            rows.append(row)
            sim.apply_controls(rudder_deg=rudder, nose_steer_deg=wheel + steer_k * rudder,
                               brake_left=bl, brake_right=br)
            sim.apply_wind(wind_y_fps=f["atmosphere/wind-east-fps"])
            sim.advance()
    last = rows[-1]
    for c in ("input_rudder_deg", "input_wheel_deg", "input_brake", "input_crosswind_fps"):
        last[c] = rows[-2][c]

    columns = list(rows[0].keys())
    for c in rows[1].keys():
        if c not in columns:
            columns.append(c)
    with open(out / "compare.csv", "w", newline="") as fh:
        writer = csv.DictWriter(fh, fieldnames=columns)
        writer.writeheader()
        for r in rows:
            writer.writerow({c: repr(r[c]) for c in columns})

    metrics = _metrics(rows, units, gear, jsb_static, ro_static, jsb_weight, ro_weight, jsb_mass, prop_fx)
    metrics.update({
        "aircraft": model,
        "jsbsim_xml": str(xml_path),
        "rollout_aircraft": str(aircraft),
        "rollout_aircraft_imported_here": imported,
        "rollout_tire_model": ac.get("tire_model", "paper"),
        "jsbsim_version": str(jsbsim.__version__),
        "maneuver": maneuver,
        "size": size,
        "size_unit": {"rudder-step": "deg (rudder, trailing edge left)", "steer-step": "deg (wheel, right)",
                      "brake": "fraction", "crosswind": "kt (air moving toward +y, from the left)"}[maneuver],
        "speed_kt": speed_kt,
        "duration_s": duration_s,
        "step_time_s": STEP_TIME_S,
        "dt_s": DT_S,
        "initial_condition": {"jsbsim_rest_pitch_deg": rest.theta_deg, "jsbsim_rest_h_agl_ft": rest.h_agl_ft,
                              "speed_fps": speed_fps, "heading_deg": 0.0, "lateral_offset_ft": 0.0,
                              "rollout": "settle_pitch = true from the same pitch"},
        "jsbsim_driven": {"property": drive.prop, "value_after_step": drive.value, "how": drive.note},
        "rollout_driven": ("rollout.Sim, each tick: rudder_deg = JSBSim's rudder angle of that step (the surface its "
                           f"aerodynamics reads: {rudder_ch.definition() if rudder_ch else 'none'}); "
                           "nose_steer_deg so that the steered wheel's angle equals JSBSim's "
                           f"fcs/steer-pos-deg[i] (tiller = wheel + {steer_k:g} x rudder); brakes = JSBSim's "
                           "brake commands; wind_y_fps = JSBSim's atmosphere/wind-east-fps"),
        "gear_match": [{"rollout_index": u.rollout_index, "rollout_name": u.name, "role": u.role,
                        "jsbsim_unit": u.jsb_index} for u in units],
    })
    (out / "metrics.json").write_text(json.dumps(metrics, indent=2) + "\n")
    _plot(rows, units, out, f"{model}: {maneuver} {size:g} at {speed_kt:g} kt "
                             f"(rollout tire_model = {metrics['rollout_tire_model']})")
    return metrics


def ac_text_is_landing(aircraft: Path) -> bool:
    """Whether the aircraft file is the importer's landing configuration (its header says so)."""
    return "# Landing configuration (rollout-jsbsim import --landing)" in aircraft.read_text()


def validate_landing(name: str, maneuver: str, st: landing.Setup, out: Path, aircraft: Path | None) -> dict[str, Any]:
    """The landing (:mod:`rollout.jsbsim.landing`) in both simulators; writes the outputs and
    returns metrics.json. The rollout aircraft is ``aircraft`` or the landing configuration
    imported here (``rollout-jsbsim import NAME --landing``, engines and spoilers with it)."""
    import jsbsim

    if maneuver not in LANDING_MANEUVERS:
        raise BadInput(f"--maneuver {maneuver!r}: one of {', '.join(LANDING_MANEUVERS)}")
    checks = (("--speed-kt", st.speed_kt, 60.0, 250.0), ("--size (crosswind, kt)", st.crosswind_kt, -40.0, 40.0),
              ("--sink-fps", st.sink_fps, 0.0, 20.0), ("--crab-deg", st.crab_deg, -30.0, 30.0),
              ("--pitch-deg", st.pitch_deg, -10.0, 20.0), ("--brake", st.brake, 0.0, 1.0),
              ("--end-speed-kt", st.end_speed_kt, 5.0, st.speed_kt - 10.0), ("--duration-s", st.duration_s, 5.0, 200.0))
    for flag, v, lo, hi in checks:
        if not (math.isfinite(v) and lo <= v <= hi):
            raise BadInput(f"{flag} {v:g}: must be in [{lo:g}, {hi:g}]")
    if (maneuver == "landing-one-reverser") != (st.failed_reverser is not None):
        raise BadInput("--failed-reverser left|right goes with --maneuver landing-one-reverser, and only with it")
    out.mkdir(parents=True, exist_ok=True)
    root_dir, xml_path, model = resolve(name)
    if aircraft is None:
        text, warnings = import_aircraft(name, 40.0, systems=True, landing=True)
        for w in warnings:
            print(f"rollout-jsbsim: warning: {w}", file=sys.stderr)
        aircraft = out / f"{model}_landing.toml"
        aircraft.write_text(text)
        imported = True
    else:
        if not aircraft.is_file():
            raise BadInput(f"--aircraft {aircraft}: no such file")
        imported = False
    try:
        ac = tomllib.loads(aircraft.read_text())
    except tomllib.TOMLDecodeError as e:
        raise BadInput(f"{aircraft}: not TOML: {e}") from None
    names = [str(e.get("name")) for e in ac.get("engines", [])]
    if st.failed_reverser is not None and st.failed_reverser not in names:
        raise BadInput(f"--failed-reverser {st.failed_reverser!r}: the aircraft's engines are {names}")
    gear: list[dict[str, Any]] = list(ac.get("gear", []))
    with stdout_to_stderr():
        try:
            f = Fdm(root_dir, model, landing.DT_S)
            f["ic/h-agl-ft"] = 20.0
            f["ic/vc-kts"] = 0.0
            f.run_ic()
            rest = settle_on_gear(f)
        except jsbsim.BaseError as e:
            refuse(f"{model}: JSBSim stops with: {str(e).strip()}")
        units = _match_units(f, gear)
        # JSBSim lands with full flaps (the importer's --landing configuration), run out on the
        # ground before the touchdown (each run_ic advances the FCS).
        f["fcs/flap-cmd-norm"] = 1.0
        for _ in range(20_000):
            if f["fcs/flap-pos-norm"] >= 1.0 - 1e-9:
                break
            f.run_ic()
        else:
            raise BadInput("JSBSim's fcs/flap-pos-norm does not reach fcs/flap-cmd-norm 1")
    landing_config = ac_text_is_landing(aircraft)
    pilot = landing.pilot_file(landing.repo_root(), out, st.brake, rest.theta_deg)
    pilot_cfg = landing.load_pilot(pilot)
    scenario = out / "scenario.toml"
    scenario.write_text(landing.scenario_text(model, maneuver, aircraft, pilot, st))
    with stdout_to_stderr():
        try:
            jr = landing.fly_jsbsim(f, rest, ac, [(u.jsb_index, u.rollout_index) for u in units], st, pilot_cfg)
        except landing.LandingError as e:
            raise BadInput(str(e)) from None
    rr, summary = landing.fly_rollout(scenario)
    end_fps = st.end_speed_kt * KT_TO_FPS
    metrics = landing.landing_metrics(jr, rr, end_fps)
    metrics.update({
        "aircraft": model, "jsbsim_xml": str(xml_path), "rollout_aircraft": str(aircraft),
        "rollout_aircraft_imported_here": imported, "rollout_tire_model": ac.get("tire_model", "paper"),
        "rollout_aircraft_landing_configuration": landing_config,
        "jsbsim_flaps": "fcs/flap-cmd-norm 1 (full), run out before the touchdown",
        "jsbsim_version": str(jsbsim.__version__), "maneuver": maneuver,
        "touchdown": {"airspeed_kt": st.speed_kt, "crosswind_kt_from_left": st.crosswind_kt, "sink_fps": st.sink_fps,
                      "crab_deg": st.crab_deg, "pitch_deg": st.pitch_deg, "bank_deg": 0.0, "track_deg": 0.0},
        "brake": st.brake, "end_speed_kt": st.end_speed_kt, "failed_reverser": st.failed_reverser, "dt_s": landing.DT_S,
        "pilot": {"file": str(pilot), "nose_lowering_delay_s": landing.NOSE_DELAY_S,
                  "nose_lowering_rate_deg_per_s": landing.NOSE_RATE_DPS, "brake_delay_s": landing.BRAKE_DELAY_S,
                  "reverse_idle_speed_kt": landing.REVERSE_IDLE_KT, "reverse_stow_speed_kt": landing.REVERSE_STOW_KT,
                  "rudder": "locked at 0 in both", "jsbsim": "the same laws in Python (rollout.jsbsim.landing.MirrorPilot)"},
        "rollout_summary": summary,
    })
    (out / "metrics.json").write_text(json.dumps(metrics, indent=2) + "\n")
    landing.write_outputs(out, jr, rr, f"{model}: {maneuver} at {st.speed_kt:g} kt, {st.crosswind_kt:g} kt crosswind"
                          + (f", {st.failed_reverser} reverser failed" if st.failed_reverser else ""))
    return metrics


def _metrics(rows: list[dict[str, float]], units: list[Unit], gear: list[dict[str, Any]], jsb_static: list[float],
             ro_static: list[float], jsb_weight: float, ro_weight: float, jsb_mass: float,
             prop_fx: list[float]) -> dict[str, Any]:
    chans = list(CHANNELS) + [f"fz_{u.rollout_index}_lbf" for u in units]
    per: dict[str, Any] = {}
    for c in chans:
        j = [r[f"jsbsim_{c}"] for r in rows]
        o = [r[f"rollout_{c}"] for r in rows]
        if c == "ground_speed_fps":
            j0, o0 = j[0], o[0]
            j = [x - j0 for x in j]
            o = [x - o0 for x in o]
        pj, po = _peak(j), _peak(o)
        diff = max(abs(a - b) for a, b in zip(j, o))
        big = [(a, b) for a, b in zip(j, o) if abs(a) > 0.1 * abs(pj)] if pj != 0.0 else []
        per[c] = {
            "jsbsim_peak": pj,
            "rollout_peak": po,
            "peak_difference": diff,
            "peak_difference_rel_to_jsbsim_peak": diff / abs(pj) if pj != 0.0 else None,
            "sign_agreement_at_peak": _sign(pj) == _sign(po),
            "sign_agreement_fraction": (sum(_sign(a) == _sign(b) for a, b in big) / len(big)) if big else None,
        }
    per["ground_speed_fps"]["note"] = "the change from the initial speed"
    # Mean deceleration over one window for both: from the start to the end, or to the first
    # time either simulator's ground speed falls below 10 % of the initial (a stop would make
    # both means the initial speed over the run, whatever the braking).
    v0 = rows[0]["jsbsim_ground_speed_fps"]
    end = next((k for k, r in enumerate(rows)
                if min(r["jsbsim_ground_speed_fps"], r["rollout_ground_speed_fps"]) < 0.1 * v0), len(rows) - 1)
    t_end = rows[end]["time_s"]
    dec_j = (rows[0]["jsbsim_ground_speed_fps"] - rows[end]["jsbsim_ground_speed_fps"]) / t_end
    dec_o = (rows[0]["rollout_ground_speed_fps"] - rows[end]["rollout_ground_speed_fps"]) / t_end
    fx = sum(prop_fx) / len(prop_fx)
    prop_dec = -fx / jsb_mass
    diff = dec_o - dec_j
    static: list[dict[str, Any]] = []
    for u in units:
        static.append({"rollout_index": u.rollout_index, "name": u.name, "role": u.role, "jsbsim_unit": u.jsb_index,
                       "jsbsim_lbf": jsb_static[u.jsb_index], "rollout_lbf": ro_static[u.rollout_index],
                       "difference_rel_to_jsbsim": (ro_static[u.rollout_index] - jsb_static[u.jsb_index])
                       / jsb_static[u.jsb_index] if jsb_static[u.jsb_index] > 1.0 else None})
    matched = {u.jsb_index for u in units}
    sj = sum(jsb_static)
    so = sum(ro_static)
    loads_ok = all(s["difference_rel_to_jsbsim"] is None or abs(s["difference_rel_to_jsbsim"]) <= 0.01 for s in static)
    dec_rel = diff / dec_j if dec_j != 0.0 else None
    def within(c: str, floor: float) -> bool | None:
        # None (not applicable) where JSBSim's peak is below `floor`: a symmetric maneuver
        # (braking straight) whose heading and offset are round-off, not a response.
        if abs(per[c]["jsbsim_peak"]) < floor:
            return None
        return bool(per[c]["peak_difference_rel_to_jsbsim_peak"] <= 0.05)

    targets = {
        "static_gear_loads_within_1pct": loads_ok,
        "deceleration_within_3pct": dec_rel is not None and abs(dec_rel) <= 0.03,
        "heading_within_5pct_of_jsbsim_peak": within("heading_deg", 0.05),
        "lateral_offset_within_5pct_of_jsbsim_peak": within("lateral_offset_ft", 0.05),
        "note": "heading and lateral offset: None where JSBSim's peak is below 0.05 deg / 0.05 ft",
    }
    return {
        "channels": per,
        "static_gear_loads": {
            "units": static,
            "jsbsim_sum_lbf": sj,
            "jsbsim_weight_lbf": jsb_weight,
            "jsbsim_sum_rel_to_weight": sj / jsb_weight - 1.0,
            "jsbsim_unmatched_units_lbf": {str(i): jsb_static[i] for i in range(len(jsb_static)) if i not in matched},
            "rollout_sum_lbf": so,
            "rollout_weight_lbf": ro_weight,
            "rollout_sum_rel_to_weight": so / ro_weight - 1.0,
            "how": ("at rest: JSBSim settled 8 s at zero speed, engines off, brakes on (the importer's settle_on_gear), "
                    "each unit's force along the local vertical from FGLGear's body forces; rollout: the same "
                    "scenario at speed 0, mean of w<k>_fz_lbf over 1.9-2.0 s"),
        },
        "deceleration": {
            "jsbsim_mean_fps2": dec_j,
            "rollout_mean_fps2": dec_o,
            "difference_fps2": diff,
            "difference_rel_to_jsbsim": dec_rel,
            "window_s": [0.0, t_end],
            "how": "(ground speed at 0 - at the window's end) / its length; the window ends at the run's end or "
                   "when either simulator's speed falls below 10 % of the initial",
        },
        "engine": {
            "jsbsim_state": "not started (throttle 0, mixture 0): JSBSim's engines are off after loading unless "
                            "started; the propeller (or fan) windmills",
            "jsbsim_mean_fbx_prop_lbs": fx,
            "jsbsim_min_fbx_prop_lbs": min(prop_fx),
            "jsbsim_max_fbx_prop_lbs": max(prop_fx),
            "deceleration_it_gives_fps2": prop_dec,
            "rollout": "no engine: rollout cannot be given this force",
            "share_of_deceleration_difference": (-prop_dec / diff) if diff != 0.0 else None,
            "share_note": "the fraction of (rollout - JSBSim) mean deceleration that JSBSim's propulsion force "
                          "accounts for (1 = all of it)",
        },
        "targets": targets,
    }


def _plot(rows: list[dict[str, float]], units: list[Unit], out: Path, title: str) -> None:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    t = [r["time_s"] for r in rows]
    fig, axes = plt.subplots(3, 2, figsize=(12, 10), sharex=True)
    panels = [("heading_deg", "heading, deg"), ("yaw_rate_dps", "yaw rate, deg/s"),
              ("lateral_offset_ft", "lateral offset, ft"), ("ground_speed_fps", "ground speed, ft/s")]
    for ax, (c, label) in zip(axes.flat, panels):
        ax.plot(t, [r[f"jsbsim_{c}"] for r in rows], label="JSBSim", color="black")
        ax.plot(t, [r[f"rollout_{c}"] for r in rows], label="rollout", color="tab:red", linestyle="--")
        ax.set_ylabel(label)
        ax.grid(True, alpha=0.3)
        ax.legend(loc="best", fontsize=8)
    ax = axes.flat[4]
    for u in units:
        line, = ax.plot(t, [r[f"jsbsim_fz_{u.rollout_index}_lbf"] for r in rows], label=f"{u.name} JSBSim")
        ax.plot(t, [r[f"rollout_fz_{u.rollout_index}_lbf"] for r in rows], linestyle="--", color=line.get_color(),
                label=f"{u.name} rollout")
    ax.set_ylabel("gear normal load, lbf")
    ax.grid(True, alpha=0.3)
    ax.legend(loc="best", fontsize=7)
    ax = axes.flat[5]
    for c, label in (("input_rudder_deg", "rudder, deg"), ("input_wheel_deg", "wheel, deg"),
                     ("input_brake", "brake"), ("input_crosswind_fps", "crosswind, ft/s")):
        ax.plot(t, [r.get(c, 0.0) for r in rows], label=label)
    ax.set_ylabel("inputs (both)")
    ax.grid(True, alpha=0.3)
    ax.legend(loc="best", fontsize=8)
    for ax in axes[-1]:
        ax.set_xlabel("time, s")
    fig.suptitle(title)
    fig.tight_layout()
    fig.savefig(out / "compare.svg")
    fig.savefig(out / "compare.png", dpi=90)
    plt.close(fig)


def add_parser(sub: Any) -> None:
    """Adds the ``validate`` subcommand to the console script's subparsers."""
    v = sub.add_parser("validate", help="run the same maneuver in JSBSim and in rollout and compare them")
    v.add_argument("aircraft_name", metavar="NAME", help="a JSBSim aircraft (shipped name or XML path)")
    v.add_argument("--maneuver", required=True, choices=MANEUVERS)
    v.add_argument("--speed-kt", required=True, type=float, help="initial ground speed, kt (a landing: touchdown airspeed)")
    v.add_argument("--size", required=True, type=float,
                   help="the step: rudder deg, wheel deg, brake fraction or crosswind kt (a landing: its crosswind, kt)")
    v.add_argument("--out", required=True, type=Path, help="the output folder")
    v.add_argument("--aircraft", type=Path, default=None,
                   help="the rollout aircraft file (default: imported from NAME into OUT/NAME.toml)")
    v.add_argument("--duration-s", type=float, default=None, help="run length, s (default 10; a landing 60)")
    g = v.add_argument_group("landing (--maneuver landing, landing-one-reverser)")
    g.add_argument("--sink-fps", type=float, default=3.0, help="touchdown sink rate, ft/s (default 3)")
    g.add_argument("--crab-deg", type=float, default=-5.0, help="touchdown crab, heading minus track, deg (default -5: into a wind from the left)")
    g.add_argument("--pitch-deg", type=float, default=4.0, help="touchdown pitch, deg (default 4)")
    g.add_argument("--brake", type=float, default=0.3, help="both pedals after the nose is down (default 0.3)")
    g.add_argument("--end-speed-kt", type=float, default=40.0, help="the run's end: ground speed, kt (default 40)")
    g.add_argument("--failed-reverser", choices=("left", "right"), default=None,
                   help="the engine whose reverser does not deploy (landing-one-reverser)")


def run(a: argparse.Namespace) -> int:
    """The ``validate`` subcommand: 0 when written, 2 on bad input (a message, no traceback)."""
    import rollout

    try:
        if a.maneuver in LANDING_MANEUVERS:
            st = landing.Setup(a.speed_kt, a.size, a.sink_fps, a.crab_deg, a.pitch_deg, a.brake, a.end_speed_kt,
                               60.0 if a.duration_s is None else a.duration_s, a.failed_reverser)
            lm = validate_landing(a.aircraft_name, a.maneuver, st, a.out, a.aircraft)
            print(f"rollout-jsbsim: wrote {a.out}/compare.csv, compare.svg, compare.png, metrics.json", file=sys.stderr)
            print(json.dumps({**lm["difference_rel_to_jsbsim"], "targets": lm["targets"]}))
            return 0
        m = validate(a.aircraft_name, a.maneuver, a.speed_kt, a.size, a.out, a.aircraft,
                     10.0 if a.duration_s is None else a.duration_s)
    except (BadInput, ImportRefused, rollout.RolloutError, OSError) as e:
        print(f"rollout-jsbsim: {e}", file=sys.stderr)
        return 2
    except ET.ParseError as e:
        print(f"rollout-jsbsim: {e}", file=sys.stderr)
        return 2
    c = m["channels"]
    print(f"rollout-jsbsim: wrote {a.out}/compare.csv, compare.svg, compare.png, metrics.json", file=sys.stderr)
    print(json.dumps({"heading_rel": c["heading_deg"]["peak_difference_rel_to_jsbsim_peak"],
                      "lateral_rel": c["lateral_offset_ft"]["peak_difference_rel_to_jsbsim_peak"],
                      "decel_rel": m["deceleration"]["difference_rel_to_jsbsim"],
                      "targets": m["targets"]}))
    return 0
