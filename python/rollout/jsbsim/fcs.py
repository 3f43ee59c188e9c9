"""The controls as JSBSim's aerodynamics reads them: the aircraft's XML (the main file and every
``<system>``, ``<flight_control>``, ``<autopilot>`` and ``<aerodynamics>`` file it pulls in, found
where JSBSim looks for them) parsed into a property graph (:func:`parse_graph`), traced from the
properties the ``<aerodynamics>`` functions read back to the leaves the pilot sets
(:func:`trace_controls`): per channel (rudder, aileron, elevator) the command to drive, the
surface positions the aerodynamics reads and how the plant's one angle is taken from them
(:class:`Channel`); and what FGLGear reads for each steerable wheel (:class:`Steering`).

The graph's rules (JSBSim 1.3.3's loaders):

- a component (any element of a ``<channel>``) writes its implicit property, ``fcs/`` + its
  name lowercased with blanks as ``-`` (a name holding a ``/`` is the property itself:
  FGFCSComponent::bind), and every ``<output>``; it reads every ``<input>`` (a leading ``-``
  dropped), every property named in its elements' text (``<gain>``, ``<clipto>``, ``<kp>``,
  ``<trigger>``, ``<property>`` and ``<independentVar>`` of its functions and tables ...), the
  operands of its ``<test>``/``<condition>`` lines, the ``value=`` attributes of ``<default>``
  and ``<test>`` that name a property, and its channel's ``execute=`` property;
- a ``<function name=...>`` (in a system, the FCS, the autopilot or the aerodynamics) writes
  its name and reads the properties inside it;
- FGFCS ties ``fcs/X-pos-rad`` and ``fcs/X-pos-deg`` of the rudder, elevator, ailerons, flaps,
  speedbrake and spoiler to one value (writing one writes the other) and derives
  ``fcs/mag-X-pos-rad`` = ``|fcs/X-pos-rad|`` from it;
- FGFCS writes every steerable wheel's ``fcs/steer-pos-deg[i]`` (what FGLGear turns the wheel
  by) as ``fcs/steer-cmd-norm`` x ``<max_steer>`` each frame before the channels run; a
  component writing ``fcs/steer-pos-deg[i]`` overrides that;
- a file is looked for as JSBSim's loaders look for it: a ``<system file=...>`` in the aircraft
  folder, its ``Systems/`` subfolder, then the root's ``systems/``; any other element's file in
  the aircraft folder; ``.xml`` appended to a name without it.

A leaf is a property no component or function writes. A surface position is a property ending
in ``-pos-rad``, ``-pos-deg`` or ``-pos-norm`` (not FGFCS's ``mag-`` ones); a channel's
surfaces are the first surface positions met walking from each property the aerodynamics reads
back toward the channel's command.
"""

from __future__ import annotations

import math
import re
import xml.etree.ElementTree as ET
from collections.abc import Iterable
from dataclasses import dataclass, field
from functools import lru_cache
from pathlib import Path
from typing import Protocol

from .common import refuse
from .fdm import Fdm


class Values(Protocol):
    """JSBSim's properties by name (an :class:`rollout.jsbsim.fdm.Fdm`)."""

    def __getitem__(self, key: str) -> float: ...

CHANNELS = ("rudder", "aileron", "elevator")
"""The channels the plant has a surface for."""

FGFCS_SURFACES = ("left-aileron", "right-aileron", "elevator", "rudder", "flap", "speedbrake", "spoiler")
"""The surfaces whose ``-pos-rad`` and ``-pos-deg`` FGFCS ties to one value (FGFCS::bind)."""

_NUMBER = re.compile(r"^[-+]?(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?$")
_PROPERTY = re.compile(r"^/?[A-Za-z_][\w\-]*(\[\d+\])?(/[\w\-]+(\[\d+\])?)*$")
_SURFACE = re.compile(r"^(?P<stem>.+)-pos-(?P<unit>rad|deg|norm)$")
_OPERATORS = {"eq", "ne", "lt", "le", "gt", "ge", "==", "!=", "<", "<=", ">", ">=", "and", "or", "not"}
_NOT_INPUTS = {"output", "description", "tableData", "tabledata", "documentation"}


