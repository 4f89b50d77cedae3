"""Localisation from the mask's depth: position, yaw and surface normal in the map frame.

The mask here is the renderer's segmentation of the object (what a perfect detector would
give), so these tests measure the localisation alone; the find worker's tests use the
trained detector.
"""

from __future__ import annotations

import math
import sys
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "sim"))

from desks import DESK, THESIS_POSITIONS, desk_session

from top_app.perception.detector.infer import Detection
from top_app.perception.localize import _lying_flat, _own_patches, fit_plane, localize
from top_app.sim.cameras import render


def session(tmp_path, objects, desk=DESK):
    return desk_session(tmp_path / "m.yaml", objects, desk)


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
    assert np.isnan(frame.depth[det.mask]).mean() > 0.8  # the sensor mostly gets nothing back
    depth = frame.depth.copy()
    depth[det.mask] = np.nan  # the worst case: not one return from the coin
    frame = replace(frame, depth=depth)
    assert localize(det, frame) is None  # without a table plane there is nothing to go on
    table = (np.array([0.60, 0.0, 0.72]), np.array([0.0, 0.0, 1.0]))
    est = localize(det, frame, table)
    truth, _, _ = top_centre(s, "coin", 0.0023)
    assert est.method == "table_plane"
    assert np.linalg.norm(est.position - truth) < 0.005
    s.close()


def test_a_box_top_seen_edge_on_far_away_is_taken_parallel_to_the_table():
    """0.8 m away the depth tolerance (9.5 mm) spans a box's top seen at a grazing angle and
    the side below it, and RANSAC's best plane slices through both, 13 degrees off (the cup
    then met the top at that angle and never sealed). The face is taken parallel to the table
    and at the top's height, where most of the slice's points lie."""
    rng = np.random.default_rng(0)
    ray = np.array([0.8, 0.0, -0.5]) / np.linalg.norm([0.8, 0.0, -0.5])  # noise along the view
    top = np.column_stack([rng.uniform(-0.0365, 0.0365, 150), rng.uniform(-0.0425, 0.0425, 150),
                           np.full(150, 0.028)])  # fmt: skip
    side = np.column_stack([np.full(400, -0.0365), rng.uniform(-0.0425, 0.0425, 400),
                            rng.uniform(0.0, 0.028, 400)])  # fmt: skip
    points = np.vstack([top, side]) + np.outer(rng.normal(0, 0.004, 550), ray)
    centre, normal, _ = fit_plane(points, 0.0095)
    assert math.degrees(math.acos(normal[2])) > 10.0  # the slice
    table = (np.zeros(3), np.array([0.0, 0.0, 1.0]))
    centre, normal = _lying_flat(points, centre, normal, table, 0.0095)
    assert normal == pytest.approx([0.0, 0.0, 1.0])
    assert centre[2] == pytest.approx(0.028, abs=0.002)


def _grid(x0, x1, y0, y1, z, step=0.003):
    xs, ys = np.meshgrid(np.arange(x0, x1, step), np.arange(y0, y1, step))
    return np.column_stack([xs.ravel(), ys.ravel(), np.full(xs.size, z)])


def test_a_fit_far_off_the_tables_normal_gives_way_to_the_flat_top_under_it():
    """A box's top with a neighbour's side in one mask came out 27 degrees off the table: a
    plane near the table's normal holding most of the points is the top."""
    top = _grid(-0.042, 0.042, -0.036, 0.036, 0.028)
    side = np.column_stack(
        [np.full(300, 0.08), np.linspace(-0.03, 0.03, 300), np.linspace(0.0, 0.05, 300)]
    )
    points = np.vstack([top, side])
    steep = np.array([0.0, math.sin(math.radians(27)), math.cos(math.radians(27))])
    table = (np.zeros(3), np.array([0.0, 0.0, 1.0]))
    centre, normal = _lying_flat(points, points.mean(axis=0), steep, table, 0.012)
    assert normal == pytest.approx([0.0, 0.0, 1.0])
    assert centre[2] == pytest.approx(0.028, abs=0.003)


def test_a_top_face_keeps_its_own_patches_and_drops_a_neighbours():
    """Points 4 cm off a box's top (a spam can's side at the top's height) are dropped; the two
    strips of a box a card lies across are both kept."""
    box = _grid(-0.042, 0.042, -0.036, 0.036, 0.0)[:, :2]
    spill = _grid(0.085, 0.095, -0.03, 0.03, 0.0)[:, :2]
    kept = _own_patches(np.vstack([box, spill]).astype(np.float32), "box")
    assert len(kept) == len(box)
    strips = np.vstack(
        [_grid(-0.042, 0.042, -0.036, -0.028, 0.0), _grid(-0.042, 0.042, 0.028, 0.036, 0.0)]
    )[:, :2].astype(np.float32)
    assert len(_own_patches(strips, "box")) == len(strips)
    assert len(_own_patches(np.vstack([box, spill]).astype(np.float32), "spam")) == len(box) + len(
        spill
    )  # no known size: nothing to judge by


def test_a_fit_beyond_the_seals_reach_with_no_flat_top_in_it_is_taken_flat():
    """A box seen mostly by its side fit 25 degrees off the table, and no plane near the
    table's normal held a fair share of its points (wild seed 233 try 18). A face leaning 30
    degrees, with no flat part, could not be sealed on either: it is taken flat, its top
    where the upper third of its points gather (a flat object's top is its highest part)."""
    u, v = np.meshgrid(np.linspace(-0.0425, 0.0425, 30), np.linspace(-0.036, 0.036, 25))
    slope = math.radians(30)
    points = np.column_stack([u.ravel() * math.cos(slope), v.ravel(),
                              0.03 + u.ravel() * math.sin(slope)])  # fmt: skip
    steep = np.array([-math.sin(slope), 0.0, math.cos(slope)])
    table = (np.zeros(3), np.array([0.0, 0.0, 1.0]))
    centre, normal = _lying_flat(points, points.mean(axis=0), steep, table, 0.006)
    assert normal == pytest.approx([0.0, 0.0, 1.0])
    assert centre[2] > 0.03 + 0.01  # in its upper part, not its middle
