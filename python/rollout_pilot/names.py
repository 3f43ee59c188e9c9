"""Run ids and the iceoryx2 service, event and node names built from them
(``bridge/src/names.rs``)."""

from __future__ import annotations

import re
from dataclasses import dataclass
from enum import Enum

PROJECT_PREFIX: str = "rollout"
"""First component of every service name and node name of this project."""
RUN_ID_MAX_LEN: int = 32
"""Maximum length of a run id."""

_ALLOWED = re.compile(r"[A-Za-z0-9_-]")


class Channel(Enum):
    """One of the three data channels of a run; the value is its name suffix."""

    STATE = "plant/state"
    COMMAND = "pilot/command"
    WIND = "gust/wind"


class Role(Enum):
    """Process role; fixes the node name ``rollout-<run_id>-<role>``."""

    PLANT = "plant"
    PILOT = "pilot"
    GUST = "gust"
    MONITOR = "monitor"


def _debug(text: str) -> str:
    """``text`` quoted as Rust's ``{:?}`` quotes a string (so the messages equal the Rust ones)."""
    return '"' + text.replace("\\", "\\\\").replace('"', '\\"') + '"'


class RunIdError(ValueError):
    """The run id is not 1..=32 characters from ``[A-Za-z0-9_-]``."""


@dataclass(frozen=True)
class RunNamespace:
    """A validated run id and the names derived from it."""

    run_id: str

    def __post_init__(self) -> None:
        rid = self.run_id
        if not rid:
            raise RunIdError("run id is empty; expected 1..=32 characters from [A-Za-z0-9_-]")
        for index, ch in enumerate(rid):
            if not _ALLOWED.fullmatch(ch):
                raise RunIdError(
                    f"run id {_debug(rid)} contains {ch!r} at index {index}; only [A-Za-z0-9_-] is allowed"
                )
        if len(rid) > RUN_ID_MAX_LEN:
            raise RunIdError(
                f"run id {_debug(rid)} has {len(rid)} characters; at most {RUN_ID_MAX_LEN} are allowed"
            )

    def service_name(self, channel: Channel) -> str:
        """Data service name, ``rollout/<run_id>/<channel path>``."""
        return f"{PROJECT_PREFIX}/{self.run_id}/{channel.value}"

    def event_name(self, channel: Channel) -> str:
        """Paired event service name, ``rollout/<run_id>/<channel path>/event``."""
        return f"{self.service_name(channel)}/event"

    def node_name(self, role: Role) -> str:
        """Node name, ``rollout-<run_id>-<role>``."""
        return f"{PROJECT_PREFIX}-{self.run_id}-{role.value}"
