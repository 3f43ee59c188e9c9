"""The wire contract the Rust side exports (``bridge::contract`` through
``rollout._rollout.wire_contract()``), read once at import: :mod:`rollout_pilot.names` and
:mod:`rollout_pilot.qos` take their values from it, so there is no second copy of a name or a
QoS value to drift from the Rust one.
"""

from __future__ import annotations

import json
from typing import Any

from rollout import _rollout

CONTRACT: dict[str, Any] = json.loads(_rollout.wire_contract())
"""The contract (see :func:`rollout.wire_contract` for its keys)."""


class ContractError(ImportError):
    """This package's view of the contract (its enum members, its dataclass fields) does not
    match the contract the installed extension exports: the package and the extension are of
    different versions."""


def check_same(what: str, contract: set[str], here: set[str]) -> None:
    """Raises :class:`ContractError` unless the contract's ``what`` are exactly ``here``."""
    if contract != here:
        raise ContractError(
            f"rollout_pilot: the wire contract's {what} {sorted(contract)} differ from this package's "
            f"{sorted(here)}; reinstall the rollout package (pip install ./python)")