def canon(prop: str) -> str:
    """A property as the graph keys it: no leading ``/``, no ``[0]`` (JSBSim's ``a[0]`` is ``a``)."""
    p = prop.strip().lstrip("-").strip().lstrip("/")
    return p[:-3] if p.endswith("[0]") else p


def _is_property(text: str) -> bool:
    t = text.strip().lstrip("-").strip()
    return bool(t) and not _NUMBER.match(t) and bool(_PROPERTY.match(t)) and t.lower() not in _OPERATORS


def unit_of(prop: str) -> str:
    """A surface position's unit from its name: ``rad``, ``deg``, else ``norm``."""
    m = _SURFACE.match(prop)
    return m.group("unit") if m else "norm"


def mk_property_name(name: str) -> str:
    """FGPropertyManager::mkPropertyName(name, lowercase = true): upper case lowered, blanks as ``-``."""
    return "".join(c.lower() if c.isupper() else ("-" if c.isspace() else c) for c in name)


@dataclass
class Writer:
    """A component or function: the properties it writes and reads, and where it is."""

    kind: str
    """The element (``summer``, ``function``, ...) or ``FGFCS`` for FGFCS's own ties."""
    outputs: list[str]
    inputs: list[str]
    where: str
    """The file and element, for messages."""
    note: str = ""
    """What JSBSim 1.3.3 makes of it where that is not what its XML says (an actuator's zero lag)."""


@dataclass
class Graph:
    """The property graph of one aircraft."""

    writers: dict[str, list[Writer]] = field(default_factory=dict)
    """Each written property and what writes it."""
    aero_reads: set[str] = field(default_factory=set)
    """The properties the ``<aerodynamics>`` functions read that no aerodynamic function writes."""
    files: list[str] = field(default_factory=list)
    """Every file parsed, main XML first."""

    def add(self, w: Writer) -> None:
        """Records ``w`` as a writer of each of its outputs."""
        for o in w.outputs:
            self.writers.setdefault(o, []).append(w)

    def written(self, prop: str) -> bool:
        """Whether a component or function writes ``prop``."""
        return canon(prop) in self.writers

    def inputs(self, prop: str) -> set[str]:
        """Every property the writers of ``prop`` read."""
        return {i for w in self.writers.get(canon(prop), []) for i in w.inputs}

    def upstream(self, prop: str) -> set[str]:
        """``prop`` and every property it depends on through the writers."""
        seen = {canon(prop)}
        todo = [canon(prop)]
        while todo:
            for i in self.inputs(todo.pop()):
                if i not in seen:
                    seen.add(i)
                    todo.append(i)
        return seen

    def leaves(self, prop: str) -> set[str]:
        """The properties no one writes that ``prop`` depends on (``prop`` itself if a leaf)."""
        return {p for p in self.upstream(prop) if p not in self.writers}

    def depends(self, prop: str, on: str) -> bool:
        """Whether ``prop`` depends on ``on`` (or is it)."""
        return canon(on) in self.upstream(prop)


def _texts(el: ET.Element) -> Iterable[str]:
    """The property references in ``el``'s subtree other than its outputs: element texts that
    name a property, test/condition operands, ``value=`` attributes naming a property."""
    for sub in el.iter():
        if sub.tag in _NOT_INPUTS:
            continue
        if sub.tag in ("test", "condition"):
            for line in (sub.text or "").splitlines():
                for tok in line.split():
                    if _is_property(tok):
                        yield canon(tok)
        elif sub.text and _is_property(sub.text):
            yield canon(sub.text)
        v = sub.get("value")
        if sub.tag in ("default", "test") and v is not None and _is_property(v):
            yield canon(v)


def _resolve(tag: str, fname: str, aircraft_dir: Path, root_dir: Path) -> Path | None:
    """Where JSBSim finds ``<tag file=fname>`` (FGModel/FGFCS::FindFullPathName, CheckPathName)."""
    name = fname if fname.lower().endswith(".xml") else fname + ".xml"
    dirs = [aircraft_dir]
    if tag == "system":
        dirs += [aircraft_dir / "Systems", root_dir / "systems"]
    for d in dirs:
        p = d / name
        if p.is_file():
            return p
    return None


