"""``rollout-jsbsim``: a JSBSim aircraft as a rollout aircraft file: import, and a survey of every aircraft JSBSim ships.

    rollout-jsbsim import NAME_OR_XML --out configs/aircraft/NAME.toml [--speed-kt 40]
    rollout-jsbsim validate NAME --maneuver M --speed-kt U --size X --out DIR (rollout.jsbsim_validate)

NAME_OR_XML is one of JSBSim's shipped aircraft (``jsbsim.get_default_root_dir()/aircraft/
NAME/NAME.xml``) or the path of an aircraft XML in JSBSim's layout (``ROOT/aircraft/NAME/
NAME.xml``, with ROOT holding ``engine/`` and ``systems/``). The output is a
``tire_model = "jsbsim"`` aircraft file (its keys: README, "Configuration files"): mass, c.g. and inertia
as JSBSim computes them after loading the model and running the initial condition; every
contact unit of ``<ground_reactions>`` (parsed here with :mod:`xml.etree`, units converted as
JSBSim's FGXMLElement converts them); the aerodynamic derivatives of the plant's model
(``plant/src/aero.rs``) taken from JSBSim's own aerodynamics on its gear at ``--speed-kt`` by
central differences; control limits from JSBSim's FCS. Every value carries a comment naming
the XML element or JSBSim property it came from, and what cannot be mapped is listed in the
header. Anything the importer does not understand is refused with exit status 2 and a
message naming it; the file is written only when complete.

This module does not use the Rust extension; importing it loads the ``rollout`` package (whose
``__init__`` loads the extension) but nothing here calls it.
"""

from __future__ import annotations

import argparse
import contextlib
import json
import math
import os
import re
import sys
import xml.etree.ElementTree as ET
from collections.abc import Callable, Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import NoReturn

MAX_GEAR = 8
"""plant::aircraft::MAX_GEAR: the most contact units an aircraft file may hold."""

KT_TO_FPS = 1.6878098571011957
"""Knots to ft/s (1852 m / 3600 s / 0.3048 m)."""


class ImportRefused(Exception):
    """The aircraft cannot be imported; the message names why (exit status 2)."""


def refuse(msg: str) -> NoReturn:
    """Raises :class:`ImportRefused` with ``msg``."""
    raise ImportRefused(msg)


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
        refuse(f"{xml_path}: no <ground_reactions> element: nothing to roll on")
    unmapped: list[str] = []
    contacts: list[Contact] = []
    for child in gr:
        # <documentation> and <description> are prose (JSBSim's FGXMLElement skips them).
        if child.tag in ("documentation", "description"):
            continue
        if child.tag != "contact":
            refuse(f"{xml_path}: <ground_reactions> holds <{child.tag}>, which this importer does not understand")
    for i, el in enumerate(gr.findall("contact")):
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
        if ori is not None:
            angles = _triplet_in_rad(ori, where)
            if any(a != 0.0 for a in angles) and bogey:
                refuse(f"{where}: <orientation> {angles} rad: a tilted wheel cannot be represented")
        # FGLGear's defaults: zero for a BOGEY, EmptyWeight-based for a STRUCTURE point.
        if bogey:
            spring, damp0, reb_factor = 0.0, 0.0, 1.0
            sf, df = 0.0, 0.0
            default = "absent: FGLGear's BOGEY default 0"
        else:
            spring, damp0, reb_factor = empty_weight_lbs, empty_weight_lbs, 10.0
            sf, df = 1.0, 1.0
            default = "absent: FGLGear's STRUCTURE default"
        spring_src = f"{default} (EmptyWeight {empty_weight_lbs:g} lbs as lbf/ft)" if not bogey else default
        sforce = el.find("strut_force")
        if sforce is not None:
            for k in ("spring_coeff", "damping_coeff", "damping_coeff_rebound"):
                if el.find(k) is not None:
                    unmapped.append(f"contact {name!r}: <{k}> ignored, as FGLGear ignores it beside <strut_force>")
            spring, damping, rebound = _strut_force(sforce, i, where)
            spring_src = f"<strut_force> function: -(value) x gear/unit[{i}]/compression-ft"
        else:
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
        fsrc: dict[str, str] = {}
        fr = {"static_friction": sf, "dynamic_friction": df, "rolling_friction": 0.0}
        for k in fr:
            e = el.find(k)
            if e is not None:
                fr[k] = _number(e, where)
                fsrc[k] = f"<{k}>"
            else:
                fsrc[k] = "absent: FGLGear's default " + ("1.0 for a STRUCTURE point" if not bogey and k != "rolling_friction" else "0")
        ms = el.find("max_steer")
        max_steer, steer_src = 0.0, "absent: FGLGear's default 0 (fixed)"
        if ms is not None:
            max_steer, note = convert(ms, "DEG", where)
            steer_src = f"<max_steer> ({note})"
        ce = el.find("castered")
        castered = (max_steer == 360.0 and ce is None) or (ce is not None and _number(ce, where) != 0.0)
        if ce is not None:
            steer_src += f", <castered> {_number(ce, where):g}"
        bg = el.find("brake_group")
        btxt = (bg.text or "").strip() if bg is not None else ""
        groups = {"LEFT": "left", "RIGHT": "right", "CENTER": "center", "NOSE": "center",
                  "TAIL": "center", "NONE": "none", "": "none"}
        if btxt not in groups:
            refuse(f"{where}: <brake_group>{btxt}</brake_group> is not one of LEFT, RIGHT, CENTER, NOSE, TAIL, NONE")
        bsrc = f"<brake_group>{btxt}</brake_group>" if bg is not None else "absent: FGLGear's bgNone"
        if btxt in ("NOSE", "TAIL"):
            bsrc += " (FGLGear maps it to bgCenter)"
        unit = Contact(i, name, bogey, xyz, spring, spring_src, damping, rebound,
                    fr["static_friction"], fr["dynamic_friction"], fr["rolling_friction"], fsrc,
                    max_steer, castered, steer_src, groups[btxt], bsrc)
        rt = el.find("retractable")
        if rt is not None and _number(rt, where) != 0.0:
            unmapped.append(f"contact {name!r}: <retractable>1: imported down and locked (the plant has no gear retraction)")
        if ori is not None:
            unmapped.append(f"contact {name!r}: <orientation> all zero: nothing to map")
        if not bogey and el.find("max_steer") is not None:
            unmapped.append(f"contact {name!r}: <max_steer> on a STRUCTURE point: FGLGear does not steer it")
        contacts.append(unit)
    if not contacts:
        refuse(f"{xml_path}: <ground_reactions> has no <contact>")
    return contacts, unmapped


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


def _empty_weight(root: ET.Element, xml_path: str) -> float:
    """<mass_balance><emptywt> in lbs (FGLGear's STRUCTURE defaults use it)."""
    e = root.find("mass_balance/emptywt")
    if e is None:
        refuse(f"{xml_path}: no <mass_balance><emptywt>")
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
        out.append("<aerodynamics>: linearized at the ground-roll state below; its nonlinearity "
                   "(tables in alpha and beta, ground effect in height, flaps, alpha-dot terms, "
                   "stall hysteresis) is not carried")
    return out


