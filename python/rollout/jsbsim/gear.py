"""The [[gear]] tables: each kept contact's role from the geometry (:func:`roles`), its pedal
steering probed in JSBSim (:func:`steering`), its keys in FGLGear's law or the paper's
(:func:`paper_gear`), checked against the plant's ranges (:func:`check_gear`)."""

from __future__ import annotations

import math

from .common import KT_TO_FPS, refuse
from .fcs import trace_fdm, trace_steering
from .fdm import Fdm, Rest
from .render import Line, toml_float, toml_string
from .xml import Contact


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


PACEJKA_B_PER_DEG = 0.06
"""FGLGear's Pacejka stiffness factor B, per degree of slip (FGLGear.cpp, "Set Pacejka terms")."""
PACEJKA_C = 2.8
"""FGLGear's Pacejka shape factor C."""


def paper_gear(c: Contact, kind: str, yn_ft: float) -> list[Line]:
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
        out.append(Line("mu", toml_float(c.dynamic_friction), c.friction_src["dynamic_friction"] + ": the skid's sliding friction"))
    else:
        slope = c.static_friction * PACEJKA_C * PACEJKA_B_PER_DEG * 180.0 / math.pi
        out.append(Line("y_alpha_per_rad", toml_float(slope), f"FGLGear's magic formula slope at zero slip: "
                        f"{c.static_friction:g} (<static_friction>, its peak D) x C {PACEJKA_C:g} x B {PACEJKA_B_PER_DEG:g}/deg"))
        out.append(Line("alpha_max_deg", toml_float(1.0 / (PACEJKA_C * PACEJKA_B_PER_DEG)),
                        "1/(C B): where that slope reaches the formula's peak D"))
        out.append(Line("mu", toml_float(c.rolling_friction), c.friction_src["rolling_friction"]))
    out.append(Line("n_alpha_ft_per_rad", "0.0", "JSBSim's tire has no aligning moment"))
    out.append(Line("y_gamma_per_rad", "0.0", "JSBSim's tire has no camber thrust"))
    out.append(Line("strut_damping_lbf_s_per_ft", toml_float(c.damping.value),
                    c.damping.source + (f"; rebound {c.rebound.value:g} not carried (one damping in the paper's strut)"
                                        if (c.rebound.value, c.rebound.square) != (c.damping.value, c.damping.square) else "")))
    if c.brake_group != "none" and kind != "skid":
        side = "left" if yn_ft < 0.0 else ("right" if yn_ft > 0.0 else "center")
        if c.brake_group != side:
            refuse(f"{where}: <brake_group> {c.brake_group.upper()} on a wheel {abs(yn_ft):.3g} ft "
                   f"{'left of' if yn_ft < 0 else 'right of' if yn_ft > 0 else 'on'} the centerline; the paper's "
                   "law brakes a wheel by its side")
        out.append(Line("brake_mu_max", toml_float(c.static_friction - c.rolling_friction),
                        f"FGLGear's brake law: <static_friction> - <rolling_friction> at full brake ({c.brake_src})"))
        out.append(Line("anti_skid", "true", "FGLGear's brake law assumes an anti-skid (FGLGear.cpp's comment on it)"))
    return out


FRICTION_MAX = 10.0
"""The largest friction coefficient a unit takes (the plant's jsbsim-law range; JSBSim has none:
the Camel's tail skid, a BOGEY, has <static_friction> 5)."""


