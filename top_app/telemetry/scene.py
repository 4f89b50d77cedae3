"""What perception and planning know about the scene, as 3D archetypes in the map frame.

The inputs are perception's own types (ObjectEstimate, TablePlane, VoxelMap), read by their
attributes only, so this module imports neither torch nor OpenCV-heavy perception code.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import rerun as rr

ESTIMATE_COLOUR = (255, 64, 160)
TABLE_COLOUR = (90, 200, 90)
VOXEL_COLOUR = (200, 120, 60, 160)
PLAN_COLOUR = (60, 140, 255)
TRACE_COLOUR = (255, 210, 0)
#: length of the drawn surface normal of an estimate, metres
NORMAL_LENGTH = 0.08
#: the cup moves this far before the trace gets a new point, metres
TRACE_STEP = 0.002
#: points per trace segment: each new point re-logs only its segment, so a long trace costs
#: O(points), not O(points^2)
TRACE_SEGMENT = 64


def points3(points: Any) -> np.ndarray:
    """Anything point-like as an (N, 3) float array."""
    return np.asarray(points, dtype=float).reshape(-1, 3)


def estimate_archetypes(estimate: Any) -> tuple[rr.Points3D, rr.Arrows3D, rr.LineStrips3D]:
    """The top-surface centre (labelled ``card 0.93 depth``), its normal, and the outline of
    the visible top face (``extent`` along ``yaw``) as a closed line."""
    centre = np.asarray(estimate.position, dtype=float).reshape(3)
    normal = np.asarray(estimate.normal, dtype=float).reshape(3)
    normal = normal / max(float(np.linalg.norm(normal)), 1e-12)
    label = f"{estimate.label} {float(estimate.score):.2f} {estimate.method}"
    point = rr.Points3D([centre], labels=[label], radii=0.006, colors=[ESTIMATE_COLOUR])
    arrow = rr.Arrows3D(
        origins=[centre], vectors=[normal * NORMAL_LENGTH], colors=[ESTIMATE_COLOUR], radii=0.002
    )
    yaw = float(estimate.yaw)
    length, width = (float(e) for e in estimate.extent)
    u = np.array([np.cos(yaw), np.sin(yaw), 0.0])
    u = u - (u @ normal) * normal
    u = u / max(float(np.linalg.norm(u)), 1e-12)
    v = np.cross(normal, u)
    hu, hv = u * length / 2, v * width / 2
    corners = [centre - hu - hv, centre + hu - hv, centre + hu + hv, centre - hu + hv]
    outline = rr.LineStrips3D([[*corners, corners[0]]], colors=[ESTIMATE_COLOUR], radii=0.001)
    return point, arrow, outline


def table_strips(table: Any) -> rr.LineStrips3D:
    """The table's visible outline and its fitted rectangle, both closed, in the map frame."""
    polygon = points3(table.polygon())
    corners = points3(table.corners())
    strips = [np.vstack([corners, corners[:1]])]
    labels = ["table rectangle"]
    if len(polygon):
        strips.insert(0, np.vstack([polygon, polygon[:1]]))
        labels.insert(0, "table outline")
    return rr.LineStrips3D(strips, labels=labels, colors=[TABLE_COLOUR], radii=0.003)


def voxel_boxes(voxels: Any, size: float | None = None) -> rr.Boxes3D:
    """Occupied voxels as solid boxes; ``voxels`` is a VoxelMap or an (N, 3) array of centres."""
    centres = points3(voxels.centres() if hasattr(voxels, "centres") else voxels)
    edge = float(size if size is not None else getattr(voxels, "voxel", 0.015))
    half = np.full((len(centres), 3), edge / 2)
    return rr.Boxes3D(centers=centres, half_sizes=half, colors=[VOXEL_COLOUR], fill_mode="solid")


def path_strip(points: Any, label: str) -> rr.LineStrips3D:
    """A planned path of cup positions as one line with a dot at each waypoint's corner."""
    return rr.LineStrips3D([points3(points)], labels=[label], colors=[PLAN_COLOUR], radii=0.003)


class CupTrace:
    """The executed cup positions, kept in bounded segments.

    A new point is kept once the cup moved ``TRACE_STEP`` from the last one. The segment being
    filled is logged at ``world/cup_trace`` whenever it grows; a full segment is frozen at
    ``world/cup_trace/<k>`` and the next one starts where it ended, so the whole trace stays on
    screen while each call logs at most ``TRACE_SEGMENT`` points.
    """

    def __init__(self, step: float = TRACE_STEP, segment: int = TRACE_SEGMENT) -> None:
        self.step = step
        self.segment = max(2, segment)
        self.current: list[np.ndarray] = []
        self.frozen = 0

    def add(
        self, position: Any
    ) -> tuple[rr.LineStrips3D | None, tuple[int, rr.LineStrips3D] | None]:
        """(the current segment if it changed, (index, segment) if one was frozen)."""
        p = np.asarray(position, dtype=float).reshape(3)
        if self.current and float(np.linalg.norm(p - self.current[-1])) < self.step:
            return None, None
        self.current.append(p)
        frozen = None
        if len(self.current) >= self.segment:
            frozen = (self.frozen, self._strip(self.current))
            self.frozen += 1
            self.current = [self.current[-1]]
        return self._strip(self.current), frozen

    @staticmethod
    def _strip(points: list[np.ndarray]) -> rr.LineStrips3D:
        return rr.LineStrips3D([np.array(points)], colors=[TRACE_COLOUR], radii=0.002)


def segment_points(points: Any, segments: Any) -> rr.Points3D:
    """Height-map cells as points, one colour per segment (grey where none)."""
    pts = points3(points)
    ids = np.asarray(segments, dtype=int).reshape(-1)
    hues = (ids * 0.61803) % 1.0
    colours = np.column_stack(
        [
            127 + 127 * np.cos(2 * np.pi * hues),
            127 + 127 * np.cos(2 * np.pi * (hues - 1 / 3)),
            127 + 127 * np.cos(2 * np.pi * (hues - 2 / 3)),
        ]
    ).astype(np.uint8)
    colours[ids == 0] = (110, 110, 110)
    return rr.Points3D(pts, colors=colours, radii=0.0012)


def model_boxes(centres: Any, half_sizes: Any, quaternions: Any, labels: list[str]) -> rr.Boxes3D:
    """Registered object models as wire boxes, labelled with their class and fit."""
    quats = np.asarray(quaternions, float).reshape(-1, 4)
    return rr.Boxes3D(
        centers=points3(centres),
        half_sizes=np.asarray(half_sizes, float).reshape(-1, 3),
        quaternions=[rr.Quaternion(xyzw=q) for q in quats],
        labels=labels,
        colors=[ESTIMATE_COLOUR],
    )


def pick_points(points: Any, labels: list[str]) -> rr.Points3D:
    """Pick points, labelled (their rank and score)."""
    return rr.Points3D(points3(points), labels=labels, radii=0.004, colors=[ESTIMATE_COLOUR])
