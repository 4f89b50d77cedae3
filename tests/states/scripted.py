"""Scripted workers and a robot stub: the TOP states tested on their own, no simulator.

Each state's recovery (retry after a fault, search, replan) is a decision about worker
results; scripting those results shows the decisions one by one, in milliseconds.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from types import SimpleNamespace
from typing import Any

from actions.worker import GoalContext, Worker
from states.context import Bounds, RobotMap, TopContext, Waypoint
from states.task import TaskRecord
from states.top_machine import build_top_machine
from top_app.engine import UserData
from top_app.menu.runs import one_state_machine
from top_app.robot.tools import SUCTION, Tool
from top_app.robot.types import Pose2D, SuctionReading
from top_app.settings import Settings


class Scripted(Worker[Any, Any]):
    """Returns the scripted results in turn; a callable result is called with the goal.
    Every goal is kept, so a test can say what the state asked for."""

    def __init__(self, name: str, *results: Any) -> None:
        super().__init__(name)
        self.results = list(results)
        self.goals: list[Any] = []

    def run(self, goal: Any, ctx: GoalContext) -> Any:
        self.goals.append(goal)
        if not self.results:
            raise AssertionError(f"{self.name}: no scripted result left for {goal!r}")
        result = self.results.pop(0)
        return result(goal) if callable(result) else result


@dataclass
class StubRobot:
    """The few robot readings the states themselves take (the workers take the rest)."""

    sucked: bool = False
    pose: Pose2D = field(default_factory=lambda: Pose2D(0.0, 0.0, 0.0))
    tool: Tool = SUCTION  # what a let-go's wait is reckoned for

    def suction(self) -> SuctionReading:
        return SuctionReading(self.sucked, self.sucked, float(self.sucked), 0.0)

    def base_pose(self) -> Pose2D:
        return self.pose

    def set_suction(self, on: bool) -> None:
        self.sucked = self.sucked and on


def outcome(name: str, **fields: Any) -> SimpleNamespace:
    """A worker result: an outcome, a reason and whatever else the state reads."""
    base = {"reason": "", "planning_wall_s": 0.0, "summary": lambda: {"outcome": name}}
    return SimpleNamespace(outcome=name, **{**base, **fields})


def context(
    robot: StubRobot | None = None, views: tuple[str, ...] = ("home",), **workers: Any
) -> TopContext:
    """A TOP context whose tools are the given scripted workers, on a map with the
    viewpoints ``views`` (of home and side), a drop point and a handover point."""
    home = Waypoint("home", Pose2D(0.0, 0.0, 0.0), gaze=(0.8, 0.0, 0.7))
    side = Waypoint("side", Pose2D(0.6, -0.8, math.pi / 2), gaze=(0.8, 0.0, 0.7))
    drop = Waypoint("drop", Pose2D(1.0, 0.0, 0.0), gaze=(0.6, 0.0, 0.4))
    person = Waypoint("person", Pose2D(-1.0, 0.0, math.pi))
    scene = SimpleNamespace(known_regions=lambda: [])  # no storage box seen yet
    tools = SimpleNamespace(robot=robot or StubRobot(), settings=Settings(), scene=scene, **workers)
    points = {w.name: w for w in (home, side, drop, person)}
    rmap = RobotMap(points, views, drop_point="drop", handover_point="person")
    notes: list[tuple[str, dict]] = []
    ctx = TopContext(tools, rmap, box=SimpleNamespace(), bounds=Bounds())  # type: ignore[arg-type]
    ctx.on_note = lambda source, data, payload: notes.append((source, data))
    ctx.notes = notes  # type: ignore[attr-defined]
    return ctx


def drives(robot: StubRobot, result: str = "succeeded"):
    """A base move result; a succeeded one puts the robot at the goal."""

    def move(goal: Any) -> SimpleNamespace:
        if result == "succeeded":
            robot.pose = goal.pose
        return outcome(result, reason="" if result == "succeeded" else "scripted")

    return move


def task(target: str = "card", then: str = "lay_down", **values: Any) -> UserData:
    """A task's userdata at its start, with ``values`` over the start values."""
    return UserData({**TaskRecord.start(target, then), **values})


def execute(state: Any, ud: UserData) -> str:
    """One pass through ``state`` on the task's userdata ``ud``, wired as the TOP machine
    wires it, in a machine of its own: the engine checks each key it reads and writes."""
    top = build_top_machine(state.ctx)
    label = next(k for k, child in top.children.items() if type(child) is type(state))
    return one_state_machine(label, state, None, top.remapping_of(label)).execute(ud)
