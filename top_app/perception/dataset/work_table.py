"""Work-table images for seed 002's bolt detector: M5 bolts dropped on a bench, seen from above.

Why physics and the hand camera: seed 002's CNN finds each bolt lying on the work table and
its head (two classes), and its hard case is bolts lying together. Here 1 to 10 of TOP's M5 x
20 bolts (``bolt``, head at the origin, +z from shank to head) are dropped a few centimetres
onto a textured or plain table top, some next to or across one already lying, so pairs touch,
cross and lie side by side as a released handful does; a few other things (a nut, small
blocks) lie among them at times. The hand camera looks nearly straight down from 0.22 to 0.38
m at any turn with its own 320x240 intrinsics (the robot's scan is at 0.3 m), under random
light, with the data set's sensor noise.

Labels: ``bolt``, the body's pixels in the segmentation buffer; ``bolt_head``, the part of that
mask inside the convex hull of points of the head's cylinder projected with the camera model.
A bolt under 15 % visible (or under ``annotate.MIN_PIXELS``) is an ignore region, and so is its
head then, or a head under ``HEAD_MIN_PIXELS`` or 15 % visible. Each bolt's annotation carries
its ground truth (head centre, axis, tilt, the bolts it touches, whether it lies wholly in the
frame) for the bench comparing this detector with the classical method; the held-out split
also stores the bare table's picture from the same camera (``bare/``), which the background
difference needs.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import cv2
import numpy as np
import pybullet as p
from scipy.spatial.transform import Rotation

from top_app.perception.dataset import annotate, coco, geometry, noise
from top_app.perception.dataset.layout import TABLE_TEXTURE_SEEDS, random_rgba, sample_lighting
from top_app.perception.dataset.piles import _image
from top_app.perception.dataset.spec import WORK_TABLE_KINDS, Camera, Lighting
from top_app.sim import textures
from top_app.sim.cameras import HAND_CAMERA
from top_app.sim.object_catalog import MODELS_DIR, load_object, object_type

KINDS = WORK_TABLE_KINDS
CATEGORIES = [{"id": i + 1, "name": n, "supercategory": "work_table"} for i, n in enumerate(KINDS)]
CATEGORY_ID = {c["name"]: c["id"] for c in CATEGORIES}
_HEAD, _SHANK = object_type("bolt").parts  # the head's cylinder at the origin, the shank's
HEAD_R, HEAD_H = _HEAD.size_m[0] / 2, _HEAD.size_m[2]
SHANK_R, SHANK_L = _SHANK.size_m[0] / 2, _SHANK.size_m[2]
HEIGHT_M = (0.22, 0.38)  # the camera over the table top
TILT_DEG = 4.0  # the most the optical axis leans off the vertical, each way
BOLT_COUNT = (1, 10)
NEAR_SHARE = 0.45  # a bolt dropped next to or across one already lying
SPREAD_M = 0.08  # the others land within this of the scene's centre
TOUCH_M = 0.001  # bolts closer than this touch
HEAD_MIN_PIXELS = 6
SETTLE_S, GAP_S = 1.2, 0.12
SOLO_SHIFT = np.array([0.0, 500.0, 0.0])
PARK = np.array([0.0, -500.0, -50.0])
STEP = 1.0 / 240.0


def _head_points() -> np.ndarray:
    """The rims of the head's two faces in the bolt's frame (its centre at the origin): their
    projections' convex hull is that of the whole head cylinder's."""
    a = np.linspace(0, 2 * math.pi, 24, endpoint=False)
    ring = np.stack([np.cos(a), np.sin(a)], 1) * HEAD_R
    return np.vstack([np.c_[ring, np.full(len(a), z)] for z in (-HEAD_H / 2, HEAD_H / 2)])


def _bolt_points() -> np.ndarray:
    """The head's points and the shank's rim at its far end: the whole bolt's hull."""
    a = np.linspace(0, 2 * math.pi, 16, endpoint=False)
    tip = np.c_[np.cos(a) * SHANK_R, np.sin(a) * SHANK_R, np.full(len(a), -HEAD_H / 2 - SHANK_L)]
    return np.vstack([_head_points(), tip])


