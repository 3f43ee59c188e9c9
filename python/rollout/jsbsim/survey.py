"""``rollout-jsbsim survey``: every aircraft JSBSim ships, imported, and what rollout says of it.

    rollout-jsbsim survey --out DIR [--speed-kt 40] [--timeout-s 120] [--validate] [NAME ...]

For each aircraft of the ``jsbsim`` package's own aircraft folder (or the NAMEs given), the
importer runs in a process of its own (``rollout-jsbsim import``, so a model that crashes JSBSim
or hangs costs only its row), writing ``DIR/NAME.toml``. An imported file is then loaded by the
Rust loader through the linear model (``rollout.roots`` at the import speed, balanced loads,
paper Eq. 10): its gear layout and whether its rollout is directionally stable. Writes
``DIR/survey.json`` (one record per aircraft) and ``DIR/survey.md`` (the table), and prints the
table. A row says why an aircraft did not import, in the importer's words. ``--validate`` also
flies each imported aircraft against JSBSim (:data:`MANEUVERS`: a rudder step, a half brake, a
crosswind) and adds a second table with a row for every aircraft, each target of
docs/validation.md met or missed (:data:`TARGETS`).
"""

from __future__ import annotations

import json
import re
import subprocess
import sys
import tomllib
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path
from typing import Any

from .common import KT_TO_FPS

VALIDATE_SPEED_KT = 30.0
"""The speed of the survey's validation maneuvers: a ground roll every aircraft makes on its
gear (a tail-dragger still three-point, a jet well below rotation)."""
MANEUVERS = (("rudder-step", 10.0), ("brake", 0.5), ("crosswind", 10.0))
"""The survey's validation maneuvers and their sizes (deg of rudder, brake fraction, kt of
crosswind from the left: 10 kt across the 30 kt roll)."""
SLOWER_KT = (20.0, 15.0, 10.0)
"""The speeds tried in turn for an aircraft that cannot roll on its wheels at :data:`VALIDATE_SPEED_KT`
(:data:`OFF_ITS_WHEELS`), every maneuver of it at the first that can."""
OFF_ITS_WHEELS = ("lift exceeds weight", "no pitch attitude balances")
"""The refusals of rollout's initial state that say the aircraft is not on its wheels at that speed:
airborne, or balanced on no attitude with its tail on the ground."""
RUDDER_SHARE = 0.8
"""The rudder step on an aircraft whose rudder travels less than :data:`MANEUVERS`' 10 deg: this
share of its travel (``[controls] rudder_max_deg``), so the FCS's clip does not shape it."""

TARGETS = {
    "rudder-step": ("static_gear_loads_within_1pct", "heading_within_5pct_of_jsbsim_peak",
                    "lateral_offset_within_5pct_of_jsbsim_peak"),
    "brake": ("deceleration_within_3pct",),
    "crosswind": ("deceleration_within_3pct", "heading_within_5pct_of_jsbsim_peak",
                  "lateral_offset_within_5pct_of_jsbsim_peak"),
}
"""The targets of docs/validation.md each maneuver is held to, as ``validate`` writes them in
metrics.json's ``targets`` (True met, False missed, None not applicable: a peak below 0.05 deg or
0.05 ft): the static loads once (the same rest in every maneuver), the deceleration where the
maneuver changes it (the brake, the crosswind's drag), the heading and offset where it turns the
aircraft (the rudder, the crosswind)."""


def shipped_aircraft() -> list[str]:
    """The aircraft of the jsbsim package: every ``aircraft/NAME/NAME.xml``, sorted."""
    import jsbsim
    root = Path(jsbsim.get_default_root_dir()) / "aircraft"
    return sorted(d.name for d in root.iterdir() if (d / f"{d.name}.xml").is_file())


def _reason(stderr: str) -> str:
    """The importer's own message (its last ``rollout-jsbsim:`` line that is not a warning), with
    the jsbsim package's folder written as ``JSBSIM/``, so the table does not depend on where
    the package is installed."""
    import jsbsim
    lines = [ln.removeprefix("rollout-jsbsim: ").strip() for ln in stderr.splitlines()
             if ln.startswith("rollout-jsbsim:") and "warning:" not in ln]
    tail = [ln.strip() for ln in stderr.splitlines() if ln.strip()]
    why = lines[-1] if lines else (tail[-1] if tail else "no message")
    return why.replace(str(Path(jsbsim.get_default_root_dir()).resolve()) + "/", "JSBSIM/")


