"""The [aero.sideslip] and [aero.alpha] tables of ``rollout-jsbsim import`` against JSBSim.

The independent path: a fresh JSBSim FGFDMExec (not the importer's, which has stepped its FCS)
set to each state here and its body forces and moments read, against the plant's aerodynamic
formula (plant/src/aero.rs with the tables as the aircraft-file format defines them),
evaluated here on the imported file: :func:`plant_static_loads`, written from the format and
plant/src/aero.rs, not from the importer. Where the Rust loader knows the tables, the same
is checked through ``rollout.Sim`` (the plant itself, from its accelerations).
"""

from __future__ import annotations

import json
import math
import subprocess
import sys
import tomllib
from pathlib import Path
from typing import Any

import numpy as np
import pytest

jsbsim = pytest.importorskip("jsbsim")

TOOL = Path(sys.executable).parent / "rollout-jsbsim"
RHO = 0.0023769  # plant/src/units.rs RHO_SL_SLUG_PER_FT3 (JSBSim's at sea level, 0.00237689)
SPEED_KT = 30.0
KT = 1.6878098571011957


def import_file(name: str, out: Path, *extra: str) -> dict[str, Any]:
    """``rollout-jsbsim import NAME`` at :data:`SPEED_KT`, parsed; with the header's rest pitch
    and height."""
    p = subprocess.run([str(TOOL), "import", name, "--out", str(out), "--speed-kt", str(SPEED_KT), *extra],
                       capture_output=True, text=True, timeout=300)
    assert p.returncode == 0, p.stderr
    text = out.read_text()
    doc = tomllib.loads(text)
    head = next(line for line in text.splitlines() if "rest pitch" in line)
    doc["_rest"] = (float(head.split("rest pitch ")[1].split(" deg")[0]), float(head.split("h-agl ")[1].split(" ft")[0]))
    doc["_text"] = text
    doc["_file"] = out
    return doc


# -- the plant's formula, from the format (docs/jsbsim.md, "Aerodynamic tables") and aero.rs --

def _odd(table: list[float], bps: list[float], b_deg: float) -> float:
    """An odd sideslip column at ``b_deg``: linear in |beta| within the breakpoints, the
    lifting shape scaled to meet the last beyond them, mirrored tail-first."""
    a = abs(b_deg)
    if a > 90.0:
        a = 180.0 - a
    end = bps[-1]
    if a <= end:
        v = float(np.interp(a, bps, table))
    else:
        e = math.radians(end)
        v = table[-1] * math.sin(math.radians(a)) * math.cos(math.radians(a)) / (math.sin(e) * math.cos(e))
    return v if b_deg >= 0.0 else -v


