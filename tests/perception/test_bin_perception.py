"""Seeing into a bin: the height map from depth, slice segmentation (seed 003), blobs, pick
points scored by free space, highest first (seed 001); drawn scenes, then one real pile."""

from __future__ import annotations

import math

import numpy as np
import pytest
import yaml
from scipy.spatial.transform import Rotation

from top_app.perception.bin.blobs import blobs
from top_app.perception.bin.height_map import CELL_M, BinView, HeightMap, height_map
from top_app.perception.bin.highest_first import highest_first
from top_app.perception.bin.pick_points import CUP_RADIUS_M, MAX_TILT_DEG, gap_score, pick_points
from top_app.perception.bin.slices import slice_segments
from top_app.robot.types import CameraFrame, CameraInfo, Pose

INNER = (0.4, 0.3, 0.15)
LEVEL = BinView(Pose(np.zeros(3), np.array([0.0, 0.0, 0.0, 1.0])), INNER)
INFO = CameraInfo(640, 480, 554.0, 554.0, 320.0, 240.0, near=0.3, far=3.0)


def _grid() -> tuple[np.ndarray, np.ndarray]:
    """Bin-frame x, y of every cell centre of LEVEL's height map."""
    rows, cols = round(INNER[1] / CELL_M), round(INNER[0] / CELL_M)
    r, c = np.indices((rows, cols))
    return -INNER[0] / 2 + (c + 0.5) * CELL_M, -INNER[1] / 2 + (r + 0.5) * CELL_M


def _map(heights: np.ndarray) -> HeightMap:
    return HeightMap(heights, CELL_M, LEVEL)


def _dome(x, y, at, radii, height) -> np.ndarray:
    """A fruit-like cap: an ellipsoid's top half, 0 outside."""
    d = ((x - at[0]) / radii[0]) ** 2 + ((y - at[1]) / radii[1]) ** 2
    return np.where(d < 1, height * np.sqrt(np.clip(1 - d, 0, 1)), 0.0)


def _slab(x, y, at, size, yaw_deg, top) -> np.ndarray:
    c, s = math.cos(math.radians(yaw_deg)), math.sin(math.radians(yaw_deg))
    u, v = c * (x - at[0]) + s * (y - at[1]), -s * (x - at[0]) + c * (y - at[1])
    return np.where((np.abs(u) < size[0] / 2) & (np.abs(v) < size[1] / 2), top, 0.0)


def test_two_touching_domes_are_two_objects_and_what_lies_deep_is_left_out():
    """Seed 003's avocados: touching, each with a peak of its own; a third far below the
    top layer is not cut yet."""
    x, y = _grid()
    h = np.maximum.reduce([
        _dome(x, y, (-0.04, 0.0), (0.04, 0.03), 0.06),
        _dome(x, y, (0.035, 0.005), (0.04, 0.03), 0.055),
        _dome(x, y, (0.0, 0.1), (0.04, 0.03), 0.003),
    ])  # fmt: skip
    labels = slice_segments(h)
    assert labels.max() == 2
    found = sorted(blobs(labels, _map(h)), key=lambda b: b.centroid[0])
    assert np.linalg.norm(found[0].centroid - [-0.04, 0.0]) < 0.006
    assert np.linalg.norm(found[1].centroid - [0.035, 0.005]) < 0.006


def test_a_noisy_flat_top_is_one_object_and_a_box_on_a_box_is_the_top_one():
    rng = np.random.default_rng(1)
    x, y = _grid()
    lower = _slab(x, y, (0.0, 0.0), (0.16, 0.12), 0, 0.028)  # a tray, seen all round the box
    upper = _slab(x, y, (0.02, 0.01), (0.085, 0.073), 30, 0.056)
    h = np.maximum(lower, upper) + np.where(lower + upper > 0, rng.normal(0, 0.0015, x.shape), 0)
    labels = slice_segments(h)
    assert labels.max() == 2  # the noise made no objects of its own
    top = max(blobs(labels, _map(h)), key=lambda b: b.top_m)
    assert np.linalg.norm(top.centroid - [0.02, 0.01]) < 0.005
    assert top.top_m == pytest.approx(0.056, abs=0.003)
    assert abs(math.degrees(top.angle) - 30) < 5 or abs(math.degrees(top.angle) + 60) < 5


