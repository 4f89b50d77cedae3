"""The BIN machine's misses, with scripted workers: an object lost on the way to the table
sends the robot back to the bin, a fold with no plan over the bin puts the object back, and
the next look tries the missed object last."""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from types import SimpleNamespace

import numpy as np
import pytest
from scripted import Scripted, StubRobot, context, drives, outcome

from actions.bin_candidates import Candidate, ordered
from actions.bin_look import HIDDEN_NEAR_M, BinLookResult
from states.bin_machine import build_bin_machine
from states.bin_states import (
    FoldHolding,
    MoveToStand,
    PickFromBin,
    PlaceOnTable,
    StepRound,
    stands_at,
)
from states.bin_task import BinRecord
from top_app.engine import UserData
from top_app.menu.runs import one_state_machine
from top_app.perception.bin.blobs import Blob
from top_app.perception.bin.height_map import cut_by_near_wall
from top_app.perception.bin.model_pose import ModelPose
from top_app.perception.bin.pick_points import PickPoint
from top_app.planning.scene import StorageBoxModel
from top_app.robot.types import Pose, Pose2D

BIN = StorageBoxModel((0.32, 0.38, 0.12), 8, 0.06, 0.01)
BIN_POSE = Pose(np.array([0.6, 0.0, 0.56]), np.array([0.0, 0.0, 0.0, 1.0]))


@dataclass
class BinRobot(StubRobot):
    """The stub robot with a clock, a cup pose and waits that pass at once."""

    cup: np.ndarray = field(default_factory=lambda: np.array([0.6, 0.0, 0.7]))
    t: float = 0.0

    def now(self) -> float:
        return self.t

    def wait(self, seconds: float, monitor=None, cancel=None) -> None:
        self.t += seconds if monitor is None or monitor(self) is None else 0.0

    def link_pose(self, link: str) -> Pose:
        return Pose(self.cup.copy(), np.array([0.0, 0.0, 0.0, 1.0]))


@dataclass
class HeldScene:
    bins: dict = field(default_factory=lambda: {"bin_a": (BIN, BIN_POSE)})
    held: object | None = None

    def known_regions(self) -> list:
        return []

    def detach(self) -> None:
        self.held = None


def _ud(**values) -> UserData:
    cells = ((0.5, -0.4), (0.5, -0.56))
    record = BinRecord("bin_a", "home", "drop", cells, 0.0, "free", None)
    start = BinRecord.start({k: getattr(record, k) for k in BinRecord.__dataclass_fields__})
    return UserData({**start, "held_at": (0.6, 0.02, 0.6), **values})


def _execute(state, ud: UserData) -> str:
    machine = build_bin_machine(state.ctx)
    label = next(k for k, child in machine.children.items() if type(child) is type(state))
    return one_state_machine(label, state, None, machine.remapping_of(label)).execute(ud)


def _ctx(robot: BinRobot, **workers):
    ctx = context(robot, **workers)
    ctx.tools.scene = HeldScene(held=SimpleNamespace(thickness=0.03, mass_kg=0.1))
    ctx.bins = {"bin_a": BIN}
    return ctx


def test_an_object_lost_on_the_way_to_the_table_sends_the_robot_back_to_the_bin():
    place = Scripted("place", outcome("nothing_held", reason="the pressure sensor reads false"))
    robot = BinRobot(sucked=False)
    ud = _ud()
    assert _execute(PlaceOnTable(_ctx(robot, place=place)), ud) == "dropped"
    assert ud.missed == 1 and ud.dropped == 1 and ud.placed == ()
    assert ud.next_cell == 0  # the cell is still free for the next object
    assert ud.avoid == ((0.6, 0.02, 0.6),)


def test_a_fold_with_no_plan_over_the_bin_puts_the_object_back():
    neutral = Scripted("neutral", outcome("no_plan", reason="timeout"))
    robot = BinRobot(sucked=True)
    ctx = _ctx(robot, neutral=neutral)
    ud = _ud()
    assert _execute(FoldHolding(ctx), ud) == "dropped"
    assert not robot.sucked and ctx.tools.scene.held is None
    assert ud.missed == 1 and ud.dropped == 1 and "put back" in ud.failure
    assert ud.avoid == ((0.6, 0.02, 0.6),)


