"""The engine tour: a small machine that exercises every container, run by ``top demo``
until the simulated robot exists.

Nothing here pretends to be a robot. A counting worker stands in for real work so the tour can
show, with real transitions: nested machines, an Iterator over a userdata list, a worker
streaming feedback through a WorkerState, and a Concurrence in which a watchdog preempts a
long-running worker (the pattern TOP uses for "stop the arm on collision").
"""

from __future__ import annotations

from typing import Any

from actions import GoalContext, Worker, WorkerState
from top_app.engine import CBState, Concurrence, Iterator, StateMachine


class CountingWorker(Worker[int, int]):
    """Counts ``goal`` ticks of ``tick_s`` seconds, publishing each tick as feedback."""

    def __init__(self, tick_s: float = 0.01) -> None:
        super().__init__(name="counter")
        self.tick_s = tick_s

    def run(self, goal: int, ctx: GoalContext) -> int:
        for tick in range(goal):
            ctx.feedback({"tick": tick + 1, "of": goal})
            ctx.sleep(self.tick_s)
        return goal


def _prepare(ud: Any) -> str:
    ud.items = ["card", "box", "coin"]
    return "ready"


def _report(ud: Any) -> str:
    ud.counted = dict(ud.counts)
    return "done"


def _record(ud: Any) -> str:
    ud.counts = {**ud.counts, ud.item: ud.ticks}
    return "recorded"


def _watchdog(ud: Any, state: CBState) -> str:
    return "preempted" if state.wait(ud.deadline_s) else "deadline"


def build_tour(tick_s: float = 0.01) -> StateMachine:
    """The tour machine: TOUR -> EACH_ITEM (Iterator of PROCESS machines) -> GUARDED -> REPORT."""
    process = StateMachine(
        ["processed"], input_keys=["item", "counts"], output_keys=["counts"], name="PROCESS"
    )
    process.add(
        "COUNT",
        WorkerState(
            CountingWorker(tick_s),
            goal_cb=lambda ud: len(ud.item),
            input_keys=["item"],
            result_key="ticks",
        ),
        {"succeeded": "RECORD", "aborted": "processed"},
    )
    process.add(
        "RECORD",
        CBState(_record, ["recorded"], ["item", "ticks", "counts"], ["counts"]),
        {"recorded": "processed"},
    )

    each = Iterator(
        process,
        items_key="items",
        item_key="item",
        input_keys=["counts"],
        output_keys=["counts"],
        outcomes=["all_done"],
        exhausted_outcome="all_done",
        loop_outcomes=["processed"],
        body_label="PROCESS",
        name="EACH_ITEM",
    )

    guarded = Concurrence(
        ["finished", "stopped_by_watchdog"],
        default_outcome="finished",
        outcome_map={"stopped_by_watchdog": {"WATCHDOG": "deadline"}},
        input_keys=["deadline_s"],
        first_finisher=True,
        name="GUARDED",
    )
    guarded.add("LONG_TASK", WorkerState(CountingWorker(tick_s), goal=10_000))
    guarded.add("WATCHDOG", CBState(_watchdog, ["deadline"], ["deadline_s"]))

    tour = StateMachine(
        ["succeeded", "failed"], input_keys=["deadline_s"], output_keys=["counted"], name="TOUR"
    )
    tour.add(
        "PREPARE", CBState(_prepare, ["ready"], output_keys=["items"]), {"ready": "INIT_COUNTS"}
    )
    tour.add(
        "INIT_COUNTS",
        CBState(lambda ud: setattr(ud, "counts", {}) or "ok", ["ok"], output_keys=["counts"]),
        {"ok": "EACH_ITEM"},
    )
    tour.add("EACH_ITEM", each, {"all_done": "GUARDED"})
    tour.add("GUARDED", guarded, {"finished": "failed", "stopped_by_watchdog": "REPORT"})
    tour.add("REPORT", CBState(_report, ["done"], ["counts"], ["counted"]), {"done": "succeeded"})
    return tour
