"""Object catalog, generated models and textures: sizes, masses, looks and resting behaviour."""

from __future__ import annotations

import hashlib
import importlib.util
from collections.abc import Iterator
from pathlib import Path

import cv2
import numpy as np
import pybullet as p
import pytest
from scipy.spatial.transform import Rotation

from top_app.sim import textures
from top_app.sim.object_catalog import CATALOG, MODELS_DIR, load_object, object_type

NAMES = list(CATALOG)
#: the pushpin falls over whatever way it is put down (test_bin_objects.py checks how it lands)
FLAT_RESTING = [n for n in NAMES if n != "pushpin"]


@pytest.fixture(scope="module")
def tex_dir(tmp_path_factory: pytest.TempPathFactory) -> Path:
    path = tmp_path_factory.mktemp("textures")
    textures.ensure_textures(path)
    return path


@pytest.fixture
def client() -> Iterator[int]:
    cid = p.connect(p.DIRECT)
    yield cid
    p.disconnect(cid)


def _render_top(
    cid: int, target: tuple[float, float, float], height: float, size: tuple[int, int] = (320, 240)
) -> tuple[np.ndarray, np.ndarray]:
    """RGB image and body-id mask looking straight down at ``target``, image up = world +y."""
    eye = [target[0], target[1], target[2] + height]
    view = p.computeViewMatrix(eye, list(target), [0, 1, 0], physicsClientId=cid)
    proj = p.computeProjectionMatrixFOV(40, size[0] / size[1], 0.01, 2, physicsClientId=cid)
    _, _, rgba, _, seg = p.getCameraImage(
        size[0], size[1], view, proj, renderer=p.ER_TINY_RENDERER, physicsClientId=cid
    )
    rgb = np.asarray(rgba, np.uint8).reshape(size[1], size[0], 4)[:, :, :3]
    return rgb, np.asarray(seg).reshape(size[1], size[0])


def test_committed_model_files_match_the_generator() -> None:
    spec = importlib.util.spec_from_file_location("build_models", MODELS_DIR / "build_models.py")
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    for name, text in module.generated_files().items():
        assert (MODELS_DIR / name).read_text() == text, f"rerun build_models.py: {name} is stale"


@pytest.mark.parametrize("name", NAMES)
def test_object_loads_with_catalog_mass_inertia_friction_and_size(
    name: str, client: int, tex_dir: Path
) -> None:
    ot = object_type(name)
    body = load_object(client, name, (0, 0, 0.5), (0, 0, 0, 1), texture_dir=tex_dir)
    links = range(-1, p.getNumJoints(body, physicsClientId=client))
    infos = [p.getDynamicsInfo(body, k, physicsClientId=client) for k in links]
    assert sum(info[0] for info in infos) == pytest.approx(ot.mass_kg)
    assert all(info[1] == pytest.approx(ot.lateral_friction) for info in infos)
    if ot.links_by_part:  # each link its part's share, about its own centre
        for k, info in enumerate(infos):
            assert np.allclose(info[2], ot.part_inertia(k), rtol=1e-4)
    else:
        assert np.allclose(infos[0][2], ot.inertia_diagonal(), rtol=1e-4)
    yaw90 = p.getQuaternionFromEuler([0, 0, np.pi / 2])
    tilted = p.getQuaternionFromEuler([0.4, -0.3, 1.1])
    for quat in ((0, 0, 0, 1), yaw90, tilted):
        if ot.shape == "cylinder" and quat is tilted:
            continue  # a tilted cylinder's AABB is not the rotated extent box
        p.resetBasePositionAndOrientation(body, (0, 0, 0.5), quat, physicsClientId=client)
        boxes = np.array([p.getAABB(body, k, physicsClientId=client) for k in links])
        lo, hi = boxes[:, 0].min(axis=0), boxes[:, 1].max(axis=0)
        rot = np.abs(np.array(p.getMatrixFromQuaternion(quat)).reshape(3, 3))
        # a compound shape's AABB is its bounding box's, padded by its 1 mm margin each side
        # (its contacts are not: the rest heights are exact)
        # a hex part's convex mesh, inset by its margin, is padded twice more (the AABB's 4 mm)
        # (a link per part, as the bolt's, is one primitive each: no compound's margin)
        pad = 0.004 if any(q.shape == "hex" for q in ot.parts) else 0.002 if ot.parts else 0.0
        pad = 0.0 if ot.links_by_part else pad
        expected = rot @ (np.array(ot.size_m) + pad)
        assert np.allclose(np.subtract(hi, lo), expected, atol=1e-3), (name, quat)


