"""Shared helpers of the Python tests: the repository root, a built workspace, and launching
runs with ``scripts/launch.sh`` so that the Python pilot's ``python3`` is this interpreter's."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import uuid
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest

ROOT = Path(__file__).resolve().parents[2]
"""The repository root."""
TARGET = Path(os.environ.get("CARGO_TARGET_DIR") or ROOT / "target").resolve()
"""The Cargo target directory: ``CARGO_TARGET_DIR`` (relative to the working directory, as cargo
takes it), else the workspace's ``target/``."""
PY_PILOT = ROOT / "examples" / "python" / "centerline_pilot.py"
"""The example Python pilot."""


@pytest.fixture(scope="session")
def built() -> None:
    """Builds the workspace binaries once (quick when up to date); launches then skip it.

    With ``ROLLOUT_NO_BUILD`` set (``scripts/test.sh`` sets it: its ``cargo test`` has just built
    every binary, and checked that a ``cargo build --bins`` after it compiles nothing) nothing is
    built; a missing binary is then an error naming it."""
    if os.environ.get("ROLLOUT_NO_BUILD"):
        for name in ("rollout", "rollout-plant", "pilot", "gust"):
            if not (TARGET / "release" / name).is_file():
                pytest.fail(f"ROLLOUT_NO_BUILD is set but {TARGET / 'release' / name} is not built")
        return
    subprocess.run(["cargo", "build", "--release", "--quiet", "--bins", "--target-dir", str(TARGET)],
                   cwd=ROOT, check=True)


def run_id(tag: str) -> str:
    """A fresh run id for one launch."""
    return f"py{tag}{uuid.uuid4().hex[:8]}"


def launch_env() -> dict[str, str]:
    """The environment of a launch: no build, this interpreter's bin dir first on PATH (so the
    pilot's ``#!/usr/bin/env python3`` finds the installed rollout_pilot)."""
    env = dict(os.environ)
    env["ROLLOUT_NO_BUILD"] = "1"
    env["CARGO_TARGET_DIR"] = str(TARGET)
    env["PATH"] = f"{Path(sys.executable).parent}{os.pathsep}{env.get('PATH', '')}"
    return env


_LAUNCHED: list[subprocess.Popen[str]] = []
"""The launches of the running test, stopped when it ends (:func:`stop_launches`)."""


def launch(scenario: str, out: Path, rid: str, *args: str, **kw: Any) -> subprocess.Popen[str]:
    """Starts ``scripts/launch.sh configs/scenarios/<scenario>.toml`` writing to ``out``, in a
    process group of its own (with the processes it starts), stopped when the test ends."""
    cmd = [str(ROOT / "scripts" / "launch.sh"), str(ROOT / "configs" / "scenarios" / f"{scenario}.toml"),
           "--run-id", rid, "--out", str(out), *args]
    p = subprocess.Popen(cmd, cwd=ROOT, env=launch_env(), stdout=subprocess.PIPE,
                         stderr=subprocess.STDOUT, text=True, start_new_session=True, **kw)
    _LAUNCHED.append(p)
    return p


def stop(p: subprocess.Popen[str], grace_s: float = 10.0) -> None:
    """Ends a launch and every process of its group: SIGTERM (the launcher stops its processes
    on it), then SIGKILL to whatever is left after ``grace_s``."""
    if p.poll() is None:
        try:
            os.killpg(p.pid, signal.SIGTERM)
        except ProcessLookupError:
            pass
        try:
            p.communicate(timeout=grace_s)
        except subprocess.TimeoutExpired:
            pass
    try:
        os.killpg(p.pid, signal.SIGKILL)
    except ProcessLookupError:
        pass
    if p.poll() is None:
        p.communicate(timeout=grace_s)


@pytest.fixture(autouse=True)
def stop_launches() -> Iterator[None]:
    """Stops every launch a test started, whether it passed, failed or timed out."""
    yield
    while _LAUNCHED:
        stop(_LAUNCHED.pop())


def finish(p: subprocess.Popen[str], timeout_s: float) -> str:
    """Waits at most ``timeout_s`` for a launch and returns its output; fails the test on a
    non-zero exit, and stops the launch (its whole group) if it did not end in time."""
    try:
        out, _ = p.communicate(timeout=timeout_s)
    except subprocess.TimeoutExpired:
        stop(p)
        raise
    assert p.returncode == 0, f"launch exited {p.returncode}:\n{out[-4000:]}"
    return out


def read_json(path: Path) -> Any:
    """The JSON document at ``path``."""
    return json.loads(path.read_text())
