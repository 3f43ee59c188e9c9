"""``rollout-jsbsim`` on every aircraft JSBSim ships: the properties only FlightGear gives an
aircraft created at neutral values, the gear put down and the rest found where JSBSim's own step
diverges, the aircraft that cannot rest on their gear refused with what the XML or JSBSim shows
of them, the plant's gear limit, the bad inputs (exit 2 naming the file, the element and why)
and the survey's validation table. Expected values come from the XML (read here with
:mod:`xml.etree`, not the importer's parser) or from JSBSim's own properties."""

from __future__ import annotations

import math
import os
import shutil
import subprocess
import sys
import tomllib
import xml.etree.ElementTree as ET
from pathlib import Path
from typing import Any

import pytest

jsbsim = pytest.importorskip("jsbsim")

JSB_ROOT = Path(jsbsim.get_default_root_dir())
C172X = JSB_ROOT / "aircraft" / "c172x" / "c172x.xml"


def run_tool(*args: str) -> subprocess.CompletedProcess[str]:
    """``rollout-jsbsim ARGS`` as a child process (this interpreter, this package)."""
    return subprocess.run([sys.executable, "-m", "rollout.jsbsim", *args], capture_output=True, text=True,
                          timeout=300)


def run_import(src: str | Path, out: Path, *extra: str) -> subprocess.CompletedProcess[str]:
    """``rollout-jsbsim import SRC --out OUT``."""
    return run_tool("import", str(src), "--out", str(out), *extra)


def refused(p: subprocess.CompletedProcess[str], out: Path, *words: str) -> str:
    """Asserts exit status 2 with a one-line message holding ``words``, no traceback, no file."""
    assert p.returncode == 2, p.stderr
    assert "Traceback" not in p.stderr and not out.exists()
    msg = [ln for ln in p.stderr.splitlines() if ln.startswith("rollout-jsbsim: ") and "warning" not in ln][-1]
    for w in words:
        assert w in msg, msg
    return msg


def copy_c172x(tmp: Path, name: str, edit: Any = None, text: str | None = None) -> Path:
    """A JSBSim root in ``tmp`` with c172x's files as aircraft ``name``, its XML edited by
    ``edit(root)`` or replaced by ``text``."""
    folder = tmp / "aircraft" / name
    folder.mkdir(parents=True)
    for d in ("engine", "systems"):
        os.symlink(JSB_ROOT / d, tmp / d)
    for f in C172X.parent.iterdir():
        if f.is_file() and f != C172X:
            shutil.copy(f, folder / f.name)
    xml = folder / f"{name}.xml"
    if text is not None:
        xml.write_text(text)
    else:
        tree = ET.parse(C172X)
        if edit is not None:
            edit(tree.getroot())
        tree.write(xml)
    return xml


def add_contact(gr: ET.Element, name: str, kind: str, xyz: tuple[float, float, float]) -> None:
    """A <contact> of the given type at ``xyz`` (in), with frictions and a strut."""
    c = ET.SubElement(gr, "contact", type=kind, name=name)
    loc = ET.SubElement(c, "location", unit="IN")
    for a, v in zip("xyz", xyz):
        ET.SubElement(loc, a).text = str(v)
    ET.SubElement(c, "static_friction").text = "0.8"
    ET.SubElement(c, "dynamic_friction").text = "0.5"
    ET.SubElement(c, "rolling_friction").text = "0.02"
    ET.SubElement(c, "spring_coeff", unit="LBS/FT").text = "1800"
    ET.SubElement(c, "damping_coeff", unit="LBS/FT/SEC").text = "600"


# --- FlightGear-only properties, the gear down, the rest. ---

