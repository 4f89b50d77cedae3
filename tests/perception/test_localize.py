"""Localisation from the mask's depth: position, yaw and surface normal in the map frame.

The mask here is the renderer's segmentation of the object (what a perfect detector would
give), so these tests measure the localisation alone; the find worker's tests use the
trained detector.
"""

from __future__ import annotations

import math
import sys
from pathlib import Path

import numpy as np
import pytest
import yaml
from scipy.spatial.transform import Rotation

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "sim"))

from top_app.missions.loader import load_mission
from top_app.perception.detector.infer import Detection
from top_app.perception.localize import localize
from top_app.sim.cameras import render
from top_app.sim.session import start_session

DESK = {"name": "desk", "x": 0.60, "y": 0.0, "size": [0.4, 0.8, 0.72]}


def session(tmp_path, objects, desk=DESK):
    data = {
        "name": "loc",
        "map": {
            "waypoints": {"start": {"x": 0, "y": 0, "yaw_deg": 0, "gaze": [1.0, 0.0, 0.3]}},
            "start": "start",
            "viewpoints": ["start"],
        },
        "world": {"tables": [desk], "objects": objects},
    }
    path = tmp_path / "m.yaml"
    path.write_text(yaml.safe_dump(data))
    return start_session(load_mission(path))


def oracle(s, name: str, frame) -> Detection:
    pose = frame.pose
    r = render(s.sim.client, frame.info, pose.position, pose.quaternion, segmentation=True)
    mask = r.segmentation == s.sim.bodies[name].id
    rows, cols = np.nonzero(mask)
    return Detection(
        s.sim.bodies[name].type, 1.0, (cols.min(), rows.min(), cols.max() + 1, rows.max() + 1), mask
    )


def top_centre(s, name: str, thickness: float) -> tuple[np.ndarray, np.ndarray, float]:
    pos, quat = s.truth.pose(name)
    rot = Rotation.from_quat(quat)
    normal = rot.apply([0, 0, 1.0])
    long_side = rot.apply([1.0, 0, 0])
    yaw = math.atan2(long_side[1], long_side[0])
    return pos + normal * thickness / 2, normal, (yaw + math.pi / 2) % math.pi - math.pi / 2


def _yaw_error(a: float, b: float) -> float:
    d = (a - b + math.pi / 2) % math.pi - math.pi / 2
    return abs(math.degrees(d))


# the thesis's five card positions (x along the desk's depth, y across): 1 and 2 vertical and
# horizontal, 3 and 4 near the desk's front edge, 5 far
THESIS_POSITIONS = [
    ([-0.05, 0.1], 0),
    ([-0.05, 0.1], 90),
    ([-0.15, -0.15], 0),
    ([-0.15, 0.15], 45),
    ([0.14, 0.0], 0),
]


@pytest.mark.parametrize(("at", "yaw"), THESIS_POSITIONS)
def test_card_at_the_thesis_positions_within_5_mm(tmp_path, at, yaw):
    """Position within 5 mm, yaw of the long side within 3 degrees, normal within 2."""
    s = session(tmp_path, [{"type": "card", "on": "desk", "at": at, "yaw_deg": yaw}])
    frame = s.robot.head_rgbd()
    est = localize(oracle(s, "card", frame), frame)
    truth, normal, true_yaw = top_centre(s, "card", 0.0008)
    assert np.linalg.norm(est.position - truth) < 0.005, (est.position, truth)
    assert _yaw_error(est.yaw, true_yaw) < 3.0
    assert math.degrees(math.acos(min(1.0, est.normal @ normal))) < 2.0
    assert est.method == "depth"
    s.close()


def test_box_and_a_tilted_table(tmp_path):
    """The gelatin box's top face, and a card on a desk tilted by 10 degrees (normal too)."""
    s = session(tmp_path, [{"type": "box", "on": "desk", "at": [0.0, 0.1], "yaw_deg": 30}])
    frame = s.robot.head_rgbd()
    est = localize(oracle(s, "box", frame), frame)
    truth, normal, _ = top_centre(s, "box", 0.028)
    assert np.linalg.norm(est.position - truth) < 0.005
    s.close()
    tilted = {**DESK, "tilt_deg": 10}
    s = session(tmp_path, [{"type": "card", "on": "desk", "at": [0.0, 0.0]}], desk=tilted)
    frame = s.robot.head_rgbd()
    est = localize(oracle(s, "card", frame), frame)
    truth, normal, _ = top_centre(s, "card", 0.0008)
    assert np.linalg.norm(est.position - truth) < 0.005
    assert math.degrees(math.acos(est.normal @ normal)) < 2.0
    assert math.degrees(math.acos(est.normal[2])) == pytest.approx(10.0, abs=2.0)
    s.close()


def test_a_shiny_coin_is_placed_on_the_table_plane(tmp_path):
    """Almost no depth comes back from a coin: the mask meets the table plane instead."""
    s = session(tmp_path, [{"type": "coin", "on": "desk", "at": [-0.05, 0.05]}])
    frame = s.robot.head_rgbd()
    det = oracle(s, "coin", frame)
    assert np.isfinite(frame.depth[det.mask]).sum() < 25  # too little to fit a plane
    assert localize(det, frame) is None  # without a table plane there is nothing to go on
    table = (np.array([0.86, 0.0, 0.72]), np.array([0.0, 0.0, 1.0]))
    est = localize(det, frame, table)
    truth, _, _ = top_centre(s, "coin", 0.0023)
    assert est.method == "table_plane"
    assert np.linalg.norm(est.position - truth) < 0.005
    s.close()
