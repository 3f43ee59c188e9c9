"""The controls traced from what JSBSim's aerodynamics reads (``rollout.jsbsim.fcs``), checked
against JSBSim itself: the traced command moves JSBSim's value of the traced surface, a candidate
the trace leaves out does not carry the loads (the aircraft rebuilt without it in a scratch copy
of JSBSim's folder flies the same), a surface the trace finds frozen moves once the component it
names is fixed; then the formerly refused aircraft imported and a rudder step validated."""

from __future__ import annotations

import json
import math
import re
import shutil
import subprocess
import sys
import tomllib
from pathlib import Path

import pytest

jsbsim = pytest.importorskip("jsbsim")

from rollout.jsbsim.common import ImportRefused  # noqa: E402
from rollout.jsbsim.fcs import parse_graph, trace_controls, trace_steering  # noqa: E402

TOOL = Path(sys.executable).parent / "rollout-jsbsim"
JSB_ROOT = Path(jsbsim.get_default_root_dir())


def xml(name: str, root: Path = JSB_ROOT) -> Path:
    return root / "aircraft" / name / f"{name}.xml"


def fdm(name: str, root: Path = JSB_ROOT) -> "jsbsim.FGFDMExec":
    """``name`` loaded, on the runway at 40 kt (no engines)."""
    f = jsbsim.FGFDMExec(str(root))
    f.set_debug_level(0)
    f.set_dt(1.0 / 120.0)
    assert f.load_model(name)
    f.disable_output()
    f["ic/h-agl-ft"] = 30.0
    f["ic/vc-kts"] = 40.0
    f["ic/theta-deg"] = 0.0
    f.run_ic()
    return f


def held(f: "jsbsim.FGFDMExec", cmd: str, value: float, props: list[str], n: int = 600) -> dict[str, float]:
    """``props`` after the IC is run ``n`` times with ``cmd`` held at ``value`` (each run_ic steps the FCS)."""
    f[cmd] = value
    for _ in range(n):
        f.run_ic()
    return {p: float(f[p]) for p in props}


def scratch_root(tmp: Path, name: str, edit) -> Path:  # noqa: ANN001
    """A copy of JSBSim's engine and systems folders and of one aircraft's folder, its XML text
    passed through ``edit``."""
    root = tmp / "jsb"
    shutil.copytree(JSB_ROOT / "engine", root / "engine")
    shutil.copytree(JSB_ROOT / "systems", root / "systems")
    shutil.copytree(JSB_ROOT / "aircraft" / name, root / "aircraft" / name)
    p = xml(name, root)
    p.write_text(edit(p.read_text()))
    return root


def test_c172x_traces_both_ailerons_behind_its_effective_aileron() -> None:
    c = trace_controls(xml("c172x"), JSB_ROOT)
    ai = c.channel("aileron")
    assert ai.command == "fcs/aileron-cmd-norm"
    assert ai.read == ["fcs/effective-aileron-pos"]
    assert (ai.left, ai.right) == (["fcs/left-aileron-pos-rad"], ["fcs/right-aileron-pos-rad"])
    assert c.channel("rudder").props() == ["fcs/rudder-pos-rad"]
    assert c.channel("elevator").props() == ["fcs/elevator-pos-rad"]
    # JSBSim: the command moves both sides, opposite, and the property the aerodynamics reads is
    # half their difference (c172x's FCS, run by JSBSim, not the trace's arithmetic).
    f = fdm("c172x")
    props = ["fcs/left-aileron-pos-rad", "fcs/right-aileron-pos-rad", "fcs/effective-aileron-pos"]
    v = held(f, "fcs/aileron-cmd-norm", 0.5, props)
    assert v["fcs/left-aileron-pos-rad"] > 0.05 and v["fcs/right-aileron-pos-rad"] < -0.05
    assert v["fcs/effective-aileron-pos"] == pytest.approx(
        0.5 * (v["fcs/left-aileron-pos-rad"] - v["fcs/right-aileron-pos-rad"]), rel=1e-9)
    assert ai.angle_rad(f) == pytest.approx(v["fcs/effective-aileron-pos"], rel=1e-9)


