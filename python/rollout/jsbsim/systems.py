"""The [[engines]] and [spoilers] tables from JSBSim itself (:func:`engine_tables`,
:func:`spoiler_table`).

Engines: each ``<propulsion><engine>`` whose engine file is a ``<turbine_engine>`` driving a
``direct`` thruster is imported as a ``turbofan``: its point of action and thrust line from the
thruster's ``<location>`` and ``<orient>``; its idle and maximum static thrust, its lapse with
airspeed and its reverse thrust *measured* in JSBSim (``propulsion/engine[i]/thrust-lbs``, the
engine running through ``propulsion/set-running``, spooled at rest with the brakes on, then
re-initialized at each airspeed of :data:`FIT_SPEEDS_KT`: JSBSim's ``run_ic`` keeps a running
engine at its throttle's steady state while the tables are looked up at the new Mach); the
spool's up and down times from JSBSim's responses to throttle steps at rest (the plant's spool
speed ramps at a constant rate with the thrust above idle as its square, as JSBSim's FGTurbine
rate-limits N2; :func:`spool_fit`). A ``direct``
thruster reverses by ``propulsion/engine[i]/reverser-angle-rad`` = pi (FGThruster multiplies the
thrust by its cosine): JSBSim's full reverse is the whole net thrust turned back, with no travel
time. The plant's full reverse is ``-G (eta + k V)`` (plant/src/engine.rs), so ``eta`` is the
least squares of ``|T_rev(V)| / G - k V`` over the same speeds. Any other engine or thruster
(pistons, turboprops, propellers, rockets) is not imported and named in the header; an aircraft
with one of them gets no [[engines]] at all (half its engines would be worse than none).

Spoilers: the ground spoilers' channel (``fcs/spoiler-cmd-norm`` -> ``fcs/spoiler-pos-norm``)
measured as increments of JSBSim's lift, drag and pitching-moment coefficients at the import
state between retracted and full; ``deploy_s`` the time JSBSim's FCS takes to move the position
from 0 to 1 (its rate limit or ``<kinematic>`` traverse), stepped at dt 1/120 s.
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from .common import KT_TO_FPS, refuse
from .fdm import Fdm, Probe, Rest, State
from .render import Line, toml_float, toml_string

FIT_SPEEDS_KT = tuple(float(v) for v in range(0, 151, 10))
"""The airspeeds, kt, at which JSBSim's net and reverse thrust are measured for the lapse and
the reverse efficiency: rest to 150 kt, the landing's range (a 737's approach is ~130-150 kt)."""

REVERSE_DEPLOY_S = 2.0
"""reverse_deploy_s: ASSUMED (JSBSim's reverser has no travel time; a transport's translating
sleeves take of the order of 2 s, no source at hand)."""

REVERSE_RUDDER_LOSS = 0.0
"""reverse_rudder_loss: ASSUMED 0, as JSBSim (its aerodynamics have no reverser-efflux term on the
rudder); a real aircraft's loss is not known here."""

SPOOL_RECORD_S = 20.0
"""How long the throttle step's response is recorded, s."""

SPOOL_DT_S = 1.0 / 120.0
"""JSBSim's step while the engines are measured, s."""

SETTLE_S = 20.0
"""Time at rest for the spool to reach idle (or full) before a measurement, s."""


@dataclass
class Thruster:
    """One ``<engine>`` of ``<propulsion>``: its engine file's element, its thruster file and the
    thruster's place (structural, in) and orientation (deg)."""

    index: int
    engine_file: str
    engine_kind: str
    thruster_file: str
    xyz_in: tuple[float, float, float]
    orient_deg: tuple[float, float, float]


def _triplet(el: ET.Element | None, names: tuple[str, str, str], scale: dict[str, float], default_unit: str,
             where: str) -> tuple[float, float, float]:
    if el is None:
        return 0.0, 0.0, 0.0
    unit = el.get("unit", default_unit)
    if unit not in scale:
        refuse(f"{where}: <{el.tag} unit=\"{unit}\">: unknown unit {unit!r} (known: {', '.join(sorted(scale))})")
    out = []
    for n in names:
        c = el.find(n)
        text = "0" if c is None else (c.text or "").strip()
        try:
            out.append(float(text) * scale[unit])
        except ValueError:
            refuse(f"{where}: <{n}> holds {text!r}, not a number")
    return out[0], out[1], out[2]


PROPULSION_DIRS = ("Engines", "engines", "Engine", "engine")
"""The aircraft folder's subfolders JSBSim looks in for an engine or thruster file, in its order,
before the root's ``engine/`` (FGPropulsion::FindFullPathName)."""


