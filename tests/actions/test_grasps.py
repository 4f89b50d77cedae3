"""Grasp candidates: the thesis's two first, then the hand turned all round, the cup off the
centre (the nearest side first, the rim still on the face) and the approach tilted towards
the robot; and how an off-centre, turned grasp holds the object for the planner."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest

from actions.grasps import (
    CUP_RIM_RADIUS_M,
    FINGER_REACH_M,
    HAND_CLEAR_M,
    TILT_DEG,
    candidates,
    tilt_deg,
)
from actions.pick import held_object
from top_app.perception.localize import FOOTPRINT, ObjectEstimate
from top_app.planning.kinematics import target_rotation


def estimate(label: str = "card", yaw: float = 0.3) -> ObjectEstimate:
    length, width = FOOTPRINT.get(label, (0.023, 0.023))
    return ObjectEstimate(label, np.array([1.0, 0.2, 0.72]), np.array([0.0, 0.0, 1.0]), yaw,
                          (length, width), 300, "depth", 0.9)  # fmt: skip


def test_the_thesis_grasps_come_first_then_tilts_yaws_and_offsets():
    est = estimate()
    found = candidates(est, robot_xy=np.array([0.0, 0.2]))
    first, second = found[:2]
    assert np.allclose(first.point, est.position) and np.allclose(first.axis, [0, 0, -1])
    assert first.yaw == pytest.approx(est.yaw)
    assert second.yaw == pytest.approx(est.yaw + math.pi / 2)
    yaws = {round(math.degrees(g.yaw - est.yaw)) % 180 for g in found if g.offset == (0, 0)}
    assert yaws >= {0, 30, 60, 90, 120, 150}  # all round, with the IK's half turn
    costs = [g.cost for g in found]
    assert costs == sorted(costs)
    kinds = [("tilted" in g.label, g.offset != (0.0, 0.0)) for g in found]
    assert kinds.index((True, False)) == 2  # the tilted approach next: it reaches far tops
    assert kinds.index((True, False)) < kinds.index((False, True))  # offsets last


def test_off_centre_points_keep_the_rim_on_the_face_nearest_the_robot_first():
    est = estimate(yaw=0.0)
    off = [g for g in candidates(est, robot_xy=np.array([0.0, 0.2])) if g.offset != (0.0, 0.0)]
    length, width = FOOTPRINT["card"]
    for g in off:
        ox, oy = g.offset
        assert abs(ox) + CUP_RIM_RADIUS_M < length / 2 and abs(oy) + CUP_RIM_RADIUS_M < width / 2
        assert np.allclose(g.point, est.position + np.array([ox, oy, 0.0]))
    along = [g.offset[0] for g in off if g.offset[0] != 0.0]
    assert along[0] < 0 < along[-1]  # the robot stands at -x: of a pair, its side first
    assert not [g for g in candidates(estimate("coin")) if g.offset != (0.0, 0.0)]


def test_the_tilted_approach_comes_from_the_robot_side_within_the_seal_limit():
    est = estimate()
    tilted = [g for g in candidates(est, robot_xy=np.array([0.0, 0.2])) if "tilted" in g.label]
    assert tilted
    for g in tilted:
        angle = math.degrees(math.acos(float(-g.axis @ est.normal)))
        assert angle == pytest.approx(tilt_deg(est)) and angle < 20.0  # the cup seals to 20
        assert g.axis[0] > 0  # leaning in from the robot's side (it stands at -x)
    assert not [g for g in candidates(est) if "tilted" in g.label]  # no robot, no side


def test_the_tilt_keeps_a_wide_face_out_of_the_fingers():
    """A coin may lean the whole 12 degrees; a card or a box face would rise into the
    fingers' tips 1 cm behind the cup, up to 5 cm off its axis, so they lean less."""
    assert tilt_deg(estimate("coin")) == pytest.approx(TILT_DEG)
    for label in ("card", "box"):
        tilt = tilt_deg(estimate(label))
        assert 5.0 < tilt < TILT_DEG
        assert FINGER_REACH_M * math.sin(math.radians(tilt)) <= HAND_CLEAR_M + 1e-9


def test_an_off_centre_turned_grasp_holds_the_object_off_the_axis_and_turned():
    est = estimate(yaw=0.0)
    grasp = next(g for g in candidates(est, np.array([0.0, 0.2])) if g.offset[0] < 0)
    held = held_object(est, grasp)
    assert math.hypot(*held.offset) == pytest.approx(abs(grasp.offset[0]), abs=1e-9)
    assert held_object(est).offset == (0.0, 0.0) and held_object(est).turn == 0.0
    turned = next(g for g in candidates(est) if g.label == "centre, yaw +90")
    assert abs(held_object(est, turned).turn) == pytest.approx(math.pi / 2)


def test_the_held_offset_is_taken_in_the_cup_frame_the_arm_reached():
    """The cup is round: the arm may reach a grasp's yaw half a turn round, and then the load
    hangs on the other side of the cup's own frame (the transport pose tilts by it)."""
    est = estimate(yaw=0.0)
    grasp = next(g for g in candidates(est, np.array([0.0, 0.2])) if g.offset[0] < 0)
    planned = held_object(est, grasp)
    as_planned = target_rotation(grasp.axis, grasp.yaw)
    assert held_object(est, grasp, as_planned).offset == pytest.approx(planned.offset)
    half_round = as_planned @ np.diag([-1.0, -1.0, 1.0])  # the same axis, turned by pi
    flipped = held_object(est, grasp, half_round)
    assert flipped.offset == pytest.approx(tuple(-v for v in planned.offset))
    assert math.hypot(*flipped.offset) == pytest.approx(abs(grasp.offset[0]), abs=1e-9)


def test_the_held_object_has_its_class_size_not_the_size_seen():
    """A card seen 105 x 68 mm (smeared) hangs on the cup as the 86 x 54 mm card it is: the
    lay-down judges by it whether a drag takes its edge past a wall (wild seed 229 try 5)."""
    seen = replace(estimate("card"), extent=(0.105, 0.068))
    held = held_object(seen)
    assert (held.length, held.width) == pytest.approx(FOOTPRINT["card"])
    unknown = replace(estimate("card"), label="washer", extent=(0.03, 0.02))
    assert (held_object(unknown).length, held_object(unknown).width) == (0.03, 0.02)