def hull_mask(points_w: np.ndarray, camera: Camera) -> np.ndarray:
    """The image pixels (centres at integers, as the cameras') inside the convex hull of the
    projections of world points ``points_w``."""
    uv, z = geometry.project(points_w, camera)
    mask = np.zeros((camera.height, camera.width), np.uint8)
    if (z < 0.01).any():
        return mask.astype(bool)
    hull = cv2.convexHull(np.round(uv * 16).astype(np.int32))
    cv2.fillConvexPoly(mask, hull, 1, lineType=cv2.LINE_8, shift=4)
    return mask.astype(bool)


def _camera(rng: np.random.Generator, centre: np.ndarray, width: int, height: int) -> Camera:
    """The hand camera square to the table give or take ``TILT_DEG``, at any turn."""
    down = Rotation.from_euler("x", math.pi)  # optical z down, image x along world x
    turn = Rotation.from_euler("z", rng.uniform(-math.pi, math.pi))
    tilt = Rotation.from_euler("xy", rng.uniform(-TILT_DEG, TILT_DEG, 2), degrees=True)
    quat = (turn * down * tilt).as_quat()
    position = centre + np.array([*rng.uniform(-0.03, 0.03, 2), rng.uniform(*HEIGHT_M)])
    sx, sy = width / HAND_CAMERA.width, height / HAND_CAMERA.height
    return Camera(
        tuple(float(v) for v in position),  # type: ignore[arg-type]
        tuple(float(v) for v in quat),  # type: ignore[arg-type]
        tuple(float(v) for v in centre),  # type: ignore[arg-type]
        HAND_CAMERA.fx * sx, HAND_CAMERA.fy * sy, HAND_CAMERA.cx * sx, HAND_CAMERA.cy * sy,
        width, height,
    )  # fmt: skip


def _table(c: int, rng: np.random.Generator, top_z: float) -> tuple[int, dict[str, Any]]:
    """A 1.2 x 0.8 m top at ``top_z``: a table texture, tinted, or a plain colour."""
    half = (0.6, 0.4, 0.015)
    col = p.createCollisionShape(p.GEOM_BOX, halfExtents=half, physicsClientId=c)
    vis = p.createVisualShape(p.GEOM_MESH, fileName=str(MODELS_DIR / "unit_box_tiled.obj"),
                              meshScale=[2 * h for h in half], physicsClientId=c)  # fmt: skip
    body = p.createMultiBody(0, col, vis, [0, 0, top_z - half[2]], physicsClientId=c)
    p.changeDynamics(body, -1, lateralFriction=0.6, restitution=0.5, physicsClientId=c)
    info: dict[str, Any] = {"top_z": round(top_z, 5)}
    if rng.random() < 0.8:
        seed = int(rng.choice(TABLE_TEXTURE_SEEDS))
        tex = p.loadTexture(str(textures.table_texture_path(None, seed)), physicsClientId=c)
        tint = [*(float(v) for v in rng.uniform(0.7, 1.0, 3)), 1.0]
        p.changeVisualShape(body, -1, textureUniqueId=tex, rgbaColor=tint, physicsClientId=c)
        info.update(texture_seed=seed, rgba=[round(v, 3) for v in tint])
    else:
        rgba = list(random_rgba(rng, 0.1, 0.95))
        p.changeVisualShape(body, -1, rgbaColor=rgba, physicsClientId=c)
        info.update(texture_seed=None, rgba=[round(v, 3) for v in rgba])
    return body, info


def _settle(c: int, seconds: float) -> None:
    for _ in range(round(seconds / STEP)):
        p.stepSimulation(physicsClientId=c)


