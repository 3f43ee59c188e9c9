"""What every part of the importer shares: the plant's gear limit, the knot, and the refusal
(:class:`ImportRefused`, exit status 2, its message naming why)."""

from __future__ import annotations

from typing import NoReturn

MAX_GEAR = 8
"""plant::aircraft::MAX_GEAR: the most contact units an aircraft file may hold."""

KT_TO_FPS = 1.6878098571011957
"""Knots to ft/s (1852 m / 3600 s / 0.3048 m)."""


class ImportRefused(Exception):
    """The aircraft cannot be imported; the message names why (exit status 2)."""


def refuse(msg: str) -> NoReturn:
    """Raises :class:`ImportRefused` with ``msg``."""
    raise ImportRefused(msg)