def propulsion_file_tag(name: str, root_dir: Path, xml_path: str | Path) -> str | None:
    """The root element of the engine or thruster file ``name`` (``.xml`` added when missing)
    where JSBSim finds it: the aircraft folder's :data:`PROPULSION_DIRS`, then ``ROOT/engine/``;
    None when there is none. Refused if the file is not well-formed."""
    fname = name if name.endswith(".xml") else name + ".xml"
    folder = Path(xml_path).parent
    for cand in [folder / d / fname for d in PROPULSION_DIRS] + [root_dir / "engine" / fname]:
        if cand.is_file():
            try:
                return ET.parse(cand).getroot().tag
            except ET.ParseError as err:
                refuse(f"{cand}: not well-formed XML: {err}")
    return None


def parse_thrusters(root: ET.Element, root_dir: Path, xml_path: str) -> list[Thruster]:
    """Every ``<engine>`` of ``<propulsion>`` with its engine file's kind (its root element, the
    file found as JSBSim finds it: :func:`propulsion_file_tag`) and its thruster."""
    prop = root.find("propulsion")
    if prop is None:
        return []
    out: list[Thruster] = []
    inch = {"IN": 1.0, "FT": 12.0, "M": 3.2808399 * 12.0}
    deg = {"DEG": 1.0, "RAD": 180.0 / math.pi}
    for i, e in enumerate(prop.findall("engine")):
        name = e.get("file", "")
        where = f"{xml_path}: <engine file=\"{name}\"> (propulsion/engine[{i}])"
        kind = propulsion_file_tag(name, root_dir, xml_path) or "?"
        th = e.find("thruster")
        tfile = th.get("file", "?") if th is not None else "?"
        loc = th.find("location") if th is not None else None
        if loc is None:
            refuse(f"{where}: the thruster has no <location>")
        ori = th.find("orient") if th is not None else None
        out.append(Thruster(i, name, kind, tfile, _triplet(loc, ("x", "y", "z"), inch, "IN", where),
                            _triplet(ori, ("roll", "pitch", "yaw"), deg, "RAD", where)))
    return out


@dataclass
class EngineMeasure:
    """What JSBSim gives for one engine: idle and full static thrust, lbf; the thrust at each of
    :data:`FIT_SPEEDS_KT` at full forward and full reverse, lbf; the throttle step's response."""

    idle_lbf: float
    max_lbf: float
    forward_lbf: list[float]
    reverse_lbf: list[float]
    idle_at_speed_lbf: list[float]
    step_t_s: list[float]
    step_lbf: list[float]
    down_lbf: list[float]


def _ic(f: Fdm, rest: Rest, speed_fps: float) -> None:
    th = math.radians(rest.theta_deg)
    f["ic/h-agl-ft"] = rest.h_agl_ft
    f["ic/theta-deg"] = rest.theta_deg
    f["ic/phi-deg"] = 0.0
    f["ic/psi-true-deg"] = 0.0
    f["ic/u-fps"], f["ic/v-fps"], f["ic/w-fps"] = speed_fps * math.cos(th), 0.0, speed_fps * math.sin(th)
    f["ic/p-rad_sec"] = f["ic/q-rad_sec"] = f["ic/r-rad_sec"] = 0.0
    f.run_ic()


