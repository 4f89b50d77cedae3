"""Seed 002's fixture: a block with a grid of square holes, each of which takes an M5 bolt
hanging from its head, and an ArUco marker on a post beside it, for the robot to find it.

The block is one static compound of boxes: the solid slabs between the rows of holes, and
in each row the pieces between its holes, so every hole goes through the block (a bolt's
shank hangs free, its head on the hole's four edges).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pybullet as p
from scipy.spatial.transform import Rotation

from top_app.missions.fixture_geometry import marker_face_centre, marker_side, post_box
from top_app.missions.schema import FixtureSpec
from top_app.sim.body_parts import Frame, Parts, marker_plate, static_compound, support_frame
from top_app.sim.simulation import Body, BodyKind, Simulation

FIXTURE_RGBA = [0.3, 0.32, 0.36, 1.0]  # dark anodised aluminium


def fixture_frame(sim: Simulation, f: FixtureSpec) -> Frame:
    """The block's frame: origin at the centre of its underside, x along its rows."""
    support = support_frame(sim, f.on)
    position = support.apply(np.array([f.at[0], f.at[1], 0.0]))
    return Frame(position, support.rotation * Rotation.from_euler("z", f.yaw_deg, degrees=True))


def _spans(lo: float, hi: float, cuts: list[float], width: float) -> list[tuple[float, float]]:
    """The solid stretches of [lo, hi] between holes ``width`` wide centred at ``cuts``."""
    edges = [lo, *(e for c in cuts for e in (c - width / 2, c + width / 2)), hi]
    return [(a, b) for a, b in zip(edges[::2], edges[1::2], strict=True) if b - a > 1e-6]


def fixture_parts(f: FixtureSpec) -> Parts:
    """The block's boxes in its frame: the slabs between the rows, the pieces between holes,
    and the marker's post."""
    length, width, height = f.block_size()
    rows = sorted({x for x, _ in f.hole_centres()})
    cols = sorted({y for _, y in f.hole_centres()})
    level = Rotation.identity()
    z, hz = height / 2, height / 2
    parts: Parts = []
    for x0, x1 in _spans(-length / 2, length / 2, rows, f.hole_m):
        parts.append((np.array([(x0 + x1) / 2, 0.0, z]),
                      np.array([(x1 - x0) / 2, width / 2, hz]), level))  # fmt: skip
    for x in rows:
        for y0, y1 in _spans(-width / 2, width / 2, cols, f.hole_m):
            parts.append((np.array([x, (y0 + y1) / 2, z]),
                          np.array([f.hole_m / 2, (y1 - y0) / 2, hz]), level))  # fmt: skip
    centre, half = post_box(f)
    parts.append((np.array(centre), np.array(half), level))
    return parts


def build_fixture(sim: Simulation, f: FixtureSpec, texture_dir: Path | None) -> Body:
    """The fixture, its marker on the post's -x face."""
    frame = fixture_frame(sim, f)
    body = static_compound(sim, fixture_parts(f), frame, FIXTURE_RGBA)
    p.changeDynamics(body, -1, lateralFriction=0.4, physicsClientId=sim.client)
    plate = marker_plate(sim, frame, marker_face_centre(f), marker_side(f), f.marker_id,
                         texture_dir)  # fmt: skip
    info = {"frame": frame, "marker_body": plate, "marker_side_m": marker_side(f)}
    return sim.add_body(Body(f.name, body, BodyKind.FIXTURE, "fixture", f, info))
