"""FIND_BOLT sends a bolt standing on its head to TOPPLE_BOLT before any pick (with a push
towards open table, inside the work area), leaves a place alone after two pushes, and picks
as before once nothing stands; TOPPLE_BOLT counts the push and marks a place with no plan;
INSERT_BOLT sends the next bolt to the next hole where no plan reached one."""

from __future__ import annotations

import dataclasses
import math

from scripted import Scripted, StubRobot, context

from actions.insert import InsertResult
from actions.outcomes import MotionOutcome
from actions.topple import ToppleResult
from actions.work_table import WORK_RADIUS_M
from states.fixture_states import FindBolt, InsertBolt, ToppleBolt, push_direction
from states.two_stage_task import TwoStageRecord
from top_app.engine import UserData
from top_app.menu.runs import one_state_machine
from top_app.robot.tools import MAGNET

TASK = {
    "bin": "bin_a", "stand_at": "home", "table_stand": "home", "table": "bench",
    "release_at": (0.6, 0.0), "into": "fixture", "fills": "fixture", "part": "bolt",
    "part_kg": 0.0044, "part_height_m": 0.0085, "part_length_m": 0.025, "head_h_m": 0.005,
    "single_area_m2": 1.5e-4, "wanted": 4, "grab_force_n": 1.5, "release_height_m": 0.1,
    "sweep_m": 0.15,
}  # fmt: skip
LYING = {"head": [0.64, 0.02], "yaw_deg": 10.0, "length_mm": 25.0}


def _ud(**kw) -> UserData:
    ud = UserData(TwoStageRecord.start(TASK))
    ud.table_z = 0.5
    for k, v in kw.items():
        setattr(ud, k, v)
    return ud


def _find(ud: UserData) -> str:
    ctx = context(StubRobot())
    return one_state_machine("FIND_BOLT", FindBolt(ctx), None).execute(ud)


def test_a_standing_bolt_is_pushed_over_before_any_pick():
    ud = _ud(bolts=(LYING,), standing=({"centre": [0.58, -0.03], "area_mm2": 70.0},),
             regions=({"centre": [0.64, 0.02], "count": 1},))  # fmt: skip
    assert _find(ud) == "standing"
    push = ud.bolt["push"]
    assert math.isclose(math.hypot(*push), 1.0, abs_tol=1e-3)
    assert ud.bolt["centre"] == [0.58, -0.03]
    # after two pushes at that place it is left alone, and the lying bolt is picked
    ud.toppled_at = ((0.58, -0.03), (0.581, -0.03))
    assert _find(ud) == "bolt" and ud.bolt["head"] == LYING["head"]


def test_the_push_lands_the_bolt_away_from_its_neighbours_inside_the_work_area():
    around = (0.6, 0.0)
    # a neighbour to the +x side: the push goes any way but that
    d = push_direction((0.6, 0.0), [(0.6, 0.0), (0.62, 0.0)], around)
    assert d[0] < 0.5
    # at the work area's edge (+y): pushed back in, never out of it
    edge = (0.6, WORK_RADIUS_M - 0.01)
    d = push_direction(edge, [edge], around)
    assert math.dist((edge[0] + 0.035 * d[0], edge[1] + 0.035 * d[1]), around) <= WORK_RADIUS_M


def test_topple_counts_the_push_and_leaves_a_place_with_no_plan_out():
    bolt = {"centre": [0.58, -0.03], "area_mm2": 70.0, "push": [1.0, 0.0]}
    for outcome, expected in ((MotionOutcome.SUCCEEDED, "toppled"),
                              (MotionOutcome.NO_PLAN, "unreachable")):  # fmt: skip
        ud = _ud(bolt=bolt)
        topple = Scripted("topple", ToppleResult(outcome))
        ctx = context(StubRobot(), topple=topple)
        assert one_state_machine("TOPPLE_BOLT", ToppleBolt(ctx), None).execute(ud) == expected
        assert ud.topples == 1 and ud.toppled_at == ((0.58, -0.03),)
        assert topple.goals[0].length_m == 0.025 and topple.goals[0].direction == (1.0, 0.0)
        assert (ud.unreachable == ((0.58, -0.03),)) == (outcome == MotionOutcome.NO_PLAN)


def test_a_hole_with_no_way_over_it_goes_to_the_back_of_the_queue():
    """A random try put 26 bolts in a row back onto the table, each sent to the same far hole
    with no plan over it: the next bolt tries the next hole."""
    insert = Scripted("insert", InsertResult(MotionOutcome.NO_PLAN, "no plan over hole 6"))
    ctx = context(dataclasses.replace(StubRobot(), tool=MAGNET), insert_bolt=insert)
    ctx.tools.scene.bins = {}
    ctx.fixtures = {"fixture": object()}
    ud = _ud(holes_open=(6, 7, 8), held=1, empty_force=(0.0, 0.0, -5.0))
    assert one_state_machine("INSERT_BOLT", InsertBolt(ctx), None).execute(ud) == "missed_hole"
    assert insert.goals[0].hole == 6 and ud.holes_open == (7, 8, 6)
