"""Scene perception against the simulator's truth: table planes, voxels, the storage box marker.

Frames come from the simulated head camera with depth realism on (noise, quantisation, edge
dropouts); the perception code sees only the frames. What it finds is checked against the
mission spec (table size, height and tilt, the storage box position) and the ground truth
module (where objects lie).
"""

from __future__ import annotations

import math
from dataclasses import replace
from pathlib import Path

import cv2
import numpy as np
import pytest
from scipy.spatial.transform import Rotation
from worlds import DESK, mission

from top_app.perception import markers
from top_app.perception.box_shape import find_box_by_shape
from top_app.perception.markers import box_pose_from_marker, detect_markers
from top_app.perception.obstacles import ExcludeBox, VoxelMap, floor_box
from top_app.perception.pointcloud import depth_to_points, pixels_of_points, project
from top_app.perception.table_plane import find_table, find_tables
from top_app.robot.types import CameraFrame, CameraInfo, Pose, Pose2D
from top_app.sim.object_catalog import object_type
from top_app.sim.world_builder import table_top_frame

ROOT = Path(__file__).resolve().parents[2]


def _angle_deg(a: np.ndarray, b: np.ndarray) -> float:
    c = float(a @ b / (np.linalg.norm(a) * np.linalg.norm(b)))
    return math.degrees(math.acos(min(1.0, max(-1.0, c))))


def _visible_top(frame: CameraFrame, table, step: float = 0.005) -> np.ndarray:
    """(x, y) in the true top frame of the points of the true top that lie in the image: the
    part of the table the camera could see (computed from the spec, not from the depth)."""
    top = table_top_frame(table)
    lx, ly = table.size[0] / 2, table.size[1] / 2
    xs, ys = np.meshgrid(np.arange(-lx, lx + 1e-9, step), np.arange(-ly, ly + 1e-9, step))
    local = np.column_stack([xs.ravel(), ys.ravel(), np.zeros(xs.size)])
    world = top.apply(local)
    r = frame.pose.rotation.as_matrix()
    cam = (world - frame.pose.position) @ r
    uvw = cam @ frame.info.matrix().T
    u, v = uvw[:, 0] / uvw[:, 2], uvw[:, 1] / uvw[:, 2]
    seen = (cam[:, 2] > frame.info.near) & (u >= 0) & (u < frame.info.width)
    seen &= (v >= 0) & (v < frame.info.height)
    return local[seen, :2]


def _polygon_area(xy: np.ndarray) -> float:
    hull = cv2.convexHull(xy.astype(np.float32)).reshape(-1, 2)
    return float(cv2.contourArea(hull))


# -- point clouds --------------------------------------------------------------------------------


def test_depth_points_project_back_onto_their_pixels():
    """Back-projection and projection are inverses; NaN depth gives no point; masks select."""
    info = CameraInfo(64, 48, 50.0, 52.0, 31.5, 24.0, 0.2, 5.0)
    rng = np.random.default_rng(1)
    depth = rng.uniform(0.5, 3.0, (48, 64)).astype(np.float32)
    depth[5:9, 10:20] = np.nan
    pose = Pose(
        np.array([1.0, -2.0, 0.9]), Rotation.from_euler("xyz", [-110, 5, 30], True).as_quat()
    )
    frame = CameraFrame(np.zeros((48, 64, 3), np.uint8), depth, info, pose, 0.0)
    pts = depth_to_points(frame)
    assert len(pts) == 48 * 64 - 40
    u, v, z = project(pts, frame)
    rows, cols = pixels_of_points(frame)
    assert np.allclose(u, cols) and np.allclose(v, rows)
    assert np.allclose(z, depth[rows, cols], atol=1e-5)
    mask = np.zeros((48, 64), bool)
    mask[:, :32] = True
    assert len(depth_to_points(frame, mask=mask, stride=2)) == 24 * 16 - 2 * 5  # minus NaNs
    behind = project(np.array([pose.position - pose.rotation.apply([0, 0, 1.0])]), frame)
    assert np.isnan(behind[0]).all()


# -- table planes --------------------------------------------------------------------------------

TABLES = {
    "flat": dict(DESK),
    "tilted_10deg": {**DESK, "x": 0.8, "tilt_deg": 10},
    "tilted_10deg_sideways": {**DESK, "x": 0.75, "tilt_deg": -10, "tilt_axis": "x"},
}


