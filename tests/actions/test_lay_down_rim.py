"""The rise after a release: a cup left on a wall's top by the rim feel (the padded cup meets
the modelled wall) still rises straight up, clear of the box, rather than leaving the fold to
sweep it across the wall; a cup that meets anything else there stays put. And the feel for
the rim never takes the cup itself onto the wall's top."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np

from actions.lay_down import FEEL_FLOOR_M, LayDownResult, LayDownWorker
from actions.motion import Motion
from actions.outcomes import LayDownOutcome, MotionOutcome
from tests.actions.test_pick_lift import _Mover
from top_app.planning.collision import CollisionWorld
from top_app.planning.kinematics import cup_pose, solve_cup_pose
from top_app.planning.scene import HeldObject, StorageBoxModel
from top_app.robot.description import CONTROLLED, NEUTRAL
from top_app.robot.types import Pose

RIM = 0.3
WALL = (0.7, 0.0, RIM / 2)


def _on_wall(world: CollisionWorld) -> _Mover:
    """The cup 3 mm above a wall's top (a coin's thickness), over its inner half."""
    world.set_padding(0.01)
    world.add_box("storage_box#2", WALL, (0.01, 0.2, RIM / 2))
    q0 = np.array([NEUTRAL.get(j, 0.0) for j in CONTROLLED])
    at = np.array([WALL[0] + 0.005, 0.0, RIM + 0.003])
    q = solve_cup_pose(world, at, (0.0, 0.0, -1.0), 0.0, q0, ignore=("storage_box#2",))[0]
    assert world.in_collision(q)
    return _Mover(world, q)


def _rise(mover: _Mover, parts: list[str], height: float = 0.08) -> float:
    me = SimpleNamespace(mover=mover, scene=SimpleNamespace(names=lambda base: parts))
    start = cup_pose(mover.world, mover.q).position[2]
    LayDownWorker._rise(me, height, SimpleNamespace(cancel_event=None))
    return float(cup_pose(mover.world, mover.q).position[2] - start)


def test_a_cup_on_the_box_wall_rises_the_whole_way():
    world = CollisionWorld()
    try:
        rose = _rise(_on_wall(world), ["storage_box#0", "storage_box#2"])
        assert abs(rose - 0.08) < 0.003
    finally:
        world.close()


def test_a_cup_touching_something_other_than_the_box_does_not_move():
    world = CollisionWorld()
    try:
        mover = _on_wall(world)
        world.add_box("voxels", (WALL[0] + 0.03, 0.0, RIM + 0.02), (0.01, 0.01, 0.01))
        assert _rise(mover, ["storage_box#2"]) < 1e-6
    finally:
        world.close()


class _Robot:
    """The cup where the mover's configuration puts it; the wrist feels nothing (the held
    object slipped in before it met the wall)."""

    def __init__(self, mover: _Mover) -> None:
        self.mover = mover

    def link_pose(self, _link: str) -> SimpleNamespace:
        return SimpleNamespace(position=cup_pose(self.mover.world, self.mover.q).position)

    def wait(self, _s: float, monitor=None) -> None:
        pass

    def wrist_wrench(self) -> SimpleNamespace:
        return SimpleNamespace(force=np.zeros(3))


class _Recording(_Mover):
    """The lowest the cup's face came where its footprint overlaps the wall (x below
    ``over``)."""

    def __init__(self, world: CollisionWorld, q: np.ndarray, over: float) -> None:
        super().__init__(world, q)
        self.over, self.lowest = over, np.inf

    def straight(self, result, **kw: object) -> Motion:
        for q in result.configurations:
            cup = cup_pose(self.world, q).position
            if cup[0] < self.over:
                self.lowest = min(self.lowest, cup[2])
        return super().straight(result, **kw)


MODEL = StorageBoxModel((0.3, 0.25, 0.2), 7, 0.12)
BOX_POSE = Pose(np.array([0.75, 0.0, 0.1]), np.array([0.0, 0.0, 0.0, 1.0]))


def _in_the_box(world: CollisionWorld) -> np.ndarray:
    """The box's walls in ``world`` and the arm with the cup 4 cm below the rim, centred (the
    lay-down lowered it there and released)."""
    world.set_padding(0.01)
    for k, (centre, half, quat) in enumerate(MODEL.walls(BOX_POSE)):
        world.add_box(f"storage_box#{k}", centre, half, quat)
    q0 = np.array([NEUTRAL.get(j, 0.0) for j in CONTROLLED])
    inside = np.array([0.75, 0.0, MODEL.rim_height(BOX_POSE) - 0.04])
    return solve_cup_pose(world, inside, (0.0, 0.0, -1.0), 0.0, q0)[0]


def _scrape(me: SimpleNamespace, result: LayDownResult) -> None:
    """The rim feel and scrapes toward the front wall, with a coin on the cup."""
    me._cup_to = lambda q, target: LayDownWorker._cup_to(me, q, target)
    LayDownWorker._scrape_on_rim(
        me,  # type: ignore[arg-type]
        SimpleNamespace(box=MODEL),
        BOX_POSE,
        np.array([-1.0, 0.0, 0.0]),
        "storage_box#2",
        HeldObject(0.024, 0.024, 0.0023),
        result,
        SimpleNamespace(cancel_event=None),
    )


def test_feeling_for_the_rim_never_lowers_the_cup_onto_the_wall():
    rim = MODEL.rim_height(BOX_POSE)
    world = CollisionWorld()
    try:
        q = _in_the_box(world)
        cup_radius = 0.009
        inner_face = BOX_POSE.position[0] - 0.15 + MODEL.wall_m
        mover = _Recording(world, q, inner_face + cup_radius)
        result = LayDownResult(LayDownOutcome.NO_PLAN)
        _scrape(SimpleNamespace(robot=_Robot(mover), mover=mover), result)
        assert result.steps == ["rim_not_felt"], result.steps
        # over the wall's inner part the whole time: the cup's face stays above its top
        assert mover.lowest >= rim + FEEL_FLOOR_M - 1e-3, mover.lowest - rim
    finally:
        world.close()


class _Jolted(_Robot):
    """The wrist as the simulator's reads it in a feel: each move's first steps lighten the
    hand by 0.5 N along the sensor's axis (the arm starting to move down), and the coin's
    bottom meeting the rim pushes back by 2 N."""

    def __init__(self, mover: _Mover, rim: float) -> None:
        super().__init__(mover)
        self.rim, self.steps = rim, 0

    def wrist_wrench(self) -> SimpleNamespace:
        cup_z = cup_pose(self.mover.world, self.mover.q).position[2]
        axial = 0.5 if self.steps < 3 else 0.0
        if cup_z <= self.rim + 0.0041:  # the coin's 2.3 mm and the cup's 1.8 mm above it
            axial += 2.0
        return SimpleNamespace(force=np.array([0.0, 0.0, -4.0 + axial]))

    def suction(self) -> SimpleNamespace:
        return SimpleNamespace(sucked=True)


class _Feeling(_Mover):
    """Follows straight moves step by step, heeding the monitor as the arm's does."""

    def __init__(self, world: CollisionWorld, q: np.ndarray) -> None:
        super().__init__(world, q)
        self.robot: _Jolted | None = None
        self.ends: list[np.ndarray] = []  # where each move is to end

    def straight(self, result, monitor=None, **kw: object) -> Motion:
        if result.trajectory is None:
            return Motion(MotionOutcome.NO_PLAN, str(result.reason))
        self.robot.steps = 0
        self.ends.append(cup_pose(self.world, result.configurations[-1]).position)
        for q in result.configurations:
            self.q = q
            stop = monitor(self.robot) if monitor is not None else None
            self.robot.steps += 1
            if stop is not None:
                return Motion(MotionOutcome.STOPPED, stop=stop)
        return Motion(MotionOutcome.SUCCEEDED)


