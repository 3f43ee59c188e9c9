"""The import of one aircraft (:func:`import_aircraft`): the XML parsed, the contacts kept
within the plant's limit, JSBSim run for the mass, the rest attitude, the steering and the
aerodynamics, and the aircraft file's text put together (:func:`rollout.jsbsim.render.aircraft_file`)."""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from pathlib import Path

from .aero import aero_tables
from .common import MAX_GEAR, refuse
from .fdm import BANK_MAX_DEG, GEAR_SHARE_MIN, SUPPORTS, Fdm, Rest, resolve, settle_on_gear, stdout_to_stderr, support_lbf, touching
from .gear import ROLE_RULE, gear_lines, roles, steering
from .render import AircraftFile, Line, aircraft_file, toml_float
from .systems import engine_tables, propulsion_file_tag, spoiler_table
from .xml import Contact, check_tables, empty_weight, parse_contacts, read_aircraft, tilted_wheels, unmapped_elements

MASS_PROPS = ("mass-slugs", "ixx-slugs_ft2", "iyy-slugs_ft2", "izz-slugs_ft2", "ixz-slugs_ft2",
              "cg-x-in", "cg-y-in", "cg-z-in")
"""The inertia/ properties read after the initial condition."""


LANDING = (1.0, 0.0, 10.0)
"""``--landing``: fcs/flap-cmd-norm 1 (full flaps) and the longitudinal aero fitted over body alpha
0 to 10 deg (the touchdown range)."""


def import_aircraft(name_or_xml: str, speed_kt: float = 40.0, tire_model: str = "jsbsim", systems: bool = True,
                    landing: bool = False) -> tuple[str, list[str]]:
    """Imports an aircraft; returns the TOML text and the warnings printed on stderr. ``systems``:
    the [[engines]] and [spoilers] tables too (:mod:`.systems`); ``landing``: the landing
    configuration's aero (:data:`LANDING`).

    Raises :class:`ImportRefused` with the reason when the aircraft cannot be imported."""
    import jsbsim
    root_dir, xml_path, model = resolve(name_or_xml)
    root = read_aircraft(xml_path, root_dir)
    check_tables(root, str(xml_path))
    contacts, unmapped = parse_contacts(root, empty_weight(root, str(xml_path)), str(xml_path))
    unmapped = unmapped_elements(root) + unmapped
    warnings: list[str] = []
    kept, dropped = keep_contacts(contacts, str(xml_path), warnings)
    try:
        with stdout_to_stderr():
            text = _with_jsbsim(root_dir, xml_path, model, root, kept, dropped, unmapped,
                                warnings, speed_kt, str(jsbsim.__version__), tire_model, systems, landing)
    except jsbsim.BaseError as e:
        refuse(f"{model}: not importable: JSBSim stops with: {str(e).strip()}")
    return text, warnings


def keep_contacts(contacts: list[Contact], xml_path: str, warnings: list[str]) -> tuple[list[Contact], list[Contact]]:
    """The contacts kept (every BOGEY, then the STRUCTURE points in file order while the plant's
    :data:`MAX_GEAR` leaves room) and the ones dropped, each dropped one warned of. Refuses more
    BOGEYs than the plant holds."""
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
    return kept, dropped


def rotors(root: ET.Element, xml_path: Path, root_dir: Path) -> list[str]:
    """The thruster files of ``<propulsion>`` that are rotors (a ``<rotor>`` root element, JSBSim's
    FGRotor), found as JSBSim finds them (:func:`rollout.jsbsim.systems.propulsion_file_tag`)."""
    prop = root.find("propulsion")
    return [th.get("file", "") for th in ([] if prop is None else prop.iter("thruster"))
            if th.get("file") and propulsion_file_tag(th.get("file", ""), root_dir, xml_path) == "rotor"]