@pytest.mark.parametrize("name", list(TABLES))
def test_the_desk_top_is_found_with_its_height_tilt_and_visible_extent(scene, name):
    """Plane height within 1 cm and normal within 2 degrees of the spec; the outline covers
    what the camera could see of the top to within 3 cm on every side."""
    s, m = scene(
        mission(
            [{"type": "spam", "on": "desk", "at": [0.0, 0.1]}], world={"tables": [TABLES[name]]}
        )
    )
    table = m.spec.world.tables[0]
    frame = s.robot.head_rgbd()
    found = find_table(frame)
    assert found is not None
    truth = table_top_frame(table)
    true_normal = truth.rotation.apply([0.0, 0.0, 1.0])
    assert _angle_deg(found.normal, true_normal) < 2.0
    assert found.height_at(truth.position[:2]) == pytest.approx(table.size[2], abs=0.01)

    seen = _visible_top(frame, table)
    outline = truth.rotation.inv().apply(found.polygon() - truth.position)
    assert np.abs(outline[:, 2]).max() < 0.01  # the outline lies on the true top
    assert outline[:, :2].min(axis=0) == pytest.approx(seen.min(axis=0), abs=0.03)
    assert outline[:, :2].max(axis=0) == pytest.approx(seen.max(axis=0), abs=0.03)
    assert _polygon_area(outline[:, :2]) == pytest.approx(_polygon_area(seen), rel=0.1)


def test_the_collision_box_reaches_from_the_top_to_the_floor_around_the_legs(scene):
    """The box's top face is the table top, it reaches the floor, and the legs under the seen
    part of the top are inside it (the planner cannot see them, the box stands in for them)."""
    s, m = scene(mission([], world={"tables": [TABLES["tilted_10deg"]]}))
    table = m.spec.world.tables[0]
    found = find_table(s.robot.head_rgbd())
    centre, half, quat = found.collision_box()
    box = Pose(centre, quat)
    signs = np.array([[i, j, k] for i in (-1, 1) for j in (-1, 1) for k in (-1, 1)], float)
    corners = box.transform_points(signs * half)
    assert corners[:, 2].min() <= 0.0
    top_face = corners[signs[:, 2] > 0]
    assert np.abs(found.signed_distance(top_face)).max() < 1e-6

    top = table_top_frame(table)
    lx, ly, height = table.size
    inside = 0
    for sx in (-1, 1):
        for sy in (-1, 1):  # the legs as the world builder makes them, sampled down their axis
            foot = np.array([sx * (lx / 2 - 0.04), sy * (ly / 2 - 0.04)])
            leg = top.apply(
                np.column_stack([np.tile(foot, (5, 1)), -np.linspace(0.05, height - 0.05, 5)])
            )
            if not found.inside(leg[:1]).all():
                continue  # this leg stands under a part of the top the camera did not see
            local = box.rotation.inv().apply(leg - centre)
            assert (np.abs(local) <= half + 1e-9).all(), f"leg {sx, sy} sticks out of the box"
            inside += 1
    assert inside >= 2


def test_two_tables_in_view_are_two_planes(scene):
    """A second, lower table beside the desk is a plane of its own, not merged into the desk."""
    side = {"name": "side", "x": 0.9, "y": -0.55, "size": [0.4, 0.4, 0.5]}
    desk = {**DESK, "y": 0.2}
    s, _ = scene(mission([], world={"tables": [desk, side]}))
    assert s.robot.gaze_at([0.8, -0.2, 0.5]).succeeded
    found = find_tables(s.robot.head_rgbd())
    assert len(found) == 2
    heights = sorted(t.height_at(t.centre[:2]) for t in found)
    assert heights == pytest.approx([0.5, 0.72], abs=0.01)
    for t in found:
        assert t.tilt_deg < 2.0


# -- voxels --------------------------------------------------------------------------------------

TARGET = {"type": "box", "on": "desk", "at": [-0.05, -0.15], "yaw_deg": 30}
SPAM = {"type": "spam", "on": "desk", "at": [0.0, 0.1]}


def _footprint(s, name: str, kind: str, yaw_deg: float = 0.0, margin: float = 0.01):
    """The true volume of an object (ground truth pose, catalog size) as an exclusion box."""
    pos, _ = s.truth.pose(name)
    return ExcludeBox(pos, np.asarray(object_type(kind).size_m) / 2, math.radians(yaw_deg), margin)


