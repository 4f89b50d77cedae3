"""Grasp candidates for the suction cup on an object's flat top, ranked by cost.

The thesis tried two grasps: the cup on the top's centre, straight along its normal, the hand's
long side along the object's, then turned by 90 degrees. In a crowd or at the far side of a
table neither may be reachable while another one is: the hand turned another way (it is 8 cm
long and the cup sits at one end, so turning it moves the palm away from a neighbour), the cup
off the centre towards a free side (a card's 86 x 54 mm face seals anywhere the 18 mm rim fits
with a margin), the approach tilted towards the robot (the cup seals up to 20 degrees off a
face; 12 are taken, fewer where the tilted face would rise into the fingers). Candidates come
cheapest first: the thesis's two, the tilted approach, the other hand yaws, then off-centre
points; the pick tries them in turn until one plans, its search bounded in collision checks like
every plan.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from top_app.perception.localize import DIAMETER, FOOTPRINT, ObjectEstimate
from top_app.plugins.loading import BUILTIN, PluginError, instance
from top_app.robot.seal_loads import CUP_RIM_RADIUS_M

RIM_MARGIN_M = 0.008  # the rim this far inside the face's edge, at least
YAW_STEP_DEG = 30.0  # hand yaws all round (with the half turn the IK also tries)
OFF_CENTRE_FRACTION = (0.6,)  # of the way from the centre to the farthest sealing place
TILT_DEG = 12.0
#: a tilted cup lifts the face's far side towards the hand: the fingers' tips end 1 cm behind
#: the cup's face, up to 5 cm off its axis, so the face may rise this much there at most (a
#: gelatin box turned 12 degrees pressed its edge into a finger and tore off in the fold)
HAND_CLEAR_M, FINGER_REACH_M = 0.007, 0.05
#: cost weights: a tilted approach (a smaller seal margin, but it reaches far and high tops
#: easily: on the thesis desk's far end only it planned), a turned hand, then an off-centre cup
#: (a lever on the seal)
TILT_COST, YAW_COST, OFFSET_COST = 0.05, 0.1, 1.0


@dataclass(frozen=True)
class Grasp:
    """The cup touching ``point`` (map frame) with its +z along ``axis`` (into the face), the
    hand's long side along map yaw ``yaw``; ``offset`` is the point's place on the face from
    its centre, in the object's frame (along its length, across it)."""

    point: np.ndarray
    axis: np.ndarray
    yaw: float
    cost: float
    label: str
    offset: tuple[float, float] = (0.0, 0.0)

    def hover(self, distance: float) -> np.ndarray:
        """The pre-grasp: ``distance`` back along the approach from the touch point."""
        return self.point - self.axis * distance


def tilted_axis(normal: np.ndarray, towards: np.ndarray, degrees: float) -> np.ndarray:
    """The approach axis (into the face) tilted by ``degrees`` so that the cup leans
    ``towards`` (a horizontal direction): it comes in from that side."""
    n = normal / np.linalg.norm(normal)
    side = towards - (towards @ n) * n
    if np.linalg.norm(side) < 1e-9:
        return -n
    side /= np.linalg.norm(side)
    a = math.radians(degrees)
    return -(math.cos(a) * n + math.sin(a) * side)


def tilt_deg(est: ObjectEstimate) -> float:
    """The approach's tilt for ``est``: ``TILT_DEG``, less where the face would reach the
    fingers (the face's farthest point from the cup, up to ``FINGER_REACH_M``)."""
    if est.label in DIAMETER:
        reach = DIAMETER[est.label] / 2
    elif est.label in FOOTPRINT:
        reach = math.hypot(*FOOTPRINT[est.label]) / 2
    else:
        reach = math.hypot(*est.extent) / 2
    reach = min(reach, FINGER_REACH_M)
    return min(TILT_DEG, math.degrees(math.asin(min(1.0, HAND_CLEAR_M / max(reach, 1e-6)))))