def _document(el: ET.Element, aircraft_dir: Path, root_dir: Path, where: str, g: Graph) -> ET.Element:
    """``el`` itself, or the root of the file its ``file=`` names (refused when missing or bad)."""
    fname = el.get("file")
    if fname is None:
        return el
    p = _resolve(el.tag, fname, aircraft_dir, root_dir)
    if p is None:
        looked = "the aircraft folder" + (", its Systems/ and the root's systems/" if el.tag == "system" else "")
        refuse(f"{where}: <{el.tag} file=\"{fname}\">: no such file in {looked}")
    try:
        doc = ET.parse(p).getroot()
    except ET.ParseError as e:
        refuse(f"{p}: not well-formed XML ({where}: <{el.tag} file=\"{fname}\">): {e}")
    g.files.append(str(p))
    return doc


def _functions(doc: ET.Element, where: str, g: Graph, aero: bool) -> None:
    """Every ``<function name=...>`` under ``doc`` (not inside an FCS component) as a writer."""
    stack = [doc]
    while stack:
        el = stack.pop()
        for c in el:
            if c.tag == "function" and c.get("name"):
                g.add(Writer("function", [canon(c.get("name", ""))], sorted(set(_texts(c))), f"{where}: <function name=\"{c.get('name')}\">"))
            elif c.tag != "channel":
                stack.append(c)
    if aero:
        reads: set[str] = set()
        for fn in doc.iter("function"):
            reads |= set(_texts(fn))
        names = {canon(fn.get("name", "")) for fn in doc.iter("function") if fn.get("name")}
        g.aero_reads |= reads - names


def _channels(doc: ET.Element, where: str, g: Graph) -> None:
    """Every component of every ``<channel>`` of an FCS, autopilot or system document."""
    for ch in doc.iter("channel"):
        gate = ch.get("execute")
        for comp in ch:
            if not isinstance(comp.tag, str) or comp.tag in ("description", "documentation"):
                continue
            name = comp.get("name")
            outs: list[str] = []
            if name:
                outs.append(canon(name if "/" in name else "fcs/" + mk_property_name(name)))
            outs += [canon(o.text) for o in comp.iter("output") if o.text and o.text.strip()]
            ins = set(_texts(comp))
            if gate:
                ins.add(canon(gate))
            note = ""
            lag = comp.find("lag")
            if comp.tag == "actuator" and lag is not None and _NUMBER.match((lag.text or "").strip()) \
                    and float((lag.text or "").strip()) == 0.0:
                note = ("its <lag> is 0: JSBSim 1.3.3's FGActuator runs its lag filter with a zero time constant, "
                        "which holds the output at its first value")
            g.add(Writer(comp.tag, outs, sorted(ins), f"{where}: <{comp.tag} name=\"{name}\"> in channel \"{ch.get('name')}\"", note))


def _fgfcs_ties(g: Graph) -> None:
    """FGFCS's tied surface properties: ``-pos-deg`` and ``-pos-rad`` one value, ``mag-`` from it."""
    for s in FGFCS_SURFACES:
        rad, deg = f"fcs/{s}-pos-rad", f"fcs/{s}-pos-deg"
        r, d = rad in g.writers, deg in g.writers
        if d and not r:
            g.add(Writer("FGFCS", [rad], [deg], f"FGFCS ties {rad} to {deg}"))
        if r and not d:
            g.add(Writer("FGFCS", [deg], [rad], f"FGFCS ties {deg} to {rad}"))
        if r or d:
            g.add(Writer("FGFCS", [f"fcs/mag-{s}-pos-rad"], [rad], f"FGFCS: fcs/mag-{s}-pos-rad = |{rad}|"))


