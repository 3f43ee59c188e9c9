"""The [aero], [[aero.side_parts]] and [controls] tables from JSBSim's own aerodynamics on its
gear (:func:`aero_tables`): derivatives by central differences (:func:`derivatives`), the drag
polar by least squares (:func:`drag_polar`), the control derivatives per rad of the surface
JSBSim's aerodynamics reads (:func:`control_derivatives`), the cross-flow part fitted beyond
the lifting term (:func:`side_parts`), the control limits from the FCS
(:func:`control_limits`), each [aero] value checked against the plant's ranges
(:func:`check_aero`)."""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from collections.abc import Callable
from dataclasses import dataclass, field

from .common import KT_TO_FPS, refuse
from .fcs import Channel, Controls, Graph, path_nodes, trace_fdm
from .fdm import moments_about_ref, ref_yn_ft, Fdm, Probe, Rest, State
from .render import Line, toml_float, toml_string
from .xml import beta_breakpoints_deg, beta_table_extent

Coeffs = dict[str, float]
"""The plant's coefficients (``CY``, ``CL``, ``CD``, ``Cl``, ``Cm``, ``Cn``) and ``qbar``, or
their derivatives."""

COMMANDS = ("fcs/rudder-cmd-norm", "fcs/elevator-cmd-norm", "fcs/aileron-cmd-norm", "fcs/steer-cmd-norm")
"""FGFCS's pilot commands, held at 0 for the probes with the traced ones (:mod:`.fcs`; and the
throttle where there is one)."""

CONTROL_STEP = 0.1
"""The command step of the control derivatives: +/- this, normalized."""

CONTROL_STEPS = (CONTROL_STEP, 1.0)
"""The command steps tried in turn until the surface moves (a dead band in the FCS)."""


class Roll:
    """The aircraft rolling on its gear at the probe speed: JSBSim's probe, the speed, the wing's
    reference lengths, and the rest pitch as the reference angle of attack ``a0``."""

    def __init__(self, f: Fdm, rest: Rest, speed_kt: float) -> None:
        self.f = f
        self.rest = rest
        self.probe = Probe(f, rest)
        self.v = speed_kt * KT_TO_FPS
        if self.v <= 0.0:
            refuse("--speed-kt must be positive")
        self.span, self.area, self.chord = f["metrics/bw-ft"], f["metrics/Sw-sqft"], f["metrics/cbarw-ft"]
        self.a0 = math.radians(rest.theta_deg)

    def st(self, alpha: float | None = None, beta: float = 0.0, p: float = 0.0, q: float = 0.0,
           r: float = 0.0) -> State:
        """The state at ``alpha`` (default ``a0``) and ``beta``, rad, with body rates, rad/s."""
        a = self.a0 if alpha is None else alpha
        v = self.v
        return State(v * math.cos(a) * math.cos(beta), v * math.sin(beta),
                     v * math.sin(a) * math.cos(beta), p, q, r)

    def coeffs(self, s: State) -> Coeffs:
        """JSBSim's coefficients at ``s`` (:meth:`Probe.coeffs`)."""
        return self.probe.coeffs(s)

    def diff(self, make: Callable[[float], State], h: float) -> Coeffs:
        """Central differences of the coefficients over ``make(+h)`` and ``make(-h)``, per unit of ``h``."""
        cp, cm = self.coeffs(make(h)), self.coeffs(make(-h))
        return {k: (cp[k] - cm[k]) / (2.0 * h) for k in cp}

    def settle(self, props: list[str] | None = None) -> dict[str, float]:
        """The FCS's properties ``props`` (default: FGFCS's own surface positions) settled at the
        reference state (:meth:`Probe.settle_controls`)."""
        return self.probe.settle_controls(self.st()) if props is None else self.probe.settle_controls(self.st(), props)


@dataclass
class Derivatives:
    """JSBSim's coefficients at the reference state and their derivatives: in sideslip, in the
    normalized rates ``p b/2V``, ``r b/2V``, ``q c/2V``, and in angle of attack."""

    c0: Coeffs
    beta: Coeffs
    p: Coeffs
    r: Coeffs
    q: Coeffs
    alpha: Coeffs


BETA_STEP_RAD = math.radians(1.0)
"""The sideslip step of the central differences."""
RATE_STEP = 0.01
"""The normalized-rate step of the central differences."""
ALPHA_STEP_RAD = math.radians(1.0)
"""The angle-of-attack step of the central differences."""


def derivatives(roll: Roll) -> Derivatives:
    """The reference coefficients and their central differences (in this order in JSBSim: the
    FCS's state carries from one probe to the next). The pitch rate's with JSBSim's hold-down
    released (:data:`HOLD_DOWN`): on the runway the flight path is level, so the angle of attack
    turns with the pitch, alpha-dot = q, and JSBSim's kinematics give just that (its w-dot
    carries q u), so ``cm_q`` holds its alpha-dot term too (c172x: Cmq -12.4 and Cmadot -5.2 of
    the XML, -17.3 together; the 737's -27 and -16). Without it the 737's landing from 130 kt
    decelerated 12 % more than JSBSim's (its nose down sooner), with it 1.3 %."""
    c0 = roll.coeffs(roll.st())
    d_beta = roll.diff(lambda h: roll.st(beta=h), BETA_STEP_RAD)
    d_p = roll.diff(lambda h: roll.st(p=h * 2.0 * roll.v / roll.span), RATE_STEP)
    d_r = roll.diff(lambda h: roll.st(r=h * 2.0 * roll.v / roll.span), RATE_STEP)
    held = roll.f[HOLD_DOWN]
    roll.f[HOLD_DOWN] = 0.0
    try:
        d_q = roll.diff(lambda h: roll.st(q=h * 2.0 * roll.v / roll.chord), RATE_STEP)
    finally:
        roll.f[HOLD_DOWN] = held
    d_a = roll.diff(lambda h: roll.st(alpha=roll.a0 + h), ALPHA_STEP_RAD)
    return Derivatives(c0, d_beta, d_p, d_r, d_q, d_a)


def drag_polar(roll: Roll, c0: Coeffs) -> tuple[float, float, str]:
    """``cd0``, ``cd_k`` and their source: least squares of CD on CL^2 over alpha0 + {-4, -2, 0,
    2, 4} deg; a ``k`` outside 0..1 (JSBSim's drag is not a parabola in CL there) is held at the
    bound, with ``cd0`` from the reference point."""
    pts = [roll.coeffs(roll.st(alpha=roll.a0 + math.radians(d))) for d in (-4, -2, 0, 2, 4)]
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
    return cd0, k_fit, polar_note


@dataclass
class Surfaces:
    """The channels traced from what JSBSim's aerodynamics reads (:func:`rollout.jsbsim.fcs.trace_fdm`)
    and the properties the probes settle: every channel's surface positions."""

    controls: Controls

    def channel(self, name: str) -> Channel | None:
        """The channel ``name``, or None when the aerodynamics reads no surface of it (the plant
        then holds its surface at 0: zero derivatives, a limit of 0 deg)."""
        return self.controls.get(name)

    def props(self) -> list[str]:
        """Every surface position the plant's angles are read from."""
        out: list[str] = []
        for ch in self.controls.channels.values():
            out += [p for p in ch.props() if p not in out]
        return out

    @property
    def aileron_definition(self) -> str:
        """How the plant's aileron angle is taken from what the aerodynamics reads."""
        ch = self.channel("aileron")
        return ch.definition() if ch is not None else "no aileron (the aerodynamics reads none)"


