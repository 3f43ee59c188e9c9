"""The aircraft XML as the importer reads it: the file with the sections it includes
(:func:`read_aircraft`), its tables checked (:func:`check_tables`), units converted as JSBSim's
FGXMLElement converts them, every <contact> of <ground_reactions> with FGLGear's defaults
(:func:`parse_contacts`), what the plant has no place for (:func:`unmapped_elements`), and the
sideslip extent of the aerodynamic tables (:func:`beta_table_extent`). Parsed with
:mod:`xml.etree`; JSBSim is not run."""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from dataclasses import dataclass, field
from pathlib import Path

from .common import refuse


# --- The file and what it includes, as FGFDMExec::ReadFile and FGModel::Upload read them. ---

SYSTEM_TAGS = ("system", "flight_control", "autopilot")
"""Sections whose ``file`` is looked for in the aircraft's folder, its Systems/ folder and
JSBSim's systems/ folder (FGFCS::FindFullPathName); the others only in the aircraft's folder
(FGModel::FindFullPathName)."""


def _parse(path: Path, what: str) -> ET.Element:
    """The root element of an XML file, refused (naming it and why) when it cannot be read."""
    try:
        return ET.parse(path).getroot()
    except ET.ParseError as e:
        refuse(f"{path}: {what} is not well-formed XML: {e}")
    except OSError as e:
        refuse(f"{path}: {what} cannot be read: {e.strerror or e}")


def read_aircraft(xml_path: Path, root_dir: Path) -> ET.Element:
    """The aircraft's <fdm_config> with every top-level section that names a ``file`` replaced
    by that file's element, as JSBSim reads it (an <output> is left: its file is an output
    directive, not a section). Refuses a file that is not well-formed, an included file that is
    missing or of another element, and a root that is not <fdm_config>: the JSBSim 1.x format
    (<FDM_CONFIG>) JSBSim 1.3.3 does not load."""
    root = _parse(xml_path, "the aircraft file")
    if root.tag != "fdm_config":
        empty = [c.tag for c in root if c.tag.isupper() and len(c) == 0 and not (c.text or "").strip()]
        refuse(f"{xml_path}: the root element is <{root.tag}> (version {root.get('VERSION', root.get('version', '?'))!r}), "
               "not <fdm_config>: the JSBSim 1.x format, which JSBSim 1.3.3 does not load (it needs <fdm_config> "
               "version 2.0)" + (f"; its {', '.join(f'<{t}>' for t in empty)} are empty: a template" if empty else ""))
    folder = xml_path.parent
    for i, el in enumerate(list(root)):
        name = el.get("file")
        if name is None or el.tag == "output":
            continue
        dirs = [folder] + ([folder / "Systems", root_dir / "systems"] if el.tag in SYSTEM_TAGS else [])
        names = [name] if name.lower().endswith(".xml") else [name + ".xml", name]
        found = next((d / n for d in dirs for n in names if (d / n).is_file()), None)
        if found is None:
            refuse(f"{xml_path}: <{el.tag} file=\"{name}\">: the included file is missing (looked for "
                   f"{' or '.join(names)} in {', '.join(str(d) for d in dirs)})")
        sub = _parse(found, f"<{el.tag} file=\"{name}\">")
        if sub.tag != el.tag:
            refuse(f"{found}: <{el.tag} file=\"{name}\"> includes a file whose root is <{sub.tag}>, not <{el.tag}>")
        for k, v in el.attrib.items():
            if k != "file":
                sub.set(k, v)
        root.remove(el)
        root.insert(i, sub)
    return root


TABLE_SECTIONS = ("aerodynamics", "ground_reactions", "flight_control", "system", "autopilot")
"""The sections whose <table>s JSBSim evaluates while the importer probes it."""


def _floats(words: list[str], where: str) -> list[float]:
    try:
        return [float(w) for w in words]
    except ValueError:
        refuse(f"{where}: {' '.join(words)!r} is not a row of numbers")


def _rising(keys: list[float], where: str, what: str) -> None:
    for a, b in zip(keys, keys[1:]):
        if not b > a:
            refuse(f"{where}: its {what} do not rise ({b:g} after {a:g}): FGTable looks its breakpoints "
                   "up in rising order")


