"""Every edge of the TOP machine (the thesis's Figure 4.1) and every retry bound, walked with
scripted workers: each test scripts what the workers return and asserts the exact path of
states the machine takes, as py_trees' tests assert tick by tick."""

from __future__ import annotations

from types import SimpleNamespace
from typing import Any

import numpy as np
import pytest
from scripted import Scripted, StubRobot, context, drives, outcome

from states.task import TaskRecord
from states.top_machine import build_top_machine
from top_app.engine import UserData
from top_app.engine.events import EventLog
from top_app.robot.types import Pose2D

PLACED = [
    "FIND_OBJECT:found",
    "PICK_OBJECT:picked",
    "CHECK_PICK:holding",
    "GO_TO_NEUTRAL:done",
    "MOVE_TO_DROP_POINT:lay_down",
    "LAY_DOWN:placed",
]


def found(x: float = 1.0) -> SimpleNamespace:
    estimate = SimpleNamespace(position=np.array([x, 0.2, 0.72]))
    return outcome(
        "found",
        found=True,
        estimate=estimate,
        frame=object(),
        detection=None,
        table=None,
        detection_wall_s=0.01,
        standpoint=None,
        unseen_at=None,
        instead=[],
    )


def not_found(instead: tuple[str, ...] = (), standpoint: Any = None) -> SimpleNamespace:
    return outcome(
        "not_found",
        found=False,
        estimate=None,
        detection_wall_s=0.01,
        standpoint=standpoint,
        unseen_at=None if standpoint is None else (1.0, 0.5, 0.72),
        instead=list(instead),
    )


class Rig:
    """The machine with scripted workers; unscripted moves (neutral, gaze, base) succeed."""

    def __init__(self, views: tuple[str, ...] = ("home",), **scripts: list) -> None:
        self.robot = StubRobot()
        many = [outcome("succeeded")] * 30
        defaults = {"neutral": many, "gaze": many, "base": [drives(self.robot)] * 30}
        self.w = {
            name: Scripted(name, *scripts.get(name, defaults.get(name, [])))
            for name in ("find", "pick", "neutral", "gaze", "base", "lay_down", "handover")
        }
        self.ctx = context(self.robot, views, **self.w)

    def seals(self, sealed: bool = True, moves_to: Pose2D | None = None) -> Any:
        """A pick that leaves the cup sealed or not, as the pressure sensor will read (and
        the base where the whole-body motion took it)."""

        def pick(goal: Any) -> SimpleNamespace:
            self.robot.sucked = sealed
            if moves_to is not None:
                self.robot.pose = moves_to
            return outcome("picked", sucked=sealed)

        return pick

    def run(self, then: str = "lay_down") -> tuple[str, UserData, list[str]]:
        machine = build_top_machine(self.ctx)
        log = EventLog()
        machine.add_transition_hook(log)
        ud = UserData(TaskRecord.start("card", then))
        ends = machine.execute(ud)
        path = [f"{state.rsplit('/', 1)[-1]}:{out}" for state, out, _ in log.transitions()]
        return ends, ud, path


def reached(first: str = "MOVE_TO_NEXT_VIEWPOINT") -> list[str]:
    return [f"{first}:reached"]


# -- the way through ----------------------------------------------------------------------------
def test_find_pick_check_neutral_drop_lay_down() -> None:
    rig = Rig(find=[found()], lay_down=[outcome("placed")])
    rig.w["pick"].results = [rig.seals()]
    ends, run, path = rig.run()
    assert ends == "succeeded" and run.failure is None
    assert path == reached() + PLACED
    assert [g.pose.x for g in rig.w["base"].goals] == [1.0]  # home is where it stands


def test_handover_ends_at_the_handover_point() -> None:
    rig = Rig(find=[found()], handover=[outcome("handed_over")])
    rig.w["pick"].results = [rig.seals()]
    ends, _, path = rig.run("handover")
    assert ends == "succeeded"
    assert path[-2:] == ["MOVE_TO_DROP_POINT:handover", "HANDOVER:handed_over"]
    assert rig.w["base"].goals[-1].meets_person  # the drive leaves the person's space out