def test_blob_axes_and_pivots_of_an_ellipse():
    x, y = _grid()
    c, s = math.cos(math.radians(25)), math.sin(math.radians(25))
    u, v = c * (x - 0.03) + s * (y + 0.02), -s * (x - 0.03) + c * (y + 0.02)
    h = np.where((u / 0.05) ** 2 + (v / 0.02) ** 2 < 1, 0.03, 0.0)
    (blob,) = blobs(slice_segments(h), _map(h))
    assert np.linalg.norm(blob.centroid - [0.03, -0.02]) < 0.002
    assert math.degrees(blob.angle) == pytest.approx(25, abs=2)
    assert blob.major_m == pytest.approx(0.1, abs=0.006)
    assert blob.minor_m == pytest.approx(0.04, abs=0.006)
    assert blob.solidity > 0.97
    ends = blob.pivots[:2] - blob.centroid
    assert np.allclose(np.linalg.norm(ends, axis=1), 0.05, atol=0.004)


def test_the_pick_point_keeps_clear_of_a_taller_neighbour_and_a_steep_top_has_none():
    x, y = _grid()
    box = _slab(x, y, (0.0, 0.0), (0.085, 0.073), 0, 0.028)
    tall = _slab(x, y, (0.075, 0.0), (0.05, 0.05), 0, 0.09)  # a can beside its +x side
    h = np.maximum(box, tall)
    labels = slice_segments(h, depth_m=0.1)
    found = blobs(labels, _map(h))
    box_label = next(b.label for b in found if b.top_m < 0.05)
    best = next(p for p in pick_points(labels, _map(h), found) if p.label == box_label)
    assert best.xy[0] < 0.0  # away from the can, towards the open side
    assert best.gap_score > 0.5 and best.gap_m > 0.035
    assert gap_score(0.0) < 0.01 and gap_score(0.035) == pytest.approx(0.5) and gap_score(1) > 0.99
    steep = np.where(box > 0, 0.01 + np.tan(math.radians(MAX_TILT_DEG + 10)) * (x + 0.05), 0.0)
    steep_labels = slice_segments(steep, depth_m=0.2)
    assert pick_points(steep_labels, _map(steep), blobs(steep_labels, _map(steep))) == []


def test_no_pick_point_puts_the_lip_over_the_top_s_edge():
    """A workpiece-narrow top (30 mm): the points part way to its side pivots would hang the
    18 mm lip over the edge (a third of its rim sealed nothing in random bin_d tries); the
    centroid and the points along its length remain."""
    x, y = _grid()
    h = _slab(x, y, (0.0, 0.0), (0.06, 0.03), 0, 0.02)
    labels = slice_segments(h)
    points = pick_points(labels, _map(h), blobs(labels, _map(h)))
    assert any(np.linalg.norm(p.xy) < 0.002 for p in points)
    assert all(abs(p.xy[1]) + CUP_RADIUS_M <= 0.015 + CELL_M for p in points)
    assert any(abs(p.xy[0]) > 0.01 for p in points)


def _looking_down(scene) -> CameraFrame:
    """A camera 0.8 m above the bin's floor, straight down: depth by a ray per pixel onto the
    height field ``scene(x, y)`` (flat tops: where the ray meets each top, the nearest wins)."""
    eye = np.array([0.0, 0.0, 0.8])
    v, u = np.indices((INFO.height, INFO.width), dtype=float)
    dx, dy = (u - INFO.cx) / INFO.fx, (v - INFO.cy) / INFO.fy  # per unit depth, optical frame
    depth = np.full(u.shape, np.nan)
    for top in scene["tops"]:  # each (height, footprint function of x, y)
        z = eye[2] - top[0]
        hit = top[1](dx * z, -dy * z)  # optical y is map -y looking down
        depth = np.where(hit & ~(depth < z), z, depth)
    floor = eye[2]
    depth = np.where(np.isnan(depth), floor, depth)
    pose = Pose(eye, Rotation.from_euler("x", 180, degrees=True).as_quat())
    return CameraFrame(np.zeros((INFO.height, INFO.width, 3), np.uint8), depth, INFO, pose, 0.0)


def test_the_height_map_and_the_highest_first_order_from_a_depth_frame():
    def square(cx, cy, half):
        return lambda x, y: (np.abs(x - cx) < half) & (np.abs(y - cy) < half)

    frame = _looking_down({"tops": [(0.028, square(-0.08, 0.0, 0.03)),
                                    (0.056, square(0.07, 0.03, 0.03))]})  # fmt: skip
    hm = height_map(frame, LEVEL)
    x, y = _grid()
    inside = (np.abs(x - 0.07) < 0.025) & (np.abs(y - 0.03) < 0.025)
    assert np.allclose(hm.heights[inside], 0.056, atol=0.001)
    assert np.allclose(hm.heights[(np.abs(x) < 0.01) & (np.abs(y) < 0.01)], 0.0)  # the floor
    pixels = [(INFO.cx + INFO.fx * -0.08 / 0.772, INFO.cy), (INFO.cx + INFO.fx * 0.07 / 0.744,
              INFO.cy - INFO.fy * 0.03 / 0.744)]  # fmt: skip
    order = highest_first(frame, LEVEL, pixels)
    assert [i for i, _ in order] == [1, 0]
    assert order[0][1] == pytest.approx(0.056, abs=0.001)