def test_bolt_centre_of_mass_is_the_solids(client: int, tex_dir: Path) -> None:
    """Its shank a link of its own: the mass centre 7.3 mm down the shank from the head's
    centre (its base pose), so a bolt standing on its head tips over beyond some 23 degrees
    and not before (all of the mass at the head's centre, it stood up to 60 degrees)."""
    ot = object_type("bolt")
    body = load_object(client, "bolt", (0, 0, 0.5), (0, 0, 0, 1), texture_dir=tex_dir)
    links = range(-1, p.getNumJoints(body, physicsClientId=client))
    masses = np.array([p.getDynamicsInfo(body, k, physicsClientId=client)[0] for k in links])
    centres = [p.getBasePositionAndOrientation(body, physicsClientId=client)[0]]
    centres += [p.getLinkState(body, k, physicsClientId=client)[0] for k in links[1:]]
    com = masses @ np.array(centres) / masses.sum() - np.array([0, 0, 0.5])
    assert np.allclose(com, ot.centre_of_mass_m(), atol=1e-6)
    assert ot.centre_of_mass_m()[2] == pytest.approx(-0.00726, abs=1e-4)
    p.removeBody(body, physicsClientId=client)
    p.setGravity(0, 0, -9.81, physicsClientId=client)
    plane = p.createMultiBody(0, p.createCollisionShape(p.GEOM_PLANE, physicsClientId=client),
                              physicsClientId=client)  # fmt: skip
    for tilt_deg, falls in ((12.0, False), (35.0, True)):
        # on its head (its +z down), the head's rim on the floor, tilted about the rim
        turn = Rotation.from_euler("x", 180 + tilt_deg, degrees=True)
        rim = np.array([0.0, 0.00425, 0.0025])  # the head's top's lowest rim point then
        origin = -turn.apply(rim)
        bolt = load_object(client, "bolt", origin.tolist(), turn.as_quat().tolist(),
                           texture_dir=tex_dir)  # fmt: skip
        for _ in range(480):  # 2 s
            p.stepSimulation(physicsClientId=client)
        quat = p.getBasePositionAndOrientation(bolt, physicsClientId=client)[1]
        up = Rotation.from_quat(quat).apply([0, 0, 1])[2]
        assert (up > -0.5) == falls, (tilt_deg, up)  # standing: +z straight down (-1)
        p.removeBody(bolt, physicsClientId=client)
    p.removeBody(plane, physicsClientId=client)


def test_alias_and_unknown_names() -> None:
    assert object_type("gelatin_box") is object_type("box")
    with pytest.raises(KeyError) as err:
        object_type("banana")
    for known in ("card", "box", "gelatin_box", "coin", "spam", "mustard"):
        assert known in str(err.value)


def test_classes_and_coin_surfaces(client: int, tex_dir: Path) -> None:
    targets = {n: CATALOG[n].detector_class for n in NAMES if CATALOG[n].is_target_class}
    bin_objects = ("sauce_ketchup", "sauce_egg", "sauce_pepper", "cracker_saltine")
    bin_objects += ("cracker_cheese", "cracker_wheat", "workpiece", "pushpin")
    assert targets == {"card": "card", "box": "box", "coin": "coin"} | {n: n for n in bin_objects}
    assert CATALOG["spam"].detector_class is None and CATALOG["mustard"].detector_class is None
    assert object_type("coin").suction_surface == "embossed"
    assert object_type("coin", surface="smooth").suction_surface == "flat"
    with pytest.raises(ValueError):
        object_type("card", surface="smooth")
    with pytest.raises(ValueError):
        load_object(client, "spam", (0, 0, 0.1), side="back", texture_dir=tex_dir)
    emb, smooth = textures.coin_atlas("embossed"), textures.coin_atlas("smooth")
    assert np.abs(emb.astype(int) - smooth).mean() > 5


def test_textures_are_deterministic_and_cached(tmp_path: Path, tex_dir: Path) -> None:
    for make in (
        *textures.OBJECT_TEXTURES.values(),
        lambda: textures.table_texture(1),
        lambda: textures.aruco_marker(3),
    ):
        a, b = make(), make()
        assert a.dtype == np.uint8 and a.ndim == 3 and a.shape[2] == 3
        assert hashlib.sha256(a.tobytes()).digest() == hashlib.sha256(b.tobytes()).digest()
    again = textures.ensure_textures(tmp_path)
    first = textures.ensure_textures(tex_dir)
    for key, path in again.items():
        assert path.read_bytes() == first[key].read_bytes(), key
    stamps = {k: v.stat().st_mtime_ns for k, v in again.items()}
    assert {
        k: v.stat().st_mtime_ns for k, v in textures.ensure_textures(tmp_path).items()
    } == stamps
    variants = {textures.table_texture(s).mean(axis=(0, 1)).round().tobytes() for s in range(4)}
    assert len(variants) == 4


