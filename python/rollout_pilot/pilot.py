"""Running a pilot written as a function ``state -> controls``: the program around it
(arguments, scenario, real-time setup, the answering loop, exit codes), as
``ipc/src/programs/pilot.rs``."""

from __future__ import annotations

import ctypes
import os
import sys
from dataclasses import dataclass
from pathlib import Path
from typing import Callable, Optional, Sequence

from .args import PeerArgs, parse_args
from .config import ConfigError, Scenario, load_scenario
from .loop import PeerError, answer_states
from .messages import MAX_ENGINES, PilotCommand, PlantState
from .names import Role, RunIdError, RunNamespace
from .rt import RtError, apply


@dataclass
class Controls:
    """What a pilot law decides for one state (rad; brakes, levers 0..1). The landing's levers
    are optional: unless told, the power levers are at idle, the reverse levers down, the
    spoiler lever down and unarmed, the autobrake off and the center brake released."""

    rudder_rad: float
    aileron_rad: float
    elevator_rad: float
    nose_steer_rad: float
    brake_left: float
    brake_right: float
    tail_wheel_locked: bool
    throttle: tuple[float, float, float, float] = (0.0, 0.0, 0.0, 0.0)
    """Each engine's power lever, 0 (idle) to 1 (maximum), in the aircraft file's order."""
    reverse: tuple[bool, bool, bool, bool] = (False, False, False, False)
    """Each engine's reverse lever, up (True) for reverse."""
    spoiler: float = 0.0
    """The spoiler (speed-brake) lever, 0 (down) to 1 (up)."""
    spoilers_armed: bool = False
    """The ground spoilers armed (they deploy at touchdown)."""
    autobrake: int = 0
    """The autobrake selector: 0 off, n the aircraft's nth level."""
    brake_center: float = 0.0
    """JSBSim's center brake, 0..1 (read by the ``jsbsim`` tire law only)."""


Law = Callable[[PlantState], Controls]
"""A pilot law: the controls answering one plant state."""


class PilotTask:
    """A law signing its answers: echoes ``tick``, counts ``seq`` from 0, sets ``pilot_pid``
    (``runtime/src/tasks.rs`` ``PilotTask``)."""

    def __init__(self, law: Law, pid: int) -> None:
        self.law = law
        self.seq = 0
        self.pid = pid

    def answer(self, s: PlantState) -> PilotCommand:
        """The command answering ``s`` (the loop stamps the times)."""
        cmd = command(self.law(s), s.tick, self.seq, self.pid)
        self.seq += 1
        return cmd


def command(c: Controls, tick: int, seq: int, pid: int) -> PilotCommand:
    """The wire command carrying every field of ``c`` in answer to ``tick`` (the loop stamps
    the times), as ``runtime::sim::controls_command``."""
    return PilotCommand(
        tick=tick,
        seq=seq,
        rudder_rad=c.rudder_rad,
        aileron_rad=c.aileron_rad,
        elevator_rad=c.elevator_rad,
        nose_steer_rad=c.nose_steer_rad,
        brake_left=c.brake_left,
        brake_right=c.brake_right,
        brake_center=c.brake_center,
        throttle=(ctypes.c_double * MAX_ENGINES)(*c.throttle),
        spoiler=c.spoiler,
        reverse=(ctypes.c_uint32 * MAX_ENGINES)(*(1 if r else 0 for r in c.reverse)),
        tail_wheel_locked=1 if c.tail_wheel_locked else 0,
        spoilers_armed=1 if c.spoilers_armed else 0,
        autobrake=c.autobrake,
        pilot_pid=pid,
        state_publish_ns=0,
        sent_ns=0,
    )


def run_pilot(make_law: Callable[[Scenario, PeerArgs], Law], argv: Optional[Sequence[str]] = None,
              binary: Optional[str] = None) -> int:
    """Parses the launcher's arguments, loads the scenario, builds the law with
    ``make_law(scenario, args)``, applies the real-time setup and answers every plant state
    until the plant finishes. Returns the exit code (0, 1 on a run error, 2 on a setup error);
    errors are printed as ``binary: error: ...``."""
    name = binary if binary is not None else Path(sys.argv[0]).name
    args = parse_args(name, argv)
    try:
        RunNamespace(args.run_id)
        sc = load_scenario(args.scenario, args.set)
        law = make_law(sc, args)
        guard = apply(sc.realtime, Role.PILOT, args.mode, args.rt, name)
    except (ConfigError, RtError, RunIdError, KeyError) as e:
        print(f"{name}: error: {e}", file=sys.stderr)
        return 2
    task = PilotTask(law, os.getpid())
    try:
        report = answer_states(Role.PILOT, args, task.answer, PilotCommand, name)
    except (PeerError, RunIdError) as e:
        print(f"{name}: error: {e}", file=sys.stderr)
        return 1
    finally:
        guard.close()
    how = "plant finished" if report["outcome"] == "finished" else "stopped by signal"
    print(f"{name}: {how} after {report['answered']} answers", file=sys.stderr)
    return 0