# --- JSBSim itself. ---

@contextlib.contextmanager
def _stdout_to_stderr() -> Iterator[None]:
    """JSBSim prints its banner and messages on stdout (fd 1): send them to stderr."""
    sys.stdout.flush()
    saved = os.dup(1)
    os.dup2(2, 1)
    try:
        yield
    finally:
        sys.stdout.flush()
        os.dup2(saved, 1)
        os.close(saved)


def resolve(name_or_xml: str) -> tuple[Path, Path, str]:
    """(root dir, aircraft XML, model name) of a shipped aircraft name or an XML path."""
    import jsbsim
    p = Path(name_or_xml)
    if p.suffix.lower() == ".xml" or p.exists():
        if not p.is_file():
            refuse(f"{name_or_xml}: no such aircraft XML")
        p = p.resolve()
        if p.parent.name != p.stem:
            refuse(f"{p}: JSBSim's layout is ROOT/aircraft/NAME/NAME.xml; the folder is {p.parent.name!r}")
        return p.parent.parent.parent, p, p.stem
    root = Path(jsbsim.get_default_root_dir())
    xml = root / "aircraft" / name_or_xml / f"{name_or_xml}.xml"
    if not xml.is_file():
        refuse(f"{name_or_xml}: not one of JSBSim's shipped aircraft (no {xml}) and not an XML path")
    return root, xml, name_or_xml


class Fdm:
    """A JSBSim FGFDMExec with typed property access (the jsbsim package's own types)."""

    def __init__(self, root: Path, model: str) -> None:
        import jsbsim
        self.version = str(jsbsim.__version__)
        self.fdm = jsbsim.FGFDMExec(str(root))
        self.fdm.set_debug_level(0)
        if not self.fdm.load_model(model):
            refuse(f"JSBSim could not load {model} from {root}")
        self.fdm.disable_output()
        self.fdm.disable_input()
        self.fdm.set_dt(1.0 / 120.0)

    def __getitem__(self, key: str) -> float:
        return float(self.fdm[key])

    def __setitem__(self, key: str, value: float) -> None:
        self.fdm[key] = value

    def has(self, key: str) -> bool:
        """Whether the property exists."""
        try:
            self.fdm[key]
        except KeyError:
            return False
        return True

    def run_ic(self) -> None:
        """Applies the ic/ properties and evaluates every model once at that state."""
        if not self.fdm.run_ic():
            refuse("JSBSim's run_ic failed")

    def run(self) -> None:
        """One time step."""
        self.fdm.run()

    def units(self) -> int:
        """The number of contact units."""
        return int(self.fdm.get_ground_reactions().get_num_gear_units())


@dataclass
class State:
    """A ground-roll state: body velocity (ft/s), rates (rad/s), height and pitch."""

    u: float
    v: float
    w: float
    p: float = 0.0
    q: float = 0.0
    r: float = 0.0


@dataclass
class Rest:
    """The aircraft at rest on its gear, as JSBSim settles it."""

    theta_deg: float
    h_agl_ft: float
    wow: list[bool]


CONTROL_PROPS = ("fcs/rudder-pos-rad", "fcs/elevator-pos-rad", "fcs/left-aileron-pos-rad",
                 "fcs/right-aileron-pos-rad")


class Probe:
    """Evaluations of JSBSim's aerodynamics at a set state on the runway."""

    def __init__(self, fdm: Fdm, rest: Rest) -> None:
        self.f = fdm
        self.rest = rest

    def set_state(self, s: State) -> None:
        """Sets the ic/ state (level, on the rest height and pitch) and runs the IC."""
        f = self.f
        f["ic/h-agl-ft"] = self.rest.h_agl_ft
        f["ic/theta-deg"] = self.rest.theta_deg
        f["ic/phi-deg"] = 0.0
        f["ic/psi-true-deg"] = 0.0
        f["ic/u-fps"], f["ic/v-fps"], f["ic/w-fps"] = s.u, s.v, s.w
        f["ic/p-rad_sec"], f["ic/q-rad_sec"], f["ic/r-rad_sec"] = s.p, s.q, s.r
        f.run_ic()

    def settle_controls(self, s: State) -> dict[str, float]:
        """Runs the IC until the FCS's surface positions stop moving (actuators with lags and
        rate limits advance one step per run_ic); returns them."""
        last: dict[str, float] = {}
        for _ in range(400):
            self.set_state(s)
            now = {k: self.f[k] for k in CONTROL_PROPS}
            if last and all(abs(now[k] - last[k]) < 1e-9 for k in now):
                return now
            last = now
        refuse("JSBSim's FCS surface positions did not settle under a constant command")

    def coeffs(self, s: State) -> dict[str, float]:
        """JSBSim's aerodynamic loads at ``s`` as coefficients of the plant (body axes, about the
        c.g.; lift and drag in wind axes), with the dynamic pressure."""
        self.set_state(s)
        f = self.f
        qs = f["aero/qbar-psf"] * f["metrics/Sw-sqft"]
        b, c = f["metrics/bw-ft"], f["metrics/cbarw-ft"]
        return {
            "CY": f["forces/fby-aero-lbs"] / qs,
            "CL": f["forces/fwz-aero-lbs"] / qs,
            "CD": f["forces/fwx-aero-lbs"] / qs,
            "Cl": f["moments/l-aero-lbsft"] / (qs * b),
            "Cm": f["moments/m-aero-lbsft"] / (qs * c),
            "Cn": f["moments/n-aero-lbsft"] / (qs * b),
            "qbar": f["aero/qbar-psf"],
        }


def settle_on_gear(f: Fdm) -> Rest:
    """JSBSim's own rest attitude: dropped from just above the runway at zero speed with the
    engines off and the brakes on, then run for 8 s."""
    f["ic/vc-kts"] = 0.0
    f["ic/theta-deg"] = 0.0
    f["ic/phi-deg"] = 0.0
    f["ic/h-agl-ft"] = 20.0
    f.run_ic()
    f["ic/h-agl-ft"] = _touch_height(f)
    f.run_ic()
    for k in ("fcs/throttle-cmd-norm", "fcs/mixture-cmd-norm"):
        if f.has(k):
            f[k] = 0.0
    for b in ("left", "right", "center"):
        f[f"fcs/{b}-brake-cmd-norm"] = 1.0
    for _ in range(960):
        f.run()
    if abs(f["velocities/u-fps"]) > 0.5 or abs(f["velocities/q-rad_sec"]) > 0.01:
        refuse(f"JSBSim's aircraft did not come to rest on its gear (u {f['velocities/u-fps']:.2f} ft/s)")
    n = f.units()
    rest = Rest(f["attitude/theta-deg"], f["position/h-agl-ft"],
                [f.has(f"gear/unit[{i}]/WOW") and bool(f[f"gear/unit[{i}]/WOW"]) for i in range(n)])
    for b in ("left", "right", "center"):
        f[f"fcs/{b}-brake-cmd-norm"] = 0.0
    return rest