def parse_graph(xml_path: Path, root_dir: Path) -> Graph:
    """The property graph of the aircraft ``xml_path`` (JSBSim root ``root_dir``); refused
    naming the file when the XML or a file it pulls in cannot be read."""
    g = Graph(files=[str(xml_path)])
    try:
        root = ET.parse(xml_path).getroot()
    except ET.ParseError as e:
        refuse(f"{xml_path}: not well-formed XML: {e}")
    aircraft_dir = xml_path.parent
    for el in root:
        if el.tag not in ("system", "flight_control", "autopilot", "aerodynamics"):
            continue
        where = f"{xml_path.name} <{el.tag}" + (f" file=\"{el.get('file')}\"" if el.get("file") else "") + ">"
        doc = _document(el, aircraft_dir, root_dir, f"{xml_path}", g)
        if el.get("file"):
            where = f"{Path(g.files[-1]).name} <{doc.tag}>"
        if el.tag == "aerodynamics":
            _functions(doc, where, g, aero=True)
        else:
            _functions(doc, where, g, aero=False)
            _channels(doc, where, g)
    _fgfcs_ties(g)
    return g


COMMAND_NAMES = {
    "rudder": ("fcs/rudder-cmd-norm", "controls/flight/rudder"),
    "aileron": ("fcs/aileron-cmd-norm", "controls/flight/aileron"),
    "elevator": ("fcs/elevator-cmd-norm", "controls/flight/elevator"),
}
"""The pilot's commands of each channel, in the order preferred: JSBSim's FGFCS command, then
FlightGear's control property (a leaf when JSBSim runs alone); failing both, another command
leaf behind the channel's surface (:func:`_other_command`)."""

UNIT_NOTE = {"rad": "rad", "deg": "deg, converted to rad",
             "norm": "normalized: 1 taken as 1 rad (the FCS writes no -pos-rad/-pos-deg of this surface)"}
"""How each unit of surface position becomes the plant's angle."""


@dataclass
class Channel:
    """One channel as the aerodynamics reads it."""

    name: str
    """``rudder``, ``aileron`` or ``elevator``."""
    command: str
    """The leaf the pilot sets."""
    read: list[str]
    """The properties the aerodynamics reads that depend on the command."""
    surfaces: list[str]
    """The surface positions met from them back toward the command."""
    angle_props: dict[str, str]
    """Each surface's (stem's) property the angle is read from and its unit ``rad``, ``deg`` or ``norm``."""
    left: list[str] = field(default_factory=list)
    """The aileron's left-side angle properties (or the rudder's / elevator's every one)."""
    right: list[str] = field(default_factory=list)
    """The aileron's right-side angle properties."""
    other: list[str] = field(default_factory=list)
    """Angle properties of no side (a rudder, an elevator, a one-piece aileron)."""

    def units(self) -> dict[str, str]:
        """Each angle property's unit."""
        out: dict[str, str] = {}
        for p in self.left + self.right + self.other:
            out[p] = unit_of(p)
        return out

    def sides(self) -> str:
        """Which sides of the aileron the aerodynamics reads: ``both``, ``left``, ``right`` or ``one piece``."""
        if self.left and self.right:
            return "both"
        if self.left:
            return "left"
        if self.right:
            return "right"
        return "one piece"

    def angle_rad(self, f: Values) -> float:
        """The plant's angle of this channel, rad, from JSBSim's current values."""
        def a(p: str) -> float:
            v = float(f[p])
            return math.radians(v) if unit_of(p) == "deg" else v

        def mean(ps: list[str]) -> float:
            return sum(a(p) for p in ps) / len(ps)

        if self.left and self.right:
            return 0.5 * (mean(self.left) - mean(self.right))
        if self.left:
            return mean(self.left)
        if self.right:
            return -mean(self.right)
        return mean(self.other)

    def props(self) -> list[str]:
        """The properties :meth:`angle_rad` reads."""
        return self.left + self.right + self.other

    def definition(self) -> str:
        """How :meth:`angle_rad` is taken, in words."""
        def term(ps: list[str]) -> str:
            return ps[0] if len(ps) == 1 else "mean(" + ", ".join(ps) + ")"

        if self.left and self.right:
            s = f"({term(self.left)} - {term(self.right)})/2"
        elif self.left:
            s = f"{term(self.left)} (the aerodynamics reads the left side only)"
        elif self.right:
            s = f"-{term(self.right)} (the aerodynamics reads the right side only)"
        else:
            s = term(self.other)
        units = sorted(set(self.units().values()) - {"rad"})
        return s + "".join(f" ({UNIT_NOTE[u]})" for u in units)

    def describe(self) -> str:
        """One line for the file's header: command, what the aerodynamics reads, the angle."""
        return (f"{self.name}: command {self.command}; the aerodynamics reads {', '.join(self.read)}"
                + (f" (from the surfaces {', '.join(self.surfaces)})" if self.surfaces != self.read else "")
                + f"; the plant's angle = {self.definition()}")


