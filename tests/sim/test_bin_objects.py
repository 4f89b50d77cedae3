"""Seed 001's bin objects in the catalog: sachets, cracker boxes, the workpiece, the pushpin.

Their sizes and masses, their textures (deterministic, front and back prints differ, the
metal ones plain), and how the two compound types lie: the workpiece's plate and boss, the
pushpin that falls onto its side or its head.
"""

from __future__ import annotations

import hashlib
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import numpy as np
import pybullet as p
import pytest
import yaml
from scipy.spatial.transform import Rotation

from top_app.missions.errors import MissionError
from top_app.missions.loader import load_mission
from top_app.perception.registration.workpiece import WORKPIECE_BOXES
from top_app.sim import bin_object_textures, textures
from top_app.sim.bins import ROLLING_FRICTION
from top_app.sim.object_catalog import load_object, object_type
from top_app.sim.simulation import Simulation
from top_app.sim.world_builder import build_world

#: name -> (full size mm, mass kg) as the task gives them
GIVEN = {
    "sauce_ketchup": ((70, 45, 5), 0.012),
    "sauce_egg": ((62, 50, 5), 0.011),
    "sauce_pepper": ((56, 40, 4), 0.008),
    "cracker_saltine": ((100, 62, 26), 0.100),
    "cracker_cheese": ((92, 68, 24), 0.095),
    "cracker_wheat": ((104, 56, 28), 0.105),
    "workpiece": ((80, 50, 14), 0.084),
    "pushpin": ((10, 10, 11), 0.0006),
}
PRINTED = [n for n in GIVEN if n.startswith(("sauce", "cracker"))]
ORIGIN_ABOVE_BOTTOM = {"workpiece": 0.003, "pushpin": 0.0095}  # else half the height
BIN_INSIDE = (0.36, 0.26, 0.15)


def bin_mission(fill: list[dict[str, Any]]) -> dict[str, Any]:
    """A bench with one bin holding ``fill``."""
    the_bin = {"name": "bin_a", "on": "bench", "at": [0.0, 0.0], "inner_size": list(BIN_INSIDE)}
    return {
        "name": "bin-world",
        "map": {
            "waypoints": {"start": {"x": 0.0, "y": 0.0}},
            "start": "start",
            "viewpoints": ["start"],
        },
        "world": {
            "tables": [{"name": "bench", "x": 1.0, "y": 0.0, "size": [0.7, 0.6, 0.45]}],
            "bins": [the_bin | {"fill": fill}],
        },
    }


