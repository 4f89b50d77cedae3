"""Carrying the gelatin box: the fold to the transport pose and a drive, in the simulator.

The box (97 g) is found with the head camera and picked by the pick worker; the fold and the
drive are the workers' own. For the off-centre hold the pick aims the cup 1.5 cm along the
box's long side from where the find put its centre, and the planning scene holds the box where
the robot's own kinematics put the cup on it, as a pick with an off-centre grasp does. Carried
straight down, that hold levers the rim open with 2.5 N of the 3 N the vacuum holds (2 cm off,
3.1 N: the pick's lift already tears it off). Ground truth checks the outcome only.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from robot_scenes import WAYPOINTS

from actions.drive import BaseGoal
from actions.neutral import NeutralGoal
from actions.pick import PickGoal
from top_app.perception.localize import MASS_KG, THICKNESS
from top_app.perception.pointcloud import depth_to_points
from top_app.planning.scene import HeldObject, inside_boxes
from top_app.robot.description import CUP_LINK
from top_app.robot.types import Pose2D

BOX = {"type": "box", "on": "desk", "at": [-0.05, 0.05], "yaw_deg": 90}


def held_where_the_cup_is(s, estimate) -> HeldObject:
    """The box as the robot holds it: its centre (from the find) in the cup's frame."""
    cup = s.robot.link_pose(CUP_LINK)
    axes = cup.rotation.as_matrix()
    centre = np.asarray(estimate.position, float) - cup.position
    long_side = np.array([math.cos(estimate.yaw), math.sin(estimate.yaw), 0.0])
    vx, vy = float(axes[:, 0] @ long_side), float(axes[:, 1] @ long_side)
    length, width = estimate.extent
    offset = (float(axes[:, 0] @ centre), float(axes[:, 1] @ centre))
    turn = math.atan2(-vx, vy)
    return HeldObject(length, width, THICKNESS["box"], offset, turn, MASS_KG["box"])


def pick_box(s, off_centre_m: float):
    found = s.find("box")
    est = found.estimate
    along = np.array([math.cos(est.yaw), math.sin(est.yaw), 0.0]) * off_centre_m
    aimed = dataclasses.replace(est, position=np.asarray(est.position, float) + along)
    picked = s.run(s.tools.pick, PickGoal(aimed, found.frame, found.detection.mask))
    assert picked.outcome == "picked" and picked.sucked, picked.summary()
    s.tools.scene.detach()
    s.tools.scene.attach(held_where_the_cup_is(s, est))
    assert s.truth.cup_offset("box") == pytest.approx(off_centre_m, abs=0.006)


@pytest.mark.parametrize("off_centre_m", [0.0, 0.015])
def test_the_box_stays_on_through_the_fold_and_a_drive(scene, off_centre_m):
    s = scene([BOX])
    pick_box(s, off_centre_m)
    seal = s.robot.cup
    folded = s.run(s.tools.neutral, NeutralGoal())
    assert folded.outcome == "succeeded", folded.summary()
    assert s.truth.location("box").kind == "on_cup"
    axis = s.robot.link_pose(CUP_LINK).rotation.as_matrix()[:, 2]
    tilt = math.degrees(math.acos(np.clip(-axis[2], -1.0, 1.0)))
    assert tilt < 10.0 if off_centre_m == 0 else 15.0 < tilt < 60.0  # its centre hangs under
    s.robot.wait(0.5)
    assert seal.attachment.load < 0.45 * seal.holding_force  # held still: 1.4 N at most
    peak = [0.0]

    def watch_load(_robot) -> None:
        peak[0] = max(peak[0], seal.attachment.load if seal.attachment else math.inf)

    s.tools.add_listener(watch_load)
    wp = WAYPOINTS["drop"]
    pose = Pose2D(wp["x"], wp["y"], math.radians(wp["yaw_deg"]))
    driven = s.run(s.tools.base, BaseGoal(pose, "drop"))
    assert driven.outcome == "succeeded", driven.summary()  # the path watch saw nothing new
    s.robot.wait(2.0)
    assert s.truth.location("box").kind == "on_cup" and s.robot.suction().sucked
    assert peak[0] < 0.6 * seal.holding_force  # the drive's turns and stops: well within


def test_the_carried_box_leaves_the_head_s_view_ahead_free(scene):
    """Looking along the way as a drive does (1.2 m ahead, 0.4 m up), the head sees no part
    of the arm or the box: the path watch sees the way, not the hand."""
    s = scene([BOX])
    pick_box(s, 0.0)
    assert s.run(s.tools.neutral, NeutralGoal()).outcome == "succeeded"
    here = s.robot.base_pose()
    ahead = np.array([here.x + 1.2 * math.cos(here.yaw), here.y + 1.2 * math.sin(here.yaw), 0.4])
    s.robot.gaze_at(ahead)
    frame = s.robot.head_rgbd()
    points = depth_to_points(frame)
    q = s.tools.neutral.mover.q_now()
    own = inside_boxes(points, s.tools.scene.world.link_boxes(q, 0.02))
    assert own.mean() < 0.002