@dataclass
class Steering:
    """What FGLGear turns one steerable wheel by, and what sets it."""

    unit: int
    wheel: str
    """``fcs/steer-pos-deg[i]``: what FGLGear reads."""
    writer: str
    """Who writes it: FGFCS's default (``fcs/steer-cmd-norm`` x ``<max_steer>``) or a component."""
    tiller: str | None
    """The leaf the pilot's tiller sets, or None where the systems overwrite it."""
    leaves: list[str]
    """Every leaf the wheel angle depends on."""


def _first_surfaces(g: Graph, prop: str, cmd: str) -> list[str]:
    """The first surface positions met walking back from ``prop`` toward ``cmd``."""
    found: list[str] = []
    seen = {prop}
    todo = [prop]
    while todo:
        p = todo.pop(0)
        m = _SURFACE.match(p)
        if m and not p.split("/")[-1].startswith("mag-") and g.depends(p, cmd) and p != cmd:
            found.append(p)
            continue
        for i in sorted(g.inputs(p)):
            if i not in seen and g.depends(i, cmd):
                seen.add(i)
                todo.append(i)
    return found


def _angle_prop(g: Graph, stem: str, unit: str) -> str:
    """The property the angle of surface ``stem`` is read from: its ``-pos-rad``, else its
    ``-pos-deg``, where the aerodynamics reads it or the FCS writes it; else its ``-pos-norm``."""
    for u in ("rad", "deg"):
        p = f"{stem}-pos-{u}"
        if unit == u or g.written(p):
            return p
    return f"{stem}-pos-{unit}"


def path_nodes(g: Graph, cmd: str, prop: str) -> set[str]:
    """The properties on the paths from ``cmd`` to ``prop`` (both included)."""
    return {n for n in g.upstream(prop) if g.depends(n, cmd)}


AXIS = {"rudder": "yaw", "aileron": "roll", "elevator": "pitch"}
"""The axis each channel moves the aircraft about, as command names often say it."""


def _other_command(g: Graph, name: str, leaves: dict[str, set[str]]) -> str | None:
    """A command of another name (an airship's ``fcs/pilot/yaw-cmd-norm``): a leaf ``*-cmd-norm``
    or ``controls/...`` behind a surface the aerodynamics reads that is named for the channel;
    the one named for the channel or its axis, not a trim, not a copilot's, first."""
    cands: set[str] = set()
    for p, ls in leaves.items():
        m = _SURFACE.match(p)
        if m and name in m.group("stem").split("/")[-1]:
            cands |= {x for x in ls if x.endswith("-cmd-norm") or x.startswith("controls/")}
    if not cands:
        return None
    return min(cands, key=lambda x: (name not in x and AXIS[name] not in x, "trim" in x, "copilot" in x, x))