def test_hold_ends_holding_after_neutral_and_a_find_only_task_after_the_find() -> None:
    rig = Rig(find=[found()])
    rig.w["pick"].results = [rig.seals()]
    ends, _, path = rig.run("hold")
    assert ends == "succeeded" and path[-1] == "MOVE_TO_DROP_POINT:hold"
    rig = Rig(find=[found()])
    ends, _, path = rig.run("find")
    assert ends == "succeeded" and path == [*reached(), "FIND_OBJECT:found_only"]
    assert rig.w["pick"].goals == []


# -- the thesis's error paths ---------------------------------------------------------------------
def test_a_grasp_that_did_not_hold_is_found_again_from_the_last_viewpoint() -> None:
    rig = Rig(find=[found(), found(1.05)], lay_down=[outcome("placed")])
    rig.w["pick"].results = [rig.seals(False), rig.seals(True)]
    ends, run, path = rig.run()
    assert ends == "succeeded" and run.find_again == 1 and run.misses == ("no_seal",)
    lost = ["FIND_OBJECT:found", "PICK_OBJECT:picked", "CHECK_PICK:lost"]
    assert path == reached() + lost + ["MOVE_TO_LAST_VIEWPOINT:reached"] + PLACED
    assert [g.estimate.position[0] for g in rig.w["pick"].goals] == [1.0, 1.05]


def test_grasps_that_never_hold_end_as_no_seal_after_the_bound() -> None:
    rig = Rig(find=[found()] * 5)
    rig.w["pick"].results = [rig.seals(False)] * 5
    ends, run, path = rig.run()
    tries = rig.ctx.bounds.find_again + 1
    assert ends == "failed" and len(rig.w["pick"].goals) == tries
    assert path[-1] == "MOVE_TO_LAST_VIEWPOINT:failed"
    assert run.failure == f"no_seal: the grasp did not hold after {tries} picks"


def test_nothing_under_the_hover_is_ruled_out_and_found_again() -> None:
    rig = Rig(find=[found(), found(1.1)], lay_down=[outcome("placed")])
    rig.w["pick"].results = [outcome("not_there", reason="hand camera: no card"), rig.seals()]
    ends, _run, path = rig.run()
    assert ends == "succeeded"
    assert path[:4] == [
        *reached(),
        "FIND_OBJECT:found",
        "PICK_OBJECT:not_there",
        "MOVE_TO_LAST_VIEWPOINT:reached",
    ]
    again = rig.w["find"].goals[1]
    assert again.ruled_out == ((1.0, 0.2, 0.72),)  # the find passes over that place


def test_a_collision_stop_is_neutral_and_replan_then_picked() -> None:
    stop = outcome("collision", reason="contact", sucked=False)
    rig = Rig(find=[found(), found(1.02)])
    rig.w["pick"].results = [stop, rig.seals()]
    ends, run, path = rig.run("hold")
    assert ends == "succeeded" and run.pick_retries == 1
    assert path[2:5] == ["PICK_OBJECT:collision", "NEUTRAL_AND_REPLAN:done", "PICK_OBJECT:picked"]
    # the pick again looks first, from where the robot stands after the fold
    assert rig.w["pick"].goals[1].estimate.position[0] == 1.02


def test_collision_stops_are_bounded() -> None:
    stops = [outcome("aborted", reason=f"fault {k}", sucked=False) for k in range(5)]
    rig = Rig(find=[found()] * 5, pick=stops)
    ends, run, path = rig.run()
    bound = rig.ctx.bounds.pick_retries
    assert ends == "failed" and path[-1] == "PICK_OBJECT:failed"
    assert path.count("NEUTRAL_AND_REPLAN:done") == bound
    assert run.failure == f"aborted: fault {bound} (after {bound} retries)"


def test_no_plan_tries_the_suggested_standpoint_then_the_next_viewpoint() -> None:
    stand = Pose2D(1.4, 0.6, 3.0)
    no_plan = outcome("no_plan", reason="no_ik", standpoint=stand)
    rig = Rig(views=("home", "side"), find=[found()] * 4, pick=[no_plan] * 4)
    ends, run, path = rig.run()
    assert ends == "failed"
    # home, then the standpoints (bounded), then side, then none left
    tries = ["MOVE_TO_NEXT_VIEWPOINT:reached", "FIND_OBJECT:found", "PICK_OBJECT:no_plan"]
    assert path == tries * (2 + rig.ctx.bounds.standpoints) + ["MOVE_TO_NEXT_VIEWPOINT:none_left"]
    # the second standpoint is where the robot already stands: no drive, a fresh look
    assert [(g.pose.x, g.name) for g in rig.w["base"].goals] == [
        (1.4, "standpoint 1"),
        (0.6, "side"),
    ]
    assert run.failure == "no_plan: no_ik"


