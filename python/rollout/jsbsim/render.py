"""The output's lines: a key, its TOML value and the comment naming its source
(:class:`Line`), numbers and strings as TOML (:func:`toml_float`, :func:`toml_string`), the
line as written (:func:`render_line`), and the aircraft file from its parts
(:func:`aircraft_file`)."""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

from .common import MAX_GEAR, refuse

if TYPE_CHECKING:
    from .fdm import Rest
    from .xml import Contact


@dataclass
class Line:
    """One line of the output: a key, its TOML value and a comment (or a bare comment)."""

    key: str
    value: str
    comment: str = ""


def toml_float(x: float) -> str:
    """A float in TOML, 6 significant digits, always with a decimal point or exponent; a
    non-finite value is written as TOML's nan or inf, which :func:`render_line` refuses."""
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


def toml_string(x: str) -> str:
    """A TOML basic string."""
    return json.dumps(x, ensure_ascii=False)


def render_line(line: Line) -> str:
    """``key = value  # comment``; a non-finite number (JSBSim's tables or a perturbation gave
    NaN or infinity) is refused, naming the key and where it came from."""
    if line.value in ("nan", "inf", "-inf") or (line.value.startswith("[") and any(
            x.strip(" []") in ("nan", "inf", "-inf") for x in line.value.split(","))):
        refuse(f"{line.key}: JSBSim gives {line.value} ({line.comment})")
    text = f"{line.key} = {line.value}"
    return f"{text:<40} # {line.comment}" if line.comment else text


@dataclass
class AircraftFile:
    """What the aircraft file says, as the import found it."""

    model: str
    """JSBSim's model name (the file's ``name``)."""
    version: str
    """The jsbsim package's version."""
    source: str
    """Where the XML came from (:func:`rollout.jsbsim.importer.source_of`)."""
    speed_kt: float
    """Ground-roll speed of the aerodynamic derivatives."""
    rest: Rest
    """The rest attitude JSBSim settled the aircraft in."""
    gear_rule: str
    """How the gear's roles were inferred (:data:`rollout.jsbsim.gear.ROLE_RULE`)."""
    unmapped: list[str]
    """What was not imported, for the header."""
    dropped: list[Contact]
    """STRUCTURE contacts left out beyond :data:`MAX_GEAR`."""
    tire_model: str
    """``jsbsim`` or ``paper``."""
    mass: list[Line]
    """The [mass] keys."""
    cg_in: tuple[float, float, float]
    """The c.g., structural, in."""
    aero: list[Line]
    """The [aero] keys."""
    side_parts: list[list[Line]]
    """Each [[aero.side_parts]] table's keys."""
    controls: list[Line]
    """The [controls] keys."""
    gear: list[list[Line]]
    """Each [[gear]] table's keys."""
    engines: list[list[Line]] = field(default_factory=list)
    """Each [[engines]] table's keys."""
    spoilers: list[Line] = field(default_factory=list)
    """The [spoilers] keys (none: no table)."""
    landing: bool = False
    """Whether the aero is the landing configuration's (``--landing``)."""
    sideslip: list[Line] = field(default_factory=list)
    """The [aero.sideslip] keys (none: no table)."""
    alpha: list[Line] = field(default_factory=list)
    """The [aero.alpha] keys (none: no table)."""


def aircraft_file(a: AircraftFile) -> str:
    """The aircraft file's text: the header (source, frames, what was not imported), the top
    keys, then [mass], [aero], its side parts, [controls] and every [[gear]]; each line by
    :func:`render_line`, which refuses a non-finite number."""
    out: list[str] = []
    rest, cg = a.rest, a.cg_in
    out.append(f"# {a.model}: imported from JSBSim {a.version} by rollout-jsbsim (python/rollout/jsbsim/).")
    out.append(f"# Source: {a.source}")
    out.append("# JSBSim frames: structural x aft, y right, z up, inches; the plant's xn ahead of, yn right")
    out.append("# of, zn below the c.g., ft. Mass and c.g. as JSBSim computes them after run_ic (empty")
    out.append("# weight, point masses, initial fuel); aero by central differences of JSBSim's own forces and")
    out.append(f"# moments at {a.speed_kt:g} kt on the gear (rest pitch {rest.theta_deg:.3f} deg, h-agl "
               f"{rest.h_agl_ft:.3f} ft, as JSBSim settles it).")
    if a.landing:
        out.append("# Landing configuration (rollout-jsbsim import --landing): full flaps; lift, drag and pitching")
        out.append("# moment by least squares over the touchdown range of alpha (the [aero] comments say which).")
    if a.engines or a.spoilers:
        out.append("# Engines and spoilers measured in JSBSim (python/rollout/jsbsim/systems.py): thrust-lbs at rest and")
        out.append("# over 0-150 kt, the throttle step's spool, reverse at reverser-angle-rad = pi; the spoilers'")
        out.append("# increments at the import state. Values marked ASSUMED are not JSBSim's (it has no such thing).")
    out.append(f"# Gear {a.gear_rule}.")
    out.append("# Not imported:")
    for u in a.unmapped:
        out.append(f"#   - {u}")
    for c in a.dropped:
        out.append(f"#   - contact {c.name!r} (gear/unit[{c.index}], STRUCTURE): not imported, more than {MAX_GEAR} contacts "
                   "(every BOGEY kept; STRUCTURE points in file order fill the rest)")
    out.append(f"name = {toml_string(a.model)}")
    out.append(f"source = {toml_string(f'JSBSim {a.version}, {a.source}')}")
    if a.tire_model == "paper":
        out.append('tire_model = "paper"           # the paper\'s tire law on JSBSim\'s contacts (rollout-jsbsim import --tire-model paper; docs/jsbsim.md)')
        out.append('tire_signs = "physical"        # aligning moment toward the motion (JSBSim\'s tire has none: n_alpha 0)')
    else:
        out.append('tire_model = "jsbsim"          # FGLGear\'s contact law (docs/physics.md, "JSBSim\'s contact")')
    out.append("")
    out.append("[mass]")
    out.extend(render_line(x) for x in a.mass)
    out.append(f"# c.g. (structural, in): x {cg[0]:.4f}, y {cg[1]:.4f}, z {cg[2]:.4f} (inertia/cg-x-in, -y-in, -z-in)")
    out.append("")
    out.append("[aero]")
    out.extend(render_line(x) for x in a.aero)
    for table, lines in (("aero.sideslip", a.sideslip), ("aero.alpha", a.alpha)):
        if lines:
            out.append("")
            out.append(f"[{table}]")
            out.extend(render_line(x) for x in lines)
    for part in a.side_parts:
        out.append("")
        out.append("[[aero.side_parts]]")
        out.extend(render_line(x) for x in part)
    out.append("")
    out.append("[controls]")
    out.extend(render_line(x) for x in a.controls)
    for g in a.gear:
        out.append("")
        out.append("[[gear]]")
        out.extend(render_line(x) for x in g)
    for e in a.engines:
        out.append("")
        out.append("[[engines]]")
        out.extend(render_line(x) for x in e)
    if a.spoilers:
        out.append("")
        out.append("[spoilers]")
        out.extend(render_line(x) for x in a.spoilers)
    return "\n".join(out) + "\n"
