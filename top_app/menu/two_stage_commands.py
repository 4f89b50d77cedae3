"""The menu's two-stage commands (seed 000): ``w`` SCAN_WORK_TABLE (one scan of the work
table: the first takes the bare table's picture, each later one counts what lies there
against it) and ``t`` TWO_STAGE_TASK (the TWO_STAGE machine on the mission's first two-stage
task). Both share one two-stage userdata per session, as the single TOP commands share one
task's: a scan after a task counts against that task's background."""

from __future__ import annotations

from states.two_stage_machine import build_two_stage_machine
from states.two_stage_states import ScanTable
from states.two_stage_task import TwoStageRecord
from top_app.engine import UserData
from top_app.menu.runs import one_state_machine, run_machine, say_report
from top_app.menu.session import MenuSession
from top_app.mission_run.setup import task_plans


def _two_stage(s: MenuSession) -> UserData | None:
    """The session's two-stage userdata, started from the mission's first two-stage task."""
    if s.two_stage is not None:
        return s.two_stage
    plans = [p for p in task_plans(s.app.mission) if p.is_two_stage]
    if not plans:
        s.io.say("  the mission has no two-stage task ({pick_from: BIN, two_stage: ...}): "
                 "nothing to do")  # fmt: skip
        return None
    s.two_stage = UserData(TwoStageRecord.start(plans[0].for_machine()))
    return s.two_stage


def scan_work_table(s: MenuSession) -> None:
    """w: the hand camera over the release point; the bare table first, then the count."""
    ud = _two_stage(s)
    if ud is None:
        return
    ctx = s.app.ctx
    wiring = build_two_stage_machine(ctx).remapping_of("SCAN_TABLE")
    machine = one_state_machine("SCAN_TABLE", ScanTable(ctx), s.robot.clock, wiring)
    report = run_machine(s.io, "SCAN_WORK_TABLE", machine, ud, s.robot.clock)
    if report.outcome == "bare":
        report.outcome = "bare: the background for the next scans"
    elif report.outcome == "counted":
        report.outcome = f"counted: {ud.on_table} parts in {len(ud.regions)} regions"
        for k, r in enumerate(ud.regions):
            at = ", ".join(f"{v:.3f}" for v in r["centre"])
            s.io.say(f"  region {k + 1}: [{at}] {r['area_cm2']:.1f} cm2, {r['count']} parts")
    s.last_outcome = say_report(s.io, "SCAN_WORK_TABLE", report)


def two_stage_task(s: MenuSession) -> None:
    """t: the TWO_STAGE machine on the mission's first two-stage task, on a fresh record."""
    s.two_stage = None
    ud = _two_stage(s)
    if ud is None:
        return
    machine = build_two_stage_machine(s.app.ctx)
    machine.clock = s.robot.clock
    report = run_machine(s.io, f"TWO_STAGE_TASK: {ud.bin}", machine, ud, s.robot.clock)
    s.last_outcome = say_report(s.io, "TWO_STAGE_TASK", report)
    s.io.say(f"  delivered {ud.delivered} of {ud.wanted} into {ud.into} (by the wrist's "
             f"weighing) in {ud.grabs} grabs")  # fmt: skip
    if report.outcome != "succeeded" and ud.get("failure"):
        s.io.say(f"  why: {ud.failure}")
