"""Model-based registration (seed 001): poses recovered from rendered depth, the mismatch
filter catching a workpiece lying back up, and the model cloud's and hypotheses' geometry.

The rendered scenes are built here in a pybullet DIRECT client (a floor and one body) and seen
by the head camera's intrinsics with its depth imperfections (seeded), from 0.7 m at 50
degrees below the horizontal. The object's points are cut with the renderer's segmentation
(standing in for the detector's mask). Run with ``-s`` to see the measured errors and times.
"""

from __future__ import annotations

import math
import time
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import pybullet as p
import pytest
from scipy.spatial.transform import Rotation

from top_app.perception.pointcloud import camera_to_map, points_in_camera
from top_app.perception.registration import (
    WORKPIECE_BOXES,
    Box,
    accept,
    box_cloud,
    boxes_cloud,
    front_up,
    hypotheses,
    model_of,
    register,
    visible,
    workpiece_cloud,
)
from top_app.perception.registration.align import Registration
from top_app.robot.types import CameraFrame, Pose
from top_app.sim.cameras import HEAD_CAMERA, DepthRealism, realistic_depth, render
from top_app.sim.object_catalog import object_type

BOX_SIZE = (0.09, 0.06, 0.03)
#: a box's shape is its own under these (half turns about its axes): poses equal up to them
BOX_SYMMETRIES = [np.diag(v) for v in ([1, 1, 1], [1, -1, -1], [-1, 1, -1], [-1, -1, 1])]
#: back up, the workpiece's boss is under the plate and unseen: what is seen (a plate) is
#: itself under a half turn about z, so the registration cannot tell those two poses apart
BACK_UP_SYMMETRIES = [np.eye(3), np.diag([-1.0, -1.0, 1.0])]
NO_SYMMETRY = [np.eye(3)]
YAW_OFF = math.radians(10)
CENTRE_OFF = np.array([0.007, -0.007, 0.0])  # ~1 cm
NORMAL_OFF = Rotation.from_rotvec([math.radians(2), 0.0, 0.0])


@dataclass(frozen=True)
class Seen:
    """A rendered object: its cut-out points (world), the truth, the direction to the camera."""

    points: np.ndarray
    truth: np.ndarray  # 4x4 body (model) -> world
    towards_camera: np.ndarray


def _look_at(eye: np.ndarray, target: np.ndarray) -> np.ndarray:
    """Quaternion of an optical frame (z forward, x right, y down) at ``eye`` facing target."""
    z = (target - eye) / np.linalg.norm(target - eye)
    x = np.cross(z, [0.0, 0.0, 1.0])
    x /= np.linalg.norm(x)
    return Rotation.from_matrix(np.column_stack([x, np.cross(z, x), z])).as_quat()


