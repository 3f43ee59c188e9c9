"""``rollout-jsbsim import``: JSBSim's c172x imported and checked against the
XML's own numbers, recomputed here from the XML independently of the importer's code; the
derivatives' signs against physics; broken XMLs refused with the element named; more than 8
contacts; the output against the schema of tire_model = "jsbsim"; the Rust loader; the survey."""

from __future__ import annotations

import copy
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

from rollout.jsbsim import MAX_GEAR  # noqa: E402  (after the skip: the importer needs jsbsim)

TOOL = Path(sys.executable).parent / "rollout-jsbsim"
JSB_ROOT = Path(jsbsim.get_default_root_dir())
C172X = JSB_ROOT / "aircraft" / "c172x" / "c172x.xml"
LBS_PER_SLUG = 32.174049  # JSBSim's slugtolb

# The keys the schema of tire_model = "jsbsim" allows (README, "Configuration files").
TOP = {"name", "source", "tire_model", "mass", "aero", "controls", "gear"}
MASS = {"mass_slug", "izz_slug_ft2", "ixx_slug_ft2", "iyy_slug_ft2", "ixz_slug_ft2"}
AERO = {"span_ft", "wing_area_ft2", "cl", "cn_beta_per_rad", "cn_r_per_rad", "cy_beta_per_rad",
        "cy_r_per_rad", "chord_ft", "cl_alpha_per_rad", "cd0", "cd_k", "cm0", "cm_alpha_per_rad",
        "cm_q_per_rad", "cm_de_per_rad", "croll_beta_per_rad", "croll_p_per_rad", "croll_r_per_rad",
        "croll_da_per_rad", "cn_p_per_rad", "cn_da_per_rad", "cn_dr_per_rad", "cy_dr_per_rad",
        "side_parts", "sideslip", "alpha", "ref_yn_ft"}
SIDE = {"name", "area_ft2", "xn_ft", "cd"}
CONTROLS = {"rudder_max_deg", "aileron_max_deg", "elevator_max_deg"}
GEAR_REQ = {"name", "role", "kind", "xn_ft", "yn_ft", "zn_ft", "strut_stiffness_lbf_per_ft",
            "static_friction", "dynamic_friction", "rolling_friction", "brake_group"}
DAMP = {"strut_damping_lbf_s_per_ft", "strut_damping_lbf_s2_per_ft2"}
REBOUND = {"strut_rebound_damping_lbf_s_per_ft", "strut_rebound_damping_lbf_s2_per_ft2"}
STEER = {"steer_max_deg", "steer_deg_per_rudder_deg"}


def run_import(src: str | Path, out: Path, *extra: str) -> subprocess.CompletedProcess[str]:
    """Runs the console script."""
    return subprocess.run([str(TOOL), "import", str(src), "--out", str(out), *extra],
                          capture_output=True, text=True, timeout=300)


@pytest.fixture(scope="module")
def c172x(tmp_path_factory: pytest.TempPathFactory) -> tuple[dict[str, Any], str, Path]:
    """c172x imported once: the parsed file, its text and its path."""
    out = tmp_path_factory.mktemp("jsb") / "c172x.toml"
    p = run_import("c172x", out)
    assert p.returncode == 0, p.stderr
    text = out.read_text()
    return tomllib.loads(text), text, out


def xml_mass_cg(xml: Path) -> tuple[float, tuple[float, float, float], list[tuple[float, tuple[float, float, float]]]]:
    """Weight (lbs), c.g. (structural, in) and the weighed points of the XML's <mass_balance>
    (empty weight at its CG, point masses) and <propulsion> tanks' initial contents, all in LBS
    and IN as c172x writes them."""
    root = ET.parse(xml).getroot()
    mb = root.find("mass_balance")
    assert mb is not None
    def loc(el: ET.Element) -> tuple[float, float, float]:
        assert el.get("unit", "IN") == "IN"
        return tuple(float(el.findtext(a) or 0.0) for a in "xyz")  # type: ignore[return-value]
    pts: list[tuple[float, tuple[float, float, float]]] = []
    cg_el = mb.find("location[@name='CG']")
    assert cg_el is not None
    pts.append((float(mb.findtext("emptywt") or 0.0), loc(cg_el)))
    for pm in mb.findall("pointmass"):
        w = pm.find("weight")
        assert w is not None and w.get("unit") == "LBS"
        l = pm.find("location")
        assert l is not None
        pts.append((float(w.text or 0.0), loc(l)))
    for t in root.findall("propulsion/tank"):
        c = t.find("contents")
        l = t.find("location")
        assert c is not None and c.get("unit") == "LBS" and l is not None
        pts.append((float(c.text or 0.0), loc(l)))
    w_tot = sum(w for w, _ in pts)
    cg = tuple(sum(w * p[i] for w, p in pts) / w_tot for i in range(3))
    return w_tot, cg, pts  # type: ignore[return-value]