def _touch_height(f: Fdm) -> float:
    """A start height a little above the lowest BOGEY (from the gear's own positions)."""
    # gear/unit[i]/z-position is in inches, structural; the reference is the c.g. altitude.
    low = 0.0
    for i in range(f.units()):
        key = f"gear/unit[{i}]/z-position"
        if f.has(key):
            low = min(low, (f[key] - f["inertia/cg-z-in"]) / 12.0)
    return -low + 0.5


# --- The import. ---

@dataclass
class Line:
    """One line of the output: a key, its TOML value and a comment (or a bare comment)."""

    key: str
    value: str
    comment: str = ""


def _f(x: float) -> str:
    """A float in TOML, 6 significant digits, always with a decimal point or exponent; a
    non-finite value is written as TOML's nan or inf, which :func:`_render` refuses."""
    if not math.isfinite(x):
        return repr(x)
    if x == 0.0:
        return "0.0"
    s = f"{x:.6g}"
    if "e" in s:
        m, e = s.split("e")
        if "." not in m:
            m += ".0"
        return f"{m}e{int(e)}"
    return s if "." in s else s + ".0"


def _s(x: str) -> str:
    """A TOML basic string."""
    return json.dumps(x, ensure_ascii=False)


ROLE_RULE = ("role from the geometry: a contact more than half the half-span outboard of the "
             "c.g. is a wingtip; among the other BOGEYs that touch the runway at rest (JSBSim's WOW), "
             "the one nearest the c.g. fore and aft and every one within 15 % of their fore-and-aft "
             "spread of it are the mains (they carry most of the weight); the rest are nose (ahead "
             "of the c.g.) or tail (behind it)")


def roles(contacts: list[Contact], xn: dict[int, float], yn: dict[int, float], wow: list[bool],
          half_span_ft: float) -> dict[int, str]:
    """Role of every contact, by :data:`ROLE_RULE`."""
    out: dict[int, str] = {}
    for c in contacts:
        if abs(yn[c.index]) > 0.5 * half_span_ft:
            out[c.index] = "wingtip"
    cand = [c for c in contacts if c.bogey and c.index not in out and wow[c.index]]
    if cand:
        nearest = min(cand, key=lambda c: abs(xn[c.index]))
        xs = [xn[c.index] for c in cand]
        spread = max(xs) - min(xs)
        for c in cand:
            if abs(xn[c.index] - xn[nearest.index]) <= 0.15 * spread:
                out[c.index] = "main"
    for c in contacts:
        out.setdefault(c.index, "nose" if xn[c.index] > 0.0 else "tail")
    return out


def import_aircraft(name_or_xml: str, speed_kt: float = 40.0, tire_model: str = "jsbsim") -> tuple[str, list[str]]:
    """Imports an aircraft; returns the TOML text and the warnings printed on stderr.

    Raises :class:`ImportRefused` with the reason when the aircraft cannot be imported."""
    import jsbsim
    root_dir, xml_path, model = resolve(name_or_xml)
    try:
        tree = ET.parse(xml_path)
    except ET.ParseError as e:
        refuse(f"{xml_path}: not well-formed XML: {e}")
    root = tree.getroot()
    ew = _empty_weight(root, str(xml_path))
    contacts, unmapped = parse_contacts(root, ew, str(xml_path))
    unmapped = unmapped_elements(root) + unmapped
    warnings: list[str] = []
    n_bogey = sum(c.bogey for c in contacts)
    if n_bogey > MAX_GEAR:
        refuse(f"{xml_path}: {n_bogey} BOGEY contacts; the plant holds at most {MAX_GEAR} units")
    kept: list[Contact] = []
    dropped: list[Contact] = []
    room = MAX_GEAR - n_bogey
    for c in contacts:
        if c.bogey:
            kept.append(c)
        elif room > 0:
            kept.append(c)
            room -= 1
        else:
            dropped.append(c)
    for c in dropped:
        msg = (f"contact {c.name!r} (gear/unit[{c.index}], STRUCTURE) not imported: more than "
               f"{MAX_GEAR} contacts; every BOGEY is kept and the STRUCTURE points in file order fill the rest")
        warnings.append(msg)
    try:
        with _stdout_to_stderr():
            text = _with_jsbsim(root_dir, xml_path, model, root, kept, dropped, unmapped,
                                warnings, speed_kt, str(jsbsim.__version__), tire_model)
    except jsbsim.BaseError as e:
        refuse(f"{model}: not importable: JSBSim stops with: {str(e).strip()}")
    return text, warnings


