"""Robot time split into motion and thinking, per state, per task and for the whole run.

Thinking is what the software charged the robot (:mod:`top_app.robot.thinking`): the robot
stood still while it thought. Motion is the rest of the robot's time: moving, waiting, holding
still for a sensor. Both are robot seconds, so the split is the same for the same seed on any
machine. A state's time runs from the event that entered it (its machine's start or the
transition into it) to the transition out of it.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

from top_app.engine.events import MachineEvent
from top_app.perception.latency import LATENCY_S
from top_app.planning.work import CHECKS_PER_S, IK_ITERATIONS_PER_S
from top_app.robot.thinking import ThinkingLog


@dataclass
class Split:
    """Robot seconds of motion and of thinking."""

    motion_s: float = 0.0
    thinking_s: float = 0.0

    @property
    def total_s(self) -> float:
        return self.motion_s + self.thinking_s

    def add(self, other: Split) -> None:
        self.motion_s += other.motion_s
        self.thinking_s += other.thinking_s

    def as_dict(self) -> dict[str, float]:
        return {"motion_s": self.motion_s, "thinking_s": self.thinking_s, "total_s": self.total_s}


def split_between(t0: float, thought0: float, t1: float, thought1: float) -> Split:
    """The split of the robot time from ``t0`` to ``t1``, thinking totals ``thought0/1``."""
    thinking = max(0.0, thought1 - thought0)
    return Split(max(0.0, (t1 - t0) - thinking), thinking)


@dataclass
class StateTimes:
    """Every visit of each state of one machine level, summed."""

    visits: dict[str, int] = field(default_factory=dict)
    times: dict[str, Split] = field(default_factory=dict)

    def add(self, state: str, split: Split) -> None:
        self.visits[state] = self.visits.get(state, 0) + 1
        self.times.setdefault(state, Split()).add(split)

    def as_dict(self) -> dict[str, dict[str, Any]]:
        return {s: {"visits": self.visits[s], **t.as_dict()} for s, t in self.times.items()}


class Stopwatch:
    """Times each state from the machine events and the robot's thinking log."""

    def __init__(self, log: ThinkingLog) -> None:
        self.log = log
        self._since: dict[str, tuple[float, float]] = {}  # machine -> (time, thinking) last

    def mark(self) -> tuple[float, dict[str, float]]:
        """The thinking total and its kinds now, to split a span with later."""
        return self.log.total_s, self.log.snapshot()

    def on_event(self, event: MachineEvent) -> Split | None:
        """The split of the state that ``event`` ends (None for a start or an end)."""
        now = (event.time, self.log.total_s)
        if event.kind == "start":
            self._since[event.machine] = now
            return None
        if event.kind != "transition":
            return None
        t0, thought0 = self._since.get(event.machine, now)
        self._since[event.machine] = now
        return split_between(t0, thought0, *now)


def thinking_by_kind(before: dict[str, float], after: dict[str, float]) -> dict[str, float]:
    """Seconds of each kind of thinking between two snapshots (kinds with none left out)."""
    kinds = {k: after[k] - before.get(k, 0.0) for k in after}
    return {k: v for k, v in kinds.items() if v > 0.0}


def thinking_rates() -> dict[str, Any]:
    """The rates thinking is charged at, as the report states them."""
    return {
        "collision_checks_per_s": CHECKS_PER_S,
        "ik_iterations_per_s": IK_ITERATIONS_PER_S,
        "perception_s_per_call": {str(k): v for k, v in LATENCY_S.items()},
    }
