"""WorkerState: a state that runs one worker goal, like SMACH's SimpleActionState.

It maps the goal's status and result to the state's outcomes, and cancels the worker when the
state is preempted, then waits for the worker to stop, so a preempted machine never leaves an
arm moving behind it.
"""

from __future__ import annotations

import threading
from collections.abc import Callable, Iterable
from typing import Any

from actions.client import ActionClient, finish_after_timeout
from actions.status import ActionResult, GoalStatus
from actions.worker import GoalHandle, Worker
from top_app.engine.state import PREEMPTED, State

GoalCallback = Callable[[Any], Any]
ResultCallback = Callable[[Any, ActionResult[Any]], "str | None"]

_DEFAULT_OUTCOMES = {
    GoalStatus.SUCCEEDED: "succeeded",
    GoalStatus.ABORTED: "aborted",
    GoalStatus.PREEMPTED: PREEMPTED,
}


class WorkerState(State):
    """Send a goal, wait for the result, return an outcome.

    ``goal`` is a fixed goal or ``goal_cb(ud) -> goal``. ``result_cb(ud, result)`` may return an
    outcome (or None for the default mapping: SUCCEEDED -> ``succeeded``, ABORTED -> ``aborted``,
    PREEMPTED -> ``preempted``; a timeout -> ``timeout`` if declared, else ``aborted``).
    ``result_key`` stores the result's value in userdata (it becomes an output key).
    """

    def __init__(
        self,
        worker: Worker[Any, Any] | ActionClient[Any],
        *,
        goal: Any = None,
        goal_cb: GoalCallback | None = None,
        result_cb: ResultCallback | None = None,
        outcomes: Iterable[str] = ("succeeded", "aborted"),
        input_keys: Iterable[str] = (),
        output_keys: Iterable[str] = (),
        result_key: str | None = None,
        timeout_s: float | None = None,
        feedback_cb: Callable[[Any], None] | None = None,
    ) -> None:
        outputs = tuple(output_keys)
        if result_key is not None and result_key not in outputs:
            outputs = (*outputs, result_key)
        super().__init__(outcomes, input_keys, outputs)
        self.client = worker if isinstance(worker, ActionClient) else ActionClient(worker)
        self._goal = goal
        self._goal_cb = goal_cb
        self._result_cb = result_cb
        self._result_key = result_key
        self._timeout = timeout_s
        self._feedback_cb = feedback_cb
        self._handle: GoalHandle[Any] | None = None
        self._handle_lock = threading.Lock()
        self.last_result: ActionResult[Any] | None = None

    def on_preempt(self) -> None:
        with self._handle_lock:
            handle = self._handle
        if handle is not None:
            handle.cancel()

    def execute(self, ud: Any) -> str:
        goal = self._goal_cb(ud) if self._goal_cb is not None else self._goal
        with self._handle_lock:
            if self.preempt_requested:
                return PREEMPTED
            handle = self.client.send_goal(goal, self._feedback_cb)
            self._handle = handle
        try:
            result = handle.wait_since_sent(self._timeout)
            if result is None:
                result = finish_after_timeout(
                    handle, self._timeout, self.client.worker.cancel_grace_s
                )
        finally:
            with self._handle_lock:
                self._handle = None
        self.last_result = result
        if self._result_key is not None and result.value is not None:
            ud[self._result_key] = result.value
        if self.preempt_requested:
            return PREEMPTED
        if self._result_cb is not None:
            outcome = self._result_cb(ud, result)
            if outcome is not None:
                return outcome
        if result.timed_out:
            return "timeout" if "timeout" in self.outcomes else "aborted"
        return _DEFAULT_OUTCOMES[result.status]

    def describe(self) -> dict[str, Any]:
        data = super().describe()
        data["worker"] = self.client.worker.name
        return data