def test_787_traces_the_left_aileron_only_and_its_right_moves_the_same_way(tmp_path: Path) -> None:
    ai = trace_controls(xml("787-8"), JSB_ROOT).channel("aileron")
    assert ai.sides() == "left" and ai.props() == ["fcs/left-aileron-pos-rad"]
    f = fdm("787-8")
    v = held(f, "fcs/aileron-cmd-norm", 0.5, ["fcs/left-aileron-pos-rad", "fcs/right-aileron-pos-rad"])
    # The FCS moves both sides with the same sign: (left - right)/2 would be 0.
    assert v["fcs/left-aileron-pos-rad"] > 0.05
    assert v["fcs/right-aileron-pos-rad"] == pytest.approx(v["fcs/left-aileron-pos-rad"], rel=1e-9)
    roll_full = held(f, "fcs/aileron-cmd-norm", 0.5, ["moments/l-aero-lbsft"])["moments/l-aero-lbsft"]
    roll_zero = held(f, "fcs/aileron-cmd-norm", 0.0, ["moments/l-aero-lbsft"])["moments/l-aero-lbsft"]
    assert abs(roll_full - roll_zero) > 100.0
    # The untraced candidate: the 787-8 rebuilt with its right aileron's FCS output removed rolls
    # exactly as much (the aerodynamics does not read the right aileron).
    root = scratch_root(tmp_path, "787-8", lambda t: t.replace("<output>fcs/right-aileron-pos-rad</output>", ""))
    g = fdm("787-8", root)
    w = held(g, "fcs/aileron-cmd-norm", 0.5, ["fcs/right-aileron-pos-rad", "moments/l-aero-lbsft"])
    assert w["fcs/right-aileron-pos-rad"] == 0.0
    assert w["moments/l-aero-lbsft"] == pytest.approx(roll_full, rel=1e-9)


def test_t38_traces_normalized_surfaces_and_its_pos_rad_never_moves() -> None:
    c = trace_controls(xml("T38"), JSB_ROOT)
    ru = c.channel("rudder")
    assert ru.props() == ["fcs/rudder-pos-norm"] and ru.units() == {"fcs/rudder-pos-norm": "norm"}
    assert "1 taken as 1 rad" in ru.definition()
    assert c.channel("aileron").sides() == "both"
    assert c.channel("elevator").props() == ["fcs/elevator-pos-norm"]
    f = fdm("T38")
    zero = held(f, "fcs/rudder-cmd-norm", 0.0, ["fcs/rudder-pos-norm", "fcs/rudder-pos-rad", "moments/n-aero-lbsft"])
    step = held(f, "fcs/rudder-cmd-norm", 0.5, ["fcs/rudder-pos-norm", "fcs/rudder-pos-rad", "moments/n-aero-lbsft"])
    assert step["fcs/rudder-pos-norm"] - zero["fcs/rudder-pos-norm"] == pytest.approx(0.5, rel=1e-6)
    # The old importer's candidate does not move, yet the yawing moment does.
    assert step["fcs/rudder-pos-rad"] == zero["fcs/rudder-pos-rad"] == 0.0
    assert abs(step["moments/n-aero-lbsft"] - zero["moments/n-aero-lbsft"]) > 10.0


