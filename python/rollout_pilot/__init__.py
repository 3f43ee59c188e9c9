"""Write a rollout pilot (or another peer) in Python.

* :mod:`rollout_pilot.messages` — the wire structs as ``ctypes`` structures;
* :mod:`rollout_pilot.qos`, :mod:`rollout_pilot.names` — QoS and service names of a run;
* :mod:`rollout_pilot.args` — the launcher's command line;
* :mod:`rollout_pilot.config` — the scenario, its pilot file and the aircraft context with
  ``--set``, loaded by the Rust loader (``rollout._rollout.load_scenario``);
* :mod:`rollout_pilot.loop` — ``answer_states``, the answering loop;
* :mod:`rollout_pilot.pilot` — ``run_pilot``: a pilot is a function ``state -> Controls``.
"""

from .args import PeerArgs, parse_args
from .config import ConfigError, ControlLimits, PilotContext, Scenario, load_scenario
from .loop import PeerError, answer_states, now_ns
from .messages import (MAX_ENGINES, MAX_WHEELS, NO_TICK, EngineState, PilotCommand, PlantState, StateFlags,
                       WheelState, WindSample)
from .names import Channel, Role, RunNamespace
from .pilot import Controls, Law, PilotTask, run_pilot

__all__ = [
    "PeerArgs", "parse_args", "ConfigError", "ControlLimits", "PilotContext", "Scenario",
    "load_scenario", "PeerError",
    "answer_states", "now_ns", "MAX_ENGINES", "MAX_WHEELS", "NO_TICK", "EngineState", "PilotCommand",
    "PlantState", "StateFlags", "WheelState", "WindSample", "Channel", "Role", "RunNamespace", "Controls",
    "Law", "PilotTask", "run_pilot",
]