def frozen_diagnosis(roll: Roll, ch: Channel, g: Graph) -> str:
    """Why ``ch``'s surface stays put under its command: the components between the command and
    the surface whose output holds while an input moves (command +1 against -1, the FCS run to
    rest each time)."""
    f = roll.f
    nodes = sorted(set().union(*(path_nodes(g, ch.command, p) for p in ch.props())) - {ch.command})
    vals = []
    for c in (1.0, -1.0):
        f[ch.command] = c
        roll.settle(nodes)
        vals.append({n: f[n] if f.has(n) else 0.0 for n in nodes})
    f[ch.command] = 0.0
    roll.settle(nodes)
    moved = {n for n in nodes if abs(vals[0][n] - vals[1][n]) > 1e-9} | {ch.command}
    stuck = []
    for n in nodes:
        # A component whose output holds while an input moves, and nothing after it on the way
        # to the surface moves (an integrator at its clip with a moving summer after it is not it).
        if n in moved or any(m in moved for m in nodes if m != n and g.depends(m, n)):
            continue
        for w in g.writers.get(n, []):
            if any(i in moved for i in w.inputs):
                stuck.append(f"{w.where} (input {', '.join(i for i in w.inputs if i in moved)} moves, output {n} "
                             f"stays at {vals[0][n]:g}{'; ' + w.note if w.note else ''})")
    return "; ".join(stuck) if stuck else "no component between them moves"


def control_derivative(roll: Roll, ch: Channel, props: list[str]) -> tuple[Coeffs | None, float]:
    """The coefficients' derivative per rad of ``ch``'s angle (:meth:`Channel.angle_rad`) that
    stepping its command to +/- each of :data:`CONTROL_STEPS` in turn produces, with the step
    that moved it; None when no step moves the surface (the FCS run to rest each time). A
    surface that does not come to rest under the step (an FCS that integrates the command, as
    the Pterosaur's pitch PID with its ki of 0.0005 does) is read where the settling time leaves
    it: the loads and the angle are read at the same instant, and the aerodynamics depend on the
    angle, not on how it got there."""
    f = roll.f
    h = CONTROL_STEPS[-1]
    for h in CONTROL_STEPS:
        out: list[tuple[Coeffs, float]] = []
        for s in (h, -h):
            f[ch.command] = s
            roll.probe.settle_controls(roll.st(), props, require=False)
            out.append((roll.coeffs(roll.st()), ch.angle_rad(f)))
        f[ch.command] = 0.0
        roll.settle(props)
        dpos = out[0][1] - out[1][1]
        if abs(dpos) >= 1e-9:
            return {k: (out[0][0][k] - out[1][0][k]) / dpos for k in out[0][0]}, h
    return None, h


@dataclass
class ControlDerivatives:
    """The derivatives per rad of rudder, elevator and aileron, how each angle was taken and the
    command step, and the channels JSBSim's FCS never moves (with why)."""

    rudder: Coeffs
    elevator: Coeffs
    aileron: Coeffs
    aileron_definition: str
    sources: dict[str, str] = field(default_factory=dict)
    """Each channel's "per rad of ..." source, for the [aero] comments."""
    frozen: dict[str, str] = field(default_factory=dict)
    """The channels whose surface no command step moves, and the diagnosis."""


SENSE = {"rudder": "JSBSim's positive rudder: trailing edge left, as the plant's",
         "elevator": "positive trailing edge down", "aileron": "positive rolls right"}
"""Each channel's sign convention, JSBSim's and the plant's."""


def control_derivatives(roll: Roll, surfaces: Surfaces) -> ControlDerivatives:
    """Rudder, elevator and aileron derivatives (:func:`control_derivative`), in this order; a
    channel whose surface JSBSim's FCS never moves gets zero derivatives (the plant's limit of 0
    deg then holds its surface at 0 too, :func:`control_limits`)."""
    props = surfaces.props()
    out: dict[str, Coeffs] = {}
    sources: dict[str, str] = {}
    frozen: dict[str, str] = {}
    for name in ("rudder", "elevator", "aileron"):
        ch = surfaces.channel(name)
        if ch is None:
            out[name] = {k: 0.0 for k in ("CY", "CL", "CD", "Cl", "Cm", "Cn", "qbar")}
            sources[name] = f"0: {surfaces.controls.absence(name)}"
            continue
        d, h = control_derivative(roll, ch, props)
        if d is None:
            frozen[name] = frozen_diagnosis(roll, ch, surfaces.controls.graph)
            d = {k: 0.0 for k in ("CY", "CL", "CD", "Cl", "Cm", "Cn", "qbar")}
            sources[name] = (f"0: {ch.command} +/-{h:g} moves none of {', '.join(ch.props())} (JSBSim's FCS holds "
                             "the surface: the header says where)")
        else:
            sources[name] = f"per rad of {ch.definition()}, {ch.command} +/-{h:g} ({SENSE[name]})"
        out[name] = d
    return ControlDerivatives(out["rudder"], out["elevator"], out["aileron"], surfaces.aileron_definition, sources, frozen)


@dataclass
class AlphaFit:
    """The longitudinal coefficients fitted by least squares over a range of angle of attack
    (:func:`alpha_fit`): ``CL = cl + cl_alpha alpha``, ``Cm = cm0 + cm_alpha alpha``,
    ``CD = cd0 + cd_k CL^2``, and the largest residual of each as a note."""

    cl: float
    cl_alpha: float
    cm0: float
    cm_alpha: float
    cd0: float
    cd_k: float
    note: str


def _line_fit(xs: list[float], ys: list[float]) -> tuple[float, float, float]:
    """Intercept, slope and largest |residual| of the least-squares line of ``ys`` on ``xs``."""
    mx, my = sum(xs) / len(xs), sum(ys) / len(ys)
    sxx = sum((x - mx) ** 2 for x in xs)
    b = sum((x - mx) * (y - my) for x, y in zip(xs, ys)) / sxx if sxx > 0 else 0.0
    a = my - b * mx
    return a, b, max(abs(y - a - b * x) for x, y in zip(xs, ys))