def test_c172x_mass_cg_and_gear_match_the_xml(c172x: tuple[dict[str, Any], str, Path]) -> None:
    doc, _, _ = c172x
    w, cg, pts = xml_mass_cg(C172X)
    assert doc["mass"]["mass_slug"] == pytest.approx(w / LBS_PER_SLUG, rel=1e-4)
    # The plant's Ixz is the product sum(m x z) in body axes (x forward, z down) about the c.g.:
    # with the XML's base ixz 0, it is the point masses' parallel-axis sum.
    ixz = sum(m / LBS_PER_SLUG * (-(p[0] - cg[0]) / 12.0) * (-(p[2] - cg[2]) / 12.0) for m, p in pts)
    assert doc["mass"]["ixz_slug_ft2"] == pytest.approx(ixz, rel=1e-3)
    root = ET.parse(C172X).getroot()
    contacts = root.findall("ground_reactions/contact")
    assert len(doc["gear"]) == len(contacts) == 6
    for g, c in zip(doc["gear"], contacts):
        assert g["name"] == c.get("name")
        l = c.find("location")
        assert l is not None and l.get("unit") == "IN"
        x, y, z = (float(l.findtext(a) or 0.0) for a in "xyz")
        assert g["xn_ft"] == pytest.approx(-(x - cg[0]) / 12.0, abs=1e-4)
        assert g["yn_ft"] == pytest.approx((y - cg[1]) / 12.0, abs=1e-4)
        assert g["zn_ft"] == pytest.approx(-(z - cg[2]) / 12.0, abs=1e-4)
        sc = c.find("spring_coeff")
        if sc is not None:
            assert sc.get("unit") == "LBS/FT"
            assert g["strut_stiffness_lbf_per_ft"] == pytest.approx(float(sc.text or 0.0))
        assert g["static_friction"] == pytest.approx(float(c.findtext("static_friction") or 0.0))
    roles = [g["role"] for g in doc["gear"]]
    kinds = [g["kind"] for g in doc["gear"]]
    assert roles == ["nose", "main", "main", "tail", "wingtip", "wingtip"]
    assert kinds == ["steerable", "fixed", "fixed", "skid", "skid", "skid"]
    # The right main's <strut_force> function is the left main's spring and dampers.
    left, right = doc["gear"][1], doc["gear"][2]
    for k in ("strut_stiffness_lbf_per_ft", "strut_damping_lbf_s_per_ft", "strut_rebound_damping_lbf_s_per_ft"):
        assert right[k] == left[k]
    assert (left["brake_group"], right["brake_group"], doc["gear"][0]["brake_group"]) == ("left", "right", "none")
    assert doc["gear"][0]["steer_max_deg"] == 10.0


def test_c172x_derivative_signs_are_physical(c172x: tuple[dict[str, Any], str, Path]) -> None:
    a = c172x[0]["aero"]
    assert a["cn_beta_per_rad"] > 0  # weathercock stable
    assert a["cy_beta_per_rad"] < 0
    assert a["croll_p_per_rad"] < 0  # roll damping
    assert a["cm_q_per_rad"] < 0  # pitch damping
    assert a["cn_r_per_rad"] < 0  # yaw damping
    # plant/src/aero.rs: positive rudder is trailing edge left and yaws left; the fin's force
    # then points right.
    assert a["cn_dr_per_rad"] < 0
    assert a["cy_dr_per_rad"] > 0
    assert a["croll_da_per_rad"] > 0  # positive aileron rolls right
    assert a["cm_de_per_rad"] < 0  # trailing edge down pitches down
    assert a["cm_alpha_per_rad"] < 0
    assert (a["span_ft"], a["wing_area_ft2"], a["chord_ft"]) == (36.0, 174.0, 4.9)  # <metrics>


