"""``rollout-jsbsim validate 737 --maneuver landing|landing-one-reverser`` (issue 33, item 7).

* JSBSim's side, flown by the mirrored pilot: one reverser alone yaws the aircraft toward the
  side whose reverser works (its thrust's arm about the c.g.), so the offset orders as
  left-failed > both > right-failed; with one reverser the run to the end speed takes longer.
* The whole validation (rollout's side needs the pilot's ``[landing]`` table and the levers on
  the pilot's command): metrics.json has every figure of docs/validation.md's rows, both
  simulators reach the end speed, and the one-reverser sign holds in rollout too."""

from __future__ import annotations

import json
import subprocess
import sys
import tomllib
from pathlib import Path
from typing import Any

import pytest

jsbsim = pytest.importorskip("jsbsim")

import rollout  # noqa: E402
from rollout.jsbsim import landing, validate  # noqa: E402
from rollout.jsbsim.fdm import Fdm, resolve, settle_on_gear, stdout_to_stderr  # noqa: E402

ROOT = Path(__file__).resolve().parents[2]
TOOL = Path(sys.executable).parent / "rollout-jsbsim"
AIRCRAFT = ROOT / "configs" / "aircraft" / "jsbsim_737_landing.toml"


def fly(tmp: Path, failed: str | None) -> list[dict[str, float]]:
    """JSBSim's landing at 130 kt in 10 kt of crosswind, the validation's defaults."""
    ac = tomllib.loads(AIRCRAFT.read_text())
    root, _, model = resolve("737")
    with stdout_to_stderr():
        f = Fdm(root, model, landing.DT_S)
        f["ic/h-agl-ft"] = 20.0
        f["ic/vc-kts"] = 0.0
        f.run_ic()
        rest = settle_on_gear(f)
        units = validate._match_units(f, ac["gear"])
        f["fcs/flap-cmd-norm"] = 1.0
        while f["fcs/flap-pos-norm"] < 1.0 - 1e-9:
            f.run_ic()
    cfg = landing.load_pilot(landing.pilot_file(ROOT, tmp, 0.3, rest.theta_deg))
    st = landing.Setup(130.0, 10.0, 3.0, -5.0, 4.0, 0.3, 40.0, 60.0, failed)
    with stdout_to_stderr():
        return landing.fly_jsbsim(f, rest, ac, [(u.jsb_index, u.rollout_index) for u in units], st, cfg)


def test_one_reverser_yaws_jsbsim_toward_the_working_side(tmp_path: Path) -> None:
    runs = {k: fly(tmp_path, k) for k in (None, "left", "right")}
    peak = {k: max((r["lateral_offset_ft"] for r in v), key=abs) for k, v in runs.items()}
    # The right reverser alone (left failed) retards the right side: nose right, offset to +y.
    assert peak["left"] > peak[None] > peak["right"], peak
    for k, v in runs.items():
        assert v[-1]["ground_speed_fps"] < 40.0 * landing.KT_TO_FPS, k
        # Spoilers out from the mains' contact, both engines at idle until the nose is down.
        assert v[-1]["spoiler"] == pytest.approx(1.0)
    # Half the reverse: a longer run to the end speed.
    assert runs["left"][-1]["time_s"] > runs[None][-1]["time_s"]
    assert runs["right"][-1]["time_s"] > runs[None][-1]["time_s"]
    # The failed engine's thrust stays forward (idle) while the other reverses.
    assert min(r["thrust_left_lbf"] for r in runs["left"]) > 0.0
    assert min(r["thrust_right_lbf"] for r in runs["left"]) < -5000.0


def _rollout_lands() -> bool:
    """Whether this build's pilot takes a ``[landing]`` table (pilot_model, issue 33 item 4): the
    validation's own scenario and pilot file loaded (the loader names the key it refuses)."""
    import tempfile
    with tempfile.TemporaryDirectory() as d:
        tmp = Path(d)
        pilot = landing.pilot_file(ROOT, tmp, 0.3, 0.45)
        st = landing.Setup(130.0, 10.0, 3.0, -5.0, 4.0, 0.3, 40.0, 60.0, None)
        sc = tmp / "scenario.toml"
        sc.write_text(landing.scenario_text("737", "landing", AIRCRAFT, pilot, st))
        try:
            rollout._rollout.load_scenario(sc, [])
        except rollout.RolloutError as e:
            if "key `landing`: unknown key" in str(e):
                return False
            raise
    return True


@pytest.mark.skipif(not _rollout_lands(), reason="the pilot's [landing] table is not in this build yet")
@pytest.mark.parametrize("maneuver,failed", [("landing", None), ("landing-one-reverser", "left")])
def test_the_landing_metrics_file_has_every_row_and_both_reach_the_end_speed(
        tmp_path: Path, maneuver: str, failed: str | None) -> None:
    out = tmp_path / maneuver
    cmd = [str(TOOL), "validate", "737", "--maneuver", maneuver, "--speed-kt", "130", "--size", "10",
           "--aircraft", str(AIRCRAFT), "--out", str(out)]
    if failed:
        cmd += ["--failed-reverser", failed]
    p = subprocess.run(cmd, capture_output=True, text=True, timeout=600)
    assert p.returncode == 0, p.stderr
    m: dict[str, Any] = json.loads((out / "metrics.json").read_text())
    for who in ("jsbsim", "rollout"):
        assert m[who]["reached_end_speed"], who
        assert m[who]["mean_deceleration_fps2"] > 0.0
    d = m["difference_rel_to_jsbsim"]
    for k in ("mean_deceleration", "peak_heading", "peak_lateral_offset"):
        assert d[k] is not None
    assert set(m["targets"]) == {"deceleration_within_5pct", "heading_within_10pct_of_jsbsim_peak",
                                 "lateral_offset_within_10pct_of_jsbsim_peak"}
    for f in ("compare.csv", "compare.svg", "compare.png", "scenario.toml", "pilot_landing.toml"):
        assert (out / f).is_file(), f
    # docs/validation.md's rows: the deceleration within 5 % and the peak offset within 10 % of
    # JSBSim's in both cases (the one-reverser peak heading misses, and is not asked here).
    assert m["targets"]["deceleration_within_5pct"], d
    assert m["targets"]["lateral_offset_within_10pct_of_jsbsim_peak"], d
    if failed == "left":
        # The right reverser alone pulls rollout's aircraft right as it does JSBSim's.
        assert m["rollout"]["peak_lateral_offset_ft"] > 0.0 and m["jsbsim"]["peak_lateral_offset_ft"] > 0.0


def test_a_failed_reverser_needs_the_one_reverser_maneuver(tmp_path: Path) -> None:
    p = subprocess.run([str(TOOL), "validate", "737", "--maneuver", "landing", "--speed-kt", "130", "--size", "10",
                        "--aircraft", str(AIRCRAFT), "--failed-reverser", "left", "--out", str(tmp_path)],
                       capture_output=True, text=True, timeout=120)
    assert p.returncode == 2 and "--failed-reverser" in p.stderr
    p = subprocess.run([str(TOOL), "validate", "737", "--maneuver", "landing", "--speed-kt", "130", "--size", "10",
                        "--aircraft", str(AIRCRAFT), "--sink-fps", "25", "--out", str(tmp_path)],
                       capture_output=True, text=True, timeout=120)
    assert p.returncode == 2 and "--sink-fps 25" in p.stderr and "[0, 20]" in p.stderr
