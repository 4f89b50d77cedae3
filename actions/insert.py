"""Seed 002's insertion: the bolt hanging from the magnet let down into a hole of the fixture,
switched off, and the magnet moved away at an angle so the remanence lets the bolt go.

The seed's placements failed where the bolt was not centred under the gripper: its tip came
down next to the hole. Its outlook is a combined force and position control that finds the
hole. So here: the face over the hole (the fixture located by its marker), down slowly until
the wrist feels a touch. The head's underside meets the block's top a head's height under the
face; a touch a shank's length higher is the tip on the block beside the hole. Then up a
little, over to the next point of a square spiral round the hole (steps under the hole's
clearance, so no place of a missed hole is skipped), and down again, a bounded number of
times. Seated, the magnet is switched off and moves away at an angle (the hole's wall holds
the shank, so the face's friction, not its pull, is what the remanence keeps), and the wrist
weighs whether the bolt stayed behind.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from actions.blind_grab import DOWN, near_the_stand
from actions.motion import MovingWorker, touch_monitor
from actions.outcomes import MotionOutcome
from actions.release import LEFT_KG, OFF_WAIT_S, away_at_angle
from actions.weighing import weigh
from actions.worker import GoalContext
from top_app.planning.cartesian import descend, lift, move_cup
from top_app.planning.fixture_model import FixtureModel
from top_app.planning.planner import PlanResult
from top_app.planning.scene import BIN_PREFIX, HIDDEN, VOXELS
from top_app.robot.description import CUP_LINK, HAND_LINKS

BLIND = (VOXELS, HIDDEN)
APPROACH_M = 0.015  # the bolt's tip this far over the block's top before the descent
INSERT_SPEED = 0.02  # m/s: down onto the fixture, slowly, for the wrist to feel it
INSERT_TOUCH_N = 2.0  # the axial push that is a touch (steel on the block, a bolt between)
#: a touch this near the seated face height is the head on the block (seated ones stop 1 to
#: 1.5 mm under it, the round head sinking into the square hole's mouth); one higher is a bolt
#: jammed across the hole's mouth or lying under the face (a try's "seat" 2.3 mm over it)
SEATED_WITHIN_M = 0.0015
#: a stop this far over the seated height, or less, is the bolt on something lying there
ON_A_PART_M = 0.007
#: the face this far under the seated height has met the block itself: the bolt is gone
HEAD_BETWEEN_M = 0.002
RETRY_RISE_M = 0.005  # after a touch beside the hole: up this much, over, and down again
#: the search's step: the shank has 1 mm of clearance each way in the 7 mm hole, so points
#: 1.8 mm apart leave no place the hole could be unvisited; rings of them round the hole
SEARCH_STEP_M = 0.0018
SEARCH_RINGS = 3
SEARCH_REACH_M = math.sqrt(2.0) * SEARCH_RINGS * SEARCH_STEP_M  # to the spiral's corners


def search_offsets(step: float = SEARCH_STEP_M, rings: int = SEARCH_RINGS) -> list[np.ndarray]:
    """The points of a square spiral round the hole (map x, y offsets), the hole first, then
    ring by ring outwards, each ring's points nearest first."""
    points = [np.zeros(2)]
    for ring in range(1, rings + 1):
        ring_points = [
            np.array([i, j], float) * step
            for i in range(-ring, ring + 1)
            for j in range(-ring, ring + 1)
            if max(abs(i), abs(j)) == ring
        ]
        points += sorted(ring_points, key=lambda v: (float(np.hypot(*v)), v[0], v[1]))
    return points


@dataclass(frozen=True)
class InsertGoal:
    fixture: str  # the fixture's name: its located pose is the planning scene's
    model: FixtureModel
    hole: int  # the hole's index in the model's order
    empty_force: tuple[float, float, float]  # the empty hand's wrist force, face down
    length_m: float  # the bolt's length, head's top to the shank's tip
    head_h_m: float  # its head's height: the face's height over the block when seated
    yaw: float = 0.0  # the hand's long side (map yaw); also the direction it moves away
    stand: tuple[float, float] | None = None  # the waypoint the base keeps near (map x, y)
    #: the force the hanging bolt is let down at (None: the pick's): just over what holds
    #: it, so the face's field does not draw the bolts in the neighbouring holes up
    hold_force_n: float | None = None