def plant_static_loads(doc: dict[str, Any], u: float, v: float, w: float) -> tuple[np.ndarray, np.ndarray]:
    """The plant's aerodynamic force (lbf) and moment (ft lbf), body axes, at air velocity
    (u, v, w) ft/s, no rates, controls neutral, no spoilers."""
    a = doc["aero"]
    s, b, c = a["wing_area_ft2"], a["span_ft"], a["chord_ft"]
    speed = math.sqrt(u * u + v * v + w * w)
    sym = math.hypot(u, w)
    q, q_sym = 0.5 * RHO * speed ** 2, 0.5 * RHO * sym ** 2
    sin_b = v / speed
    beta_deg = math.degrees(math.atan2(v, sym if u >= 0 else -sym))
    lifting = sin_b * sym / speed
    alpha = math.atan2(w, abs(u))
    ss, al = a.get("sideslip"), a.get("alpha")
    if al is not None and "cl" in al:
        cl = float(np.interp(math.degrees(alpha), al["alpha_deg"], al["cl"]))
    else:
        cl = a["cl"] + a["cl_alpha_per_rad"] * max(min(alpha, math.radians(20)), -math.radians(20))
    if al is not None and "cd" in al:
        cd = float(np.interp(math.degrees(alpha), al["alpha_deg"], al["cd"]))
    else:
        cd = a["cd0"] + a["cd_k"] * cl * cl
    if al is not None and "cm" in al:
        cm = float(np.interp(math.degrees(alpha), al["alpha_deg"], al["cm"]))
    else:
        cm = a["cm0"] + a["cm_alpha_per_rad"] * alpha
    if ss is not None and "cd" in ss:
        ab = abs(beta_deg)
        cd += float(np.interp(180.0 - ab if ab > 90.0 else ab, ss["beta_deg"], ss["cd"]))
    def side(key: str) -> float:
        if ss is not None and key in ss:
            return _odd(ss[key], ss["beta_deg"], beta_deg)
        return a[f"{key}_beta_per_rad"] * lifting
    cy, cn, croll = side("cy"), side("cn"), side("croll")
    cross = sum(p["cd"] * p["area_ft2"] * v * abs(v) for p in a.get("side_parts", []))
    cross_m = sum(p["cd"] * p["area_ft2"] * v * abs(v) * p["xn_ft"] for p in a.get("side_parts", []))
    fore = -1.0 if u < 0 else 1.0
    lift_dir = np.array([fore * w / sym, 0.0, -abs(u) / sym])
    drag = -0.5 * RHO * s * cd * sym * np.array([u, 0.0, w])
    force = drag + q_sym * s * cl * lift_dir + np.array([0.0, q * s * cy - 0.5 * RHO * cross, 0.0])
    moment = np.array([q * s * b * croll, q_sym * s * c * cm, q * s * b * cn - 0.5 * RHO * cross_m])
    y = a.get("ref_yn_ft", 0.0)  # the forces act at (0, y, 0): (y Fz, 0, -y Fx) about the c.g.
    moment += np.array([y * force[2], 0.0, -y * force[0]])
    return force, moment


# -- JSBSim, fresh --

class Jsb:
    """A fresh FGFDMExec of ``name`` with its commands at zero, probed at states on the gear."""

    def __init__(self, name: str, rest: tuple[float, float], flaps: float = 0.0) -> None:
        self.f = jsbsim.FGFDMExec(str(jsbsim.get_default_root_dir()))
        self.f.set_debug_level(0)
        self.f.set_dt(1.0 / 120.0)
        assert self.f.load_model(name)
        self.f.disable_output()
        self.theta, self.h = rest
        for k in ("fcs/throttle-cmd-norm", "fcs/mixture-cmd-norm"):
            try:
                self.f[k] = 0.0
            except KeyError:
                pass
        # The accelerations held at zero: a probe on the gear at a lift that is not the rolling
        # aircraft's would accelerate, and JSBSim's alpha-dot terms read that (docs/jsbsim.md).
        self.f["forces/hold-down"] = 1.0
        if flaps:
            self.f["fcs/flap-cmd-norm"] = flaps
        # Each run_ic steps the FCS once: run its actuators out (c172x's elevator lags to its bias).
        surfaces = ("fcs/elevator-pos-rad", "fcs/rudder-pos-rad", "fcs/left-aileron-pos-rad", "fcs/flap-pos-norm")
        last = None
        for _ in range(20000):
            self.loads(50.0, 0.0, 0.0)
            now = [self.f[k] for k in surfaces]
            if now == last:
                break
            last = now

    def loads(self, u: float, v: float, w: float) -> tuple[np.ndarray, np.ndarray]:
        """JSBSim's aerodynamic body force and moment (about the c.g.) at body velocity (u, v, w),
        scaled to the plant's dynamic pressure (JSBSim's air at the c.g.'s 4 ft is 1.2e-4 thinner
        than the plant's sea-level :data:`RHO`): its coefficients on the plant's q."""
        f = self.f
        f["ic/h-agl-ft"], f["ic/theta-deg"], f["ic/phi-deg"], f["ic/psi-true-deg"] = self.h, self.theta, 0.0, 0.0
        f["ic/u-fps"], f["ic/v-fps"], f["ic/w-fps"] = u, v, w
        f["ic/p-rad_sec"] = f["ic/q-rad_sec"] = f["ic/r-rad_sec"] = 0.0
        assert f.run_ic()
        k = 0.5 * RHO * (u * u + v * v + w * w) / f["aero/qbar-psf"]
        return (k * np.array([f["forces/fbx-aero-lbs"], f["forces/fby-aero-lbs"], f["forces/fbz-aero-lbs"]]),
                k * np.array([f["moments/l-aero-lbsft"], f["moments/m-aero-lbsft"], f["moments/n-aero-lbsft"]]))