def _child(cmd: list[str], timeout_s: float, what: str) -> tuple[subprocess.CompletedProcess[str] | None, str]:
    """Runs one ``rollout-jsbsim`` child: the finished process, or None and why it failed (its
    own message, a timeout, or the signal that ended it)."""
    try:
        p = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout_s)
    except subprocess.TimeoutExpired:
        return None, f"{what} took longer than {timeout_s:g} s"
    if p.returncode == 0:
        return p, ""
    why = _reason(p.stderr)
    if p.returncode < 0:
        why = f"JSBSim ended {what} by signal {-p.returncode}: {why}"
    return None, why


def _layout(text: str) -> dict[str, Any]:
    """The gear of an imported file (and its rudder's travel, for the survey's rudder step):
    counts by role and kind, and the wheel that is not a main:
    among the units that touch the runway at rest (the importer's role comment, JSBSim's WOW),
    so a nose-over point ahead of a tail-dragger's mains (the Camel's propeller tip) does not
    make it a tricycle."""
    doc = tomllib.loads(text)
    gear = doc.get("gear", [])
    wow = re.findall(r'^role = "\w+"\s+#.*JSBSim WOW at rest: (True|False)', text, flags=re.M)
    down = [w == "True" for w in wow] if len(wow) == len(gear) else [True] * len(gear)
    roles = [g["role"] for g, d in zip(gear, down) if d]
    kinds = {g["name"]: g["kind"] for g in gear}
    mains = [g for g in gear if g["role"] == "main"]
    aux = "nose" if "nose" in roles else ("tail" if "tail" in roles else "none")
    return {
        "rudder_max_deg": float(doc["controls"]["rudder_max_deg"]),
        "units": len(gear),
        "layout": {"nose": "tricycle", "tail": "tail wheel", "none": "no nose or tail wheel"}[aux],
        "main_kinds": sorted({g["kind"] for g in mains}),
        "kinds": kinds,
    }


def survey_one(name: str, out: Path, speed_kt: float, timeout_s: float) -> dict[str, Any]:
    """Imports one aircraft in a child process and, when it imports, loads it in the linear
    model; returns its record."""
    dest = out / f"{name}.toml"
    # --no-systems: the survey's maneuvers fly with JSBSim's engines off, so rollout's aircraft has none.
    cmd = [sys.executable, "-m", "rollout.jsbsim", "import", name, "--out", str(dest),
           "--speed-kt", f"{speed_kt:g}", "--no-systems"]
    rec: dict[str, Any] = {"aircraft": name}
    p, why = _child(cmd, timeout_s, "the import")
    if p is None:
        rec.update(imported=False, reason=why)
        return rec
    rec.update(imported=True, file=dest.name,
               warnings=[ln.split("warning: ", 1)[1] for ln in p.stderr.splitlines()
                         if ln.startswith("rollout-jsbsim: warning: ")])
    rec.update(_layout(dest.read_text()))
    import rollout
    try:
        model = rollout.roots(dest, speed_kt * KT_TO_FPS, load="balanced")
    except Exception as e:  # the loader's or the model's refusal, in its words
        rec.update(loads=False, load_error=str(e))
        return rec
    rec.update(loads=True, stable=bool(model["stable"]),
               roots=[[float(re), float(im)] for re, im in model["roots"]])
    return rec