def test_the_rim_feel_is_not_fooled_by_the_descents_start():
    """The jolt as the feel's descent starts, 2 cm above the wall, is no touch: the rim is
    felt where the coin meets it, and every scrape slides from the same place below it."""
    rim = MODEL.rim_height(BOX_POSE)
    world = CollisionWorld()
    try:
        mover = _Feeling(world, _in_the_box(world))
        robot = _Jolted(mover, rim)
        mover.robot = robot
        me = SimpleNamespace(robot=robot, mover=mover)
        me._on_cup = lambda result: True  # the coin stays on: every scrape is tried
        me._note_fault = LayDownWorker._note_fault
        result = LayDownResult(LayDownOutcome.NO_PLAN)
        _scrape(me, result)
        assert result.steps[0] == "rim_felt", result.steps
        assert "scrape" in result.steps
        # rise, over the wall, feel, then up, back, down, slide for each scrape: every slide
        # starts where the first did (from where the last ended, each began 12 mm further out)
        assert len(mover.ends) == 3 + 4 * 2, len(mover.ends)
        assert abs(mover.ends[5][0] - mover.ends[9][0]) < 1e-3
        # the scrapes go below where the coin met the rim, not 2 cm above it
        assert cup_pose(world, mover.q).position[2] < rim + 0.0041, cup_pose(world, mover.q)
    finally:
        world.close()