def velocity(alpha_deg: float, beta_deg: float, speed: float) -> tuple[float, float, float]:
    a, b = math.radians(alpha_deg), math.radians(beta_deg)
    return speed * math.cos(a) * math.cos(b), speed * math.sin(b), speed * math.sin(a) * math.cos(b)


@pytest.fixture(scope="module")
def c172x(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Any]:
    # Without [[engines]]: the plant's loads below are the aerodynamics' alone.
    doc = import_file("c172x", tmp_path_factory.mktemp("aero") / "c172x.toml", "--no-systems")
    return doc


def _compare(doc: dict[str, Any], jsb: Jsb, alpha_deg: float, beta_deg: float) -> dict[str, float]:
    """Plant minus JSBSim at one state, over q S (force) and q S b (moments): the drag (along
    the velocity in the plane of symmetry), the lift (normal to it), the side force, the rolling,
    pitching and yawing moments. JSBSim's side force, rolling and yawing moments at zero
    sideslip (the c172x's 0.0037 of rolling moment) are taken off both: the plant has no such
    term but its reference point's (``ref_yn_ft``), which the comparison at sideslip keeps."""
    speed = SPEED_KT * KT
    u, v, w = velocity(alpha_deg, beta_deg, speed)
    fp, mp = plant_static_loads(doc, u, v, w)
    _, mp0 = plant_static_loads(doc, *velocity(alpha_deg, 0.0, speed))
    fj, mj = jsb.loads(u, v, w)
    f0, m0 = jsb.loads(*velocity(alpha_deg, 0.0, speed))
    fj[1] -= f0[1]
    mj[0] -= m0[0]
    mj[2] -= m0[2]
    mp[0] -= mp0[0]
    mp[2] -= mp0[2]
    a = doc["aero"]
    qs = 0.5 * RHO * speed ** 2 * a["wing_area_ft2"]
    sym = math.hypot(u, w)
    drag = lambda F: -(F[0] * u + F[2] * w) / sym
    lift = lambda F: (F[0] * w - F[2] * u) / sym
    return {"drag": (drag(fp) - drag(fj)) / qs, "lift": (lift(fp) - lift(fj)) / qs, "side": (fp[1] - fj[1]) / qs,
            "roll": (mp[0] - mj[0]) / (qs * a["span_ft"]), "pitch": (mp[1] - mj[1]) / (qs * a["chord_ft"]),
            "yaw": (mp[2] - mj[2]) / (qs * a["span_ft"]), "cd_jsb": drag(fj) / qs,
            "side_jsb": fj[1] / qs, "roll_jsb": mj[0] / (qs * a["span_ft"]), "yaw_jsb": mj[2] / (qs * a["span_ft"])}


