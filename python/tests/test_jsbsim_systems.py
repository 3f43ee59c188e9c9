"""``rollout-jsbsim import``'s [[engines]] and [spoilers] (issue 33, item 7) against JSBSim's own
numbers, measured here independently of the importer's code (JSBSim run directly, the XML read
directly): the thrusters' positions, the static thrust, the plant's thrust model at speeds JSBSim
is asked about here, full reverse, the spool's impulse, the spoilers' lift factor and travel
time from the XML; and the landing configuration's lift against JSBSim's at an alpha inside its
fit range."""

from __future__ import annotations

import math
import subprocess
import sys
import tomllib
import xml.etree.ElementTree as ET
from pathlib import Path
from typing import Any

import pytest

jsbsim = pytest.importorskip("jsbsim")

TOOL = Path(sys.executable).parent / "rollout-jsbsim"
JSB_ROOT = Path(jsbsim.get_default_root_dir())
XML_737 = JSB_ROOT / "aircraft" / "737" / "737.xml"
KT = 1.6878098571011957


def run_import(out: Path, *extra: str) -> dict[str, Any]:
    p = subprocess.run([str(TOOL), "import", "737", "--out", str(out), *extra], capture_output=True, text=True,
                       timeout=300)
    assert p.returncode == 0, p.stderr
    return tomllib.loads(out.read_text())


@pytest.fixture(scope="module")
def b737(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Any]:
    return run_import(tmp_path_factory.mktemp("jsb") / "737.toml")


@pytest.fixture(scope="module")
def b737_landing(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Any]:
    return run_import(tmp_path_factory.mktemp("jsb") / "737_landing.toml", "--landing")


class Jsb:
    """JSBSim's 737 at rest on its gear, engines running, brakes on."""

    def __init__(self) -> None:
        f = jsbsim.FGFDMExec(str(JSB_ROOT))
        f.set_debug_level(0)
        assert f.load_model("737")
        f.disable_output()
        f.disable_input()
        f.set_dt(1.0 / 120.0)
        self.f = f
        self.ic(0.0)
        f["propulsion/set-running"] = -1
        for b in ("left", "right", "center"):
            f[f"fcs/{b}-brake-cmd-norm"] = 1.0

    def ic(self, v_fps: float) -> None:
        f = self.f
        f["ic/h-agl-ft"] = 3.7
        f["ic/theta-deg"] = 0.45
        f["ic/u-fps"], f["ic/v-fps"], f["ic/w-fps"] = v_fps, 0.0, 0.0
        f.run_ic()

    def throttle(self, x: float, seconds: float) -> list[float]:
        f = self.f
        out = []
        for i in range(2):
            f[f"fcs/throttle-cmd-norm[{i}]"] = x
            f[f"fcs/mixture-cmd-norm[{i}]"] = 1.0
        for _ in range(int(seconds * 120)):
            f.run()
            out.append(f["propulsion/engine[0]/thrust-lbs"])
        return out


def test_the_engines_sit_at_the_xml_s_thrusters_and_are_named_by_side(b737: dict[str, Any]) -> None:
    root = ET.parse(XML_737).getroot()
    cg_x = jsb_cg_x_in()
    engines = b737["engines"]
    assert [e["name"] for e in engines] == ["left", "right"]
    for e, el in zip(engines, root.findall("propulsion/engine")):
        loc = el.find("thruster/location")
        assert loc is not None and loc.get("unit") == "IN"
        x, y = float(loc.findtext("x") or 0), float(loc.findtext("y") or 0)
        assert e["yn_ft"] == pytest.approx(y / 12.0, abs=1e-3)
        assert e["xn_ft"] == pytest.approx(-(x - cg_x) / 12.0, abs=1e-3)
        assert e["kind"] == "turbofan" and e["reverser"] is True
    # The pair is symmetric about the c.g.: the thrust of equal engines yaws nothing.
    assert engines[0]["yn_ft"] == pytest.approx(-engines[1]["yn_ft"])