def check_tables(root: ET.Element, xml_path: str) -> None:
    """Every <table> of :data:`TABLE_SECTIONS`: its row breakpoints, its column breakpoints and
    the breakPoint of its <tableData> pages must each rise, and every entry be a number;
    refused otherwise, naming the table (its name or the function holding it) and why."""
    for sec in root:
        if sec.tag not in TABLE_SECTIONS:
            continue
        parents = {c: p for p in sec.iter() for c in p}
        for n, t in enumerate(sec.iter("table")):
            owner: ET.Element | None = t
            while owner is not None and owner.get("name") is None:
                owner = parents.get(owner)
            label = (f"<table> in <{owner.tag} name=\"{owner.get('name')}\">" if owner is not None and owner is not t
                     else f"<table name=\"{t.get('name')}\">" if owner is t else f"table {n + 1}")
            where = f"{xml_path}: <{sec.tag}>: {label}"
            _check_pages(t, len(t.findall("independentVar")), where)


def _check_pages(el: ET.Element, dims: int, where: str) -> None:
    """The <tableData> under ``el`` (a <table>, or a page of a table of 3 or more variables whose
    pages hold pages): their breakPoints rise, and each 1- or 2-variable page is checked."""
    pages = el.findall("tableData")
    if not pages:
        refuse(f"{where}: no <tableData>")
    if len(pages) > 1 or dims > 2:
        _rising(_floats([p.get("breakPoint", "") for p in pages], where), where, "<tableData breakPoint>s")
    for page in pages:
        if page.findall("tableData"):
            _check_pages(page, dims - 1, where)
            continue
        rows = [r.split() for r in (page.text or "").strip().splitlines() if r.strip()]
        if not rows:
            refuse(f"{where}: an empty <tableData>")
        if dims <= 1:
            for r in rows:
                if len(r) != 2:
                    refuse(f"{where}: a row of {len(r)} numbers in a table of one variable (breakpoint, value)")
            _rising([_floats(r, where)[0] for r in rows], where, "row breakpoints")
            continue
        col_keys = _floats(rows[0], where)
        _rising(col_keys, where, "column breakpoints")
        body = [_floats(r, where) for r in rows[1:]]
        for nums in body:
            if len(nums) != len(col_keys) + 1:
                refuse(f"{where}: a row of {len(nums)} numbers under {len(col_keys)} column breakpoints")
        _rising([nums[0] for nums in body], where, "row breakpoints")


# --- Units, as JSBSim's FGXMLElement converts them (src/input_output/FGXMLElement.cpp). ---

_IN_PER = {"IN": 1.0, "FT": 12.0, "M": 3.2808399 * 12.0, "CM": 0.032808399 * 12.0}
_UNITS: dict[str, dict[str, float]] = {
    # target unit: {source unit: factor to the target}
    "IN": _IN_PER,
    "LBS/FT": {"LBS/FT": 1.0, "N/M": 1.0 / 14.5939},
    "LBS/FT/SEC": {"LBS/FT/SEC": 1.0, "N/M/SEC": 1.0 / 14.5939},
    "LBS/FT2/SEC2": {"LBS/FT2/SEC2": 1.0, "N/M2/SEC2": 1.0 / 47.880259},
    "DEG": {"DEG": 1.0, "RAD": 180.0 / math.pi},
    "LBS": {"LBS": 1.0, "KG": 1.0 / 0.45359237},
}


def _number(el: ET.Element, where: str) -> float:
    """The number an element holds (JSBSim's GetDataAsNumber), refused if it is not one."""
    text = (el.text or "").strip()
    try:
        return float(text)
    except ValueError:
        refuse(f"{where}: <{el.tag}> holds {text!r}, not a number")


