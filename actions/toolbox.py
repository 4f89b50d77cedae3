"""Every worker of one robot, sharing one planning scene: what the states and the menu use.

The workers run one at a time on one arm, so they share a single :class:`PlanningScene`: the
object the pick attached to the cup is still there when the lay-down plans, and the table seen
at the last viewpoint is remembered while the base drives.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from actions.bin_look import BinLookWorker
from actions.bin_pick import BinPickWorker
from actions.blind_grab import BlindGrabWorker
from actions.bolt_look import BoltLookWorker
from actions.drive import BaseMoveWorker
from actions.find import DetectorLike, FindWorker, table_from_frame
from actions.fixture_look import FixtureLookWorker
from actions.gaze import GazeWorker
from actions.handover import HandoverWorker
from actions.insert import InsertWorker
from actions.lay_down import LayDownWorker
from actions.motion import Listener
from actions.neutral import NeutralWorker
from actions.pick import PickWorker
from actions.place import PlaceWorker
from actions.release import ReleaseWorker
from actions.topple import ToppleWorker
from actions.work_table import MagnetPathWorker, TableScanWorker
from top_app.planning.scene import PlanningScene
from top_app.robot.interface import Robot
from top_app.settings import Settings


@dataclass
class Toolbox:
    robot: Robot
    detector: DetectorLike
    settings: Settings = field(default_factory=Settings)
    #: the bin look's detector (one that knows the bins' objects); the table one if None
    bin_detector: DetectorLike | None = None
    scene: PlanningScene = field(init=False)
    find: FindWorker = field(init=False)
    pick: PickWorker = field(init=False)
    neutral: NeutralWorker = field(init=False)
    gaze: GazeWorker = field(init=False)
    base: BaseMoveWorker = field(init=False)
    lay_down: LayDownWorker = field(init=False)
    handover: HandoverWorker = field(init=False)
    bin_look: BinLookWorker = field(init=False)
    bin_pick: BinPickWorker = field(init=False)
    place: PlaceWorker = field(init=False)
    blind_grab: BlindGrabWorker = field(init=False)
    release: ReleaseWorker = field(init=False)
    table_scan: TableScanWorker = field(init=False)
    magnet_path: MagnetPathWorker = field(init=False)
    insert_bolt: InsertWorker = field(init=False)
    fixture_look: FixtureLookWorker = field(init=False)
    bolt_look: BoltLookWorker = field(init=False)
    topple: ToppleWorker = field(init=False)

    def __post_init__(self) -> None:
        robot, settings = self.robot, self.settings
        self.scene = PlanningScene(settings.padding_m, robot.tool.urdf)
        self.find = FindWorker(robot, self.detector, table_from_frame)
        self.pick = PickWorker(robot, self.scene, settings)
        self.neutral = NeutralWorker(robot, self.scene, settings)
        self.gaze = GazeWorker(robot)
        self.base = BaseMoveWorker(robot, self.scene, settings)
        self.lay_down = LayDownWorker(robot, self.scene, settings)
        self.handover = HandoverWorker(robot, self.scene, settings)
        bins = self.bin_detector or self.detector
        self.bin_look = BinLookWorker(robot, self.scene, settings, bins)
        self.bin_pick = BinPickWorker(robot, self.scene, settings)
        self.place = PlaceWorker(robot, self.scene, settings)
        self.blind_grab = BlindGrabWorker(robot, self.scene, settings)
        self.release = ReleaseWorker(robot, self.scene, settings)
        self.table_scan = TableScanWorker(robot, self.scene, settings)
        self.magnet_path = MagnetPathWorker(robot, self.scene, settings)
        self.insert_bolt = InsertWorker(robot, self.scene, settings)
        self.fixture_look = FixtureLookWorker(robot, self.scene, settings)
        self.bolt_look = BoltLookWorker(robot, self.scene, settings)
        self.topple = ToppleWorker(robot, self.scene, settings)

    def movers(self):
        workers = (self.pick, self.neutral, self.base, self.lay_down, self.handover)
        two_stage = (self.blind_grab, self.release, self.table_scan, self.magnet_path,
                     self.insert_bolt, self.fixture_look, self.bolt_look, self.topple)  # fmt: skip
        return [w.mover for w in (*workers, self.bin_look, self.bin_pick, self.place, *two_stage)]

    def configure(self, settings: Settings) -> None:
        """New settings for every moving worker (the menu's SETTINGS)."""
        self.settings = settings
        for mover in self.movers():
            mover.settings = settings
        self.scene.world.set_padding(settings.padding_m)

    def add_listener(self, listener: Listener) -> None:
        """Called at every control tick of every planned motion (telemetry)."""
        for mover in self.movers():
            mover.listeners.append(listener)

    def close(self) -> None:
        self.scene.close()