def test_voxels_keep_the_obstacles_and_drop_floor_table_and_target(scene):
    s, m = scene(mission([SPAM, TARGET]))
    frame = s.robot.head_rgbd()
    table = find_table(frame)
    target = _footprint(s, "box", "box", TARGET["yaw_deg"], margin=0.02)
    voxels = VoxelMap.from_frame(frame, table=table, exclude=target)
    spam = _footprint(s, "spam", "spam")
    assert voxels.count_in(spam) >= 20  # the can is an obstacle, where it stands
    assert voxels.count_in(target) == 0  # the target's footprint is free for the cup
    top = table_top_frame(m.spec.world.tables[0])
    empty = ExcludeBox(top.apply(np.array([0.12, -0.05, 0.05])), np.array([0.08, 0.08, 0.06]))
    assert voxels.count_in(empty) == 0  # an empty part of the desk is free
    centres = voxels.centres()
    assert centres[:, 2].min() > 0.02  # no floor
    on_desk = np.abs(centres[:, 2] - 0.72) < 0.012
    over = (np.abs(centres[:, 0] - DESK["x"]) < 0.25) & (np.abs(centres[:, 1]) < 0.4)
    assert not (on_desk & over).any()  # no table top

    # the target given as an image mask instead (what a detector gives): its pixels are dropped
    signs = np.array([[i, j, k] for i in (-1, 1) for j in (-1, 1) for k in (-1, 1)], float)
    c, sn = math.cos(target.yaw), math.sin(target.yaw)
    local = signs * (target.half_extents + target.margin)
    corners = target.centre + local @ np.array([[c, sn, 0], [-sn, c, 0], [0, 0, 1.0]])
    u, v, _ = project(corners, frame)
    mask = np.zeros(frame.depth.shape, np.uint8)
    cv2.fillConvexPoly(mask, cv2.convexHull(np.column_stack([u, v]).astype(np.int32)), 1)
    masked = VoxelMap.from_frame(frame, table=table, exclude=mask.astype(bool))
    assert masked.count_in(target) == 0 and masked.count_in(spam) >= 20

    # the same frame with nothing removed shows what the removal took away (the checks bite)
    raw = VoxelMap.from_frame(frame, floor_z=-1.0)
    assert raw.count_in(target) > 0
    raw_c = raw.centres()
    assert (np.abs(raw_c[:, 2] - 0.72) < 0.012).sum() > 100
    assert (raw_c[:, 2] < 0.02).sum() > 100
    assert set(voxels.keys.tolist()) <= set(raw.keys.tolist())


def test_voxel_maps_of_two_views_merge(scene):
    """Looking left and right over the desk: the merged map holds both views' obstacles."""
    s, _ = scene(mission([SPAM, {"type": "mustard", "on": "desk", "at": [0.1, -0.3]}]))
    maps = []
    for gaze in ([0.7, 0.35, 0.72], [0.7, -0.45, 0.72]):
        assert s.robot.gaze_at(gaze).succeeded
        frame = s.robot.head_rgbd()
        maps.append(VoxelMap.from_frame(frame, table=find_table(frame)))
    merged = maps[0].merge(maps[1])
    assert len(merged) >= max(len(maps[0]), len(maps[1]))
    for vm in maps:
        assert merged.occupied(vm.centres()).all()
    for name in ("spam", "mustard"):
        assert merged.count_in(_footprint(s, name, name)) >= 10
    with pytest.raises(ValueError):
        maps[0].merge(VoxelMap(maps[1].keys, voxel=0.02))
    centre, half, _ = floor_box()
    assert centre[2] + half[2] == pytest.approx(0.0)


# -- the storage box marker ----------------------------------------------------------------------


def _look_at_box(s, m):
    """Drive to the map's drop point and look at the middle of the box's front wall."""
    wp = m.spec.map.waypoints[m.spec.map.drop_point]
    assert s.robot.move_base(Pose2D(wp.x, wp.y, math.radians(wp.yaw_deg))).succeeded
    b = m.spec.world.storage_box
    yaw = math.radians(b.yaw_deg)
    front = np.array([b.x - b.size[0] / 2 * math.cos(yaw), b.y - b.size[0] / 2 * math.sin(yaw)])
    assert s.robot.gaze_at([front[0], front[1], b.size[2] / 2]).succeeded
    return s.robot.head_rgbd()


