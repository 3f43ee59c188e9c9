"""A scenario, its pilot file and its aircraft loaded by the Rust loader with ``--set``
overrides: ``rollout._rollout.load_scenario`` (``Scenario::load`` of ``runtime/src/scenario.rs``
and ``PilotConfig::load`` of ``pilot_model/src/config.rs``), so a ``--set`` key means in a
Python peer exactly what it means in the Rust ones, is checked against the same schemas, and
a bad file or override is refused with the Rust message (file, key, allowed range).

``pilot.KEY=VALUE`` goes to the pilot file, ``aircraft.KEY=VALUE`` to the aircraft file (after
the scenario's own ``aircraft_set``), anything else to the scenario.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from os import PathLike
from pathlib import Path
from typing import Any, Sequence, Union

from rollout import _rollout


class ConfigError(ValueError):
    """A file could not be read, or an override does not fit it (the Rust loader's message)."""


@dataclass(frozen=True)
class ControlLimits:
    """Symmetric control limits of the aircraft, rad (``plant::controls::ControlLimits``)."""

    rudder_max_rad: float
    aileron_max_rad: float
    elevator_max_rad: float
    nose_steer_max_rad: float
    """Tiller limit of the steerable wheel (0 when no wheel steers)."""


@dataclass(frozen=True)
class PilotContext:
    """What a pilot knows about the aircraft (``pilot_model::PilotContext::of``)."""

    main_xn_ft: float
    """Main-gear XN, ft (mean over the main wheels, positive ahead of the c.g.; 0 without one)."""
    limits: ControlLimits
    """The control limits."""
    split_brakes: bool
    """Whether braked wheels sit on both sides of the centerline."""


@dataclass(frozen=True)
class Scenario:
    """A scenario as the Rust loader reads it, with the files it names."""

    path: Path
    """The scenario file."""
    name: str
    """The scenario's name."""
    dt_s: float
    """Plant step, s."""
    duration_s: float
    """Run length, s."""
    pilot_path: Path
    """The pilot file (relative paths resolved against the scenario's directory)."""
    pilot: dict[str, Any]
    """The pilot file's table, ``pilot.`` overrides applied, checked by ``PilotConfig::load``."""
    aircraft_path: Path
    """The aircraft file."""
    context: PilotContext
    """The aircraft as the pilot sees it (the scenario's ``aircraft_set`` and ``aircraft.``
    overrides applied)."""
    processes: dict[str, Any]
    """The ``[processes]`` table (with its defaults)."""
    realtime: dict[str, Any]
    """The ``[realtime]`` table."""


def load_scenario(path: Union[str, PathLike[str]], overrides: Sequence[str]) -> Scenario:
    """Loads ``path`` and the files it names, with ``KEY=VALUE`` overrides, through the Rust
    loader; raises :class:`ConfigError` with its message."""
    try:
        d = json.loads(_rollout.load_scenario(Path(path), list(overrides)))
    except _rollout.RolloutError as e:
        raise ConfigError(str(e)) from e
    c = d["context"]
    return Scenario(
        path=Path(d["path"]),
        name=d["name"],
        dt_s=float(d["dt_s"]),
        duration_s=float(d["duration_s"]),
        pilot_path=Path(d["pilot_path"]),
        pilot=d["pilot"],
        aircraft_path=Path(d["aircraft_path"]),
        context=PilotContext(
            main_xn_ft=float(c["main_xn_ft"]),
            limits=ControlLimits(**{k: float(v) for k, v in c["limits"].items()}),
            split_brakes=bool(c["split_brakes"]),
        ),
        processes=d["processes"],
        realtime=d["realtime"],
    )


def value(table: dict[str, Any], key: str) -> Any:
    """``table[key]`` for a dotted ``key`` (``rudder.k_heading_rad_per_rad``); raises
    :class:`ConfigError` naming the key when it is absent (an optional key the file omits)."""
    cur: Any = table
    for seg in key.split("."):
        if not isinstance(cur, dict) or seg not in cur:
            raise ConfigError(f"`{key}` is missing")
        cur = cur[seg]
    return cur
