"""A run log (``OUT/run.mcap``, written by every run of ``rollout simulate``, lockstep and real
time) read into pandas, with the ``mcap`` package from PyPI: no code of ours parses the file."""

from __future__ import annotations

import json
from os import PathLike
from pathlib import Path
from typing import Any, Union

from mcap.reader import make_reader


def _flatten(prefix: str, value: Any, row: dict[str, Any]) -> None:
    """Nested objects become ``a.b`` columns; lists ``wheels.0.fz_lbf`` columns."""
    if isinstance(value, dict):
        for k, v in value.items():
            _flatten(_key(prefix, k), v, row)
    elif isinstance(value, list):
        for i, v in enumerate(value):
            _flatten(_key(prefix, str(i)), v, row)
    else:
        row[prefix] = value


def _key(prefix: str, k: str) -> str:
    return f"{prefix}.{k}" if prefix else k


def segments(out: Union[str, PathLike[str]]) -> list[Path]:
    """The files of a run's log in order: ``OUT/run.mcap``, then ``run-1.mcap``, ``run-2.mcap``
    ... (a run is split into files of ``run_log_segment_s`` simulated seconds, 60 by default).
    ``out`` is the run's directory or its first file."""
    first = Path(out)
    if first.is_dir():
        first = first / "run.mcap"
    files = [first]
    while True:
        nxt = first.with_name(f"{first.stem}-{len(files)}.mcap")
        if not nxt.exists():
            return files
        files.append(nxt)


def read_run(out: Union[str, PathLike[str]]) -> dict[str, Any]:
    """Reads a run's log, every file of it (:func:`segments`; ``out`` is the run's directory
    or its first file ``run.mcap``).

    Returns ``{topic: DataFrame}``, one row per message in log order (``/inputs``,
    ``/pilot/command``, ``/gust/wind``, ``/plant/state``, ``/plant/pose``, ``/events``,
    ``/run/end``), nested fields as ``a.b`` columns plus ``log_time_ns``; and under the key
    ``"metadata"`` the first file's metadata records as ``{name: {key: value}}`` (the
    scenario, aircraft and pilot text as run, the overrides, the mode, the real-time settings).
    """
    import pandas as pd

    rows: dict[str, list[dict[str, Any]]] = {}
    metadata: dict[str, dict[str, str]] = {}
    nonce = None
    for n, path in enumerate(segments(out)):
        with open(path, "rb") as f:
            reader = make_reader(f)
            header = reader.get_header()
            if header.profile != "rollout":
                raise ValueError(f"{path}: MCAP profile {header.profile!r}, not a rollout run log")
            f.seek(0)
            meta = {m.name: dict(m.metadata) for m in make_reader(f).iter_metadata()}
            run = meta.get("rollout", {})
            if n == 0:
                metadata, nonce = meta, run.get("run_nonce")
            elif run.get("run_nonce") != nonce or run.get("segment") != str(n):
                raise ValueError(f"{path}: not segment {n} of the run whose first file is {segments(out)[0]}")
            f.seek(0)
            for _schema, channel, message in make_reader(f).iter_messages(log_time_order=False):
                row: dict[str, Any] = {"log_time_ns": message.log_time}
                _flatten("", json.loads(message.data), row)
                rows.setdefault(channel.topic, []).append(row)
    result: dict[str, Any] = {topic: pd.DataFrame(r) for topic, r in rows.items()}
    result["metadata"] = metadata
    return result
