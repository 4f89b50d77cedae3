"""The TOP machine (the thesis's Figure 4.1) and the mission machine that runs it per task.

MISSION iterates over the mission's tasks; each task is a small machine, TASK, that prepares
the task's record, runs TOP as a sub-machine and files the outcome. TOP itself is the thesis's
graph: viewpoint -> find -> pick -> check -> neutral -> drop point -> lay-down or handover,
with its error paths (next viewpoint, neutral and replan, back to the last viewpoint).

The task's userdata is a set of named keys (:mod:`states.task`): each state declares what it
reads and writes, and ``validate()`` checks before a run that every read is written on every
path that reaches it. PICK_OBJECT and MOVE_TO_LAST_VIEWPOINT each count their own tries in a
key they call ``retries``; the remapping here says which of the task's counters that is.
"""

from __future__ import annotations

from typing import Any

from states.bin_machine import BIN_OUTCOMES, build_bin_machine
from states.bin_task import BIN_KEYS, BIN_START_KEYS, BinRecord
from states.context import TopContext
from states.find import FindObject
from states.neutral import GoToNeutral
from states.pick import CheckPick, PickObject
from states.place import Handover, LayDown
from states.task import START_KEYS, TASK_KEYS, TaskRecord
from states.two_stage_machine import TWO_STAGE_OUTCOMES, build_two_stage_machine
from states.two_stage_task import TWO_STAGE_KEYS, TwoStageRecord
from states.viewpoints import MoveToDropPoint, MoveToLastViewpoint, MoveToNextViewpoint
from top_app.engine import CBState, Iterator, StateMachine

TOP_OUTCOMES = ("succeeded", "failed", "aborted")
#: the paths of the task machine and of TOP inside the mission machine, and the states that
#: file a task's outcome: what a hook on the mission machine tells a task's events by
TASK_PATH = "MISSION/EACH_TASK/TASK"
TOP_PATH = f"{TASK_PATH}/TOP"
BIN_PATH = f"{TASK_PATH}/BIN"
TWO_STAGE_PATH = f"{TASK_PATH}/TWO_STAGE"
FILE_STATES = frozenset(
    f"FILE_{kind}{outcome.upper()}"
    for kind in ("", "BIN_", "TWO_STAGE_")
    for outcome in TOP_OUTCOMES
)
TOP_FIRST_STATE = "MOVE_TO_NEXT_VIEWPOINT"


def build_top_machine(ctx: TopContext) -> StateMachine:
    sm = StateMachine(TOP_OUTCOMES, input_keys=START_KEYS, output_keys=TASK_KEYS, name="TOP")
    ab = {"aborted": "aborted"}
    sm.add(
        TOP_FIRST_STATE,
        MoveToNextViewpoint(ctx),
        {
            "reached": "FIND_OBJECT",
            "blocked": "MOVE_TO_NEXT_VIEWPOINT",
            "none_left": "failed",
            **ab,
        },
    )
    sm.add(
        "FIND_OBJECT",
        FindObject(ctx),
        {
            "found": "PICK_OBJECT",
            "found_only": "succeeded",
            "not_found": "MOVE_TO_NEXT_VIEWPOINT",
            **ab,
        },
    )
    sm.add(
        "PICK_OBJECT",
        PickObject(ctx),
        {
            "picked": "CHECK_PICK",
            "no_plan": "MOVE_TO_NEXT_VIEWPOINT",
            "not_there": "MOVE_TO_LAST_VIEWPOINT",
            "collision": "NEUTRAL_AND_REPLAN",
            "failed": "failed",
            **ab,
        },
        remapping={"retries": "pick_retries"},
    )
    sm.add(
        "NEUTRAL_AND_REPLAN", GoToNeutral(ctx), {"done": "PICK_OBJECT", "failed": "failed", **ab}
    )
    sm.add(
        "CHECK_PICK",
        CheckPick(ctx),
        {"holding": "GO_TO_NEUTRAL", "lost": "MOVE_TO_LAST_VIEWPOINT", **ab},
    )
    sm.add(
        "MOVE_TO_LAST_VIEWPOINT",
        MoveToLastViewpoint(ctx),
        {"reached": "FIND_OBJECT", "failed": "failed", **ab},
        remapping={"retries": "find_again"},
    )
    sm.add(
        "GO_TO_NEUTRAL", GoToNeutral(ctx), {"done": "MOVE_TO_DROP_POINT", "failed": "failed", **ab}
    )
    sm.add(
        "MOVE_TO_DROP_POINT",
        MoveToDropPoint(ctx),
        {
            "lay_down": "LAY_DOWN",
            "handover": "HANDOVER",
            "hold": "succeeded",
            "blocked": "failed",
            **ab,
        },
    )
    sm.add("LAY_DOWN", LayDown(ctx), {"placed": "succeeded", "failed": "failed", **ab})
    sm.add("HANDOVER", Handover(ctx), {"handed_over": "succeeded", "failed": "failed", **ab})
    return sm


