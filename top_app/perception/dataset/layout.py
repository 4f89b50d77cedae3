"""Sampling the scene around the objects: table, room, lighting and the head camera's pose.

Why these ranges: the HSR's head camera sits 0.9-1.35 m high depending on the torso lift, the
robot stands in front of a table edge (its base keeps 0.2-0.55 m off it) and looks at the part
of the top where objects lie, 0.35-1.3 m away horizontally, with a few degrees of pointing
error and almost no roll. Tables of the thesis's lab are 0.6-0.8 m high; one experiment tilted
a table by 10 degrees.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.spatial.transform import Rotation

from top_app.perception.dataset import geometry
from top_app.perception.dataset.spec import RGBA, Camera, Lighting, Room, Table
from top_app.sim.cameras import HEAD_CAMERA

TABLE_TEXTURE_SEEDS = tuple(range(8))  # seed % 4: light wood, dark wood, plain, colour


@dataclass(frozen=True)
class Rates:
    """How often each hard case is aimed for (independently per image)."""

    occlusion: float
    stacked: float
    lookalike: float
    far: float
    tilted: float
    coin: float
    decoy: float
    shadow: float
    want_visible: tuple[float, float]  # aimed-for visible fraction of an occluded target


TRAIN = Rates(0.45, 0.3, 0.35, 0.3, 0.25, 0.55, 0.5, 0.3, (0.15, 0.85))
HELDOUT = Rates(0.6, 0.4, 0.4, 0.35, 0.35, 0.92, 0.6, 0.35, (0.2, 0.6))
HARD_CASES = ("occlusion", "stacked", "lookalike", "far", "tilted")


def sample_plan(rng: np.random.Generator, rates: Rates, at_least_one: bool) -> list[str]:
    """The hard cases to aim for; with ``at_least_one`` an image never has none."""
    plan = [name for name in (*HARD_CASES, "coin", "decoy") if rng.random() < getattr(rates, name)]
    if at_least_one and not set(plan) & set(HARD_CASES):
        plan.append(HARD_CASES[int(rng.integers(len(HARD_CASES)))])
    return plan


def random_rgba(rng: np.random.Generator, lo: float = 0.05, hi: float = 0.95) -> RGBA:
    r, g, b = rng.uniform(lo, hi, 3)
    return (float(r), float(g), float(b), 1.0)


def sample_table(rng: np.random.Generator, plan: list[str]) -> Table:
    """Size, height, yaw, tilt (only if planned, 4-12 degrees) and top texture or colour."""
    big = "far" in plan
    length = rng.uniform(1.2, 1.8) if big else rng.uniform(0.6, 1.6)
    width = rng.uniform(0.7, 1.0) if big else rng.uniform(0.45, 0.95)
    tilted = "tilted" in plan
    tilt = float(rng.uniform(4, 12) * rng.choice([-1, 1])) if tilted else 0.0
    textured = rng.random() < 0.85
    if textured:
        seed = int(rng.choice(TABLE_TEXTURE_SEEDS))
        tint = rng.uniform(0.75, 1.0, 3)
        rgba: RGBA = (float(tint[0]), float(tint[1]), float(tint[2]), 1.0)
    else:
        seed, rgba = None, random_rgba(rng, 0.15, 0.95)
    return Table(
        length=float(length),
        width=float(width),
        height=float(rng.uniform(0.6, 0.8)),
        yaw=float(rng.uniform(0, 2 * math.pi)),
        tilt_axis=str(rng.choice(["x", "y"])),
        tilt_deg=tilt,
        texture_seed=seed,
        rgba=rgba,
        leg_rgba=random_rgba(rng, 0.1, 0.7),
    )


def sample_room(rng: np.random.Generator) -> Room:
    textured = rng.random() < 0.3
    return Room(
        floor_rgba=random_rgba(rng, 0.2, 0.9),
        floor_texture_seed=int(rng.choice(TABLE_TEXTURE_SEEDS)) if textured else None,
        wall_distances=tuple(float(d) for d in rng.uniform(1.8, 4.0, 4)),  # type: ignore[arg-type]
        wall_rgbas=tuple(random_rgba(rng, 0.3, 0.95) for _ in range(4)),  # type: ignore[arg-type]
    )


def sample_lighting(rng: np.random.Generator, shadow_rate: float) -> Lighting:
    az, el = rng.uniform(0, 2 * math.pi), rng.uniform(math.radians(25), math.radians(85))
    direction = (math.cos(el) * math.cos(az), math.cos(el) * math.sin(az), math.sin(el))
    warm = rng.uniform(-0.08, 0.08)
    color = np.clip(rng.uniform(0.85, 1.0) + np.array([warm, 0.0, -warm]), 0, 1)
    return Lighting(
        direction=tuple(float(c) for c in direction),  # type: ignore[arg-type]
        color=tuple(float(c) for c in color),  # type: ignore[arg-type]
        distance=float(rng.uniform(2.0, 5.0)),
        ambient=float(rng.uniform(0.35, 0.75)),
        diffuse=float(rng.uniform(0.25, 0.65)),
        specular=float(rng.uniform(0.0, 0.25)),
        shadow=bool(rng.random() < shadow_rate),
    )


def _standpoint(rng: np.random.Generator, table: Table) -> tuple[np.ndarray, np.ndarray]:
    """Camera xy (table yaw frame) in front of an edge, and the inward normal of that edge."""
    half = np.array([table.length, table.width]) / 2
    long_side = rng.random() < 0.75
    axis = 1 if long_side else 0
    sign = float(rng.choice([-1.0, 1.0]))
    normal = np.zeros(2)
    normal[axis] = -sign
    xy = np.zeros(2)
    xy[axis] = sign * (half[axis] + rng.uniform(0.2, 0.55))
    xy[1 - axis] = rng.uniform(-0.8, 0.8) * half[1 - axis]
    return xy, normal


def sample_camera(
    rng: np.random.Generator, table: Table, far: bool, width: int, height: int
) -> tuple[Camera, np.ndarray] | None:
    """Head camera pose and the object area's centre (table-top frame); None if none fits."""
    xy, normal = _standpoint(rng, table)
    dmin, dmax = (1.05, 1.3) if far else (0.35, 0.95)
    half = np.array([table.length, table.width]) / 2 - 0.08
    for _ in range(100):
        r = rng.uniform(dmin, dmax)
        a = math.atan2(normal[1], normal[0]) + rng.uniform(-0.7, 0.7)
        area = xy + r * np.array([math.cos(a), math.sin(a)])
        if (np.abs(area) <= half).all():
            break
    else:
        return None
    yaw_rot = Rotation.from_euler("z", table.yaw)
    tilt_rot = yaw_rot * Rotation.from_euler(table.tilt_axis, table.tilt_deg, degrees=True)
    origin = np.array([0.0, 0.0, table.height])
    look = origin + tilt_rot.apply([*(area + rng.uniform(-0.03, 0.03, 2)), 0.0])
    reach = table.width if table.tilt_axis == "x" else table.length
    rise = math.sin(math.radians(abs(table.tilt_deg))) * reach / 2
    low = max(0.9, table.height + rise + 0.2)
    if low > 1.35:
        return None
    cam_z = rng.uniform(low, 1.35)
    position = np.array([*yaw_rot.apply([*xy, 0.0])[:2], cam_z])
    jitter = Rotation.from_euler("xyz", [*np.radians(rng.uniform(-3, 3, 2)), 0.0])
    roll = Rotation.from_euler("z", math.radians(rng.normal(0, 0.7)))
    camera = head_camera(position, look, jitter * roll, width, height)
    return camera, area


def head_camera(
    position: np.ndarray, look: np.ndarray, turn: Rotation, width: int, height: int
) -> Camera:
    """The head camera at ``position`` looking at ``look``, turned further by ``turn`` (the
    aim's jitter and roll), its intrinsics scaled to ``width`` x ``height``."""
    quat = Rotation.from_quat(geometry.look_at_quaternion(position, look)) * turn
    sx, sy = width / HEAD_CAMERA.width, height / HEAD_CAMERA.height
    return Camera(
        position=tuple(float(c) for c in position),  # type: ignore[arg-type]
        quaternion=tuple(float(c) for c in quat.as_quat()),  # type: ignore[arg-type]
        look_at=tuple(float(c) for c in look),  # type: ignore[arg-type]
        fx=HEAD_CAMERA.fx * sx,
        fy=HEAD_CAMERA.fy * sy,
        cx=HEAD_CAMERA.cx * sx,
        cy=HEAD_CAMERA.cy * sy,
        width=width,
        height=height,
    )