def alpha_fit(roll: Roll, lo_deg: float, hi_deg: float) -> AlphaFit:
    """Least squares of JSBSim's CL and Cm on body alpha, and of CD on CL^2, over ``lo_deg`` to
    ``hi_deg`` in 1 deg steps, on the gear at the rest height and pitch (the touchdown range: the
    plant's lift is linear in alpha up to 20 deg, so the fit replaces the slope at one attitude)."""
    n = int(round(hi_deg - lo_deg)) + 1
    alphas = [math.radians(lo_deg + (hi_deg - lo_deg) * i / (n - 1)) for i in range(n)]
    pts = [roll.coeffs(roll.st(alpha=a)) for a in alphas]
    cl, cl_a, r_cl = _line_fit(alphas, [p["CL"] for p in pts])
    cm0, cm_a, r_cm = _line_fit(alphas, [p["Cm"] for p in pts])
    cd0, k, r_cd = _line_fit([p["CL"] ** 2 for p in pts], [p["CD"] for p in pts])
    note = (f"least squares over body alpha {lo_deg:g} to {hi_deg:g} deg in 1 deg steps on the gear (largest "
            f"residual: CL {r_cl:.3g}, Cm {r_cm:.3g}, CD {r_cd:.3g})")
    return AlphaFit(cl, cl_a, cm0, cm_a, cd0, k, note)


def aero_lines(roll: Roll, d: Derivatives, polar: tuple[float, float, str], ctl: ControlDerivatives,
               fit: AlphaFit | None = None) -> list[Line]:
    """The [aero] keys, each with the property and the difference it came from; with ``fit``, the
    lift, drag and pitching-moment keys from it."""
    hc = CONTROL_STEP
    c0, d_beta, d_p, d_r, d_q, d_a = d.c0, d.beta, d.p, d.r, d.q, d.alpha
    d_dr, d_de, d_da = ctl.rudder, ctl.elevator, ctl.aileron
    cd0, k_fit, polar_note = polar
    a0 = roll.a0
    beta_s = f"central difference of beta +/-1 deg at alpha0 (ic/v-fps)"
    p_s = "central difference of p b/2V +/-0.01 (ic/p-rad_sec)"
    r_s = "central difference of r b/2V +/-0.01 (ic/r-rad_sec)"
    q_s = ("central difference of q c/2V +/-0.01 (ic/q-rad_sec), alpha-dot = q as on the runway (JSBSim's "
           "hold-down released: its alpha-dot terms in)")
    a_s = "central difference of alpha +/-1 deg about alpha0 (ic/w-fps)"
    dr_s = ctl.sources.get("rudder", f"per rad of fcs/rudder-pos-rad, fcs/rudder-cmd-norm +/-{hc} ({SENSE['rudder']})")
    de_s = ctl.sources.get("elevator", f"per rad of fcs/elevator-pos-rad, fcs/elevator-cmd-norm +/-{hc} ({SENSE['elevator']})")
    da_s = ctl.sources.get("aileron", f"per rad of {ctl.aileron_definition}, fcs/aileron-cmd-norm +/-{hc} ({SENSE['aileron']})")
    cl_alpha = d_a["CL"]
    cm_alpha = d_a["Cm"]
    lines = [
        Line("span_ft", toml_float(roll.span), "metrics/bw-ft (<metrics><wingspan>)"),
        Line("wing_area_ft2", toml_float(roll.area), "metrics/Sw-sqft (<metrics><wingarea>)"),
        Line("chord_ft", toml_float(roll.chord), "metrics/cbarw-ft (<metrics><chord>)"),
    ]
    y_ref = ref_yn_ft(roll.f)
    if abs(y_ref) > 1e-9:
        lines.append(Line("ref_yn_ft", toml_float(y_ref), "metrics/aero-rp-y-in less inertia/cg-y-in: the c.g. off "
                          "JSBSim's AERORP sideways; every rolling and yawing coefficient here is taken about that point"))
    lines += [
        Line("cl", toml_float(c0["CL"] - cl_alpha * a0), f"forces/fwz-aero-lbs/(qS) at alpha0 {roll.rest.theta_deg:.3f} deg "
             f"({c0['CL']:.4f}) less cl_alpha x alpha0: the plant's cl is at zero body alpha"),
        Line("cl_alpha_per_rad", toml_float(cl_alpha), "d forces/fwz-aero-lbs/(qS), " + a_s),
        Line("cd0", toml_float(cd0), polar_note),
        Line("cd_k", toml_float(k_fit), polar_note),
        Line("cm0", toml_float(c0["Cm"] - cm_alpha * a0), f"moments/m-aero-lbsft/(qSc) at alpha0 ({c0['Cm']:.4f}) less cm_alpha x alpha0"),
        Line("cm_alpha_per_rad", toml_float(cm_alpha), "d moments/m-aero-lbsft/(qSc), " + a_s),
        Line("cm_q_per_rad", toml_float(d_q["Cm"]), "d moments/m-aero-lbsft/(qSc), " + q_s),
        Line("cm_de_per_rad", toml_float(d_de["Cm"]), "d moments/m-aero-lbsft/(qSc) " + de_s),
        Line("cn_beta_per_rad", toml_float(d_beta["Cn"]), "d moments/n-aero-lbsft/(qSb), " + beta_s),
        Line("cn_r_per_rad", toml_float(d_r["Cn"]), "d moments/n-aero-lbsft/(qSb), " + r_s),
        Line("cn_p_per_rad", toml_float(d_p["Cn"]), "d moments/n-aero-lbsft/(qSb), " + p_s),
        Line("cn_da_per_rad", toml_float(d_da["Cn"]), "d moments/n-aero-lbsft/(qSb) " + da_s),
        Line("cn_dr_per_rad", toml_float(d_dr["Cn"]), "d moments/n-aero-lbsft/(qSb) " + dr_s),
        Line("cy_beta_per_rad", toml_float(d_beta["CY"]), "d forces/fby-aero-lbs/(qS) (body axes), " + beta_s),
        Line("cy_r_per_rad", toml_float(d_r["CY"]), "d forces/fby-aero-lbs/(qS), " + r_s),
        Line("cy_dr_per_rad", toml_float(d_dr["CY"]), "d forces/fby-aero-lbs/(qS) " + dr_s),
        Line("croll_beta_per_rad", toml_float(d_beta["Cl"]), "d moments/l-aero-lbsft/(qSb), " + beta_s),
        Line("croll_p_per_rad", toml_float(d_p["Cl"]), "d moments/l-aero-lbsft/(qSb), " + p_s),
        Line("croll_r_per_rad", toml_float(d_r["Cl"]), "d moments/l-aero-lbsft/(qSb), " + r_s),
        Line("croll_da_per_rad", toml_float(d_da["Cl"]), "d moments/l-aero-lbsft/(qSb) " + da_s),
    ]
    if fit is not None:
        by = {"cl": (fit.cl, "forces/fwz-aero-lbs/(qS) at zero body alpha, "), "cl_alpha_per_rad": (fit.cl_alpha, "d forces/fwz-aero-lbs/(qS), "),
              "cd0": (fit.cd0, "forces/fwx-aero-lbs/(qS) on CL^2, "), "cd_k": (fit.cd_k, "forces/fwx-aero-lbs/(qS) on CL^2, "),
              "cm0": (fit.cm0, "moments/m-aero-lbsft/(qSc) at zero body alpha, "),
              "cm_alpha_per_rad": (fit.cm_alpha, "d moments/m-aero-lbsft/(qSc), ")}
        for line in lines:
            if line.key in by:
                v, what = by[line.key]
                line.value, line.comment = toml_float(v), what + fit.note
    return lines