@dataclass
class InsertResult:
    outcome: MotionOutcome
    reason: str = ""
    seated: bool = False  # the head came down onto the block's top
    lost: bool = False  # the bolt came off the magnet during the search
    blocked: bool = False  # something lies on the block at the hole
    released_kg: float = 0.0  # what the hand lost after it moved away
    left_kg: float = 0.0  # what still hung on it
    #: each descent: its offset from the hole (mm) and the face's height over the block
    #: where the touch stopped it (mm)
    descents: list[dict] = field(default_factory=list)

    def summary(self) -> dict:
        return {
            "outcome": self.outcome,
            "reason": self.reason,
            "seated": self.seated,
            "lost": self.lost,
            "blocked": self.blocked,
            "released_kg": round(self.released_kg, 4),
            "left_kg": round(self.left_kg, 4),
            "descents": self.descents,
        }


class InsertWorker(MovingWorker):
    action = "insert_bolt"

    def _way_over(self, goal: InsertGoal, hole: np.ndarray, away: np.ndarray) -> PlanResult:
        """The plan to over the search's far side; where that is out of reach (a fixture's
        far row at the bench's edge), straight over the hole (most bolts seat at the first
        descent); where neither has a way with the hanging bolt in the scene, both without it
        (which may knock it) rather than none (a random try sent 26 bolts in a row back to
        the table from two far holes)."""
        rise = np.array([0.0, 0.0, goal.length_m + APPROACH_M])
        overs = (hole + rise + np.array([*away, 0.0]), hole + rise)
        near = near_the_stand(self.mover, goal.stand)
        for _ in range(2):  # with the hanging bolt in the scene, then without
            for over in overs:
                planned = self.mover.plan_to_cup(over, DOWN, goal.yaw, ignore=BLIND, **near)
                if planned.ok:
                    return planned
            if self.scene.held is None:
                break
            self.scene.detach()
        return planned

    def run(self, goal: InsertGoal, ctx: GoalContext) -> InsertResult:
        robot, mover = self.robot, self.mover
        located = self.scene.bins.get(goal.fixture)
        if located is None:
            return InsertResult(MotionOutcome.NO_PLAN, f"{goal.fixture}: not located")
        pose = located[1]
        hole = goal.model.hole_tops(pose)[goal.hole]
        top = float(hole[2])
        seated_z = top + goal.head_h_m
        # the approach over the search's far side (away from the base): where the arm is
        # stretched furthest, so each point of the search is a move of the arm alone back
        # towards the base; planned over the hole, the base stands at the table's edge and
        # the points beyond the hole need it to move into the table
        away = hole[:2] - np.asarray(mover.q_now()[:2], float)
        away *= SEARCH_REACH_M / max(float(np.linalg.norm(away)), 1e-6)
        planned = self._way_over(goal, hole, away)
        if not planned.ok:
            return InsertResult(MotionOutcome.NO_PLAN, f"no plan over hole {goal.hole}")
        motion = mover.execute(planned, cancel=ctx.cancel_event)
        if not motion.ok:
            return InsertResult(motion.status, motion.reason)
        self.scene.detach()  # the bolt the way over was planned with goes into the hole now
        empty = np.asarray(goal.empty_force, float)
        if goal.hold_force_n is not None:
            robot.set_magnet_force(goal.hold_force_n)
        held = weigh(robot, empty)
        if held <= LEFT_KG:  # it came off on the way, before any descent
            return InsertResult(MotionOutcome.NO_PLAN, "no bolt on the magnet over the hole",
                                lost=True)  # fmt: skip
        result = InsertResult(MotionOutcome.SUCCEEDED)
        on_a_part = 0  # descents in a row that stopped on something lying on the block
        for offset in search_offsets():
            ctx.check_cancel()
            # each point from where the face is, not from where the last one meant it to be:
            # a touch can push the hand aside, and errors must not add up along the spiral
            unmoved = self._shift(hole[:2] + offset - self._face_xy(), goal, ctx)
            if unmoved:
                result.descents.append({"offset_mm": [round(1e3 * v, 1) for v in offset],
                                        "stop_mm": None, "unmoved": unmoved})  # fmt: skip
                continue
            face_z = self._down(max(self._face_z() - (seated_z - 0.003), 0.0), goal, ctx)
            result.descents.append({"offset_mm": [round(1e3 * v, 1) for v in offset],
                                    "stop_mm": round(1e3 * (face_z - top), 1)})  # fmt: skip
            if face_z < seated_z - HEAD_BETWEEN_M:  # the face met the block: no bolt between
                result.outcome = MotionOutcome.NO_PLAN
                result.reason = "the bolt came off the magnet during the search"
                result.lost = True
                self._up(goal.length_m, goal, ctx)
                return result
            if face_z <= seated_z + SEATED_WITHIN_M:
                result.seated = True
                break
            # too high for a head on the block, too low for the tip on it: the bolt is on
            # something lying on the block (a head lying is 8.5 mm high); twice, and the hole
            # is left for the look to tell
            on_a_part = on_a_part + 1 if face_z <= seated_z + ON_A_PART_M else 0
            if on_a_part >= 2:
                result.outcome, result.blocked = MotionOutcome.NO_PLAN, True
                result.reason = "the bolt met something lying on the block at the hole"
                self._up(goal.length_m, goal, ctx)
                return result
            self._up(RETRY_RISE_M, goal, ctx)
        if not result.seated:
            result.outcome = MotionOutcome.NO_PLAN
            result.reason = f"the tip met the block at all {len(result.descents)} points"
            self._up(goal.length_m, goal, ctx)
            return result
        robot.set_magnet_force(0.0)
        robot.wait(OFF_WAIT_S)
        away_at_angle(mover, self._fixture_parts(goal), goal.yaw, ctx)
        result.left_kg = weigh(robot, empty)
        result.released_kg = max(0.0, held - result.left_kg)
        if result.left_kg > LEFT_KG:
            result.reason = "the bolt stayed on the magnet"
        return result

    def _fixture_parts(self, goal: InsertGoal) -> list[str]:
        return list(self.scene.names(f"{BIN_PREFIX}{goal.fixture}"))

    def _face_z(self) -> float:
        return float(self.robot.link_pose(CUP_LINK).position[2])

    def _face_xy(self) -> np.ndarray:
        return np.asarray(self.robot.link_pose(CUP_LINK).position[:2], float)

    def _down(self, depth: float, goal: InsertGoal, ctx: GoalContext) -> float:
        """Down by at most ``depth`` until the wrist feels a push back; the face's height."""
        mover, world = self.mover, self.mover.world
        with world.touching(self._fixture_parts(goal), HAND_LINKS):
            path = descend(world, mover.q_now(), depth, ignore=BLIND, speed=INSERT_SPEED,
                           move_base=False)  # fmt: skip
        mover.straight(path, monitor=touch_monitor(self.robot, INSERT_TOUCH_N, axial=True),
                       cancel=ctx.cancel_event)  # fmt: skip
        return self._face_z()

    def _up(self, height: float, goal: InsertGoal, ctx: GoalContext) -> None:
        mover, world = self.mover, self.mover.world
        parts = self._fixture_parts(goal)
        with world.touching(parts, HAND_LINKS):
            up = lift(world, mover.q_now(), height, ignore=(*BLIND, *parts), speed=0.04,
                      move_base=False)  # fmt: skip
        mover.straight(up, cancel=ctx.cancel_event)

    def _shift(self, delta: np.ndarray, goal: InsertGoal, ctx: GoalContext) -> str:
        """The face moved level by ``delta`` (map x, y); why it did not ("": it did)."""
        length = float(np.hypot(*delta))
        if length < 1e-4:
            return ""
        mover, world = self.mover, self.mover.world
        direction = np.array([delta[0] / length, delta[1] / length, 0.0])
        with world.touching(self._fixture_parts(goal), HAND_LINKS):
            # the arm alone first: near the far side of its reach the base is at the table's
            # edge, and a base that moves towards the hole touches it
            for move_base in (False, True):
                path = move_cup(world, mover.q_now(), direction, length, speed=0.02,
                                ignore=BLIND, move_base=move_base)  # fmt: skip
                if path.ok:
                    break
        if not path.ok:
            return f"{path.reason} {' '.join(map(str, path.details))}".strip()
        motion = mover.straight(path, cancel=ctx.cancel_event)
        return "" if motion.ok else str(motion.reason or motion.status)
