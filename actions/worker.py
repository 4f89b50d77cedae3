"""Action-like workers: a goal in, feedback while running, a result out, cooperative cancel.

A worker is the TOP counterpart of a ROS action server: detection, planning, suction and arm
motion each run as one. Every goal runs in a thread of its own, so the state machine (or the
terminal menu, which runs single workers) stays responsive and can cancel it.

Write a worker by overriding :meth:`Worker.run`:

* return a value                -> SUCCEEDED with that value
* ``raise Aborted("reason")``   -> ABORTED with the reason (a known failure, e.g. no IK)
* ``ctx.check_cancel()`` / ``ctx.sleep(dt)`` raise on cancel -> PREEMPTED
* any other exception           -> ABORTED, with the exception and its traceback kept
"""

from __future__ import annotations

import threading
from abc import ABC, abstractmethod
from collections.abc import Callable
from typing import Any, Generic, TypeVar

from actions.status import ActionResult, GoalStatus
from top_app.engine.clock import Clock, SystemClock

G = TypeVar("G")
R = TypeVar("R")
FeedbackCallback = Callable[[Any], None]


class Aborted(Exception):
    """Raise inside :meth:`Worker.run` to end the goal as ABORTED with a reason."""

    def __init__(self, reason: str, value: Any = None) -> None:
        super().__init__(reason)
        self.reason = reason
        self.value = value


class Canceled(Exception):
    """Raised by :class:`GoalContext` when the goal was cancelled; ends it as PREEMPTED."""

    def __init__(self, value: Any = None) -> None:
        super().__init__("goal cancelled")
        self.value = value


class WorkerBusyError(RuntimeError):
    """A new goal could not start because the previous one ignored its cancel."""


class GoalHandle(Generic[R]):
    """The caller's view of one goal: status, latest feedback, result, cancel."""

    def __init__(self, worker_name: str, goal_id: int, goal: Any, clock: Clock) -> None:
        self.worker_name = worker_name
        self.goal_id = goal_id
        self.goal = goal
        self._clock = clock
        self.sent_at = clock.now()
        self._status = GoalStatus.PENDING
        self._cancel = threading.Event()
        self._done = threading.Event()
        self._result: ActionResult[R] | None = None
        self._feedback: Any = None
        self._feedback_count = 0
        self._callbacks: list[FeedbackCallback] = []
        self._lock = threading.Lock()

    @property
    def status(self) -> GoalStatus:
        return self._status

    @property
    def done(self) -> threading.Event:
        """Set once the goal has reached a terminal status."""
        return self._done

    @property
    def result(self) -> ActionResult[R] | None:
        return self._result

    @property
    def feedback(self) -> Any:
        """The latest feedback message, or None."""
        return self._feedback

    @property
    def feedback_count(self) -> int:
        return self._feedback_count

    @property
    def cancel_requested(self) -> bool:
        return self._cancel.is_set()

    def add_feedback_callback(self, cb: FeedbackCallback) -> None:
        """``cb(feedback)``, called in the worker's thread."""
        with self._lock:
            self._callbacks.append(cb)

    def cancel(self) -> None:
        """Ask the worker to stop; safe from any thread, any number of times."""
        self._cancel.set()

    def wait(self, timeout: float | None = None) -> ActionResult[R] | None:
        """The result once the goal ends, or None if ``timeout`` (on the clock) ran out."""
        if self._clock.wait(self._done, timeout):
            return self._result
        return None

    def wait_since_sent(self, timeout: float | None) -> ActionResult[R] | None:
        """Like :meth:`wait`, with ``timeout`` counted from when the goal was sent."""
        deadline = None if timeout is None else self.sent_at + timeout
        if self._clock.wait_until(self._done, deadline):
            return self._result
        return None

    # -- used by the worker thread -----------------------------------------------------------
    def _publish(self, feedback: Any) -> None:
        with self._lock:
            self._feedback = feedback
            self._feedback_count += 1
            callbacks = list(self._callbacks)
        for cb in callbacks:
            cb(feedback)

    def _finish(self, result: ActionResult[R]) -> None:
        self._result = result
        self._status = result.status
        self._done.set()

    def __repr__(self) -> str:
        return f"<GoalHandle {self.worker_name}#{self.goal_id} {self._status.value}>"