@dataclass
class CrossFlow:
    """The one cross-flow part as the plant takes it: its drag area over the wing area
    (``cd A / S``, cd 1) and its station ``xn_ft`` ahead of the c.g."""

    cda_per_s: float
    xn_ft: float

    def cy(self, beta: float) -> float:
        """Its side-force coefficient at sideslip ``beta``, rad, without rates:
        ``-(cd A/S) sin(beta)|sin(beta)|``."""
        return -self.cda_per_s * math.sin(beta) * abs(math.sin(beta))

    def cn(self, beta: float, span_ft: float) -> float:
        """Its yawing-moment coefficient at ``beta``: its side force at its station, over the span."""
        return self.cy(beta) * self.xn_ft / span_ft


def side_parts(roll: Roll, xml_root: ET.Element, d: Derivatives, notes: list[str]
               ) -> tuple[list[list[Line]], CrossFlow | None]:
    """The [[aero.side_parts]] tables (one cross-flow part, or none, said in ``notes``) and that
    part as the plant takes it.

    The plant's side force is C_Y_beta sin(beta)|cos(beta)| (the lifting surfaces) minus the
    cross-flow drag q sum(cd A) sin(beta)|sin(beta)| of its side-view parts, acting at their
    station (docs/physics.md, "Aerodynamics"). JSBSim's C_Y_beta already holds all of its side
    force at small sideslip, so a part equal to JSBSim's broadside force would count it twice
    (measured: the 737's crosswind yaw 18 % high). The part is the least-squares fit of what
    JSBSim has beyond the lifting term, over the sideslip its tables define and a rollout flies
    (2 to :data:`SIDE_FIT_MAX_DEG`), force and yawing moment; none if that is nothing."""
    c0, d_beta = d.c0, d.beta
    side: list[list[Line]] = []
    part: CrossFlow | None = None
    beta_max = beta_table_extent(xml_root)
    fit_max = SIDE_FIT_MAX_DEG if beta_max is None else min(SIDE_FIT_MAX_DEG, beta_max)
    betas = [math.radians(deg) for deg in range(2, int(fit_max) + 1, 2)]
    ry: list[float] = []
    rn: list[float] = []
    s2: list[float] = []
    for bt in betas:
        c = roll.coeffs(roll.st(beta=bt))
        lift = math.sin(bt) * abs(math.cos(bt))
        ry.append(c["CY"] - c0["CY"] - d_beta["CY"] * lift)
        rn.append(c["Cn"] - c0["Cn"] - d_beta["Cn"] * lift)
        s2.append(math.sin(bt) ** 2)
    s4 = sum(x * x for x in s2)
    cda_per_s = -sum(r * x for r, x in zip(ry, s2)) / s4 if s4 > 0.0 else 0.0  # cd A / S
    cd_a = cda_per_s * roll.area
    span_s = (f"beta 2 to {2 * len(betas)} deg in 2 deg steps" + (f" (JSBSim's sideslip tables end at {beta_max:g} deg)"
                                                                   if beta_max is not None else ""))
    if cd_a < 1.0:
        notes.append(f"[[aero.side_parts]]: none: beyond its C_Y_beta, JSBSim's side force over {span_s} fits a "
                     f"cross-flow drag area of {cd_a:.3g} ft^2, under 1 ft^2; the plant's lifting-surface term "
                     "alone carries the side force, broadside too")
    else:
        xn = -roll.span * sum(r * x for r, x in zip(rn, s2)) / (cda_per_s * s4)
        if not -500.0 <= xn <= 500.0:
            refuse(f"the cross-flow part's station {xn:g} ft (fitted over {span_s}) is outside the plant's +/-500 ft")
        part = CrossFlow(float(toml_float(cd_a)) / roll.area, float(toml_float(xn)))
        side.append([
            Line("name", toml_string("jsbsim_crossflow"), "JSBSim's side force beyond its C_Y_beta, as one cross-flow part"),
            Line("area_ft2", toml_float(cd_a), "with cd 1: least squares of forces/fby-aero-lbs/(qS) - C_Y0 - "
                 f"cy_beta sin(beta)|cos(beta)| on -sin(beta)^2 x area/S over {span_s}"),
            Line("xn_ft", toml_float(xn), "least squares of moments/n-aero-lbsft/(qSb) - C_n0 - cn_beta sin(beta)|cos(beta)| "
                 f"on the part's moment over {span_s}"),
            Line("cd", "1.0", "1 by construction: area_ft2 is the drag area cd*A"),
        ])
    return side, part


def plane_coeffs(roll: Roll, s: State) -> Coeffs:
    """JSBSim's aerodynamic loads at ``s`` in the plant's definition (plant/src/aero.rs): drag
    ``CD`` and lift ``CL`` are its body forces ``forces/fb{x,z}-aero-lbs`` projected on the
    velocity in the plane of symmetry ``(u, 0, w)`` and normal to it (upward), and they and
    ``Cm`` are over that plane's dynamic pressure ``qbar (u^2 + w^2)/V^2``; the side force
    ``CY`` (body axes), ``Cl`` and ``Cn`` are over the full ``qbar``. At zero sideslip these
    are :meth:`Probe.coeffs`' values."""
    roll.probe.set_state(s)
    f = roll.f
    sym2 = s.u * s.u + s.w * s.w
    v2 = sym2 + s.v * s.v
    qs = f["aero/qbar-psf"] * roll.area
    qs_sym = qs * sym2 / v2
    fx, fz = f["forces/fbx-aero-lbs"], f["forces/fbz-aero-lbs"]
    sym = math.sqrt(sym2)
    sin_a, cos_a = s.w / sym, abs(s.u) / sym
    fore = -1.0 if s.u < 0.0 else 1.0
    roll_m, yaw_m = moments_about_ref(f)
    return {
        "CD": -(fx * s.u + fz * s.w) / (sym * qs_sym),
        "CL": (fore * fx * sin_a - fz * cos_a) / qs_sym,
        "CY": f["forces/fby-aero-lbs"] / qs,
        "Cl": roll_m / (qs * roll.span),
        "Cm": f["moments/m-aero-lbsft"] / (qs_sym * roll.chord),
        "Cn": yaw_m / (qs * roll.span),
        "qbar": f["aero/qbar-psf"],
    }


SIDESLIP_STEP_DEG = 2.0
"""The spacing of the [aero.sideslip] breakpoints, deg; JSBSim's own sideslip breakpoints
within the range are added (:func:`sideslip_breakpoints`)."""

SIDE_TABLE_TOLERANCE = 0.02
"""A side coefficient (cy, cn, croll) is tabulated when the plant's derivative model of it (the
lifting term ``C_beta sin(beta)|cos(beta)|`` plus the cross-flow part) is off JSBSim at some
breakpoint by more than this fraction of JSBSim's largest |value| over the breakpoints (and by
more than :data:`TABLE_FLOOR`); the drag increment when its largest |value| exceeds this fraction
of the drag at zero sideslip."""

TABLE_FLOOR = 1e-4
"""Coefficient differences below this are not tabulated, whatever their relative size."""