def test_flightgear_only_properties_are_created_at_neutral_values() -> None:
    from rollout.jsbsim.fdm import Fdm, stdout_to_stderr
    with stdout_to_stderr():
        f104 = Fdm(JSB_ROOT, "f104")
        f104.run_ic()
        dr1 = Fdm(JSB_ROOT, "dr1")
        dr1.run_ic()
        for _ in range(10):
            dr1.run()
    # f104's radar scope: systems/radar/factor = 0.026 / systems/radar/range (Systems/radar.xml).
    # A divisor of 0 would make it infinite; it is given 1, so the factor is the dividend.
    radar = ET.parse(JSB_ROOT / "aircraft" / "f104" / "Systems" / "radar.xml").getroot()
    q = radar.find(".//quotient")
    assert q is not None and (q[1].text or "").strip() == "systems/radar/range"
    assert {a.name: a.value for a in f104.absent} == {"systems/radar/range": 1.0}
    assert f104["systems/radar/factor"] == pytest.approx(float(q[0].text or "nan"))
    # dr1's pushback (Systems/pushback.xml): every FlightGear input at 0, so the switch that links
    # the tug stays at its default -1 and the tug pushes with 0 lbf.
    absent = {a.name: a.value for a in dr1.absent}
    assert absent == {"/sim/model/pushback/position-norm": 0.0, "/gear/gear/wow": 0.0,
                      "/sim/model/pushback/kp": 0.0, "/sim/model/pushback/ki": 0.0,
                      "/sim/model/pushback/kd": 0.0}
    assert dr1["systems/pushback/linked"] == -1.0
    assert dr1["external_reactions/pushback/magnitude"] == 0.0


def test_the_imported_file_lists_each_absent_property(tmp_path: Path) -> None:
    out = tmp_path / "L17.toml"
    p = run_import("L17", out, "--no-systems")
    assert p.returncode == 0, p.stderr
    header = out.read_text().split("\n[")[0]
    # L17.xml's flap normalizer reads fcs/flaps-pos-deg; its kinematic writes fcs/flap-pos-deg.
    assert "fcs/flaps-pos-deg" in (C172X.parent.parent / "L17" / "L17.xml").read_text()
    assert "FlightGear property fcs/flaps-pos-deg absent from JSBSim standalone" in header
    assert "set to 0" in header


def test_a_gear_channel_on_a_flightgear_command_is_put_down() -> None:
    # L410's gear kinematic reads /controls/gear/gear-down-cond, declared 0 in its XML: in JSBSim
    # standalone the gear retracts and the aircraft falls through the runway (survey0's NaN).
    from rollout.jsbsim.fdm import Fdm, settle_on_gear, stdout_to_stderr
    with stdout_to_stderr():
        f = Fdm(JSB_ROOT, "L410")
        rest = settle_on_gear(f)
        pos = f["gear/gear-pos-norm"]
        weight, carried = f["inertia/weight-lbs"], -f["forces/fbz-gear-lbs"]
    assert any("/controls/gear/gear-down-cond" in n for n in f.notes)
    assert pos == 1.0 and rest.wow == [True, True, True]
    assert carried == pytest.approx(weight, rel=0.02)  # the gear carries the aircraft
    assert math.isfinite(rest.theta_deg) and abs(rest.theta_deg) < 5.0


def test_a_drop_that_diverges_at_jsbsim_s_step_rests_at_1_ms() -> None:
    # The F450 (3 lbf on 205 lbf/ft springs) diverges at 1/120 s; dropped at 1 ms it rests, at the
    # attitude an executive loaded at 1/250 s finds by itself.
    from rollout.jsbsim.fdm import Fdm, settle_on_gear, stdout_to_stderr
    with stdout_to_stderr():
        coarse = Fdm(JSB_ROOT, "F450")
        rest = settle_on_gear(coarse)
        fine = settle_on_gear(Fdm(JSB_ROOT, "F450", 1.0 / 250.0))
    assert "0.001 s step" in rest.note and fine.note == ""
    assert rest.wow == fine.wow == [True, True, True]
    assert rest.theta_deg == pytest.approx(fine.theta_deg, abs=0.01)
    assert rest.h_agl_ft == pytest.approx(fine.h_agl_ft, abs=0.005)
    assert coarse.fdm.get_delta_t() == pytest.approx(1.0 / 120.0)  # the executive's own step again


# --- Aircraft that do not rest on their gear, each for what it is. ---