def convert(el: ET.Element, target: str, where: str) -> tuple[float, str]:
    """The value of ``el`` in ``target`` units and a note of the conversion.

    As FGXMLElement::FindElementValueAsNumberConvertTo: without a ``unit`` attribute the value
    is taken as already in ``target``; an attribute naming a unit this importer (or JSBSim)
    cannot convert to ``target`` is refused, naming it."""
    value = _number(el, where)
    unit = el.get("unit")
    if unit is None:
        return value, f"no unit attribute: taken as {target}, as JSBSim does"
    table = _UNITS[target]
    if unit not in table:
        refuse(f"{where}: <{el.tag} unit=\"{unit}\">: unknown unit {unit!r} for a quantity in "
               f"{target} (known: {', '.join(sorted(table))})")
    f = table[unit]
    return value * f, (unit if f == 1.0 else f"{unit} converted to {target}")


def _triplet_in(el: ET.Element, where: str) -> tuple[float, float, float]:
    """A <location> triplet in inches (FindElementTripletConvertTo("IN"))."""
    unit = el.get("unit", "IN")
    if unit not in _IN_PER:
        refuse(f"{where}: <location unit=\"{unit}\">: unknown unit {unit!r} (known: "
               f"{', '.join(sorted(_IN_PER))})")
    out = []
    for axis in ("x", "y", "z"):
        c = el.find(axis)
        out.append(0.0 if c is None else _number(c, where) * _IN_PER[unit])
    return out[0], out[1], out[2]


# --- The XML: the aircraft file's <ground_reactions> and what else the importer reads. ---

CONTACT_ELEMENTS = {
    "location", "static_friction", "dynamic_friction", "rolling_friction", "spring_coeff",
    "damping_coeff", "damping_coeff_rebound", "max_steer", "castered", "brake_group",
    "retractable", "strut_force", "table", "orientation",
}
"""The children of <contact> FGLGear's constructor reads (src/models/FGLGear.cpp)."""


@dataclass
class Law:
    """A damping coefficient and its law (linear or SQUARE), with its source."""

    value: float
    square: bool
    source: str


@dataclass
class Contact:
    """One <contact> of <ground_reactions>, in JSBSim's units (inches, lbf, ft, s)."""

    index: int
    name: str
    bogey: bool
    xyz_in: tuple[float, float, float]
    spring: float
    spring_src: str
    damping: Law
    rebound: Law
    static_friction: float
    dynamic_friction: float
    rolling_friction: float
    friction_src: dict[str, str]
    max_steer_deg: float
    castered: bool
    steer_src: str
    brake_group: str
    brake_src: str
    notes: list[str] = field(default_factory=list)
    orientation_rad: tuple[float, float, float] = (0.0, 0.0, 0.0)
    """<orientation> (roll, pitch, yaw), rad: a BOGEY's wheel axes turned from the body's."""


def _strut_force(el: ET.Element, index: int, where: str) -> tuple[float, Law, Law]:
    """A <strut_force> function recognized as a linear spring with linear compression and
    rebound damping, the form of c172x's right main gear:

        sum( product(value K, gear/unit[i]/compression-ft),
             ifthen( ge(gear/unit[i]/compression-velocity-fps, value 0),
                     product(value B, compression-velocity-fps),
                     product(value R, compression-velocity-fps) ) )

    gives spring -K, damping -B and rebound -R (FGLGear applies the function's value as the
    strut force, negative pushing the aircraft up). Any other function is refused."""
    bad = f"{where}: <strut_force>: a function this importer cannot represent as a spring and " \
          "dampers (only sum(product(value, compression-ft), ifthen(ge(compression-velocity-fps, 0), " \
          "product(value, velocity), product(value, velocity))) is understood)"
    fn = el.find("function")
    if fn is None or len(fn) != 1 or fn[0].tag != "sum":
        refuse(bad)
    comp = f"gear/unit[{index}]/compression-ft"
    vel = f"gear/unit[{index}]/compression-velocity-fps"

    def gain(prod: ET.Element, prop: str) -> float:
        if prod.tag != "product" or len(prod) != 2:
            refuse(bad)
        vals = [c for c in prod if c.tag == "value"]
        props = [c for c in prod if c.tag == "property"]
        if len(vals) != 1 or len(props) != 1 or (props[0].text or "").strip() != prop:
            refuse(bad)
        return _number(vals[0], where)

    spring: float | None = None
    damp: float | None = None
    reb: float | None = None
    for term in fn[0]:
        if term.tag == "product" and spring is None:
            spring = -gain(term, comp)
        elif term.tag == "ifthen" and damp is None and len(term) == 3:
            cond, yes, no = term[0], term[1], term[2]
            if cond.tag != "ge" or len(cond) != 2 or cond[0].tag != "property" \
                    or (cond[0].text or "").strip() != vel or cond[1].tag != "value" \
                    or _number(cond[1], where) != 0.0:
                refuse(bad)
            damp, reb = -gain(yes, vel), -gain(no, vel)
        else:
            refuse(bad)
    if spring is None or damp is None or reb is None:
        refuse(bad)
    return (spring, Law(damp, False, "<strut_force> function, compression-velocity-fps >= 0 branch"),
            Law(reb, False, "<strut_force> function, compression-velocity-fps < 0 branch"))


