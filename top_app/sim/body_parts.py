"""The pieces the world's builders share: frames, static compounds of boxes (tables, the
storage box, bins), printed marker plates and the dynamics every loose object gets."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pybullet as p
from scipy.spatial.transform import Rotation

from top_app.missions.schema import FLOOR
from top_app.sim import textures
from top_app.sim.object_catalog import ObjectType, object_type
from top_app.sim.simulation import BodyKind, Simulation

MARKER_QUAD = Path(__file__).resolve().parents[2] / "models" / "markers" / "quad.obj"
THIN_M = 0.005  # coins thinner than this get stiff contacts (see object_dynamics)
THIN_CONTACT_STIFFNESS, THIN_CONTACT_DAMPING = 1e5, 300.0


@dataclass(frozen=True)
class Frame:
    """A pose in the world; objects lie in the top frame of their support."""

    position: np.ndarray
    rotation: Rotation

    def apply(self, local: np.ndarray) -> np.ndarray:
        return self.position + self.rotation.apply(local)


#: (centre, half extents, orientation) boxes in a frame
Parts = list[tuple[np.ndarray, np.ndarray, Rotation]]


#: pybullet keeps only the first 16 shapes of a shape array
SHAPES_PER_ARRAY = 16


def _shape_arrays(sim: Simulation, boxes: Parts, rgba: list[float]) -> tuple[int, int]:
    c = sim.client
    centres = [b[0].tolist() for b in boxes]
    halves = [b[1].tolist() for b in boxes]
    turns = [b[2].as_quat().tolist() for b in boxes]
    col = p.createCollisionShapeArray(
        [p.GEOM_BOX] * len(boxes),
        halfExtents=halves,
        collisionFramePositions=centres,
        collisionFrameOrientations=turns,
        physicsClientId=c,
    )
    vis = p.createVisualShapeArray(
        [p.GEOM_BOX] * len(boxes),
        halfExtents=halves,
        visualFramePositions=centres,
        visualFrameOrientations=turns,
        rgbaColors=[rgba] * len(boxes),
        physicsClientId=c,
    )
    return col, vis


def static_compound(sim: Simulation, boxes: Parts, frame: Frame, rgba: list[float]) -> int:
    """A static body made of boxes given as (centre, half extents, orientation) in ``frame``;
    past ``SHAPES_PER_ARRAY`` boxes the rest go on fixed links of the same body (one body
    id, so what rests on any of its boxes rests on it)."""
    n = SHAPES_PER_ARRAY
    chunks = [boxes[k : k + n] for k in range(0, len(boxes), n)]
    base_col, base_vis = _shape_arrays(sim, chunks[0], rgba)
    links = [_shape_arrays(sim, chunk, rgba) for chunk in chunks[1:]]
    k = len(links)
    return p.createMultiBody(
        0, base_col, base_vis, frame.position.tolist(), frame.rotation.as_quat().tolist(),
        linkMasses=[0.0] * k, linkCollisionShapeIndices=[col for col, _ in links],
        linkVisualShapeIndices=[vis for _, vis in links], linkPositions=[[0, 0, 0]] * k,
        linkOrientations=[[0, 0, 0, 1]] * k, linkInertialFramePositions=[[0, 0, 0]] * k,
        linkInertialFrameOrientations=[[0, 0, 0, 1]] * k, linkParentIndices=[0] * k,
        linkJointTypes=[p.JOINT_FIXED] * k, linkJointAxis=[[0, 0, 1]] * k,
        physicsClientId=sim.client,
    )  # fmt: skip


def support_frame(sim: Simulation, on: str) -> Frame:
    """The top frame of what ``on`` names: a table's top, an object's top, or the floor
    (``FLOOR``: the map frame)."""
    if on == FLOOR:
        return Frame(np.zeros(3), Rotation.identity())
    body = sim.bodies[on]
    if body.kind == BodyKind.TABLE:
        return body.info["top_frame"]
    pos, quat = p.getBasePositionAndOrientation(body.id, physicsClientId=sim.client)
    rot = Rotation.from_quat(quat)
    kind = object_type(body.type)
    cx, cy, cz = kind.bounds_centre_m  # the origin but for a compound (the workpiece)
    return Frame(np.array(pos) + rot.apply([cx, cy, cz + kind.size_m[2] / 2]), rot)


def marker_plate(
    sim: Simulation,
    frame: Frame,
    at: np.ndarray,
    side_m: float,
    marker_id: int,
    texture_dir: Path | None,
) -> int:
    """A printed ArUco plate (``side_m``: its black square) facing out of a -x wall whose
    outer face's centre is ``at`` in ``frame``; a visual only, 1 mm proud of the wall."""
    side = side_m / textures.marker_square_fraction()  # the plate, white border too
    plate_rot = frame.rotation * Rotation.from_euler("y", -90, degrees=True)
    plate_pos = frame.apply(np.asarray(at, float) - np.array([0.001, 0.0, 0.0]))
    vis = p.createVisualShape(
        p.GEOM_MESH,
        fileName=str(MARKER_QUAD),
        meshScale=[side, side, 1],
        physicsClientId=sim.client,
    )
    plate = p.createMultiBody(
        0, -1, vis, plate_pos.tolist(), plate_rot.as_quat().tolist(), physicsClientId=sim.client
    )
    tex = p.loadTexture(
        str(textures.marker_texture_path(texture_dir, marker_id)), physicsClientId=sim.client
    )
    p.changeVisualShape(
        plate, -1, textureUniqueId=tex, rgbaColor=[1, 1, 1, 1], physicsClientId=sim.client
    )
    return plate