@pytest.mark.parametrize("name, words", [
    ("SGS", ["all 6 of its <contact>s", "at one point (0, 0, 0) in"]),
    ("minisgs", ["all 6 of its <contact>s", "at one point"]),
    ("ball", ["its one <contact> (CONTACT) is", "at one point"]),
    ("weather-balloon", ["its one <contact>", "<buoyant_forces> (a balloon)"]),
    ("mk82", ["2 <contact>s (NOSE_CONTACT, TAIL_CONTACT) lie on one line, fore and aft", "in roll"]),
    ("paraglider", ["2 <contact>s (LMLG, RMLG) lie on one line, side by side", "in pitch"]),
])
def test_contacts_on_a_point_or_a_line_cannot_hold_it_up(tmp_path: Path, name: str, words: list[str]) -> None:
    out = tmp_path / f"{name}.toml"
    refused(run_import(name, out), out, "cannot stand on its gear", *words)
    # The geometry, read here: the contacts' locations span no more than a line.
    root = ET.parse(JSB_ROOT / "aircraft" / name / f"{name}.xml").getroot()
    pts = [[float((c.find("location").findtext(a) or "0")) for a in "xyz"]  # type: ignore[union-attr]
           for c in root.iter("contact")]
    d = [[p[k] - pts[0][k] for k in range(3)] for p in pts[1:]]
    cross = [abs(a[1] * b[2] - a[2] * b[1]) + abs(a[2] * b[0] - a[0] * b[2]) + abs(a[0] * b[1] - a[1] * b[0])
             for a in d for b in d]
    assert max(cross, default=0.0) == 0.0


def test_an_airship_rests_on_its_buoyancy_not_its_gear(tmp_path: Path) -> None:
    out = tmp_path / "ss.toml"
    msg = refused(run_import("Submarine_Scout", out), out, "does not rest on its gear", "buoyancy")
    # "its contacts carry X lbf of its W lbf weight (P %": the share is X / W and under the 90 % a
    # grounded aircraft has (99.7 % measured on the 737).
    carried, weight = (float(msg.split(w)[0].split()[-1]) for w in (" lbf of its ", " lbf weight"))
    share = float(msg.split("weight (")[1].split(" %")[0])
    assert share == pytest.approx(100.0 * carried / weight, abs=0.1) and share < 10.0


def test_a_flying_boat_floats_on_its_hull(tmp_path: Path) -> None:
    out = tmp_path / "s23.toml"
    refused(run_import("Short_S23", out), out, "does not rest on its gear", "<external_reactions>",
            "STRUCTURE points only")
    root = ET.parse(JSB_ROOT / "aircraft" / "Short_S23" / "Short_S23.xml").getroot()
    assert {c.get("type") for c in root.iter("contact")} == {"STRUCTURE"}
    assert root.find("external_reactions") is not None


def test_a_tail_sitter_falls_over_when_dropped_level(tmp_path: Path) -> None:
    out = tmp_path / "pogo.toml"
    refused(run_import("pogo-jsbsim", out), out, "falls over", "banked", "pitched -80 deg", "tail-sitter")


@pytest.mark.parametrize("name, words", [
    ("blank", ["<FDM_CONFIG>", "JSBSim 1.x format", "a template"]),
    ("J246", ["no landing gear", "no <contact>"]),
])
def test_a_template_and_a_rocket_are_refused_for_what_they_are(tmp_path: Path, name: str, words: list[str]) -> None:
    out = tmp_path / f"{name}.toml"
    refused(run_import(name, out), out, name, *words)


# --- The plant's gear: up to 20 units, frictions in any order. ---

