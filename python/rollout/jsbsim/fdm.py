"""JSBSim itself: the aircraft found (:func:`resolve`), loaded (:class:`Fdm`, with the
properties only FlightGear would give it, :func:`absent_properties`), settled on its gear
(:func:`settle_on_gear`) and probed at a set state on the runway (:class:`Probe`)."""

from __future__ import annotations

import contextlib
import math
import os
import re
import sys
import xml.etree.ElementTree as ET
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path

from .common import refuse
from .xml import read_aircraft


@contextlib.contextmanager
def stdout_to_stderr() -> Iterator[None]:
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


@contextlib.contextmanager
def silenced() -> Iterator[None]:
    """JSBSim's messages (stdout and stderr, fds 1 and 2) discarded: the scratch loads of
    :func:`absent_properties`, whose "does not exist" messages are what they look for."""
    sys.stdout.flush()
    sys.stderr.flush()
    saved = [os.dup(1), os.dup(2)]
    null = os.open(os.devnull, os.O_WRONLY)
    os.dup2(null, 1)
    os.dup2(null, 2)
    try:
        yield
    finally:
        sys.stdout.flush()
        sys.stderr.flush()
        os.dup2(saved[0], 1)
        os.dup2(saved[1], 2)
        for fd in (*saved, null):
            os.close(fd)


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


@dataclass(frozen=True)
class Absent:
    """A property the aircraft's XML reads that nothing in JSBSim standalone creates (FlightGear's
    side of the tree, or a name no part of the aircraft writes), and the neutral value given it."""

    name: str
    value: float
    why: str

    def note(self) -> str:
        """The line of the imported file's header that names it."""
        where = ("" if self.name.startswith("/") else
                 " (a name in JSBSim's own tree that no part of the aircraft writes)")
        return (f"FlightGear property {self.name} absent from JSBSim standalone{where}: set to "
                f"{self.value:g} ({self.why})")


MISSING_PROPERTY = re.compile(r"The property (\S+) does not exist")
"""JSBSim's message (FGPropertyValue::GetValue) when a function reads a property nobody created.
FGPropertyValue binds late: the model loads, and the first run_ic or run that evaluates the
function throws."""

_ABSENT: dict[tuple[str, str], tuple[Absent, ...]] = {}


def absent_properties(root: Path, model: str) -> tuple[Absent, ...]:
    """The properties ``model`` reads that JSBSim standalone lacks, found by loading it in a
    scratch executive, running the initial condition and 20 steps, and on each "The property X
    does not exist" creating X and starting again (cached per aircraft). Each gets the neutral
    value of :func:`neutral_value`."""
    key = (str(root), model)
    if key in _ABSENT:
        return _ABSENT[key]
    import jsbsim
    found: list[Absent] = []
    for _ in range(200):
        try:
            with silenced():
                fdm = jsbsim.FGFDMExec(str(root))
                fdm.set_debug_level(0)
                _create(fdm, found)
                if not fdm.load_model(model):
                    refuse(f"JSBSim could not load {model} from {root}")
                fdm["ic/h-agl-ft"] = 20.0
                fdm["ic/vc-kts"] = 0.0
                fdm.run_ic()
                for _ in range(20):
                    fdm.run()
        except jsbsim.BaseError as e:
            m = MISSING_PROPERTY.search(str(e))
            if m is None or any(a.name == m.group(1) for a in found):
                raise
            value, why = neutral_value(root, model, m.group(1))
            found.append(Absent(m.group(1), value, why))
            continue
        break
    else:
        refuse(f"{model}: more than 200 properties absent from JSBSim standalone")
    _ABSENT[key] = tuple(found)
    return _ABSENT[key]


def _create(fdm: object, absent: "list[Absent] | tuple[Absent, ...]") -> None:
    """Creates each absent property in ``fdm``'s tree, at its neutral value."""
    pm = fdm.get_property_manager()  # type: ignore[attr-defined]
    for a in absent:
        pm.get_node(a.name, True).set_double_value(a.value)


def aircraft_tree(root: Path, model: str) -> ET.Element:
    """The aircraft's XML as JSBSim reads it, its included sections in place
    (:func:`rollout.jsbsim.xml.read_aircraft`; cached per aircraft)."""
    key = (str(root), model)
    if key not in _TREES:
        _TREES[key] = read_aircraft(root / "aircraft" / model / f"{model}.xml", root)
    return _TREES[key]


_TREES: dict[tuple[str, str], ET.Element] = {}


