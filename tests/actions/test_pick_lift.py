"""The descent and the lift after the seal: the descent lowers the arm alone where it can; the
object on the cup peels off where it lay even when its model meets the voxels seen there (a
partial mask's remains, the shadow behind it), then rises checked; what stands above it still
stops the lift."""

from __future__ import annotations

import sys
from pathlib import Path
from types import SimpleNamespace

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "planning"))

from planning_scenes import desk_world, pick_pose

from actions.descent import descent_path
from actions.motion import Motion
from actions.outcomes import MotionOutcome
from actions.pick import PEEL_M, PickWorker
from top_app.planning.collision import CollisionWorld
from top_app.planning.kinematics import cup_pose, solve_cup_pose
from top_app.robot.description import CONTROLLED, NEUTRAL

TOP = 0.72
BOX_HALF = (0.04, 0.03, 0.015)  # a gelatin box on the cup
AT = np.array([0.7, 0.0])


class _Mover:
    """Follows straight moves exactly (the lift's geometry is the question here)."""

    def __init__(self, world: CollisionWorld, q: np.ndarray) -> None:
        self.world, self.q = world, q

    def q_now(self) -> np.ndarray:
        return self.q

    def straight(self, result, **_: object) -> Motion:
        if result.trajectory is None:
            return Motion(MotionOutcome.NO_PLAN, str(result.reason))
        self.q = result.configurations[-1]
        return Motion(MotionOutcome.SUCCEEDED)


def _sealed(world: CollisionWorld) -> _Mover:
    """The cup sealed on a box lying on a table at ``TOP``, the box held."""
    world.add_box("table", (AT[0], 0.0, TOP / 2), (0.2, 0.4, TOP / 2))
    q0 = np.array([NEUTRAL.get(j, 0.0) for j in CONTROLLED])
    cup_at = np.array([AT[0], AT[1], TOP + 2 * BOX_HALF[2]])
    q = solve_cup_pose(world, cup_at, (0.0, 0.0, -1.0), 0.0, q0, ignore=("table",))[0]
    world.attach_box(BOX_HALF, ((0.0, 0.0, BOX_HALF[2]), (0.0, 0.0, 0.0, 1.0)))
    return _Mover(world, q)


def _lift(mover: _Mover) -> tuple[Motion, float]:
    me = SimpleNamespace(mover=mover, settings=SimpleNamespace(approach_offset_m=0.1))
    start = cup_pose(mover.world, mover.q).position[2]
    motion = PickWorker._lift(me, SimpleNamespace(cancel_event=None))
    return motion, float(cup_pose(mover.world, mover.q).position[2] - start)


def test_a_held_box_inside_the_voxels_where_it_lay_is_lifted_the_whole_way():
    world = CollisionWorld()
    try:
        mover = _sealed(world)
        # voxels of the box's own sides, left by a partial mask, around the held model
        world.add_box("voxels", (AT[0] + 0.05, 0.0, TOP + 0.015), (0.015, 0.05, 0.015))
        motion, rose = _lift(mover)
        assert motion.ok and abs(rose - 0.1) < 0.003
    finally:
        world.close()


def test_something_above_the_box_still_stops_the_lift_after_the_peel():
    world = CollisionWorld()
    try:
        mover = _sealed(world)
        world.add_box("voxels", (AT[0] + 0.05, 0.0, TOP + 0.015), (0.015, 0.05, 0.015))
        # something over the box, 7 cm above it: the peel goes, the rest is checked
        world.add_box("voxels_hidden", (AT[0], 0.0, TOP + 0.03 + 0.07 + 0.1), (0.1, 0.1, 0.1))
        _, rose = _lift(mover)
        assert rose >= PEEL_M - 0.003 and rose < 0.07
    finally:
        world.close()


def test_the_descent_lowers_the_arm_alone_where_it_can():
    """A base that shuffles in the descent from a stand in a table's knee space met its leg and
    stopped the cup 1 cm short of a coin (wild seed 233 try 15): straight down, the lift does
    it all and the base stays where it stands."""
    with desk_world(padding=0.0, spam=False) as world:
        q = pick_pose((0.75, 0.0), 0.80)
        path = descent_path(world, q, 0.05)
        assert path.ok
        assert np.abs(np.array(path.configurations)[:, :3] - q[:3]).max() == 0.0
