"""The rollout simulator as a Python library (the Rust code the ``rollout`` command runs, through
the extension module :mod:`rollout._rollout`).

* :func:`simulate` — one scenario in this process, as ``rollout simulate``: ``.summary`` and
  ``.timeseries`` (numpy arrays by ``timeseries.csv`` column);
* :func:`roots`, :func:`sweep_xn`, :func:`sweep_speed` — the linear model, as ``rollout roots
  --json`` and ``rollout sweep``;
* :func:`envelope_case` and :class:`Grid` — the cases of ``rollout envelope`` (see
  ``examples/python/dask_envelope.py``);
* :func:`read_run` — a run's log ``OUT/run.mcap`` as pandas DataFrames per channel, read with
  the ``mcap`` package (extra ``pandas``);
* :func:`wire_contract` — the wire contract of ``bridge::contract`` (message layouts, flags,
  QoS, names, event ids, the iceoryx2 version), which ``rollout_pilot`` is tested against.

Overrides are ``{KEY: VALUE}`` (or ``["KEY=VALUE", ...]``) with the keys and meaning of the
command's ``--set KEY=VALUE``. Errors raise :class:`RolloutError` (a ``ValueError``) with the
command's message. The GIL is released while Rust runs, so threads run cases in parallel.
"""

from __future__ import annotations

import json
from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from os import PathLike
from typing import Any, Union

import numpy as np

from . import _rollout
from ._rollout import Grid, RolloutError

# Pickled (as Dask sends a worker's exception to the client) by the name it is imported by.
RolloutError.__module__ = __name__

__all__ = ["RolloutError", "Run", "simulate", "roots", "sweep_xn", "sweep_speed", "envelope_case", "Grid",
           "override_args", "wire_contract"]

Overrides = Union[Mapping[str, Any], Iterable[str], None]
"""``{KEY: VALUE}``, ``["KEY=VALUE", ...]`` or None."""

INTEGER_COLUMNS = ("tick", "command_tick", "wind_tick", "flags")
"""The ``timeseries.csv`` columns that hold integers (a tick not yet seen is -1)."""


def _value_text(value: Any) -> str:
    """A value as ``--set`` would be given it: booleans as TOML ``true``/``false``, a float in
    its shortest round-trip form, a string as written (the command reads it as TOML, else as a
    bare string)."""
    if isinstance(value, (bool, np.bool_)):
        return "true" if value else "false"
    if isinstance(value, (float, np.floating)):
        return repr(float(value))
    if isinstance(value, (int, np.integer)):
        return str(int(value))
    return str(value)


def override_args(overrides: Overrides) -> list[str]:
    """The ``KEY=VALUE`` strings of ``overrides``, in order."""
    if overrides is None:
        return []
    if isinstance(overrides, Mapping):
        return [f"{k}={_value_text(v)}" for k, v in overrides.items()]
    if isinstance(overrides, str):
        return [overrides]
    return [str(o) for o in overrides]


@dataclass(frozen=True)
class Run:
    """A finished run: what ``rollout simulate`` writes, in memory."""

    summary: dict[str, Any]
    """The ``summary.json`` object."""
    timeseries: dict[str, np.ndarray]
    """One array per ``timeseries.csv`` column, in column order (float64; the tick, flag
    columns int64)."""

    def to_pandas(self) -> Any:
        """The time series as a ``pandas.DataFrame`` (needs pandas)."""
        import pandas as pd

        return pd.DataFrame(self.timeseries)


def _path(p: Union[str, PathLike[str]]) -> str:
    return str(p)


def simulate(scenario: Union[str, PathLike[str]], overrides: Overrides = None) -> Run:
    """Runs ``scenario`` with ``overrides`` in this process, as ``rollout simulate SCENARIO --set
    KEY=VALUE ...``."""
    summary, columns, values = _rollout.simulate(_path(scenario), override_args(overrides))
    table = np.frombuffer(values, dtype=np.float64).reshape(-1, len(columns))
    series = {}
    for k, name in enumerate(columns):
        col = table[:, k].copy()
        series[name] = col.astype(np.int64) if name in INTEGER_COLUMNS else col
    return Run(summary=json.loads(summary), timeseries=series)