def test_the_storage_box_is_located_from_its_marker(scene):
    """Default mission: from the drop point the robot reads marker 7 and puts the box centre
    within 2 cm of the mission's storage box, heading within 3 degrees."""
    s, m = scene(ROOT / "missions" / "demo.yaml")
    frame = _look_at_box(s, m)
    b = m.spec.world.storage_box
    side = m.spec.world.storage_box.marker_side()  # the printed size, a map fact
    markers = detect_markers(frame, side)
    assert [mk.id for mk in markers] == [b.marker_id]
    mk = markers[0]
    assert mk.depth_points > 100 and mk.reprojection_px < 1.0
    box = box_pose_from_marker(mk, b.size)
    truth = np.array([b.x, b.y, b.size[2] / 2])
    assert np.linalg.norm(box.position - truth) < 0.02
    heading = math.degrees(box.rotation.as_euler("zyx")[0])
    assert abs(math.remainder(heading - b.yaw_deg, 360)) < 3.0
    # PnP alone (no depth) still lands within a few centimetres
    pnp = box_pose_from_marker(detect_markers(frame, side, use_depth=False)[0], b.size)
    assert np.linalg.norm(pnp.position - truth) < 0.04
    # the marker frame: z out of the wall (towards -y here), y up
    assert _angle_deg(mk.normal, [0.0, -1.0, 0.0]) < 3.0
    assert _angle_deg(mk.pose.rotation.apply([0.0, 1.0, 0.0]), [0.0, 0.0, 1.0]) < 3.0


#: a drawn room (wild seed 101, try 15): the drop point sees the box's marker 66 degrees off
#: its normal and from above, almost edge on
SLANTED_BOX = {
    "name": "slanted-marker",
    "seed": 0,
    "map": {
        "start": "drop",
        "viewpoints": ["drop"],
        "drop_point": "drop",
        "waypoints": {"drop": {"x": 0.535, "y": -0.692, "yaw_deg": 27.2, "gaze": [0.7, 0, 0.2]}},
    },
    "world": {
        "storage_box": {"x": 1.197, "y": -0.351, "yaw_deg": -38.6, "size": [0.3, 0.25, 0.2]},
        "tables": [{"name": "desk", "x": -0.5, "y": 1.5, "size": [0.4, 0.8, 0.72]}],
        "objects": [{"type": "card", "on": "desk", "at": [0.0, 0.0]}],
    },
    "tasks": [{"pick": "card", "then": "lay_down"}],
}


def test_a_marker_seen_almost_edge_on_is_passed_over_and_the_box_found_by_its_shape(
    scene, monkeypatch
):
    """Seen so slanted, the marker's two PnP poses fit its corners alike, and one put the box
    30 cm off, behind its marker, where the card was then dropped onto the floor. Such a
    marker is passed over, and the box is found by its shape in the same frame."""
    s, m = scene(SLANTED_BOX)
    wp = m.spec.map.waypoints["drop"]
    assert s.robot.move_base(Pose2D(wp.x, wp.y, math.radians(wp.yaw_deg))).succeeded
    b = m.spec.world.storage_box
    assert s.robot.gaze_at([b.x, b.y, b.size[2]]).succeeded
    pan = s.robot.joint_state()["head_pan_joint"] + 0.3  # the search's next look holds it
    assert s.robot.move_joints({"head_pan_joint": pan}).succeeded
    frame = s.robot.head_rgbd()
    assert detect_markers(frame, b.marker_side()) == []  # too slanted to trust
    monkeypatch.setattr(markers, "MAX_SLANT_DEG", 90.0)
    assert len(detect_markers(frame, b.marker_side())) == 1  # it is in the image all right
    shaped = find_box_by_shape(frame, b.size, near=np.array([b.x, b.y]))
    assert shaped is not None
    assert np.linalg.norm(shaped.position[:2] - [b.x, b.y]) < 0.03


def test_other_dictionaries_and_ids_are_not_reported(scene):
    s, m = scene(ROOT / "missions" / "demo.yaml")
    frame = _look_at_box(s, m)
    side = m.spec.world.storage_box.marker_side()
    assert detect_markers(frame, side, ids={3}) == []
    assert detect_markers(frame, side, dictionary=cv2.aruco.DICT_6X6_250) == []
    assert detect_markers(replace(frame, dropped=True), side) == []