def _render(
    boxes: Sequence[Box], rotation: Rotation, position: Sequence[float], settle: bool
) -> Seen:
    """One body made of ``boxes`` over a floor at z = 0, optionally dropped and let come to
    rest, seen from 0.7 m at 50 degrees elevation with realistic (seeded) depth."""
    c = p.connect(p.DIRECT)
    try:
        p.setGravity(0, 0, -9.81, physicsClientId=c)
        floor = [0.4, 0.4, 0.005]
        p.createMultiBody(
            0,
            p.createCollisionShape(p.GEOM_BOX, halfExtents=floor, physicsClientId=c),
            p.createVisualShape(p.GEOM_BOX, halfExtents=floor, physicsClientId=c),
            [0, 0, -0.005],
            physicsClientId=c,
        )
        half = [[s / 2 for s in b.size] for b in boxes]
        at = [list(b.centre) for b in boxes]
        kinds = [p.GEOM_BOX] * len(boxes)
        body = p.createMultiBody(
            0.05,
            p.createCollisionShapeArray(
                kinds, halfExtents=half, collisionFramePositions=at, physicsClientId=c
            ),
            p.createVisualShapeArray(
                kinds,
                halfExtents=half,
                visualFramePositions=at,
                rgbaColors=[[0.7, 0.7, 0.75, 1]] * len(boxes),
                physicsClientId=c,
            ),
            list(position),
            rotation.as_quat().tolist(),
            physicsClientId=c,
        )
        for _ in range(480 if settle else 0):
            p.stepSimulation(physicsClientId=c)
        pos, quat = p.getBasePositionAndOrientation(body, physicsClientId=c)
        pos = np.array(pos)
        el, az = math.radians(50), math.radians(-120)
        eye = pos + 0.7 * np.array(
            [math.cos(el) * math.cos(az), math.cos(el) * math.sin(az), math.sin(el)]
        )
        cam_q = _look_at(eye, pos)
        shot = render(c, HEAD_CAMERA, eye, cam_q, segmentation=True)
    finally:
        p.disconnect(c)
    depth = realistic_depth(shot.depth, HEAD_CAMERA, np.random.default_rng(1), DepthRealism())
    frame = CameraFrame(shot.rgb, depth, HEAD_CAMERA, Pose(eye, cam_q), 0.0)
    assert shot.segmentation is not None
    pts = camera_to_map(points_in_camera(frame, mask=shot.segmentation == body), frame)
    truth = np.eye(4)
    truth[:3, :3] = Rotation.from_quat(quat).as_matrix()
    truth[:3, 3] = pos
    return Seen(pts, truth, (eye - pos) / np.linalg.norm(eye - pos))


def _errors(pose: np.ndarray, truth: np.ndarray, symmetries=NO_SYMMETRY) -> tuple[float, float]:
    """(translation mm, rotation degrees) of ``pose`` from ``truth``, the rotation up to the
    shape's symmetries."""
    dt = 1000 * float(np.linalg.norm(pose[:3, 3] - truth[:3, 3]))
    rel = truth[:3, :3].T @ pose[:3, :3]
    ang = min(Rotation.from_matrix(rel @ s.T).magnitude() for s in symmetries)
    return dt, math.degrees(ang)


def _guess(seen: Seen, model, yaw: float, back_up: bool = False) -> list[np.ndarray]:
    """Hypotheses from a perturbed top face: the centre ~1 cm, the normal 2 degrees and the
    yaw 10 degrees off the truth."""
    n = seen.truth[:3, 2] * (-1.0 if back_up else 1.0)
    z_min, z_max = model.z_range
    top = seen.truth[:3, 3] + n * (-z_min if back_up else z_max) + CENTRE_OFF
    return hypotheses(top, NORMAL_OFF.apply(n), yaw + YAW_OFF, model)


def _timed_register(seen: Seen, model, starts) -> tuple[Registration, float]:
    t0 = time.perf_counter()
    reg = register(seen.points, model, starts, seen.towards_camera)
    return reg, time.perf_counter() - t0


# ---- registration on rendered clouds ---------------------------------------------------


@pytest.fixture(scope="module")
def tilted_box() -> tuple[Seen, float]:
    """A box at 35 degrees yaw, tilted ~5 degrees, its lowest corner 1 mm over the floor."""
    yaw = math.radians(35)
    rot = Rotation.from_rotvec([math.radians(4), math.radians(-3), 0]) * Rotation.from_euler(
        "z", yaw
    )
    corners = np.array([[x, y, z] for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)])
    lowest = rot.apply(corners * np.array(BOX_SIZE) / 2)[:, 2].min()
    return _render([Box(BOX_SIZE)], rot, [0.02, -0.01, 0.001 - lowest], settle=False), yaw


def test_box_pose_recovered_within_2mm_and_2deg(tilted_box):
    seen, yaw = tilted_box
    model = box_cloud("box", BOX_SIZE)
    starts = _guess(seen, model, yaw)
    start_dt, start_deg = min(_errors(s, seen.truth, BOX_SYMMETRIES) for s in starts)
    assert start_dt > 8 and start_deg > 9  # the start is off: the ICP has work to do
    reg, secs = _timed_register(seen, model, starts)
    dt, deg = _errors(reg.pose, seen.truth, BOX_SYMMETRIES)
    print(f"\nbox: {dt:.2f} mm, {deg:.2f} deg, fitness {reg.fitness:.3f}, {1000 * secs:.0f} ms")
    assert dt < 2.0
    assert deg < 2.0
    assert accept(reg).accepted


