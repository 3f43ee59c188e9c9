"""What every part of the importer shares: the plant's gear limit, the knot, the scenario
files' common end and the refusal (:class:`ImportRefused`, exit status 2, its message naming
why)."""

from __future__ import annotations

from typing import NoReturn

MAX_GEAR = 20
"""plant::aircraft::MAX_GEAR: the most contact units an aircraft file may hold."""

KT_TO_FPS = 1.6878098571011957
"""Knots to ft/s (1852 m / 3600 s / 0.3048 m)."""


SCENARIO_TAIL = """\
[runway]
width_ft = 1000.0
surface = "dry"
slope_pct = 0.0
cross_slope_pct = 0.0

[wind]
crosswind_fps = {wind_fps!r}
crosswind_ramp_s = 0.0
doublet_fps = 0.0
doublet_start_s = 0.0
doublet_end_s = 0.0
gust_fps = 0.0
gust_start_s = 0.0
gust_length_s = 0.0
turbulence_model = "none"
turbulence_sigma_fps = 0.0
turbulence_time_constant_s = 0.0
dryden_w20_fps = 0.0
dryden_height_ft = 0.0
turbulence_seed = 0

[processes]
pilot = "pilot"
gust = "gust"

[realtime]
mode = "off"
policy = "fifo"
plant_priority = 80
pilot_priority = 79
gust_priority = 78
lock_memory = true
cpu_dma_latency_us = 0
plant_cpus = "0"
pilot_cpus = "1"
gust_cpus = "1"
"""
"""The end of every scenario rollout-jsbsim writes, from ``[runway]`` on: a dry runway 1,000 ft
wide, a steady crosswind of ``{wind_fps}`` (ft/s, air toward +y) and nothing else, the process
and real-time tables at their defaults (filled by ``str.format``)."""


class ImportRefused(Exception):
    """The aircraft cannot be imported; the message names why (exit status 2)."""


def refuse(msg: str) -> NoReturn:
    """Raises :class:`ImportRefused` with ``msg``."""
    raise ImportRefused(msg)
