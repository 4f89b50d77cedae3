"""Build a simulated world from a mission's ``world:`` section.

Tables (size, height, pose, tilt), the storage box with its ArUco marker, objects on tables or
on other objects (at a position or at random in a region, by the mission seed), bins with the
piles dropped into them (``top_app/sim/bins.py``) and a person.
Everything is static except the objects. Placement errors that only show when building (a
region with no room left) raise :class:`WorldError` naming the key, like the loader does.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pybullet as p
from scipy.spatial.transform import Rotation

from top_app.missions.checks import footprint, object_names, overlaps
from top_app.missions.loader import MissionError
from top_app.missions.schema import MissionSpec, ObjectSpec, StorageBoxSpec, TableSpec
from top_app.sim import textures
from top_app.sim.bins import build_bin, fill_bins
from top_app.sim.body_parts import (
    Frame,
    Parts,
    marker_plate,
    object_dynamics,
    static_compound,
    support_frame,
)
from top_app.sim.fixtures import build_fixture
from top_app.sim.object_catalog import load_object, object_type
from top_app.sim.simulation import Body, BodyKind, Simulation

TABLE_TOP_THICKNESS = 0.03
WALL = 0.01
#: pybullet draws a GEOM_PLANE as a 256 m square of 1 m checker squares centred on its origin
FLOOR_HALF_M = 128.0
#: the floor mesh: 1 m cells (the checker's squares) up to 6 m from the origin, then cells
#: twice as wide at each step out to the edge
FLOOR_FINE_M, FLOOR_FINE_HALF_M = 1.0, 6.0


class WorldError(MissionError):
    """A world that passed the schema but cannot be built (exit code 2)."""


def table_top_frame(t: TableSpec) -> Frame:
    """Origin at the centre of the top surface, x along the table's length, z its normal."""
    tilt = Rotation.from_euler(t.tilt_axis, t.tilt_deg, degrees=True)
    rotation = Rotation.from_euler("z", t.yaw_deg, degrees=True) * tilt
    return Frame(np.array([t.x, t.y, t.size[2]]), rotation)


LEG_INSET_M, LEG_HALF_M = 0.04, 0.02  # legs stand this far in from the top's corners; their size


def table_parts(t: TableSpec) -> Parts:
    """The table's boxes in its top frame (:func:`table_top_frame`): the top, then four legs.

    Legs stand upright on the floor, whatever the top's tilt (a lectern's or a drafting
    table's frame is vertical; legs leaning with the top would put their feet up to 10 cm
    outside its footprint, under the floor on one side and above it on the other)."""
    length, width, _ = t.size
    level = Rotation.identity()
    top = (
        np.array([0, 0, -TABLE_TOP_THICKNESS / 2]),
        np.array([length / 2, width / 2, TABLE_TOP_THICKNESS / 2]),
        level,
    )
    frame = table_top_frame(t)
    upright = Rotation.from_euler(t.tilt_axis, t.tilt_deg, degrees=True).inv()
    legs = []
    for sx in (-1, 1):
        for sy in (-1, 1):
            corner = [sx * (length / 2 - LEG_INSET_M), sy * (width / 2 - LEG_INSET_M)]
            # the leg's top is the top's underside at its corner; it drops straight down
            under = frame.apply(np.array([*corner, -TABLE_TOP_THICKNESS]))
            z = float(under[2])
            centre = under - np.array([0.0, 0.0, z / 2])
            legs.append(
                (
                    frame.rotation.inv().apply(centre - frame.position),
                    np.array([LEG_HALF_M, LEG_HALF_M, z / 2]),
                    upright,
                )
            )
    return [top, *legs]


TABLE_RESTITUTION = 0.5


def build_table(sim: Simulation, t: TableSpec, texture_dir: Path | None) -> Body:
    frame = table_top_frame(t)
    body = static_compound(sim, table_parts(t), frame, [0.72, 0.56, 0.38, 1])
    tex = p.loadTexture(
        str(textures.table_texture_path(texture_dir, t.texture_seed)), physicsClientId=sim.client
    )
    p.changeVisualShape(
        body, -1, textureUniqueId=tex, rgbaColor=[1, 1, 1, 1], physicsClientId=sim.client
    )
    # a hard top: what has some bounce of its own (steel parts) bounces off it; Bullet takes
    # the product of the two, so the paper and printed objects, with none, land as before
    p.changeDynamics(body, -1, lateralFriction=0.6, restitution=TABLE_RESTITUTION,
                     physicsClientId=sim.client)  # fmt: skip
    return sim.add_body(Body(t.name, body, BodyKind.TABLE, "table", t, {"top_frame": frame}))