def _with_jsbsim(root_dir: Path, xml_path: Path, model: str, root: ET.Element, kept: list[Contact],
                 dropped: list[Contact], unmapped: list[str], warnings: list[str], speed_kt: float,
                 version: str, tire_model: str = "jsbsim") -> str:
    """The part of the import that runs JSBSim, and the output text (``tire_model`` "jsbsim":
    FGLGear's law as JSBSim has it; "paper": the same contacts in the paper's tire law, see
    :func:`_paper_gear`)."""
    f = Fdm(root_dir, model)
    if f.units() != len(kept) + len(dropped):
        refuse(f"JSBSim loaded {f.units()} contact units, the XML lists {len(kept) + len(dropped)}")
    # Mass properties after the initial condition (empty weight, point masses, initial fuel).
    f["ic/h-agl-ft"] = 20.0
    f["ic/vc-kts"] = 0.0
    f.run_ic()
    mass = {k: f[f"inertia/{k}"] for k in ("mass-slugs", "ixx-slugs_ft2", "iyy-slugs_ft2",
                                           "izz-slugs_ft2", "ixz-slugs_ft2", "cg-x-in", "cg-y-in", "cg-z-in")}
    cg = (mass["cg-x-in"], mass["cg-y-in"], mass["cg-z-in"])
    rest = settle_on_gear(f)
    lines: list[Line] = []
    span, area, chord = f["metrics/bw-ft"], f["metrics/Sw-sqft"], f["metrics/cbarw-ft"]

    # Gear.
    xn = {c.index: -(c.xyz_in[0] - cg[0]) / 12.0 for c in kept}
    yn = {c.index: (c.xyz_in[1] - cg[1]) / 12.0 for c in kept}
    role = roles(kept, xn, yn, rest.wow, 0.5 * span)
    steer = _steering(f, kept, rest)
    gear_lines: list[list[Line]] = []
    for c in kept:
        g: list[Line] = []
        g.append(Line("name", _s(c.name), f"<contact name>, gear/unit[{c.index}]"))
        g.append(Line("role", _s(role[c.index]), f"inferred from the geometry (header); JSBSim WOW at rest: {rest.wow[c.index]}"))
        if not c.bogey:
            kind, kc = "skid", "type=\"STRUCTURE\""
        elif c.castered:
            kind, kc = "castering", f"type=\"BOGEY\", {c.steer_src}: FGLGear casters it"
        elif c.max_steer_deg == 0.0:
            kind, kc = "fixed", f"type=\"BOGEY\", {c.steer_src}"
        else:
            kind, kc = "steerable", f"type=\"BOGEY\", {c.steer_src}"
        g.append(Line("kind", _s(kind), kc))
        loc = f"<location> {c.xyz_in[0]:g}, {c.xyz_in[1]:g}, {c.xyz_in[2]:g} in, less inertia/cg-*-in"
        g.append(Line("xn_ft", _f(-(c.xyz_in[0] - cg[0]) / 12.0), loc + " (x aft -> ahead of the c.g.)"))
        g.append(Line("yn_ft", _f((c.xyz_in[1] - cg[1]) / 12.0), "<location> y, right of the c.g."))
        g.append(Line("zn_ft", _f(-(c.xyz_in[2] - cg[2]) / 12.0), "<location> z (up -> below the c.g.)"))
        g.append(Line("strut_stiffness_lbf_per_ft", _f(c.spring), c.spring_src))
        if tire_model == "paper":
            g.extend(_paper_gear(c, kind, yn[c.index]))
        else:
            for law, stem in ((c.damping, "strut_damping"), (c.rebound, "strut_rebound_damping")):
                key = f"{stem}_lbf_s2_per_ft2" if law.square else f"{stem}_lbf_s_per_ft"
                g.append(Line(key, _f(law.value), law.source))
            g.append(Line("static_friction", _f(c.static_friction), c.friction_src["static_friction"]))
            g.append(Line("dynamic_friction", _f(c.dynamic_friction), c.friction_src["dynamic_friction"]))
            g.append(Line("rolling_friction", _f(c.rolling_friction), c.friction_src["rolling_friction"]))
            g.append(Line("brake_group", _s(c.brake_group), c.brake_src))
        if kind == "steerable":
            g.append(Line("steer_max_deg", _f(abs(c.max_steer_deg)), c.steer_src + (
                " (negative in JSBSim: fcs/steer-cmd-norm turns this wheel the other way)" if c.max_steer_deg < 0 else "")))
            k, how = steer[c.index]
            g.append(Line("steer_deg_per_rudder_deg", _f(k), how))
        _check_gear(c, kind)
        gear_lines.append(g)

    # Aerodynamics.
    aero, side, ctl, aero_notes = _aero(f, rest, speed_kt, root, warnings)
    unmapped.extend(aero_notes)

    out: list[str] = []
    # A shipped aircraft is named by its place in the jsbsim package, so the file does not
    # depend on where the package is installed; another XML by its path.
    import jsbsim
    shipped = Path(jsbsim.get_default_root_dir()).resolve()
    src = (f"the jsbsim package's {xml_path.resolve().relative_to(shipped)}"
           if xml_path.resolve().is_relative_to(shipped) else str(xml_path))
    out.append(f"# {model}: imported from JSBSim {version} by rollout-jsbsim (python/rollout/jsbsim.py).")
    out.append(f"# Source: {src}")
    out.append("# JSBSim frames: structural x aft, y right, z up, inches; the plant's xn ahead of, yn right")
    out.append("# of, zn below the c.g., ft. Mass and c.g. as JSBSim computes them after run_ic (empty")
    out.append("# weight, point masses, initial fuel); aero by central differences of JSBSim's own forces and")
    out.append(f"# moments at {speed_kt:g} kt on the gear (rest pitch {rest.theta_deg:.3f} deg, h-agl "
               f"{rest.h_agl_ft:.3f} ft, as JSBSim settles it).")
    out.append(f"# Gear {ROLE_RULE}.")
    out.append("# Not imported:")
    for u in unmapped:
        out.append(f"#   - {u}")
    for c in dropped:
        out.append(f"#   - contact {c.name!r} (gear/unit[{c.index}], STRUCTURE): not imported, more than {MAX_GEAR} contacts "
                   "(every BOGEY kept; STRUCTURE points in file order fill the rest)")
    out.append(f"name = {_s(model)}")
    out.append(f"source = {_s(f'JSBSim {version}, {src}')}")
    if tire_model == "paper":
        out.append('tire_model = "paper"           # the paper\'s tire law on JSBSim\'s contacts (rollout-jsbsim import --tire-model paper; docs/jsbsim.md)')
        out.append('tire_signs = "physical"        # aligning moment toward the motion (JSBSim\'s tire has none: n_alpha 0)')
    else:
        out.append('tire_model = "jsbsim"          # FGLGear\'s contact law (docs/physics.md, "JSBSim\'s contact")')
    out.append("")
    out.append("[mass]")
    ixz_prop = mass["ixz-slugs_ft2"]
    for line in (
        Line("mass_slug", _f(mass["mass-slugs"]), "inertia/mass-slugs"),
        Line("izz_slug_ft2", _f(mass["izz-slugs_ft2"]), "inertia/izz-slugs_ft2"),
        Line("ixx_slug_ft2", _f(mass["ixx-slugs_ft2"]), "inertia/ixx-slugs_ft2"),
        Line("iyy_slug_ft2", _f(mass["iyy-slugs_ft2"]), "inertia/iyy-slugs_ft2"),
        Line("ixz_slug_ft2", _f(-ixz_prop if ixz_prop != 0.0 else 0.0),
             f"-inertia/ixz-slugs_ft2 ({ixz_prop:.6g}): JSBSim's property is the tensor element J(1,3) = "
             "-sum(m x z) (FGMassBalance::GetIxz returns mJ(1,3)); the plant's is the product sum(m x z), "
             "J(1,3) = -ixz (plant/src/dynamics.rs)"),
    ):
        out.append(_render(line))
    out.append(f"# c.g. (structural, in): x {cg[0]:.4f}, y {cg[1]:.4f}, z {cg[2]:.4f} (inertia/cg-x-in, -y-in, -z-in)")
    out.append("")
    out.append("[aero]")
    out.extend(_render(x) for x in aero)
    for part in side:
        out.append("")
        out.append("[[aero.side_parts]]")
        out.extend(_render(x) for x in part)
    out.append("")
    out.append("[controls]")
    out.extend(_render(x) for x in ctl)
    for g in gear_lines:
        out.append("")
        out.append("[[gear]]")
        out.extend(_render(x) for x in g)
    return "\n".join(out) + "\n"


PACEJKA_B_PER_DEG = 0.06
"""FGLGear's Pacejka stiffness factor B, per degree of slip (FGLGear.cpp, "Set Pacejka terms")."""
PACEJKA_C = 2.8
"""FGLGear's Pacejka shape factor C."""