@pytest.fixture(scope="module")
def workpiece_front_up() -> tuple[Seen, float]:
    yaw = math.radians(-25)
    return _render(WORKPIECE_BOXES, Rotation.from_euler("z", yaw), [0.01, 0, 0.03], True), yaw


@pytest.fixture(scope="module")
def workpiece_back_up() -> tuple[Seen, float]:
    """Back up it rests on the boss and a plate edge: tilted ~10 degrees."""
    yaw = math.radians(-25)
    rot = Rotation.from_euler("z", yaw) * Rotation.from_rotvec([math.pi, 0, 0])
    return _render(WORKPIECE_BOXES, rot, [0.01, 0, 0.03], True), yaw


def test_workpiece_front_up_is_accepted_as_front_up(workpiece_front_up):
    seen, yaw = workpiece_front_up
    model = workpiece_cloud()
    reg, secs = _timed_register(seen, model, _guess(seen, model, yaw))
    dt, deg = _errors(reg.pose, seen.truth)
    verdict = accept(reg, claimed_front_up=True)
    print(f"\nworkpiece front up: {dt:.2f} mm, {deg:.2f} deg, {verdict}, {1000 * secs:.0f} ms")
    assert verdict.accepted, verdict.reason
    assert verdict.front_up
    assert dt < 2.0 and deg < 2.0


def test_workpiece_back_up_is_caught_when_the_detector_says_front_up(workpiece_back_up):
    """The detector claims front up (its sides look alike); the hypotheses try both sides
    (the model's sides differ) and back up fits clearly better, so the filter refuses."""
    seen, yaw = workpiece_back_up
    model = workpiece_cloud()
    # the top face the pipeline measures is the one facing up, here the back
    starts = _guess(seen, model, yaw, back_up=True)
    assert len(starts) == 4
    reg, secs = _timed_register(seen, model, starts)
    dt, deg = _errors(reg.pose, seen.truth, BACK_UP_SYMMETRIES)
    verdict = accept(reg, claimed_front_up=True)
    front_fit = max(t.fitness for t in reg.trials if front_up(t.pose))
    print(
        f"\nworkpiece back up: {dt:.2f} mm, {deg:.2f} deg, fitness {reg.fitness:.3f} "
        f"(best front up {front_fit:.3f}), {verdict.reason}, {1000 * secs:.0f} ms"
    )
    assert not verdict.front_up
    assert not verdict.accepted
    assert "back up" in verdict.reason and "detector says front up" in verdict.reason
    assert reg.fitness - front_fit > 0.1  # the evidence for the flip is not a coin toss
    assert dt < 2.0 and deg < 2.0
    assert accept(reg, claimed_front_up=False).accepted


def test_a_box_does_not_fit_the_workpiece_model(tilted_box):
    """The detector's class is wrong: the points are the box's, the claim the workpiece."""
    seen, yaw = tilted_box
    model = workpiece_cloud()
    reg = register(seen.points, model, _guess(seen, model, yaw), seen.towards_camera)
    verdict = accept(reg, claimed_front_up=True)
    assert not verdict.accepted
    assert verdict.reason.startswith("does not fit workpiece")


# ---- the model cloud and the hypotheses ------------------------------------------------


def test_visible_split_keeps_the_faces_turned_to_the_camera():
    model = box_cloud("box", BOX_SIZE)
    down = visible(model, np.array([0.0, 0.0, 1.0]))
    assert np.allclose(down.normals, [0, 0, 1])
    assert np.allclose(down.points[:, 2], BOX_SIZE[2] / 2)
    oblique = visible(model, np.array([-1.0, -1.0, 1.5]))
    faces = {tuple(n) for n in np.round(oblique.normals).astype(int)}
    assert faces == {(0, 0, 1), (-1, 0, 0), (0, -1, 0)}
    back = visible(workpiece_cloud(), np.array([0.0, 0.0, -1.0]))
    assert np.allclose(back.points[:, 2], -0.003)  # the flat back: no boss seen from below