class GoalContext:
    """What a running goal can do: publish feedback and notice a cancel promptly."""

    def __init__(self, handle: GoalHandle[Any], clock: Clock) -> None:
        self._handle = handle
        self.clock = clock

    @property
    def goal_id(self) -> int:
        return self._handle.goal_id

    @property
    def cancel_requested(self) -> bool:
        return self._handle.cancel_requested

    @property
    def cancel_event(self) -> threading.Event:
        """Set on cancel; pass it to robot motions so they stop promptly too."""
        return self._handle._cancel

    def feedback(self, message: Any) -> None:
        """Publish a feedback message (kept as the handle's latest; callbacks run here)."""
        self._handle._publish(message)

    def check_cancel(self, value: Any = None) -> None:
        """Raise :class:`Canceled` (ending the goal PREEMPTED) if a cancel was requested."""
        if self._handle.cancel_requested:
            raise Canceled(value)

    def sleep(self, seconds: float) -> None:
        """Sleep on the clock; raises :class:`Canceled` as soon as a cancel arrives."""
        if self.clock.wait(self._handle._cancel, seconds):
            raise Canceled()


class Worker(ABC, Generic[G, R]):
    """Serves one goal at a time; a new goal cancels the one still running (as ROS's
    SimpleActionServer does), so the caller never has two motions fighting for the arm."""

    cancel_grace_s = 5.0  # wall seconds a running goal gets to honour a cancel

    def __init__(self, name: str | None = None, clock: Clock | None = None) -> None:
        self.name = name or type(self).__name__
        self.clock: Clock = clock or SystemClock()
        self._lock = threading.Lock()
        self._active: GoalHandle[R] | None = None
        self._next_id = 1

    @abstractmethod
    def run(self, goal: G, ctx: GoalContext) -> R:
        """Do the work for ``goal``; see the module docstring for how it ends."""

    def settle(self) -> None:
        """Called as each goal ends, however it ends, before its result: a worker that
        charges its thinking late (planning work counted as it is done) charges the rest."""

    def start(self, goal: G, feedback_cb: FeedbackCallback | None = None) -> GoalHandle[R]:
        """Start ``goal`` in a new thread and return its handle at once."""
        with self._lock:
            previous = self._active
            if previous is not None and not previous.done.is_set():
                previous.cancel()
                if not previous.done.wait(self.cancel_grace_s):
                    raise WorkerBusyError(
                        f"worker {self.name!r}: goal #{previous.goal_id} ignored its cancel "
                        f"for {self.cancel_grace_s} s; not starting a new goal"
                    )
            handle: GoalHandle[R] = GoalHandle(self.name, self._next_id, goal, self.clock)
            self._next_id += 1
            if feedback_cb is not None:
                handle.add_feedback_callback(feedback_cb)
            self._active = handle
        thread = threading.Thread(
            target=self._serve, args=(handle,), name=f"{self.name}#{handle.goal_id}", daemon=True
        )
        thread.start()
        return handle

    @property
    def active_goal(self) -> GoalHandle[R] | None:
        """The goal running now, if any."""
        handle = self._active
        return handle if handle is not None and not handle.done.is_set() else None

    def _serve(self, handle: GoalHandle[R]) -> None:
        started = self.clock.now()
        handle._status = GoalStatus.ACTIVE
        ctx = GoalContext(handle, self.clock)
        try:
            try:
                value = self.run(handle.goal, ctx)
            finally:
                self.settle()
            result = ActionResult(
                GoalStatus.SUCCEEDED, value, None, None, False, started, self.clock.now()
            )
        except Canceled as exc:
            result = ActionResult(
                GoalStatus.PREEMPTED, exc.value, "cancelled", None, False, started, self.clock.now()
            )
        except Aborted as exc:
            result = ActionResult(
                GoalStatus.ABORTED, exc.value, exc.reason, None, False, started, self.clock.now()
            )
        except BaseException as exc:  # a crash ends the goal ABORTED; nothing is swallowed
            result = ActionResult(
                GoalStatus.ABORTED,
                None,
                f"{type(exc).__name__}: {exc}",
                exc,
                False,
                started,
                self.clock.now(),
            )
        handle._finish(result)