def _paper_gear(c: Contact, kind: str, yn_ft: float) -> list[Line]:
    """One contact's keys in the paper's tire law, from FGLGear's: the side-force slope of the
    magic formula at zero slip (D C B per degree, D = static friction), reaching its peak D at
    1/(C B) deg; rolling friction as the paper's mu; no aligning moment or camber thrust (JSBSim's
    tire has neither); FGLGear's brake law (rolling + brake (static - rolling), which FGLGear.cpp
    says assumes an anti-skid) as brake_mu_max = static - rolling with anti-skid; the linear
    compression damping (the paper's strut has one damping, no rebound law). Refused where the
    paper's law has no form for it: an ideal caster (the paper's needs its own dynamics), a
    square-law damping, a brake group that is not the wheel's side."""
    where = f"contact {c.name!r} (gear/unit[{c.index}]), --tire-model paper"
    if kind == "castering":
        refuse(f"{where}: FGLGear's caster aligns with its motion at once; the paper's castering "
               "wheel needs its own dynamics (caster_omega_rad_per_s, caster_zeta, caster_stop_deg)")
    if c.damping.square:
        refuse(f"{where}: a square-law <damping_coeff> has no form in the paper's linear strut")
    out: list[Line] = []
    if kind == "skid":
        out.append(Line("y_alpha_per_rad", "0.0", "a skid: sliding friction only"))
        out.append(Line("alpha_max_deg", "10.0", "a skid: unused (the paper's value)"))
        out.append(Line("mu", _f(c.dynamic_friction), c.friction_src["dynamic_friction"] + ": the skid's sliding friction"))
    else:
        slope = c.static_friction * PACEJKA_C * PACEJKA_B_PER_DEG * 180.0 / math.pi
        out.append(Line("y_alpha_per_rad", _f(slope), f"FGLGear's magic formula slope at zero slip: "
                        f"{c.static_friction:g} (<static_friction>, its peak D) x C {PACEJKA_C:g} x B {PACEJKA_B_PER_DEG:g}/deg"))
        out.append(Line("alpha_max_deg", _f(1.0 / (PACEJKA_C * PACEJKA_B_PER_DEG)),
                        "1/(C B): where that slope reaches the formula's peak D"))
        out.append(Line("mu", _f(c.rolling_friction), c.friction_src["rolling_friction"]))
    out.append(Line("n_alpha_ft_per_rad", "0.0", "JSBSim's tire has no aligning moment"))
    out.append(Line("y_gamma_per_rad", "0.0", "JSBSim's tire has no camber thrust"))
    out.append(Line("strut_damping_lbf_s_per_ft", _f(c.damping.value),
                    c.damping.source + (f"; rebound {c.rebound.value:g} not carried (one damping in the paper's strut)"
                                        if (c.rebound.value, c.rebound.square) != (c.damping.value, c.damping.square) else "")))
    if c.brake_group != "none" and kind != "skid":
        side = "left" if yn_ft < 0.0 else ("right" if yn_ft > 0.0 else "center")
        if c.brake_group != side:
            refuse(f"{where}: <brake_group> {c.brake_group.upper()} on a wheel {abs(yn_ft):.3g} ft "
                   f"{'left of' if yn_ft < 0 else 'right of' if yn_ft > 0 else 'on'} the centerline; the paper's "
                   "law brakes a wheel by its side")
        out.append(Line("brake_mu_max", _f(c.static_friction - c.rolling_friction),
                        f"FGLGear's brake law: <static_friction> - <rolling_friction> at full brake ({c.brake_src})"))
        out.append(Line("anti_skid", "true", "FGLGear's brake law assumes an anti-skid (FGLGear.cpp's comment on it)"))
    return out


def _render(line: Line) -> str:
    """``key = value  # comment``; a non-finite number (JSBSim's tables or a perturbation gave
    NaN or infinity) is refused, naming the key and where it came from."""
    if line.value in ("nan", "inf", "-inf"):
        refuse(f"{line.key}: JSBSim gives {line.value} ({line.comment})")
    text = f"{line.key} = {line.value}"
    return f"{text:<40} # {line.comment}" if line.comment else text


def _check_gear(c: Contact, kind: str) -> None:
    """The schema's ranges on a unit; refused (naming the element) outside them."""
    where = f"contact {c.name!r} (gear/unit[{c.index}])"
    for k, v in (("static_friction", c.static_friction), ("dynamic_friction", c.dynamic_friction),
                 ("rolling_friction", c.rolling_friction)):
        if not 0.0 <= v <= 2.0:
            refuse(f"{where}: <{k}> {v:g} outside 0..2")
    if c.rolling_friction > c.static_friction or c.dynamic_friction > c.static_friction:
        refuse(f"{where}: <rolling_friction> {c.rolling_friction:g} or <dynamic_friction> "
               f"{c.dynamic_friction:g} exceeds <static_friction> {c.static_friction:g}")
    if not 1e-3 <= c.spring <= 1e9:
        refuse(f"{where}: spring {c.spring:g} lbf/ft ({c.spring_src}) outside 1e-3..1e9")
    for law in (c.damping, c.rebound):
        if not 0.0 <= law.value <= 1e9:
            refuse(f"{where}: damping {law.value:g} ({law.source}) outside 0..1e9")
    if kind == "steerable" and not 0.0 < abs(c.max_steer_deg) < 360.0:
        refuse(f"{where}: <max_steer> {c.max_steer_deg:g} outside 0 < |x| < 360")


def _steering(f: Fdm, kept: list[Contact], rest: Rest) -> dict[int, tuple[float, str]]:
    """The pedal interconnect of each steerable BOGEY, probed in JSBSim: fcs/rudder-cmd-norm
    stepped to +/-0.5 (fcs/steer-cmd-norm 0) at a 30 kt roll, fcs/steer-pos-deg[i] read against
    fcs/rudder-pos-deg. The plant's interconnect: wheel = tiller - k rudder (positive rudder
    is trailing edge left, JSBSim's fcs/rudder-pos convention too, positive wheel right)."""
    out: dict[int, tuple[float, str]] = {}
    steerable = [c for c in kept if c.bogey and not c.castered and c.max_steer_deg != 0.0]
    if not steerable:
        return out
    f["ic/h-agl-ft"] = rest.h_agl_ft
    f["ic/theta-deg"] = rest.theta_deg
    f["ic/u-fps"], f["ic/v-fps"], f["ic/w-fps"] = 30.0 * KT_TO_FPS, 0.0, 0.0
    f["ic/p-rad_sec"] = f["ic/q-rad_sec"] = f["ic/r-rad_sec"] = 0.0

    def at(rudder: float, tiller: float) -> tuple[float, dict[int, float]]:
        f["fcs/rudder-cmd-norm"] = rudder
        f["fcs/steer-cmd-norm"] = tiller
        f.run_ic()
        for _ in range(60):
            f.run()
        return f["fcs/rudder-pos-deg"], {c.index: f[f"fcs/steer-pos-deg[{c.index}]"] for c in steerable}

    rp, sp = at(0.5, 0.0)
    rm, sm = at(-0.5, 0.0)
    _, st = at(0.0, 0.5)
    at(0.0, 0.0)
    for c in steerable:
        dr = rp - rm
        ds = sp[c.index] - sm[c.index]
        tiller = st[c.index]
        tnote = (f"fcs/steer-cmd-norm 0.5 gives fcs/steer-pos-deg[{c.index}] {tiller:.3g} (JSBSim's tiller: "
                 "cmd x max_steer)" if abs(tiller) > 1e-6 else
                 f"fcs/steer-cmd-norm 0.5 leaves fcs/steer-pos-deg[{c.index}] at 0: the aircraft's FCS/systems "
                 "overwrite it (e.g. an autopilot <switch> with <output>fcs/steer-cmd-norm)")
        if dr == 0.0:
            refuse("fcs/rudder-cmd-norm +/-0.5 did not move fcs/rudder-pos-deg: cannot find the pedal channel")
        k = -ds / dr
        if abs(k) < 1e-6:
            out[c.index] = (0.0, f"JSBSim probe: fcs/rudder-cmd-norm +/-0.5 (rudder {rp:.3g}/{rm:.3g} deg) leaves "
                                 f"fcs/steer-pos-deg[{c.index}] unmoved: the pedals do not steer; {tnote}")
        elif not 0.0 <= k <= 10.0:
            refuse(f"contact {c.name!r}: JSBSim's pedal-to-wheel ratio {k:g} (wheel right per deg of "
                   "trailing-edge-left rudder) is outside the plant's 0..10 (a tail wheel steered opposite the pedals?)")
        else:
            out[c.index] = (k, f"JSBSim probe: -d fcs/steer-pos-deg[{c.index}] / d fcs/rudder-pos-deg over "
                               f"rudder-cmd-norm +/-0.5; {tnote}")
    return out


