"""Action-like workers, tick by tick: a goal in, feedback out, one terminal status, cancel."""

from __future__ import annotations

import threading

import pytest

from actions import (
    Aborted,
    ActionClient,
    GoalContext,
    GoalStatus,
    Worker,
    WorkerState,
    run_worker,
)
from top_app.engine import ManualClock, StateMachine

LIVENESS_S = 5.0  # generous wall-clock bound; a hang fails the test instead of blocking CI


class Stepper(Worker[int, int]):
    """Counts to ``goal``; each step publishes feedback, then waits for the test's go-ahead."""

    def __init__(self, clock: ManualClock | None = None, gated: bool = True) -> None:
        super().__init__(clock=clock)
        self.gated = gated
        self.step_done = threading.Semaphore(0)
        self.go = threading.Semaphore(0)
        self.cancelled_at: int | None = None

    def run(self, goal: int, ctx: GoalContext) -> int:
        for i in range(goal):
            ctx.feedback({"step": i})
            self.step_done.release()
            if self.gated:
                while not self.go.acquire(timeout=0.01):
                    if ctx.cancel_requested:
                        self.cancelled_at = i
                        ctx.check_cancel(value=i)
        return goal


def test_success_publishes_feedback_and_returns_value():
    """A goal runs in its own thread, streams feedback and ends SUCCEEDED with its value."""
    worker = Stepper(gated=False)
    seen: list[dict] = []
    result = run_worker(worker, 3, feedback_cb=seen.append)
    assert result.status is GoalStatus.SUCCEEDED
    assert result.value == 3
    assert seen == [{"step": 0}, {"step": 1}, {"step": 2}]


def test_abort_carries_its_reason():
    """``raise Aborted(reason)`` is a known failure: ABORTED, the reason kept, no exception."""

    class NoIK(Worker[str, None]):
        def run(self, goal: str, ctx: GoalContext) -> None:
            raise Aborted(f"no IK solution for {goal}", value={"tried": 2})

    result = run_worker(NoIK(), "card")
    assert result.status is GoalStatus.ABORTED
    assert result.reason == "no IK solution for card"
    assert result.value == {"tried": 2}
    assert result.error is None


def test_exception_inside_worker_ends_aborted_with_the_error():
    """A crash is not lost: ABORTED, with the exception object and its traceback."""

    class Crash(Worker[int, int]):
        def run(self, goal: int, ctx: GoalContext) -> int:
            return 1 // goal

    result = run_worker(Crash(), 0)
    assert result.status is GoalStatus.ABORTED
    assert isinstance(result.error, ZeroDivisionError)
    assert result.error.__traceback__ is not None
    assert "ZeroDivisionError" in (result.reason or "")


def test_cancel_mid_run_is_prompt_and_preempts():
    """Tick 1 runs, then cancel: the worker stops at its next check, status PREEMPTED."""
    worker = Stepper()
    client = ActionClient(worker)
    handle = client.send_goal(10)
    assert worker.step_done.acquire(timeout=LIVENESS_S)  # tick 0 published
    assert handle.status is GoalStatus.ACTIVE
    client.cancel_goal()
    client.cancel_goal()  # cancelling twice is harmless
    result = handle.done.wait(LIVENESS_S) and handle.result
    assert result and result.status is GoalStatus.PREEMPTED
    assert result.value == 0 and worker.cancelled_at == 0


def test_timeout_on_simulated_time_cancels_the_goal():
    """A 2 s timeout on a ManualClock expires only when simulated time passes 2 s."""
    clock = ManualClock()
    worker = Stepper(clock=clock)
    client = ActionClient(worker)
    outcome: list = []
    waiter = threading.Thread(target=lambda: outcome.append(client.send_goal_and_wait(5, 2.0)))
    waiter.start()
    assert worker.step_done.acquire(timeout=LIVENESS_S)
    clock.advance(1.5)
    waiter.join(0.05)
    assert waiter.is_alive(), "1.5 s of simulated time must not trip a 2 s timeout"
    clock.advance(0.6)
    waiter.join(LIVENESS_S)
    (result,) = outcome
    assert result.timed_out and result.status is GoalStatus.PREEMPTED
    assert "timed out after 2.0 s" in result.reason


