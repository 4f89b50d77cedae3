"""The workers' thinking, charged to the robot's time (see :mod:`top_app.robot.thinking`).

Perception is charged per call at its stated latency (:mod:`top_app.perception.latency`);
planning at its counted work (:mod:`top_app.planning.work`): the collision checks and IK
iterations the planning client did since the last charge, so no work is charged twice and none
is left out, wherever in a worker it was done. A worker settles what planning it did before
the robot moves and when its goal ends. Watching the path while the robot moves is not
charged: it runs alongside the motion, not before it.
"""

from __future__ import annotations

from top_app.perception.latency import latency_s
from top_app.planning.collision import CollisionWorld
from top_app.robot.interface import Robot
from top_app.robot.thinking import Thought


def charge_perception(robot: Robot, kind: Thought, calls: int = 1) -> float:
    """Charge ``calls`` perception calls of ``kind``; the robot seconds charged."""
    return robot.think(kind, calls * latency_s(kind))


def charge_planning(robot: Robot, world: CollisionWorld) -> float:
    """Charge the planning work done in ``world`` since the last charge; the seconds charged."""
    work = world.work.take()
    return robot.think(Thought.PLANNING, work.planning_s) + robot.think(Thought.IK, work.ik_s)