def test_a_fold_with_no_plan_outside_the_bin_keeps_the_object_and_fails():
    neutral = Scripted("neutral", outcome("no_plan", reason="timeout"))
    robot = BinRobot(sucked=True, cup=np.array([0.2, 0.4, 0.7]))  # beside the bin
    ctx = _ctx(robot, neutral=neutral)
    ud = _ud()
    assert _execute(FoldHolding(ctx), ud) == "failed"
    assert robot.sucked and ud.avoid == ()


def test_misses_in_a_row_are_bounded():
    place = Scripted("place", outcome("nothing_held", reason="lost"))
    robot = BinRobot(sucked=False)
    ud = _ud(missed=2)
    assert _execute(PlaceOnTable(_ctx(robot, place=place)), ud) == "failed"
    assert "3 missed in a row" in ud.failure


def cand(label: int, top: float, score: float, xy=(0.0, 0.0)) -> Candidate:
    """A pick point at the centre of a packet-sized top, ``top`` above the floor."""
    blob = Blob(label, 0.006, np.array(xy), 0.0, 0.085, 0.073, np.zeros((4, 2)), top, 1.0,
                np.zeros((0, 2), int))  # fmt: skip
    up = np.array([0.0, 0.0, 1.0])
    pick = PickPoint(label, np.array(xy), top, up, score, 1, 1, float("inf"))
    point = np.array([xy[0], xy[1], top])
    return Candidate(point, up, point.copy(), 0.0, (0.085, 0.073, top), pick, blob)


def test_the_next_look_tries_a_missed_object_after_every_other():
    missed, other = cand(1, 0.06, 0.95, xy=(0.0, 0.0)), cand(2, 0.03, 0.5, xy=(0.1, 0.0))
    assert [c.blob.label for c in ordered([missed, other], "highest_first")] == [1, 2]
    avoid = [tuple(missed.centre + np.array([0.01, 0.0, 0.0]))]  # the pile may shift a little
    for order in ("highest_first", "random"):
        assert [c.blob.label for c in ordered([missed, other], order, 3, avoid)] == [2, 1]


def test_a_pick_that_stopped_marks_its_object_for_the_next_look():
    first, other = cand(1, 0.06, 0.9, xy=(0.0, 0.0)), cand(2, 0.03, 0.5, xy=(0.1, 0.0))
    look = BinLookResult("seen", candidates=[first, other], pose=BIN_POSE)
    bin_pick = Scripted("bin_pick", outcome("collision", reason="stopped", cup_yaw=0.0))
    ud = _ud(look=look, held_at=None)
    assert _execute(PickFromBin(_ctx(BinRobot(), bin_pick=bin_pick)), ud) == "look_again"
    assert ud.missed == 1 and ud.avoid == (tuple(first.centre),)


def test_an_occupied_stand_gives_way_to_one_beside_it():
    robot = BinRobot()
    blocked = outcome("blocked", reason="waypoint home occupied: base_link touches voxels")
    base = Scripted("base", blocked, drives(robot))
    gaze = Scripted("gaze", outcome("succeeded"))
    neutral = Scripted("neutral", outcome("succeeded"), outcome("succeeded"))
    ctx = _ctx(robot, base=base, gaze=gaze, neutral=neutral)
    robot.pose = Pose2D(-1.0, 0.0, 0.0)
    assert _execute(MoveToStand(ctx, "stand_at"), _ud()) == "reached"
    home = ctx.map.waypoints["home"]
    first, second = (g.pose for g in base.goals)
    assert first == home.pose and second == stands_at(home)[1].pose
    assert second.x == pytest.approx(home.pose.x - 0.12)
    # it looks at the same point from there
    assert gaze.goals[0].point == pytest.approx(home.gaze_in_map())


