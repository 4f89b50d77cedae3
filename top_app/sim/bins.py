"""Bins: open boxes with walls that a mission fills by dropping objects into them.

The piles of seeds 001 (sauce packets, boxes, workpieces in a 585 x 385 x 300 mm bin) and 003
(stacked produce) are random: objects touch, lean on the walls and lie on each other. A pile
laid out by hand would not be, so each object is let go above the walls at a place and in an
orientation drawn from the mission seed, and physics settles the pile before the robot
starts. The same seed gives the same pile (pybullet is deterministic for the same order of
calls); the settling runs a bounded number of steps, never a wall-clock time.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pybullet as p
from scipy.spatial.transform import Rotation

from top_app.missions.checks import fill_names
from top_app.missions.schema import BinSpec, MissionSpec
from top_app.sim.body_parts import (
    Frame,
    Parts,
    links_of,
    marker_plate,
    object_dynamics,
    static_compound,
    support_frame,
)
from top_app.sim.object_catalog import load_object, object_type
from top_app.sim.simulation import Body, BodyKind, Simulation

BIN_RGBA = [0.55, 0.58, 0.6, 1.0]  # grey plastic: no colour the detector knows
DROP_CLEARANCE_M = 0.05  # objects are let go this far above the walls
RELEASE_S = 0.12  # physics between two releases, so that each falls clear of the next
REST_SPEED = 0.01  # m/s (and rad/s): every object of the pile slower than this is at rest
REST_CHECK_S = 0.1  # how often the pile is checked for rest while it settles
MAX_SETTLE_S = 5.0  # after the last release; a pile still moving then is left as it is
#: the floor slab goes on this far under the bin, out of sight (inside a table's 3 cm top, under
#: the floor): a card falling 2.5 m/s moves 10 mm a physics step, the slab's thickness, and
#: without it one passed through the slab, its contact pushing it out below
UNDER_FLOOR_M = 0.025
ROLLING_FRICTION = 1e-4  # of what is dropped into a bin (m): it comes to rest, as a real one does


def bin_frame(sim: Simulation, b: BinSpec) -> Frame:
    """The bin's frame: origin at the centre of its underside, x along its length."""
    support = support_frame(sim, b.on)
    position = support.apply(np.array([b.at[0], b.at[1], 0.0]))
    return Frame(position, support.rotation * Rotation.from_euler("z", b.yaw_deg, degrees=True))


def bin_parts(b: BinSpec) -> Parts:
    """The bin's floor slab (reaching ``UNDER_FLOOR_M`` under the bin) and its four walls, in
    its frame."""
    (lx, ly, h), w = b.inner_size, b.wall_m
    ox, oy, _ = b.outer_size()
    level = Rotation.identity()
    z = w + h / 2  # the walls stand on the floor slab
    floor = w + UNDER_FLOOR_M
    return [
        (np.array([0.0, 0.0, w - floor / 2]), np.array([ox / 2, oy / 2, floor / 2]), level),
        (np.array([(lx + w) / 2, 0.0, z]), np.array([w / 2, oy / 2, h / 2]), level),
        (np.array([-(lx + w) / 2, 0.0, z]), np.array([w / 2, oy / 2, h / 2]), level),
        (np.array([0.0, (ly + w) / 2, z]), np.array([lx / 2, w / 2, h / 2]), level),
        (np.array([0.0, -(ly + w) / 2, z]), np.array([lx / 2, w / 2, h / 2]), level),
    ]


def build_bin(sim: Simulation, b: BinSpec, texture_dir: Path | None) -> Body:
    """The bin, its marker plate on the outside of the front (-x) wall, at mid-height."""
    frame = bin_frame(sim, b)
    body = static_compound(sim, bin_parts(b), frame, BIN_RGBA)
    p.changeDynamics(body, -1, lateralFriction=0.5, physicsClientId=sim.client)
    ox, _, oh = b.outer_size()
    plate = marker_plate(
        sim, frame, np.array([-ox / 2, 0.0, oh / 2]), b.marker_side(), b.marker_id, texture_dir
    )
    info = {"frame": frame, "marker_body": plate, "marker_side_m": b.marker_side()}
    return sim.add_body(Body(b.name, body, BodyKind.BIN, "bin", b, info))