def test_output_is_toml_with_only_schema_keys_and_commented(c172x: tuple[dict[str, Any], str, Path]) -> None:
    doc, text, _ = c172x
    assert set(doc) == TOP
    assert doc["tire_model"] == "jsbsim"
    assert doc["source"] == "JSBSim 1.3.3, the jsbsim package's aircraft/c172x/c172x.xml"
    assert set(doc["mass"]) == MASS
    assert set(doc["aero"]) <= AERO and set(doc["aero"]) >= AERO - {"side_parts", "sideslip", "alpha", "ref_yn_ft"}
    for p in doc["aero"].get("side_parts", []):
        assert set(p) == SIDE
    assert set(doc["controls"]) == CONTROLS
    assert 1 <= len(doc["gear"]) <= 8
    for g in doc["gear"]:
        keys = set(g)
        assert GEAR_REQ <= keys
        assert len(keys & DAMP) == 1 and len(keys & REBOUND) == 1
        extra = keys - GEAR_REQ - DAMP - REBOUND
        assert extra == (STEER if g["kind"] == "steerable" else set())
        assert g["rolling_friction"] <= g["static_friction"] and g["dynamic_friction"] <= g["static_friction"]
    # Every value line carries a comment naming its source.
    for line in text.splitlines():
        if "=" in line and not line.startswith("#") and not line.startswith("["):
            if line.split("=")[0].strip() in ("name", "source") and "#" not in line:
                continue
            assert "#" in line, line


def _copy_root(tmp: Path, name: str, edit: Any) -> Path:
    """A JSBSim root in ``tmp`` with c172x's XML, edited, as aircraft ``name``."""
    (tmp / "aircraft" / name).mkdir(parents=True)
    for d in ("engine", "systems"):
        os.symlink(JSB_ROOT / d, tmp / d)
    for f in C172X.parent.iterdir():  # c172ap.xml, the autopilot c172x.xml names
        if f.is_file() and f != C172X:
            shutil.copy(f, tmp / "aircraft" / name / f.name)
    tree = ET.parse(C172X)
    edit(tree.getroot())
    xml = tmp / "aircraft" / name / f"{name}.xml"
    tree.write(xml)
    return xml


def test_missing_ground_reactions_is_refused_naming_it(tmp_path: Path) -> None:
    def drop(root: ET.Element) -> None:
        gr = root.find("ground_reactions")
        assert gr is not None
        root.remove(gr)
    xml = _copy_root(tmp_path, "nogear", drop)
    out = tmp_path / "out.toml"
    p = run_import(xml, out)
    assert p.returncode == 2
    assert "ground_reactions" in p.stderr and "Traceback" not in p.stderr
    assert not out.exists()


def test_unknown_element_in_a_contact_is_refused_naming_it(tmp_path: Path) -> None:
    def bogus(root: ET.Element) -> None:
        c = root.find("ground_reactions/contact")
        assert c is not None
        ET.SubElement(c, "tire_pressure").text = "30"
    xml = _copy_root(tmp_path, "bogus", bogus)
    out = tmp_path / "out.toml"
    p = run_import(xml, out)
    assert p.returncode == 2
    assert "tire_pressure" in p.stderr and "Nose Gear" in p.stderr and "Traceback" not in p.stderr
    assert not out.exists()


def test_unknown_unit_is_refused_naming_it(tmp_path: Path) -> None:
    def furlong(root: ET.Element) -> None:
        sc = root.find("ground_reactions/contact/spring_coeff")
        assert sc is not None
        sc.set("unit", "FURLONG/FORTNIGHT")
    p = run_import(_copy_root(tmp_path, "furlong", furlong), tmp_path / "out.toml")
    assert p.returncode == 2 and "FURLONG/FORTNIGHT" in p.stderr


