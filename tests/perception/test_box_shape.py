"""The storage box found by its shape in depth, its marker turned away from the camera."""

from __future__ import annotations

import math
import sys
from pathlib import Path

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "actions"))
from robot_scenes import BOX, make_scene, mission_data

from top_app.perception.box_shape import find_box_by_shape
from top_app.perception.markers import detect_markers

SIZE = BOX["size"]


@pytest.mark.parametrize("yaw_deg", [-90.0, 30.0])  # the marker facing away, or aside
def test_the_box_is_found_by_its_outline_and_height(tmp_path, yaw_deg):
    box = {**BOX, "yaw_deg": yaw_deg}
    s = make_scene(tmp_path, mission_data([], storage_box=box))
    try:
        s.robot.gaze_at(np.array([BOX["x"], BOX["y"], 0.1]))
        frame = s.robot.head_rgbd()
        assert not detect_markers(frame, 0.12, ids={7}) or yaw_deg != -90.0
        pose = find_box_by_shape(frame, SIZE, near=np.array([0.0, 1.4]), within_m=0.8)
        assert pose is not None
        assert np.linalg.norm(pose.position[:2] - [BOX["x"], BOX["y"]]) < 0.02
        assert pose.position[2] == pytest.approx(SIZE[2] / 2)
        turn = math.degrees(pose.heading - math.radians(yaw_deg))
        assert abs(math.remainder(turn, 180.0)) < 4.0  # the box is symmetric by a half turn
        to_camera = np.asarray(frame.pose.position[:2]) - pose.position[:2]
        front = -np.array([math.cos(pose.heading), math.sin(pose.heading)])
        assert front @ to_camera > 0  # taken with its front (-x) towards the robot
        assert find_box_by_shape(frame, (0.5, 0.4, 0.2)) is None  # another size: not it
    finally:
        s.close()