def test_c172x_sideslip_table_reproduces_jsbsim_at_its_breakpoints(c172x: dict[str, Any]) -> None:
    ss = c172x["aero"]["sideslip"]
    jsb = Jsb("c172x", c172x["_rest"])
    theta = c172x["_rest"][0]
    assert ss["beta_deg"][0] == 0.0 and all(b2 > b1 for b1, b2 in zip(ss["beta_deg"], ss["beta_deg"][1:]))
    ds = {b: _compare(c172x, jsb, theta, b) for b in ss["beta_deg"]}
    for b, d in ds.items():
        # The drag along the plane of symmetry (what decelerates the aircraft) and the tabulated
        # columns: JSBSim's to round-off at the breakpoints (6 digits written); a column not
        # tabulated within the importer's criterion, 2 % of JSBSim's largest value over the range.
        assert abs(d["drag"]) < 5e-5, (b, d)
        # The rolling moment also carries the reference point's arm times the lift the plant's
        # form misses in sideslip (cos^2 beta of JSBSim's, docs/jsbsim.md: not carried).
        y_arm = abs(c172x["aero"].get("ref_yn_ft", 0.0)) / c172x["aero"]["span_ft"]
        for what, col in (("side", "cy"), ("roll", "croll"), ("yaw", "cn")):
            tol = 5e-5 if col in ss else 0.02 * max(abs(x[f"{what}_jsb"]) for x in ds.values())
            if what == "roll":
                tol += y_arm * abs(d["lift"])
            assert abs(d[what]) < tol, (b, what, d)
    # Between the breakpoints the linear interpolation holds JSBSim's drag to 2 % of its rise.
    rise = _compare(c172x, jsb, theta, ss["beta_deg"][-1])["cd_jsb"] - _compare(c172x, jsb, theta, 0.0)["cd_jsb"]
    for b1, b2 in zip(ss["beta_deg"], ss["beta_deg"][1:]):
        d = _compare(c172x, jsb, theta, 0.5 * (b1 + b2))
        assert abs(d["drag"]) < 0.02 * rise, (b1, b2, d)


def test_c172x_drag_rises_with_sideslip_as_jsbsim_s_cdbeta_says(c172x: dict[str, Any]) -> None:
    # JSBSim's c172x has CDbeta = 0.17 |beta| (aero/coefficient/CDbeta, x qbar-area): the
    # increment the plant now has is positive and near that slope at small sideslip (where the
    # projection on the plane of symmetry barely moves it).
    ss = c172x["aero"]["sideslip"]
    i = ss["beta_deg"].index(2.0)
    per_rad = ss["cd"][i] / math.radians(2.0)
    assert 0.15 < per_rad < 0.18
    assert all(x > 0 for x in ss["cd"][1:])


def test_c172x_alpha_table_reproduces_jsbsim_lift_drag_and_moment(c172x: dict[str, Any]) -> None:
    al = c172x["aero"]["alpha"]
    jsb = Jsb("c172x", c172x["_rest"])
    assert al["alpha_deg"][0] == -5.0 and al["alpha_deg"][-1] == 20.0
    for a in al["alpha_deg"]:
        d = _compare(c172x, jsb, a, 0.0)
        # The lift to 2e-4: the header's rest height, rounded to 1e-3 ft, moves JSBSim's ground
        # effect by up to 1e-4 of CL here.
        assert abs(d["lift"]) < 2e-4 and abs(d["drag"]) < 5e-5 and abs(d["pitch"]) < 5e-5, (a, d)
    # The plant without the table (its linear lift held at 20 deg) misses JSBSim's stall by more
    # than the criterion's 0.05 in CL: why the table is there.
    a = c172x["aero"]
    cl20 = a["cl"] + a["cl_alpha_per_rad"] * math.radians(20)
    assert abs(cl20 - al["cl"][-1]) > 0.05


