"""The command line every peer process gets from the launcher, parsed as the Rust peers parse
it (``ipc/src/programs/mod.rs``, ``RunArgs`` and ``PeerArgs``)."""

from __future__ import annotations

import argparse
from dataclasses import dataclass
from pathlib import Path
from typing import Optional, Sequence

MODES: tuple[str, ...] = ("realtime", "lockstep")
"""``--mode`` values."""
RT_MODES: tuple[str, ...] = ("off", "try", "require")
"""``--rt`` values."""
DEFAULT_MODE: str = "realtime"
"""``--mode`` when not given (as the Rust peers)."""
DEFAULT_TIMEOUT_MS: int = 2000
"""``--timeout-ms`` when not given (as the Rust peers)."""


@dataclass(frozen=True)
class PeerArgs:
    """A peer's arguments."""

    scenario: Path
    """Scenario file."""
    run_id: str
    """Run id: the iceoryx2 namespace of the run."""
    mode: str
    """``realtime`` or ``lockstep``."""
    set: list[str]
    """Scenario overrides, ``KEY=VALUE`` (``pilot.KEY``, ``aircraft.KEY`` or a scenario key)."""
    rt: Optional[str]
    """``off``, ``try`` or ``require``; ``None``: the scenario's ``[realtime] mode`` decides."""
    out: Optional[Path]
    """Directory for ``timing_<role>.json``; ``None``: not written."""
    timeout_ms: int
    """Plant silence longer than this is a fault, ms."""


def parser(prog: str) -> argparse.ArgumentParser:
    """The argument parser of a peer named ``prog``."""
    p = argparse.ArgumentParser(prog=prog, allow_abbrev=False,
                                description="A rollout peer process (started by scripts/launch.sh).")
    p.add_argument("--scenario", type=Path, required=True, help="scenario file")
    p.add_argument("--run-id", required=True, help="run id: the iceoryx2 namespace of the run")
    p.add_argument("--mode", choices=MODES, default=DEFAULT_MODE,
                   help="realtime (the plant at a fixed rate) or lockstep (it waits for every answer); default realtime")
    p.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                   help="scenario overrides, as for `rollout simulate` (repeatable)")
    p.add_argument("--rt", choices=RT_MODES, default=None,
                   help="real-time setup from the scenario's [realtime] table; default: its mode")
    p.add_argument("--out", type=Path, default=None, help="directory for timing_<role>.json")
    p.add_argument("--timeout-ms", type=int, default=DEFAULT_TIMEOUT_MS,
                   help="plant silence longer than this is a fault, ms (default 2000)")
    return p


def parse_args(prog: str, argv: Optional[Sequence[str]] = None) -> PeerArgs:
    """Parses ``argv`` (default: ``sys.argv[1:]``); exits with code 2 and a usage line on error."""
    p = parser(prog)
    a = p.parse_args(argv)
    if a.timeout_ms <= 0:
        p.error(f"--timeout-ms must be positive, got {a.timeout_ms}")
    for s in a.set:
        if "=" not in s or not s.split("=", 1)[0].strip():
            p.error(f"--set {s!r}: expected KEY=VALUE")
    return PeerArgs(scenario=a.scenario, run_id=a.run_id, mode=a.mode, set=list(a.set),
                    rt=a.rt, out=a.out, timeout_ms=a.timeout_ms)