def neutral_value(root: Path, model: str, name: str) -> tuple[float, str]:
    """The neutral value of an absent property and why, from how the aircraft's XML (with its
    included sections) reads it: 1 where it is the divisor of a <quotient> (0 would make the
    quotient infinite; 1 leaves the dividend as it is), else 0 (a switch's condition on it
    false, a gain or command nil, a FlightGear control at rest)."""
    for q in aircraft_tree(root, model).iter("quotient"):
        kids = list(q)
        if len(kids) >= 2 and kids[1].tag == "property" and (kids[1].text or "").strip() == name:
            return 1.0, "the divisor of a <quotient>: 1 keeps it finite and leaves the dividend as it is"
    return 0.0, "no part of the aircraft divides by it: a condition on it is false, a gain or command on it nil"


GEAR_POS = "gear/gear-pos-norm"
"""FGLGear's retraction state: a retractable unit carries no load below 0.99."""
GEAR_CMD = "gear/gear-cmd-norm"
"""JSBSim's gear command, 1 (down) after loading."""


def gear_down_commands(root: Path, model: str) -> list[str]:
    """The commands of the aircraft's gear channel other than :data:`GEAR_CMD`: the <input> of
    each FCS component whose <output> is :data:`GEAR_POS` (L410's kinematic reads
    /controls/gear/gear-down-cond, a FlightGear control its XML declares at 0: the gear
    retracts in JSBSim standalone)."""
    out: list[str] = []
    for el in aircraft_tree(root, model).iter():
        if any((o.text or "").strip() == GEAR_POS for o in el.findall("output")):
            for i in el.findall("input"):
                name = (i.text or "").strip().lstrip("-")
                if name and name != GEAR_CMD and name not in out:
                    out.append(name)
    return out


class Fdm:
    """A JSBSim FGFDMExec with typed property access (the jsbsim package's own types)."""

    def __init__(self, root: Path, model: str, dt_s: float = 1.0 / 120.0) -> None:
        """Loads ``model`` with the time step ``dt_s``, set before loading: JSBSim's FCS
        components take their step (a kinematic's travel, a lag, a rate limit) from the
        executive's at load time, so a later ``set_dt`` leaves them at the old one (measured:
        the 737's 0.6 s spoiler travel takes 72 steps whatever the step). The properties only
        FlightGear gives the aircraft (:func:`absent_properties`) are created first, at their
        neutral values: :attr:`absent`."""
        import jsbsim
        self.version = str(jsbsim.__version__)
        self.dt_s = dt_s
        self.root = root
        self.model = model
        self.absent = absent_properties(root, model)
        self.notes: list[str] = []
        """What the loading set that the aircraft's XML does not, for the file's header."""
        self.reload()

    def reload(self) -> None:
        """A fresh executive of the same aircraft, loaded as :meth:`__init__` loads it (after a
        state gone NaN, which run_ic does not clear)."""
        import jsbsim
        self.fdm = jsbsim.FGFDMExec(str(self.root))
        self.fdm.set_debug_level(0)
        _create(self.fdm, self.absent)
        self.fdm.set_dt(self.dt_s)
        if not self.fdm.load_model(self.model):
            refuse(f"JSBSim could not load {self.model} from {self.root}")
        self.notes = [a.note() for a in self.absent]
        for cmd in gear_down_commands(self.root, self.model):
            was = float(self.fdm[cmd])
            self.fdm[cmd] = 1.0
            if was != 1.0:
                self.notes.append(f"the gear down: {cmd}, the command of the FCS component writing {GEAR_POS}, "
                                  f"set to 1 (as JSBSim's own {GEAR_CMD} is after loading); at {was:g}, its "
                                  "value after loading, the gear retracts")
        self.fdm.disable_output()
        self.fdm.disable_input()
        self.fdm.set_dt(self.dt_s)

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
    phi_deg: float = 0.0
    """The bank at rest (0 for an aircraft standing on its gear; a tail-sitter dropped level falls over)."""
    note: str = ""
    """How the rest was found where it is not the plain drop (:func:`settle_on_gear`), for the header."""


CONTROL_PROPS = ("fcs/rudder-pos-rad", "fcs/elevator-pos-rad", "fcs/left-aileron-pos-rad",
                 "fcs/right-aileron-pos-rad")
"""FGFCS's own surface positions: what :meth:`Probe.settle_controls` watches when it is not
given the traced ones (:mod:`rollout.jsbsim.fcs`)."""