def validate_one(rec: dict[str, Any], out: Path, timeout_s: float) -> None:
    """Flies an imported aircraft's survey maneuvers against JSBSim; adds their metrics and
    targets (or why a maneuver could not be flown) to its record, and ``targets``: each target of
    :data:`TARGETS` met (True), missed (False), not applicable (None) or not flown (its error)."""
    name = rec["aircraft"]
    targets: dict[str, Any] = {}
    speed_kt = VALIDATE_SPEED_KT
    rudder_max = rec["rudder_max_deg"]
    for maneuver, size in MANEUVERS:
        if maneuver == "rudder-step" and size > RUDDER_SHARE * rudder_max > 0.0:
            # A rudder that travels less than the step (the 787-8's 3.6 deg): the step is its share of the travel.
            size = round(RUDDER_SHARE * rudder_max, 2)
            rec["rudder_step_deg"] = size
        dest = out / "validate" / f"{name}_{maneuver}"
        while True:
            cmd = [sys.executable, "-m", "rollout.jsbsim", "validate", name, "--maneuver", maneuver,
                   "--speed-kt", f"{speed_kt:g}", "--size", f"{size:g}", "--aircraft",
                   str(out / rec["file"]), "--out", str(dest)]
            p, why = _child(cmd, timeout_s, f"the {maneuver}")
            slower = [v for v in SLOWER_KT if v < speed_kt]
            if p is not None or not slower or not any(k in why for k in OFF_ITS_WHEELS):
                break
            # Airborne at this speed (the Wright Flyer at 30 kt) or rolling tail up (the Dr.I): every
            # maneuver of this aircraft flies slower.
            speed_kt = slower[0]
            rec["validate_speed_kt"] = speed_kt
        if p is None:
            rec[maneuver] = {"error": why}
            for t in TARGETS[maneuver]:
                targets.setdefault(f"{maneuver}: {t}", f"not flown: {why}")
            continue
        m = json.loads((dest / "metrics.json").read_text())
        ch = m["channels"]
        rec[maneuver] = {
            "static_load_max_rel": max((abs(u["difference_rel_to_jsbsim"]) for u in m["static_gear_loads"]["units"]
                                        if u["difference_rel_to_jsbsim"] is not None), default=None),
            "decel_rel": m["deceleration"]["difference_rel_to_jsbsim"],
            "heading_rel": ch["heading_deg"]["peak_difference_rel_to_jsbsim_peak"],
            "lateral_rel": ch["lateral_offset_ft"]["peak_difference_rel_to_jsbsim_peak"],
            "heading_peak_deg": ch["heading_deg"]["jsbsim_peak"],
            "lateral_peak_ft": ch["lateral_offset_ft"]["jsbsim_peak"],
            "targets": {t: m["targets"][t] for t in TARGETS[maneuver]},
        }
        for t in TARGETS[maneuver]:
            targets[f"{maneuver}: {t}"] = m["targets"][t]
    rec["targets"] = targets
    flown = [v for v in targets.values() if isinstance(v, bool)]
    rec["targets_met"] = sum(flown)
    rec["targets_missed"] = len(flown) - sum(flown)


def _pct(x: float | None) -> str:
    return "n/a" if x is None else f"{100.0 * x:.1f} %"


def _mark(v: Any) -> str:
    """A target's cell mark: met, missed, n/a (not applicable) or not flown."""
    if v is True:
        return "met"
    if v is False:
        return "missed"
    return "n/a" if v is None else "not flown"


def _cell(r: dict[str, Any], maneuver: str, what: str) -> str:
    """One figure of a maneuver with its target's mark: ``what`` is ``decel``, ``heading`` or ``lateral``."""
    m = r.get(maneuver, {})
    if "error" in m:
        return f"not flown: {m['error']}"
    key = {"decel": "deceleration_within_3pct", "heading": "heading_within_5pct_of_jsbsim_peak",
           "lateral": "lateral_offset_within_5pct_of_jsbsim_peak"}[what]
    mark = _mark(m.get("targets", {}).get(key))
    if what == "decel":
        return f"{_pct(m.get('decel_rel'))} ({mark})"
    # As validate's targets: no relative figure of a peak below 0.05 deg or 0.05 ft.
    peak, unit = (m["heading_peak_deg"], "deg") if what == "heading" else (m["lateral_peak_ft"], "ft")
    rel = m["heading_rel"] if what == "heading" else m["lateral_rel"]
    return f"{'n/a' if abs(peak) < 0.05 else _pct(rel)} ({peak:.2f} {unit}; {mark})"