def storage_box_parts(b: StorageBoxSpec) -> tuple[Frame, Parts]:
    """The open box's frame (on the floor, x towards its back) and its bottom and walls."""
    lx, ly, h = b.size
    frame = Frame(np.array([b.x, b.y, 0.0]), Rotation.from_euler("z", b.yaw_deg, degrees=True))
    half = np.array([lx / 2, ly / 2, h / 2])
    level = Rotation.identity()
    parts = [
        (np.array([0, 0, WALL / 2]), np.array([half[0], half[1], WALL / 2]), level),
        (np.array([half[0] - WALL / 2, 0, h / 2]), np.array([WALL / 2, half[1], half[2]]), level),
        (np.array([-half[0] + WALL / 2, 0, h / 2]), np.array([WALL / 2, half[1], half[2]]), level),
        (np.array([0, half[1] - WALL / 2, h / 2]), np.array([half[0], WALL / 2, half[2]]), level),
        (np.array([0, -half[1] + WALL / 2, h / 2]), np.array([half[0], WALL / 2, half[2]]), level),
    ]
    return frame, parts


def build_storage_box(sim: Simulation, b: StorageBoxSpec, texture_dir: Path | None) -> Body:
    """An open box; the marker plate faces out of its front wall (the box's -x side)."""
    frame, parts = storage_box_parts(b)
    half = np.array(b.size) / 2
    body = static_compound(sim, parts, frame, [0.35, 0.45, 0.62, 1])
    plate = marker_plate(
        sim, frame, np.array([-half[0], 0.0, half[2]]), b.marker_side(), b.marker_id, texture_dir
    )
    marker_side = b.marker_side()
    info = {"frame": frame, "marker_body": plate, "marker_side_m": marker_side}
    return sim.add_body(Body("storage_box", body, BodyKind.STORAGE_BOX, "storage_box", b, info))


def floor_lines(fine_m: float = FLOOR_FINE_M, fine_half_m: float = FLOOR_FINE_HALF_M) -> np.ndarray:
    """Grid lines of the floor mesh along x and along y, from -FLOOR_HALF_M to FLOOR_HALF_M."""
    outer, step, x = [], fine_m, fine_half_m
    while x < FLOOR_HALF_M:
        step *= 2
        x = min(x + step, FLOOR_HALF_M)
        outer.append(x)
    inner = np.arange(-fine_half_m, fine_half_m + fine_m / 2, fine_m)
    return np.concatenate([-np.array(outer[::-1]), inner, outer])


def build_floor_visual(sim: Simulation, texture_dir: Path | None) -> int:
    """Draw the floor as a tessellated mesh with the plane's look; the plane stays for physics.

    Why: TinyRenderer rasterises every pixel of a triangle's screen bounding box and shades
    each pixel that passes the depth test, in the order bodies were made. The plane's two
    256 m triangles reach behind the camera, so they are clipped into triangles whose boxes
    cover the whole image, and as the first body it is shaded everywhere before the tables
    cover most of it: more than half of a head camera frame. This mesh has the plane's checker
    texture, coordinates, colour and normal (the same image, pixel for pixel up to a few
    pixels on square edges), small cells near the robot, and it is made after the world, so
    only its visible pixels are shaded. The plane gets alpha 0, which TinyRenderer skips; the
    mesh has no collision shape, and its body id is kept in the floor's ``info["visual_id"]``.
    """
    c = sim.client
    floor = sim.bodies["floor"]
    rgba = list(p.getVisualShapeData(floor.id, physicsClientId=c)[0][7])
    lines = floor_lines()
    n = len(lines)
    x, y = np.meshgrid(lines, lines, indexing="ij")
    vertices = np.column_stack([x.ravel(), y.ravel(), np.zeros(n * n)])
    uvs = (vertices[:, :2] + FLOOR_HALF_M) / 2.0  # one texture period: two squares, 2 m
    i, j = np.meshgrid(np.arange(n - 1), np.arange(n - 1), indexing="ij")
    a = (i * n + j).ravel()
    b, d = a + n, a + 1  # the +x and the +y neighbours; counter-clockwise seen from above
    indices = np.column_stack([a, b, b + 1, a, b + 1, d]).ravel()
    vis = p.createVisualShape(
        p.GEOM_MESH,
        vertices=vertices.tolist(),
        indices=indices.tolist(),
        uvs=uvs.tolist(),
        normals=[[0.0, 0.0, 1.0]] * len(vertices),
        rgbaColor=rgba,
        physicsClientId=c,
    )
    body = p.createMultiBody(0, -1, vis, physicsClientId=c)
    tex = p.loadTexture(str(textures.floor_texture_path(texture_dir)), physicsClientId=c)
    p.changeVisualShape(body, -1, textureUniqueId=tex, rgbaColor=rgba, physicsClientId=c)
    p.changeVisualShape(floor.id, -1, rgbaColor=[*rgba[:3], 0.0], physicsClientId=c)
    floor.info["visual_id"] = body
    return body