def test_side_columns_follow_the_stated_criterion(c172x: dict[str, Any]) -> None:
    # Recomputed here from a fresh JSBSim: a column is tabulated when the derivative model
    # (C_beta sin(beta)|cos(beta)| plus the cross-flow part) misses JSBSim by more than 2 % of
    # JSBSim's largest value over the breakpoints.
    a = c172x["aero"]
    ss = a["sideslip"]
    jsb = Jsb("c172x", c172x["_rest"])
    theta = c172x["_rest"][0]
    speed = SPEED_KT * KT
    qs = 0.5 * RHO * speed ** 2 * a["wing_area_ft2"]
    parts = a.get("side_parts", [])
    f0, m0 = jsb.loads(*velocity(theta, 0.0, speed))
    worst = {"cy": [0.0, 0.0], "cn": [0.0, 0.0], "croll": [0.0, 0.0]}
    for bd in ss["beta_deg"]:
        b = math.radians(bd)
        fj, mj = jsb.loads(*velocity(theta, bd, speed))
        sb2 = math.sin(b) * abs(math.sin(b))
        cross = -sum(p["cd"] * p["area_ft2"] for p in parts) * sb2 / a["wing_area_ft2"]
        cross_n = -sum(p["cd"] * p["area_ft2"] * p["xn_ft"] for p in parts) * sb2 / (a["wing_area_ft2"] * a["span_ft"])
        lift = math.sin(b) * abs(math.cos(b))
        j = {"cy": (fj[1] - f0[1]) / qs, "cn": (mj[2] - m0[2]) / (qs * a["span_ft"]), "croll": (mj[0] - m0[0]) / (qs * a["span_ft"])}
        model = {"cy": a["cy_beta_per_rad"] * lift + cross, "cn": a["cn_beta_per_rad"] * lift + cross_n,
                 "croll": a["croll_beta_per_rad"] * lift}
        for k in worst:
            worst[k][0] = max(worst[k][0], abs(model[k] - j[k]))
            worst[k][1] = max(worst[k][1], abs(j[k]))
    for k, (err, peak) in worst.items():
        if err > 0.025 * peak:
            assert k in ss, (k, err, peak)
        elif err < 0.015 * peak:
            assert k not in ss, (k, err, peak)
    # c172x: its roll with sideslip is far from the lifting shape (9-10 %), its side force within 1 %.
    assert "croll" in ss and "cy" not in ss


def test_c172x_pitch_damping_is_the_xml_s_cmq_and_cmadot(c172x: dict[str, Any]) -> None:
    # On the runway alpha-dot = q: c172x.xml's Cmq -12.4 and Cmadot -5.2 (each x qbar S cbar
    # ci2vel), -17.6 together; its lift's CLq and CLadot at the arm from the aero reference point
    # to the c.g. make the 2 % left.
    assert abs(c172x["aero"]["cm_q_per_rad"] / -17.6 - 1.0) < 0.03


def test_a_negative_lift_slope_at_the_ground_attitude_imports_with_the_table(tmp_path: Path) -> None:
    # p51d rests tail-down past its lift peak in ground effect: JSBSim's slope there is negative
    # (outside the file's old 0..10: the refusal of before); the table carries the shape and the
    # key is the slope there, the line through JSBSim's lift at the ground attitude.
    doc = import_file("p51d", tmp_path / "p51d.toml")
    a = doc["aero"]
    assert "alpha" in a
    al = a["alpha"]
    theta = doc["_rest"][0]
    assert -10.0 < a["cl_alpha_per_rad"] < 0.0
    jsb = Jsb("p51d", doc["_rest"])
    speed = SPEED_KT * KT
    f0, _ = jsb.loads(*velocity(theta, 0.0, speed))
    u, _, w = velocity(theta, 0.0, speed)
    cl_rest = (f0[0] * w - f0[2] * u) / speed / (0.5 * RHO * speed ** 2 * a["wing_area_ft2"])
    assert abs(a["cl"] + a["cl_alpha_per_rad"] * math.radians(theta) - cl_rest) < 1e-3
    i = min(range(len(al["alpha_deg"])), key=lambda k: abs(al["alpha_deg"][k] - theta))
    assert al["cl"][i + 1] < al["cl"][i - 1]  # JSBSim's lift falls with alpha there
    for ad in al["alpha_deg"]:
        d = _compare(doc, jsb, ad, 0.0)
        assert abs(d["lift"]) < 2e-4 and abs(d["drag"]) < 5e-5, (ad, d)


# -- the plant itself: rollout.Sim's accelerations over one step from a touchdown --

G_FPS2 = 32.174049  # plant/src/units.rs
PROBE = """\
name = "aero_probe"
description = "the plant's aerodynamic loads from its accelerations (python/tests/test_jsbsim_aero.py)"
aircraft = {aircraft}
aircraft_set = []
pilot = "unused.toml"
dt_s = {dt!r}
duration_s = 1.0
output_every_steps = 1

[touchdown]
airspeed_fps = {speed!r}
sink_fps = 0.0
crab_deg = {crab!r}
track_deg = 0.0
pitch_deg = {pitch!r}
bank_deg = 0.0
y_ft = 0.0
x_ft = 0.0
"""