def parse_contacts(root: ET.Element, empty_weight_lbs: float, xml_path: str) -> tuple[list[Contact], list[str]]:
    """Every <contact> of <ground_reactions>, with FGLGear's defaults where an element is
    absent, and the notes of what is not mapped (for the header). Refuses an aircraft without
    <ground_reactions> and a contact with an element it does not understand."""
    gr = root.find("ground_reactions")
    if gr is None:
        refuse(f"{xml_path}: no landing gear: no <ground_reactions> element")
    for child in gr:
        # <documentation> and <description> are prose (JSBSim's FGXMLElement skips them).
        if child.tag in ("documentation", "description"):
            continue
        if child.tag != "contact":
            refuse(f"{xml_path}: <ground_reactions> holds <{child.tag}>, which this importer does not understand")
    unmapped: list[str] = []
    contacts = [parse_contact(el, i, empty_weight_lbs, xml_path, unmapped)
                for i, el in enumerate(gr.findall("contact"))]
    if not contacts:
        refuse(f"{xml_path}: no landing gear: <ground_reactions> has no <contact>")
    stance(contacts, root, xml_path)
    return contacts, unmapped


def stance(contacts: list[Contact], root: ET.Element, xml_path: str) -> None:
    """Refuses contacts that cannot hold the aircraft up: all at one point (a ball, a balloon's
    one contact, gear written as a placeholder at the c.g.), or all on one straight line (a bomb's
    two points along its body: nothing holds it in roll; a paraglider pilot's two feet side by side:
    nothing holds it in pitch). Whatever the attitude, a body on a point or a line turns freely
    about it."""
    pts = [c.xyz_in for c in contacts]
    names = ", ".join(c.name for c in contacts)
    floats = "; it floats on <buoyant_forces> (a balloon)" if root.find("buoyant_forces") is not None else ""
    x0 = pts[0]
    rel = [tuple(p[k] - x0[k] for k in range(3)) for p in pts[1:]]
    far = max(rel, key=lambda d: math.hypot(*d), default=(0.0, 0.0, 0.0))
    span = math.hypot(*far)
    if span < 1e-6:
        what = f"its one <contact> ({names}) is" if len(pts) == 1 else f"all {len(pts)} of its <contact>s ({names}) are"
        refuse(f"{xml_path}: cannot stand on its gear: {what} at one point ({x0[0]:g}, {x0[1]:g}, {x0[2]:g}) in: "
               f"nothing holds it in pitch or roll{floats}")
    u = tuple(d / span for d in far)
    off = max(math.hypot(*(d[1] * u[2] - d[2] * u[1], d[2] * u[0] - d[0] * u[2], d[0] * u[1] - d[1] * u[0]))
              for d in rel)
    if off < 1e-6:
        axis = max(range(3), key=lambda k: abs(u[k]))
        holds = {0: "fore and aft: nothing holds it in roll", 1: "side by side: nothing holds it in pitch",
                 2: "one above another: nothing holds it in pitch or roll"}[axis]
        refuse(f"{xml_path}: cannot stand on its gear: its {len(pts)} <contact>s ({names}) lie on one line, "
               f"{holds}{floats}")