def test_a_real_pile_seen_by_the_head_camera_is_cut_into_its_top_objects(tmp_path):
    """Boxes dropped into a bin on the floor, seen from the start pose 0.75 m away: every
    top-layer object found lies on a real box (its centre within a box's half diagonal of
    one: a box half under another shows only its strip), no more are found than there are,
    the highest box is found whole, and the best pick point lies on a found object."""
    import pybullet as p

    from top_app.missions.loader import load_mission
    from top_app.sim.session import start_session

    data = {
        "name": "pile",
        "seed": 4,
        "map": {
            "waypoints": {"start": {"x": 0.0, "y": 0.0, "gaze": [0.75, 0.0, 0.0]}},
            "start": "start",
            "viewpoints": ["start"],
        },
        "world": {
            "bins": [
                {
                    "name": "bin_a",
                    "at": [0.75, 0.0],
                    "inner_size": [0.42, 0.32, 0.12],
                    "fill": [{"type": "box", "count": 7}],
                }
            ]
        },
    }
    path = tmp_path / "pile.yaml"
    path.write_text(yaml.safe_dump(data))
    mission = load_mission(path)
    s = start_session(mission)
    try:
        spec = mission.spec.world.bins[0]
        frame = s.sim.bodies["bin_a"].info["frame"]  # the bin's pose, as its marker would give
        floor = Pose(frame.apply(np.array([0.0, 0.0, spec.wall_m])), frame.rotation.as_quat())
        view = BinView(floor, spec.inner_size)
        hm = height_map(s.robot.head_rgbd(), view)
        labels = slice_segments(hm.heights)
        found = blobs(labels, hm)
        truth = []  # the boxes' centres in the floor's frame (scoring the test, not the robot)
        for body in s.sim.objects():
            pos, _ = p.getBasePositionAndOrientation(body.id, physicsClientId=s.sim.client)
            truth.append(frame.rotation.inv().apply(np.array(pos) - floor.position))
        truth = np.array(truth)
        assert found
        assert len(found) <= len(truth)
        for blob in found:
            assert np.min(np.linalg.norm(truth[:, :2] - blob.centroid, axis=1)) < 0.056
        highest = truth[np.argmax(truth[:, 2]), :2]
        assert min(np.linalg.norm(b.centroid - highest) for b in found) < 0.01
        best = pick_points(labels, hm, found)[0]
        assert best.label in {b.label for b in found}
    finally:
        s.close()


@pytest.mark.parametrize("dropped", [True, False])
def test_no_depth_no_heights(dropped):
    frame = CameraFrame(np.zeros((4, 4, 3), np.uint8), None, INFO, LEVEL.floor, 0.0, dropped)
    hm = height_map(frame, LEVEL)
    assert np.isnan(hm.heights).all() and slice_segments(hm.heights).max() == 0


@pytest.mark.parametrize("begins_m, cut", [(0.07, True), (0.1, False)])
def test_a_top_is_cut_by_the_near_wall_only_where_the_sight_line_over_it_grazes_it(begins_m, cut):
    """The head looks over the -x wall (15 cm) from beyond it: 10 cm of floor behind it hidden.
    A 4.5 cm top seen from 7 cm in begins where the sight line over the wall meets that height
    (its near part may lie in the shadow); one seen from 10 cm in begins there."""
    from top_app.perception.bin.height_map import cut_by_near_wall

    x, y = _grid()
    heights = np.zeros_like(x)
    into = x + INNER[0] / 2  # from the -x wall inwards
    heights[into < 0.1] = np.nan
    box = (into >= begins_m) & (into < begins_m + 0.1) & (np.abs(y) < 0.03)
    heights[box] = 0.045  # the shadow at 4.5 cm: 10 cm x (1 - 4.5 / 15) = 7 cm
    labels = box.astype(int)
    assert cut_by_near_wall(_map(heights), labels, np.array([-1.0, 0.0]), 0.04) == (
        {1} if cut else set()
    )


