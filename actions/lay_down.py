"""The lay-down worker: find the box's marker, lower the object in, drag it off against a wall.

A card stays stuck to the cup for up to a minute after the pump stops (residual vacuum), so
switching suction off is not enough: as in the thesis, the object is lowered below the box's
rim and the cup is moved sideways until the object catches on the inner wall and peels off.
Success is judged by the robot's own sensor: the pressure switch must read false afterwards.
The box's pose comes from its ArUco marker; its size is the robot's model of its storage box.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from actions.motion import MovingWorker
from actions.worker import GoalContext
from top_app.perception.markers import box_pose_from_marker, detect_markers
from top_app.perception.obstacles import ExcludeBox
from top_app.perception.scene import perceive_scene
from top_app.planning.cartesian import back_off, descend, move_cup
from top_app.planning.scene import StorageBoxModel
from top_app.robot.interface import Robot
from top_app.robot.types import CameraFrame, Pose

DOWN = np.array([0.0, 0.0, -1.0])
CLEARANCE_M = 0.06  # cup above the rim before lowering
BELOW_RIM_M = 0.04  # how deep the cup goes below the rim
SEARCH_PAN_RAD = (0.0, 0.45, -0.45)


@dataclass(frozen=True)
class LayDownGoal:
    box: StorageBoxModel
    search_pan_rad: tuple[float, ...] = SEARCH_PAN_RAD


@dataclass
class LayDownResult:
    """``outcome``: placed, box_not_found, no_plan, still_attached, collision, aborted."""

    outcome: str
    reason: str = ""
    box_pose: Pose | None = None
    planning_time_s: float = 0.0
    released_after_m: float | None = None
    steps: list[str] = field(default_factory=list)
    path: list[np.ndarray] = field(default_factory=list)  # the planned path to above the box

    def summary(self) -> dict:
        pose = self.box_pose
        return {
            "outcome": self.outcome,
            "reason": self.reason,
            "box": None if pose is None else [round(float(v), 4) for v in pose.position],
            "steps": self.steps,
        }


class LayDownWorker(MovingWorker):
    action = "lay_down"

    def find_box(self, goal: LayDownGoal, ctx: GoalContext) -> tuple[Pose, CameraFrame] | None:
        """Look for the box's marker, panning the head if it is not in view."""
        tilt = self.robot.joint_state()["head_tilt_joint"]
        pan0 = self.robot.joint_state()["head_pan_joint"]
        for pan in goal.search_pan_rad:
            ctx.check_cancel()
            if pan:
                self.robot.move_joints(
                    {"head_pan_joint": pan0 + pan, "head_tilt_joint": tilt},
                    cancel=ctx.cancel_event,
                )
            frame = self.robot.head_rgbd()
            found = detect_markers(frame, goal.box.marker_side_m, ids={goal.box.marker_id})
            if found:
                return box_pose_from_marker(found[0], goal.box.size), frame
        return None

    def run(self, goal: LayDownGoal, ctx: GoalContext) -> LayDownResult:
        robot, mover, box = self.robot, self.mover, goal.box
        located = self.find_box(goal, ctx)
        if located is None:
            return LayDownResult("box_not_found", f"marker {box.marker_id} not seen")
        pose, frame = located
        result = LayDownResult("no_plan", box_pose=pose)
        ctx.feedback({"phase": "box", "at": [float(v) for v in pose.position]})
        region = ExcludeBox(pose.position, np.array(box.size) / 2, pose.heading, margin=0.03)
        self.scene.update(perceive_scene(frame, exclude=[region], find_table=False), mover.q_now())
        self.scene.set_storage_box(box, pose)
        yaw = pose.heading  # the hand's long side (and the object's) along the box's length
        along = np.array([math.cos(yaw), math.sin(yaw), 0.0])
        rim = box.rim_height(pose)
        above = np.array([pose.position[0], pose.position[1], rim + CLEARANCE_M])
        planned = mover.plan_to_cup(above, DOWN, yaw)
        result.planning_time_s = planned.planning_time_s
        if not planned.ok:
            result.reason = planned.reason
            return result
        motion = mover.execute(planned, cancel=ctx.cancel_event)
        result.path = planned.path
        if not motion.ok:
            return self._failed(result, motion.status, motion.reason, ctx)
        result.steps.append("above_box")
        lower = descend(mover.world, mover.q_now(), CLEARANCE_M + BELOW_RIM_M, speed=0.05)
        motion = mover.straight(lower, cancel=ctx.cancel_event)
        if not motion.ok:
            why = motion.reason or f"{lower.reason}: {', '.join(lower.details)}"
            return self._failed(result, motion.status, why, ctx)
        result.steps.append("lowered")
        robot.set_suction(False)
        robot.wait(0.2)
        self.scene.detach()  # from here on the object may touch the walls; the hand may not
        if robot.suction().sucked:
            self._drag(goal, along, result, ctx)
        if robot.suction().sucked:
            result.outcome, result.reason = "still_attached", "the pressure sensor still reads true"
        up = back_off(mover.world, mover.q_now(), CLEARANCE_M + BELOW_RIM_M, speed=0.08)
        motion = mover.straight(up, cancel=ctx.cancel_event)
        result.steps.append("raised")
        if result.outcome == "still_attached":
            return result
        if not motion.ok and motion.status != "no_plan":
            return self._failed(result, motion.status, motion.reason, ctx)
        result.outcome = "placed"
        return result

    def _drag(
        self, goal: LayDownGoal, along: np.ndarray, result: LayDownResult, ctx: GoalContext
    ) -> None:
        """Sideways along the box until the pressure sensor reads false, the other way if
        need be. The move is checked for the hand and stops short of the wall (padding
        included): by then the held object's edge is well past the wall's inner face."""
        reach = goal.box.size[0] / 2 - goal.box.wall_m
        for direction, distance in ((along, reach), (-along, 2 * reach)):
            ctx.check_cancel()
            path = move_cup(self.mover.world, self.mover.q_now(), direction, distance, speed=0.05)
            cup0 = self.robot.link_pose("suction_cup_link").position
            travelled: list[float] = []

            def released(r: Robot, cup0=cup0, travelled=travelled) -> str | None:
                if r.suction().sucked:
                    return None
                cup = r.link_pose("suction_cup_link").position
                travelled.append(float(np.linalg.norm(cup - cup0)))
                return "released"

            self.mover.straight(path, monitor=released, cancel=ctx.cancel_event)
            result.steps.append("drag")
            if travelled:
                result.released_after_m = travelled[0]
                return

    def _failed(self, result: LayDownResult, status: str, reason: str, ctx: GoalContext):
        if status == "canceled":
            ctx.check_cancel()
        result.outcome = status if status in ("collision", "aborted") else "no_plan"
        result.reason = reason
        return result
