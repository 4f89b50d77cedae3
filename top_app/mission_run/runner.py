"""``top run``: one mission, start to end, in the simulator; the report and the recording.

The machine runs in a thread of its own so that the main thread can take Ctrl-C: it asks the
machine to preempt (which cancels the running worker, so the arm stops), waits for it, and
still writes the report and flushes the recording. Scoring watches from outside the robot's
software (:mod:`top_app.scoring`).
"""

from __future__ import annotations

import threading
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from actions.toolbox import Toolbox
from states.bin_machine import BIN_FIRST_STATE
from states.context import Bounds, TopContext
from states.top_machine import (
    BIN_PATH,
    FILE_STATES,
    TASK_PATH,
    TOP_FIRST_STATE,
    TOP_PATH,
    TWO_STAGE_PATH,
    build_mission_machine,
)
from states.two_stage_machine import TWO_STAGE_FIRST_STATE
from top_app import interrupts
from top_app.engine import UserData
from top_app.engine.events import MachineEvent
from top_app.mission_run.app import build_app
from top_app.mission_run.report import (
    bin_task_entry,
    task_entry,
    transition_row,
    two_stage_task_entry,
    write_report,
)
from top_app.mission_run.setup import TaskPlan, task_plans
from top_app.mission_run.timing import (
    StateTimes,
    Stopwatch,
    split_between,
    thinking_by_kind,
    thinking_rates,
)
from top_app.missions.loader import Mission
from top_app.scoring import BinTaskScorer, TaskScorer, TwoStageScorer
from top_app.sim.session import SimSession

Printer = Callable[[str], None]
#: wall seconds an interrupted run waits for the robot to stop before it writes and ends
STOP_GRACE_S = 30.0


@dataclass
class RunOptions:
    seed: int | None = None
    report: Path | None = None
    record: Path | None = None
    viewer: bool = False
    connect: str | None = None
    quiet: bool = False
    gui: bool = False
    bounds: Bounds = field(default_factory=Bounds)


@dataclass
class _Book:
    """What the hooks collect while the machine runs."""

    t0: float
    transitions: list[dict[str, Any]] = field(default_factory=list)
    scorers: list[TaskScorer | BinTaskScorer | TwoStageScorer] = field(default_factory=list)
    task_times: list[list[float]] = field(default_factory=list)
    watch: Stopwatch | None = None
    #: per task: the thinking (total, by kind) at its start and end, and its TOP states
    task_marks: list[list[tuple[float, dict[str, float]]]] = field(default_factory=list)
    task_states: list[StateTimes] = field(default_factory=list)
    run_states: StateTimes = field(default_factory=StateTimes)


def _scorer(truth, plan: TaskPlan, mission: Mission) -> TaskScorer | BinTaskScorer | TwoStageScorer:
    """The task's scorer: a bin task's follows the pile's objects into the grid, a two-stage
    task's counts what lies in the returnable box and on the work table."""
    if plan.two_stage_task is not None:
        start = plan.two_stage_task
        return TwoStageScorer(truth, list(plan.candidates), start["into"], start["table"],
                              start["wanted"], TWO_STAGE_FIRST_STATE)  # fmt: skip
    if not plan.is_bin:
        return TaskScorer(truth, list(plan.candidates), plan.then, TOP_FIRST_STATE)
    start = plan.bin_task
    assert start is not None
    table = plan.spec["place_at"]["table"]
    return BinTaskScorer(
        truth, list(plan.candidates), table, list(start["cells"]), start["grid_yaw"],
        start["wanted"], BIN_FIRST_STATE,
    )  # fmt: skip