def _release_pose(
    sim: Simulation, b: BinSpec, frame: Frame, reach: float
) -> tuple[np.ndarray, np.ndarray]:
    """Where an object ``reach`` in radius is let go: over the bin's inside, clear of its
    walls, above them; any orientation (a uniform random rotation)."""
    (lx, ly, h), w = b.inner_size, b.wall_m
    x = float(sim.rng.uniform(-1, 1)) * max(lx / 2 - reach, 0.0)
    y = float(sim.rng.uniform(-1, 1)) * max(ly / 2 - reach, 0.0)
    position = frame.apply(np.array([x, y, w + h + DROP_CLEARANCE_M + reach]))
    turn = Rotation.random(random_state=int(sim.rng.integers(2**31)))
    return position, (frame.rotation * turn).as_quat()


def _at_rest(sim: Simulation, bodies: list[int]) -> bool:
    for body in bodies:
        v, w = p.getBaseVelocity(body, physicsClientId=sim.client)
        if np.linalg.norm(v) > REST_SPEED or np.linalg.norm(w) > 10 * REST_SPEED:
            return False
    return True


def fill_bins(sim: Simulation, spec: MissionSpec, texture_dir: Path | None) -> list[Body]:
    """Drop every bin's ``fill`` into it, one object at a time in file order, and let the
    piles settle (bounded physics steps, not counted as the robot's time)."""
    frames = {b.name: sim.bodies[b.name].info["frame"] for b in spec.world.bins}
    specs = {b.name: b for b in spec.world.bins}
    bodies: list[Body] = []
    for bin_name, fill, name in fill_names(spec):
        kind = object_type(fill.type, fill.surface)
        side = fill.side
        if side == "random":
            side = "back" if kind.name == "card" and sim.rng.random() < 0.5 else "front"
        # about the origin, which a compound (the pushpin) has off its bounding box's centre
        reach = float(np.linalg.norm(kind.size_m)) / 2 + float(np.linalg.norm(kind.bounds_centre_m))
        position, quat = _release_pose(sim, specs[bin_name], frames[bin_name], reach)
        body = load_object(
            sim.client,
            kind.name,
            position.tolist(),
            quat.tolist(),
            side=side,
            surface=fill.surface,
            texture_dir=texture_dir,
        )
        object_dynamics(sim, body, kind)
        # a coin dropped on its rim rolls on the bin's smooth floor for ever without it
        rolling = max(ROLLING_FRICTION, kind.rolling_friction)  # a bolt's own, where higher
        for link in links_of(sim.client, body):
            p.changeDynamics(body, link, rollingFriction=rolling, physicsClientId=sim.client)
        info = {"suction_surface": kind.suction_surface, "bin": bin_name, "side": side}
        bodies.append(sim.add_body(Body(name, body, BodyKind.OBJECT, kind.name, fill, info)))
        sim.settle(RELEASE_S)
    ids = [b.id for b in bodies]
    for _ in range(round(MAX_SETTLE_S / REST_CHECK_S)):
        if _at_rest(sim, ids):
            break
        sim.settle(REST_CHECK_S)
    if _at_rest(sim, ids):
        # settled, every part asleep (Bullet wakes what a touch reaches): sixty nuts' hulls in
        # a pile kept each other jittering under a millimetre a second, never asleep, and each
        # physics step took 6 ms, not 0.3
        for body in ids:
            p.changeDynamics(body, -1, activationState=p.ACTIVATION_STATE_SLEEP,
                             physicsClientId=sim.client)  # fmt: skip
    return bodies