def test_twenty_contacts_are_kept_and_a_21st_dropped(tmp_path: Path) -> None:
    # c172x has 3 BOGEYs and 3 STRUCTURE points; 15 more STRUCTURE points make 21. Its nose BOGEY
    # gets a dynamic friction above its static one: FGLGear never reads a BOGEY's dynamic friction.
    def more(root: ET.Element) -> None:
        gr = root.find("ground_reactions")
        assert gr is not None
        for i in range(15):
            add_contact(gr, f"EXTRA_{i}", "STRUCTURE", (100.0 + 5 * i, 10.0, 60.0))
        nose = gr.find("contact[@name='Nose Gear']")
        assert nose is not None
        nose.find("dynamic_friction").text = "0.95"  # type: ignore[union-attr]
    xml = copy_c172x(tmp_path, "many", more)
    out = tmp_path / "many.toml"
    p = run_import(xml, out, "--no-systems")
    assert p.returncode == 0, p.stderr
    doc = tomllib.loads(out.read_text())
    names = [g["name"] for g in doc["gear"]]
    xml_names = [c.get("name") for c in ET.parse(xml).getroot().iter("contact")]
    assert len(names) == 20 and names == xml_names[:20]
    assert "EXTRA_14" in p.stderr and "not imported" in p.stderr
    nose = next(g for g in doc["gear"] if g["name"] == "Nose Gear")
    assert nose["dynamic_friction"] == 0.95 and nose["dynamic_friction"] > nose["static_friction"]


def test_more_than_twenty_bogeys_is_refused(tmp_path: Path) -> None:
    def more(root: ET.Element) -> None:
        gr = root.find("ground_reactions")
        assert gr is not None
        for i in range(18):
            add_contact(gr, f"WHEEL_{i}", "BOGEY", (40.0 + 3 * i, -20.0 + 2 * i, -20.0))
    xml = copy_c172x(tmp_path, "bogeys", more)
    out = tmp_path / "bogeys.toml"
    refused(run_import(xml, out), out, "21 BOGEY contacts", "at most 20")


# --- Bad input: exit 2 naming the file, the element and why. ---

def test_an_xml_that_is_not_well_formed_is_refused(tmp_path: Path) -> None:
    xml = copy_c172x(tmp_path, "broken", text=C172X.read_text().replace("</ground_reactions>", "", 1))
    out = tmp_path / "b.toml"
    refused(run_import(xml, out), out, str(xml), "not well-formed XML")


def test_a_missing_included_file_is_refused(tmp_path: Path) -> None:
    def include(root: ET.Element) -> None:
        ET.SubElement(root, "system", file="no_such_system")
    xml = copy_c172x(tmp_path, "incl", include)
    out = tmp_path / "i.toml"
    refused(run_import(xml, out), out, str(xml), '<system file="no_such_system">', "missing")


def test_an_included_section_is_read(tmp_path: Path) -> None:
    # The <ground_reactions> moved to a file of its own (as F450's Gear.xml): the same import.
    def split(root: ET.Element) -> None:
        gr = root.find("ground_reactions")
        assert gr is not None
        i = list(root).index(gr)
        ET.ElementTree(gr).write(tmp_path / "gear.xml")
        root.remove(gr)
        root.insert(i, ET.Element("ground_reactions", file="Gear.xml"))
    xml = copy_c172x(tmp_path, "split", split)
    shutil.move(tmp_path / "gear.xml", xml.parent / "Gear.xml")
    out = tmp_path / "split.toml"
    p = run_import(xml, out, "--no-systems")
    assert p.returncode == 0, p.stderr
    gear = tomllib.loads(out.read_text())["gear"]
    assert [g["name"] for g in gear] == [c.get("name") for c in ET.parse(C172X).getroot().iter("contact")]