class MissionRun:
    """Set up once, :meth:`run` once."""

    def __init__(self, mission: Mission, options: RunOptions, recorder=None) -> None:
        self.mission, self.options = mission, options
        self.seed = mission.spec.seed if options.seed is None else options.seed
        self.plans = task_plans(mission)
        self.recorder = recorder
        self.session: SimSession | None = None
        self.tools: Toolbox | None = None
        self.print: Printer = (lambda _msg: None) if options.quiet else print
        #: the robot did not stop within the grace (or a second signal hurried the run): its
        #: thread is left to die with the process
        self.abandoned = False
        self.interrupted_by: str | None = None

    # -- set-up ------------------------------------------------------------------------------
    def _setup(self) -> TopContext:
        app = build_app(self.mission, self.seed, self.options.bounds, gui=self.options.gui)
        self.session, self.tools = app.session, app.tools
        if self.recorder is not None:
            self.recorder.attach(app.ctx, app.tools)
        return app.ctx

    # -- hooks -------------------------------------------------------------------------------
    def _hook(self, book: _Book, runnable: list[TaskPlan]) -> Callable[[MachineEvent], None]:
        truth = self.session.truth if self.session else None

        def hook(event: MachineEvent) -> None:
            split = book.watch.on_event(event) if book.watch is not None else None
            if event.kind != "transition":
                return
            book.transitions.append(transition_row(event, book.t0, split))
            task = event.machine == TASK_PATH
            top = event.machine in (TOP_PATH, BIN_PATH, TWO_STAGE_PATH)
            mark = book.watch.mark() if book.watch is not None else (0.0, {})
            if task and event.state == "PREPARE" and truth is not None:
                plan = runnable[len(book.scorers)]
                book.scorers.append(_scorer(truth, plan, self.mission))
                book.task_times.append([event.time, event.time])
                book.task_marks.append([mark, mark])
                book.task_states.append(StateTimes())
            elif book.scorers and top:
                book.scorers[-1].hook(event)
                if split is not None and event.state is not None:
                    book.task_states[-1].add(event.state, split)
                    book.run_states.add(event.state, split)
            elif book.scorers and task and event.state in FILE_STATES:
                book.scorers[-1].close()
                book.task_times[-1][1] = event.time
                book.task_marks[-1][1] = mark
            if top:
                self.print(
                    f"  t={event.time - book.t0:6.2f}s  {event.state} --{event.outcome}--> "
                    f"{event.target}"
                )

        return hook

    # -- running -----------------------------------------------------------------------------
    def run(self) -> dict[str, Any]:
        """Run the mission; the report as a dict (also written to ``options.report``)."""
        wall0 = time.perf_counter()
        report: dict[str, Any] = {
            "mission": self.mission.spec.name,
            "seed": self.seed,
            "outcome": "failed",
        }
        ud = UserData()
        book = _Book(0.0)
        error: BaseException | None = None
        outcome = "failed"
        runnable = [p for p in self.plans if p.problem is None]
        try:
            ctx = self._setup()
            assert self.session is not None
            machine = build_mission_machine(ctx)
            machine.clock = self.session.robot.clock
            book.t0 = machine.clock.now()
            book.watch = Stopwatch(self.session.robot.thinking)
            machine.add_hook(self._hook(book, runnable))
            if self.recorder is not None:
                self.recorder.watch_machine(machine)
            ud.tasks = [p.for_machine() for p in runnable]
            outcome = self._execute(machine, ud)
        except BaseException as exc:
            error = exc
            outcome = "aborted"
        finally:
            if isinstance(error, KeyboardInterrupt):
                interrupts.ending()
            with interrupts.winding_down():  # no signal cuts the report or the recording short
                report.update(self._summary(ud, book, outcome, wall0, error))
                if self.options.report is not None:
                    write_report(self.options.report, report)
                if self.recorder is not None:
                    self.recorder.close()
                if not self.abandoned:  # else the machine's thread may still use them
                    if self.tools is not None:
                        self.tools.close()
                    if self.session is not None:
                        self.session.close()
        if error is not None and not isinstance(error, KeyboardInterrupt):
            raise error
        return report

    def _execute(self, machine, ud: UserData) -> str:
        """The machine in its own thread; Ctrl-C here preempts it and waits for it to stop.

        The wait is on an Event, not ``Thread.join``: on CPython 3.11 a join interrupted by
        Ctrl-C can leave ``is_alive()`` False while the thread still runs."""
        box: dict[str, Any] = {}
        finished = threading.Event()

        def target() -> None:
            try:
                box["outcome"] = machine.execute(ud)
            except BaseException as exc:  # handed to the main thread
                box["error"] = exc
            finally:
                finished.set()

        thread = threading.Thread(target=target, name="top-mission", daemon=True)
        thread.start()
        try:
            while not finished.wait(0.1):
                pass
        except KeyboardInterrupt:
            self.interrupted_by = interrupts.last_signal() or "SIGINT"
            self.print(f"interrupted ({self.interrupted_by}): stopping the robot")
            with interrupts.winding_down():  # a second signal hurries, it does not raise
                stopped = interrupts.stop_and_wait(finished, machine.request_preempt, STOP_GRACE_S)
            self.abandoned = not stopped
            if self.abandoned:
                interrupts.abandon()
            box.setdefault("outcome", "preempted")
            box["interrupted"] = True
        if "error" in box:
            raise box["error"]
        if box.get("interrupted"):
            raise KeyboardInterrupt
        return box["outcome"]

    def _summary(self, ud, book: _Book, outcome: str, wall0: float, error) -> dict[str, Any]:
        results = ud.get("results", [])
        robot = self.session.robot if self.session is not None else None
        tasks, k = [], 0
        for plan in self.plans:
            if plan.problem is not None:
                tasks.append(task_entry(plan, "failed", None, None))
                continue
            filed = results[k] if k < len(results) else None
            scorer = book.scorers[k] if k < len(book.scorers) else None
            record = filed["record"] if filed else None
            outcome_k = filed["outcome"] if filed else "failed"
            score = None
            if scorer is not None and record is not None:
                score = scorer.finish(record, interrupted=outcome_k == "preempted")
            make_entry = (
                two_stage_task_entry
                if plan.is_two_stage
                else bin_task_entry
                if plan.is_bin
                else task_entry
            )
            entry = make_entry(plan, outcome_k, record, score, book.t0)
            if k < len(book.task_times):
                start, end = book.task_times[k]
                (thought0, kinds0), (thought1, kinds1) = book.task_marks[k]
                if (filed is None or outcome_k == "preempted") and robot is not None:
                    end = robot.now()  # stopped mid-task: it ran until now
                    thought1, kinds1 = book.watch.mark() if book.watch else (thought1, kinds1)
                entry["sim_time_s"] = max(0.0, end - start)
                entry["time"] = {
                    **split_between(start, thought0, end, thought1).as_dict(),
                    "thinking_by_kind": thinking_by_kind(kinds0, kinds1),
                    "by_state": book.task_states[k].as_dict(),
                }
            if outcome_k == "preempted":
                entry["failure"] = "interrupted"
            elif filed is None:
                entry["failure"] = "interrupted" if error is not None else "not run"
            tasks.append(entry)
            k += 1
        ok = all(t["outcome"] == "succeeded" for t in tasks)  # no tasks: nothing failed
        summary: dict[str, Any] = {
            "outcome": "succeeded" if ok and outcome == "succeeded" else "failed",
            "wall_time_s": time.perf_counter() - wall0,
            "sim_time_s": (robot.now() - book.t0) if robot is not None else 0.0,
            "time": self._run_time(book, robot),
            "tasks": tasks,
            "transitions": book.transitions,
        }
        if outcome not in ("succeeded", "failed"):
            summary["ended"] = outcome
        if isinstance(error, KeyboardInterrupt):
            summary["error"] = "interrupted"
            summary["interrupted_by"] = self.interrupted_by or interrupts.last_signal() or "SIGINT"
            summary["robot_stopped"] = not self.abandoned
        elif error is not None:
            summary["error"] = repr(error)
        return summary

    @staticmethod
    def _run_time(book: _Book, robot) -> dict[str, Any]:
        """The whole run's robot time, motion and thinking, by state and by kind of thinking,
        with the rates thinking was charged at."""
        if robot is None:
            return {"motion_s": 0.0, "thinking_s": 0.0, "total_s": 0.0, "rates": thinking_rates()}
        log = robot.thinking
        return {
            **split_between(book.t0, 0.0, robot.now(), log.total_s).as_dict(),
            "thinking_by_kind": log.snapshot(),
            "by_state": book.run_states.as_dict(),
            "rates": thinking_rates(),
        }
