"""Running states, machines and workers for the menu: through the engine, preemptible, printed.

A single command is a one-state run: the state is wrapped in a small :class:`StateMachine`
whose outcomes are the state's own, so the engine validates it, runs its lifecycle, emits its
transition and forwards a preempt exactly as inside the TOP machine. Every transition is
printed with the robot (simulated) time since the command started.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import Any

from actions.client import run_worker
from actions.worker import Worker
from top_app.engine import PREEMPTED, State, StateMachine, UserData
from top_app.engine.events import MachineEvent
from top_app.menu.io import MenuIO
from top_app.menu.jobs import run_job


@dataclass
class RunReport:
    """How one command ended: ``outcome`` is the machine's, or interrupted / error."""

    outcome: str
    sim_s: float
    wall_s: float
    interrupted: bool = False
    error: BaseException | None = None
    value: Any = None


def one_state_machine(
    label: str, state: State, clock: Any, remapping: dict[str, str] | None = None
) -> StateMachine:
    """``state`` as the only child of a machine that ends with whatever the state returns,
    wired (``remapping``) as in the TOP machine."""
    outcomes = [o for o in state.outcomes if o != PREEMPTED]
    remap = remapping or {}
    inputs = [remap.get(k, k) for k in state.input_keys]
    outputs = [remap.get(k, k) for k in state.output_keys]
    sm = StateMachine(outcomes, input_keys=inputs, output_keys=outputs, name="MENU")
    sm.add(label, state, {o: o for o in outcomes}, remapping=remap)
    sm.clock = clock
    return sm


def transition_printer(io: MenuIO, t0: float):
    def hook(event: MachineEvent) -> None:
        if event.kind == "transition":
            io.say(
                f"  {event.state} --{event.outcome}--> {event.target}   [t={event.time - t0:.2f} s]"
            )

    return hook


def run_machine(
    io: MenuIO, title: str, machine: StateMachine, ud: UserData, clock: Any
) -> RunReport:
    """Execute ``machine`` on the task's userdata ``ud`` in a job thread; Ctrl-C preempts it."""
    t0, wall0 = clock.now(), time.perf_counter()
    machine.add_transition_hook(transition_printer(io, t0))
    job = run_job(lambda: machine.execute(ud), machine.request_preempt, _started(io, title))
    return _report(job, clock.now() - t0, time.perf_counter() - wall0)


def run_single_worker(
    io: MenuIO, title: str, worker: Worker[Any, Any], goal: Any, clock: Any
) -> RunReport:
    """One worker goal through :func:`run_worker`; Ctrl-C cancels the goal."""
    t0, wall0 = clock.now(), time.perf_counter()

    def stop() -> None:
        handle = worker.active_goal
        if handle is not None:
            handle.cancel()

    job = run_job(lambda: run_worker(worker, goal), stop, _started(io, title))
    report = _report(job, clock.now() - t0, time.perf_counter() - wall0)
    if job.ok:
        result = job.value
        report.outcome = result.status.value
        report.value = result
    return report


def _started(io: MenuIO, title: str):
    return lambda: io.say(f"{title} (Ctrl-C stops it)")


def _report(job, sim_s: float, wall_s: float) -> RunReport:
    if job.interrupted:
        outcome = "interrupted" if job.stopped else "interrupted (still stopping)"
        return RunReport(outcome, sim_s, wall_s, interrupted=True, value=job.value)
    if job.error is not None:
        return RunReport("error", sim_s, wall_s, error=job.error)
    return RunReport(str(job.value), sim_s, wall_s, value=job.value)


def say_report(io: MenuIO, title: str, report: RunReport) -> str:
    """Print how ``title`` ended; the one-line summary kept as the last outcome."""
    if report.interrupted:
        io.say("interrupted")
    if report.error is not None:
        io.say(f"  error: {type(report.error).__name__}: {report.error}")
    line = (
        f"{title}: {report.outcome} ({report.sim_s:.2f} s robot time, {report.wall_s:.1f} s wall)"
    )
    io.say(line)
    return line