def _prepare(ud: Any) -> str:
    """The task's start values: a bin task's (``kind: bin``) for BIN, a two-stage task's
    (``kind: two_stage``) for TWO_STAGE, else TOP's."""
    task = ud.task
    if task.get("kind") == "bin":
        start, kind = BinRecord.start(task), "bin"
    elif task.get("kind") == "two_stage":
        start, kind = TwoStageRecord.start(task), "two_stage"
    else:
        start, kind = TaskRecord.start(task["target"], task["then"]), "top"
    for key, value in start.items():
        ud[key] = value
    return kind


def _filer(outcome: str, record_of=TaskRecord.of):
    def file(ud: Any) -> str:
        ud.results = [*ud.results, {"outcome": outcome, "record": record_of(ud)}]
        return "aborted" if outcome == "aborted" else "filed"

    return file


def _file_preempted(local: Any) -> None:
    """A task preempted (Ctrl-C, SIGTERM) still files what it knew: its estimate, its pick and
    why it was failing, as ``preempted``; one preempted before PREPARE has nothing to file."""
    if "target" in local:
        record = TaskRecord.of(local)
    elif "cells" in local:
        record = BinRecord.of(local)
    elif "release_at" in local:
        record = TwoStageRecord.of(local)
    else:
        return
    local["results"] = [*local["results"], {"outcome": "preempted", "record": record}]


def build_task_machine(ctx: TopContext) -> StateMachine:
    task = StateMachine(
        ["filed", "aborted"],
        input_keys=["task", "results"],
        output_keys=["results"],
        name="TASK",
        when_preempted=_file_preempted,
    )
    task.add(
        "PREPARE",
        CBState(
            _prepare,
            ["top", "bin", "two_stage"],
            ["task"],
            tuple(dict.fromkeys(START_KEYS + BIN_START_KEYS + TWO_STAGE_KEYS)),
        ),
        {"top": "TOP", "bin": "BIN", "two_stage": "TWO_STAGE"},
    )
    task.add(
        "TOP",
        build_top_machine(ctx),
        {"succeeded": "FILE_SUCCEEDED", "failed": "FILE_FAILED", "aborted": "FILE_ABORTED"},
    )
    task.add("BIN", build_bin_machine(ctx), {o: f"FILE_BIN_{o.upper()}" for o in BIN_OUTCOMES})
    task.add(
        "TWO_STAGE",
        build_two_stage_machine(ctx),
        {o: f"FILE_TWO_STAGE_{o.upper()}" for o in TWO_STAGE_OUTCOMES},
    )
    for outcome in TOP_OUTCOMES:
        ends = "aborted" if outcome == "aborted" else "filed"
        task.add(
            f"FILE_{outcome.upper()}",
            CBState(_filer(outcome), [ends], [*TASK_KEYS, "results"], ["results"]),
            {ends: ends},
        )
        task.add(
            f"FILE_BIN_{outcome.upper()}",
            CBState(_filer(outcome, BinRecord.of), [ends], [*BIN_KEYS, "results"], ["results"]),
            {ends: ends},
        )
        task.add(
            f"FILE_TWO_STAGE_{outcome.upper()}",
            CBState(
                _filer(outcome, TwoStageRecord.of),
                [ends],
                [*TWO_STAGE_KEYS, "results"],
                ["results"],
            ),
            {ends: ends},
        )
    return task


def _summarise(ud: Any) -> str:
    outcomes = [r["outcome"] for r in ud.results]
    return "succeeded" if all(o == "succeeded" for o in outcomes) else "failed"  # none: done


def build_mission_machine(ctx: TopContext) -> StateMachine:
    """MISSION: every task in ``ud.tasks`` ({"target": label, "then": ...}) through TOP; the
    records end up in ``ud.results``."""
    mission = StateMachine(
        ["succeeded", "failed", "aborted"],
        input_keys=["tasks"],
        output_keys=["results"],
        name="MISSION",
    )
    mission.add(
        "START",
        CBState(lambda ud: setattr(ud, "results", []) or "ok", ["ok"], output_keys=["results"]),
        {"ok": "EACH_TASK"},
    )
    each = Iterator(
        build_task_machine(ctx),
        items_key="tasks",
        item_key="task",
        input_keys=["results"],
        output_keys=["results"],
        outcomes=["done", "aborted"],
        exhausted_outcome="done",
        loop_outcomes=["filed"],
        break_outcomes={"aborted": "aborted"},
        body_label="TASK",
        name="EACH_TASK",
    )
    mission.add("EACH_TASK", each, {"done": "SUMMARY", "aborted": "aborted"})
    mission.add(
        "SUMMARY",
        CBState(_summarise, ["succeeded", "failed"], ["results"]),
        {"succeeded": "succeeded", "failed": "failed"},
    )
    return mission
