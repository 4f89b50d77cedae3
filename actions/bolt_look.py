"""A closer look at the bolt about to be picked: the hand camera's optical axis on the head
the scan found, from a third of the scan's height (pixels of 0.8 mm, not 1.4), read against
the bare scan's picture carried onto the table's plane
(:mod:`top_app.perception.work_table.close_look`). A face that catches the head off its
centre hangs the bolt off its axis by as much, and the tip then comes down beside the hole.
"""

from __future__ import annotations

from dataclasses import dataclass

from actions.outcomes import MotionOutcome
from actions.work_table import ScanGoal, TableScanWorker
from actions.worker import GoalContext
from top_app.perception.work_table.close_look import closer_bolt
from top_app.robot.types import CameraFrame

CLOSE_HEIGHT_M = 0.12  # the magnet's face over the table for the look (the camera 5 cm higher)


@dataclass(frozen=True)
class BoltLookGoal:
    head: tuple[float, float]  # where the scan put the bolt's head (map x, y)
    table_z: float
    bare: CameraFrame  # the bare table's scan
    length_m: float
    head_h_m: float
    axis_h_m: float  # a lying bolt's axis over the table
    stand: tuple[float, float] | None = None


@dataclass
class BoltLookResult:
    outcome: MotionOutcome
    reason: str = ""
    head: tuple[float, float] | None = None  # None: no single bolt seen there
    yaw: float | None = None

    def summary(self) -> dict:
        head = None if self.head is None else [round(v, 4) for v in self.head]
        return {"outcome": self.outcome, "reason": self.reason, "head": head}


class BoltLookWorker(TableScanWorker):
    action = "bolt_look"

    def run(self, goal: BoltLookGoal, ctx: GoalContext) -> BoltLookResult:  # type: ignore[override]
        scan = super().run(ScanGoal(goal.head, CLOSE_HEIGHT_M, table_z=goal.table_z,
                                    stand=goal.stand, centre_view=True), ctx)  # fmt: skip
        if scan.outcome != MotionOutcome.SUCCEEDED or scan.frame is None:
            return BoltLookResult(scan.outcome, f"bolt look: {scan.reason}")
        try:
            bolt = closer_bolt(goal.bare, scan.frame, goal.table_z, goal.head, goal.length_m,
                               goal.head_h_m, goal.axis_h_m)  # fmt: skip
        except ValueError as e:
            return BoltLookResult(MotionOutcome.SUCCEEDED, str(e))
        if bolt is None:
            return BoltLookResult(MotionOutcome.SUCCEEDED, "no single bolt there")
        return BoltLookResult(MotionOutcome.SUCCEEDED, head=bolt.head, yaw=bolt.yaw)