def check_gear(c: Contact, kind: str) -> None:
    """The schema's ranges on a unit; refused (naming the element) outside them. The frictions
    need no order: FGLGear reads <dynamic_friction> only for a STRUCTURE point that slides (a
    BOGEY's friction is the magic formula on <static_friction> and the brake law on
    <rolling_friction> and <static_friction>, FGLGear::ComputeJacobian), and the plant's law
    does the same (plant/src/contact/mod.rs), so the A320's and wrightFlyer1903's BOGEYs with
    dynamic above static import as JSBSim has them."""
    where = f"contact {c.name!r} (gear/unit[{c.index}])"
    for k, v in (("static_friction", c.static_friction), ("dynamic_friction", c.dynamic_friction),
                 ("rolling_friction", c.rolling_friction)):
        if not 0.0 <= v <= FRICTION_MAX:
            refuse(f"{where}: <{k}> {v:g} outside 0..{FRICTION_MAX:g}")
    if not 1e-3 <= c.spring <= 1e9:
        refuse(f"{where}: spring {c.spring:g} lbf/ft ({c.spring_src}) outside 1e-3..1e9")
    for law in (c.damping, c.rebound):
        if not 0.0 <= law.value <= 1e9:
            refuse(f"{where}: damping {law.value:g} ({law.source}) outside 0..1e9")
    if kind == "steerable" and not 0.0 < abs(c.max_steer_deg) < 360.0:
        refuse(f"{where}: <max_steer> {c.max_steer_deg:g} outside 0 < |x| < 360")


def steering(f: Fdm, kept: list[Contact], rest: Rest) -> dict[int, tuple[float, str]]:
    """The pedal interconnect of each steerable BOGEY, probed in JSBSim: the rudder command the
    aerodynamics' rudder traces to (:mod:`.fcs`) stepped to +/-0.5 (the tiller, fcs/steer-cmd-norm,
    at 0) at a 30 kt roll, each wheel's fcs/steer-pos-deg[i] (what FGLGear turns it by) read
    against the plant's rudder angle (:meth:`rollout.jsbsim.fcs.Channel.angle_rad`). The plant's
    interconnect: wheel = tiller - k rudder (positive rudder is trailing edge left, JSBSim's
    convention too, positive wheel right)."""
    out: dict[int, tuple[float, str]] = {}
    steerable = [c for c in kept if c.bogey and not c.castered and c.max_steer_deg != 0.0]
    if not steerable:
        return out
    controls = trace_fdm(f)
    rudder = controls.get("rudder")
    pedal = rudder.command if rudder is not None else "fcs/rudder-cmd-norm"
    wheels = {s.unit: s for s in trace_steering(controls.graph, [c.index for c in steerable])}
    f["ic/h-agl-ft"] = rest.h_agl_ft
    f["ic/theta-deg"] = rest.theta_deg
    f["ic/u-fps"], f["ic/v-fps"], f["ic/w-fps"] = 30.0 * KT_TO_FPS, 0.0, 0.0
    f["ic/p-rad_sec"] = f["ic/q-rad_sec"] = f["ic/r-rad_sec"] = 0.0

    def at(pedal_cmd: float, tiller: float) -> tuple[float, dict[int, float]]:
        f[pedal] = pedal_cmd
        f["fcs/steer-cmd-norm"] = tiller
        f.run_ic()
        for _ in range(60):
            f.run()
        return (math.degrees(rudder.angle_rad(f)) if rudder is not None else 0.0,
                {c.index: f[f"fcs/steer-pos-deg[{c.index}]"] for c in steerable})

    rp, sp = at(0.5, 0.0)
    rm, sm = at(-0.5, 0.0)
    _, st = at(0.0, 0.5)
    at(0.0, 0.0)
    angle = rudder.definition() if rudder is not None else controls.absence("rudder")
    for c in steerable:
        dr = rp - rm
        ds = sp[c.index] - sm[c.index]
        tiller = st[c.index]
        w = wheels[c.index]
        tnote = (f"fcs/steer-cmd-norm 0.5 gives fcs/steer-pos-deg[{c.index}] {tiller:.3g} (JSBSim's tiller: "
                 f"{w.writer})" if abs(tiller) > 1e-6 else
                 f"fcs/steer-cmd-norm 0.5 leaves fcs/steer-pos-deg[{c.index}] at 0: the aircraft's FCS/systems "
                 f"overwrite it ({w.writer})")
        if abs(ds) < 1e-6:
            out[c.index] = (0.0, f"JSBSim probe: {pedal} +/-0.5 (rudder {rp:.3g}/{rm:.3g} deg) leaves "
                                 f"fcs/steer-pos-deg[{c.index}] unmoved: the pedals do not steer; {tnote}")
            continue
        if abs(dr) < 1e-9:
            refuse(f"contact {c.name!r}: {pedal} +/-0.5 turns fcs/steer-pos-deg[{c.index}] by {ds:.3g} deg "
                   f"but leaves the rudder ({angle}) unmoved: the plant steers a wheel by the rudder's angle")
        k = -ds / dr
        if not 0.0 <= k <= 10.0:
            refuse(f"contact {c.name!r}: JSBSim's pedal-to-wheel ratio {k:g} (wheel right per deg of "
                   "trailing-edge-left rudder) is outside the plant's 0..10 (a tail wheel steered opposite the pedals?)")
        out[c.index] = (k, f"JSBSim probe: -d fcs/steer-pos-deg[{c.index}] / d rudder over {pedal} "
                           f"+/-0.5, the rudder's angle {angle}; {tnote}")
    return out


