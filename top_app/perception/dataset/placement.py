"""Putting bodies on the table top: free places, stacking and occluders aimed at a target.

Why footprints rather than discs: a card is 86 x 54 mm, so discs would push an occluder far
from its target and spoil the aimed-for visible fraction. Positions are in the table-top frame
(x along the length, z its normal); world poses follow the table's yaw and tilt.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.spatial.transform import Rotation

from top_app.perception.dataset import geometry
from top_app.perception.dataset.spec import RGBA, Camera, Placed, Table
from top_app.sim.object_catalog import object_type

GAP_M = 0.0004  # between a body and its support: no z-fighting in the renderer


def table_rotation(table: Table) -> Rotation:
    """Table-top frame orientation: yaw, then the tilt about the top's centre."""
    tilt = Rotation.from_euler(table.tilt_axis, table.tilt_deg, degrees=True)
    return Rotation.from_euler("z", table.yaw) * tilt


def table_origin(table: Table) -> np.ndarray:
    return np.array([0.0, 0.0, table.height])


def footprint(xy: np.ndarray, yaw: float, sx: float, sy: float) -> np.ndarray:
    """Corners (4, 2) of a rectangle of full size (sx, sy) at ``xy`` turned by ``yaw``."""
    c, s = math.cos(yaw), math.sin(yaw)
    half = np.array([[1, 1], [-1, 1], [-1, -1], [1, -1]]) * [sx / 2, sy / 2]
    return half @ np.array([[c, s], [-s, c]]) + np.asarray(xy)


def overlap(a: np.ndarray, b: np.ndarray, margin: float = 0.004) -> bool:
    """Separating-axis test of two convex quads, ``margin`` counted as overlap."""
    for poly in (a, b):
        for i in range(4):
            edge = poly[(i + 1) % 4] - poly[i]
            axis = np.array([-edge[1], edge[0]]) / (np.linalg.norm(edge) + 1e-12)
            pa, pb = a @ axis, b @ axis
            if pa.max() + margin < pb.min() or pb.max() + margin < pa.min():
                return False
    return True


def catalog_size(kind: str) -> tuple[float, float, float]:
    return tuple(float(v) for v in object_type(kind).size_m)  # type: ignore[return-value]


