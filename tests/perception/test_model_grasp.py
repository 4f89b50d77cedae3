"""The pick point from a registered model: on a face that takes the cup, nearest the centre
of mass; the workpiece front up is held on its plate beside the boss, not on the boss."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from top_app.perception.bin.model_grasp import MARGIN_M, model_pick
from top_app.perception.registration.model_cloud import Box
from top_app.perception.registration.workpiece import BOSS, WORKPIECE_BOXES
from top_app.robot.seal_loads import CUP_RIM_RADIUS_M


def _pose(rot: Rotation, at=(0.1, -0.05, 0.02)) -> np.ndarray:
    t = np.eye(4)
    t[:3, :3], t[:3, 3] = rot.as_matrix(), at
    return t


def test_front_up_the_cup_goes_on_the_plate_beside_the_boss():
    point, normal = model_pick(_pose(Rotation.identity()), WORKPIECE_BOXES)
    boss_edge = BOSS.centre[0] - BOSS.size[0] / 2  # 3 mm on the origin's +x side
    local = point - np.array([0.1, -0.05, 0.02])
    assert normal == pytest.approx([0.0, 0.0, 1.0])
    assert local[2] == pytest.approx(0.003)  # the plate's top, not the boss's 11 mm
    assert local[0] <= boss_edge - CUP_RIM_RADIUS_M - MARGIN_M + 1e-9
    assert np.linalg.norm(local[:2]) < 0.011  # beside the centre, the boss's 18 mm away


def test_back_up_the_cup_goes_over_the_centre_and_a_steep_part_gives_none():
    flipped = Rotation.from_rotvec([math.pi, 0.0, 0.0]) * Rotation.from_rotvec([0, 0, 0.4])
    point, normal = model_pick(_pose(flipped), WORKPIECE_BOXES)
    assert normal[2] == pytest.approx(1.0)
    assert np.linalg.norm(point[:2] - [0.1, -0.05]) < 1e-9  # over its centre of mass
    steep = Rotation.from_rotvec([math.radians(60), 0.0, 0.0])
    assert model_pick(_pose(steep), WORKPIECE_BOXES) is None


def test_a_face_smaller_than_the_cup_takes_no_cup():
    assert model_pick(_pose(Rotation.identity()), [Box((0.015, 0.015, 0.003))]) is None