def _support_extent(sim: Simulation, on: str) -> tuple[float, float]:
    body = sim.bodies[on]
    if body.kind == BodyKind.TABLE:
        return body.spec.size[0], body.spec.size[1]
    size = object_type(body.type).placed_size_m
    return size[0], size[1]


def place_object(
    sim: Simulation,
    obj: ObjectSpec,
    name: str,
    index: int,
    path: Path,
    placed: dict[str, list[np.ndarray]],
    texture_dir: Path | None,
) -> Body:
    kind = object_type(obj.type, obj.surface)
    at, yaw = obj.at, obj.yaw_deg
    if obj.region is not None:
        (x0, y0), (x1, y1) = obj.region
        for _ in range(200):
            candidate = (float(sim.rng.uniform(x0, x1)), float(sim.rng.uniform(y0, y1)))
            cand_yaw = yaw if yaw is not None else float(sim.rng.uniform(0, 360))
            trial = obj.model_copy(update={"at": candidate, "region": None, "yaw_deg": cand_yaw})
            corners = footprint(trial, kind.placed_size_m)
            half = np.array(_support_extent(sim, obj.on)) / 2
            if (np.abs(corners) <= half).all() and not any(
                overlaps(corners, c) for c in placed.get(obj.on, [])
            ):
                at, yaw = candidate, cand_yaw
                break
        else:
            raise WorldError(
                path,
                f"no free place for the {obj.type} in region "
                f"{[list(c) for c in obj.region]} on {obj.on!r} after 200 tries",
                f"world.objects[{index}].region",
            )
    assert at is not None
    fixed = obj.model_copy(update={"at": at, "region": None, "yaw_deg": yaw or 0.0})
    placed.setdefault(obj.on, []).append(footprint(fixed, kind.placed_size_m))
    frame = support_frame(sim, obj.on)
    # the bounding box's centre at ``at``, its underside just over the support
    turned = Rotation.from_euler("z", yaw or 0.0, degrees=True) * kind.placed_rotation
    origin = np.array([at[0], at[1], kind.placed_size_m[2] / 2 + 0.0005])
    position = frame.apply(origin - turned.apply(kind.bounds_centre_m))
    rotation = frame.rotation * turned
    body = load_object(
        sim.client,
        kind.name,
        position.tolist(),
        rotation.as_quat().tolist(),
        side=obj.side,
        surface=obj.surface,
        texture_dir=texture_dir,
    )
    object_dynamics(sim, body, kind)
    info = {"suction_surface": kind.suction_surface, "yaw_deg": yaw or 0.0, "at": at}
    return sim.add_body(Body(name, body, BodyKind.OBJECT, kind.name, obj, info))


def _support_order(spec: MissionSpec, names: list[str]) -> list[int]:
    """Objects in an order where every support is placed before what lies on it."""
    index = {n: i for i, n in enumerate(names)}
    order: list[int] = []
    done: set[int] = set()

    def visit(i: int) -> None:
        if i in done:
            return
        on = spec.world.objects[i].on
        if on in index:
            visit(index[on])
        done.add(i)
        order.append(i)

    for i in range(len(names)):
        visit(i)
    return order


def build_world(
    sim: Simulation,
    spec: MissionSpec,
    path: Path,
    texture_dir: Path | None = None,
    settle_s: float = 1.0,
) -> None:
    """Populate ``sim`` with the mission's world and let it come to rest."""
    for table in spec.world.tables:
        build_table(sim, table, texture_dir)
    if spec.world.storage_box is not None:
        build_storage_box(sim, spec.world.storage_box, texture_dir)
    for b in spec.world.bins:
        build_bin(sim, b, texture_dir)
    for f in spec.world.fixtures:
        build_fixture(sim, f, texture_dir)
    names = object_names(spec)
    placed: dict[str, list[np.ndarray]] = {}
    for i in _support_order(spec, names):
        place_object(sim, spec.world.objects[i], names[i], i, path, placed, texture_dir)
    fill_bins(sim, spec, texture_dir)  # the piles settle on what lies in and around them
    build_floor_visual(sim, texture_dir)  # after the world: drawn last (see there)
    if settle_s > 0:
        sim.settle(settle_s)


def yaw_of(quaternion: np.ndarray) -> float:
    return float(Rotation.from_quat(quaternion).as_euler("zyx")[0])