def measure_engines(f: Fdm, rest: Rest, n: int) -> list[EngineMeasure]:
    """Runs JSBSim's ``n`` engines (all levers together) at rest with the brakes on: idle, the step
    to full, then each airspeed at full forward, full reverse and idle."""
    f.fdm.set_dt(SPOOL_DT_S)
    _ic(f, rest, 0.0)
    f["propulsion/set-running"] = -1
    for b in ("left", "right", "center"):
        f[f"fcs/{b}-brake-cmd-norm"] = 1.0

    def levers(x: float) -> None:
        for i in range(n):
            f[f"fcs/throttle-cmd-norm[{i}]"] = x
            if f.has(f"fcs/mixture-cmd-norm[{i}]"):
                f[f"fcs/mixture-cmd-norm[{i}]"] = 1.0

    def thrust(i: int) -> float:
        return f[f"propulsion/engine[{i}]/thrust-lbs"]

    def speeds(reverse: bool) -> list[list[float]]:
        for i in range(n):
            f[f"propulsion/engine[{i}]/reverser-angle-rad"] = math.pi if reverse else 0.0
        out: list[list[float]] = [[] for _ in range(n)]
        for v in FIT_SPEEDS_KT:
            _ic(f, rest, v * KT_TO_FPS)
            for i in range(n):
                out[i].append(thrust(i))
        _ic(f, rest, 0.0)
        for i in range(n):
            f[f"propulsion/engine[{i}]/reverser-angle-rad"] = 0.0
        return out

    levers(0.0)
    steps = int(round(SETTLE_S / SPOOL_DT_S))
    for _ in range(steps):
        f.run()
    idle = [thrust(i) for i in range(n)]
    idle_v = speeds(False)
    # run_ic re-initializes a running engine at its throttle on the next step: run the idle
    # out again before the step, so the response is the spool's own.
    for _ in range(steps):
        f.run()
    levers(1.0)
    t: list[float] = []
    resp: list[list[float]] = [[] for _ in range(n)]
    for k in range(int(round(SPOOL_RECORD_S / SPOOL_DT_S))):
        f.run()
        t.append((k + 1) * SPOOL_DT_S)
        for i in range(n):
            resp[i].append(thrust(i))
    if abs(f["velocities/u-fps"]) > 0.5:
        refuse(f"JSBSim's brakes did not hold the aircraft at full thrust (u {f['velocities/u-fps']:.2f} ft/s): "
               "cannot measure the static thrust")
    full = [thrust(i) for i in range(n)]
    # The step back to idle, on the same time base; then the levers at full again for the
    # speed runs (run_ic starts a running engine at its throttle).
    levers(0.0)
    down: list[list[float]] = [[] for _ in range(n)]
    for _ in t:
        f.run()
        for i in range(n):
            down[i].append(thrust(i))
    levers(1.0)
    fwd = speeds(False)
    rev = speeds(True)
    levers(0.0)
    for b in ("left", "right", "center"):
        f[f"fcs/{b}-brake-cmd-norm"] = 0.0
    return [EngineMeasure(idle[i], full[i], fwd[i], rev[i], idle_v[i], t, resp[i], down[i]) for i in range(n)]


def lapse_fit(m: EngineMeasure) -> float:
    """``k`` of ``T(V) = G (1 - k V)`` by least squares over :data:`FIT_SPEEDS_KT` with ``G`` the
    static full thrust: ``k = -sum(V (T/G - 1)) / sum(V^2)``, per ft/s."""
    vs = [v * KT_TO_FPS for v in FIT_SPEEDS_KT]
    g = m.max_lbf
    return -sum(v * (t / g - 1.0) for v, t in zip(vs, m.forward_lbf)) / sum(v * v for v in vs)


def reverse_efficiency(m: EngineMeasure, k: float) -> float:
    """``eta`` of the plant's full reverse ``-G (eta + k V)`` by least squares on JSBSim's full
    reverse over :data:`FIT_SPEEDS_KT`: the mean of ``-T_rev(V)/G - k V``."""
    vs = [v * KT_TO_FPS for v in FIT_SPEEDS_KT]
    g = m.max_lbf
    return sum(-t / g - k * v for v, t in zip(vs, m.reverse_lbf)) / len(vs)


def _first(ts: list[float], ys: list[float], hit: Any) -> float:
    return next((t for t, y in zip(ts, ys) if hit(y)), float("nan"))


def spool_fit(m: EngineMeasure) -> tuple[float, float, float, float]:
    """The plant's spool (a spool speed ramping at a constant rate, the thrust above idle as its
    square) fitted to JSBSim's throttle steps at rest: ``spool_up_s`` from the time the step up
    takes to 95 % of its rise (``T sqrt(0.95)``), ``spool_down_s`` from the time the step down takes
    to fall to 5 % of it (``T (1 - sqrt(0.05))``); and each model's rms difference from JSBSim's
    response as a fraction of the rise."""
    span = m.max_lbf - m.idle_lbf
    up = _first(m.step_t_s, m.step_lbf, lambda y: y >= m.idle_lbf + 0.95 * span) / math.sqrt(0.95)
    down = _first(m.step_t_s, m.down_lbf, lambda y: y <= m.idle_lbf + 0.05 * span) / (1.0 - math.sqrt(0.05))

    def rise(t: float) -> float:
        return min(1.0, t / up) ** 2

    def fall(t: float) -> float:
        return max(0.0, 1.0 - t / down) ** 2

    n = len(m.step_t_s)
    rms_up = math.sqrt(sum((y - (m.idle_lbf + span * rise(t))) ** 2 for t, y in zip(m.step_t_s, m.step_lbf)) / n) / span
    rms_down = math.sqrt(sum((y - (m.idle_lbf + span * fall(t))) ** 2 for t, y in zip(m.step_t_s, m.down_lbf)) / n) / span
    return up, down, rms_up, rms_down