def test_a_thin_object_the_depth_cannot_tell_from_the_floor_is_one_where_the_detector_sees_it():
    """A packet lying flat, its top within the depth's noise of the floor: no slice region.
    The detector's instance there makes one, at the class's thickness, with a pick point; an
    instance of a thick class, or one on a region already, makes none."""
    from top_app.perception.bin.detector_split import thin_objects
    from top_app.perception.detector.infer import Detection
    from top_app.perception.localize import THICKNESS

    def footprint(x, y):
        return (np.abs(x - 0.05) < 0.03) & (np.abs(y) < 0.02)

    frame = _looking_down({"tops": [(0.002, footprint)]})
    hm = height_map(frame, LEVEL)
    labels = slice_segments(hm.heights)
    assert not labels.any()  # the slices see nothing
    v, u = np.indices((INFO.height, INFO.width), dtype=float)
    z = 0.8 - 0.002
    mask = footprint((u - INFO.cx) / INFO.fx * z, -(v - INFO.cy) / INFO.fy * z)
    rows, cols = np.nonzero(mask)
    box = (float(cols.min()), float(rows.min()), float(cols.max()), float(rows.max()))
    packet = Detection("sauce_pepper", 0.9, box, mask)
    out, raised = thin_objects(labels, hm, frame, [packet], THICKNESS)
    assert set(np.unique(out)) == {0, 1}
    x, y = _grid()
    assert (out[footprint(x, y)] == 1).mean() > 0.9
    assert np.allclose(raised.heights[out == 1], THICKNESS["sauce_pepper"])
    found = blobs(out, raised, 4e-4)
    assert len(found) == 1 and pick_points(out, raised, found)
    # a thick class's instance there is a box the slices would see: none made
    box_there = Detection("cracker_saltine", 0.9, box, mask)
    assert not thin_objects(labels, hm, frame, [box_there], THICKNESS)[0].any()


def _mask_of(footprint, z: float) -> tuple[tuple[float, float, float, float], np.ndarray]:
    """The image box and mask of a footprint seen by ``_looking_down`` at depth ``z``, grown
    by a pixel (a detector's mask spills onto the floor round a small object)."""
    from scipy import ndimage

    v, u = np.indices((INFO.height, INFO.width), dtype=float)
    mask = ndimage.binary_dilation(
        footprint((u - INFO.cx) / INFO.fx * z, -(v - INFO.cy) / INFO.fy * z)
    )
    rows, cols = np.nonzero(mask)
    return (float(cols.min()), float(rows.min()), float(cols.max()), float(rows.max())), mask


def test_a_pushpin_lying_head_down_is_an_object_the_nozzle_seals_one_on_its_side_is_not():
    """Pushpins are smaller than any blob the slices keep (a 10 mm head): the detector's
    instances make them. A pin head down shows one flat head 3 mm over the floor with its
    needle's spike in the middle: one level, a pick point for seed 001's nozzle at its centre
    (its bore takes the needle), none for the 18 mm cup. A pin on its side shows its head
    tilted from 4 to 10 mm: no flat top for either."""
    from top_app.perception.bin.detector_split import thin_objects
    from top_app.perception.detector.infer import Detection
    from top_app.perception.localize import FOOTPRINT_M2, THICKNESS
    from top_app.robot.tools import NOZZLE, SUCTION

    def disc(cx, r):
        return lambda x, y: (x - cx) ** 2 + y**2 < r * r

    def strip(x0, x1):
        return lambda x, y: (x >= x0) & (x < x1) & (np.abs(y) < 0.0025)

    down, side = 0.05, -0.05
    tilted = [(0.004 + 0.002 * k, strip(side - 0.005 + 0.0025 * k, side - 0.0025 + 0.0025 * k))
              for k in range(4)]  # fmt: skip
    frame = _looking_down({"tops": [(0.003, disc(down, 0.005)), (0.011, disc(down, 0.0005)),
                                    *tilted]})  # fmt: skip
    hm = height_map(frame, LEVEL)
    labels = slice_segments(hm.heights)
    assert not labels.any()  # too small for the slices
    pins = []
    for footprint in (disc(down, 0.005), strip(side - 0.005, side + 0.005)):
        box, mask = _mask_of(footprint, 0.797)
        pins.append(Detection("pushpin", 0.8, box, mask))
    out, raised = thin_objects(labels, hm, frame, pins, THICKNESS, FOOTPRINT_M2)
    x, y = _grid()
    head = (x - down) ** 2 + y**2 < 0.004**2
    assert set(np.unique(out[head])) == {1} and out.max() == 2  # and the pin on its side
    assert np.allclose(raised.heights[out == 1], 0.003, atol=0.001)  # the needle's spike too
    found = blobs(out, raised, 1.5 * NOZZLE.lip_area_m2)
    by_nozzle = pick_points(out, raised, found, NOZZLE)
    assert by_nozzle and {p.label for p in by_nozzle} == {1}
    assert np.linalg.norm(by_nozzle[0].xy - [down, 0.0]) < 0.0015
    assert not pick_points(out, raised, found, SUCTION)
