"""The menu's bin commands: ``o`` LOOK_INTO_BIN (one look: the pile's objects and its best pick
points) and ``b`` BIN_TASK (the BIN machine on the mission's first bin task)."""

from __future__ import annotations

from actions.bin_look import BinLookGoal
from states.bin_machine import build_bin_machine
from states.bin_task import BinRecord
from top_app.engine import UserData
from top_app.menu.runs import run_machine, run_single_worker, say_report
from top_app.menu.session import MenuSession
from top_app.mission_run.setup import task_plans


def _bin_task(s: MenuSession) -> dict | None:
    plans = [p for p in task_plans(s.app.mission) if p.is_bin]
    if not plans:
        s.io.say("  the mission has no bin task ({pick_from: BIN, ...}): nothing to do")
        return None
    return plans[0].for_machine()


def look_into_bin(s: MenuSession) -> None:
    """o: locate the bin of the mission's first bin task, segment its pile, rank the points."""
    task = _bin_task(s)
    if task is None:
        return
    ctx = s.app.ctx
    gaze = ctx.map.waypoints[task["stand_at"]].gaze_in_map()
    goal = BinLookGoal(task["bin"], ctx.bins[task["bin"]], gaze, task["order"])
    report = run_single_worker(s.io, "LOOK_INTO_BIN", s.app.tools.bin_look, goal, s.robot.clock)
    action = report.value
    if action is not None and action.value is not None and not report.interrupted:
        look = action.value
        report.outcome = f"{look.outcome}: {len(look.objects)} objects"
        for k, cand in enumerate(look.candidates[:3]):
            at = ", ".join(f"{v:.3f}" for v in cand.point)
            s.io.say(f"  pick point {k + 1}: [{at}] score {cand.pick.score:.2f}")
    s.last_outcome = say_report(s.io, "LOOK_INTO_BIN", report)


def bin_task(s: MenuSession) -> None:
    """b: the BIN machine on the mission's first bin task, from where the robot stands."""
    task = _bin_task(s)
    if task is None:
        return
    machine = build_bin_machine(s.app.ctx)
    machine.clock = s.robot.clock
    ud = UserData(BinRecord.start(task))
    report = run_machine(s.io, f"BIN_TASK: {task['bin']}", machine, ud, s.robot.clock)
    s.last_outcome = say_report(s.io, "BIN_TASK", report)
    s.io.say(f"  placed {len(ud.placed)} of {len(ud.cells)} cells")
    if report.outcome != "succeeded" and ud.get("failure"):
        s.io.say(f"  why: {ud.failure}")