def test_more_than_max_gear_contacts_keeps_every_bogey_and_names_the_dropped(tmp_path: Path) -> None:
    # c172x's 3 BOGEY and 3 STRUCTURE contacts and MAX_GEAR - 5 more STRUCTURE points: one
    # contact past the limit, the last STRUCTURE point.
    n_extra = MAX_GEAR - 5

    def more(root: ET.Element) -> None:
        gr = root.find("ground_reactions")
        assert gr is not None
        for i in range(n_extra):
            c = ET.SubElement(gr, "contact", type="STRUCTURE", name=f"EXTRA_{i}")
            loc = ET.SubElement(c, "location", unit="IN")
            for a, v in zip("xyz", (100.0 + 10 * i, 0.0, 60.0)):
                ET.SubElement(loc, a).text = str(v)
            ET.SubElement(c, "static_friction").text = "0.2"
            ET.SubElement(c, "dynamic_friction").text = "0.2"
            ET.SubElement(c, "spring_coeff", unit="N/M").text = "145939"
            ET.SubElement(c, "damping_coeff", unit="LBS/FT/SEC").text = "1000"
    xml = _copy_root(tmp_path, "many", more)
    out = tmp_path / "many.toml"
    p = run_import(xml, out)
    assert p.returncode == 0, p.stderr
    doc = tomllib.loads(out.read_text())
    names = [g["name"] for g in doc["gear"]]
    assert len(names) == MAX_GEAR and names[:3] == ["Nose Gear", "Left Main Gear", "Right Main Gear"]
    assert names[-2:] == [f"EXTRA_{n_extra - 3}", f"EXTRA_{n_extra - 2}"]
    assert doc["gear"][-1]["strut_stiffness_lbf_per_ft"] == pytest.approx(10000.0)  # N/M converted
    dropped = f"EXTRA_{n_extra - 1}"
    assert dropped in p.stderr and "not imported" in p.stderr
    assert dropped in out.read_text().split("\nname =")[0]  # in the header comment


def test_nine_bogeys_import_and_more_than_max_gear_bogeys_are_refused(tmp_path: Path) -> None:
    # JSBSim's pa28 has 9 BOGEY contacts (its tips and tail bumpers are BOGEYs): within the
    # limit since issue 34.
    p = run_import("pa28", tmp_path / "pa28.toml")
    assert p.returncode == 0, p.stderr
    assert len(tomllib.loads((tmp_path / "pa28.toml").read_text())["gear"]) == 9

    # c172x's nose gear copied until there are MAX_GEAR + 1 BOGEYs: refused, naming both.
    def bogeys(root: ET.Element) -> None:
        gr = root.find("ground_reactions")
        assert gr is not None
        nose = next(c for c in gr.findall("contact") if c.get("name") == "Nose Gear")
        have = sum(c.get("type") == "BOGEY" for c in gr.findall("contact"))
        for i in range(MAX_GEAR + 1 - have):
            c = copy.deepcopy(nose)
            c.set("name", f"BOGEY_{i}")
            gr.append(c)
    p = run_import(_copy_root(tmp_path, "bogeys", bogeys), tmp_path / "bogeys.toml")
    assert p.returncode == 2 and f"{MAX_GEAR + 1} BOGEY" in p.stderr and f"at most {MAX_GEAR}" in p.stderr


def test_an_aircraft_needing_flightgear_properties_gets_past_jsbsim(tmp_path: Path) -> None:
    # fokker100 stopped JSBSim with "/sim/model/pushback/position-norm does not exist" (survey0):
    # the property is created at its neutral value, and JSBSim runs the aircraft.
    p = run_import("fokker100", tmp_path / "f100.toml")
    assert "does not exist" not in p.stderr and "not importable" not in p.stderr and "Traceback" not in p.stderr


def test_castering_mains_are_carried_through(tmp_path: Path) -> None:
    out = tmp_path / "c182.toml"
    p = run_import("c182", out)
    assert p.returncode == 0, p.stderr
    doc = tomllib.loads(out.read_text())
    mains = [g for g in doc["gear"] if g["role"] == "main"]
    assert [g["kind"] for g in mains] == ["castering", "castering"]  # <max_steer> 360


def test_the_imported_file_loads_in_the_rust_plant(c172x: tuple[dict[str, Any], str, Path]) -> None:
    import rollout
    # roots() loads the aircraft file through plant::aircraft::Aircraft::load (the strict
    # schema of tire_model = "jsbsim"); the linear model it builds carries the file's mains, and
    # at 60 ft/s the wings carry part of the weight: the tires less than all of it.
    text = c172x[2].read_text()
    doc = tomllib.loads(text)
    model = rollout.roots(c172x[2], speed_fps=60.0)
    mains = sorted(g["name"] for g in doc["gear"] if g["role"] == "main")
    assert sorted(w["name"] for w in model["wheels"] if w["fz_lbf"] > 0) == mains
    weight = doc["mass"]["mass_slug"] * 32.174
    assert 0.5 * weight < model["total_tire_load_lbf"] < weight