def _drop_bolts(c: int, rng: np.random.Generator, top_z: float, count: int) -> list[int]:
    """``count`` bolts let go one after another from 1 to 6 cm, some beside or across one
    already lying (parallel, reversed or crossing), the rest anywhere near the centre."""
    ids: list[int] = []
    tex: dict[str, int] = {}
    for _ in range(count):
        yaw = rng.uniform(-math.pi, math.pi)
        if ids and rng.random() < NEAR_SHARE:
            other = ids[int(rng.integers(len(ids)))]
            pos, quat = p.getBasePositionAndOrientation(other, physicsClientId=c)
            axis = Rotation.from_quat(quat).apply([0, 0, -1.0])
            base_yaw = math.atan2(axis[1], axis[0])
            how = rng.choice(["parallel", "reversed", "across"])
            turn = {"parallel": 0.0, "reversed": math.pi, "across": rng.uniform(0.6, 2.5)}[how]
            yaw = base_yaw + turn + rng.normal(0, 0.15)
            away = rng.uniform(0.006, 0.012) * rng.choice([-1, 1])
            side = np.array([-axis[1], axis[0]]) * away
            along = axis[:2] * rng.uniform(-0.012, 0.012)
            xy = np.asarray(pos[:2]) + (along if how == "across" else side + along * 0.5)
            lift = rng.uniform(0.012, 0.03)
        else:
            xy, lift = rng.uniform(-SPREAD_M, SPREAD_M, 2), rng.uniform(0.02, 0.06)
        # the axis about level, a little up or down, any roll about it
        rot = Rotation.from_euler("zyx", [yaw, rng.uniform(-0.5, 0.5), rng.uniform(0, 6.3)])
        lying = rot * Rotation.from_euler("y", -math.pi / 2)  # body -z along the yaw
        # the origin is the head's centre: the shank reaches 2.25 cm from it along -z
        start = [float(xy[0]), float(xy[1]), top_z + 0.01 + lift]
        ids.append(load_object(c, "bolt", start, lying.as_quat(), texture_ids=tex))
        _settle(c, GAP_S)
    return ids


def _distractors(c: int, rng: np.random.Generator, top_z: float) -> list[int]:
    """Now and then a nut and a few small blocks or discs, dropped among the bolts."""
    ids = []
    if rng.random() < 0.25:
        xy = rng.uniform(-SPREAD_M, SPREAD_M, 2)
        quat = p.getQuaternionFromEuler((0, 0, rng.uniform(0, 6.3)))
        ids.append(load_object(c, "nut", [*xy, top_z + 0.02], quat))
    for _ in range(int(rng.integers(0, 4)) if rng.random() < 0.35 else 0):
        size = rng.uniform(0.004, 0.02, 3)
        box = rng.random() < 0.5
        colour = random_rgba(rng, 0.1, 0.9)
        if box:
            half = size / 2
            col = p.createCollisionShape(p.GEOM_BOX, halfExtents=half, physicsClientId=c)
            vis = p.createVisualShape(
                p.GEOM_BOX, halfExtents=half, rgbaColor=colour, physicsClientId=c
            )
        else:
            r, h = float(size[0] / 2), float(size[2] / 3)
            col = p.createCollisionShape(p.GEOM_CYLINDER, radius=r, height=h, physicsClientId=c)
            vis = p.createVisualShape(
                p.GEOM_CYLINDER, radius=r, length=h, rgbaColor=colour, physicsClientId=c
            )
        xy = rng.uniform(-SPREAD_M, SPREAD_M, 2)
        quat = p.getQuaternionFromEuler((*rng.uniform(-0.3, 0.3, 2), rng.uniform(0, 6.3)))
        ids.append(p.createMultiBody(0.005, col, vis, [*xy, top_z + 0.02], quat,
                                     physicsClientId=c))  # fmt: skip
    return ids


