"""The lay-down's drag reach: which stands above the box let the drag take the held object's
edge past a wall's inner face. A card reaches from most; a coin, inside the hand's footprint,
from none (its release is the rim scrape's)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from actions.drag_reach import drag_reaches, leading_extent
from top_app.planning.collision import CollisionWorld
from top_app.planning.kinematics import solve_cup_pose
from top_app.planning.scene import HeldObject, StorageBoxModel
from top_app.robot.description import CONTROLLED, NEUTRAL
from top_app.robot.types import Pose

CARD = HeldObject(0.086, 0.054, 0.0008)
COIN = HeldObject(0.023, 0.023, 0.0023)
BOX = StorageBoxModel((0.3, 0.25, 0.2), 7, 0.12)
HALF_INNER = BOX.size[0] / 2 - BOX.wall_m


def test_the_leading_extent_follows_the_turn_and_the_offset():
    down = np.diag([1.0, -1.0, -1.0])  # the cup pointing down, its y along map -y
    ahead = np.array([0.0, -1.0, 0.0])  # along the cup's y: the card's length leads
    assert leading_extent(CARD, down, ahead) == pytest.approx(0.043)
    turned = HeldObject(0.086, 0.054, 0.0008, turn=math.pi / 2)
    assert leading_extent(turned, down, ahead) == pytest.approx(0.027)
    off = HeldObject(0.086, 0.054, 0.0008, offset=(0.0, 0.01))
    assert leading_extent(off, down, ahead) == pytest.approx(0.053)
    assert leading_extent(off, down, -ahead) == pytest.approx(0.033)


@pytest.mark.parametrize("box_yaw", [0.0, math.pi / 2])
def test_a_card_reaches_past_the_wall_from_some_stand_and_a_coin_from_none(box_yaw):
    pose = Pose(
        np.array([0.9, 0.0, 0.1]), np.array([0, 0, math.sin(box_yaw / 2), math.cos(box_yaw / 2)])
    )
    along = np.array([math.cos(box_yaw), math.sin(box_yaw), 0.0])
    world = CollisionWorld(padding=0.01)
    try:
        for k, (centre, half, quat) in enumerate(BOX.walls(pose)):
            world.add_box(f"storage_box#{k}", centre, half, quat)
        q0 = np.array([NEUTRAL.get(j, 0.0) for j in CONTROLLED])
        above = np.array([0.9, 0.0, 0.26])
        goals = solve_cup_pose(world, above, (0.0, 0.0, -1.0), box_yaw, q0)
        assert goals

        def reach(held: HeldObject) -> list[bool]:
            return [
                drag_reaches(world, g, held, 0.1, pose.position, along, HALF_INNER) for g in goals
            ]

        assert any(reach(CARD))
        assert not any(reach(COIN))
    finally:
        world.close()