SETTLE_MAX_S = 60.0
"""The longest the FCS is run (in its own time step, one per run_ic) for its surface positions
to settle under a constant command: an integrating fly-by-wire law winds up to its clip in
seconds; one still moving after this never settles."""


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

    def settle_controls(self, s: State, props: tuple[str, ...] | list[str] = CONTROL_PROPS,
                        require: bool = True, max_s: float | None = None) -> dict[str, float]:
        """Runs the IC until the FCS's properties ``props`` (the surface positions the
        aerodynamics reads) stop moving: actuators with lags and rate limits, filters and
        integrators advance one FCS step per run_ic, for at most ``max_s`` (default
        :data:`SETTLE_MAX_S`) of FCS time; returns them, refused naming the ones still moving
        (``require``; else returned as they are)."""
        if not props:
            self.set_state(s)
            return {}
        last: dict[str, float] = {}
        moving: list[str] = list(props)
        limit_s = SETTLE_MAX_S if max_s is None else max_s
        for _ in range(max(1, int(round(limit_s / self.f.dt_s)))):
            self.set_state(s)
            now = {k: self.f[k] for k in props}
            if last:
                moving = [k for k in now if abs(now[k] - last[k]) >= 1e-9]
                if not moving:
                    return now
            last = now
        if not require:
            return last
        refuse(f"JSBSim's FCS did not settle under a constant command: {', '.join(moving)} still moving after "
               f"{limit_s:g} s of its time steps")

    def coeffs(self, s: State) -> dict[str, float]:
        """JSBSim's aerodynamic loads at ``s`` as coefficients of the plant (body axes; lift and
        drag in wind axes), the rolling and yawing moments about the reference point
        (:func:`moments_about_ref`), with the dynamic pressure."""
        self.set_state(s)
        f = self.f
        qs = f["aero/qbar-psf"] * f["metrics/Sw-sqft"]
        b, c = f["metrics/bw-ft"], f["metrics/cbarw-ft"]
        roll_m, yaw_m = moments_about_ref(f)
        return {
            "CY": f["forces/fby-aero-lbs"] / qs,
            "CL": f["forces/fwz-aero-lbs"] / qs,
            "CD": f["forces/fwx-aero-lbs"] / qs,
            "Cl": roll_m / (qs * b),
            "Cm": f["moments/m-aero-lbsft"] / (qs * c),
            "Cn": yaw_m / (qs * b),
            "qbar": f["aero/qbar-psf"],
        }


def ref_yn_ft(f: Fdm) -> float:
    """The lateral station of JSBSim's aerodynamic reference point, ft right of the c.g.
    (``metrics/aero-rp-y-in`` less ``inertia/cg-y-in``, both structural, y to the right): the
    plant's ``[aero] ref_yn_ft``."""
    return (f["metrics/aero-rp-y-in"] - f["inertia/cg-y-in"]) / 12.0


def moments_about_ref(f: Fdm) -> tuple[float, float]:
    """JSBSim's aerodynamic rolling and yawing moments (``moments/{l,n}-aero-lbsft``, about the
    c.g.) taken about the point :func:`ref_yn_ft` beside it, where the plant applies the
    coefficients: less ``(0, y, 0) x F`` = ``(y F_z, 0, -y F_x)`` of the body forces
    ``forces/fb{x,z}-aero-lbs``. The pitching moment does not change (a lateral offset)."""
    y = ref_yn_ft(f)
    return (f["moments/l-aero-lbsft"] - y * f["forces/fbz-aero-lbs"],
            f["moments/n-aero-lbsft"] + y * f["forces/fbx-aero-lbs"])


SETTLE_FINE_DT_S = 1e-3
"""The step of the second drop when JSBSim's own step does not bring the aircraft to rest: the
validation's step (measured: the F450's 3 lbf on springs of 205 lbf/ft with 7 lbf s/ft of damping
diverges at 1/120 s, and rests at 1/250 s and below, at the same attitude)."""


def settle_on_gear(f: Fdm) -> Rest:
    """JSBSim's own rest attitude: dropped from just above the runway at zero speed with the
    engines off and the brakes on, then run for 8 s, at the executive's step; where that does not
    come to rest (a state gone NaN, still moving), dropped again at :data:`SETTLE_FINE_DT_S` (the
    step is then named in :attr:`Rest.note`). Refused if neither comes to rest."""
    why = _drop(f)
    note = ""
    if why and f.dt_s > SETTLE_FINE_DT_S:
        if "NaN" in why:
            f.reload()
        f.fdm.set_dt(SETTLE_FINE_DT_S)
        try:
            fine = _drop(f)
        finally:
            f.fdm.set_dt(f.dt_s)
        if fine:
            refuse(f"{why}; dropped again at a {SETTLE_FINE_DT_S:g} s step: {fine}")
        note = (f"JSBSim's rest found at a {SETTLE_FINE_DT_S:g} s step; at the executive's {f.dt_s:.4g} s: {why} "
                "(the gear's springs and dampers too stiff for that step, on this mass)")
    elif why:
        refuse(why)
    n = f.units()
    rest = Rest(f["attitude/theta-deg"], f["position/h-agl-ft"],
                [f.has(f"gear/unit[{i}]/WOW") and bool(f[f"gear/unit[{i}]/WOW"]) for i in range(n)],
                f["attitude/phi-deg"], note)
    for b in ("left", "right", "center"):
        f[f"fcs/{b}-brake-cmd-norm"] = 0.0
    return rest