class Layout:
    """The bodies placed so far on one table, and the footprints they cover."""

    def __init__(self, table: Table, camera: Camera) -> None:
        self.table = table
        self.camera = camera
        self.rot = table_rotation(table)
        self.origin = table_origin(table)
        self.bodies: list[Placed] = []
        self.footprints: list[np.ndarray] = []
        cam_local = self.rot.inv().apply(np.asarray(camera.position) - self.origin)
        self.camera_xy, self.camera_h = cam_local[:2], float(cam_local[2])

    def world(self, local: np.ndarray) -> np.ndarray:
        return self.origin + self.rot.apply(local)

    def fits(self, corners: np.ndarray) -> bool:
        """Inside the top (1 cm from its edges) and clear of every footprint."""
        half = np.array([self.table.length, self.table.width]) / 2 - 0.01
        if (np.abs(corners) > half).any():
            return False
        return not any(overlap(corners, other) for other in self.footprints)

    def make(
        self,
        kind: str,
        role: str,
        xy: np.ndarray,
        yaw: float,
        size: tuple[float, float, float] | None = None,
        **kw: object,
    ) -> Placed:
        """A body resting on the top at ``xy`` (not yet added)."""
        size = size or catalog_size(kind)
        position = self.world(np.array([xy[0], xy[1], size[2] / 2 + GAP_M]))
        quat = (self.rot * Rotation.from_euler("z", yaw)).as_quat()
        return Placed(
            kind,
            role,
            tuple(position),
            tuple(quat),
            size,
            local_xy=(float(xy[0]), float(xy[1])),
            yaw=yaw,
            **kw,  # type: ignore[arg-type]
        )

    def add(self, body: Placed) -> int:
        self.bodies.append(body)
        if body.on == "table":
            self.footprints.append(footprint(np.array(body.local_xy), body.yaw, *body.size[:2]))
        return len(self.bodies) - 1

    def try_place(
        self,
        rng: np.random.Generator,
        kind: str,
        role: str,
        centre: np.ndarray,
        radius: float,
        size: tuple[float, float, float] | None = None,
        visible: bool = True,
        tries: int = 60,
        spare_targets: bool = False,
        **kw: object,
    ) -> int | None:
        """Place at a random free spot within ``radius`` of ``centre``; in view if ``visible``.

        ``spare_targets``: refuse spots that would hide more than a quarter of a target (clutter
        must not undo the planned visibility; occluders are placed on purpose elsewhere).
        """
        size = size or catalog_size(kind)
        for _ in range(tries):
            r, a = radius * math.sqrt(rng.random()), rng.uniform(0, 2 * math.pi)
            xy = np.asarray(centre) + r * np.array([math.cos(a), math.sin(a)])
            yaw = float(rng.uniform(0, 2 * math.pi))
            if not self.fits(footprint(xy, yaw, *size[:2])):
                continue
            body = self.make(kind, role, xy, yaw, size, **kw)
            if visible and not geometry.in_view(np.array(body.position), self.camera, 0.06):
                continue
            if spare_targets and self.hides_target(body):
                continue
            return self.add(body)
        return None

    def hides_target(self, body: Placed, most: float = 0.25) -> bool:
        """Whether ``body`` would cut a target's predicted visible fraction by over ``most``."""
        box = geometry.silhouette_bbox(body, self.camera, pad=0)
        if box is None:
            return False
        others = [b for b in self.bodies if not b.is_target]
        for t in self.bodies:
            tb = geometry.silhouette_bbox(t, self.camera, pad=0) if t.is_target else None
            if (
                tb is None
                or tb[0] >= box[2]
                or box[0] >= tb[2]
                or tb[1] >= box[3]
                or box[1] >= tb[3]
            ):
                continue
            before = geometry.predicted_visible_fraction(t, others, self.camera)
            if before - geometry.predicted_visible_fraction(t, [*others, body], self.camera) > most:
                return True
        return False

    def stack(self, rng: np.random.Generator, kind: str, support: int, **kw: object) -> int:
        """Lay ``kind`` on top of body ``support`` near its centre, at any yaw."""
        base = self.bodies[support]
        size = catalog_size(kind)
        rot = Rotation.from_quat(base.quaternion)
        yaw = float(rng.uniform(0, 2 * math.pi))
        offset = np.array([*rng.uniform(-0.01, 0.01, 2), base.size[2] / 2 + GAP_M + size[2] / 2])
        position = np.asarray(base.position) + rot.apply(offset)
        quat = (rot * Rotation.from_euler("z", yaw)).as_quat()
        body = Placed(
            kind,
            "target",
            tuple(position),
            tuple(quat),
            size,
            on=support,
            local_xy=base.local_xy,
            yaw=base.yaw + yaw,
            **kw,  # type: ignore[arg-type]
        )
        return self.add(body)

    def occlude(
        self,
        rng: np.random.Generator,
        target: int,
        options: list[tuple[str, str, tuple[float, float, float], RGBA]],
        want: float,
    ) -> int | None:
        """Stand an occluder between the camera and ``target`` hiding about ``1 - want`` of it.

        ``options`` are (kind, shape, size, rgba) tried in turn; for each, positions in front
        of the target (towards the camera) and across the line of sight are scored by the
        predicted visible fraction, and the best one within 0.15 of ``want`` is taken.
        """
        t = self.bodies[target]
        t_xy = np.array(t.local_xy)
        t_top = float(self.rot.inv().apply(np.asarray(t.position) - self.origin)[2])
        t_top += t.size[2] / 2
        to_cam = self.camera_xy - t_xy
        dist = float(np.linalg.norm(to_cam))
        u = to_cam / dist
        v = np.array([-u[1], u[0]])
        view_yaw = math.atan2(v[1], v[0])
        t_fp = footprint(t_xy, t.yaw, *t.size[:2])
        t_along = float(np.abs((t_fp - t_xy) @ u).max())
        t_across = float(np.abs((t_fp - t_xy) @ v).max())
        for kind, shape, size, rgba in options:
            yaw = view_yaw + float(rng.normal(0, 0.25))
            probe = footprint(np.zeros(2), yaw, *size[:2])
            o_along, o_across = (float(np.abs(probe @ w).max()) for w in (u, v))
            lo = t_along + o_along + 0.008
            height_room = self.camera_h - t_top
            if size[2] <= t_top or height_room <= 0:
                continue
            hi = min(lo + 0.1, 0.9 * (size[2] - t_top) * dist / height_room, dist - 0.05)
            if hi < lo:
                continue
            best: tuple[float, Placed] | None = None
            span = o_across + t_across
            for d in np.linspace(lo, hi, 3):
                for s in np.linspace(-span, span, 21):
                    xy = t_xy + d * u + s * v
                    if not self.fits(footprint(xy, yaw, *size[:2])):
                        continue
                    extra = {"shape": shape, "rgba": rgba} if kind == "prim" else {}
                    body = self.make(kind, "occluder", xy, yaw, size, **extra)
                    err = abs(geometry.predicted_visible_fraction(t, [body], self.camera) - want)
                    if best is None or err < best[0]:
                        best = (err, body)
            if best is not None and best[0] < 0.15:
                return self.add(best[1])
        return None