def _aero(f: Fdm, rest: Rest, speed_kt: float, xml_root: ET.Element, warnings: list[str]) -> tuple[list[Line], list[list[Line]], list[Line], list[str]]:
    """The [aero] keys, the side part and the [controls] keys from JSBSim's aerodynamics."""
    probe = Probe(f, rest)
    V = speed_kt * KT_TO_FPS
    if V <= 0.0:
        refuse("--speed-kt must be positive")
    span, area, chord = f["metrics/bw-ft"], f["metrics/Sw-sqft"], f["metrics/cbarw-ft"]
    a0 = math.radians(rest.theta_deg)

    def st(alpha: float = a0, beta: float = 0.0, p: float = 0.0, q: float = 0.0, r: float = 0.0) -> State:
        return State(V * math.cos(alpha) * math.cos(beta), V * math.sin(beta),
                     V * math.sin(alpha) * math.cos(beta), p, q, r)

    for k in ("fcs/rudder-cmd-norm", "fcs/elevator-cmd-norm", "fcs/aileron-cmd-norm", "fcs/steer-cmd-norm"):
        f[k] = 0.0
    for k in ("fcs/throttle-cmd-norm",):
        if f.has(k):
            f[k] = 0.0
    base_pos = probe.settle_controls(st())

    def diff(make: Callable[[float], State], h: float) -> dict[str, float]:
        cp, cm = probe.coeffs(make(h)), probe.coeffs(make(-h))
        return {k: (cp[k] - cm[k]) / (2.0 * h) for k in cp}

    c0 = probe.coeffs(st())
    db = math.radians(1.0)
    d_beta = diff(lambda h: st(beta=h), db)
    dhat = 0.01
    d_p = diff(lambda h: st(p=h * 2.0 * V / span), dhat)
    d_r = diff(lambda h: st(r=h * 2.0 * V / span), dhat)
    d_q = diff(lambda h: st(q=h * 2.0 * V / chord), dhat)
    da = math.radians(1.0)
    d_a = diff(lambda h: st(alpha=a0 + h), da)
    # Drag polar: least squares of CD on CL^2 over alpha0 + {-4, -2, 0, 2, 4} deg.
    pts = [probe.coeffs(st(alpha=a0 + math.radians(d))) for d in (-4, -2, 0, 2, 4)]
    xs = [p["CL"] ** 2 for p in pts]
    ys = [p["CD"] for p in pts]
    mx, my = sum(xs) / len(xs), sum(ys) / len(ys)
    sxx = sum((x - mx) ** 2 for x in xs)
    k_fit = sum((x - mx) * (y - my) for x, y in zip(xs, ys)) / sxx if sxx > 0 else 0.0
    polar_note = ("least squares of forces/fwx-aero-lbs/(qS) on CL^2 over alpha0 +/-2, +/-4 deg")
    if k_fit < 0.0 or k_fit > 1.0:
        polar_note += f"; the fit's k {k_fit:.4g} is outside 0..1 (JSBSim's drag is not a parabola in CL here): held at {min(max(k_fit, 0.0), 1.0):g}, cd0 = CD(alpha0) - k CL0^2"
        k_fit = min(max(k_fit, 0.0), 1.0)
        cd0 = c0["CD"] - k_fit * c0["CL"] ** 2
    else:
        cd0 = my - k_fit * mx

    # Controls: JSBSim's commands, the derivative per rad of the surface position they produce.
    def control(cmd: str, h: float, pos: Callable[[dict[str, float]], float]) -> tuple[dict[str, float], float, float]:
        out: list[tuple[dict[str, float], float]] = []
        for s in (h, -h):
            f[cmd] = s
            ps = probe.settle_controls(st())
            out.append((probe.coeffs(st()), pos(ps)))
        f[cmd] = 0.0
        probe.settle_controls(st())
        dpos = out[0][1] - out[1][1]
        if abs(dpos) < 1e-9:
            refuse(f"{cmd} +/-{h} moved none of {', '.join(CONTROL_PROPS)}: cannot find the surface JSBSim's aerodynamics reads")
        return {k: (out[0][0][k] - out[1][0][k]) / dpos for k in out[0][0]}, dpos, out[0][1]

    def rudder(ps: dict[str, float]) -> float:
        return ps["fcs/rudder-pos-rad"]

    def elevator(ps: dict[str, float]) -> float:
        return ps["fcs/elevator-pos-rad"]

    moved: dict[str, float] = {}

    def aileron(ps: dict[str, float]) -> float:
        lft = ps["fcs/left-aileron-pos-rad"] - base_pos["fcs/left-aileron-pos-rad"]
        rgt = ps["fcs/right-aileron-pos-rad"] - base_pos["fcs/right-aileron-pos-rad"]
        moved["left"] = max(moved.get("left", 0.0), abs(lft))
        moved["right"] = max(moved.get("right", 0.0), abs(rgt))
        if abs(lft) > 1e-9 and abs(rgt) > 1e-9:
            return 0.5 * (lft - rgt)
        return lft - rgt

    hc = 0.1
    d_dr, _, _ = control("fcs/rudder-cmd-norm", hc, rudder)
    d_de, _, _ = control("fcs/elevator-cmd-norm", hc, elevator)
    d_da, _, _ = control("fcs/aileron-cmd-norm", hc, aileron)
    ail_def = ("(fcs/left-aileron-pos-rad - fcs/right-aileron-pos-rad)/2" if moved.get("left", 0) > 1e-9 and moved.get("right", 0) > 1e-9
               else "fcs/left-aileron-pos-rad - fcs/right-aileron-pos-rad (one side moves)")

    beta_s = f"central difference of beta +/-1 deg at alpha0 (ic/v-fps)"
    p_s = "central difference of p b/2V +/-0.01 (ic/p-rad_sec)"
    r_s = "central difference of r b/2V +/-0.01 (ic/r-rad_sec)"
    q_s = "central difference of q c/2V +/-0.01 (ic/q-rad_sec)"
    a_s = "central difference of alpha +/-1 deg about alpha0 (ic/w-fps)"
    dr_s = f"per rad of fcs/rudder-pos-rad, fcs/rudder-cmd-norm +/-{hc} (JSBSim's positive rudder: trailing edge left, as the plant's)"
    de_s = f"per rad of fcs/elevator-pos-rad, fcs/elevator-cmd-norm +/-{hc} (positive trailing edge down)"
    da_s = f"per rad of {ail_def}, fcs/aileron-cmd-norm +/-{hc} (positive rolls right)"
    cl_alpha = d_a["CL"]
    cm_alpha = d_a["Cm"]
    notes: list[str] = []
    aero = [
        Line("span_ft", _f(span), "metrics/bw-ft (<metrics><wingspan>)"),
        Line("wing_area_ft2", _f(area), "metrics/Sw-sqft (<metrics><wingarea>)"),
        Line("chord_ft", _f(chord), "metrics/cbarw-ft (<metrics><chord>)"),
        Line("cl", _f(c0["CL"] - cl_alpha * a0), f"forces/fwz-aero-lbs/(qS) at alpha0 {rest.theta_deg:.3f} deg "
             f"({c0['CL']:.4f}) less cl_alpha x alpha0: the plant's cl is at zero body alpha"),
        Line("cl_alpha_per_rad", _f(cl_alpha), "d forces/fwz-aero-lbs/(qS), " + a_s),
        Line("cd0", _f(cd0), polar_note),
        Line("cd_k", _f(k_fit), polar_note),
        Line("cm0", _f(c0["Cm"] - cm_alpha * a0), f"moments/m-aero-lbsft/(qSc) at alpha0 ({c0['Cm']:.4f}) less cm_alpha x alpha0"),
        Line("cm_alpha_per_rad", _f(cm_alpha), "d moments/m-aero-lbsft/(qSc), " + a_s),
        Line("cm_q_per_rad", _f(d_q["Cm"]), "d moments/m-aero-lbsft/(qSc), " + q_s),
        Line("cm_de_per_rad", _f(d_de["Cm"]), "d moments/m-aero-lbsft/(qSc) " + de_s),
        Line("cn_beta_per_rad", _f(d_beta["Cn"]), "d moments/n-aero-lbsft/(qSb), " + beta_s),
        Line("cn_r_per_rad", _f(d_r["Cn"]), "d moments/n-aero-lbsft/(qSb), " + r_s),
        Line("cn_p_per_rad", _f(d_p["Cn"]), "d moments/n-aero-lbsft/(qSb), " + p_s),
        Line("cn_da_per_rad", _f(d_da["Cn"]), "d moments/n-aero-lbsft/(qSb) " + da_s),
        Line("cn_dr_per_rad", _f(d_dr["Cn"]), "d moments/n-aero-lbsft/(qSb) " + dr_s),
        Line("cy_beta_per_rad", _f(d_beta["CY"]), "d forces/fby-aero-lbs/(qS) (body axes), " + beta_s),
        Line("cy_r_per_rad", _f(d_r["CY"]), "d forces/fby-aero-lbs/(qS), " + r_s),
        Line("cy_dr_per_rad", _f(d_dr["CY"]), "d forces/fby-aero-lbs/(qS) " + dr_s),
        Line("croll_beta_per_rad", _f(d_beta["Cl"]), "d moments/l-aero-lbsft/(qSb), " + beta_s),
        Line("croll_p_per_rad", _f(d_p["Cl"]), "d moments/l-aero-lbsft/(qSb), " + p_s),
        Line("croll_r_per_rad", _f(d_r["Cl"]), "d moments/l-aero-lbsft/(qSb), " + r_s),
        Line("croll_da_per_rad", _f(d_da["Cl"]), "d moments/l-aero-lbsft/(qSb) " + da_s),
    ]
    notes.append(f"JSBSim terms in p (CYp {d_p['CY']:.4g}), alpha-dot, q on lift (CLq) and the "
                 "controls' lift and drag: the plant's model has no place for them")
    _check_aero(aero, warnings)

    # Side part. The plant's side force is C_Y_beta sin(beta)|cos(beta)| (the lifting surfaces)
    # minus the cross-flow drag q sum(cd A) sin(beta)|sin(beta)| of its side-view parts, acting
    # at their station (docs/physics.md, "Aerodynamics"). JSBSim's C_Y_beta above already holds
    # all of its side force at small sideslip, so a part equal to JSBSim's broadside force would
    # count it twice (measured: the 737's crosswind yaw 18 % high). The part is the least-squares
    # fit of what JSBSim has beyond the lifting term, over the sideslip its tables define and a
    # rollout flies (2 to SIDE_FIT_MAX_DEG), force and yawing moment; none if that is nothing.
    side: list[list[Line]] = []
    beta_max = beta_table_extent(xml_root)
    fit_max = SIDE_FIT_MAX_DEG if beta_max is None else min(SIDE_FIT_MAX_DEG, beta_max)
    betas = [math.radians(d) for d in range(2, int(fit_max) + 1, 2)]
    ry: list[float] = []
    rn: list[float] = []
    s2: list[float] = []
    for bt in betas:
        c = probe.coeffs(st(beta=bt))
        lift = math.sin(bt) * abs(math.cos(bt))
        ry.append(c["CY"] - c0["CY"] - d_beta["CY"] * lift)
        rn.append(c["Cn"] - c0["Cn"] - d_beta["Cn"] * lift)
        s2.append(math.sin(bt) ** 2)
    s4 = sum(x * x for x in s2)
    cda_per_s = -sum(r * x for r, x in zip(ry, s2)) / s4 if s4 > 0.0 else 0.0  # cd A / S
    cd_a = cda_per_s * area
    span_s = (f"beta 2 to {2 * len(betas)} deg in 2 deg steps" + (f" (JSBSim's sideslip tables end at {beta_max:g} deg)"
                                                                   if beta_max is not None else ""))
    if cd_a < 1.0:
        notes.append(f"[[aero.side_parts]]: none: beyond its C_Y_beta, JSBSim's side force over {span_s} fits a "
                     f"cross-flow drag area of {cd_a:.3g} ft^2, under 1 ft^2; the plant's lifting-surface term "
                     "alone carries the side force, broadside too")
    else:
        xn = -span * sum(r * x for r, x in zip(rn, s2)) / (cda_per_s * s4)
        if not -500.0 <= xn <= 500.0:
            refuse(f"the cross-flow part's station {xn:g} ft (fitted over {span_s}) is outside the plant's +/-500 ft")
        side.append([
            Line("name", _s("jsbsim_crossflow"), "JSBSim's side force beyond its C_Y_beta, as one cross-flow part"),
            Line("area_ft2", _f(cd_a), "with cd 1: least squares of forces/fby-aero-lbs/(qS) - C_Y0 - "
                 f"cy_beta sin(beta)|cos(beta)| on -sin(beta)^2 x area/S over {span_s}"),
            Line("xn_ft", _f(xn), "least squares of moments/n-aero-lbsft/(qSb) - C_n0 - cn_beta sin(beta)|cos(beta)| "
                 f"on the part's moment over {span_s}"),
            Line("cd", "1.0", "1 by construction: area_ft2 is the drag area cd*A"),
        ])

    # Control limits: the surface positions the FCS gives at full command.
    ctl: list[Line] = []
    for key, cmd, pos, label in (("rudder_max_deg", "fcs/rudder-cmd-norm", rudder, "fcs/rudder-pos-rad"),
                                 ("aileron_max_deg", "fcs/aileron-cmd-norm", aileron, ail_def),
                                 ("elevator_max_deg", "fcs/elevator-cmd-norm", elevator, "fcs/elevator-pos-rad")):
        ends = []
        for s in (1.0, -1.0):
            f[cmd] = s
            ends.append(math.degrees(pos(probe.settle_controls(st()))))
        f[cmd] = 0.0
        probe.settle_controls(st())
        m = max(abs(e) for e in ends)
        if not 0.0 < m <= 60.0:
            refuse(f"{cmd} +/-1 gives {label} {ends[0]:.3g}/{ends[1]:.3g} deg: outside the plant's 0..60 deg")
        ctl.append(Line(key, _f(m), f"{label} at {cmd} +1/-1: {ends[0]:.3g}/{ends[1]:.3g} deg (the FCS's "
                         "<range>/<clipto>); the plant's limit is symmetric: the larger"))
    return aero, side, ctl, notes


