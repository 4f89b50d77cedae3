"""The caller's side of a worker: send a goal, wait with a timeout, cancel."""

from __future__ import annotations

import dataclasses
from typing import Any, Generic, TypeVar

from actions.status import ActionResult
from actions.worker import FeedbackCallback, GoalHandle, Worker

R = TypeVar("R")


class ActionClient(Generic[R]):
    """Talks to one worker. Timeouts are measured on the worker's clock (simulated time in
    the simulator), so "give up after 10 s" means 10 robot seconds however fast we run."""

    def __init__(self, worker: Worker[Any, R]) -> None:
        self.worker = worker
        self._handle: GoalHandle[R] | None = None

    @property
    def handle(self) -> GoalHandle[R] | None:
        """The handle of the last goal sent."""
        return self._handle

    def send_goal(self, goal: Any, feedback_cb: FeedbackCallback | None = None) -> GoalHandle[R]:
        self._handle = self.worker.start(goal, feedback_cb)
        return self._handle

    def wait_for_result(self, timeout: float | None = None) -> ActionResult[R] | None:
        """The last goal's result, or None if it is still running after ``timeout``."""
        if self._handle is None:
            raise RuntimeError(f"client of {self.worker.name!r}: no goal was sent")
        return self._handle.wait(timeout)

    def cancel_goal(self) -> None:
        if self._handle is not None:
            self._handle.cancel()

    def send_goal_and_wait(
        self,
        goal: Any,
        timeout: float | None = None,
        feedback_cb: FeedbackCallback | None = None,
    ) -> ActionResult[R]:
        """Run one goal to its end. On timeout the goal is cancelled, and the result it ends
        with is returned marked ``timed_out`` (with the reason saying so)."""
        handle = self.send_goal(goal, feedback_cb)
        result = handle.wait_since_sent(timeout)
        if result is not None:
            return result
        return finish_after_timeout(handle, timeout, self.worker.cancel_grace_s)


def finish_after_timeout(
    handle: GoalHandle[R], timeout: float | None, grace_s: float
) -> ActionResult[R]:
    """Cancel a goal whose wait ran out and return how it ended, marked as timed out."""
    handle.cancel()
    if not handle.done.wait(grace_s):
        raise TimeoutError(
            f"worker {handle.worker_name!r} goal #{handle.goal_id} timed out after {timeout} s "
            f"and ignored its cancel for {grace_s} s"
        )
    ended = handle.result
    assert ended is not None
    return dataclasses.replace(
        ended, timed_out=True, reason=f"timed out after {timeout} s ({ended.reason or 'ended'})"
    )


def run_worker(
    worker: Worker[Any, R],
    goal: Any,
    timeout: float | None = None,
    feedback_cb: FeedbackCallback | None = None,
) -> ActionResult[R]:
    """Run one worker on its own, as the terminal menu does for single commands."""
    return ActionClient(worker).send_goal_and_wait(goal, timeout, feedback_cb)