def sideslip_breakpoints(xml_root: ET.Element) -> tuple[list[float], str]:
    """The [aero.sideslip] breakpoints, deg: 0 to :data:`SIDE_FIT_MAX_DEG` (or the end of
    JSBSim's sideslip tables, beyond which JSBSim holds its tables' end values, if sooner) every
    :data:`SIDESLIP_STEP_DEG`, with that end and JSBSim's own breakpoints in the range added
    (a kink of JSBSim's tables falls on a breakpoint) and points within 0.25 deg of one of
    JSBSim's dropped; and how they were chosen."""
    jsb = beta_breakpoints_deg(xml_root)
    end = SIDE_FIT_MAX_DEG if not jsb else min(SIDE_FIT_MAX_DEG, jsb[-1])
    own = [b for b in jsb if 0.0 < b <= end]
    grid = [SIDESLIP_STEP_DEG * i for i in range(int(end / SIDESLIP_STEP_DEG + 1e-9) + 1)]
    pts = sorted(set(own) | {b for b in grid if all(abs(b - o) > 0.25 for o in own)} | {end})
    pts = [round(b, 4) for b in pts]
    how = (f"every {SIDESLIP_STEP_DEG:g} deg from 0 to {end:g} deg"
           + (f" (JSBSim's sideslip tables end at {jsb[-1]:g} deg)" if jsb and jsb[-1] < SIDE_FIT_MAX_DEG else "")
           + (f", with JSBSim's own sideslip breakpoints {', '.join(f'{b:g}' for b in own)} deg" if own else
              ", JSBSim's aerodynamics having no sideslip table" if not jsb else ""))
    return pts, how


TABLE_RANGES = {"sideslip.cd": (-1.0, 2.0), "sideslip.cy": (-10.0, 10.0), "sideslip.cn": (-5.0, 5.0),
                "sideslip.croll": (-5.0, 5.0), "alpha.cl": (-4.0, 4.0), "alpha.cd": (0.0, 2.0),
                "alpha.cm": (-2.0, 2.0)}
"""plant/src/aircraft/aero_tables.rs's column ranges."""


def check_column(key: str, xs: list[float], source: str) -> None:
    """Refuses a table column with a value outside the plant's range (:data:`TABLE_RANGES`) or
    not finite, naming the key, the breakpoint's index and the source."""
    lo, hi = TABLE_RANGES[key]
    for i, x in enumerate(xs):
        if not (math.isfinite(x) and lo <= x <= hi):
            refuse(f"[aero.{key}][{i}] = {x:g} ({source}) is outside the plant's {lo:g}..{hi:g}")


def in_range_run(cols: dict[str, list[float]], table: str, keep: int) -> tuple[int, int, str]:
    """The longest run of breakpoints ``[i, j)`` around index ``keep`` where every column of
    ``cols`` is within the plant's range (:data:`TABLE_RANGES`, ``table.column``), and a note
    naming what ends it where it is shorter than the table (empty when it is not): f15's drag
    increment passes the plant's 2 beyond 26 deg of sideslip."""
    n = len(next(iter(cols.values())))
    ok = [all(math.isfinite(c[i]) and TABLE_RANGES[f"{table}.{k}"][0] <= c[i] <= TABLE_RANGES[f"{table}.{k}"][1]
              for k, c in cols.items()) for i in range(n)]
    i = j = keep
    if not ok[keep]:
        return keep, keep, "; ".join(f"{k} {c[keep]:.4g} at breakpoint {keep}" for k, c in cols.items()
                                     if not TABLE_RANGES[f"{table}.{k}"][0] <= c[keep] <= TABLE_RANGES[f"{table}.{k}"][1])
    while i > 0 and ok[i - 1]:
        i -= 1
    while j < n and ok[j]:
        j += 1
    out = [f"{k} {c[b]:.4g} at breakpoint {b}" for b in (i - 1, j) if 0 <= b < n
           for k, c in cols.items() if not (TABLE_RANGES[f"{table}.{k}"][0] <= c[b] <= TABLE_RANGES[f"{table}.{k}"][1])]
    return i, j, ("; ".join(out) + " outside the plant's range: the table ends before it" if out else "")


def toml_array(xs: list[float]) -> str:
    """A TOML array of floats (:func:`toml_float`); a non-finite value is refused by
    :func:`rollout.jsbsim.render.render_line`."""
    return "[" + ", ".join(toml_float(x) for x in xs) + "]"


@dataclass
class Samples:
    """JSBSim's loads in the plant's definition (:func:`plane_coeffs`) at the tables'
    breakpoints, at the probe speed on the gear: over sideslip at the ground attitude
    (:func:`sideslip_breakpoints`) and over body alpha at zero sideslip (:data:`ALPHA_TABLE_DEG`)."""

    beta_deg: list[float]
    beta_how: str
    """How the sideslip breakpoints were chosen."""
    beta: list[Coeffs]
    alpha_deg: list[float]
    alpha: list[Coeffs]


def samples(roll: Roll, xml_root: ET.Element) -> Samples:
    """The :class:`Samples`. Taken before the control derivatives step the commands: JSBSim's
    actuators can keep an offset after a step and back (c172x's elevator actuator, with its
    0.05 rad hysteresis width, stays at -0.022 rad after +/-0.1 of command, not its 0.002 rad
    bias), which would move the drag by 3 % of its zero-sideslip value."""
    betas_deg, how = sideslip_breakpoints(xml_root)
    beta = [plane_coeffs(roll, roll.st(beta=math.radians(b))) for b in betas_deg]
    lo, hi, step = ALPHA_TABLE_DEG
    alphas = [lo + step * i for i in range(int(round((hi - lo) / step)) + 1)]
    alpha = [plane_coeffs(roll, roll.st(alpha=math.radians(a))) for a in alphas]
    roll.coeffs(roll.st())  # back at the reference state (a stall hysteresis of the FCS reset)
    return Samples(betas_deg, how, beta, alphas, alpha)