BETA_VARS = {"aero/beta-rad": 180.0 / math.pi, "aero/mag-beta-rad": 180.0 / math.pi,
             "aero/beta-deg": 1.0, "aero/mag-beta-deg": 1.0}


def beta_table_extent(root: ET.Element) -> float | None:
    """The largest |sideslip| breakpoint, deg, of the <aerodynamics> tables looked up in
    sideslip (None when no table is): beyond it FGTable holds the end value."""
    best: float | None = None
    aero = root.find("aerodynamics")
    if aero is None:
        return None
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
            ext = max(abs(k) for k in keys) * BETA_VARS[var]
            best = ext if best is None else max(best, ext)
    return best


SIDE_FIT_MAX_DEG = 30.0
"""The largest sideslip, deg, over which the cross-flow part is fitted to JSBSim: a rollout in a
crosswind flies up to about atan(crosswind / ground speed), 27 deg at 20 ft/s and 40 ft/s."""


AERO_RANGES = {
    "span_ft": (0.0, 1000.0), "wing_area_ft2": (0.0, 1e5), "cl": (-2.0, 4.0),
    "cn_beta_per_rad": (-5.0, 5.0), "cn_r_per_rad": (-5.0, 5.0), "cy_beta_per_rad": (-10.0, 10.0),
    "cy_r_per_rad": (-10.0, 10.0), "chord_ft": (0.0, 200.0), "cl_alpha_per_rad": (0.0, 10.0),
    "cd0": (0.0, 1.0), "cd_k": (0.0, 1.0), "cm0": (-1.0, 1.0), "cm_alpha_per_rad": (-10.0, 10.0),
    "cm_q_per_rad": (-100.0, 0.0), "cm_de_per_rad": (-10.0, 10.0), "croll_beta_per_rad": (-5.0, 5.0),
    "croll_p_per_rad": (-5.0, 0.0), "croll_r_per_rad": (-5.0, 5.0), "croll_da_per_rad": (-5.0, 5.0),
    "cn_p_per_rad": (-5.0, 5.0), "cn_da_per_rad": (-5.0, 5.0), "cn_dr_per_rad": (-5.0, 5.0),
    "cy_dr_per_rad": (-5.0, 5.0),
}
"""plant/src/aircraft.rs AERO_SCHEMA's ranges."""


