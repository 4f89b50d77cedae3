"""The menu's commands, one function per letter of the thesis's terminal menu.

Robot commands run through the engine (a one-state machine on the session's shared task run,
or the whole TOP machine) or through ``run_worker``, in a job thread so Ctrl-C preempts them.
Each prints its transitions, its result in robot (simulated) seconds, and keeps a one-line
summary as the session's last outcome.
"""

from __future__ import annotations

from collections.abc import Callable

from actions.gaze import GazeGoal
from states.base import TopState
from states.context import TopContext
from states.find import FindObject
from states.neutral import GoToNeutral
from states.pick import PickObject
from states.place import Handover, LayDown
from states.top_machine import build_top_machine
from top_app.menu.bin_commands import bin_task, look_into_bin
from top_app.menu.info import describe_find, info_lines
from top_app.menu.map_editor import MapEditor
from top_app.menu.parsing import parse_point
from top_app.menu.runs import (
    RunReport,
    one_state_machine,
    run_machine,
    run_single_worker,
    say_report,
)
from top_app.menu.session import MenuSession
from top_app.menu.settings import settings_menu
from top_app.menu.two_stage_commands import scan_work_table, two_stage_task

Command = Callable[[MenuSession], None]


def _suction_line(s: MenuSession) -> str:
    r = s.robot.suction()
    return (
        f"  suction {'on' if r.commanded else 'off'}, pressure sensor "
        f"{'true' if r.sucked else 'false'}, vacuum {r.vacuum:.2f}"
    )


def _single(
    s: MenuSession,
    title: str,
    label: str,
    make: Callable[[TopContext], TopState],
    good: tuple[str, ...],
) -> RunReport:
    """Run one state on the shared task userdata, wired as in the TOP machine, and print how
    it went."""
    clock = s.robot.clock
    wiring = build_top_machine(s.app.ctx).remapping_of(label)
    machine = one_state_machine(label, make(s.app.ctx), clock, wiring)
    report = run_machine(s.io, f"{title}: running {label}", machine, s.task, clock)
    s.last_outcome = say_report(s.io, title, report)
    if not report.interrupted and report.error is None and report.outcome not in good:
        s.io.say(f"  why: {s.task.failure or 'no reason recorded'}")
    return report


def start_statemachine(s: MenuSession) -> None:
    """s: the whole TOP machine for the current target and after-pick action."""
    task = s.new_task()
    clock = s.robot.clock
    machine = build_top_machine(s.app.ctx)
    machine.clock = clock
    s.last_looks.clear()
    title = f"START_STATEMACHINE: {task.target}, then {task.then}"
    report = run_machine(s.io, title, machine, task, clock)
    s.task = task  # INFO shows its detections; PICK_UP may use its find
    s.last_outcome = say_report(s.io, "START_STATEMACHINE", report)
    if task.failure and report.outcome != "succeeded":
        s.io.say(f"  why: {task.failure}")


def find_object(s: MenuSession) -> None:
    """f: one look (two, head lowered, if needed) for the target; a new find, new retries."""
    task = s.task
    task.pick_retries = task.find_again = task.blocked = 0
    s.last_looks.clear()
    report = _single(s, "FIND_OBJECT", "FIND_OBJECT", FindObject, ("found", "found_only"))
    if task.get("find") is not None and not report.interrupted:
        s.io.say(f"  {describe_find(task.find)}")


def pick_up(s: MenuSession) -> None:
    """p: pick what the last FIND_OBJECT found."""
    find = s.task.get("find")
    if find is None or not find.found:
        why = "no FIND_OBJECT yet" if find is None else f"the last find did not find {find.label}"
        s.io.say(f"PICK_UP: nothing to pick ({why}); run FIND_OBJECT (f) first")
        return
    _single(s, "PICK_UP", "PICK_OBJECT", PickObject, ("picked",))
    s.io.say(_suction_line(s))


def lay_down(s: MenuSession) -> None:
    """l: put the held object into the storage box (found by its marker)."""
    _single(s, "LAY_DOWN", "LAY_DOWN", LayDown, ("placed",))
    s.io.say(_suction_line(s))


def handover(s: MenuSession) -> None:
    """h: hold the object out and wait for a person to take it (up to the handover timeout)."""
    if not s.robot.suction().sucked:
        s.io.say("HANDOVER: note: the pressure sensor reads false, nothing seems to be held")
    s.io.say(f"  waiting up to {s.app.ctx.bounds.handover_timeout_s:g} s for a person")
    _single(s, "HANDOVER", "HANDOVER", Handover, ("handed_over",))
    s.io.say(_suction_line(s))


def return_to_neutral(s: MenuSession) -> None:
    """n: fold the arm to its carrying pose."""
    _single(s, "RETURN_TO_NEUTRAL", "GO_TO_NEUTRAL", GoToNeutral, ("done",))


def gaze_at_point(s: MenuSession) -> None:
    """g: turn the head to a point of the map frame (the gaze worker on its own)."""
    text = s.io.read("  gaze at x y z (map frame, m): ")
    if not text:
        s.io.say("GAZE_AT_POINT: no point given")
        return
    point = parse_point(text, "gaze point")
    title = f"GAZE_AT_POINT: {point}"
    report = run_single_worker(s.io, title, s.app.tools.gaze, GazeGoal(point), s.robot.clock)
    action = report.value  # the worker's ActionResult, when the goal ran to its end
    if action is not None and not report.interrupted:
        move = action.value
        report.outcome = move.outcome if move is not None else action.status.value.lower()
        reason = (move.reason if move is not None else "") or action.reason or ""
        if reason:
            report.outcome += f" ({reason})"
    s.last_outcome = say_report(s.io, "GAZE_AT_POINT", report)


def activate_suction(s: MenuSession) -> None:
    s.robot.set_suction(True)
    s.last_outcome = "ACTIVATE_SUCTION: on"
    s.io.say("ACTIVATE_SUCTION: done")
    s.io.say(_suction_line(s))


def deactivate_suction(s: MenuSession) -> None:
    s.robot.set_suction(False)
    s.last_outcome = "DEACTIVATE_SUCTION: off"
    s.io.say("DEACTIVATE_SUCTION: done")
    s.io.say(_suction_line(s))


def map_settings(s: MenuSession) -> None:
    MapEditor(s.io, s.draft, s.robot.base_pose, s.use_map).loop()


def settings(s: MenuSession) -> None:
    settings_menu(s.io, s.settings, s.use_settings)


def info(s: MenuSession) -> None:
    s.io.say("\n".join(info_lines(s)))


COMMANDS: dict[str, tuple[str, Command]] = {
    "s": ("START_STATEMACHINE", start_statemachine),
    "f": ("FIND_OBJECT", find_object),
    "p": ("PICK_UP", pick_up),
    "l": ("LAY_DOWN", lay_down),
    "g": ("GAZE_AT_POINT", gaze_at_point),
    "a": ("ACTIVATE_SUCTION", activate_suction),
    "d": ("DEACTIVATE_SUCTION", deactivate_suction),
    "n": ("RETURN_TO_NEUTRAL", return_to_neutral),
    "h": ("HANDOVER", handover),
    "m": ("MAP_SETTINGS", map_settings),
    "c": ("SETTINGS", settings),
    "i": ("INFO", info),
    "o": ("LOOK_INTO_BIN", look_into_bin),
    "b": ("BIN_TASK", bin_task),
    "w": ("SCAN_WORK_TABLE", scan_work_table),
    "t": ("TWO_STAGE_TASK", two_stage_task),
}