def test_two_goals_in_a_row():
    """The same worker serves a second goal after the first ended; goal ids increase."""
    worker = Stepper(gated=False)
    client = ActionClient(worker)
    first = client.send_goal_and_wait(2)
    h1 = client.handle
    second = client.send_goal_and_wait(4)
    assert (first.value, second.value) == (2, 4)
    assert client.handle.goal_id == h1.goal_id + 1


def test_new_goal_cancels_the_running_one():
    """One goal at a time: starting a new goal preempts the one still running."""
    worker = Stepper()
    client = ActionClient(worker)
    old = client.send_goal(10)
    assert worker.step_done.acquire(timeout=LIVENESS_S)
    new = client.send_goal(1)
    assert old.result is not None and old.result.status is GoalStatus.PREEMPTED
    worker.go.release()
    assert new.wait(LIVENESS_S).value == 1


class TestWorkerState:
    """The SimpleActionState counterpart: status -> outcome, preempt -> cancel."""

    def test_default_mapping_and_result_key(self):
        """SUCCEEDED becomes ``succeeded`` and the value lands in userdata."""
        sm = StateMachine(["done", "failed"], output_keys=["count"], name="TOP")
        sm.add(
            "COUNT",
            WorkerState(Stepper(gated=False), goal=3, result_key="count"),
            {"succeeded": "done", "aborted": "failed"},
        )
        ud: dict = {}
        assert sm.execute(ud) == "done"
        assert ud == {"count": 3}

    def test_result_cb_chooses_the_outcome(self):
        """A known problem reported in the result picks its own outcome (thesis: not found)."""

        class Find(Worker[str, dict]):
            def run(self, goal: str, ctx: GoalContext) -> dict:
                return {"found": False, "instead": ["coin"]}

        state = WorkerState(
            Find(),
            goal="card",
            outcomes=["found", "not_found", "aborted"],
            result_cb=lambda ud, r: "found" if r.value["found"] else "not_found",
        )
        sm = StateMachine(["ok", "next_viewpoint", "failed"], name="TOP")
        sm.add("FIND", state, {"found": "ok", "not_found": "next_viewpoint", "aborted": "failed"})
        assert sm.execute() == "next_viewpoint"
        assert state.last_result.value["instead"] == ["coin"]

    def test_timeout_outcome(self):
        """A state timeout cancels the goal and returns ``timeout`` when declared."""
        clock = ManualClock()
        worker = Stepper(clock=clock)
        sm = StateMachine(["ok", "late"], name="TOP", clock=clock)
        sm.add(
            "MOVE",
            WorkerState(
                worker, goal=5, timeout_s=1.0, outcomes=["succeeded", "aborted", "timeout"]
            ),
            {"succeeded": "ok", "aborted": "late", "timeout": "late"},
        )
        outcome: list[str] = []
        runner = threading.Thread(target=lambda: outcome.append(sm.execute()))
        runner.start()
        assert worker.step_done.acquire(timeout=LIVENESS_S)
        clock.advance(1.0)
        runner.join(LIVENESS_S)
        assert outcome == ["late"]

    def test_preempting_the_state_cancels_its_worker(self):
        """Preempt while the worker runs: the goal is cancelled and has ended when the
        machine returns ``preempted``, so no motion is left running behind it."""
        worker = Stepper()
        state = WorkerState(worker, goal=100)
        sm = StateMachine(["succeeded", "aborted"], name="TOP")
        sm.add("ARM", state, {"succeeded": "succeeded", "aborted": "aborted"})
        outcome: list[str] = []
        runner = threading.Thread(target=lambda: outcome.append(sm.execute()))
        runner.start()
        assert worker.step_done.acquire(timeout=LIVENESS_S)
        assert sm.active_path == "TOP/ARM"
        sm.request_preempt()
        runner.join(LIVENESS_S)
        assert outcome == ["preempted"]
        assert state.last_result.status is GoalStatus.PREEMPTED
        assert worker.active_goal is None


@pytest.mark.parametrize("status", [GoalStatus.SUCCEEDED, GoalStatus.ABORTED])
def test_result_to_dict_is_plain_data(status):
    """Results go into reports as JSON-safe dicts."""
    import json

    class Fixed(Worker[None, list]):
        def run(self, goal: None, ctx: GoalContext) -> list:
            if status is GoalStatus.ABORTED:
                raise Aborted("blocked")
            return [1, 2]

    data = run_worker(Fixed(), None).to_dict()
    assert json.loads(json.dumps(data))["status"] == status.value