def links_of(client: int, body: int) -> range:
    """The body's links: -1 (the base) and its joints' children (a bolt's shank)."""
    return range(-1, p.getNumJoints(body, physicsClientId=client))


def object_dynamics(sim: Simulation, body: int, kind: ObjectType) -> None:
    """An object's friction, sleep and contact settings, wherever it was put."""
    # resting objects may sleep (Bullet wakes them on contact): about twice the steps per second
    p.changeDynamics(
        body,
        -1,
        activationState=p.ACTIVATION_STATE_ENABLE_SLEEPING,
        physicsClientId=sim.client,
    )
    for link in links_of(sim.client, body):  # a bolt's shank is a link of its own
        p.changeDynamics(body, link, lateralFriction=kind.lateral_friction,
                         physicsClientId=sim.client)  # fmt: skip
    if kind.sleep_threshold is not None:
        p.changeDynamics(body, -1, sleepThreshold=kind.sleep_threshold, physicsClientId=sim.client)
    # a compound is never "thin" here: the pushpin's 3 mm head is, but with the stiff spring the
    # 0.6 g pin dropped on a plane was still turning at up to 1.7 rad/s after 4 s (default
    # contacts: under 0.4), and the 18 mm cup cannot seal its 10 mm head anyway
    if kind.links_by_part:
        # a bolt's head, a link of 1.8 g, pressed by the arm into the fixture's hole: with
        # Bullet's default contacts it sank 4 mm into the hole's mouth (the coin's mass ratio)
        for link in links_of(sim.client, body):
            p.changeDynamics(body, link, contactStiffness=THIN_CONTACT_STIFFNESS,
                             contactDamping=THIN_CONTACT_DAMPING,
                             physicsClientId=sim.client)  # fmt: skip
    if not kind.parts and kind.shape == "cylinder" and kind.size_m[2] < THIN_M:
        # a coin: a few grams, 2 mm thick, between the heavy arm and the table; Bullet's default
        # contacts let the cup sink through it into the table (mass ratio, implicit cylinder); a
        # stiff contact spring keeps the cup on top, so the wrist feels the touch
        p.changeDynamics(
            body,
            -1,
            contactStiffness=THIN_CONTACT_STIFFNESS,
            contactDamping=THIN_CONTACT_DAMPING,
            physicsClientId=sim.client,
        )