def test_a_find_that_did_not_see_the_whole_top_asks_for_a_standpoint() -> None:
    stand = Pose2D(0.9, -0.5, 1.5)
    rig = Rig(find=[not_found(standpoint=stand), found()])
    rig.w["pick"].results = [rig.seals()]
    ends, run, path = rig.run("hold")
    assert ends == "succeeded" and run.standpoints_tried == 1
    assert path[:3] == [*reached(), "FIND_OBJECT:not_found", "MOVE_TO_NEXT_VIEWPOINT:reached"]
    gaze = rig.w["gaze"].goals[-1].point  # looks from there at the part not seen
    assert np.allclose(gaze, (1.0, 0.5, 0.72))


def test_nothing_found_at_any_viewpoint_says_what_was_seen_instead() -> None:
    rig = Rig(views=("home", "side"), find=[not_found(), not_found(("coin",))])
    ends, run, path = rig.run()
    assert ends == "failed" and run.failure == "not_found (saw coin)"
    assert path == [
        "MOVE_TO_NEXT_VIEWPOINT:reached",
        "FIND_OBJECT:not_found",
        "MOVE_TO_NEXT_VIEWPOINT:reached",
        "FIND_OBJECT:not_found",
        "MOVE_TO_NEXT_VIEWPOINT:none_left",
    ]


def test_a_blocked_viewpoint_is_passed_for_the_next() -> None:
    rig = Rig(views=("side", "home"), find=[found()], base=[outcome("blocked", reason="chair")])
    ends, run, path = rig.run("find")
    assert ends == "succeeded" and run.blocked == 1
    assert path[:2] == ["MOVE_TO_NEXT_VIEWPOINT:blocked", "MOVE_TO_NEXT_VIEWPOINT:reached"]


def test_a_drive_fault_is_planned_again_once() -> None:
    fault = outcome("aborted", reason="controller fault")
    rig = Rig(views=("side",), find=[found()])
    rig.w["base"].results = [fault, drives(rig.robot)]
    ends, _, _ = rig.run("find")
    assert ends == "succeeded" and len(rig.w["base"].goals) == 2
    rig = Rig(views=("side",), base=[fault] * 5)
    ends, run, _path = rig.run("find")
    assert ends == "failed" and len(rig.w["base"].goals) == 1 + rig.ctx.bounds.drive_faults
    assert run.failure == "viewpoint side blocked (aborted: controller fault)"


@pytest.mark.parametrize("state", ["GO_TO_NEUTRAL", "NEUTRAL_AND_REPLAN"])
def test_a_fold_that_fails_ends_the_task(state: str) -> None:
    failed = outcome("no_plan", reason="start in collision")
    rig = Rig(find=[found()] * 2)
    stop = outcome("collision", reason="contact", sucked=False)
    rig.w["pick"].results = [stop] if state == "NEUTRAL_AND_REPLAN" else [rig.seals()]
    rig.w["neutral"].results = [failed]
    ends, run, path = rig.run()
    assert ends == "failed" and path[-1] == f"{state}:failed"
    assert run.failure == "go to neutral: no_plan (start in collision)"


def test_a_blocked_drop_point_ends_the_task_holding() -> None:
    rig = Rig(find=[found()], base=[outcome("blocked", reason="a box on the way")])
    rig.w["pick"].results = [rig.seals()]
    ends, run, path = rig.run()
    assert ends == "failed" and path[-1] == "MOVE_TO_DROP_POINT:blocked"
    assert run.failure == "could not reach drop (blocked: a box on the way)"


@pytest.mark.parametrize(
    ("then", "worker", "result", "failure"),
    [
        ("lay_down", "lay_down", "still_attached", "lay_down: still_attached (scripted)"),
        ("handover", "handover", "timeout", "handover: timeout (scripted)"),
    ],
)
def test_a_place_that_fails_ends_the_task(then, worker, result, failure) -> None:
    rig = Rig(find=[found()], **{worker: [outcome(result, reason="scripted")]})
    rig.w["pick"].results = [rig.seals()]
    ends, run, path = rig.run(then)
    assert ends == "failed" and path[-1] == f"{worker.upper()}:failed"
    assert run.failure == failure


