"""Issue 34's importer behaviours against JSBSim itself: the aerodynamic reference point beside
the c.g. (its lateral station from JSBSim's own AERORP and c.g., and the straight brake it makes
yaw, flown in both simulators), a rotorcraft refused as one, an FCS that integrates the command
read where it leaves the surface, and the survey's slower speed for an aircraft airborne at 30 kt."""

from __future__ import annotations

import json
import math
import subprocess
import sys
import tomllib
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest

jsbsim = pytest.importorskip("jsbsim")

JSB_ROOT = Path(jsbsim.get_default_root_dir())


def rollout_jsbsim(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-m", "rollout.jsbsim", *args], capture_output=True, text=True, timeout=600)


def jsbsim_cg_and_aerorp_y_in(name: str) -> tuple[float, float]:
    f = jsbsim.FGFDMExec(str(JSB_ROOT))
    f.set_debug_level(0)
    assert f.load_model(name)
    f["ic/h-agl-ft"] = 20.0
    f.run_ic()
    return f["inertia/cg-y-in"], f["metrics/aero-rp-y-in"]


def test_the_reference_point_beside_the_cg_is_jsbsim_s_aerorp(tmp_path: Path) -> None:
    out = tmp_path / "c172x.toml"
    p = rollout_jsbsim("import", "c172x", "--out", str(out), "--no-systems")
    assert p.returncode == 0, p.stderr
    cg_y, rp_y = jsbsim_cg_and_aerorp_y_in("c172x")
    # The XML's own AERORP (on the plane of symmetry) and the c.g. JSBSim computes from the masses.
    aerorp = next(l for l in ET.parse(JSB_ROOT / "aircraft" / "c172x" / "c172x.xml").getroot().iter("location")
                  if l.get("name") == "AERORP")
    assert float(aerorp.findtext("y") or "nan") == pytest.approx(rp_y)
    assert abs(cg_y) > 1.0  # the c172x's c.g. is inches off the plane of symmetry
    assert tomllib.loads(out.read_text())["aero"]["ref_yn_ft"] == pytest.approx((rp_y - cg_y) / 12.0, rel=1e-5)


def test_the_c172x_brakes_straight_and_yaws_as_jsbsim_does(tmp_path: Path) -> None:
    # Its asymmetric gear and its drag acting beside the c.g. yaw it in a straight stop: JSBSim
    # is the criterion (heading and offset within 5 % of its peak; 8.2 % and 11.3 % without the
    # reference point).
    out = tmp_path / "brake"
    p = rollout_jsbsim("validate", "c172x", "--maneuver", "brake", "--speed-kt", "30", "--size", "0.5", "--out", str(out))
    assert p.returncode == 0, p.stderr
    m = json.loads((out / "metrics.json").read_text())
    assert m["channels"]["heading_deg"]["jsbsim_peak"] > 3.0  # it does yaw
    assert m["targets"]["heading_within_5pct_of_jsbsim_peak"] is True
    assert m["targets"]["lateral_offset_within_5pct_of_jsbsim_peak"] is True


def test_a_rotorcraft_is_refused_as_one(tmp_path: Path) -> None:
    out = tmp_path / "ah1s.toml"
    p = rollout_jsbsim("import", "ah1s", "--out", str(out), "--no-systems")
    assert p.returncode == 2 and "a rotorcraft" in p.stderr and "ah1s_rotor" in p.stderr, p.stderr
    rotor = JSB_ROOT / "aircraft" / "ah1s" / "Engines" / "ah1s_rotor.xml"
    assert ET.parse(rotor).getroot().tag == "rotor"
    assert not out.exists()


def test_an_fcs_that_integrates_the_command_is_read_where_it_leaves_the_surface(tmp_path: Path) -> None:
    # The Pterosaur's pitch channel is a PID (ki 0.0005) on the command: no constant command
    # holds its elevator still. The import measures per rad of the angle it reaches and takes the
    # limit where the full command clips it: the XML's aerosurface_scale range, 0.45 rad.
    out = tmp_path / "ptero.toml"
    p = rollout_jsbsim("import", "Pterosaur", "--out", str(out), "--no-systems")
    assert p.returncode == 0, p.stderr
    doc = tomllib.loads(out.read_text())
    assert doc["controls"]["elevator_max_deg"] == pytest.approx(math.degrees(0.45), rel=1e-3)
    assert doc["aero"]["cm_de_per_rad"] != 0.0


def test_an_aircraft_airborne_at_30_kt_is_surveyed_slower(tmp_path: Path) -> None:
    p = rollout_jsbsim("survey", "--validate", "--out", str(tmp_path), "wrightFlyer1903")
    assert p.returncode == 0, p.stderr
    rec = json.loads((tmp_path / "survey.json").read_text())["aircraft"][0]
    assert rec["imported"] and rec["validate_speed_kt"] < 30.0
    for m in ("rudder-step", "brake", "crosswind"):
        assert "error" not in rec[m], rec[m]