def jsb_cg_x_in() -> float:
    """JSBSim's c.g. x (structural, in) after loading and the initial condition."""
    f = jsbsim.FGFDMExec(str(JSB_ROOT))
    f.set_debug_level(0)
    f.load_model("737")
    f["ic/h-agl-ft"] = 20.0
    f.run_ic()
    return float(f["inertia/cg-x-in"])


def test_static_thrust_lapse_and_reverse_follow_jsbsim_within_the_plant_s_model(b737: dict[str, Any]) -> None:
    e = b737["engines"][0]
    j = Jsb()
    idle = j.throttle(0.0, 20.0)[-1]
    full = j.throttle(1.0, 20.0)[-1]
    # The static figures are JSBSim's.
    assert e["thrust_idle_lbf"] == pytest.approx(idle, rel=1e-3)
    assert e["thrust_max_lbf"] == pytest.approx(full, rel=1e-3)
    # CFM56.xml: milthrust 20000 lbf with MilThrust 1.0 at Mach 0, sea level, less the 4 % bleed.
    assert full == pytest.approx(20000.0 * (1.0 - 0.04), rel=0.01)
    g, k, eta = e["thrust_max_lbf"], e["thrust_lapse_per_fps"], e["reverse_efficiency"]
    # The plant's net thrust G (1 - k V) at speeds JSBSim is asked about here (between the fit's points).
    for v_kt in (35.0, 85.0, 135.0):
        j.ic(v_kt * KT)
        jsb = j.f["propulsion/engine[0]/thrust-lbs"]
        assert g * (1.0 - k * v_kt * KT) == pytest.approx(jsb, rel=0.01), v_kt
    # Full reverse: JSBSim turns the whole net thrust back (reverser-angle-rad = pi); the plant's
    # -G (eta + k V) is within 7.5 % of it over the landing's speeds (a line of the opposite slope
    # fitted to it is off by G (1 - eta) = 2 G k mean(V) at rest, 7 % here).
    j.f["propulsion/engine[0]/reverser-angle-rad"] = math.pi
    for v_kt in (0.0, 75.0, 150.0):
        j.ic(v_kt * KT)
        jsb = j.f["propulsion/engine[0]/thrust-lbs"]
        assert jsb < 0.0
        assert -g * (eta + k * v_kt * KT) == pytest.approx(jsb, rel=0.075), v_kt
    # JSBSim has no reverser travel: the deploy time is assumed and says so.
    assert e["reverse_deploy_s"] > 0.0


def test_the_square_law_spool_follows_jsbsim_s_steps_where_it_was_not_fitted(b737: dict[str, Any]) -> None:
    # The importer fits spool_up_s at 95 % of the rise and spool_down_s at 5 % of it; the shape
    # between (thrust above idle as the square of a ramp) is checked here at the half-way points
    # and by the impulse each step loses, against JSBSim's own responses.
    e = b737["engines"][0]
    up, down = e["spool_up_s"], e["spool_down_s"]
    j = Jsb()
    idle = j.throttle(0.0, 20.0)[-1]
    resp = j.throttle(1.0, 20.0)
    full = resp[-1]
    fall = j.throttle(0.0, 20.0)
    span = full - idle
    dt = 1.0 / 120.0
    t50 = next(k for k, y in enumerate(resp) if y >= idle + 0.5 * span) * dt
    t50d = next(k for k, y in enumerate(fall) if y <= idle + 0.5 * span) * dt
    # The impulse JSBSim's thrust lacks against an instant step: the square law's is 2 up / 3 of the rise.
    lost = sum(full - y for y in resp) * dt / span
    print(f"half rise {t50:.3f} s (law {up * math.sqrt(0.5):.3f}), half fall {t50d:.3f} s "
          f"(law {down * (1.0 - math.sqrt(0.5)):.3f}), lost impulse {lost:.3f} s (law {up * 2.0 / 3.0:.3f})")
    # The square law is a simplification of JSBSim's N2 ramp and thrust table, measured here: half
    # the rise 11 % early (4.21 s against 4.74 s), the lost impulse 11 % short (3.97 against
    # 4.48 s), half the fall 21 % late (0.47 s against 0.38 s). The bands hold it to that.
    assert t50 == pytest.approx(up * math.sqrt(0.5), rel=0.15)
    assert lost == pytest.approx(up * 2.0 / 3.0, rel=0.15)
    assert t50d == pytest.approx(down * (1.0 - math.sqrt(0.5)), rel=0.25)
    # A turbofan's seconds, not a step: JSBSim's N2 is rate limited (60 -> 100 % in ~6 s).
    assert 2.0 < up < 12.0


