"""The stop request (SIGINT or SIGTERM), kept until the process ends, as the Rust peers'
``bridge/src/termination.rs``.

iceoryx2 keeps the *last* signal of a process in one slot, overwritten by every signal it
catches (SIGCONT, SIGUSR1, ... as well) and emptied by each look (``Node.wait``, a WaitSet's
run): the Python package does too. A SIGTERM sent to a stopped pilot is handed over with the
SIGCONT that resumes it, SIGTERM's handler first, so SIGCONT's overwrites it and the request is
lost. :func:`catch_termination` puts a handler of its own in front of iceoryx2's for SIGINT and
SIGTERM: it sets a flag that nothing clears, then calls iceoryx2's handler, so iceoryx2's own
termination handling (a WaitSet waking with a termination request) still works.

The handler is a Python one (``signal.signal``): the interpreter runs it in the main thread
after the call it interrupted returns (a WaitSet's wait returns at once, interrupted), before
the next line; iceoryx2's handler (a C function that stores the signal) is called from it
through ``ctypes``.
"""

from __future__ import annotations

import ctypes
import signal
import threading
from types import FrameType
from typing import Any, Callable, Optional

import iceoryx2 as iox2

SIGNALS: tuple[signal.Signals, ...] = (signal.SIGINT, signal.SIGTERM)
"""The signals that request a stop."""

_requested = False
"""Set once SIGINT or SIGTERM has reached this process; never cleared."""
_installed = False
"""Whether :func:`catch_termination` has run in this process."""
_chained: dict[int, Callable[[int], None]] = {}
"""iceoryx2's handler of each signal, called after the flag is set."""

_SIG_DFL = 0
_SIG_IGN = 1
_SA_SIGINFO = 4


class _Sigaction(ctypes.Structure):
    """glibc's ``struct sigaction`` on Linux: the handler, a 1024-bit mask, the flags, the restorer."""

    _fields_ = [
        ("handler", ctypes.c_void_p),
        ("mask", ctypes.c_ulong * (1024 // (8 * ctypes.sizeof(ctypes.c_ulong)))),
        ("flags", ctypes.c_int),
        ("restorer", ctypes.c_void_p),
    ]


_HANDLER = ctypes.CFUNCTYPE(None, ctypes.c_int)


def _c_handler(sig: int) -> Optional[Callable[[int], None]]:
    """The plain C handler in place for ``sig`` (iceoryx2's), or ``None`` when it is the default
    action, an ignored signal, a three-argument handler, or cannot be read."""
    try:
        libc = ctypes.CDLL(None, use_errno=True)
    except OSError:
        return None
    old = _Sigaction()
    if libc.sigaction(sig, None, ctypes.byref(old)) != 0:
        return None
    address = old.handler or 0
    if old.flags & _SA_SIGINFO or address in (_SIG_DFL, _SIG_IGN):
        return None
    fn: Callable[[int], None] = _HANDLER(address)
    return fn


def _on_termination(sig: int, _frame: Optional[FrameType]) -> None:
    global _requested
    _requested = True
    chained = _chained.get(sig)
    if chained is not None:
        chained(sig)


def catch_termination(node: Any) -> None:
    """Installs the stop latch for SIGINT and SIGTERM, once per process, after iceoryx2's signal
    handling (which ``node``'s first look sets up, and which would replace a handler installed
    before it). A stop signal that reached iceoryx2 before the latch was in place is kept too.
    Outside the main thread (where Python cannot install a handler) iceoryx2's handling stays
    alone. :func:`rollout_pilot.loop.create_node` calls this."""
    global _installed, _requested
    if _installed:
        return
    _installed = True
    # The first look sets iceoryx2's handlers up, and reports a stop it already caught.
    try:
        node.wait(iox2.Duration.from_millis(0))
    except iox2.NodeWaitFailure:
        _requested = True
    if threading.current_thread() is not threading.main_thread():
        return
    for sig in SIGNALS:
        previous = _c_handler(sig)
        if previous is None:
            # Not iceoryx2's handler: not what this latch expects (as the Rust latch).
            continue
        _chained[sig] = previous
        signal.signal(sig, _on_termination)


def termination_latched() -> bool:
    """True once SIGINT or SIGTERM has reached this process (and ever after), as far as the
    latch has seen."""
    return _requested


def termination_requested(node: Any) -> bool:
    """True once SIGINT or SIGTERM has reached this process, and ever after: the latch, or
    iceoryx2's own record of a stop (``node.wait`` refusing with a termination request)."""
    global _requested
    if _requested:
        return True
    try:
        node.wait(iox2.Duration.from_millis(0))
    except iox2.NodeWaitFailure:
        _requested = True
    return _requested