def roots(aircraft: Union[str, PathLike[str]], speed_fps: float, xn_main_ft: float | None = None,
          load: str = "main-only") -> dict[str, Any]:
    """The linear model of one condition, the object ``rollout roots --json`` prints."""
    model: dict[str, Any] = json.loads(_rollout.roots(_path(aircraft), float(speed_fps), xn_main_ft, load))
    return model


def _sweep(aircraft: Union[str, PathLike[str]], var: str, values: Any, speed_fps: float | None,
           xn_main_ft: float | None, load: str) -> dict[str, np.ndarray]:
    xs = np.asarray(values, dtype=np.float64).ravel()
    names, columns, stable, errors = _rollout.sweep(_path(aircraft), var, xs.tolist(), speed_fps, xn_main_ft, load)
    out = {n: np.asarray(c, dtype=np.float64) for n, c in zip(names, columns)}
    out["stable"] = np.asarray(stable, dtype=bool)
    out["error"] = np.asarray([e or "" for e in errors], dtype=object)
    return out


def sweep_xn(aircraft: Union[str, PathLike[str]], speed_fps: float, xn_main_ft: Any,
             load: str = "main-only") -> dict[str, np.ndarray]:
    """The linear model at each main-gear XN of ``xn_main_ft`` (ft) at ``speed_fps``: the columns
    of ``rollout sweep xn --csv`` as arrays, plus ``error`` ("" where the model was built; NaN in
    the other columns where not)."""
    return _sweep(aircraft, "xn", xn_main_ft, float(speed_fps), None, load)


def sweep_speed(aircraft: Union[str, PathLike[str]], speed_fps: Any, xn_main_ft: float | None = None,
                load: str = "main-only") -> dict[str, np.ndarray]:
    """The linear model at each ground speed of ``speed_fps`` (ft/s), as :func:`sweep_xn`."""
    return _sweep(aircraft, "speed", speed_fps, None, xn_main_ft, load)


def envelope_case(scenario: Union[str, PathLike[str]], overrides: Overrides = None) -> dict[str, Any]:
    """The outcome of one envelope case: the columns of an ``envelope.csv`` row after the varied
    keys (``left_runway``, ``left_runway_time_s``, ``peak_lateral_offset_ft``,
    ``peak_heading_deg``, ``rudder_saturation_time_s``, ``ground_loop``; a flag as a bool, an
    empty field as None)."""
    return _rollout.envelope_case(_path(scenario), override_args(overrides))


def wire_contract() -> dict[str, Any]:
    """The wire contract as the Rust side defines it (``bridge::contract``, see
    ``docs/wire.md``): ``iceoryx2_version``; ``messages``, each with ``name``, ``type_name``,
    ``version``, ``size``, ``align`` and ``fields`` (``name``, ``offset``, ``size``, ``type``);
    ``constants`` (``MAX_WHEELS``, ``NO_TICK``); ``state_flags`` and ``state_flags_all``;
    ``channels`` (``name``, ``path``, ``type_name``, ``service`` and ``event`` name templates,
    ``qos``); ``roles`` (node name templates); ``run_id`` rules; ``event_ids``; ``publisher``
    (loaned samples, lockstep delivery timeout, backpressure strategy by mode)."""
    contract: dict[str, Any] = json.loads(_rollout.wire_contract())
    return contract


def read_run(out: Union[str, PathLike[str]]) -> dict[str, Any]:
    """A run's log ``OUT/run.mcap`` as ``{topic: pandas.DataFrame}`` and its ``"metadata"``
    (see :func:`rollout.runlog.read_run`; needs the ``pandas`` extra: pandas and mcap)."""
    from .runlog import read_run as _read_run

    return _read_run(out)