def test_points_out_of_reach_from_the_stand_but_not_from_beyond_the_bench_step_round():
    """No plan for any point of a look, one of them reachable from a base pose 1.2 m away (the
    bench's far side): the robot drives there, looking at the bin, and looks again; a miss of
    the stand, not of the object (the object is tried first from there)."""
    first, other = cand(1, 0.06, 0.9, xy=(0.0, 0.0)), cand(2, 0.03, 0.5, xy=(0.1, 0.0))
    look = BinLookResult("seen", candidates=[first, other], pose=BIN_POSE)
    far = (1.2, 0.1, 3.1)
    bin_pick = Scripted(
        "bin_pick", outcome("no_plan", reason="no_ik", far_base=None),
        outcome("no_plan", reason="no_ik", far_base=far),
    )  # fmt: skip
    robot = BinRobot()
    base = Scripted("base", drives(robot))
    gaze = Scripted("gaze", outcome("succeeded"))
    neutral = Scripted("neutral", outcome("succeeded"))
    ctx = _ctx(robot, bin_pick=bin_pick, base=base, gaze=gaze, neutral=neutral)
    ud = _ud(look=look, held_at=None)
    for expected in ("next", "next", "step_round"):
        assert _execute(PickFromBin(ctx), ud) == expected
    assert ud.far_stand == far and ud.missed == 1 and ud.avoid == ()
    assert _execute(StepRound(ctx), ud) == "reached"
    assert base.goals[0].pose == Pose2D(*far) and ud.far_stand is None
    assert gaze.goals[0].point == pytest.approx(BIN_POSE.position)
    # with no such pose, all points without a plan are a miss of the object, as before
    bin_pick = Scripted("bin_pick", *(outcome("no_plan", reason="no_ik", far_base=None),) * 2)
    ud = _ud(look=look, held_at=None)
    ctx = _ctx(BinRobot(), bin_pick=bin_pick)
    outcomes = [_execute(PickFromBin(ctx), ud) for _ in range(3)]
    assert outcomes == ["next", "next", "look_again"] and ud.avoid == (tuple(first.centre),)