def test_f4n_traces_through_the_root_systems_files_and_steers_by_the_pedals() -> None:
    c = trace_controls(xml("F4N"), JSB_ROOT)
    assert str(JSB_ROOT / "systems" / "FCS-yaw.xml") in c.graph.files
    assert str(JSB_ROOT / "systems" / "NWS.xml") in c.graph.files
    assert not (JSB_ROOT / "aircraft" / "F4N" / "FCS-yaw.xml").exists()
    ru = c.channel("rudder")
    assert ru.command == "fcs/rudder-cmd-norm" and ru.props() == ["fcs/rudder-pos-rad"]
    (st,) = trace_steering(c.graph, [0])
    assert st.tiller is None and "fcs/rudder-cmd-norm" in st.leaves and "NWS.xml" in st.writer
    f = fdm("F4N")
    zero = held(f, "fcs/rudder-cmd-norm", 0.0, ["fcs/rudder-pos-rad", "fcs/steer-pos-deg[0]"])
    step = held(f, "fcs/rudder-cmd-norm", 0.5, ["fcs/rudder-pos-rad", "fcs/steer-pos-deg[0]"])
    assert abs(step["fcs/rudder-pos-rad"] - zero["fcs/rudder-pos-rad"]) > 0.05
    assert abs(step["fcs/steer-pos-deg[0]"] - zero["fcs/steer-pos-deg[0]"]) > 0.5
    # ... and the tiller it overwrites does not steer.
    f["fcs/rudder-cmd-norm"] = 0.0
    tiller = held(f, "fcs/steer-cmd-norm", 0.5, ["fcs/steer-pos-deg[0]"])
    assert tiller["fcs/steer-pos-deg[0]"] == pytest.approx(zero["fcs/steer-pos-deg[0]"], abs=1e-9)


def test_f22_surfaces_are_frozen_by_its_zero_lag_actuators(tmp_path: Path) -> None:
    c = trace_controls(xml("f22"), JSB_ROOT)
    ru = c.channel("rudder")
    assert ru.props() == ["fcs/rudder-pos-rad"]
    acts = [w for w in c.graph.writers["fcs/rudder-act"] if w.kind == "actuator"]
    assert acts and "<lag> is 0" in acts[0].note
    f = fdm("f22")
    assert held(f, "fcs/rudder-cmd-norm", 1.0, ["fcs/rudder-pos-rad"], 2400)["fcs/rudder-pos-rad"] == 0.0
    # Independent of the trace: the same f22 with its zero <lag> lines removed moves the rudder.
    root = scratch_root(tmp_path, "f22", lambda t: re.sub(r"<lag>\s*0(\.0*)?\s*</lag>", "", t))
    g = fdm("f22", root)
    assert abs(held(g, "fcs/rudder-cmd-norm", 1.0, ["fcs/rudder-pos-rad"], 2400)["fcs/rudder-pos-rad"]) > 0.01


def test_a_missing_system_file_is_refused_naming_it(tmp_path: Path) -> None:
    ac = tmp_path / "aircraft" / "x"
    ac.mkdir(parents=True)
    (ac / "x.xml").write_text('<fdm_config name="x"><system file="nowhere"/><aerodynamics/></fdm_config>')
    with pytest.raises(ImportRefused, match=r'<system file="nowhere">: no such file in the aircraft folder, its Systems/'):
        parse_graph(ac / "x.xml", tmp_path)


def test_component_names_become_jsbsim_properties() -> None:
    # T38's "Pilot Pitch Sum" is read by the next component as fcs/pilot-pitch-sum: the graph
    # keys it so, and JSBSim has that property.
    g = parse_graph(xml("T38"), JSB_ROOT)
    assert "fcs/pilot-pitch-sum" in g.writers
    f = fdm("T38")
    v = held(f, "fcs/elevator-cmd-norm", 0.5, ["fcs/pilot-pitch-sum"], 5)
    assert v["fcs/pilot-pitch-sum"] == pytest.approx(0.5)


FORMERLY_REFUSED = ("787-8", "A4", "B17", "F4N", "global5000", "T38", "f22")