def _solo(c: int, uid: int, camera: Camera, light: Lighting, roi) -> np.ndarray:
    """The body's mask in ``roi`` with nothing in front of it (it and the camera moved)."""
    pos, quat = p.getBasePositionAndOrientation(uid, physicsClientId=c)
    p.resetBasePositionAndOrientation(uid, np.asarray(pos) + SOLO_SHIFT, quat, physicsClientId=c)
    try:
        _, seg = _image(c, camera, light, roi, SOLO_SHIFT)
    finally:
        p.resetBasePositionAndOrientation(uid, pos, quat, physicsClientId=c)
    return seg == uid


def _touching(c: int, ids: list[int]) -> dict[int, list[int]]:
    out: dict[int, list[int]] = {k: [] for k in range(len(ids))}
    for i in range(len(ids)):
        for j in range(i + 1, len(ids)):
            if p.getClosestPoints(ids[i], ids[j], TOUCH_M, physicsClientId=c):
                out[i].append(j)
                out[j].append(i)
    return out


def _bolt_labels(
    c: int, index: int, uid: int, seg: np.ndarray, camera: Camera, light: Lighting,
    touching: list[int],
) -> list[dict[str, Any]]:  # fmt: skip
    """The bolt's and its head's annotations (no ids), or none where it is not seen."""
    mask = seg == uid
    visible = int(mask.sum())
    if visible == 0:
        return []
    pos, quat = p.getBasePositionAndOrientation(uid, physicsClientId=c)
    rot = Rotation.from_quat(quat)
    whole = hull_mask(rot.apply(_bolt_points()) + pos, camera)
    head_hull = hull_mask(rot.apply(_head_points()) + pos, camera)
    ys, xs = np.nonzero(mask | whole)
    pad = 6
    roi = (
        max(0, int(xs.min()) - pad),
        max(0, int(ys.min()) - pad),
        min(camera.width, int(xs.max()) + 1 + pad),
        min(camera.height, int(ys.max()) + 1 + pad),
    )
    alone = np.zeros_like(mask)
    alone[roi[1] : roi[3], roi[0] : roi[2]] = _solo(c, uid, camera, light, roi)
    fraction = visible / max(int(alone.sum()), visible)
    ignore = visible < annotate.MIN_PIXELS or fraction < annotate.MIN_VISIBLE_FRACTION
    axis = rot.apply([0.0, 0.0, -1.0])  # head towards the shank's end
    uv, _ = geometry.project(rot.apply(_bolt_points()) + pos, camera)
    far_edge = [camera.width - 2, camera.height - 2]
    in_frame = bool((uv.min(0) >= 1).all() and (uv.max(0) <= far_edge).all())
    reason = "tiny" if visible < annotate.MIN_PIXELS else "mostly_hidden"
    distance = round(float(np.linalg.norm(np.subtract(pos, camera.position))), 4)
    bolt = coco.mask_annotation(
        mask, "bolt", ignore, category_ids=CATEGORY_ID, bolt=index,
        visible_fraction=round(fraction, 4), visible_pixels=visible, distance_m=distance,
        position=[round(float(v), 6) for v in pos],
        quaternion_xyzw=[round(float(v), 8) for v in quat],
        axis=[round(float(v), 6) for v in axis],
        tilt_deg=round(math.degrees(math.asin(float(np.clip(axis[2], -1, 1)))), 2),
        touching=touching, in_frame=in_frame,
        ignore_reason=reason if ignore else None,
    )  # fmt: skip
    out = [bolt]
    head = mask & head_hull
    head_visible = int(head.sum())
    if head_visible:
        head_fraction = head_visible / max(int((alone & head_hull).sum()), head_visible)
        head_ignore = ignore or head_visible < HEAD_MIN_PIXELS or head_fraction < 0.15
        out.append(coco.mask_annotation(
            head, "bolt_head", head_ignore, category_ids=CATEGORY_ID, bolt=index,
            visible_fraction=round(head_fraction, 4), visible_pixels=head_visible,
            distance_m=distance, position=[round(float(v), 6) for v in pos],
        ))  # fmt: skip
    return out