def _drop(f: Fdm) -> str:
    """One drop of :func:`settle_on_gear` at the executive's current step; "" when the aircraft
    comes to rest (u within 0.5 ft/s, q within 0.01 rad/s after 8 s), else why not."""
    dt = float(f.fdm.get_delta_t())
    f["ic/vc-kts"] = 0.0
    f["ic/theta-deg"] = 0.0
    f["ic/phi-deg"] = 0.0
    f["ic/psi-true-deg"] = 0.0
    f["ic/u-fps"] = f["ic/v-fps"] = f["ic/w-fps"] = 0.0
    f["ic/p-rad_sec"] = f["ic/q-rad_sec"] = f["ic/r-rad_sec"] = 0.0
    f["ic/h-agl-ft"] = 20.0
    f.run_ic()
    f["ic/h-agl-ft"] = _touch_height(f)
    f.run_ic()
    for cmd in ("fcs/throttle-cmd-norm", "fcs/mixture-cmd-norm"):
        if f.has(cmd):
            f[cmd] = 0.0
    for b in ("left", "right", "center"):
        f[f"fcs/{b}-brake-cmd-norm"] = 1.0
    for step in range(int(round(8.0 / dt))):
        f.run()
        if not all(math.isfinite(f[p]) for p in ("velocities/u-fps", "velocities/w-fps", "attitude/theta-deg")):
            return f"JSBSim's state went NaN {step * dt:.3g} s after the drop onto the gear (step {dt:.4g} s)"
    # Written so that a NaN fails too.
    if not (abs(f["velocities/u-fps"]) <= 0.5 and abs(f["velocities/q-rad_sec"]) <= 0.01):
        return (f"JSBSim's aircraft did not come to rest on its gear (u {f['velocities/u-fps']:.2f} ft/s, "
                f"q {f['velocities/q-rad_sec']:.3g} rad/s 8 s after the drop, step {dt:.4g} s)")
    return ""


SUPPORTS = {"gear": "its gear", "buoyancy": "buoyancy (<buoyant_forces>: gas cells)",
            "external": "its <external_reactions> (a flying boat's hull hydrodynamics, a tether)",
            "aero": "its aerodynamics", "prop": "its propulsion"}
"""JSBSim's force groups (forces/fb[xyz]-NAME-lbs) and what each is."""


def support_lbf(f: Fdm) -> dict[str, float]:
    """How much of the aircraft each force group holds up at the current state: its force
    along the local vertical (up), lbf, from the body forces and the pitch and bank."""
    th, ph = math.radians(f["attitude/theta-deg"]), math.radians(f["attitude/phi-deg"])
    out: dict[str, float] = {}
    for g in SUPPORTS:
        keys = [f"forces/fb{a}-{g}-lbs" for a in "xyz"]
        if not all(f.has(k) for k in keys):
            continue
        fx, fy, fz = (f[k] for k in keys)
        out[g] = -(-math.sin(th) * fx + math.cos(th) * math.sin(ph) * fy + math.cos(th) * math.cos(ph) * fz)
    return out


def touching(f: Fdm) -> list[int]:
    """The contact units on the ground (a BOGEY's gear/unit[i]/WOW, a STRUCTURE point's contact/unit[i]/WOW)."""
    return [i for i in range(f.units())
            if any(f.has(k) and f[k] for k in (f"gear/unit[{i}]/WOW", f"contact/unit[{i}]/WOW"))]


GEAR_SHARE_MIN = 0.9
"""The least share of the weight the contacts must carry at rest: on its gear, JSBSim's aircraft
rests with 99.7 % of it there (737, X15, ah1s, Boeing314, pogo-jsbsim measured)."""

BANK_MAX_DEG = 10.0
"""The largest bank at rest of an aircraft standing on its gear."""


def _touch_height(f: Fdm) -> float:
    """A start height a little above the lowest BOGEY (from the gear's own positions)."""
    # gear/unit[i]/z-position is in inches, structural; the reference is the c.g. altitude.
    low = 0.0
    for i in range(f.units()):
        key = f"gear/unit[{i}]/z-position"
        if f.has(key):
            low = min(low, (f[key] - f["inertia/cg-z-in"]) / 12.0)
    return -low + 0.5