def test_default_cache_dir_is_overridable(monkeypatch: pytest.MonkeyPatch, tmp_path: Path) -> None:
    monkeypatch.delenv(textures.CACHE_ENV, raising=False)
    assert textures.default_cache_dir().name == "top-textures-v1"
    monkeypatch.setenv(textures.CACHE_ENV, str(tmp_path))
    assert textures.default_cache_dir() == tmp_path


def test_card_front_and_back_differ() -> None:
    front, back = textures.id_card_front(), textures.id_card_back()
    assert front.shape == back.shape == (432, 688, 3)
    assert np.abs(front.astype(int) - back).mean() > 20
    assert not np.array_equal(textures.card_atlas("front"), textures.card_atlas("back"))


def _corr(a: np.ndarray, b: np.ndarray) -> float:
    a, b = a.astype(np.float64).ravel(), b.astype(np.float64).ravel()
    return float(np.corrcoef(a, b)[0, 1])


@pytest.mark.parametrize("side", ["front", "back"])
def test_rendered_card_shows_the_chosen_side_upright(side: str, client: int, tex_dir: Path) -> None:
    table = p.createVisualShape(
        p.GEOM_BOX,
        halfExtents=[0.3, 0.3, 0.01],
        rgbaColor=[0.15, 0.15, 0.15, 1],
        physicsClientId=client,
    )
    p.createMultiBody(0, -1, table, [0, 0, -0.01], physicsClientId=client)
    card = load_object(client, "card", (0, 0, 0.0004), side=side, texture_dir=tex_dir)
    rgb, seg = _render_top(client, (0, 0, 0), 0.15)
    img = cv2.cvtColor(rgb, cv2.COLOR_RGB2GRAY)
    ys, xs = np.nonzero(seg == card)
    crop = img[ys.min() : ys.max() + 1, xs.min() : xs.max() + 1]
    assert crop.shape[1] / crop.shape[0] == pytest.approx(86 / 54, rel=0.05)
    crop = cv2.resize(crop, (172, 108), interpolation=cv2.INTER_AREA)
    ref = {}
    for name, tex in (("front", textures.id_card_front()), ("back", textures.id_card_back())):
        ref[name] = cv2.resize(
            cv2.cvtColor(tex, cv2.COLOR_RGB2GRAY), (172, 108), interpolation=cv2.INTER_AREA
        )
    other = "back" if side == "front" else "front"
    upright = _corr(crop, ref[side])
    wrong = {
        "rotated": _corr(crop, cv2.rotate(ref[side], cv2.ROTATE_180)),
        "mirrored": _corr(crop, cv2.flip(ref[side], 1)),
        "other side": _corr(crop, ref[other]),
    }
    print(
        f"card {side}: upright {upright:.3f}, "
        + ", ".join(f"{k} {v:.3f}" for k, v in wrong.items())
    )
    assert upright > 0.8
    assert all(upright > v + 0.1 for v in wrong.values()), wrong


def test_texture_ids_are_reused_when_the_caller_keeps_them(client: int, tex_dir: Path) -> None:
    ids: dict[str, int] = {}
    bodies = [
        load_object(client, "box", (x, 0, 0.014), texture_dir=tex_dir, texture_ids=ids)
        for x in (-0.05, 0.05)
    ]
    assert len(ids) == 1
    rgb, seg = _render_top(client, (0, 0, 0), 0.3)
    for body in bodies:
        mean = rgb[seg == body].mean(axis=0)
        assert mean[0] > mean[1] + 60, mean  # red gelatin box print on both, not plain white