def test_the_spoilers_are_jsbsim_s_lift_factor_and_drag_term_and_its_travel(b737: dict[str, Any]) -> None:
    root = ET.parse(XML_737).getroot()
    sp = b737["spoilers"]
    # deploy_s: the <kinematic> traverse of the "Ground Spoilers" channel, read from the XML.
    chan = root.find("flight_control/channel[@name='Ground Spoilers']")
    assert chan is not None
    times = [float(s.findtext("time") or 0) for s in chan.iter("setting")]
    assert sp["deploy_s"] == pytest.approx(sum(times), abs=1.0 / 120.0)
    # cl_full: the lift factor kCLsp (0.6 at full) on JSBSim's lift at the import state: -0.4 CL.
    f = jsbsim.FGFDMExec(str(JSB_ROOT))
    f.set_debug_level(0)
    f.load_model("737")
    th = math.radians(0.452)
    f["ic/h-agl-ft"], f["ic/theta-deg"] = 3.691, 0.452
    v = 40.0 * KT
    f["ic/u-fps"], f["ic/v-fps"], f["ic/w-fps"] = v * math.cos(th), 0.0, v * math.sin(th)
    f.run_ic()
    cl0 = f["forces/fwz-aero-lbs"] / (f["aero/qbar-psf"] * f["metrics/Sw-sqft"])
    assert sp["cl_full"] == pytest.approx(-0.4 * cl0, rel=0.01)
    # cd_full: the CDsp term (0.04) less the induced drag the lost lift takes away (0.043 kCDge CL^2).
    assert 0.0 < sp["cd_full"] < 0.04
    assert sp["cm_full"] > 0.0  # less lift aft of the c.g. (AERORP x 625 in, c.g. ~611 in): nose up


def test_the_landing_configuration_s_lift_is_jsbsim_s_with_full_flaps(b737: dict[str, Any],
                                                                       b737_landing: dict[str, Any]) -> None:
    a = b737_landing["aero"]
    f = jsbsim.FGFDMExec(str(JSB_ROOT))
    f.set_debug_level(0)
    f.load_model("737")
    f.disable_output()
    f["fcs/flap-cmd-norm"] = 1.0
    f["ic/h-agl-ft"], f["ic/theta-deg"] = 3.691, 0.452
    for alpha_deg in (2.5, 7.5):
        al = math.radians(alpha_deg)
        v = 40.0 * KT
        f["ic/u-fps"], f["ic/v-fps"], f["ic/w-fps"] = v * math.cos(al), 0.0, v * math.sin(al)
        for _ in range(3000):
            f.run_ic()
            if f["fcs/flap-pos-norm"] >= 1.0:
                break
        f.run_ic()
        qs = f["aero/qbar-psf"] * f["metrics/Sw-sqft"]
        cl = f["forces/fwz-aero-lbs"] / qs
        assert a["cl"] + a["cl_alpha_per_rad"] * al == pytest.approx(cl, rel=0.01), alpha_deg
    # Full flaps add the XML's dCLflap 0.9 (times the ground-effect factor, > 1) to the clean lift.
    assert a["cl"] - b737["aero"]["cl"] > 0.9
    # The engines and spoilers come with the landing file too.
    assert len(b737_landing["engines"]) == 2 and b737_landing["spoilers"]["cl_full"] < b737["spoilers"]["cl_full"]


def test_no_systems_leaves_the_tables_out(tmp_path: Path) -> None:
    ac = run_import(tmp_path / "737.toml", "--no-systems")
    assert "engines" not in ac and "spoilers" not in ac