def sideslip_table(roll: Roll, aero: list[Line], part: CrossFlow | None, smp: Samples,
                   notes: list[str]) -> list[Line]:
    """The [aero.sideslip] keys (none: no table), at the ground attitude and the probe speed,
    from JSBSim's loads in the plant's definition (:func:`plane_coeffs`) at
    :func:`sideslip_breakpoints`:

    - ``cd``: the drag increment over zero sideslip, ``CD(beta) - CD(0)``: the plant adds it to
      its polar (or its [aero.alpha] cd), which has no sideslip in it;
    - ``cy``, ``cn``, ``croll``: JSBSim's less its value at zero sideslip (the plant has no
      such term) and less the cross-flow part's own contribution (which the plant adds on top).

    Each column is written by the criterion of :data:`SIDE_TABLE_TOLERANCE` (said in ``notes``
    with the numbers); none of them: no table."""
    betas_deg, how, pts = smp.beta_deg, smp.beta_how, smp.beta
    betas = [math.radians(b) for b in betas_deg]
    c0 = pts[0]
    cols: dict[str, list[float]] = {}
    said: list[str] = []
    # Drag: the increment the plant lacks.
    inc = [p["CD"] - c0["CD"] for p in pts]
    big = max(abs(x) for x in inc)
    if big > max(SIDE_TABLE_TOLERANCE * abs(c0["CD"]), TABLE_FLOOR):
        cols["cd"] = inc
        said.append(f"cd (JSBSim's drag rises {big:.4g} over its {c0['CD']:.4g} at zero sideslip)")
    else:
        notes.append(f"[aero.sideslip] cd: not written: JSBSim's drag changes at most {big:.3g} over the "
                     f"sideslip breakpoints, under {SIDE_TABLE_TOLERANCE:.0%} of its {c0['CD']:.4g} at zero sideslip")
    # Side force and moments: JSBSim less its zero-sideslip value and the cross-flow part.
    k = {line.key: float(line.value) for line in aero}
    for key, jkey in (("cy", "CY"), ("cn", "Cn"), ("croll", "Cl")):
        slope = k[f"{key}_beta_per_rad"]
        crossflow = [0.0 if part is None else part.cy(b) if key == "cy" else part.cn(b, roll.span) if key == "cn" else 0.0
                     for b in betas]
        jsb = [p[jkey] - c0[jkey] for p in pts]
        table = [j - c for j, c in zip(jsb, crossflow)]
        model = [slope * math.sin(b) * abs(math.cos(b)) + c for b, c in zip(betas, crossflow)]
        err = max(abs(m - j) for m, j in zip(model, jsb))
        peak = max(abs(j) for j in jsb)
        worst = betas_deg[max(range(len(betas)), key=lambda i: abs(model[i] - jsb[i]))]
        measured = (f"{key}: the derivative model ({key}_beta_per_rad sin(beta)|cos(beta)|"
                    f"{' + the cross-flow part' if part is not None and key != 'croll' else ''}) is off JSBSim's "
                    f"{jkey} by up to {err:.3g} (at {worst:g} deg), {err / peak if peak > 0 else 0.0:.1%} of its largest "
                    f"|{jkey}| {peak:.3g}")
        if err > max(SIDE_TABLE_TOLERANCE * peak, TABLE_FLOOR):
            cols[key] = [0.0] + table[1:]
            said.append(measured)
        else:
            notes.append(f"[aero.sideslip] {measured}: under {SIDE_TABLE_TOLERANCE:.0%}, not tabulated")
    if not cols:
        return []
    for key in cols:
        cols[key][0] = 0.0
    _, j, cut = in_range_run(cols, "sideslip", 0)
    if cut:
        betas_deg = betas_deg[:j]
        cols = {key: c[:j] for key, c in cols.items()}
        how += f" (to {betas_deg[-1]:g} deg: {cut})"
        notes.append(f"[aero.sideslip]: ends at {betas_deg[-1]:g} deg: {cut}")
    src = (f"JSBSim's forces/fb*-aero-lbs, moments/*-aero-lbsft at {roll.v / KT_TO_FPS:g} kt on the gear "
           f"(alpha0 {roll.rest.theta_deg:.3f} deg)")
    lines = [Line("beta_deg", toml_array(betas_deg), "breakpoints: " + how)]
    comment = {
        "cd": "drag on (u,0,w) over q_sym S (plant/src/aero.rs), less its value at beta 0: the increment over the polar; " + src,
        "cy": "forces/fby-aero-lbs/(qS) less its beta-0 value and the cross-flow part's -(cd A/S) sin(beta)|sin(beta)|; " + src,
        "cn": "moments/n-aero-lbsft/(qSb) less its beta-0 value and the cross-flow part's moment; " + src,
        "croll": "moments/l-aero-lbsft/(qSb) less its beta-0 value; " + src,
    }
    for key in ("cd", "cy", "cn", "croll"):
        if key in cols:
            vals = cols[key]
            check_column(f"sideslip.{key}", vals, comment[key])
            lines.append(Line(key, toml_array(vals), comment[key]))
    notes.append(f"[aero.sideslip]: {'; '.join(said)}: tabulated (tabulated when the plant's model is off JSBSim by "
                 f"more than {SIDE_TABLE_TOLERANCE:.0%} of the coefficient's largest value over the breakpoints)")
    return lines


def _held_slopes(roll: Roll, k: dict[str, float]) -> dict[str, tuple[float, str]]:
    """``cl_alpha_per_rad`` and ``cm_alpha_per_rad`` held at the file's bound (:data:`AERO_RANGES`)
    where JSBSim's slope at the ground attitude is outside it (c172x's lift slope 10.26/rad,
    fokker50's pitching-moment slope +17/rad in ground effect), with ``cl`` and ``cm0`` moved so
    that the line still passes through JSBSim's value at alpha0; each with the reason, for the
    comment. Used where [aero.alpha] carries the real shape: the plant then reads the table (whose
    values are checked against the plant's ranges), the keys only the linear model."""
    out: dict[str, tuple[float, str]] = {}
    a0 = roll.a0
    for slope, icpt in (("cl_alpha_per_rad", "cl"), ("cm_alpha_per_rad", "cm0")):
        lo, hi = AERO_RANGES[slope]
        v = k[slope]
        if lo <= v <= hi:
            continue
        h = min(max(v, lo), hi)
        at_a0 = k[icpt] + v * a0
        why = (f"JSBSim's slope at alpha0 is {v:.4g}/rad, outside the file's {lo:g}..{hi:g}: held at {h:g} "
               f"([aero.alpha] carries the shape; the plant reads the table), ")
        out[slope] = (h, why)
        out[icpt] = (at_a0 - h * a0, f"JSBSim's value at alpha0 {math.degrees(a0):.3f} deg ({at_a0:.4g}) less "
                     f"{slope} (held at {h:g}) x alpha0: the line passes through JSBSim at the ground attitude")
    return out


ALPHA_TABLE_DEG = (-5.0, 20.0, 1.0)
"""The [aero.alpha] breakpoints: body alpha from, to and step, deg (the touchdown range: a
nose-wheel aircraft pitched down to a tail-dragger in its three-point attitude and a flare)."""

ALPHA_TABLE_TOLERANCE = {"CL": 0.05, "CD": 0.005, "Cm": 0.02}
"""The [aero.alpha] table is written when the plant's linear model (``cl + cl_alpha alpha``,
``cd0 + cd_k CL^2``, ``cm0 + cm_alpha alpha``, from the derivative keys as written) is off
JSBSim by more than this, in any one coefficient, anywhere over :data:`ALPHA_TABLE_DEG`."""