def validate_table(records: list[dict[str, Any]]) -> str:
    """The Markdown table of a survey's validation: a row for every aircraft, each figure with its
    target met or missed (static loads 1 %, deceleration 3 %, heading and offset 5 % of JSBSim's
    peak), an aircraft that did not import with its reason."""
    kt = f"{VALIDATE_SPEED_KT:g} kt"
    rows = [f"| aircraft | static loads, largest unit difference (1 %) | brake 0.5 at {kt}: deceleration (3 %) | "
            f"rudder 10 deg (*: 80 % of a shorter travel): heading, JSBSim's peak (5 %) | rudder: lateral offset (5 %) | "
            f"crosswind 10 kt: deceleration (3 %) | crosswind 10 kt: heading (5 %) | crosswind 10 kt: lateral offset (5 %) | "
            "targets met / missed |",
            "|---|---|---|---|---|---|---|---|---|"]
    for r in records:
        if not r["imported"]:
            rows.append(f"| {r['aircraft']} | not imported: {r['reason']} | | | | | | | |")
            continue
        if "targets" not in r:
            rows.append(f"| {r['aircraft']} | not flown | | | | | | | |")
            continue
        rs = r.get("rudder-step", {})
        loads = next((r[m].get("static_load_max_rel") for m, _ in MANEUVERS if "error" not in r.get(m, {"error": 1})), None)
        lmark = _mark(rs.get("targets", {}).get("static_gear_loads_within_1pct")) if "error" not in rs else "not flown"
        notes = ([f"rudder {r['rudder_step_deg']:g} deg*"] if "rudder_step_deg" in r else []) + \
            ([f"at {r['validate_speed_kt']:g} kt"] if "validate_speed_kt" in r else [])
        name = r["aircraft"] + (f" ({', '.join(notes)})" if notes else "")
        rows.append(f"| {name} | {_pct(loads)} ({lmark}) | {_cell(r, 'brake', 'decel')} | "
                    f"{_cell(r, 'rudder-step', 'heading')} | {_cell(r, 'rudder-step', 'lateral')} | "
                    f"{_cell(r, 'crosswind', 'decel')} | {_cell(r, 'crosswind', 'heading')} | "
                    f"{_cell(r, 'crosswind', 'lateral')} | {r['targets_met']} / {r['targets_missed']} |")
    flown = [r for r in records if "targets" in r]
    met = sum(r["targets_met"] for r in flown)
    missed = sum(r["targets_missed"] for r in flown)
    allmet = sum(1 for r in flown if r["targets_missed"] == 0 and r["targets_met"] > 0)
    rows.append("")
    rows.append(f"{len(flown)} aircraft flown; {met} targets met, {missed} missed; {allmet} of them meet every "
                "target that applies.")
    return "\n".join(rows) + "\n"


def table(records: list[dict[str, Any]], speed_kt: float) -> str:
    """The Markdown table of a survey."""
    rows = [f"| aircraft | imported | gear | main wheels | rollout at {speed_kt:g} kt (linear model, "
            "balanced loads) |", "|---|---|---|---|---|"]
    for r in records:
        if not r["imported"]:
            rows.append(f"| {r['aircraft']} | no: {r['reason']} | | | |")
            continue
        if not r.get("loads"):
            verdict = f"not loaded: {r.get('load_error', '')}"
        else:
            lead = max(r["roots"], key=lambda z: z[0])
            verdict = ("stable" if r["stable"] else "divergent") + f" (largest real part {lead[0]:.3g} /s)"
        rows.append(f"| {r['aircraft']} | yes ({r['units']} units) | {r['layout']} | "
                    f"{', '.join(r['main_kinds'])} | {verdict} |")
    n = sum(r["imported"] for r in records)
    rows.append("")
    rows.append(f"{n} of {len(records)} aircraft import.")
    return "\n".join(rows) + "\n"


def survey(out: Path, names: list[str], speed_kt: float, timeout_s: float,
           validate: bool = False, jobs: int = 1) -> list[dict[str, Any]]:
    """Runs the survey into ``out``; returns the records (also written as survey.json and
    survey.md, and with ``validate`` the validation table, in survey.md and survey-validate.md)."""
    out.mkdir(parents=True, exist_ok=True)

    def one(name: str) -> dict[str, Any]:
        rec = survey_one(name, out, speed_kt, timeout_s)
        if validate and rec["imported"]:
            validate_one(rec, out, timeout_s)
        print(f"rollout-jsbsim survey: {name}: "
              + ("imported" if rec["imported"] else f"not imported: {rec['reason']}"), file=sys.stderr)
        return rec

    # Each aircraft runs in child processes of its own: ``jobs`` of them at a time, the records in name order.
    with ThreadPoolExecutor(max_workers=max(1, jobs)) as pool:
        records = list(pool.map(one, names or shipped_aircraft()))
    (out / "survey.json").write_text(json.dumps({"speed_kt": speed_kt, "aircraft": records}, indent=1) + "\n")
    md = table(records, speed_kt)
    if validate:
        vmd = validate_table(records)
        (out / "survey-validate.md").write_text(vmd)
        md += f"\nAgainst JSBSim at {VALIDATE_SPEED_KT:g} kt (rollout-jsbsim validate; the targets of docs/validation.md):\n\n" + vmd
    (out / "survey.md").write_text(md)
    print(md, end="")
    return records