ENGINE_NAMES = {2: ("left", "right")}
"""Names of a pair of engines by side (the scenario's ``[failures] reverser_inop`` names them)."""


def engine_tables(f: Fdm, rest: Rest, root: ET.Element, root_dir: Path, xml_path: str,
                  cg_in: tuple[float, float, float], notes: list[str]) -> list[list[Line]]:
    """The [[engines]] tables (none, said in ``notes``, when an engine is not a turbine on a direct
    thruster or the aircraft has none)."""
    th = parse_thrusters(root, root_dir, xml_path)
    if not th:
        return []
    bad = [t for t in th if t.engine_kind != "turbine_engine" or t.thruster_file != "direct"]
    if bad:
        notes.append("<propulsion>: engines not imported: " + ", ".join(
            f"engine[{t.index}] {t.engine_file!r} (<{t.engine_kind}> on a {t.thruster_file!r} thruster)" for t in bad)
            + "; only a <turbine_engine> on a direct thruster is (a turbofan); the tanks' initial fuel is in the mass")
        return []
    ms = measure_engines(f, rest, len(th))
    names: tuple[str, ...]
    if len(th) == 2 and th[0].xyz_in[1] < th[1].xyz_in[1]:
        names = ENGINE_NAMES[2]
    else:
        names = tuple(str(i + 1) for i in range(len(th)))
    fit = (f"least squares over {FIT_SPEEDS_KT[0]:g}-{FIT_SPEEDS_KT[-1]:g} kt in 10 kt steps of "
           "propulsion/engine[i]/thrust-lbs, run_ic at each airspeed (a running engine kept at its throttle)")
    out: list[list[Line]] = []
    for t, m, name in zip(th, ms, names):
        k = lapse_fit(m)
        eta = reverse_efficiency(m, k)
        up, down, rms_up, rms_down = spool_fit(m)
        v_hi = FIT_SPEEDS_KT[-1]
        x, y, z = t.xyz_in
        roll, pitch, yaw = t.orient_deg
        where = f"propulsion/engine[{t.index}] ({t.engine_file}, thruster {t.thruster_file})"
        lines = [
            Line("name", toml_string(name), f"{where}; named by side for the scenario's [failures]"),
            Line("kind", toml_string("turbofan"), f"<turbine_engine> {t.engine_file!r}: net thrust from JSBSim's tables"),
            Line("xn_ft", toml_float(-(x - cg_in[0]) / 12.0), f"thruster <location> {x:g}, {y:g}, {z:g} in, less inertia/cg-*-in (x aft)"),
            Line("yn_ft", toml_float((y - cg_in[1]) / 12.0), "thruster <location> y, right of the c.g."),
            Line("zn_ft", toml_float(-(z - cg_in[2]) / 12.0), "thruster <location> z (up -> below the c.g.)"),
            Line("thrust_pitch_deg", toml_float(pitch), f"thruster <orient> pitch (roll {roll:g} deg does not move the line)"),
            Line("thrust_yaw_deg", toml_float(yaw), "thruster <orient> yaw"),
            Line("thrust_max_lbf", toml_float(m.max_lbf), "propulsion/engine[i]/thrust-lbs at rest, throttle 1, "
                 f"after {SPOOL_RECORD_S:g} s (JSBSim at {m.forward_lbf[-1]:.0f} lbf at {v_hi:g} kt)"),
            Line("thrust_idle_lbf", toml_float(m.idle_lbf), f"thrust-lbs at rest, throttle 0, after {SETTLE_S:g} s (JSBSim's idle "
                 f"at {v_hi:g} kt: {m.idle_at_speed_lbf[-1]:.0f} lbf; its own variation with speed is not carried)"),
            Line("thrust_lapse_per_fps", toml_float(k), "T = G (1 - k V) at throttle 1, " + fit),
            Line("power_max_hp", "0.0", "a turbofan"),
            Line("propeller_efficiency", "0.0", "a turbofan"),
            Line("spool_up_s", toml_float(up), "95 % of JSBSim's thrust-lbs rise after a throttle step 0 -> 1 at rest at "
                 f"spool_up_s sqrt(0.95) (the plant's spool speed ramps, thrust above idle as its square); the "
                 f"square law is {100 * rms_up:.1f} % rms of the rise off JSBSim's response over {SPOOL_RECORD_S:g} s"),
            Line("spool_down_s", toml_float(down), "JSBSim's thrust-lbs back within 5 % of idle after the step 1 -> 0 at "
                 f"spool_down_s (1 - sqrt(0.05)); the square law {100 * rms_down:.1f} % rms of the rise off it"),
            Line("reverser", "true", f"a direct thruster: JSBSim reverses it by propulsion/engine[{t.index}]/reverser-angle-rad"),
            Line("reverse_efficiency", toml_float(eta), "least squares of -T_rev(V)/G - k V (the plant's full reverse "
                 f"-G (eta + k V)) with reverser-angle-rad = pi at throttle 1, {fit}; JSBSim turns the whole net thrust "
                 f"back ({-m.reverse_lbf[0]:.0f} lbf at rest)"),
            Line("reverse_deploy_s", toml_float(REVERSE_DEPLOY_S), "ASSUMED: JSBSim's reverser has no travel time (the "
                 "angle is set at once); ~2 s is the order of a transport's translating sleeves, no source at hand"),
            Line("reverse_rudder_loss", toml_float(REVERSE_RUDDER_LOSS), "ASSUMED 0, as JSBSim: its aerodynamics have no "
                 "reverser-efflux term on the rudder"),
        ]
        out.append(lines)
    return out


