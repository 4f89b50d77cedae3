"""Seed 000's count from region areas on rendered tables: steel nuts lying on a textured work
table, seen from 0.8 m above as the seed's camera did, before and after they were put there.
The single nut's area is learnt from renders of one nut in several poses; a region's count is
its area over that, right for nuts lying apart and for nuts touching in twos and threes."""

from __future__ import annotations

import math

import numpy as np
import pybullet as p
import pytest

from top_app.perception.work_table.counting import SingleAreaModel, estimate_counts
from top_app.perception.work_table.regions import table_regions
from top_app.robot.types import CameraInfo
from top_app.sim import textures
from top_app.sim.cameras import render
from top_app.sim.object_catalog import MODELS_DIR, load_object, object_type

NUT = object_type("nut")
HALF_H = NUT.size_m[2] / 2
FLATS = NUT.size_m[1]  # across flats
#: seed 000's camera: 960 x 720 at 0.8 m; here 480 x 360 with the same field (1.1 mm a pixel)
CAMERA = CameraInfo(480, 360, 560.0, 560.0, 240.0, 180.0, near=0.1, far=2.0)
DOWN = np.array(p.getQuaternionFromEuler((math.pi, 0.0, 0.0)))


@pytest.fixture(scope="module")
def table(tmp_path_factory):
    """A client with a textured table top at z = 0; ``shoot(nuts)`` renders it with the nuts
    at (x, y, yaw) lying flat and removes them again."""
    c = p.connect(p.DIRECT)
    tex_dir = tmp_path_factory.mktemp("tex")
    top = p.createCollisionShape(p.GEOM_BOX, halfExtents=(0.4, 0.3, 0.01), physicsClientId=c)
    mesh = p.createVisualShape(p.GEOM_MESH, fileName=str(MODELS_DIR / "unit_box_tiled.obj"),
                               meshScale=(0.8, 0.6, 0.02), physicsClientId=c)  # fmt: skip
    body = p.createMultiBody(0, top, mesh, basePosition=(0, 0, -0.01), physicsClientId=c)
    tex = p.loadTexture(str(textures.table_texture_path(tex_dir, 5)), physicsClientId=c)
    p.changeVisualShape(body, -1, textureUniqueId=tex, physicsClientId=c)
    ids: dict[str, int] = {}

    def shoot(nuts: list[tuple[float, float, float]]) -> np.ndarray:
        bodies = [
            load_object(
                c,
                "nut",
                (x, y, HALF_H),
                p.getQuaternionFromEuler((0, 0, yaw)),
                texture_dir=tex_dir,
                texture_ids=ids,
            )
            for x, y, yaw in nuts
        ]
        rgb = render(c, CAMERA, np.array([0.0, 0.0, 0.8]), DOWN).rgb
        for b in bodies:
            p.removeBody(b, physicsClientId=c)
        return rgb

    yield shoot
    p.disconnect(c)


def _model(shoot, before) -> SingleAreaModel:
    rng = np.random.default_rng(7)
    areas = []
    for k in range(8):  # one nut at a time, anywhere, any turn: the seed's calibration
        nut = (rng.uniform(-0.2, 0.2), rng.uniform(-0.12, 0.12), rng.uniform(0, math.pi))
        (region,) = table_regions(before, shoot([nut]))
        areas.append(region.area_px)
        assert k == 0 or abs(region.area_px - areas[0]) < 0.15 * areas[0]
    return SingleAreaModel.from_samples(areas)


def test_counts_of_nuts_apart_and_touching_on_a_rendered_table(table):
    before = table([])
    model = _model(table, before)
    apart = [(-0.25, -0.12, 0.1), (-0.05, -0.12, 0.7)]
    pair = [(0.15, -0.12, 0.0), (0.15 + FLATS + 0.0005, -0.12, 0.0)]  # flat against flat
    three = [(-0.15, 0.1, 0.3), (-0.15 + FLATS + 0.0005, 0.1, 0.3 - math.pi / 3),
             (-0.15 + FLATS / 2, 0.1 + FLATS * 0.87, 0.5)]  # fmt: skip
    after = table(apart + pair + three)
    regions = table_regions(before, after)
    counts = estimate_counts(regions, model)
    assert sorted(counts) == [1, 1, 2, 3]
    assert sum(counts) == 7
