"""The wire structs of ``bridge/src/messages.rs`` as ``ctypes`` structures.

Each class reproduces its Rust ``#[repr(C)]`` struct field for field (same names, order,
types, hence the same offsets and size) and reports the Rust ``#[type_name(...)]`` through
``type_name()``, which iceoryx2's Python binding uses as the payload type name. iceoryx2 then
checks name, size and alignment against the service, so a mismatch is refused at open time.
The byte tables are in ``docs/wire.md``; ``python/tests/test_contract.py`` checks these classes
field by field (with types) against the contract the Rust side exports (``rollout.wire_contract()``).
"""

from __future__ import annotations

import ctypes

MAX_WHEELS: int = 20
"""Maximum number of wheels carried in ``PlantState.wheels``."""

MAX_ENGINES: int = 4
"""Maximum number of engines carried in ``PlantState.engines`` (and of power and reverse
levers in ``PilotCommand``)."""

NO_TICK: int = 2**64 - 1
"""Tick value meaning "none yet" in ``PlantState.command_tick`` and ``wind_tick``."""


class StateFlags:
    """Bit flags of ``PlantState.flags`` (``bridge::messages::state_flags``)."""

    OFF_RUNWAY: int = 1 << 0
    """The aircraft has left the runway surface."""
    FALLBACK_ACTIVE: int = 1 << 1
    """No fresh command was available; the plant applied its fallback controls this tick."""
    RUDDER_SATURATED: int = 1 << 2
    """The applied rudder was clamped to its deflection limit this tick."""
    FINISHED: int = 1 << 3
    """The run is over: the plant publishes no further state after this sample."""
    TAIL_WHEEL_LOCKED: int = 1 << 4
    """A lockable tail wheel is locked straight this tick."""
    AUTOBRAKE_ENGAGED: int = 1 << 5
    """The autobrake is engaged this tick (it sends ``PlantState.autobrake_pedal``)."""
    AUTOBRAKE_DISARMED: int = 1 << 6
    """The autobrake has been disarmed for the rest of the run."""
    MAINS_ON_GROUND: int = 1 << 7
    """Every main-gear unit carried load at the start of the step that led to this tick."""
    TOUCHED_DOWN: int = 1 << 8
    """The main wheels have touched down (from tick 0 for a run that starts on its wheels)."""
    ALL: int = (OFF_RUNWAY | FALLBACK_ACTIVE | RUDDER_SATURATED | FINISHED | TAIL_WHEEL_LOCKED
                | AUTOBRAKE_ENGAGED | AUTOBRAKE_DISARMED | MAINS_ON_GROUND | TOUCHED_DOWN)
    """Union of every defined flag; other bits are reserved and zero."""


class WheelState(ctypes.Structure):
    """Forces, angles, spin and brake torque of one wheel (``rollout::WheelState::v2``, 64
    bytes): ``omega_radps`` rad/s rolling forward, ``slip_ratio`` positive braking (1 locked),
    ``brake_torque_lbf_ft`` the applied brake torque; the three are 0 under a tire law without
    a spin state."""

    _fields_ = [
        ("fz_lbf", ctypes.c_double),
        ("fy_lbf", ctypes.c_double),
        ("fx_lbf", ctypes.c_double),
        ("slip_rad", ctypes.c_double),
        ("steer_rad", ctypes.c_double),
        ("omega_radps", ctypes.c_double),
        ("slip_ratio", ctypes.c_double),
        ("brake_torque_lbf_ft", ctypes.c_double),
    ]

    @staticmethod
    def type_name() -> str:
        """The iceoryx2 type name the Rust side declares."""
        return "rollout::WheelState::v2"


class EngineState(ctypes.Structure):
    """Thrust, spool, reverser and failure of one engine (``rollout::EngineState::v1``, 32
    bytes): ``thrust_lbf`` along the thrust line, forward positive (negative in reverse);
    ``spool`` and ``reverser_pos`` 0..1; ``failed`` and ``reverser_inop`` 0 or 1."""

    _fields_ = [
        ("thrust_lbf", ctypes.c_double),
        ("spool", ctypes.c_double),
        ("reverser_pos", ctypes.c_double),
        ("failed", ctypes.c_uint32),
        ("reverser_inop", ctypes.c_uint32),
    ]

    @staticmethod
    def type_name() -> str:
        """The iceoryx2 type name the Rust side declares."""
        return "rollout::EngineState::v1"