def _rotate_to_body(q: tuple[float, float, float, float], x: np.ndarray) -> np.ndarray:
    """The runway-frame vector ``x`` in body axes, for the attitude quaternion ``q`` (w, x, y, z;
    body to runway frame)."""
    w, a, b, c = q
    r = np.array([[1 - 2 * (b * b + c * c), 2 * (a * b - w * c), 2 * (a * c + w * b)],
                  [2 * (a * b + w * c), 1 - 2 * (a * a + c * c), 2 * (b * c - w * a)],
                  [2 * (a * c - w * b), 2 * (b * c + w * a), 1 - 2 * (a * a + b * b)]])
    return r.T @ x


def rollout_loads(doc: dict[str, Any], tmp: Path, alpha_deg: float, beta_deg: float, speed: float,
                  dt: float = 1e-5) -> tuple[np.ndarray, np.ndarray, tuple[float, float, float]]:
    """The plant's aerodynamic force and moment near body alpha ``alpha_deg`` and sideslip
    ``beta_deg``, from rollout.Sim: a touchdown crabbed by the sideslip (track along the runway,
    no sink: the mains just touch, unloaded) at the pitch nearest ``alpha_deg``, in 0.5 deg
    steps, at which the mains touch first, a vertical wind that brings the air's angle to ``alpha_deg``, one step of
    ``dt``, and the force and moment its accelerations need, less gravity; with the air velocity
    (u, v, w) in body axes that the plant saw. (Over the step the mains' dampers take up the
    sink the step starts: c172x's carry 0.6 lbf after 1e-4 s, 0.06 lbf after the smallest step
    1e-5 s, which this neglects.)"""
    import rollout
    from rollout.jsbsim.common import SCENARIO_TAIL
    p = tmp / "probe.toml"
    tries = sorted((alpha_deg + 0.5 * k for k in range(-60, 61) if -10.0 <= alpha_deg + 0.5 * k <= 20.0),
                   key=lambda x: abs(x - alpha_deg))
    for pitch in tries:
        p.write_text(PROBE.format(aircraft=json.dumps(str(doc["_file"])), dt=dt, speed=speed, crab=-beta_deg,
                                  pitch=pitch) + SCENARIO_TAIL.format(wind_fps=0.0))
        try:
            sim = rollout.Sim(p, [])
            break
        except rollout.RolloutError as e:
            if "would touch first" not in str(e):
                raise
    else:
        raise AssertionError(f"no touchdown pitch within -10..20 deg has the mains touch first ({alpha_deg} deg)")
    th, ta = math.radians(pitch), math.tan(math.radians(alpha_deg))
    pre = sim.state()
    # A wind wd down is (-wd sin(theta), 0, wd cos(theta)) in body axes, wings level.
    sim.apply_wind(wind_z_fps=(pre["w_fps"] - pre["u_fps"] * ta) / (math.cos(th) + math.sin(th) * ta))
    s0 = sim.state()
    sim.advance(1)
    s1 = sim.state()
    m = doc["mass"]
    v0 = np.array([s0["u_fps"], s0["v_fps"], s0["w_fps"]])
    v1 = np.array([s1["u_fps"], s1["v_fps"], s1["w_fps"]])
    w1 = np.radians([s1["roll_rate_dps"], s1["pitch_rate_dps"], s1["yaw_rate_dps"]])
    q0 = (s0["quat_w"], s0["quat_x"], s0["quat_y"], s0["quat_z"])
    wind = _rotate_to_body(q0, np.array([s0["wind_x_fps"], s0["wind_y_fps"], s0["wind_z_fps"]]))
    accel = (v1 - v0) / dt + np.cross(0.5 * w1, 0.5 * (v0 + v1))
    gravity = _rotate_to_body(q0, np.array([0.0, 0.0, G_FPS2]))
    force = m["mass_slug"] * (accel - gravity)
    inertia = np.array([[m["ixx_slug_ft2"], 0.0, -m["ixz_slug_ft2"]], [0.0, m["iyy_slug_ft2"], 0.0],
                        [-m["ixz_slug_ft2"], 0.0, m["izz_slug_ft2"]]])
    air = v0 - wind
    return force, inertia @ (w1 / dt), (float(air[0]), float(air[1]), float(air[2]))