def alpha_table(roll: Roll, aero: list[Line], smp: Samples, notes: list[str]) -> list[Line]:
    """The [aero.alpha] keys (none: no table): JSBSim's CL, CD and Cm against body alpha
    (:class:`Samples`), written when the linear keys in ``aero`` miss them by more than
    :data:`ALPHA_TABLE_TOLERANCE` (said in ``notes`` with the numbers); where it is written, the
    lift and moment slopes outside the file's ranges are held (:func:`_held_slopes`)."""
    alphas, pts = smp.alpha_deg, smp.alpha
    k = {line.key: float(line.value) for line in aero}
    held = _held_slopes(roll, k)
    k.update({key: v for key, (v, _) in held.items()})
    errs: dict[str, tuple[float, float]] = {}
    for i, (a_deg, p) in enumerate(zip(alphas, pts)):
        a = math.radians(a_deg)
        cl = k["cl"] + k["cl_alpha_per_rad"] * a
        lin = {"CL": cl, "CD": k["cd0"] + k["cd_k"] * cl * cl, "Cm": k["cm0"] + k["cm_alpha_per_rad"] * a}
        for c, v in lin.items():
            e = abs(v - p[c])
            if c not in errs or e > errs[c][0]:
                errs[c] = (e, a_deg)
    lo, hi, step = ALPHA_TABLE_DEG
    measured = ", ".join(f"{c} by up to {e:.3g} (at {a:g} deg; tolerance {ALPHA_TABLE_TOLERANCE[c]:g})"
                         for c, (e, a) in errs.items())
    if all(e <= ALPHA_TABLE_TOLERANCE[c] for c, (e, _) in errs.items()):
        notes.append(f"[aero.alpha]: not written: over body alpha {lo:g} to {hi:g} deg the linear keys miss JSBSim's "
                     + measured)
        return []
    notes.append(f"[aero.alpha]: over body alpha {lo:g} to {hi:g} deg the linear keys miss JSBSim's {measured}: "
                 "tabulated (the plant reads the table; the keys stay for the linear model)")
    for line in aero:
        if line.key in held:
            v, why = held[line.key]
            line.value = toml_float(v)
            line.comment = why + line.comment if line.key.endswith("_per_rad") else why
    src = (f"JSBSim's forces/fb*-aero-lbs, moments/m-aero-lbsft at {roll.v / KT_TO_FPS:g} kt on the gear at the rest "
           f"height and pitch, body alpha set by ic/w-fps, beta 0")
    cols = {key: [p[c] for p in pts] for key, c in (("cl", "CL"), ("cd", "CD"), ("cm", "Cm"))}
    near = min(range(len(alphas)), key=lambda i: abs(alphas[i] - math.degrees(roll.a0)))
    i, j, cut = in_range_run(cols, "alpha", near)
    how = f"breakpoints: body alpha {lo:g} to {hi:g} deg every {step:g} deg"
    if cut:
        if j - i < 2:
            refuse(f"[aero.alpha]: JSBSim's coefficients at the ground attitude are outside the plant's ranges ({cut})")
        alphas, pts = alphas[i:j], pts[i:j]
        how += f" (from {alphas[0]:g} to {alphas[-1]:g} deg: {cut})"
        notes.append(f"[aero.alpha]: from {alphas[0]:g} to {alphas[-1]:g} deg: {cut}")
    for key, c in (("cl", "CL"), ("cd", "CD"), ("cm", "Cm")):
        check_column(f"alpha.{key}", [p[c] for p in pts], src)
    return [
        Line("alpha_deg", toml_array(alphas), how),
        Line("cl", toml_array([p["CL"] for p in pts]), "lift normal to (u,0,w) over qS; " + src),
        Line("cd", toml_array([p["CD"] for p in pts]), "drag along (u,0,w) over qS; " + src),
        Line("cm", toml_array([p["Cm"] for p in pts]), "moments/m-aero-lbsft/(qSc); " + src),
    ]


LIMIT_SETTLE_MAX_S = 600.0
"""The longest FCS time a full command is run to find the surface's end (:func:`control_limits`):
the Pterosaur's pitch PID (ki 0.0005) takes 106 s from one clip to the other."""


def control_limits(roll: Roll, surfaces: Surfaces, ctl_d: ControlDerivatives) -> list[Line]:
    """The [controls] keys: each channel's angle (:meth:`Channel.angle_rad`) the FCS gives at
    full command (its command +/-1, the FCS run to rest), the larger side as the plant's
    symmetric limit; 0 for a channel the FCS never moves (``ctl_d.frozen``: the plant then holds
    that surface at 0, as JSBSim does); refused outside the plant's 0..60 deg."""
    f = roll.f
    props = surfaces.props()
    ctl: list[Line] = []
    for key, name in (("rudder_max_deg", "rudder"), ("aileron_max_deg", "aileron"), ("elevator_max_deg", "elevator")):
        ch = surfaces.channel(name)
        if ch is None:
            ctl.append(Line(key, "0.0", f"{surfaces.controls.absence(name)}: the plant's {name} held at 0"))
            continue
        ends = []
        for s in (1.0, -1.0):
            f[ch.command] = s
            # A full command ends at the FCS's clip, which an integrating FCS (the Pterosaur's
            # pitch PID) takes minutes of its time to reach from the other side.
            roll.probe.settle_controls(roll.st(), props, max_s=LIMIT_SETTLE_MAX_S)
            ends.append(math.degrees(ch.angle_rad(f)))
        f[ch.command] = 0.0
        roll.settle(props)
        m = max(abs(e) for e in ends)
        label = ch.definition()
        if name in ctl_d.frozen and m < 1e-9:
            ctl.append(Line(key, "0.0", f"{ch.command} +1/-1 leaves {', '.join(ch.props())} unmoved (JSBSim's FCS "
                             f"holds the surface: the header says where): the plant's {name} held at 0 too"))
            continue
        if not 0.0 < m <= 60.0:
            refuse(f"{ch.command} +/-1 gives the {name} angle {ends[0]:.3g}/{ends[1]:.3g} deg ({label}): outside the plant's 0..60 deg")
        ctl.append(Line(key, toml_float(m), f"{label}, at {ch.command} +1/-1: {ends[0]:.3g}/{ends[1]:.3g} deg (the FCS's "
                         "<range>/<clipto>); the plant's limit is symmetric: the larger"))
    return ctl


def set_flaps(roll: Roll, flaps: float) -> None:
    """Moves JSBSim's flaps to ``fcs/flap-cmd-norm`` = ``flaps`` (each run_ic advances the FCS one
    step, so the flap channel's own travel is run out); refused without a flap channel."""
    f = roll.f
    if not (f.has("fcs/flap-cmd-norm") and f.has("fcs/flap-pos-norm")):
        refuse("--landing: the aircraft has no fcs/flap-cmd-norm -> fcs/flap-pos-norm channel")
    f["fcs/flap-cmd-norm"] = flaps
    for _ in range(20_000):
        roll.probe.set_state(roll.st())
        if abs(f["fcs/flap-pos-norm"] - flaps) < 1e-9:
            return
    refuse(f"fcs/flap-cmd-norm {flaps:g}: fcs/flap-pos-norm stays at {f['fcs/flap-pos-norm']:g}")


@dataclass
class Subtables:
    """The [aero.sideslip] and [aero.alpha] keys (an empty list: no such table)."""

    sideslip: list[Line]
    alpha: list[Line]