class PlantState(ctypes.Structure):
    """Plant state at one tick (``rollout::PlantState::v5``, 1776 bytes)."""

    _fields_ = [
        ("tick", ctypes.c_uint64),
        ("time_s", ctypes.c_double),
        ("x_ft", ctypes.c_double),
        ("y_ft", ctypes.c_double),
        ("z_ft", ctypes.c_double),
        ("u_fps", ctypes.c_double),
        ("v_fps", ctypes.c_double),
        ("w_fps", ctypes.c_double),
        ("p_rps", ctypes.c_double),
        ("q_rps", ctypes.c_double),
        ("r_rps", ctypes.c_double),
        ("quat_w", ctypes.c_double),
        ("quat_x", ctypes.c_double),
        ("quat_y", ctypes.c_double),
        ("quat_z", ctypes.c_double),
        ("bank_rad", ctypes.c_double),
        ("pitch_rad", ctypes.c_double),
        ("heading_rad", ctypes.c_double),
        ("ground_speed_fps", ctypes.c_double),
        ("airspeed_fps", ctypes.c_double),
        ("sideslip_rad", ctypes.c_double),
        ("rudder_rad", ctypes.c_double),
        ("aileron_rad", ctypes.c_double),
        ("elevator_rad", ctypes.c_double),
        ("nose_steer_rad", ctypes.c_double),
        ("nose_wheel_steer_rad", ctypes.c_double),
        ("brake_left", ctypes.c_double),
        ("brake_right", ctypes.c_double),
        ("brake_center", ctypes.c_double),
        ("throttle", ctypes.c_double * MAX_ENGINES),
        ("spoiler", ctypes.c_double),
        ("spoiler_pos", ctypes.c_double),
        ("autobrake_pedal", ctypes.c_double),
        ("wind_x_fps", ctypes.c_double),
        ("wind_y_fps", ctypes.c_double),
        ("wind_z_fps", ctypes.c_double),
        ("command_tick", ctypes.c_uint64),
        ("wind_tick", ctypes.c_uint64),
        ("flags", ctypes.c_uint32),
        ("wheel_count", ctypes.c_uint32),
        ("reverse_bits", ctypes.c_uint32),
        ("spoilers_armed", ctypes.c_uint32),
        ("autobrake", ctypes.c_uint32),
        ("engine_count", ctypes.c_uint32),
        ("wheels", WheelState * MAX_WHEELS),
        ("engines", EngineState * MAX_ENGINES),
        ("rejected_commands", ctypes.c_uint64),
        ("publish_ns", ctypes.c_uint64),
    ]

    @staticmethod
    def type_name() -> str:
        """The iceoryx2 type name the Rust side declares."""
        return "rollout::PlantState::v5"

    def has_flag(self, flag: int) -> bool:
        """True if every bit of ``flag`` (see :class:`StateFlags`) is set."""
        return bool(self.flags & flag == flag)

    def reverse_lever_up(self, i: int) -> bool:
        """Whether engine ``i``'s reverse lever is up in the applied controls (bit ``i`` of
        ``reverse_bits``)."""
        return 0 <= i < MAX_ENGINES and bool(self.reverse_bits >> i & 1)


class PilotCommand(ctypes.Structure):
    """Pilot controls answering one state (``rollout::PilotCommand::v3``, 160 bytes)."""

    _fields_ = [
        ("tick", ctypes.c_uint64),
        ("seq", ctypes.c_uint64),
        ("rudder_rad", ctypes.c_double),
        ("aileron_rad", ctypes.c_double),
        ("elevator_rad", ctypes.c_double),
        ("nose_steer_rad", ctypes.c_double),
        ("brake_left", ctypes.c_double),
        ("brake_right", ctypes.c_double),
        ("brake_center", ctypes.c_double),
        ("throttle", ctypes.c_double * MAX_ENGINES),
        ("spoiler", ctypes.c_double),
        ("reverse", ctypes.c_uint32 * MAX_ENGINES),
        ("tail_wheel_locked", ctypes.c_uint32),
        ("spoilers_armed", ctypes.c_uint32),
        ("autobrake", ctypes.c_uint32),
        ("pilot_pid", ctypes.c_uint32),
        ("state_publish_ns", ctypes.c_uint64),
        ("sent_ns", ctypes.c_uint64),
    ]

    @staticmethod
    def type_name() -> str:
        """The iceoryx2 type name the Rust side declares."""
        return "rollout::PilotCommand::v3"


class WindSample(ctypes.Structure):
    """Wind sample answering one state (``rollout::WindSample::v1``, 56 bytes)."""

    _fields_ = [
        ("tick", ctypes.c_uint64),
        ("seq", ctypes.c_uint64),
        ("wind_x_fps", ctypes.c_double),
        ("wind_y_fps", ctypes.c_double),
        ("wind_z_fps", ctypes.c_double),
        ("state_publish_ns", ctypes.c_uint64),
        ("sent_ns", ctypes.c_uint64),
    ]

    @staticmethod
    def type_name() -> str:
        """The iceoryx2 type name the Rust side declares."""
        return "rollout::WindSample::v1"


WIRE_TYPES: dict[str, type[ctypes.Structure]] = {
    "WheelState": WheelState,
    "PlantState": PlantState,
    "PilotCommand": PilotCommand,
    "WindSample": WindSample,
    "EngineState": EngineState,
}
"""Every wire struct by the name of its ``docs/wire.md`` section."""

for _t, _size in ((WheelState, 64), (EngineState, 32), (PlantState, 1776), (PilotCommand, 160),
                  (WindSample, 56)):
    if ctypes.sizeof(_t) != _size or ctypes.alignment(_t) != 8:
        raise ImportError(
            f"{_t.__name__}: {ctypes.sizeof(_t)} bytes, alignment {ctypes.alignment(_t)}; "
            f"the Rust struct has {_size} bytes, alignment 8"
        )
