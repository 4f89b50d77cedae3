"""Whether a drawn task is one the robot could do at all: the check before a wild try counts.

An object no configuration of the robot can reach, or that no viewpoint of the map can see,
is not a failure of the robot. This check decides it from the layout's true geometry (the
experiment's set-up, like the object sizes the layouts use; the robot never sees it): the
tables (top and legs), the storage box and every other object, as the simulator builds them,
in the robot's own collision model with no padding.

* Reach: some whole-body configuration, with the base anywhere within 2 m of a viewpoint,
  puts the cup on the object's top (its centre, or a point up to a third of the way to a
  side for a card or a box), the cup's axis along the top's normal and the hand at any of
  six yaws, and the pre-grasp 10 cm above it, both free of collisions (the object itself
  left out). IK is the planner's own (``solve_cup_pose``).
* Sight: from at least one viewpoint the head camera has a clear line to the object's top
  (nothing else in between), within 2.5 m.
* Drop: where a task lays down, the cup reaches 5 cm over the middle of the storage box's
  opening, hand down, from within 2 m of the drop point.

The verdict names the first object that failed and the rule it failed (the check stops
there: the layout is redrawn anyway), and is kept with the try.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from enum import StrEnum
from typing import Any

import numpy as np
import pybullet as p
from scipy.spatial.transform import Rotation

from top_app.missions.checks import object_names
from top_app.missions.schema import MissionSpec
from top_app.planning.collision import CollisionWorld
from top_app.planning.kinematics import solve_cup_pose
from top_app.robot.description import ARM_LIFT, CONTROLLED, HEAD_CAMERA_LINK, NEUTRAL
from top_app.robot.types import AfterPick
from top_app.sim.object_catalog import object_type
from top_app.sim.world_builder import storage_box_parts, table_parts, table_top_frame

REACH_FROM_VIEW_M = 2.0
SIGHT_M = 2.5
PREGRASP_M = 0.10
HAND_YAWS_DEG = (0.0, 60.0, 120.0)  # and each turned by half a turn
#: an object's centre farther than this inside every edge is out of reach: the cup reaches
#: about 0.55 m from the base's centre, whose footprint (0.21 m) stays off the table
BEYOND_REACH_M = 0.40
OFF_CENTRE = 1 / 3  # grasp points up to this fraction of the way to a side


class Reach(StrEnum):
    """The check's word on one object, or on the drop."""

    OK = "ok"
    UNSEEN = "unseen"
    UNREACHABLE = "unreachable"
    NOT_NEEDED = "not needed"


class Rejection(StrEnum):
    """Why a drawn layout was thrown away (``rejected`` in a wild try's notes)."""

    NO_ROOM = "no_room"  # the parts did not fit in the room
    INVALID = "invalid"  # the mission failed validation: a generator bug
    UNSEEN = "unseen"  # an object no viewpoint sees
    UNREACHABLE = "unreachable"  # an object out of reach
    BOX_UNREACHABLE = "box_unreachable"  # the box out of reach from the drop point


def rejected(code: Rejection, detail: str) -> dict[str, str]:
    """A rejection as kept with the try: a code to count by, and the words for a person."""
    return {"code": code.value, "detail": detail}


@dataclass
class Verdict:
    """Feasible or not, and why, object by object."""

    feasible: bool = True
    objects: dict[str, Reach] = field(default_factory=dict)
    drop: Reach = Reach.NOT_NEEDED
    reason: str = ""

    @property
    def rejection(self) -> Rejection:
        """The code of an infeasible verdict: the box first, then sight, then reach."""
        if self.drop == Reach.UNREACHABLE:
            return Rejection.BOX_UNREACHABLE
        if Reach.UNSEEN in self.objects.values():
            return Rejection.UNSEEN
        return Rejection.UNREACHABLE

    def as_dict(self) -> dict[str, Any]:
        return {
            "feasible": self.feasible,
            "objects": {n: v.value for n, v in self.objects.items()},
            "drop": self.drop.value,
            "reason": self.reason,
        }


def _pose_of(spec: MissionSpec, index: int) -> tuple[np.ndarray, Rotation, np.ndarray]:
    """(top centre, rotation, half size) of object ``index`` lying on a table."""
    o = spec.world.objects[index]
    table = next(t for t in spec.world.tables if t.name == o.on)
    frame = table_top_frame(table)
    size = np.array(object_type(o.type, o.surface).size_m)
    assert o.at is not None
    rot = frame.rotation * Rotation.from_euler("z", o.yaw_deg or 0.0, degrees=True)
    top = frame.apply(np.array([o.at[0], o.at[1], size[2]]))
    return top, rot, size / 2