def render_work_table(
    seed_value: int, width: int = HAND_CAMERA.width, height: int = HAND_CAMERA.height
) -> tuple[np.ndarray, dict[str, Any], list[dict[str, Any]], np.ndarray]:
    """One work-table image from its seed: (noisy RGB, record, annotations, noisy bare-table
    RGB from the same camera and light: the background difference's picture)."""
    rng = np.random.default_rng([seed_value, 11])
    c = p.connect(p.DIRECT)
    try:
        p.setGravity(0, 0, -9.81, physicsClientId=c)
        top_z = float(rng.uniform(0.6, 0.8))
        _, table = _table(c, rng, top_z)
        ids = _drop_bolts(c, rng, top_z, int(rng.integers(BOLT_COUNT[0], BOLT_COUNT[1] + 1)))
        others = _distractors(c, rng, top_z)
        _settle(c, SETTLE_S)
        centre = np.array([*rng.uniform(-0.02, 0.02, 2), top_z])
        camera = _camera(rng, centre, width, height)
        light = sample_lighting(rng, 0.4)
        rgb, seg = _image(c, camera, light)
        touching = _touching(c, ids)
        anns = []
        for k, uid in enumerate(ids):
            anns.extend(_bolt_labels(c, k, uid, seg, camera, light, touching[k]))
        for uid in ids + others:  # the bare table, as the robot pictured it before the release
            p.resetBasePositionAndOrientation(uid, PARK + np.array([0, 0.1 * uid, 0]), [0, 0, 0, 1],
                                              physicsClientId=c)  # fmt: skip
        bare, _ = _image(c, camera, light)
    finally:
        p.disconnect(c)
    params = noise.sample_noise(np.random.default_rng([seed_value, 0, 1]))
    # the bare picture is another frame: the same exposure, its own grain
    grain = int(np.random.default_rng([seed_value, 2]).integers(2**31))
    bare_params = {**params, "noise_seed": grain}
    record = {
        "width": width, "height": height, "seed": seed_value, "scene": "work_table",
        "camera": {"frame": "optical: x right, y down, z forward, in the world (z up)",
                   "position": [round(float(v), 6) for v in camera.position],
                   "quaternion_xyzw": [round(float(v), 8) for v in camera.quaternion],
                   "fx": camera.fx, "fy": camera.fy, "cx": camera.cx, "cy": camera.cy},
        "table": table, "bolts": len(ids), "distractors": len(others),
        "lighting": {"direction": [round(v, 4) for v in light.direction],
                     "ambient": round(light.ambient, 4), "shadow": light.shadow},
        "noise": params,
    }  # fmt: skip
    return noise.apply_noise(rgb, params), record, anns, noise.apply_noise(bare, bare_params)


def write_work_table(
    index: int, seed_value: int, width: int, height: int, out_dir: str, bare: bool
) -> tuple[int, dict[str, Any], list[dict[str, Any]]]:
    """Render image ``index`` and write it (and its bare table under ``bare/`` if asked)."""
    rgb, record, anns, bare_rgb = render_work_table(seed_value, width, height)
    name = f"{index:06d}.png"
    pictures = [("images", rgb)] + ([("bare", bare_rgb)] if bare else [])
    for folder, image in pictures:
        path = Path(out_dir) / folder / name
        path.parent.mkdir(parents=True, exist_ok=True)
        if not cv2.imwrite(str(path), cv2.cvtColor(image, cv2.COLOR_RGB2BGR)):
            raise OSError(f"could not write {path}")
    record = {"file_name": f"images/{name}", **record}
    if bare:
        record["bare_file_name"] = f"bare/{name}"
    return index, record, anns