def _check_aero(lines: list[Line], warnings: list[str]) -> None:
    """Holds a derivative that JSBSim puts just outside the plant's range (by at most 10 % of the
    range's bound) at the bound, saying so in its comment and on stderr; refuses one farther
    out, naming it and its source."""
    for line in lines:
        lo, hi = AERO_RANGES[line.key]
        v = float(line.value)
        if not math.isfinite(v):
            refuse(f"[aero] {line.key}: JSBSim gives {v} ({line.comment})")
        if lo <= v <= hi:
            continue
        bound = lo if v < lo else hi
        if abs(v - bound) <= 0.1 * max(abs(lo), abs(hi)):
            line.value = _f(bound)
            line.comment = f"JSBSim gives {v:g}, held at the plant's limit {bound:g}: " + line.comment
            warnings.append(f"[aero] {line.key}: JSBSim gives {v:g}, outside the plant's {lo:g}..{hi:g}; held at {bound:g}")
        else:
            refuse(f"[aero] {line.key} = {v:g} ({line.comment}) is outside the plant's {lo:g}..{hi:g}")


def main(argv: list[str] | None = None) -> int:
    """The console script ``rollout-jsbsim``."""
    ap = argparse.ArgumentParser(prog="rollout-jsbsim", description="JSBSim aircraft for rollout: import one, or survey every aircraft the jsbsim package ships.")
    sub = ap.add_subparsers(dest="command", required=True)
    imp = sub.add_parser("import", help="write a tire_model = \"jsbsim\" aircraft file from a JSBSim aircraft")
    imp.add_argument("aircraft", metavar="NAME_OR_XML", help="a JSBSim shipped aircraft name, or an aircraft XML path")
    imp.add_argument("--out", required=True, type=Path, help="the aircraft file to write")
    imp.add_argument("--speed-kt", type=float, default=40.0, help="ground-roll speed of the aero derivatives (default 40)")
    imp.add_argument("--tire-model", choices=("jsbsim", "paper"), default="jsbsim",
                     help="jsbsim: FGLGear's law (default); paper: the paper's tire law on the same contacts")
    sur = sub.add_parser("survey", help="import every aircraft JSBSim ships and tabulate what rollout says of each")
    sur.add_argument("names", metavar="NAME", nargs="*", help="aircraft to survey (default: all the jsbsim package ships)")
    sur.add_argument("--out", required=True, type=Path, help="directory for the imported files, survey.json and survey.md")
    sur.add_argument("--speed-kt", type=float, default=40.0, help="import and linear-model speed (default 40)")
    sur.add_argument("--timeout-s", type=float, default=120.0, help="limit of one import or validation (default 120)")
    sur.add_argument("--validate", action="store_true",
                     help="also fly each imported aircraft against JSBSim (a rudder step and a half brake)")
    from . import jsbsim_validate
    jsbsim_validate.add_parser(sub)
    a = ap.parse_args(argv)
    try:
        import jsbsim  # noqa: F401
    except ImportError:
        print("rollout-jsbsim: the jsbsim package is not installed (pip install 'rollout[jsbsim]')", file=sys.stderr)
        return 2
    if a.command == "survey":
        from rollout.jsbsim_survey import survey
        if not (a.speed_kt > 0 and a.timeout_s > 0):
            print("rollout-jsbsim: survey: --speed-kt and --timeout-s must be positive", file=sys.stderr)
            return 2
        survey(a.out, a.names, a.speed_kt, a.timeout_s, a.validate)
        return 0
    if a.command == "validate":
        return jsbsim_validate.run(a)
    try:
        text, warnings = import_aircraft(a.aircraft, a.speed_kt, a.tire_model)
    except ImportRefused as e:
        print(f"rollout-jsbsim: {e}", file=sys.stderr)
        return 2
    for w in warnings:
        print(f"rollout-jsbsim: warning: {w}", file=sys.stderr)
    out: Path = a.out
    tmp = out.with_name(out.name + ".tmp")
    try:
        out.parent.mkdir(parents=True, exist_ok=True)
        tmp.write_text(text)
        tmp.replace(out)
    except OSError as e:
        print(f"rollout-jsbsim: cannot write {out}: {e}", file=sys.stderr)
        return 2
    print(f"rollout-jsbsim: wrote {out}", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