class _TrueWorld:
    """The layout's geometry in the robot's collision model (a private pybullet client)."""

    def __init__(self, spec: MissionSpec) -> None:
        self.spec = spec
        self.world = CollisionWorld(padding=0.0)
        self.world.add_floor()
        self.names = object_names(spec)
        for t in spec.world.tables:
            frame = table_top_frame(t)
            for k, (centre, half, turn) in enumerate(table_parts(t)):
                self.world.add_box(
                    f"{t.name}#{k}", frame.apply(centre), half, (frame.rotation * turn).as_quat()
                )
        box = spec.world.storage_box
        if box is not None:
            frame, parts = storage_box_parts(box)
            for k, (centre, half, turn) in enumerate(parts):
                self.world.add_box(
                    f"storage_box#{k}", frame.apply(centre), half, (frame.rotation * turn).as_quat()
                )
        for i, o in enumerate(spec.world.objects):
            if o.at is None or o.on not in {t.name for t in spec.world.tables}:
                continue  # stacked or region-placed objects are not drawn by the generator
            top, rot, half = _pose_of(spec, i)
            centre = top - rot.apply([0.0, 0.0, half[2]])
            self.world.add_box(self.names[i], centre, half, rot.as_quat())

    def close(self) -> None:
        self.world.close()

    def at_waypoint(self, name: str) -> np.ndarray:
        wp = self.spec.map.waypoints[name]
        q = np.array([NEUTRAL.get(j, 0.0) for j in CONTROLLED])
        q[0], q[1], q[2] = wp.x, wp.y, math.radians(wp.yaw_deg)
        return q

    def reachable(
        self,
        point: np.ndarray,
        axis: np.ndarray,
        yaws: Sequence[float],
        views: Sequence[str],
        ignore: Sequence[str],
    ) -> bool:
        """Some configuration with the base within reach of a viewpoint puts the cup at
        ``point`` along ``axis`` at one of ``yaws`` (and its half turn), and the pre-grasp
        above it; the IK seeds circle the point, so the nearest viewpoint seeds them all."""
        seeds = sorted(
            (self.at_waypoint(v) for v in views), key=lambda q: np.hypot(*(q[:2] - point[:2]))
        )
        if not seeds or np.hypot(*(seeds[0][:2] - point[:2])) > REACH_FROM_VIEW_M + 1.0:
            return False
        for yaw in yaws:
            goals = solve_cup_pose(
                self.world, point, axis, yaw, seeds[0], ignore=ignore,
                max_base_travel=REACH_FROM_VIEW_M, max_solutions=2,
            )  # fmt: skip
            above = point - axis * PREGRASP_M
            for goal in goals:
                if solve_cup_pose(
                    self.world, above, axis, yaw, goal, ignore=ignore,
                    max_base_travel=0.3, max_solutions=1, n_random=0,
                ):  # fmt: skip
                    return True
        return False

    def seen(self, point: np.ndarray, views: Sequence[str], name: str) -> bool:
        """A clear line from the head camera at some viewpoint, the torso down or raised
        all the way (a high counter is seen from above), to ``point``."""
        w = self.world
        lift = CONTROLLED.index(ARM_LIFT)
        for view in views:
            for raised in (0.0, float(w.limits.upper[lift])):
                q = self.at_waypoint(view)
                q[lift] = raised
                w.set_configuration(q)
                eye, _ = w.link_pose(HEAD_CAMERA_LINK)
                if np.linalg.norm(point - eye) > SIGHT_M:
                    continue
                hit = p.rayTest(eye.tolist(), point.tolist(), physicsClientId=w.client)[0]
                if hit[0] in (-1, w.robot) or hit[2] > 0.995 or w.obstacle_of(hit[0]) == name:
                    return True
        return False


def _edge_distance(spec: MissionSpec, index: int) -> float:
    """How far inside its table's nearest edge an object's centre lies."""
    o = spec.world.objects[index]
    table = next(t for t in spec.world.tables if t.name == o.on)
    assert o.at is not None
    return min(table.size[0] / 2 - abs(o.at[0]), table.size[1] / 2 - abs(o.at[1]))


def _grasp_points(top: np.ndarray, rot: Rotation, half: np.ndarray, kind: str) -> list:
    points = [top]
    if kind in ("card", "box"):
        for dx, dy in ((1, 0), (-1, 0), (0, 1), (0, -1)):
            points.append(
                top + rot.apply([dx * half[0] * OFF_CENTRE, dy * half[1] * OFF_CENTRE, 0])
            )
    return points


def check(spec: MissionSpec) -> Verdict:
    """The verdict on a mission's pick tasks (see the module's rules)."""
    verdict = Verdict()
    truth = _TrueWorld(spec)
    try:
        views = list(spec.map.viewpoints)
        wanted = {t.pick for t in spec.tasks if t.pick}
        for i, o in enumerate(spec.world.objects):
            name = truth.names[i]
            if o.type not in wanted and name not in wanted:
                continue
            top, rot, half = _pose_of(spec, i)
            normal = rot.apply([0.0, 0.0, 1.0])
            yaw0 = float(rot.as_euler("zyx")[0])
            yaws = [yaw0 + math.radians(a) for a in HAND_YAWS_DEG]
            if not truth.seen(top + normal * 0.003, views, name):
                verdict.objects[name] = Reach.UNSEEN
            elif _edge_distance(spec, i) > BEYOND_REACH_M or not any(
                truth.reachable(pt, -normal, yaws, views, [name])
                for pt in _grasp_points(top, rot, half, o.type)
            ):
                verdict.objects[name] = Reach.UNREACHABLE
            else:
                verdict.objects[name] = Reach.OK
            if verdict.objects[name] != Reach.OK:
                break  # the layout fails: the other objects need not be checked
        ok = all(v == Reach.OK for v in verdict.objects.values())
        if ok and any(t.then == AfterPick.LAY_DOWN for t in spec.tasks) and spec.world.storage_box:
            box = spec.world.storage_box
            over = np.array([box.x, box.y, box.size[2] + 0.05])
            drop = [spec.map.drop_point] if spec.map.drop_point else []
            ok = truth.reachable(
                over,
                np.array([0.0, 0.0, -1.0]),
                [math.radians(box.yaw_deg) + a for a in (0.0, math.pi / 2)],
                drop,
                [],
            )
            verdict.drop = Reach.OK if ok else Reach.UNREACHABLE
    finally:
        truth.close()
    bad = [f"{n} {v}" for n, v in verdict.objects.items() if v != Reach.OK]
    if verdict.drop == Reach.UNREACHABLE:
        bad.append("storage box unreachable from the drop point")
    verdict.feasible = not bad
    verdict.reason = "; ".join(bad)
    return verdict
