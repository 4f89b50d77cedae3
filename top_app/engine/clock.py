"""Injectable clocks, so the engine and the workers can run on wall time or on simulated time.

Everything in the engine that waits or stamps a time goes through a :class:`Clock`. Tests and the
simulator use :class:`ManualClock`, whose time moves only when its owner advances it, so a timeout
of "5 s" means five simulated seconds and runs as fast as the simulation can step.
"""

from __future__ import annotations

import heapq
import threading
import time
from abc import ABC, abstractmethod


class Clock(ABC):
    """A source of time that can also wait for an event with a timeout measured on itself."""

    @abstractmethod
    def now(self) -> float:
        """Seconds on this clock's timeline."""

    @abstractmethod
    def wait(self, event: threading.Event, timeout: float | None = None) -> bool:
        """Block until ``event`` is set or ``timeout`` seconds of this clock pass.

        Returns True when the event was set, like :meth:`threading.Event.wait`.
        """

    def wait_until(self, event: threading.Event, deadline: float | None) -> bool:
        """Like :meth:`wait`, up to an absolute ``deadline`` on this clock (None: forever).

        Timeouts anchored to when something started (a goal sent) use this, so time that
        passed before the waiter began waiting still counts.
        """
        return self.wait(event, None if deadline is None else max(0.0, deadline - self.now()))

    def sleep(self, seconds: float, interrupt: threading.Event | None = None) -> bool:
        """Sleep ``seconds`` on this clock; return True if ``interrupt`` cut the sleep short."""
        return self.wait(interrupt if interrupt is not None else threading.Event(), seconds)


class SystemClock(Clock):
    """Monotonic wall time; the default for everything that is not simulated."""

    def now(self) -> float:
        return time.monotonic()

    def wait(self, event: threading.Event, timeout: float | None = None) -> bool:
        return event.wait(timeout)


class ManualClock(Clock):
    """Time that moves only when :meth:`advance` or :meth:`set` is called.

    Waiters block on a condition variable, woken when time reaches the earliest of their
    deadlines, so a thread waiting for 2 s wakes exactly when its owner (a test or the physics
    loop) has advanced the clock by 2 s. Setting the awaited event also wakes it, through a short
    real-time poll, so nothing can hang on an event set by another thread. (Waking every waiter
    at every advance, 240 times a simulated second, cost a tenth of a mission's time in context
    switches for threads with no deadline due.)
    """

    _POLL_S = 0.005

    def __init__(self, start: float = 0.0) -> None:
        self._now = float(start)
        self._cond = threading.Condition()
        self._deadlines: list[float] = []  # a heap of the waiters' deadlines

    def now(self) -> float:
        with self._cond:
            return self._now

    def advance(self, seconds: float) -> float:
        """Move time forward by ``seconds`` (must be >= 0) and wake every waiter."""
        if not seconds >= 0.0:
            raise ValueError(f"ManualClock.advance: seconds must be >= 0, got {seconds!r}")
        with self._cond:
            self._now += seconds
            if self._deadlines and self._deadlines[0] <= self._now:
                self._cond.notify_all()
            return self._now

    def set(self, t: float) -> None:
        """Jump to time ``t`` (never backwards)."""
        with self._cond:
            if t < self._now:
                raise ValueError(f"ManualClock.set: cannot go back from {self._now} to {t}")
            self._now = float(t)
            self._cond.notify_all()

    def wait(self, event: threading.Event, timeout: float | None = None) -> bool:
        with self._cond:
            deadline = None if timeout is None else self._now + timeout
        return self.wait_until(event, deadline)

    def wait_until(self, event: threading.Event, deadline: float | None) -> bool:
        with self._cond:
            if deadline is not None:
                heapq.heappush(self._deadlines, deadline)
            try:
                while not event.is_set():
                    if deadline is not None and self._now >= deadline:
                        return False
                    self._cond.wait(self._POLL_S)
                return True
            finally:
                if deadline is not None:
                    self._deadlines.remove(deadline)
                    heapq.heapify(self._deadlines)
