"""The signals that end a command: Ctrl-C (SIGINT), SIGTERM and SIGHUP, handled alike.

``timeout``, ``kill``, a container stop and a scheduler send SIGTERM; a closed terminal sends
SIGHUP. Python's default for both is to die on the spot, which loses the report and leaves a
recording without its footer. :func:`install` makes each of them raise KeyboardInterrupt in the
main thread, as Ctrl-C does, so every command has one way of stopping: the robot is preempted,
the report is written whole and the recording is closed.

While a command writes its files and waits for the robot to stop (:func:`winding_down`), a
further signal does not raise (an exception there would cut a file in half); it marks the run
as hurried instead, and the waits for the robot end at once (:func:`hurried`).
"""

from __future__ import annotations

import signal
import threading
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from typing import Any

#: the signals that stop a command, by name
STOPPING = tuple(
    getattr(signal, name) for name in ("SIGINT", "SIGTERM", "SIGHUP") if hasattr(signal, name)
)


class _State:
    def __init__(self) -> None:
        self.received: list[str] = []
        self.winding = 0
        self.hurry = False
        self.abandoned = False


_state = _State()


def _handler(signum: int, _frame: Any) -> None:
    _state.received.append(signal.Signals(signum).name)
    if _state.winding:
        _state.hurry = True
        return
    raise KeyboardInterrupt(signal.Signals(signum).name)


def install() -> None:
    """Handle every stopping signal as Ctrl-C (main thread only; elsewhere a no-op). Also
    where the shell started the process with SIGINT ignored (a background job of a script)."""
    if threading.current_thread() is not threading.main_thread():
        return
    for sig in STOPPING:
        signal.signal(sig, _handler)


def last_signal() -> str | None:
    """The name of the last stopping signal received (``SIGTERM``), if any."""
    return _state.received[-1] if _state.received else None


def terminated() -> bool:
    """Whether a SIGTERM or SIGHUP came: the process is asked to end, not one command."""
    return any(name != "SIGINT" for name in _state.received)


def hurried() -> bool:
    """Whether a second signal came while winding down: stop waiting, write and end."""
    return _state.hurry


@contextmanager
def winding_down() -> Iterator[None]:
    """While inside, stopping signals mark :func:`hurried` instead of raising."""
    _state.winding += 1
    try:
        yield
    finally:
        _state.winding -= 1


@contextmanager
def signals_set(event: threading.Event) -> Iterator[None]:
    """While inside, a stopping signal sets ``event`` instead of raising (a menu job: the
    main thread waits on the job and stops it when the event is set). No KeyboardInterrupt can
    then land halfway through starting the job's thread, leaving a job that nobody stops."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return

    def setter(signum: int, _frame: Any) -> None:
        _state.received.append(signal.Signals(signum).name)
        event.set()

    previous = {sig: signal.signal(sig, setter) for sig in STOPPING}
    try:
        yield
    finally:
        for sig, handler in previous.items():
            signal.signal(sig, handler)


def stop_and_wait(
    done: threading.Event, stop: Callable[[], None], grace_s: float, poll_s: float = 0.05
) -> bool:
    """Ask a running machine to stop (``stop()``) and wait up to ``grace_s`` wall seconds for
    ``done``, or until a further signal hurries the wait; whether it ended. The wall clock
    only bounds the wait for a robot that ignores the request; it decides no outcome.

    The request is repeated every half second: a preempt reaches only a state that is running,
    so one sent in the instant before the machine started (or between a worker's goals) would
    otherwise be lost. Repeats are harmless by the engine's preempt protocol.
    """
    deadline = time.monotonic() + grace_s
    next_request = 0.0
    while not done.is_set() and time.monotonic() < deadline and not hurried():
        if time.monotonic() >= next_request:
            stop()
            next_request = time.monotonic() + 0.5
        done.wait(poll_s)
    return done.is_set()


def ending() -> None:
    """The command is ending because of a signal: from now on further signals only hurry, so
    nothing between here and the exit (printing, flushing, the interpreter's finalisation) is
    cut short by a KeyboardInterrupt."""
    _state.winding += 1


def ignore_from_now() -> None:
    """Ignore stopping signals for the rest of the process: a command stopped by one ends with
    its documented exit code, not by a later signal during the interpreter's finalisation
    (which puts the default handlers back, and the default for SIGTERM and SIGHUP is to die)."""
    if threading.current_thread() is threading.main_thread():
        for sig in STOPPING:
            signal.signal(sig, signal.SIG_IGN)


def abandon() -> None:
    """Say that work was left running in a thread (the robot did not stop in time, or a second
    signal hurried the run): the process must then end with ``os._exit`` once its files are
    written, since finalising the interpreter under a running pybullet thread aborts it."""
    _state.abandoned = True


def abandoned() -> bool:
    return _state.abandoned


def reset() -> None:
    """Forget the signals received (each command starts afresh; tests)."""
    _state.received.clear()
    _state.hurry = False
    _state.abandoned = False
    _state.winding = 0