def gear_lines(c: Contact, role: str, wow: bool, cg: tuple[float, float, float],
               steer: dict[int, tuple[float, str]], tire_model: str) -> list[Line]:
    """One kept contact's [[gear]] keys: name, role (``role``; JSBSim's WOW at rest ``wow``),
    kind, position from the c.g. ``cg`` (structural, in), strut, the tire law's keys
    (``tire_model`` "jsbsim" or "paper") and, for a steerable wheel, its limit and its pedal
    steering (``steer``, :func:`steering`); checked by :func:`check_gear`."""
    g: list[Line] = []
    g.append(Line("name", toml_string(c.name), f"<contact name>, gear/unit[{c.index}]"))
    g.append(Line("role", toml_string(role), f"inferred from the geometry (header); JSBSim WOW at rest: {wow}"))
    if not c.bogey:
        kind, kc = "skid", "type=\"STRUCTURE\""
    elif c.castered:
        kind, kc = "castering", f"type=\"BOGEY\", {c.steer_src}: FGLGear casters it"
    elif c.max_steer_deg == 0.0:
        kind, kc = "fixed", f"type=\"BOGEY\", {c.steer_src}"
    else:
        kind, kc = "steerable", f"type=\"BOGEY\", {c.steer_src}"
    g.append(Line("kind", toml_string(kind), kc))
    loc = f"<location> {c.xyz_in[0]:g}, {c.xyz_in[1]:g}, {c.xyz_in[2]:g} in, less inertia/cg-*-in"
    yn_ft = (c.xyz_in[1] - cg[1]) / 12.0
    g.append(Line("xn_ft", toml_float(-(c.xyz_in[0] - cg[0]) / 12.0), loc + " (x aft -> ahead of the c.g.)"))
    g.append(Line("yn_ft", toml_float(yn_ft), "<location> y, right of the c.g."))
    g.append(Line("zn_ft", toml_float(-(c.xyz_in[2] - cg[2]) / 12.0), "<location> z (up -> below the c.g.)"))
    g.append(Line("strut_stiffness_lbf_per_ft", toml_float(c.spring), c.spring_src))
    if tire_model == "paper":
        g.extend(paper_gear(c, kind, yn_ft))
    else:
        for law, stem in ((c.damping, "strut_damping"), (c.rebound, "strut_rebound_damping")):
            key = f"{stem}_lbf_s2_per_ft2" if law.square else f"{stem}_lbf_s_per_ft"
            g.append(Line(key, toml_float(law.value), law.source))
        g.append(Line("static_friction", toml_float(c.static_friction), c.friction_src["static_friction"]))
        g.append(Line("dynamic_friction", toml_float(c.dynamic_friction), c.friction_src["dynamic_friction"]))
        g.append(Line("rolling_friction", toml_float(c.rolling_friction), c.friction_src["rolling_friction"]))
        g.append(Line("brake_group", toml_string(c.brake_group), c.brake_src))
    if kind == "steerable":
        g.append(Line("steer_max_deg", toml_float(abs(c.max_steer_deg)), c.steer_src + (
            " (negative in JSBSim: fcs/steer-cmd-norm turns this wheel the other way)" if c.max_steer_deg < 0 else "")))
        k, how = steer[c.index]
        g.append(Line("steer_deg_per_rudder_deg", toml_float(k), how))
    check_gear(c, kind)
    return g
