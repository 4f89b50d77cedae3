"""Build a sampled scene in a reused pybullet client and render it with TinyRenderer.

Why a pool: loading a URDF and its texture costs 5-50 ms, a render about 80 ms; catalog objects
are therefore loaded once per client and moved in and out of view, textures are loaded once
and swapped per body, and only the cheap per-image bodies (table, room, primitives) are created
and removed. The client is never reset, so texture ids stay valid. Nothing renders differently
after a different history: parked bodies lie far outside every view. pybullet never frees a
removed body's visual shapes (about 2 kB each), so every ``restart_every`` scenes the client is
reset and the pool and textures are loaded again.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pybullet as p

from top_app.perception.dataset.placement import table_origin, table_rotation
from top_app.perception.dataset.sampler import POOL
from top_app.perception.dataset.spec import Camera, Placed, SceneSpec
from top_app.robot.types import CameraInfo
from top_app.sim import textures
from top_app.sim.cameras import projection_matrix, view_matrix
from top_app.sim.object_catalog import MODELS_DIR, load_object, object_type

TILED_BOX = MODELS_DIR / "unit_box_tiled.obj"
NEAR, FAR = 0.05, 12.0
PARK = np.array([0.0, 0.0, -1000.0])  # unused pool bodies wait here, 1 km below the floor
SOLO = np.array([0.0, 800.0, 0.0])  # an empty spot where a target is rendered alone
TOP_THICKNESS = 0.03


@dataclass
class Rendered:
    rgb: np.ndarray  # H x W x 3 uint8, no sensor noise yet
    seg: np.ndarray  # H x W int32 body ids (-1: background)
    ids: list[int]  # pybullet body id of each spec body, same order


class SceneRenderer:
    """One pybullet DIRECT client that renders any number of scenes, one at a time."""

    def __init__(self, texture_dir: Path | None = None, restart_every: int = 400) -> None:
        self.client = p.connect(p.DIRECT)
        self.texture_dir = texture_dir
        self.restart_every = restart_every
        self.texture_ids: dict[str, int] = {}
        self.pool: dict[str, list[int]] = {}
        self._temporary: list[int] = []
        self._built = 0
        self._load_pool()

    def _load_pool(self) -> None:
        for kind, n in POOL.items():
            self.pool[kind] = [
                load_object(
                    self.client,
                    kind,
                    PARK,
                    texture_dir=self.texture_dir,
                    texture_ids=self.texture_ids,
                )
                for _ in range(n)
            ]
        self._park()

    def restart(self) -> None:
        """Free everything the client holds (textures included) and load the pool again."""
        p.resetSimulation(physicsClientId=self.client)
        self.texture_ids.clear()
        self._temporary = []
        self._load_pool()

    # -- building ---------------------------------------------------------------------------
    def _texture(self, png: Path) -> int:
        key = str(png)
        if key not in self.texture_ids:
            self.texture_ids[key] = p.loadTexture(key, physicsClientId=self.client)
        return self.texture_ids[key]

    def _park(self) -> None:
        for k, bodies in enumerate(self.pool.values()):
            for j, body in enumerate(bodies):
                spot = PARK + np.array([10.0 * k, 10.0 * j, 0.0])
                p.resetBasePositionAndOrientation(body, spot, [0, 0, 0, 1], self.client)

    def _body(self, shape: int, rgba, pos, quat, texture: int | None = None, **kw) -> int:
        c = self.client
        vis = p.createVisualShape(shape, rgbaColor=list(rgba), physicsClientId=c, **kw)
        body = p.createMultiBody(0, -1, vis, list(pos), list(quat), physicsClientId=c)
        if texture is not None:
            p.changeVisualShape(body, -1, textureUniqueId=texture, physicsClientId=c)
        self._temporary.append(body)
        return body

    def _room(self, spec: SceneSpec) -> None:
        room = spec.room
        d = room.wall_distances
        extent = 2 * max(d) + 1.0
        tex = None
        if room.floor_texture_seed is not None:
            tex = self._texture(
                textures.table_texture_path(self.texture_dir, room.floor_texture_seed)
            )
        self._box_mesh((extent, extent, 0.02), (0, 0, -0.01), (0, 0, 0, 1), room.floor_rgba, tex)
        walls = (
            ((d[0], 0, 1.3), (0.05, extent, 2.6)),
            ((-d[1], 0, 1.3), (0.05, extent, 2.6)),
            ((0, d[2], 1.3), (extent, 0.05, 2.6)),
            ((0, -d[3], 1.3), (extent, 0.05, 2.6)),
        )
        for (pos, size), rgba in zip(walls, room.wall_rgbas, strict=True):
            half = [s / 2 for s in size]
            self._body(p.GEOM_BOX, rgba, pos, (0, 0, 0, 1), halfExtents=half)

    def _box_mesh(self, size, pos, quat, rgba, texture: int | None) -> int:
        return self._body(
            p.GEOM_MESH, rgba, pos, quat, texture, fileName=str(TILED_BOX), meshScale=list(size)
        )

    def _table(self, spec: SceneSpec) -> None:
        t = spec.table
        rot, origin = table_rotation(t), table_origin(t)
        quat = rot.as_quat()
        tex = None
        if t.texture_seed is not None:
            tex = self._texture(textures.table_texture_path(self.texture_dir, t.texture_seed))
        top_centre = origin + rot.apply([0, 0, -TOP_THICKNESS / 2])
        self._box_mesh((t.length, t.width, TOP_THICKNESS), top_centre, quat, t.rgba, tex)
        leg_h = t.height - TOP_THICKNESS
        for sx in (-1, 1):
            for sy in (-1, 1):
                local = [sx * (t.length / 2 - 0.04), sy * (t.width / 2 - 0.04), 0.0]
                local[2] = -TOP_THICKNESS - leg_h / 2
                pos = origin + rot.apply(local)
                half = [0.02, 0.02, leg_h / 2]
                self._body(p.GEOM_BOX, t.leg_rgba, pos, quat, halfExtents=half)

    def _object(self, body: Placed, used: dict[str, int]) -> int:
        c = self.client
        if body.kind == "prim":
            size = body.size
            if body.shape == "box":
                kw = {"halfExtents": [s / 2 for s in size]}
                shape = p.GEOM_BOX
            elif body.shape == "cylinder":
                kw, shape = {"radius": size[0] / 2, "length": size[2]}, p.GEOM_CYLINDER
            else:
                kw, shape = {"radius": size[0] / 2}, p.GEOM_SPHERE
            return self._body(shape, body.rgba, body.position, body.quaternion, **kw)
        index = used.get(body.kind, 0)
        used[body.kind] = index + 1
        uid = self.pool[body.kind][index]
        ot = object_type(body.kind, body.surface)
        variant = ot.surface if ot.surface is not None else (body.side or "front")
        png = textures.texture_path(ot.texture_key(variant), self.texture_dir)
        p.resetBasePositionAndOrientation(uid, body.position, body.quaternion, c)
        p.changeVisualShape(uid, -1, textureUniqueId=self._texture(png), physicsClientId=c)
        return uid

    def build(self, spec: SceneSpec) -> list[int]:
        """Put the scene into the client (clearing the previous one); ids per spec body."""
        self._built += 1
        if self._built % self.restart_every == 0:
            self.restart()
        self.clear()
        self._room(spec)
        self._table(spec)
        used: dict[str, int] = {}
        return [self._object(b, used) for b in spec.bodies]

    def clear(self) -> None:
        for body in self._temporary:
            p.removeBody(body, physicsClientId=self.client)
        self._temporary = []
        self._park()

    # -- rendering --------------------------------------------------------------------------
    def _image(self, camera: Camera, shift: np.ndarray, roi=None, spec: SceneSpec | None = None):
        x0, y0, x1, y1 = roi or (0, 0, camera.width, camera.height)
        info = CameraInfo(
            x1 - x0, y1 - y0, camera.fx, camera.fy, camera.cx - x0, camera.cy - y0, NEAR, FAR
        )
        light = {}
        if spec is not None:
            lt = spec.lighting
            light = {
                "lightDirection": list(lt.direction),
                "lightColor": list(lt.color),
                "lightDistance": lt.distance,
                "lightAmbientCoeff": lt.ambient,
                "lightDiffuseCoeff": lt.diffuse,
                "lightSpecularCoeff": lt.specular,
                "shadow": int(lt.shadow),
            }
        _, _, rgba, _, seg = p.getCameraImage(
            info.width,
            info.height,
            view_matrix(np.asarray(camera.position) + shift, np.asarray(camera.quaternion)),
            projection_matrix(info, NEAR, FAR),
            renderer=p.ER_TINY_RENDERER,
            physicsClientId=self.client,
            **light,
        )
        rgba = np.asarray(rgba, np.uint8).reshape(info.height, info.width, 4)
        seg = np.asarray(seg, np.int32).reshape(info.height, info.width)
        return np.ascontiguousarray(rgba[..., :3]), seg

    def render(self, spec: SceneSpec) -> Rendered:
        ids = self.build(spec)
        rgb, seg = self._image(spec.camera, np.zeros(3), spec=spec)
        return Rendered(rgb, seg, ids)

    def solo_mask(
        self, uid: int, body: Placed, camera: Camera, roi: tuple[int, int, int, int]
    ) -> np.ndarray:
        """Mask (inside ``roi``) of the body rendered with nothing else in front of it."""
        c = self.client
        pos, quat = p.getBasePositionAndOrientation(uid, c)
        p.resetBasePositionAndOrientation(uid, np.asarray(pos) + SOLO, quat, c)
        try:
            _, seg = self._image(camera, SOLO, roi)
        finally:
            p.resetBasePositionAndOrientation(uid, pos, quat, c)
        return seg == uid

    def close(self) -> None:
        p.disconnect(physicsClientId=self.client)
