"""JSBSim itself: the aircraft found (:func:`resolve`), loaded (:class:`Fdm`), settled on its
gear (:func:`settle_on_gear`) and probed at a set state on the runway (:class:`Probe`)."""

from __future__ import annotations

import contextlib
import os
import sys
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path

from .common import refuse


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

    def __init__(self, root: Path, model: str, dt_s: float = 1.0 / 120.0) -> None:
        """Loads ``model`` with the time step ``dt_s``, set before loading: JSBSim's FCS
        components take their step (a kinematic's travel, a lag, a rate limit) from the
        executive's at load time, so a later ``set_dt`` leaves them at the old one (measured:
        the 737's 0.6 s spoiler travel takes 72 steps whatever the step)."""
        import jsbsim
        self.version = str(jsbsim.__version__)
        self.dt_s = dt_s
        self.fdm = jsbsim.FGFDMExec(str(root))
        self.fdm.set_debug_level(0)
        self.fdm.set_dt(dt_s)
        if not self.fdm.load_model(model):
            refuse(f"JSBSim could not load {model} from {root}")
        self.fdm.disable_output()
        self.fdm.disable_input()
        self.fdm.set_dt(dt_s)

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

    def settle_controls(self, s: State, props: tuple[str, ...] | list[str] = CONTROL_PROPS) -> dict[str, float]:
        """Runs the IC until the FCS's properties ``props`` (the surface positions the
        aerodynamics reads) stop moving: actuators with lags and rate limits, filters and
        integrators advance one FCS step per run_ic, for at most :data:`SETTLE_MAX_S`; returns
        them, refused naming the ones still moving."""
        if not props:
            self.set_state(s)
            return {}
        last: dict[str, float] = {}
        moving: list[str] = list(props)
        for _ in range(max(1, int(round(SETTLE_MAX_S / self.f.dt_s)))):
            self.set_state(s)
            now = {k: self.f[k] for k in props}
            if last:
                moving = [k for k in now if abs(now[k] - last[k]) >= 1e-9]
                if not moving:
                    return now
            last = now
        refuse(f"JSBSim's FCS did not settle under a constant command: {', '.join(moving)} still moving after "
               f"{SETTLE_MAX_S:g} s of its time steps")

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
    for _ in range(int(round(8.0 / f.dt_s))):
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