@pytest.mark.parametrize("which", ["row", "column"])
def test_a_table_whose_breakpoints_do_not_rise_is_refused(tmp_path: Path, which: str) -> None:
    # The first 2-variable table of c172x's aerodynamics, its first two row (or column) breakpoints swapped.
    def swap(root: ET.Element) -> None:
        aero = root.find("aerodynamics")
        assert aero is not None
        for fn in aero.iter("function"):
            t = fn.find(".//table")
            if t is not None and len(t.findall("independentVar")) == 2:
                data = t.find("tableData")
                assert data is not None
                rows = [r.split() for r in (data.text or "").strip().splitlines()]
                if which == "column":
                    rows[0][0], rows[0][1] = rows[0][1], rows[0][0]
                else:
                    rows[1], rows[2] = rows[2], rows[1]
                data.text = "\n" + "\n".join(" ".join(r) for r in rows) + "\n"
                fn.set("swapped", "1")
                return
        raise AssertionError("c172x has no 2-variable aero table")
    xml = copy_c172x(tmp_path, "swap", swap)
    fn = next(f for f in ET.parse(xml).getroot().iter("function") if f.get("swapped"))
    out = tmp_path / "s.toml"
    refused(run_import(xml, out), out, str(xml), "<aerodynamics>", f'<function name="{fn.get("name")}">',
            f"{which} breakpoints do not rise")


def test_a_one_variable_table_out_of_order_is_refused() -> None:
    from rollout.jsbsim.common import ImportRefused
    from rollout.jsbsim.xml import check_tables
    root = ET.fromstring("""<fdm_config><aerodynamics><axis name="LIFT"><function name="aero/coefficient/CLx">
        <table><independentVar>aero/alpha-rad</independentVar>
        <tableData> -0.1 -0.5
                     0.2  1.0
                     0.1  0.6 </tableData></table></function></axis></aerodynamics></fdm_config>""")
    with pytest.raises(ImportRefused, match=r"CLx.*row breakpoints do not rise \(0\.1 after 0\.2\)"):
        check_tables(root, "hand.xml")


def test_a_contact_without_a_location_is_refused(tmp_path: Path) -> None:
    def drop(root: ET.Element) -> None:
        c = root.find("ground_reactions/contact")
        assert c is not None
        loc = c.find("location")
        assert loc is not None
        c.remove(loc)
    xml = copy_c172x(tmp_path, "noloc", drop)
    out = tmp_path / "n.toml"
    refused(run_import(xml, out), out, str(xml), '<contact name="Nose Gear">', "no <location>")


# --- The survey's validation table. ---

def test_the_validation_table_has_a_row_per_aircraft_with_each_target() -> None:
    from rollout.jsbsim.survey import validate_table
    ok = {"static_load_max_rel": 0.004, "decel_rel": -0.02, "heading_rel": 0.01, "lateral_rel": 0.2,
          "heading_peak_deg": 3.0, "lateral_peak_ft": 8.0}
    recs = [
        {"aircraft": "A", "imported": True,
         "rudder-step": {**ok, "targets": {"static_gear_loads_within_1pct": True,
                                           "heading_within_5pct_of_jsbsim_peak": True,
                                           "lateral_offset_within_5pct_of_jsbsim_peak": False}},
         "brake": {**ok, "targets": {"deceleration_within_3pct": True}},
         "crosswind": {"error": "the crosswind took longer than 120 s"},
         "targets": {"rudder-step: static_gear_loads_within_1pct": True,
                     "rudder-step: heading_within_5pct_of_jsbsim_peak": True,
                     "rudder-step: lateral_offset_within_5pct_of_jsbsim_peak": False,
                     "brake: deceleration_within_3pct": True,
                     "crosswind: deceleration_within_3pct": "not flown: the crosswind took longer than 120 s"},
         "targets_met": 3, "targets_missed": 1},
        {"aircraft": "B", "imported": False, "reason": "cannot stand on its gear"},
    ]
    md = validate_table(recs)
    rows = [ln for ln in md.splitlines() if ln.startswith("| ") and not ln.startswith("| aircraft")]
    assert [r.split(" | ")[0] for r in rows] == ["| A", "| B"]
    a = rows[0].split(" | ")
    assert a[1] == "0.4 % (met)" and a[2] == "-2.0 % (met)"
    assert a[3] == "1.0 % (3.00 deg; met)" and a[4] == "20.0 % (8.00 ft; missed)"
    assert a[5].startswith("not flown: the crosswind took longer") and a[-1].startswith("3 / 1")
    assert "not imported: cannot stand on its gear" in rows[1]
    assert "1 aircraft flown; 3 targets met, 1 missed; 0 of them meet every target" in md
