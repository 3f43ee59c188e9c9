"""Run ids and the iceoryx2 service, event and node names built from them, as the Rust
``bridge::RunNamespace`` builds them: the channels, roles and run-id rules come from the
exported contract (:mod:`rollout_pilot.contract`), and a run id is checked and its names
built by ``bridge::RunNamespace`` itself (``rollout._rollout.run_names``)."""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from enum import Enum

from rollout import _rollout

from .contract import CONTRACT, check_same

PROJECT_PREFIX: str = CONTRACT["run_id"]["project_prefix"]
"""First component of every service name and node name of this project."""
RUN_ID_MAX_LEN: int = CONTRACT["run_id"]["max_len"]
"""Maximum length of a run id."""

_PATHS: dict[str, str] = {c["name"]: c["path"] for c in CONTRACT["channels"]}
"""Each channel's path by the contract's short name (``state``, ``command``, ``wind``)."""


def _path(name: str) -> str:
    if name not in _PATHS:
        check_same("channels", set(_PATHS), set(_PATHS) | {name})
    return _PATHS[name]


def _role(name: str) -> str:
    if name not in CONTRACT["roles"]:
        check_same("roles", set(CONTRACT["roles"]), set(CONTRACT["roles"]) | {name})
    return name


class Channel(Enum):
    """One of the three data channels of a run; the value is its name suffix (the contract's
    ``path``)."""

    STATE = _path("state")
    COMMAND = _path("command")
    WIND = _path("wind")


class Role(Enum):
    """Process role; fixes the node name ``rollout-<run_id>-<role>``."""

    PLANT = _role("plant")
    PILOT = _role("pilot")
    GUST = _role("gust")
    MONITOR = _role("monitor")


check_same("channels", set(_PATHS), {c.name.lower() for c in Channel})
check_same("roles", set(CONTRACT["roles"]), {r.value for r in Role})


class RunIdError(ValueError):
    """The run id is not 1..=32 characters from ``[A-Za-z0-9_-]`` (the Rust message)."""


@dataclass(frozen=True)
class RunNamespace:
    """A validated run id and the names derived from it."""

    run_id: str
    _names: dict[str, dict[str, str]] = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        try:
            names = json.loads(_rollout.run_names(self.run_id))
        except _rollout.RolloutError as e:
            raise RunIdError(str(e)) from None
        object.__setattr__(self, "_names", names)

    def service_name(self, channel: Channel) -> str:
        """Data service name, ``rollout/<run_id>/<channel path>``."""
        return self._names["services"][channel.value]

    def event_name(self, channel: Channel) -> str:
        """Paired event service name, ``rollout/<run_id>/<channel path>/event``."""
        return self._names["events"][channel.value]

    def node_name(self, role: Role) -> str:
        """Node name, ``rollout-<run_id>-<role>``."""
        return self._names["nodes"][role.value]