def _hidden_map(hidden_m: float, top_from_m: float | None = None):
    """BIN's height map at BIN_POSE, level, ``hidden_m`` of floor behind its -x wall (the one
    facing a robot at x = 0) unseen; and its labels: where ``top_from_m`` is given, object 1's
    top seen from that far behind the wall, 10 cm along it, else nothing."""
    from actions.bin_look import bin_view
    from top_app.perception.bin.height_map import CELL_M, HeightMap

    view = bin_view(BIN, BIN_POSE)
    rows, cols = round(view.inner[1] / CELL_M), round(view.inner[0] / CELL_M)
    heights = np.zeros((rows, cols))
    heights[:, : round(hidden_m / CELL_M)] = np.nan
    labels = np.zeros((rows, cols), int)
    if top_from_m is not None:
        start = round(top_from_m / CELL_M)
        labels[rows // 2 - 25 : rows // 2 + 25, start : start + 30] = 1
        heights[labels == 1] = 0.03
    return HeightMap(heights, CELL_M, view), labels


def _look(hidden_m, found, top_from_m=None, area_m2=0.006):
    heights, labels = _hidden_map(hidden_m, top_from_m)
    look = BinLookResult("seen", candidates=found, pose=BIN_POSE, heights=heights)
    look.labels, look.objects = labels, [replace(c.blob, area_m2=area_m2) for c in found]
    look.cut = frozenset(cut_by_near_wall(heights, labels, np.zeros(2), HIDDEN_NEAR_M))
    return look


def _looks_into_the_bin(first: BinLookResult, closer: BinLookResult | None):
    from states.bin_states import LookIntoBin

    robot = BinRobot()
    bin_look = Scripted("bin_look", first, *([closer] if closer else []))
    base = Scripted("base", drives(robot), drives(robot))
    gaze = Scripted("gaze", outcome("succeeded"), outcome("succeeded"))
    ctx = _ctx(robot, bin_look=bin_look, base=base, gaze=gaze,
               neutral=Scripted("neutral", *[outcome("succeeded")] * 3))  # fmt: skip
    ctx.tools.scene.tables = []
    ud = _ud()
    assert _execute(LookIntoBin(ctx), ud) == "seen"
    return ud, base.goals


@pytest.mark.parametrize("closer_sees", ["another object", "more of it", "as much"])
def test_a_look_whose_first_object_the_near_wall_cut_is_taken_again_from_nearer(closer_sees):
    """The first look left 8 cm behind the near wall unseen, and its first object's top begins
    where that shadow ends: the robot steps towards the bin and looks again. That look is the
    one the picks go by where it saw more objects, or more of the same; else the robot goes
    back to where the first look was taken (its frame is the pick's scene)."""
    one = cand(1, 0.03, 0.9)
    # its top, 3 cm over the floor, seen from where the sight line over the 11 cm wall meets it
    first = _look(0.08, [one], top_from_m=0.08 * (1 - 0.03 / 0.11))
    found = [one, cand(2, 0.01, 0.8, xy=(-0.12, 0.0))] if closer_sees == "another object" else [one]
    closer = _look(0.02, found, area_m2=0.009 if closer_sees == "more of it" else 0.006)
    ud, goals = _looks_into_the_bin(first, closer)
    nearer = goals[0].pose
    assert nearer.x > 0.1 and nearer.y == 0.0  # along the heading, towards the bin
    if closer_sees == "as much":
        assert ud.look is first and goals[1].pose == Pose2D(0.0, 0.0, 0.0)
    else:
        assert ud.look is closer and len(goals) == 1


@pytest.mark.parametrize("first_point", ["clear of the shadow", "a fallback"])
def test_a_nearer_look_is_taken_only_where_the_next_pick_needs_it(first_point):
    """The same shadow, but the first point's object lies clear of it: picked from here (a
    nearer look costs robot time); where the look has nothing but fallbacks (here a point
    whose seal would not hold), something may lie in the shadow: the robot looks from nearer."""
    one = cand(1, 0.03, 0.9)
    if first_point == "a fallback":
        fit = ModelPose("cracker_saltine", True, "", np.zeros(2))
        one = replace(one, model=fit, com=one.point + np.array([0.08, 0.0, -0.01]))
        assert not one.holds()
    first = _look(0.08, [one], top_from_m=0.16)
    closer = _look(0.02, [one, cand(2, 0.01, 0.8, xy=(-0.12, 0.0))])
    ud, goals = _looks_into_the_bin(first, closer)
    if first_point == "a fallback":
        assert ud.look is closer and len(goals) == 1
    else:
        assert ud.look is first and goals == []


def test_an_object_the_cup_can_seal_only_off_its_centre_is_slid_and_looked_at_again():
    """A box whose seal at the point would not hold its weight: the pick is asked to slide it
    towards the bin's middle; slid, the machine looks again (not a miss, the object not put
    last); ``Bounds.bin_slides`` slides in a row at most, then the pick lifts as before."""
    one = cand(1, 0.03, 0.9)
    fit = ModelPose("cracker_saltine", True, "", np.zeros(2))
    one = replace(one, model=fit, com=one.point + np.array([0.03, 0.0, -0.013]))
    look = BinLookResult("seen", candidates=[one], pose=BIN_POSE)
    bin_pick = Scripted("bin_pick", *[outcome("slid", slid_m=0.06)] * 2)
    ctx = _ctx(BinRobot(), bin_pick=bin_pick)
    ud = _ud(look=look, held_at=None)
    assert _execute(PickFromBin(ctx), ud) == "slid"
    assert ud.slides == 1 and ud.missed == 0 and ud.avoid == ()
    assert bin_pick.goals[0].slide == pytest.approx((0.06, 0.0))  # towards the bin's middle
    ud = _ud(look=look, held_at=None, slides=ctx.bounds.bin_slides)
    _execute(PickFromBin(ctx), ud)
    assert bin_pick.goals[1].slide is None
