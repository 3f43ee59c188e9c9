"""``rollout-jsbsim survey``: every aircraft JSBSim ships, imported, and what rollout says of it.

    rollout-jsbsim survey --out DIR [--speed-kt 40] [--timeout-s 120] [--validate] [NAME ...]

For each aircraft of the ``jsbsim`` package's own aircraft folder (or the NAMEs given), the
importer runs in a process of its own (``rollout-jsbsim import``, so a model that crashes JSBSim
or hangs costs only its row), writing ``DIR/NAME.toml``. An imported file is then loaded by the
Rust loader through the linear model (``rollout.roots`` at the import speed, balanced loads,
paper Eq. 10): its gear layout and whether its rollout is directionally stable. Writes
``DIR/survey.json`` (one record per aircraft) and ``DIR/survey.md`` (the table), and prints the
table. A row says why an aircraft did not import, in the importer's words.
"""

from __future__ import annotations

import json
import subprocess
import sys
import tomllib
from pathlib import Path
from typing import Any

from .common import KT_TO_FPS

VALIDATE_SPEED_KT = 30.0
"""The speed of the survey's validation maneuvers: a ground roll every aircraft makes on its
gear (a tail-dragger still three-point, a jet well below rotation)."""
MANEUVERS = (("rudder-step", 10.0), ("brake", 0.5))
"""The survey's validation maneuvers and their sizes (deg of rudder, brake fraction)."""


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
    """The gear of an imported file: counts by role and kind, and the wheel that is not a main."""
    gear = tomllib.loads(text).get("gear", [])
    roles = [g["role"] for g in gear]
    kinds = {g["name"]: g["kind"] for g in gear}
    mains = [g for g in gear if g["role"] == "main"]
    aux = "nose" if "nose" in roles else ("tail" if "tail" in roles else "none")
    return {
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
    """Flies an imported aircraft's survey maneuvers against JSBSim; adds their metrics (or why
    a maneuver could not be flown) to its record."""
    name = rec["aircraft"]
    for maneuver, size in MANEUVERS:
        dest = out / "validate" / f"{name}_{maneuver}"
        cmd = [sys.executable, "-m", "rollout.jsbsim", "validate", name, "--maneuver", maneuver,
               "--speed-kt", f"{VALIDATE_SPEED_KT:g}", "--size", f"{size:g}", "--aircraft",
               str(out / rec["file"]), "--out", str(dest)]
        p, why = _child(cmd, timeout_s, f"the {maneuver}")
        if p is None:
            rec[maneuver] = {"error": why}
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
        }


def _pct(x: float | None) -> str:
    return "n/a" if x is None else f"{100.0 * x:.1f} %"


def validate_table(records: list[dict[str, Any]]) -> str:
    """The Markdown table of a survey's validation."""
    rows = [f"| aircraft | static loads, largest unit difference | brake 0.5 at {VALIDATE_SPEED_KT:g} kt: "
            "deceleration | rudder 10 deg: heading (JSBSim's peak) | rudder 10 deg: lateral offset (JSBSim's peak) |",
            "|---|---|---|---|---|"]
    for r in records:
        if not r["imported"]:
            continue
        rs, br = r.get("rudder-step", {}), r.get("brake", {})
        if "error" in rs and "error" in br:
            rows.append(f"| {r['aircraft']} | not flown: {rs['error']} | | | |")
            continue
        loads = rs.get("static_load_max_rel", br.get("static_load_max_rel"))
        dec = f"not flown: {br['error']}" if "error" in br else _pct(br.get("decel_rel"))
        if "error" in rs:
            hdg, lat = f"not flown: {rs['error']}", ""
        else:
            # As validate's targets: no relative figure of a peak below 0.05 deg or 0.05 ft.
            small_h, small_y = abs(rs["heading_peak_deg"]) < 0.05, abs(rs["lateral_peak_ft"]) < 0.05
            hdg = f"{'n/a' if small_h else _pct(rs['heading_rel'])} ({rs['heading_peak_deg']:.2f} deg)"
            lat = f"{'n/a' if small_y else _pct(rs['lateral_rel'])} ({rs['lateral_peak_ft']:.2f} ft)"
        rows.append(f"| {r['aircraft']} | {_pct(loads)} | {dec} | {hdg} | {lat} |")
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
           validate: bool = False) -> list[dict[str, Any]]:
    """Runs the survey into ``out``; returns the records (also written as survey.json and
    survey.md, and with ``validate`` survey-validate.md)."""
    out.mkdir(parents=True, exist_ok=True)
    records = []
    for name in names or shipped_aircraft():
        rec = survey_one(name, out, speed_kt, timeout_s)
        if validate and rec["imported"]:
            validate_one(rec, out, timeout_s)
        print(f"rollout-jsbsim survey: {name}: "
              + ("imported" if rec["imported"] else f"not imported: {rec['reason']}"), file=sys.stderr)
        records.append(rec)
    (out / "survey.json").write_text(json.dumps({"speed_kt": speed_kt, "aircraft": records}, indent=1) + "\n")
    md = table(records, speed_kt)
    (out / "survey.md").write_text(md)
    print(md, end="")
    if validate:
        vmd = validate_table(records)
        (out / "survey-validate.md").write_text(vmd)
        print("\n" + vmd, end="")
    return records