def on_gear(f: Fdm, rest: Rest, contacts: list[Contact], root: ET.Element) -> None:
    """Refuses an aircraft that JSBSim does not rest on its gear, measured at its rest: one that
    falls over (banked beyond :data:`BANK_MAX_DEG`: a tail-sitter dropped level), one whose
    contacts carry less than :data:`GEAR_SHARE_MIN` of its weight (an airship on its buoyancy, a
    flying boat floating on its hull's hydrodynamics), naming what holds it up; then one on wheels
    turned from the body axes, which the plant's wheels (along the body x axis) cannot be."""
    by_index = {c.index: c for c in contacts}
    down = [by_index[i].name for i in touching(f) if i in by_index]
    tilted = tilted_wheels(contacts)
    if abs(rest.phi_deg) > BANK_MAX_DEG:
        why = ""
        if tilted:
            pitch = sorted({round(math.degrees(c.orientation_rad[1]), 3) for c in tilted})
            why = (f"; its wheels ({', '.join(c.name for c in tilted)}) are pitched {', '.join(f'{p:g}' for p in pitch)} deg "
                   "(<orientation>) from the body axes: they roll with the nose up, a tail-sitter")
        refuse(f"dropped level onto its contacts, JSBSim's aircraft falls over: it comes to rest banked "
               f"{rest.phi_deg:.1f} deg, pitched {rest.theta_deg:.1f} deg, on {', '.join(down) or 'none'}{why}")
    weight = f["inertia/weight-lbs"]
    held = support_lbf(f)
    gear = held.get("gear", 0.0)
    if gear < GEAR_SHARE_MIN * weight:
        others = sorted(((v, k) for k, v in held.items() if k != "gear"), reverse=True)
        what = (f"{SUPPORTS[others[0][1]]} holds {others[0][0]:.4g} lbf" if others and others[0][0] > 0.0
                else "nothing else holds it")
        extra = ("" if any(c.bogey for c in contacts) or root.find("buoyant_forces") is not None else
                 f"; its {len(contacts)} contacts are STRUCTURE points only, no wheel")
        gear = gear if gear > 0.0 else 0.0  # not -0
        refuse(f"JSBSim's aircraft does not rest on its gear: at rest its contacts carry {gear:.4g} lbf of its "
               f"{weight:.4g} lbf weight ({100.0 * gear / weight:.1f} %; touching: {', '.join(down) or 'none'}, "
               f"{rest.h_agl_ft:.3g} ft above the runway); {what}{extra}")
    for c in tilted:
        refuse(f"contact {c.name!r} (gear/unit[{c.index}]): <orientation> {tuple(round(a, 6) for a in c.orientation_rad)} "
               "rad turns the wheel from the body axes, and it rests on it: the plant's wheels roll along the body x axis")


def mass_lines(mass: dict[str, float]) -> list[Line]:
    """The [mass] keys from the inertia/ properties."""
    ixz_prop = mass["ixz-slugs_ft2"]
    return [
        Line("mass_slug", toml_float(mass["mass-slugs"]), "inertia/mass-slugs"),
        Line("izz_slug_ft2", toml_float(mass["izz-slugs_ft2"]), "inertia/izz-slugs_ft2"),
        Line("ixx_slug_ft2", toml_float(mass["ixx-slugs_ft2"]), "inertia/ixx-slugs_ft2"),
        Line("iyy_slug_ft2", toml_float(mass["iyy-slugs_ft2"]), "inertia/iyy-slugs_ft2"),
        Line("ixz_slug_ft2", toml_float(-ixz_prop if ixz_prop != 0.0 else 0.0),
             f"-inertia/ixz-slugs_ft2 ({ixz_prop:.6g}): JSBSim's property is the tensor element J(1,3) = "
             "-sum(m x z) (FGMassBalance::GetIxz returns mJ(1,3)); the plant's is the product sum(m x z), "
             "J(1,3) = -ixz (plant/src/dynamics.rs)"),
    ]


