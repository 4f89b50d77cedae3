"""The base of the TOP states: call workers through the action client, cancel them on preempt.

A state may call several workers in turn (a viewpoint move is a drive and a gaze); each call
goes through an :class:`ActionClient`, and a preempt request cancels whichever goal is running,
so Ctrl-C in the menu or a mission abort never leaves the arm moving. A worker that crashed
(its goal ABORTED with an exception) is the machine's ``aborted`` exit: :class:`WorkerCrashed`.
"""

from __future__ import annotations

import threading
from typing import Any

from actions.client import ActionClient
from actions.status import ActionResult, GoalStatus
from actions.worker import GoalHandle, Worker
from states.context import TopContext
from top_app.engine.state import PREEMPTED, State


class WorkerCrashed(Exception):
    """A worker goal ended ABORTED: a bug or a lost worker, not a robot outcome."""


class Preempted(Exception):
    """The state was asked to stop while a worker ran."""


class TopState(State):
    """A state of the TOP machine. Subclasses implement :meth:`step` and return an outcome.

    ``reads`` and ``writes`` are the task keys (:mod:`states.task`) the state reads and
    writes; every state may also write ``failure``, and does when it crashes."""

    def __init__(
        self,
        ctx: TopContext,
        outcomes: tuple[str, ...],
        reads: tuple[str, ...] = (),
        writes: tuple[str, ...] = (),
    ) -> None:
        outputs = (*writes, *(() if "failure" in writes else ("failure",)))
        super().__init__((*outcomes, "aborted"), input_keys=reads, output_keys=outputs)
        self.ctx = ctx
        self._handle: GoalHandle[Any] | None = None
        self._call_lock = threading.Lock()

    # -- running workers ---------------------------------------------------------------------
    def call(self, worker: Worker[Any, Any], goal: Any) -> Any:
        """Run one goal to its end and return its value; raise on crash or preempt."""
        client = ActionClient(worker)
        with self._call_lock:
            if self.preempt_requested:
                raise Preempted()
            handle = client.send_goal(goal, lambda fb: self.ctx.note(worker.name, fb))
            self._handle = handle
        try:
            result: ActionResult[Any] = handle.wait_since_sent(None)  # type: ignore[assignment]
        finally:
            with self._call_lock:
                self._handle = None
        if result.status is GoalStatus.PREEMPTED or self.preempt_requested:
            raise Preempted()
        if result.status is GoalStatus.ABORTED:
            raise WorkerCrashed(f"{worker.name}: {result.reason}")
        return result.value

    def on_preempt(self) -> None:
        with self._call_lock:
            handle = self._handle
        if handle is not None:
            handle.cancel()

    # -- the engine's entry point ------------------------------------------------------------
    def execute(self, ud: Any) -> str:
        try:
            return self.step(ud)
        except Preempted:
            return PREEMPTED
        except WorkerCrashed as crash:
            ud.failure = f"worker crashed: {crash}"
            return "aborted"

    def step(self, ud: Any) -> str:
        """``ud``: the state's view of the task's userdata (its declared keys only)."""
        raise NotImplementedError

    @staticmethod
    def fail(ud: Any, reason: str) -> str:
        ud.failure = reason
        return "failed"