def test_the_plant_reproduces_jsbsim_s_loads_at_the_breakpoints(c172x: dict[str, Any], tmp_path: Path) -> None:
    # rollout's plant on the imported file against a fresh JSBSim, at the sideslip breakpoints at
    # the ground attitude and at angles of attack of the table: the drag along the plane of
    # symmetry, the side force, the yawing and rolling moments, and at the alpha breakpoints the
    # lift and pitching moment.
    a = c172x["aero"]
    speed = SPEED_KT * KT
    qs = 0.5 * RHO * speed ** 2 * a["wing_area_ft2"]
    theta = c172x["_rest"][0]
    jsb = Jsb("c172x", c172x["_rest"])
    states = [(theta, b) for b in a["sideslip"]["beta_deg"]] + [(al, 0.0) for al in (-4.0, 2.0, 6.0, 10.0, 16.0)]
    # JSBSim's largest rolling and yawing moment increments over the sideslip breakpoints.
    max_moment = np.zeros(3)
    for b in a["sideslip"]["beta_deg"]:
        mb = jsb.loads(*velocity(theta, b, speed))[1] - jsb.loads(*velocity(theta, 0.0, speed))[1]
        max_moment = np.maximum(max_moment, np.abs(mb))
    for alpha_deg, beta_deg in states:
        fr, mr, (u, v, w) = rollout_loads(c172x, tmp_path, alpha_deg, beta_deg, speed)
        air = math.sqrt(u * u + v * v + w * w)
        sym = math.hypot(u, w)
        assert abs(math.degrees(math.atan2(w, u)) - alpha_deg) < 1e-6 and abs(math.degrees(math.atan2(v, sym)) - beta_deg) < 0.01
        fj, mj = jsb.loads(u, v, w)
        f0, m0 = jsb.loads(*velocity(alpha_deg, 0.0, air))
        # At zero sideslip the plant's only rolling and yawing moment is its reference point's.
        _, mr0, _ = rollout_loads(c172x, tmp_path, alpha_deg, 0.0, speed)
        mr = mr - np.array([mr0[0], 0.0, mr0[2]])
        drag = lambda F: -(F[0] * u + F[2] * w) / sym
        lift = lambda F: (F[0] * w - F[2] * u) / sym
        assert abs(drag(fr) - drag(fj)) < 2e-4 * qs, (alpha_deg, beta_deg, drag(fr), drag(fj))
        assert abs(fr[1] - (fj[1] - f0[1])) < 0.02 * 0.135 * qs, (alpha_deg, beta_deg, fr[1], fj[1])
        # A tabulated moment to 2e-4; one not tabulated within the importer's criterion, 2 % of
        # JSBSim's largest over the range (docs/jsbsim.md); the rolling moment also carries the
        # reference point's arm times the lift the plant's form misses in sideslip.
        ss = a["sideslip"]
        big = 0.02 * max_moment
        tol_n = 2e-4 * qs * a["span_ft"] if "cn" in ss else big[2]
        tol_l = (2e-4 * qs * a["span_ft"] if "croll" in ss else big[0]) + \
            abs(a.get("ref_yn_ft", 0.0)) * abs(lift(fr) - lift(fj))
        assert abs(mr[2] - (mj[2] - m0[2])) < tol_n, (alpha_deg, beta_deg, mr[2], mj[2])
        assert abs(mr[0] - (mj[0] - m0[0])) < tol_l, (alpha_deg, beta_deg, mr[0], mj[0])
        if alpha_deg in a["alpha"]["alpha_deg"]:  # the lift and moment at the alpha table's breakpoints
            assert abs(lift(fr) - lift(fj)) < 5e-4 * qs, (alpha_deg, lift(fr), lift(fj))
            assert abs(mr[1] - mj[1]) < 5e-4 * qs * a["chord_ft"], (alpha_deg, mr[1], mj[1])
