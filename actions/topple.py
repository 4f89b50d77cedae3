"""A bolt standing on its head knocked over onto its side, so the magnet can take it by the head.

The magnet off (a field would draw the bolt up by its shank's end: the pick this avoids), the
face is let down beside the bolt to a little under its top and moved level through where it
stands: the face's rim meets the shank near its end and tips it over in the push's direction
(a standing M5 x 20 bolt's centre of mass is 7 mm over its head's rim, so a push that high
turns it round the rim at once). The state chooses the direction (open table to land on).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from actions.blind_grab import DOWN, near_the_stand
from actions.motion import MovingWorker, touch_monitor
from actions.outcomes import MotionOutcome
from actions.worker import GoalContext
from top_app.planning.cartesian import descend, lift, move_cup
from top_app.planning.scene import HIDDEN, TABLE, VOXELS
from top_app.robot.description import HAND_LINKS

BLIND = (VOXELS, HIDDEN)  # the parts' depth is not to be trusted: the table's scene only
#: the face this far under the standing bolt's top: on the shank, well over its centre of mass
UNDER_TOP_M = 0.006
LOWER_M = 0.03  # the face comes down this far beside the bolt, slowly, to its push height
#: the face's rim this far from the bolt's axis before the push (an M5 shank's 2.5 mm radius
#: and 6.5 mm to spare)
CLEAR_M = 0.009
PAST_M = 0.012  # and the face's centre this far past the bolt's place after it
PUSH_SPEED = 0.03  # m/s
TOUCH_N = 2.0  # coming down: a push back this hard is something under the face


@dataclass(frozen=True)
class ToppleGoal:
    point: tuple[float, float]  # where the bolt stands (map x, y: its head's centre)
    table_z: float
    length_m: float  # the bolt's length: its top's height over the table
    direction: tuple[float, float]  # the push's direction (map x, y; made a unit vector)
    yaw: float = 0.0
    stand: tuple[float, float] | None = None  # the waypoint the base keeps near (map x, y)


@dataclass
class ToppleResult:
    outcome: MotionOutcome
    reason: str = ""
    pushed_m: float = 0.0  # how far the face moved level through the bolt's place

    def summary(self) -> dict:
        return {"outcome": self.outcome, "reason": self.reason,
                "pushed_m": round(self.pushed_m, 4)}  # fmt: skip


class ToppleWorker(MovingWorker):
    action = "topple_bolt"

    def run(self, goal: ToppleGoal, ctx: GoalContext) -> ToppleResult:
        robot, mover = self.robot, self.mover
        robot.set_magnet_force(0.0)
        d = np.asarray(goal.direction, float)
        d = d / max(float(np.linalg.norm(d)), 1e-9)
        face_r = robot.tool.rim_radius_m
        before = face_r + CLEAR_M
        push_z = goal.table_z + goal.length_m - UNDER_TOP_M
        start = np.array([*(np.asarray(goal.point, float) - d * before), push_z + LOWER_M])
        planned = mover.plan_to_cup(start, DOWN, goal.yaw, ignore=BLIND,
                                    **near_the_stand(mover, goal.stand))  # fmt: skip
        if not planned.ok:
            return ToppleResult(MotionOutcome.NO_PLAN, "no plan beside the bolt")
        motion = mover.execute(planned, cancel=ctx.cancel_event)
        if not motion.ok:
            return ToppleResult(motion.status, motion.reason)
        world, tables = mover.world, [TABLE, *self.scene.table_parts()]
        with world.touching(tables, HAND_LINKS):
            down = descend(world, mover.q_now(), LOWER_M, ignore=BLIND, speed=PUSH_SPEED,
                           move_base=False)  # fmt: skip
        mover.straight(down, monitor=touch_monitor(robot, TOUCH_N, axial=True),
                       cancel=ctx.cancel_event)  # fmt: skip
        result = ToppleResult(MotionOutcome.SUCCEEDED)
        length = before + PAST_M
        with world.touching(tables, HAND_LINKS):
            for move_base in (False, True):  # the arm alone first, as the insertion's search
                path = move_cup(world, mover.q_now(), (*d, 0.0), length, speed=PUSH_SPEED,
                                ignore=BLIND, move_base=move_base)  # fmt: skip
                if path.ok:
                    break
        if path.ok:
            pushed = mover.straight(path, cancel=ctx.cancel_event)
            result.pushed_m = length if pushed.ok else 0.0
            if not pushed.ok:
                result.outcome, result.reason = pushed.status, pushed.reason
        else:
            result.outcome, result.reason = MotionOutcome.NO_PLAN, f"no level push: {path.reason}"
        with world.touching(tables, HAND_LINKS):
            up = lift(world, mover.q_now(), LOWER_M, ignore=(*BLIND, *tables), speed=0.06,
                      move_base=False)  # fmt: skip
        mover.straight(up, cancel=ctx.cancel_event)
        return result