@pytest.fixture(scope="module")
def tex_dir(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return tmp_path_factory.mktemp("textures")


@pytest.fixture
def client() -> Iterator[int]:
    cid = p.connect(p.DIRECT)
    p.setGravity(0, 0, -9.81, physicsClientId=cid)
    p.setTimeStep(1 / 240, physicsClientId=cid)
    yield cid
    p.disconnect(cid)


def _plane(cid: int) -> int:
    plane = p.createMultiBody(
        0, p.createCollisionShape(p.GEOM_PLANE, physicsClientId=cid), physicsClientId=cid
    )
    p.changeDynamics(plane, -1, lateralFriction=0.5, physicsClientId=cid)
    return plane


def _settle(cid: int, body: int, seconds: float) -> tuple[np.ndarray, np.ndarray]:
    """Step ``seconds``; the body's position and its +z axis in the world."""
    for _ in range(round(seconds * 240)):
        p.stepSimulation(physicsClientId=cid)
    pos, quat = p.getBasePositionAndOrientation(body, physicsClientId=cid)
    return np.array(pos), Rotation.from_quat(quat).apply([0.0, 0.0, 1.0])


def _cell(atlas: np.ndarray, face: str) -> np.ndarray:
    """One face's cell of a 3 x 2 atlas."""
    row, col = divmod(textures.BOX_FACES.index(face), textures.ATLAS_COLS)
    h, w = atlas.shape[0] // textures.ATLAS_ROWS, atlas.shape[1] // textures.ATLAS_COLS
    return atlas[row * h : (row + 1) * h, col * w : (col + 1) * w].astype(int)


@pytest.mark.parametrize("name", GIVEN)
def test_loads_with_its_texture_mass_and_bounding_size(
    name: str, client: int, tex_dir: Path
) -> None:
    ot = object_type(name)
    size_mm, mass = GIVEN[name]
    assert np.allclose(ot.size_m, np.array(size_mm) / 1000.0, atol=1e-9)
    assert ot.mass_kg == mass and ot.detector_class == name and ot.is_target_class
    body = load_object(client, name, (0, 0, 0.5), texture_dir=tex_dir)
    assert p.getDynamicsInfo(body, -1, physicsClientId=client)[0] == pytest.approx(mass)
    assert (tex_dir / f"{ot.texture_key()}.png").is_file()
    lo, hi = np.array(p.getAABB(body, -1, physicsClientId=client))
    pad = 0.001 if ot.parts else 0.0  # a compound's AABB carries its 1 mm margin
    assert np.allclose(hi - lo, np.add(ot.size_m, 2 * pad), atol=1e-4)
    centre = (hi + lo) / 2 - (0, 0, 0.5)
    assert np.allclose(centre, ot.bounds_centre_m, atol=1e-4)
    assert ot.bounds_centre_m[2] - ot.size_m[2] / 2 == pytest.approx(
        -ORIGIN_ABOVE_BOTTOM.get(name, ot.size_m[2] / 2)
    )


def test_each_shows_its_own_print_from_above(client: int, tex_dir: Path) -> None:
    """One top-down render of all eight: each shows its +z print's colour, the metal grey."""
    bodies = {
        name: load_object(
            client, name, (0.13 * (i % 4) - 0.2, 0.13 * (i // 4) - 0.07, 0.03), texture_dir=tex_dir
        )
        for i, name in enumerate(GIVEN)
    }
    view = p.computeViewMatrix([0, 0, 0.8], [0, 0, 0], [0, 1, 0], physicsClientId=client)
    proj = p.computeProjectionMatrixFOV(40, 4 / 3, 0.01, 2, physicsClientId=client)
    _, _, rgba, _, seg = p.getCameraImage(
        640, 480, view, proj, renderer=p.ER_TINY_RENDERER, physicsClientId=client
    )
    rgb = np.asarray(rgba, np.uint8).reshape(480, 640, 4)[:, :, :3].astype(float)
    seg = np.asarray(seg).reshape(480, 640)
    seen = {n: rgb[seg == b].mean(axis=0) for n, b in bodies.items()}
    drawn = {n: _cell(textures.OBJECT_TEXTURES[n](), "+z").mean(axis=(0, 1)) for n in GIVEN}
    for name, colour in seen.items():
        if name in PRINTED:  # nearest in hue to its own print (the light scales brightness)
            hue = {n: np.linalg.norm(colour / colour.sum() - d / d.sum()) for n, d in drawn.items()}
            assert min(hue, key=hue.get) == name, (name, colour)
        else:
            assert np.ptp(colour) < 15 and 60 < colour.mean() < 235, (name, colour)


def test_the_workpiece_is_the_registration_model_in_two_collision_boxes(
    client: int, tex_dir: Path
) -> None:
    ot = object_type("workpiece")
    assert [(q.shape, q.size_m, q.offset_m) for q in ot.parts] == [
        ("box", b.size, b.centre) for b in WORKPIECE_BOXES
    ]
    body = load_object(client, "workpiece", (0, 0, 0.5), texture_dir=tex_dir)
    shapes = p.getCollisionShapeData(body, -1, physicsClientId=client)
    assert len(shapes) == 2
    for shape, box in zip(shapes, WORKPIECE_BOXES, strict=True):
        assert shape[2] == p.GEOM_BOX
        assert np.allclose(shape[3], box.size, atol=1e-9)
        assert np.allclose(shape[5], box.centre, atol=1e-9)
    # the inertia is the compound's (about its centre of mass), not the bounding box's
    box_like = (0.084 * (0.05**2 + 0.014**2) / 12, 0.084 * (0.08**2 + 0.014**2) / 12)
    assert not np.allclose(ot.inertia_diagonal()[:2], box_like, rtol=0.01)
    assert np.allclose(ot.centre_of_mass_m(), (0.0041538, 0.0, 0.0016154), atol=1e-6)


def test_the_workpiece_rests_front_up_and_back_up(client: int, tex_dir: Path) -> None:
    """Front up it lies flat on its plate. Back up it rests on the boss and leans 10.5 degrees
    onto the plate's end: the simulator's centre of mass is the body origin, 3 mm beyond the
    boss's edge (the true one, 4.2 mm along x, is 1.2 mm inside it; a real one balances)."""
    _plane(client)
    yaw = Rotation.from_euler("z", 0.3)
    front = load_object(
        client, "workpiece", (0, 0, 0.004), yaw.as_quat().tolist(), texture_dir=tex_dir
    )
    back_up = (yaw * Rotation.from_euler("x", np.pi)).as_quat().tolist()
    back = load_object(client, "workpiece", (0.2, 0, 0.012), back_up, texture_dir=tex_dir)
    pos_f, up_f = _settle(client, front, 1.0)  # both settle: the client steps
    up_b = _settle(client, back, 0.0)[1]
    assert pos_f[2] == pytest.approx(0.003, abs=2e-4) and up_f[2] > np.cos(np.radians(0.5))
    lean = np.degrees(np.arccos(-up_b[2]))
    assert lean == pytest.approx(np.degrees(np.arctan2(0.008, 0.043)), abs=0.5)
    start = {
        b: p.getBasePositionAndOrientation(b, physicsClientId=client)[0] for b in (front, back)
    }
    _settle(client, front, 2.0)
    for b, was in start.items():
        now = p.getBasePositionAndOrientation(b, physicsClientId=client)[0]
        assert np.linalg.norm(np.subtract(now, was)) < 1e-4, b  # at rest, no creep


def test_a_dropped_pushpin_lies_on_its_side_or_its_head(client: int, tex_dir: Path) -> None:
    """Dropped 3 cm in eight orientations (with the bins' rolling friction): never standing
    on its needle; on its side it rests on the head's rim and the needle's tip."""
    _plane(client)
    shapes = p.getCollisionShapeData(
        load_object(client, "pushpin", (1, 1, 0.5), texture_dir=tex_dir), -1, physicsClientId=client
    )
    assert [s[2] for s in shapes] == [p.GEOM_CYLINDER] * 2
    landed = []
    for k in range(8):
        quat = Rotation.random(random_state=k).as_quat().tolist()
        pin = load_object(client, "pushpin", (0.05 * k, 0, 0.03), quat, texture_dir=tex_dir)
        p.changeDynamics(pin, -1, rollingFriction=ROLLING_FRICTION, physicsClientId=client)
        landed.append(pin)
    _settle(client, landed[0], 4.0)
    side_up = np.sin(np.arctan2(0.005, 0.008))  # the axis tilted so the rim and tip touch
    ways = []
    for pin in landed:
        pos, quat = p.getBasePositionAndOrientation(pin, physicsClientId=client)
        up = Rotation.from_quat(quat).apply([0.0, 0.0, 1.0])
        if up[2] < -0.99:
            assert pos[2] == pytest.approx(0.0015, abs=2e-4)
            ways.append("head")
        else:
            assert up[2] == pytest.approx(side_up, abs=0.06), up
            ways.append("side")
        assert np.linalg.norm(p.getBaseVelocity(pin, physicsClientId=client)[0]) < 1e-3
    assert set(ways) == {"head", "side"}, ways


def test_bin_textures_are_deterministic_and_fronts_differ_from_backs(tmp_path: Path) -> None:
    for key in GIVEN:
        a, b = textures.OBJECT_TEXTURES[key](), textures.OBJECT_TEXTURES[key]()
        assert a.dtype == np.uint8 and a.ndim == 3 and a.shape[2] == 3
        assert hashlib.sha256(a.tobytes()).digest() == hashlib.sha256(b.tobytes()).digest()
        first = textures.texture_path(key, tmp_path / "one").read_bytes()
        assert textures.texture_path(key, tmp_path / "two").read_bytes() == first, key
        front, back = _cell(a, "+z"), _cell(a, "-z")
        if key in PRINTED:
            assert np.abs(front - back).mean() > 20, key
        else:  # texture-less metal: grain, no print; the front and the back look alike
            assert np.abs(front.mean(axis=(0, 1)) - back.mean(axis=(0, 1))).max() < 3, key
            assert 2 < front.std() < 12, key
    for key, (size, *_) in bin_object_textures.PRINTED.items():
        assert size == object_type(key).size_m, key  # each face drawn at the catalog's aspect


def test_a_mission_puts_them_on_a_desk_by_their_underside(world) -> None:
    """The world builder lifts each by its underside, not by half its bounding height: the
    workpiece lands flat on its plate, the pushpin (put on its needle) falls onto its head."""
    objects = [
        {"type": "workpiece", "on": "desk", "at": [-0.1, 0.0]},
        {"type": "pushpin", "on": "desk", "at": [0.0, 0.2]},
        {"type": "cracker_cheese", "on": "desk", "at": [0.1, -0.2]},
    ]
    s = world(objects)
    top = s.sim.bodies["desk"].info["top_frame"].position[2]
    for name in ("workpiece", "pushpin", "cracker_cheese"):
        pos, quat = p.getBasePositionAndOrientation(
            s.sim.bodies[name].id, physicsClientId=s.sim.client
        )
        up = Rotation.from_quat(quat).apply([0.0, 0.0, 1.0])
        if name == "pushpin":
            assert up[2] < -0.99 and pos[2] - top == pytest.approx(0.0015, abs=3e-4)
        else:
            assert up[2] > 0.999 and pos[2] - top == pytest.approx(
                ORIGIN_ABOVE_BOTTOM.get(name, object_type(name).size_m[2] / 2), abs=3e-4
            )


def test_a_bin_of_them_settles_inside_its_walls(tmp_path: Path) -> None:
    fill = [{"type": n, "count": 2} for n in GIVEN]
    path = tmp_path / "bin.yaml"
    path.write_text(yaml.safe_dump(bin_mission(fill), sort_keys=False))
    with Simulation(seed=4) as sim:
        build_world(sim, load_mission(path).spec, path)
        frame = sim.bodies["bin_a"].info["frame"]
        objects = sim.objects()
        assert len(objects) == 16
        for body in objects:
            pos, _ = p.getBasePositionAndOrientation(body.id, physicsClientId=sim.client)
            at = frame.rotation.inv().apply(np.array(pos) - frame.position)
            assert (np.abs(at[:2]) < np.array(BIN_INSIDE[:2]) / 2).all(), (body.name, at)
            assert 0.0 < at[2] < BIN_INSIDE[2], (body.name, at)
            v, _ = p.getBaseVelocity(body.id, physicsClientId=sim.client)
            assert np.linalg.norm(v) < 0.02, body.name


def test_only_coins_take_a_surface(tmp_path: Path) -> None:
    path = tmp_path / "bin.yaml"
    bad = [{"type": "pushpin", "surface": "smooth"}]
    path.write_text(yaml.safe_dump(bin_mission(bad), sort_keys=False))
    with pytest.raises(MissionError, match="coins only"):
        load_mission(path)