def tilted_wheels(contacts: list[Contact]) -> list[Contact]:
    """The BOGEYs whose <orientation> turns the wheel from the body axes."""
    return [c for c in contacts if c.bogey and any(c.orientation_rad)]


def parse_contact(el: ET.Element, i: int, empty_weight_lbs: float, xml_path: str, unmapped: list[str]) -> Contact:
    """The <contact> ``el``, JSBSim's gear/unit[``i``]: its type and place, strut, friction,
    steering and brake group; what of it is not mapped is added to ``unmapped``."""
    name = el.get("name") or f"unit{i}"
    where = f"{xml_path}: <contact name=\"{name}\"> (gear/unit[{i}])"
    for c in el:
        if c.tag not in CONTACT_ELEMENTS:
            refuse(f"{where}: unknown element <{c.tag}> in a contact")
    ctype = el.get("type", "")
    if ctype not in ("BOGEY", "STRUCTURE"):
        refuse(f"{where}: type=\"{ctype}\" is neither BOGEY nor STRUCTURE")
    bogey = ctype == "BOGEY"
    loc = el.find("location")
    if loc is None:
        refuse(f"{where}: no <location>")
    xyz = _triplet_in(loc, where)
    for t in el.findall("table"):
        refuse(f"{where}: <table name=\"{t.get('name', '')}\"> (a CORNERING_COEFF side-force table): "
               "the jsbsim tire model has Pacejka's law only and cannot represent it")
    ori = el.find("orientation")
    angles = _triplet_in_rad(ori, where) if ori is not None else (0.0, 0.0, 0.0)
    spring, spring_src, damping, rebound = _strut(el, i, name, bogey, empty_weight_lbs, where, unmapped)
    fr, fsrc = _friction(el, bogey, where)
    max_steer, castered, steer_src = _steering(el, where)
    group, bsrc = _brake_group(el, where)
    unit = Contact(i, name, bogey, xyz, spring, spring_src, damping, rebound,
                   fr["static_friction"], fr["dynamic_friction"], fr["rolling_friction"], fsrc,
                   max_steer, castered, steer_src, group, bsrc, orientation_rad=angles)
    rt = el.find("retractable")
    if rt is not None and _number(rt, where) != 0.0:
        unmapped.append(f"contact {name!r}: <retractable>1: imported down and locked (the plant has no gear retraction)")
    if ori is not None and (not bogey or not any(angles)):
        unmapped.append(f"contact {name!r}: <orientation> " + ("all zero: nothing to map" if not any(angles) else
                        "on a STRUCTURE point: FGLGear compresses it along the ground normal whatever its axes"))
    if not bogey and el.find("max_steer") is not None:
        unmapped.append(f"contact {name!r}: <max_steer> on a STRUCTURE point: FGLGear does not steer it")
    return unit


def _strut(el: ET.Element, i: int, name: str, bogey: bool, empty_weight_lbs: float, where: str,
           unmapped: list[str]) -> tuple[float, str, Law, Law]:
    """The strut of a contact: spring (lbf/ft) and its source, compression and rebound damping;
    from <strut_force>, else <spring_coeff>, <damping_coeff>, <damping_coeff_rebound> with
    FGLGear's defaults (zero for a BOGEY, EmptyWeight-based for a STRUCTURE point)."""
    if bogey:
        spring, damp0, reb_factor = 0.0, 0.0, 1.0
        default = "absent: FGLGear's BOGEY default 0"
    else:
        spring, damp0, reb_factor = empty_weight_lbs, empty_weight_lbs, 10.0
        default = "absent: FGLGear's STRUCTURE default"
    spring_src = f"{default} (EmptyWeight {empty_weight_lbs:g} lbs as lbf/ft)" if not bogey else default
    sforce = el.find("strut_force")
    if sforce is not None:
        for k in ("spring_coeff", "damping_coeff", "damping_coeff_rebound"):
            if el.find(k) is not None:
                unmapped.append(f"contact {name!r}: <{k}> ignored, as FGLGear ignores it beside <strut_force>")
        spring, damping, rebound = _strut_force(sforce, i, where)
        return spring, f"<strut_force> function: -(value) x gear/unit[{i}]/compression-ft", damping, rebound
    sc = el.find("spring_coeff")
    if sc is not None:
        spring, note = convert(sc, "LBS/FT", where)
        spring_src = f"<spring_coeff> ({note})"
    dc = el.find("damping_coeff")
    if dc is not None:
        damping = _damping(dc, where)
    else:
        damping = Law(damp0, False, default + (" (= the spring value, as lbf s/ft)" if not bogey else ""))
    rc = el.find("damping_coeff_rebound")
    if rc is not None:
        rebound = _damping(rc, where)
    elif dc is not None or bogey:
        rebound = Law(damping.value, damping.square,
                      "absent: FGLGear's fallback, the compression value and law")
    else:
        rebound = Law(damp0 * reb_factor, False, "absent: FGLGear's STRUCTURE default (10 x the spring value)")
    return spring, spring_src, damping, rebound