def source_of(xml_path: Path) -> str:
    """A shipped aircraft is named by its place in the jsbsim package, so the file does not
    depend on where the package is installed; another XML by its path."""
    import jsbsim
    shipped = Path(jsbsim.get_default_root_dir()).resolve()
    return (f"the jsbsim package's {xml_path.resolve().relative_to(shipped)}"
            if xml_path.resolve().is_relative_to(shipped) else str(xml_path))


def _with_jsbsim(root_dir: Path, xml_path: Path, model: str, root: ET.Element, kept: list[Contact],
                 dropped: list[Contact], unmapped: list[str], warnings: list[str], speed_kt: float,
                 version: str, tire_model: str = "jsbsim", systems: bool = False, landing: bool = False) -> str:
    """The part of the import that runs JSBSim, and the output text (``tire_model`` "jsbsim":
    FGLGear's law as JSBSim has it; "paper": the same contacts in the paper's tire law, see
    :func:`rollout.jsbsim.gear.paper_gear`)."""
    f = Fdm(root_dir, model)
    unmapped.extend(f.notes)
    if f.units() != len(kept) + len(dropped):
        refuse(f"JSBSim loaded {f.units()} contact units, the XML lists {len(kept) + len(dropped)}")
    # Mass properties after the initial condition (empty weight, point masses, initial fuel).
    f["ic/h-agl-ft"] = 20.0
    f["ic/vc-kts"] = 0.0
    f.run_ic()
    mass = {k: f[f"inertia/{k}"] for k in MASS_PROPS}
    cg = (mass["cg-x-in"], mass["cg-y-in"], mass["cg-z-in"])
    rest = settle_on_gear(f)
    on_gear(f, rest, kept + dropped, root)
    lifting_rotors = rotors(root, xml_path, root_dir)
    if lifting_rotors:
        refuse(f"a rotorcraft: its lift and its control are its rotors' (<thruster file> {', '.join(lifting_rotors)}: "
               "JSBSim's FGRotor), which the plant has no model of; it stands on its gear, but a rollout is a "
               "wing's")
    if rest.note:
        unmapped.append(rest.note)
    span = f["metrics/bw-ft"]

    # Gear.
    xn = {c.index: -(c.xyz_in[0] - cg[0]) / 12.0 for c in kept}
    yn = {c.index: (c.xyz_in[1] - cg[1]) / 12.0 for c in kept}
    role = roles(kept, xn, yn, rest.wow, 0.5 * span)
    steer = steering(f, kept, rest)
    gear = [gear_lines(c, role[c.index], rest.wow[c.index], cg, steer, tire_model) for c in kept]

    # Aerodynamics.
    aero, side, ctl, aero_notes, roll, sub = aero_tables(f, rest, speed_kt, root, warnings, LANDING if landing else None)
    unmapped.extend(aero_notes)

    # Engines and spoilers.
    engines: list[list[Line]] = []
    spoilers: list[Line] = []
    if systems:
        spoilers = spoiler_table(f, roll.probe, roll.st(), root, unmapped)
        # The plain "not imported" line gives way to what the engine import says.
        unmapped[:] = [u for u in unmapped if not u.startswith("<propulsion>: engines [")]
        engines = engine_tables(Fdm(root_dir, model), rest, root, root_dir, str(xml_path), cg, unmapped)
        if engines:
            unmapped.append("<propulsion>: the tanks: their initial fuel is in the mass below (no fuel burn)")

    return aircraft_file(AircraftFile(
        model=model, version=version, source=source_of(xml_path), speed_kt=speed_kt, rest=rest,
        gear_rule=ROLE_RULE, unmapped=unmapped, dropped=dropped, tire_model=tire_model,
        mass=mass_lines(mass), cg_in=cg, aero=aero, sideslip=sub.sideslip, alpha=sub.alpha, side_parts=side, controls=ctl, gear=gear,
        engines=engines, spoilers=spoilers, landing=landing))