@pytest.mark.parametrize("name", FORMERLY_REFUSED)
def test_formerly_refused_aircraft_import(name: str, tmp_path: Path) -> None:
    import rollout

    out = tmp_path / f"{name}.toml"
    p = subprocess.run([str(TOOL), "import", name, "--no-systems", "--out", str(out)],
                       capture_output=True, text=True, timeout=600)
    assert p.returncode == 0, p.stderr
    text = out.read_text()
    ac = tomllib.loads(text)
    c = trace_controls(xml(name), JSB_ROOT)
    for ch in ("rudder", "aileron", "elevator"):
        assert f"controls (traced from what <aerodynamics> reads): {ch}: command {c.channel(ch).command}" in text
    for k in ("rudder_max_deg", "aileron_max_deg", "elevator_max_deg"):
        assert 0.0 <= ac["controls"][k] <= 60.0
    if name == "f22":
        assert ac["controls"]["rudder_max_deg"] == 0.0 and ac["aero"]["cn_dr_per_rad"] == 0.0
        assert "fcs/rudder-act" in text
    else:
        # A rudder that moves yaws the aircraft nose left for trailing edge left (negative cn_dr).
        assert ac["controls"]["rudder_max_deg"] > 0.0 and ac["aero"]["cn_dr_per_rad"] < 0.0
    rollout.roots(out, 40.0 * 1.6878098571011957)


@pytest.mark.parametrize("name", ("global5000", "T38"))
def test_rudder_step_within_5pct_of_jsbsim(name: str, tmp_path: Path) -> None:
    p = subprocess.run([str(TOOL), "validate", name, "--maneuver", "rudder-step", "--speed-kt", "30", "--size", "10",
                        "--out", str(tmp_path)], capture_output=True, text=True, timeout=900)
    assert p.returncode == 0, p.stderr
    m = json.loads((tmp_path / "metrics.json").read_text())
    # The step given to JSBSim moved the traced rudder by the 10 deg asked (the CSV's input, read
    # from JSBSim each step), and rollout followed it within 5 % of heading and offset.
    import csv
    rows = list(csv.DictReader(open(tmp_path / "compare.csv")))
    assert float(rows[-2]["input_rudder_deg"]) == pytest.approx(10.0, rel=0.01)
    for c in ("heading_deg", "lateral_offset_ft"):
        assert m["channels"][c]["peak_difference_rel_to_jsbsim_peak"] <= 0.05, (c, m["channels"][c])
    assert not math.isnan(m["deceleration"]["difference_rel_to_jsbsim"])


def test_an_airship_s_own_commands_are_traced_and_its_missing_aileron_is_absent() -> None:
    # ZLT-NT's aerodynamics (Systems/datcom_aero.xml) reads fcs/rudder-pos-deg, set from the
    # pilot's and copilot's fcs/*/yaw-cmd-norm; no aileron.
    c = trace_controls(xml("ZLT-NT"), JSB_ROOT)
    assert str(JSB_ROOT / "aircraft" / "ZLT-NT" / "Systems" / "datcom_aero.xml") in c.graph.files
    ru = c.channel("rudder")
    assert ru.command == "fcs/pilot/yaw-cmd-norm" and ru.read == ["fcs/rudder-pos-deg"]
    assert c.get("aileron") is None and "aileron" in c.missing
    f = fdm("ZLT-NT")
    zero = held(f, ru.command, 0.0, ["fcs/rudder-pos-deg"])
    step = held(f, ru.command, 0.5, ["fcs/rudder-pos-deg"])
    assert abs(step["fcs/rudder-pos-deg"] - zero["fcs/rudder-pos-deg"]) > 1.0
    assert ru.angle_rad(f) == pytest.approx(math.radians(step["fcs/rudder-pos-deg"]), rel=1e-9)


def test_an_aircraft_whose_aerodynamics_reads_no_control_is_refused(tmp_path: Path) -> None:
    # The F450 quadcopter stands on its legs (the ball, the first example, is now refused earlier:
    # it cannot stand on one contact); its four propellers are its controls.
    p = subprocess.run([str(TOOL), "import", "F450", "--no-systems", "--out", str(tmp_path / "f450.toml")],
                       capture_output=True, text=True, timeout=300)
    assert p.returncode == 2
    assert "the aerodynamics read no control surface" in p.stderr
    assert not (tmp_path / "f450.toml").exists()