def offsets(est: ObjectEstimate) -> list[tuple[float, float]]:
    """Places on the face off its centre where the whole rim still lies on it."""
    if est.label not in FOOTPRINT:
        return []
    length, width = FOOTPRINT[est.label]
    room_x = length / 2 - CUP_RIM_RADIUS_M - RIM_MARGIN_M
    room_y = width / 2 - CUP_RIM_RADIUS_M - RIM_MARGIN_M
    out = []
    for f in OFF_CENTRE_FRACTION:
        for dx, dy in ((1, 0), (-1, 0), (0, 1), (0, -1)):
            if (room_x if dx else room_y) > 0.005:
                out.append((dx * f * max(room_x, 0.0), dy * f * max(room_y, 0.0)))
    return out


def candidates(est: ObjectEstimate, robot_xy: np.ndarray | None = None) -> list[Grasp]:
    """Every grasp to try for ``est``, cheapest first. ``robot_xy`` (where the base stands)
    orders the off-centre points (the nearest first) and tilts the approach towards it."""
    n = np.asarray(est.normal, float)
    n /= np.linalg.norm(n)
    centre = np.asarray(est.position, float)
    long_side = np.array([math.cos(est.yaw), math.sin(est.yaw), 0.0])
    across = np.cross(n, long_side)
    down = -n
    out: list[Grasp] = []
    yaws = [0.0, 90.0] + [a for a in np.arange(YAW_STEP_DEG, 180.0, YAW_STEP_DEG) if a != 90]
    for a in yaws:
        cost = 0.0 if a in (0.0, 90.0) else YAW_COST * (1 + abs(math.remainder(a, 90)) / 90)
        out.append(Grasp(centre, down, est.yaw + math.radians(a), cost, f"centre, yaw {a:+.0f}"))
    toward_robot = None if robot_xy is None else np.r_[np.asarray(robot_xy) - centre[:2], 0.0]
    places = offsets(est)
    if toward_robot is not None:
        places.sort(key=lambda o: -float((o[0] * long_side + o[1] * across) @ toward_robot))
    for ox, oy in places:
        point = centre + ox * long_side + oy * across
        cost = OFFSET_COST * math.hypot(ox, oy) / 0.02
        where = f"off centre ({1000 * ox:+.0f}, {1000 * oy:+.0f}) mm"
        for a in (0.0, 90.0):
            yaw = est.yaw + math.radians(a)
            out.append(Grasp(point, down, yaw, cost + (a > 0) * YAW_COST, f"{where}, yaw {a:+.0f}",
                             (ox, oy)))  # fmt: skip
    if toward_robot is not None and np.linalg.norm(toward_robot) > 1e-6:
        tilt = tilt_deg(est)
        axis = tilted_axis(n, toward_robot, tilt)
        for a in (0.0, 90.0):
            label = f"centre, tilted {tilt:.0f} deg, yaw {a:+.0f}"
            yaw = est.yaw + math.radians(a)
            out.append(Grasp(centre, axis, yaw, TILT_COST + (a > 0) * YAW_COST, label))
    out.sort(key=lambda g: g.cost)
    return out


def chosen(chooser: str, est: ObjectEstimate, robot_xy: np.ndarray) -> list[Grasp]:
    """The grasps the pick tries, in order: :func:`candidates`, or those of the grasp chooser
    plug-in ``chooser`` (``module:Class``), checked to be grasps with a finite point and a
    finite, non-zero axis (made a unit vector)."""
    if chooser == BUILTIN:
        return candidates(est, robot_xy)
    out = []
    found = instance("grasp_chooser", chooser).candidates(est, np.asarray(robot_xy, float))
    for k, g in enumerate(found):
        if not isinstance(g, Grasp):
            what = f"a {type(g).__name__}, not an actions.grasps.Grasp"
        else:
            point, axis = np.asarray(g.point, float), np.asarray(g.axis, float)
            norm = float(np.linalg.norm(axis))
            if point.shape == axis.shape == (3,) and np.all(np.isfinite(point)) and norm > 1e-9:
                out.append(replace(g, point=point, axis=axis / norm))
                continue
            what = f"one with point {g.point} and axis {g.axis} (three finite values, axis not 0)"
        raise PluginError(f"grasp chooser {chooser}: candidate {k} is {what}")
    return out
