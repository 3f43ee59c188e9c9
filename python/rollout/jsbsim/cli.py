"""The console script ``rollout-jsbsim``: ``import`` (:mod:`.importer`), ``survey``
(:mod:`.survey`) and ``validate`` (:mod:`.validate`). The only module of the package that
imports the survey and the validation, which themselves import the importer.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from . import validate
from .common import ImportRefused
from .importer import import_aircraft
from .survey import survey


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
    imp.add_argument("--no-systems", action="store_true",
                     help="leave out the [[engines]] and [spoilers] tables (measured in JSBSim otherwise)")
    imp.add_argument("--landing", action="store_true",
                     help="the landing configuration: full flaps, lift/drag/moment fitted over alpha 0..10 deg")
    sur = sub.add_parser("survey", help="import every aircraft JSBSim ships and tabulate what rollout says of each")
    sur.add_argument("names", metavar="NAME", nargs="*", help="aircraft to survey (default: all the jsbsim package ships)")
    sur.add_argument("--out", required=True, type=Path, help="directory for the imported files, survey.json and survey.md")
    sur.add_argument("--speed-kt", type=float, default=40.0, help="import and linear-model speed (default 40)")
    sur.add_argument("--timeout-s", type=float, default=120.0, help="limit of one import or validation (default 120)")
    sur.add_argument("--validate", action="store_true",
                     help="also fly each imported aircraft against JSBSim (a rudder step, a half brake, a 10 kt crosswind) "
                          "and tabulate each target met or missed")
    sur.add_argument("--jobs", type=int, default=1, help="aircraft surveyed at a time, each in processes of its own (default 1)")
    validate.add_parser(sub)
    a = ap.parse_args(argv)
    try:
        import jsbsim  # noqa: F401
    except ImportError:
        print("rollout-jsbsim: the jsbsim package is not installed (pip install 'rollout[jsbsim]')", file=sys.stderr)
        return 2
    if a.command == "survey":
        if not (a.speed_kt > 0 and a.timeout_s > 0 and a.jobs > 0):
            print("rollout-jsbsim: survey: --speed-kt, --timeout-s and --jobs must be positive", file=sys.stderr)
            return 2
        survey(a.out, a.names, a.speed_kt, a.timeout_s, a.validate, a.jobs)
        return 0
    if a.command == "validate":
        return validate.run(a)
    try:
        text, warnings = import_aircraft(a.aircraft, a.speed_kt, a.tire_model, not a.no_systems, a.landing)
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
