"""Run one command's robot work in a thread of its own, so that Ctrl-C can preempt it.

The main thread never runs a state or a worker itself: it starts the job thread and waits for
it. While a job runs, Ctrl-C (and SIGTERM or SIGHUP) is caught by a handler that only sets an
event (no KeyboardInterrupt can then land halfway through starting the thread, leaving a job
running that nobody stops); the waiting main thread sees it, asks the job to stop
(``request_preempt()`` on the running state or machine, a cancel of the running worker goal)
and waits for it to finish, so the arm is still when the menu comes back. More Ctrl-Cs while
it winds down change nothing.

The wait is on an Event the job sets when it ends, not on ``Thread.join``: in CPython 3.11 a
join cut short by a KeyboardInterrupt can leave the thread reported as not alive while it
still runs.
"""

from __future__ import annotations

import threading
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

from top_app.interrupts import signals_set, stop_and_wait

#: wall seconds a preempted job gets to stop before the menu gives up waiting for it
STOP_GRACE_S = 30.0
POLL_S = 0.05


@dataclass
class JobResult:
    value: Any = None
    error: BaseException | None = None
    interrupted: bool = False
    stopped: bool = True  # False: the job ignored the preempt for STOP_GRACE_S

    @property
    def ok(self) -> bool:
        return self.error is None and not self.interrupted


def run_job(
    work: Callable[[], Any],
    stop: Callable[[], None],
    on_started: Callable[[], None] | None = None,
) -> JobResult:
    """``work()`` in a thread; on Ctrl-C call ``stop()`` (from this thread) and wait for it.

    ``on_started`` is called once the thread runs and Ctrl-C is caught: what it prints (such as
    "Ctrl-C stops it") is then true.
    """
    box = JobResult()
    done, interrupt = threading.Event(), threading.Event()

    def target() -> None:
        try:
            box.value = work()
        except BaseException as exc:  # reported to the menu, which keeps running
            box.error = exc
        finally:
            done.set()

    with signals_set(interrupt):
        threading.Thread(target=target, name="top-menu-job", daemon=True).start()
        if on_started is not None:
            on_started()
        while not done.wait(POLL_S):
            if interrupt.is_set():
                box.interrupted = True
                box.stopped = stop_and_wait(done, stop, STOP_GRACE_S, POLL_S)
                break
    return box