def _friction(el: ET.Element, bogey: bool, where: str) -> tuple[dict[str, float], dict[str, str]]:
    """Static, dynamic and rolling friction of a contact and their sources (FGLGear's defaults:
    0 for a BOGEY, 1.0 static and dynamic for a STRUCTURE point, rolling 0)."""
    sf, df = (0.0, 0.0) if bogey else (1.0, 1.0)
    fsrc: dict[str, str] = {}
    fr = {"static_friction": sf, "dynamic_friction": df, "rolling_friction": 0.0}
    for k in fr:
        e = el.find(k)
        if e is not None:
            fr[k] = _number(e, where)
            fsrc[k] = f"<{k}>"
        else:
            fsrc[k] = "absent: FGLGear's default " + ("1.0 for a STRUCTURE point" if not bogey and k != "rolling_friction" else "0")
    return fr, fsrc


def _steering(el: ET.Element, where: str) -> tuple[float, bool, str]:
    """A contact's <max_steer> (deg, 0: fixed), whether it casters (<castered>, or a max_steer
    of 360 without it), and the source."""
    ms = el.find("max_steer")
    max_steer, steer_src = 0.0, "absent: FGLGear's default 0 (fixed)"
    if ms is not None:
        max_steer, note = convert(ms, "DEG", where)
        steer_src = f"<max_steer> ({note})"
    ce = el.find("castered")
    castered = (max_steer == 360.0 and ce is None) or (ce is not None and _number(ce, where) != 0.0)
    if ce is not None:
        steer_src += f", <castered> {_number(ce, where):g}"
    return max_steer, castered, steer_src


BRAKE_GROUPS = {"LEFT": "left", "RIGHT": "right", "CENTER": "center", "NOSE": "center",
                "TAIL": "center", "NONE": "none", "": "none"}
"""FGLGear's <brake_group> values and the plant's brake group of each."""


def _brake_group(el: ET.Element, where: str) -> tuple[str, str]:
    """A contact's brake group (the plant's name) and its source."""
    bg = el.find("brake_group")
    btxt = (bg.text or "").strip() if bg is not None else ""
    if btxt not in BRAKE_GROUPS:
        refuse(f"{where}: <brake_group>{btxt}</brake_group> is not one of LEFT, RIGHT, CENTER, NOSE, TAIL, NONE")
    bsrc = f"<brake_group>{btxt}</brake_group>" if bg is not None else "absent: FGLGear's bgNone"
    if btxt in ("NOSE", "TAIL"):
        bsrc += " (FGLGear maps it to bgCenter)"
    return BRAKE_GROUPS[btxt], bsrc


def _triplet_in_rad(el: ET.Element, where: str) -> tuple[float, float, float]:
    """An <orientation> triplet (roll, pitch, yaw) in rad."""
    unit = el.get("unit", "RAD")
    table = {"RAD": 1.0, "DEG": math.pi / 180.0}
    if unit not in table:
        refuse(f"{where}: <orientation unit=\"{unit}\">: unknown unit {unit!r}")
    vals = []
    for axis in ("roll", "pitch", "yaw"):
        c = el.find(axis)
        vals.append(0.0 if c is None else _number(c, where) * table[unit])
    return vals[0], vals[1], vals[2]


