"""Lay_Down and Handover after a fault, and the box search, with scripted workers."""

from __future__ import annotations

import math

import pytest
from scripted import Scripted, StubRobot, context, execute, outcome, task

from states.place import Handover, LayDown


def test_handover_after_a_controller_fault_folds_and_offers_again() -> None:
    handover = Scripted(
        "handover", outcome("aborted", reason="controller fault"), outcome("handed_over")
    )
    neutral = Scripted("neutral", outcome("succeeded"))
    ctx = context(StubRobot(sucked=True), handover=handover, neutral=neutral)
    run = task("card", then="handover")
    assert execute(Handover(ctx), run) == "handed_over"
    assert len(handover.goals) == 2 and len(neutral.goals) == 1
    assert ("HANDOVER", {"retry": "aborted", "reason": "controller fault"}) in ctx.notes


def test_handover_without_the_object_on_the_cup_is_not_tried_again() -> None:
    handover = Scripted("handover", outcome("collision", reason="stopped"))
    neutral = Scripted("neutral")
    ctx = context(StubRobot(sucked=False), handover=handover, neutral=neutral)
    run = task("card", then="handover")
    assert execute(Handover(ctx), run) == "failed"
    assert neutral.goals == [] and "handover: collision" in (run.failure or "")


def test_handover_faults_are_bounded() -> None:
    faults = [outcome("aborted", reason=f"fault {k}") for k in range(5)]
    handover = Scripted("handover", *faults)
    neutral = Scripted("neutral", *[outcome("succeeded")] * 5)
    ctx = context(StubRobot(sucked=True), handover=handover, neutral=neutral)
    run = task("card", then="handover")
    assert execute(Handover(ctx), run) == "failed"
    assert len(handover.goals) == 1 + ctx.bounds.pick_retries
    assert "fault 2" in (run.failure or "")


def test_lay_down_after_a_collision_stop_folds_and_lays_down_again() -> None:
    lay_down = Scripted("lay_down", outcome("collision", reason="stop"), outcome("placed"))
    neutral = Scripted("neutral", outcome("succeeded"))
    ctx = context(StubRobot(sucked=True), lay_down=lay_down, neutral=neutral)
    assert execute(LayDown(ctx), task("card", then="lay_down")) == "placed"
    assert len(lay_down.goals) == 2 and len(neutral.goals) == 1


def test_unseen_box_is_searched_for_round_its_expected_place() -> None:
    lay_down = Scripted(
        "lay_down", outcome("box_not_found"), outcome("box_not_found"), outcome("placed")
    )
    base = Scripted("base", outcome("succeeded"), outcome("succeeded"))
    ctx = context(StubRobot(sucked=True), lay_down=lay_down, base=base)
    assert execute(LayDown(ctx), task("card", then="lay_down")) == "placed"
    # every lay-down looks where the drop point looks; the search stands round that place
    expected = ctx.map.waypoints["drop"].gaze_in_map()
    assert expected is not None
    assert all(g.expected == expected[:2] for g in lay_down.goals)
    here = ctx.tools.robot.base_pose()
    r = math.hypot(here.x - expected[0], here.y - expected[1])
    for goal in base.goals:
        p = goal.pose
        assert math.hypot(p.x - expected[0], p.y - expected[1]) == pytest.approx(r)
        facing = math.atan2(expected[1] - p.y, expected[0] - p.x)
        assert abs(math.remainder(p.yaw - facing, math.tau)) < 1e-9


def test_box_search_ends_after_its_bound() -> None:
    lay_down = Scripted("lay_down", *[outcome("box_not_found", reason="marker 7 not seen")] * 9)
    base = Scripted("base", *[outcome("succeeded")] * 9)
    ctx = context(StubRobot(sucked=True), lay_down=lay_down, base=base)
    run = task("card", then="lay_down")
    assert execute(LayDown(ctx), run) == "failed"
    assert len(base.goals) == ctx.bounds.box_search_moves
    assert run.failure == "lay_down: box_not_found (marker 7 not seen)"