def aero_tables(f: Fdm, rest: Rest, speed_kt: float, xml_root: ET.Element,
                warnings: list[str], landing: tuple[float, float, float] | None = None
                ) -> tuple[list[Line], list[list[Line]], list[Line], list[str], Roll, Subtables]:
    """The [aero] keys, the side parts, the [controls] keys, the notes for the header, the probe
    (its FCS state as left) and the [aero.sideslip] and [aero.alpha] tables, from
    JSBSim's aerodynamics at ``speed_kt`` on the rest attitude ``rest``; values just outside the
    plant's ranges are held at the bound and warned of in ``warnings``. ``landing`` = (flaps,
    alpha_lo_deg, alpha_hi_deg): the flaps set first and the longitudinal keys fitted over that
    range of alpha (:func:`alpha_fit`).

    JSBSim's accelerations are held at zero throughout (``forces/hold-down``, :data:`HOLD_DOWN`)
    and released at the end."""
    f[HOLD_DOWN] = 1.0
    try:
        return _aero_tables(f, rest, speed_kt, xml_root, warnings, landing)
    finally:
        f[HOLD_DOWN] = 0.0


HOLD_DOWN = "forces/hold-down"
"""JSBSim's hold-down (FGAccelerations: the body accelerations zeroed). Without it a probe's
state, held at the rest height whatever its lift, accelerates vertically, and JSBSim's
``aero/alphadot-rad_sec`` (from those accelerations) feeds its alpha-dot terms: on c172x at
30 kt 0.08 rad/s at alpha -5 deg and -0.27 at 10 deg, 40 % of its pitching moment there
(CLadot, Cmadot). A rolling aircraft has no alpha-dot at a steady attitude, nor has the plant
such a term; where it pitches, alpha-dot = q, which the pitch-rate probe keeps
(:func:`derivatives`)."""


def _aero_tables(f: Fdm, rest: Rest, speed_kt: float, xml_root: ET.Element,
                 warnings: list[str], landing: tuple[float, float, float] | None
                 ) -> tuple[list[Line], list[list[Line]], list[Line], list[str], Roll, Subtables]:
    """:func:`aero_tables` under the hold-down."""
    roll = Roll(f, rest, speed_kt)
    controls = trace_fdm(f)
    for k in dict.fromkeys(COMMANDS + tuple(controls.commands())):
        f[k] = 0.0
    if f.has("fcs/throttle-cmd-norm"):
        f["fcs/throttle-cmd-norm"] = 0.0
    if landing is not None:
        set_flaps(roll, landing[0])
    surfaces = Surfaces(controls)
    if not controls.channels:
        refuse("the aerodynamics read no control surface: no property the <aerodynamics> functions read depends "
               "on a rudder, aileron or elevator command")
    roll.settle(surfaces.props())
    d = derivatives(roll)
    polar = drag_polar(roll, d.c0)
    # Every probe of the static aerodynamics before the commands are stepped (:func:`samples`).
    fit = alpha_fit(roll, landing[1], landing[2]) if landing is not None else None
    notes = [f"JSBSim terms in p (CYp {d.p['CY']:.4g}), alpha-dot, q on lift (CLq) and the "
             "controls' lift and drag: the plant's model has no place for them"]
    side, part = side_parts(roll, xml_root, d, notes)
    smp = samples(roll, xml_root)
    ctl_d = control_derivatives(roll, surfaces)
    aero = aero_lines(roll, d, polar, ctl_d, fit)
    notes += [f"controls (traced from what <aerodynamics> reads): {ch.describe()}" if ch is not None else
              f"controls: {controls.absence(n)}: the plant's {n} is held at 0 (limit 0 deg, derivatives 0)"
              for n, ch in ((n, surfaces.channel(n)) for n in ("rudder", "aileron", "elevator"))]
    notes += [f"controls: JSBSim's FCS never moves the {n} surface: {why}; its derivatives and limit are 0"
              for n, why in ctl_d.frozen.items()]
    alpha = alpha_table(roll, aero, smp, notes)
    check_aero(aero, warnings)
    sideslip = sideslip_table(roll, aero, part, smp, notes)
    ctl = control_limits(roll, surfaces, ctl_d)
    if landing is not None:
        notes.append(f"the landing configuration: fcs/flap-cmd-norm {landing[0]:g} (fcs/flap-pos-norm run out to it) "
                     "for every aero value; lift, drag and pitching moment fitted over body alpha "
                     f"{landing[1]:g} to {landing[2]:g} deg (the touchdown range), the rest at the ground attitude")
    return aero, side, ctl, notes, roll, Subtables(sideslip, alpha)


SIDE_FIT_MAX_DEG = 30.0
"""The largest sideslip, deg, over which the cross-flow part is fitted to JSBSim: a rollout in a
crosswind flies up to about atan(crosswind / ground speed), 27 deg at 20 ft/s and 40 ft/s."""


AERO_RANGES = {
    "span_ft": (0.0, 1000.0), "wing_area_ft2": (0.0, 1e5), "cl": (-2.0, 4.0),
    "cn_beta_per_rad": (-5.0, 5.0), "cn_r_per_rad": (-5.0, 5.0), "cy_beta_per_rad": (-10.0, 10.0),
    "cy_r_per_rad": (-10.0, 10.0), "chord_ft": (0.0, 200.0), "cl_alpha_per_rad": (-10.0, 10.0),
    "cd0": (0.0, 1.0), "cd_k": (0.0, 1.0), "cm0": (-2.0, 2.0), "cm_alpha_per_rad": (-10.0, 10.0),
    "cm_q_per_rad": (-100.0, 0.0), "cm_de_per_rad": (-10.0, 10.0), "croll_beta_per_rad": (-5.0, 5.0),
    "croll_p_per_rad": (-5.0, 0.0), "croll_r_per_rad": (-5.0, 5.0), "croll_da_per_rad": (-5.0, 5.0),
    "cn_p_per_rad": (-5.0, 5.0), "cn_da_per_rad": (-5.0, 5.0), "cn_dr_per_rad": (-5.0, 5.0),
    "cy_dr_per_rad": (-5.0, 5.0), "ref_yn_ft": (-50.0, 50.0),
}
"""plant/src/aircraft/file.rs AERO_SCHEMA's ranges."""


ROUND_OFF = 1e-12
"""A derivative smaller than this is the round-off of a term JSBSim does not have: written 0."""


def check_aero(lines: list[Line], warnings: list[str]) -> None:
    """Holds a derivative that JSBSim puts just outside the plant's range (by at most 10 % of the
    range's bound) at the bound, saying so in its comment and on stderr; refuses one farther
    out, naming it and its source."""
    for line in lines:
        lo, hi = AERO_RANGES[line.key]
        v = float(line.value)
        if not math.isfinite(v):
            refuse(f"[aero] {line.key}: JSBSim gives {v} ({line.comment})")
        if 0.0 < abs(v) < ROUND_OFF:
            line.value = "0.0"  # a difference of two equal loads (737's cn_da: 3e-30)
            continue
        if lo <= v <= hi:
            continue
        bound = lo if v < lo else hi
        if abs(v - bound) <= 0.1 * max(abs(lo), abs(hi)):
            line.value = toml_float(bound)
            line.comment = f"JSBSim gives {v:g}, held at the plant's limit {bound:g}: " + line.comment
            warnings.append(f"[aero] {line.key}: JSBSim gives {v:g}, outside the plant's {lo:g}..{hi:g}; held at {bound:g}")
        else:
            refuse(f"[aero] {line.key} = {v:g} ({line.comment}) is outside the plant's {lo:g}..{hi:g}")