def _damping(el: ET.Element, where: str) -> Law:
    """A <damping_coeff> or <damping_coeff_rebound>: linear, or the SQUARE law."""
    kind = el.get("type")
    if kind not in (None, "SQUARE"):
        refuse(f"{where}: <{el.tag} type=\"{kind}\">: unknown damping law (only SQUARE or none)")
    if kind == "SQUARE":
        v, note = convert(el, "LBS/FT2/SEC2", where)
        return Law(v, True, f"<{el.tag} type=\"SQUARE\"> ({note})")
    v, note = convert(el, "LBS/FT/SEC", where)
    return Law(v, False, f"<{el.tag}> ({note})")


def empty_weight(root: ET.Element, xml_path: str) -> float:
    """<mass_balance><emptywt> in lbs (FGLGear's STRUCTURE defaults use it); 0, FGMassBalance's
    default, without one (measured: inertia/empty-weight-lbs 0 for J246, whose mass is point masses)."""
    e = root.find("mass_balance/emptywt")
    if e is None:
        return 0.0
    return convert(e, "LBS", f"{xml_path}: <mass_balance>")[0]


def unmapped_elements(root: ET.Element) -> list[str]:
    """What of the aircraft the plant has no place for, for the header."""
    out: list[str] = []
    prop = root.find("propulsion")
    if prop is not None:
        engines = [e.get("file", "?") for e in prop.findall("engine")]
        tanks = len(prop.findall("tank"))
        out.append(f"<propulsion>: engines {engines} and {tanks} tanks not imported (the plant has no "
                   "engine; the tanks' initial fuel is in the mass below)")
    for fc in root.findall("flight_control") + root.findall("system") + root.findall("autopilot"):
        label = fc.get("name") or fc.get("file") or "?"
        chans = [c.get("name", "?") for c in fc.findall("channel")]
        out.append(f"<{fc.tag} {label!r}>: channels {chans} not imported beyond the rudder, "
                   "aileron and elevator limits, the pedal-to-wheel steering and the brakes")
    aero = root.find("aerodynamics")
    if aero is not None:
        out.append("<aerodynamics>: linearized at the ground-roll state below, with its shape in sideslip "
                   "([aero.sideslip]) and in alpha ([aero.alpha]) tabulated where the notes below say; "
                   "ground effect in height, flaps, alpha-dot terms, stall hysteresis and the lift and "
                   "pitching moment against sideslip are not carried")
    return out


BETA_VARS = {"aero/beta-rad": 180.0 / math.pi, "aero/mag-beta-rad": 180.0 / math.pi,
             "aero/beta-deg": 1.0, "aero/mag-beta-deg": 1.0}


def beta_table_extent(root: ET.Element) -> float | None:
    """The largest |sideslip| breakpoint, deg, of the <aerodynamics> tables looked up in
    sideslip (None when no table is): beyond it FGTable holds the end value."""
    keys = beta_breakpoints_deg(root)
    return keys[-1] if keys else None


def beta_breakpoints_deg(root: ET.Element) -> list[float]:
    """Every |sideslip| breakpoint, deg, rising and without repeats, of the <aerodynamics>
    tables looked up in sideslip (``aero/beta-rad``, ``aero/mag-beta-deg``, ...); empty when no
    table is."""
    found: set[float] = set()
    aero = root.find("aerodynamics")
    if aero is None:
        return []
    for t in aero.iter("table"):
        ivs = t.findall("independentVar")
        data = t.find("tableData")
        if data is None:
            continue
        rows = [r.split() for r in (data.text or "").strip().splitlines() if r.strip()]
        for iv in ivs:
            var = (iv.text or "").strip()
            if var not in BETA_VARS:
                continue
            look = iv.get("lookup", "row")
            try:
                if look == "column":
                    keys = [float(x) for x in rows[0]]
                elif len(ivs) == 1:
                    keys = [float(r[0]) for r in rows]
                else:
                    keys = [float(r[0]) for r in rows[1:]]
            except (ValueError, IndexError):
                continue
            found.update(abs(k) * BETA_VARS[var] for k in keys)
    return sorted(found)
