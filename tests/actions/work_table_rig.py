"""The work-table worker tests' rig: the robot at the bench, its planning scene, the hand
camera's scan over the release point of a bare table, and a scan again after the test has set
the scene (bolts laid, stood)."""

from __future__ import annotations

from dataclasses import dataclass

from actions.client import run_worker
from actions.work_table import ScanGoal, ScanResult, TableScanWorker
from states.two_stage_states import SCAN_HEIGHT_M
from top_app.planning.scene import PlanningScene
from top_app.settings import Settings
from top_app.sim.session import SimSession

RELEASE = (0.62, -0.03)


@dataclass
class WorkTableRig:
    session: SimSession
    settings: Settings
    scene: PlanningScene
    scan_worker: TableScanWorker
    bodies: list[int]  # the world's objects, in the mission's order
    bare: ScanResult  # the first scan: the table before the test set its scene

    @property
    def robot(self):
        return self.session.robot

    @property
    def table_z(self) -> float:
        return self.bare.table_z

    def scan(self) -> ScanResult:
        """The scan again from the bare scan's joints, against its table height."""
        goal = ScanGoal(RELEASE, SCAN_HEIGHT_M, q=self.bare.q, table_z=self.bare.table_z)
        return run_worker(self.scan_worker, goal).value


def bare_scan(s: SimSession) -> WorkTableRig:
    settings = Settings()
    scene = PlanningScene(settings.padding_m, s.robot.tool.urdf)
    scan_worker = TableScanWorker(s.robot, scene, settings)
    bare = run_worker(scan_worker, ScanGoal(RELEASE, SCAN_HEIGHT_M)).value
    assert bare.frame is not None, bare.reason
    bodies = [b.id for b in s.sim.objects()]
    return WorkTableRig(s, settings, scene, scan_worker, bodies, bare)
