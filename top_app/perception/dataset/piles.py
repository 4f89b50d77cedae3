"""Pile images for the detector: bins filled by physics, seen as the head camera sees them.

Why physics and not the table sampler: seed 001 detects objects lying on each other, leaning
on the walls and half buried, in a bin; a detector trained only on objects laid flat on tables
has never seen a packet on its edge or a box under two others. Each pile here is the
simulator's own: a bench (or the floor), a bin of random size, colour and turn, objects of one
family (the seed's sauce packets, cracker boxes, workpieces or pushpins; TOP's card, box and
coin; or a mix) let go above it by ``top_app.sim.bins`` and settled. Several head-camera views
of each pile, from where the robot would stand, with random light and the sensor noise of the
table images. Labels: every catalog object of the pile with a detector class; one mostly
hidden (under 15 % of the pixels it would cover alone) or tiny is an ignore region, as on the
tables.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import pybullet as p
from scipy.spatial.transform import Rotation

from top_app.missions.schema import MissionSpec
from top_app.perception.dataset import annotate, coco, noise
from top_app.perception.dataset.layout import head_camera, random_rgba, sample_lighting
from top_app.perception.dataset.spec import Camera, Lighting
from top_app.sim.bins import build_bin, fill_bins
from top_app.sim.cameras import HEAD_CAMERA, projection_matrix, view_matrix
from top_app.sim.object_catalog import object_type
from top_app.sim.simulation import BodyKind, Simulation
from top_app.sim.world_builder import build_table

SAUCES = ("sauce_ketchup", "sauce_egg", "sauce_pepper")
CRACKERS = ("cracker_saltine", "cracker_cheese", "cracker_wheat")
TOP_OBJECTS = ("card", "box", "coin")
#: family -> (types drawn from, count range, weight): the seed's four experiments, TOP's
#: own objects in a bin, and mixed piles (a detector must not learn "a bin holds one kind")
FAMILIES: dict[str, tuple[tuple[str, ...], tuple[int, int], float]] = {
    "sauce": (SAUCES, (4, 12), 0.2),
    "cracker": (CRACKERS, (3, 7), 0.2),
    "workpiece": (("workpiece",), (3, 9), 0.17),
    "pushpin": (("pushpin",), (6, 20), 0.13),
    "top": (TOP_OBJECTS, (3, 8), 0.15),
    "mixed": ((*SAUCES, *CRACKERS, "workpiece", "pushpin", *TOP_OBJECTS), (4, 12), 0.15),
}
VIEWS = 3  # head-camera views of each pile
NEAR, FAR = 0.05, 12.0
AWAY_M = 2.5  # the pile's distance from the (unused) robot at the map's origin
SOLO_SHIFT = np.array([0.0, 500.0, 0.0])  # where the rest of a pile waits while one is counted


def _family(rng: np.random.Generator) -> str:
    names = list(FAMILIES)
    weights = np.array([FAMILIES[n][2] for n in names])
    return str(rng.choice(names, p=weights / weights.sum()))


def sample_pile(rng: np.random.Generator) -> tuple[str, dict[str, Any]]:
    """A family and a mission (a bench or none, one bin, its fill) drawn from ``rng``."""
    family = _family(rng)
    types, (lo, hi), _ = FAMILIES[family]
    count = int(rng.integers(lo, hi + 1))
    drawn = rng.choice(types, size=count)
    fill: list[dict[str, Any]] = []
    for name in drawn:  # consecutive equal types as one entry: the file's order is the drop's
        if fill and fill[-1]["type"] == name:
            fill[-1]["count"] += 1
        else:
            fill.append({"type": str(name), "count": 1})
    for entry in fill:
        if entry["type"] == "coin":
            entry["surface"] = str(rng.choice(["embossed", "smooth"]))
    inner = [round(float(rng.uniform(0.22, 0.45)), 3), round(float(rng.uniform(0.25, 0.5)), 3)]
    walls = round(float(rng.uniform(0.05, 0.15)), 3)
    bin_entry: dict[str, Any] = {
        "name": "bin",
        "at": [0.0, 0.0],
        "yaw_deg": round(float(rng.uniform(-25, 25)), 1),
        "inner_size": [*inner, walls],
        "fill": fill,
    }
    world: dict[str, Any] = {"bins": [bin_entry]}
    if rng.random() < 0.75:  # on a bench, else on the floor
        height = round(float(rng.uniform(0.3, 0.75)), 3)
        world["tables"] = [
            {"name": "bench", "x": AWAY_M, "y": 0.0, "size": [0.8, 1.2, height],
             "texture_seed": int(rng.integers(0, 8))},
        ]  # fmt: skip
        bin_entry["on"] = "bench"
    else:
        bin_entry["at"] = [AWAY_M, 0.0]
    mission = {
        "name": "pile",
        "seed": int(rng.integers(0, 2**31)),
        "map": {"waypoints": {"stand": {"x": -0.8, "y": 0.0}}, "start": "stand",
                "viewpoints": ["stand"]},
        "world": world,
    }  # fmt: skip
    return family, mission


def _camera(rng: np.random.Generator, target: np.ndarray, width: int, height: int) -> Camera:
    """The head camera where the HSR would stand in front of the bin, looking into it."""
    distance = rng.uniform(0.4, 0.85)
    azimuth = math.pi + rng.uniform(-0.6, 0.6)  # in front of the bin's -x wall, give or take
    cam_z = max(target[2] + 0.35, rng.uniform(0.95, 1.35))
    position = target + np.array(
        [distance * math.cos(azimuth), distance * math.sin(azimuth), cam_z - target[2]]
    )
    look = target + np.array([*rng.uniform(-0.08, 0.08, 2), 0.0])
    jitter = Rotation.from_euler("xyz", [*np.radians(rng.uniform(-3, 3, 2)), rng.normal(0, 0.012)])
    return head_camera(position, look, jitter, width, height)


def _image(
    client: int,
    camera: Camera,
    light: Lighting,
    roi: tuple[int, int, int, int] | None = None,
    shift: np.ndarray | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """RGB and body ids of ``roi`` (all of it by default), the camera moved by ``shift``."""
    x0, y0, x1, y1 = roi or (0, 0, camera.width, camera.height)
    w, h = x1 - x0, y1 - y0
    info = type(HEAD_CAMERA)(w, h, camera.fx, camera.fy, camera.cx - x0, camera.cy - y0, NEAR, FAR)
    position = np.asarray(camera.position) + (0 if shift is None else shift)
    _, _, rgba, _, seg = p.getCameraImage(
        w,
        h,
        view_matrix(position, np.asarray(camera.quaternion)),
        projection_matrix(info, NEAR, FAR),
        renderer=p.ER_TINY_RENDERER,
        lightDirection=list(light.direction),
        lightColor=list(light.color),
        lightDistance=light.distance,
        lightAmbientCoeff=light.ambient,
        lightDiffuseCoeff=light.diffuse,
        lightSpecularCoeff=light.specular,
        shadow=int(light.shadow),
        physicsClientId=client,
    )
    rgb = np.asarray(rgba, np.uint8).reshape(h, w, 4)[..., :3]
    ids = np.asarray(seg, np.int32).reshape(h, w)
    ids = np.where(ids >= 0, ids & 0xFFFFFF, -1)
    return np.ascontiguousarray(rgb), ids


def _unoccluded(
    sim: Simulation, uid: int, camera: Camera, light: Lighting, roi: tuple[int, int, int, int]
) -> int:
    """Pixels ``uid`` covers in ``roi`` with nothing in front of it: it alone is moved to an
    empty place together with the camera."""
    c = sim.client
    pos, quat = p.getBasePositionAndOrientation(uid, physicsClientId=c)
    p.resetBasePositionAndOrientation(uid, np.asarray(pos) + SOLO_SHIFT, quat, physicsClientId=c)
    try:
        _, seg = _image(c, camera, light, roi, SOLO_SHIFT)
    finally:
        p.resetBasePositionAndOrientation(uid, pos, quat, physicsClientId=c)
    return int((seg == uid).sum())


def _label(
    sim: Simulation, seg: np.ndarray, camera: Camera, light: Lighting
) -> list[dict[str, Any]]:
    """COCO annotations (no ids) of every labelled object seen in one view."""
    anns = []
    for body in sim.objects():
        kind = object_type(body.type)
        if kind.detector_class is None:
            continue
        mask = seg == body.id
        visible = int(mask.sum())
        if visible == 0:
            continue
        ys, xs = np.nonzero(mask)
        pad = 40  # the hidden part lies near the visible one; clipped to the image
        roi = (
            max(0, int(xs.min()) - pad),
            max(0, int(ys.min()) - pad),
            min(camera.width, int(xs.max()) + 1 + pad),
            min(camera.height, int(ys.max()) + 1 + pad),
        )
        alone = max(_unoccluded(sim, body.id, camera, light, roi), visible)
        fraction = visible / alone
        tiny = visible < annotate.MIN_PIXELS
        ignore = tiny or fraction < annotate.MIN_VISIBLE_FRACTION
        pos, quat = p.getBasePositionAndOrientation(body.id, physicsClientId=sim.client)
        up = Rotation.from_quat(quat).apply([0.0, 0.0, 1.0])
        anns.append(
            coco.mask_annotation(
                mask,
                kind.detector_class,
                ignore,
                visible_fraction=round(fraction, 4),
                visible_pixels=visible,
                unoccluded_pixels=alone,
                distance_m=round(float(np.linalg.norm(np.subtract(pos, camera.position))), 4),
                position=[round(float(v), 5) for v in pos],
                front_up=bool(up[2] > 0),
                side=body.info.get("side"),
                ignore_reason=None if not ignore else ("tiny" if tiny else "mostly_hidden"),
            )
        )
    return anns


def render_pile(
    seed_value: int, width: int = 640, height: int = 480
) -> list[tuple[np.ndarray, dict[str, Any], list[dict[str, Any]]]]:
    """``VIEWS`` images of one pile drawn from ``seed_value``: (noisy RGB, record, annotations)."""
    rng = np.random.default_rng([seed_value, 7])
    family, mission = sample_pile(rng)
    spec = MissionSpec.model_validate(mission)
    sim = Simulation(seed=spec.seed)
    try:
        for table in spec.world.tables:
            build_table(sim, table, None)
        bin_body = build_bin(sim, spec.world.bins[0], None)
        p.changeVisualShape(
            bin_body.id, -1, rgbaColor=list(random_rgba(rng, 0.15, 0.85)),
            physicsClientId=sim.client,
        )  # fmt: skip
        fill_bins(sim, spec, None)
        frame = bin_body.info["frame"]
        floor = frame.apply(np.array([0.0, 0.0, spec.world.bins[0].wall_m]))
        out = []
        for view in range(VIEWS):
            camera = _camera(rng, floor, width, height)
            light = sample_lighting(rng, 0.4)
            rgb, seg = _image(sim.client, camera, light)
            anns = _label(sim, seg, camera, light)
            params = noise.sample_noise(np.random.default_rng([seed_value, view, 1]))
            record = {
                "width": width,
                "height": height,
                "seed": seed_value,
                "view": view,
                "scene": "pile",
                "family": family,
                "objects": sum(b.kind == BodyKind.OBJECT for b in sim.bodies.values()),
                "camera": {"position": [round(float(v), 6) for v in camera.position],
                           "look_at": [round(float(v), 6) for v in camera.look_at]},
                "noise": params,
            }  # fmt: skip
            out.append((noise.apply_noise(rgb, params), record, anns))
        return out
    finally:
        sim.close()
