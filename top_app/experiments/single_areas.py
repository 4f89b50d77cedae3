"""Seed 000's calibration of a single part's area: one part dropped onto a work table again and
again, its region measured each time the way the robot measures released parts, the mean and
the histogram kept (the seed's Fig. 8).

The robot's hand camera is put square to the table at the two-stage scan's height; each trial
drops the part from a random height and turn onto a textured table, pictures the table
before and after, and takes the one region's area on the table's plane (m^2). The result,
with the part's mass and lying height from its model, is what the robot knows of the part
(``models/two_stage/parts.yaml``, written by ``top calibrate-parts``).
"""

from __future__ import annotations

import math
from dataclasses import replace
from pathlib import Path
from typing import Any

import numpy as np
import pybullet as p
import yaml

from top_app.perception.pointcloud import in_image, project
from top_app.perception.work_table.counting import SingleAreaModel
from top_app.perception.work_table.on_table import on_table
from top_app.perception.work_table.regions import table_regions
from top_app.robot.part_models import PARTS_FILE
from top_app.robot.types import CameraFrame, Pose
from top_app.sim import textures
from top_app.sim.cameras import HAND_CAMERA, render
from top_app.sim.object_catalog import MODELS_DIR, load_object, object_type

SCAN_OVER_TABLE_M = 0.35  # the hand camera over the table at the scan (the face 0.3 m)
DOWN = np.array(p.getQuaternionFromEuler((math.pi, 0.0, 0.0)))
LYING_S = 2.0  # a dropped part comes to rest within this (240 Hz steps)
HEAP_SPREAD_M = 0.02  # several parts dropped together land within this of each other
HEAP_MOST = 8  # parts in one drop at most (a release lands 2 to 5; the table gathers more)


def _lying_height(name: str) -> float:
    """A part's height lying on its flattest side: a nut on its face, a bolt on its side."""
    kind = object_type(name)
    return kind.size_m[2] if kind.flat_on_magnet else kind.size_m[0]


class _Table:
    """The calibration's work table (textured) under the hand camera square to it."""

    def __init__(self, seed: int) -> None:
        c = self.client = p.connect(p.DIRECT)
        p.setGravity(0, 0, -9.81, physicsClientId=c)
        top = p.createCollisionShape(p.GEOM_BOX, halfExtents=(0.4, 0.3, 0.01), physicsClientId=c)
        mesh = p.createVisualShape(p.GEOM_MESH, fileName=str(MODELS_DIR / "unit_box_tiled.obj"),
                                   meshScale=(0.8, 0.6, 0.02), physicsClientId=c)  # fmt: skip
        table = p.createMultiBody(0, top, mesh, basePosition=(0, 0, -0.01), physicsClientId=c)
        self.tex_dir = textures.default_cache_dir()
        tex = p.loadTexture(str(textures.table_texture_path(self.tex_dir, seed)),
                            physicsClientId=c)  # fmt: skip
        p.changeVisualShape(table, -1, textureUniqueId=tex, physicsClientId=c)
        self.eye = np.array([0.0, 0.0, SCAN_OVER_TABLE_M])
        self.before = render(c, HAND_CAMERA, self.eye, DOWN).rgb
        self.ids: dict[str, int] = {}

    def drop(self, name: str, rng: np.random.Generator, n: int, spread_m: float) -> list[int]:
        """``n`` parts dropped together from random heights and turns, come to rest."""
        centre = rng.uniform(-0.04, 0.04, 2) if n > 1 else np.zeros(2)  # one: as before
        bodies = []
        for _ in range(n):
            xy = centre + rng.uniform(-spread_m, spread_m, 2)
            quat = p.getQuaternionFromEuler(tuple(rng.uniform(-math.pi, math.pi, 3)))
            at = (xy[0], xy[1], rng.uniform(0.05, 0.15))
            bodies.append(load_object(self.client, name, at, quat, texture_dir=self.tex_dir,
                                      texture_ids=self.ids))  # fmt: skip
        for _ in range(round(LYING_S * 240)):
            p.stepSimulation(physicsClientId=self.client)
        return bodies

    def regions(self) -> tuple[CameraFrame, list]:
        after = render(self.client, HAND_CAMERA, self.eye, DOWN).rgb
        frame = CameraFrame(after, None, HAND_CAMERA, Pose(self.eye, DOWN), 0.0)
        return frame, on_table(frame, table_regions(self.before, after), 0.0)

    def clear(self, bodies: list[int]) -> None:
        for body in bodies:
            p.removeBody(body, physicsClientId=self.client)

    def close(self) -> None:
        p.disconnect(self.client)


def calibrate(name: str, trials: int = 20, seed: int = 0) -> SingleAreaModel:
    """The single-part area model of ``name`` from ``trials`` drops (deterministic per seed),
    with its heap factor from as many drops of several parts (:func:`heap_factor`)."""
    rng = np.random.default_rng([seed, 77])
    table = _Table(seed)
    try:
        areas = []
        for _ in range(trials):
            bodies = table.drop(name, rng, 1, 0.06)
            _, found = table.regions()
            table.clear(bodies)
            if len(found) == 1:  # a part that rolled out of view teaches nothing
                areas.append(found[0].area_m2)
        single = SingleAreaModel.from_samples(areas, unit="m2")
        factor = heap_factor(table, name, single.mean, trials, np.random.default_rng([seed, 78]))
        return replace(single, heap_factor=factor)
    finally:
        table.close()


def heap_factor(
    table: _Table, name: str, single_m2: float, trials: int, rng: np.random.Generator
) -> float:
    """The median, over the regions of several parts in ``trials`` drops of 2 to 8 parts
    together (as a release lands them: within 2 cm), of each region's area over its parts'
    single areas; at least 1. A region's parts are told by where their centres project into
    it: this is the calibration's labelling, as one part's drop labels its region one."""
    shares = []
    for _ in range(trials):
        bodies = table.drop(name, rng, int(rng.integers(2, HEAP_MOST + 1)), HEAP_SPREAD_M)
        frame, found = table.regions()
        centres = np.array([p.getBasePositionAndOrientation(b, physicsClientId=table.client)[0]
                            for b in bodies])  # fmt: skip
        u, v, _ = project(centres, frame)
        table.clear(bodies)
        seen = in_image(u, v, frame.info)
        pixels = [(round(y), round(x)) for x, y, ok in zip(u, v, seen, strict=True) if ok]
        for region in found:
            inside = region.region.full_mask(frame.rgb.shape)
            n = sum(1 for y, x in pixels if inside[y, x])
            if n >= 2:
                shares.append(region.area_m2 / (n * single_m2))
    return max(1.0, float(np.median(shares))) if shares else 1.0


def parts_knowledge(names: tuple[str, ...] = ("nut", "bolt"), trials: int = 20) -> dict:
    """What the robot knows of each steel part: mass, lying height, learnt area."""
    out: dict[str, Any] = {}
    for name in names:
        model = calibrate(name, trials)
        out[name] = {
            "mass_kg": object_type(name).mass_kg,
            "lying_height_m": round(_lying_height(name), 5),
            "length_m": round(object_type(name).size_m[2], 5),
            "head_h_m": round(2 * (object_type(name).hang_top_m or 0.0), 5),
            "single_area": model.to_dict(),
        }
    return out


def write_parts(path: Path = PARTS_FILE, trials: int = 20) -> Path:
    path.parent.mkdir(parents=True, exist_ok=True)
    text = yaml.safe_dump(parts_knowledge(trials=trials), sort_keys=False)
    header = "# Generated by `top calibrate-parts` (top_app/experiments/single_areas.py).\n"
    path.write_text(header + text)
    return path