def test_a_worker_that_crashed_is_the_machines_aborted_exit() -> None:
    def crash(goal: Any) -> None:
        raise RuntimeError("detector lost")

    rig = Rig(find=[crash])
    ends, run, path = rig.run()
    assert ends == "aborted" and path[-1] == "FIND_OBJECT:aborted"
    assert run.failure == "worker crashed: find: RuntimeError: detector lost"


def test_blocked_viewpoints_are_bounded() -> None:
    """However many viewpoints a map has, a task gives up after ``blocked_viewpoints``."""
    rig = Rig(views=("side",) * 9, base=[outcome("blocked", reason="chair")] * 9)
    ends, run, path = rig.run()
    bound = rig.ctx.bounds.blocked_viewpoints
    assert ends == "failed" and run.blocked == bound
    assert path == ["MOVE_TO_NEXT_VIEWPOINT:blocked"] * bound + ["MOVE_TO_NEXT_VIEWPOINT:none_left"]
    assert run.failure == "viewpoint side blocked (blocked: chair)"


def test_a_fold_fault_is_planned_again_once() -> None:
    fault = outcome("aborted", reason="controller fault")
    rig = Rig(find=[found()], neutral=[fault, outcome("succeeded")])
    rig.w["pick"].results = [rig.seals()]
    ends, _, path = rig.run("hold")
    assert ends == "succeeded" and "GO_TO_NEUTRAL:done" in path
    rig = Rig(find=[found()], neutral=[fault] * 5)
    rig.w["pick"].results = [rig.seals()]
    ends, run, path = rig.run("hold")
    assert ends == "failed" and path[-1] == "GO_TO_NEUTRAL:failed"
    assert len(rig.w["neutral"].goals) == 1 + rig.ctx.bounds.drive_faults
    assert run.failure == "go to neutral: aborted (controller fault)"


def test_the_way_back_blocked_is_replaced_by_another_viewpoint() -> None:
    """After a lost grasp at side (the whole-body pick moved the base), the way back there
    is blocked: home will do."""
    rig = Rig(views=("side", "home"), find=[found(), found()], lay_down=[outcome("placed")])
    rig.w["pick"].results = [rig.seals(False, moves_to=Pose2D(0.8, -0.5, 1.0)), rig.seals(True)]
    rig.w["base"].results = [
        drives(rig.robot),  # to side
        outcome("blocked", reason="a person"),  # back to side, after the fold
        drives(rig.robot),  # home instead
        drives(rig.robot),  # the drop point
    ]
    rig.robot.pose = Pose2D(0.3, 0.3, 0.0)  # starts elsewhere, so every drive is driven
    ends, run, path = rig.run()
    assert ends == "succeeded" and run.last_viewpoint == "home"
    assert [g.name for g in rig.w["base"].goals] == ["side", "side", "home", "drop"]
    assert "MOVE_TO_LAST_VIEWPOINT:reached" in path


def test_no_way_back_to_any_viewpoint_ends_the_task() -> None:
    rig = Rig(views=("side",), find=[found()])
    rig.w["pick"].results = [rig.seals(False, moves_to=Pose2D(0.8, -0.5, 1.0))]
    rig.w["base"].results = [drives(rig.robot), outcome("blocked", reason="scripted")]
    rig.robot.pose = Pose2D(0.3, 0.3, 0.0)
    ends, run, path = rig.run()
    assert ends == "failed" and path[-1] == "MOVE_TO_LAST_VIEWPOINT:failed"
    assert run.failure == (
        "could not return to viewpoint side, nor reach another: side (blocked: scripted)"
    )


def test_an_object_lost_in_the_fold_ends_the_task_before_the_drive() -> None:
    """The pressure sensor reads true after the pick and false after the fold (the object
    swept off against a bottle beside it): the task fails there, it does not carry an empty
    cup to the drop point."""
    rig = Rig(find=[found()])
    rig.w["pick"].results = [rig.seals(True)]

    def fold(goal: Any) -> SimpleNamespace:
        rig.robot.sucked = False
        return outcome("succeeded")

    rig.w["neutral"].results = [fold]
    ends, run, path = rig.run("handover")
    assert ends == "failed" and path[-1] == "GO_TO_NEUTRAL:failed"
    assert run.failure == "dropped: the pressure sensor reads false after the fold"
    assert rig.w["handover"].goals == []