def test_union_of_boxes_samples_only_the_outer_surface():
    model = workpiece_cloud()
    plate, boss = WORKPIECE_BOXES
    top_of_plate = plate.size[2] / 2
    on_plate_top = np.isclose(model.points[:, 2], top_of_plate)
    under_boss = np.all(np.abs(model.points[:, :2] - boss.centre[:2]) < 0.014, axis=1)
    assert on_plate_top.any()
    assert not (on_plate_top & under_boss).any()  # covered by the boss: inside the solid
    assert model.z_range == pytest.approx((-0.003, 0.011))
    assert model.sides_differ and not box_cloud("b", BOX_SIZE).sides_differ
    two = boxes_cloud("two", [Box((0.02, 0.02, 0.02)), Box((0.02, 0.02, 0.02), (0.02, 0, 0))])
    assert not np.any(np.isclose(two.points[:, 0], 0.01) & (np.abs(two.points[:, 1]) < 0.009))


def test_catalog_shapes_sample_their_surfaces():
    coin = object_type("coin")
    cyl = model_of(coin.name, coin.shape, coin.size_m)
    r = np.hypot(cyl.points[:, 0], cyl.points[:, 1])
    radius, half_height = coin.size_m[0] / 2, coin.size_m[2] / 2
    on_side = np.isclose(r, radius)
    on_caps = np.isclose(np.abs(cyl.points[:, 2]), half_height) & (r < radius)
    assert (on_side | on_caps).all() and on_side.any() and on_caps.any()
    assert np.allclose(np.linalg.norm(cyl.normals, axis=1), 1.0)
    assert (np.einsum("ij,ij->i", cyl.normals, cyl.points) > 0).all()  # outward
    card = object_type("card")
    flat = model_of(card.name, card.shape, card.size_m)
    assert np.allclose(np.ptp(flat.points, axis=0), card.size_m, atol=0.003)


def test_hypotheses_for_a_flat_box_and_a_two_sided_workpiece():
    top = np.array([0.1, 0.2, 0.03])
    box = box_cloud("box", BOX_SIZE)
    starts = hypotheses(top, np.array([0, 0, 1.0]), 0.3, box)
    assert len(starts) == 2  # a box's flip is itself
    assert np.allclose(starts[0][:3, 3], [0.1, 0.2, 0.03 - BOX_SIZE[2] / 2])
    assert math.atan2(starts[0][1, 0], starts[0][0, 0]) == pytest.approx(0.3)
    assert math.atan2(starts[1][1, 0], starts[1][0, 0]) == pytest.approx(0.3 - math.pi)
    tilted = np.array([0.1, 0.0, 1.0]) / math.hypot(0.1, 1.0)
    wp = workpiece_cloud()
    four = hypotheses(top, tilted, 0.3, wp)
    assert [front_up(t) for t in four] == [True, True, False, False]
    assert np.allclose(four[0][:3, 2], tilted) and np.allclose(four[2][:3, 2], -tilted)
    assert np.allclose(four[0][:3, 3], top - tilted * 0.011)  # the boss's top is up
    assert np.allclose(four[2][:3, 3], top - tilted * 0.003)  # the plate's back is up


def test_filter_reasons_for_a_poor_fit():
    model = box_cloud("box", BOX_SIZE)
    good = Registration(model, np.eye(4), 0.97, 0.0012, 0.9, 0, ())
    assert accept(good, claimed_front_up=False).accepted  # a box's sides are alike
    loose = Registration(model, np.eye(4), 0.97, 0.0028, 0.9, 0, ())
    assert "rmse" in accept(loose).reason
    part = Registration(model, np.eye(4), 0.97, 0.0012, 0.3, 0, ())
    assert "coverage" in accept(part).reason