def trace_channel(g: Graph, name: str) -> Channel | None:
    """The channel ``name`` as the aerodynamics reads it; None when no property it reads
    depends on one of the channel's commands."""
    leaves = {p: g.leaves(p) for p in sorted(g.aero_reads)}
    every = set().union(*leaves.values()) if leaves else set()
    cmd = next((c for c in COMMAND_NAMES[name] if c in every), None)
    if cmd is None:
        cmd = _other_command(g, name, leaves)
    if cmd is None:
        return None
    read = [p for p in sorted(g.aero_reads) if cmd in leaves[p]]
    surfaces: list[str] = []
    for p in read:
        for s in _first_surfaces(g, p, cmd):
            if s not in surfaces:
                surfaces.append(s)
    stems: dict[str, str] = {}
    for s in surfaces:
        m = _SURFACE.match(s)
        assert m is not None
        stem, unit = m.group("stem"), m.group("unit")
        if stem not in stems or unit == "rad" or (unit == "deg" and stems[stem] == "norm"):
            stems[stem] = unit
    # The surfaces the aerodynamics reads itself before those found behind what it reads; the
    # ones named for the channel before any other the command moves.
    direct = {s: u for s, u in stems.items() if f"{s}-pos-{u}" in read}
    named = {s: u for s, u in stems.items() if name in s.split("/")[-1]}
    named_direct = {s: u for s, u in direct.items() if s in named}
    use = named_direct or named or stems
    if not use:
        # The aerodynamics reads the command (or a property made of it) with no surface position
        # between: what it reads is the surface, as a normalized one.
        return Channel(name, cmd, read, read, {p: p for p in read}, other=list(read))
    props = {s: _angle_prop(g, s, u) for s, u in use.items()}
    ch = Channel(name, cmd, read, surfaces, props)
    for stem, p in sorted(props.items()):
        last = stem.split("/")[-1]
        if name == "aileron" and "left" in last:
            ch.left.append(p)
        elif name == "aileron" and "right" in last:
            ch.right.append(p)
        else:
            ch.other.append(p)
    return ch


def trace_steering(g: Graph, units: Iterable[int]) -> list[Steering]:
    """What FGLGear turns each steerable unit (its index in ``units``) by, and its leaves."""
    out: list[Steering] = []
    for i in units:
        wheel = f"fcs/steer-pos-deg[{i}]"
        key = canon(wheel)
        if key in g.writers:
            writer = "; ".join(w.where for w in g.writers[key])
            leaves = g.leaves(key)
        else:
            writer = "FGFCS: fcs/steer-cmd-norm x <max_steer>"
            leaves = g.leaves("fcs/steer-cmd-norm")
        tiller = "fcs/steer-cmd-norm" if "fcs/steer-cmd-norm" in leaves else None
        if tiller is None and g.written("fcs/steer-cmd-norm") and key not in g.writers:
            writer += " (fcs/steer-cmd-norm written by " + "; ".join(w.where for w in g.writers["fcs/steer-cmd-norm"]) + ")"
        out.append(Steering(i, wheel, writer, tiller, sorted(leaves)))
    return out


@dataclass
class Controls:
    """The traced channels of one aircraft, and its graph."""

    graph: Graph
    channels: dict[str, Channel]
    missing: list[str]
    """The channels whose surface the aerodynamics does not read."""

    def channel(self, name: str) -> Channel:
        """The channel ``name``; refused (one line) when the aerodynamics reads no surface of it."""
        if name not in self.channels:
            refuse(self.absence(name))
        return self.channels[name]

    def get(self, name: str) -> Channel | None:
        """The channel ``name``, or None when the aerodynamics reads no surface of it."""
        return self.channels.get(name)

    def absence(self, name: str) -> str:
        """Why channel ``name`` has no surface, in words."""
        return (f"the aerodynamics read no {name} surface (no property the <aerodynamics> functions read "
                f"depends on {' or '.join(COMMAND_NAMES[name])} or another {name} command)")

    def commands(self) -> list[str]:
        """The traced command leaves (for zeroing)."""
        return [c.command for c in self.channels.values()]


@lru_cache(maxsize=16)
def _trace_cached(xml_path: str, root_dir: str) -> Controls:
    g = parse_graph(Path(xml_path), Path(root_dir))
    chans: dict[str, Channel] = {}
    missing: list[str] = []
    for n in CHANNELS:
        c = trace_channel(g, n)
        if c is None or not c.props():
            missing.append(n)
        else:
            chans[n] = c
    return Controls(g, chans, missing)


def trace_controls(xml_path: Path, root_dir: Path) -> Controls:
    """The channels of the aircraft ``xml_path`` (:func:`trace_channel` for each), cached."""
    return _trace_cached(str(Path(xml_path).resolve()), str(Path(root_dir).resolve()))


def trace_fdm(f: Fdm) -> Controls:
    """:func:`trace_controls` of the aircraft a loaded :class:`rollout.jsbsim.fdm.Fdm` holds."""
    ac = str(f.fdm.get_full_aircraft_path())
    return _trace_cached(str(Path(ac) / f"{Path(ac).name}.xml"), str(f.fdm.get_root_dir()))