@pytest.mark.parametrize("marker_id", [0, 7, 49])
def test_aruco_texture_is_detected_alone_and_rendered(
    marker_id: int, client: int, tmp_path: Path
) -> None:
    detector = cv2.aruco.ArucoDetector(cv2.aruco.getPredefinedDictionary(textures.ARUCO_DICT))
    img = textures.aruco_marker(marker_id, 200, 40)
    _, ids, _ = detector.detectMarkers(cv2.cvtColor(img, cv2.COLOR_RGB2GRAY))
    assert ids is not None and ids.ravel().tolist() == [marker_id]
    png = textures.marker_texture_path(tmp_path, marker_id)
    vis = p.createVisualShape(
        p.GEOM_MESH,
        fileName=str(MODELS_DIR / "unit_box_tiled.obj"),
        meshScale=[0.1, 0.1, 0.002],
        physicsClientId=client,
    )
    plate = p.createMultiBody(
        0, -1, vis, [0, 0, 0.001], p.getQuaternionFromEuler([0, 0, 0.5]), physicsClientId=client
    )
    p.changeVisualShape(
        plate,
        -1,
        textureUniqueId=p.loadTexture(str(png), physicsClientId=client),
        physicsClientId=client,
    )
    render = _render_top(client, (0, 0, 0), 0.3)[0]
    _, ids, _ = detector.detectMarkers(cv2.cvtColor(render, cv2.COLOR_RGB2GRAY))
    assert ids is not None and ids.ravel().tolist() == [marker_id]
    with pytest.raises(ValueError):
        textures.aruco_marker(50)
    corners = detector.detectMarkers(cv2.cvtColor(textures.aruco_marker(1), cv2.COLOR_RGB2GRAY))[0]
    edge = np.linalg.norm(corners[0][0][1] - corners[0][0][0]) + 1  # corner pixel centres
    assert edge / 480 == pytest.approx(textures.marker_square_fraction(), abs=0.01)


@pytest.mark.parametrize("name", FLAT_RESTING)
def test_dropped_object_comes_to_rest_flat_and_stays(name: str, client: int, tex_dir: Path) -> None:
    """Dropped 1 cm onto a plane (friction 0.5), then 2 s at 240 Hz: no creep above 1 mm."""
    p.setGravity(0, 0, -9.81, physicsClientId=client)
    p.setTimeStep(1 / 240, physicsClientId=client)
    plane = p.createMultiBody(
        0, p.createCollisionShape(p.GEOM_PLANE, physicsClientId=client), physicsClientId=client
    )
    p.changeDynamics(plane, -1, lateralFriction=0.5, physicsClientId=client)
    half_z = object_type(name).size_m[2] / 2 - object_type(name).bounds_centre_m[2]  # to the origin
    quat = p.getQuaternionFromEuler([0, 0, 0.3])
    body = load_object(client, name, (0.02, -0.01, half_z + 0.01), quat, texture_dir=tex_dir)
    for _ in range(240):
        p.stepSimulation(physicsClientId=client)
    rest, rest_q = p.getBasePositionAndOrientation(body, physicsClientId=client)
    assert rest[2] == pytest.approx(half_z, abs=2e-4)
    up = np.array(p.getMatrixFromQuaternion(rest_q)).reshape(3, 3)[:, 2]
    assert up[2] > np.cos(np.radians(0.5))
    drift = 0.0
    for _ in range(480):
        p.stepSimulation(physicsClientId=client)
        pos = p.getBasePositionAndOrientation(body, physicsClientId=client)[0]
        drift = max(drift, float(np.linalg.norm(np.subtract(pos, rest))))
    print(f"{name}: settle drift over 2 s = {drift * 1000:.5f} mm")
    assert drift < 1e-3


@pytest.mark.parametrize("name", ["card", "box", "coin"])
def test_target_stays_put_on_a_table_tilted_10_degrees(
    name: str, client: int, tex_dir: Path
) -> None:
    """Thesis experiment 5. Bullet multiplies frictions: 0.5 x 0.5 = 0.25 > tan(10 deg)."""
    p.setGravity(0, 0, -9.81, physicsClientId=client)
    quat = p.getQuaternionFromEuler([np.radians(10), 0, 0])
    normal = np.array(p.getMatrixFromQuaternion(quat)).reshape(3, 3)[:, 2]
    col = p.createCollisionShape(p.GEOM_BOX, halfExtents=[0.3, 0.3, 0.01], physicsClientId=client)
    table = p.createMultiBody(0, col, -1, list(-0.01 * normal), quat, physicsClientId=client)
    p.changeDynamics(table, -1, lateralFriction=0.5, physicsClientId=client)
    half_z = object_type(name).size_m[2] / 2
    body = load_object(client, name, list((half_z + 0.001) * normal), quat, texture_dir=tex_dir)
    for _ in range(120):
        p.stepSimulation(physicsClientId=client)
    start = p.getBasePositionAndOrientation(body, physicsClientId=client)[0]
    for _ in range(480):
        p.stepSimulation(physicsClientId=client)
    end = p.getBasePositionAndOrientation(body, physicsClientId=client)[0]
    assert np.linalg.norm(np.subtract(end, start)) < 1e-3
