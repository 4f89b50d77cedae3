"""Seed 002's bolts from the detector's boxes: the head's box centre on the table and the
angle from it to the bolt's box centre; a bolt box with no head or two heads is refused. On a
rendered work table under the hand camera at the scan's 0.3 m, the shipped bolt detector's
boxes give each bolt's head within a few millimetres and its angle within 5 degrees."""

from __future__ import annotations

import math

import numpy as np
import pybullet as p
import pytest

from top_app.perception.detector.infer import MODEL_DIR, Detection, Detector
from top_app.perception.work_table.bolt_detections import bolts_from_detections
from top_app.robot.types import CameraFrame, Pose
from top_app.sim import textures
from top_app.sim.cameras import HAND_CAMERA, render
from top_app.sim.object_catalog import MODELS_DIR, load_object, object_type

BOLT = object_type("bolt")
HEAD_R = BOLT.size_m[0] / 2
LENGTH_M, HEAD_H_M = 0.025, 0.005
EYE = np.array([0.0, 0.0, 0.3])
DOWN = np.array(p.getQuaternionFromEuler((math.pi, 0.0, 0.0)))  # image x = world x, y = -y
PX_PER_M = HAND_CAMERA.fx / (EYE[2] - HEAD_R)  # at the height of a lying bolt's axis


def _frame(rgb: np.ndarray) -> CameraFrame:
    return CameraFrame(rgb, None, HAND_CAMERA, Pose(EYE, DOWN), 0.0)


def _px(x: float, y: float) -> tuple[float, float]:
    return HAND_CAMERA.cx + x * PX_PER_M, HAND_CAMERA.cy - y * PX_PER_M


def _box(label: str, centre: tuple[float, float], w: float, h: float) -> Detection:
    x, y = centre
    mask = np.zeros((HAND_CAMERA.height, HAND_CAMERA.width), bool)
    mask[int(y - h / 2) : int(y + h / 2), int(x - w / 2) : int(x + w / 2)] = True
    return Detection(label, 0.9, (x - w / 2, y - h / 2, x + w / 2, y + h / 2), mask)


def test_a_bolt_box_with_one_head_is_a_bolt_and_the_rest_are_refused():
    frame = _frame(np.zeros((240, 320, 3), np.uint8))
    length_px, head_px = LENGTH_M * PX_PER_M, 0.0085 * PX_PER_M
    head = _px(0.0, 0.0)  # a bolt along world +x from its head at the origin
    centre = _px(0.01, 0.0)
    one = [_box("bolt", centre, length_px, head_px), _box("bolt_head", head, 3.5, head_px)]
    found = bolts_from_detections(frame, one, 0.0, LENGTH_M, HEAD_H_M, HEAD_R)
    assert found.refused == 0 and len(found.bolts) == 1
    bolt = found.bolts[0]
    assert math.dist(bolt.head, (0.0, 0.0)) < 0.0005
    assert abs(bolt.yaw) < math.radians(1)
    assert abs(bolt.length_m - LENGTH_M) < 0.002
    headless = bolts_from_detections(frame, one[:1], 0.0, LENGTH_M, HEAD_H_M, HEAD_R)
    assert headless.bolts == () and headless.refused == 1
    other = _box("bolt_head", _px(0.02, 0.0), 3.5, head_px)  # a second head in the same box
    two = bolts_from_detections(frame, [*one, other], 0.0, LENGTH_M, HEAD_H_M, HEAD_R)
    assert two.bolts == () and two.refused == 1
    long = [_box("bolt", _px(0.025, 0.0), 2.2 * length_px, head_px), one[1]]  # two end to end
    assert bolts_from_detections(frame, long, 0.0, LENGTH_M, HEAD_H_M, HEAD_R).bolts == ()


@pytest.fixture(scope="module")
def table(tmp_path_factory):
    c = p.connect(p.DIRECT)
    p.setGravity(0, 0, -9.81, physicsClientId=c)
    tex_dir = tmp_path_factory.mktemp("tex")
    top = p.createCollisionShape(p.GEOM_BOX, halfExtents=(0.4, 0.3, 0.01), physicsClientId=c)
    mesh = p.createVisualShape(p.GEOM_MESH, fileName=str(MODELS_DIR / "unit_box_tiled.obj"),
                               meshScale=(0.8, 0.6, 0.02), physicsClientId=c)  # fmt: skip
    body = p.createMultiBody(0, top, mesh, basePosition=(0, 0, -0.01), physicsClientId=c)
    tex = p.loadTexture(str(textures.table_texture_path(tex_dir, 1)), physicsClientId=c)
    p.changeVisualShape(body, -1, textureUniqueId=tex, physicsClientId=c)
    yield c, tex_dir
    p.disconnect(c)


def test_the_shipped_bolt_detector_finds_heads_and_angles_on_a_rendered_table(table):
    c, tex_dir = table
    yaws = np.radians([0, 37, 90, 133, 180, 221, 270, 312])
    spots = [(-0.09 + 0.06 * (k % 4), -0.04 + 0.08 * (k // 4)) for k in range(8)]
    ids = []
    for (x, y), yaw in zip(spots, yaws, strict=True):
        quat = p.getQuaternionFromEuler((0.0, -math.pi / 2, yaw))  # body -z along the yaw
        ids.append(load_object(c, "bolt", (x, y, HEAD_R + 0.0005), quat, texture_dir=tex_dir))
    for _ in range(120):
        p.stepSimulation(physicsClientId=c)
    rgb = render(c, HAND_CAMERA, EYE, DOWN).rgb
    detector = Detector(MODEL_DIR.parent / "detector_bolts")
    found = bolts_from_detections(_frame(rgb), detector.detect(rgb), 0.0, LENGTH_M, HEAD_H_M,
                                  HEAD_R).bolts  # fmt: skip
    assert len(found) >= 7
    for body in ids:
        pos, quat = p.getBasePositionAndOrientation(body, physicsClientId=c)
        axis = np.array(p.getMatrixFromQuaternion(quat)).reshape(3, 3)[:, 2] * -1
        bolt = min(found, key=lambda b: math.dist(b.head, pos[:2]))
        if math.dist(bolt.head, pos[:2]) > 0.01:
            continue  # the one the detector may miss
        # within the head's radius: the magnet put there covers its head
        assert math.dist(bolt.head, pos[:2]) < HEAD_R, bolt.summary()
        error = math.remainder(bolt.yaw - math.atan2(axis[1], axis[0]), 2 * math.pi)
        assert abs(math.degrees(error)) < 5.0, bolt.summary()
    for body in ids:
        p.removeBody(body, physicsClientId=c)