def spoiler_channel(root: ET.Element) -> bool:
    """Whether an FCS component writes ``fcs/spoiler-pos-norm`` (the ground spoilers' position)."""
    for fc in root.findall("flight_control") + root.findall("system"):
        for out in fc.iter("output"):
            if (out.text or "").strip() == "fcs/spoiler-pos-norm":
                return True
    return False


def spoiler_table(f: Fdm, probe: Probe, s: State, root: ET.Element, notes: list[str]) -> list[Line]:
    """The [spoilers] keys: JSBSim's coefficient increments at ``s`` between fcs/spoiler-pos-norm 0
    and 1, and the FCS's travel time; none (said in ``notes``) without a ground-spoiler channel."""
    if not spoiler_channel(root) or not f.has("fcs/spoiler-cmd-norm"):
        return []
    f.fdm.set_dt(SPOOL_DT_S)

    def settle(cmd: float) -> tuple[int, dict[str, float]]:
        f["fcs/spoiler-cmd-norm"] = cmd
        for n in range(1, 10_000):
            probe.set_state(s)
            if abs(f["fcs/spoiler-pos-norm"] - cmd) < 1e-9:
                return n, probe.coeffs(s)
        refuse(f"fcs/spoiler-cmd-norm {cmd:g}: fcs/spoiler-pos-norm did not reach it")

    _, c0 = settle(0.0)
    _, c1 = settle(1.0)
    settle(0.0)
    # The travel time by stepping (run_ic advances the FCS more than one step).
    f["fcs/spoiler-cmd-norm"] = 1.0
    steps = 0
    while f["fcs/spoiler-pos-norm"] < 1.0 - 1e-9:
        f.run()
        steps += 1
        if steps > 30.0 / SPOOL_DT_S:
            refuse("fcs/spoiler-cmd-norm 1: fcs/spoiler-pos-norm did not reach 1 in 30 s")
    settle(0.0)
    deploy = steps * SPOOL_DT_S
    d = {k: c1[k] - c0[k] for k in ("CL", "CD", "Cm")}
    at = (f"at the import state (alpha {math.degrees(math.atan2(s.w, s.u)):.2f} deg, on the gear): "
          "fcs/spoiler-pos-norm 1 less 0")
    if d["CL"] > 0.0 or d["CD"] < 0.0:
        refuse(f"JSBSim's ground spoilers raise lift ({d['CL']:.4g}) or cut drag ({d['CD']:.4g}): not spoilers")
    notes.append("[spoilers]: increments at the import state only; JSBSim's are a lift factor (kCLsp) and a "
                 "drag term, so at another alpha or flap setting its lift increment differs; the flight spoilers "
                 "(fcs/speedbrake-*) are not imported")
    return [
        Line("cl_full", toml_float(d["CL"]), "forces/fwz-aero-lbs/(qS) " + at),
        Line("cd_full", toml_float(d["CD"]), "forces/fwx-aero-lbs/(qS) " + at + " (the induced drag's change in it)"),
        Line("cm_full", toml_float(d["Cm"]), "moments/m-aero-lbsft/(qSc) " + at),
        Line("deploy_s", toml_float(deploy), "steps of 1/120 s JSBSim's FCS takes to move fcs/spoiler-pos-norm "
             "0 -> 1 (its <kinematic> traverse or rate limit)"),
    ]
