"""Seed 002's bolt on the work table: its angle within 5 degrees, and which end is its head,
from a rendered top view (0.35 m above the table, 1.6 px a millimetre) of M5 x 20 bolts
lying on their sides at turns all round; two bolts lying together are not taken for one."""

from __future__ import annotations

import math

import numpy as np
import pybullet as p
import pytest

from top_app.perception.work_table.bolts import bolt_pose
from top_app.perception.work_table.regions import table_regions
from top_app.robot.types import CameraInfo
from top_app.sim import textures
from top_app.sim.cameras import render
from top_app.sim.object_catalog import MODELS_DIR, load_object, object_type

BOLT = object_type("bolt")
HEAD_R = BOLT.size_m[0] / 2
LENGTH_M = BOLT.size_m[2]
CAMERA = CameraInfo(640, 480, 560.0, 560.0, 320.0, 240.0, near=0.05, far=2.0)
EYE = np.array([0.0, 0.0, 0.35])
DOWN = np.array(p.getQuaternionFromEuler((math.pi, 0.0, 0.0)))  # image x = world x, y = -y
PX_PER_M = CAMERA.fx / EYE[2]


@pytest.fixture(scope="module")
def client(tmp_path_factory):
    c = p.connect(p.DIRECT)
    p.setGravity(0, 0, -9.81, physicsClientId=c)
    tex_dir = tmp_path_factory.mktemp("tex")
    top = p.createCollisionShape(p.GEOM_BOX, halfExtents=(0.4, 0.3, 0.01), physicsClientId=c)
    mesh = p.createVisualShape(
        p.GEOM_MESH,
        fileName=str(MODELS_DIR / "unit_box_tiled.obj"),
        meshScale=(0.8, 0.6, 0.02),
        physicsClientId=c,
    )
    body = p.createMultiBody(0, top, mesh, basePosition=(0, 0, -0.01), physicsClientId=c)
    tex = p.loadTexture(str(textures.table_texture_path(tex_dir, 2)), physicsClientId=c)
    p.changeVisualShape(body, -1, textureUniqueId=tex, physicsClientId=c)
    yield c, tex_dir
    p.disconnect(c)


def _lay(c, tex_dir, bolts: list[tuple[float, float, float]]) -> list[int]:
    """Bolts on their sides at (x, y, yaw), let settle."""
    ids = []
    for x, y, yaw in bolts:
        quat = p.getQuaternionFromEuler((0.0, -math.pi / 2, yaw))
        ids.append(load_object(c, "bolt", (x, y, HEAD_R + 0.0005), quat, texture_dir=tex_dir))
    for _ in range(120):
        p.stepSimulation(physicsClientId=c)
    return ids


def _true_angle(c, body: int) -> float:
    """The image angle from head to shank end of a bolt as it lies (its axis is body -z)."""
    quat = p.getBasePositionAndOrientation(body, physicsClientId=c)[1]
    rot = np.array(p.getMatrixFromQuaternion(quat)).reshape(3, 3)
    d = -rot[:, 2]  # head towards shank, in the world
    return math.atan2(d[1], d[0])  # image y is world -y: atan2(-dy_img, dx_img) = atan2(dy, dx)


def test_a_bolt_s_angle_within_5_degrees_and_its_head_found(client):
    c, tex_dir = client
    before = render(c, CAMERA, EYE, DOWN).rgb
    yaws = np.radians([0, 37, 90, 133, 180, 221, 270, 312])
    spots = [(-0.12 + 0.08 * (k % 4), -0.05 + 0.1 * (k // 4)) for k in range(8)]
    ids = _lay(c, tex_dir, [(x, y, yaw) for (x, y), yaw in zip(spots, yaws, strict=True)])
    after = render(c, CAMERA, EYE, DOWN).rgb
    regions = table_regions(before, after)
    assert len(regions) == len(ids)
    for body in ids:
        pos = np.array(p.getBasePositionAndOrientation(body, physicsClientId=c)[0])
        head_px = (CAMERA.cx + pos[0] * PX_PER_M, CAMERA.cy - pos[1] * PX_PER_M)  # ~ its head
        region = min(regions, key=lambda r: math.dist(r.centroid_px, head_px))
        pose = bolt_pose(region, expected_length_px=LENGTH_M * PX_PER_M)
        assert pose is not None
        error = math.degrees(abs(math.remainder(pose.angle - _true_angle(c, body), 2 * math.pi)))
        assert error < 5.0, (body, pose.summary())
        assert math.dist(pose.head_px, head_px) < HEAD_R * PX_PER_M + 3
    for body in ids:
        p.removeBody(body, physicsClientId=c)


def test_two_bolts_lying_together_are_not_one(client):
    c, tex_dir = client
    before = render(c, CAMERA, EYE, DOWN).rgb
    ids = _lay(c, tex_dir, [(0.0, 0.0, 0.0), (0.0, 2 * HEAD_R + 0.001, math.pi)])  # side by side
    regions = table_regions(before, render(c, CAMERA, EYE, DOWN).rgb)
    assert len(regions) == 1
    assert bolt_pose(regions[0], expected_length_px=LENGTH_M * PX_PER_M) is None
    for body in ids:
        p.removeBody(body, physicsClientId=c)