def test_the_survey_tabulates_what_imports_and_why_the_rest_does_not(tmp_path: Path) -> None:
    # One aircraft that imports (c172x: a tricycle on fixed mains, stable at 40 kt), one that
    # cannot stand on its contacts (mk82, a bomb: two points on its axis), one whose mains caster
    # (c182: the castering terms of paper Eq. 8 leave nothing behind the c.g. to resist yaw: divergent).
    from rollout.jsbsim.survey import survey
    recs = {r["aircraft"]: r for r in survey(tmp_path, ["c172x", "mk82", "c182"], 40.0, 120.0)}
    assert recs["c172x"]["imported"] and recs["c172x"]["loads"] and recs["c172x"]["stable"]
    assert recs["c172x"]["main_kinds"] == ["fixed"]
    assert not recs["mk82"]["imported"] and "lie on one line" in recs["mk82"]["reason"]
    assert recs["c182"]["main_kinds"] == ["castering"] and recs["c182"]["stable"] is False
    assert max(re for re, _ in recs["c182"]["roots"]) > 0.0
    md = (tmp_path / "survey.md").read_text()
    assert md.count("\n| ") == 3 and "2 of 3 aircraft import." in md  # one row per aircraft


def test_the_paper_law_import_has_the_jsbsim_law_s_linear_model(tmp_path: Path) -> None:
    # Two files of one aircraft, two tire laws: at zero slip they must agree (the paper law's
    # y_alpha is the magic formula's slope there, neither has an aligning moment), so the linear
    # model the Rust loader builds from each, through different code (tire::TireDerivatives of
    # the paper's keys, the jsbsim law's derived slope), has the same roots.
    import rollout
    files = {}
    for law in ("jsbsim", "paper"):
        out = tmp_path / f"737_{law}.toml"
        p = subprocess.run([sys.executable, "-m", "rollout.jsbsim", "import", "737", "--tire-model", law,
                            "--out", str(out)], capture_output=True, text=True, timeout=300)
        assert p.returncode == 0, p.stderr
        files[law] = out
    assert 'tire_model = "paper"' in files["paper"].read_text()
    # The A matrices, not the roots: the 737's pair is nearly double at 100 ft/s, where a root
    # moves with the square root of a change (the file's 6 significant digits).
    a = {law: rollout.roots(f, speed_fps=100.0)["a"] for law, f in files.items()}
    for row_j, row_p in zip(a["jsbsim"], a["paper"]):
        for x, y in zip(row_j, row_p):
            assert abs(x - y) <= 1e-5 * abs(x), a


def test_the_survey_validates_what_imports_against_jsbsim(tmp_path: Path) -> None:
    # The 737 flown against JSBSim by the survey: its static loads within the 1 % target, the
    # rudder step's heading and offset within 5 % of JSBSim's peaks, the crosswind's deceleration
    # within 3 % and its heading and offset within 5 % (docs/validation.md), each marked met.
    from rollout.jsbsim.survey import survey
    (rec,) = survey(tmp_path, ["737"], 40.0, 300.0, validate=True)
    rs, br, cw = rec["rudder-step"], rec["brake"], rec["crosswind"]
    assert "error" not in rs and "error" not in br and "error" not in cw, rec
    assert rs["static_load_max_rel"] < 0.01 and abs(br["decel_rel"]) < 0.03
    assert rs["heading_rel"] < 0.05 and rs["lateral_rel"] < 0.05
    assert abs(cw["decel_rel"]) < 0.03 and cw["heading_rel"] < 0.05 and cw["lateral_rel"] < 0.05
    assert rec["targets_missed"] == 0 and rec["targets_met"] == 7 and all(v is True for v in rec["targets"].values())
    assert "| 737 |" in (tmp_path / "survey-validate.md").read_text()
    assert "| 737 |" in (tmp_path / "survey.md").read_text().split("Against JSBSim")[1]
